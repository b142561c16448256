use super::*;

const DT: f64 = 1e-3;
const F_D: f64 = 2.9;
const KIN: Kinematics = Kinematics {
    link_length: 0.31,
    tachometer_gain: 1.0,
};

fn controller(feedback: Feedback) -> Controller<f64> {
    Controller::new(&ControllerConfig::paper(feedback, F_D), &KIN, DT).unwrap()
}

fn m(position: f64, velocity: f64, acceleration: f64, force: f64) -> Measurement<f64> {
    Measurement {
        position,
        velocity,
        acceleration,
        force,
    }
}

#[test]
fn switches_follow_the_paper() {
    for fb in Feedback::ALL {
        assert_eq!(
            Switches::for_mode(true, fb),
            Switches {
                k1: false,
                k2: true,
                k3: true
            }
        );
    }
    assert_eq!(
        Switches::for_mode(false, Feedback::Integral),
        Switches {
            k1: true,
            k2: false,
            k3: false
        }
    );
    assert_eq!(
        Switches::for_mode(false, Feedback::Velocity),
        Switches {
            k1: true,
            k2: false,
            k3: true
        }
    );
    assert_eq!(
        Switches::for_mode(false, Feedback::AccelVelocity),
        Switches {
            k1: true,
            k2: false,
            k3: true
        }
    );
}

#[test]
fn free_motion_reference_advances_at_the_approach_speed() {
    let mut c = controller(Feedback::Velocity);
    let omega = 0.195 / KIN.link_length;
    let mut theta = 0.0;
    let mut last = None;
    for _ in 0..100 {
        let out = c.update(&m(theta, omega, 0.0, 0.0), F_D);
        assert_eq!(out.mode, Mode::Free);
        assert_eq!(out.terms.u_f, 0.0, "K1 is open in free motion");
        last = Some(out);
        theta += omega * DT;
    }
    let out = last.unwrap();
    // Tracking the ramp exactly: zero position error, zero velocity error, no command.
    assert!((out.terms.theta_ref - (theta - omega * DT)).abs() < 1e-12);
    assert!(out.command.abs() < 1e-9, "command {}", out.command);
    // Moving too slowly gives a command toward the surface.
    let out = c.update(&m(theta, 0.5 * omega, 0.0, 0.0), F_D);
    assert!(out.command > 0.0);
}

fn steady_command_then_contact(feedback: Feedback) -> (Controller<f64>, f64) {
    let mut c = controller(feedback);
    // Free motion lagging behind the reference builds a non-zero command.
    let mut prev = 0.0;
    for k in 0..50 {
        prev = c
            .update(&m(0.0, 0.3 * k as f64 / 50.0, 0.1, 0.0), F_D)
            .command;
    }
    (c, prev)
}

#[test]
fn contact_switch_is_bumpless_and_reported() {
    for fb in Feedback::ALL {
        let (mut c, prev) = steady_command_then_contact(fb);
        assert!(
            prev.abs() > 1.0,
            "{fb:?}: test needs a non-trivial command, got {prev}"
        );
        let out = c.update(&m(0.0, 0.3, 0.1, 0.35), F_D);
        let ev = out.event.expect("contact event");
        assert_eq!(
            (ev.from, ev.to, ev.cause),
            (Mode::Free, Mode::Transition, Cause::Contact)
        );
        assert_eq!(ev.tick, 50);
        assert!(
            (out.command - prev).abs() < 1e-9 * prev.abs().max(1.0),
            "{fb:?}: step {} -> {}",
            prev,
            out.command
        );
        // The next tick moves on smoothly from there (the force law is now in charge).
        let next = c.update(&m(0.0, 0.3, 0.1, 0.5), F_D);
        assert_eq!(next.mode, Mode::Transition);
        // The velocity law now loses its reference and moves on, but continuously.
        assert!(
            (next.command - out.command).abs() < 0.5 * prev.abs().max(1.0),
            "{fb:?}: {prev} {} {}",
            out.command,
            next.command
        );
    }
}

#[test]
fn contact_loss_switch_is_bumpless_and_reapproaches() {
    for fb in Feedback::ALL {
        let (mut c, _) = steady_command_then_contact(fb);
        let mut prev = c.update(&m(0.0, 0.1, 0.0, 1.0), F_D).command;
        for _ in 0..5 {
            prev = c.update(&m(0.0, 0.0, 0.0, 0.1), F_D).command;
        }
        let out = c.update(&m(0.0, 0.0, 0.0, 0.1), F_D);
        let ev = out.event.expect("loss event");
        assert_eq!(
            (ev.from, ev.to, ev.cause),
            (Mode::Transition, Mode::Free, Cause::ContactLost)
        );
        assert!(
            (out.command - prev).abs() < 1e-9 * prev.abs().max(1.0),
            "{fb:?}: step {} -> {}",
            prev,
            out.command
        );
        assert_eq!(out.terms.u_f, 0.0);
    }
}

#[test]
fn integral_only_opens_k3_in_contact() {
    let (mut c, _) = steady_command_then_contact(Feedback::Integral);
    c.update(&m(0.0, 0.3, 0.0, 0.35), F_D);
    let out = c.update(&m(0.0, 5.0, 100.0, 0.5), F_D);
    assert_eq!((out.terms.u_v, out.terms.u_a), (0.0, 0.0));
    // With feedback connected the same state produces feedback terms.
    let (mut c, _) = steady_command_then_contact(Feedback::AccelVelocity);
    c.update(&m(0.0, 0.3, 0.0, 0.35), F_D);
    let out = c.update(&m(0.0, 5.0, 100.0, 0.5), F_D);
    assert!(out.terms.u_a != 0.0 && out.terms.u_v != 0.0);
}

#[test]
fn post_contact_after_settling() {
    let mut c = controller(Feedback::AccelVelocity);
    c.update(&m(0.0, 0.0, 0.0, 1.0), F_D);
    let mut event = None;
    for _ in 0..30 {
        let out = c.update(&m(0.0, 0.0, 0.0, F_D), F_D);
        event = event.or(out.event);
    }
    let ev = event.expect("settled event");
    assert_eq!(
        (ev.from, ev.to, ev.cause),
        (Mode::Transition, Mode::PostContact, Cause::Settled)
    );
    assert_eq!(c.mode(), Mode::PostContact);
}

#[test]
fn non_finite_sensor_gives_zero_command_and_latched_fault() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for field in 0..5 {
            let (mut c, _) = steady_command_then_contact(Feedback::AccelVelocity);
            let mut meas = m(0.0, 0.1, 0.0, 1.0);
            let mut f_d = F_D;
            match field {
                0 => meas.position = bad,
                1 => meas.velocity = bad,
                2 => meas.acceleration = bad,
                3 => meas.force = bad,
                _ => f_d = bad,
            }
            let out = c.update(&meas, f_d);
            assert_eq!(out.command, 0.0);
            assert_eq!(out.mode, Mode::Fault);
            assert_eq!(out.event.map(|e| e.cause), Some(Cause::NonFiniteSensor));
            // Latched: good data does not bring it back ...
            let out = c.update(&m(0.0, 0.0, 0.0, 1.0), F_D);
            assert_eq!((out.command, out.mode, out.event), (0.0, Mode::Fault, None));
            // ... only a reset does.
            c.reset();
            assert_eq!(c.update(&m(0.0, 0.0, 0.0, 0.0), F_D).mode, Mode::Free);
        }
    }
}

#[test]
fn saturation_with_anti_windup() {
    let mut cfg = ControllerConfig::paper(Feedback::Integral, F_D);
    cfg.command_min = -2.0;
    cfg.command_max = 2.0;
    let run = |cfg: &ControllerConfig| {
        let mut c: Controller<f64> = Controller::new(cfg, &KIN, DT).unwrap();
        c.update(&m(0.0, 0.0, 0.0, 0.35), F_D);
        // A long time with a large positive error: the command sits at the limit.
        for _ in 0..2000 {
            let out = c.update(&m(0.0, 0.0, 0.0, 0.3), F_D);
            assert!(out.command <= cfg.command_max && out.command >= cfg.command_min);
        }
        // Then the force overshoots: count the ticks until the command leaves the limit.
        (1..)
            .take(5000)
            .find(|_| c.update(&m(0.0, 0.0, 0.0, 5.0), F_D).command < 2.0f64.min(cfg.command_max))
            .unwrap_or(5000)
    };
    let with = run(&cfg);
    assert!(
        with <= 2,
        "anti-windup: leaves saturation at once, took {with} ticks"
    );
    // Reference: an integrator that kept winding would need about 2000 * 2.6 / 2.1 ticks.
    let mut wide = cfg;
    wide.command_max = 1e9;
    wide.command_min = -1e9;
    assert!(run(&wide) > 100);
}

#[test]
fn validation_names_the_parameter() {
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.command_min = 1.0;
    cfg.command_max = -1.0;
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::Unordered {
            param: "command_limits"
        }
    );
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.prewarp_hz = Some(500.0);
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::AboveNyquist {
            param: "prewarp_hz"
        }
    );
    let cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, 0.0).unwrap_err().param(),
        "dt"
    );
    let bad = Kinematics {
        link_length: 0.0,
        ..KIN
    };
    assert_eq!(
        Controller::<f64>::new(&cfg, &bad, DT).unwrap_err(),
        Error::NotPositive {
            param: "link_length"
        }
    );
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.approach_speed = -0.1;
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::Negative {
            param: "approach_speed"
        }
    );
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.mode.epsilon = -0.3;
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::NotPositive { param: "epsilon" }
    );
    assert_eq!(
        Laws::analytic(f64::NAN, 1.0, 1.0, 1.0).unwrap_err(),
        Error::NonFinite { param: "k_f" }
    );
    assert_eq!(
        Laws::analytic(1.0, 1.0, -1.0, 1.0).unwrap_err(),
        Error::Negative { param: "k_v" }
    );
}

#[test]
fn f32_and_f64_agree() {
    let cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    let mut a: Controller<f64> = Controller::new(&cfg, &KIN, DT).unwrap();
    let mut b: Controller<f32> = Controller::new(&cfg, &KIN, DT).unwrap();
    for k in 0..300 {
        let t = k as f64 * DT;
        let f = if k < 20 {
            0.0
        } else {
            F_D * (1.0 - (-(t - 0.02) * 30.0).exp())
        };
        let ma = m(0.6 * t, 0.6, 0.0, f);
        let mb = Measurement {
            position: ma.position as f32,
            velocity: 0.6f32,
            acceleration: 0.0f32,
            force: f as f32,
        };
        let (oa, ob) = (a.update(&ma, F_D), b.update(&mb, F_D as f32));
        assert_eq!(oa.mode, ob.mode);
        assert!(
            (oa.command - ob.command as f64).abs() <= 1e-3 * oa.command.abs().max(1.0),
            "tick {k}"
        );
    }
}

#[test]
fn laws_presets() {
    let p = Laws::paper();
    assert_eq!(p.g_a.den, [1.0, 249.0, 6570.0]);
    assert_eq!(p.g_v.num, [0.0, 0.0, 4100.0]);
    let a = Laws::paper_analytic();
    assert_eq!(a.g_v.num[2], 4100.0 / 75.0);
    assert_eq!(a.g_a.den, [0.0, 1.0, 0.0]);
}

#[test]
fn readings_outside_their_range_fault_as_a_sensor() {
    // A huge but finite force in contact: a sensor fault, never a command of -4e306.
    let (mut c, _) = steady_command_then_contact(Feedback::AccelVelocity);
    c.update(&m(0.0, 0.1, 0.0, 1.0), F_D);
    let out = c.update(&m(0.0, 0.1, 0.0, 1.7e308), F_D);
    assert_eq!((out.command, out.mode), (0.0, Mode::Fault));
    assert_eq!(out.event.map(|e| e.cause), Some(Cause::SensorOutOfRange));
    for _ in 0..200 {
        assert_eq!(c.update(&m(0.0, 0.0, 0.0, 1.0), F_D).command, 0.0);
    }
    assert_eq!(c.fault().map(|e| e.cause), Some(Cause::SensorOutOfRange));
    c.reset();
    assert_eq!(c.fault(), None);

    // With limits +-10, one velocity of 1e200 no longer pins the command at the limit.
    let mut cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    cfg.command_min = -10.0;
    cfg.command_max = 10.0;
    let mut c: Controller<f64> = Controller::new(&cfg, &KIN, DT).unwrap();
    c.update(&m(0.0, 0.0, 0.0, 1.0), F_D);
    let out = c.update(&m(0.0, 1e200, 0.0, 1.0), F_D);
    assert_eq!(out.event.map(|e| e.cause), Some(Cause::SensorOutOfRange));
    assert_eq!(out.command, 0.0);

    // Each sensor's own limit, and f_d against the force range.
    cfg.sensor_range = SensorRange {
        position: 1.0,
        velocity: 2.0,
        acceleration: 3.0,
        force: 4.0,
    };
    for (k, (meas, f_d)) in [
        (m(1.5, 0.0, 0.0, 0.0), F_D),
        (m(0.0, -2.5, 0.0, 0.0), F_D),
        (m(0.0, 0.0, 3.5, 0.0), F_D),
        (m(0.0, 0.0, 0.0, 4.5), F_D),
        (m(0.0, 0.0, 0.0, 0.0), 4.5),
    ]
    .into_iter()
    .enumerate()
    {
        let mut c: Controller<f64> = Controller::new(&cfg, &KIN, DT).unwrap();
        let ok = c.update(&m(0.9, 1.9, -2.9, 3.9), F_D);
        assert_ne!(ok.mode, Mode::Fault, "case {k}: inside the range");
        let out = c.update(&meas, f_d);
        assert_eq!(out.mode, Mode::Fault, "case {k}");
        assert_eq!(out.event.map(|e| e.cause), Some(Cause::SensorOutOfRange));
    }
}

#[test]
fn an_overflowing_command_is_its_own_fault_even_when_limited() {
    // A position gain so large that the free-motion command overflows; with limits the
    // clamp would hide it, but a non-finite term is a fault whatever the limits.
    for limit in [f64::INFINITY, 10.0] {
        let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
        cfg.laws.g_p = crate::filter::TransferFunction::gain(1e306);
        cfg.command_min = -limit;
        cfg.command_max = limit;
        let mut c: Controller<f64> = Controller::new(&cfg, &KIN, DT).unwrap();
        let mut seen = None;
        c.update(&m(0.0, 0.0, 0.0, 0.0), F_D);
        for k in 0..100 {
            // A position error of 1e3 rad times 1e306 overflows.
            let out = c.update(&m(-1e3, 0.0, 0.0, 0.0), F_D);
            assert!(out.command.is_finite());
            if out.mode == Mode::Fault {
                seen = seen.or(out.event.map(|e| (k, e.cause)));
            } else {
                assert!(out.terms.unsaturated.is_finite(), "tick {k}");
            }
        }
        let (_, cause) = seen.expect("the overflow faults");
        assert_eq!(cause, Cause::NonFiniteCommand, "limit {limit}");
        assert_eq!(c.fault().map(|e| e.cause), Some(Cause::NonFiniteCommand));
    }
}

#[test]
fn f32_designs_that_do_not_fit_are_construction_errors_naming_the_law() {
    let mut cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    cfg.laws.g_a = ContinuousLaw::named("g_a.num", "g_a.den", &[1e45], &[1.0, 1.0]).unwrap();
    assert!(Controller::<f64>::new(&cfg, &KIN, DT).is_ok());
    assert_eq!(
        Controller::<f32>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::NonFinite { param: "g_a.num" }
    );
    // A design that overflows even in f64 names the law's polynomial, not dt.
    let mut cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    cfg.laws.g_v =
        ContinuousLaw::named("g_v.num", "g_v.den", &[1e308, 1e308], &[1.0, 1e308]).unwrap();
    assert_eq!(
        Controller::<f64>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::NonFinite { param: "g_v.num" }
    );
    // A sensor range beyond f32, and an approach rate beyond it.
    let mut cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    cfg.sensor_range.force = 1e300;
    assert_eq!(
        Controller::<f32>::new(&cfg, &KIN, DT).unwrap_err(),
        Error::NonFinite {
            param: "sensor_range.force"
        }
    );
    let cfg = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    let tiny = Kinematics {
        link_length: 1e-300,
        ..KIN
    };
    assert_eq!(
        Controller::<f32>::new(&cfg, &tiny, DT).unwrap_err(),
        Error::NonFinite {
            param: "link_length"
        }
    );
}

#[test]
fn command_limits_errors_name_the_limit_set() {
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.command_max = f64::NEG_INFINITY;
    assert_eq!(
        cfg.validate(),
        Err(Error::OutOfRange {
            param: "command_max"
        })
    );
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.command_min = f64::INFINITY;
    assert_eq!(
        cfg.validate(),
        Err(Error::OutOfRange {
            param: "command_min"
        })
    );
    let mut cfg = ControllerConfig::paper(Feedback::Velocity, F_D);
    cfg.sensor_range.velocity = f64::INFINITY;
    assert_eq!(
        cfg.validate(),
        Err(Error::NonFinite {
            param: "sensor_range.velocity"
        })
    );
    cfg.sensor_range.velocity = 0.0;
    assert_eq!(
        cfg.validate(),
        Err(Error::NotPositive {
            param: "sensor_range.velocity"
        })
    );
}

mod random {
    use super::*;
    use proptest::prelude::*;

    /// A reading anywhere from zero to the extremes of f64, either sign, or not finite.
    fn reading() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -3.0..3.0f64,
            4 => (-300.0..308.0f64, any::<bool>())
                .prop_map(|(e, neg)| if neg { -(10f64.powf(e)) } else { 10f64.powf(e) }),
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::MAX),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Outside Fault every term is finite and the command within the limits; in Fault the
        /// command is zero; a fault names a sensor cause when the reading was bad.
        #[test]
        fn no_tick_acts_on_a_non_finite_term(
            ticks in proptest::collection::vec(
                (reading(), reading(), reading(), reading(), prop_oneof![3 => Just(F_D), 1 => reading()]),
                1..64,
            ),
            feedback in prop::sample::select(Feedback::ALL.to_vec()),
            limited in any::<bool>(),
        ) {
            let mut cfg = ControllerConfig::paper(feedback, F_D);
            if limited {
                cfg.command_min = -10.0;
                cfg.command_max = 10.0;
            }
            let mut c: Controller<f64> = Controller::new(&cfg, &KIN, DT).unwrap();
            for (p, v, a, f, f_d) in ticks {
                let was_fault = c.mode() == Mode::Fault;
                let out = c.update(&m(p, v, a, f), f_d);
                prop_assert!(out.command.is_finite());
                if out.mode == Mode::Fault {
                    prop_assert_eq!(out.command, 0.0);
                    if let Some(e) = out.event {
                        prop_assert!(!was_fault);
                        prop_assert!(e.cause.is_fault());
                        let bad = [p, v, a, f].iter().any(|x| x.abs() > 1e6) || f_d.abs() > 1e6
                            || [p, v, a, f, f_d].iter().any(|x| x.is_nan());
                        prop_assert_eq!(bad, e.cause != Cause::NonFiniteCommand);
                    }
                } else {
                    let t = out.terms;
                    for x in [t.u_f, t.u_p, t.u_v, t.u_a, t.theta_ref, t.unsaturated] {
                        prop_assert!(x.is_finite());
                    }
                    prop_assert!(out.command >= cfg.command_min && out.command <= cfg.command_max);
                }
            }
        }
    }
}

/// A controller restored from a saved state continues bit for bit, in every mode (through
/// contact, settling, post-contact with a post-contact gain, contact loss and a fault).
#[test]
fn a_restored_state_continues_bit_for_bit() {
    for fb in Feedback::ALL {
        let mut config = ControllerConfig::paper(fb, F_D);
        config.post_contact_gain = 0.5;
        // An impact phase too, so its counter and peak force are in the state mid-phase.
        config.mode.impact_duration = 3e-3;
        config.impact_gain = 1.5;
        config.impact_release = 5e-3;
        config.gain_window = 30e-3;
        config.loop_gain = 0.3;
        config.loop_momentum = 0.01;
        config.stopped_gain = 1.5;
        let mut a = Controller::new(&config, &KIN, DT).unwrap();
        let force = |k: usize| match k {
            0..=20 => 0.0,
            21..=120 => F_D,
            121..=140 => 0.0,
            141..=200 => 1.5 * F_D,
            _ => f64::NAN,
        };
        let mut saw = [false; 4];
        for k in 0..210 {
            let reading = m(1e-4 * k as f64, 0.1, -0.2, force(k));
            let mut b = Controller::new(&config, &KIN, DT).unwrap();
            b.restore(&a.state());
            assert_eq!(b.state(), a.state());
            let (oa, ob) = (a.update(&reading, F_D), b.update(&reading, F_D));
            assert_eq!(
                oa.command.to_bits(),
                ob.command.to_bits(),
                "{fb:?} tick {k}"
            );
            assert_eq!((oa.mode, oa.event), (ob.mode, ob.event));
            assert_eq!(a.state(), b.state());
            saw[oa.mode.code() as usize] = true;
        }
        assert_eq!(saw, [true; 4], "{fb:?}: every mode visited");
    }
}

fn impact_config(feedback: Feedback, ticks: f64, gain: f64) -> ControllerConfig {
    let mut config = ControllerConfig::paper(feedback, F_D);
    config.mode.impact_duration = ticks * DT;
    config.impact_gain = gain;
    config.impact_threshold = 1.0;
    config.impact_release = 2.0 * DT;
    config.command_min = -200.0;
    config.command_max = 200.0;
    config
}

/// Two controllers, with a 3-tick impact phase of push gain 2 and without any push, after 20
/// ticks of the same free motion: the next tick is the first in contact.
fn approached_with_and_without_push(feedback: Feedback) -> (Controller<f64>, Controller<f64>) {
    let with = impact_config(feedback, 3.0, 2.0);
    let without = ControllerConfig {
        impact_gain: 0.0,
        ..with
    };
    let mut a = Controller::new(&with, &KIN, DT).unwrap();
    let mut b = Controller::new(&without, &KIN, DT).unwrap();
    let free = m(0.0, 0.3, 0.0, 0.0);
    for _ in 0..20 {
        a.update(&free, F_D);
        b.update(&free, F_D);
    }
    (a, b)
}

#[test]
fn impact_phase_adds_a_push_on_the_peak_force_then_releases_it() {
    for fb in Feedback::ALL {
        let (mut a, mut b) = approached_with_and_without_push(fb);
        // The impact: the force rises over two samples and falls on the third, then rests.
        let forces = [1.5, 4.0, 3.0, 3.0, 3.0, 3.0];
        let decay = (-0.5f64).exp();
        let pushes = [
            1.0,
            6.0,
            6.0,
            6.0 * decay,
            6.0 * decay * decay,
            6.0 * decay.powi(3),
        ];
        for (k, f) in forces.into_iter().enumerate() {
            let r = m(0.01, 0.03 * k as f64, 0.0, f);
            let (oa, ob) = (a.update(&r, F_D), b.update(&r, F_D));
            assert_eq!(oa.mode, Mode::Transition);
            assert_eq!(oa.event.is_some(), k == 0, "{fb:?}: the contact event only");
            let t = oa.terms;
            let sum = t.u_f + t.u_p + t.u_v + t.u_a;
            assert!(
                (sum - t.unsaturated).abs() < 1e-9,
                "{fb:?}: the terms sum to the command"
            );
            // The push rides on the same laws: the difference is the push alone.
            assert!(
                (oa.command - ob.command - pushes[k]).abs() < 1e-9,
                "{fb:?} tick {k}: {} - {} against {}",
                oa.command,
                ob.command,
                pushes[k]
            );
        }
        // A push fills the command up to its upper limit and no further.
        let mut c = Controller::new(&impact_config(fb, 2.0, 1000.0), &KIN, DT).unwrap();
        c.update(&m(0.0, 0.3, 0.0, 0.0), F_D);
        let out = c.update(&m(0.0, 0.3, 0.0, 5.0), F_D);
        let u = out.terms.unsaturated;
        assert!(u <= 200.0 && u > 200.0 - 1e-9, "{fb:?}: {u}");
        assert_eq!(out.command, u);
    }
}

#[test]
fn impact_push_is_armed_by_the_first_sample_in_contact() {
    // The first sample in contact below the threshold: no push for the whole contact, even
    // when the force exceeds the threshold later in the impact phase.
    for fb in Feedback::ALL {
        let (mut a, mut b) = approached_with_and_without_push(fb);
        for (k, f) in [0.5, 4.0, 6.0, 3.0, 3.0].into_iter().enumerate() {
            let r = m(0.01, 0.03 * k as f64, 0.0, f);
            let (oa, ob) = (a.update(&r, F_D), b.update(&r, F_D));
            assert_eq!(
                oa.command.to_bits(),
                ob.command.to_bits(),
                "{fb:?} tick {k}"
            );
        }
    }
}

#[test]
fn without_an_impact_phase_the_push_changes_nothing() {
    // The impact gains alone (no impact_duration) leave every tick bit for bit as the paper's.
    for fb in Feedback::ALL {
        let off = impact_config(fb, 0.0, 3.0);
        let plain = ControllerConfig {
            impact_gain: 0.0,
            impact_threshold: 0.0,
            impact_release: 0.0,
            ..off
        };
        let mut a = Controller::new(&plain, &KIN, DT).unwrap();
        let mut b = Controller::new(&off, &KIN, DT).unwrap();
        for k in 0..200 {
            let f = if k < 30 {
                0.0
            } else {
                F_D * (1.0 + 0.3 * ((k as f64) * 0.7).sin())
            };
            let r = m(1e-4 * k as f64, 0.2, -1.0, f);
            let (oa, ob) = (a.update(&r, F_D), b.update(&r, F_D));
            assert_eq!(
                oa.command.to_bits(),
                ob.command.to_bits(),
                "{fb:?} tick {k}"
            );
        }
    }
}

#[test]
fn impact_settings_are_validated_by_name() {
    for (name, set) in [
        (
            "impact_gain",
            (|c: &mut ControllerConfig| c.impact_gain = f64::NAN) as fn(&mut ControllerConfig),
        ),
        ("impact_threshold", |c: &mut ControllerConfig| {
            c.impact_threshold = f64::INFINITY
        }),
        ("impact_release", |c: &mut ControllerConfig| {
            c.impact_release = -1.0
        }),
    ] {
        let mut config = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
        set(&mut config);
        assert_eq!(
            Controller::<f64>::new(&config, &KIN, DT)
                .unwrap_err()
                .param(),
            name
        );
    }
}

fn estimating(window_ticks: f64, loop_gain: f64, momentum: f64) -> ControllerConfig {
    let mut config = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
    config.gain_window = window_ticks * DT;
    config.loop_gain = loop_gain;
    config.loop_momentum = momentum;
    config
}

/// Ticks of free motion, then contact with a force that answers the applied command at rest
/// with the gain `p` (`f_k = p u_(k-1)`) and the tip stopped; the factor after `ticks`.
fn factor_on_a_rig(config: &ControllerConfig, p: f64, ticks: usize) -> (f64, Vec<f64>) {
    let mut c = Controller::new(config, &KIN, DT).unwrap();
    let v_ref = 0.195 / KIN.link_length;
    let mut u = 0.0;
    for _ in 0..30 {
        u = c.update(&m(0.0, v_ref, 0.0, 0.0), F_D).command;
    }
    let mut factors = vec![];
    for _ in 0..ticks {
        let f = (p * u).max(0.5);
        u = c.update(&m(0.0, 0.0, 0.0, f), F_D).command;
        factors.push(c.loop_gain_factor());
    }
    (c.loop_gain_factor(), factors)
}

#[test]
fn loop_gain_estimate_is_the_momentum_balance_over_the_window() {
    // No momentum term: the factor is the nominal gain over the force per applied command.
    for p in [0.6, 1.0, 1.5] {
        let (factor, factors) = factor_on_a_rig(&estimating(10.0, 1.0, 0.0), p, 30);
        // The force answers max(p u, 0.5), so the estimate is near 1/p, not exact.
        assert!((factor * p - 1.0).abs() < 0.25, "p {p}: factor {factor}");
        // 1 until the window's last tick, then held.
        assert!(factors[..9].iter().all(|&x| x == 1.0), "{factors:?}");
        assert!(factors[9..].iter().all(|&x| x == factor), "{factors:?}");
    }
    // The momentum term takes the tip's lost approach momentum off the sensed impulse: with
    // it, a larger momentum per tachometer unit means less impulse from the command, a
    // smaller estimated gain and a larger factor.
    let (plain, _) = factor_on_a_rig(&estimating(10.0, 1.0, 0.0), 1.0, 12);
    let (with, _) = factor_on_a_rig(&estimating(10.0, 1.0, 0.001), 1.0, 12);
    assert!(with > plain, "{with} {plain}");
}

#[test]
fn loop_gain_factor_stays_within_a_factor_of_two() {
    let (low, _) = factor_on_a_rig(&estimating(5.0, 1.0, 0.0), 10.0, 6);
    let (high, _) = factor_on_a_rig(&estimating(5.0, 1.0, 0.0), 0.01, 6);
    assert_eq!((low, high), (0.5, 2.0));
    // No estimate configured: 1, and every tick as without the fields.
    let (none, _) = factor_on_a_rig(&estimating(0.0, 1.0, 0.3), 3.0, 20);
    assert_eq!(none, 1.0);
}

/// Free motion, then contact with the force answering the applied command (`f_k = u_(k-1)`)
/// and the tachometer reading `velocity` (0: the surface stopped the tip); the loop-gain and
/// transition factors after `ticks`.
fn factors_at_speed(config: &ControllerConfig, velocity: f64, ticks: usize) -> (f64, f64) {
    let mut c = Controller::new(config, &KIN, DT).unwrap();
    let v_ref = 0.195 / KIN.link_length;
    let mut u = 0.0;
    for _ in 0..30 {
        u = c.update(&m(0.0, v_ref, 0.0, 0.0), F_D).command;
    }
    for _ in 0..ticks {
        u = c.update(&m(0.0, velocity, 0.0, u.max(0.5)), F_D).command;
    }
    (c.loop_gain_factor(), c.transition_gain_factor())
}

#[test]
fn the_stopped_gain_acts_only_where_the_window_saw_the_tip_stop() {
    let mut config = estimating(10.0, 1.0, 0.0);
    config.stopped_gain = 1.5;
    let v_ref = 0.195 / KIN.link_length;
    // Before the window's end: 1; after it, on a surface that stopped the tip: the estimate's
    // factor times the stopped gain.
    assert_eq!(factors_at_speed(&config, 0.0, 9), (1.0, 1.0));
    let (factor, transition) = factors_at_speed(&config, 0.0, 12);
    assert_eq!(transition, factor * 1.5);
    // Still moving at more than half the approach speed (a soft surface yielding): none.
    let (factor, transition) = factors_at_speed(&config, 0.6 * v_ref, 12);
    assert_eq!(transition, factor);
    let (factor, transition) = factors_at_speed(&config, 0.4 * v_ref, 12);
    assert_eq!(transition, factor * 1.5);
    // Without an estimate the stopped gain does nothing.
    let mut off = config;
    off.gain_window = 0.0;
    assert_eq!(factors_at_speed(&off, 0.0, 20), (1.0, 1.0));
}

#[test]
fn loop_gain_settings_are_validated_by_name() {
    for (name, set) in [
        (
            "gain_window",
            (|c: &mut ControllerConfig| c.gain_window = -1.0) as fn(&mut ControllerConfig),
        ),
        ("loop_gain", |c: &mut ControllerConfig| {
            c.loop_gain = f64::NAN
        }),
        ("loop_momentum", |c: &mut ControllerConfig| {
            c.loop_momentum = f64::INFINITY
        }),
        ("stopped_gain", |c: &mut ControllerConfig| {
            c.stopped_gain = 0.0
        }),
        ("stopped_gain", |c: &mut ControllerConfig| {
            c.stopped_gain = f64::NAN
        }),
    ] {
        let mut config = ControllerConfig::paper(Feedback::AccelVelocity, F_D);
        set(&mut config);
        assert_eq!(
            Controller::<f64>::new(&config, &KIN, DT)
                .unwrap_err()
                .param(),
            name
        );
    }
}
