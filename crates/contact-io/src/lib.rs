//! # contact-io
//!
//! The host side of contact-rs, around the contact-core controller of Xu, Han and Tso (2000):
//!
//! - [`hal`]: the [`hal::Rig`] trait a real rig implements (read the sensors, write the
//!   command, stop), in embedded-hal's style: every method fallible, a `#[non_exhaustive]`
//!   [`hal::ErrorKind`]. The loop is read (state) -> update -> write (command).
//! - [`sim`]: the contact-core plant as a rig, plus the [`sim::Simulated`] capability (ground
//!   truth, energy, disturbance) that [`Runner::run_simulated`] records; a run through the
//!   runner equals [`contact_core::sim::Simulation`] bit for bit.
//! - [`runner`]: the real-time loop: host-clock pacing with absolute deadlines, or the
//!   backend's clock; deadline, jitter and compute-time statistics; watchdog; stop request; on
//!   every fault zero torque, a typed [`RunEnd`] and a finished recording.
//! - [`realtime`]: `SCHED_FIFO`, locked memory, CPU affinity and a pre-faulted stack for the
//!   control thread, enforced or best effort, and a report of what was granted.
//! - [`diagnostics`]: how a run ended and its timing figures, shared by runner and recorder.
//! - [`recorder`]: every run to MCAP (zstd chunks, JSON Schema, wall-clock log times), written
//!   off the control thread through a wait-free ring; [`reader`] reads it back.
//! - `live` (feature `live`): the recorded channels streamed to Foxglove over WebSocket, fed
//!   from the writer thread.
//! - `serial` (feature `serial`): the serial backend, a rig device over the wire protocol
//!   (`wire`, the contact-wire codec); `emulator` is such a device on a pseudo-terminal.
//! - `fault` (feature `fault`): fault injection for tests.
//! - `cli` (feature `cli`): the command-line values of contact-io's programs.
//!
//! [`run_simulation`] ties them together for examples and the Python bindings. Without
//! features the library is the host simulation, the runner and the recorder; the default
//! features `serial` and `cli` add what the programs (`contact-emulator`, `record_run`) need.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "cli")]
pub mod cli;
pub mod config;
pub mod diagnostics;
#[cfg(feature = "serial")]
pub mod emulator;
#[cfg(feature = "fault")]
pub mod fault;
pub mod hal;
#[cfg(feature = "live")]
pub mod live;
pub mod reader;
pub mod realtime;
pub mod recorder;
pub mod runner;
#[cfg(feature = "serial")]
pub mod serial;
pub mod sim;
#[cfg(feature = "serial")]
pub use contact_wire as wire;

pub use config::config_json;
pub use diagnostics::RunEnd;
pub use reader::{read_run, RecordedRun};
pub use recorder::{Recorder, RecorderOptions};
pub use runner::{LoopPacing, RunSummary, Runner, RunnerConfig};
pub use sim::SimRig;

use contact_core::controller::{Controller, ModeEvent};
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, TickRecord};
use std::fmt;
use std::path::Path;
#[cfg(feature = "cli")]
use std::sync::atomic::{AtomicBool, Ordering};
#[cfg(feature = "cli")]
use std::sync::Arc;

/// The most memory the traces kept by one run, or by one call of the Python package
/// (`simulate`, or every run of a traced `sweep`), may hold, bytes: 4 GiB. The one budget that
/// the programs' command lines (`cli`, feature `cli`) and the Python bindings check before
/// anything is allocated.
pub const MAX_TRACE_BYTES: u64 = 4 << 30;

/// A byte count for people, in binary units with one decimal (`4.0 GiB`, `1.8 TiB`): how the
/// refusals of a trace above [`MAX_TRACE_BYTES`] (the programs' and the Python bindings') say
/// what it would need.
///
/// ```
/// use contact_io::{human_bytes, MAX_TRACE_BYTES};
///
/// assert_eq!(human_bytes(512.0), "512.0 B");
/// assert_eq!(human_bytes(MAX_TRACE_BYTES as f64), "4.0 GiB");
/// assert_eq!(human_bytes(113e12), "102.8 TiB");
/// ```
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut x = bytes;
    for unit in UNITS {
        if x < 1024.0 {
            return format!("{x:.1} {unit}");
        }
        x /= 1024.0;
    }
    format!("{bytes:.3e} B")
}

/// An error of a contact-io operation.
#[derive(Debug)]
#[non_exhaustive]
pub enum IoError {
    /// The configuration is invalid (names the field).
    Config(contact_core::Error),
    /// The recording could not be started.
    Record(recorder::RecordError),
    /// A recording could not be read.
    Read(reader::ReadError),
    /// The Ctrl-C handler could not be installed.
    #[cfg(feature = "cli")]
    Signal(String),
    /// The run could not start (real-time policy refused, watchdog thread).
    Start(runner::StartError),
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IoError::Config(e) => write!(f, "invalid configuration: {e}"),
            IoError::Record(e) => e.fmt(f),
            IoError::Read(e) => e.fmt(f),
            #[cfg(feature = "cli")]
            IoError::Signal(e) => write!(f, "cannot install the Ctrl-C handler: {e}"),
            IoError::Start(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            IoError::Config(e) => Some(e),
            IoError::Record(e) => Some(e),
            IoError::Read(e) => Some(e),
            #[cfg(feature = "cli")]
            IoError::Signal(_) => None,
            IoError::Start(e) => Some(e),
        }
    }
}

impl From<contact_core::Error> for IoError {
    fn from(e: contact_core::Error) -> Self {
        IoError::Config(e)
    }
}

impl From<recorder::RecordError> for IoError {
    fn from(e: recorder::RecordError) -> Self {
        IoError::Record(e)
    }
}

impl From<runner::StartError> for IoError {
    fn from(e: runner::StartError) -> Self {
        IoError::Start(e)
    }
}

impl From<reader::ReadError> for IoError {
    fn from(e: reader::ReadError) -> Self {
        IoError::Read(e)
    }
}

/// The outcome of [`run_simulation`].
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutput {
    /// Every tick.
    pub trace: Vec<TickRecord<f64>>,
    /// The mode events, in order (at most [`RunnerConfig::max_events`]; the rest are counted
    /// in `summary.dropped_events`).
    pub events: Vec<ModeEvent>,
    /// How the run went (end reason, timing, recording).
    pub summary: RunSummary,
    /// The transition metrics (the same as `summary.report`).
    pub report: Report<f64>,
}

/// The controller of a [`SimConfig`], as [`contact_core::sim::Simulation`] builds it.
pub fn controller_for(config: &SimConfig<f64>) -> Result<Controller<f64>, contact_core::Error> {
    config.build_controller()
}

/// Simulate `config` through the traits and the runner (unpaced), optionally recording to
/// `record`. A recording path that cannot be created fails before the run.
pub fn run_simulation(
    config: &SimConfig<f64>,
    record: Option<&Path>,
) -> Result<RunOutput, IoError> {
    run_simulation_with(&RunnerConfig::from_sim(config), config, record)
}

/// [`run_simulation`] with explicit runner settings (pacing, watchdog, ...).
pub fn run_simulation_with(
    runner: &RunnerConfig,
    config: &SimConfig<f64>,
    record: Option<&Path>,
) -> Result<RunOutput, IoError> {
    let mut rig = SimRig::new(config)?;
    let mut controller = controller_for(config)?;
    let runner = Runner::new(*runner)?;
    let recorder = match record {
        Some(path) => Some(
            RecorderOptions::new(config_json(config))
                .run_metadata(recorder::run_metadata(config.dt, &[]))
                .create(path)?,
        ),
        None => None,
    };
    // Preallocated, so the sink never allocates on the tick path.
    let mut trace = Vec::with_capacity(usize::try_from(config.ticks()).unwrap_or(0));
    let summary = runner.run_simulated(&mut rig, &mut controller, recorder, |r| {
        trace.push(*r);
    })?;
    let report = summary.report;
    Ok(RunOutput {
        trace,
        events: summary.events.clone(),
        summary,
        report,
    })
}

/// A stop flag set by Ctrl-C (SIGINT/SIGTERM), for [`Runner::with_stop`]. Installs the
/// process-wide handler, so call it once.
#[cfg(feature = "cli")]
pub fn stop_on_ctrl_c() -> Result<Arc<AtomicBool>, IoError> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = Arc::clone(&stop);
    ctrlc::set_handler(move || s.store(true, Ordering::SeqCst))
        .map_err(|e| IoError::Signal(e.to_string()))?;
    Ok(stop)
}
