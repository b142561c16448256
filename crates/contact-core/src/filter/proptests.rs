//! Property tests of the Tustin designs and the DF2T filters across random stable and
//! marginal (integrating, undamped) transfer functions of orders 1 to 4.

extern crate std;

use std::vec;

use super::{Iir, IirState, StateSpace, TransferFunction};
use crate::Error;
use nalgebra::Complex;
use proptest::prelude::*;

const M: usize = 5;
const TAU: f64 = 2.0 * core::f64::consts::PI;

/// A random design problem: a transfer function, its sample period and its pole radii.
#[derive(Clone, Debug)]
struct Case {
    tf: TransferFunction<M>,
    dt: f64,
    /// Whether a pole sits at `s = 0` (the design is an integrator).
    integrator: bool,
}

/// `p <- p (s - r)` / `p <- p (s^2 + c1 s + c0)`, descending, right-aligned.
fn mul_poly(p: &mut [f64; M], q: &[f64]) {
    let mut out = [0.0; M];
    for (i, &pi) in p.iter().enumerate() {
        for (j, &qj) in q.iter().enumerate() {
            // Degree bookkeeping: right-aligned, so index from the end.
            let (di, dj) = (M - 1 - i, q.len() - 1 - j);
            if di + dj < M {
                out[M - 1 - (di + dj)] += pi * qj;
            }
        }
    }
    *p = out;
}

/// Raw draws for a case: `order` 1..=4, pole radii `rho` (in units of 1/dt), damping
/// ratios, a flag per slot for complex pairs, `marginal` (0: none, 1: a pole at zero, 2: an
/// undamped pair), and `nz` real zeros at `zero / dt` with an overall `gain`.
#[derive(Clone, Debug)]
struct Draw {
    order: usize,
    rho: [f64; 4],
    zeta: [f64; 2],
    pairs: [bool; 2],
    marginal: u8,
    dt: f64,
    zero: [f64; 4],
    nz: usize,
    gain: f64,
}

fn build(d: Draw) -> Case {
    let Draw {
        order,
        rho,
        zeta,
        pairs,
        marginal,
        dt,
        zero,
        nz,
        gain,
    } = d;
    let mut den = [0.0; M];
    den[M - 1] = 1.0;
    let mut left = order;
    let mut integrator = false;
    if marginal == 1 {
        mul_poly(&mut den, &[1.0, 0.0]);
        left -= 1;
        integrator = true;
    } else if marginal == 2 && left >= 2 {
        let w = rho[3] / dt;
        mul_poly(&mut den, &[1.0, 0.0, w * w]);
        left -= 2;
    }
    let mut k = 0;
    while left > 0 {
        let w = rho[k] / dt;
        if left >= 2 && pairs[k.min(1)] {
            let z = zeta[k.min(1)];
            mul_poly(&mut den, &[1.0, 2.0 * z * w, w * w]);
            left -= 2;
        } else {
            mul_poly(&mut den, &[1.0, w]);
            left -= 1;
        }
        k += 1;
    }
    let mut num = [0.0; M];
    num[M - 1] = 1.0;
    for &z in zero.iter().take(nz.min(order)) {
        mul_poly(&mut num, &[1.0, z / dt]);
    }
    // Unit gain at the first pole radius, times `gain`.
    let s0 = Complex::new(0.0, 1.3 * rho[0] / dt);
    let tf = TransferFunction::<M> { num, den };
    let scale = gain / libm::hypot(tf.eval(s0).re, tf.eval(s0).im);
    let tf = TransferFunction::new(&num.map(|c| c * scale), &den).unwrap();
    Case { tf, dt, integrator }
}

fn case(marginal: core::ops::RangeInclusive<u8>) -> impl Strategy<Value = Case> {
    (
        1usize..=4,
        prop::array::uniform4(0.02f64..1.5),
        prop::array::uniform2(0.05f64..0.95),
        prop::array::uniform2(any::<bool>()),
        marginal,
        -4.0f64..-2.0,
        prop::array::uniform4(-1.0f64..1.0),
        0usize..=4,
        0.1f64..10.0,
    )
        .prop_map(
            |(order, rho, zeta, pairs, marginal, log_dt, zero, nz, gain)| {
                let dt = libm::pow(10.0, log_dt);
                build(Draw {
                    order,
                    rho,
                    zeta,
                    pairs,
                    marginal,
                    dt,
                    zero,
                    nz,
                    gain,
                })
            },
        )
}

fn abs(z: Complex<f64>) -> f64 {
    libm::hypot(z.re, z.im)
}

/// A loose condition number of `sum(a)`: how much rounding in `a` can move `H(1)`. For an
/// integrator, that of the rest of the denominator, `a(q) / (1 - q)`.
fn dc_condition(f: &Iir<f64, M>) -> f64 {
    let abs_sum: f64 = f.a().iter().map(|x| x.abs()).sum();
    let sum: f64 = f.a().iter().sum();
    if f.dc_gain().is_some() {
        return abs_sum / sum.abs();
    }
    // Deflate the pole at q = 1: r_k = a_k + r_(k-1).
    let mut r = 0.0;
    let rest: f64 = f
        .a()
        .iter()
        .map(|&a| {
            r += a;
            r
        })
        .sum();
    abs_sum / rest.abs()
}

proptest! {
    #[test]
    fn dc_gain_is_preserved(c in case(0..=0)) {
        let f = Iir::tustin(&c.tf, c.dt, None).unwrap();
        let hc = c.tf.eval(Complex::new(0.0, 0.0)).re;
        let hd = f.dc_gain().unwrap();
        // Rounding bound of sum(b) / sum(a), with sum(a) the ill-conditioned part.
        let abs_b: f64 = f.b().iter().map(|x| x.abs()).sum();
        let abs_a: f64 = f.a().iter().map(|x| x.abs()).sum();
        let sum_a: f64 = f.a().iter().sum();
        let tol = 256.0 * f64::EPSILON * (abs_b + hc.abs() * abs_a) / sum_a.abs();
        prop_assert!((hd - hc).abs() <= tol, "{hd} vs {hc}, tol {tol:e}");
    }

    #[test]
    fn integrators_have_no_dc_gain(c in case(1..=1)) {
        prop_assert!(c.integrator);
        prop_assert_eq!(Iir::tustin(&c.tf, c.dt, None).unwrap().dc_gain(), None);
    }

    #[test]
    fn prewarp_matches_the_continuous_response(c in case(0..=2), frac in 0.01f64..0.45) {
        let f_w = frac / c.dt;
        let f = Iir::tustin(&c.tf, c.dt, Some(f_w)).unwrap();
        let hc = c.tf.eval(Complex::new(0.0, TAU * f_w));
        let hd = f.frequency_response(f_w, c.dt);
        prop_assert!(abs(hc - hd) <= 1e-8 * abs(hc), "{hc} vs {hd}");
    }

    #[test]
    fn bumpless_hits_the_requested_output(
        c in case(0..=2),
        history in prop::collection::vec(-10.0f64..10.0, 0..20),
        x in -10.0f64..10.0,
        y in -100.0f64..100.0,
    ) {
        let f = Iir::tustin(&c.tf, c.dt, None).unwrap();
        let mut s = IirState::default();
        for h in history {
            f.process(&mut s, h);
        }
        f.bumpless(&mut s, x, y);
        prop_assert_eq!(f.output_with(&s, x), f.process(&mut s.clone(), x));
        let out = f.process(&mut s, x);
        let tol = 4.0 * f64::EPSILON * y.abs().max((f.b()[0] * x).abs());
        prop_assert!((out - y).abs() <= tol, "{out} vs {y}");
    }

    #[test]
    fn init_steady_holds_a_constant_output(c in case(0..=1), x in -10.0f64..10.0) {
        let f = Iir::tustin(&c.tf, c.dt, None).unwrap();
        // Stable: y = H(1) x. Integrator: zero input holds any output.
        let (x, y) = match f.dc_gain() {
            Some(g) => (x, g * x),
            None => (0.0, x),
        };
        let mut s = IirState::default();
        f.init_steady(&mut s, x, y);
        // The state is exact to rounding of its sums; the filter carries that error forward
        // with at most its DC amplification.
        let abs_b: f64 = f.b().iter().map(|v| v.abs()).sum();
        let abs_a: f64 = f.a().iter().map(|v| v.abs()).sum();
        let tol = 1e3 * f64::EPSILON * dc_condition(&f) * (abs_b * x.abs() + abs_a * y.abs());
        for _ in 0..100 {
            let out = f.process(&mut s, x);
            prop_assert!((out - y).abs() <= tol, "{out} vs {y}, tol {tol:e}");
        }
    }

    #[test]
    fn f32_tracks_f64(c in case(0..=0), xs in prop::collection::vec(-1.0f64..1.0, 200)) {
        let f = Iir::tustin(&c.tf, c.dt, None).unwrap();
        let g = f.cast::<f32>();
        let (mut s, mut s32) = (IirState::default(), IirState::default());
        let mut err = 0.0f64;
        let mut scale = 0.0f64;
        for &x in &xs {
            let y = f.process(&mut s, x);
            let y32 = g.process(&mut s32, x as f32);
            err = err.max((y - f64::from(y32)).abs());
            scale = scale.max(y.abs());
        }
        // f32 coefficient rounding moves the poles by about eps32 * cond; bound by that.
        let tol = 64.0 * f64::from(f32::EPSILON) * dc_condition(&f).max(1.0) * scale.max(1e-30);
        prop_assert!(err <= tol, "err {err:e} tol {tol:e}");
    }

    #[test]
    fn finite_input_gives_finite_output(
        c in case(0..=2),
        xs in prop::collection::vec(-1e6f64..1e6, 500),
    ) {
        let f = Iir::tustin(&c.tf, c.dt, None).unwrap();
        let g = f.cast::<f32>();
        let (mut s, mut s32) = (IirState::default(), IirState::default());
        for &x in &xs {
            prop_assert!(f.process(&mut s, x).is_finite());
            prop_assert!(g.process(&mut s32, x as f32).is_finite());
        }
    }

    #[test]
    fn df2t_equals_discrete_state_space(
        c in case(0..=2),
        prewarp in prop::option::of(0.01f64..0.45),
        xs in prop::collection::vec(-1.0f64..1.0, 100),
    ) {
        let pw = prewarp.map(|p| p / c.dt);
        let f = Iir::tustin(&c.tf, c.dt, pw).unwrap();
        let ss = StateSpace::<4>::from_transfer_function(&c.tf).unwrap();
        let d = ss.tustin::<f64>(c.dt, pw).unwrap();
        let (mut s, mut x) = (IirState::default(), [0.0; 4]);
        let mut err = 0.0f64;
        let mut scale = 1e-300f64;
        for &u in &xs {
            let (y1, y2) = (f.process(&mut s, u), d.process(&mut x, u));
            err = err.max((y1 - y2).abs());
            scale = scale.max(y1.abs());
        }
        let tol = 1e3 * f64::EPSILON * dc_condition(&f).max(1.0);
        prop_assert!(err <= tol * scale, "err {err:e} scale {scale:e} tol {tol:e}");
    }

    #[test]
    fn improper_is_rejected(den_deg in 0usize..4, extra in 1usize..=4) {
        let num_deg = (den_deg + extra).min(M - 1);
        prop_assume!(num_deg > den_deg);
        let num = [1.0; M];
        let den = [1.0; M];
        let r = TransferFunction::<M>::new(&num[..=num_deg], &den[..=den_deg]);
        prop_assert_eq!(r, Err(Error::Improper { param: "num" }));
    }

    #[test]
    fn too_many_coefficients_are_rejected(len in (M + 1)..(M + 4)) {
        let p = [1.0; M + 4];
        let r = TransferFunction::<M>::named("g.num", "g.den", &[1.0], &p[..len]);
        prop_assert_eq!(r, Err(Error::OrderTooHigh { param: "g.den" }));
        let r = TransferFunction::<M>::named("g.num", "g.den", &p[..len], &[1.0]);
        prop_assert_eq!(r, Err(Error::OrderTooHigh { param: "g.num" }));
    }

    #[test]
    fn non_finite_coefficients_are_rejected(i in 0usize..M, bad in prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]), in_num in any::<bool>()) {
        let mut num = [0.5; M];
        let mut den = [1.0; M];
        if in_num { num[i] = bad } else { den[i] = bad }
        let r = TransferFunction::<M>::new(&num, &den);
        prop_assert_eq!(r, Err(Error::NonFinite { param: if in_num { "num" } else { "den" } }));
        let r = Iir::<f64, M>::from_coefficients(num, den);
        prop_assert_eq!(r, Err(Error::NonFinite { param: if in_num { "b" } else { "a" } }));
    }

    #[test]
    fn bad_dt_and_prewarp_are_rejected(c in case(0..=0), neg in -1.0f64..=0.0, over in 0.5f64..10.0) {
        prop_assert_eq!(Iir::tustin(&c.tf, neg, None), Err(Error::NotPositive { param: "dt" }));
        let at_or_above = over / c.dt;
        prop_assert_eq!(
            Iir::tustin(&c.tf, c.dt, Some(at_or_above)),
            Err(Error::AboveNyquist { param: "prewarp_hz" })
        );
        prop_assert_eq!(
            StateSpace::<4>::from_transfer_function(&c.tf).unwrap().tustin::<f32>(c.dt, Some(at_or_above)),
            Err(Error::AboveNyquist { param: "prewarp_hz" })
        );
        prop_assert_eq!(Iir::tustin(&c.tf, c.dt, Some(-over)), Err(Error::NotPositive { param: "prewarp_hz" }));
    }
}
