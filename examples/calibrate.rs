//! Reproduce the calibration fit of docs/calibration.md and compare it with the presets.
//!
//! `cargo run --release --example calibrate`
use clap::Parser;
use contact_core::analysis::{continuous_bound_kf, discrete_bound_kf, routh_bound_kf};
use contact_core::controller::Feedback;
use contact_core::scenario::{self, paper, Surface};
use contact_rs::calibration::{self, fit};

/// Re-runs the calibration fit and prints each value beside its committed preset.
#[derive(Parser, Debug)]
#[command(name = "calibrate", version)]
struct Args {}

fn main() {
    Args::parse();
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
    println!("\nstability bound on k_f of the post-contact loop (the paper's k_f = 48):");
    println!(
        "{:<9} {:<15} {:>14} {:>16} {:>12}",
        "surface", "feedback", "continuous", "eq.(19)/(23)*", "discrete"
    );
    let show = |b: Option<f64>| b.map_or("none".to_string(), |x| format!("{x:.1}"));
    for s in Surface::ALL {
        for fb in Feedback::ALL {
            let c = paper::<f64>(s, fb);
            let env = c.plant.environment;
            let cont = continuous_bound_kf(&c, &env, true).ok().flatten();
            let mut analytic = c;
            analytic.controller.laws = contact_core::controller::Laws::paper_analytic();
            let routh = routh_bound_kf(&analytic, &env).ok().flatten();
            let disc = discrete_bound_kf(&c, &env).ok().flatten();
            println!(
                "{:<9} {:<15} {:>14} {:>16} {:>12}",
                s.name(),
                fb.name(),
                show(cont),
                show(routh),
                show(disc)
            );
        }
    }
    println!("* closed form for the eq. (15) laws with the eq. (24) mid-band gains (Laws::paper_analytic)");
}
