//! Criterion-free timing of the plant and of a whole closed-loop run:
//! `cargo run -p contact-core --release --example plant_timing [runs]`. Prints ns per plant
//! step (one 1 ms period) and per simulated second for the calibrated steel and cardboard
//! rigs under AccelVelocity feedback. Stable instruction counts under load:
//! `valgrind --tool=callgrind --dump-instr=no target/release/examples/plant_timing 1`.

use clap::Parser;
use contact_core::controller::Feedback;
use contact_core::plant::Plant;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::Simulation;
use std::hint::black_box;
use std::time::Instant;

/// Times the plant alone (commands replayed) and whole closed-loop runs.
#[derive(Parser, Debug)]
#[command(name = "plant_timing", version, allow_negative_numbers = true)]
struct Args {
    /// Repetitions of each 1 s run.
    #[arg(default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
}

fn main() {
    let Args { runs } = Args::parse();
    for surface in [Surface::Steel, Surface::Cardboard] {
        let cfg = paper::<f64>(surface, Feedback::AccelVelocity);
        let ticks = (cfg.duration / cfg.dt).round() as u64;
        // Record the closed-loop commands once, then replay them into a bare plant.
        let mut commands = Vec::with_capacity(ticks as usize);
        let mut sim = Simulation::new(&cfg).expect("valid scenario");
        let report = sim.run(|r| commands.push(r.output.command));
        let t0 = Instant::now();
        let mut peak = 0.0f64;
        for _ in 0..runs {
            let mut plant = Plant::new(&cfg.plant, cfg.dt).expect("valid plant");
            for &u in &commands {
                peak = peak.max(black_box(plant.step(u, 0.0)).force);
            }
        }
        let plant_ns = t0.elapsed().as_nanos() as f64 / (f64::from(runs) * commands.len() as f64);
        let t0 = Instant::now();
        for _ in 0..runs {
            let mut sim = Simulation::new(&cfg).expect("valid scenario");
            black_box(sim.run(|_| ()));
        }
        let run_ns = t0.elapsed().as_nanos() as f64 / f64::from(runs);
        println!(
            "{:9} substeps {:2}: plant step {:7.1} ns ({:6.3} ms per simulated s), closed-loop run {:6.3} ms per simulated s; peak {:.4} N (report {:.4} N)",
            surface.name(),
            cfg.plant.substeps,
            plant_ns,
            plant_ns * 1e3 / 1e6,
            run_ns / 1e6 / cfg.duration,
            peak,
            report.peak_force,
        );
    }
}
