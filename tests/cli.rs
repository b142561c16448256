//! Every Rust program's command line, from one table: the cargo examples of every crate,
//! contact-io's binary and the bench driver that reads its own arguments (`sim_profile`). `--help` prints usage and exits 0 without writing anything, `-V` prints
//! the version, an unknown flag or a bad value is an error (exit 2) whose message names the flag,
//! and a file that cannot be written is one line and exit 1, never a panic. Each case runs in a
//! child process of its own process group, killed whole if it overruns its time limit.
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The longest a case may take: each should end in milliseconds; the machine is shared.
const LIMIT: Duration = Duration::from_secs(120);

/// Where a program is built: `target/<profile>/examples/<name>`, `target/<profile>/<name>`, or
/// for a bench `target/<profile>/deps/<name>-<hash>`.
#[derive(Clone, Copy)]
enum Kind {
    Example,
    Bin,
    Bench,
}

/// One program, its source, and its bad values: (arguments, exit code, text the error names).
struct Program {
    name: &'static str,
    kind: Kind,
    source: &'static str,
    bad: &'static [(&'static [&'static str], i32, &'static str)],
}

const PROGRAMS: &[Program] = &[
    Program {
        name: "steel_impact",
        kind: Kind::Example,
        source: "examples/steel_impact.rs",
        bad: &[
            (&["--duration", "-1"], 2, "--duration"),
            (&["--duration", "soon"], 2, "--duration"),
            (&["--duration", "inf"], 2, "--duration"),
            (&["--environment", "glass"], 2, "--environment"),
            (&["--feedback", "position"], 2, "--feedback"),
            (&["--out", "/dev/null/x"], 1, "/dev/null/x"),
        ],
    },
    Program {
        name: "reproduce",
        kind: Kind::Example,
        source: "examples/reproduce.rs",
        bad: &[
            (&["--out"], 2, "--out"),
            (&["--out", "/dev/null/x"], 1, "/dev/null/x"),
            (&["--write-docs"], 2, "--write-docs"),
        ],
    },
    Program {
        name: "stability_map",
        kind: Kind::Example,
        source: "examples/stability_map.rs",
        bad: &[
            (&["--nk", "1"], 2, "--nk"),
            (&["--nk", "-3"], 2, "--nk"),
            (&["--nz", "0"], 2, "--nz"),
            (&["--out", "/dev/null/x"], 1, "/dev/null/x"),
        ],
    },
    Program {
        name: "calibrate",
        kind: Kind::Example,
        source: "examples/calibrate.rs",
        bad: &[
            (&["--write-docs"], 2, "--write-docs"),
            (&["extra"], 2, "extra"),
        ],
    },
    Program {
        name: "tick_profile",
        kind: Kind::Example,
        source: "crates/contact-core/examples/tick_profile.rs",
        bad: &[
            (&["0"], 2, "[N]"),
            (&["-5"], 2, "[N]"),
            (&["100", "bogus/contact"], 2, "[WHICH]"),
        ],
    },
    Program {
        name: "record_run",
        kind: Kind::Example,
        source: "crates/contact-io/examples/record_run.rs",
        bad: &[
            (&["--seconds", "-1"], 2, "--seconds"),
            (&["--seconds", "0"], 2, "--seconds"),
            (&["--seconds", "nan"], 2, "--seconds"),
            (&["glass"], 2, "[SURFACE]"),
            (&["steel", "position"], 2, "[FEEDBACK]"),
            (&["--priority", "0"], 2, "--priority"),
            (&["--policy", "rt"], 2, "--policy"),
            (&["--cpu", "-1"], 2, "--cpu"),
            (&["--spin-us", "-1"], 2, "--spin-us"),
            (&["--live-port", "70000"], 2, "--live-port"),
            (
                &["steel", "accel_velocity", "/dev/null/x.mcap"],
                1,
                "/dev/null/x.mcap",
            ),
        ],
    },
    Program {
        name: "sim_profile",
        kind: Kind::Bench,
        source: "benches/sim_profile.rs",
        bad: &[
            (&["runs", "x"], 2, "runs N"),
            (&["runs", "0"], 2, "runs N"),
            (&["runs", "2", "glass"], 2, "surface"),
            (&["runs", "2", "steel", "position"], 2, "feedback"),
            (&["grid", "-4"], 2, "grid N"),
            (&["grid", "4", "-1"], 2, "duration"),
            (&["hash", "extra"], 2, "extra"),
            (&["bogus"], 2, "bogus"),
        ],
    },
    Program {
        name: "contact-emulator",
        kind: Kind::Bin,
        source: "crates/contact-io/src/bin/contact-emulator.rs",
        bad: &[
            (&["--surface", "glass"], 2, "--surface"),
            (&["--feedback", "position"], 2, "--feedback"),
            (&["--drop-frame", "-1"], 2, "--drop-frame"),
            (&["--priority", "100"], 2, "--priority"),
            (&["--idle-ms", "-5"], 2, "--idle-ms"),
            (&["--fault-span", "x"], 2, "--fault-span"),
            (&["--command-window-us", "-1"], 2, "--command-window-us"),
        ],
    },
    Program {
        name: "contact-rt-check",
        kind: Kind::Bin,
        source: "crates/contact-io/src/bin/contact-rt-check.rs",
        bad: &[
            (&["--seconds", "-1"], 2, "--seconds"),
            (&["--seconds", "0"], 2, "--seconds"),
            (&["--seconds", "nan"], 2, "--seconds"),
            (&["--period-us", "50"], 2, "--period-us"),
            (&["--priority", "0"], 2, "--priority"),
            (&["--cpu", "-1"], 2, "--cpu"),
        ],
    },
];

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The program as built beside this test binary (`target/<profile>/deps/cli-*`).
fn path_of(p: &Program) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let profile = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile dir");
    let path = match p.kind {
        Kind::Example => profile.join("examples").join(p.name),
        Kind::Bin => profile.join(p.name),
        Kind::Bench => newest_bench(&profile.join("deps"), p.name),
    };
    assert!(
        path.exists(),
        "{} not built: run `cargo build --workspace --exclude contact-py --release --examples --bins` first (as scripts/test_all.sh does; benches: `cargo test --release --all-targets`)",
        path.display()
    );
    path
}

/// The newest `<name>-<hash>` program in `deps` (cargo names a bench's binary so), or the bare
/// path when there is none (reported as not built).
fn newest_bench(deps: &Path, name: &str) -> PathBuf {
    let prefix = format!("{name}-");
    std::fs::read_dir(deps)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_none()
                && p.file_name()
                    .and_then(|f| f.to_str())
                    .is_some_and(|f| f.starts_with(&prefix))
        })
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| deps.join(name))
}

/// Runs `p` with `args` in `cwd`, in a process group of its own; kills the group past
/// [`LIMIT`] and fails.
fn run(p: &Program, args: &[&str], cwd: &Path) -> Output {
    let mut child = Command::new(path_of(p))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0)
        .spawn()
        .expect("the program starts");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > LIMIT {
            let group = format!("-{}", child.id());
            let _ = Command::new("kill").args(["-KILL", "--", &group]).status();
            let _ = child.wait();
            panic!("{} {args:?} ran past {LIMIT:?}", p.name);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("contact-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The table lists every program of the workspace: each example of every crate and each
/// binary.
#[test]
fn the_table_lists_every_program() {
    let mut found: Vec<String> = Vec::new();
    let mut dirs = vec![repo().join("examples")];
    for krate in std::fs::read_dir(repo().join("crates")).expect("crates/") {
        let krate = krate.expect("entry").path();
        dirs.push(krate.join("examples"));
        dirs.push(krate.join("src/bin"));
    }
    // The benches that read their own command line (the others are criterion's).
    for e in std::fs::read_dir(repo().join("benches")).expect("benches/") {
        let path = e.expect("entry").path();
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        if path.extension().is_some_and(|x| x == "rs") && text.contains("std::env::args") {
            found.push(
                path.strip_prefix(repo())
                    .expect("in the repo")
                    .display()
                    .to_string(),
            );
        }
    }
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries {
            let path = e.expect("entry").path();
            if path.extension().is_some_and(|x| x == "rs") {
                let rel = path.strip_prefix(repo()).expect("in the repo");
                found.push(rel.display().to_string());
            }
        }
    }
    found.sort();
    let mut listed: Vec<String> = PROGRAMS.iter().map(|p| p.source.to_string()).collect();
    listed.sort();
    assert_eq!(found, listed, "a program without its row in PROGRAMS");
}

#[test]
fn help_prints_usage_exits_zero_and_writes_nothing() {
    for p in PROGRAMS {
        let dir = scratch(&format!("help-{}", p.name));
        let out = run(p, &["--help"], &dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{} --help: {:?}", p.name, out.status);
        assert!(
            stdout.contains("Usage:"),
            "{} --help printed {stdout}",
            p.name
        );
        let left: Vec<_> = std::fs::read_dir(&dir).expect("scratch").collect();
        assert!(left.is_empty(), "{} --help wrote files: {left:?}", p.name);
    }
}

#[test]
fn version_prints_the_name_and_version() {
    let dir = scratch("version");
    for p in PROGRAMS {
        let out = run(p, &["-V"], &dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{} -V: {:?}", p.name, out.status);
        assert_eq!(
            stdout.trim(),
            format!("{} {}", p.name, env!("CARGO_PKG_VERSION")),
            "{} -V",
            p.name
        );
    }
}

#[test]
fn unknown_flags_are_errors() {
    let dir = scratch("unknown");
    for p in PROGRAMS {
        let out = run(p, &["--no-such-flag"], &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {stderr}", p.name);
        assert!(stderr.contains("--no-such-flag"), "{}: {stderr}", p.name);
    }
}

/// Exit 2 for a bad value, with the flag named; exit 1 and one line for a file that cannot
/// be written. Nothing panics.
#[test]
fn bad_values_are_errors_naming_the_flag() {
    let dir = scratch("values");
    for p in PROGRAMS {
        assert!(!p.bad.is_empty(), "{}: no bad values listed", p.name);
        for &(args, code, named) in p.bad {
            let out = run(p, args, &dir);
            let stderr = String::from_utf8_lossy(&out.stderr);
            let case = format!("{} {args:?}", p.name);
            assert_eq!(out.status.code(), Some(code), "{case}: {stderr}");
            assert!(
                stderr.contains(named),
                "{case} does not name {named}: {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{case}: {stderr}");
            if code == 1 {
                assert_eq!(stderr.trim().lines().count(), 1, "{case}: {stderr}");
            }
        }
    }
    let left: Vec<_> = std::fs::read_dir(&dir).expect("scratch").collect();
    assert!(left.is_empty(), "a refused command wrote files: {left:?}");
}

#[test]
fn the_main_job_prints_the_legend_and_judges_each_claim() {
    let dir = scratch("main");
    let steel = &PROGRAMS[0];
    let out = run(
        steel,
        &[
            "--no-record",
            "--duration",
            "1.0",
            "--feedback",
            "accel_velocity",
        ],
        &dir,
    );
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    for word in ["bnc:", "zeta:", "settle ms:", "post ms:", "agree/disagree:"] {
        assert!(stdout.contains(word), "legend lacks {word}: {stdout}");
    }
    let header = stdout
        .lines()
        .find(|l| l.starts_with("feedback"))
        .expect("a header row");
    assert!(
        header.contains("verdict") && header.contains("agree/disagree"),
        "every column has a header: {header}"
    );
    let row = stdout
        .lines()
        .find(|l| l.starts_with("accel_velocity"))
        .expect("a row for accel_velocity");
    assert!(row.contains("agree"), "{row}");
    assert!(
        !stdout.contains("Settled"),
        "verdicts are spelled as in Python: {stdout}"
    );
}
