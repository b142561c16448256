//! The switches K1-K3 of Fig. 2, set by the mode and the feedback configuration.

use super::config::Feedback;

/// The switches of Fig. 2 for one tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Switches {
    /// K1: force law connected.
    pub k1: bool,
    /// K2: free-motion position law (and the velocity reference) connected.
    pub k2: bool,
    /// K3: velocity / acceleration feedback connected.
    pub k3: bool,
}

impl Switches {
    /// The switch settings of the paper (Sec. II-B, IV-A): free motion K1 off, K2 and K3 on;
    /// in contact K1 on, K2 off, K3 on unless only the integral law is used.
    pub fn for_mode(free: bool, feedback: Feedback) -> Self {
        if free {
            Self {
                k1: false,
                k2: true,
                k3: true,
            }
        } else {
            Self {
                k1: true,
                k2: false,
                k3: feedback != Feedback::Integral,
            }
        }
    }
}
