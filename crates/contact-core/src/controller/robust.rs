//! The robust preset of `docs/robust-law.md`: one controller for every surface, found by the seeded
//! search of `python -m contact_rs.design search` inside the structure of Fig. 2.

use super::config::{ControllerConfig, Feedback};
use super::laws::{Laws, DEFAULT_K_P};
use crate::calibration::{AMPLIFIER_GAIN, INERTIA, LINK_LENGTH, TACHOMETER_GAIN};
use crate::filter::TransferFunction;

/// Integral gain of the robust force law `G_f = k_f / s` (the eq. (15) form; eq. (24): 48).
pub const ROBUST_K_F: f64 = 108.252_145_119_501_72;
/// Gain of the robust band-limited acceleration law `G_a = k_a / (s + w_a)`.
pub const ROBUST_K_A: f64 = 16_739.577_974_487_078;
/// Corner of the robust acceleration law, rad/s: a damper `k_amp k_acc k_a` above it, an
/// apparent inertia `k_amp k_acc k_a / w_a` (below the link's own) under it, and for an impact
/// a push into the surface that the link's lost approach speed starts and `w_a` lets decay
/// (the eq. (15) integrator `k_a / s` holds it for good).
pub const ROBUST_W_A: f64 = 209.652_587_718_031_47;
/// Gain of the robust proportional velocity law `G_v = k_v` (eq. (15)'s form; eq. (24):
/// 4100/75 at DC).
pub const ROBUST_K_V: f64 = 101.789_352_249_605_16;
/// Factor on G_f in post-contact mode: the slow post-contact force loop that rejects the f_d
/// pulse of Figs. 9-10 (the search's choice among the laws bounce-free over the rig's spread,
/// by the draws on cardboard and steel that also keep every timing and pulse limit; the
/// loop-gain estimate holds its speed on every draw, so the pulse limit holds on all of them).
pub const ROBUST_POST_CONTACT_GAIN: f64 = 0.147_953_871_038_038_48;
/// Dwell in the settle band before the switch to post-contact, s (the paper's machine: 20 ms).
pub const ROBUST_SETTLE_DWELL: f64 = 0.002;
/// Settle band of the switch to post-contact, a fraction of f_d (the paper's machine: 5 %): the
/// fast transition on a hard surface enters the 5 % band soon, and a slow post-contact loop
/// handed the force at the band's edge crawls along it while the force noise takes it out
/// again; at 3 % it takes the force over nearer f_d, and the switch still comes 84 ms after
/// contact on the nominal steel (98 ms at the latest over the Monte Carlo's draws).
pub const ROBUST_SETTLE_BAND: f64 = 0.03;
/// Least time from contact before the switch to post-contact, s: past the impact spike, which
/// on the paper's cardboard passes through the settle band 4-6 ms after contact (a contact half
/// period), and far before the 100 ms the switch must come within.
pub const ROBUST_SETTLE_MIN_TIME: f64 = 0.01;
/// Length of the impact phase from the first sample in contact, s: three samples, the impact's
/// duration where it lasts one to three (contact modes of 260-620 Hz).
pub const ROBUST_IMPACT_DURATION: f64 = 0.003;
/// Impact push per sensed newton above [`ROBUST_IMPACT_THRESHOLD`], command units (the push
/// fills the command up to its limit, so a stiff impact gets the whole range).
pub const ROBUST_IMPACT_GAIN: f64 = 10.0;
/// Sensed force below which an impact gets no push, N; the first sample in contact must
/// exceed it (it arms the push): on the paper's surfaces it never does (steel: under 1.6 N on
/// every rig of the Monte Carlo's spread; its peak of 2.96 N, and up to 4.4 N as a strong force
/// sensor senses it, comes samples later), while the map's stiffer points whose impact the push
/// holds sense 3.8 N or more on their first sample.
pub const ROBUST_IMPACT_THRESHOLD: f64 = 2.5;
/// Time constant of the push's release after the impact phase, s: slow against the stiff
/// contact modes it holds (the release is quasi-static there), fast against the 1 s run.
pub const ROBUST_IMPACT_RELEASE: f64 = 0.07;
/// Window of the loop-gain estimate after contact, s: long enough that the momentum balance's
/// correction (the tip's lost approach speed) stays a small part of the sensed impulse (the
/// estimate is then within about 10 % of the rig's gain on every draw of the spread), short
/// enough to leave the force loop most of the 100 ms to post-contact; 10 ms reads the sponge's
/// gain 6 % high and breaks its settling.
pub const ROBUST_GAIN_WINDOW: f64 = 0.02;
/// The calibrated rig's force-loop gain `k_s k_amp / l` (force sensor gain 1), sensed newtons
/// per command unit: the loop-gain estimate's nominal.
pub const ROBUST_LOOP_GAIN: f64 = AMPLIFIER_GAIN / LINK_LENGTH;
/// The calibrated rig's tip momentum per tachometer unit `k_s m l / k_t` with `m = J / l^2`:
/// the momentum balance's correction of the estimate.
pub const ROBUST_LOOP_MOMENTUM: f64 = INERTIA / (LINK_LENGTH * TACHOMETER_GAIN);
/// Factor on G_f in the transition once the estimate's window saw the surface stop the tip: on
/// cardboard and steel the sensed force follows the command quasi-statically, so their switch
/// to post-contact is a force-loop time, which this shortens from 114 to 84 ms on the nominal
/// steel (with the 3 % band); the sponge, still yielding at the window's end, keeps the
/// transition speed its 150 ms settling needs. Of the search's grid (1, 1.5, 2), 1.5 and 2
/// meet every limit on all of the Monte Carlo's cardboard and steel draws, and the check's
/// tie-break (`python -m contact_rs.design search`) keeps 1.5.
pub const ROBUST_STOPPED_GAIN: f64 = 1.5;
/// The amplifier's command range, +- command units: 2.15x the command that holds the paper's
/// f_d = 2.9 N on the calibrated rig.
pub const ROBUST_COMMAND_LIMIT: f64 = 20.0;

impl Laws {
    /// The robust laws (parallel, Fig. 2): `G_f = k_f / s`, `G_a = k_a / (s + w_a)` (the eq. (15)
    /// integrator band-limited, so its damping acts at the contact modes and its apparent
    /// inertia stays below the link's), `G_v = k_v`, `G_p` = [`DEFAULT_K_P`].
    pub fn robust() -> Self {
        // Cannot fail: the laws are proper (the unit tests pin them). A zero filter instead of
        // a panic keeps the firmware's panic-free link, as in `Laws::paper`.
        let tf = |num: &[f64], den: &[f64]| {
            TransferFunction::new(num, den).unwrap_or_else(|_| TransferFunction::gain(0.0))
        };
        Self {
            g_f: tf(&[ROBUST_K_F], &[1.0, 0.0]),
            g_a: tf(&[ROBUST_K_A], &[1.0, ROBUST_W_A]),
            g_v: tf(&[ROBUST_K_V], &[1.0]),
            g_p: TransferFunction::gain(DEFAULT_K_P),
        }
    }
}

impl ControllerConfig {
    /// The robust controller for a desired force `f_d`: [`Laws::robust`] with acceleration and
    /// velocity feedback in parallel, an impact phase of [`ROBUST_IMPACT_DURATION`] pushing
    /// [`ROBUST_IMPACT_GAIN`] per sensed newton above [`ROBUST_IMPACT_THRESHOLD`] (released over
    /// [`ROBUST_IMPACT_RELEASE`]), G_f divided by the loop-gain estimate over
    /// [`ROBUST_GAIN_WINDOW`] after contact (nominal [`ROBUST_LOOP_GAIN`] and
    /// [`ROBUST_LOOP_MOMENTUM`]) and in the transition scaled by [`ROBUST_STOPPED_GAIN`] where
    /// the window saw the tip stop, G_f scaled by [`ROBUST_POST_CONTACT_GAIN`] in post-contact,
    /// the switch to it after [`ROBUST_SETTLE_DWELL`] in a [`ROBUST_SETTLE_BAND`] band and no
    /// earlier than [`ROBUST_SETTLE_MIN_TIME`] after contact, and the command clamped to
    /// +-[`ROBUST_COMMAND_LIMIT`]; the rest as [`ControllerConfig::paper`].
    pub fn robust(f_d: f64) -> Self {
        let mut c = Self {
            laws: Laws::robust(),
            post_contact_gain: ROBUST_POST_CONTACT_GAIN,
            command_min: -ROBUST_COMMAND_LIMIT,
            command_max: ROBUST_COMMAND_LIMIT,
            impact_gain: ROBUST_IMPACT_GAIN,
            impact_threshold: ROBUST_IMPACT_THRESHOLD,
            impact_release: ROBUST_IMPACT_RELEASE,
            gain_window: ROBUST_GAIN_WINDOW,
            loop_gain: ROBUST_LOOP_GAIN,
            loop_momentum: ROBUST_LOOP_MOMENTUM,
            stopped_gain: ROBUST_STOPPED_GAIN,
            ..Self::paper(Feedback::AccelVelocity, f_d)
        };
        c.mode.settle_dwell = ROBUST_SETTLE_DWELL;
        c.mode.settle_band = ROBUST_SETTLE_BAND;
        c.mode.settle_min_time = ROBUST_SETTLE_MIN_TIME;
        c.mode.impact_duration = ROBUST_IMPACT_DURATION;
        c
    }

    /// The configuration as it acts in post-contact mode: G_f scaled by `post_contact_gain`
    /// (which becomes 1), for the linear analysis of the post-contact loops.
    pub fn post_contact(&self) -> Self {
        let mut c = *self;
        for b in c.laws.g_f.num.iter_mut() {
            *b *= self.post_contact_gain;
        }
        c.post_contact_gain = 1.0;
        c
    }

    /// The configuration as it acts in the transition where the loop-gain estimate's window
    /// saw the surface stop the tip: G_f scaled by `stopped_gain` (which becomes 1), for the
    /// linear analysis of that loop; `self` when no estimate is configured.
    pub fn stopped(&self) -> Self {
        let mut c = *self;
        if self.gain_window > 0.0 && self.loop_gain > 0.0 {
            for b in c.laws.g_f.num.iter_mut() {
                *b *= self.stopped_gain;
            }
        }
        c.stopped_gain = 1.0;
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robust_controller_validates_and_differs_from_the_paper_only_where_designed() {
        let r = ControllerConfig::robust(2.9);
        r.validate().unwrap();
        let p = ControllerConfig::paper(Feedback::AccelVelocity, 2.9);
        assert_eq!(r.topology, p.topology);
        assert_eq!(r.approach_speed, p.approach_speed);
        assert_eq!(r.mode.epsilon, p.mode.epsilon);
        assert_eq!(r.mode.loss_threshold, p.mode.loss_threshold);
        assert_eq!(r.mode.loss_dwell, p.mode.loss_dwell);
        assert_eq!(r.mode.settle_band, ROBUST_SETTLE_BAND);
        assert_eq!(r.mode.settle_dwell, ROBUST_SETTLE_DWELL);
        assert_eq!(r.mode.settle_min_time, ROBUST_SETTLE_MIN_TIME);
        assert_eq!(r.mode.impact_duration, ROBUST_IMPACT_DURATION);
        assert_eq!(p.mode.impact_duration, 0.0);
        assert_eq!(p.impact_gain, 0.0);
        assert_eq!(r.laws.g_p, p.laws.g_p);
        assert_eq!(p.post_contact_gain, 1.0);
        assert_eq!((p.gain_window, p.stopped_gain), (0.0, 1.0));
        assert!((r.loop_gain - 15.0 / 48.0).abs() < 1e-15, "{}", r.loop_gain);
    }

    #[test]
    fn the_robust_laws_are_the_constants_not_the_zero_fallback() {
        let l = Laws::robust();
        assert_eq!(
            l.g_f.num,
            TransferFunction::new(&[ROBUST_K_F], &[1.0, 0.0])
                .unwrap()
                .num
        );
        assert_eq!(
            l.g_f.den,
            TransferFunction::new(&[ROBUST_K_F], &[1.0, 0.0])
                .unwrap()
                .den
        );
        let g_a = TransferFunction::new(&[ROBUST_K_A], &[1.0, ROBUST_W_A]).unwrap();
        assert_eq!((l.g_a.num, l.g_a.den), (g_a.num, g_a.den));
        let g_v = TransferFunction::new(&[ROBUST_K_V], &[1.0]).unwrap();
        assert_eq!((l.g_v.num, l.g_v.den), (g_v.num, g_v.den));
    }

    #[test]
    fn post_contact_view_scales_only_the_force_law() {
        let r = ControllerConfig::robust(2.9);
        let v = r.post_contact();
        assert_eq!(v.post_contact_gain, 1.0);
        assert_eq!(v.laws.g_a, r.laws.g_a);
        assert_eq!(v.laws.g_f.den, r.laws.g_f.den);
        let dc = |c: &ControllerConfig| c.laws.g_f.num.iter().sum::<f64>();
        assert!((dc(&v) - ROBUST_POST_CONTACT_GAIN * dc(&r)).abs() < 1e-9);
    }
}
