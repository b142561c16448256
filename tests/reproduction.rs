//! The paper's claims, pinned against the calibrated model (docs/reproduction.md).
//! Each test names the figure whose claim it checks.

use contact_core::controller::Feedback;
use contact_core::metrics::{Report, Verdict};
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::Simulation;

fn run(surface: Surface, feedback: Feedback) -> Report<f64> {
    Simulation::new(&paper::<f64>(surface, feedback))
        .unwrap()
        .run(|_| {})
}

fn within(x: f64, target: f64, rel: f64) -> bool {
    (x - target).abs() <= rel * target
}

#[test]
fn fig4a_integral_only_sponge_is_unstable_near_14_9_hz() {
    let r = run(Surface::Sponge, Feedback::Integral);
    assert!(
        matches!(
            r.verdict,
            Verdict::Diverging | Verdict::SustainedOscillation
        ),
        "{r:?}"
    );
    let f = r.oscillation_hz.expect("an oscillation");
    assert!(within(f, 14.9, 0.10), "oscillation {f} Hz");
}

#[test]
fn fig4bc_integral_only_cardboard_and_steel_settle_after_73_and_100_hz_oscillation() {
    for (surface, hz) in [(Surface::Cardboard, 73.0), (Surface::Steel, 100.0)] {
        let r = run(surface, Feedback::Integral);
        assert_eq!(r.verdict, Verdict::Settled, "{surface:?}: {r:?}");
        let f = r.oscillation_hz.expect("an initial oscillation");
        assert!(
            within(f, hz, 0.10),
            "{surface:?}: oscillation {f} Hz, paper {hz} Hz"
        );
    }
}

#[test]
fn fig5_velocity_feedback_stabilises_the_sponge_but_not_the_hard_contacts() {
    let sponge = run(Surface::Sponge, Feedback::Velocity);
    assert_eq!(sponge.verdict, Verdict::Settled, "{sponge:?}");
    assert_eq!(sponge.bounces, 0);
    for surface in [Surface::Cardboard, Surface::Steel] {
        let r = run(surface, Feedback::Velocity);
        // Little effect on the high-frequency transition: it still bounces.
        assert!(r.bounces > 0, "{surface:?}: {r:?}");
    }
}

#[test]
fn fig7_acceleration_and_velocity_feedback_settle_everywhere_with_fewer_bounces() {
    for surface in Surface::ALL {
        let both = run(surface, Feedback::AccelVelocity);
        let vel = run(surface, Feedback::Velocity);
        assert_ne!(both.verdict, Verdict::Diverging, "{surface:?}: {both:?}");
        // The sponge's slow (3.4 Hz) transition enters the band only at 0.9 s of the 1 s run,
        // so its tail is still decaying there (sustained_oscillation, no settling time); given
        // another second it settles like the others.
        let both = if surface == Surface::Sponge {
            assert_eq!(both.verdict, Verdict::SustainedOscillation, "{both:?}");
            assert_eq!(both.settling_time, None, "{both:?}");
            let mut longer = paper::<f64>(surface, Feedback::AccelVelocity);
            longer.duration = 2.0;
            Simulation::new(&longer).unwrap().run(|_| {})
        } else {
            both
        };
        assert_eq!(both.verdict, Verdict::Settled, "{surface:?}: {both:?}");
        assert!(
            both.settling_time.is_some(),
            "{surface:?} settles: {both:?}"
        );
        assert!(
            both.bounces <= vel.bounces,
            "{surface:?}: {} vs {}",
            both.bounces,
            vel.bounces
        );
    }
    // Sponge and cardboard: damped almost completely, no bounce at all.
    for surface in [Surface::Sponge, Surface::Cardboard] {
        assert_eq!(
            run(surface, Feedback::AccelVelocity).bounces,
            0,
            "{surface:?}"
        );
    }
    // Steel: substantially reduced.
    let (both, vel) = (
        run(Surface::Steel, Feedback::AccelVelocity),
        run(Surface::Steel, Feedback::Velocity),
    );
    assert!(
        both.bounces * 2 <= vel.bounces,
        "steel {} vs {}",
        both.bounces,
        vel.bounces
    );
}

/// Peak deviation of f_f from f_d while the 50 ms pulse is on and 100 ms after.
fn pulse_response(surface: Surface, feedback: Feedback) -> f64 {
    let cfg = pulse::<f64>(surface, feedback);
    let p = cfg.force.pulse.unwrap();
    let mut dev: f64 = 0.0;
    Simulation::new(&cfg).unwrap().run(|r| {
        if r.t >= p.start && r.t < p.start + p.duration + 0.1 {
            dev = dev.max((r.measurement.force - cfg.force.f_d).abs());
        }
    });
    dev
}

/// Disagreement with the paper (docs/reproduction.md, Figs. 9-10): in this model the G_f torque
/// enters where the acceleration loop acts, and in a stiff contact the environment, not the
/// inertia the acceleration loop adds, carries it; so the pulse reaches f_f about equally with
/// and without acceleration feedback. Pinned so a change in the model is noticed; both
/// configurations track the pulse and return to f_d.
#[test]
fn figs9_10_pulse_passes_about_equally_with_and_without_acceleration_feedback() {
    for surface in [Surface::Steel, Surface::Sponge] {
        let both = pulse_response(surface, Feedback::AccelVelocity);
        let vel = pulse_response(surface, Feedback::Velocity);
        assert!(
            vel > 0.3 * 2.9,
            "{surface:?}: the pulse shows in f_f: {vel} N"
        );
        assert!(
            (both - vel).abs() < 0.25 * vel,
            "{surface:?}: both {both} N, velocity only {vel} N"
        );
        for feedback in [Feedback::Velocity, Feedback::AccelVelocity] {
            let r = Simulation::new(&pulse::<f64>(surface, feedback))
                .unwrap()
                .run(|_| {});
            assert_ne!(
                r.verdict,
                Verdict::Diverging,
                "{surface:?} {feedback:?}: {r:?}"
            );
        }
    }
}
