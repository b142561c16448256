//! Behaviour of the assembled plant: energy closure, contact models, sensors, validation,
//! determinism, f32 against f64.

extern crate std;

use super::*;
use proptest::prelude::*;

const DT: f64 = 1e-3;

fn kv(k: f64, b: f64) -> PlantConfig<f64> {
    PlantConfig {
        environment: Environment::kelvin_voigt(k, b),
        ..PlantConfig::default()
    }
}

/// `E_i + E_a - E_c - E_friction - E_disturbance - E_r`, eq. (5) with the extra terms, and the
/// scale it should be small against.
fn energy_residual<T: Float>(p: &Plant<T>) -> (T, T) {
    let s = p.state();
    let r = p.initial_kinetic_energy() + s.work_actuator
        - s.work_contact
        - s.work_friction
        - s.work_disturbance
        - p.kinetic_energy();
    let scale = p.initial_kinetic_energy()
        + s.work_actuator.abs()
        + s.work_contact.abs()
        + s.work_friction.abs()
        + s.work_disturbance.abs();
    (r, scale)
}

#[test]
fn starts_at_the_documented_geometry() {
    let cfg = PlantConfig::<f64>::default();
    let p = Plant::new(&cfg, DT).unwrap();
    let s = p.state();
    assert_eq!(s.theta, -5e-3 / 0.31);
    assert_eq!(s.omega, 0.195 / 0.31);
    assert!(!s.in_contact && s.f_e == 0.0 && s.time == 0.0);
    assert_eq!(p.measurement().position, s.theta);
    assert_eq!(p.measurement().velocity, s.omega);
    assert_eq!(p.measurement().force, 0.0);
    assert!((p.initial_kinetic_energy() - 0.5 * 0.05 * (0.195f64 / 0.31).powi(2)).abs() < 1e-15);
    assert_eq!(p.kinetic_energy(), p.initial_kinetic_energy());
    assert_eq!(p.dt(), DT);
    assert_eq!(p.config(), &cfg);
}

#[test]
fn energy_closes_with_damping_torque_friction_and_disturbance() {
    let mut cfg = kv(5e4, 20.0);
    cfg.link.friction = 0.02;
    cfg.actuator.torque_limit = 1.5;
    let mut p = Plant::new(&cfg, DT).unwrap();
    let mut worst = 0.0f64;
    for i in 0..1500 {
        let t = i as f64 * DT;
        // Pushes, saturates, and pulls away once to make a second impact.
        let command = if (600..700).contains(&i) {
            -3.0
        } else {
            0.8 + 2.0 * (40.0 * t).sin()
        };
        let tau_n = 0.1 * (13.0 * t).cos();
        p.step(command, tau_n);
        let (r, scale) = energy_residual(&p);
        worst = worst.max(r.abs() / scale);
    }
    let s = p.state();
    assert!(s.work_contact.abs() > 1e-3 && s.work_friction > 0.0 && s.work_disturbance != 0.0);
    assert!(worst < 1e-6, "energy residual {worst:e}");
}

#[test]
fn contact_onset_is_located_inside_a_substep() {
    // Damped contact: f_e jumps to b_e v at x = 0, so a late or early switch shows up at once.
    let cfg = PlantConfig {
        gap: 1.234_567e-3,
        ..kv(1e6, 200.0)
    };
    let onset = cfg.gap / cfg.approach_speed;
    let mut p = Plant::new(&cfg, DT).unwrap();
    loop {
        p.step(0.0, 0.0);
        let s = *p.state();
        if s.contact_time > 0.0 {
            let expect = s.time - onset;
            assert!(
                (s.contact_time - expect).abs() < 1e-12,
                "{} vs {expect}",
                s.contact_time
            );
            break;
        }
        assert!(s.time < 0.1);
    }
}

#[test]
fn literal_kelvin_voigt_pulls_at_exit_clamped_never() {
    // Heavily damped but still bouncing: the damper outruns the spring on the way out.
    let run = |env: Environment<f64>| {
        let cfg = PlantConfig {
            environment: env,
            ..PlantConfig::default()
        };
        let mut p = Plant::new(&cfg, DT).unwrap();
        let mut min = f64::INFINITY;
        for _ in 0..200 {
            p.step(0.0, 0.0);
            min = min.min(p.state().f_e).min(p.measurement().force);
        }
        min
    };
    let env = Environment::kelvin_voigt(1e4, 60.0);
    assert!(
        run(env.literal()) < -0.5,
        "literal should pull: {}",
        run(env.literal())
    );
    assert_eq!(run(env), 0.0);
}

fn rebound_ratio(env: Environment<f64>) -> f64 {
    let cfg = PlantConfig {
        environment: env,
        gap: 1e-4,
        ..PlantConfig::default()
    };
    let mut p = Plant::new(&cfg, DT).unwrap();
    let mut touched = false;
    for _ in 0..500 {
        p.step(0.0, 0.0);
        touched |= p.state().contact_time > 0.0;
        if touched && !p.state().in_contact {
            return -p.state().xdot / cfg.approach_speed;
        }
    }
    panic!("no rebound");
}

#[test]
fn hunt_crossley_loss_grows_with_lambda() {
    let ratios = [0.0, 0.5, 2.0, 5.0].map(|lambda| rebound_ratio(Environment::hertz(1e6, lambda)));
    assert!(
        (ratios[0] - 1.0).abs() < 1e-6,
        "lambda 0 conserves: {ratios:?}"
    );
    for w in ratios.windows(2) {
        assert!(w[1] < w[0] - 1e-3, "{ratios:?}");
    }
}

#[test]
fn hunt_crossley_force_is_continuous_at_impact() {
    // With f(0) = 0 the force builds up from zero: the first contact period sees a small force
    // (Kelvin-Voigt with the same damping would jump to b v at once).
    let cfg = PlantConfig {
        environment: Environment::hertz(1e7, 1.0),
        gap: 0.0,
        ..PlantConfig::default()
    };
    let p = Plant::new(&cfg, DT).unwrap();
    assert!(p.state().in_contact && p.state().f_e == 0.0);
    let mut p = p;
    p.step(0.0, 0.0);
    let s = p.state();
    let x = s.x;
    assert!(x > 0.0);
    let expect = 1e7 * x.powf(1.5) * (1.0 + s.xdot);
    assert!((s.f_e - expect).abs() <= 1e-12 * expect.abs().max(1.0));
}

#[test]
fn saturation_clamps_tau_a() {
    let mut cfg = PlantConfig::<f64> {
        gap: 1.0,
        ..PlantConfig::default()
    };
    cfg.actuator = Actuator {
        gain: 2.0,
        torque_limit: 0.5,
    };
    let mut p = Plant::new(&cfg, DT).unwrap();
    p.step(10.0, 0.0);
    assert_eq!(p.state().tau_a, 0.5);
    p.step(-10.0, 0.0);
    assert_eq!(p.state().tau_a, -0.5);
    p.step(0.1, 0.0);
    assert_eq!(p.state().tau_a, 0.2);
    // Free flight under the held torque: exact (RK4 is exact on a quadratic).
    let before = *p.state();
    p.step(0.1, 0.0);
    let expect = before.omega + 0.2 / cfg.link.inertia * DT;
    assert!((p.state().omega - expect).abs() < 1e-12);
}

#[test]
fn non_finite_inputs_never_reach_the_state() {
    let mut p = Plant::new(&kv(1e5, 10.0), DT).unwrap();
    for i in 0..50 {
        let (u, n) = match i % 3 {
            0 => (f64::NAN, f64::INFINITY),
            1 => (f64::INFINITY, f64::NAN),
            _ => (1e300, -f64::INFINITY),
        };
        let m = p.step(u, n);
        let s = p.state();
        for v in [
            m.position,
            m.velocity,
            m.acceleration,
            m.force,
            s.theta,
            s.omega,
            s.alpha,
            s.f_e,
        ] {
            assert!(v.is_finite(), "step {i}: {s:?}");
        }
    }
}

#[test]
fn validation_names_every_field() {
    let ok = PlantConfig::<f64>::default();
    let err = |c: PlantConfig<f64>, dt: f64| Plant::new(&c, dt).unwrap_err();
    assert!(Plant::new(&ok, DT).is_ok());
    assert_eq!(err(ok, 0.0), Error::NotPositive { param: "dt" });
    assert_eq!(err(ok, f64::NAN), Error::NonFinite { param: "dt" });
    assert_eq!(
        err(PlantConfig { substeps: 0, ..ok }, DT),
        Error::NotPositive { param: "substeps" }
    );
    let mut c = ok;
    c.link.inertia = 0.0;
    assert_eq!(
        err(c, DT),
        Error::NotPositive {
            param: "link.inertia"
        }
    );
    let mut c = ok;
    c.link.length = f64::NAN;
    assert_eq!(
        err(c, DT),
        Error::NonFinite {
            param: "link.length"
        }
    );
    let mut c = ok;
    c.link.friction = -1.0;
    assert_eq!(
        err(c, DT),
        Error::Negative {
            param: "link.friction"
        }
    );
    let c = PlantConfig {
        environment: Environment::kelvin_voigt(-1.0, 0.0),
        ..ok
    };
    assert_eq!(
        err(c, DT),
        Error::Negative {
            param: "environment.k_e"
        }
    );
    let c = PlantConfig {
        environment: Environment::hunt_crossley(1e5, f64::NAN, 1.5),
        ..ok
    };
    assert_eq!(
        err(c, DT),
        Error::NonFinite {
            param: "environment.lambda"
        }
    );
    let mut c = ok;
    c.sensors.accelerometer.bandwidth_hz = -200.0;
    assert_eq!(
        err(c, DT),
        Error::NotPositive {
            param: "sensors.accelerometer.bandwidth_hz"
        }
    );
    // 20 sub-steps per 1 ms: Nyquist is 10 kHz.
    c.sensors.accelerometer.bandwidth_hz = 10e3;
    assert_eq!(
        err(c, DT),
        Error::AboveNyquist {
            param: "sensors.accelerometer.bandwidth_hz"
        }
    );
    let mut c = ok;
    c.sensors.force.noise = f64::NAN;
    assert_eq!(
        err(c, DT),
        Error::NonFinite {
            param: "sensors.force.noise"
        }
    );
    let mut c = ok;
    c.actuator.torque_limit = -1.0;
    assert_eq!(
        err(c, DT),
        Error::NotPositive {
            param: "actuator.torque_limit"
        }
    );
    let mut c = ok;
    c.actuator.gain = f64::INFINITY;
    assert_eq!(
        err(c, DT),
        Error::NonFinite {
            param: "actuator.gain"
        }
    );
    assert_eq!(
        err(PlantConfig { gap: -1e-3, ..ok }, DT),
        Error::Negative { param: "gap" }
    );
    assert_eq!(
        err(
            PlantConfig {
                approach_speed: f64::NAN,
                ..ok
            },
            DT
        ),
        Error::NonFinite {
            param: "approach_speed"
        }
    );
    // Too stiff for the sub-step: RK4 would blow up, so construction refuses.
    let c = PlantConfig {
        substeps: 1,
        ..kv(1e9, 0.0)
    };
    assert_eq!(err(c, DT), Error::OutOfRange { param: "substeps" });
    assert!(Plant::new(
        &PlantConfig {
            substeps: 20,
            ..kv(1e9, 0.0)
        },
        DT
    )
    .is_ok());
}

/// Settings that pass the field checks but would give a non-finite state at the first tick, or
/// a sub-step no count could stabilise, are refused naming the field the user set, not
/// `substeps`; `substeps` itself is bounded (building the plant is O(substeps)).
#[test]
fn extreme_settings_are_refused_naming_the_field() {
    let ok = PlantConfig::<f64>::default();
    let err = |c: PlantConfig<f64>| Plant::new(&c, DT).unwrap_err();
    let out_of_range = |param| Error::OutOfRange { param };
    assert_eq!(
        err(PlantConfig {
            substeps: MAX_SUBSTEPS + 1,
            ..ok
        }),
        out_of_range("substeps")
    );
    assert_eq!(
        err(PlantConfig {
            substeps: u32::MAX,
            ..ok
        }),
        out_of_range("substeps")
    );
    assert!(Plant::new(
        &PlantConfig {
            substeps: MAX_SUBSTEPS,
            ..ok
        },
        DT
    )
    .is_ok());
    // Stiff enough that 20 sub-steps are unstable but more would do: substeps is to blame.
    assert_eq!(err(kv(1e11, 0.0)), out_of_range("substeps"));
    let mut c = ok;
    c.link.inertia = 1e-300;
    assert_eq!(err(c), out_of_range("link.inertia"));
    let mut c = ok;
    c.link.length = 1e308;
    assert_eq!(err(c), out_of_range("link.length"));
    assert_eq!(err(kv(1e308, 0.0)), out_of_range("environment.k_e"));
    assert_eq!(err(kv(1e5, 1e300)), out_of_range("environment.b_e"));
    let mut c = ok;
    c.link.friction = 1e300;
    assert_eq!(err(c), out_of_range("link.friction"));
    // The initial state.
    assert_eq!(
        err(PlantConfig { gap: 1e308, ..ok }),
        Error::NonFinite { param: "gap" }
    );
    assert_eq!(
        err(PlantConfig {
            approach_speed: 1e308,
            ..ok
        }),
        Error::NonFinite {
            param: "approach_speed"
        }
    );
    assert_eq!(
        err(PlantConfig {
            approach_speed: 1e200,
            ..ok
        }),
        Error::NonFinite {
            param: "approach_speed"
        }
    );
    // Sensor scales and steps.
    let mut c = ok;
    c.sensors.accelerometer.resolution = 1e-320;
    assert_eq!(err(c), out_of_range("sensors.accelerometer.resolution"));
    let mut c = ok;
    c.sensors.force.noise = 1e308;
    assert_eq!(err(c), out_of_range("sensors.force.noise"));
    let mut c = ok;
    c.sensors.force.gain = 1e308;
    assert_eq!(err(c), out_of_range("sensors.force.gain"));
    // A fine but normal resolution is fine, and its reading stays finite.
    let mut c = ok;
    c.sensors.accelerometer.resolution = 1e-300;
    let mut p = Plant::new(&c, DT).unwrap();
    for _ in 0..50 {
        assert!(p.step(1.0, 0.0).acceleration.is_finite());
    }
}

/// Pressed against an undamped spring from rest at `x = 0` the tip acceleration is a cosine of
/// amplitude `l tau / J` at the contact frequency: the joint accelerometer reading should have
/// amplitude `|H(j w)| tau / J`.
fn accelerometer_gain(frequency_hz: f64) -> f64 {
    let mut cfg = PlantConfig::<f64> {
        gap: 0.0,
        approach_speed: 0.0,
        ..PlantConfig::default()
    };
    cfg.sensors.accelerometer.resolution = 0.0;
    cfg.environment = Environment::from_frequency(cfg.link.tip_mass(), frequency_hz, 0.0);
    let dt = 1e-4; // 10 kHz sampling so 1 kHz is resolved
    let mut p = Plant::new(&cfg, dt).unwrap();
    let tau = 1.0;
    let mut amp = 0.0f64;
    for i in 0..2000 {
        let m = p.step(tau, 0.0);
        if i >= 1000 {
            amp = amp.max(m.acceleration.abs());
        }
    }
    amp / (tau / cfg.link.inertia)
}

#[test]
fn accelerometer_band_passes_50_hz_and_stops_1_khz() {
    let g50 = accelerometer_gain(50.0);
    let g1k = accelerometer_gain(1000.0);
    let butterworth = |f: f64| 1.0 / (1.0 + (f / 200.0f64).powi(4)).sqrt();
    assert!((g50 - butterworth(50.0)).abs() < 0.01, "50 Hz gain {g50}");
    assert!(g50 > 0.98);
    assert!((g1k - butterworth(1000.0)).abs() < 0.01, "1 kHz gain {g1k}");
    assert!(g1k < 0.05);
}

#[test]
fn accelerometer_quantisation_step_is_the_resolution() {
    let read = |tip: f64| {
        let mut cfg = PlantConfig::<f64> {
            gap: 1.0,
            ..PlantConfig::default()
        };
        cfg.sensors.accelerometer.resolution = 0.5;
        let l = cfg.link.length;
        let mut p = Plant::new(&cfg, DT).unwrap();
        // Constant torque in free flight: the tip acceleration settles at `tip`.
        for _ in 0..100 {
            p.step(tip * cfg.link.inertia / l, 0.0);
        }
        p.measurement().acceleration * l
    };
    assert!((read(0.6) - 0.5).abs() < 1e-12);
    assert!((read(0.74) - 0.5).abs() < 1e-12);
    assert!((read(0.76) - 1.0).abs() < 1e-12);
    assert!((read(-1.3) + 1.5).abs() < 1e-12);
}

#[test]
fn encoder_quantises_position() {
    let mut cfg = PlantConfig::<f64>::default();
    cfg.sensors.encoder.counts_per_rev = 4096.0;
    let p = Plant::new(&cfg, DT).unwrap();
    let q = core::f64::consts::TAU / 4096.0;
    let pos = p.measurement().position;
    assert!((pos / q - (pos / q).round()).abs() < 1e-9);
    assert!((pos - p.state().theta).abs() <= q / 2.0);
    assert_ne!(pos, p.state().theta);
}

fn noisy_run(seed: u64) -> [u64; 300] {
    let mut cfg = kv(1e5, 10.0);
    cfg.seed = seed;
    cfg.sensors.force.noise = 0.05;
    cfg.sensors.tachometer.noise = 0.01;
    cfg.sensors.accelerometer.noise = 0.1;
    let mut p = Plant::new(&cfg, DT).unwrap();
    let mut out = [0u64; 300];
    for o in out.chunks_mut(3) {
        let m = p.step(0.5, 0.0);
        o[0] = m.force.to_bits();
        o[1] = m.velocity.to_bits();
        o[2] = m.acceleration.to_bits();
    }
    out
}

#[test]
fn noise_is_seeded() {
    assert_eq!(noisy_run(11), noisy_run(11));
    let (a, b) = (noisy_run(11), noisy_run(12));
    assert!(a.iter().zip(b.iter()).filter(|(x, y)| x != y).count() > 250);
    // Noise off (the default) leaves the readings exact.
    let mut p = Plant::new(&kv(1e5, 10.0), DT).unwrap();
    for _ in 0..100 {
        let m = p.step(0.5, 0.0);
        assert_eq!(m.force, p.state().f_e);
        assert_eq!(m.velocity, p.state().omega);
    }
}

#[test]
fn f32_stays_close_to_f64_on_a_sponge() {
    let c64 = kv(2e3, 8.0);
    let c32 = PlantConfig::<f32> {
        environment: Environment::kelvin_voigt(2e3, 8.0),
        ..PlantConfig::default()
    };
    let mut p64 = Plant::new(&c64, DT).unwrap();
    let mut p32 = Plant::new(&c32, 1e-3f32).unwrap();
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    for i in 0..1000 {
        let u = if i < 500 { 0.3 } else { 0.6 };
        let (m64, m32) = (p64.step(u, 0.0), p32.step(u as f32, 0.0));
        worst = worst.max((m64.force - m32.force as f64).abs());
        peak = peak.max(m64.force.abs());
    }
    assert!(peak > 1.0);
    assert!(worst < 1e-3 * peak, "f32 deviates by {worst} N of {peak} N");
}

#[test]
fn clones_step_bit_identically() {
    let mut a = Plant::new(&kv(3e5, 30.0), DT).unwrap();
    for _ in 0..30 {
        a.step(0.4, 0.01);
    }
    let mut b = a.clone();
    for _ in 0..100 {
        assert_eq!(a.step(0.4, 0.01), b.step(0.4, 0.01));
    }
    assert_eq!(a.state(), b.state());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Energy closes and nothing goes non-finite across stiffness, damping and inputs.
    #[test]
    fn energy_closes_everywhere(
        log_k in 3.0f64..7.0,
        b in 0.0f64..200.0,
        u in -2.0f64..3.0,
        n in -0.5f64..0.5,
        hc in proptest::bool::ANY,
    ) {
        let k = 10f64.powf(log_k);
        let environment = if hc { Environment::hertz(k * 30.0, b / 100.0) } else { Environment::kelvin_voigt(k, b) };
        let cfg = PlantConfig { environment, ..PlantConfig::default() };
        let mut p = Plant::new(&cfg, DT).unwrap();
        for i in 0..300 {
            let m = p.step(if i % 100 < 70 { u } else { -u }, n);
            prop_assert!(m.force.is_finite() && m.acceleration.is_finite());
        }
        let (r, scale) = energy_residual(&p);
        // RK4 at 20 sub-steps: 1e-6 up to 1e6 N/m (measured worst 2e-7 Kelvin-Voigt, 6e-7
        // Hunt-Crossley). Near 1e7 N/m (omega h = 0.22) RK4's own dissipation of a sustained
        // undamped ringing, (omega h)^6 / 144 per step, reaches 1.2e-4 (4e-6 at 40 sub-steps).
        let tol = if log_k <= 6.0 { 1e-6 } else { 2e-4 };
        prop_assert!(r.abs() <= tol * scale, "residual {} of {}", r, scale);
        prop_assert!(p.state().f_e >= 0.0);
    }
}

/// Steps `cfg` through `commands` twice, with and without the one-map quiet periods, and
/// returns the worst relative deviation of the state (and readings) between the two, and the
/// number of quiet periods.
fn quiet_against_loop(cfg: &PlantConfig<f64>, commands: &[(f64, f64)]) -> (f64, u64) {
    let mut fast = Plant::new(cfg, DT).unwrap();
    let mut slow = Plant::new(cfg, DT).unwrap();
    slow.quiet_enabled = false;
    let mut worst = 0.0f64;
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale.max(f64::MIN_POSITIVE);
    let (mut f_scale, mut e_scale) = (1e-9f64, 1e-12f64);
    for &(u, n) in commands {
        let (mf, ms) = (fast.step(u, n), slow.step(u, n));
        let (a, b) = (*fast.state(), *slow.state());
        assert_eq!(a.in_contact, b.in_contact, "side differs at t = {}", a.time);
        assert_eq!(
            a.contact_exits, b.contact_exits,
            "exits differ at t = {}",
            a.time
        );
        f_scale = f_scale.max(b.f_e.abs()).max(b.peak_f_e.abs());
        // Every work term sets the scale: with no command and no contact yet, the disturbance's
        // work is the only non-zero one, and rounding must be judged against it.
        e_scale = e_scale
            .max(b.work_actuator.abs())
            .max(b.work_contact.abs())
            .max(b.work_friction.abs())
            .max(b.work_disturbance.abs());
        let th_scale = b.theta.abs().max(1e-3);
        for d in [
            rel(a.theta, b.theta, th_scale),
            rel(a.omega, b.omega, b.omega.abs().max(1e-2)),
            rel(a.f_e, b.f_e, f_scale),
            rel(a.peak_f_e, b.peak_f_e, f_scale),
            rel(a.contact_time, b.contact_time, DT),
            rel(a.time_off_surface, b.time_off_surface, DT),
            rel(a.work_actuator, b.work_actuator, e_scale),
            rel(a.work_contact, b.work_contact, e_scale),
            rel(a.work_friction, b.work_friction, e_scale),
            rel(a.work_disturbance, b.work_disturbance, e_scale),
            rel(
                mf.acceleration,
                ms.acceleration,
                ms.acceleration.abs().max(1.0),
            ),
        ] {
            worst = worst.max(d);
        }
    }
    assert_eq!(slow.quiet_periods, 0);
    (worst, fast.quiet_periods)
}

#[test]
fn quiet_periods_reproduce_the_substep_loop_on_the_paper_runs() {
    use crate::controller::Feedback;
    use crate::scenario::{paper, Surface};
    use crate::sim::Simulation;
    for surface in Surface::ALL {
        for feedback in [
            Feedback::Integral,
            Feedback::Velocity,
            Feedback::AccelVelocity,
        ] {
            let cfg = paper::<f64>(surface, feedback);
            let mut commands = std::vec::Vec::new();
            Simulation::new(&cfg)
                .unwrap()
                .run(|r| commands.push((r.output.command, 0.0)));
            let (worst, quiet) = quiet_against_loop(&cfg.plant, &commands);
            let share = quiet as f64 / commands.len() as f64;
            std::println!("{surface:?} {feedback:?}: {share:.3} quiet, worst {worst:e}");
            assert!(
                worst < 1e-9,
                "{surface:?} {feedback:?}: deviates by {worst:e}"
            );
            // The point of it: almost every period of a paper run is quiet.
            assert!(share > 0.8, "{surface:?} {feedback:?}: only {share} quiet");
        }
    }
}

#[test]
fn quiet_periods_never_cross_clamp_or_hide_a_peak() {
    // Bounces, a pull-off, friction and a disturbance: the loop sees crossings, clamped
    // exits and interior peaks, and the quiet path must step aside for each of them.
    let mut cfg = kv(5e4, 20.0);
    cfg.link.friction = 0.02;
    let commands: std::vec::Vec<(f64, f64)> = (0..1500)
        .map(|i| {
            let t = i as f64 * DT;
            let u = if (600..700).contains(&i) {
                -3.0
            } else {
                0.8 + 2.0 * (40.0 * t).sin()
            };
            (u, 0.1 * (13.0 * t).cos())
        })
        .collect();
    let (worst, quiet) = quiet_against_loop(&cfg, &commands);
    assert!(worst < 1e-9, "deviates by {worst:e}");
    assert!(quiet > 500, "{quiet} quiet periods");
    // Literal (pulling) surface and Hunt-Crossley (free flight only).
    for env in [
        Environment::kelvin_voigt(1e5, 30.0).literal(),
        Environment::hertz(3e6, 0.5),
    ] {
        let cfg = PlantConfig {
            environment: env,
            ..PlantConfig::default()
        };
        let (worst, quiet) = quiet_against_loop(&cfg, &commands);
        assert!(worst < 1e-9, "{env:?}: deviates by {worst:e}");
        assert!(quiet > 0, "{env:?}");
    }
}

#[test]
fn quiet_periods_match_the_loop_with_coarse_sub_steps_of_a_stiff_contact() {
    // A case proptest found: 7.9e6 N/m, undamped, two sub-steps, no command, only a
    // disturbance (whose work was once judged against a scale that left it out).
    let mut cfg = kv(10f64.powf(6.895883624853114), 0.0);
    cfg.substeps = 2;
    let commands: std::vec::Vec<(f64, f64)> =
        (0..300).map(|_| (0.0, -0.2948473934616721)).collect();
    let (worst, _) = quiet_against_loop(&cfg, &commands);
    assert!(worst < 1e-8, "deviates by {worst:e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Quiet periods agree with the sub-step loop across stiffness, damping, friction and
    /// inputs.
    #[test]
    fn quiet_periods_match_the_loop_everywhere(
        log_k in 3.0f64..7.0,
        b in 0.0f64..200.0,
        c in 0.0f64..0.05,
        u in -2.0f64..3.0,
        n in -0.5f64..0.5,
        substeps in 1u32..40,
    ) {
        let mut cfg = kv(10f64.powf(log_k), b);
        cfg.link.friction = c;
        cfg.substeps = substeps;
        prop_assume!(Plant::new(&cfg, DT).is_ok());
        let commands: std::vec::Vec<(f64, f64)> =
            (0..300).map(|i| (if i % 100 < 70 { u } else { -u }, n)).collect();
        let (worst, _) = quiet_against_loop(&cfg, &commands);
        prop_assert!(worst < 1e-8, "deviates by {:e}", worst);
    }
}

#[test]
fn quiet_periods_reproduce_the_loop_on_stiff_contacts() {
    // The benchmark grid's corners (benches/python/sweep_vs_numpy.py): at 2e5 N/m the contact
    // rings at 490 Hz, so a 1 ms period can hold a force maximum and a minimum and every peak
    // is stepped out sub-step by sub-step; at 1e5 N/m, 40 N s/m the controller's chatter puts
    // a tiny maximum inside most periods.
    use crate::controller::Feedback;
    use crate::scenario::{paper, Surface};
    use crate::sim::Simulation;
    for k in [5e4, 1e5, 2e5] {
        for b in [10.0, 40.0] {
            let mut cfg = paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
            cfg.plant.environment = Environment::kelvin_voigt(k, b);
            let mut commands = std::vec::Vec::new();
            Simulation::new(&cfg)
                .unwrap()
                .run(|r| commands.push((r.output.command, 0.0)));
            let (worst, quiet) = quiet_against_loop(&cfg.plant, &commands);
            assert!(worst < 1e-10, "k_e {k}, b_e {b}: deviates by {worst:e}");
            assert!(quiet > 900, "k_e {k}, b_e {b}: {quiet} quiet periods");
        }
    }
}
