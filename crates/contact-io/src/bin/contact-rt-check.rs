//! Can this host hold the control period? Measures, in about a minute, the wake-up latency of
//! a bare timer thread and of contact-io's loop with its own threads (the recorder's writer,
//! the watchdog), runs cyclictest beside them when it is installed, and prints a verdict with
//! the numbers and the setting most likely to help (`docs/realtime.md`, "Checking a host").
//!
//! ```text
//! contact-rt-check [--seconds S] [--cpu N] [--writer-cpu N] [--priority P] [--period-us US]
//! ```

use clap::Parser;
use contact_core::scenario::{paper, Surface};
use contact_io::realtime::{self, Realtime, RealtimeConfig, RealtimeStatus, Refusal};
use contact_io::recorder::run_metadata;
use contact_io::runner::stats::Histogram;
use contact_io::{
    config_json, controller_for, LoopPacing, RecorderOptions, Runner, RunnerConfig, SimRig,
};
use rustix::thread::{clock_nanosleep_absolute, ClockId};
use rustix::time::{clock_gettime, Timespec};
use std::process::{Command, ExitCode};
use std::time::Duration;

/// Check whether this host can hold a real-time control period: the wake-up latency of a bare
/// timer thread, of contact-io's loop with its threads, and of cyclictest when installed.
#[derive(Debug, Parser)]
// Negative numbers parse as values, so that `--seconds -1` is refused naming the flag.
#[command(name = "contact-rt-check", version, allow_negative_numbers = true)]
struct Args {
    /// Total measuring time, s, shared by the phases (a third each with cyclictest, half
    /// each without).
    #[arg(long, default_value_t = 45.0, value_parser = positive_seconds)]
    seconds: f64,
    /// Pin the measured threads to this CPU (default: the last CPU when there are two or more).
    #[arg(long, value_name = "N")]
    cpu: Option<usize>,
    /// Pin the loop's recorder writer to this CPU (default: CPU 0 when the loop is pinned
    /// elsewhere).
    #[arg(long, value_name = "N")]
    writer_cpu: Option<usize>,
    /// SCHED_FIFO priority of the measured threads.
    #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(u8).range(1..=99))]
    priority: u8,
    /// The control period, us.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(100..=100_000))]
    period_us: u64,
}

/// A finite, positive number of seconds.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!("must be a positive number of seconds, got {text}")),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match check(&args) {
        Ok(Verdict::Holds | Verdict::Marginal) => ExitCode::SUCCESS,
        Ok(Verdict::DoesNotHold) => ExitCode::from(3),
        Err(e) => {
            eprintln!("contact-rt-check: {e}");
            ExitCode::FAILURE
        }
    }
}

/// What one phase measured: wake-up latencies (ns) and the periods they overran.
struct Phase {
    name: &'static str,
    latency: Histogram,
    /// Wake-ups (or, for the loop, ticks) later than one period.
    late: u64,
    /// Sleeps measured.
    count: u64,
    /// The loop: ticks run and ticks that missed their deadline (0 and 0 for the others).
    ticks: u64,
    misses: u64,
    /// Extra words (the loop's misses and lost periods).
    note: String,
}

impl Phase {
    fn line(&self) -> String {
        let us = |q: f64| self.latency.quantile(q) as f64 / 1e3;
        format!(
            "{}: wake-up latency p50/p99/p99.9/max {:.0}/{:.0}/{:.0}/{:.0} us over {} wake-ups, {} ({:.3} %) later than one period{}",
            self.name,
            us(0.5),
            us(0.99),
            us(0.999),
            self.latency.max() as f64 / 1e3,
            self.count,
            self.late,
            100.0 * self.late as f64 / self.count.max(1) as f64,
            self.note
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Holds,
    Marginal,
    DoesNotHold,
}

impl Verdict {
    fn name(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Marginal => "marginal",
            Verdict::DoesNotHold => "does not hold",
        }
    }
}

fn now_ns() -> u64 {
    let t = clock_gettime(ClockId::Monotonic);
    (t.tv_sec as u64).wrapping_mul(1_000_000_000) + t.tv_nsec as u64
}

/// cyclictest's measurement from a thread of our own: absolute sleeps one period apart, each
/// wake-up's latency recorded, the periods a late wake-up overran skipped.
fn bare_timer(config: RealtimeConfig, period_ns: u64, seconds: f64) -> Result<Phase, String> {
    std::thread::Builder::new()
        .name("contact-rt-check".into())
        .spawn(move || {
            let (status, restore) = realtime::apply(&config).map_err(|e| e.to_string())?;
            let mut latency = Histogram::new();
            let (mut late, mut count) = (0u64, 0u64);
            let start = now_ns();
            let end = start + (seconds * 1e9) as u64;
            let mut next = start + period_ns;
            while next < end {
                let ts = Timespec {
                    tv_sec: (next / 1_000_000_000) as _,
                    tv_nsec: (next % 1_000_000_000) as _,
                };
                let _ = clock_nanosleep_absolute(ClockId::Monotonic, &ts);
                let now = now_ns();
                let l = now.saturating_sub(next);
                latency.record(l);
                count += 1;
                late += u64::from(l >= period_ns);
                next += period_ns;
                while next < now {
                    next += period_ns;
                }
            }
            restore.restore();
            let _ = status;
            Ok(Phase {
                name: "bare timer thread",
                latency,
                late,
                count,
                ticks: 0,
                misses: 0,
                note: String::new(),
            })
        })
        .map_err(|e| format!("cannot start the timer thread: {e}"))?
        .join()
        .map_err(|_| "the timer thread panicked".to_string())?
}

/// The paper's steel run in contact-io's runner, host-paced at the period, recorded (the
/// writer thread) and watched (the watchdog thread), for `seconds`.
fn the_loop(
    config: RealtimeConfig,
    writer_cpu: Option<usize>,
    period_ns: u64,
    seconds: f64,
) -> Result<(Phase, RealtimeStatus), String> {
    let mut cfg = paper::<f64>(
        Surface::Steel,
        contact_core::controller::Feedback::AccelVelocity,
    );
    cfg.dt = period_ns as f64 * 1e-9;
    let mut rc = RunnerConfig::from_sim(&cfg);
    rc.pacing = LoopPacing::HostClock;
    rc.ticks = Some((seconds * 1e9 / period_ns as f64).round().max(1.0) as u64);
    rc.max_consecutive_misses = 0;
    rc.watchdog = Some(Duration::from_millis(50));
    rc.realtime = config;
    let dir = std::env::temp_dir().join(format!("contact-rt-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("check.mcap");
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(
            cfg.dt,
            &[("scenario", "steel/accel_velocity".into())],
        ))
        .writer_cpu(writer_cpu)
        .create(&path)
        .map_err(|e| e.to_string());
    let result = recorder.and_then(|recorder| {
        let runner = Runner::new(rc).map_err(|e| e.to_string())?;
        let mut rig = SimRig::new(&cfg).map_err(|e| e.to_string())?;
        let mut controller = controller_for(&cfg).map_err(|e| e.to_string())?;
        runner
            .run_simulated(&mut rig, &mut controller, Some(recorder), |_| {})
            .map_err(|e| e.to_string())
    });
    let _ = std::fs::remove_dir_all(&dir);
    let s = result?;
    // The loop measures from its wake-up point (the release less the spin); a wake-up later
    // than one period from it is what cyclictest calls late.
    let latency = s.wakeup_histogram;
    let late = latency
        .bins()
        .filter(|&(ns, _)| ns >= period_ns)
        .map(|(_, c)| c)
        .sum();
    let writer = writer_cpu.map_or(String::new(), |c| format!(", writer on CPU {c}"));
    let phase = Phase {
        name: "the loop with its threads",
        count: latency.count(),
        latency,
        late,
        ticks: s.ticks,
        misses: s.timing.deadline_misses,
        note: format!(
            "; {} of {} ticks missed their deadline, {} periods lost (recorder and watchdog on{writer})",
            s.timing.deadline_misses, s.ticks, s.timing.lost_periods
        ),
    };
    Ok((phase, s.realtime))
}

/// cyclictest with the same policy, priority, CPU and period, when installed.
fn cyclictest(args: &Args, cpu: Option<usize>, seconds: f64) -> Result<Option<Phase>, String> {
    let mut cmd = Command::new("cyclictest");
    cmd.args(["-m", "-q", "-t1", "-h", "100000"])
        .arg(format!("-p{}", args.priority))
        .arg(format!("-i{}", args.period_us))
        .arg(format!("-D{}", seconds.ceil().max(1.0) as u64));
    if let Some(c) = cpu {
        cmd.arg(format!("-a{c}"));
    }
    let out = match cmd.output() {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cyclictest: {e}")),
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let mut latency = Histogram::new();
    let (mut late, mut overflows, mut max_us) = (0u64, 0u64, 0u64);
    for line in text.lines() {
        let mut w = line.split_whitespace();
        if let Some(rest) = line.strip_prefix("# Histogram Overflows:") {
            overflows = rest.trim().parse().unwrap_or(0);
        } else if let Some(rest) = line.strip_prefix("# Max Latencies:") {
            max_us = rest.trim().parse().unwrap_or(0);
        } else if let (Some(a), Some(b), None) = (w.next(), w.next(), w.next()) {
            if let (Ok(us), Ok(n)) = (a.parse::<u64>(), b.parse::<u64>()) {
                for _ in 0..n {
                    latency.record(us * 1000);
                }
                if us >= args.period_us {
                    late += n;
                }
            }
        }
    }
    for _ in 0..overflows {
        latency.record(max_us * 1000);
    }
    late += overflows;
    if latency.count() == 0 {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!("cyclictest gave no histogram: {}", err.trim()));
    }
    Ok(Some(Phase {
        name: "cyclictest",
        count: latency.count(),
        latency,
        late,
        ticks: 0,
        misses: 0,
        note: String::new(),
    }))
}

/// What the kernel says about its preemption model.
fn preemption() -> (bool, String) {
    let version = std::fs::read_to_string("/proc/sys/kernel/version").unwrap_or_default();
    let rt = std::fs::read_to_string("/sys/kernel/realtime").is_ok_and(|s| s.trim() == "1");
    let cmdline = std::fs::read_to_string("/proc/cmdline").unwrap_or_default();
    let dynamic = std::fs::read_to_string("/sys/kernel/debug/sched/preempt").ok();
    if rt || version.contains("PREEMPT_RT") {
        return (true, "PREEMPT_RT".into());
    }
    if let Some(mode) = dynamic {
        // "none voluntary (full) lazy": the mode in force is in parentheses.
        let current = mode
            .split_whitespace()
            .find(|w| w.starts_with('('))
            .map(|w| w.trim_matches(|c| c == '(' || c == ')').to_string())
            .unwrap_or_else(|| mode.trim().to_string());
        return (current == "full", format!("dynamic, {current}"));
    }
    if let Some(p) = cmdline
        .split_whitespace()
        .find(|w| w.starts_with("preempt="))
    {
        return (
            p == "preempt=full",
            format!("dynamic, {p} on the command line"),
        );
    }
    if version.contains("PREEMPT_DYNAMIC") {
        return (
            false,
            "dynamic, mode not readable (/sys/kernel/debug/sched/preempt)".into(),
        );
    }
    if version.contains("PREEMPT ") || version.ends_with("PREEMPT") {
        return (true, "full".into());
    }
    (false, "none or voluntary".into())
}

fn isolated_cpus() -> String {
    std::fs::read_to_string("/sys/devices/system/cpu/isolated")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// The verdict from the loop's figures: the share of ticks that missed and how the wake-up
/// tail compares with the spin that absorbs it.
fn verdict(loop_phase: &Phase, spin_ns: u64) -> Verdict {
    let missed = loop_phase.misses as f64 / loop_phase.ticks.max(1) as f64;
    let p999 = loop_phase.latency.quantile(0.999);
    if missed <= 1e-4 && p999 <= spin_ns {
        Verdict::Holds
    } else if missed <= 1e-3 {
        Verdict::Marginal
    } else {
        Verdict::DoesNotHold
    }
}

fn check(args: &Args) -> Result<Verdict, String> {
    let ncpu = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = args.cpu.or((ncpu >= 2).then(|| ncpu - 1));
    let writer_cpu = args
        .writer_cpu
        .or(cpu.filter(|&c| c != 0 && ncpu >= 2).map(|_| 0));
    let config = RealtimeConfig {
        priority: args.priority,
        cpu,
        ..RealtimeConfig::new(Realtime::BestEffort)
    };
    let has_cyclictest = Command::new("cyclictest").arg("--help").output().is_ok();
    let share = args.seconds / if has_cyclictest { 3.0 } else { 2.0 };
    let period_ns = args.period_us * 1000;
    let (preemptible, preempt_text) = preemption();
    let isolated = isolated_cpus();
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").unwrap_or_default();
    println!(
        "contact-rt-check: can this host hold a {} us period? ({share:.1} s per phase)",
        args.period_us
    );
    println!(
        "host: Linux {}, {ncpu} CPUs, kernel preemption: {preempt_text}, isolated CPUs: {}, load average {}",
        kernel.trim(),
        if isolated.is_empty() { "none" } else { &isolated },
        std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let bare = bare_timer(config, period_ns, share)?;
    let (looped, status) = the_loop(config, writer_cpu, period_ns, share)?;
    println!("policy: {status}");
    println!("{}", bare.line());
    println!("{}", looped.line());
    let ct = cyclictest(args, cpu, share)?;
    match &ct {
        Some(c) => println!("{}", c.line()),
        None => println!("cyclictest: not installed (rt-tests: apt-get install rt-tests)"),
    }
    let (misses, ticks) = (looped.misses, looped.ticks);
    let spin_ns = u64::try_from(RunnerConfig::DEFAULT_SPIN.as_nanos()).unwrap_or(u64::MAX);
    let v = verdict(&looped, spin_ns);
    println!(
        "verdict: {} ({misses} of {ticks} ticks missed their deadline; the loop's p99.9 wake-up latency {:.0} us against its {:.0} us spin)",
        v.name(),
        looped.latency.quantile(0.999) as f64 / 1e3,
        spin_ns as f64 / 1e3
    );
    println!(
        "most likely to help: {}",
        advice(
            &status,
            &bare,
            &looped,
            ct.as_ref(),
            preemptible,
            &isolated,
            cpu,
            v
        )
    );
    Ok(v)
}

/// The one setting most likely to help, from what was refused and what was measured.
#[allow(clippy::too_many_arguments)]
fn advice(
    status: &RealtimeStatus,
    bare: &Phase,
    looped: &Phase,
    ct: Option<&Phase>,
    preemptible: bool,
    isolated: &str,
    cpu: Option<usize>,
    v: Verdict,
) -> String {
    if let Some(r) = status.refusals().next() {
        return match r {
            Refusal::Priority { .. } | Refusal::LockMemory { .. } => format!(
                "capabilities: {r}. Grant them with `sudo setcap cap_sys_nice,cap_ipc_lock+ep <binary>` or an rtprio and memlock entry in /etc/security/limits.conf"
            ),
            Refusal::Affinity { .. } => format!("a CPU that exists: {r} (--cpu)"),
        };
    }
    if v == Verdict::Holds {
        return "nothing: keep the loop on its CPU (--cpu) and the writer beside it (--writer-cpu)"
            .into();
    }
    let p99 = |p: &Phase| p.latency.quantile(0.99).max(1);
    // The loop far behind the bare thread: its own threads share the CPU.
    if looped.late > 2 * bare.late.max(1) && p99(looped) > 2 * p99(bare) {
        return "the loop's threads off the control CPU: --writer-cpu on another CPU than --cpu"
            .into();
    }
    if cpu.is_none() {
        return "--cpu N (and --writer-cpu M on another CPU): the control thread on a CPU of its own"
            .into();
    }
    if !preemptible {
        let floor = ct.map_or(String::new(), |c| {
            format!(
                " (cyclictest, the same measurement, sees {} late wake-ups here: the tail is the machine's)",
                c.late
            )
        });
        return format!(
            "a preemptible kernel (PREEMPT_RT, or preempt=full on a PREEMPT_DYNAMIC kernel): this one lets a task inside the kernel delay the control thread's wake-up{floor}"
        );
    }
    let c = cpu.map_or("N".into(), |c| c.to_string());
    if !isolated.split(',').any(|s| s == c) {
        return format!(
            "isolcpus={c} nohz_full={c} irqaffinity=0 on the kernel command line (and the unbound workqueues' mask, /sys/devices/virtual/workqueue/cpumask, without CPU {c}): keep other tasks, interrupts, kernel workers and the tick off CPU {c}"
        );
    }
    "dedicated hardware: with a preemptible kernel and an isolated CPU the remaining tail is the platform's (a hypervisor, SMIs)".into()
}
