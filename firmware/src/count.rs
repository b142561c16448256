//! Instruction counting with SysTick.
//!
//! QEMU models no cycles. Run with `-icount shift=0,sleep=off`: virtual time then advances one
//! nanosecond per executed instruction, and SysTick (clocked at 25 MHz on this board) counts
//! down once per 40 instructions, identically on every run. A single reading is therefore
//! quantised to the SysTick step; sums over hundreds of ticks, whose start phases differ,
//! average the quantisation out. [`calibrate`] measures the step with a loop of known length
//! rather than trusting the board's clock figure.

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;

const MASK: u32 = 0x00FF_FFFF;

/// A free-running 24-bit SysTick down-counter.
pub struct Counter {
    syst: SYST,
}

impl Counter {
    /// Start SysTick on the processor clock, full 24-bit reload, no interrupt.
    pub fn new(mut syst: SYST) -> Self {
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(MASK);
        syst.clear_current();
        syst.enable_counter();
        Self { syst }
    }

    /// The counter now.
    #[inline(always)]
    pub fn now(&self) -> u32 {
        let _ = &self.syst;
        SYST::get_current()
    }

    /// SysTick steps from `start` (an earlier [`Counter::now`]) to now; valid below 2^24 steps.
    #[inline(always)]
    pub fn since(&self, start: u32) -> u32 {
        start.wrapping_sub(self.now()) & MASK
    }
}

/// Steps a loop of `2 * n` instructions (`subs` + `bne` per iteration) takes: the
/// instructions per SysTick step are `2 * n / steps`.
#[inline(never)]
pub fn calibrate(counter: &Counter, n: u32) -> u32 {
    let start = counter.now();
    burn(n);
    counter.since(start)
}

#[inline(never)]
fn burn(n: u32) {
    let mut i = n.max(1);
    // SAFETY: pure register arithmetic; no memory is touched.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {i}, {i}, #1",
            "bne 2b",
            i = inout(reg) i,
            options(nomem, nostack),
        );
    }
    let _ = i;
}
