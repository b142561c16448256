//! Acceptance of the plant: a free link hitting a linear spring (command 0, no friction,
//! `b_e = 0`, unilateral) makes a half-sine impulse with peak force `v sqrt(k m)`, duration
//! `pi / omega` (`m = J / l^2`, `omega = sqrt(k / m)`) and rebound speed equal to the impact
//! speed, within 0.5 %, for k from 1e3 to 1e7 N/m at the 1 ms period with the default 20
//! sub-steps.

use contact_core::plant::{Environment, Plant, PlantConfig};

const DT: f64 = 1e-3;
const SUBSTEPS: u32 = 20;

struct Impact {
    peak: f64,
    duration: f64,
    rebound_speed: f64,
}

fn impact(k: f64) -> (Impact, f64, f64) {
    let config = PlantConfig {
        environment: Environment::kelvin_voigt(k, 0.0),
        substeps: SUBSTEPS,
        gap: 1e-3,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(&config, DT).expect("valid plant");
    let (mut peak, mut duration) = (0.0f64, 0.0);
    let mut left = false;
    for _ in 0..2_000 {
        plant.step(0.0, 0.0);
        let s = plant.state();
        peak = peak.max(s.peak_f_e);
        duration += s.contact_time;
        if duration > 0.0 && !s.in_contact && s.contact_time == 0.0 {
            left = true;
            break;
        }
    }
    assert!(left, "k = {k}: the link never left the surface");
    let l = config.link.length;
    let m = config.link.inertia / (l * l);
    let rebound_speed = -plant.state().xdot;
    (
        Impact {
            peak,
            duration,
            rebound_speed,
        },
        m,
        config.approach_speed,
    )
}

#[test]
fn linear_spring_impact_is_a_half_sine() {
    // Five log-spaced stiffnesses, 1e3 .. 1e7 N/m.
    for k in [1e3, 1e4, 1e5, 1e6, 1e7] {
        let (got, m, v) = impact(k);
        let peak = v * (k * m).sqrt();
        let duration = core::f64::consts::PI / (k / m).sqrt();
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(
            rel(got.peak, peak) < 5e-3,
            "k = {k}: peak {} vs {peak}",
            got.peak
        );
        assert!(
            rel(got.duration, duration) < 5e-3,
            "k = {k}: duration {} vs {duration}",
            got.duration
        );
        assert!(
            rel(got.rebound_speed, v) < 5e-3,
            "k = {k}: rebound {} vs impact {v}",
            got.rebound_speed
        );
        std::println!(
            "k = {k:e}: peak err {:.2e}, duration err {:.2e}, rebound err {:.2e}",
            rel(got.peak, peak),
            rel(got.duration, duration),
            rel(got.rebound_speed, v)
        );
    }
}
