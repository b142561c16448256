//! Instruction-count and bit-identity driver of the whole loop (`Simulation::step`: metrics,
//! controller tick, plant period), for callgrind rather than criterion.
//!
//! - `sim_profile runs N [surface] [feedback]`: `N` independent 1 s paper runs (default steel,
//!   accel_velocity) inside `sweep_runs`, for
//!   `valgrind --tool=callgrind --toggle-collect='*sweep_runs*'`; prints the instructions'
//!   denominator (ticks).
//! - `sim_profile grid N [duration]`: the steel stiffness x damping grid of
//!   `benches/python/sweep_vs_numpy.py` (about `N` runs, default 0.5 s each), the same way.
//! - `sim_profile hash`: one hash per run of a fixed corpus (the nine paper runs and the four
//!   pulse runs in f64 and f32, a stiffness x damping grid on each surface, sensor noise with
//!   seeds, a torque disturbance, 5 and 80 sub-steps) over every field of every tick record and
//!   of the report, so an optimisation can be checked to leave every trace bit-identical.
//! - No arguments (as `cargo test --all-targets` runs it): a short smoke run.
//!
//! `cargo bench --bench sim_profile --no-run`, then run the binary it names.

use contact_core::controller::{ControllerConfig, Feedback};
use contact_core::plant::{ContactModel, Environment};
use contact_core::scenario::{paper, pulse, Surface};
use contact_core::sim::{Pulse, SimConfig, Simulation, TickRecord};
use num_traits::Float;
use std::fmt::{Debug, Write};
use std::hint::black_box;

/// FNV-1a over the `Debug` text of every record: Rust prints floats with the shortest text that
/// reads back to the same bits, so two traces hash alike only if they are bit-identical.
struct Fnv(u64);

impl Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for b in s.bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
        Ok(())
    }
}

fn trace_hash<T: Float + Default + Debug>(config: &SimConfig<T>) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut sim = Simulation::new(config).expect("corpus configurations are valid");
    let report = sim.run(|r: &TickRecord<T>| {
        let _ = write!(h, "{r:?}");
    });
    let _ = write!(h, "{report:?}");
    h.0
}

/// The corpus of `hash`, named.
fn corpus<T: Float + Default>() -> Vec<(String, SimConfig<T>)> {
    let c = |x: f64| T::from(x).unwrap_or_else(T::zero);
    let mut out = Vec::new();
    for surface in Surface::ALL {
        for feedback in Feedback::ALL {
            let name = format!("{}_{}", surface.name(), feedback.name());
            out.push((format!("paper/{name}"), paper::<T>(surface, feedback)));
            out.push((format!("pulse/{name}"), pulse::<T>(surface, feedback)));
        }
    }
    // A stiffness x damping grid around each surface (the sweeps users run).
    for surface in Surface::ALL {
        let base = paper::<T>(surface, Feedback::AccelVelocity);
        let (k0, b0) = match base.plant.environment.model {
            ContactModel::KelvinVoigt { k_e, b_e } => (k_e, b_e),
            _ => unreachable!("the paper's surfaces are Kelvin-Voigt"),
        };
        for (i, kf) in [0.3, 1.0, 3.0].into_iter().enumerate() {
            for (j, bf) in [0.0, 0.5, 2.0].into_iter().enumerate() {
                let mut s = base;
                s.plant.environment = Environment {
                    model: ContactModel::KelvinVoigt {
                        k_e: k0 * c(kf),
                        b_e: b0 * c(bf),
                    },
                    ..base.plant.environment
                };
                out.push((format!("grid/{}/{i}{j}", surface.name()), s));
            }
        }
    }
    for seed in [1u64, 7] {
        let mut s = paper::<T>(Surface::Cardboard, Feedback::AccelVelocity);
        s.plant.seed = seed;
        s.plant.sensors.force.noise = c(0.02);
        s.plant.sensors.tachometer.noise = c(0.01);
        s.plant.sensors.accelerometer.noise = c(0.05);
        out.push((format!("noise/seed{seed}"), s));
    }
    let mut s = paper::<T>(Surface::Steel, Feedback::Velocity);
    s.disturbance = Some(Pulse {
        start: c(0.5),
        duration: c(0.02),
        amplitude: c(0.05),
    });
    out.push(("disturbance/steel_velocity".into(), s));
    for substeps in [5u32, 80] {
        let mut s = paper::<T>(Surface::Steel, Feedback::AccelVelocity);
        s.plant.substeps = substeps;
        out.push((format!("substeps/{substeps}"), s));
    }
    // The other force laws: eq. (2) literally (may pull), and Hunt-Crossley.
    let mut s = paper::<T>(Surface::Cardboard, Feedback::Velocity);
    s.plant.environment.unilateral = false;
    out.push(("literal/cardboard_velocity".into(), s));
    let mut s = paper::<T>(Surface::Steel, Feedback::AccelVelocity);
    s.plant.environment.model = ContactModel::HuntCrossley {
        k: c(2e7),
        lambda: c(0.3),
        n: c(1.5),
    };
    out.push(("hunt_crossley/steel_accel_velocity".into(), s));
    let mut s = paper::<T>(Surface::Sponge, Feedback::Integral);
    s.controller = ControllerConfig::paper(Feedback::Integral, 1.5);
    s.force.f_d = c(1.5);
    out.push(("f_d/sponge_integral_1.5".into(), s));
    out
}

/// The grid of `benches/python/sweep_vs_numpy.py`: about `n` runs of `base` with k_e from 0.5x
/// to 2x (geometric) and b_e from 0.5x to 2x (linear) of its surface's.
fn grid(base: &SimConfig<f64>, n: usize) -> Vec<SimConfig<f64>> {
    let (k0, b0) = match base.plant.environment.model {
        ContactModel::KelvinVoigt { k_e, b_e } => (k_e, b_e),
        _ => unreachable!("the paper's surfaces are Kelvin-Voigt"),
    };
    let side = ((n as f64).sqrt().round() as usize).max(1);
    let cols = (n / side).max(1);
    let at = |i: usize, m: usize| {
        if m > 1 {
            i as f64 / (m - 1) as f64
        } else {
            0.0
        }
    };
    let mut out = Vec::with_capacity(side * cols);
    for i in 0..side {
        for j in 0..cols {
            let mut c = *base;
            c.plant.environment.model = ContactModel::KelvinVoigt {
                k_e: k0 * 0.5 * 4f64.powf(at(i, side)),
                b_e: b0 * (0.5 + 1.5 * at(j, cols)),
            };
            out.push(c);
        }
    }
    out
}

/// Every configuration run once (the region callgrind collects).
#[inline(never)]
fn sweep_runs(configs: &[SimConfig<f64>]) -> f64 {
    let mut acc = 0.0;
    for config in configs {
        let mut sim = Simulation::new(black_box(config)).expect("a valid configuration");
        // As a sweep runs it: only the report is kept.
        acc += black_box(sim.run(|_| ())).peak_force;
    }
    acc
}

/// The command line.
const USAGE: &str = "sim_profile runs N [surface] [feedback] | grid N [duration] | hash";
/// What `--help` prints above the usage.
const HELP: &str = "\
Instruction-count and bit-identity driver of Simulation::step, for callgrind.
  runs N [surface] [feedback]  N paper runs of 1 s (default 100, steel, accel_velocity)
  grid N [duration]            the steel stiffness x damping grid, about N runs (default 100, 0.5 s)
  hash                         one hash per run of the fixed corpus
  (no argument)                a short smoke run";

/// The command line refused: one line naming the argument, exit 2 (as clap's programs do).
fn refuse(message: &str) -> ! {
    eprintln!("sim_profile: {message}\nUsage: {USAGE}");
    std::process::exit(2);
}

/// Argument `i` as a positive whole number named `name`, or `default` when it is absent.
fn count(args: &[String], i: usize, name: &str) -> usize {
    match args.get(i) {
        None => 100,
        Some(v) => v
            .parse()
            .ok()
            .filter(|n: &usize| *n > 0)
            .unwrap_or_else(|| {
                refuse(&format!(
                    "{name} must be a positive whole number, got '{v}'"
                ))
            }),
    }
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    match args.first().map(String::as_str) {
        Some("hash") => {
            if let Some(extra) = args.get(1) {
                refuse(&format!("hash takes no argument, got '{extra}'"));
            }
            let mut all = Fnv(0);
            for (name, c) in corpus::<f64>() {
                let h = trace_hash(&c);
                let _ = write!(all, "{h}");
                println!("f64 {name:32} {h:016x}");
            }
            for (name, c) in corpus::<f32>() {
                let h = trace_hash(&c);
                let _ = write!(all, "{h}");
                println!("f32 {name:32} {h:016x}");
            }
            println!("all {:016x}", all.0);
        }
        Some("runs") => {
            let n = count(&args, 1, "runs N");
            let surface = args.get(2).map_or(Surface::Steel, |s| {
                Surface::from_name(s).unwrap_or_else(|| {
                    refuse(&format!(
                        "runs: surface must be sponge, cardboard or steel, got '{s}'"
                    ))
                })
            });
            let feedback = args.get(3).map_or(Feedback::AccelVelocity, |s| {
                Feedback::from_name(s).unwrap_or_else(|| {
                    refuse(&format!(
                        "runs: feedback must be integral, velocity or accel_velocity, got '{s}'"
                    ))
                })
            });
            let config = paper::<f64>(surface, feedback);
            let sum = sweep_runs(&vec![config; n]);
            println!(
                "{n} runs x {} ticks ({} {}): {} ticks, peak-force sum {sum}",
                config.ticks(),
                surface.name(),
                feedback.name(),
                n as u64 * config.ticks()
            );
        }
        Some("grid") => {
            let n = count(&args, 1, "grid N");
            let mut base = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
            base.duration = args.get(2).map_or(0.5, |v| {
                v.parse::<f64>()
                    .ok()
                    .filter(|d| d.is_finite() && *d > 0.0 && *d <= 3600.0)
                    .unwrap_or_else(|| {
                        refuse(&format!(
                            "grid duration must be a number of seconds in (0, 3600], got '{v}'"
                        ))
                    })
            });
            let configs = grid(&base, n);
            let sum = sweep_runs(&configs);
            println!(
                "steel k_e x b_e grid: {} runs x {} ticks = {} ticks, peak-force sum {sum}",
                configs.len(),
                base.ticks(),
                configs.len() as u64 * base.ticks()
            );
        }
        None => smoke(),
        Some("--help" | "-h") => println!("{}\nUsage: {USAGE}", HELP.trim_end()),
        Some("--version" | "-V") => println!("sim_profile {}", env!("CARGO_PKG_VERSION")),
        Some(flag) if flag.starts_with('-') => refuse(&format!("unexpected argument '{flag}'")),
        Some(other) => refuse(&format!("unknown command '{other}'")),
    }
}

/// Smoke run (`cargo test --all-targets`): the driver works and the hash is stable.
fn smoke() {
    let c = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    assert_eq!(trace_hash(&c), trace_hash(&c));
    assert!(sweep_runs(&grid(&c, 4)) > 0.0);
}
