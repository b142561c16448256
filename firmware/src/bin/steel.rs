//! The self-contained run on the target: controller and plant both on the Cortex-M4F.
//!
//! The steel impact, `f32`, 0.5 s through `contact_core::sim::Simulation`, under two laws one
//! after the other: the paper's `accel_velocity` feedback and the robust preset
//! (`scenario::robust`, with its impact phase and loop-gain estimate). For each it prints the
//! metrics and the FNV-1a hash of every tick's command bits (the host runs the same scenarios
//! and must get the same hashes), then the painted
//! stack's high-water mark. The instruction counts are `bench`'s job: this program is built for
//! size (the `release-size` profile), `bench` for speed.
//!
//! Every line of output is `key=value` pairs; `f32`s are printed as their bits.

#![no_std]
#![no_main]

use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_core::sim::{SimConfig, Simulation};
use contact_firmware::console::Console;
use contact_firmware::hash::Fnv1a;
use contact_firmware::{exit, stack};
use cortex_m_rt::entry;

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    exit(false)
}
#[cfg(feature = "panic-never")]
use panic_never as _;

/// Length of the run, s.
const DURATION: f64 = 0.5;

#[entry]
fn main() -> ! {
    stack::paint();
    let mut out = Console::new();
    // One configuration at a time, so the stack holds one simulation.
    let mut ok = true;
    for law in LAWS {
        ok &= self_contained(&mut out, law);
    }
    out.str("stack")
        .kv("high_water", stack::high_water() as u64)
        .kv("room", stack::room() as u64)
        .str("\n");
    out.str("done\n");
    exit(ok)
}

/// The laws of the runs, by the name each run's lines carry.
const LAWS: [&str; 2] = ["accel_velocity", "robust"];

/// The steel scenario of `law` (one of [`LAWS`]), shortened to [`DURATION`].
fn config(law: &str) -> SimConfig<f32> {
    let mut c = if law == "robust" {
        scenario::robust::<f32>(Surface::Steel)
    } else {
        scenario::paper::<f32>(Surface::Steel, Feedback::AccelVelocity)
    };
    c.duration = DURATION;
    c
}

/// `Simulation<f32>` of `law` as the host runs it; prints the hash and the metrics.
#[inline(never)]
fn self_contained(out: &mut Console, law: &str) -> bool {
    let Ok(mut sim) = Simulation::new(&config(law)) else {
        out.str("error simulation refused the configuration\n");
        return false;
    };
    let mut hash = Fnv1a::default();
    let mut ticks = 0u64;
    while let Some(r) = sim.step() {
        hash.command(r.output.command);
        ticks += 1;
    }
    let report = sim.report();
    out.str("run surface=steel feedback=")
        .str(law)
        .kv("ticks", ticks)
        .str(" hash=")
        .hex(hash.0, 16)
        .str("\n");
    out.str("metrics feedback=")
        .str(law)
        .f32_bits("peak_force", report.peak_force)
        .kv("bounces", u64::from(report.bounces))
        .f32_bits("time_out_of_contact", report.time_out_of_contact)
        .f32_bits("overshoot", report.overshoot)
        .f32_bits("first_contact", report.first_contact.unwrap_or(f32::NAN))
        .f32_bits("settling_time", report.settling_time.unwrap_or(f32::NAN))
        .f32_bits(
            "steady_state_error",
            report.steady_state_error.unwrap_or(f32::NAN),
        )
        .str(" verdict=")
        .str(report.verdict.name())
        .str("\n");
    true
}
