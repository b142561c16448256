//! UART0 of the mps2-an386 board (an ARM CMSDK APB UART at `0x4000_4000`), QEMU's `serial0`:
//! the wire protocol's line in the hardware-in-the-loop run.

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const BAUDDIV: usize = BASE + 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INTCLEAR: usize = BASE + 0x0C;
const INT_RX: u32 = 1 << 1;
/// NVIC interrupt set-enable register 0; UART0's receive interrupt is IRQ 0 on this board
/// (IRQ 12 is the UARTs' combined overflow line).
const NVIC_ISER0: usize = 0xE000_E100;
const UART0_IRQS: u32 = (1 << 0) | (1 << 12);

fn read(reg: usize) -> u32 {
    // SAFETY: a register of the UART at its documented address.
    unsafe { core::ptr::read_volatile(reg as *const u32) }
}

fn write(reg: usize, v: u32) {
    // SAFETY: a register of the UART at its documented address.
    unsafe { core::ptr::write_volatile(reg as *mut u32, v) }
}

/// The UART, enabled for transmit and receive (QEMU drops bytes unless TX is enabled).
pub struct Uart0 {
    _private: (),
}

impl Uart0 {
    /// Enable the transmitter and receiver. The baud divisor only matters on hardware
    /// (QEMU ignores it): 25 MHz / 16 = 1.5625 Mbaud.
    pub fn new() -> Self {
        write(BAUDDIV, 16);
        write(CTRL, CTRL_TX_EN | CTRL_RX_EN);
        Self { _private: () }
    }

    /// Send bytes, waiting while the transmit buffer is full.
    pub fn send(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while read(STATE) & STATE_TX_FULL != 0 {}
            write(DATA, u32::from(b));
        }
    }

    /// Also raise an interrupt for every received byte, so the core can sleep (`wfi`) until
    /// one comes instead of polling: [`Uart0::clear_interrupt`] is the handler's job.
    pub fn enable_rx_interrupt(&mut self) {
        write(CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        write(NVIC_ISER0, UART0_IRQS);
    }

    /// Acknowledge the receive interrupt (from an interrupt handler).
    pub fn clear_interrupt() {
        write(INTCLEAR, INT_RX);
    }

    /// A received byte, if one is waiting.
    #[inline]
    pub fn try_recv(&mut self) -> Option<u8> {
        if read(STATE) & STATE_RX_FULL != 0 {
            Some((read(DATA) & 0xFF) as u8)
        } else {
            None
        }
    }
}

impl Default for Uart0 {
    fn default() -> Self {
        Self::new()
    }
}
