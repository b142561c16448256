//! The runner's tick path does not allocate: with a counting global allocator
//! (`allocation-counter`), a run of 2000 ticks allocates exactly as often as a run of 200
//! (setup only), paced from the host clock or unpaced, with or without a recording.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_io::recorder::RecorderOptions;
use contact_io::runner::{LoopPacing, Runner, RunnerConfig};
use contact_io::sim::SimRig;
use contact_io::{config_json, controller_for};

fn allocations(ticks: u64, pacing: LoopPacing, record: bool) -> u64 {
    run_counting(ticks, pacing, record, false)
}

fn run_counting(ticks: u64, pacing: LoopPacing, record: bool, allocating_sink: bool) -> u64 {
    let mut cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    cfg.duration = ticks as f64 * cfg.dt;
    let mut rig = SimRig::new(&cfg).unwrap();
    let mut controller = controller_for(&cfg).unwrap();
    let mut rc = RunnerConfig::from_sim(&cfg);
    rc.pacing = pacing;
    rc.max_consecutive_misses = 0;
    rc.diagnostics_every = 0;
    let runner = Runner::new(rc).unwrap();
    let dir = std::env::temp_dir().join(format!(
        "contact-noalloc-{}-{ticks}-{record}",
        std::process::id()
    ));
    let recorder = record.then(|| {
        RecorderOptions::new(config_json(&cfg))
            .queue(4096)
            .create(&dir)
            .unwrap()
    });
    let mut sum = 0.0;
    let mut count = 0u64;
    let info = allocation_counter::measure(|| {
        let summary = runner
            .run_simulated(&mut rig, &mut controller, recorder, |r| {
                sum += r.output.command;
                count += 1;
                if allocating_sink {
                    std::hint::black_box(vec![r.output.command; 4]);
                }
            })
            .expect("the run starts");
        std::hint::black_box(summary);
    });
    let _ = std::fs::remove_file(&dir);
    assert_eq!(count, ticks);
    assert!(sum.is_finite());
    info.count_total
}

#[test]
fn the_counter_sees_an_allocation_per_tick() {
    // Guards the tests below: a sink that allocates every tick is caught.
    let (short, long) = (
        run_counting(200, LoopPacing::Unpaced, false, true),
        run_counting(2000, LoopPacing::Unpaced, false, true),
    );
    assert!(long >= short + 1800, "{short} vs {long}");
}

#[test]
fn unpaced_ticks_do_not_allocate() {
    let (short, long) = (
        allocations(200, LoopPacing::Unpaced, false),
        allocations(2000, LoopPacing::Unpaced, false),
    );
    assert_eq!(
        short, long,
        "allocations grow with the run: {short} for 200 ticks, {long} for 2000"
    );
}

#[test]
fn host_paced_ticks_do_not_allocate() {
    let (short, long) = (
        allocations(20, LoopPacing::HostClock, false),
        allocations(200, LoopPacing::HostClock, false),
    );
    assert_eq!(short, long, "{short} for 20 ticks, {long} for 200");
}

#[test]
fn recording_costs_the_control_thread_no_allocation() {
    // The writer thread serialises and allocates; the control thread only hands over records.
    let (short, long) = (
        allocations(200, LoopPacing::Unpaced, true),
        allocations(2000, LoopPacing::Unpaced, true),
    );
    assert_eq!(short, long, "{short} for 200 ticks, {long} for 2000");
}
