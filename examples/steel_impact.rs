//! The main job: a contact transition under the paper's three feedback configurations
//! (Figs. 4, 5, 7), with the metrics side by side with the paper's claims, each run recorded to
//! an MCAP file (open it in Foxglove with docs/foxglove-layout.json).
//!
//! ```sh
//! cargo run --release --example steel_impact
//! cargo run --release --example steel_impact -- --environment sponge --feedback all --duration 1.0 --out runs
//! ```
use contact_core::controller::{Feedback, Mode};
use contact_core::metrics::Report;
use contact_core::scenario::{paper, Surface};
use std::path::PathBuf;
use std::process::ExitCode;

struct Options {
    surface: Surface,
    feedback: Vec<Feedback>,
    duration: f64,
    out: Option<PathBuf>,
}

const USAGE: &str = "usage: steel_impact [--environment sponge|cardboard|steel] \
[--feedback integral|velocity|accel_velocity|all] [--duration SECONDS] [--out DIR | --no-record]";

fn parse() -> Result<Options, String> {
    let mut o = Options {
        surface: Surface::Steel,
        feedback: Feedback::ALL.to_vec(),
        duration: 1.0,
        out: Some("runs".into()),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value\n{USAGE}"));
        match a.as_str() {
            "--environment" => {
                let v = value()?;
                o.surface =
                    Surface::from_name(&v).ok_or(format!("unknown environment `{v}`\n{USAGE}"))?;
            }
            "--feedback" => {
                let v = value()?;
                o.feedback = match v.as_str() {
                    "all" => Feedback::ALL.to_vec(),
                    name => vec![Feedback::from_name(name)
                        .ok_or(format!("unknown feedback `{v}`\n{USAGE}"))?],
                };
            }
            "--duration" => {
                let v = value()?;
                o.duration = v
                    .parse()
                    .ok()
                    .filter(|d: &f64| d.is_finite() && *d > 0.0)
                    .ok_or(format!("bad duration `{v}`"))?;
            }
            "--out" => o.out = Some(value()?.into()),
            "--no-record" => o.out = None,
            "-h" | "--help" => return Err(USAGE.to_string()),
            _ => return Err(format!("unknown option `{a}`\n{USAGE}")),
        }
    }
    Ok(o)
}

/// What the paper reports for each run (Sec. IV, Figs. 4, 5, 7).
fn claim(surface: Surface, feedback: Feedback) -> &'static str {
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

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{:.*}", digits, v * scale))
}

fn row(feedback: Feedback, r: &Report<f64>, post: Option<f64>, last: f64, claim: &str) -> String {
    format!(
        "{:<15} {:>8.2} {:>5} {:>8} {:>7} {:>9} {:>9} {:>8.3}  {:<21} {}",
        feedback.name(),
        r.peak_force,
        r.bounces,
        opt(r.oscillation_hz, 1.0, 1),
        opt(r.damping_ratio, 1.0, 3),
        opt(r.settling_time, 1e3, 0),
        opt(post, 1e3, 0),
        last,
        format!("{:?}", r.verdict),
        claim
    )
}

fn main() -> ExitCode {
    let o = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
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
        "{:<15} {:>8} {:>5} {:>8} {:>7} {:>9} {:>9} {:>8}  {:<21} paper",
        "feedback", "peak N", "bnc", "osc Hz", "zeta", "settle ms", "post ms", "final N", "verdict",
    );
    let mut recorded = Vec::new();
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
        println!(
            "{}",
            row(
                feedback,
                &run.report,
                post,
                last,
                claim(o.surface, feedback)
            )
        );
        if let (Some(p), Some(rec)) = (path, run.summary.recording) {
            recorded.push((p, rec.written, rec.dropped));
        }
    }
    println!("\nsettle: from first contact into +-5 % of f_d for good; post: post-contact mode entered after impact");
    if o.out.is_none() {
        println!("not recording (--no-record)");
    }
    for (p, written, dropped) in recorded {
        println!(
            "recorded {} ({written} messages, {dropped} dropped)",
            p.display()
        );
    }
    ExitCode::SUCCESS
}
