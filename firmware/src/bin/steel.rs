//! The self-contained run on the target: controller and plant both on the Cortex-M4F.
//!
//! The steel impact under `accel_velocity` feedback, `f32`, 0.5 s through
//! `contact_core::sim::Simulation`: prints the metrics and the FNV-1a hash of every tick's
//! command bits (the host runs the same scenario and must get the same hash), then the painted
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
    let ok = self_contained(&mut out);
    out.str("stack")
        .kv("high_water", stack::high_water() as u64)
        .kv("room", stack::room() as u64)
        .str("\n");
    out.str("done\n");
    exit(ok)
}

fn config() -> SimConfig<f32> {
    let mut c = scenario::paper::<f32>(Surface::Steel, Feedback::AccelVelocity);
    c.duration = DURATION;
    c
}

/// `Simulation<f32>` as the host runs it; prints the hash and the metrics.
#[inline(never)]
fn self_contained(out: &mut Console) -> bool {
    let Ok(mut sim) = Simulation::new(&config()) else {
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
    out.str("run surface=steel feedback=accel_velocity")
        .kv("ticks", ticks)
        .str(" hash=")
        .hex(hash.0, 16)
        .str("\n");
    out.str("metrics")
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
