//! The robust law (docs/robust-law.md): `Laws::robust()` and `scenario::robust`, pinned at the
//! headline numbers that `python -m contact_rs.design evaluate` writes into the document.

use contact_core::analysis::{self, Loop};
use contact_core::controller::{ControllerConfig, Feedback, Laws, Mode};
use contact_core::error::Error;
use contact_core::metrics::{Report, Verdict};
use contact_core::plant::Environment;
use contact_core::scenario::{paper, robust, tip_mass, Surface, F_D};
use contact_core::sim::{SimConfig, Simulation};

/// Bounce-free settled points of the 153-point stability map under the robust law, the bounces
/// the 1 kHz samples see (docs/robust-law.md, "The stability map"; eq. (24): 51).
const MAP_SETTLED_WITHOUT_BOUNCE: usize = 119;
/// The same on the plant's own count (the truth: no contact lost between samples either).
const MAP_SETTLED_WITHOUT_BOUNCE_TRUTH: usize = 95;

/// The map's sub-step rule (examples/stability_map.rs): 20, doubled until `w_n h <= 0.1`.
fn substeps_for(w_n: f64, dt: f64) -> u32 {
    let mut n = 20u32;
    while w_n * dt / f64::from(n) > 0.1 {
        n *= 2;
    }
    n
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn at_point(k_e: f64, zeta: f64) -> SimConfig<f64> {
    let mut cfg = robust::<f64>(Surface::Steel);
    cfg.plant.environment = Environment::kelvin_voigt(k_e, 2.0 * zeta * (k_e * tip_mass()).sqrt());
    cfg.plant.substeps = substeps_for((k_e / tip_mass()).sqrt(), cfg.dt);
    cfg
}

fn run(cfg: &SimConfig<f64>) -> Report<f64> {
    Simulation::new(cfg).unwrap().run(|_| {})
}

/// The force loop of `cfg` is stable: its spectral radius is below 1. Returns the verdict and
/// the radius (infinite if none was found).
fn force_loop_stable(cfg: &SimConfig<f64>) -> (bool, f64) {
    let cl = analysis::closed_loop(cfg, Loop::Force).unwrap();
    let radius = cl.spectral_radius().unwrap_or(f64::INFINITY);
    (radius < 1.0, radius)
}

/// The post-contact force loop (G_f scaled as the controller scales it after the switch).
fn post_contact(cfg: &SimConfig<f64>) -> SimConfig<f64> {
    let mut post = *cfg;
    post.controller = cfg.controller.post_contact();
    post
}

/// The transition's force loop where the loop-gain estimate saw the tip stop (G_f times the
/// stopped gain).
fn stopped(cfg: &SimConfig<f64>) -> SimConfig<f64> {
    let mut c = *cfg;
    c.controller = cfg.controller.stopped();
    c
}

#[test]
fn one_law_on_every_surface() {
    let steel = robust::<f64>(Surface::Steel).controller;
    for s in Surface::ALL {
        let c = robust::<f64>(s);
        assert_eq!(c.controller, steel, "{}", s.name());
        assert_eq!(c.controller.laws, Laws::robust());
        assert_eq!(c.controller.feedback, Feedback::AccelVelocity);
        // Only the controller differs from the paper's run on that surface.
        let p = paper::<f64>(s, Feedback::AccelVelocity);
        assert_eq!(c.plant, p.plant);
        assert_eq!(c.force, p.force);
        assert_eq!(c.duration, p.duration);
    }
    assert_eq!(ControllerConfig::robust(F_D), steel);
}

#[test]
fn the_paper_controller_keeps_the_force_law_in_post_contact() {
    assert_eq!(
        ControllerConfig::paper(Feedback::AccelVelocity, F_D).post_contact_gain,
        1.0
    );
}

#[test]
fn a_bad_post_contact_gain_is_named() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut c = ControllerConfig::robust(F_D);
        c.post_contact_gain = bad;
        let e = c.validate().unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotPositive {
                    param: "post_contact_gain"
                } | Error::NonFinite {
                    param: "post_contact_gain"
                }
            ),
            "{bad}: {e:?}"
        );
    }
}

#[test]
fn the_switch_to_post_contact_is_bumpless() {
    let cfg = robust::<f64>(Surface::Steel);
    let mut sim = Simulation::new(&cfg).unwrap();
    let mut last: Option<(Mode, f64)> = None;
    let mut jump = None;
    sim.run(|tick| {
        if let Some((mode, command)) = last {
            if mode != Mode::PostContact && tick.output.mode == Mode::PostContact {
                jump = Some((tick.output.command - command).abs());
            }
        }
        last = Some((tick.output.mode, tick.output.command));
    });
    let jump = jump.expect("the run reaches post-contact");
    // The command moves by no more than a normal tick's change (the hold command is 9.3).
    assert!(jump < 0.05, "command jumps by {jump} at the switch");
}

#[test]
fn the_estimate_s_window_end_is_bumpless_and_speeds_only_the_hard_surfaces() {
    let window = (ControllerConfig::robust(F_D).gain_window / 1e-3).round() as usize;
    for s in Surface::ALL {
        let cfg = robust::<f64>(s);
        let mut sim = Simulation::new(&cfg).unwrap();
        let (mut commands, mut contact) = (vec![], None);
        sim.run(|tick| {
            if tick.output.mode != Mode::Free {
                contact.get_or_insert(commands.len());
            }
            commands.push(tick.output.command);
        });
        let k = contact.expect("contact") + window - 1;
        // The window's last tick rescales G_f: the command moves by no more than on the ticks
        // before and after it.
        let step = |i: usize| (commands[i] - commands[i - 1]).abs();
        let around = step(k - 1).max(step(k + 1)) + 0.05;
        assert!(
            step(k) <= around,
            "{}: {} against {around}",
            s.name(),
            step(k)
        );
        // On the sponge the stopped gain does not act: the run is the one without it.
        let mut plain = cfg;
        plain.controller.stopped_gain = 1.0;
        let same = run(&plain) == run(&cfg);
        assert_eq!(same, s == Surface::Sponge, "{}", s.name());
    }
}

#[test]
fn paper_surfaces_settle_without_a_bounce() {
    for s in Surface::ALL {
        let mut post_contact = None;
        let r = Simulation::new(&robust::<f64>(s)).unwrap().run(|tick| {
            if tick.output.event.is_some_and(|e| e.to == Mode::PostContact) {
                post_contact.get_or_insert(tick.t);
            }
        });
        // The switch to post-contact within 100 ms of first contact.
        let post = post_contact.expect("reaches post-contact") - r.first_contact.unwrap();
        assert!(
            post <= 0.100 + 1e-9,
            "{}: post-contact after {post} s",
            s.name()
        );
        assert_eq!(r.verdict, Verdict::Settled, "{}", s.name());
        assert_eq!(r.bounces, 0, "{}", s.name());
        let settle = r.settling_time.expect("settles");
        assert!(
            settle <= 0.150 + 1e-9,
            "{}: settles in {settle} s",
            s.name()
        );
    }
}

#[test]
fn the_stability_map_headline() {
    let (ks, zs) = (log_grid(1e3, 1e7, 17), log_grid(0.01, 0.5, 9));
    let (mut settled_without_bounce, mut on_the_truth) = (0, 0);
    for &z in &zs {
        for &k in &ks {
            let cfg = at_point(k, z);
            let r = run(&cfg);
            if r.verdict == Verdict::Settled && r.bounces == 0 {
                settled_without_bounce += 1;
                on_the_truth += usize::from(r.truth_bounces == Some(0));
            }
            let (stable, radius) = force_loop_stable(&cfg);
            assert!(stable, "k_e {k:.3e}, zeta {z:.3}: {radius}");
            let (stable, radius) = force_loop_stable(&stopped(&cfg));
            assert!(stable, "k_e {k:.3e}, zeta {z:.3}: stopped {radius}");
            let (stable, radius) = force_loop_stable(&post_contact(&cfg));
            assert!(stable, "k_e {k:.3e}, zeta {z:.3}: post-contact {radius}");
        }
    }
    assert_eq!(settled_without_bounce, MAP_SETTLED_WITHOUT_BOUNCE);
    assert_eq!(on_the_truth, MAP_SETTLED_WITHOUT_BOUNCE_TRUTH);
}

#[test]
fn the_stability_check_rejects_an_unstable_loop() {
    // The paper's 200 Hz accelerometer destabilises eq. (24) on steel (docs/reproduction.md).
    let mut cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    cfg.plant.sensors.accelerometer.bandwidth_hz = 200.0;
    let (stable, radius) = force_loop_stable(&cfg);
    assert!(!stable && radius > 1.0, "{radius}");
    assert!(force_loop_stable(&robust::<f64>(Surface::Steel)).0);
}
