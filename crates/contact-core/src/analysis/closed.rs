//! The discrete closed loops as one state-space model: the ZOH plant of [`DiscretePlant`] and
//! the Tustin laws of [`DiscreteLaws`] in the DF2T form the controller runs, wired as
//! [`Loop`] says.

use super::plant::{unit, DiscretePlant, Signal, NP};
use super::Loop;
use crate::controller::{DiscreteLaw, DiscreteLaws, Feedback, LawState, Topology};
use crate::error::Error;
use crate::filter::IirState;
use nalgebra::{Complex, RowSVector, SMatrix, SVector};

/// `|z|` (Complex::norm needs std).
pub(crate) fn abs(z: Complex<f64>) -> f64 {
    libm::hypot(z.re, z.im)
}

/// Closed-loop states: the plant's 4, then two DF2T states for each of G_f, G_v, G_a (unused
/// ones stay zero: eigenvalues at z = 0 that touch nothing).
pub const STATES: usize = NP + 6;
const F: usize = NP;
const V: usize = NP + 2;
const A: usize = NP + 4;
/// Index of the reference input in a signal row.
const R: usize = STATES;

type Row = SVector<f64, { STATES + 1 }>;
/// A closed-loop state matrix.
pub type Square = SMatrix<f64, STATES, STATES>;

fn unit_row(i: usize) -> Row {
    let mut r = Row::zeros();
    r[i] = 1.0;
    r
}

/// Lowest frequency evaluated, in units of `1 / dt`: the loops hold free integrators (the
/// link's velocity, G_f, G_a) whose unobservable modes make `z = 1` itself singular.
pub(crate) const F_MIN_DT: f64 = 1e-6;

/// `x[k+1] = A x[k] + B r[k]`, `y[k] = C x[k]`: one loop of [`Loop`] closed at period `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedLoop {
    a: SMatrix<f64, STATES, STATES>,
    b: SVector<f64, STATES>,
    c: RowSVector<f64, STATES>,
    dt: f64,
    /// An exact closed-loop eigenvector at z = 1 to deflate (the G_f / G_a integrator pair).
    pub(crate) neutral: Option<SVector<f64, STATES>>,
}

struct Wiring {
    next: [Row; STATES],
}

impl Wiring {
    fn new() -> Self {
        Self {
            next: [Row::zeros(); STATES],
        }
    }

    /// Wire one DF2T law on the states `base, base + 1` with input row `e`; returns its output.
    fn law(&mut self, f: &DiscreteLaw<f64>, base: usize, e: Row) -> Row {
        let (b, a) = (f.b(), f.a());
        let s0 = unit_row(base);
        let s1 = unit_row(base + 1);
        self.next[base] = s1 - s0 * a[1] + e * (b[1] - a[1] * b[0]);
        self.next[base + 1] = -s0 * a[2] + e * (b[2] - a[2] * b[0]);
        s0 + e * b[0]
    }

    fn plant(&mut self, p: &DiscretePlant, u: Row) {
        for i in 0..NP {
            let mut r = u * p.bd[i];
            for j in 0..NP {
                r[j] += p.ad[(i, j)];
            }
            self.next[i] = r;
        }
    }
}

fn output(p: &DiscretePlant, s: Signal) -> Row {
    let mut r = Row::zeros();
    for j in 0..NP {
        r[j] = p.c(s)[j];
    }
    r
}

impl ClosedLoop {
    /// Close `loop_` around `plant` (free for the joint loops, in contact for the force loop)
    /// with the designed `laws`; `feedback` and `topology` wire the force loop's K3 chain and
    /// the topology the [`Loop::VelocityWithAcceleration`] loop.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] (`"loop"`) when the plant's contact state does not match the loop.
    pub fn new(
        plant: &DiscretePlant,
        laws: &DiscreteLaws<f64>,
        feedback: Feedback,
        topology: Topology,
        loop_: Loop,
    ) -> Result<Self, Error> {
        if plant.contact != (loop_ == Loop::Force) {
            return Err(Error::OutOfRange { param: "loop" });
        }
        let mut w = Wiring::new();
        let r = unit_row(R);
        let y_v = output(plant, Signal::Velocity);
        let y_a = output(plant, Signal::Acceleration);
        let y_f = output(plant, Signal::Force);
        let mut neutral = None;
        let (u, y) = match loop_ {
            Loop::Velocity => (w.law(&laws.g_v, V, r - y_v), y_v),
            Loop::Acceleration => (w.law(&laws.g_a, A, r - y_a), y_a),
            Loop::VelocityWithAcceleration => {
                let u_v = w.law(&laws.g_v, V, r - y_v);
                let u = match topology {
                    Topology::Cascade => w.law(&laws.g_a, A, u_v - y_a),
                    Topology::Parallel => u_v + w.law(&laws.g_a, A, -y_a),
                };
                (u, y_v)
            }
            Loop::Force => {
                let u_f = w.law(&laws.g_f, F, r - y_f);
                let fb = match (feedback, topology) {
                    (Feedback::Integral, _) => Row::zeros(),
                    (Feedback::Velocity, _) => w.law(&laws.g_v, V, -y_v),
                    (Feedback::AccelVelocity, Topology::Cascade) => {
                        let u_v = w.law(&laws.g_v, V, -y_v);
                        w.law(&laws.g_a, A, u_v - y_a)
                    }
                    (Feedback::AccelVelocity, Topology::Parallel) => {
                        w.law(&laws.g_v, V, -y_v) + w.law(&laws.g_a, A, -y_a)
                    }
                };
                if feedback == Feedback::AccelVelocity
                    && laws.g_f.dc_gain().is_none()
                    && laws.g_a.dc_gain().is_none()
                {
                    // Both integrators at DC: G_a holding +1 against G_f holding -1 is an
                    // equilibrium for every plant state, an exact eigenvector at z = 1 that
                    // no input reaches and no output sees.
                    let mut v = SVector::<f64, STATES>::zeros();
                    let (mut sa, mut sf): (LawState<f64>, LawState<f64>) =
                        (IirState::default(), IirState::default());
                    laws.g_a.init_steady(&mut sa, 0.0, 1.0);
                    laws.g_f.init_steady(&mut sf, 0.0, -1.0);
                    v[A] = sa.as_array()[0];
                    v[A + 1] = sa.as_array()[1];
                    v[F] = sf.as_array()[0];
                    v[F + 1] = sf.as_array()[1];
                    neutral = Some(v);
                }
                (u_f + fb, y_f)
            }
        };
        w.plant(plant, u);
        let mut a = SMatrix::<f64, STATES, STATES>::zeros();
        let mut b = SVector::<f64, STATES>::zeros();
        for (i, row) in w.next.iter().enumerate() {
            for j in 0..STATES {
                a[(i, j)] = row[j];
            }
            b[i] = row[R];
        }
        let mut c = RowSVector::<f64, STATES>::zeros();
        for j in 0..STATES {
            c[j] = y[j];
        }
        let neutral = neutral.filter(|v| (a * v - v).norm() <= 1e-9 * v.norm());
        Ok(Self {
            a,
            b,
            c,
            dt: plant.dt,
            neutral,
        })
    }

    /// The closed-loop state matrix.
    pub fn a(&self) -> &SMatrix<f64, STATES, STATES> {
        &self.a
    }

    /// The frequency response `C (z I - A)^-1 B` from the reference to the loop's output at
    /// `z = e^{j 2 pi f dt}`. Frequencies below `1e-6 / dt` are evaluated there (the loops hold
    /// unobservable integrator modes that make `z = 1` itself singular); infinite at a pole.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let f = f_hz.abs().max(F_MIN_DT / self.dt);
        let z = unit(f, self.dt);
        let m = SMatrix::<Complex<f64>, STATES, STATES>::identity() * z
            - self.a.map(|x| Complex::new(x, 0.0));
        match m.lu().solve(&self.b.map(|x| Complex::new(x, 0.0))) {
            Some(x) => self
                .c
                .iter()
                .zip(x.iter())
                .fold(Complex::new(0.0, 0.0), |acc, (&c, &x)| acc + x * c),
            None => Complex::new(f64::INFINITY, 0.0),
        }
    }

    /// The DC gain `|T(1)|`, extrapolated from `f0 = 1e-6 / dt` and `2 f0` (`|T|^2` is even in
    /// f, so `(4 |T(f0)|^2 - |T(2 f0)|^2) / 3` cancels its `f^2` term; error `O(f0^4)`).
    pub fn dc_gain(&self) -> f64 {
        let f0 = F_MIN_DT / self.dt;
        let g1 = abs(self.response(f0));
        let g2 = abs(self.response(2.0 * f0));
        libm::sqrt(((4.0 * g1 * g1 - g2 * g2) / 3.0).max(0.0))
    }

    /// The 3-dB bandwidth: the lowest frequency at which `|response|` falls to `dc_gain /
    /// sqrt(2)` (relative to the closed loop's own DC gain, not to 1), found on a log grid of 50
    /// points per decade from `1e-6 / dt` to Nyquist and refined by bisection to 1e-9
    /// relative. `None` if the gain stays above that level up to Nyquist `1 / (2 dt)`.
    pub fn bandwidth_hz(&self) -> Option<f64> {
        let level = self.dc_gain() / core::f64::consts::SQRT_2;
        let below = |f: f64| abs(self.response(f)) < level;
        let f_lo = F_MIN_DT / self.dt;
        let f_hi = 0.5 / self.dt;
        let steps = (libm::log10(f_hi / f_lo) * 50.0) as usize + 1;
        let ratio = libm::pow(f_hi / f_lo, 1.0 / steps as f64);
        let mut prev = f_lo;
        for i in 1..=steps {
            let f = if i == steps {
                f_hi
            } else {
                f_lo * libm::pow(ratio, i as f64)
            };
            if below(f) {
                let (mut lo, mut hi) = (prev, f);
                while hi - lo > 1e-9 * hi {
                    let mid = libm::sqrt(lo * hi);
                    if below(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(0.5 * (lo + hi));
            }
            prev = f;
        }
        None
    }

    /// The spectral radius of the closed loop (the largest `|z|` of its poles), with the
    /// neutral G_f / G_a integrator pair deflated (see [`ClosedLoop::new`]), computed by
    /// [`spectral_radius`]. `None` if no consistent radius was found.
    pub fn spectral_radius(&self) -> Option<f64> {
        let mut a = self.a;
        if let Some(v) = self.neutral {
            // Householder reflection Q with Q e_A = v / |v|: the column A of Q A Q is e_A, so
            // that row and column carry exactly the eigenvalue 1 and can be zeroed.
            let mut u = v / v.norm();
            u[A] -= 1.0;
            let n2 = u.norm_squared();
            if n2 > 0.0 {
                let q = SMatrix::<f64, STATES, STATES>::identity() - u * u.transpose() * (2.0 / n2);
                a = q * a * q;
            }
            a.row_mut(A).fill(0.0);
            a.column_mut(A).fill(0.0);
        }
        spectral_radius(a)
    }

    /// True when every pole lies strictly inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.spectral_radius().is_some_and(|r| r < 1.0)
    }
}

/// Squarings of the Gelfand check: it compares the Schur radius with `||A^n||^(1/n)`,
/// `n = 2^20`, which exceeds the radius by at most a factor `c^(1/n)` (c: the condition number
/// of the eigenvector basis, a Jordan block's polynomial growth), about `1 + 4e-5` even for
/// `c = 1e16`.
const GELFAND_SQUARINGS: i32 = 20;

/// Relative disagreement between the Schur radius and the Gelfand bound above which the Schur
/// result is rejected: far above the bound's own slack, far below a misreport.
const CONSISTENT: f64 = 1e-3;

/// Radii below this fraction of `||A||_F` are indistinguishable from rounding in either
/// method: the two agree if both lie below it.
const NEGLIGIBLE: f64 = 1e-6;

/// The spectral radius `max |z_i|` of a closed-loop state matrix `a`, or `None` if `a` is not
/// finite, has entries beyond 1e150 (the balancing squares norms), or no consistent answer was
/// found: never a wrong number.
///
/// Three steps, each for a reason:
/// 1. Balancing (Parlett and Reinsch, the modified 2-norm LAPACK `gebal` scaling of
///    [`nalgebra::linalg::balancing::balance_parlett_reinsch`]): a diagonal similarity by powers
///    of 2, exact in floating point, so the eigenvalues are unchanged, that equalises each
///    state's row and column norms. The closed loops mix a stiff contact (entries near 1e10)
///    with filter states (near 1e-8); the QR iteration is backward stable in `||A||`, and
///    without balancing that norm is so large that the eigenvalues it returns can be wrong in
///    the first digit (a radius of 2.47 reported for a loop whose poles all lie inside
///    `|z| = 0.97`).
/// 2. The real Schur form of the balanced matrix (nalgebra's Francis double-shift QR, `eps`
///    convergence, at most 10 000 iterations): the radius to rounding.
/// 3. A verification independent of the QR iteration: Gelfand's formula
///    `rho(A) = lim ||A^n||^(1/n)`, with `n = 2^20` by repeated normalised squaring, an upper
///    bound in exact arithmetic that is tight to about 4e-5. The Schur radius is returned only
///    if it agrees with it to 1e-3 relative (or both are below 1e-6 `||A||_F`, rounding level);
///    otherwise the Schur form of the transpose (same eigenvalues, a different rounding path)
///    is tried, and if neither agrees the answer is `None`. Gelfand alone would be slower to
///    converge and less accurate; the Schur form alone is what misreported.
pub fn spectral_radius(a: Square) -> Option<f64> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    // Guard the balancing loop (it squares norms and scales by 2 until they match): finite
    // norms keep it finite.
    if a.amax() > 1e150 {
        return None;
    }
    if a.amax() == 0.0 {
        return Some(0.0);
    }
    let mut b = a;
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut b);
    if !b.iter().all(|x| x.is_finite()) {
        return None;
    }
    let g = gelfand(&b)?;
    let floor = NEGLIGIBLE * b.norm();
    let agrees = |r: f64| (r <= floor && g <= floor) || (r - g).abs() <= CONSISTENT * g;
    [b, b.transpose()]
        .into_iter()
        .filter_map(schur_radius)
        .find(|&r| agrees(r))
}

/// The largest `|z|` of the real Schur form of `a`; `None` if the QR iteration does not converge.
pub(crate) fn schur_radius(a: Square) -> Option<f64> {
    let schur = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000)?;
    let ev = schur.complex_eigenvalues();
    Some(ev.iter().fold(0.0f64, |m, z| m.max(abs(*z))))
}

/// `||A^n||_F^(1/n)`, `n = 2^GELFAND_SQUARINGS`, as `exp(L / n)` with `A^(2^k) = M_k e^(L_k)`,
/// `||M_k|| = 1` (normalised squaring: no overflow or underflow). Zero when a power vanishes
/// exactly (a nilpotent matrix). `None` if the squaring overflows.
pub(crate) fn gelfand(a: &Square) -> Option<f64> {
    let n0 = a.norm();
    if n0 == 0.0 {
        return Some(0.0);
    }
    let mut m = a / n0;
    let mut log = libm::log(n0);
    for _ in 0..GELFAND_SQUARINGS {
        let p = m * m;
        let nu = p.norm();
        if nu == 0.0 {
            return Some(0.0);
        }
        if !nu.is_finite() {
            return None;
        }
        m = p / nu;
        log = 2.0 * log + libm::log(nu);
    }
    Some(libm::exp(log / libm::ldexp(1.0, GELFAND_SQUARINGS)))
}
