//! The examples' command lines: `--help` prints usage and exits 0 without running anything,
//! unknown flags and bad values are errors (exit 2) with a message naming them.
use std::path::PathBuf;
use std::process::{Command, Output};

/// The examples are built beside the test binaries (`cargo test --all-targets`).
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

fn run(name: &str, args: &[&str], cwd: &std::path::Path) -> Output {
    Command::new(example(name))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("example runs")
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("contact-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

const EXAMPLES: [&str; 4] = ["steel_impact", "reproduce", "stability_map", "calibrate"];

#[test]
fn help_prints_usage_exits_zero_and_writes_nothing() {
    for name in EXAMPLES {
        let dir = scratch(&format!("help-{name}"));
        let out = run(name, &["--help"], &dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{name} --help: {:?}", out.status);
        assert!(stdout.contains("Usage:"), "{name} --help printed {stdout}");
        let left: Vec<_> = std::fs::read_dir(&dir).expect("scratch").collect();
        assert!(left.is_empty(), "{name} --help wrote files: {left:?}");
    }
}

#[test]
fn unknown_flags_are_errors() {
    let dir = scratch("unknown");
    for name in EXAMPLES {
        let out = run(name, &["--no-such-flag"], &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(stderr.contains("--no-such-flag"), "{name}: {stderr}");
    }
}

#[test]
fn bad_values_are_errors_naming_the_option() {
    let dir = scratch("values");
    let cases: [(&str, &[&str], &str); 6] = [
        ("steel_impact", &["--duration", "-1"], "--duration"),
        ("steel_impact", &["--duration", "soon"], "--duration"),
        ("steel_impact", &["--environment", "glass"], "--environment"),
        ("steel_impact", &["--feedback", "position"], "--feedback"),
        ("stability_map", &["--nk", "1"], "--nk"),
        ("reproduce", &["--out"], "--out"),
    ];
    for (name, args, flag) in cases {
        let out = run(name, args, &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name} {args:?}: {stderr}");
        assert!(stderr.contains(flag), "{name} {args:?}: {stderr}");
    }
}

#[test]
fn the_main_job_prints_the_legend_and_judges_each_claim() {
    let dir = scratch("main");
    let out = run(
        "steel_impact",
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
    for word in ["bnc:", "zeta:", "settle ms:", "post ms:", "agree/disagree"] {
        assert!(stdout.contains(word), "legend lacks {word}: {stdout}");
    }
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
