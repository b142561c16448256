//! Beyond the paper: where does "robust without retuning" hold? The three
//! feedback configurations with the eq. (24) filters and the calibrated rig unchanged, over a
//! log grid of environment stiffness `k_e` (1e3-1e7 N/m) and damping ratio
//! `zeta = B_e / (2 sqrt(k_e m))` (m = J / l^2, the tip mass), each judged by a 1 s simulated
//! impact at 0.195 m/s (metrics verdict, bounces) and, as a linear cross-check, by the spectral
//! radius of the discrete post-contact force loop (`analysis::Loop::Force`).
//!
//! The plant's RK4 sub-steps are raised per grid point for accuracy (`w_n h <= 0.1`, 20 per
//! millisecond up to 2.4e4 N/m, 320 at 1e7 N/m) and further if the plant rejects them as
//! unstable; the number used is in the output.
//!
//! `cargo run --release --example stability_map -- --out target/figdata [--nk 17] [--nz 9]`
//! writes `stability_map.csv` and prints a table (one row per damping ratio, one column per
//! stiffness) for each configuration.

use clap::Parser;
use contact_core::analysis::{self, Loop};
use contact_core::controller::Feedback;
use contact_core::error::Error;
use contact_core::metrics::{Report, Verdict};
use contact_core::plant::Environment;
use contact_core::scenario::{paper, tip_mass, Surface};
use contact_core::sim::{SimConfig, Simulation};
use std::fmt::Write as _;
use std::path::PathBuf;

/// One grid point's outcome.
struct Cell {
    feedback: Feedback,
    k_e: f64,
    zeta: f64,
    b_e: f64,
    substeps: u32,
    report: Report<f64>,
    spectral_radius: Option<f64>,
}

/// RK4 sub-steps per tick for a contact of natural frequency `w_n` (rad/s): the default 20,
/// doubled until `w_n h <= 0.1`. Stability alone (the plant's own check) allows 20 up to 1e7 N/m,
/// but the impact peak there is then off by up to 4x; at `w_n h <= 0.1` doubling again moves the
/// peak force by under 2 % (tests/stability_map.rs).
fn substeps_for(w_n: f64, dt: f64) -> u32 {
    let mut n = 20u32;
    while w_n * dt / f64::from(n) > 0.1 {
        n *= 2;
    }
    n
}

/// The paper's configuration with the environment replaced, sub-steps raised as needed.
fn configure(feedback: Feedback, k_e: f64, zeta: f64) -> Result<(SimConfig<f64>, f64), Error> {
    let b_e = 2.0 * zeta * (k_e * tip_mass()).sqrt();
    let mut cfg = paper::<f64>(Surface::Steel, feedback);
    cfg.plant.environment = Environment::kelvin_voigt(k_e, b_e);
    cfg.plant.substeps = substeps_for((k_e / tip_mass()).sqrt(), cfg.dt);
    loop {
        match Simulation::new(&cfg) {
            Err(Error::OutOfRange { param: "substeps" }) if cfg.plant.substeps < 5000 => {
                cfg.plant.substeps *= 2;
            }
            Err(e) => return Err(e),
            Ok(_) => return Ok((cfg, b_e)),
        }
    }
}

fn evaluate(feedback: Feedback, k_e: f64, zeta: f64) -> Cell {
    let (cfg, b_e) = configure(feedback, k_e, zeta).expect("a valid grid point");
    let report = Simulation::new(&cfg).expect("accepted above").run(|_| {});
    let spectral_radius = analysis::closed_loop(&cfg, Loop::Force)
        .ok()
        .and_then(|c| c.spectral_radius());
    Cell {
        feedback,
        k_e,
        zeta,
        b_e,
        substeps: cfg.plant.substeps,
        report,
        spectral_radius,
    }
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n.max(2) - 1) as f64))
        .collect()
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// The stability map: the three feedback configurations over a log grid of contact stiffness
/// and damping ratio, by simulation and by the discrete closed loop's spectral radius.
#[derive(Parser, Debug)]
#[command(name = "stability_map", version)]
struct Args {
    /// Directory for the CSV data (created if missing).
    #[arg(long, default_value = "target/figdata")]
    out: PathBuf,
    /// Stiffness points, log-spaced over 1e3-1e7 N/m.
    #[arg(long, default_value_t = 17, value_parser = clap::value_parser!(u16).range(2..=1000))]
    nk: u16,
    /// Damping-ratio points, log-spaced over 0.01-0.5.
    #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u16).range(2..=1000))]
    nz: u16,
}

fn main() {
    let Args { out, nk, nz } = Args::parse();
    std::fs::create_dir_all(&out).expect("creating the output directory");
    let ks = log_grid(1e3, 1e7, usize::from(nk));
    let zs = log_grid(0.01, 0.5, usize::from(nz));
    let points: Vec<(Feedback, f64, f64)> = Feedback::ALL
        .into_iter()
        .flat_map(|f| {
            let ks = &ks;
            zs.iter()
                .flat_map(move |&z| ks.iter().map(move |&k| (f, k, z)))
        })
        .collect();

    // Plain scoped threads, interleaved so the stiff (slow) points spread over the workers.
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let mut cells: Vec<(usize, Cell)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let points = &points;
                s.spawn(move || {
                    (w..points.len())
                        .step_by(workers)
                        .map(|i| {
                            let (f, k, z) = points[i];
                            (i, evaluate(f, k, z))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a worker"))
            .collect()
    });
    cells.sort_by_key(|(i, _)| *i);

    let mut csv = String::from(
        "feedback,k_e,zeta,b_e,natural_hz,substeps,verdict,bounces,peak_force,oscillation_hz,damping_ratio,settling_time,spectral_radius\n",
    );
    for (_, c) in &cells {
        let r = &c.report;
        let natural = (c.k_e / tip_mass()).sqrt() / core::f64::consts::TAU;
        let _ = writeln!(
            csv,
            "{},{:.6e},{:.6},{:.6e},{natural:.3},{},{},{},{:.6},{},{},{},{}",
            c.feedback.name(),
            c.k_e,
            c.zeta,
            c.b_e,
            c.substeps,
            short_verdict(r.verdict),
            r.bounces,
            r.peak_force.min(1e9),
            opt(r.oscillation_hz),
            opt(r.damping_ratio),
            opt(r.settling_time),
            opt(c.spectral_radius),
        );
    }
    let path = out.join("stability_map.csv");
    std::fs::write(&path, csv).expect("writing stability_map.csv");

    // Table: S settled, O sustained, D diverging; then bounces; '*' linear loop unstable.
    for feedback in Feedback::ALL {
        println!(
            "\n{} (rows zeta, columns k_e N/m; verdict/bounces, * rho >= 1)",
            feedback.name()
        );
        print!("{:>7}", "zeta");
        for k in &ks {
            print!(" {k:>7.1e}");
        }
        println!();
        for &z in &zs {
            print!("{z:>7.3}");
            for &k in &ks {
                let c = &cells
                    .iter()
                    .find(|(_, c)| c.feedback == feedback && c.k_e == k && c.zeta == z)
                    .expect("every point")
                    .1;
                let v = match c.report.verdict {
                    Verdict::Settled => 'S',
                    Verdict::SustainedOscillation => 'O',
                    Verdict::Diverging => 'D',
                    Verdict::NoContact => '-',
                };
                let star = if c.spectral_radius.is_none_or(|r| r >= 1.0) {
                    "*"
                } else {
                    ""
                };
                print!(" {:>7}", format!("{v}{}{star}", c.report.bounces));
            }
            println!();
        }
    }
    let max_sub = cells.iter().map(|(_, c)| c.substeps).max().unwrap_or(0);
    println!("\nsub-steps: 20 (default) up to {max_sub} per 1 ms tick at the stiffest points");
    println!("wrote {}", path.display());
}

/// The verdict's name as the figure script reads it ("sustained" for short).
fn short_verdict(v: Verdict) -> &'static str {
    match v {
        Verdict::SustainedOscillation => "sustained",
        other => other.name(),
    }
}
