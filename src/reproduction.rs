//! The runs behind docs/reproduction.md: the nine runs of Figs. 4, 5 and 7, the f_d pulse of
//! Figs. 9-10, the variants the report uses to explain its disagreements (a 200 Hz
//! accelerometer corner, the cascade of eq. (9), the analytic laws of eq. (15)), and the
//! closed-loop bandwidths of Figs. 6 and 8. [`blocks`] renders the report's generated tables;
//! `examples/reproduce.rs` writes them (`--write-docs`) and `tests/docs_current.rs` checks them.
use crate::claims;
use contact_core::analysis::{self, Loop};
use contact_core::controller::{Feedback, Laws, Mode, Topology};
use contact_core::metrics::{Report, Verdict};
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::{SimConfig, Simulation};
use std::fmt::Write as _;

/// One run: its metrics, the time from first contact to the post-contact switch, and a trace.
pub struct Run {
    /// The transition metrics.
    pub report: Report<f64>,
    /// Seconds from first contact to the first switch to post-contact.
    pub post_contact_after: Option<f64>,
    /// `t, f_d, f_f, mode code, in_contact` per tick.
    pub trace: Vec<(f64, f64, f64, u8, bool)>,
}

/// Simulates `cfg` (a preset, so valid) and keeps what the report and the figures use.
pub fn simulate(cfg: &SimConfig<f64>) -> Run {
    let mut trace = Vec::with_capacity(usize::try_from(cfg.ticks()).unwrap_or(0));
    let mut post = None;
    let report = match Simulation::new(cfg) {
        Ok(mut sim) => sim.run(|r| {
            trace.push((
                r.t,
                r.force_desired,
                r.measurement.force,
                r.output.mode.code(),
                r.truth.in_contact,
            ));
            if let Some(e) = r.output.event {
                if e.to == Mode::PostContact && post.is_none() {
                    post = Some(r.t);
                }
            }
        }),
        Err(e) => panic!("the report's presets are valid: {e}"),
    };
    let post_contact_after = post.zip(report.first_contact).map(|(p, c)| p - c);
    Run {
        report,
        post_contact_after,
        trace,
    }
}

/// The eq. (15) setting that damps the steel contact: parallel topology, `k_f` = 48 (as
/// eq. (24)), `k_v` = G_v(0), `k_a` = 3.96e6 / 219 (the mid-band asymptote of the eq. (24) G_a),
/// i.e. [`Laws::paper_analytic`].
pub fn analytic_config(surface: Surface) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(surface, Feedback::AccelVelocity);
    cfg.controller.laws = Laws::paper_analytic();
    cfg.controller.topology = Topology::Parallel;
    cfg
}

/// Acceleration + velocity feedback with the accelerometer at its 200 Hz datasheet corner.
pub fn acc200_config(surface: Surface) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(surface, Feedback::AccelVelocity);
    cfg.plant.sensors.accelerometer.bandwidth_hz = 200.0;
    cfg
}

/// Acceleration + velocity feedback in the cascade of eq. (9), eq. (24) filters.
pub fn cascade_config(surface: Surface) -> SimConfig<f64> {
    let mut cfg = paper::<f64>(surface, Feedback::AccelVelocity);
    cfg.controller.topology = Topology::Cascade;
    cfg
}

/// A variant's configuration on a surface.
pub type Variant = fn(Surface) -> SimConfig<f64>;

/// The variants, by name, as the report and the figures name them.
pub const VARIANTS: [(&str, Variant); 3] = [
    ("acc200", acc200_config),
    ("cascade", cascade_config),
    ("analytic", analytic_config),
];

/// Peak `|f_f - f_d|` (nominal f_d) while the pulse is on and for 100 ms after, and the peak
/// 100-250 ms after the pulse ends.
pub fn pulse_deviation(cfg: &SimConfig<f64>, run: &Run) -> (f64, f64) {
    let Some(p) = cfg.force.pulse else {
        return (0.0, 0.0);
    };
    let end = p.start + p.duration;
    let (mut dev, mut late) = (0.0f64, 0.0f64);
    for &(t, _, ff, _, _) in &run.trace {
        let e = (ff - cfg.force.f_d).abs();
        if t >= p.start && t < end + 0.1 {
            dev = dev.max(e);
        } else if t >= end + 0.1 && t < end + 0.25 {
            late = late.max(e);
        }
    }
    (dev, late)
}

/// The surfaces and feedbacks of the pulse runs (Figs. 9-10).
pub const PULSE_RUNS: [(Surface, Feedback); 4] = [
    (Surface::Sponge, Feedback::Velocity),
    (Surface::Steel, Feedback::Velocity),
    (Surface::Sponge, Feedback::AccelVelocity),
    (Surface::Steel, Feedback::AccelVelocity),
];

/// Every run of the report.
pub struct Figures {
    /// The nine runs of Figs. 4, 5, 7, feedback-major.
    pub paper: Vec<(Surface, Feedback, Run)>,
    /// The pulse runs of Figs. 9-10 with their configurations, in [`PULSE_RUNS`] order.
    pub pulses: Vec<(Surface, Feedback, SimConfig<f64>, Run)>,
    /// The variants (accel_velocity), in [`VARIANTS`] order, surface-minor.
    pub variants: Vec<(&'static str, Surface, SimConfig<f64>, Run)>,
}

impl Figures {
    /// Runs everything (about 25 simulated seconds).
    pub fn run() -> Self {
        let paper = Feedback::ALL
            .into_iter()
            .flat_map(|f| Surface::ALL.map(|s| (s, f)))
            .map(|(s, f)| (s, f, simulate(&paper(s, f))))
            .collect();
        let pulses = PULSE_RUNS
            .into_iter()
            .map(|(s, f)| {
                let cfg = pulse::<f64>(s, f);
                let run = simulate(&cfg);
                (s, f, cfg, run)
            })
            .collect();
        let variants = VARIANTS
            .into_iter()
            .flat_map(|(name, make)| Surface::ALL.map(|s| (name, s, make(s))))
            .map(|(name, s, cfg)| {
                let run = simulate(&cfg);
                (name, s, cfg, run)
            })
            .collect();
        Figures {
            paper,
            pulses,
            variants,
        }
    }

    /// The nine-run result for `surface` under `feedback`.
    pub fn paper_run(&self, surface: Surface, feedback: Feedback) -> &Run {
        self.paper
            .iter()
            .find(|(s, f, _)| *s == surface && *f == feedback)
            .map(|(_, _, r)| r)
            .unwrap_or_else(|| unreachable!("all nine runs are present"))
    }

    fn pulse_dev(&self, surface: Surface, feedback: Feedback) -> (f64, f64, f64) {
        self.pulses
            .iter()
            .find(|(s, f, _, _)| *s == surface && *f == feedback)
            .map(|(_, _, cfg, run)| {
                let (d, l) = pulse_deviation(cfg, run);
                (d, l, cfg.force.pulse.map_or(1.0, |p| p.amplitude))
            })
            .unwrap_or((0.0, 0.0, 1.0))
    }

    fn variant(&self, name: &str, surface: Surface) -> (&SimConfig<f64>, &Run) {
        self.variants
            .iter()
            .find(|(n, s, _, _)| *n == name && *s == surface)
            .map(|(_, _, c, r)| (c, r))
            .unwrap_or_else(|| unreachable!("every variant runs on every surface"))
    }
}

/// `x` with `digits` decimals, or `-`.
fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or_else(|| "-".into(), |v| format!("{:.*}", digits, v * scale))
}

/// Spectral radius of the discrete post-contact force loop of `cfg`.
pub fn force_loop_radius(cfg: &SimConfig<f64>) -> Option<f64> {
    analysis::closed_loop(cfg, Loop::Force)
        .ok()
        .and_then(|c| c.spectral_radius())
}

fn describe(run: &Run) -> String {
    let r = &run.report;
    let mut s = r.verdict.name().replace('_', " ");
    if let Some(hz) = r.oscillation_hz {
        let _ = write!(s, ", {hz:.1} Hz");
    }
    let plural = if r.bounces == 1 { "" } else { "s" };
    let _ = write!(
        s,
        ", {} bounce{plural}, peak {:.1} N",
        r.bounces, r.peak_force
    );
    if let Some(t) = r.settling_time {
        let _ = write!(s, ", settles in {t:.2} s");
    }
    s
}

fn bandwidth(cfg: &SimConfig<f64>, lp: Loop) -> Option<f64> {
    analysis::closed_loop(cfg, lp)
        .ok()
        .and_then(|c| c.bandwidth_hz())
}

/// The key table: each figure's claim, what the model measures, and the verdict by the rules
/// of [`claims`] (and, for the rows not among the nine runs, the rule in the row).
pub fn key_table(fig: &Figures) -> String {
    use {Feedback::*, Surface::*};
    let mut t =
        String::from("| Fig. | paper's claim | measured here | verdict |\n|---|---|---|---|\n");
    let mut row = |fig_: &str, claim: &str, measured: String, verdict: &str| {
        let _ = writeln!(t, "| {fig_} | {claim} | {measured} | **{verdict}** |");
    };
    let nine = |s: Surface, f: Feedback| {
        let run = fig.paper_run(s, f);
        let agree = claims::agrees(s, f, &run.report, &fig.paper_run(s, Velocity).report);
        (describe(run), claims::word(agree))
    };
    for (label, s, f) in [
        ("4(a)", Sponge, Integral),
        ("4(b)", Cardboard, Integral),
        ("4(c)", Steel, Integral),
        ("5(a)", Sponge, Velocity),
        ("5(b)", Cardboard, Velocity),
        ("5(c)", Steel, Velocity),
        ("7(a)", Sponge, AccelVelocity),
        ("7(b)", Cardboard, AccelVelocity),
        ("7(c)", Steel, AccelVelocity),
    ] {
        let (m, v) = nine(s, f);
        row(
            label,
            &format!("{}: {}", s.name(), claims::claim(s, f)),
            m,
            v,
        );
    }
    let cfg = paper::<f64>(Steel, AccelVelocity);
    let (bv, ba) = (
        bandwidth(&cfg, Loop::Velocity),
        bandwidth(&cfg, Loop::Acceleration),
    );
    row(
        "6",
        "velocity loop 3-dB bandwidth 12.5 Hz",
        format!("{} Hz", opt(bv, 1.0, 2)),
        claims::word(bv.is_some_and(|b| (b / 12.5 - 1.0).abs() < 0.01)),
    );
    let ratio = bv.zip(ba).map(|(v, a)| a / v);
    row(
        "8",
        "acceleration loop bandwidth about 7x the velocity loop's",
        format!("{} Hz = {}x", opt(ba, 1.0, 1), opt(ratio, 1.0, 1)),
        claims::word(ratio.is_some_and(|r| (r / 7.0 - 1.0).abs() < 0.05)),
    );
    let posts: Vec<Option<f64>> = Surface::ALL
        .map(|s| fig.paper_run(s, AccelVelocity).post_contact_after)
        .to_vec();
    row(
        "7, IV-D",
        "post-contact tracking starts about 100 ms after impact (within 150 ms here)",
        Surface::ALL
            .iter()
            .zip(&posts)
            .map(|(s, p)| format!("{} ms ({})", opt(*p, 1e3, 0), s.name()))
            .collect::<Vec<_>>()
            .join(", "),
        claims::word(posts.iter().all(|p| p.is_some_and(|p| p <= 0.15))),
    );
    let pulse_cell = |f: Feedback| {
        [Sponge, Steel]
            .map(|s| {
                let (d, _, a) = fig.pulse_dev(s, f);
                format!("{d:.2} N ({:.0} %, {})", 100.0 * d / a, s.name())
            })
            .join(", ")
    };
    let frac = |s, f| {
        let (d, _, a) = fig.pulse_dev(s, f);
        d / a
    };
    row(
        "9",
        "with velocity feedback only, the f_d pulse passes into f_f (over a quarter of it here)",
        pulse_cell(Velocity),
        claims::word([Sponge, Steel].iter().all(|&s| frac(s, Velocity) > 0.25)),
    );
    row(
        "10",
        "with both feedbacks the pulse is suppressed almost completely (at most half of velocity only's here)",
        pulse_cell(AccelVelocity),
        claims::word(
            [Sponge, Steel]
                .iter()
                .all(|&s| frac(s, AccelVelocity) <= 0.5 * frac(s, Velocity)),
        ),
    );
    let unsettled: Vec<String> = ["acc200", "cascade"]
        .iter()
        .flat_map(|v| Surface::ALL.map(|s| (*v, s)))
        .filter(|(v, s)| fig.variant(v, *s).1.report.verdict != Verdict::Settled)
        .map(|(v, s)| {
            format!(
                "{v} {}: {}",
                s.name(),
                fig.variant(v, s).1.report.verdict.name()
            )
        })
        .collect();
    row(
        "(13)",
        "acceleration feedback damps where velocity feedback cannot, as a general property (also with the 200 Hz accelerometer and the eq. (9) cascade)",
        if unsettled.is_empty() {
            "every variant settles".into()
        } else {
            unsettled.join("; ")
        },
        claims::word(unsettled.is_empty()),
    );
    t
}

/// The nine runs with every metric the report discusses.
pub fn runs_table(fig: &Figures) -> String {
    let mut t = String::from(
        "| surface | feedback | verdict | bounces | peak N | osc Hz | zeta | settles s | post s | final N |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (s, f, run) in &fig.paper {
        let r = &run.report;
        let last = run.trace.last().map_or(0.0, |x| x.2);
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {last:.3} |",
            s.name(),
            f.name(),
            r.verdict.name(),
            r.bounces,
            r.peak_force,
            opt(r.oscillation_hz, 1.0, 1),
            opt(r.damping_ratio, 1.0, 3),
            opt(r.settling_time, 1.0, 3),
            opt(run.post_contact_after, 1.0, 3),
        );
    }
    t
}

/// One variant on each surface, with the discrete force loop's spectral radius.
pub fn variant_table(fig: &Figures, name: &str) -> String {
    let mut t = String::from(
        "| surface | verdict | bounces | peak N | osc Hz | settles s | post s | spectral radius |\n|---|---|---|---|---|---|---|---|\n",
    );
    for s in Surface::ALL {
        let (cfg, run) = fig.variant(name, s);
        let r = &run.report;
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            s.name(),
            r.verdict.name(),
            r.bounces,
            r.peak_force,
            opt(r.oscillation_hz, 1.0, 0),
            opt(r.settling_time, 1.0, 3),
            opt(run.post_contact_after, 1.0, 3),
            opt(force_loop_radius(cfg), 1.0, 3),
        );
    }
    t
}

/// The pulse runs: the deviation while on and after, and the late ringing.
pub fn pulse_table(fig: &Figures) -> String {
    let mut t = String::from(
        "| surface | velocity only (Fig. 9) | acceleration + velocity (Fig. 10) | 100-250 ms after the pulse ends (velocity only vs both) |\n|---|---|---|---|\n",
    );
    for s in [Surface::Sponge, Surface::Steel] {
        let (dv, lv, a) = fig.pulse_dev(s, Feedback::Velocity);
        let (db, lb, _) = fig.pulse_dev(s, Feedback::AccelVelocity);
        let _ = writeln!(
            t,
            "| {} | {dv:.2} N ({:.0} %) | {db:.2} N ({:.0} %) | {lv:.2} N vs {lb:.2} N |",
            s.name(),
            100.0 * dv / a,
            100.0 * db / a,
        );
    }
    t
}

/// The closed-loop 3-dB bandwidths (Figs. 6, 8, the velocity loop with the acceleration loop
/// inside it, and the force loops of eq. (16)).
pub fn loops_table() -> String {
    let cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    let acc200 = acc200_config(Surface::Steel);
    let mut t = String::from(
        "| loop | 3-dB bandwidth Hz | DC gain dB | spectral radius |\n|---|---|---|---|\n",
    );
    let mut row = |name: &str, c: &SimConfig<f64>, lp: Loop| {
        if let Ok(cl) = analysis::closed_loop(c, lp) {
            let _ = writeln!(
                t,
                "| {name} | {} | {:.2} | {} |",
                opt(cl.bandwidth_hz(), 1.0, 2),
                20.0 * cl.dc_gain().log10(),
                opt(cl.spectral_radius(), 1.0, 4),
            );
        }
    };
    row("velocity (Fig. 6)", &cfg, Loop::Velocity);
    row("acceleration (Fig. 8)", &cfg, Loop::Acceleration);
    row(
        "acceleration, 200 Hz accelerometer",
        &acc200,
        Loop::Acceleration,
    );
    row(
        "velocity with the acceleration loop inside",
        &cfg,
        Loop::VelocityWithAcceleration,
    );
    for s in Surface::ALL {
        for f in Feedback::ALL {
            row(
                &format!("force, {}, {}", s.name(), f.name()),
                &paper(s, f),
                Loop::Force,
            );
        }
    }
    t
}

/// Every generated block of docs/reproduction.md except the stability map's.
pub fn blocks(fig: &Figures) -> Vec<(&'static str, String)> {
    vec![
        ("key", key_table(fig)),
        ("runs", runs_table(fig)),
        ("loops", loops_table()),
        ("acc200", variant_table(fig, "acc200")),
        ("cascade", variant_table(fig, "cascade")),
        ("analytic", variant_table(fig, "analytic")),
        ("pulse", pulse_table(fig)),
    ]
}
