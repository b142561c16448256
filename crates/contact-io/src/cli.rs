//! Command-line values shared by contact-io's programs (`record_run`, `contact-emulator`): the
//! paper's surfaces and feedback structures and the real-time policies, as clap value enums
//! spelled as the rest of the project spells them (`accel_velocity`, `best_effort`).

use crate::realtime::Realtime;
use clap::ValueEnum;
use contact_core::controller::Feedback;
use contact_core::scenario::Surface;

/// A contact surface of the paper's experiments (Sec. IV-A).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SurfaceArg {
    /// The sponge.
    Sponge,
    /// The cardboard.
    Cardboard,
    /// The steel plate.
    Steel,
}

impl From<SurfaceArg> for Surface {
    fn from(s: SurfaceArg) -> Self {
        match s {
            SurfaceArg::Sponge => Surface::Sponge,
            SurfaceArg::Cardboard => Surface::Cardboard,
            SurfaceArg::Steel => Surface::Steel,
        }
    }
}

/// The feedback structure of the force law (Figs. 4, 5 and 7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum FeedbackArg {
    /// The integral force law alone.
    Integral,
    /// With joint velocity feedback.
    Velocity,
    /// With joint acceleration and velocity feedback.
    AccelVelocity,
}

impl From<FeedbackArg> for Feedback {
    fn from(f: FeedbackArg) -> Self {
        match f {
            FeedbackArg::Integral => Feedback::Integral,
            FeedbackArg::Velocity => Feedback::Velocity,
            FeedbackArg::AccelVelocity => Feedback::AccelVelocity,
        }
    }
}

/// The real-time policy of a loop's thread (see [`Realtime`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum PolicyArg {
    /// Refuse to start without every real-time setting.
    Enforce,
    /// Run on with what was granted, and say what was refused.
    BestEffort,
    /// Change nothing.
    Off,
}

impl From<PolicyArg> for Realtime {
    fn from(p: PolicyArg) -> Self {
        match p {
            PolicyArg::Enforce => Realtime::Enforce,
            PolicyArg::BestEffort => Realtime::BestEffort,
            PolicyArg::Off => Realtime::Off,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name<V: ValueEnum>(v: &V) -> String {
        v.to_possible_value()
            .map(|p| p.get_name().to_owned())
            .unwrap_or_default()
    }

    #[test]
    fn values_are_spelled_as_the_project_spells_them() {
        for s in SurfaceArg::value_variants() {
            assert_eq!(name(s), Surface::from(*s).name());
        }
        for f in FeedbackArg::value_variants() {
            assert_eq!(name(f), Feedback::from(*f).name());
        }
        assert_eq!(name(&PolicyArg::BestEffort), "best_effort");
        assert_eq!(Realtime::from(PolicyArg::Enforce), Realtime::Enforce);
        assert_eq!(Realtime::from(PolicyArg::BestEffort), Realtime::BestEffort);
        assert_eq!(Realtime::from(PolicyArg::Off), Realtime::Off);
    }
}
