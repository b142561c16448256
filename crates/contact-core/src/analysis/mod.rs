//! Linear analysis of the controller and rig: frequency responses and 3-dB
//! bandwidths of the discrete closed loops of Figs. 6 and 8 and of the force loop of
//! eqs. (16)-(17) (eq. (20) with eq. (21)'s G_fc for the integral law alone), the disturbance path
//! `tau_n -> f_f` of eqs. (16), (18) and (22) ([`disturbance_response`]), and the stability
//! bounds on k_f of eqs. (19) and (23), continuous and discrete. The bandwidths show eq. (13),
//! `omega_ca >> omega_cv`: the acceleration loop is several times faster than the velocity loop.
//!
//! The loops are discrete, as the controller runs them: the plant is discretised exactly under
//! the zero-order hold of the command ([`DiscretePlant`]: link, amplifier gain, tachometer,
//! 200 Hz Butterworth accelerometer band, force sensor, from the [`PlantConfig`](crate::plant::PlantConfig))
//! and the laws are the controller's own Tustin designs ([`DiscreteLaws::design`]), in the
//! controller's signal flow (a measurement at tick k sets the command held over
//! `[k dt, (k+1) dt)`; no extra delay). With `P_v, P_a, P_f` the ZOH transfer functions from
//! the command to the sampled velocity, acceleration and force readings and `G_x` the discrete
//! laws, the closed loops ([`Loop`]) are
//!
//! - [`Loop::Velocity`] (Fig. 6; free link, force law off, G_v straight to the command as in the
//!   velocity-only experiment, no position law): `u = G_v (r - y_v)`,
//!   `T = G_v P_v / (1 + G_v P_v)`.
//! - [`Loop::Acceleration`] (Fig. 8; free link, the inner acceleration loop alone, G_v open):
//!   `u = G_a (r - y_a)`, `T = G_a P_a / (1 + G_a P_a)`. In the cascade of eq. (9) `r` is the
//!   velocity law's output, so this is the loop G_v drives.
//! - [`Loop::VelocityWithAcceleration`] (free link, both laws as the topology connects them),
//!   velocity reference to velocity: cascade `u = G_a (G_v (r - y_v) - y_a)`,
//!   `T = G_a G_v P_v / (1 + G_a (G_v P_v + P_a))`; parallel `u = G_v (r - y_v) - G_a y_a`,
//!   `T = G_v P_v / (1 + G_v P_v + G_a P_a)`.
//! - [`Loop::Force`] (eq. (16)-(17) form; in contact with the configured Kelvin-Voigt
//!   surface, linear, K2 off, K3 per [`Feedback`]): `u = G_f (f_d - f_f) - Q`, with `Q = 0`
//!   (integral), `G_v y_v` (velocity), `G_a (G_v y_v + y_a)` (cascade), `G_v y_v + G_a y_a`
//!   (parallel); `T = G_f P_f / (1 + G_f P_f + Λ)` with `Λ = 0`, `G_v P_v`,
//!   `G_a (G_v P_v + P_a)`, `G_v P_v + G_a P_a` respectively.
//!
//! [`open_loop_response`] returns the return ratio `L` at the command (the denominators above
//! are `1 + L`). Nonlinear parts (torque limit, quantisation, noise, the unilateral clamp,
//! Hunt-Crossley) are not modelled.
//!
//! A loop is stable when its spectral radius ([`ClosedLoop::spectral_radius`]) is below 1. The
//! state matrices mix a stiff contact with slow filter states (entries from 1e-8 to 1e10), so
//! [`spectral_radius`] balances the matrix before the QR iteration and checks the result against
//! Gelfand's formula: it returns the radius to rounding, or `None`, never a misreport.
//!
//! ```
//! use contact_core::analysis::{bandwidth_hz, Loop};
//! use contact_core::controller::Feedback;
//! use contact_core::scenario::{paper, Surface};
//! let cfg = paper::<f64>(Surface::Sponge, Feedback::AccelVelocity);
//! let bv = bandwidth_hz(&cfg, Loop::Velocity).unwrap().unwrap();
//! let ba = bandwidth_hz(&cfg, Loop::Acceleration).unwrap().unwrap();
//! assert!(bv > 1.0 && ba > bv);
//! ```

mod closed;
mod plant;
mod routh;

pub use closed::{spectral_radius, ClosedLoop, Square, STATES};
pub use plant::{DiscretePlant, Signal};
pub use routh::{
    characteristic_polynomial, continuous_bound_kf, discrete_bound_kf, routh_bound_kf,
    routh_stable, AnalyticGains, MAX_DEGREE,
};

use crate::controller::{DiscreteLaws, Feedback, Topology};
use crate::error::Error;
use crate::sim::SimConfig;
use nalgebra::Complex;

/// Which closed loop (see the module documentation for the exact transfer functions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Loop {
    /// Fig. 6: velocity reference to measured velocity, G_v alone around the free link.
    Velocity,
    /// Fig. 8: acceleration reference to measured acceleration, G_a alone around the free link.
    Acceleration,
    /// Velocity reference to measured velocity with G_v and G_a connected per the topology.
    VelocityWithAcceleration,
    /// Eq. (16): f_d to f_f in contact, K3 per the configuration's feedback.
    Force,
}

impl Loop {
    /// All loops.
    pub const ALL: [Loop; 4] = [
        Loop::Velocity,
        Loop::Acceleration,
        Loop::VelocityWithAcceleration,
        Loop::Force,
    ];

    /// A stable name ("velocity", "acceleration", "velocity_with_acceleration", "force").
    pub fn name(self) -> &'static str {
        match self {
            Loop::Velocity => "velocity",
            Loop::Acceleration => "acceleration",
            Loop::VelocityWithAcceleration => "velocity_with_acceleration",
            Loop::Force => "force",
        }
    }

    /// The loop of a name, if known.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// The designed discrete laws and the ZOH plant a loop of `cfg` needs (in contact for
/// [`Loop::Force`], free otherwise).
fn parts(cfg: &SimConfig<f64>, loop_: Loop) -> Result<(DiscretePlant, DiscreteLaws<f64>), Error> {
    cfg.validate()?;
    cfg.controller.validate()?;
    let plant = DiscretePlant::zoh(&cfg.plant, loop_ == Loop::Force, cfg.dt)?;
    let laws = DiscreteLaws::design(&cfg.controller, cfg.dt)?;
    Ok((plant, laws))
}

/// The discrete closed loop `loop_` of a configuration (its plant, laws, feedback, topology
/// and `dt`); build once and evaluate many frequencies. Implements eqs. (16)-(17) and
/// (20)-(21) with [`Loop::Force`]: the path `f_d -> f_f`, G_fc, as the controller runs it
/// (discrete, with the configured laws and the sensors' dynamics).
///
/// # Errors
/// The configuration's validation errors, the plant's and laws' construction errors, and
/// `"environment.model"` for a Hunt-Crossley surface in [`Loop::Force`].
pub fn closed_loop(cfg: &SimConfig<f64>, loop_: Loop) -> Result<ClosedLoop, Error> {
    let (plant, laws) = parts(cfg, loop_)?;
    ClosedLoop::new(
        &plant,
        &laws,
        cfg.controller.feedback,
        cfg.controller.topology,
        loop_,
    )
}

/// The closed-loop frequency response of `loop_` at `f_hz` (z = e^{j 2 pi f dt}); see
/// [`ClosedLoop::response`].
///
/// # Errors
/// As [`closed_loop`].
pub fn frequency_response(
    cfg: &SimConfig<f64>,
    loop_: Loop,
    f_hz: f64,
) -> Result<Complex<f64>, Error> {
    Ok(closed_loop(cfg, loop_)?.response(f_hz))
}

/// The 3-dB bandwidth of `loop_`, Hz: the lowest frequency where the closed-loop gain is
/// `1/sqrt(2)` of the closed loop's DC gain (see [`ClosedLoop::bandwidth_hz`]); `Ok(None)` if
/// that does not happen below Nyquist.
///
/// # Errors
/// As [`closed_loop`].
pub fn bandwidth_hz(cfg: &SimConfig<f64>, loop_: Loop) -> Result<Option<f64>, Error> {
    Ok(closed_loop(cfg, loop_)?.bandwidth_hz())
}

/// The response of the sensed force `f_f` to the torque disturbance `tau_n` of eq. (1), in
/// contact, at `f_hz`. Implements eqs. (16), (18), (20) and (22) for the discrete loop of
/// [`Loop::Force`] with the configuration's laws: the disturbance path `G_rc` (eq. (18) with
/// the velocity and acceleration feedback, eq. (22) with the integral law alone).
///
/// `tau_n` is held over each period like the command and enters eq. (1) against the actuator
/// torque (`J theta'' = tau_a - l f_e - tau_n`), i.e. as a command of `-tau_n / k_amp`, so
/// `f_f / tau_n = -(P_f / k_amp) / (1 + L)` with `P_f` the command-to-force ZOH response and `L`
/// the force loop's return ratio ([`open_loop_response`]). The paper writes `G_rc` with the
/// opposite sign of `tau_n`; magnitudes agree. With an integral force law the response vanishes
/// at DC (the factor `s` of eqs. (18), (22)): a constant disturbance leaves no force error.
///
/// # Errors
/// As [`closed_loop`] for [`Loop::Force`], and [`Error::OutOfRange`] (`"actuator.gain"`) for a
/// zero amplifier gain, through which no command could oppose the disturbance.
pub fn disturbance_response(cfg: &SimConfig<f64>, f_hz: f64) -> Result<Complex<f64>, Error> {
    let k_amp = cfg.plant.actuator.gain;
    if k_amp == 0.0 {
        return Err(Error::OutOfRange {
            param: "actuator.gain",
        });
    }
    let l = open_loop_response(cfg, Loop::Force, f_hz)?;
    let (plant, _) = parts(cfg, Loop::Force)?;
    let p_f = plant.response(Signal::Force, f_hz);
    Ok(-(p_f / k_amp) / (Complex::new(1.0, 0.0) + l))
}

/// The return ratio `L(z)` at the command of `loop_` (the loop broken at the amplifier input;
/// the closed loop's denominator is `1 + L`), from the plant's ZOH responses and
/// [`Iir::frequency_response`](crate::filter::Iir::frequency_response) of the laws:
/// `G_v P_v`, `G_a P_a`, `G_a (G_v P_v + P_a)` or `G_v P_v + G_a P_a`, and for the force loop
/// `G_f P_f + Λ` (module documentation).
///
/// # Errors
/// As [`closed_loop`].
pub fn open_loop_response(
    cfg: &SimConfig<f64>,
    loop_: Loop,
    f_hz: f64,
) -> Result<Complex<f64>, Error> {
    let (plant, laws) = parts(cfg, loop_)?;
    let dt = cfg.dt;
    let p_v = plant.response(Signal::Velocity, f_hz);
    let p_a = plant.response(Signal::Acceleration, f_hz);
    let g_v = laws.g_v.frequency_response(f_hz, dt);
    let g_a = laws.g_a.frequency_response(f_hz, dt);
    let both = match cfg.controller.topology {
        Topology::Cascade => g_a * (g_v * p_v + p_a),
        Topology::Parallel => g_v * p_v + g_a * p_a,
    };
    Ok(match loop_ {
        Loop::Velocity => g_v * p_v,
        Loop::Acceleration => g_a * p_a,
        Loop::VelocityWithAcceleration => both,
        Loop::Force => {
            let g_f = laws.g_f.frequency_response(f_hz, dt);
            let p_f = plant.response(Signal::Force, f_hz);
            let k3 = match cfg.controller.feedback {
                Feedback::Integral => Complex::new(0.0, 0.0),
                Feedback::Velocity => g_v * p_v,
                Feedback::AccelVelocity => both,
            };
            g_f * p_f + k3
        }
    })
}

#[cfg(test)]
mod tests;
