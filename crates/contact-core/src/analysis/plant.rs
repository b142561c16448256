//! The linear plant seen by the analysis: the link of eq. (1), free or against a Kelvin-Voigt
//! surface (eq. (2) without the unilateral clamp), the amplifier, the tachometer, the 2nd-order
//! Butterworth band of the tip accelerometer and the force sensor of eq. (3), discretised
//! exactly under the zero-order hold of the command.

use crate::error::{check, Error};
use crate::plant::PlantConfig;
use nalgebra::{Complex, RowSVector, SMatrix, SVector};

/// Plant states: `θ`, `θ'`, the accelerometer low-pass output `y` (tip acceleration, m/s^2)
/// and its rate `y'`.
pub(crate) const NP: usize = 4;

/// A sampled plant output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    /// The tachometer reading `k_t θ'`.
    Velocity,
    /// The accelerometer reading `k_acc H(s) θ''` (`H` the Butterworth band).
    Acceleration,
    /// The sensed force `f_f = k_s f_e` of eq. (3).
    Force,
}

/// The plant discretised under a zero-order hold of the command at period `dt`:
/// `x[k+1] = A_d x[k] + B_d u[k]`, `y[k] = C x[k]` (no feedthrough), with `x = (θ, θ', y, y')`.
///
/// The continuous model, with `K = l^2 k_e`, `B = l^2 B_e + c` (c the joint friction) and the
/// accelerometer corner `w_c = 2 pi bandwidth_hz`:
/// `J θ'' = k_amp u - K θ - B θ'` (in contact; `K = B_e = 0` in free motion),
/// `y'' = w_c^2 (l θ'' - y) - sqrt(2) w_c y'`; outputs `k_t θ'`, `k_acc y / l`,
/// `k_s l (k_e θ + B_e θ')`. `A_d = e^{A dt}` and `B_d = ∫_0^dt e^{A s} ds B` come from one
/// matrix exponential of the augmented matrix `[[A, B], [0, 0]] dt`; for the free link this is
/// the exact ZOH of the double integrator `k_amp / (J s^2)` (velocity path
/// `k_t k_amp dt / (J (z - 1))`) and of the band-limited acceleration path. In free motion the
/// angle drives nothing, so its row is zeroed (a dead state at z = 0 instead of an unobservable
/// integrator at z = 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscretePlant {
    pub(crate) ad: SMatrix<f64, NP, NP>,
    pub(crate) bd: SVector<f64, NP>,
    pub(crate) c_v: RowSVector<f64, NP>,
    pub(crate) c_a: RowSVector<f64, NP>,
    pub(crate) c_f: RowSVector<f64, NP>,
    pub(crate) dt: f64,
    pub(crate) contact: bool,
}

impl DiscretePlant {
    /// The ZOH model of `plant` at period `dt` (s), in contact with its environment or free.
    /// Implements eqs. (1)-(2) as the analysis needs them: linear (no unilateral clamp), with
    /// the amplifier and the sensors, sampled under the zero-order hold.
    ///
    /// # Errors
    /// `"dt"` not positive; the link, sensor or actuator fields as [`crate::plant::Plant::new`]
    /// names them; `"environment.model"` ([`Error::OutOfRange`]) for a Hunt-Crossley surface
    /// when `contact` (it has no linearisation at `x = 0+`).
    pub fn zoh(plant: &PlantConfig<f64>, contact: bool, dt: f64) -> Result<Self, Error> {
        check::positive("dt", dt)?;
        plant.link.validate()?;
        plant.environment.validate()?;
        plant.actuator.validate()?;
        let sn = &plant.sensors;
        check::finite("sensors.force.gain", sn.force.gain)?;
        check::finite("sensors.tachometer.gain", sn.tachometer.gain)?;
        check::finite("sensors.accelerometer.gain", sn.accelerometer.gain)?;
        check::positive(
            "sensors.accelerometer.bandwidth_hz",
            sn.accelerometer.bandwidth_hz,
        )?;
        let (k_e, b_e) = if contact {
            plant.environment.linear().ok_or(Error::OutOfRange {
                param: "environment.model",
            })?
        } else {
            (0.0, 0.0)
        };
        let link = &plant.link;
        let (j, l) = (link.inertia, link.length);
        let k = l * l * k_e;
        let b = l * l * b_e + link.friction;
        let ka = plant.actuator.gain;
        let wc = core::f64::consts::TAU * sn.accelerometer.bandwidth_hz;
        let w2 = wc * wc;
        // Augmented [[A, B], [0, 0]] dt, with x = (θ, θ', y, y') and the command as 5th state.
        let mut m = SMatrix::<f64, 5, 5>::zeros();
        m[(0, 1)] = 1.0;
        m[(1, 0)] = -k / j;
        m[(1, 1)] = -b / j;
        m[(1, 4)] = ka / j;
        m[(2, 3)] = 1.0;
        m[(3, 0)] = -w2 * l * k / j;
        m[(3, 1)] = -w2 * l * b / j;
        m[(3, 2)] = -w2;
        m[(3, 3)] = -core::f64::consts::SQRT_2 * wc;
        m[(3, 4)] = w2 * l * ka / j;
        let e = expm(&(m * dt));
        let mut ad: SMatrix<f64, NP, NP> = e.fixed_view::<NP, NP>(0, 0).into_owned();
        let mut bd: SVector<f64, NP> = e.fixed_view::<NP, 1>(0, NP).into_owned();
        if !contact {
            ad.row_mut(0).fill(0.0);
            bd[0] = 0.0;
        }
        if ad.iter().chain(bd.iter()).any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { param: "dt" });
        }
        let c_v = RowSVector::<f64, NP>::new(0.0, sn.tachometer.gain, 0.0, 0.0);
        let c_a = RowSVector::<f64, NP>::new(0.0, 0.0, sn.accelerometer.gain / l, 0.0);
        let c_f =
            RowSVector::<f64, NP>::new(sn.force.gain * l * k_e, sn.force.gain * l * b_e, 0.0, 0.0);
        Ok(Self {
            ad,
            bd,
            c_v,
            c_a,
            c_f,
            dt,
            contact,
        })
    }

    /// True for the model in contact.
    pub fn in_contact(&self) -> bool {
        self.contact
    }

    /// `A_d`.
    pub fn ad(&self) -> &SMatrix<f64, NP, NP> {
        &self.ad
    }

    /// `B_d` (the amplifier gain included).
    pub fn bd(&self) -> &SVector<f64, NP> {
        &self.bd
    }

    /// The output row of a signal.
    pub fn c(&self, signal: Signal) -> &RowSVector<f64, NP> {
        match signal {
            Signal::Velocity => &self.c_v,
            Signal::Acceleration => &self.c_a,
            Signal::Force => &self.c_f,
        }
    }

    /// `C (z I - A_d)^-1 B_d` at `z = e^{j 2 pi f dt}`: command to sampled `signal`. Infinite at
    /// a pole on the unit circle (the free link's velocity at `f = 0`). Implements eq. (3) with
    /// [`Signal::Force`] in contact: the open-loop force response, times the amplifier gain and
    /// sampled.
    pub fn response(&self, signal: Signal, f_hz: f64) -> Complex<f64> {
        let z = unit(f_hz, self.dt);
        let a = self.ad.map(|x| Complex::new(x, 0.0));
        let m = SMatrix::<Complex<f64>, NP, NP>::identity() * z - a;
        let b = self.bd.map(|x| Complex::new(x, 0.0));
        match m.lu().solve(&b) {
            Some(x) => self
                .c(signal)
                .iter()
                .zip(x.iter())
                .fold(Complex::new(0.0, 0.0), |acc, (&c, &x)| acc + x * c),
            None => Complex::new(f64::INFINITY, 0.0),
        }
    }
}

/// The matrix exponential: balanced by an exact power-of-two diagonal similarity (the plant
/// mixes rad with the accelerometer's m/s^2 at (2 pi 200 Hz)^2, which would otherwise force
/// dozens of squarings), scaled to a 1-norm below 1/2, a Taylor series to 24 terms, squared
/// back. (nalgebra's `exp` needs std.)
pub(crate) fn expm<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    // Parlett-Reinsch balancing: d[i] scales state i; b = D^-1 m D.
    let mut d = [1.0f64; N];
    let mut b = *m;
    for _ in 0..32 {
        let mut done = true;
        for i in 0..N {
            let (mut c, mut r) = (0.0, 0.0);
            for k in 0..N {
                if k != i {
                    c += b[(k, i)].abs();
                    r += b[(i, k)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0;
            while c * f < r / (2.0 * f) {
                f *= 2.0;
            }
            while c * f > 2.0 * r / f {
                f *= 0.5;
            }
            if f != 1.0 && (c * f + r / f) < 0.95 * (c + r) {
                done = false;
                d[i] *= f;
                for k in 0..N {
                    b[(i, k)] /= f;
                    b[(k, i)] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
    let norm = (0..N)
        .map(|j| b.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let mut squarings = 0u32;
    let mut scaled = norm;
    while scaled > 0.5 && squarings < 1000 {
        scaled *= 0.5;
        squarings += 1;
    }
    let a = b * libm::pow(0.5, squarings as f64);
    let mut term = SMatrix::<f64, N, N>::identity();
    let mut sum = term;
    for k in 1..=24 {
        term = term * a / k as f64;
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * sum;
    }
    // exp(m) = D exp(b) D^-1
    for i in 0..N {
        for k in 0..N {
            sum[(i, k)] *= d[i] / d[k];
        }
    }
    sum
}

/// `e^{j 2 pi f dt}`.
pub(crate) fn unit(f_hz: f64, dt: f64) -> Complex<f64> {
    let w = core::f64::consts::TAU * f_hz * dt;
    Complex::new(libm::cos(w), libm::sin(w))
}
