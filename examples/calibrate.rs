//! Reproduce the calibration fit of docs/calibration.md and compare it with the presets.
//!
//! `cargo run --release --example calibrate`
use clap::Parser;
use contact_core::scenario::{self, Surface};
use contact_rs::calibration::{self, fit};
use contact_rs::docblock;

/// Re-runs the calibration fit and prints each value beside its committed preset.
#[derive(Parser, Debug)]
#[command(name = "calibrate", version)]
struct Args {
    /// Rewrite the generated tables of this document (docs/calibration.md).
    #[arg(long, value_name = "DOC")]
    write_docs: Option<std::path::PathBuf>,
}

fn main() {
    let args = Args::parse();
    let f = fit();
    println!("fitted to                          fit        preset");
    println!(
        "velocity-loop gain (12.5 Hz)   {:>14.10} {:>14.10}",
        f.velocity_loop_gain,
        scenario::VELOCITY_LOOP_GAIN
    );
    println!(
        "acceleration-loop gain (7x)    {:>14.10} {:>14.10}",
        f.acceleration_loop_gain,
        scenario::ACCELERATION_LOOP_GAIN
    );
    println!(
        "  bandwidths: velocity {:.2} Hz, acceleration {:.2} Hz, ratio {:.2}",
        f.bandwidths_hz.0,
        f.bandwidths_hz.1,
        f.bandwidths_hz.1 / f.bandwidths_hz.0
    );
    let presets = [scenario::SPONGE.0, scenario::CARDBOARD.0, scenario::STEEL.0];
    for (i, s) in Surface::ALL.into_iter().enumerate() {
        println!(
            "{:<9} natural frequency   {:>8.1} Hz {:>9.1} Hz   (integral-law oscillation {:.1} Hz, paper {:.1} Hz)",
            s.name(),
            f.surface_hz[i],
            presets[i],
            f.integral_oscillation_hz[i],
            calibration::INTEGRAL_OSCILLATION_HZ[i]
        );
    }
    for (i, s) in Surface::ALL.into_iter().enumerate() {
        let (k_e, b_e) = scenario::kelvin_voigt_constants(
            f.surface_hz[i],
            [scenario::SPONGE.1, scenario::CARDBOARD.1, scenario::STEEL.1][i],
        );
        println!(
            "{:<9} k_e = {:>9.1} N/m, B_e = {:>6.3} N s/m",
            s.name(),
            k_e,
            b_e
        );
    }
    println!(
        "rig: J = {} kg m^2, l = {:.4} m, tip mass {:.4} kg, k_amp = {:.5} N m/V, k_t = {:.5} V/(rad/s), k_acc = {:.3e} V/(rad/s^2)",
        scenario::INERTIA,
        scenario::LINK_LENGTH,
        scenario::tip_mass(),
        scenario::AMPLIFIER_GAIN,
        scenario::TACHOMETER_GAIN,
        scenario::ACCELEROMETER_GAIN
    );
    println!("\n{}", calibration::bounds_table());
    if let Some(doc) = args.write_docs {
        match docblock::write_blocks(&doc, &calibration::blocks(&f)) {
            Ok(n) => println!("{}: {n} generated block(s) changed", doc.display()),
            Err(e) => {
                eprintln!("{}: {e}", doc.display());
                std::process::exit(1);
            }
        }
    }
}
