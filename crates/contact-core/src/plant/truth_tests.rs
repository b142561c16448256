//! The plant's own contact counts (crossings out of the surface, time off it after the first
//! contact) against closed forms, against what the control samples see, and against the
//! one-map quiet periods.

extern crate std;

use super::*;
use crate::metrics::{Metrics, MetricsConfig, Sample};
use proptest::prelude::*;

const DT: f64 = 1e-3;

/// The paper's link (21 g at the tip) on an undamped Kelvin-Voigt surface of `k_e`, reached
/// after `gap` at the paper's approach speed, with neither friction nor a command.
fn paper_link(k_e: f64, gap: f64, substeps: u32) -> PlantConfig<f64> {
    let rig = crate::scenario::rig::<f64>(crate::scenario::Surface::Steel);
    PlantConfig {
        link: Link {
            friction: 0.0,
            ..rig.link
        },
        environment: Environment::kelvin_voigt(k_e, 0.0),
        substeps,
        gap,
        ..PlantConfig::default()
    }
}

/// Steps `plant` for `periods` with `command`, feeding the metrics the samples a simulation
/// gives them (the state at the start of each period); returns the sampled report.
fn sampled(plant: &mut Plant<f64>, periods: usize, command: impl Fn(usize) -> f64) -> Report {
    let mut m = Metrics::new(MetricsConfig::new(2.9, DT)).unwrap();
    let (mut contact_time, mut touch) = (0.0, None);
    for i in 0..periods {
        let s = *plant.state();
        m.update(&Sample {
            t: s.time,
            force: s.f_e,
            force_desired: 2.9,
            in_contact: s.in_contact,
            energy: None,
        });
        plant.step(command(i), 0.0);
        contact_time += plant.state().contact_time;
        if plant.state().contact_time > 0.0 || s.in_contact {
            touch = touch.or(Some(s.time));
        }
    }
    let r = m.report();
    let end = plant.state().time;
    Report {
        bounces: r.bounces,
        first_contact: r.first_contact,
        truth_bounces: plant.state().contact_exits,
        truth_time_off: plant.state().time_off_surface,
        contact_time,
        since_touch: touch.map_or(0.0, |t| end - t),
    }
}

/// The two counts of a run.
#[derive(Debug)]
struct Report {
    bounces: u32,
    first_contact: Option<f64>,
    truth_bounces: u32,
    truth_time_off: f64,
    /// Time in contact, summed over the periods.
    contact_time: f64,
    /// Time since the start of the first period with any contact.
    since_touch: f64,
}

#[test]
fn a_free_rebound_is_one_exit_with_the_closed_form_time_off() {
    // Undamped spring, no friction, no command: a half sine of pi / w_n in contact, then the
    // tip flies off at the approach speed and never returns.
    let cfg = paper_link(1e5, 1.0e-3, 20);
    let m = cfg.link.inertia / (cfg.link.length * cfg.link.length);
    let w_n = (1e5 / m).sqrt();
    let onset = cfg.gap / cfg.approach_speed;
    let exit = onset + core::f64::consts::PI / w_n;
    let mut p = Plant::new(&cfg, DT).unwrap();
    let r = sampled(&mut p, 20, |_| 0.0);
    assert_eq!((r.truth_bounces, r.bounces), (1, 1), "{r:?}");
    let end = p.state().time;
    assert!(
        (r.truth_time_off - (end - exit)).abs() < 1e-7,
        "{} vs {}",
        r.truth_time_off,
        end - exit
    );
}

#[test]
fn a_bounce_between_two_samples_is_counted_only_on_the_truth() {
    // 1e7 N/m under the 21 g tip: a contact half period of 0.14 ms, starting 0.3 ms into a
    // period, so the tip is off the surface again at the next sample.
    let cfg = paper_link(1e7, 0.195 * 5.3e-3, 320);
    let m = cfg.link.inertia / (cfg.link.length * cfg.link.length);
    let half = core::f64::consts::PI / (1e7 / m).sqrt();
    assert!(half > 1.3e-4 && half < 1.5e-4, "{half}");
    let mut p = Plant::new(&cfg, DT).unwrap();
    let r = sampled(&mut p, 30, |_| 0.0);
    assert_eq!(r.first_contact, None, "no sample is in contact: {r:?}");
    assert_eq!((r.bounces, r.truth_bounces), (0, 1), "{r:?}");
    let off = p.state().time - (5.3e-3 + half);
    assert!((r.truth_time_off - off).abs() < 1e-8, "{r:?} vs {off}");
}

#[test]
fn a_run_that_never_touches_has_zero_of_both() {
    let cfg = paper_link(1e5, 5e-3, 20);
    let mut p = Plant::new(&cfg, DT).unwrap();
    // 20 ms at 0.195 m/s stops 1.1 mm short of the surface.
    let r = sampled(&mut p, 20, |_| 0.0);
    assert_eq!((r.bounces, r.truth_bounces), (0, 0));
    assert_eq!(r.truth_time_off, 0.0);
    assert!(!p.touched);
}

#[test]
fn a_plant_that_starts_on_the_surface_and_stays_has_zero_of_both() {
    // No gap and at rest: the tip starts on the surface (first contact at t = 0) and a steady
    // push keeps it there.
    let cfg = PlantConfig {
        gap: 0.0,
        approach_speed: 0.0,
        ..kv_default(5e4, 40.0)
    };
    let mut p = Plant::new(&cfg, DT).unwrap();
    assert!(p.touched);
    let r = sampled(&mut p, 300, |_| 2.0);
    assert_eq!(r.first_contact, Some(0.0));
    assert_eq!((r.bounces, r.truth_bounces), (0, 0), "{r:?}");
    assert_eq!(r.truth_time_off, 0.0);
}

fn kv_default(k: f64, b: f64) -> PlantConfig<f64> {
    PlantConfig {
        environment: Environment::kelvin_voigt(k, b),
        ..PlantConfig::default()
    }
}

#[test]
fn the_quiet_periods_count_as_the_substep_loop_does() {
    // Bounces and rests: the one-map periods must give the loop's counts exactly.
    let mut cfg = kv_default(5e4, 20.0);
    cfg.link.friction = 0.02;
    let command = |i: usize| {
        if (600..700).contains(&i) {
            -3.0
        } else {
            0.8 + 2.0 * (40.0 * i as f64 * DT).sin()
        }
    };
    let mut fast = Plant::new(&cfg, DT).unwrap();
    let mut slow = Plant::new(&cfg, DT).unwrap();
    slow.quiet_enabled = false;
    for i in 0..1500 {
        fast.step(command(i), 0.0);
        slow.step(command(i), 0.0);
        let (a, b) = (fast.state(), slow.state());
        assert_eq!(a.contact_exits, b.contact_exits, "t = {}", a.time);
        assert!(
            (a.time_off_surface - b.time_off_surface).abs() < 1e-12,
            "t = {}: {} vs {}",
            a.time,
            a.time_off_surface,
            b.time_off_surface
        );
    }
    assert!(fast.quiet_periods > 500 && fast.state().contact_exits >= 2);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// What the two counts share on any surface, push and sub-step count: every bounce the
    /// samples see is a located crossing out of the surface (so the truth counts at least as
    /// many, and a run the samples see bounce leaves the surface in truth), a run that never
    /// crosses out has zero of both and no time off, and the time off fits in the time since
    /// the first contact. Kelvin-Voigt and Hunt-Crossley surfaces alike.
    #[test]
    fn every_sampled_bounce_is_a_located_crossing(
        log_k in 3.0f64..7.0,
        zeta in 0.0f64..0.5,
        push in 0.0f64..3.0,
        pull in 0.0f64..3.0,
        every in 5usize..200,
        gap in 0.0f64..3e-3,
        paper in proptest::bool::ANY,
        hc in proptest::bool::ANY,
        substeps in 1u32..80,
    ) {
        let k = 10f64.powf(log_k);
        let mut cfg = if paper { paper_link(k, gap, substeps) } else { kv_default(k, 0.0) };
        cfg.gap = gap;
        cfg.substeps = substeps;
        let m = cfg.link.inertia / (cfg.link.length * cfg.link.length);
        let b = 2.0 * zeta * (k * m).sqrt();
        cfg.environment = if hc {
            Environment::hertz(k * 30.0, zeta)
        } else {
            Environment::kelvin_voigt(k, b)
        };
        prop_assume!(Plant::new(&cfg, DT).is_ok());
        let mut p = Plant::new(&cfg, DT).unwrap();
        let r = sampled(&mut p, 400, |i| if (i / every) % 2 == 0 { push } else { -pull });
        prop_assert!(r.truth_bounces >= r.bounces, "{:?}", r);
        if r.truth_bounces == 0 {
            prop_assert_eq!(r.bounces, 0);
            prop_assert_eq!(r.truth_time_off, 0.0);
        }
        prop_assert!(r.truth_time_off >= 0.0);
        // Off plus on the surface since the first period with any contact fits in the time
        // since that period began.
        prop_assert!(r.truth_time_off + r.contact_time <= r.since_touch + 1e-12, "{:?}", r);
    }
}

#[test]
fn a_simulation_reports_both_counts_and_the_truth_sees_more_on_a_stiff_chattering_contact() {
    use crate::controller::Feedback;
    use crate::scenario::{paper, robust, tip_mass, Surface};
    use crate::sim::Simulation;
    // The paper's steel run under eq. (24) bounces once, and the truth agrees; the robust
    // preset does not bounce on steel, on either count.
    let r = Simulation::new(&paper::<f64>(Surface::Steel, Feedback::AccelVelocity))
        .unwrap()
        .run(|_| {});
    assert_eq!((r.bounces, r.truth_bounces), (1, Some(1)), "{r:?}");
    let (sampled, truth) = (r.time_out_of_contact, r.truth_time_out_of_contact.unwrap());
    assert!(sampled > 0.0 && (truth - sampled).abs() < 1e-3, "{r:?}");
    let r = Simulation::new(&robust::<f64>(Surface::Steel))
        .unwrap()
        .run(|_| {});
    assert_eq!((r.bounces, r.truth_bounces), (0, Some(0)), "{r:?}");
    assert_eq!(r.truth_time_out_of_contact, Some(0.0));
    // 1e7 N/m, zeta 0.01 (the stability map's corner, 320 sub-steps): the contact chatters
    // faster than the samples, and the truth counts crossings that no sample sees.
    let mut cfg = paper::<f64>(Surface::Steel, Feedback::Integral);
    cfg.plant.environment = Environment::kelvin_voigt(1e7, 2.0 * 0.01 * (1e7 * tip_mass()).sqrt());
    cfg.plant.substeps = 320;
    let r = Simulation::new(&cfg).unwrap().run(|_| {});
    let truth = r.truth_bounces.unwrap();
    assert!(truth > r.bounces && r.bounces > 0, "{r:?}");
    let off = r.truth_time_out_of_contact.unwrap();
    assert!(off > 0.0 && off < 1.0, "{r:?}");
}
