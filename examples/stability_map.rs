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
use contact_core::controller::Feedback;
use contact_core::scenario::tip_mass;
use contact_rs::docblock;
use contact_rs::stability_map::Map;
use std::fmt::Write as _;
use std::path::PathBuf;

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// The stability map: the three feedback configurations over a log grid of contact stiffness
/// and damping ratio, by simulation and by the discrete closed loop's spectral radius.
#[derive(Parser, Debug)]
#[command(name = "stability_map", version, allow_negative_numbers = true)]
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
    /// Rewrite the map's generated tables in this document (docs/reproduction.md); only with the
    /// default grid, which is the one the document shows.
    #[arg(long, value_name = "DOC")]
    write_docs: Option<PathBuf>,
}

fn main() {
    let Args {
        out,
        nk,
        nz,
        write_docs,
    } = Args::parse();
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("stability_map: --out: cannot create {}: {e}", out.display());
        std::process::exit(1);
    }
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let map = Map::compute(usize::from(nk), usize::from(nz), workers).expect("a valid grid");
    let mut csv = String::from(
        "feedback,k_e,zeta,b_e,natural_hz,substeps,verdict,bounces,peak_force,oscillation_hz,damping_ratio,settling_time,spectral_radius,truth_bounces,truth_time_out_of_contact\n",
    );
    for c in &map.cells {
        let r = &c.report;
        let natural = (c.k_e / tip_mass()).sqrt() / core::f64::consts::TAU;
        let _ = writeln!(
            csv,
            "{},{:.6e},{:.6},{:.6e},{natural:.3},{},{},{},{:.6},{},{},{},{},{},{}",
            c.feedback.name(),
            c.k_e,
            c.zeta,
            c.b_e,
            c.substeps,
            r.verdict.name(),
            r.bounces,
            r.peak_force.min(1e9),
            opt(r.oscillation_hz),
            opt(r.damping_ratio),
            opt(r.settling_time),
            opt(c.spectral_radius),
            r.truth_bounces.map_or_else(String::new, |b| b.to_string()),
            opt(r.truth_time_out_of_contact),
        );
    }
    let path = out.join("stability_map.csv");
    if let Err(e) = std::fs::write(&path, csv) {
        eprintln!("stability_map: cannot write {}: {e}", path.display());
        std::process::exit(1);
    }

    for feedback in Feedback::ALL {
        println!(
            "\n(rows zeta, columns k_e N/m; S/O/D/F/- the verdict without a bounce, b bounced, t bounced between samples only, * rho >= 1)\n{}",
            map.grid_text(feedback)
        );
    }
    print!("{}", map.counts_block());
    if let Some(doc) = write_docs {
        if (nk, nz) != (17, 9) {
            eprintln!("--write-docs needs the default grid (--nk 17 --nz 9)");
            std::process::exit(2);
        }
        match docblock::write_blocks(&doc, &map.blocks()) {
            Ok(n) => println!("{}: {n} generated block(s) changed", doc.display()),
            Err(e) => {
                eprintln!("{}: {e}", doc.display());
                std::process::exit(1);
            }
        }
    }
    let max_sub = map.cells.iter().map(|c| c.substeps).max().unwrap_or(0);
    println!("\nsub-steps: 20 (default) up to {max_sub} per 1 ms tick at the stiffest points");
    println!("wrote {}", path.display());
}
