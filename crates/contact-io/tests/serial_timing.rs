//! The free-running device's command window over a pseudo-terminal: a command that misses its
//! window is counted on both sides (the device's report; the host's summary, diagnostics and
//! recording), and while every command makes its window the run is the simulation's, bit for
//! bit. The host makes chosen commands late on purpose (it sleeps 3 ms, well past the 800 us
//! window, before writing them), so what is asserted does not depend on the machine's speed.

use contact_core::controller::{Feedback, Measurement};
use contact_core::scenario::{self, Surface};
use contact_core::sim::{SimConfig, Simulation};
use contact_io::emulator::{Emulator, EmulatorConfig, SessionEnd};
use contact_io::hal::{ErrorType, Rig};
use contact_io::recorder::run_metadata;
use contact_io::runner::{LoopPacing, RunEnd, Runner, RunnerConfig};
use contact_io::serial::SerialRig;
use contact_io::{config_json, controller_for, read_run, RecorderOptions};
use std::time::Duration;

/// The ticks whose command the host holds back for [`DAWDLE`].
const LATE_TICKS: [u64; 5] = [100, 200, 300, 400, 500];
const DAWDLE: Duration = Duration::from_millis(3);
const TICKS: u64 = 700;

/// The serial rig, writing the commands of [`LATE_TICKS`] late, and noting after each read
/// how many late commands the device had reported so far.
struct Dawdle {
    rig: SerialRig,
    tick: u64,
    late_after_read: Vec<u64>,
}

impl ErrorType for Dawdle {
    type Error = <SerialRig as ErrorType>::Error;
}

impl Rig for Dawdle {
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        let m = self.rig.read()?;
        self.late_after_read.push(self.rig.late_commands());
        Ok(m)
    }
    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        if LATE_TICKS.contains(&self.tick) {
            std::thread::sleep(DAWDLE);
        }
        self.tick += 1;
        self.rig.write(command)
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.rig.stop()
    }
    fn drives_clock(&self) -> bool {
        self.rig.drives_clock()
    }
    fn late_commands(&self) -> u64 {
        self.rig.late_commands()
    }
    fn time(&self) -> Option<f64> {
        self.rig.time()
    }
}

fn cfg() -> SimConfig<f64> {
    scenario::paper::<f64>(Surface::Steel, Feedback::AccelVelocity)
}

#[test]
fn late_commands_are_counted_on_both_sides_and_recorded() {
    let cfg = cfg();
    let dir = std::env::temp_dir().join(format!("contact-serial-timing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("late.mcap");
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[]))
        .create(&path)
        .unwrap();
    let emulator = Emulator::new(&cfg, EmulatorConfig::free_running())
        .unwrap()
        .spawn_pty()
        .unwrap();
    let rig =
        SerialRig::open_with_timeout(emulator.path(), 115_200, Duration::from_secs(1)).unwrap();
    let mut rig = Dawdle {
        rig,
        tick: 0,
        late_after_read: Vec::new(),
    };
    let runner = Runner::new(RunnerConfig {
        pacing: LoopPacing::Auto,
        ticks: Some(TICKS),
        max_consecutive_misses: 0,
        ..RunnerConfig::from_sim(&cfg)
    })
    .unwrap();
    let mut sim = Simulation::new(&cfg).unwrap();
    let mut records = Vec::new();
    let s = runner
        .run(
            &mut rig,
            &mut controller_for(&cfg).unwrap(),
            Some(recorder),
            |r| records.push(*r),
        )
        .expect("the run starts");
    let report = emulator.join();
    assert_eq!(s.end, RunEnd::Completed, "{s:?}");
    assert_eq!(report.end, SessionEnd::Stopped);

    // Each held-back command misses its window, and so do the periods that pass while the
    // host sleeps: the device flags every one of them in the next frame.
    let host = s.timing.late_commands;
    assert!(host >= LATE_TICKS.len() as u64, "{:?}", s.timing);
    assert!(s.timing.deadline_misses >= host, "{:?}", s.timing);
    assert_eq!(rig.rig.late_commands(), host);
    // Both sides agree: the host saw the flag of every late period up to its last frame; the
    // device may count a few more after it (the periods before the STOP arrived).
    let seen_periods = TICKS - 1;
    assert!(report.late_periods >= host, "{report:?} host {host}");
    assert!(
        report.late_periods <= host + (report.ticks - seen_periods),
        "{report:?} host {host}"
    );
    assert!(
        report.late_commands >= LATE_TICKS.len() as u64,
        "{report:?}"
    );
    assert_eq!(
        report.delay.count(),
        TICKS,
        "one delay per command answering a frame"
    );
    assert!(report.delay.max() >= DAWDLE.as_nanos() as u64, "{report:?}");

    // The recording says the same as the summary.
    let run = read_run(&path).unwrap();
    let last = run.diagnostics.last().expect("a final diagnostics message");
    assert_eq!(last.kind, "final");
    assert_eq!(last.timing.late_commands, host);
    assert_eq!(last.timing.deadline_misses, s.timing.deadline_misses);
    let _ = std::fs::remove_dir_all(&dir);

    // Until the first flagged frame every command made its window: the frames are the
    // simulation's, bit for bit (frame k is the state after the periods before it).
    let first_flag = rig
        .late_after_read
        .iter()
        .position(|&n| n > 0)
        .expect("a late period was flagged");
    assert!(first_flag as u64 <= LATE_TICKS[0] + 1, "{first_flag}");
    for rec in records.iter().take(first_flag) {
        let want = sim.step().unwrap();
        assert_eq!(rec.tick, want.tick);
        assert_eq!(
            rec.measurement.force.to_bits(),
            want.measurement.force.to_bits(),
            "force at tick {}",
            rec.tick
        );
        assert_eq!(
            rec.measurement.position.to_bits(),
            want.measurement.position.to_bits(),
            "position at tick {}",
            rec.tick
        );
        assert_eq!(rec.output.command.to_bits(), want.output.command.to_bits());
    }
}
