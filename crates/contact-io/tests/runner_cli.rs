//! The command lines of contact-io's binary and example: `--help` prints usage and exits 0
//! without running anything; unknown flags and bad values are errors with a message.

use std::path::PathBuf;
use std::process::Command;

fn emulator() -> Command {
    Command::new(env!("CARGO_BIN_EXE_contact-emulator"))
}

/// The example binary, built beside this test (`target/<profile>/examples/record_run`).
fn record_run() -> Option<Command> {
    let exe = std::env::current_exe().ok()?;
    let path: PathBuf = exe.parent()?.parent()?.join("examples").join("record_run");
    path.exists().then(|| Command::new(path))
}

#[test]
fn emulator_help_and_bad_arguments() {
    let out = emulator().arg("--help").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Usage: contact-emulator") && text.contains("--free-running"),
        "{text}"
    );
    for bad in [
        &["--bogus"][..],
        &["--surface", "glass"],
        &["--drop-frame", "x"],
    ] {
        let out = emulator().args(bad).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("error"),
            "{bad:?}"
        );
    }
}

/// The fault flags reach the line: each spoils the frame of its tick, which a serial rig on
/// the emulator's pseudo-terminal reports with its kind; with `--elapse-lost-periods` and a
/// `--fault-span` burst the device sends the next frames without waiting.
#[test]
fn emulator_fault_flags_reach_the_line() {
    use contact_io::hal::{Error as _, ErrorKind, Rig};
    use contact_io::serial::SerialRig;
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    use std::time::Duration;
    let cases: [(&[&str], &[ErrorKind]); 4] = [
        (&["--truncate-frame", "3"], &[ErrorKind::Framing]),
        (&["--repeat-frame", "3"], &[ErrorKind::Sequence]),
        (&["--skip-sequence", "3"], &[ErrorKind::Sequence]),
        (
            &[
                "--corrupt-crc",
                "3",
                "--fault-span",
                "2",
                "--elapse-lost-periods",
            ],
            &[
                ErrorKind::Checksum,
                ErrorKind::Checksum,
                ErrorKind::Sequence,
            ],
        ),
    ];
    for (flags, kinds) in cases {
        let mut child = emulator()
            .args(["--idle-ms", "5000"])
            .args(flags)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut path = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut path)
            .unwrap();
        let mut rig =
            SerialRig::open_with_timeout(path.trim(), 115_200, Duration::from_secs(2)).unwrap();
        for _ in 0..3 {
            rig.read().unwrap();
            rig.write(0.01).unwrap();
        }
        for kind in kinds {
            assert_eq!(rig.read().unwrap_err().kind(), *kind, "{flags:?}");
        }
        rig.stop().unwrap();
        drop(rig);
        assert!(child.wait().unwrap().success(), "{flags:?}");
    }
}

#[test]
fn record_run_help_writes_nothing_and_bad_arguments_fail() {
    let Some(mut help) = record_run() else {
        panic!("record_run example not built beside the test (cargo test --all-targets)");
    };
    let dir = std::env::temp_dir().join(format!("contact-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = help.arg("--help").current_dir(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("--serial"));
    assert!(!dir.join("run.mcap").exists(), "--help ran a run");
    for bad in [
        &["--bogus"][..],
        &["glass"],
        &["steel", "integral", "x.mcap", "--policy", "rt"],
    ] {
        let out = record_run()
            .unwrap()
            .args(bad)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
    assert!(!dir.join("run.mcap").exists());
    // A real, short, unpaced run prints the policy in force.
    let out = record_run()
        .unwrap()
        .args(["steel", "accel_velocity", "ok.mcap", "--seconds", "0.2"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("realtime off") && text.contains("no period jitter (unpaced)"),
        "{text}"
    );
    assert!(dir.join("ok.mcap").exists());
}
