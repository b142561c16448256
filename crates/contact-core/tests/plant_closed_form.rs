//! Acceptance of the plant: a free link hitting a linear spring (command 0, no friction,
//! `b_e = 0`, unilateral) makes a half-sine impulse with peak force `v sqrt(k m)`, duration
//! `pi / omega` (`m = J / l^2`, `omega = sqrt(k / m)`) and rebound speed equal to the impact
//! speed. What the plant's documentation claims, at the 1 ms period: with the default 20
//! sub-steps within 2e-5 relative for k from 1e3 to 1e7 N/m and within 0.3 % at 1e8 N/m; 6
//! sub-steps are the fewest that keep 1e7 N/m within 0.5 %.

use contact_core::plant::{Environment, Plant, PlantConfig};

const DT: f64 = 1e-3;

struct Impact {
    peak: f64,
    duration: f64,
    rebound_speed: f64,
}

fn impact(k: f64, substeps: u32) -> (Impact, f64, f64) {
    let config = PlantConfig {
        environment: Environment::kelvin_voigt(k, 0.0),
        substeps,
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

/// The worst relative error of peak, duration and rebound speed.
fn worst_error(k: f64, substeps: u32) -> f64 {
    let (got, m, v) = impact(k, substeps);
    let peak = v * (k * m).sqrt();
    let duration = core::f64::consts::PI / (k / m).sqrt();
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let errs = [
        rel(got.peak, peak),
        rel(got.duration, duration),
        rel(got.rebound_speed, v),
    ];
    std::println!(
        "k = {k:e}, {substeps} sub-steps: peak err {:.2e}, duration err {:.2e}, rebound err {:.2e}",
        errs[0],
        errs[1],
        errs[2]
    );
    errs.into_iter().fold(0.0, f64::max)
}

#[test]
fn linear_spring_impact_is_a_half_sine() {
    // Nine log-spaced stiffnesses, 1e3 .. 1e7 N/m.
    for i in 0..9 {
        let k = 10f64.powf(3.0 + 0.5 * i as f64);
        let e = worst_error(k, 20);
        assert!(e < 2e-5, "k = {k:e}: relative error {e:e}");
    }
    let e = worst_error(1e8, 20);
    assert!(e < 3e-3, "k = 1e8: relative error {e:e}");
}

#[test]
fn fewest_sub_steps_for_1e7() {
    let fewest = (1..=20)
        .find(|&n| {
            let cfg = PlantConfig {
                environment: Environment::kelvin_voigt(1e7, 0.0),
                substeps: n,
                ..PlantConfig::default()
            };
            Plant::new(&cfg, DT).is_ok() && worst_error(1e7, n) < 5e-3
        })
        .unwrap();
    assert_eq!(fewest, 6);
}
