//! The serial path for real: a controller on the host drives the device emulator over a
//! pseudo-terminal in lockstep, and every tick equals the in-process `Simulation` bit for bit.

use contact_core::controller::{Controller, Feedback, Mode};
use contact_core::scenario::{self, Surface};
use contact_core::sim::{Pulse, SimConfig, Simulation};
use contact_io::emulator::{Emulator, EmulatorConfig, SessionEnd};
use contact_io::hal::Rig;
use contact_io::serial::SerialRig;
use std::time::{Duration, Instant};

fn controller(cfg: &SimConfig<f64>) -> Controller<f64> {
    let kinematics = cfg.plant.kinematics();
    Controller::new(&cfg.controller, &kinematics, cfg.dt).unwrap()
}

/// Run `cfg` over the pty and in process; assert bit equality per tick. Returns ticks/s.
fn lockstep_equals_simulation(cfg: &SimConfig<f64>) -> f64 {
    let emulator = Emulator::new(cfg, EmulatorConfig::lockstep())
        .unwrap()
        .spawn_pty()
        .unwrap();
    // A generous frame timeout: a loaded test machine must not time out a lockstep run.
    let mut rig =
        SerialRig::open_with_timeout(emulator.path(), 115_200, Duration::from_secs(2)).unwrap();
    assert_eq!(rig.period(), cfg.dt);
    assert!(rig.drives_clock());
    let mut host = controller(cfg);
    let mut sim = Simulation::new(cfg).unwrap();
    let (mut events, mut touched) = (0, false);
    let start = Instant::now();
    while let Some(rec) = sim.step() {
        let m = rig.read().unwrap();
        let t = rig.time().unwrap();
        let tick = rec.tick;
        assert_eq!(t.to_bits(), rec.t.to_bits(), "time at tick {tick}");
        for (name, a, b) in [
            ("position", m.position, rec.measurement.position),
            ("velocity", m.velocity, rec.measurement.velocity),
            ("acceleration", m.acceleration, rec.measurement.acceleration),
            ("force", m.force, rec.measurement.force),
        ] {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{name} at tick {tick}: {a} vs {b}"
            );
        }
        let out = host.update(&m, cfg.force.at(t));
        assert_eq!(
            out.command.to_bits(),
            rec.output.command.to_bits(),
            "command at tick {tick}"
        );
        assert_eq!(out.mode, rec.output.mode, "mode at tick {tick}");
        assert_eq!(out.event, rec.output.event, "event at tick {tick}");
        events += usize::from(out.event.is_some());
        touched |= out.mode != Mode::Free;
        rig.write(out.command).unwrap();
    }
    let elapsed = start.elapsed().as_secs_f64();
    rig.stop().unwrap();
    let report = emulator.join();
    assert_eq!(report.end, SessionEnd::Stopped);
    assert_eq!(report.ticks, sim.ticks());
    assert_eq!(report.frames_sent, sim.ticks() + 1);
    assert_eq!(report.commands, sim.ticks() + 1);
    assert!(report.last_command.unwrap().is_stop());
    assert_eq!((report.wire_errors, report.sequence_errors), (0, 0));
    // The comparison is not vacuous: the run made contact and switched modes.
    assert!(events >= 1, "no mode event in the run");
    assert!(touched, "never left free motion");
    sim.ticks() as f64 / elapsed
}

#[test]
fn paper_steel_accel_velocity_is_bit_for_bit() {
    let cfg = scenario::paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    let rate = lockstep_equals_simulation(&cfg);
    eprintln!("lockstep over pty: {rate:.0} ticks/s");
}

#[test]
fn disturbance_pulse_is_applied_like_the_simulation() {
    let mut cfg = scenario::paper::<f64>(Surface::Cardboard, Feedback::Velocity);
    cfg.duration = 0.6;
    cfg.disturbance = Some(Pulse {
        start: 0.35,
        duration: 0.05,
        amplitude: 0.02,
    });
    lockstep_equals_simulation(&cfg);
    // The pulse matters: without it the run differs, so equality above is not by accident.
    let mut quiet = cfg;
    quiet.disturbance = None;
    let (mut a, mut b) = (
        Simulation::new(&cfg).unwrap(),
        Simulation::new(&quiet).unwrap(),
    );
    let mut differs = false;
    while let (Some(x), Some(y)) = (a.step(), b.step()) {
        differs |= x.measurement != y.measurement;
    }
    assert!(differs);
}
