//! One sample through each Tustin-discretised law of eq. (24) (`Iir::process`, DF2T), f64 and
//! f32: `G_f = 48/s`, `G_a = 3.96e6/((s+30)(s+219))`, `G_v = 4100/(s+75)`, `G_p = k_p`.
//!
//! `cargo bench --bench filters`

use contact_core::controller::{DiscreteLaw, LawState, Laws};
use contact_core::filter::Iir;
use contact_core::scenario::DT;
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, Criterion};
use num_traits::Float;

mod common;

/// A zero-mean input cycle (a 1 N, 7.8 Hz sine sampled at 1 kHz) so integrators stay bounded.
fn inputs<T: Float>() -> [T; 128] {
    core::array::from_fn(|i| {
        T::from((2.0 * core::f64::consts::PI * i as f64 / 128.0).sin()).unwrap_or_else(T::zero)
    })
}

fn bench_laws<T: Float + Default, M: Clock>(c: &mut Criterion<M>, ty: &str) {
    let laws = Laws::paper();
    let named = [
        ("g_f", &laws.g_f),
        ("g_a", &laws.g_a),
        ("g_v", &laws.g_v),
        ("g_p", &laws.g_p),
    ];
    let xs = inputs::<T>();
    let mut group = c.benchmark_group(format!("filter/{ty}"));
    for (name, tf) in named {
        let law: DiscreteLaw<T> = Iir::tustin(tf, DT, None)
            .expect("eq. (24) discretises")
            .cast();
        let mut state = LawState::<T>::default();
        let mut i = 0usize;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & 127;
                black_box(law.process(&mut state, black_box(xs[i])))
            })
        });
    }
    group.finish();
}

fn filters<M: Clock>(c: &mut Criterion<M>) {
    bench_laws::<f64, M>(c, "f64");
    bench_laws::<f32, M>(c, "f32");
}

bench_main!(filters);
