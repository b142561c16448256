//! Fixed-step RK4 of the continuous plant, with the contact boundary `x = 0` located inside a
//! sub-step so the two sides are integrated separately (the force of eq. (2) jumps there).

use super::environment::Environment;
use num_traits::Float;

/// Continuous state: `θ, θ', y, y'` (tip accelerometer low-pass output and its rate), then the
/// work integrals `E_a, E_c, E_friction, E_disturbance` of eq. (6), integrated with the same
/// scheme so the energy balance closes to the integrator's accuracy.
pub(crate) type X<T> = [T; 8];

pub(crate) const THETA: usize = 0;
pub(crate) const OMEGA: usize = 1;
pub(crate) const ACC: usize = 2;
const ACC_RATE: usize = 3;
pub(crate) const E_A: usize = 4;
pub(crate) const E_C: usize = 5;
pub(crate) const E_F: usize = 6;
pub(crate) const E_N: usize = 7;

/// Most boundary crossings handled inside one sub-step; beyond that the rest of the sub-step is
/// integrated on the side it started (only a grazing chatter would get here).
const MAX_CROSSINGS: usize = 4;
/// Iteration bound of the crossing search (Illinois regula falsi with bisection fallback).
const MAX_ROOT_ITERS: usize = 60;

/// The right-hand side for one control period: parameters plus the held inputs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dynamics<T> {
    pub inertia: T,
    pub length: T,
    pub friction: T,
    /// Accelerometer low-pass corner, rad/s.
    pub wc: T,
    pub env: Environment<T>,
    pub tau_a: T,
    pub tau_n: T,
}

/// What one sub-step saw: time in contact and the largest force.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SubStep<T> {
    pub contact_time: T,
    pub peak: T,
}

impl<T: Float> Dynamics<T> {
    /// Force and joint acceleration on the given side of the boundary.
    #[inline]
    pub fn force_accel(&self, s: &X<T>, contact: bool) -> (T, T) {
        let x = self.length * s[THETA];
        let xdot = self.length * s[OMEGA];
        let f = if contact {
            self.env.contact_force(x, xdot)
        } else {
            T::zero()
        };
        // eq. (1) with tau_e = l f_e and viscous joint friction.
        let alpha =
            (self.tau_a - self.length * f - self.tau_n - self.friction * s[OMEGA]) / self.inertia;
        (f, alpha)
    }

    #[inline]
    fn deriv(&self, s: &X<T>, contact: bool) -> X<T> {
        let (f, alpha) = self.force_accel(s, contact);
        let w = s[OMEGA];
        let sqrt2 = T::one() + T::one();
        let sqrt2 = sqrt2.sqrt();
        // 2nd-order Butterworth low-pass on the tip acceleration l θ''.
        let y_dd =
            self.wc * self.wc * (self.length * alpha - s[ACC]) - sqrt2 * self.wc * s[ACC_RATE];
        [
            w,
            alpha,
            s[ACC_RATE],
            y_dd,
            self.tau_a * w,
            self.length * f * w,
            self.friction * w * w,
            self.tau_n * w,
        ]
    }

    /// One classical RK4 step of length `h` on one side of the boundary.
    pub fn rk4(&self, s: &X<T>, h: T, contact: bool) -> X<T> {
        let two = T::one() + T::one();
        let half = h / two;
        let k1 = self.deriv(s, contact);
        let k2 = self.deriv(&axpy(s, half, &k1), contact);
        let k3 = self.deriv(&axpy(s, half, &k2), contact);
        let k4 = self.deriv(&axpy(s, h, &k3), contact);
        let sixth = h / (two + two + two);
        let mut out = *s;
        for i in 0..8 {
            out[i] = s[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
        }
        out
    }

    /// Signed distance to the boundary, positive on the side `contact` says.
    #[inline]
    fn side(&self, s: &X<T>, contact: bool) -> T {
        let x = self.length * s[THETA];
        if contact {
            x
        } else {
            -x
        }
    }

    /// The force and its rate at `s` on the contact side.
    fn force_and_rate(&self, s: &X<T>) -> (T, T) {
        let (f, alpha) = self.force_accel(s, true);
        let l = self.length;
        (
            f,
            self.env
                .contact_force_rate(l * s[THETA], l * s[OMEGA], l * alpha),
        )
    }

    /// Advances `s` by `h`, switching side (`contact`) at every located crossing.
    pub fn substep(&self, s: &mut X<T>, contact: &mut bool, h: T) -> SubStep<T> {
        let mut out = SubStep {
            contact_time: T::zero(),
            peak: T::neg_infinity(),
        };
        let mut rem = h;
        let mut crossings = 0;
        while rem > T::zero() {
            let trial = self.rk4(s, rem, *contact);
            if crossings >= MAX_CROSSINGS || self.side(&trial, *contact) >= T::zero() {
                self.segment(&mut out, s, &trial, rem, *contact);
                *s = trial;
                break;
            }
            let (tau, at) = self.locate(s, &trial, rem, *contact);
            self.segment(&mut out, s, &at, tau, *contact);
            *s = at;
            rem = rem - tau;
            *contact = !*contact;
            crossings += 1;
        }
        out
    }

    /// Finds the first time `tau` in `(0, h]` at which the trajectory from `s0` leaves the
    /// side `contact`; returns it with the state there (already just across the boundary).
    fn locate(&self, s0: &X<T>, s_h: &X<T>, h: T, contact: bool) -> (T, X<T>) {
        let (mut lo, mut hi) = (T::zero(), h);
        // d(lo) >= 0 by construction; a tiny negative start (a previous crossing's tolerance)
        // is treated as on the boundary.
        let mut d_lo = self.side(s0, contact).max(T::zero());
        let mut d_hi = self.side(s_h, contact);
        let mut s_hi = *s_h;
        let two = T::one() + T::one();
        let tol = h * T::epsilon() * (two * two * two);
        let mut last = 0i8;
        for _ in 0..MAX_ROOT_ITERS {
            if hi - lo <= tol {
                break;
            }
            let mut t = lo + (hi - lo) * d_lo / (d_lo - d_hi);
            if !(t > lo && t < hi) {
                t = (lo + hi) / two;
            }
            let st = self.rk4(s0, t, contact);
            let d = self.side(&st, contact);
            if d <= T::zero() {
                hi = t;
                d_hi = d.min(T::zero());
                s_hi = st;
                if last == -1 {
                    d_lo = d_lo / two; // Illinois: keep the stale end from stalling the secant
                }
                last = -1;
            } else {
                lo = t;
                d_lo = d;
                if last == 1 {
                    d_hi = d_hi / two;
                }
                last = 1;
            }
        }
        (hi, s_hi)
    }

    /// Books a piece of trajectory from `a` to `b` of duration `dt` on one side.
    fn segment(&self, out: &mut SubStep<T>, a: &X<T>, b: &X<T>, dt: T, contact: bool) {
        if !contact {
            out.peak = out.peak.max(T::zero());
            return;
        }
        out.contact_time = out.contact_time + dt;
        let (f0, r0) = self.force_and_rate(a);
        let (f1, r1) = self.force_and_rate(b);
        out.peak = out.peak.max(f0).max(f1);
        let interior = hermite_max(f0, dt * r0, f1, dt * r1);
        if interior.is_finite() {
            out.peak = out.peak.max(interior);
        }
    }
}

fn axpy<T: Float>(s: &X<T>, a: T, k: &X<T>) -> X<T> {
    let mut out = *s;
    for i in 0..8 {
        out[i] = s[i] + a * k[i];
    }
    out
}

/// The interior maximum of the cubic Hermite interpolant on `[0, 1]` through values `p0, p1`
/// with end slopes `m0, m1` (already scaled by the interval); `-inf` when it has none. Locates a
/// force peak between sub-step points to O(h^4) instead of the sampling error O(h^2).
pub(crate) fn hermite_max<T: Float>(p0: T, m0: T, p1: T, m1: T) -> T {
    if !(m0 > T::zero() && m1 < T::zero()) {
        return T::neg_infinity();
    }
    let c = |v: f64| T::from(v).unwrap_or_else(T::zero);
    // p'(s) = a s^2 + b s + m0.
    let a = c(6.0) * (p0 - p1) + c(3.0) * (m0 + m1);
    let b = c(6.0) * (p1 - p0) - c(4.0) * m0 - c(2.0) * m1;
    let s = if a.abs() <= T::epsilon() * (b.abs() + m0.abs()) {
        -m0 / b
    } else {
        let disc = (b * b - c(4.0) * a * m0).max(T::zero()).sqrt();
        // p' goes from + to - on (0, 1): the root with p'' < 0, computed without cancellation.
        let q = -(b + b.signum() * disc) / c(2.0);
        let (r1, r2) = (q / a, m0 / q);
        let ok = |r: T| r > T::zero() && r < T::one() && (c(2.0) * a * r + b) < T::zero();
        if ok(r1) {
            r1
        } else if ok(r2) {
            r2
        } else {
            return T::neg_infinity();
        }
    };
    if !(s > T::zero() && s < T::one()) {
        return T::neg_infinity();
    }
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = c(2.0) * s3 - c(3.0) * s2 + T::one();
    let h10 = s3 - c(2.0) * s2 + s;
    let h01 = c(-2.0) * s3 + c(3.0) * s2;
    let h11 = s3 - s2;
    h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
}

/// Whether RK4 with step `h` is stable for the linear mode `s^2 + 2 a s + b = 0` (`a, b >= 0`):
/// both roots `z = lambda h` inside `|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1`.
pub(crate) fn rk4_stable_quadratic<T: Float>(a: T, b: T, h: T) -> bool {
    let disc = a * a - b;
    let roots = if disc >= T::zero() {
        let r = disc.sqrt();
        [(-a + r, T::zero()), (-a - r, T::zero())]
    } else {
        let r = (-disc).sqrt();
        [(-a, r), (-a, -r)]
    };
    roots
        .iter()
        .all(|&(re, im)| rk4_gain(re * h, im * h) <= T::one() + T::epsilon())
}

/// `|R(z)|` of RK4 at `z = re + j im`.
fn rk4_gain<T: Float>(re: T, im: T) -> T {
    // Horner on R(z) = 1 + z (1 + z/2 (1 + z/3 (1 + z/4))) in complex arithmetic.
    let mul = |(a, b): (T, T), (c, d): (T, T)| (a * c - b * d, a * d + b * c);
    let mut acc = (T::one(), T::zero());
    for n in [4.0, 3.0, 2.0, 1.0] {
        let k = T::from(n).unwrap_or_else(T::one);
        acc = mul(acc, (re / k, im / k));
        acc = (acc.0 + T::one(), acc.1);
    }
    (acc.0 * acc.0 + acc.1 * acc.1).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_finds_the_peak_of_a_sine() {
        // sin on [1.4, 1.7] peaks at pi/2 = 1.0 exactly.
        let (a, b) = (1.4f64, 1.7f64);
        let h = b - a;
        let p = hermite_max(a.sin(), h * a.cos(), b.sin(), h * b.cos());
        assert!((p - 1.0).abs() < 5e-5, "{p}");
        assert!(1.0 - a.sin().max(b.sin()) > 5e-3);
        assert!(p > a.sin().max(b.sin()));
        // Monotone pieces have no interior maximum.
        assert_eq!(hermite_max(0.0, 1.0, 1.0, 1.0), f64::NEG_INFINITY);
    }

    #[test]
    fn rk4_stability_region() {
        // Imaginary axis: stable up to |z| = 2 sqrt(2).
        assert!(rk4_stable_quadratic(0.0, 2.8f64 * 2.8, 1.0));
        assert!(!rk4_stable_quadratic(0.0, 2.9f64 * 2.9, 1.0));
        // Real axis: stable down to z = -2.785.
        assert!(rk4_stable_quadratic(1.39f64, 0.0, 1.0)); // roots 0 and -2.78
        assert!(!rk4_stable_quadratic(1.40f64, 0.0, 1.0));
    }
}
