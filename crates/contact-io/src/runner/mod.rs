//! The real-time loop: read (state) -> update -> write (command), paced by the host clock or
//! the backend, with deadline statistics, a watchdog, a stop request, and a safe end: on every
//! fault (and at every end) the rig is commanded zero torque, the run ends with a typed
//! [`RunEnd`] and the recording is finished.

pub mod pacing;
pub mod stats;
pub mod watchdog;

use crate::diagnostics::{Diagnostics, DiagnosticsKind, Timing};
pub use crate::diagnostics::{Phase, RunEnd};
use crate::hal::{Error as _, ErrorKind, Rig};
use crate::recorder::{Msg, Recorder, RecorderSummary, StateMsg};
use contact_core::controller::{Cause, Controller, Mode};
use contact_core::metrics::{Metrics, MetricsConfig, Report, Sample};
use contact_core::sim::{ForceProfile, SimConfig, TickRecord, Truth};
use core::fmt;
pub use pacing::LoopPacing;
use pacing::{release, wait_until, Clock};
use stats::TimingStats;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use watchdog::{Watchdog, WatchdogHook};

/// Runner settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunnerConfig {
    /// Control period, s.
    pub dt: f64,
    /// Ticks to run (`None`: until stopped or a fault).
    pub ticks: Option<u64>,
    /// The desired force f_d(t).
    pub force: ForceProfile<f64>,
    /// Who sets the rate.
    pub pacing: LoopPacing,
    /// Host pacing: busy-wait this long before each release instead of sleeping.
    pub spin: Duration,
    /// Stop after this many consecutive deadline misses (0: never).
    pub max_consecutive_misses: u32,
    /// Watchdog timeout (`None`: no watchdog).
    pub watchdog: Option<Duration>,
    /// A diagnostics message every this many ticks (0: only fault and final ones).
    pub diagnostics_every: u64,
    /// End the run when the controller latches [`Mode::Fault`] (a non-finite sensor value).
    pub stop_on_controller_fault: bool,
}

impl RunnerConfig {
    /// The run of a [`SimConfig`]: its period, length and f_d; unpaced.
    pub fn from_sim(config: &SimConfig<f64>) -> Self {
        Self {
            dt: config.dt,
            ticks: Some(config.ticks()),
            force: config.force,
            pacing: LoopPacing::Unpaced,
            spin: Duration::from_micros(150),
            max_consecutive_misses: 10,
            watchdog: None,
            diagnostics_every: 1000,
            stop_on_controller_fault: true,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Ticks completed (records produced).
    pub ticks: u64,
    /// How it ended.
    pub end: RunEnd,
    /// The error of the final zero-torque command, if it failed too.
    pub stop_error: Option<ErrorKind>,
    /// Deadline misses, period jitter and compute time.
    pub timing: Timing,
    /// Records the recorder dropped (queue full); 0 without a recorder.
    pub dropped_records: u64,
    /// The recorder's account, when recording.
    pub recording: Option<RecorderSummary>,
    /// The transition metrics of the run.
    pub report: Report<f64>,
}

/// Runs the loop.
pub struct Runner {
    config: RunnerConfig,
    metrics: Metrics<f64>,
    stop: Arc<AtomicBool>,
    hook: Option<WatchdogHook>,
}

impl fmt::Debug for Runner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Runner")
            .field("config", &self.config)
            .finish()
    }
}

fn nan_truth() -> Truth<f64> {
    Truth {
        theta: f64::NAN,
        omega: f64::NAN,
        alpha: f64::NAN,
        x: f64::NAN,
        f_e: f64::NAN,
        tau_a: f64::NAN,
        in_contact: false,
    }
}

impl Runner {
    /// A runner; validates the period and f_d.
    pub fn new(config: RunnerConfig) -> Result<Self, contact_core::Error> {
        use contact_core::Error;
        if !config.dt.is_finite() || !config.force.f_d.is_finite() {
            let param = if config.dt.is_finite() { "f_d" } else { "dt" };
            return Err(Error::NonFinite { param });
        }
        if config.dt <= 0.0 {
            return Err(Error::NotPositive { param: "dt" });
        }
        if config.force.f_d < 0.0 {
            return Err(Error::Negative { param: "f_d" });
        }
        let metrics = Metrics::new(MetricsConfig::new(config.force.f_d, config.dt))?;
        Ok(Self {
            config,
            metrics,
            stop: Arc::new(AtomicBool::new(false)),
            hook: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RunnerConfig {
        &self.config
    }

    /// Set this flag (from any thread, e.g. a Ctrl-C handler) to end the run cleanly.
    pub fn stop_handle(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// Use `stop` as the stop flag (e.g. one shared with a Ctrl-C handler).
    pub fn with_stop(mut self, stop: Arc<AtomicBool>) -> Self {
        self.stop = stop;
        self
    }

    /// Run `hook` from the watchdog thread the moment it trips (e.g. disable the amplifier
    /// through a second handle), before the loop regains control.
    pub fn with_watchdog_hook(mut self, hook: WatchdogHook) -> Self {
        self.hook = Some(hook);
        self
    }

    /// Run the loop over `rig` with `controller` until the configured ticks, a stop request or a
    /// fault; hand every tick to `sink` and to `recorder`. Always ends with `rig.stop()`.
    pub fn run<R: Rig>(
        &self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        recorder: Option<Recorder>,
        mut sink: impl FnMut(&TickRecord<f64>),
    ) -> RunSummary {
        let cfg = &self.config;
        let clock = cfg.pacing.resolve(rig.drives_clock());
        let period = Duration::from_secs_f64(cfg.dt);
        let period_ns = u64::try_from(period.as_nanos()).unwrap_or(u64::MAX);
        let mut stats = TimingStats::new();
        let mut metrics = self.metrics.clone();
        let watchdog = cfg
            .watchdog
            .and_then(|t| Watchdog::start(t, self.hook.clone()).ok());
        let dropped = |r: &Option<Recorder>| r.as_ref().map_or(0, Recorder::dropped);
        let start = Instant::now();
        let mut prev_start: Option<Instant> = None;
        let mut tick = 0u64;
        let mut t_last = 0.0;
        let mut next_diagnostics = match cfg.diagnostics_every {
            0 => u64::MAX,
            n => n,
        };
        let end = loop {
            if cfg.ticks.is_some_and(|n| tick >= n) {
                break RunEnd::Completed;
            }
            if self.stop.load(Ordering::Relaxed) {
                break RunEnd::Stopped { tick };
            }
            if clock == Clock::Host {
                wait_until(release(start, period_ns, tick), cfg.spin);
            }
            let released = Instant::now();
            let measurement = match rig.read() {
                Ok(m) => m,
                Err(e) => {
                    break RunEnd::Backend {
                        tick,
                        phase: Phase::Read,
                        kind: e.kind(),
                    }
                }
            };
            if watchdog.as_ref().is_some_and(Watchdog::tripped) {
                break RunEnd::Watchdog { tick };
            }
            // With the backend's clock the tick starts when its frame arrives.
            let tick_start = if clock == Clock::Backend {
                Instant::now()
            } else {
                released
            };
            if let Some(p) = prev_start {
                stats.period(tick_start - p, period);
            }
            prev_start = Some(tick_start);
            // Everything the backend knows about this tick, before `write` advances it.
            let t = rig.time().unwrap_or(tick as f64 * cfg.dt);
            let disturbance = rig.disturbance().unwrap_or(0.0);
            let truth = rig.truth();
            let energy = rig.energy();
            let force_desired = cfg.force.at(t);
            let output = controller.update(&measurement, force_desired);
            if let Err(e) = rig.write(output.command) {
                break RunEnd::Backend {
                    tick,
                    phase: Phase::Write,
                    kind: e.kind(),
                };
            }
            let record = TickRecord {
                tick,
                t,
                measurement,
                force_desired,
                disturbance,
                output,
                truth: truth.unwrap_or_else(nan_truth),
            };
            metrics.update(&Sample {
                t,
                force: measurement.force,
                force_desired,
                in_contact: truth.map_or(output.mode != Mode::Free, |s| s.in_contact),
                energy,
            });
            sink(&record);
            if let Some(r) = &recorder {
                r.try_record(Msg::State(StateMsg {
                    record,
                    has_truth: truth.is_some(),
                }));
                if let Some(event) = output.event {
                    r.try_record(Msg::Event { t, event });
                }
            }
            t_last = t;
            let done = Instant::now();
            let missed = match clock {
                Clock::Host => done > release(start, period_ns, tick + 1),
                Clock::Backend => done - tick_start > period,
                Clock::None => false,
            };
            let consecutive = stats.tick(done - tick_start, missed);
            if let Some(w) = &watchdog {
                w.feed();
            }
            tick += 1;
            if cfg.stop_on_controller_fault && output.mode == Mode::Fault {
                let cause = output.event.map_or(Cause::NonFiniteSensor, |e| e.cause);
                break RunEnd::ControllerFault {
                    tick: tick - 1,
                    cause,
                };
            }
            if recorder.as_ref().is_some_and(Recorder::failed) {
                break RunEnd::Recorder { tick: tick - 1 };
            }
            if cfg.max_consecutive_misses > 0 && consecutive >= cfg.max_consecutive_misses {
                break RunEnd::DeadlineMisses {
                    tick: tick - 1,
                    consecutive,
                };
            }
            if tick == next_diagnostics {
                next_diagnostics = next_diagnostics.saturating_add(cfg.diagnostics_every);
                if let Some(r) = &recorder {
                    r.try_record(Msg::Diagnostics(Diagnostics {
                        tick,
                        t,
                        kind: DiagnosticsKind::Periodic,
                        timing: stats.timing(),
                        dropped: r.dropped(),
                        end: None,
                        stop_error: None,
                    }));
                }
            }
        };
        // Zero torque on every end, fault or not.
        let stop_error = rig.stop().err().map(|e| e.kind());
        drop(watchdog);
        let timing = stats.timing();
        let diagnostics = |kind| Diagnostics {
            tick,
            t: t_last,
            kind,
            timing,
            dropped: dropped(&recorder),
            end: Some(end),
            stop_error,
        };
        if end.is_fault() {
            if let Some(r) = &recorder {
                r.try_record(Msg::Diagnostics(diagnostics(DiagnosticsKind::Fault)));
            }
        }
        let last = Msg::Diagnostics(diagnostics(DiagnosticsKind::Final));
        let recording = recorder.map(|r| r.finish_with(Some(last)));
        RunSummary {
            ticks: tick,
            end,
            stop_error,
            timing,
            dropped_records: recording.as_ref().map_or(0, |r| r.dropped),
            recording,
            report: metrics.report(),
        }
    }
}
