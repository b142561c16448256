//! One plant period (`Plant::step`: actuator, sensors and `substeps` RK4 sub-steps of the
//! link and the contact model, with the contact crossing located) in contact with each
//! environment of the paper (sponge, cardboard, steel), f64 and f32.
//!
//! Each plant is snapshotted in steady contact in the closed-loop paper run (acceleration and
//! velocity feedback) and fed that run's commands; the snapshot is restored every 256 ticks,
//! so every benchmarked period is a period of that run bit for bit (checked in the setup).
//!
//! `cargo bench --bench plant`

use contact_core::controller::Feedback;
use contact_core::plant::Plant;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{Simulation, TickRecord};
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, Criterion};
use num_traits::Float;

mod common;

/// Ticks in a replay window.
const WINDOW: usize = 256;

/// First tick of the window: 200 ms in, well after the impact, in steady contact.
const FIRST: usize = 200;

fn window<T: Float + Default + core::fmt::Debug>(surface: Surface) -> (Plant<T>, Vec<(T, T)>) {
    let config = paper::<T>(surface, Feedback::AccelVelocity);
    let mut sim = Simulation::new(&config).expect("the paper's configuration is valid");
    let mut trace: Vec<TickRecord<T>> = Vec::new();
    sim.run(|r| trace.push(*r));
    assert!(
        trace[FIRST..FIRST + WINDOW]
            .iter()
            .all(|r| r.truth.in_contact),
        "{}: not in contact over the window",
        surface.name()
    );
    let mut sim = Simulation::new(&config).expect("valid");
    for _ in 0..FIRST {
        sim.step();
    }
    let start = sim.plant().clone();
    let inputs: Vec<(T, T)> = trace[FIRST..FIRST + WINDOW]
        .iter()
        .map(|r| (r.output.command, r.disturbance))
        .collect();
    let mut p = start.clone();
    for (k, &(u, d)) in inputs.iter().enumerate() {
        assert_eq!(p.step(u, d), trace[FIRST + k + 1].measurement);
    }
    (start, inputs)
}

fn bench_plant<T: Float + Default + core::fmt::Debug, M: Clock>(c: &mut Criterion<M>, ty: &str) {
    let mut group = c.benchmark_group(format!("plant_period/{ty}"));
    for surface in Surface::ALL {
        let (start, inputs) = window::<T>(surface);
        let mut plant = start.clone();
        let mut i = 0usize;
        group.bench_function(surface.name(), |b| {
            b.iter(|| {
                if i == WINDOW {
                    i = 0;
                    plant.clone_from(&start);
                }
                let (u, d) = inputs[i];
                i += 1;
                black_box(plant.step(black_box(u), black_box(d)))
            })
        });
    }
    group.finish();
}

fn plant<M: Clock>(c: &mut Criterion<M>) {
    bench_plant::<f64, M>(c, "f64");
    bench_plant::<f32, M>(c, "f32");
}

bench_main!(plant);
