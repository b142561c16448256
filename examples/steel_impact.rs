//! A steel impact under the paper's three feedback configurations (Figs. 4(c), 5(c), 7(c)).
//!
//! `cargo run --release --example steel_impact`
use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::Simulation;

fn main() {
    println!("steel plate, f_d = 2.9 N, approach 0.195 m/s, 1 kHz, eq. (24) laws");
    println!(
        "{:<16} {:>12} {:>12}",
        "feedback", "peak f_f [N]", "final f_f [N]"
    );
    for feedback in Feedback::ALL {
        let config = paper::<f64>(Surface::Steel, feedback);
        let mut sim = Simulation::new(&config).expect("the paper's configuration is valid");
        let mut last = 0.0;
        let report = sim.run(|r| last = r.measurement.force);
        println!(
            "{:<16} {:>12.3} {:>12.3}",
            feedback.name(),
            report.peak_force,
            last
        );
    }
}
