//! A rig device on a pseudo-terminal, speaking the contact-io wire protocol
//! (`docs/wire-protocol.md`): prints the terminal's path, then serves one session.
//!
//! ```text
//! contact-emulator [--surface sponge|cardboard|steel] [--feedback integral|velocity|accel_velocity]
//!                  [--free-running] [--drop-frame N] [--corrupt-crc N] [--nan-force N]
//!                  [--go-silent N] [--hang-up N] [--idle-ms MS] [--keep-on-stop]
//! ```

use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_io::emulator::{Emulator, EmulatorConfig, Faults, Pacing};
use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

const USAGE: &str = "usage: contact-emulator [--surface sponge|cardboard|steel] \
[--feedback integral|velocity|accel_velocity] [--free-running] [--drop-frame N] [--corrupt-crc N] \
[--nan-force N] [--go-silent N] [--hang-up N] [--idle-ms MS] [--keep-on-stop]\n\
Prints the pseudo-terminal path, serves one session of the paper scenario, prints a report.";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("contact-emulator: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut surface = Surface::Steel;
    let mut feedback = Feedback::AccelVelocity;
    let mut config = EmulatorConfig::lockstep();
    let mut faults = Faults::default();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{arg} needs a value"));
        let mut tick = || -> Result<Option<u64>, String> {
            let v = value()?;
            v.parse()
                .map(Some)
                .map_err(|_| format!("{arg}: not a tick: {v}"))
        };
        match arg.as_str() {
            "--surface" => {
                let v = value()?;
                surface = Surface::from_name(&v).ok_or(format!("unknown surface {v}"))?;
            }
            "--feedback" => {
                let v = value()?;
                feedback = Feedback::from_name(&v).ok_or(format!("unknown feedback {v}"))?;
            }
            "--free-running" => config.pacing = Pacing::FreeRunning,
            "--drop-frame" => faults.drop_frame = tick()?,
            "--corrupt-crc" => faults.corrupt_crc = tick()?,
            "--nan-force" => faults.nan_force = tick()?,
            "--go-silent" => faults.go_silent = tick()?,
            "--hang-up" => faults.hang_up = tick()?,
            "--idle-ms" => {
                let v = value()?;
                let ms = v
                    .parse()
                    .map_err(|_| format!("--idle-ms: not a number: {v}"))?;
                config.idle_timeout = Duration::from_millis(ms);
            }
            "--keep-on-stop" => config.exit_on_stop = false,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            _ => return Err(format!("unknown argument {arg}")),
        }
    }
    let sim = scenario::paper::<f64>(surface, feedback);
    let emulator = Emulator::new(&sim, config.with_faults(faults)).map_err(|e| e.to_string())?;
    let handle = emulator.spawn_pty().map_err(|e| e.to_string())?;
    println!("{}", handle.path());
    std::io::stdout().flush().map_err(|e| e.to_string())?;
    let report = handle.join();
    eprintln!("{report:?}");
    Ok(())
}
