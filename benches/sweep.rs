//! A parameter sweep of independent 1 s runs through rayon (`par_iter` over the
//! configurations, contact-core directly): 1000 runs on the global pool, and the throughput
//! against the threads of a local pool (1, 2) and the batch size (10, 100, 1000 runs).
//!
//! The configurations cycle through the three surfaces and the three feedback
//! configurations, with f_d from 1.5 N up in 0.01 N steps (epsilon following f_d).
//! These benches time the wall clock: the point is how the work spreads over threads.
//!
//! `cargo bench --bench sweep`

use contact_core::controller::{ControllerConfig, Feedback};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, Simulation};
use criterion::{black_box, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use std::time::Duration;

fn configs(n: usize) -> Vec<SimConfig<f64>> {
    (0..n)
        .map(|i| {
            let surface = Surface::ALL[i % 3];
            let feedback = Feedback::ALL[(i / 3) % 3];
            let f_d = 1.5 + 0.01 * (i / 9) as f64;
            let mut c = paper::<f64>(surface, feedback);
            c.force.f_d = f_d;
            c.controller = ControllerConfig::paper(feedback, f_d);
            c
        })
        .collect()
}

/// Run every configuration to the end; the peak forces.
fn sweep(configs: &[SimConfig<f64>]) -> Vec<f64> {
    configs
        .par_iter()
        .map(|c| {
            let mut s = Simulation::new(c).expect("every swept configuration is valid");
            s.run(|_| ()).peak_force
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let all = configs(1000);
    let mut group = c.benchmark_group("sweep");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group.throughput(Throughput::Elements(1000));
    group.bench_function("global_pool/1000", |b| b.iter(|| black_box(sweep(&all))));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        for batch in [10usize, 100, 1000] {
            group.throughput(Throughput::Elements(batch as u64));
            group.bench_with_input(
                BenchmarkId::new(format!("threads_{threads}"), batch),
                &all[..batch],
                |b, runs| b.iter(|| pool.install(|| black_box(sweep(runs)))),
            );
        }
    }
    group.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c);
    c.final_summary();
}
