//! The plant: the single link of eq. (1) against the environment of eq. (2), with its sensors
//! and actuator, integrated with fixed RK4 sub-steps inside each control period.
//!
//! Geometry: `θ` is positive toward the surface, the tip sits at `l θ` and the surface at 0, so
//! the penetration is `x = l θ` (contact when `x >= 0`). A plant starts `gap` away from the
//! surface moving toward it at `approach_speed`: `θ0 = -gap / l`, `θ0' = approach_speed / l`.
//!
//! Each [`Plant::step`] holds the command for one period `dt` (zero-order hold) and integrates
//! `substeps` RK4 steps. Where a sub-step crosses `x = 0` the crossing is located (regula falsi
//! on the RK4 step length) and the two sides are integrated separately, so contact onset and
//! exit are timed accurately at any stiffness even though eq. (2) jumps there. Construction
//! rejects a sub-step too long for RK4 to be stable on the linear contact mode.
//!
//! Cost: a quiet period (free motion clear of the surface, or Kelvin-Voigt contact clear of
//! the clamp) is taken as one precomputed affine map that equals the `substeps` RK4 sub-steps
//! up to rounding, peak force included (the `period` module; bounds on the motion decide, else
//! the sub-step loop runs; tests compare the two within 1e-10 on the paper runs). Within a period the derivative at the end of a sub-step is
//! reused as the first stage of the next, and the work integrals reuse the RK4 stages.
//!
//! Sub-steps: the default 20 (50 µs at 1 kHz) reproduces the half-sine impact of a linear
//! spring (peak force, duration, rebound speed) within 2e-5 relative from 1e3 to 1e7 N/m, and
//! within 0.3 % at 1e8 N/m (see `tests/plant_closed_form.rs`); 6 is the least that keeps
//! 1e7 N/m within 0.5 %. RK4 stays stable for undamped Kelvin-Voigt contact up to
//! `k_e l^2 / J` of about `(2.8 / h)^2`, i.e. about 1.6e9 N/m with the default link.

mod actuator;
mod environment;
mod integrate;
mod link;
mod period;
mod sensors;

pub use actuator::Actuator;
pub use environment::{ContactModel, Environment};
pub use link::Link;
pub use sensors::{Accelerometer, Encoder, ForceSensor, Sensors, Tachometer, MAX_SENSOR_SCALE};

use crate::controller::{Kinematics, Measurement};
use crate::error::{check, Error};
use crate::rng::Noise;
#[cfg(not(target_os = "none"))]
use integrate::Law;
use integrate::{Dynamics, Eval, ForceLaw, SubStep, X};
use num_traits::Float;
use period::Period;

/// An `f64` constant in `T` (exact or nearest for `f32`).
pub(crate) fn c<T: Float>(x: f64) -> T {
    T::from(x).unwrap_or_else(T::zero)
}

/// Most integration sub-steps per control period. Building a plant and each period cost
/// O(substeps); 10 000 sub-steps integrate Kelvin-Voigt contact up to about 1.6e13 N/m with the
/// default link at 1 kHz, four orders of magnitude stiffer than steel behind a force sensor.
pub const MAX_SUBSTEPS: u32 = 10_000;

/// Everything that defines a plant.
///
/// Defaults: see each part; `substeps` = 20, `gap` = 5e-3 m, `approach_speed` = 0.195 m/s (the
/// paper's), `seed` = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantConfig<T> {
    /// The link of eq. (1).
    pub link: Link<T>,
    /// The surface of eq. (2).
    pub environment: Environment<T>,
    /// Sensor models.
    pub sensors: Sensors<T>,
    /// Amplifier and saturation.
    pub actuator: Actuator<T>,
    /// Fixed integration sub-steps per control period, `1..=`[`MAX_SUBSTEPS`].
    pub substeps: u32,
    /// Initial distance of the link tip from the surface, m (>= 0).
    pub gap: T,
    /// Initial tip speed toward the surface, m/s.
    pub approach_speed: T,
    /// Seed of the sensor noise.
    pub seed: u64,
}

impl<T: Float> Default for PlantConfig<T> {
    fn default() -> Self {
        Self {
            link: Link::default(),
            environment: Environment::default(),
            sensors: Sensors::default(),
            actuator: Actuator::default(),
            substeps: 20,
            gap: c(5e-3),
            approach_speed: c(0.195),
            seed: 0,
        }
    }
}

impl<T: Float> PlantConfig<T> {
    /// What the controller must know of this rig: the link length and the tachometer gain (in
    /// `f64`, the controller's design precision; a value `f64` cannot hold is NaN, which
    /// [`Kinematics::validate`] refuses naming it).
    pub fn kinematics(&self) -> Kinematics {
        Kinematics {
            link_length: self.link.length.to_f64().unwrap_or(f64::NAN),
            tachometer_gain: self.sensors.tachometer.gain.to_f64().unwrap_or(f64::NAN),
        }
    }
}

/// The true state of the plant at the end of the last period, with the energy terms of eq. (6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState<T> {
    /// Time, s.
    pub time: T,
    /// Joint angle `θ`, rad.
    pub theta: T,
    /// Joint velocity `θ'`, rad/s.
    pub omega: T,
    /// True joint acceleration `θ''`, rad/s^2.
    pub alpha: T,
    /// Tip penetration `x = l θ`, m (> 0 in contact).
    pub x: T,
    /// Penetration rate `l θ'`, m/s.
    pub xdot: T,
    /// True reaction force `f_e`, N.
    pub f_e: T,
    /// Applied torque after saturation, N m, held over the last period.
    pub tau_a: T,
    /// Whether the tip is on the contact side of the surface.
    pub in_contact: bool,
    /// Largest `f_e` over the last period (sub-step points and the located peak between them).
    pub peak_f_e: T,
    /// Time in contact during the last period, s (crossings located inside sub-steps).
    pub contact_time: T,
    /// Crossings out of the surface since the start, each located inside its RK4 sub-step:
    /// the contacts the plant really lost, whether or not a control sample fell off the
    /// surface. A tip that leaves and returns between two samples is counted here (at 1 kHz a
    /// contact half period of 0.14-0.26 ms at 1.8e6-1e7 N/m allows it), and a sampled
    /// bounce is one of these crossings. Saturates at `u32::MAX`.
    pub contact_exits: u32,
    /// Time on the free side of the surface since the first contact, s, summed over the
    /// located crossings (zero before any contact).
    pub time_off_surface: T,
    /// Actuator work `E_a = ∫ τ_a θ' dt`, eq. (6), J, since the start.
    pub work_actuator: T,
    /// Work of the reaction force `E_c = ∫ l f_e θ' dt`, eq. (6), J.
    pub work_contact: T,
    /// Work dissipated by joint friction `∫ c θ'^2 dt = c x̂`, J, with `x̂ = ∫ θ'^2 dt` of
    /// eq. (11) (the paper's measure of the dissipation by a velocity-proportional term).
    pub work_friction: T,
    /// Work of the disturbance `∫ τ_n θ' dt`, J.
    pub work_disturbance: T,
}

impl<T: Float> Default for PlantState<T> {
    fn default() -> Self {
        let z = T::zero();
        Self {
            time: z,
            theta: z,
            omega: z,
            alpha: z,
            x: z,
            xdot: z,
            f_e: z,
            tau_a: z,
            in_contact: false,
            peak_f_e: z,
            contact_time: z,
            contact_exits: 0,
            time_off_surface: z,
            work_actuator: z,
            work_contact: z,
            work_friction: z,
            work_disturbance: z,
        }
    }
}

/// The simulated link, environment, sensors and actuator.
///
/// Energy balance (eq. (5) with friction and disturbance):
/// `E_i + E_a - E_c - E_friction - E_disturbance = E_r`.
///
/// ```
/// use contact_core::plant::{Environment, Plant, PlantConfig};
///
/// let config = PlantConfig { environment: Environment::kelvin_voigt(1e5, 20.0), ..PlantConfig::default() };
/// let mut plant = Plant::new(&config, 1e-3).unwrap();
/// let mut touched = false;
/// for _ in 0..100 {
///     let m = plant.step(0.5, 0.0); // hold 0.5 N m for 1 ms
///     touched |= m.force > 0.0;
/// }
/// assert!(touched && plant.state().f_e >= 0.0);
/// ```
#[derive(Clone, Debug)]
pub struct Plant<T> {
    config: PlantConfig<T>,
    dt: T,
    h: T,
    dynamics: Dynamics<T>,
    period: Period<T>,
    /// Tests: whether quiet periods take the one-map path, and how many did.
    #[cfg(test)]
    quiet_enabled: bool,
    #[cfg(test)]
    quiet_periods: u64,
    x: X<T>,
    contact: bool,
    /// Whether the tip has been on the contact side (at the start or at a located crossing).
    touched: bool,
    periods: u64,
    /// The true state; its running contact counts (`contact_exits`, `time_off_surface`) are
    /// kept here only, each period adding its own.
    state: PlantState<T>,
    measurement: Measurement<T>,
    noise: Noise,
}

/// The linear modes `s^2 + 2 a s + b` that RK4 must integrate stably: contact with friction
/// (Kelvin-Voigt stiffness and damping, zero for other laws) and the accelerometer filter.
fn modes<T: Float>(link: &Link<T>, k: T, b: T, bandwidth_hz: T) -> [(T, T); 2] {
    let two = c::<T>(2.0);
    let wc = c::<T>(core::f64::consts::TAU) * bandwidth_hz;
    let l2 = link.length * link.length;
    [
        (
            (link.friction + b * l2) / (two * link.inertia),
            k * l2 / link.inertia,
        ),
        (wc / two.sqrt(), wc * wc),
    ]
}

/// Checks RK4 is stable on every linear mode at sub-step `h`; if not, names `"substeps"` when
/// `MAX_SUBSTEPS` would be, else the physical field that puts a mode beyond any sub-step:
/// a field is blamed when resetting it to its default makes the mode stable at the shortest
/// sub-step.
fn stable_sub_step<T: Float>(config: &PlantConfig<T>, dt: T, h: T) -> Result<(), Error> {
    let (k, b) = config
        .environment
        .linear()
        .unwrap_or((T::zero(), T::zero()));
    let bw = config.sensors.accelerometer.bandwidth_hz;
    let stable_at = |link: &Link<T>, k: T, b: T, h: T| {
        modes(link, k, b, bw)
            .iter()
            .all(|&(a, q)| integrate::rk4_stable_quadratic(a, q, h))
    };
    let link = config.link;
    if stable_at(&link, k, b, h) {
        return Ok(());
    }
    let h_min = dt / c(MAX_SUBSTEPS as f64);
    if stable_at(&link, k, b, h_min) {
        return Err(Error::OutOfRange { param: "substeps" });
    }
    let [_, accelerometer] = modes(&link, k, b, bw);
    if !integrate::rk4_stable_quadratic(accelerometer.0, accelerometer.1, h_min) {
        return Err(Error::OutOfRange {
            param: "sensors.accelerometer.bandwidth_hz",
        });
    }
    let default = Link::<T>::default();
    let candidates = [
        (
            "link.inertia",
            Link {
                inertia: default.inertia,
                ..link
            },
            k,
            b,
        ),
        (
            "link.length",
            Link {
                length: default.length,
                ..link
            },
            k,
            b,
        ),
        (
            "link.friction",
            Link {
                friction: T::zero(),
                ..link
            },
            k,
            b,
        ),
        ("environment.b_e", link, k, T::zero()),
    ];
    let param = candidates
        .iter()
        .find(|(_, l, k, b)| stable_at(l, *k, *b, h_min))
        .map_or("environment.k_e", |c| c.0);
    Err(Error::OutOfRange { param })
}

impl<T: Float> Plant<T> {
    /// Validates `config` (naming the bad field: `"link.inertia"`, `"environment.k_e"`,
    /// `"sensors.accelerometer.bandwidth_hz"`, `"actuator.torque_limit"`, `"substeps"`, `"gap"`,
    /// `"approach_speed"`, `"dt"`, ...) and builds the plant at its initial state for control
    /// period `dt` (s).
    ///
    /// `"substeps"` is rejected (`OutOfRange`) above [`MAX_SUBSTEPS`], and when the sub-step is
    /// too long for RK4 to be stable on the Kelvin-Voigt contact mode (with friction) or the
    /// accelerometer filter but more sub-steps (up to the maximum) would make it stable. When
    /// not even [`MAX_SUBSTEPS`] would, the error names the physical field instead
    /// (`"link.inertia"`, `"link.length"`, `"environment.b_e"`, `"environment.k_e"`,
    /// `"sensors.accelerometer.bandwidth_hz"`). Settings whose initial state is not finite are
    /// refused too: `"gap"` (the initial angle `-gap / l`), `"approach_speed"` (the initial rate
    /// and kinetic energy), and a sensor's gain when its first reading is not finite.
    pub fn new(config: &PlantConfig<T>, dt: T) -> Result<Self, Error> {
        check::positive("dt", dt)?;
        if config.substeps == 0 {
            return Err(Error::NotPositive { param: "substeps" });
        }
        if config.substeps > MAX_SUBSTEPS {
            return Err(Error::OutOfRange { param: "substeps" });
        }
        config.link.validate()?;
        config.environment.validate()?;
        let h = dt / c(config.substeps as f64);
        config.sensors.validate(h)?;
        config.actuator.validate()?;
        check::non_negative("gap", config.gap)?;
        check::finite("approach_speed", config.approach_speed)?;
        stable_sub_step(config, dt, h)?;

        let link = &config.link;
        let wc = c::<T>(core::f64::consts::TAU) * config.sensors.accelerometer.bandwidth_hz;
        let theta0 = check::finite("gap", -config.gap / link.length)?;
        let omega0 = check::finite("approach_speed", config.approach_speed / link.length)?;
        check::finite(
            "approach_speed",
            c::<T>(0.5) * link.inertia * omega0 * omega0,
        )?;
        let mut x = [T::zero(); 8];
        x[integrate::THETA] = theta0;
        x[integrate::OMEGA] = omega0;
        let contact = link.length * theta0 >= T::zero();
        let dynamics = Dynamics::new(
            link.inertia,
            link.length,
            link.friction,
            wc,
            config.environment,
        );
        let linear = config.environment.linear().map(|(k, b)| {
            (
                k * link.length,
                b * link.length,
                config.environment.unilateral,
            )
        });
        let mut plant = Self {
            config: *config,
            dt,
            h,
            dynamics,
            period: Period::new(&dynamics, linear, h, config.substeps),
            #[cfg(test)]
            quiet_enabled: true,
            #[cfg(test)]
            quiet_periods: 0,
            x,
            contact,
            touched: contact,
            periods: 0,
            state: PlantState::default(),
            measurement: Measurement::default(),
            noise: Noise::new(config.seed),
        };
        // Start the accelerometer filter at rest on the initial acceleration (no transient).
        let alpha0 = plant.dynamics.eval(&plant.x, contact).alpha();
        plant.x[integrate::ACC] = link.length * alpha0;
        plant.finish_period(T::zero(), &Advance::default());
        let m = plant.measurement;
        check::finite("gap", m.position)?;
        check::finite("sensors.tachometer.gain", m.velocity)?;
        check::finite("sensors.accelerometer.gain", m.acceleration)?;
        check::finite("sensors.force.gain", m.force)?;
        Ok(plant)
    }

    /// Advances one control period `dt` with `command` held (zero-order hold) and the
    /// disturbance torque `tau_n` (N m, eq. (1)): `τ_a = clamp(gain * command, ±torque_limit)`,
    /// `J θ'' = τ_a - l f_e - τ_n - c θ'`. Returns the measurement at the end of the period.
    ///
    /// A NaN command or a non-finite `tau_n` is taken as zero, and a sub-step whose result is
    /// not finite is discarded (the state holds), so the plant never produces NaN.
    pub fn step(&mut self, command: T, tau_n: T) -> Measurement<T> {
        let tau_a = self.config.actuator.torque(command);
        let tau_n = if tau_n.is_finite() { tau_n } else { T::zero() };
        self.dynamics.set_inputs(tau_a, tau_n);
        // One monomorphised loop per force law keeps the sub-step free of dispatch. On a
        // microcontroller (no OS) one loop dispatches on the law at each evaluation instead:
        // the same arithmetic in a third of the flash.
        #[cfg(not(target_os = "none"))]
        let period = match self.dynamics.law {
            Law::Clamped(law) => self.advance(&self.dynamics.with_law(law)),
            Law::Literal(law) => self.advance(&self.dynamics.with_law(law)),
            Law::General(law) => self.advance(&self.dynamics.with_law(law)),
        };
        #[cfg(target_os = "none")]
        let period = {
            let dynamics = self.dynamics;
            self.advance(&dynamics)
        };
        self.periods += 1;
        self.finish_period(tau_a, &period);
        self.measurement
    }

    /// Integrates the `substeps` sub-steps of one period with the inputs already held;
    /// returns what the period did (peak force, time in contact, crossings out, time off the
    /// surface after the first contact). Sets `touched` at the first crossing into contact.
    #[inline]
    fn advance<F: ForceLaw<T>>(&mut self, dynamics: &Dynamics<T, F>) -> Advance<T> {
        let h = self.h;
        // The derivative at the current state, carried from each sub-step to the next.
        let k1: Eval<T> = dynamics.eval(&self.x, self.contact);
        #[cfg(test)]
        let quiet_enabled = self.quiet_enabled;
        #[cfg(not(test))]
        let quiet_enabled = true;
        if let Some(q) = self
            .period
            .quiet(dynamics, &self.x, &k1, self.contact, self.state.f_e)
            .filter(|_| quiet_enabled)
        {
            if all_finite(&q.x) {
                #[cfg(test)]
                {
                    self.quiet_periods += 1;
                }
                self.x = q.x;
                // A quiet period crosses nothing: it is all on one side.
                let free_time = if self.contact || !self.touched {
                    T::zero()
                } else {
                    self.period.duration()
                };
                return Advance {
                    peak: q.peak,
                    contact_time: q.contact_time,
                    exits: 0,
                    free_time,
                };
            }
        }
        let (mut x, mut contact, mut touched, mut k) = (self.x, self.contact, self.touched, k1);
        let mut out = Advance {
            peak: self.state.f_e,
            ..Advance::default()
        };
        for _ in 0..self.config.substeps {
            let sub = dynamics.substep(&mut x, &mut contact, &mut touched, &mut k, h);
            out.add(&sub);
        }
        // Every entry is updated as `old + increment`, so a state that went non-finite stays
        // non-finite: checking the end of the period is checking every sub-step. Only then
        // is the period redone, discarding each non-finite sub-step (the state holds).
        if all_finite(&x) {
            self.x = x;
            self.contact = contact;
            self.touched = touched;
        } else {
            out = Advance {
                peak: self.state.f_e,
                ..Advance::default()
            };
            let mut k1 = k1;
            for _ in 0..self.config.substeps {
                let (mut x, mut contact, mut touched, mut k) =
                    (self.x, self.contact, self.touched, k1);
                let sub = dynamics.substep(&mut x, &mut contact, &mut touched, &mut k, h);
                if all_finite(&x) {
                    self.x = x;
                    self.contact = contact;
                    self.touched = touched;
                    k1 = k;
                    out.add(&sub);
                }
            }
        }
        out
    }

    /// Fills the state and the measurement from the continuous state, adding the period's
    /// crossings out and time off the surface to the state's running counts.
    fn finish_period(&mut self, tau_a: T, period: &Advance<T>) {
        let (peak, contact_time) = (period.peak, period.contact_time);
        let l = self.config.link.length;
        let s = &self.x;
        let theta = s[integrate::THETA];
        let omega = s[integrate::OMEGA];
        let x = l * theta;
        let xdot = l * omega;
        let f_e = self.config.environment.force(x, xdot);
        let alpha = self.dynamics.eval(s, x >= T::zero()).alpha();
        self.state = PlantState {
            time: c::<T>(self.periods as f64) * self.dt,
            theta,
            omega,
            alpha,
            x,
            xdot,
            f_e,
            tau_a,
            in_contact: x >= T::zero(),
            peak_f_e: peak.max(f_e),
            contact_time,
            contact_exits: self.state.contact_exits.saturating_add(period.exits),
            time_off_surface: self.state.time_off_surface + period.free_time,
            work_actuator: s[integrate::E_A],
            work_contact: s[integrate::E_C],
            work_friction: s[integrate::E_F],
            work_disturbance: s[integrate::E_N],
        };
        self.measurement =
            self.config
                .sensors
                .read(&mut self.noise, theta, omega, s[integrate::ACC], f_e, l);
    }

    /// The last measurement (the initial one right after [`Plant::new`]).
    pub fn measurement(&self) -> Measurement<T> {
        self.measurement
    }

    /// The true state at the end of the last period.
    pub fn state(&self) -> &PlantState<T> {
        &self.state
    }

    /// The accelerometer's band-limited tip acceleration at the end of the last period, m/s^2:
    /// the output of its low-pass, before quantisation and noise ([`Sensors::read`] takes it).
    pub fn tip_acceleration(&self) -> T {
        self.x[integrate::ACC]
    }

    /// Kinetic energy now, J. Implements eq. (6)'s `E_r = J θ'^2 / 2`.
    pub fn kinetic_energy(&self) -> T {
        let w = self.x[integrate::OMEGA];
        self.config.link.inertia * w * w / c(2.0)
    }

    /// Initial kinetic energy at the approach speed, J. Implements eq. (6)'s
    /// `E_i = J θ0'^2 / 2`.
    pub fn initial_kinetic_energy(&self) -> T {
        let w = self.config.approach_speed / self.config.link.length;
        self.config.link.inertia * w * w / c(2.0)
    }

    /// The configuration the plant was built from.
    pub fn config(&self) -> &PlantConfig<T> {
        &self.config
    }

    /// The control period, s.
    pub fn dt(&self) -> T {
        self.dt
    }
}

/// What one period of sub-steps did.
#[derive(Clone, Copy, Debug)]
struct Advance<T> {
    /// Largest force.
    peak: T,
    /// Time in contact.
    contact_time: T,
    /// Located crossings out of the surface.
    exits: u32,
    /// Time off the surface after the first contact.
    free_time: T,
}

impl<T: Float> Default for Advance<T> {
    fn default() -> Self {
        Self {
            peak: T::zero(),
            contact_time: T::zero(),
            exits: 0,
            free_time: T::zero(),
        }
    }
}

impl<T: Float> Advance<T> {
    /// Adds one sub-step.
    #[inline(always)]
    fn add(&mut self, sub: &SubStep<T>) {
        self.peak = self.peak.max(sub.peak);
        self.contact_time = self.contact_time + sub.contact_time;
        self.exits = self.exits.saturating_add(sub.exits);
        self.free_time = self.free_time + sub.free_time;
    }
}

/// Whether every entry is finite (`v * 0` is 0 for finite `v`, NaN otherwise).
#[inline]
fn all_finite<T: Float>(x: &X<T>) -> bool {
    x.iter().fold(T::zero(), |acc, &v| acc + v * T::zero()) == T::zero()
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod truth_tests;
