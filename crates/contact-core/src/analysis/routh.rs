//! Stability of the post-contact force loop: the Routh test, the closed-form bounds of
//! eqs. (19) and (23) (and their velocity-only analogue) in this crate's units, the same bound
//! found numerically for any configured G_v, G_a, and the bound of the discrete loop.

use super::closed::ClosedLoop;
use super::plant::DiscretePlant;
use super::Loop;
use crate::controller::{ContinuousLaw, DiscreteLaws, Feedback, Laws, Topology};
use crate::error::Error;
use crate::plant::Environment;
use crate::sim::SimConfig;

/// Highest polynomial degree [`routh_stable`] accepts.
pub const MAX_DEGREE: usize = 12;

/// The Routh-Hurwitz test: true when every root of `coeffs` (descending powers of `s`; leading
/// zeros ignored) has a strictly negative real part. A zero in the first column (a root on the
/// imaginary axis, or a symmetric pair) counts as not stable, as do non-finite coefficients and
/// degrees above [`MAX_DEGREE`]. A nonzero constant (no roots) is stable.
///
/// ```
/// use contact_core::analysis::routh_stable;
/// assert!(routh_stable(&[1.0, 6.0, 11.0, 6.0])); // (s+1)(s+2)(s+3)
/// assert!(!routh_stable(&[1.0, 1.0, 4.0, 6.0])); // a2 a1 < a3 a0
/// ```
pub fn routh_stable(coeffs: &[f64]) -> bool {
    if coeffs.iter().any(|c| !c.is_finite()) {
        return false;
    }
    let first = match coeffs.iter().position(|&c| c != 0.0) {
        Some(i) => i,
        None => return false,
    };
    let c = &coeffs[first..];
    let n = c.len() - 1;
    if n > MAX_DEGREE {
        return false;
    }
    const W: usize = MAX_DEGREE / 2 + 2;
    let (mut r0, mut r1) = ([0.0f64; W], [0.0f64; W]);
    for (i, &x) in c.iter().enumerate() {
        if i % 2 == 0 {
            r0[i / 2] = x;
        } else {
            r1[i / 2] = x;
        }
    }
    let sign = c[0].signum();
    for _ in 0..n {
        if r1[0] * sign <= 0.0 || r1[0].is_nan() {
            return false;
        }
        let mut r2 = [0.0f64; W];
        for j in 0..W - 1 {
            r2[j] = (r1[0] * r0[j + 1] - r0[0] * r1[j + 1]) / r1[0];
        }
        r0 = r1;
        r1 = r2;
    }
    true
}

/// The gains of eq. (15) read off a configuration's laws (`None` where the law does not have
/// that form or is unused by the feedback).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticGains {
    /// `G_f = k_f / s`.
    pub k_f: Option<f64>,
    /// `G_v = k_v`.
    pub k_v: Option<f64>,
    /// `G_a = k_a / s`.
    pub k_a: Option<f64>,
}

/// `k` if `law == k / s`.
fn integral_gain(law: &ContinuousLaw) -> Option<f64> {
    let (n, d) = (&law.num, &law.den);
    (n[0] == 0.0 && n[1] == 0.0 && d[0] == 0.0 && d[1] != 0.0 && d[2] == 0.0).then(|| n[2] / d[1])
}

/// `k` if `law == k`.
fn static_gain(law: &ContinuousLaw) -> Option<f64> {
    let (n, d) = (&law.num, &law.den);
    (n[0] == 0.0 && n[1] == 0.0 && d[0] == 0.0 && d[1] == 0.0 && d[2] != 0.0).then(|| n[2] / d[2])
}

impl AnalyticGains {
    /// Reads `k_f`, `k_v`, `k_a` from laws of the form of eq. (15).
    pub fn of(laws: &Laws) -> Self {
        Self {
            k_f: integral_gain(&laws.g_f),
            k_v: static_gain(&laws.g_v),
            k_a: integral_gain(&laws.g_a),
        }
    }
}

/// The physical constants the loop polynomial is written in (this crate's units).
#[derive(Clone, Copy, Debug)]
struct Units {
    j: f64,
    /// `l^2 k_e`, N m / rad.
    k: f64,
    /// `l^2 B_e + c`, N m s / rad.
    b: f64,
    /// `k_amp k_s / l`: multiplies k_f.
    kappa: f64,
    k_amp: f64,
    k_t: f64,
    k_acc: f64,
    k_s: f64,
    l: f64,
    k_e: f64,
    b_e: f64,
    wc: f64,
}

fn units(cfg: &SimConfig<f64>, env: &Environment<f64>) -> Result<Units, Error> {
    cfg.plant.link.validate()?;
    env.validate()?;
    let (k_e, b_e) = env.linear().ok_or(Error::OutOfRange {
        param: "environment.model",
    })?;
    let p = &cfg.plant;
    let l = p.link.length;
    let k_amp = p.actuator.gain;
    let k_s = p.sensors.force.gain;
    let kappa = k_amp * k_s / l;
    if kappa.is_nan() || kappa <= 0.0 {
        // A reversed amplifier or sensor makes every positive k_f destabilising.
        return Err(Error::OutOfRange {
            param: "actuator.gain",
        });
    }
    Ok(Units {
        j: p.link.inertia,
        k: l * l * k_e,
        b: l * l * b_e + p.link.friction,
        kappa,
        k_amp,
        k_t: p.sensors.tachometer.gain,
        k_acc: p.sensors.accelerometer.gain,
        k_s,
        l,
        k_e,
        b_e,
        wc: core::f64::consts::TAU * p.sensors.accelerometer.bandwidth_hz,
    })
}

/// `(D2, D1)`: what the K3 feedback adds to the `s^2` and `s` coefficients (eq. (17)'s `k_a`
/// and `k_v k_a`), for analytic laws.
fn feedback_terms(cfg: &SimConfig<f64>, u: &Units) -> Result<(f64, f64), Error> {
    let g = AnalyticGains::of(&cfg.controller.laws);
    let k_v = || g.k_v.ok_or(Error::OutOfRange { param: "laws.g_v" });
    let k_a = || g.k_a.ok_or(Error::OutOfRange { param: "laws.g_a" });
    Ok(match (cfg.controller.feedback, cfg.controller.topology) {
        (Feedback::Integral, _) => (0.0, 0.0),
        (Feedback::Velocity, _) => (u.k_amp * u.k_t * k_v()?, 0.0),
        (Feedback::AccelVelocity, Topology::Cascade) => {
            let (kv, ka) = (k_v()?, k_a()?);
            (u.k_amp * u.k_acc * ka, u.k_amp * u.k_t * kv * ka)
        }
        (Feedback::AccelVelocity, Topology::Parallel) => {
            let (kv, ka) = (k_v()?, k_a()?);
            (u.k_amp * (u.k_t * kv + u.k_acc * ka), 0.0)
        }
    })
}

/// The characteristic polynomial `[a3, a2, a1, a0]` (descending) of the continuous
/// post-contact force loop with the analytic laws of eq. (15) and `G_f = k_f / s`, in this
/// crate's units, without the accelerometer band (as eq. (17)). Implements eqs. (17)-(18) and
/// (21)-(22) in their common denominator:
///
/// `J s^3 + (B + D2) s^2 + (K + D1 + kappa k_f B) s + kappa k_f K`, where `K = l^2 k_e`,
/// `B = l^2 B_e + c`, `kappa = k_amp k_s / l`, and (`k_t`, `k_acc` the tachometer and
/// accelerometer gains) `D2 = D1 = 0` for the integral law (eq. (21)), `D2 = k_amp k_t k_v`,
/// `D1 = 0` for velocity feedback, `D2 = k_amp k_acc k_a`, `D1 = k_amp k_t k_v k_a` for the
/// cascade of eq. (9) (eq. (17)), `D2 = k_amp (k_t k_v + k_acc k_a)`, `D1 = 0` in parallel.
///
/// So eq. (17)'s symbols are, in ours: `B_e -> l^2 B_e + c`, `k_e -> l^2 k_e`,
/// `k_f -> k_amp k_s k_f / l`, `k_a -> k_amp k_acc k_a`, `k_v -> k_t k_v / k_acc`.
/// `k_f` is taken from the configuration's G_f, which must be `k_f / s`.
///
/// # Errors
/// `"laws.g_f"`, `"laws.g_v"`, `"laws.g_a"` ([`Error::OutOfRange`]) for a law the feedback uses
/// that is not of the form of eq. (15); `"environment.model"` for Hunt-Crossley;
/// `"actuator.gain"` when `k_amp k_s <= 0`.
pub fn characteristic_polynomial(
    cfg: &SimConfig<f64>,
    env: &Environment<f64>,
) -> Result<[f64; 4], Error> {
    let u = units(cfg, env)?;
    let (d2, d1) = feedback_terms(cfg, &u)?;
    let k_f = AnalyticGains::of(&cfg.controller.laws)
        .k_f
        .ok_or(Error::OutOfRange { param: "laws.g_f" })?;
    let kf = u.kappa * k_f;
    Ok([u.j, u.b + d2, u.k + d1 + kf * u.b, kf * u.k])
}

/// The Routh bound on `k_f` (`G_f = k_f / s`, this crate's units) of the continuous
/// post-contact loop with the analytic laws (see [`characteristic_polynomial`]). Implements
/// eqs. (19) and (23): eq. (23) for [`Feedback::Integral`], eq. (19) for
/// [`Feedback::AccelVelocity`] in cascade, and the same Routh condition `a2 a1 > a3 a0` for
/// velocity feedback and the parallel topology:
///
/// `0 < kappa k_f < (B + D2)(K + D1) / (J K - B (B + D2))` when `J K > B (B + D2)`,
///
/// returned divided by `kappa = k_amp k_s / l`. `Ok(None)`: every `k_f > 0` is stable
/// (`J K <= B (B + D2)`); `Ok(Some(0.0))`: none is (`K = 0` or `B + D2 <= 0`). G_f's own gain
/// in `cfg` is ignored; G_v, G_a must be of the form of eq. (15).
///
/// # Errors
/// As [`characteristic_polynomial`], without the G_f requirement.
pub fn routh_bound_kf(cfg: &SimConfig<f64>, env: &Environment<f64>) -> Result<Option<f64>, Error> {
    let u = units(cfg, env)?;
    let (d2, d1) = feedback_terms(cfg, &u)?;
    let a2 = u.b + d2;
    if u.k <= 0.0 || a2 <= 0.0 || u.k + d1 <= 0.0 {
        return Ok(Some(0.0));
    }
    let den = u.j * u.k - u.b * a2;
    if den <= 0.0 {
        return Ok(None);
    }
    Ok(Some(a2 * (u.k + d1) / den / u.kappa))
}

// ---- polynomials, ascending powers of s, fixed capacity ----

const P: usize = 16;
type Poly = [f64; P];

fn poly(c: &[f64]) -> Poly {
    let mut p = [0.0; P];
    p[..c.len()].copy_from_slice(c);
    p
}

fn mul(a: &Poly, b: &Poly) -> Poly {
    let mut p = [0.0; P];
    for (i, &x) in a.iter().enumerate() {
        if x != 0.0 {
            for (j, &y) in b.iter().enumerate().take(P - i) {
                p[i + j] += x * y;
            }
        }
    }
    p
}

fn add(a: &Poly, b: &Poly) -> Poly {
    let mut p = *a;
    for (x, y) in p.iter_mut().zip(b) {
        *x += y;
    }
    p
}

fn scale(a: &Poly, k: f64) -> Poly {
    a.map(|x| x * k)
}

/// A law's numerator and denominator, ascending.
fn parts(law: &ContinuousLaw) -> (Poly, Poly) {
    let asc = |d: &[f64; 3]| poly(&[d[2], d[1], d[0]]);
    (asc(&law.num), asc(&law.den))
}

/// The continuous loop polynomial `p0 + k_f p1` with `G_f = k_f / s` and the configured G_v,
/// G_a (any proper law of order <= 2), optionally with the accelerometer's Butterworth band.
fn loop_polynomial(cfg: &SimConfig<f64>, u: &Units, band: bool) -> (Poly, Poly) {
    let laws = &cfg.controller.laws;
    let s = poly(&[0.0, 1.0]);
    let one = poly(&[1.0]);
    // Link in joint coordinates: J s^2 + B s + K; sensed force per rad: k_s l (B_e s + k_e).
    let plant = poly(&[u.k, u.b, u.j]);
    let force = poly(&[u.k_s * u.l * u.k_e, u.k_s * u.l * u.b_e]);
    // Accelerometer H = n_h / d_h (unity DC gain).
    let (n_h, d_h) = if band {
        let w2 = u.wc * u.wc;
        (
            poly(&[w2]),
            poly(&[w2, core::f64::consts::SQRT_2 * u.wc, 1.0]),
        )
    } else {
        (one, one)
    };
    let (n_v, d_v) = parts(&laws.g_v);
    let (n_a, d_a) = parts(&laws.g_a);
    let vel = scale(&s, u.k_t); // y_v per rad
    let acc = scale(&mul(&mul(&s, &s), &n_h), u.k_acc); // y_a per rad, over d_h
                                                        // The K3 feedback torque per rad is -k_amp n_q / d_q.
    let (n_q, d_q) = match (cfg.controller.feedback, cfg.controller.topology) {
        (Feedback::Integral, _) => ([0.0; P], one),
        (Feedback::Velocity, _) => (mul(&n_v, &vel), d_v),
        (Feedback::AccelVelocity, Topology::Cascade) => (
            mul(&n_a, &add(&mul(&mul(&n_v, &vel), &d_h), &mul(&acc, &d_v))),
            mul(&mul(&d_a, &d_v), &d_h),
        ),
        (Feedback::AccelVelocity, Topology::Parallel) => (
            add(
                &mul(&mul(&n_v, &vel), &mul(&d_a, &d_h)),
                &mul(&mul(&n_a, &acc), &d_v),
            ),
            mul(&mul(&d_a, &d_v), &d_h),
        ),
    };
    // s d_q (J s^2 + B s + K) + k_amp s n_q + k_f k_amp d_q k_s l (B_e s + k_e) = 0
    let p0 = add(
        &mul(&mul(&s, &d_q), &plant),
        &scale(&mul(&s, &n_q), u.k_amp),
    );
    let p1 = scale(&mul(&d_q, &force), u.k_amp);
    (p0, p1)
}

/// Routh on `p0 + k p1` with the common factors of `s` (pole-zero pairs cancelled at the
/// origin, e.g. `G_a = k_a / s` against the acceleration) removed.
fn stable_at(p0: &Poly, p1: &Poly, k: f64) -> bool {
    let shift = (0..P).find(|&i| p0[i] != 0.0 || p1[i] != 0.0).unwrap_or(P);
    let p = add(p0, &scale(p1, k));
    let mut desc = [0.0; P];
    let n = P - shift;
    for i in 0..n {
        desc[n - 1 - i] = p[shift + i];
    }
    routh_stable(&desc[..n])
}

/// Smallest and largest `k_f` searched by the numeric bounds.
const K_MIN: f64 = 1e-4;
const K_MAX: f64 = 1e10;

/// The largest `k` in `(K_MIN, K_MAX)` below which `stable(k)` holds from the first stable
/// grid point on: a log grid of 10 points per decade, then 60 bisections. `Some(0.0)` if no grid
/// point is stable, `None` if none is unstable after the first stable one.
fn search(stable: impl Fn(f64) -> bool) -> Option<f64> {
    let steps = (libm::log10(K_MAX / K_MIN) * 10.0) as usize;
    let at = |i: usize| K_MIN * libm::pow(10.0, i as f64 / 10.0);
    let first = (0..=steps).find(|&i| stable(at(i)));
    let first = match first {
        Some(i) => i,
        None => return Some(0.0),
    };
    let bad = (first + 1..=steps).find(|&i| !stable(at(i)))?;
    let (mut lo, mut hi) = (at(bad - 1), at(bad));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// The bound on `k_f` (`G_f = k_f / s`) of the continuous post-contact loop with the
/// configuration's own G_v and G_a (any laws, e.g. eq. (24)), found by Routh on the exact loop
/// polynomial and bisection (10 grid points per decade over `[1e-4, 1e10]`, then 60 halvings).
/// With `accelerometer_band` the 2nd-order Butterworth band of the accelerometer is in the
/// loop; without it and with analytic laws this equals [`routh_bound_kf`]. `Ok(None)`: stable
/// up to 1e10.
///
/// # Errors
/// `"environment.model"` for Hunt-Crossley, `"actuator.gain"` when `k_amp k_s <= 0`, the
/// link's fields.
pub fn continuous_bound_kf(
    cfg: &SimConfig<f64>,
    env: &Environment<f64>,
    accelerometer_band: bool,
) -> Result<Option<f64>, Error> {
    let u = units(cfg, env)?;
    let (p0, p1) = loop_polynomial(cfg, &u, accelerometer_band);
    Ok(search(|k| stable_at(&p0, &p1, k)))
}

/// The bound on `k_f` of the DISCRETE post-contact loop: the ZOH plant at `cfg.dt` in contact
/// with `env` (accelerometer band included), the configured G_v, G_a and `G_f = k_f / s`, all
/// Tustin-designed as the controller runs them (prewarp per the configuration); stable when
/// the spectral radius of the closed-loop state matrix is below 1. Same search as
/// [`continuous_bound_kf`].
///
/// # Errors
/// The plant's and laws' construction errors; `"environment.model"` for Hunt-Crossley.
pub fn discrete_bound_kf(
    cfg: &SimConfig<f64>,
    env: &Environment<f64>,
) -> Result<Option<f64>, Error> {
    let mut plant_cfg = cfg.plant;
    plant_cfg.environment = *env;
    let plant = DiscretePlant::zoh(&plant_cfg, true, cfg.dt)?;
    let ctrl = cfg.controller;
    ctrl.validate()?;
    let design = |k: f64| -> Result<ClosedLoop, Error> {
        let mut ctrl = ctrl;
        ctrl.laws.g_f = ContinuousLaw::named("g_f.num", "g_f.den", &[k], &[1.0, 0.0])?;
        let laws = DiscreteLaws::<f64>::design(&ctrl, cfg.dt)?;
        ClosedLoop::new(&plant, &laws, ctrl.feedback, ctrl.topology, Loop::Force)
    };
    design(1.0)?;
    Ok(search(|k| design(k).is_ok_and(|c| c.is_stable())))
}
