//! The paper's claims for the nine runs of Figs. 4, 5 and 7 (Sec. IV), and the rule that judges
//! a run against each: used by the main job (`steel_impact`) and by docs/reproduction.md.
use contact_core::controller::Feedback;
use contact_core::metrics::{Report, Verdict};
use contact_core::scenario::Surface;

/// What the paper reports for `feedback` on `surface`.
pub fn claim(surface: Surface, feedback: Feedback) -> &'static str {
    use {Feedback::*, Surface::*};
    match (surface, feedback) {
        (Sponge, Integral) => "unstable, ~14.9 Hz",
        (Cardboard, Integral) => "settles after ~73 Hz oscillation",
        (Steel, Integral) => "settles after ~100 Hz oscillation",
        (Sponge, Velocity) => "stabilised",
        (_, Velocity) => "little effect on the oscillation",
        (Steel, AccelVelocity) => "oscillation substantially reduced",
        (_, AccelVelocity) => "oscillation damped almost completely",
    }
}

/// Whether the run `r` agrees with [`claim`]: frequencies within 10 % of the paper's,
/// "stabilised" as settled, "damped almost completely" as settled without a bounce, "little
/// effect" as still bouncing, "substantially reduced" as settled with at most half the bounces
/// of velocity feedback alone (`velocity_only`, the same surface).
pub fn agrees(
    surface: Surface,
    feedback: Feedback,
    r: &Report<f64>,
    velocity_only: &Report<f64>,
) -> bool {
    use {Feedback::*, Surface::*};
    let near = |hz: f64| {
        r.oscillation_hz
            .is_some_and(|f| (f / hz - 1.0).abs() <= 0.1)
    };
    let settled = r.verdict == Verdict::Settled;
    match (surface, feedback) {
        (Sponge, Integral) => !settled && near(14.9),
        (Cardboard, Integral) => settled && near(73.0),
        (Steel, Integral) => settled && near(100.0),
        (Sponge, Velocity) => settled,
        (_, Velocity) => r.bounces > 0,
        (Steel, AccelVelocity) => settled && 2 * r.bounces <= velocity_only.bounces,
        (_, AccelVelocity) => settled && r.bounces == 0,
    }
}

/// "agree" or "disagree".
pub fn word(agree: bool) -> &'static str {
    if agree {
        "agree"
    } else {
        "disagree"
    }
}
