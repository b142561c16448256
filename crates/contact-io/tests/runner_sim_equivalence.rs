//! A run through the traits and the runner over `SimRig` equals
//! `contact_core::sim::Simulation` bit for bit, for the nine paper scenarios.

mod common;

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::{SimConfig, Simulation};
use contact_io::{run_simulation, RunEnd};

fn equal_to_simulation(cfg: &SimConfig<f64>, what: &str) {
    let mut sim = Simulation::new(cfg).unwrap();
    let mut expected = Vec::new();
    let report = sim.run(|r| expected.push(*r));
    let out = run_simulation(cfg, None).unwrap();
    assert_eq!(out.summary.end, RunEnd::Completed, "{what}");
    assert_eq!(out.summary.ticks, cfg.ticks(), "{what}");
    assert_eq!(out.trace.len(), expected.len(), "{what}: tick count");
    for (a, b) in out.trace.iter().zip(&expected) {
        common::assert_bits_eq(a, b, what);
    }
    // The runner's metrics see the same samples, energy included.
    assert_eq!(out.report, report, "{what}: metrics report");
    let events: Vec<_> = expected.iter().filter_map(|r| r.output.event).collect();
    assert_eq!(out.events, events, "{what}: events");
}

#[test]
fn nine_paper_scenarios_equal_the_simulation_bit_for_bit() {
    let mut transitions = 0;
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let cfg = paper::<f64>(surface, feedback);
            let what = format!("{} / {}", surface.name(), feedback.name());
            equal_to_simulation(&cfg, &what);
            transitions += run_simulation(&cfg, None).unwrap().events.len();
        }
    }
    // The comparison covered mode switches, not only free motion.
    assert!(
        transitions >= 9,
        "only {transitions} mode events in nine runs"
    );
}

#[test]
fn pulse_and_disturbance_scenarios_equal_the_simulation() {
    let mut cfg = pulse::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
    cfg.disturbance = Some(contact_core::sim::Pulse {
        start: 0.3,
        duration: 0.02,
        amplitude: 0.05,
    });
    equal_to_simulation(&cfg, "pulse + disturbance");
    let out = run_simulation(&cfg, None).unwrap();
    assert!(out.trace.iter().any(|r| r.disturbance != 0.0));
}
