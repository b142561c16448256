//! Run a paper scenario through the runner and record it to MCAP; Ctrl-C stops it cleanly.
//!
//! ```text
//! cargo run -p contact-io --release --example record_run -- [steel|cardboard|sponge] \
//!     [integral|velocity|accel_velocity] [out.mcap] [--realtime] [--forever] [--no-miss-limit]
//! ```
//! `--realtime` paces the loop at 1 kHz from the host clock; `--forever` runs until Ctrl-C;
//! `--no-miss-limit` keeps running through any number of consecutive deadline misses.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_io::recorder::run_metadata;
use contact_io::{
    config_json, controller_for, stop_on_ctrl_c, LoopPacing, Recorder, RecorderOptions, Runner,
    RunnerConfig, SimRig,
};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let pos: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let surface = Surface::from_name(pos.first().map_or("steel", |s| s.as_str()))
        .ok_or("surface: sponge | cardboard | steel")?;
    let feedback = Feedback::from_name(pos.get(1).map_or("accel_velocity", |s| s.as_str()))
        .ok_or("feedback: integral | velocity | accel_velocity")?;
    let path = PathBuf::from(pos.get(2).map_or("run.mcap", |s| s.as_str()));

    let cfg = paper::<f64>(surface, feedback);
    let mut rc = RunnerConfig::from_sim(&cfg);
    if flag("--realtime") || flag("--forever") {
        rc.pacing = LoopPacing::HostClock;
        rc.watchdog = Some(std::time::Duration::from_millis(50));
    }
    if flag("--forever") {
        rc.ticks = None;
    }
    if flag("--no-miss-limit") {
        rc.max_consecutive_misses = 0;
    }
    let scenario = format!("{}/{}", surface.name(), feedback.name());
    let recorder = Recorder::create(
        &path,
        &config_json(&cfg),
        &run_metadata(cfg.dt, &[("scenario", scenario.clone())]),
        RecorderOptions::default(),
    )?;
    let runner = Runner::new(rc)?.with_stop(stop_on_ctrl_c()?);
    let mut rig = SimRig::new(&cfg)?;
    let mut controller = controller_for(&cfg)?;
    let s = runner.run(&mut rig, &mut controller, Some(recorder), |_| {});
    let j = s.timing.period_jitter;
    let c = s.timing.compute;
    println!("{scenario}: {} ticks, end: {}", s.ticks, s.end);
    println!(
        "deadline misses {} (longest run {}), period jitter p50/p99/max {:.1}/{:.1}/{:.1} us, compute p50/p99/max {:.1}/{:.1}/{:.1} us",
        s.timing.deadline_misses,
        s.timing.max_consecutive_misses,
        j.p50_ns as f64 / 1e3,
        j.p99_ns as f64 / 1e3,
        j.max_ns as f64 / 1e3,
        c.p50_ns as f64 / 1e3,
        c.p99_ns as f64 / 1e3,
        c.max_ns as f64 / 1e3
    );
    println!(
        "recorded {} ({} messages, {} dropped); peak force {:.3}, verdict {:?}",
        path.display(),
        s.recording.as_ref().map_or(0, |r| r.written),
        s.dropped_records,
        s.report.peak_force,
        s.report.verdict
    );
    if s.end.is_fault() {
        std::process::exit(2);
    }
    Ok(())
}
