//! The programs that record (`record_run`, `steel_impact`) against bad values, a full disk, a
//! start that fails and a second writer on the same path: a bad value exits 2 naming its flag;
//! a recording that did not all reach the disk exits non-zero naming the file, the error and
//! how much reached it; a failed start leaves an existing file as it was; a second writer is
//! refused. Each case runs the program in a child process of its own group, killed whole if it
//! outlives its time limit.

mod common;

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// An example binary, built beside the test binaries (`cargo build --release --examples`).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile dir");
    let path = dir.join("examples").join(name);
    assert!(
        path.exists(),
        "{} not built: run `cargo build --release --examples` first (as scripts/test_all.sh does)",
        path.display()
    );
    path
}

/// Run `cmd` in a process group of its own; past `limit` the whole group is killed and the
/// test fails.
fn run_limited(mut cmd: Command, limit: Duration) -> Output {
    let what = format!("{cmd:?}");
    let mut child = cmd
        .process_group(0)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the program starts");
    let pid = rustix::process::Pid::from_child(&child);
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > limit {
            let _ = rustix::process::kill_process_group(pid, rustix::process::Signal::KILL);
            let _ = child.wait();
            panic!("{what} outlived its {limit:?} limit (its process group was killed)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

const LIMIT: Duration = Duration::from_secs(120);

fn program(name: &str, args: &[&str], cwd: &Path) -> Output {
    let mut cmd = Command::new(example(name));
    cmd.args(args).current_dir(cwd);
    run_limited(cmd, LIMIT)
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout: {}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn scratch(tag: &str) -> PathBuf {
    common::tmp_dir(&format!("programs-{tag}"))
}

#[test]
fn bad_run_lengths_and_cpus_exit_2_naming_the_flag() {
    let dir = scratch("values");
    let cases: [(&str, &[&str], &str); 9] = [
        ("steel_impact", &["--duration", "1e300"], "--duration"),
        ("steel_impact", &["--duration", "1e7"], "--duration"),
        ("steel_impact", &["--duration", "1e-9"], "--duration"),
        ("steel_impact", &["--duration", "inf"], "--duration"),
        ("record_run", &["--seconds", "1e-9"], "--seconds"),
        ("record_run", &["--seconds", "1e300"], "--seconds"),
        ("record_run", &["--cpu", "99999"], "--cpu"),
        ("record_run", &["--cpu", "0"], "--cpu"),
        ("record_run", &["--writer-cpu", "99999"], "--writer-cpu"),
    ];
    for (name, args, flag) in cases {
        let out = program(name, args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{name} {args:?}: {}",
            text(&out)
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(flag), "{name} {args:?}: {}", text(&out));
    }
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(left.is_empty(), "a refused command line wrote {left:?}");
    // The budget's edge: a trace of 4 GiB is the most a run may keep.
    let out = program("steel_impact", &["--duration", "1e7"], &dir);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("4.0 GiB"),
        "{}",
        text(&out)
    );
}

/// Run `name` with the file size limited to `bytes` (RLIMIT_FSIZE, SIGXFSZ ignored: the write
/// past the limit fails with EFBIG, as a full disk's does with ENOSPC).
fn with_file_limit(name: &str, args: &[&str], cwd: &Path, bytes: u64) -> Output {
    let mut cmd = Command::new("sh");
    // `ulimit -f` counts 512-byte blocks in POSIX sh; the signal ignored is inherited by exec.
    cmd.arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f {} && exec \"$0\" \"$@\"",
            bytes / 512
        ))
        .arg(example(name))
        .args(args)
        .current_dir(cwd);
    run_limited(cmd, LIMIT)
}

/// A failed recording: non-zero exit, the file and the error named, the account of what
/// reached it given, and what reached it a readable prefix marked incomplete.
fn assert_failed_recording(out: &Output, path: &Path, shown: &str, what: &str) {
    let all = text(out);
    assert!(!out.status.success(), "{what}: {all}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(shown), "{what}: {all}");
    assert!(stderr.contains("reached it"), "{what}: {all}");
    assert!(
        stderr.contains("too large") || stderr.contains("No space left"),
        "{what}: the OS error is named: {all}"
    );
    match contact_io::read_run(path) {
        Ok(run) => assert!(
            !run.complete && run.damage.is_some(),
            "{what}: read complete"
        ),
        // Too little reached the file for a header and the configuration.
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

#[test]
fn a_full_disk_fails_every_recording_program_naming_the_file() {
    let dir = scratch("fsize");
    let limit = 48 * 1024;
    let out = with_file_limit(
        "record_run",
        &["steel", "accel_velocity", "full.mcap", "--seconds", "3"],
        &dir,
        limit,
    );
    assert_failed_recording(&out, &dir.join("full.mcap"), "full.mcap", "record_run");
    assert!(
        !String::from_utf8_lossy(&out.stdout).contains("recorded "),
        "a failed recording is not reported as made: {}",
        text(&out)
    );
    let out = with_file_limit(
        "steel_impact",
        &["--feedback", "integral", "--duration", "3", "--out", "runs"],
        &dir,
        limit,
    );
    assert_failed_recording(
        &out,
        &dir.join("runs").join("steel_integral.mcap"),
        "runs/steel_integral.mcap",
        "steel_impact",
    );
}

/// A real full file system, where this machine lets the test mount one (root, mount allowed).
#[test]
fn a_full_tmpfs_fails_record_run_naming_the_file() {
    let dir = scratch("tmpfs");
    let mnt = dir.join("small");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("SKIPPED: cannot mount a tmpfs here (the RLIMIT_FSIZE test covers it)");
        return;
    }
    let out = program(
        "record_run",
        &[
            "steel",
            "accel_velocity",
            "small/full.mcap",
            "--seconds",
            "3",
        ],
        &dir,
    );
    let _ = Command::new("umount").arg(&mnt).status();
    // Unmounted: the file is gone with the file system, so judge the account only.
    let all = text(&out);
    assert!(!out.status.success(), "{all}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("small/full.mcap") && stderr.contains("No space left"),
        "{all}"
    );
    assert!(stderr.contains("reached it"), "{all}");
}

/// A recording that stands for an earlier run, to be left alone by a start that fails.
fn earlier_recording(dir: &Path) -> (PathBuf, Vec<u8>) {
    let path = dir.join("keep.mcap");
    let out = program(
        "record_run",
        &["steel", "integral", "keep.mcap", "--seconds", "0.05"],
        dir,
    );
    assert!(out.status.success(), "{}", text(&out));
    let bytes = std::fs::read(&path).unwrap();
    assert!(contact_io::read_run(&path).unwrap().complete);
    (path, bytes)
}

#[test]
fn a_start_that_fails_leaves_the_existing_file_untouched() {
    let dir = scratch("start");
    let (path, before) = earlier_recording(&dir);
    std::fs::create_dir_all(dir.join("a-directory")).unwrap();
    std::fs::write(dir.join("a-regular-file"), b"not a tty").unwrap();
    let cases: [&[&str]; 4] = [
        &["--serial", "/nonexistent/tty"],
        &["--serial", "a-directory"],
        &["--serial", "a-regular-file"],
        // Enforce refuses at once where the process may not take SCHED_FIFO or lock memory;
        // where it may, the run is made (and the case below says nothing).
        &[
            "--realtime",
            "--policy",
            "enforce",
            "--priority",
            "99",
            "--seconds",
            "0.01",
        ],
    ];
    for extra in cases {
        let mut args = vec!["steel", "accel_velocity", "keep.mcap"];
        args.extend_from_slice(extra);
        let out = program("record_run", &args, &dir);
        if out.status.success() {
            assert_eq!(extra[0], "--realtime", "{extra:?}: {}", text(&out));
            // Granted here: put the earlier file back for the next case.
            std::fs::write(&path, &before).unwrap();
            continue;
        }
        assert_ne!(out.status.code(), Some(0), "{extra:?}");
        assert_eq!(
            std::fs::read(&path).unwrap(),
            before,
            "{extra:?} replaced the file: {}",
            text(&out)
        );
    }
    let partial: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(partial.is_empty(), "left behind: {partial:?}");
}

#[test]
fn a_second_writer_on_the_same_path_is_refused_not_interleaved() {
    let dir = scratch("two");
    // The first holds the path for 1.5 s of paced ticks; the second starts meanwhile.
    let mut first = Command::new(example("record_run"));
    first
        .args([
            "steel",
            "integral",
            "two.mcap",
            "--realtime",
            "--no-miss-limit",
        ])
        .args(["--seconds", "1.5"])
        .current_dir(&dir)
        .process_group(0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let first = first.spawn().unwrap();
    let pid = rustix::process::Pid::from_child(&first);
    // Until the first holds the path (locked from the moment it names a file).
    let start = Instant::now();
    while !dir.join("two.mcap").exists() && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = program(
        "record_run",
        &["steel", "velocity", "two.mcap", "--seconds", "0.2"],
        &dir,
    );
    let first_out = {
        let deadline = Instant::now() + LIMIT;
        let mut first = first;
        loop {
            if first.try_wait().unwrap().is_some() {
                break first.wait_with_output().unwrap();
            }
            if Instant::now() > deadline {
                let _ = rustix::process::kill_process_group(pid, rustix::process::Signal::KILL);
                panic!("the first writer outlived its limit");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    assert!(!second.status.success(), "{}", text(&second));
    assert!(
        String::from_utf8_lossy(&second.stderr).contains("another recorder is writing it"),
        "{}",
        text(&second)
    );
    // The file is the first writer's alone.
    let run = contact_io::read_run(dir.join("two.mcap")).unwrap();
    assert!(run.metadata["scenario"].ends_with("/integral"));
    if first_out.status.success() {
        assert!(run.complete, "{:?}", run.damage);
        assert_eq!(run.ticks.len(), 1500);
    } else {
        // A loaded machine can stall a paced run past its watchdog: a fault, not a mix-up.
        assert_eq!(first_out.status.code(), Some(2), "{}", text(&first_out));
    }
}

#[test]
fn a_second_recorder_in_the_same_process_is_refused() {
    use contact_core::controller::Feedback;
    use contact_core::scenario::{paper, Surface};
    use contact_io::recorder::{RecordError, RecorderOptions};
    let dir = scratch("threads");
    let c = paper::<f64>(Surface::Steel, Feedback::Integral);
    let path = dir.join("one.mcap");
    let first = RecorderOptions::new(contact_io::config_json(&c))
        .create(&path)
        .unwrap();
    let p = path.clone();
    let json = contact_io::config_json(&c);
    let second = std::thread::spawn(move || RecorderOptions::new(json).create(&p))
        .join()
        .unwrap();
    assert!(
        matches!(second, Err(RecordError::Busy { ref path }) if path.ends_with("one.mcap")),
        "{second:?}"
    );
    let s = first.finish();
    assert_eq!(s.error, None);
    // Once the first is finished, the path is free again.
    let again = RecorderOptions::new(contact_io::config_json(&c))
        .create(&path)
        .unwrap();
    assert_eq!(again.finish().error, None);
    assert!(contact_io::read_run(&path).is_ok());
}
