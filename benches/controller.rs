//! The controller tick (`Controller::update`: finite-input guard, mode machine, switches
//! K1-K3, the laws of eq. (24), bumpless/anti-windup logic, clamp) in each feedback
//! configuration, f64 and f32, in free motion and in contact.
//!
//! The measurements are realistic: they are recorded from the closed-loop steel run of the
//! paper scenario, and the controller is restored to its recorded state at the start of the
//! 256-tick window every time the window wraps, so every benchmarked tick is a tick of that
//! run bit for bit (checked in the setup).
//!
//! `cargo bench --bench controller`

use contact_core::controller::Measurement;
use contact_core::controller::{Controller, Feedback, Mode};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{Simulation, TickRecord};
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, Criterion};
use num_traits::Float;

mod common;

/// Ticks in a replay window.
const WINDOW: usize = 256;

/// A recorded stretch of a closed-loop run: the controller before its first tick and the
/// inputs it received.
struct Window<T> {
    start: Controller<T>,
    inputs: Vec<(Measurement<T>, T)>,
}

/// Where the window starts in a recorded run.
#[derive(Clone, Copy)]
enum Phase {
    /// Approach: every tick in `Mode::Free`.
    Free,
    /// Post-contact tracking: every tick in contact, from 50 ticks after the mode machine
    /// declared the transition settled (or after contact, if it never settles).
    Contact,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Phase::Free => "free",
            Phase::Contact => "contact",
        }
    }
}

fn window<T: Float + Default + core::fmt::Debug>(feedback: Feedback, phase: Phase) -> Window<T> {
    let mut config = paper::<T>(Surface::Steel, feedback);
    // A 6 cm gap gives ~300 ticks of approach at 0.195 m/s, enough for a free window.
    config.plant.gap = T::from(0.06).unwrap_or_else(T::zero);
    config.duration = 1.5;
    let mut sim = Simulation::new(&config).expect("the paper's configuration is valid");
    let mut trace: Vec<TickRecord<T>> = Vec::new();
    sim.run(|r| trace.push(*r));
    let mode = |k: usize| trace[k].output.mode;
    let first = match phase {
        Phase::Free => 0,
        Phase::Contact => {
            let settled = (0..trace.len()).find(|&k| mode(k) == Mode::PostContact);
            let contact = (0..trace.len()).find(|&k| mode(k).in_contact());
            settled.or(contact).expect("the steel run makes contact") + 50
        }
    };
    let ok = |k: usize| match phase {
        Phase::Free => mode(k) == Mode::Free,
        Phase::Contact => mode(k).in_contact(),
    };
    assert!(
        (first..first + WINDOW).all(ok),
        "{feedback:?}: no {WINDOW}-tick {} window at tick {first}",
        phase.name()
    );
    // Replay up to the window to get the controller's state before it.
    let mut sim = Simulation::new(&config).expect("valid");
    for _ in 0..first {
        sim.step();
    }
    let w = Window {
        start: sim.controller().clone(),
        inputs: trace[first..first + WINDOW]
            .iter()
            .map(|r| (r.measurement, r.force_desired))
            .collect(),
    };
    // The replay is the recorded run, bit for bit.
    let mut c = w.start.clone();
    for (r, (m, f_d)) in trace[first..].iter().zip(&w.inputs) {
        assert_eq!(c.update(m, *f_d), r.output);
    }
    w
}

fn bench_ticks<T: Float + Default + core::fmt::Debug, M: Clock>(c: &mut Criterion<M>, ty: &str) {
    for phase in [Phase::Free, Phase::Contact] {
        let mut group = c.benchmark_group(format!("controller_tick/{ty}/{}", phase.name()));
        for feedback in Feedback::ALL {
            let w = window::<T>(feedback, phase);
            let mut controller = w.start.clone();
            let mut i = 0usize;
            group.bench_function(feedback.name(), |b| {
                b.iter(|| {
                    if i == WINDOW {
                        i = 0;
                        controller.clone_from(&w.start);
                    }
                    let (m, f_d) = &w.inputs[i];
                    i += 1;
                    black_box(controller.update(black_box(m), black_box(*f_d)))
                })
            });
        }
        group.finish();
    }
}

fn controller<M: Clock>(c: &mut Criterion<M>) {
    bench_ticks::<f64, M>(c, "f64");
    bench_ticks::<f32, M>(c, "f32");
}

bench_main!(controller);
