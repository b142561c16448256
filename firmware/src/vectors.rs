//! The interrupt half of the vector table, sized for the board: QEMU's `mps2-an386` has 32
//! external interrupts, not the 240 an Armv7-M core can address. cortex-m-rt's `device`
//! feature leaves this table to the application; 240 entries would spend 832 bytes of flash
//! on vectors that cannot fire.

/// IRQs of the board (QEMU's `mps2-an386`: UART0's receive interrupt is IRQ 0, the UARTs'
/// combined overflow IRQ 12).
pub const IRQS: usize = 32;

extern "C" {
    // cortex-m-rt's default handler, or the program's own `#[exception] DefaultHandler`.
    fn DefaultHandler();
}

/// Every interrupt goes to `DefaultHandler`. Placed by cortex-m-rt's linker script right after
/// the exception vectors.
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
#[used]
pub static __INTERRUPTS: [unsafe extern "C" fn(); IRQS] = [DefaultHandler; IRQS];
