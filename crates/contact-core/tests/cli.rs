//! The contact-core example's command line: `--help` exits 0 with usage, unknown flags are
//! errors (exit 2).
use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile dir");
    dir.join("examples").join(name)
}

#[test]
fn help_and_errors() {
    let path = example("tick_profile");
    assert!(path.exists(), "{} not built", path.display());
    let help = Command::new(&path).arg("--help").output().expect("runs");
    assert!(help.status.success(), "tick_profile --help");
    assert!(String::from_utf8_lossy(&help.stdout).contains("Usage:"));
    let bad = Command::new(&path).arg("--bogus").output().expect("runs");
    assert_eq!(bad.status.code(), Some(2), "tick_profile --bogus");
}
