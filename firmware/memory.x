/* QEMU mps2-an386 maps 4 MiB of flash at 0x0 and 4 MiB of RAM at 0x20000000. The firmware
   claims the size of a typical 168 MHz Cortex-M4F part (STM32F407: 1 MiB flash, 128 KiB
   SRAM), so a build that would not fit such a part fails to link. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
