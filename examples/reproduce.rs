//! The data behind `docs/reproduction.md` and `docs/figures/`: the nine runs of Figs. 4, 5 and
//! 7, the closed-loop frequency responses of Figs. 6 and 8, the f_d pulse of Figs. 9-10, and the
//! variants the report uses to explain its disagreements (a 200 Hz accelerometer corner, the
//! cascade of eq. (9), the analytic laws of eq. (15)). Writes CSV files that
//! `scripts/make_figures.py` plots, and prints the metric table.
//!
//! `cargo run --release --example reproduce -- --out target/figdata`
//! (`--search` also prints a small sweep of eq. (15) gains on the steel contact.)

use clap::Parser;
use contact_core::analysis::{self, Loop};
use contact_core::controller::{Feedback, Laws, Topology};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_rs::docblock;
use contact_rs::reproduction::{self, force_loop_radius, pulse_deviation, simulate, Figures, Run};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

fn opt(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| format!("{v:.6}"))
}

/// Writes one data file; a file that cannot be written ends the program with one line (exit 1),
/// as the other programs do, instead of a panic.
fn write(path: &Path, text: &str) {
    if let Err(e) = fs::write(path, text) {
        fail(&format!("cannot write {}: {e}", path.display()));
    }
}

fn fail(message: &str) -> ! {
    eprintln!("reproduce: {message}");
    std::process::exit(1);
}

fn write_trace(dir: &Path, name: &str, run: &Run) {
    let mut s = String::from("t,f_d,f_f,error,mode,in_contact\n");
    for &(t, fd, ff, mode, c) in &run.trace {
        let _ = writeln!(
            s,
            "{t:.4},{fd:.6},{ff:.6},{:.6},{mode},{}",
            fd - ff,
            c as u8
        );
    }
    write(&dir.join(format!("trace_{name}.csv")), &s);
}

const SUMMARY_HEADER: &str = "case,surface,feedback,peak_force,first_contact,bounces,time_out_of_contact,oscillation_hz,damping_ratio,settling_time,overshoot,steady_state_error,rms_error,verdict,post_contact_after\n";

fn summary_row(s: &mut String, case: &str, surface: Surface, feedback: Feedback, run: &Run) {
    let r = &run.report;
    let _ = writeln!(
        s,
        "{case},{},{},{:.6},{},{},{:.6},{},{},{},{:.6},{},{},{},{}",
        surface.name(),
        feedback.name(),
        r.peak_force.min(1e9),
        opt(r.first_contact),
        r.bounces,
        r.time_out_of_contact,
        opt(r.oscillation_hz),
        opt(r.damping_ratio),
        opt(r.settling_time),
        r.overshoot.min(1e9),
        opt(r.steady_state_error),
        opt(r.rms_error),
        r.verdict.name(),
        opt(run.post_contact_after),
    );
    let f = |x: Option<f64>, d: usize| x.map_or_else(|| "-".into(), |v| format!("{v:.d$}"));
    println!(
        "{case:<10} {:<9} {:<14} peak {:>8.2} N  bounces {:>2}  osc {:>6} Hz  zeta {:>7}  settle {:>6} s  post {:>6} s  {}",
        surface.name(),
        feedback.name(),
        r.peak_force.min(1e9),
        r.bounces,
        f(r.oscillation_hz, 1),
        f(r.damping_ratio, 3),
        f(r.settling_time, 3),
        f(run.post_contact_after, 3),
        r.verdict.name(),
    );
}

/// Log grid of `n` points from `lo` to `hi`.
fn log_grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
}

fn bode(dir: &Path, cfg: &SimConfig<f64>, loops: &[(Loop, &str)], bw: &mut String) {
    for &(lp, name) in loops {
        let cl = analysis::closed_loop(cfg, lp).expect("a valid loop");
        let dc = cl.dc_gain();
        let mut s = String::from("f_hz,mag_db,phase_deg\n");
        let mut unwrap = 0.0f64;
        let mut prev: Option<f64> = None;
        for f in log_grid(0.1, 499.0, 600) {
            let h = cl.response(f);
            let mut ph = h.im.atan2(h.re).to_degrees();
            if let Some(p) = prev {
                while ph + unwrap - p > 180.0 {
                    unwrap -= 360.0;
                }
                while ph + unwrap - p < -180.0 {
                    unwrap += 360.0;
                }
            }
            ph += unwrap;
            prev = Some(ph);
            let _ = writeln!(s, "{f:.6},{:.6},{ph:.6}", 20.0 * h.re.hypot(h.im).log10());
        }
        write(&dir.join(format!("bode_{name}.csv")), &s);
        let b = cl.bandwidth_hz();
        let _ = writeln!(
            bw,
            "{name},{},{:.6},{}",
            opt(b),
            20.0 * dc.log10(),
            opt(cl.spectral_radius())
        );
        println!(
            "loop {name:<28} 3-dB bandwidth {:>8} Hz  DC gain {:>7.2} dB  spectral radius {}",
            b.map_or_else(|| "-".into(), |v| format!("{v:.2}")),
            20.0 * dc.log10(),
            opt(cl.spectral_radius()),
        );
    }
}

/// A small sweep of eq. (15) gains on the steel contact, both topologies.
fn search() {
    println!(
        "\neq. (15) laws on steel (accel_velocity): scale of (k_v, k_a) around paper_analytic"
    );
    let base = (48.0, 4100.0 / 75.0, 3.96e6 / 219.0);
    for topology in [Topology::Parallel, Topology::Cascade] {
        for kv_scale in [0.0, 0.1, 1.0] {
            for ka_scale in [0.0, 0.25, 0.5, 1.0, 2.0] {
                let mut cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
                cfg.controller.topology = topology;
                cfg.controller.laws = Laws::analytic(
                    base.0,
                    contact_core::controller::DEFAULT_K_P,
                    base.1 * kv_scale,
                    base.2 * ka_scale,
                )
                .expect("valid gains");
                let run = simulate(&cfg);
                let r = &run.report;
                let rho = analysis::closed_loop(&cfg, Loop::Force)
                    .ok()
                    .and_then(|c| c.spectral_radius());
                println!(
                    "  {:<8} k_v x{kv_scale:<4} k_a x{ka_scale:<4}: peak {:>7.2} N bounces {:>2} osc {:>6} zeta {:>7} settle {:>6} {:<10} rho {}",
                    topology.name(),
                    r.peak_force.min(1e9),
                    r.bounces,
                    opt(r.oscillation_hz),
                    opt(r.damping_ratio),
                    opt(r.settling_time),
                    r.verdict.name(),
                    opt(rho),
                );
            }
        }
    }
}

/// Runs every figure of the paper (Figs. 4-10) and the variants, writing the CSV data that
/// `scripts/make_figures.py` plots and printing the metric tables of docs/reproduction.md.
#[derive(Parser, Debug)]
#[command(name = "reproduce", version)]
struct Args {
    /// Directory for the CSV data (created if missing).
    #[arg(long, default_value = "target/figdata")]
    out: PathBuf,
    /// Also print a small sweep of eq. (15) gains on the steel contact.
    #[arg(long)]
    search: bool,
    /// Rewrite the generated tables of this document (docs/reproduction.md).
    #[arg(long, value_name = "DOC")]
    write_docs: Option<PathBuf>,
}

fn main() {
    let Args {
        out,
        search: do_search,
        write_docs,
    } = Args::parse();
    if let Err(e) = fs::create_dir_all(&out) {
        fail(&format!("--out: cannot create {}: {e}", out.display()));
    }
    let mut summary = String::from(SUMMARY_HEADER);
    let mut surfaces = String::from("surface,k_e,b_e,zeta,natural_hz\n");
    for surface in Surface::ALL {
        let (f, zeta) = match surface {
            Surface::Sponge => contact_core::scenario::SPONGE,
            Surface::Cardboard => contact_core::scenario::CARDBOARD,
            Surface::Steel => contact_core::scenario::STEEL,
        };
        let (k_e, b_e) = contact_core::scenario::kelvin_voigt_constants(f, zeta);
        let m = contact_core::scenario::tip_mass();
        let _ = writeln!(
            surfaces,
            "{},{k_e:.6},{b_e:.6},{:.6},{:.3}",
            surface.name(),
            b_e / (2.0 * (k_e * m).sqrt()),
            (k_e / m).sqrt() / std::f64::consts::TAU
        );
    }
    write(&out.join("surfaces.csv"), &surfaces);
    let fig = Figures::run();

    // Figs. 4, 5, 7: the nine runs.
    println!("nine runs (eq. (24) laws, parallel, 1 kHz accelerometer corner)");
    for (surface, feedback, run) in &fig.paper {
        let name = format!("paper_{}_{}", surface.name(), feedback.name());
        write_trace(&out, &name, run);
        summary_row(&mut summary, "paper", *surface, *feedback, run);
    }

    // Figs. 9-10: the 50 ms f_d pulse.
    let mut pulses = String::from("surface,feedback,peak_deviation,late_deviation\n");
    if let Some((_, _, cfg, _)) = fig.pulses.first() {
        if let Some(p) = cfg.force.pulse {
            println!(
                "\nf_d pulse of Figs. 9-10 ({:.0} ms, {:+.1} N, at {:.1} s)",
                p.duration * 1e3,
                p.amplitude,
                p.start
            );
        }
    }
    for (surface, feedback, cfg, run) in &fig.pulses {
        let name = format!("pulse_{}_{}", surface.name(), feedback.name());
        write_trace(&out, &name, run);
        summary_row(&mut summary, "pulse", *surface, *feedback, run);
        let (dev, after) = pulse_deviation(cfg, run);
        let _ = writeln!(
            pulses,
            "{},{},{dev:.6},{after:.6}",
            surface.name(),
            feedback.name()
        );
        println!(
            "{:>10} pulse: peak |f_f - f_d| {dev:.3} N while on and 100 ms after ({:.0} % of the pulse); 100-250 ms after it ends {after:.3} N",
            "",
            100.0 * dev / cfg.force.pulse.map_or(1.0, |p| p.amplitude),
        );
    }
    write(&out.join("pulse.csv"), &pulses);

    // Variants: the accelerometer at its 200 Hz datasheet corner; the cascade of eq. (9);
    // the analytic laws of eq. (15).
    println!("\nvariants (accel_velocity)");
    for (case, surface, cfg, run) in &fig.variants {
        let name = format!("{case}_{}_accel_velocity", surface.name());
        write_trace(&out, &name, run);
        summary_row(&mut summary, case, *surface, Feedback::AccelVelocity, run);
        println!(
            "{:>10} discrete force-loop spectral radius {}",
            "",
            opt(force_loop_radius(cfg))
        );
    }
    write(&out.join("summary.csv"), &summary);

    // Figs. 6 and 8: the free-link joint loops (analysis module documentation).
    println!("\nclosed-loop frequency responses (free link)");
    let mut bw = String::from("loop,bandwidth_hz,dc_gain_db,spectral_radius\n");
    let cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    bode(
        &out,
        &cfg,
        &[
            (Loop::Velocity, "velocity"),
            (Loop::Acceleration, "acceleration"),
            (Loop::VelocityWithAcceleration, "velocity_with_acceleration"),
        ],
        &mut bw,
    );
    let mut acc200 = cfg;
    acc200.plant.sensors.accelerometer.bandwidth_hz = 200.0;
    bode(
        &out,
        &acc200,
        &[(Loop::Acceleration, "acceleration_acc200")],
        &mut bw,
    );
    // The force loop of eq. (16) on each surface, per feedback.
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let c = paper::<f64>(surface, feedback);
            let name = format!("force_{}_{}", surface.name(), feedback.name());
            bode(&out, &c, &[(Loop::Force, name.as_str())], &mut bw);
        }
    }
    write(&out.join("bandwidths.csv"), &bw);

    if do_search {
        search();
    }
    if let Some(doc) = write_docs {
        match docblock::write_blocks(&doc, &reproduction::blocks(&fig)) {
            Ok(n) => println!("{}: {n} generated block(s) changed", doc.display()),
            Err(e) => {
                eprintln!("{}: {e}", doc.display());
                std::process::exit(1);
            }
        }
    }
    println!("\nwrote {}", out.display());
}
