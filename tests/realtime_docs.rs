//! The timing tables of `docs/realtime.md`, `docs/wire-protocol.md` and `docs/benchmarks.md`
//! are written by their scripts (`scripts/realtime_load.sh`, `scripts/trace_control_cpu.sh`,
//! `scripts/recorder_bench.sh`);
//! their figures depend on the machine, so no test can regenerate them. What is checked is that
//! the tables are the scripts' output for today's code: every row the load script writes is
//! there with all its columns (the rounds beside cyclictest, the runs, the pseudo-terminal's
//! delays), and the recorder table is the same in both documents and names exactly the
//! `recorder/` benches that `benches/io.rs` defines.

use std::path::Path;

fn read(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The text of generated block `name` of `path` (read by the repository's block tool).
fn block(path: &str, name: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    contact_rs::docblock::body(&file, name)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .trim()
        .to_string()
}

/// The table rows of a block (lines starting with `|`, header and rule included).
fn rows(block: &str) -> Vec<Vec<&str>> {
    block
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect()
}

#[test]
fn the_load_table_has_every_run_the_script_makes() {
    let script = read("scripts/realtime_load.sh");
    let b = block("docs/realtime.md", "realtime-load");
    assert!(
        b.contains("`bash scripts/realtime_load.sh"),
        "the table names its command: {b}"
    );
    let table = rows(&b);
    let header = &table[0];
    for label in [
        "host clock, best effort, no load",
        "host clock, policy off",
        "host clock, best effort",
        "pty, emulator free-running",
    ] {
        assert!(script.contains(&format!("\"{label}\"")), "{label}");
        let row = table
            .iter()
            .find(|r| r[0] == label)
            .unwrap_or_else(|| panic!("no row {label:?} in docs/realtime.md: regenerate it"));
        assert_eq!(row.len(), header.len(), "{row:?}");
        assert!(!row[1].starts_with("run failed"), "{row:?}");
    }
    for column in [
        "wake-up latency",
        "steal",
        "load average",
        "policy in force",
    ] {
        assert!(
            header.iter().any(|h| h.contains(column)),
            "{column}: {header:?}"
        );
    }
}

#[test]
fn the_cyclictest_table_has_every_round_and_the_total() {
    let b = block("docs/realtime.md", "realtime-anchor");
    assert!(
        b.contains("`bash scripts/realtime_load.sh") && b.contains("cyclictest -m -p80 -i1000"),
        "the table names its commands: {b}"
    );
    assert!(b.contains("load average"), "the load is recorded: {b}");
    let table = rows(&b);
    let header = &table[0];
    let rounds: Vec<&Vec<&str>> = table.iter().skip(2).collect();
    assert!(
        rounds.len() >= 6,
        "at least five rounds and the total: {rounds:?}"
    );
    for (i, row) in rounds.iter().enumerate() {
        assert_eq!(row.len(), header.len(), "{row:?}");
        let want = if i + 1 == rounds.len() {
            "all".to_string()
        } else {
            (i + 1).to_string()
        };
        assert_eq!(row[0], want, "{row:?}");
    }
    assert!(
        b.contains("times cyclictest's late wake-ups") && b.contains("times cyclictest's"),
        "the ratios against the goals: {b}"
    );
}

#[test]
fn the_trace_table_splits_the_late_wake_ups() {
    let b = block("docs/realtime.md", "realtime-trace");
    assert!(b.contains("`bash scripts/trace_control_cpu.sh"), "{b}");
    assert!(b.contains("load average"), "the load is recorded: {b}");
    let table = rows(&b);
    for what in [
        "pacing sleeps traced",
        "later than the 250 us spin",
        "... mostly the timer interrupt arriving late",
        "... mostly the wait for the CPU after the interrupt",
    ] {
        assert!(
            table.iter().any(|r| r[0] == what),
            "no row {what:?} in docs/realtime.md: run scripts/trace_control_cpu.sh"
        );
    }
}

#[test]
fn the_pty_delay_table_has_both_loads() {
    let b = block("docs/wire-protocol.md", "pty-delay");
    assert!(b.contains("`bash scripts/realtime_load.sh"), "{b}");
    let table = rows(&b);
    for load in ["no load", "two CPU-bound processes"] {
        let row = table
            .iter()
            .find(|r| r[0] == load)
            .unwrap_or_else(|| panic!("no row {load:?} in docs/wire-protocol.md: regenerate it"));
        assert!(!row[1].starts_with("run failed"), "{row:?}");
    }
    assert!(table.iter().any(|r| r[0] == "delay"), "the histogram: {b}");
}

#[test]
fn the_recorder_table_names_the_benches_of_today() {
    let a = block("docs/realtime.md", "recorder-bench");
    let b = block("docs/benchmarks.md", "recorder-bench");
    assert_eq!(a, b, "the two documents show one run");
    assert!(a.contains("`bash scripts/recorder_bench.sh`"), "{a}");
    let named: Vec<String> = rows(&a)
        .iter()
        .skip(2)
        .map(|r| r[0].trim_matches('`').to_string())
        .collect();
    let bench = read("benches/io.rs");
    let script = read("scripts/recorder_bench.sh");
    for name in [
        "record_state",
        "record_state_cold",
        "record_state_burst64",
        "clock_only",
    ] {
        assert!(
            bench.contains(&format!("\"{name}\"")),
            "{name} in benches/io.rs"
        );
        assert!(
            script.contains(&format!("\"{name}\"")),
            "{name} in the script"
        );
        assert!(
            named.contains(&format!("recorder/{name}")),
            "recorder/{name} not in the table: regenerate it ({named:?})"
        );
    }
    assert_eq!(named.len(), 4, "{named:?}");
}

#[test]
fn the_soak_section_states_the_recorders_index_figures_of_today() {
    use contact_io::recorder::{RecorderOptions, INDEX_HEAP_BYTES_PER_CHUNK};
    let doc = read("docs/realtime.md");
    // One chunk a second (the default flush), the index entry's heap bytes each.
    let options = format!("{:?}", RecorderOptions::new(""));
    assert!(options.contains("flush_every: 1s"), "{options}");
    let per_minute_kib = (INDEX_HEAP_BYTES_PER_CHUNK * 60) as f64 / 1024.0;
    let per_hour_mib = (INDEX_HEAP_BYTES_PER_CHUNK * 3600) as f64 / f64::from(1 << 20);
    for stated in [
        format!("{INDEX_HEAP_BYTES_PER_CHUNK} heap bytes (`INDEX_HEAP_BYTES_PER_CHUNK`"),
        format!("about {per_minute_kib:.0} KiB a minute"),
        format!("about {per_hour_mib:.1} MiB an hour"),
    ] {
        assert!(
            doc.contains(&stated),
            "docs/realtime.md does not say {stated:?}"
        );
    }
    // The soak's block subtracts the same figure.
    let b = block("docs/realtime.md", "soak");
    let row = format!("summary index (chunks x {INDEX_HEAP_BYTES_PER_CHUNK} B)");
    assert!(
        b.contains(&row),
        "the soak block is not today's soak.py output: {b}"
    );
    let verdicts = b
        .lines()
        .filter(|l| l.starts_with("- PASS: ") || l.starts_with("- FAIL: "));
    assert_eq!(verdicts.count(), 5, "{b}");
}
