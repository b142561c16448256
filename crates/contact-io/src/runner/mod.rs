//! The real-time loop: read (state) -> update -> write (command), paced by the host clock or
//! the backend, with deadline statistics, a watchdog, a stop request, and a safe end: on every
//! fault (and at every end) the rig is commanded zero torque, the run ends with a typed
//! [`RunEnd`] and the recording is finished.
//!
//! A run has three steps: [`Runner::run`] starts (watchdog, real-time policy: either failure
//! is a typed [`StartError`] before the first tick), runs the ticks, then finishes (zero
//! torque, diagnostics, the recording closed). On a clock-paced run a tick makes no system
//! call and takes no lock apart from the pacing sleep: the clock is read through the vDSO, the
//! recorder hand-off is a wait-free ring, the watchdog is fed with one atomic increment.

pub mod counters;
pub mod pacing;
pub mod stats;
pub mod watchdog;

use crate::diagnostics::{Diagnostics, DiagnosticsKind, Timing};
pub use crate::diagnostics::{Phase, RunEnd};
use crate::hal::{Error as _, ErrorKind, Rig};
use crate::realtime::{self, RealtimeConfig, RealtimeError, RealtimeStatus};
use crate::recorder::{Msg, Recorder, RecorderSummary, StateMsg};
use crate::sim::Simulated;
use contact_core::controller::{Cause, Controller, Mode, ModeEvent};
use contact_core::metrics::{EnergyTerms, Metrics, MetricsConfig, Report, Sample};
use contact_core::sim::{ForceProfile, SimConfig, TickRecord, Truth};
use core::fmt;
use counters::ThreadCounters;
pub use pacing::LoopPacing;
use pacing::{now_ns, release, wait_until, Clock};
use stats::{Histogram, TimingStats, Wakeup};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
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
    /// Host pacing: spin on the clock this long before each release instead of sleeping
    /// (default [`RunnerConfig::DEFAULT_SPIN`]). A wake-up later than the spin starts the tick
    /// late; [`RunSummary::wakeup`] measures the latencies to choose it from.
    pub spin: Duration,
    /// Stop after this many consecutive deadline misses (0: never).
    pub max_consecutive_misses: u32,
    /// Watchdog timeout (`None`: no watchdog).
    pub watchdog: Option<Duration>,
    /// A diagnostics message every this many ticks (0: only fault and final ones).
    pub diagnostics_every: u64,
    /// End the run when the controller latches [`Mode::Fault`] (a non-finite sensor value).
    pub stop_on_controller_fault: bool,
    /// Real-time scheduling of the control thread (the thread that calls [`Runner::run`]).
    pub realtime: RealtimeConfig,
    /// Mode events kept in [`RunSummary::events`] (preallocated; beyond it events are counted
    /// as dropped from the list, never allocated on the tick path).
    pub max_events: usize,
}

impl RunnerConfig {
    /// The default [`RunnerConfig::spin`].
    pub const DEFAULT_SPIN: Duration = Duration::from_micros(250);

    /// The run of a [`SimConfig`]: its period, length and f_d; unpaced.
    pub fn from_sim(config: &SimConfig<f64>) -> Self {
        Self {
            dt: config.dt,
            ticks: Some(config.ticks()),
            force: config.force,
            pacing: LoopPacing::Unpaced,
            spin: Self::DEFAULT_SPIN,
            max_consecutive_misses: 10,
            watchdog: None,
            diagnostics_every: 1000,
            stop_on_controller_fault: true,
            realtime: RealtimeConfig::off(),
            max_events: 1024,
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
    /// The pacing sleep's wake-up latency (host-clock pacing only; `count` 0 otherwise).
    pub wakeup: Wakeup,
    /// Every pacing sleep's wake-up latency, ns (what [`RunSummary::wakeup`] summarises), to
    /// compare with another tool's histogram or to add up over runs.
    pub wakeup_histogram: Histogram,
    /// The control thread's page faults and context switches from the first tick to the
    /// last (`None` without `/proc`).
    pub thread: Option<ThreadCounters>,
    /// Records the recorder dropped (ring full on a clock-paced run); 0 without a recorder and
    /// on unpaced runs, which wait for the writer instead.
    pub dropped_records: u64,
    /// The mode events, in order (at most [`RunnerConfig::max_events`]).
    pub events: Vec<ModeEvent>,
    /// Mode events beyond [`RunnerConfig::max_events`], not in `events`.
    pub dropped_events: u64,
    /// The real-time policy and what the control thread got.
    pub realtime: RealtimeStatus,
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
    watchdog_stack: usize,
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
        // The pacing clock counts whole nanoseconds of a `Duration`.
        if Duration::try_from_secs_f64(config.dt).is_err() {
            return Err(Error::OutOfRange { param: "dt" });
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
            watchdog_stack: watchdog::DEFAULT_STACK,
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

    /// Give the watchdog thread a stack of `bytes` (default 64 KiB).
    pub fn with_watchdog_stack(mut self, bytes: usize) -> Self {
        self.watchdog_stack = bytes;
        self
    }

    /// Run the loop over `rig` with `controller` until the configured ticks, a stop request or a
    /// fault; hand every tick to `sink` and to `recorder`. Always ends with `rig.stop()`.
    ///
    /// A rig knows no ground truth: the records carry NaN truth, the disturbance reads 0 and
    /// the metrics take contact from the controller's mode. A simulated backend runs through
    /// [`Runner::run_simulated`] instead.
    ///
    /// Fails before the first tick (with the recording abandoned: its path untouched) if the
    /// watchdog thread cannot start or [`crate::realtime::Realtime::Enforce`] is refused.
    pub fn run<R: Rig>(
        &self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        recorder: Option<Recorder>,
        sink: impl FnMut(&TickRecord<f64>),
    ) -> Result<RunSummary, StartError> {
        self.run_observed(rig, controller, recorder, sink, |_| None)
    }

    /// [`Runner::run`] over a simulated backend: each tick also records the backend's ground
    /// truth and disturbance, and the metrics take contact and the energy balance of eqs.
    /// (5)-(6) from it, as [`contact_core::sim::Simulation`] does; the report carries the
    /// backend's own contact counts at the end ([`Simulated::contact_truth`]), as
    /// `Simulation::report` does.
    pub fn run_simulated<R: Rig + Simulated>(
        &self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        recorder: Option<Recorder>,
        sink: impl FnMut(&TickRecord<f64>),
    ) -> Result<RunSummary, StartError> {
        let mut summary = self.run_observed(rig, controller, recorder, sink, |r| {
            Some(Observed {
                disturbance: r.disturbance(),
                truth: r.truth(),
                energy: r.energy(),
            })
        })?;
        if let Some(truth) = rig.contact_truth() {
            summary.report = summary.report.with_truth(truth);
        }
        Ok(summary)
    }

    /// The run of both entry points; `observe` reads what the backend knows beyond its sensors.
    fn run_observed<R: Rig>(
        &self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        mut recorder: Option<Recorder>,
        mut sink: impl FnMut(&TickRecord<f64>),
        observe: impl Fn(&R) -> Option<Observed>,
    ) -> Result<RunSummary, StartError> {
        let started = match self.start() {
            Ok(s) => s,
            Err(e) => {
                if let Some(r) = recorder {
                    r.abandon();
                }
                return Err(e);
            }
        };
        let clock = self.config.pacing.resolve(rig.drives_clock());
        let mut ticks = TickLoop::new(self, clock, started.realtime);
        if let Some(r) = &recorder {
            r.mark_start();
        }
        // Arm the watchdog: from here on, a tick that stalls trips it.
        if let Some(w) = &started.watchdog {
            w.feed();
        }
        let end = ticks.run(
            rig,
            controller,
            &mut recorder,
            &started,
            &mut sink,
            &observe,
        );
        let mut summary = self.finish(rig, ticks, end, recorder, started);
        // As `Simulation::report`: a faulted run's verdict is the fault.
        if let Some(e) = controller.fault() {
            summary.report = summary.report.with_fault(e.tick as f64 * self.config.dt);
        }
        Ok(summary)
    }

    /// Start the watchdog (at ordinary priority) and apply the real-time policy to this thread.
    fn start(&self) -> Result<Started, StartError> {
        let watchdog = match self.config.watchdog {
            Some(t) => Some(
                Watchdog::start_off_cpu(
                    t,
                    self.hook.clone(),
                    self.watchdog_stack,
                    self.config.realtime.cpu,
                )
                .map_err(StartError::Watchdog)?,
            ),
            None => None,
        };
        let (realtime, restore) =
            realtime::apply(&self.config.realtime).map_err(StartError::Realtime)?;
        Ok(Started {
            watchdog,
            realtime,
            restore,
        })
    }

    /// Zero torque, the last diagnostics, the recording finished, the thread's scheduling put
    /// back.
    fn finish<R: Rig>(
        &self,
        rig: &mut R,
        ticks: TickLoop,
        end: RunEnd,
        recorder: Option<Recorder>,
        started: Started,
    ) -> RunSummary {
        // Zero torque on every end, fault or not.
        let stop_error = rig.stop().err().map(|e| e.kind());
        let Started {
            watchdog, restore, ..
        } = started;
        drop(watchdog);
        restore.restore();
        let mut recorder = recorder;
        if end.is_fault() {
            if let Some(r) = recorder.as_mut() {
                let d = ticks.diagnostics(DiagnosticsKind::Fault, r, Some(end), stop_error);
                r.record_waiting(Msg::Diagnostics(d));
            }
        }
        let recording = recorder.map(|r| {
            let last = ticks.diagnostics(DiagnosticsKind::Final, &r, Some(end), stop_error);
            r.finish_with(Some(Msg::Diagnostics(last)))
        });
        RunSummary {
            ticks: ticks.tick,
            end,
            stop_error,
            timing: ticks.stats.timing(),
            wakeup: ticks.stats.wakeup(ticks.spin_ns),
            wakeup_histogram: ticks.stats.wakeup_histogram().clone(),
            thread: ticks.thread,
            dropped_records: recording.as_ref().map_or(0, |r| r.dropped),
            recording,
            report: ticks.metrics.report(),
            events: ticks.events,
            dropped_events: ticks.dropped_events,
            realtime: ticks.realtime,
        }
    }
}

/// A run that could not start: nothing ran, no command was written.
#[derive(Debug)]
#[non_exhaustive]
pub enum StartError {
    /// [`crate::realtime::Realtime::Enforce`] was refused.
    Realtime(RealtimeError),
    /// The watchdog thread could not be started.
    Watchdog(std::io::Error),
}

impl fmt::Display for StartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StartError::Realtime(e) => write!(f, "run not started: {e}"),
            StartError::Watchdog(e) => {
                write!(f, "run not started: cannot start the watchdog thread: {e}")
            }
        }
    }
}

impl std::error::Error for StartError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            StartError::Realtime(e) => Some(e),
            StartError::Watchdog(e) => Some(e),
        }
    }
}

/// What a simulated backend told the runner about a tick.
#[derive(Clone, Copy)]
struct Observed {
    disturbance: f64,
    truth: Truth<f64>,
    energy: Option<EnergyTerms<f64>>,
}

/// What [`Runner::start`] set up, undone by [`Runner::finish`].
struct Started {
    watchdog: Option<Watchdog>,
    realtime: RealtimeStatus,
    restore: realtime::Restore,
}

/// The loop's state across ticks.
struct TickLoop {
    config: RunnerConfig,
    clock: Clock,
    period_ns: u64,
    spin_ns: u64,
    start_ns: u64,
    /// The release the next host-paced tick waits for (ahead of `tick` by the lost periods).
    release_k: u64,
    prev_start: Option<u64>,
    stats: TimingStats,
    metrics: Metrics<f64>,
    tick: u64,
    t_last: f64,
    next_diagnostics: u64,
    events: Vec<ModeEvent>,
    dropped_events: u64,
    realtime: RealtimeStatus,
    stop: Arc<AtomicBool>,
    thread: Option<ThreadCounters>,
    /// The backend's late-command count already accounted for.
    late_seen: u64,
}

impl TickLoop {
    fn new(runner: &Runner, clock: Clock, realtime: RealtimeStatus) -> Self {
        let config = runner.config;
        // `Runner::new` has checked that `dt` is a representable span.
        let period = Duration::try_from_secs_f64(config.dt).unwrap_or(Duration::MAX);
        Self {
            config,
            clock,
            period_ns: u64::try_from(period.as_nanos()).unwrap_or(u64::MAX),
            spin_ns: u64::try_from(config.spin.as_nanos()).unwrap_or(u64::MAX),
            start_ns: now_ns(),
            release_k: 0,
            prev_start: None,
            stats: TimingStats::new(),
            metrics: runner.metrics.clone(),
            tick: 0,
            t_last: 0.0,
            next_diagnostics: match config.diagnostics_every {
                0 => u64::MAX,
                n => n,
            },
            events: Vec::with_capacity(config.max_events),
            dropped_events: 0,
            realtime,
            stop: Arc::clone(&runner.stop),
            thread: None,
            late_seen: 0,
        }
    }

    /// Ticks until one of them ends the run.
    fn run<R: Rig>(
        &mut self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        recorder: &mut Option<Recorder>,
        started: &Started,
        sink: &mut impl FnMut(&TickRecord<f64>),
        observe: &impl Fn(&R) -> Option<Observed>,
    ) -> RunEnd {
        let before = ThreadCounters::now();
        self.start_ns = now_ns();
        let end = loop {
            if let Err(end) = self.tick(rig, controller, recorder, started, sink, observe) {
                break end;
            }
        };
        self.thread = before.zip(ThreadCounters::now()).map(|(b, a)| a.since(&b));
        end
    }

    /// One tick: release, read, update, write, hand off, account; `Err` ends the run.
    fn tick<R: Rig>(
        &mut self,
        rig: &mut R,
        controller: &mut Controller<f64>,
        recorder: &mut Option<Recorder>,
        started: &Started,
        sink: &mut impl FnMut(&TickRecord<f64>),
        observe: &impl Fn(&R) -> Option<Observed>,
    ) -> Result<(), RunEnd> {
        let tick = self.tick;
        if self.config.ticks.is_some_and(|n| tick >= n) {
            return Err(RunEnd::Completed);
        }
        if self.stop.load(Ordering::Relaxed) {
            return Err(RunEnd::Stopped { tick });
        }
        let released = if self.clock == Clock::Host {
            let release = release(self.start_ns, self.period_ns, self.release_k);
            // The spin warms the recorder's next push up (its slot and flag), off the deadline.
            let wait = wait_until(release, self.spin_ns, || {
                if let Some(r) = recorder.as_mut() {
                    r.prepare();
                }
            });
            if let Some(woke) = wait.woke_ns {
                self.stats
                    .wakeup_ns(woke.saturating_sub(wait.wake_ns), woke > release);
            }
            wait.now_ns
        } else {
            now_ns()
        };
        let backend = |phase, e: R::Error| RunEnd::Backend {
            tick,
            phase,
            kind: e.kind(),
        };
        let measurement = rig.read().map_err(|e| backend(Phase::Read, e))?;
        if started.watchdog.as_ref().is_some_and(Watchdog::tripped) {
            return Err(RunEnd::Watchdog { tick });
        }
        // With the backend's clock the tick starts when its frame arrives.
        let tick_start = if self.clock == Clock::Backend {
            now_ns()
        } else {
            released
        };
        // An unpaced run has no period to keep: no jitter to report.
        if self.clock != Clock::None {
            if let Some(p) = self.prev_start {
                self.stats
                    .period_ns(tick_start.saturating_sub(p), self.period_ns);
            }
        }
        self.prev_start = Some(tick_start);
        // Everything the backend knows about this tick, before `write` advances it.
        let t = rig.time().unwrap_or(tick as f64 * self.config.dt);
        let observed = observe(rig);
        let disturbance = observed.map_or(0.0, |o| o.disturbance);
        let truth = observed.map(|o| o.truth);
        let energy = observed.and_then(|o| o.energy);
        let force_desired = self.config.force.at(t);
        let output = controller.update(&measurement, force_desired);
        rig.write(output.command)
            .map_err(|e| backend(Phase::Write, e))?;
        let record = TickRecord {
            tick,
            t,
            measurement,
            force_desired,
            disturbance,
            output,
            truth: truth.unwrap_or_else(nan_truth),
        };
        self.metrics.update(&Sample {
            t,
            force: measurement.force,
            force_desired,
            in_contact: truth.map_or(output.mode != Mode::Free, |s| s.in_contact),
            energy,
        });
        sink(&record);
        if let Some(event) = output.event {
            self.keep_event(event);
        }
        if let Some(r) = recorder.as_mut() {
            self.hand_off(
                r,
                Msg::State(StateMsg {
                    record,
                    has_truth: truth.is_some(),
                }),
            );
            if let Some(event) = output.event {
                self.hand_off(r, Msg::Event { t, event });
            }
        }
        self.t_last = t;
        self.account(rig, tick_start, started);
        self.tick += 1;
        self.check_end(output.mode, output.event, recorder.as_ref())?;
        self.periodic_diagnostics(recorder);
        Ok(())
    }

    /// Keep `event` in the preallocated list, or count it as dropped from the list.
    fn keep_event(&mut self, event: ModeEvent) {
        if self.events.len() < self.events.capacity() {
            self.events.push(event);
        } else {
            self.dropped_events += 1;
        }
    }

    /// Give `msg` to the recorder: never waiting on a clock-paced run (a full ring drops it),
    /// waiting for the writer on an unpaced one (nothing is dropped).
    #[inline]
    fn hand_off(&self, recorder: &mut Recorder, msg: Msg) {
        if self.clock == Clock::None {
            recorder.record_waiting(msg);
        } else {
            recorder.try_record(msg);
        }
    }

    /// Deadline and compute-time accounting, the next release chosen, and the watchdog fed.
    ///
    /// Host clock: a tick misses when it ends after the next release. The next tick then waits
    /// for the first release whose own deadline is still ahead: the releases in between are
    /// lost periods (counted, no tick runs for them), as cyclictest skips the periods a late
    /// wake-up overran. Running them back to back instead would send a burst of commands
    /// computed for instants already past, and count one stall of `n` periods as `n` misses.
    /// Backend clock: a tick misses when its compute time exceeds the period, or when the
    /// backend reports that a command reached the device too late for its period.
    fn account<R: Rig>(&mut self, rig: &R, tick_start: u64, started: &Started) {
        let done = now_ns();
        let missed = match self.clock {
            Clock::Host => {
                let next = self.release_k + 1;
                let missed = done > release(self.start_ns, self.period_ns, next);
                let mut resume = next;
                while done > release(self.start_ns, self.period_ns, resume + 1) {
                    resume += 1;
                }
                self.stats.lost_periods(resume - next);
                self.release_k = resume;
                missed
            }
            Clock::Backend => {
                let late = rig.late_commands().saturating_sub(self.late_seen);
                self.late_seen += late;
                self.stats.late_commands(late);
                late > 0 || done.saturating_sub(tick_start) > self.period_ns
            }
            Clock::None => false,
        };
        self.stats.tick_ns(done.saturating_sub(tick_start), missed);
        if let Some(w) = &started.watchdog {
            w.feed();
        }
    }

    /// A fault latched, the recording failed, or too many deadlines missed in a row.
    fn check_end(
        &self,
        mode: Mode,
        event: Option<ModeEvent>,
        recorder: Option<&Recorder>,
    ) -> Result<(), RunEnd> {
        let tick = self.tick - 1;
        if self.config.stop_on_controller_fault && mode == Mode::Fault {
            let cause = event.map_or(Cause::NonFiniteSensor, |e| e.cause);
            return Err(RunEnd::ControllerFault { tick, cause });
        }
        if recorder.is_some_and(Recorder::failed) {
            return Err(RunEnd::Recorder { tick });
        }
        let consecutive = self.stats.consecutive_misses();
        let limit = self.config.max_consecutive_misses;
        if limit > 0 && consecutive >= limit {
            return Err(RunEnd::DeadlineMisses { tick, consecutive });
        }
        Ok(())
    }

    /// A diagnostics message every `diagnostics_every` ticks.
    fn periodic_diagnostics(&mut self, recorder: &mut Option<Recorder>) {
        if self.tick != self.next_diagnostics {
            return;
        }
        self.next_diagnostics = self
            .next_diagnostics
            .saturating_add(self.config.diagnostics_every);
        if let Some(r) = recorder.as_mut() {
            let d = self.diagnostics(DiagnosticsKind::Periodic, r, None, None);
            self.hand_off(r, Msg::Diagnostics(d));
        }
    }

    fn diagnostics(
        &self,
        kind: DiagnosticsKind,
        recorder: &Recorder,
        end: Option<RunEnd>,
        stop_error: Option<ErrorKind>,
    ) -> Diagnostics {
        Diagnostics {
            tick: self.tick,
            t: self.t_last,
            kind,
            timing: self.stats.timing(),
            dropped: recorder.dropped(),
            dropped_events: self.dropped_events,
            realtime: self.realtime,
            end,
            stop_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_period_too_long_for_the_clock_is_refused_naming_dt() {
        let sim = contact_core::scenario::paper::<f64>(
            contact_core::scenario::Surface::Steel,
            contact_core::controller::Feedback::AccelVelocity,
        );
        let mut config = RunnerConfig::from_sim(&sim);
        config.dt = 1e20;
        assert_eq!(
            Runner::new(config).err(),
            Some(contact_core::Error::OutOfRange { param: "dt" })
        );
        config.dt = 1e-3;
        assert!(Runner::new(config).is_ok());
    }

    #[test]
    fn only_a_simulated_backend_records_truth_and_the_energy_balance() {
        let sim = contact_core::scenario::paper::<f64>(
            contact_core::scenario::Surface::Steel,
            contact_core::controller::Feedback::AccelVelocity,
        );
        let runner = Runner::new(RunnerConfig::from_sim(&sim)).unwrap();
        let (mut rig_trace, mut sim_trace) = (Vec::new(), Vec::new());
        // The same plant, once seen as a rig only and once with its `Simulated` capability.
        let mut rig = crate::SimRig::new(&sim).unwrap();
        let mut ctl = crate::controller_for(&sim).unwrap();
        let as_rig = runner
            .run(&mut rig, &mut ctl, None, |r| rig_trace.push(*r))
            .unwrap();
        let mut rig = crate::SimRig::new(&sim).unwrap();
        let mut ctl = crate::controller_for(&sim).unwrap();
        let simulated = runner
            .run_simulated(&mut rig, &mut ctl, None, |r| sim_trace.push(*r))
            .unwrap();
        assert_eq!(
            (as_rig.end, simulated.end),
            (RunEnd::Completed, RunEnd::Completed)
        );
        assert_eq!(rig_trace.len(), sim_trace.len());
        for (a, b) in rig_trace.iter().zip(&sim_trace) {
            // The loop is the same: the controller sees only the sensors.
            assert_eq!((a.measurement, a.output), (b.measurement, b.output));
            assert!(a.truth.theta.is_nan() && !a.truth.in_contact && a.disturbance == 0.0);
            assert!(b.truth.theta.is_finite());
        }
        assert!(sim_trace.iter().any(|r| r.truth.in_contact));
        assert!(as_rig.report.energy.is_none() && simulated.report.energy.is_some());
    }
}
