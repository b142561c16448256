//! Board support for running contact-core on QEMU's `mps2-an386` (a Cortex-M4F): text output
//! and exit through semihosting, the command line QEMU passes, instruction counting with SysTick
//! (means, and exact counts of single calls), a painted stack, UART0
//! for the wire protocol, the interrupt vectors of the board, the FNV-1a hash of a run's commands, and the limits a user sets at
//! build time.
//!
//! Nothing here formats with `core::fmt` (its float paths would drag panicking code into a
//! binary that must link without any); numbers are printed as decimal or hex integers, and
//! `f32` values as their IEEE-754 bits, which the host decodes.

#![no_std]
#![deny(
    clippy::panic,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing
)]

pub mod args;
pub mod config;
pub mod console;
pub mod count;
pub mod hash;
pub mod stack;
pub mod uart;
pub mod vectors;

/// End the program: QEMU exits with status 0 (`ok`) or 1.
pub fn exit(ok: bool) -> ! {
    use cortex_m_semihosting::debug;
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Not reached under QEMU; on a board without a debugger, park.
    loop {
        cortex_m::asm::wfi();
    }
}
