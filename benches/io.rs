//! contact-io on the control thread: the recorder's tick-side cost (handing one tick's
//! `/contact/state` record to the writer thread, which runs to a temporary MCAP file) and the
//! wire codec (postcard + CRC-32 + COBS) encoding and decoding a frame.
//!
//! `cargo bench --bench io`

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{Simulation, TickRecord};
use contact_io::realtime::{self, Realtime, RealtimeConfig};
use contact_io::recorder::{run_metadata, StateMsg};
use contact_io::wire::{self, CommandFrame, ControllerMsg, Decoder, FrameBuf, RigMsg, SensorFrame};
use contact_io::{config_json, RecorderOptions};
use criterion::measurement::Measurement as Clock;
use criterion::{black_box, Criterion};
use std::time::{Duration, Instant};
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

/// The pacing spin of `record_state` (shorter than the runner's 250 us default: what matters
/// is that the lines stay warm across it).
const SPIN: Duration = Duration::from_micros(20);

/// Wall-clock nanoseconds (`CLOCK_MONOTONIC` through the vDSO: no system call, about 20 ns a
/// reading here, against several hundred for the thread CPU clock's system call).
fn wall_ns(origin: Instant) -> u64 {
    u64::try_from(origin.elapsed().as_nanos()).unwrap_or(u64::MAX)
}

/// What a tick pays to hand its record to the writer thread: `Recorder::record_state`, the
/// runner's per-tick push into the wait-free ring, with the writer thread draining the ring
/// every 5 ms into a temporary MCAP file, as in a run.
///
/// - `record_state`: one push per 1 ms, as the runner makes it: the loop sleeps, calls
///   `Recorder::prepare` (the next slot and the flag touched) on waking, spins [`SPIN`], then
///   pushes.
/// - `record_state_cold`: the same without `prepare`, the push straight after the sleep (a
///   system call and a millisecond of other work on the machine: the ring's lines and pages
///   as cold as a tick without the warm-up finds them).
/// - `record_state_burst64`: 64 pushes back to back, one clock reading per 64, while the
///   writer drains (its pops pull the ring's index and slot lines to its CPU).
///
/// Each push (or burst) is timed alone with the wall clock, whichever clock the other benches
/// use (`CONTACT_BENCH_CLOCK`: the thread CPU clock is a system call as slow as several pushes);
/// the cost of the clock readings,
/// measured the same way in the same iteration, is subtracted, so the figure is the push.
/// `clock_only` is that correction. The benchmarking thread runs as a control thread does,
/// under the best-effort real-time policy (`SCHED_FIFO` 80 and memory locked where granted,
/// printed), so other processes on this shared machine do not preempt it mid-push, and pinned
/// to the last CPU with the writer on CPU 0, as `scripts/realtime_load.sh` runs the loop (the
/// writer's encoding and compression would otherwise evict the pushing thread's cache while it
/// sleeps); the writer keeps its ordinary priority. A push that found the ring full would be a drop: none is
/// (asserted).
fn bench_recorder<M: Stopwatch>(c: &mut Criterion<M>) {
    let (config, trace) = trace();
    // As the load script runs a loop: the control thread on the last CPU, the writer on CPU 0.
    let cpus = std::thread::available_parallelism().map_or(1, usize::from);
    let (control_cpu, writer_cpu) = if cpus >= 2 {
        (Some(cpus - 1), Some(0))
    } else {
        (None, None)
    };
    let (status, restore) = realtime::apply(&RealtimeConfig {
        cpu: control_cpu,
        ..RealtimeConfig::new(Realtime::BestEffort)
    })
    .expect("best effort never refuses");
    eprintln!("recorder benches: {status}");
    let path = std::env::temp_dir().join(format!("contact-bench-{}.mcap", std::process::id()));
    let mut recorder = RecorderOptions::new(config_json(&config))
        .run_metadata(run_metadata(config.dt, &[]))
        .writer_cpu(writer_cpu)
        .create(&path)
        .expect("a temporary recording");
    let mut group = c.benchmark_group("recorder");
    let mut k = 0usize;
    let origin = Instant::now();
    let clock = M::instance();
    // The figure of one timed section less the cost of timing an empty one.
    let timed = |f: &mut dyn FnMut()| {
        let a = wall_ns(origin);
        let b = wall_ns(origin);
        f();
        let c = wall_ns(origin);
        (c - b).saturating_sub(b - a)
    };
    let mut dropped = 0u64;
    // One push per 1 ms tick: `prepared` as the runner does it (the record's slot touched
    // in the pacing spin, `SPIN` before the push), `cold` straight after the sleep.
    for (name, prepare) in [("record_state", true), ("record_state_cold", false)] {
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = 0u64;
                for _ in 0..iters {
                    std::thread::sleep(Duration::from_millis(1));
                    if prepare {
                        recorder.prepare();
                        let t = Instant::now();
                        while t.elapsed() < SPIN {
                            std::hint::spin_loop();
                        }
                    }
                    let state = StateMsg {
                        record: trace[k],
                        has_truth: true,
                    };
                    k = (k + 1) % trace.len();
                    let a = Instant::now();
                    let b = Instant::now();
                    let sent = recorder.record_state(black_box(state));
                    let c = Instant::now();
                    dropped += u64::from(!sent);
                    total += ((c - b).saturating_sub(b - a)).as_nanos() as u64;
                }
                clock.value_of(total)
            })
        });
    }
    group.bench_function("record_state_burst64", |b| {
        b.iter_custom(|iters| {
            let mut total = 0u64;
            let mut left = iters;
            while left > 0 {
                let n = left.min(64);
                left -= n;
                // Room for the burst: the writer drains every 5 ms.
                std::thread::sleep(Duration::from_millis(6));
                total += timed(&mut || {
                    for _ in 0..n {
                        let state = StateMsg {
                            record: trace[k],
                            has_truth: true,
                        };
                        k = (k + 1) % trace.len();
                        dropped += u64::from(!recorder.record_state(black_box(state)));
                    }
                });
            }
            clock.value_of(total)
        })
    });
    group.bench_function("clock_only", |b| {
        b.iter_custom(|iters| {
            let mut total = 0u64;
            for _ in 0..iters {
                let t0 = wall_ns(origin);
                total += black_box(wall_ns(origin)) - t0;
            }
            clock.value_of(total)
        })
    });
    group.finish();
    let summary = recorder.finish();
    assert_eq!((dropped, summary.dropped), (0, 0), "{summary:?}");
    let _ = std::fs::remove_file(&path);
    restore.restore();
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
            let msg = RigMsg::Sensor(frames[k]);
            black_box(wire::encode(black_box(&msg), &mut out).map(<[u8]>::len))
        })
    });
    let encoded: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| {
            let mut buf: FrameBuf = [0; wire::MAX_FRAME];
            wire::encode(&RigMsg::Sensor(*f), &mut buf)
                .expect("a sensor frame fits")
                .to_vec()
        })
        .collect();
    let mut decoder = Decoder::<RigMsg>::new();
    group.bench_function("sensor_decode", |b| {
        b.iter(|| {
            k = (k + 1) % encoded.len();
            let (msg, _) = decoder.push(black_box(&encoded[k]));
            black_box(msg)
        })
    });
    let mut host = Decoder::<ControllerMsg>::new();
    group.bench_function("command_roundtrip", |b| {
        b.iter(|| {
            k = (k + 1) % trace.len();
            let msg = ControllerMsg::Command(CommandFrame {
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
            let msg = RigMsg::Sensor(frames[k]);
            let bytes = wire::encode(black_box(&msg), &mut out).expect("a sensor frame fits");
            black_box(decoder.push(bytes).0)
        })
    });
    group.finish();
    // The codec round-trips (so the benches time real frames).
    let mut d = Decoder::<RigMsg>::new();
    for (f, e) in frames.iter().zip(&encoded) {
        match d.push(e).0 {
            Some(Ok(RigMsg::Sensor(g))) => assert_eq!(*f, g),
            other => panic!("frame {f:?} decoded as {other:?}"),
        }
    }
}

fn io<M: Stopwatch>(c: &mut Criterion<M>) {
    bench_recorder(c);
    bench_wire(c);
}

bench_main!(io);
