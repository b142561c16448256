//! A clock-paced tick makes no system call but its pacing sleep: the clock is read through the
//! vDSO, the recorder hand-off is a wait-free ring (no wake-up of the writer), the watchdog is
//! fed with an atomic. Shown by counting, with `strace -f -ff` (ptrace; root or
//! `kernel.yama.ptrace_scope` 0), every system call the control thread makes during a recorded,
//! watched, 1 kHz host-paced run of N ticks and of 2N ticks: the run's setup and teardown are
//! the same in both, so any call made per tick shows as N more. Only `clock_nanosleep` (the
//! pacing wait) may grow. The test runs itself as the traced child.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::recorder::run_metadata;
use contact_io::{
    config_json, controller_for, LoopPacing, RecorderOptions, RunEnd, Runner, RunnerConfig, SimRig,
};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const CHILD: &str = "CONTACT_SYSCALL_CHILD";
const BEGIN: &str = "/contact-syscalls-begin";
const END: &str = "/contact-syscalls-end";

/// The traced run: `ticks` at 1 kHz, recorded, with a watchdog and periodic diagnostics,
/// between two marker system calls (a `stat` of a path that does not exist).
fn traced_run(ticks: u64, dir: &Path) {
    let cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[]))
        .create(dir.join("run.mcap"))
        .unwrap();
    let rc = RunnerConfig {
        ticks: Some(ticks),
        pacing: LoopPacing::HostClock,
        max_consecutive_misses: 0,
        watchdog: Some(Duration::from_secs(5)),
        diagnostics_every: 50,
        ..RunnerConfig::from_sim(&cfg)
    };
    let runner = Runner::new(rc).unwrap();
    let mut rig = SimRig::new(&cfg).unwrap();
    let mut ctl = controller_for(&cfg).unwrap();
    let _ = std::fs::metadata(BEGIN);
    let s = runner
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |_| {})
        .unwrap();
    let _ = std::fs::metadata(END);
    assert_eq!(s.end, RunEnd::Completed);
}

#[test]
fn syscall_child() {
    if let (Ok(n), Ok(dir)) = (std::env::var(CHILD), std::env::var("CONTACT_SYSCALL_DIR")) {
        traced_run(n.parse().unwrap(), Path::new(&dir));
    }
}

/// System calls of the control thread between the markers, by name.
fn count(ticks: u64) -> BTreeMap<String, u64> {
    let dir = std::env::temp_dir().join(format!("contact-syscalls-{}-{ticks}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let status = Command::new("strace")
        .args(["-f", "-ff", "-qq", "-o"])
        .arg(dir.join("trace"))
        .arg("--")
        .arg(std::env::current_exe().unwrap())
        .args(["--exact", "syscall_child", "--test-threads=1"])
        .env(CHILD, ticks.to_string())
        .env("CONTACT_SYSCALL_DIR", &dir)
        .status()
        .expect("strace runs (scripts/test_all.sh installs it)");
    assert!(status.success(), "traced child failed: {status}");
    let mut found = None;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if !path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("trace")
        {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        if let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) {
            found = Some(text[b..e].to_string());
        }
    }
    let window = found.expect("a thread's trace holds both markers");
    let mut counts = BTreeMap::new();
    // Skip the rest of the BEGIN line; every later line is one call: `name(args) = ret`.
    for line in window.lines().skip(1) {
        let name: String = line
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() && line[name.len()..].starts_with('(') {
            *counts.entry(name).or_insert(0) += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    counts
}

#[test]
fn a_paced_tick_makes_no_system_call_but_the_pacing_sleep() {
    if std::env::var(CHILD).is_ok() {
        return;
    }
    let n = 400;
    let short = count(n);
    let long = count(2 * n);
    let get = |m: &BTreeMap<String, u64>, k: &str| m.get(k).copied().unwrap_or(0);
    let names: std::collections::BTreeSet<&String> = short.keys().chain(long.keys()).collect();
    for name in names {
        if name == "clock_nanosleep" {
            continue;
        }
        let (a, b) = (get(&short, name), get(&long, name));
        // Joins may or may not wait on a futex: a few either way, never one per tick.
        assert!(
            b <= a + 4,
            "{name}: {a} calls over {n} ticks, {b} over {} ({short:?} / {long:?})",
            2 * n
        );
    }
    // The pacing wait is there, at most once per tick (a late tick does not sleep).
    let sleeps = get(&long, "clock_nanosleep");
    let more = sleeps.saturating_sub(get(&short, "clock_nanosleep"));
    assert!(
        more > n / 2 && sleeps <= 2 * n + 4,
        "{sleeps} sleeps, {more} more"
    );
}
