//! Fixed-step RK4 of the continuous plant, with the contact boundary `x = 0` located inside a
//! sub-step so the two sides are integrated separately (the force of eq. (2) jumps there).

use super::environment::Environment;
use num_traits::Float;

/// Continuous state: `θ, θ', y, y'` (tip accelerometer low-pass output and its rate), then the
/// work integrals `E_a, E_c, E_friction, E_disturbance` of eq. (6). The integrals are
/// accumulated from the same RK4 stages as the motion (the RK4 quadrature of their integrands),
/// so the energy balance closes to the integrator's accuracy; they are not state variables of
/// the dynamics, so the stages only advance the first four entries.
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

/// A force law in joint coordinates: the contact-side force at `θ, θ'` and its rate.
pub(crate) trait ForceLaw<T: Float>: Copy {
    /// The force law extended past `x = 0` (the contact side), clamped when unilateral.
    fn force(&self, theta: T, omega: T) -> T;
    /// `d f / dt` at `θ, θ'` with joint acceleration `alpha`, given the force `f` there.
    fn rate(&self, theta: T, omega: T, alpha: T, f: T) -> T;
}

/// Kelvin-Voigt in joint coordinates. Implements eq. (2) with its constants folded:
/// `f = k_e l θ + b_e l θ'`, clamped at `>= 0` when `UNILATERAL`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Linear<T, const UNILATERAL: bool> {
    pub kl: T,
    pub bl: T,
}

impl<T: Float, const UNILATERAL: bool> ForceLaw<T> for Linear<T, UNILATERAL> {
    #[inline(always)]
    fn force(&self, theta: T, omega: T) -> T {
        let f = self.kl * theta + self.bl * omega;
        if UNILATERAL {
            f.max(T::zero())
        } else {
            f
        }
    }

    #[inline(always)]
    fn rate(&self, _theta: T, omega: T, alpha: T, f: T) -> T {
        if UNILATERAL && f <= T::zero() {
            T::zero()
        } else {
            self.kl * omega + self.bl * alpha
        }
    }
}

/// Any force law, through [`Environment::contact_force`] at `x = l θ`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct General<T> {
    env: Environment<T>,
    length: T,
}

impl<T: Float> ForceLaw<T> for General<T> {
    #[inline]
    fn force(&self, theta: T, omega: T) -> T {
        let l = self.length;
        self.env.contact_force(l * theta, l * omega)
    }

    #[inline]
    fn rate(&self, theta: T, omega: T, alpha: T, _f: T) -> T {
        let l = self.length;
        self.env.contact_force_rate(l * theta, l * omega, l * alpha)
    }
}

/// The force law of a plant, chosen once at construction.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Law<T> {
    /// Unilateral Kelvin-Voigt.
    Clamped(Linear<T, true>),
    /// Literal Kelvin-Voigt (may pull).
    Literal(Linear<T, false>),
    /// Hunt-Crossley (or any other).
    General(General<T>),
}

impl<T: Float> ForceLaw<T> for Law<T> {
    #[inline]
    fn force(&self, theta: T, omega: T) -> T {
        match self {
            Law::Clamped(l) => l.force(theta, omega),
            Law::Literal(l) => l.force(theta, omega),
            Law::General(l) => l.force(theta, omega),
        }
    }

    #[inline]
    fn rate(&self, theta: T, omega: T, alpha: T, f: T) -> T {
        match self {
            Law::Clamped(l) => l.rate(theta, omega, alpha, f),
            Law::Literal(l) => l.rate(theta, omega, alpha, f),
            Law::General(l) => l.rate(theta, omega, alpha, f),
        }
    }
}

/// The right-hand side for one control period: parameters folded into the constants the
/// derivative needs (computed once per plant), plus the held inputs (once per period).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dynamics<T, F = Law<T>> {
    pub law: F,
    length: T,
    /// `l / J`, `c / J`.
    l_j: T,
    c_j: T,
    /// `l wc^2`, `wc^2`, `sqrt(2) wc` of the accelerometer's Butterworth low-pass.
    l_wc2: T,
    wc2: T,
    sqrt2_wc: T,
    /// Joint friction `c`, for its work integral.
    friction: T,
    inertia: T,
    /// Held inputs and `(τ_a - τ_n) / J`.
    tau_a: T,
    tau_n: T,
    a0: T,
}

/// The derivative of the motion `θ', θ'', y', y''` at a state on one side, with the force.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Eval<T> {
    d: [T; 4],
    pub f: T,
}

impl<T: Float> Eval<T> {
    /// Joint acceleration `θ''`.
    #[inline]
    pub fn alpha(&self) -> T {
        self.d[1]
    }
}

/// What one sub-step saw: time in contact, the largest force, the crossings out of the
/// surface, and the time off it after the first contact.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SubStep<T> {
    pub contact_time: T,
    pub peak: T,
    /// Located crossings from the contact side to the free side.
    pub exits: u32,
    /// Time on the free side once the plant has touched the surface.
    pub free_time: T,
}

impl<T: Float> Dynamics<T> {
    /// The dynamics of a link (`inertia` J, `length` l, `friction` c) on `env`, with the
    /// accelerometer corner `wc` (rad/s); inputs zero until [`Self::set_inputs`].
    pub fn new(inertia: T, length: T, friction: T, wc: T, env: Environment<T>) -> Self {
        let law = match (env.linear(), env.unilateral) {
            (Some((k, b)), true) => Law::Clamped(Linear {
                kl: k * length,
                bl: b * length,
            }),
            (Some((k, b)), false) => Law::Literal(Linear {
                kl: k * length,
                bl: b * length,
            }),
            (None, _) => Law::General(General { env, length }),
        };
        let two = T::one() + T::one();
        let mut d = Self {
            law,
            length,
            l_j: length / inertia,
            c_j: friction / inertia,
            l_wc2: length * wc * wc,
            wc2: wc * wc,
            sqrt2_wc: two.sqrt() * wc,
            friction,
            inertia,
            tau_a: T::zero(),
            tau_n: T::zero(),
            a0: T::zero(),
        };
        d.set_inputs(T::zero(), T::zero());
        d
    }

    /// The same dynamics with the force law `law` (a specialisation of `self.law`).
    #[inline]
    pub fn with_law<F: ForceLaw<T>>(&self, law: F) -> Dynamics<T, F> {
        Dynamics {
            law,
            length: self.length,
            l_j: self.l_j,
            c_j: self.c_j,
            l_wc2: self.l_wc2,
            wc2: self.wc2,
            sqrt2_wc: self.sqrt2_wc,
            friction: self.friction,
            inertia: self.inertia,
            tau_a: self.tau_a,
            tau_n: self.tau_n,
            a0: self.a0,
        }
    }

    /// Holds the applied torque `tau_a` and the disturbance `tau_n` (N m) for a period.
    #[inline]
    pub fn set_inputs(&mut self, tau_a: T, tau_n: T) {
        self.tau_a = tau_a;
        self.tau_n = tau_n;
        self.a0 = (tau_a - tau_n) / self.inertia;
    }
}

impl<T: Float, F: ForceLaw<T>> Dynamics<T, F> {
    /// `(τ_a - τ_n) / J` of the held inputs.
    #[inline]
    pub fn a0(&self) -> T {
        self.a0
    }

    /// Link length `l`.
    pub fn length(&self) -> T {
        self.length
    }

    /// `l / J`.
    pub fn l_j(&self) -> T {
        self.l_j
    }

    /// `c / J`.
    pub fn c_j(&self) -> T {
        self.c_j
    }

    /// Held torques `(τ_a, τ_n)`.
    #[inline]
    pub fn inputs(&self) -> (T, T) {
        (self.tau_a, self.tau_n)
    }

    /// Holds zero torques but the joint-acceleration input `a0` (for building propagators).
    pub fn set_a0(&mut self, a0: T) {
        self.tau_a = T::zero();
        self.tau_n = T::zero();
        self.a0 = a0;
    }

    /// The force rate at `s` on the contact side, where the derivative is `e`.
    #[inline]
    pub fn rate_at(&self, s: &X<T>, e: &Eval<T>) -> T {
        self.force_rate(s, e)
    }
}

impl<T: Float, F: ForceLaw<T>> Dynamics<T, F> {
    /// The derivative at `s` on the given side of the boundary. Implements eq. (1) with
    /// `τ_e = l f_e` and viscous joint friction, `J θ'' = τ_a - l f_e - τ_n - c θ'`, and the
    /// 2nd-order Butterworth low-pass of the tip acceleration `l θ''`.
    #[inline(always)]
    pub fn eval(&self, s: &X<T>, contact: bool) -> Eval<T> {
        self.eval4(&[s[THETA], s[OMEGA], s[ACC], s[ACC_RATE]], contact)
    }

    /// [`Self::eval`] on the motion part `θ, θ', y, y'` only.
    #[inline(always)]
    fn eval4(&self, s: &[T; 4], contact: bool) -> Eval<T> {
        let w = s[OMEGA];
        let f = if contact {
            self.law.force(s[THETA], w)
        } else {
            T::zero()
        };
        let alpha = self.a0 - self.l_j * f - self.c_j * w;
        let y_dd = self.l_wc2 * alpha - self.wc2 * s[ACC] - self.sqrt2_wc * s[ACC_RATE];
        Eval {
            d: [w, alpha, s[ACC_RATE], y_dd],
            f,
        }
    }

    /// One classical RK4 step of length `h` on one side of the boundary, from `s` where the
    /// derivative is `k1`; the work integrals get the RK4 quadrature of their integrands.
    /// Implements eq. (6)'s integrals `E_a = ∫ τ_a θ' dt` and `E_c = ∫ l f_e θ' dt` (and the
    /// friction and disturbance work eq. (5) leaves out).
    #[inline(always)]
    pub fn rk4(&self, s: &X<T>, k1: &Eval<T>, h: T, contact: bool) -> X<T> {
        let two = T::one() + T::one();
        let half = h / two;
        let k2 = self.eval4(&axpy(s, half, &k1.d), contact);
        let k3 = self.eval4(&axpy(s, half, &k2.d), contact);
        // The middle stages are summed as soon as both exist (the same sums as the weights
        // `1 2 2 1` written out), so fewer stage values stay live across the last stage.
        let (w1, w2, w3) = (k1.d[0], k2.d[0], k3.d[0]);
        let d23: [T; 4] = core::array::from_fn(|i| k2.d[i] + k3.d[i]);
        let fw23 = k2.f * w2 + k3.f * w3;
        let ww23 = w2 * w2 + w3 * w3;
        let k4 = self.eval4(&axpy(s, h, &k3.d), contact);
        let sixth = h / (two + two + two);
        let mut out = *s;
        for i in 0..4 {
            out[i] = s[i] + sixth * (k1.d[i] + two * d23[i] + k4.d[i]);
        }
        // θ' is the first derivative, so its quadrature is the θ increment itself.
        let dtheta = out[THETA] - s[THETA];
        let w4 = k4.d[0];
        let fw = k1.f * w1 + two * fw23 + k4.f * w4;
        let ww = w1 * w1 + two * ww23 + w4 * w4;
        out[E_A] = s[E_A] + self.tau_a * dtheta;
        out[E_C] = s[E_C] + sixth * self.length * fw;
        out[E_F] = s[E_F] + sixth * self.friction * ww;
        out[E_N] = s[E_N] + self.tau_n * dtheta;
        out
    }

    /// Signed distance to the boundary (in angle), positive on the side `contact` says.
    #[inline]
    fn side(&self, s: &X<T>, contact: bool) -> T {
        if contact {
            s[THETA]
        } else {
            -s[THETA]
        }
    }

    /// The force rate `d f / dt` at `s` on the contact side, where the derivative is `e`.
    #[inline]
    fn force_rate(&self, s: &X<T>, e: &Eval<T>) -> T {
        self.law.rate(s[THETA], s[OMEGA], e.alpha(), e.f)
    }

    /// Advances `s` by `h`, switching side (`contact`) at every located crossing. `k1` is the
    /// derivative at `s` on the side `contact` and is left as the derivative at the result.
    /// `touched` says whether the plant has been on the contact side before; it is set at the
    /// first crossing into contact, and free time counts only once it is set.
    #[inline(always)]
    pub fn substep(
        &self,
        s: &mut X<T>,
        contact: &mut bool,
        touched: &mut bool,
        k1: &mut Eval<T>,
        h: T,
    ) -> SubStep<T> {
        let mut out = SubStep {
            contact_time: T::zero(),
            peak: T::neg_infinity(),
            exits: 0,
            free_time: T::zero(),
        };
        let mut rem = h;
        let mut crossings = 0;
        while rem > T::zero() {
            let trial = self.rk4(s, k1, rem, *contact);
            if crossings >= MAX_CROSSINGS || self.side(&trial, *contact) >= T::zero() {
                let k_end = self.eval(&trial, *contact);
                self.segment(&mut out, s, k1, &trial, &k_end, rem, *contact);
                if !*contact && *touched {
                    out.free_time = out.free_time + rem;
                }
                *s = trial;
                *k1 = k_end;
                break;
            }
            let (tau, at) = self.locate(s, k1, &trial, rem, *contact);
            if *contact {
                let k_end = self.eval(&at, true);
                self.segment(&mut out, s, k1, &at, &k_end, tau, true);
                out.exits += 1;
            } else {
                out.peak = out.peak.max(T::zero());
                if *touched {
                    out.free_time = out.free_time + tau;
                }
                *touched = true;
            }
            *s = at;
            rem = rem - tau;
            *contact = !*contact;
            *k1 = self.eval(s, *contact);
            crossings += 1;
        }
        out
    }

    /// Finds the first time `tau` in `(0, h]` at which the trajectory from `s0` (derivative
    /// `k1`) leaves the side `contact`; returns it with the state there (already just across
    /// the boundary).
    #[inline(never)]
    fn locate(&self, s0: &X<T>, k1: &Eval<T>, s_h: &X<T>, h: T, contact: bool) -> (T, X<T>) {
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
            let st = self.rk4(s0, k1, t, contact);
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

    /// Books a piece of trajectory from `a` to `b` (derivatives `ka`, `kb`) of duration `dt`
    /// on one side.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn segment(
        &self,
        out: &mut SubStep<T>,
        a: &X<T>,
        ka: &Eval<T>,
        b: &X<T>,
        kb: &Eval<T>,
        dt: T,
        contact: bool,
    ) {
        if !contact {
            out.peak = out.peak.max(T::zero());
            return;
        }
        out.contact_time = out.contact_time + dt;
        let (f0, f1) = (ka.f, kb.f);
        out.peak = out.peak.max(f0).max(f1);
        // The interior peak needs the force to rise at `a` and fall at `b`.
        let r0 = self.force_rate(a, ka);
        let rising = r0 > T::zero();
        if !rising {
            return;
        }
        let r1 = self.force_rate(b, kb);
        let interior = hermite_max(f0, dt * r0, f1, dt * r1);
        if interior.is_finite() {
            out.peak = out.peak.max(interior);
        }
    }
}

#[inline(always)]
fn axpy<T: Float>(s: &X<T>, a: T, k: &[T; 4]) -> [T; 4] {
    [
        s[0] + a * k[0],
        s[1] + a * k[1],
        s[2] + a * k[2],
        s[3] + a * k[3],
    ]
}

/// The interior maximum of the cubic Hermite interpolant on `[0, 1]` through values `p0, p1`
/// with end slopes `m0, m1` (already scaled by the interval); `-inf` when it has none. Locates a
/// force peak between sub-step points to O(h^4) instead of the sampling error O(h^2).
#[inline(always)]
pub(crate) fn hermite_max<T: Float>(p0: T, m0: T, p1: T, m1: T) -> T {
    // The common case (no rise then fall) is decided inline, without a call.
    if !(m0 > T::zero() && m1 < T::zero()) {
        return T::neg_infinity();
    }
    hermite_interior(p0, m0, p1, m1)
}

/// [`hermite_max`] once the slopes say the interpolant rises then falls.
#[inline(never)]
fn hermite_interior<T: Float>(p0: T, m0: T, p1: T, m1: T) -> T {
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
