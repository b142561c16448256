//! A whole control period of RK4 sub-steps in one affine map, for the periods where nothing
//! happens inside: no boundary crossing and no unilateral clamp.
//!
//! On one side of the boundary with Kelvin-Voigt contact (or in free motion with any law) the
//! plant is linear time-invariant with the held input `a0 = (τ_a - τ_n) / J`, so the period's
//! RK4 sub-steps of it are exactly (in exact arithmetic) `z_n = P z_0 + g a0` on the motion
//! `z = (θ, θ', y, y')`, and the RK4 quadratures of the work integrals `E_c`, `E_friction` are
//! quadratic forms of the start (see [`ContactBound`] for the centred form used in contact).
//! Both are built at construction by running the sub-steps themselves on basis vectors, so the
//! map reproduces the sub-step loop up to rounding: the physics (step size, scheme, fidelity)
//! is unchanged, only the cost of a quiet period drops from one RK4 step per sub-step to one 4x4
//! product.
//! A period is taken this way only when bounds on the motion prove the sub-step loop would see
//! no crossing and no clamp. The loop's located force peak is reproduced too: at an end of the
//! period when the force cannot have a maximum inside, else by stepping the link's 2x2 motion
//! through the sub-step points with the loop's Hermite search.

use super::integrate::X;
use super::integrate::{
    hermite_max, Dynamics, Eval, ForceLaw, Linear, E_A, E_C, E_F, E_N, OMEGA, THETA,
};
use num_traits::Float;

/// The map of a period's sub-steps on one side.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Propagator<T> {
    /// Motion map, row-major.
    p: [[T; 4]; 4],
    /// Response of the motion to `a0`.
    g: [T; 4],
    /// `ΔE_c` and `ΔE_friction` as `q0 θ² + q1 θ'² + q2 a0² + q3 θ θ' + q4 θ a0 + q5 θ' a0`.
    ec: [T; 6],
    ef: [T; 6],
}

/// `substeps` sub-steps of length `h` of `dynamics` (a law without clamp, so superposition
/// holds) on the side `contact` from the motion `z` with input `a0`.
fn run<T: Float, F: ForceLaw<T>>(
    dynamics: &Dynamics<T, F>,
    contact: bool,
    h: T,
    substeps: u32,
    z: [T; 4],
    a0: T,
) -> X<T> {
    let mut d = *dynamics;
    d.set_a0(a0);
    let o = T::zero();
    let mut s = [z[0], z[1], z[2], z[3], o, o, o, o];
    for _ in 0..substeps {
        let k1 = d.eval(&s, contact);
        s = d.rk4(&s, &k1, h, contact);
    }
    s
}

/// `substeps` sub-steps without input from each unit motion `e_j` (the columns of the motion map;
/// the first two are also the pure `θ` and `θ'` points of the work forms).
fn basis_runs<T: Float, F: ForceLaw<T>>(
    dynamics: &Dynamics<T, F>,
    contact: bool,
    h: T,
    substeps: u32,
) -> [X<T>; 4] {
    let (o, i) = (T::zero(), T::one());
    core::array::from_fn(|j| {
        let mut e = [o; 4];
        e[j] = i;
        run(dynamics, contact, h, substeps, e, o)
    })
}

/// The motion map of the basis runs, row-major.
fn motion_map<T: Float>(runs: &[X<T>; 4]) -> [[T; 4]; 4] {
    core::array::from_fn(|r| core::array::from_fn(|j| runs[j][r]))
}

/// `P z` for a row-major 4x4 `P`.
#[inline(always)]
fn mul<T: Float>(p: &[[T; 4]; 4], z: &[T; 4]) -> [T; 4] {
    let row = |r: &[T; 4]| z[0] * r[0] + z[1] * r[1] + z[2] * r[2] + z[3] * r[3];
    [row(&p[0]), row(&p[1]), row(&p[2]), row(&p[3])]
}

impl<T: Float> Propagator<T> {
    /// The map of free motion (any law: the force is zero there).
    fn build<F: ForceLaw<T>>(dynamics: &Dynamics<T, F>, h: T, substeps: u32) -> Self {
        let run = |z: [T; 4], a0: T| run(dynamics, false, h, substeps, z, a0);
        let (o, i) = (T::zero(), T::one());
        let basis = basis_runs(dynamics, false, h, substeps);
        let p = motion_map(&basis);
        let sg = run([o; 4], i);
        let g = [sg[0], sg[1], sg[2], sg[3]];
        // Polarisation of the two quadratic forms over (θ, θ', a0); the pure θ and θ' points
        // are the first two basis runs.
        let q = |t: T, w: T, a: T| {
            let s = run([t, w, o, o], a);
            (s[E_C], s[E_F])
        };
        let works = |s: &X<T>| (s[E_C], s[E_F]);
        let (tt, ww, aa) = (works(&basis[0]), works(&basis[1]), works(&sg));
        let (tw, ta, wa) = (q(i, i, o), q(i, o, i), q(o, i, i));
        let form = |k: fn((T, T)) -> T| {
            [
                k(tt),
                k(ww),
                k(aa),
                k(tw) - k(tt) - k(ww),
                k(ta) - k(tt) - k(aa),
                k(wa) - k(ww) - k(aa),
            ]
        };
        Self {
            p,
            g,
            ec: form(|v| v.0),
            ef: form(|v| v.1),
        }
    }

    /// The state after the period from `s` with input `a0` and held torques `tau_a`, `tau_n`.
    #[inline]
    fn apply(&self, s: &X<T>, a0: T, tau_a: T, tau_n: T) -> X<T> {
        let z = [s[0], s[1], s[2], s[3]];
        let m = mul(&self.p, &z);
        let mut out = *s;
        for r in 0..4 {
            out[r] = m[r] + self.g[r] * a0;
        }
        let (t, w) = (z[0], z[1]);
        let form = |q: &[T; 6]| {
            t * (q[0] * t + q[3] * w + q[4] * a0) + w * (q[1] * w + q[5] * a0) + q[2] * a0 * a0
        };
        let dtheta = out[THETA] - s[THETA];
        out[E_A] = s[E_A] + tau_a * dtheta;
        out[E_C] = s[E_C] + form(&self.ec);
        out[E_F] = s[E_F] + form(&self.ef);
        out[E_N] = s[E_N] + tau_n * dtheta;
        out
    }
}

/// The contact side (Kelvin-Voigt with `k_e > 0`), in coordinates centred on the equilibrium
/// `θ_eq = a0 / K` (`K = k_e l^2 / J`), where the input drops out: the RK4 map of an affine
/// system commutes with the shift to its fixed point, so `z_n = z_eq + P (z_0 - z_eq)` with
/// `z_eq = (θ_eq, 0, 0, 0)`, `ΔE_c = Q_c(u, θ') + l f_eq Δθ` (`u = θ - θ_eq`, `f_eq = k_e l
/// θ_eq`; the RK4 quadrature of `θ'` is `Δθ`) and `ΔE_friction = Q_f(u, θ')`. Centring keeps
/// a resting contact from summing large cancelling terms every period.
///
/// Bounds: the deviation has the non-increasing energy `K u^2 + θ'^2`, so with radius `R` at
/// the start of the period every sub-step point and RK4 stage stays within `margin * R` of it.
#[derive(Clone, Copy, Debug)]
struct ContactBound<T> {
    /// Motion map without input.
    p: [[T; 4]; 4],
    /// One sub-step of the link's own motion `(u, θ')` (autonomous in centred coordinates).
    m1: [[T; 2]; 2],
    /// Whether `sqrt(K - D^2 / 4) dt < 3` (below pi): the force, a damped sinusoid about
    /// `f_eq`, then has at most one extremum per period, so a period that does not rise then
    /// fall has its peak at an end.
    one_extremum: bool,
    h: T,
    substeps: u32,
    /// `Q_c`, `Q_f` as `q0 u^2 + q1 θ'^2 + q2 u θ'`.
    qc: [T; 3],
    qf: [T; 3],
    length: T,
    /// `K`.
    k: T,
    /// `margin^2`.
    margin2: T,
    /// `(k_e l / sqrt(K) + b_e l)^2 margin^2`, or `None` when the surface may pull.
    clamp2: Option<T>,
    kl: T,
}

impl<T: Float> ContactBound<T> {
    /// The state after the period from `s` with equilibrium `theta_eq` and held torques.
    #[inline]
    fn apply(&self, s: &X<T>, theta_eq: T, tau_a: T, tau_n: T) -> X<T> {
        let (u, w) = (s[THETA] - theta_eq, s[OMEGA]);
        let m = mul(&self.p, &[u, w, s[2], s[3]]);
        let mut out = *s;
        out[THETA] = theta_eq + m[0];
        out[OMEGA] = m[1];
        out[2] = m[2];
        out[3] = m[3];
        let dtheta = out[THETA] - s[THETA];
        let form = |q: &[T; 3]| u * (q[0] * u + q[2] * w) + q[1] * w * w;
        out[E_A] = s[E_A] + tau_a * dtheta;
        out[E_C] = s[E_C] + form(&self.qc) + self.length * self.kl * theta_eq * dtheta;
        out[E_F] = s[E_F] + form(&self.qf);
        out[E_N] = s[E_N] + tau_n * dtheta;
        out
    }
}

impl<T: Float> ContactBound<T> {
    /// The peak the sub-step loop would book inside the period from `(u, θ')`: the force at
    /// every sub-step point and the Hermite maximum of each sub-step that rises then falls.
    /// Only the link's own motion is stepped, one 2x2 product per sub-step.
    fn peak_inside<F: ForceLaw<T>>(&self, dynamics: &Dynamics<T, F>, u: T, w: T, theta_eq: T) -> T {
        let at = |u: T, w: T| {
            let o = T::zero();
            let s = [theta_eq + u, w, o, o, o, o, o, o];
            let e = dynamics.eval(&s, true);
            (e.f, dynamics.rate_at(&s, &e))
        };
        let (mut u, mut w) = (u, w);
        let (mut f0, mut r0) = at(u, w);
        let mut peak = f0;
        let m = &self.m1;
        for _ in 0..self.substeps {
            (u, w) = (m[0][0] * u + m[0][1] * w, m[1][0] * u + m[1][1] * w);
            let (f1, r1) = at(u, w);
            peak = peak.max(f1);
            let interior = hermite_max(f0, self.h * r0, f1, self.h * r1);
            if interior.is_finite() {
                peak = peak.max(interior);
            }
            (f0, r0) = (f1, r1);
        }
        peak
    }
}

/// The period maps of a plant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Period<T> {
    free: Propagator<T>,
    contact: Option<ContactBound<T>>,
    dt: T,
    h: T,
    /// The sub-steps of `h` summed as the loop sums them (the contact time of a full period).
    contact_time: T,
}

/// What a quiet period did.
pub(crate) struct Quiet<T> {
    pub x: X<T>,
    pub peak: T,
    pub contact_time: T,
}

impl<T: Float> Period<T> {
    /// The maps for `dynamics` (inputs irrelevant) with `substeps` sub-steps of `h`; `linear` is
    /// the Kelvin-Voigt `(k_e l, b_e l, unilateral)` when the law is linear.
    pub fn new(dynamics: &Dynamics<T>, linear: Option<(T, T, bool)>, h: T, substeps: u32) -> Self {
        let mut contact_time = T::zero();
        for _ in 0..substeps {
            contact_time = contact_time + h;
        }
        let dt = h * T::from(substeps).unwrap_or_else(T::one);
        let free = Propagator::build(dynamics, h, substeps);
        let contact = linear.and_then(|(kl, bl, unilateral)| {
            let lin = dynamics.with_law(Linear::<T, false> { kl, bl });
            let k = dynamics.l_j() * kl;
            let d = dynamics.l_j() * bl + dynamics.c_j();
            let sk = k.sqrt();
            let two = T::one() + T::one();
            let three = two + T::one();
            if k <= T::zero() {
                return None;
            }
            // RK4 stages move at most (1 + 2 h |A|) away, |A| <= sqrt(K) + D in the energy norm.
            let wd2 = k - d * d / (two * two);
            let one_extremum = wd2 <= T::zero() || wd2.sqrt() * dt < three;
            let m = (T::one() + two * h * (sk + d)) * T::from(1.01).unwrap_or_else(T::one);
            let margin2 = m * m;
            let c = kl / sk + bl;
            let (o, i) = (T::zero(), T::one());
            let basis = basis_runs(&lin, true, h, substeps);
            let uw = run(&lin, true, h, substeps, [i, i, o, o], o);
            let works = |s: &X<T>| (s[E_C], s[E_F]);
            let (uu, ww, uw) = (works(&basis[0]), works(&basis[1]), works(&uw));
            let one_substep = |u: T, w: T| {
                let s = run(&lin, true, h, 1, [u, w, o, o], o);
                [s[THETA], s[OMEGA]]
            };
            let (cu, cw) = (one_substep(i, o), one_substep(o, i));
            Some(ContactBound {
                p: motion_map(&basis),
                m1: [[cu[0], cw[0]], [cu[1], cw[1]]],
                one_extremum,
                h,
                substeps,
                qc: [uu.0, ww.0, uw.0 - uu.0 - ww.0],
                qf: [uu.1, ww.1, uw.1 - uu.1 - ww.1],
                length: dynamics.length(),
                k,
                margin2,
                clamp2: unilateral.then_some(c * c * margin2),
                kl,
            })
        });
        Self {
            free,
            contact,
            dt,
            h,
            contact_time,
        }
    }

    /// The period's length as the sub-step loop sums it (`substeps` times `h`).
    #[inline]
    pub fn duration(&self) -> T {
        self.contact_time
    }

    /// The period from `s` (derivative `k1` on the side `contact`) in one map, when the bounds
    /// prove the sub-step loop would give the same (up to rounding); `None` otherwise.
    #[inline]
    pub fn quiet<F: ForceLaw<T>>(
        &self,
        dynamics: &Dynamics<T, F>,
        s: &X<T>,
        k1: &Eval<T>,
        contact: bool,
        peak: T,
    ) -> Option<Quiet<T>> {
        let a0 = dynamics.a0();
        let (tau_a, tau_n) = dynamics.inputs();
        let (theta, omega) = (s[THETA], s[OMEGA]);
        if !contact {
            // (Written so that NaN fails every test and falls back to the loop.)
            let before = theta < T::zero();
            if !before {
                return None;
            }
            let x = self.free.apply(s, a0, tau_a, tau_n);
            // θ' is monotone in free motion and RK4 stages lie within h |θ''| of it, so every
            // sub-step point has θ <= θ_0 + dt (max θ' + h max |θ''|) < 0: no crossing.
            let w_end = x[OMEGA];
            let w = omega.max(w_end).max(T::zero());
            let a = a0.abs() + dynamics.c_j() * omega.abs().max(w_end.abs());
            let reach = self.dt * (w + self.h * a) * T::from(1.01).unwrap_or_else(T::one);
            let clear = theta + reach < T::zero();
            if !clear {
                return None;
            }
            return Some(Quiet {
                x,
                peak: peak.max(T::zero()),
                contact_time: T::zero(),
            });
        }
        let b = self.contact.as_ref()?;
        let theta_eq = a0 / b.k;
        let pushing = theta_eq > T::zero();
        if !pushing {
            return None;
        }
        let u = theta - theta_eq;
        let r2 = (b.k * u * u + omega * omega) * b.margin2;
        // Every stage keeps θ > 0 (no crossing) and, if unilateral, f > 0 (no clamp).
        let inside = b.k * theta_eq * theta_eq > r2;
        if !inside {
            return None;
        }
        if let Some(c2) = b.clamp2 {
            let f_eq = b.kl * theta_eq;
            let pressed = f_eq * f_eq > c2 * (r2 / b.margin2);
            if !pressed {
                return None;
            }
        }
        let x = b.apply(s, theta_eq, tau_a, tau_n);
        let k_end = dynamics.eval(&x, true);
        let mut peak = peak.max(k1.f).max(k_end.f);
        let rise_fall =
            dynamics.rate_at(s, k1) > T::zero() && dynamics.rate_at(&x, &k_end) < T::zero();
        if rise_fall || !b.one_extremum {
            peak = peak.max(b.peak_inside(dynamics, u, omega, theta_eq));
        }
        Some(Quiet {
            x,
            peak,
            contact_time: self.contact_time,
        })
    }
}
