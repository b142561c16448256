//! Command-line values shared by contact-io's programs (`record_run`, `contact-emulator`,
//! `steel_impact`): the paper's surfaces and feedback structures and the real-time policies, as
//! clap value enums spelled as the rest of the project spells them (`accel_velocity`,
//! `best_effort`), and the parsers of the numbers whose bad values a program must refuse before
//! it runs (a run length that rounds to no tick or whose trace would not fit in memory, a CPU
//! the process may not use). Given to clap as `value_parser`, a refusal exits with status 2 and
//! names the flag.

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

/// The most memory the trace of one run may hold: the crate's one budget, which the Python
/// package gives the traces of one call too.
pub use crate::MAX_TRACE_BYTES;

/// The ticks of a run of `text` seconds at period `dt`: refused unless the number is finite and
/// positive and rounds to at least one tick, and to no more than a `u64` counts.
pub fn run_ticks(text: &str, dt: f64) -> Result<u64, String> {
    let seconds: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(format!(
            "`{text}` is not a positive, finite number of seconds"
        ));
    }
    let ticks = (seconds / dt).round();
    if ticks < 1.0 {
        return Err(format!(
            "{seconds} s is less than half a tick (dt = {dt} s): the run would have no tick"
        ));
    }
    // 2^64 is exactly representable; anything below it converts without saturating.
    if ticks >= 18_446_744_073_709_551_616.0 {
        return Err(format!(
            "{seconds} s is {ticks:.3e} ticks, more than a run can count"
        ));
    }
    Ok(ticks as u64)
}

/// [`run_ticks`] for a run whose whole trace is kept, `bytes_per_tick` per tick: refused too
/// when the trace would exceed [`MAX_TRACE_BYTES`] (checked before anything is allocated).
pub fn kept_run_ticks(text: &str, dt: f64, bytes_per_tick: usize) -> Result<u64, String> {
    let ticks = run_ticks(text, dt)?;
    let bytes = ticks as f64 * bytes_per_tick as f64;
    if bytes > MAX_TRACE_BYTES as f64 {
        return Err(format!(
            "{text} s is {ticks} ticks (dt = {dt} s), a trace of {}, above the {} a run may \
             hold",
            crate::human_bytes(bytes),
            crate::human_bytes(MAX_TRACE_BYTES as f64)
        ));
    }
    Ok(ticks)
}

/// A CPU this process may run on (in its affinity mask): refused otherwise, so a pinning that
/// could never be granted is an error of the command line, not a surprise of the run.
pub fn cpu(text: &str) -> Result<usize, String> {
    use rustix::thread::{sched_getaffinity, CpuSet};
    let cpu: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a CPU number"))?;
    let allowed = sched_getaffinity(None).map_err(|e| format!("cannot read the CPU mask: {e}"))?;
    if cpu >= CpuSet::MAX_CPU || !allowed.is_set(cpu) {
        let usable: Vec<String> = (0..CpuSet::MAX_CPU)
            .filter(|&c| allowed.is_set(c))
            .map(|c| c.to_string())
            .collect();
        return Err(format!(
            "CPU {cpu} is not one this process may use (usable: {})",
            usable.join(", ")
        ));
    }
    Ok(cpu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_lengths_that_make_no_tick_or_too_large_a_trace_are_refused() {
        assert_eq!(run_ticks("1.5", 1e-3), Ok(1500));
        assert_eq!(run_ticks("0.0006", 1e-3), Ok(1));
        for bad in [
            "1e-9", "0.0004", "0", "-1", "nan", "inf", "1e300", "abc", "",
        ] {
            assert!(run_ticks(bad, 1e-3).is_err(), "{bad}");
        }
        assert!(run_ticks("1e-9", 1e-3).unwrap_err().contains("no tick"));
        let per_tick = 200;
        let limit = MAX_TRACE_BYTES / per_tick as u64;
        let at = |ticks: u64| format!("{}", ticks as f64 * 1e-3);
        assert_eq!(kept_run_ticks(&at(limit), 1e-3, per_tick), Ok(limit));
        let e = kept_run_ticks(&at(limit + 1), 1e-3, per_tick).unwrap_err();
        assert!(e.contains("4.0 GiB"), "{e}");
        assert!(kept_run_ticks("1e7", 1e-3, per_tick)
            .unwrap_err()
            .contains("TiB"));
    }

    #[test]
    fn a_cpu_outside_the_mask_is_refused() {
        let allowed = rustix::thread::sched_getaffinity(None).unwrap();
        let first = (0..rustix::thread::CpuSet::MAX_CPU)
            .find(|&c| allowed.is_set(c))
            .unwrap();
        assert_eq!(cpu(&first.to_string()), Ok(first));
        for bad in ["99999", "-1", "x", "1048576"] {
            assert!(cpu(bad).is_err(), "{bad}");
        }
    }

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
