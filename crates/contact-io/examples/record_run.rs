//! Run a paper scenario through the runner and record it to MCAP; Ctrl-C stops it cleanly.
//!
//! ```text
//! cargo run -p contact-io --release --example record_run -- [steel|cardboard|sponge] \
//!     [integral|velocity|accel_velocity] [out.mcap] [--realtime] [--forever] [--no-miss-limit] \
//!     [--policy enforce|best_effort|off] [--priority N] [--cpu N] [--writer-cpu N] [--spin-us US] \
//!     [--serial PATH] [--live] [--latency-histogram PATH]
//! ```
//! Unpaced by default (as fast as possible, nothing dropped); `--realtime` paces the loop at
//! 1 kHz from the host clock under the real-time policy (default best effort); `--forever`
//! runs until Ctrl-C; `--serial PATH` runs over the serial line to a `contact-emulator`
//! (or a rig) on PATH, paced by the device; `--live` (with `--features live`) streams the run
//! to Foxglove on ws://127.0.0.1:8765.

use clap::error::ErrorKind;
use clap::CommandFactory;
use clap::Parser;
use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_io::cli::{self, FeedbackArg, PolicyArg, SurfaceArg};
use contact_io::realtime::{Realtime, RealtimeConfig};
use contact_io::recorder::{run_metadata, Tap, INDEX_HEAP_BYTES_PER_CHUNK};
use contact_io::serial::SerialRig;
use contact_io::{
    config_json, controller_for, stop_on_ctrl_c, LoopPacing, RecorderOptions, RunSummary, Runner,
    RunnerConfig, SimRig,
};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Run a paper scenario of Xu, Han and Tso (2000) through contact-io's runner and record
/// every tick to MCAP (open it in Foxglove).
#[derive(Debug, Parser)]
// Negative numbers parse as values, so that `--seconds -1` is refused by its value check
// (naming the flag) rather than read as an unknown flag `-1`.
#[command(name = "record_run", version, allow_negative_numbers = true)]
struct Args {
    /// Contact surface.
    #[arg(value_enum, default_value = "steel")]
    surface: SurfaceArg,
    /// Force-law feedback.
    #[arg(value_enum, default_value = "accel_velocity")]
    feedback: FeedbackArg,
    /// The recording to write.
    #[arg(default_value = "run.mcap")]
    out: PathBuf,
    /// Pace the loop at the scenario's rate (1 kHz) from the host clock.
    #[arg(long)]
    realtime: bool,
    /// Run until Ctrl-C (host-paced).
    #[arg(long)]
    forever: bool,
    /// Run for this many seconds instead of the scenario's duration (at least one tick).
    #[arg(long, value_name = "S", value_parser = seconds, conflicts_with = "forever")]
    seconds: Option<u64>,
    /// Keep running through any number of consecutive deadline misses.
    #[arg(long)]
    no_miss_limit: bool,
    /// Real-time policy of the control thread (paced runs; default best_effort).
    #[arg(long, value_enum)]
    policy: Option<PolicyArg>,
    /// SCHED_FIFO priority of the control thread.
    #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(u8).range(1..=99))]
    priority: u8,
    /// Pin the control thread of a paced run to this CPU.
    #[arg(long, value_name = "N", value_parser = cli::cpu)]
    cpu: Option<usize>,
    /// Pin the recorder's writer thread to this CPU (put it beside, not on, the control CPU).
    #[arg(long, value_name = "N", value_parser = cli::cpu)]
    writer_cpu: Option<usize>,
    /// Host pacing: spin this many microseconds before each release (default 250).
    #[arg(long, value_name = "US")]
    spin_us: Option<u64>,
    /// Run over the serial line to a device (e.g. a running `contact-emulator`) on PATH.
    #[arg(long, value_name = "PATH")]
    serial: Option<String>,
    /// Stream the run live to Foxglove over WebSocket on 127.0.0.1 (needs `--features live`).
    #[arg(long)]
    live: bool,
    /// Port of the live view.
    #[arg(long, default_value_t = 8765)]
    live_port: u16,
    /// Write the pacing sleep's wake-up latencies to PATH, one `<ns> <count>` line per bin
    /// (the bin's largest value; host-paced runs), to compare with cyclictest's histogram.
    #[arg(long, value_name = "PATH")]
    latency_histogram: Option<PathBuf>,
}

/// `--seconds`: the ticks of the run, one at least.
fn seconds(text: &str) -> Result<u64, String> {
    cli::run_ticks(text, contact_core::scenario::DT)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let paced = args.realtime || args.forever || args.serial.is_some();
    if args.cpu.is_some() && !paced {
        // The unpaced loop runs under no real-time policy: the pinning would be ignored.
        Args::command()
            .error(
                ErrorKind::ArgumentConflict,
                "--cpu pins the control thread of a paced run: add --realtime, --forever or \
                 --serial",
            )
            .exit();
    }
    match run(&args) {
        Ok(s) if s.end.is_fault() => ExitCode::from(2),
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("record_run: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The live view, when asked for, and the recorder tap that feeds it.
#[cfg(feature = "live")]
type Live = Option<contact_io::live::LiveView>;
#[cfg(not(feature = "live"))]
type Live = ();

#[cfg(feature = "live")]
fn live_view(args: &Args) -> Result<(Live, Option<Tap>), Box<dyn std::error::Error>> {
    if !args.live {
        return Ok((None, None));
    }
    let live = contact_io::live::LiveView::start(args.live_port)?;
    println!(
        "live view on ws://127.0.0.1:{} (Foxglove: Open connection, Foxglove WebSocket)",
        live.port()
    );
    let tap = live.tap();
    Ok((Some(live), Some(tap)))
}

#[cfg(not(feature = "live"))]
fn live_view(args: &Args) -> Result<(Live, Option<Tap>), Box<dyn std::error::Error>> {
    if args.live {
        return Err(
            "--live needs the live feature: cargo run -p contact-io --release \
            --features live --example record_run -- ... --live"
                .into(),
        );
    }
    Ok(((), None))
}

fn run(args: &Args) -> Result<RunSummary, Box<dyn std::error::Error>> {
    let surface = Surface::from(args.surface);
    let feedback = Feedback::from(args.feedback);
    let cfg = paper::<f64>(surface, feedback);
    let mut rc = RunnerConfig::from_sim(&cfg);
    let paced = args.realtime || args.forever || args.serial.is_some();
    if args.realtime || args.forever {
        rc.pacing = LoopPacing::HostClock;
        rc.watchdog = Some(Duration::from_millis(50));
    }
    if args.serial.is_some() {
        rc.pacing = LoopPacing::Backend;
    }
    if let Some(ticks) = args.seconds {
        rc.ticks = Some(ticks);
    }
    if args.forever {
        rc.ticks = None;
    }
    if args.no_miss_limit {
        rc.max_consecutive_misses = 0;
    }
    if let Some(us) = args.spin_us {
        rc.spin = Duration::from_micros(us);
    }
    let mode = match args.policy {
        Some(p) => Realtime::from(p),
        None if paced => Realtime::BestEffort,
        None => Realtime::Off,
    };
    rc.realtime = RealtimeConfig {
        priority: args.priority,
        cpu: args.cpu,
        ..RealtimeConfig::new(mode)
    };
    let scenario = format!("{}/{}", surface.name(), feedback.name());
    // Everything that can refuse to start does so before the recording exists: a failed start
    // leaves the output file as it was.
    let (_live, tap) = live_view(args)?;
    let serial = match &args.serial {
        Some(path) => Some(SerialRig::open(path, 115_200)?),
        None => None,
    };
    let runner = Runner::new(rc)?.with_stop(stop_on_ctrl_c()?);
    let mut controller = controller_for(&cfg)?;
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[("scenario", scenario.clone())]))
        .writer_cpu(args.writer_cpu)
        .tap(tap)
        .create(&args.out)?;
    let s = match serial {
        Some(mut rig) => runner.run(&mut rig, &mut controller, Some(recorder), |_| {})?,
        None => {
            let mut rig = SimRig::new(&cfg)?;
            runner.run_simulated(&mut rig, &mut controller, Some(recorder), |_| {})?
        }
    };
    // A recording that did not all reach the file is the program's failure, whatever the run.
    if let Some(r) = &s.recording {
        r.check()?;
    }
    let via = args.serial.as_deref().unwrap_or("simulated rig");
    println!("{scenario} over {via}: {} ticks, end: {}", s.ticks, s.end);
    println!("{}", s.realtime);
    let us = |ns: u64| ns as f64 / 1e3;
    let j = s.timing.period_jitter;
    let c = s.timing.compute;
    let jitter = if j.count == 0 {
        "no period jitter (unpaced)".to_string()
    } else {
        format!(
            "period jitter p50/p99/max {:.3}/{:.3}/{:.3} us",
            us(j.p50_ns),
            us(j.p99_ns),
            us(j.max_ns)
        )
    };
    println!(
        "deadline misses {} (longest run {}), {jitter}, compute p50/p99/max {:.3}/{:.3}/{:.3} us",
        s.timing.deadline_misses,
        s.timing.max_consecutive_misses,
        us(c.p50_ns),
        us(c.p99_ns),
        us(c.max_ns)
    );
    let w = s.wakeup;
    if w.count > 0 {
        println!(
            "wake-up latency p50/p99/p99.9/max {:.3}/{:.3}/{:.3}/{:.3} us over {} sleeps, {} later than the {:.0} us spin",
            us(w.p50_ns),
            us(w.p99_ns),
            us(w.p999_ns),
            us(w.max_ns),
            w.count,
            w.late,
            us(w.spin_ns)
        );
    }
    if s.timing.period_jitter.count > 0 {
        println!(
            "lost periods {} (releases skipped after a stall), late commands {} (the device applied an older command)",
            s.timing.lost_periods, s.timing.late_commands
        );
    }
    if let Some(path) = &args.latency_histogram {
        let mut text = String::new();
        for (ns, count) in s.wakeup_histogram.bins() {
            text.push_str(&format!("{ns} {count}\n"));
        }
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(t) = s.thread {
        println!(
            "control thread over the run: {} minor and {} major page faults, {} voluntary and {} involuntary context switches",
            t.minor_faults, t.major_faults, t.voluntary_switches, t.involuntary_switches
        );
    }
    if let Some(cpu) = args.writer_cpu {
        println!("recorder writer thread on CPU {cpu}");
    }
    let chunks = s.recording.as_ref().map_or(0, |r| r.chunks);
    println!(
        "recorded {} ({} messages, {} bytes, {} dropped); peak force {:.3}, verdict {}",
        args.out.display(),
        s.recording.as_ref().map_or(0, |r| r.written),
        s.recording.as_ref().map_or(0, |r| r.bytes),
        s.dropped_records,
        s.report.peak_force,
        s.report.verdict.name()
    );
    println!(
        "{chunks} chunks; the writer held {} bytes of summary index until the end ({} per chunk)",
        chunks * INDEX_HEAP_BYTES_PER_CHUNK,
        INDEX_HEAP_BYTES_PER_CHUNK
    );
    Ok(s)
}
