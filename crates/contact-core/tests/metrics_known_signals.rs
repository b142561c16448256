//! Metrics against synthetic signals whose answers are known in closed form: damped sines,
//! second-order step responses, bounces of known duration, offsets, seeded noise, growing and
//! constant oscillations, and energy terms.

use contact_core::metrics::{EnergyTerms, Metrics, MetricsConfig, Report, Sample, Verdict};
use contact_core::rng::Noise;
use contact_core::Error;
use core::f64::consts::PI;
use proptest::prelude::*;

const DT: f64 = 1e-3;
const F_D: f64 = 2.9;

/// Runs `n` samples of `force(t)` (with `in_contact(t, f)`) through fresh default metrics.
fn run(n: usize, force: impl Fn(f64) -> f64, in_contact: impl Fn(f64, f64) -> bool) -> Report<f64> {
    let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    for i in 0..n {
        let t = i as f64 * DT;
        let f = force(t);
        m.update(&Sample {
            t,
            force: f,
            force_desired: F_D,
            in_contact: in_contact(t, f),
            energy: None,
        });
    }
    m.report()
}

fn always(_: f64, _: f64) -> bool {
    true
}

/// f = f_d + A e^{-zeta w t} sin(w_d t), w = 2 pi fr, from t = 0 (in contact throughout).
fn damped_sine(fr: f64, zeta: f64, amp: f64) -> impl Fn(f64) -> f64 {
    let w = 2.0 * PI * fr;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    move |t| F_D + amp * (-zeta * w * t).exp() * (wd * t).sin()
}

#[test]
fn damped_sines_give_frequency_damping_and_settling() {
    let cases = [
        (14.9, 0.02),
        (14.9, 0.1),
        (14.9, 0.3),
        (73.0, 0.02),
        (73.0, 0.1),
        (73.0, 0.3),
        (100.0, 0.02),
        (100.0, 0.1),
        (100.0, 0.3),
    ];
    let amp = F_D;
    let band = 0.05 * F_D;
    let (mut worst_f, mut worst_z, mut worst_ts) = (0.0f64, 0.0f64, 0.0f64);
    for (fr, zeta) in cases {
        let (fr, zeta): (f64, f64) = (fr, zeta);
        let w = 2.0 * PI * fr;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let t_env = (amp / band).ln() / (zeta * w);
        let n = ((t_env + 0.5) / DT) as usize;
        let r = run(n, damped_sine(fr, zeta, amp), always);
        let f = r.oscillation_hz.expect("frequency");
        let z = r.damping_ratio.expect("damping");
        let ts = r.settling_time.expect("settling");
        let ef = f / (wd / (2.0 * PI)) - 1.0;
        let ez = z / zeta - 1.0;
        // The last band crossing lies within half a period before the envelope bound.
        let half = PI / wd;
        eprintln!(
            "damped sine {fr} Hz zeta {zeta}: f err {:+.3} %, zeta err {:+.2} %, settling {ts:.4} s vs envelope {t_env:.4} s (half period {half:.4})",
            ef * 100.0,
            ez * 100.0
        );
        assert!(ef.abs() < 0.02, "{fr} Hz zeta {zeta}: f = {f}");
        assert!(ez.abs() < 0.10, "{fr} Hz zeta {zeta}: zeta = {z}");
        assert!(
            ts <= t_env + DT && ts >= t_env - half - DT,
            "{fr} Hz zeta {zeta}: ts = {ts}, envelope {t_env}"
        );
        assert_eq!(r.verdict, Verdict::Settled, "{fr} Hz zeta {zeta}");
        assert_eq!(r.bounces, 0);
        assert_eq!(r.first_contact, Some(0.0));
        worst_f = worst_f.max(ef.abs());
        worst_z = worst_z.max(ez.abs());
        worst_ts = worst_ts.max((ts - t_env).abs() / half);
    }
    eprintln!(
        "worst: frequency {:.3} %, damping {:.2} %, |settling - envelope| {:.2} half periods",
        worst_f * 100.0,
        worst_z * 100.0,
        worst_ts
    );
}

#[test]
fn damped_sine_in_f32() {
    let (fr, zeta) = (73.0f32, 0.1f32);
    let f_d = 2.9f32;
    let w = 2.0 * core::f32::consts::PI * fr;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let mut m = Metrics::new(MetricsConfig::new(f_d, 1e-3f32)).unwrap();
    for i in 0..1500 {
        let t = i as f32 * 1e-3;
        let force = f_d + f_d * (-zeta * w * t).exp() * (wd * t).sin();
        m.update(&Sample {
            t,
            force,
            force_desired: f_d,
            in_contact: true,
            energy: None,
        });
    }
    let r = m.report();
    let f = r.oscillation_hz.unwrap();
    assert!(
        (f / (wd / (2.0 * core::f32::consts::PI)) - 1.0).abs() < 0.02,
        "{f}"
    );
    assert!(
        (r.damping_ratio.unwrap() / zeta - 1.0).abs() < 0.1,
        "{:?}",
        r.damping_ratio
    );
    assert_eq!(r.verdict, Verdict::Settled);
}

/// Unit step response of w^2 / (s^2 + 2 zeta w s + w^2), scaled to f_d.
fn step_response(fr: f64, zeta: f64) -> impl Fn(f64) -> f64 {
    let w = 2.0 * PI * fr;
    let s = (1.0 - zeta * zeta).sqrt();
    let wd = w * s;
    move |t| F_D * (1.0 - (-zeta * w * t).exp() * ((wd * t).cos() + zeta / s * (wd * t).sin()))
}

#[test]
fn step_response_overshoot_frequency_and_damping() {
    for zeta in [0.1, 0.2, 0.3, 0.5, 0.7] {
        let fr = 10.0;
        let r = run(3000, step_response(fr, zeta), always);
        let expect = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        let rel = r.overshoot / expect - 1.0;
        eprintln!(
            "step zeta {zeta}: overshoot {:.5} vs {expect:.5} ({:+.4} %)",
            r.overshoot,
            rel * 100.0
        );
        assert!(
            rel.abs() < 0.01,
            "zeta {zeta}: overshoot {} vs {expect}",
            r.overshoot
        );
        assert!((r.peak_force - F_D * (1.0 + expect)).abs() < 0.01 * F_D * expect);
        assert_eq!(r.verdict, Verdict::Settled);
        if zeta <= 0.3 {
            // Extrema of a step response are exactly pi / w_d apart (the start is not one).
            let fd_hz = fr * (1.0 - zeta * zeta).sqrt();
            let f = r.oscillation_hz.unwrap();
            let z = r.damping_ratio.unwrap();
            eprintln!("step zeta {zeta}: f {f:.4} vs {fd_hz:.4}, zeta {z:.4}");
            assert!((f / fd_hz - 1.0).abs() < 0.02, "zeta {zeta}: f = {f}");
            assert!((z / zeta - 1.0).abs() < 0.1, "zeta {zeta}: z = {z}");
        }
    }
}

#[test]
fn two_bounces_of_known_duration() {
    // Approach until 0.1 s; contact with an impact peak; off for 20 samples from 0.2 s and for
    // 35 samples from 0.3 s; then steady at f_d.
    let out = |i: usize| (200..220).contains(&i) || (300..335).contains(&i);
    let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    for i in 0..1200 {
        let t = i as f64 * DT;
        let contact = i >= 100 && !out(i);
        let force = if !contact {
            0.0
        } else if i < 400 {
            1.8 * F_D
        } else {
            F_D
        };
        m.update(&Sample {
            t,
            force,
            force_desired: F_D,
            in_contact: contact,
            energy: None,
        });
    }
    let r = m.report();
    assert_eq!(r.bounces, 2);
    assert_eq!(r.first_contact, Some(0.1));
    assert!(
        (r.time_out_of_contact - 0.055).abs() <= DT,
        "{}",
        r.time_out_of_contact
    );
    eprintln!(
        "bounces: time out of contact {} s vs 0.055 s",
        r.time_out_of_contact
    );
    assert!(
        (r.settling_time.unwrap() - 0.3).abs() < 1e-9,
        "{:?}",
        r.settling_time
    );
    assert!((r.overshoot - 0.8).abs() < 1e-12);
    assert_eq!(r.verdict, Verdict::Settled);
    assert_eq!(r.samples, 1200);
}

/// A contact that keeps bouncing: half-sine force pulses of 30 ms with peak `peak(k)`, 20 ms of
/// flight between them.
fn bouncing(n: usize, peak: impl Fn(usize) -> f64) -> Report<f64> {
    let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    for i in 0..n {
        let t = i as f64 * DT;
        let (k, phase) = (i / 50, i % 50);
        let contact = phase < 30;
        let force = if contact {
            peak(k) * (PI * (phase as f64 + 0.5) / 30.0).sin()
        } else {
            0.0
        };
        m.update(&Sample {
            t,
            force,
            force_desired: F_D,
            in_contact: contact,
            energy: None,
        });
    }
    m.report()
}

#[test]
fn bouncing_limit_cycle_is_never_settled() {
    let r = bouncing(2000, |_| 2.0 * F_D);
    assert_eq!(r.verdict, Verdict::SustainedOscillation);
    assert_eq!(r.bounces, 40);
    assert!(
        (r.time_out_of_contact - 40.0 * 0.02).abs() <= DT,
        "{}",
        r.time_out_of_contact
    );
    assert_eq!(r.settling_time, None);
    assert!(
        (r.oscillation_hz.unwrap() - 20.0).abs() < 0.4,
        "{:?}",
        r.oscillation_hz
    );
    let r = bouncing(2000, |k| F_D * 1.1f64.powi(k as i32));
    assert_eq!(r.verdict, Verdict::Diverging);
}

#[test]
fn constant_offset_gives_steady_state_error() {
    for c in [0.02 * F_D, -0.03 * F_D, 0.2 * F_D] {
        let r = run(
            1000,
            |t| if t < 0.05 { 0.0 } else { F_D - c },
            |t, _| t >= 0.05,
        );
        let sse = r.steady_state_error.unwrap();
        assert!((sse - c).abs() < 1e-12, "c {c}: sse {sse}");
        let expect = if c.abs() <= 0.05 * F_D {
            Verdict::Settled
        } else {
            Verdict::SustainedOscillation
        };
        assert_eq!(r.verdict, expect, "c {c}");
        assert_eq!(r.oscillation_hz, None);
    }
    // The tail only: an early error of 1 N does not leak into the mean.
    let r = run(
        1000,
        |t| if t < 0.5 { F_D - 1.0 } else { F_D - 0.05 },
        always,
    );
    assert!(
        (r.steady_state_error.unwrap() - 0.05).abs() < 1e-12,
        "{:?}",
        r.steady_state_error
    );
    // A tail shorter than the window: undefined.
    let r = run(1000, |_| F_D, |t, _| t >= 0.9);
    assert_eq!(r.steady_state_error, None);
}

#[test]
fn rms_error_after_settling_equals_noise_sigma() {
    for (seed, sigma) in [(1u64, 0.01 * F_D), (2, 0.005 * F_D), (3, 0.002 * F_D)] {
        let mut noise = Noise::new(seed);
        let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
        let mut errs = Vec::new();
        for i in 0..6000 {
            let t = i as f64 * DT;
            // 50 ms at half the force (outside the band), then f_d plus noise.
            let force = if i < 50 {
                0.5 * F_D
            } else {
                F_D + noise.gaussian(sigma)
            };
            if i >= 50 {
                errs.push(force - F_D);
            }
            m.update(&Sample {
                t,
                force,
                force_desired: F_D,
                in_contact: true,
                energy: None,
            });
        }
        let r = m.report();
        let sample_rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
        let rms = r.rms_error.unwrap();
        eprintln!(
            "noise sigma {sigma:.4}: rms {rms:.5} ({:+.2} %)",
            (rms / sigma - 1.0) * 100.0
        );
        assert!((r.settling_time.unwrap() - 0.05).abs() < 1e-12);
        assert!(
            (rms / sample_rms - 1.0).abs() < 1e-9,
            "{rms} vs {sample_rms}"
        );
        assert!((rms / sigma - 1.0).abs() < 0.04, "{rms} vs {sigma}");
        assert_eq!(r.verdict, Verdict::Settled);
        assert!(r.steady_state_error.unwrap().abs() < 4.0 * sigma / (200f64).sqrt());
    }
}

#[test]
fn growing_sine_diverges_and_constant_sine_is_sustained() {
    // Unstable sponge-like mode: 14.9 Hz growing at 2 /s, clipped at zero force (bouncing).
    let r = run(
        2000,
        |t| (F_D + 0.05 * F_D * (2.0 * t).exp() * (2.0 * PI * 14.9 * t).sin()).max(0.0),
        |_, f| f > 0.0,
    );
    assert_eq!(r.verdict, Verdict::Diverging);
    assert!(r.damping_ratio.unwrap() < 0.0, "{:?}", r.damping_ratio);
    assert!(r.bounces > 0);
    // A slow growth without clipping, 100 Hz at 3 /s.
    let r = run(
        1500,
        |t| F_D + 0.1 * F_D * (3.0 * t).exp() * (2.0 * PI * 100.0 * t).sin(),
        always,
    );
    assert_eq!(r.verdict, Verdict::Diverging);
    // Constant amplitude: a limit cycle.
    for fr in [14.9, 73.0, 100.0] {
        let r = run(
            1500,
            |t| F_D + 0.3 * F_D * (2.0 * PI * fr * t).sin(),
            always,
        );
        assert_eq!(r.verdict, Verdict::SustainedOscillation, "{fr} Hz");
        let f = r.oscillation_hz.unwrap();
        assert!((f / fr - 1.0).abs() < 0.005, "{fr}: {f}");
        assert!(
            r.damping_ratio.unwrap().abs() < 0.005,
            "{:?}",
            r.damping_ratio
        );
        assert_eq!(r.settling_time, None);
        assert_eq!(r.rms_error, None);
    }
    // A monotone exponential drift away from f_d (5 /s), without turning points.
    let r = run(
        1000,
        |t| F_D * (1.0 + 0.01 * ((5.0 * t).exp() - 1.0)),
        always,
    );
    assert_eq!(r.verdict, Verdict::Diverging);
}

#[test]
fn no_contact_gives_nones() {
    let r = run(500, |t| 0.01 * (100.0 * t).sin(), |_, _| false);
    assert_eq!(r.verdict, Verdict::NoContact);
    assert_eq!(r.first_contact, None);
    assert_eq!(r.oscillation_hz, None);
    assert_eq!(r.damping_ratio, None);
    assert_eq!(r.settling_time, None);
    assert_eq!(r.steady_state_error, None);
    assert_eq!(r.rms_error, None);
    assert_eq!(r.energy, None);
    assert_eq!(
        (r.bounces, r.time_out_of_contact, r.overshoot),
        (0, 0.0, 0.0)
    );
    assert_eq!(r.samples, 500);
    assert!(r.peak_force > 0.0 && r.peak_force <= 0.01);
    let empty = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap().report();
    assert_eq!(
        (empty.verdict, empty.samples, empty.peak_force),
        (Verdict::NoContact, 0, 0.0)
    );
}

#[test]
fn energy_closure_is_eq5_residual_of_latest_terms() {
    let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    let terms = |k: f64| EnergyTerms {
        e_i: 0.1,
        e_a: 0.03 * k,
        e_c: 0.08 * k,
        e_r: 0.1 - 0.05 * k,
        e_other: 0.015,
    };
    for i in 0..100 {
        let k = i as f64 / 99.0;
        let energy = (i % 3 != 2).then(|| terms(k));
        m.update(&Sample {
            t: i as f64 * DT,
            force: F_D,
            force_desired: F_D,
            in_contact: true,
            energy,
        });
    }
    let e = m.report().energy.unwrap();
    // Sample 99 carried terms (99 % 3 == 0).
    let t = terms(1.0);
    assert_eq!(e.terms, t);
    let closure = t.e_i + t.e_a - t.e_c - t.e_r - t.e_other;
    assert_eq!(e.closure_error, closure);
    assert_eq!(e.relative_closure_error, closure / 0.1);
    assert!((closure - (0.1 + 0.03 - 0.08 - 0.05 - 0.015)).abs() < 1e-15);
}

#[test]
fn config_is_validated_with_field_names() {
    let ok = MetricsConfig::new(F_D, DT);
    let bad = |c: MetricsConfig<f64>| Metrics::new(c).err();
    assert_eq!(
        bad(MetricsConfig { f_d: 0.0, ..ok }),
        Some(Error::NotPositive { param: "f_d" })
    );
    assert_eq!(
        bad(MetricsConfig { dt: f64::NAN, ..ok }),
        Some(Error::NonFinite { param: "dt" })
    );
    assert_eq!(
        bad(MetricsConfig {
            settle_band: -0.1,
            ..ok
        }),
        Some(Error::NotPositive {
            param: "settle_band"
        })
    );
    assert_eq!(
        bad(MetricsConfig {
            extremum_hysteresis: -1.0,
            ..ok
        }),
        Some(Error::Negative {
            param: "extremum_hysteresis"
        })
    );
    assert_eq!(
        bad(MetricsConfig {
            tail: f64::INFINITY,
            ..ok
        }),
        Some(Error::NonFinite { param: "tail" })
    );
    assert_eq!(
        bad(MetricsConfig { tail: 1e30, ..ok }),
        Some(Error::OutOfRange { param: "tail" })
    );
    assert!(Metrics::new(ok).is_ok());
    assert_eq!(ok.settle_band, 0.05);
    assert!((ok.extremum_hysteresis - 0.029).abs() < 1e-15);
    assert_eq!(ok.tail, 0.2);
}

#[test]
fn reset_and_report_midway() {
    let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    let f = damped_sine(73.0, 0.1, F_D);
    for i in 0..300 {
        let t = i as f64 * DT;
        m.update(&Sample {
            t,
            force: f(t),
            force_desired: F_D,
            in_contact: true,
            energy: None,
        });
    }
    let mid = m.report();
    assert_eq!(mid.samples, 300);
    m.reset();
    let fresh = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
    assert_eq!(m.report(), fresh.report());
}

fn finite_report<T: num_traits::Float>(r: &Report<T>) -> bool {
    let opt = |x: Option<T>| x.is_none_or(|v| v.is_finite());
    r.peak_force.is_finite()
        && opt(r.first_contact)
        && r.time_out_of_contact.is_finite()
        && opt(r.oscillation_hz)
        && opt(r.damping_ratio)
        && opt(r.settling_time)
        && r.overshoot.is_finite()
        && r.overshoot >= T::zero()
        && opt(r.steady_state_error)
        && opt(r.rms_error)
        && r.energy.is_none_or(|e| {
            e.closure_error.is_finite()
                && e.relative_closure_error.is_finite()
                && [
                    e.terms.e_i,
                    e.terms.e_a,
                    e.terms.e_c,
                    e.terms.e_r,
                    e.terms.e_other,
                ]
                .iter()
                .all(|v| v.is_finite())
        })
}

fn any_finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0..10.0f64,
        proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        Just(f64::MAX),
        Just(-f64::MAX),
    ]
}

type Raw = (f64, f64, f64, bool, Option<(f64, f64, f64, f64, f64)>);

fn sample_of(x: &Raw) -> Sample<f64> {
    Sample {
        t: x.0,
        force: x.1,
        force_desired: x.2,
        in_contact: x.3,
        energy: x.4.map(|(e_i, e_a, e_c, e_r, e_other)| EnergyTerms {
            e_i,
            e_a,
            e_c,
            e_r,
            e_other,
        }),
    }
}

fn raw_stream() -> impl Strategy<Value = Vec<Raw>> {
    let e = (
        any_finite(),
        any_finite(),
        any_finite(),
        any_finite(),
        any_finite(),
    );
    proptest::collection::vec(
        (
            any_finite(),
            any_finite(),
            any_finite(),
            any::<bool>(),
            proptest::option::of(e),
        ),
        0..400,
    )
}

proptest! {
    #[test]
    fn report_is_always_finite(stream in raw_stream(), hyst in 0.0..1.0f64, tail in 1e-3..1.0f64) {
        let cfg = MetricsConfig { extremum_hysteresis: hyst, tail, ..MetricsConfig::new(F_D, DT) };
        let mut m = Metrics::new(cfg).unwrap();
        for (i, x) in stream.iter().enumerate() {
            m.update(&sample_of(x));
            if i % 37 == 0 {
                prop_assert!(finite_report(&m.report()));
            }
        }
        let r = m.report();
        prop_assert!(finite_report(&r), "{:?}", r);
        prop_assert_eq!(r.samples, stream.len() as u64);
    }

    #[test]
    fn report_is_finite_in_f32(stream in raw_stream()) {
        let mut m = Metrics::new(MetricsConfig::new(2.9f32, 1e-3f32)).unwrap();
        for x in &stream {
            // Out-of-range f64 values become +-inf in f32 and are ignored: still finite output.
            let s = sample_of(x);
            m.update(&Sample {
                t: s.t as f32,
                force: s.force as f32,
                force_desired: s.force_desired as f32,
                in_contact: s.in_contact,
                energy: s.energy.map(|e| EnergyTerms {
                    e_i: e.e_i as f32, e_a: e.e_a as f32, e_c: e.e_c as f32, e_r: e.e_r as f32, e_other: e.e_other as f32,
                }),
            });
        }
        prop_assert!(finite_report(&m.report()));
    }

    #[test]
    fn smooth_streams_are_finite_and_deterministic(
        forces in proptest::collection::vec((0.0..10.0f64, any::<bool>()), 1..1500),
    ) {
        let feed = |m: &mut Metrics<f64>| {
            for (i, &(f, c)) in forces.iter().enumerate() {
                m.update(&Sample { t: i as f64 * DT, force: f, force_desired: F_D, in_contact: c, energy: None });
            }
        };
        let mut a = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
        let mut b = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
        feed(&mut a);
        feed(&mut b);
        let (ra, rb) = (a.report(), b.report());
        prop_assert!(finite_report(&ra));
        prop_assert_eq!(ra, rb);
        // Reset, then the same stream again: the same report.
        a.reset();
        feed(&mut a);
        prop_assert_eq!(a.report(), ra);
    }
}

/// A trace built from pieces a contact transition is made of: decaying or growing sines around
/// f_d, bounces (force zero, out of contact), offsets and flat stretches, in random order.
fn transition_trace() -> impl Strategy<Value = Vec<(f64, bool)>> {
    let piece = (
        0usize..5,
        20usize..400,
        -3.0..3.0f64,
        0.5..40.0f64,
        -8.0..8.0f64,
    );
    proptest::collection::vec(piece, 1..8).prop_map(|pieces| {
        let mut out = Vec::new();
        for (kind, len, amp, hz, rate) in pieces {
            for i in 0..len {
                let t = i as f64 * DT;
                let s = match kind {
                    0 => (
                        F_D + amp * (-rate * t).exp() * (2.0 * PI * hz * t).sin(),
                        true,
                    ),
                    1 => (0.0, false),
                    2 => (F_D + 0.2 * amp, true),
                    3 => (F_D, true),
                    _ => ((F_D + amp * (2.0 * PI * hz * t).sin()).max(0.0), amp > -2.0),
                };
                out.push(s);
            }
        }
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The settling time (and the RMS error since settling) is reported exactly when the
    /// verdict is `settled`; a settled record ends in contact inside the band, and settled
    /// before its tail window began (so the whole tail was in the band).
    #[test]
    fn verdict_and_settling_time_agree(trace in transition_trace(), lead in 0usize..50) {
        let mut m = Metrics::new(MetricsConfig::new(F_D, DT)).unwrap();
        let n = lead + trace.len();
        let mut last = (0.0, false);
        for i in 0..n {
            let (force, in_contact) = if i < lead { (0.0, false) } else { trace[i - lead] };
            m.update(&Sample {
                t: i as f64 * DT,
                force,
                force_desired: F_D,
                in_contact,
                energy: None,
            });
            last = (force, in_contact);
        }
        let r = m.report();
        let settled = r.verdict == Verdict::Settled;
        prop_assert_eq!(r.settling_time.is_some(), settled, "{:?}", r);
        prop_assert_eq!(r.rms_error.is_some() && !settled, false, "{:?}", r);
        if let (Some(ts), Some(t0)) = (r.settling_time, r.first_contact) {
            prop_assert!(last.1 && (last.0 - F_D).abs() <= 0.05 * F_D, "{:?}", r);
            let end = (n - 1) as f64 * DT;
            // With a full tail window after first contact, the force entered the band no later
            // than the window's start (to a block).
            if r.steady_state_error.is_some() {
                let block = 0.2 / 16.0;
                prop_assert!(t0 + ts <= end - 0.2 + block + 1e-9, "{:?} end {}", r, end);
            }
        }
        // A fault overrides everything judged on the settled tail.
        let f = r.with_fault(0.5);
        prop_assert_eq!(f.verdict, Verdict::Fault);
        prop_assert_eq!((f.settling_time, f.steady_state_error, f.rms_error), (None, None, None));
        prop_assert_eq!(f.verdict.name(), "fault");
    }
}
