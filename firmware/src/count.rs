//! Instruction counting with SysTick.
//!
//! QEMU models no cycles. Run with `-icount shift=0,sleep=off`: virtual time then advances one
//! nanosecond per executed instruction, and SysTick (clocked at 25 MHz on this board) counts
//! down once per 40 instructions, identically on every run. A single reading is therefore
//! quantised to the SysTick step; sums over hundreds of ticks, whose start phases differ,
//! average the quantisation out. [`calibrate`] measures the step with a loop of known length
//! rather than trusting the board's clock figure.
//!
//! One call is counted exactly by a phase sweep ([`Counter::anchor`], [`delay`]): the same
//! call, from the same state, bracketed once from each of the `STEP` consecutive start phases
//! of a SysTick step. A bracket of `L` instructions crosses `floor((p + L) / STEP)` steps from
//! phase `p`; summed over `p = 0 .. STEP - 1` that is exactly `L`. The phases come from a fixed
//! point (the SysTick interrupt, which wakes `wfi` at the instant the counter wraps: under
//! `-icount ... sleep=off` QEMU advances virtual time straight to it) plus a delay of exactly
//! `p` instructions. The DWT cycle counter, which would count one call directly, reads 0 under
//! QEMU, and the board's other timers run at the same 25 MHz as SysTick.

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;

const MASK: u32 = 0x00FF_FFFF;

/// Instructions per SysTick step under `-icount shift=0` (25 MHz against 1 GHz of virtual
/// time): the number of start phases of an exact count. [`calibrate`] checks it.
pub const STEP: u32 = 40;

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

    /// Sleep until SysTick next wraps: the program resumes a fixed number of instructions
    /// after that instant, the same on every call (the fixed point of an exact count). The
    /// SysTick interrupt is on only while it waits; the program must handle it (an empty
    /// `#[exception] fn SysTick`).
    #[inline(never)]
    pub fn anchor(&mut self) {
        self.syst.enable_interrupt();
        cortex_m::asm::wfi();
        self.syst.disable_interrupt();
    }
}

/// Exactly `n` instructions (`n < STEP`) plus a constant: a jump into a run of `STEP`
/// single-instruction `nop`s that skips `STEP - n` of them.
#[inline(never)]
pub fn delay(n: u32) {
    let skip = STEP - n.min(STEP - 1);
    // SAFETY: the jump lands inside the run of `nop`s below (`skip` <= STEP halfwords from its
    // start, the run's end at most) and falls through to the end of the block; only the
    // scratch register is written.
    unsafe {
        core::arch::asm!(
            "adr {t}, 2f",
            "add.w {t}, {t}, {skip}, lsl #1",
            "orr {t}, {t}, #1",
            "bx {t}",
            ".p2align 2",
            "2:",
            ".rept {n}",
            "nop",
            ".endr",
            n = const STEP,
            skip = in(reg) skip,
            t = out(reg) _,
            options(nomem, nostack),
        );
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
