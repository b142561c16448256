//! `contact-rt-check` on this machine, with a short duration: the report has every section, its
//! numbers are well formed, and the verdict agrees with the exit status and the advice. Timing
//! itself is not asserted (the machine is shared).

use std::process::Command;

fn quantiles(line: &str) -> Vec<f64> {
    let rest = line
        .split("p50/p99/p99.9/max ")
        .nth(1)
        .unwrap_or_else(|| panic!("no quantiles in {line:?}"));
    let numbers = rest.split(" us").next().unwrap();
    numbers
        .split('/')
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{v:?} in {line:?}")))
        .collect()
}

#[test]
fn a_short_check_reports_every_phase_and_a_verdict() {
    let out = Command::new(env!("CARGO_BIN_EXE_contact-rt-check"))
        .args(["--seconds", "1.5"])
        .output()
        .expect("the check runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    let line = |prefix: &str| {
        text.lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} line in:\n{text}\n{err}"))
    };
    assert!(line("contact-rt-check: can this host hold a 1000 us period?").contains("per phase"));
    let host = line("host: Linux");
    assert!(
        host.contains("kernel preemption:") && host.contains("load average"),
        "{host}"
    );
    assert!(
        line("policy: realtime best_effort").contains("SCHED_FIFO") || text.contains("refused")
    );
    for phase in ["bare timer thread:", "the loop with its threads:"] {
        let l = line(phase);
        let q = quantiles(l);
        assert_eq!(q.len(), 4, "{l}");
        assert!(
            q.windows(2).all(|w| w[0] <= w[1]),
            "quantiles in order: {l}"
        );
        assert!(l.contains("later than one period"), "{l}");
    }
    assert!(line("the loop with its threads:").contains("ticks missed their deadline"));
    let ct = line("cyclictest");
    assert!(
        ct.contains("not installed") || quantiles(ct).len() == 4,
        "{ct}"
    );
    let verdict = line("verdict: ");
    let advice = line("most likely to help: ");
    let code = out.status.code();
    if verdict.starts_with("verdict: holds") {
        assert_eq!(code, Some(0));
        assert!(advice.contains("nothing"), "{advice}");
    } else if verdict.starts_with("verdict: marginal") {
        assert_eq!(code, Some(0));
    } else {
        assert!(verdict.starts_with("verdict: does not hold"), "{verdict}");
        assert_eq!(code, Some(3), "{err}");
    }
    if text.contains("SCHED_FIFO priority 80 refused") {
        assert!(advice.contains("capabilities"), "{advice}");
    } else {
        assert!(
            [
                "nothing",
                "--writer-cpu",
                "--cpu",
                "preemptible kernel",
                "isolcpus",
                "dedicated"
            ]
            .iter()
            .any(|s| advice.contains(s)),
            "{advice}"
        );
    }
}

#[test]
fn a_bad_duration_is_refused_by_name() {
    let out = Command::new(env!("CARGO_BIN_EXE_contact-rt-check"))
        .args(["--seconds=0"])
        .output()
        .expect("the check runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--seconds"));
}
