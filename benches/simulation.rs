//! The whole loop: one `Simulation::step` (metrics, controller tick, plant period), a 1 s
//! simulated impact (1000 ticks, from the approach through the impact to steady contact),
//! and the cost of a simulated second against the number of plant sub-steps per period.
//!
//! `cargo bench --bench simulation`

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, Simulation};
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, BatchSize, Bencher, BenchmarkId, Criterion};
use num_traits::Float;
use std::time::Duration;

mod common;

fn sim<T: Float + Default>(config: &SimConfig<T>) -> Simulation<T> {
    Simulation::new(config).expect("the paper's configuration is valid")
}

/// Times whole runs from `start` to their end, every tick handed to the sink (each run a fresh
/// clone, made outside the timing).
fn whole_runs<T: Float + Default, M: Clock>(b: &mut Bencher<'_, M>, start: &Simulation<T>) {
    b.iter_batched_ref(
        || start.clone(),
        |s| {
            black_box(s.run(|r| {
                black_box(r);
            }))
        },
        BatchSize::SmallInput,
    )
}

/// One tick of the steel run, averaged over the whole second (the simulation restarts when
/// it is done).
fn bench_step<T: Float + Default, M: Clock + 'static>(c: &mut Criterion<M>, ty: &str) {
    let start = sim(&paper::<T>(Surface::Steel, Feedback::AccelVelocity));
    let mut s = start.clone();
    c.bench_function(&format!("simulation_step/{ty}/steel/accel_velocity"), |b| {
        b.iter(|| match s.step() {
            Some(r) => black_box(r),
            None => {
                s.clone_from(&start);
                black_box(s.step().expect("a fresh run has ticks"))
            }
        })
    });
}

fn bench_impact<T: Float + Default, M: Clock + 'static>(c: &mut Criterion<M>, ty: &str) {
    let mut group = c.benchmark_group(format!("impact_1s/{ty}/steel"));
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3));
    for feedback in Feedback::ALL {
        let start = sim(&paper::<T>(Surface::Steel, feedback));
        assert_eq!(start.ticks(), 1000);
        group.bench_function(feedback.name(), |b| whole_runs(b, &start));
    }
    group.finish();
}

/// Time per simulated second (1000 ticks, steel, acceleration and velocity feedback) against
/// the plant sub-steps per 1 ms period.
fn bench_substeps<M: Clock + 'static>(c: &mut Criterion<M>) {
    let mut group = c.benchmark_group("sim_second_vs_substeps/f64/steel/accel_velocity");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3));
    for substeps in [5u32, 10, 20, 40, 80] {
        let mut config = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
        config.plant.substeps = substeps;
        let start = match Simulation::new(&config) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("substeps = {substeps}: rejected ({e}), skipped");
                continue;
            }
        };
        group.bench_with_input(BenchmarkId::from_parameter(substeps), &start, whole_runs);
    }
    group.finish();
}

fn simulation<M: Clock + 'static>(c: &mut Criterion<M>) {
    bench_step::<f64, M>(c, "f64");
    bench_step::<f32, M>(c, "f32");
    bench_impact::<f64, M>(c, "f64");
    bench_impact::<f32, M>(c, "f32");
    bench_substeps(c);
}

bench_main!(simulation);
