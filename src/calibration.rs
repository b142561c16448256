//! The calibration fit of `docs/calibration.md`: the numbers in `contact_core::calibration`
//! that the paper does not give, fitted to the figures it does give. `cargo run --release
//! --example calibrate` runs it and compares with the committed presets;
//! `tests/calibration.rs` checks that the presets are its output.
//!
//! Fitted here: the velocity-loop gain (Fig. 6: 12.5 Hz), the acceleration-loop gain (Figs. 6,
//! 8: seven times that) and each surface's natural frequency (Fig. 4: 14.9, 73, 100 Hz under the
//! integral law). Chosen, not fitted (argued in the doc): the inertia, the force-loop gain, the
//! damping ratios and the accelerometer corner.

use contact_core::analysis::{bandwidth_hz, Loop};
use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_core::sim::{SimConfig, Simulation};

/// The paper's velocity-loop 3-dB bandwidth, Hz (Fig. 6).
pub const VELOCITY_BANDWIDTH_HZ: f64 = 12.5;
/// The paper's ratio of acceleration-loop to velocity-loop bandwidth (Figs. 6, 8).
pub const BANDWIDTH_RATIO: f64 = 7.0;
/// The paper's integral-only oscillation frequencies, Hz (Fig. 4): sponge, cardboard, steel.
pub const INTEGRAL_OSCILLATION_HZ: [f64; 3] = [14.9, 73.0, 100.0];

/// What the fit found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// `k_amp k_t / J`, 1/s (the velocity-loop gain).
    pub velocity_loop_gain: f64,
    /// `k_amp k_acc / J`.
    pub acceleration_loop_gain: f64,
    /// The resulting bandwidths (velocity, acceleration), Hz.
    pub bandwidths_hz: (f64, f64),
    /// Natural frequency of each surface (sponge, cardboard, steel), Hz.
    pub surface_hz: [f64; 3],
    /// The integral-only oscillation each gives, Hz.
    pub integral_oscillation_hz: [f64; 3],
}

/// A paper configuration with the given loop gains and surface frequency (others as committed).
pub fn configuration(
    surface: Surface,
    feedback: Feedback,
    k_v: f64,
    k_a: f64,
    surface_hz: f64,
) -> SimConfig<f64> {
    let mut c = scenario::paper::<f64>(surface, feedback);
    let (j, k_amp) = (scenario::INERTIA, scenario::AMPLIFIER_GAIN);
    c.plant.sensors.tachometer.gain = k_v * j / k_amp;
    c.plant.sensors.accelerometer.gain = k_a * j / k_amp;
    let zeta = damping_ratio(surface);
    let (k_e, b_e) = scenario::kelvin_voigt_constants(surface_hz, zeta);
    c.plant.environment = contact_core::plant::Environment::kelvin_voigt(k_e, b_e);
    c
}

fn damping_ratio(surface: Surface) -> f64 {
    match surface {
        Surface::Sponge => scenario::SPONGE.1,
        Surface::Cardboard => scenario::CARDBOARD.1,
        Surface::Steel => scenario::STEEL.1,
    }
}

/// Bisection on a monotone `f(x) = target` over `[lo, hi]` (log-spaced).
fn solve(mut lo: f64, mut hi: f64, target: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..60 {
        let mid = (lo * hi).sqrt();
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * hi).sqrt()
}

fn bandwidth(c: &SimConfig<f64>, l: Loop) -> f64 {
    bandwidth_hz(c, l).ok().flatten().unwrap_or(0.0)
}

/// The oscillation frequency the metrics report for the integral law on a surface.
pub fn integral_oscillation_hz(
    surface: Surface,
    k_v: f64,
    k_a: f64,
    surface_hz: f64,
) -> Option<f64> {
    let c = configuration(surface, Feedback::Integral, k_v, k_a, surface_hz);
    Simulation::new(&c).ok()?.run(|_| {}).oscillation_hz
}

/// Run the whole fit (a few seconds in release).
pub fn fit() -> Fit {
    let base = |k_v, k_a| {
        configuration(
            Surface::Steel,
            Feedback::Velocity,
            k_v,
            k_a,
            scenario::STEEL.0,
        )
    };
    // The velocity loop does not involve the accelerometer, the acceleration loop not the
    // tachometer, so the two gains are fitted one after the other.
    let k_v = solve(0.01, 100.0, VELOCITY_BANDWIDTH_HZ, |k| {
        bandwidth(&base(k, 0.033), Loop::Velocity)
    });
    let target_a = BANDWIDTH_RATIO * bandwidth(&base(k_v, 0.033), Loop::Velocity);
    let k_a = solve(1e-4, 1.0, target_a, |k| {
        bandwidth(&base(k_v, k), Loop::Acceleration)
    });
    let c = base(k_v, k_a);
    let bandwidths_hz = (
        bandwidth(&c, Loop::Velocity),
        bandwidth(&c, Loop::Acceleration),
    );
    // Each surface: the natural frequency on a 0.5 Hz grid whose integral-law oscillation is
    // nearest the paper's (the metric is not monotone once the contact bounces).
    let mut surface_hz = [0.0; 3];
    let mut integral = [0.0; 3];
    for (i, s) in Surface::ALL.into_iter().enumerate() {
        let target = INTEGRAL_OSCILLATION_HZ[i];
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let mut f = (1.2 * target).round() / 2.0;
        while f <= 1.4 * target {
            if let Some(osc) = integral_oscillation_hz(s, k_v, k_a, f) {
                let err = (osc - target).abs();
                if err < best.0 {
                    best = (err, f, osc);
                }
            }
            f += 0.5;
        }
        surface_hz[i] = best.1;
        integral[i] = best.2;
    }
    Fit {
        velocity_loop_gain: k_v,
        acceleration_loop_gain: k_a,
        bandwidths_hz,
        surface_hz,
        integral_oscillation_hz: integral,
    }
}

/// The "Fitted" table of docs/calibration.md, from a [`Fit`].
pub fn fitted_table(f: &Fit) -> String {
    use std::fmt::Write as _;
    let mut t = String::from("| what | fitted to | result |\n|---|---|---|\n");
    let _ = writeln!(
        t,
        "| link length l | 0.195 m/s = 36 deg/s (Sec. IV-A) | l = 0.195 / (36 pi/180) = {:.4} m |",
        scenario::LINK_LENGTH
    );
    let _ = writeln!(
        t,
        "| velocity-loop gain `k_amp k_t / J` | 3-dB bandwidth {VELOCITY_BANDWIDTH_HZ} Hz of the discrete velocity loop (Fig. 6) | {:.4} s^-1; bandwidth {:.2} Hz |",
        f.velocity_loop_gain, f.bandwidths_hz.0
    );
    let _ = writeln!(
        t,
        "| acceleration-loop gain `k_amp k_acc / J` | {BANDWIDTH_RATIO} x the velocity loop (Figs. 6, 8): {:.1} Hz | {:.5} (dimensionless); bandwidth {:.2} Hz |",
        VELOCITY_BANDWIDTH_HZ * BANDWIDTH_RATIO,
        f.acceleration_loop_gain,
        f.bandwidths_hz.1
    );
    let zetas = [scenario::SPONGE.1, scenario::CARDBOARD.1, scenario::STEEL.1];
    for (i, (s, fig)) in Surface::ALL
        .into_iter()
        .zip(["4(a)", "4(b)", "4(c)"])
        .enumerate()
    {
        let (k_e, _) = scenario::kelvin_voigt_constants(f.surface_hz[i], zetas[i]);
        let _ = writeln!(
            t,
            "| {} natural frequency | integral-law oscillation {} Hz (Fig. {fig}) | {:.1} Hz -> k_e = {:.0} N/m; the integral law then oscillates at {:.1} Hz |",
            s.name(),
            INTEGRAL_OSCILLATION_HZ[i],
            f.surface_hz[i],
            k_e,
            f.integral_oscillation_hz[i]
        );
    }
    t
}

/// The stability bounds on k_f of the post-contact loop for every surface and feedback, as a
/// text table: continuous (eq. (24) laws with the accelerometer band, Routh on the exact loop
/// polynomial), the eq. (19)/(23) closed forms for the eq. (15) laws with the eq. (24) mid-band
/// gains, and discrete (the 1 kHz loop's spectral radius).
pub fn bounds_table() -> String {
    use contact_core::analysis::{continuous_bound_kf, discrete_bound_kf, routh_bound_kf};
    use std::fmt::Write as _;
    let mut t = format!(
        "stability bound on k_f of the post-contact loop (the paper's k_f = 48):\n{:<9} {:<15} {:>14} {:>16} {:>12}\n",
        "surface", "feedback", "continuous", "eq.(19)/(23)*", "discrete"
    );
    let show = |b: Option<f64>| b.map_or("none".to_string(), |x| format!("{x:.1}"));
    for s in Surface::ALL {
        for fb in Feedback::ALL {
            let c = scenario::paper::<f64>(s, fb);
            let env = c.plant.environment;
            let cont = continuous_bound_kf(&c, &env, true).ok().flatten();
            let mut analytic = c;
            analytic.controller.laws = contact_core::controller::Laws::paper_analytic();
            let routh = routh_bound_kf(&analytic, &env).ok().flatten();
            let disc = discrete_bound_kf(&c, &env).ok().flatten();
            let _ = writeln!(
                t,
                "{:<9} {:<15} {:>14} {:>16} {:>12}",
                s.name(),
                fb.name(),
                show(cont),
                show(routh),
                show(disc)
            );
        }
    }
    t.push_str(
        "* closed form for the eq. (15) laws with the eq. (24) mid-band gains (Laws::paper_analytic)\n",
    );
    t
}

/// The generated blocks of docs/calibration.md.
pub fn blocks(f: &Fit) -> Vec<(&'static str, String)> {
    vec![
        ("fitted", fitted_table(f)),
        ("bounds", format!("```\n{}```\n", bounds_table())),
    ]
}
