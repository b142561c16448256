//! Controller configuration: the laws, which feedbacks are connected, the mode thresholds, the
//! approach speed and the command limits. Plain data, validated by [`ControllerConfig::validate`].

use super::laws::Laws;
use super::mode::ModeConfig;
use crate::error::{check, Error};

/// Which feedbacks are connected in contact (the paper's three experiments, Sec. IV A-C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Feedback {
    /// Integral force law only (Fig. 4): K3 opens at contact.
    Integral,
    /// Force law + joint velocity feedback, G_v connected directly to tau_ad (Figs. 5, 9).
    Velocity,
    /// Force law + joint acceleration and velocity feedback (Figs. 7, 10).
    AccelVelocity,
}

impl Feedback {
    /// All three, in the paper's order.
    pub const ALL: [Feedback; 3] = [
        Feedback::Integral,
        Feedback::Velocity,
        Feedback::AccelVelocity,
    ];

    /// The stable name used by the Python API ("integral", "velocity", "accel_velocity").
    pub fn name(self) -> &'static str {
        match self {
            Feedback::Integral => "integral",
            Feedback::Velocity => "velocity",
            Feedback::AccelVelocity => "accel_velocity",
        }
    }

    /// The configuration of a name, if known.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// How G_a and G_v combine when both are connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Topology {
    /// Eq. (9): `G_a (theta'' + G_v theta')`, the velocity law feeding the acceleration law.
    Cascade,
    /// `G_a theta'' + G_v theta'`, the two laws side by side.
    Parallel,
}

impl Topology {
    /// A stable name ("cascade", "parallel").
    pub fn name(self) -> &'static str {
        match self {
            Topology::Cascade => "cascade",
            Topology::Parallel => "parallel",
        }
    }

    /// The topology of a name, if known.
    pub fn from_name(name: &str) -> Option<Self> {
        [Topology::Cascade, Topology::Parallel]
            .into_iter()
            .find(|t| t.name() == name)
    }
}

/// Everything the controller needs, in design (f64) precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// G_f, G_a, G_v, G_p.
    pub laws: Laws,
    /// Which feedbacks are connected in contact.
    pub feedback: Feedback,
    /// How G_a and G_v combine.
    pub topology: Topology,
    /// Mode-machine thresholds.
    pub mode: ModeConfig,
    /// Free-motion approach speed at the link tip, m/s (paper: 0.195).
    pub approach_speed: f64,
    /// Lower command limit (actuator saturation, with anti-windup on G_f).
    pub command_min: f64,
    /// Upper command limit.
    pub command_max: f64,
    /// Tustin prewarp frequency applied to every law, Hz (`None`: plain bilinear).
    pub prewarp_hz: Option<f64>,
    /// The valid range of each sensor reading: a reading outside it latches
    /// [`Cause::SensorOutOfRange`](super::Cause::SensorOutOfRange), as a NaN latches
    /// `NonFiniteSensor`.
    pub sensor_range: SensorRange,
    /// Factor on the force law in post-contact mode: `G_f` becomes `post_contact_gain * G_f`
    /// at the switch to post-contact (bumpless) and back on contact loss. 1 (the paper): no
    /// change. A slower post-contact law rejects f_d pulses (Figs. 9-10) without slowing the
    /// transition.
    pub post_contact_gain: f64,
    /// Command per unit of sensed force pushed in the impact phase (`mode.impact_duration`):
    /// the push, added to the force law's output, is `impact_gain` times the largest force
    /// sensed since contact above `impact_threshold`, and fills the command at most up to
    /// `command_max`. 0: no push (the paper).
    pub impact_gain: f64,
    /// Sensed force below which an impact gets no push (sensed units): a contact whose first
    /// sample stays under it gets no push at all (its rise is slow enough for the linear laws).
    pub impact_threshold: f64,
    /// Time constant of the push's release after the impact phase, s (0: released at once).
    pub impact_release: f64,
    /// Window after contact over which the force loop's gain is estimated, s; at its end G_f
    /// is divided by the estimate over `loop_gain` (0, or `loop_gain` 0: no estimate, the
    /// paper).
    pub gain_window: f64,
    /// The nominal force-loop gain `k_s k_amp / l`: sensed force per command unit at rest on
    /// any surface (0: no estimate).
    pub loop_gain: f64,
    /// The nominal tip momentum per tachometer unit, in sensed impulse: `k_s m l / k_t`
    /// (sensed force x s per tachometer unit), the momentum balance's correction.
    pub loop_momentum: f64,
    /// Factor on G_f in the transition from the end of the loop-gain estimate's window, where
    /// the surface stopped the tip within it (its speed at the window's end below half the
    /// approach speed): a contact mode faster than the window, on which the sensed force
    /// follows the command quasi-statically and the force loop may run faster than on a soft
    /// surface still yielding. Post-contact keeps its own factor. 1: none (the paper).
    pub stopped_gain: f64,
}

/// The valid range of each sensor reading, in the sensor's units: a reading `r` is valid when
/// `|r| <= limit`. A reading outside it is a failed sensor (a broken wire, a bad frame, an
/// overflowed model), so the controller faults rather than act on it. The desired force is held
/// to the force range too: a force the sensor cannot read cannot be tracked.
///
/// The default, [`SensorRange::WIDE`], is `1e6` for every sensor: far outside any reading of the
/// paper's rig (forces of tens of newtons, sensor voltages below 10 V) and far inside the range
/// where a law's output could overflow. A rig should set its sensors' full scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorRange {
    /// Largest valid `|position|`, rad.
    pub position: f64,
    /// Largest valid `|velocity|`, velocity-sensor units.
    pub velocity: f64,
    /// Largest valid `|acceleration|`, accelerometer units.
    pub acceleration: f64,
    /// Largest valid `|force|` (and `|f_d|`), force-sensor units.
    pub force: f64,
}

impl SensorRange {
    /// `1e6` for every sensor.
    pub const WIDE: SensorRange = SensorRange {
        position: 1e6,
        velocity: 1e6,
        acceleration: 1e6,
        force: 1e6,
    };

    /// Checks every limit is finite and positive (`"sensor_range.force"`, ...).
    pub fn validate(&self) -> Result<(), Error> {
        check::positive("sensor_range.position", self.position)?;
        check::positive("sensor_range.velocity", self.velocity)?;
        check::positive("sensor_range.acceleration", self.acceleration)?;
        check::positive("sensor_range.force", self.force)?;
        Ok(())
    }
}

impl Default for SensorRange {
    fn default() -> Self {
        Self::WIDE
    }
}

impl ControllerConfig {
    /// The paper's controller for a desired force `f_d`: eq. (24) laws, epsilon = 10 % of f_d,
    /// 0.195 m/s approach, no command limit.
    pub fn paper(feedback: Feedback, f_d: f64) -> Self {
        Self {
            laws: Laws::paper(),
            feedback,
            // Fig. 2: G_f in parallel with the state feedbacks G_a, G_v, G_p.
            topology: Topology::Parallel,
            mode: ModeConfig::for_force(f_d),
            approach_speed: 0.195,
            command_min: f64::NEG_INFINITY,
            command_max: f64::INFINITY,
            prewarp_hz: None,
            sensor_range: SensorRange::WIDE,
            post_contact_gain: 1.0,
            impact_gain: 0.0,
            impact_threshold: 0.0,
            impact_release: 0.0,
            gain_window: 0.0,
            loop_gain: 0.0,
            loop_momentum: 0.0,
            stopped_gain: 1.0,
        }
    }

    /// Checks every field; errors name it. Law coefficients were checked when built.
    pub fn validate(&self) -> Result<(), Error> {
        self.mode.validate()?;
        check::non_negative("approach_speed", self.approach_speed)?;
        if self.command_min.is_nan() {
            return Err(Error::NonFinite {
                param: "command_min",
            });
        }
        if self.command_max.is_nan() {
            return Err(Error::NonFinite {
                param: "command_max",
            });
        }
        // An infinite limit on the wrong side leaves no admissible command: name that limit.
        if self.command_min == f64::INFINITY {
            return Err(Error::OutOfRange {
                param: "command_min",
            });
        }
        if self.command_max == f64::NEG_INFINITY {
            return Err(Error::OutOfRange {
                param: "command_max",
            });
        }
        if self.command_min >= self.command_max {
            return Err(Error::Unordered {
                param: "command_limits",
            });
        }
        if let Some(f) = self.prewarp_hz {
            check::positive("prewarp_hz", f)?;
        }
        self.sensor_range.validate()?;
        check::positive("post_contact_gain", self.post_contact_gain)?;
        check::finite("impact_gain", self.impact_gain)?;
        check::finite("impact_threshold", self.impact_threshold)?;
        check::non_negative("impact_release", self.impact_release)?;
        check::non_negative("gain_window", self.gain_window)?;
        check::non_negative("loop_gain", self.loop_gain)?;
        check::finite("loop_momentum", self.loop_momentum)?;
        check::positive("stopped_gain", self.stopped_gain)?;
        Ok(())
    }
}

/// What the controller must know of the rig to turn the tip approach speed into its own
/// position (rad) and velocity-sensor units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Link length l, m (eq. (1): tau_e = l f_e).
    pub link_length: f64,
    /// Velocity-sensor output per rad/s.
    pub tachometer_gain: f64,
}

impl Kinematics {
    /// Checks both fields.
    pub fn validate(&self) -> Result<(), Error> {
        check::positive("link_length", self.link_length)?;
        check::positive("tachometer_gain", self.tachometer_gain)?;
        Ok(())
    }
}
