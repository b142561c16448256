//! A rig device on a pseudo-terminal, speaking the contact-io wire protocol
//! (`docs/wire-protocol.md`): prints the terminal's path and the command that drives it, then
//! serves one session.
//!
//! ```text
//! contact-emulator [--surface sponge|cardboard|steel] [--feedback integral|velocity|accel_velocity]
//!                  [--free-running] [--policy enforce|best_effort|off] [--drop-frame N] ...
//! ```

use clap::Parser;
use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_io::cli::{FeedbackArg, PolicyArg, SurfaceArg};
use contact_io::emulator::{Emulator, EmulatorConfig, EmulatorReport, Faults, Pacing, SessionEnd};
use contact_io::realtime::{self, Realtime, RealtimeConfig};
use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

/// Play a contact rig of Xu, Han and Tso (2000) on a pseudo-terminal: prints its path, serves
/// one session of the paper scenario over the wire protocol, then prints a report.
#[derive(Debug, Parser)]
// Negative numbers parse as values, so that `--drop-frame -1` is refused naming the flag.
#[command(name = "contact-emulator", version, allow_negative_numbers = true)]
struct Args {
    /// Contact surface.
    #[arg(long, value_enum, default_value = "steel")]
    surface: SurfaceArg,
    /// Force-law feedback of the scenario.
    #[arg(long, value_enum, default_value = "accel_velocity")]
    feedback: FeedbackArg,
    /// Stream a frame every period of host time (like a real device) instead of lockstep.
    #[arg(long)]
    free_running: bool,
    /// Real-time policy of the device thread (default: best_effort when free-running, else off).
    #[arg(long, value_enum)]
    policy: Option<PolicyArg>,
    /// SCHED_FIFO priority of the device thread.
    #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(u8).range(1..=99))]
    priority: u8,
    /// Do not send this tick's frame.
    #[arg(long, value_name = "N")]
    drop_frame: Option<u64>,
    /// Send this tick's frame with a wrong CRC.
    #[arg(long, value_name = "N")]
    corrupt_crc: Option<u64>,
    /// Send NaN as this tick's force.
    #[arg(long, value_name = "N")]
    nan_force: Option<u64>,
    /// From this tick on send nothing.
    #[arg(long, value_name = "N")]
    go_silent: Option<u64>,
    /// Close the line at this tick.
    #[arg(long, value_name = "N")]
    hang_up: Option<u64>,
    /// Send this tick's frame cut short (its delimiter early, the rest lost).
    #[arg(long, value_name = "N")]
    truncate_frame: Option<u64>,
    /// Send the previous frame again before this tick's (a stale sequence number).
    #[arg(long, value_name = "N")]
    repeat_frame: Option<u64>,
    /// From this tick on number the frames higher (a skipped sequence number).
    #[arg(long, value_name = "N")]
    skip_sequence: Option<u64>,
    /// Ticks each fault lasts from its tick (numbers skipped by --skip-sequence).
    #[arg(long, value_name = "K", default_value_t = 1)]
    fault_span: u64,
    /// Lockstep: a period whose frame the host cannot answer elapses at once with the held
    /// command, instead of the device waiting for the host.
    #[arg(long)]
    elapse_lost_periods: bool,
    /// End the session after this long without a word from the host, ms.
    #[arg(long, value_name = "MS", default_value_t = 60_000)]
    idle_ms: u64,
    /// Keep serving after a STOP command.
    #[arg(long)]
    keep_on_stop: bool,
    /// Free-running: the command answering a frame is applied for its period when it arrives
    /// within this many microseconds of the frame (default 800); a later one is late.
    #[arg(long, value_name = "US")]
    command_window_us: Option<u64>,
    /// Free-running: write the frame-to-command delays to PATH at the end, one `<ns> <count>`
    /// line per bin (the bin's largest value).
    #[arg(long, value_name = "PATH")]
    delay_histogram: Option<std::path::PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("contact-emulator: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    let surface = Surface::from(args.surface);
    let feedback = Feedback::from(args.feedback);
    let mut config = if args.free_running {
        EmulatorConfig::free_running()
    } else {
        EmulatorConfig::lockstep()
    };
    config.idle_timeout = Duration::from_millis(args.idle_ms);
    config.exit_on_stop = !args.keep_on_stop;
    let faults = Faults {
        drop_frame: args.drop_frame,
        corrupt_crc: args.corrupt_crc,
        nan_force: args.nan_force,
        go_silent: args.go_silent,
        hang_up: args.hang_up,
        truncate_frame: args.truncate_frame,
        repeat_frame: args.repeat_frame,
        skip_sequence: args.skip_sequence,
        span: args.fault_span,
    };
    config.elapse_lost_periods = args.elapse_lost_periods;
    if let Some(us) = args.command_window_us {
        config.command_window = Duration::from_micros(us);
    }
    let mode = match args.policy {
        Some(p) => Realtime::from(p),
        None if config.pacing == Pacing::FreeRunning => Realtime::BestEffort,
        None => Realtime::Off,
    };
    // Applied to this thread before the device thread starts: Linux threads inherit the
    // scheduling policy and affinity of the thread that creates them.
    let (status, _restore) = realtime::apply(&RealtimeConfig {
        priority: args.priority,
        ..RealtimeConfig::new(mode)
    })
    .map_err(|e| e.to_string())?;
    let sim = scenario::paper::<f64>(surface, feedback);
    let emulator = Emulator::new(&sim, config.with_faults(faults)).map_err(|e| e.to_string())?;
    let handle = emulator.spawn_pty().map_err(|e| e.to_string())?;
    let pacing = if config.pacing == Pacing::FreeRunning {
        "free-running"
    } else {
        "lockstep"
    };
    // The path alone on the first line, for scripts; then what to do with it.
    println!("{}", handle.path());
    // The suggested command names its recording, so that it does not land as `run.mcap` in
    // whatever directory the second terminal is in.
    eprintln!(
        "contact-emulator: {} {} rig, {pacing}, {status}; waiting {} ms for a host. Run:\n  \
         {} {} {} {}_{}.mcap --serial {}",
        surface.name(),
        feedback.name(),
        args.idle_ms,
        record_run_command(),
        surface.name(),
        feedback.name(),
        surface.name(),
        feedback.name(),
        handle.path()
    );
    std::io::stdout().flush().map_err(|e| e.to_string())?;
    let report = handle.join();
    eprintln!("{}", summary(&report));
    if config.pacing == Pacing::FreeRunning {
        let d = &report.delay;
        let us = |q: f64| d.quantile(q) as f64 / 1e3;
        eprintln!(
            "contact-emulator: {} of {} periods ran without their own command (late), {} commands arrived after their {} us window; frame to command p50/p99/p99.9/max {:.0}/{:.0}/{:.0}/{:.0} us over {} commands",
            report.late_periods,
            report.ticks,
            report.late_commands,
            config.command_window.as_micros(),
            us(0.5),
            us(0.99),
            us(0.999),
            d.max() as f64 / 1e3,
            d.count()
        );
    }
    if let Some(path) = &args.delay_histogram {
        let text: String = report
            .delay
            .bins()
            .map(|(ns, count)| format!("{ns} {count}\n"))
            .collect();
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// How to start `record_run`: the program built beside this one (`target/<profile>/examples`),
/// which runs at once, or else the cargo command that builds it.
fn record_run_command() -> String {
    std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.join("examples").join("record_run")))
        .filter(|path| path.exists())
        .map_or_else(
            || "cargo run -p contact-io --release --example record_run --".to_string(),
            |path| path.display().to_string(),
        )
}

/// Why the session ended, in words.
fn end_text(end: SessionEnd) -> String {
    match end {
        SessionEnd::Stopped => "the host sent STOP".into(),
        SessionEnd::ControllerHungUp => "the host closed the line".into(),
        SessionEnd::Silent => "no word from the host within --idle-ms".into(),
        SessionEnd::InjectedHangUp => "the device hung up (--hang-up)".into(),
        SessionEnd::Io(kind) => format!("I/O error on the line ({kind})"),
    }
}

/// The end-of-session report, two lines in the manner of `record_run`'s.
fn summary(r: &EmulatorReport) -> String {
    let last = match r.last_command {
        None => "none".to_string(),
        Some(c) if c.is_stop() => "STOP".to_string(),
        Some(c) => format!("{:.4}", c.command),
    };
    format!(
        "contact-emulator: {} periods, end: {}\n\
         frames sent {}, commands received {} (last {last}), rejected host frames {}, \
         out-of-sequence commands {}, non-finite commands {}, lost periods {}",
        r.ticks,
        end_text(r.end),
        r.frames_sent,
        r.commands,
        r.wire_errors,
        r.sequence_errors,
        r.bad_commands,
        r.lost_periods,
    )
}
