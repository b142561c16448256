//! How the nine paper runs move with the plant's sub-step count: peak force
//! and contact oscillation frequency at 10, 20 (the rig's) and 80 sub-steps, the last as the
//! reference. `cargo run -p contact-core --release --example substeps_error`.

use clap::Parser;
use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::Simulation;

/// Compares the nine paper runs at 10, 20 and 80 plant sub-steps.
#[derive(Parser, Debug)]
#[command(name = "substeps_error", version)]
struct Args {}

fn main() {
    Args::parse();
    for surface in Surface::ALL {
        for feedback in [
            Feedback::Integral,
            Feedback::Velocity,
            Feedback::AccelVelocity,
        ] {
            let run = |n: u32| {
                let mut cfg = paper::<f64>(surface, feedback);
                cfg.plant.substeps = n;
                let r = Simulation::new(&cfg).expect("valid scenario").run(|_| ());
                (r.peak_force, r.oscillation_hz, r.verdict)
            };
            let (p_ref, f_ref, v_ref) = run(80);
            print!("{:9} {:14}", surface.name(), feedback.name());
            for n in [10, 20] {
                let (p, f, v) = run(n);
                let df = match (f, f_ref) {
                    (Some(a), Some(b)) => format!("{:+.2e}", a / b - 1.0),
                    _ => "-".into(),
                };
                print!(
                    " | {n:2}: peak {:+.2e} freq {df} verdict {}",
                    p / p_ref - 1.0,
                    if v == v_ref { "same" } else { "DIFFERS" }
                );
            }
            println!(" | ref peak {p_ref:.4} N, {f_ref:?} Hz");
        }
    }
}
