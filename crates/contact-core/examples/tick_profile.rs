//! Instruction-count driver for `Controller::update`: replays the 256-tick
//! free and contact windows of the `controller` bench (closed-loop paper steel run, 6 cm gap)
//! `n` times and prints a hash of every output, then a hash of all the paper runs (f64 and
//! f32, every surface and feedback), so a change can be checked to be bit-identical.
//! `cargo build --workspace --exclude contact-py --release --examples` (the test command's
//! build), then
//! `valgrind --tool=callgrind --toggle-collect='*replay*' target/release/examples/tick_profile
//! 100000 accel_velocity/contact` and divide the inclusive `Controller::update` cost by 100 000.
use clap::builder::PossibleValuesParser;
use clap::Parser;
use contact_core::controller::Measurement;
use contact_core::controller::{Controller, Feedback, Mode, Output};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{Simulation, TickRecord};
use std::hint::black_box;

/// A recorded window: the controller before it and its inputs.
struct W<T> {
    start: Controller<T>,
    inputs: Vec<(Measurement<T>, T)>,
}

/// The window of `feedback` in free motion or in contact (as the bench picks it).
fn window(feedback: Feedback, contact: bool) -> W<f64> {
    let mut config = paper::<f64>(Surface::Steel, feedback);
    config.plant.gap = 0.06;
    config.duration = 1.5;
    let mut sim = Simulation::new(&config).unwrap();
    let mut trace: Vec<TickRecord<f64>> = Vec::new();
    sim.run(|r| trace.push(*r));
    let first = if contact {
        let s = (0..trace.len()).find(|&k| trace[k].output.mode == Mode::PostContact);
        let c = (0..trace.len()).find(|&k| trace[k].output.mode.in_contact());
        s.or(c).unwrap() + 50
    } else {
        0
    };
    let mut sim = Simulation::new(&config).unwrap();
    for _ in 0..first {
        sim.step();
    }
    W {
        start: sim.controller().clone(),
        inputs: trace[first..first + 256]
            .iter()
            .map(|r| (r.measurement, r.force_desired))
            .collect(),
    }
}

/// The measured loop: `n` ticks, restoring the start state at each wrap.
#[inline(never)]
fn replay(w: &W<f64>, c: &mut Controller<f64>, n: usize) -> u64 {
    let mut h = 0u64;
    for k in 0..n {
        let i = k % 256;
        if i == 0 {
            c.clone_from(&w.start);
        }
        let (m, f) = &w.inputs[i];
        let o: Output<f64> = c.update(black_box(m), black_box(*f));
        h = (h ^ o.command.to_bits()).wrapping_mul(0x100000001b3)
            ^ o.terms.u_f.to_bits().rotate_left(1)
            ^ o.terms.u_p.to_bits().rotate_left(2)
            ^ o.terms.theta_ref.to_bits().rotate_left(3)
            ^ o.terms.u_a.to_bits().rotate_left(4)
            ^ o.terms.u_v.to_bits().rotate_left(5)
            ^ o.terms.unsaturated.to_bits().rotate_left(6)
            ^ (o.terms.saturated as u64)
            ^ ((o.mode.code() as u64) << 8)
            ^ ((o.event.is_some() as u64) << 11);
        black_box(&o);
    }
    h
}

/// Replays recorded controller inputs through `Controller::update` for instruction counting.
#[derive(Parser, Debug)]
#[command(name = "tick_profile", version, allow_negative_numbers = true)]
struct Args {
    /// Ticks to replay per window (at least 1).
    #[arg(default_value_t = 100_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    n: u64,
    /// Only this window, `<feedback>/<free|contact>` (for example `accel_velocity/contact`).
    #[arg(value_parser = PossibleValuesParser::new(WINDOWS))]
    which: Option<String>,
}

/// The six windows, `<feedback>/<free|contact>`, in the order they run.
const WINDOWS: [&str; 6] = [
    "integral/free",
    "integral/contact",
    "velocity/free",
    "velocity/contact",
    "accel_velocity/free",
    "accel_velocity/contact",
];

fn main() {
    let Args { n, which } = Args::parse();
    let n = usize::try_from(n).unwrap_or(usize::MAX);
    for fb in Feedback::ALL {
        for contact in [false, true] {
            let name = format!("{}/{}", fb.name(), if contact { "contact" } else { "free" });
            if let Some(w) = &which {
                if *w != name {
                    continue;
                }
            }
            let w = window(fb, contact);
            let mut c = w.start.clone();
            println!("{name} {:016x}", replay(&w, &mut c, n));
        }
    }
    // Full-run bit check: every output of every paper run, every surface.
    let mut h = 0u64;
    for fb in Feedback::ALL {
        for s in [Surface::Steel, Surface::Cardboard, Surface::Sponge] {
            let cfg = paper::<f64>(s, fb);
            let mut sim = Simulation::new(&cfg).unwrap();
            sim.run(|r| {
                let o = r.output;
                h = h.wrapping_mul(0x100000001b3)
                    ^ o.command.to_bits()
                    ^ o.terms.u_f.to_bits()
                    ^ o.terms.u_p.to_bits().rotate_left(1)
                    ^ o.terms.u_a.to_bits().rotate_left(2)
                    ^ o.terms.u_v.to_bits().rotate_left(3)
                    ^ o.terms.theta_ref.to_bits().rotate_left(4)
                    ^ (o.mode.code() as u64)
                    ^ (o.event.is_some() as u64) << 9;
            });
            let cfg = paper::<f32>(s, fb);
            let mut sim = Simulation::new(&cfg).unwrap();
            sim.run(|r| {
                let o = r.output;
                h = h.wrapping_mul(0x100000001b3)
                    ^ (o.command.to_bits() as u64)
                    ^ (o.terms.u_f.to_bits() as u64)
                    ^ (o.terms.u_p.to_bits() as u64).rotate_left(33)
                    ^ (o.terms.theta_ref.to_bits() as u64).rotate_left(17);
            });
        }
    }
    println!("full {h:016x}");
}
