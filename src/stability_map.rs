//! Beyond the paper: where does "robust without retuning" hold? The three feedback
//! configurations with the eq. (24) filters and the calibrated rig unchanged, over a log grid of
//! environment stiffness `k_e` (1e3-1e7 N/m) and damping ratio `zeta = B_e / (2 sqrt(k_e m))`
//! (m = J / l^2, the tip mass), each judged by a 1 s simulated impact at 0.195 m/s (metrics
//! verdict, bounces) and, as a linear cross-check, by the spectral radius of the discrete
//! post-contact force loop (`analysis::Loop::Force`).
//!
//! The map counts points, not bounces: a point is settled without a bounce, not settled
//! without a bounce, or bounced ([`Class`]). A run that bounces is an impact oscillator, whose
//! bounce count and even verdict move with the last bit of `b_e`; whether it bounces at all
//! does not. Bounces are counted two ways ([`Score`]): as the 1 kHz samples see them, and on
//! the plant's own contact state between samples, so that no point is won by a bounce that
//! falls between two samples.
//!
//! The plant's RK4 sub-steps are raised per grid point for accuracy ([`substeps_for`]).
use contact_core::analysis::{self, Loop};
use contact_core::controller::Feedback;
use contact_core::error::Error;
use contact_core::metrics::{Report, Verdict};
use contact_core::plant::Environment;
use contact_core::scenario::{paper, tip_mass, Surface};
use contact_core::sim::{SimConfig, Simulation};
use std::fmt::Write as _;

/// One grid point's outcome.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The feedback configuration.
    pub feedback: Feedback,
    /// Contact stiffness, N/m.
    pub k_e: f64,
    /// Contact damping ratio.
    pub zeta: f64,
    /// Contact damping, N s/m.
    pub b_e: f64,
    /// RK4 sub-steps per tick used.
    pub substeps: u32,
    /// The simulated impact's metrics.
    pub report: Report<f64>,
    /// Spectral radius of the discrete force loop (`None`: not computable).
    pub spectral_radius: Option<f64>,
}

/// Which count of contact losses a map point is judged on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Score {
    /// [`Report::bounces`]: what the 1 kHz samples see.
    Samples,
    /// [`Report::truth_bounces`]: the plant's own crossings out of the surface, located
    /// between the samples too.
    Truth,
}

impl Score {
    /// Both counts, the samples' first.
    pub const ALL: [Score; 2] = [Score::Samples, Score::Truth];

    /// The name the tables use.
    pub fn name(self) -> &'static str {
        match self {
            Score::Samples => "samples",
            Score::Truth => "truth",
        }
    }

    /// The bounces of `report` on this count. A simulated report always carries the truth
    /// count; a report without it is judged on its samples.
    pub fn bounces(self, report: &Report<f64>) -> u32 {
        match self {
            Score::Samples => report.bounces,
            Score::Truth => report.truth_bounces.unwrap_or(report.bounces),
        }
    }
}

/// What a map point is, on one [`Score`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Settled, with no bounce.
    SettledWithoutBounce,
    /// No bounce, but not settled (sustained, diverging, a fault, or no contact).
    NotSettledWithoutBounce,
    /// At least one bounce, whatever the verdict.
    Bounced,
}

impl Cell {
    /// The point's class on `score`.
    pub fn class(&self, score: Score) -> Class {
        if score.bounces(&self.report) > 0 {
            Class::Bounced
        } else if self.report.verdict == Verdict::Settled {
            Class::SettledWithoutBounce
        } else {
            Class::NotSettledWithoutBounce
        }
    }

    /// Whether the discrete post-contact force loop is unstable (or not computable).
    pub fn linear_unstable(&self) -> bool {
        self.spectral_radius.is_none_or(|r| r >= 1.0)
    }

    /// The grid letter: the verdict's ([`letter`]) without a bounce on either count, `b` for
    /// a bounce the samples see, `t` for one only the truth sees (the tip left and returned
    /// between two samples), then `*` where the linear loop is unstable.
    pub fn grid_letter(&self) -> String {
        let c = match (self.class(Score::Samples), self.class(Score::Truth)) {
            (Class::Bounced, _) => 'b',
            (_, Class::Bounced) => 't',
            _ => letter(self.report.verdict),
        };
        let star = if self.linear_unstable() { "*" } else { "" };
        format!("{c}{star}")
    }
}

/// RK4 sub-steps per tick for a contact of natural frequency `w_n` (rad/s): the default 20,
/// doubled until `w_n h <= 0.1`. Stability alone (the plant's own check) allows 20 up to 1e7 N/m,
/// but the impact peak there is then off by up to 4x; at `w_n h <= 0.1` doubling again moves the
/// peak force by under 2 % (tests/stability_map.rs).
pub fn substeps_for(w_n: f64, dt: f64) -> u32 {
    let mut n = 20u32;
    while w_n * dt / f64::from(n) > 0.1 {
        n *= 2;
    }
    n
}

/// The paper's configuration under `feedback` with the environment replaced by `(k_e, zeta)`
/// and the sub-steps raised as needed.
pub fn configure(feedback: Feedback, k_e: f64, zeta: f64) -> Result<SimConfig<f64>, Error> {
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
            Ok(_) => return Ok(cfg),
        }
    }
}

/// Simulates and analyses one grid point.
pub fn evaluate(feedback: Feedback, k_e: f64, zeta: f64) -> Result<Cell, Error> {
    let cfg = configure(feedback, k_e, zeta)?;
    let report = Simulation::new(&cfg)?.run(|_| {});
    let spectral_radius = analysis::closed_loop(&cfg, Loop::Force)
        .ok()
        .and_then(|c| c.spectral_radius());
    Ok(Cell {
        feedback,
        k_e,
        zeta,
        b_e: 2.0 * zeta * (k_e * tip_mass()).sqrt(),
        substeps: cfg.plant.substeps,
        report,
        spectral_radius,
    })
}

/// `n` log-spaced points from `lo` to `hi` (`n >= 2`).
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n.max(2) - 1) as f64))
        .collect()
}

/// The map: `nk` stiffness x `nz` damping points per configuration.
pub struct Map {
    /// Stiffness values, N/m.
    pub k_e: Vec<f64>,
    /// Damping ratios.
    pub zeta: Vec<f64>,
    /// Every cell, configuration-major, then zeta, then k_e.
    pub cells: Vec<Cell>,
}

impl Map {
    /// Computes the map on `workers` threads (interleaved, so the stiff, slow points spread).
    pub fn compute(nk: usize, nz: usize, workers: usize) -> Result<Map, Error> {
        let k_e = log_grid(1e3, 1e7, nk);
        let zeta = log_grid(0.01, 0.5, nz);
        let points: Vec<(Feedback, f64, f64)> = Feedback::ALL
            .into_iter()
            .flat_map(|f| {
                let k_e = &k_e;
                zeta.iter()
                    .flat_map(move |&z| k_e.iter().map(move |&k| (f, k, z)))
            })
            .collect();
        let workers = workers.max(1);
        let mut cells: Vec<(usize, Result<Cell, Error>)> = std::thread::scope(|s| {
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
                .flat_map(|h| h.join().unwrap_or_default())
                .collect()
        });
        cells.sort_by_key(|(i, _)| *i);
        if cells.len() != points.len() {
            return Err(Error::OutOfRange { param: "workers" });
        }
        let cells = cells
            .into_iter()
            .map(|(_, c)| c)
            .collect::<Result<_, _>>()?;
        Ok(Map { k_e, zeta, cells })
    }

    /// The cells of one configuration.
    pub fn of(&self, feedback: Feedback) -> impl Iterator<Item = &Cell> {
        self.cells.iter().filter(move |c| c.feedback == feedback)
    }

    /// The text table of one configuration: rows zeta, columns k_e; each entry the point's
    /// [`Cell::grid_letter`].
    pub fn grid_text(&self, feedback: Feedback) -> String {
        let mut t = format!("{}\n{:>7}", feedback.name(), "zeta");
        for k in &self.k_e {
            let _ = write!(t, " {k:>7.1e}");
        }
        t.push('\n');
        for &z in &self.zeta {
            let _ = write!(t, "{z:>7.3}");
            for c in self.of(feedback).filter(|c| c.zeta == z) {
                let _ = write!(t, " {:>7}", c.grid_letter());
            }
            t.push('\n');
        }
        t
    }

    /// The three grids, as docs/reproduction.md shows them.
    pub fn grids_block(&self) -> String {
        let grids: Vec<String> = Feedback::ALL.map(|f| self.grid_text(f)).to_vec();
        format!("```\n{}```\n", grids.join("\n"))
    }

    /// How many points of `feedback` are of `class` on `score`.
    pub fn count(&self, feedback: Feedback, score: Score, class: Class) -> usize {
        self.of(feedback)
            .filter(|c| c.class(score) == class)
            .count()
    }

    /// The points of `feedback` that the samples score settled without a bounce and the
    /// truth scores bounced: won by a bounce between two samples.
    pub fn won_between_samples(&self, feedback: Feedback) -> usize {
        self.of(feedback)
            .filter(|c| {
                c.class(Score::Samples) == Class::SettledWithoutBounce
                    && c.class(Score::Truth) == Class::Bounced
            })
            .count()
    }

    /// The points of each configuration by class, on both counts of bounces, with the
    /// linear loop's verdict beside them.
    pub fn counts_block(&self) -> String {
        let n = self.k_e.len() * self.zeta.len();
        let mut t = format!(
            "Out of the {n} points, with bounces counted by the samples and by the plant's truth:\n\n\
             | configuration | bounces counted by | settled without a bounce | not settled, no bounce | bounced | linear loop unstable |\n\
             |---|---|---|---|---|---|\n"
        );
        for f in Feedback::ALL {
            let unstable = self.of(f).filter(|c| c.linear_unstable()).count();
            for score in Score::ALL {
                let count = |class| self.count(f, score, class);
                let _ = writeln!(
                    t,
                    "| {} | {} | **{}** | {} | {} | {unstable} |",
                    f.name(),
                    score.name(),
                    count(Class::SettledWithoutBounce),
                    count(Class::NotSettledWithoutBounce),
                    count(Class::Bounced),
                );
            }
        }
        let won: Vec<String> = Feedback::ALL
            .map(|f| format!("{} {}", f.name(), self.won_between_samples(f)))
            .to_vec();
        let _ = writeln!(
            t,
            "\nPoints the samples score settled without a bounce where the tip left the surface \
             between two samples: {}.",
            won.join(", ")
        );
        t
    }

    /// The generated blocks of docs/reproduction.md for the map.
    pub fn blocks(&self) -> Vec<(&'static str, String)> {
        vec![
            ("map", self.grids_block()),
            ("map_counts", self.counts_block()),
        ]
    }
}

/// One letter per verdict for the grid tables.
pub fn letter(v: Verdict) -> char {
    match v {
        Verdict::Settled => 'S',
        Verdict::SustainedOscillation => 'O',
        Verdict::Diverging => 'D',
        Verdict::NoContact => '-',
        Verdict::Fault => 'F',
    }
}
