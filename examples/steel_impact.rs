//! The main job: a contact transition under the paper's three feedback configurations
//! (Figs. 4, 5, 7), with the metrics side by side with the paper's claims, each run recorded to
//! an MCAP file (open it in Foxglove with docs/foxglove-layout.json).
//!
//! ```sh
//! cargo run --release --example steel_impact
//! cargo run --release --example steel_impact -- --environment sponge --feedback all --duration 1.0 --out runs
//! ```
use clap::builder::PossibleValuesParser;
use clap::Parser;
use contact_core::controller::{Feedback, Mode};
use contact_core::metrics::Report;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::Simulation;
use contact_rs::claims::{agrees, claim};
use std::path::PathBuf;
use std::process::ExitCode;

/// A steel (or other) impact under the paper's feedback configurations, each run recorded to MCAP.
#[derive(Parser, Debug)]
#[command(name = "steel_impact", version, allow_negative_numbers = true)]
struct Options {
    /// The environment the link strikes.
    #[arg(long, default_value = "steel", value_parser = PossibleValuesParser::new(Surface::ALL.map(|s| s.name())))]
    environment: String,
    /// The feedback configuration, or `all` for the three of Figs. 4, 5 and 7.
    #[arg(long, default_value = "all", value_parser = PossibleValuesParser::new(["all", "integral", "velocity", "accel_velocity"]))]
    feedback: String,
    /// Simulated seconds per run (its whole trace is kept, within the same memory budget as
    /// the Python package's).
    #[arg(long, default_value = "1.0", value_parser = run_seconds)]
    duration: f64,
    /// Directory for the MCAP recordings (created if missing).
    #[arg(long, default_value = "runs", conflicts_with = "no_record")]
    out: PathBuf,
    /// Do not record.
    #[arg(long)]
    no_record: bool,
}

/// `--duration`: at least one tick, and a trace (kept whole) within the memory budget.
fn run_seconds(v: &str) -> Result<f64, String> {
    let bytes_per_tick = std::mem::size_of::<contact_core::sim::TickRecord<f64>>();
    contact_io::cli::kept_run_ticks(v, contact_core::scenario::DT, bytes_per_tick)?;
    Ok(v.trim().parse().unwrap_or(0.0))
}

/// What one invocation runs.
struct Run {
    surface: Surface,
    feedback: Vec<Feedback>,
    duration: f64,
    out: Option<PathBuf>,
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{:.*}", digits, v * scale))
}

fn row(
    feedback: Feedback,
    r: &Report<f64>,
    post: Option<f64>,
    last: f64,
    claim: &str,
    agree: bool,
) -> String {
    format!(
        "{:<15} {:>8.2} {:>5} {:>8} {:>7} {:>9} {:>9} {:>8.3}  {:<21} {:<14} {}",
        feedback.name(),
        r.peak_force,
        r.bounces,
        opt(r.oscillation_hz, 1.0, 1),
        opt(r.damping_ratio, 1.0, 3),
        opt(r.settling_time, 1e3, 0),
        opt(post, 1e3, 0),
        last,
        r.verdict.name(),
        contact_rs::claims::word(agree),
        claim
    )
}

/// What the table's columns mean.
const LEGEND: &str = "\
peak N: largest contact force; bnc: bounces (contact lost after first contact); osc Hz: contact
oscillation from the spacing of force extrema; zeta: its damping ratio by logarithmic decrement
(- where bounces clip the force); settle ms: from first contact until the force stays within
+-5 % of f_d; post ms: from first contact to the switch to post-contact mode; final N: the force
at the end; verdict: judged on the last 0.2 s; agree/disagree: this run against the paper's claim
(frequencies within 10 %, damped = settled without a bounce, substantially reduced = at most half
the bounces of velocity only).";

/// Why a row's zeta is `-`: the ringing it would be measured on was cut by a bounce, or there
/// was no ringing to measure. `None` when every row has one.
fn zeta_note(rows: &[(Feedback, bool)]) -> Option<String> {
    let names = |bounced: bool| {
        rows.iter()
            .filter(|r| r.1 == bounced)
            .map(|r| r.0.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (cut, flat) = (names(true), names(false));
    let mut parts = Vec::new();
    if !cut.is_empty() {
        parts.push(format!(
            "{cut}: the contact was lost during the ringing, and a force clipped at zero gives no \
             decrement"
        ));
    }
    if !flat.is_empty() {
        parts.push(format!("{flat}: too few force extrema to measure"));
    }
    (!parts.is_empty()).then(|| format!("zeta - ({})", parts.join("; ")))
}

/// The velocity-only run on `surface`, which the steel claim of Fig. 7 is measured against.
fn velocity_only(surface: Surface, duration: f64) -> Report<f64> {
    let mut config = paper::<f64>(surface, Feedback::Velocity);
    config.duration = duration;
    match Simulation::new(&config) {
        Ok(mut sim) => sim.run(|_| ()),
        Err(_) => unreachable!("the paper presets are valid"),
    }
}

fn main() -> ExitCode {
    let args = Options::parse();
    let surface = Surface::from_name(&args.environment).unwrap_or(Surface::Steel);
    let feedback = match args.feedback.as_str() {
        "all" => Feedback::ALL.to_vec(),
        name => Feedback::from_name(name).into_iter().collect(),
    };
    let o = Run {
        surface,
        feedback,
        duration: args.duration,
        out: (!args.no_record).then_some(args.out),
    };
    if let Some(dir) = &o.out {
        if let Err(e) = std::fs::create_dir_all(dir) {
            eprintln!("cannot create {}: {e}", dir.display());
            return ExitCode::FAILURE;
        }
    }
    println!(
        "{} contact: f_d = 2.9 N, epsilon = 0.3 N, approach 0.195 m/s, 1 kHz, eq. (24) laws, {} s",
        o.surface.name(),
        o.duration
    );
    println!(
        "{:<15} {:>8} {:>5} {:>8} {:>7} {:>9} {:>9} {:>8}  {:<21} {:<14} paper's claim",
        "feedback",
        "peak N",
        "bnc",
        "osc Hz",
        "zeta",
        "settle ms",
        "post ms",
        "final N",
        "verdict",
        "agree/disagree",
    );
    let mut recorded = Vec::new();
    let mut no_zeta = Vec::new();
    for &feedback in &o.feedback {
        let mut config = paper::<f64>(o.surface, feedback);
        config.duration = o.duration;
        let path = o
            .out
            .as_ref()
            .map(|d| d.join(format!("{}_{}.mcap", o.surface.name(), feedback.name())));
        let run = match contact_io::run_simulation(&config, path.as_deref()) {
            Ok(run) => run,
            Err(e) => {
                eprintln!("{}: {e}", feedback.name());
                return ExitCode::FAILURE;
            }
        };
        let impact = run.report.first_contact.unwrap_or(0.0);
        let post = run
            .events
            .iter()
            .find(|e| e.to == Mode::PostContact)
            .map(|e| e.tick as f64 * config.dt - impact);
        let last = run.trace.last().map_or(0.0, |r| r.measurement.force);
        let reference = if feedback == Feedback::Velocity {
            run.report
        } else {
            velocity_only(o.surface, o.duration)
        };
        let agree = agrees(o.surface, feedback, &run.report, &reference);
        println!(
            "{}",
            row(
                feedback,
                &run.report,
                post,
                last,
                claim(o.surface, feedback),
                agree
            )
        );
        if run.report.damping_ratio.is_none() {
            no_zeta.push((feedback, run.report.bounces > 0));
        }
        if let (Some(p), Some(rec)) = (path, run.summary.recording) {
            // A recording that did not all reach the file fails the program, naming it.
            if let Err(e) = rec.check() {
                eprintln!("{}: {e}", feedback.name());
                return ExitCode::FAILURE;
            }
            recorded.push((p, rec.written, rec.bytes, rec.dropped));
        }
    }
    if let Some(note) = zeta_note(&no_zeta) {
        println!("{note}");
    }
    println!("\n{LEGEND}");
    if o.out.is_none() {
        println!("not recording (--no-record)");
    }
    for (p, written, bytes, dropped) in recorded {
        println!(
            "recorded {} ({written} messages, {bytes} bytes, {dropped} dropped)",
            p.display()
        );
    }
    ExitCode::SUCCESS
}
