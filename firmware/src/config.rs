//! What a user sets when building the hardware-in-the-loop firmware: environment variables read
//! at compile time (`CONTACT_LOST_PERIODS=3 cargo build --release --bin hil`), so a rig's limits are
//! part of the binary it flashes and the firmware reports them in its final line.

/// Control periods without a sensor frame the controller could act on after which the
/// firmware commands zero torque (STOP). Counted in the device's periods, from what arrives:
/// each frame not acted on is one, and a gap in sequence numbers counts the frames that never
/// came. `CONTACT_LOST_PERIODS`, default 5.
pub const LOST_PERIODS: u32 = periods(option_env!("CONTACT_LOST_PERIODS"), 5);

/// Periods of the firmware's own clock (SysTick) without a frame acted on after which it
/// commands zero torque: the watchdog for a line that has gone quiet, where no frame arrives
/// to be counted. `CONTACT_SILENT_PERIODS`, default 500. Generous because under QEMU this
/// clock is the host's, and the far end is an emulator on a time-shared machine that can stall
/// for a hundred periods; on a rig with a real-time device it can be close to
/// [`LOST_PERIODS`].
pub const SILENT_PERIODS: u32 = periods(option_env!("CONTACT_SILENT_PERIODS"), 500);

/// A positive decimal number of periods, or `default` when unset. Evaluated at compile time: a
/// malformed value fails the build.
#[allow(clippy::panic, clippy::indexing_slicing)]
const fn periods(value: Option<&str>, default: u32) -> u32 {
    let Some(s) = value else {
        return default;
    };
    let b = s.as_bytes();
    let mut n: u32 = 0;
    let mut i = 0;
    if b.is_empty() {
        panic!("a number of periods must not be empty");
    }
    while i < b.len() {
        let d = b[i];
        if d < b'0' || d > b'9' || n > 100_000_000 {
            panic!("a number of periods is a decimal integer below 10^9");
        }
        n = n * 10 + (d - b'0') as u32;
        i += 1;
    }
    if n == 0 {
        panic!("a number of periods must be at least 1");
    }
    n
}
