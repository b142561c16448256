//! The real-time policy as the system grants or refuses it. The refusal is made real, not
//! simulated: the test thread drops `CAP_SYS_NICE` (capabilities are per thread) and the
//! process sets `RLIMIT_RTPRIO` to 0, so `SCHED_FIFO` is refused as it is for an ordinary user.
//! Where the test runs with `CAP_SYS_NICE` (root here and in CI), the granted case is checked
//! too: the control thread runs `SCHED_FIFO`, the recorder's writer thread does not, and the
//! caller's scheduling is put back after the run.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::realtime::{Realtime, RealtimeConfig, Refusal};
use contact_io::recorder::run_metadata;
use contact_io::runner::StartError;
use contact_io::{
    config_json, controller_for, LoopPacing, RecorderOptions, RunEnd, RunSummary, Runner,
    RunnerConfig, SimRig,
};
use rustix::process::{getrlimit, setrlimit, Resource, Rlimit};
use rustix::thread::{capabilities, set_capabilities, CapabilitySet};
use std::path::Path;

fn run(mode: Realtime, path: &Path, sink: impl FnMut(u64)) -> Result<RunSummary, StartError> {
    let cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[]))
        .create(path)
        .unwrap();
    let rc = RunnerConfig {
        ticks: Some(100),
        pacing: LoopPacing::HostClock,
        max_consecutive_misses: 0,
        realtime: RealtimeConfig {
            // Memory locking has its own limit (RLIMIT_MEMLOCK): keep this test about priority.
            lock_memory: false,
            ..RealtimeConfig::new(mode)
        },
        ..RunnerConfig::from_sim(&cfg)
    };
    let mut rig = SimRig::new(&cfg).unwrap();
    let mut ctl = controller_for(&cfg).unwrap();
    let mut sink = sink;
    Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |r| sink(r.tick))
}

/// Scheduling policy of a thread (`/proc/<pid>/task/<tid>/stat`, field 41): 0 other, 1 FIFO.
fn policy(stat: &str) -> u32 {
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    after.split(' ').nth(38).unwrap().parse().unwrap()
}

fn thread_policy(name: &str) -> Option<u32> {
    for t in std::fs::read_dir("/proc/self/task").unwrap() {
        let dir = t.unwrap().path();
        let comm = std::fs::read_to_string(dir.join("comm")).unwrap_or_default();
        if comm.trim() == name {
            return Some(policy(&std::fs::read_to_string(dir.join("stat")).unwrap()));
        }
    }
    None
}

fn own_policy() -> u32 {
    policy(&std::fs::read_to_string("/proc/thread-self/stat").unwrap())
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("contact-rt-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join("run.mcap")
}

#[test]
fn refused_real_time_is_a_typed_error_under_enforce_and_reported_under_best_effort() {
    std::thread::spawn(|| {
        let mut caps = capabilities(None).unwrap();
        caps.effective.remove(CapabilitySet::SYS_NICE);
        caps.permitted.remove(CapabilitySet::SYS_NICE);
        set_capabilities(None, caps).unwrap();
        let old = getrlimit(Resource::Rtprio);
        setrlimit(
            Resource::Rtprio,
            Rlimit {
                current: Some(0),
                maximum: old.maximum,
            },
        )
        .unwrap();

        let path = tmp("enforce");
        let mut ticks = 0;
        let e = run(Realtime::Enforce, &path, |_| ticks += 1).unwrap_err();
        let StartError::Realtime(e) = e else {
            panic!("{e}")
        };
        assert!(
            matches!(
                e.refused,
                Refusal::Priority {
                    priority: 80,
                    rtprio_limit: 0,
                    ..
                }
            ),
            "{e:?}"
        );
        let text = e.to_string();
        assert!(
            text.contains("SCHED_FIFO priority 80") && text.contains("CAP_SYS_NICE"),
            "{text}"
        );
        assert_eq!(ticks, 0, "no tick before the refusal");
        // The recording of a run that never started is abandoned: nothing was at the path,
        // nothing is.
        assert!(!path.exists(), "a refused start left a file");
        assert!(
            std::fs::read_dir(path.parent().unwrap())
                .unwrap()
                .next()
                .is_none(),
            "nor a temporary one"
        );

        let path = tmp("best_effort");
        let s = run(Realtime::BestEffort, &path, |_| {}).unwrap();
        assert_eq!(s.end, RunEnd::Completed);
        assert_eq!(s.realtime.priority, None);
        assert_eq!(
            s.realtime.refusals().map(Refusal::name).collect::<Vec<_>>(),
            ["sched_fifo"]
        );
        assert!(s.realtime.to_string().contains("ordinary scheduling"));
        assert_eq!(own_policy(), 0);
        setrlimit(Resource::Rtprio, old).unwrap();
    })
    .join()
    .unwrap();
}

#[test]
fn granted_real_time_raises_the_control_thread_only_and_is_put_back() {
    let caps = capabilities(None).unwrap();
    if !caps.effective.contains(CapabilitySet::SYS_NICE) {
        eprintln!("no CAP_SYS_NICE: the granted case cannot be shown here");
        return;
    }
    std::thread::spawn(|| {
        assert_eq!(own_policy(), 0);
        let mut during = None;
        let s = run(Realtime::Enforce, &tmp("granted"), |tick| {
            if tick == 50 {
                during = Some((
                    own_policy(),
                    thread_policy("contact-recorde"), /* comm keeps 15 bytes */
                ));
            }
        })
        .unwrap();
        assert_eq!(s.realtime.priority, Some(80));
        assert!(s.realtime.granted());
        assert_eq!(during, Some((1, Some(0))), "control FIFO, writer ordinary");
        assert_eq!(own_policy(), 0, "the caller's scheduling is put back");
    })
    .join()
    .unwrap();
}
