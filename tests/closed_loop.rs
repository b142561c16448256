//! Closed-loop behaviour of `Simulation` a user relies on: bumpless mode switches, events,
//! validation of the run, f32 against f64.

use contact_core::controller::{Cause, Feedback, Mode};
use contact_core::metrics::{Metrics, MetricsConfig};
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::{Pulse, Simulation};
use contact_core::Error;

#[test]
fn every_mode_switch_is_bumpless_in_closed_loop() {
    let mut switches = 0;
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let mut sim = Simulation::new(&paper::<f64>(surface, feedback)).unwrap();
            let mut prev: Option<f64> = None;
            let mut max_step: f64 = 0.0;
            sim.run(|r| {
                if let (Some(p), Some(_)) = (prev, r.output.event) {
                    switches += 1;
                    // The command at the switch equals the command before it.
                    assert!(
                        (r.output.command - p).abs() <= 1e-9 * p.abs().max(1.0),
                        "{surface:?} {feedback:?} tick {}: {p} -> {}",
                        r.tick,
                        r.output.command
                    );
                }
                if let Some(p) = prev {
                    max_step = max_step.max((r.output.command - p).abs());
                }
                prev = Some(r.output.command);
            });
            assert!(max_step > 0.0);
        }
    }
    assert!(
        switches >= 18,
        "each run switches at least twice (contact, settled): {switches}"
    );
}

#[test]
fn events_follow_the_mode_machine() {
    let mut sim =
        Simulation::new(&paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity)).unwrap();
    let mut events = Vec::new();
    let mut modes = Vec::new();
    sim.run(|r| {
        events.extend(r.output.event);
        modes.push(r.output.mode);
    });
    assert_eq!(events[0].cause, Cause::Contact);
    assert_eq!(
        (events[0].from, events[0].to),
        (Mode::Free, Mode::Transition)
    );
    assert_eq!(events.last().unwrap().to, Mode::PostContact);
    for e in &events {
        assert_eq!(
            modes[e.tick as usize], e.to,
            "event reported on the tick it happened"
        );
        assert_eq!(modes[e.tick as usize - 1], e.from);
    }
    // Contact is declared on the first tick the sensed force reaches epsilon.
    let eps = paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity)
        .controller
        .mode
        .epsilon;
    let mut sim =
        Simulation::new(&paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity)).unwrap();
    let first = std::iter::from_fn(|| sim.step())
        .find(|r| r.measurement.force >= eps)
        .unwrap();
    assert_eq!(first.tick, events[0].tick);
}

#[test]
fn bounces_are_reported_as_contact_loss_and_reacquisition() {
    let mut sim = Simulation::new(&paper::<f64>(Surface::Steel, Feedback::Velocity)).unwrap();
    let mut losses = 0;
    let report = sim.run(|r| {
        losses += r
            .output
            .event
            .is_some_and(|e| e.cause == Cause::ContactLost) as u32
    });
    assert!(report.bounces > 0 && losses > 0, "{report:?}");
}

#[test]
fn run_validation_names_the_field() {
    let base = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    let mut c = base;
    c.dt = 0.0;
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::NotPositive { param: "dt" }
    );
    let mut c = base;
    c.duration = f64::NAN;
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::NonFinite { param: "duration" }
    );
    // One rule for f_d, the same as the metrics': positive, and readable by the force sensor.
    for f_d in [-1.0, 0.0] {
        let mut c = base;
        c.force.f_d = f_d;
        assert_eq!(
            Simulation::new(&c).unwrap_err(),
            Error::NotPositive { param: "f_d" }
        );
        assert_eq!(
            Metrics::new(MetricsConfig::new(f_d, c.dt)).unwrap_err(),
            Error::NotPositive { param: "f_d" }
        );
    }
    let mut c = base;
    c.force.f_d = 1e300;
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::OutOfRange { param: "f_d" }
    );
    let mut c = base;
    c.force.pulse = Some(Pulse {
        start: 0.5,
        duration: 0.05,
        amplitude: 2e6,
    });
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::OutOfRange {
            param: "pulse.amplitude"
        }
    );
    let mut c = base;
    c.force.pulse = Some(Pulse {
        start: 0.5,
        duration: -0.05,
        amplitude: 1.0,
    });
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::Negative {
            param: "pulse.duration"
        }
    );
    let mut c = base;
    c.disturbance = Some(Pulse {
        start: 0.5,
        duration: 0.05,
        amplitude: f64::INFINITY,
    });
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::NonFinite {
            param: "disturbance.amplitude"
        }
    );
    let mut c = base;
    c.plant.environment = contact_core::plant::Environment::kelvin_voigt(-1.0, 0.0);
    assert!(Simulation::new(&c).is_err());
    let mut c = base;
    c.controller.command_min = 5.0;
    c.controller.command_max = -5.0;
    assert_eq!(
        Simulation::new(&c).unwrap_err(),
        Error::Unordered {
            param: "command_limits"
        }
    );
}

#[test]
fn f32_simulation_tracks_f64() {
    for surface in Surface::ALL {
        let (a, b) = (
            paper::<f64>(surface, Feedback::AccelVelocity),
            paper::<f32>(surface, Feedback::AccelVelocity),
        );
        let ra = Simulation::new(&a).unwrap().run(|_| {});
        let rb = Simulation::new(&b).unwrap().run(|_| {});
        assert_eq!(ra.verdict, rb.verdict, "{surface:?}");
        assert_eq!(ra.bounces, rb.bounces, "{surface:?}");
        assert!(
            (ra.peak_force - rb.peak_force as f64).abs() < 0.02 * ra.peak_force,
            "{surface:?}"
        );
    }
}

#[test]
fn desired_force_pulse_and_torque_disturbance_reach_the_plant() {
    let c = pulse::<f64>(Surface::Steel, Feedback::Velocity);
    let p = c.force.pulse.unwrap();
    let mut seen = false;
    Simulation::new(&c)
        .unwrap()
        .run(|r| seen |= r.t >= p.start && r.force_desired == c.force.f_d + p.amplitude);
    assert!(seen);
    let mut d = paper::<f64>(Surface::Steel, Feedback::Velocity);
    d.disturbance = Some(Pulse {
        start: 0.5,
        duration: 0.05,
        amplitude: 0.05,
    });
    let (mut dev_d, mut dev_0) = (0.0f64, 0.0f64);
    Simulation::new(&d).unwrap().run(|r| {
        if r.t > 0.5 && r.t < 0.7 {
            dev_d = dev_d.max((r.measurement.force - 2.9).abs())
        }
    });
    Simulation::new(&paper::<f64>(Surface::Steel, Feedback::Velocity))
        .unwrap()
        .run(|r| {
            if r.t > 0.5 && r.t < 0.7 {
                dev_0 = dev_0.max((r.measurement.force - 2.9).abs())
            }
        });
    assert!(
        dev_d > 10.0 * dev_0.max(1e-3),
        "torque disturbance shows in f_f: {dev_d} vs {dev_0}"
    );
}

#[test]
fn a_saturated_actuator_does_not_wind_up_the_force_law() {
    let mut c = paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
    c.controller.command_min = -0.5;
    c.controller.command_max = 0.5;
    let mut sat = 0;
    let r = Simulation::new(&c).unwrap().run(|r| {
        sat += r.output.terms.saturated as u32;
        assert!(r.output.command.abs() <= 0.5);
    });
    assert!(sat > 0, "the limit is active in this test");
    assert_ne!(
        r.verdict,
        contact_core::metrics::Verdict::Diverging,
        "{r:?}"
    );
}
