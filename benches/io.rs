//! contact-io on the control thread: the recorder's tick-side cost (handing one
//! `/contact/state` record to the writer thread, which runs to a temporary MCAP file) and the
//! wire codec (postcard + CRC-32 + COBS) encoding and decoding a frame.
//!
//! `cargo bench --bench io`

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{Simulation, TickRecord};
use contact_io::recorder::{run_metadata, StateMsg};
use contact_io::wire::{self, CommandFrame, Decoder, DeviceMsg, FrameBuf, HostMsg, SensorFrame};
use contact_io::{config_json, Recorder, RecorderOptions};
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, Criterion};
mod common;

use common::Stopwatch;

/// The ticks of the paper's steel run (the records the runner would hand over).
fn trace() -> (contact_core::sim::SimConfig<f64>, Vec<TickRecord<f64>>) {
    let config = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    let mut sim = Simulation::new(&config).expect("the paper's configuration is valid");
    let mut trace = Vec::new();
    sim.run(|r| trace.push(*r));
    (config, trace)
}

/// The cost on the control thread of `Recorder::record_state` (the runner's per-tick
/// push into the wait-free ring), each push made with the ring empty and the writer
/// idle, as at 1 kHz. Timed with the thread's CPU clock around each call; `clock_only` is the
/// same timing around nothing, to subtract. `record_state_burst64` sends back to back.
fn bench_recorder<M: Stopwatch>(c: &mut Criterion<M>) {
    let (config, trace) = trace();
    let path = std::env::temp_dir().join(format!("contact-bench-{}.mcap", std::process::id()));
    let mut recorder = Recorder::create(
        &path,
        &config_json(&config),
        &run_metadata(config.dt, &[]),
        RecorderOptions::default(),
    )
    .expect("a temporary recording");
    let monitor = recorder.monitor();
    let mut group = c.benchmark_group("recorder");
    let mut sent = 0u64;
    let mut k = 0usize;
    let wait_idle = |sent: u64| {
        // The writer has taken everything: the next push finds the ring empty.
        while monitor.written() < sent {
            std::thread::yield_now();
        }
    };
    let clock = M::instance();
    group.bench_function("record_state", |b| {
        b.iter_custom(|iters| {
            let mut total = 0u64;
            for _ in 0..iters {
                wait_idle(sent);
                let state = StateMsg {
                    record: trace[k],
                    has_truth: true,
                };
                k = (k + 1) % trace.len();
                let t0 = clock.now_ns();
                let queued = recorder.record_state(black_box(state));
                total += clock.now_ns() - t0;
                sent += u64::from(black_box(queued));
            }
            clock.value_of(total)
        })
    });
    // Back to back, 64 at a time (the writer busy with the earlier ones): the send without
    // the wake-up of an idle writer, one clock reading per 64 sends.
    group.bench_function("record_state_burst64", |b| {
        b.iter_custom(|iters| {
            let mut total = 0u64;
            let mut left = iters;
            while left > 0 {
                let n = left.min(64);
                left -= n;
                wait_idle(sent);
                let t0 = clock.now_ns();
                for _ in 0..n {
                    let state = StateMsg {
                        record: trace[k],
                        has_truth: true,
                    };
                    k = (k + 1) % trace.len();
                    sent += u64::from(recorder.record_state(black_box(state)));
                }
                total += clock.now_ns() - t0;
            }
            clock.value_of(total)
        })
    });
    group.bench_function("clock_only", |b| {
        b.iter_custom(|iters| {
            let mut total = 0u64;
            for _ in 0..iters {
                let t0 = clock.now_ns();
                total += black_box(clock.now_ns()) - t0;
            }
            clock.value_of(total)
        })
    });
    group.finish();
    let summary = recorder.finish();
    assert_eq!(summary.dropped, 0, "{summary:?}");
    let _ = std::fs::remove_file(&path);
}

fn bench_wire<M: Clock>(c: &mut Criterion<M>) {
    let (_, trace) = trace();
    let frames: Vec<SensorFrame> = trace
        .iter()
        .map(|r| SensorFrame::new(r.tick as u32, r.t, &r.measurement, 0))
        .collect();
    let mut group = c.benchmark_group("wire");
    let mut out: FrameBuf = [0; wire::MAX_FRAME];
    let mut k = 0usize;
    group.bench_function("sensor_encode", |b| {
        b.iter(|| {
            k = (k + 1) % frames.len();
            let msg = DeviceMsg::Sensor(frames[k]);
            black_box(wire::encode(black_box(&msg), &mut out).map(<[u8]>::len))
        })
    });
    let encoded: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| {
            let mut buf: FrameBuf = [0; wire::MAX_FRAME];
            wire::encode(&DeviceMsg::Sensor(*f), &mut buf)
                .expect("a sensor frame fits")
                .to_vec()
        })
        .collect();
    let mut decoder = Decoder::<DeviceMsg>::new();
    group.bench_function("sensor_decode", |b| {
        b.iter(|| {
            k = (k + 1) % encoded.len();
            let (msg, _) = decoder.push(black_box(&encoded[k]));
            black_box(msg)
        })
    });
    let mut host = Decoder::<HostMsg>::new();
    group.bench_function("command_roundtrip", |b| {
        b.iter(|| {
            k = (k + 1) % trace.len();
            let msg = HostMsg::Command(CommandFrame {
                seq: k as u32,
                command: trace[k].output.command,
                flags: 0,
            });
            let bytes = wire::encode(black_box(&msg), &mut out).expect("a command fits");
            black_box(host.push(bytes).0)
        })
    });
    group.bench_function("sensor_roundtrip", |b| {
        b.iter(|| {
            k = (k + 1) % frames.len();
            let msg = DeviceMsg::Sensor(frames[k]);
            let bytes = wire::encode(black_box(&msg), &mut out).expect("a sensor frame fits");
            black_box(decoder.push(bytes).0)
        })
    });
    group.finish();
    // The codec round-trips (so the benches time real frames).
    let mut d = Decoder::<DeviceMsg>::new();
    for (f, e) in frames.iter().zip(&encoded) {
        match d.push(e).0 {
            Some(Ok(DeviceMsg::Sensor(g))) => assert_eq!(*f, g),
            other => panic!("frame {f:?} decoded as {other:?}"),
        }
    }
}

fn io<M: Stopwatch>(c: &mut Criterion<M>) {
    bench_recorder(c);
    bench_wire(c);
}

bench_main!(io);
