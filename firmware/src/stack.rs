//! The stack high-water mark: paint the free stack with a pattern at start, find the lowest
//! overwritten word after the run.

const PAINT: u32 = 0xA5A5_A5A5;
/// Bytes below the current stack pointer left unpainted (the painter's own frame).
const MARGIN: usize = 256;

extern "C" {
    // cortex-m-rt's linker script: end of .bss/.uninit, and the initial stack pointer.
    static __sheap: u32;
    static _stack_start: u32;
}

fn bounds() -> (usize, usize) {
    // Only the addresses of the linker symbols are taken, never their contents.
    (
        core::ptr::addr_of!(__sheap) as usize,
        core::ptr::addr_of!(_stack_start) as usize,
    )
}

/// Paint from the end of static data up to just below the current stack pointer. Call first
/// thing in `main`.
#[inline(never)]
pub fn paint() {
    let (bottom, _) = bounds();
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = (bottom + 3) & !3;
    while p + 4 <= sp.saturating_sub(MARGIN) {
        // SAFETY: [bottom, sp - MARGIN) is RAM between the statics and the live stack; nothing
        // else uses it (no heap).
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// Bytes of stack ever used since [`paint`]: from the initial stack pointer down to the lowest
/// word no longer holding the pattern.
#[inline(never)]
pub fn high_water() -> usize {
    let (bottom, top) = bounds();
    let mut p = (bottom + 3) & !3;
    while p < top {
        // SAFETY: reading painted RAM between the statics and the stack top.
        if unsafe { core::ptr::read_volatile(p as *const u32) } != PAINT {
            break;
        }
        p += 4;
    }
    top - p
}

/// Bytes between the end of static data and the initial stack pointer (the stack's room).
pub fn room() -> usize {
    let (bottom, top) = bounds();
    top - bottom
}
