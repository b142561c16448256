//! The hardware-in-the-loop firmware: only `Controller<f32>` runs here; the rig (plant,
//! sensors, motor) is behind UART0, served by the host's device emulator in lockstep.
//!
//! 1. Wait for a first byte from the host (a lone `0x00`, an empty frame every decoder
//!    ignores), so nothing is sent before the host has opened the line.
//! 2. Send `Connect`, wait for `Hello`, then answer every sensor frame with the command of
//!    one `Controller::update` (the frame's `f64` readings rounded to `f32`, the command
//!    widened back to `f64`).
//! 3. Bad frames are counted by kind (framing, which includes a frame cut short; CRC;
//!    sequence: a repeated, stale or skipped number; non-finite values) and never acted on:
//!    no controller update, no command answers them. A frame that could not be decoded stands
//!    for the number expected (`SequenceCheck::skip`). When `config::LOST_PERIODS` device
//!    periods in a row bring no frame to act on, or the firmware's own clock counts
//!    `config::SILENT_PERIODS` periods without one (the line went quiet), the firmware
//!    commands zero torque with STOP and ends.
//! 4. After `TICKS` periods it sends STOP (zero torque). Either way it repeats STOP until the
//!    device acknowledges it (a sensor frame with `STOPPED`), then prints its counters, its
//!    limits and how it ended (semihosting) and the stack high-water mark, and ends.

#![no_std]
#![no_main]

use contact_core::calibration::{self, DT, F_D};
use contact_core::controller::{Controller, ControllerConfig, Measurement};
use contact_firmware::config::{LOST_PERIODS, SILENT_PERIODS};
use contact_firmware::console::Console;
use contact_firmware::hash::Fnv1a;
use contact_firmware::uart::Uart0;
use contact_firmware::{exit, stack};
use contact_wire::{
    flags, status, CommandFrame, ControllerMsg, Decoder, ErrorClass, FrameBuf, RigMsg,
    SequenceCheck, MAX_FRAME, VERSION,
};
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};

/// Control periods elapsed (SysTick interrupts, one per period).
static PERIODS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    PERIODS.fetch_add(1, Ordering::Relaxed);
}

/// Every other interrupt: the UART's receive interrupt, which only wakes the core.
#[exception]
unsafe fn DefaultHandler(_irqn: i16) {
    Uart0::clear_interrupt();
}

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(false)
}
#[cfg(feature = "panic-never")]
use panic_never as _;

/// Control periods of the run (0.5 s at 1 kHz).
const TICKS: u32 = 500;
/// Periods to wait for the device to acknowledge STOP, and between two STOPs.
const STOP_PERIODS: u32 = 2000;
const STOP_RETRY: u32 = 20;
/// SysTick steps per second without `-icount` (QEMU clocks SysTick at 25 MHz on this board).
const SYSTICK_HZ: u32 = 25_000_000;

/// What the firmware counted.
#[derive(Default)]
struct Counters {
    framing: u64,
    checksum: u64,
    sequence: u64,
    non_finite: u64,
    restarts: u64,
    commands: u64,
    /// The longest run of device periods without a frame acted on.
    lost_max: u32,
}

/// How the control loop ended, in the words of the host runner's `RunEnd` where they mean the
/// same.
#[derive(Clone, Copy)]
enum RunEnd {
    /// `TICKS` periods done.
    Completed,
    /// `LOST_PERIODS` device periods without a frame to act on.
    Lost,
    /// `SILENT_PERIODS` of the firmware's own periods without one.
    Silent,
}

impl RunEnd {
    fn name(self) -> &'static str {
        match self {
            RunEnd::Completed => "completed",
            RunEnd::Lost => "lost",
            RunEnd::Silent => "silent",
        }
    }
}

/// Device periods since the last frame acted on, from what arrives.
struct Lost {
    /// Sequence number of the last frame acted on (`u32::MAX`, one before 0, after a hello).
    last: u32,
    /// Frames not acted on since.
    frames: u32,
    /// Periods lost so far: at least `frames`, more when a number shows frames that never came.
    periods: u32,
}

impl Lost {
    const fn new() -> Self {
        Self {
            last: u32::MAX,
            frames: 0,
            periods: 0,
        }
    }

    /// A frame not acted on (`seq` if it could be decoded); the periods lost so far.
    fn not_acted(&mut self, seq: Option<u32>) -> u32 {
        self.frames = self.frames.saturating_add(1);
        self.periods = self.periods.max(self.frames);
        if let Some(seq) = seq {
            // Frame `last + k` is the k-th period after the last frame acted on; a number
            // behind it (stale, repeated) says nothing about periods.
            let ahead = seq.wrapping_sub(self.last);
            if ahead < 1 << 31 {
                self.periods = self.periods.max(ahead);
            }
        }
        self.periods
    }

    /// A frame acted on.
    fn acted(&mut self, seq: u32) {
        *self = Self::new();
        self.last = seq;
    }
}

#[entry]
fn main() -> ! {
    stack::paint();
    let mut out = Console::new();
    let Some(p) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let mut uart = Uart0::new();

    // The robust preset for the calibrated rig (the steel run of the host's
    // `scenario::robust` without its plant, which is the device's).
    let config = ControllerConfig::robust(F_D);
    let kinematics = calibration::kinematics::<f32>();
    let Ok(mut controller) = Controller::<f32>::new(&config, &kinematics, DT) else {
        out.str("hil error=controller_config\n");
        exit(false)
    };
    let f_d = F_D as f32;
    // SysTick interrupts once per control period (host time: QEMU runs without -icount here).
    let mut syst = p.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(((DT * f64::from(SYSTICK_HZ)) as u32).clamp(2, 0x00FF_FFFF) - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    uart.enable_rx_interrupt();

    // 1. The host is there once it sends something.
    while uart.try_recv().is_none() {
        cortex_m::asm::wfi();
    }
    send(&mut uart, &ControllerMsg::Connect { version: VERSION });

    let mut decoder = Decoder::<RigMsg>::new();
    let mut seq = SequenceCheck::new();
    let mut n = Counters::default();
    let mut hash = Fnv1a::default();
    let mut connected = false;
    let mut ticks = 0u32;
    let mut lost = Lost::new();
    // The period count at the last frame acted on (or the hello).
    let mut heard = PERIODS.load(Ordering::Relaxed);
    let end = loop {
        if PERIODS.load(Ordering::Relaxed).wrapping_sub(heard) >= SILENT_PERIODS {
            break RunEnd::Silent;
        }
        let Some(byte) = uart.try_recv() else {
            // Sleep until the next byte or period. A byte that lands between the check and
            // the `wfi` is picked up at the next period's interrupt at the latest.
            cortex_m::asm::wfi();
            continue;
        };
        let Some(frame) = decoder.feed(byte) else {
            continue;
        };
        // The frame's number when it is one the controller will not act on.
        let rejected = match frame {
            Err(e) => {
                match e.class() {
                    ErrorClass::Checksum => n.checksum += 1,
                    _ => n.framing += 1,
                }
                if connected {
                    seq.skip();
                }
                None
            }
            Ok(RigMsg::Hello(h)) => {
                if connected {
                    n.restarts += 1;
                }
                connected = h.version == VERSION;
                seq = SequenceCheck::expecting(0);
                lost = Lost::new();
                controller.reset();
                heard = PERIODS.load(Ordering::Relaxed);
                continue;
            }
            Ok(RigMsg::Sensor(s)) if connected => {
                if seq.check(s.seq).is_err() {
                    n.sequence += 1;
                    Some(s.seq)
                } else if s.non_finite_field().is_some() {
                    n.non_finite += 1;
                    Some(s.seq)
                } else {
                    if ticks == TICKS {
                        break RunEnd::Completed;
                    }
                    lost.acted(s.seq);
                    heard = PERIODS.load(Ordering::Relaxed);
                    let m = Measurement {
                        position: s.position as f32,
                        velocity: s.velocity as f32,
                        acceleration: s.acceleration as f32,
                        force: s.force as f32,
                    };
                    let command = controller.update(&m, f_d).command;
                    hash.command(command);
                    send(
                        &mut uart,
                        &ControllerMsg::Command(CommandFrame {
                            seq: s.seq,
                            command: f64::from(command),
                            flags: 0,
                        }),
                    );
                    n.commands += 1;
                    ticks += 1;
                    continue;
                }
            }
            Ok(RigMsg::Sensor(_)) => {
                // Before the hello: not this session's stream.
                n.sequence += 1;
                continue;
            }
        };
        if connected {
            let periods = lost.not_acted(rejected);
            n.lost_max = n.lost_max.max(periods);
            if periods >= LOST_PERIODS {
                break RunEnd::Lost;
            }
        }
    };
    let last_seq = lost.last;
    // Zero torque, held: STOP answering the last good frame, repeated every STOP_RETRY
    // periods until the device acknowledges it (a sensor frame with STOPPED) or
    // STOP_PERIODS pass.
    let stop = ControllerMsg::Command(CommandFrame {
        seq: last_seq,
        command: 0.0,
        flags: flags::STOP,
    });
    let start = PERIODS.load(Ordering::Relaxed);
    let mut sent_at = start;
    let mut stop_attempts = 1u64;
    let mut stop_acked = false;
    send(&mut uart, &stop);
    loop {
        let now = PERIODS.load(Ordering::Relaxed);
        if now.wrapping_sub(start) >= STOP_PERIODS {
            break;
        }
        if now.wrapping_sub(sent_at) >= STOP_RETRY {
            send(&mut uart, &stop);
            sent_at = now;
            stop_attempts += 1;
        }
        let Some(byte) = uart.try_recv() else {
            cortex_m::asm::wfi();
            continue;
        };
        if let Some(Ok(RigMsg::Sensor(s))) = decoder.feed(byte) {
            if s.status & status::STOPPED != 0 {
                stop_acked = true;
                break;
            }
        }
    }
    out.str("hil")
        .kv("ticks", u64::from(ticks))
        .kv("commands", n.commands)
        .kv("framing", n.framing)
        .kv("checksum", n.checksum)
        .kv("sequence", n.sequence)
        .kv("non_finite", n.non_finite)
        .kv("restarts", n.restarts)
        .str(" end=")
        .str(end.name())
        .kv("lost_max", u64::from(n.lost_max))
        .kv("lost_limit", u64::from(LOST_PERIODS))
        .kv("silent_limit", u64::from(SILENT_PERIODS))
        .kv("stop_attempts", stop_attempts)
        .kv("stop_acked", u64::from(stop_acked))
        .str(" hash=")
        .hex(hash.0, 16)
        .kv("stack", stack::high_water() as u64)
        .str("\n");
    exit(true)
}

fn send(uart: &mut Uart0, msg: &ControllerMsg) {
    let mut buf: FrameBuf = [0; MAX_FRAME];
    if let Ok(bytes) = contact_wire::encode(msg, &mut buf) {
        uart.send(bytes);
    }
}
