//! The headline claims of the stability map (docs/reproduction.md, "Beyond the paper"), pinned
//! at a few grid points of `examples/stability_map.rs`: the eq. (24) filters and the calibrated
//! rig unchanged, only the environment (k_e, damping ratio zeta = B_e / (2 sqrt(k_e m))) varies.

use contact_core::analysis::{self, Loop};
use contact_core::controller::Feedback;
use contact_core::metrics::{Report, Verdict};
use contact_core::plant::Environment;
use contact_core::scenario::{paper, tip_mass, Surface};
use contact_core::sim::{SimConfig, Simulation};

/// The map's sub-step rule (examples/stability_map.rs): 20, doubled until `w_n h <= 0.1`.
fn substeps_for(w_n: f64, dt: f64) -> u32 {
    let mut n = 20u32;
    while w_n * dt / f64::from(n) > 0.1 {
        n *= 2;
    }
    n
}

/// Unstable: the oscillation grows (diverging), or grows until a reading leaves the force
/// sensor's valid range and the controller faults (the verdict `fault`, after first contact).
fn unstable(r: &Report<f64>) -> bool {
    r.verdict == Verdict::Diverging
        || (r.verdict == Verdict::Fault
            && r.fault_time
                .zip(r.first_contact)
                .is_some_and(|(f, c)| f > c)
            && r.peak_force > 1e5)
}

fn config(feedback: Feedback, k_e: f64, zeta: f64) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(Surface::Steel, feedback);
    cfg.plant.environment = Environment::kelvin_voigt(k_e, 2.0 * zeta * (k_e * tip_mass()).sqrt());
    cfg.plant.substeps = substeps_for((k_e / tip_mass()).sqrt(), cfg.dt);
    cfg
}

fn run(feedback: Feedback, k_e: f64, zeta: f64) -> Report<f64> {
    Simulation::new(&config(feedback, k_e, zeta))
        .unwrap()
        .run(|_| {})
}

fn linear_radius(feedback: Feedback, k_e: f64, zeta: f64) -> f64 {
    analysis::closed_loop(&config(feedback, k_e, zeta), Loop::Force)
        .unwrap()
        .spectral_radius()
        .unwrap()
}

/// Holds: on soft, lightly damped surfaces (contact mode 35-47 Hz, zeta = 0.01) acceleration
/// plus velocity feedback settles without a bounce where the integral law and velocity feedback
/// alone do not settle.
#[test]
fn accel_velocity_holds_on_soft_lightly_damped_surfaces_where_the_others_fail() {
    for k_e in [1e3, 1.778e3] {
        let both = run(Feedback::AccelVelocity, k_e, 0.01);
        assert_eq!(both.verdict, Verdict::Settled, "k_e {k_e}: {both:?}");
        assert_eq!(both.bounces, 0, "k_e {k_e}");
        for feedback in [Feedback::Integral, Feedback::Velocity] {
            let r = run(feedback, k_e, 0.01);
            assert_ne!(r.verdict, Verdict::Settled, "{feedback:?} k_e {k_e}: {r:?}");
            assert!(
                r.bounces >= 5,
                "{feedback:?} k_e {k_e}: {} bounces",
                r.bounces
            );
        }
    }
}

/// Breaks: lightly damped contacts with modes of 110-200 Hz (k_e 1e4-3.2e4 N/m, zeta = 0.01)
/// diverge under acceleration plus velocity feedback, and the discrete linear force loop agrees
/// (a pole outside the unit circle); velocity feedback alone is linearly stable there at
/// 1.8e4 N/m.
#[test]
fn accel_velocity_breaks_on_lightly_damped_contacts_of_100_to_200_hz() {
    for k_e in [1e4, 1.778e4, 3.162e4] {
        let r = run(Feedback::AccelVelocity, k_e, 0.01);
        assert!(unstable(&r), "k_e {k_e}: {r:?}");
        assert!(r.bounces > 50, "k_e {k_e}: {} bounces", r.bounces);
        let rho = linear_radius(Feedback::AccelVelocity, k_e, 0.01);
        assert!(rho > 1.0, "k_e {k_e}: spectral radius {rho}");
    }
    assert!(linear_radius(Feedback::Velocity, 1.778e4, 0.01) < 1.0);
    // A little more environment damping restores it (zeta 0.01 -> 0.07 at 3.2e4 N/m).
    let r = run(Feedback::AccelVelocity, 3.162e4, 0.0707);
    assert_eq!(r.verdict, Verdict::Settled, "{r:?}");
}

/// Holds for every configuration once the environment itself is well damped (zeta = 0.5), from
/// 1e3 to 1e7 N/m, with at most a few bounces.
#[test]
fn every_configuration_settles_on_well_damped_surfaces_across_four_decades() {
    for feedback in Feedback::ALL {
        for k_e in [1e3, 1e5, 1e7] {
            let r = run(feedback, k_e, 0.5);
            assert_eq!(r.verdict, Verdict::Settled, "{feedback:?} k_e {k_e}: {r:?}");
            assert!(
                r.bounces <= 3,
                "{feedback:?} k_e {k_e}: {} bounces",
                r.bounces
            );
        }
    }
}

/// The stiffest corner of the map needs more than the plant's default sub-steps for accuracy:
/// with the map's rule (320 RK4 steps per tick at 1e7 N/m) doubling the sub-steps changes
/// neither the verdict nor the bounce count and moves the impact peak by under 2 %.
#[test]
fn the_stiffest_point_is_converged_at_the_maps_substeps() {
    for (feedback, zeta) in [(Feedback::AccelVelocity, 0.5), (Feedback::Velocity, 0.0707)] {
        let mut cfg = config(feedback, 1e7, zeta);
        assert_eq!(cfg.plant.substeps, 320);
        let base = Simulation::new(&cfg).unwrap().run(|_| {});
        cfg.plant.substeps = 640;
        let fine = Simulation::new(&cfg).unwrap().run(|_| {});
        assert_eq!(base.verdict, fine.verdict, "{feedback:?}");
        assert_eq!(base.bounces, fine.bounces, "{feedback:?}");
        let rel = (base.peak_force - fine.peak_force).abs() / fine.peak_force;
        assert!(
            rel < 0.02,
            "{feedback:?}: peak {} vs {}",
            base.peak_force,
            fine.peak_force
        );
    }
}

// The variants docs/reproduction.md uses to explain where the paper's filters fall short
// (examples/reproduce.rs writes the same runs for the figures).

fn accel_velocity(surface: Surface) -> SimConfig<f64> {
    paper::<f64>(surface, Feedback::AccelVelocity)
}

/// With the accelerometer rolled off at its 200 Hz datasheet corner (instead of the calibrated
/// 1 kHz) the acceleration loop's phase lag at the 87-121 Hz contact modes destabilises the
/// cardboard and steel contacts under acceleration + velocity feedback; the sponge still settles.
#[test]
fn a_200_hz_accelerometer_destabilises_the_hard_contacts() {
    for surface in [Surface::Cardboard, Surface::Steel] {
        let mut cfg = accel_velocity(surface);
        cfg.plant.sensors.accelerometer.bandwidth_hz = 200.0;
        let r = Simulation::new(&cfg).unwrap().run(|_| {});
        assert!(unstable(&r), "{surface:?}: {r:?}");
        let rho = analysis::closed_loop(&cfg, Loop::Force)
            .unwrap()
            .spectral_radius()
            .unwrap();
        assert!(rho > 1.0, "{surface:?}: spectral radius {rho}");
    }
    let mut cfg = accel_velocity(Surface::Sponge);
    cfg.plant.sensors.accelerometer.bandwidth_hz = 200.0;
    let r = Simulation::new(&cfg).unwrap().run(|_| {});
    assert!(!unstable(&r), "{r:?}");
}

/// The cascade of eq. (9) with the eq. (24) filters: the sponge contact diverges (linear loop
/// unstable too), and the steel contact bounces as much as with velocity feedback alone.
#[test]
fn the_eq9_cascade_with_eq24_filters_fails_in_contact() {
    let mut cfg = accel_velocity(Surface::Sponge);
    cfg.controller.topology = contact_core::controller::Topology::Cascade;
    let r = Simulation::new(&cfg).unwrap().run(|_| {});
    assert!(unstable(&r), "{r:?}");
    let rho = analysis::closed_loop(&cfg, Loop::Force)
        .unwrap()
        .spectral_radius()
        .unwrap();
    assert!(rho > 1.0, "spectral radius {rho}");
    let mut steel = accel_velocity(Surface::Steel);
    steel.controller.topology = contact_core::controller::Topology::Cascade;
    let cascade = Simulation::new(&steel).unwrap().run(|_| {});
    let vel = Simulation::new(&paper::<f64>(Surface::Steel, Feedback::Velocity))
        .unwrap()
        .run(|_| {});
    assert!(
        cascade.bounces * 2 > vel.bounces,
        "{} vs {}",
        cascade.bounces,
        vel.bounces
    );
}

/// What does damp the steel contact: the analytic laws of eq. (15) with the eq. (24) mid-band
/// gains (`Laws::paper_analytic`, G_a = k_a / s acts as a wide-band damper), in parallel:
/// no bounce, within the 5 % band within 50 ms of impact, peak under 10 % over f_d; cardboard
/// likewise bounce-free.
#[test]
fn eq15_laws_in_parallel_damp_the_hard_contacts() {
    for surface in [Surface::Cardboard, Surface::Steel] {
        let mut cfg = accel_velocity(surface);
        cfg.controller.laws = contact_core::controller::Laws::paper_analytic();
        cfg.controller.topology = contact_core::controller::Topology::Parallel;
        let r = Simulation::new(&cfg).unwrap().run(|_| {});
        assert_eq!(r.verdict, Verdict::Settled, "{surface:?}: {r:?}");
        assert_eq!(r.bounces, 0, "{surface:?}");
        assert!(r.settling_time.unwrap() < 0.08, "{surface:?}: {r:?}");
        assert!(r.peak_force < 1.12 * 2.9, "{surface:?}: {r:?}");
    }
}

/// The map's score counts bounces between samples: at 1e7 N/m, zeta 0.5 the samples see the
/// integral law settle without a bounce, the plant's truth sees the tip leave the surface, and
/// the map marks the point `t`, bounced on the truth's count.
#[test]
fn a_bounce_between_samples_loses_the_point_on_the_truths_count() {
    use contact_rs::stability_map::{evaluate, Class, Score};
    let c = evaluate(Feedback::Integral, 1e7, 0.5).unwrap();
    assert_eq!(c.report.bounces, 0, "{:?}", c.report);
    assert!(c.report.truth_bounces.unwrap() > 0, "{:?}", c.report);
    assert_eq!(c.class(Score::Samples), Class::SettledWithoutBounce);
    assert_eq!(c.class(Score::Truth), Class::Bounced);
    assert_eq!(c.grid_letter(), "t");
    // A soft point keeps contact on both counts.
    let soft = evaluate(Feedback::AccelVelocity, 1e3, 0.5).unwrap();
    assert_eq!(soft.class(Score::Truth), Class::SettledWithoutBounce);
    assert_eq!(soft.grid_letter(), "S");
}
