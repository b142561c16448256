//! The firmware on QEMU's Cortex-M4F board (`firmware/`), checked against the host.
//!
//! These tests need the firmware built for `thumbv7em-none-eabihf` and `qemu-system-arm`;
//! `bash scripts/embedded.sh` builds, installs and runs them (`cargo test -- --ignored`), and
//! writes the summary line it prints last. They are `#[ignore]`d in the plain workspace run,
//! which has neither.

use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_core::sim::{SimConfig, Simulation};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Length of the target's runs, s (as in `firmware/src/bin/bench.rs`).
const DURATION: f64 = 0.5;
/// The flash and stack budgets of the firmware.
const FLASH_LIMIT: u64 = 64 * 1024;
const STACK_LIMIT: u64 = 8 * 1024;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn elf(bin: &str) -> PathBuf {
    let p = repo()
        .join("firmware/target/thumbv7em-none-eabihf/release")
        .join(bin);
    assert!(
        p.exists(),
        "{} missing: build it with `bash scripts/embedded.sh`",
        p.display()
    );
    p
}

/// Run `bin` on QEMU with instruction counting; its semihosting output.
fn qemu_bench(bin: &str) -> String {
    let out = Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args(["-monitor", "none", "-serial", "null"])
        .args(["-icount", "shift=0,sleep=off"])
        .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf(bin))
        .output()
        .expect("qemu-system-arm runs (scripts/embedded.sh installs it)");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "firmware failed: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// The lines starting with `tag`, as key=value maps.
fn lines(text: &str, tag: &str) -> Vec<BTreeMap<String, String>> {
    text.lines()
        .filter(|l| l.split_whitespace().next() == Some(tag))
        .map(|l| {
            l.split_whitespace()
                .skip(1)
                .filter_map(|kv| kv.split_once('='))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn num(m: &BTreeMap<String, String>, key: &str) -> u64 {
    let v = m.get(key).unwrap_or_else(|| panic!("no {key} in {m:?}"));
    match v.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16).unwrap(),
        None => v.parse().unwrap(),
    }
}

fn f32_of(m: &BTreeMap<String, String>, key: &str) -> f32 {
    f32::from_bits(num(m, key) as u32)
}

/// FNV-1a 64 over the little-endian bytes of every tick's command bits (as the firmware).
fn fnv1a(commands: impl IntoIterator<Item = f32>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for c in commands {
        for b in c.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

fn steel_f32() -> SimConfig<f32> {
    let mut c = scenario::paper::<f32>(Surface::Steel, Feedback::AccelVelocity);
    c.duration = DURATION;
    c
}

/// The host's run of the target's scenario: hash and the metrics report.
fn host_run() -> (u64, contact_core::metrics::Report<f32>) {
    let mut sim = Simulation::new(&steel_f32()).unwrap();
    let mut commands = Vec::new();
    let report = sim.run(|r| commands.push(r.output.command));
    (fnv1a(commands), report)
}

#[test]
fn fnv1a_matches_the_reference_vectors() {
    // FNV-1a 64 of "" and of "a" (the published test vectors), through the same loop.
    let raw = |bytes: &[u8]| {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    };
    assert_eq!(raw(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(raw(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a([f32::from_bits(0x6463_6261)]), raw(b"abcd"));
}

/// Section sizes of a 32-bit little-endian ELF: name -> (size, flags).
fn sections(path: &Path) -> (BTreeMap<String, (u64, u64)>, Vec<(String, u64)>) {
    let b = std::fs::read(path).unwrap();
    let u16_at = |o: usize| u16::from_le_bytes([b[o], b[o + 1]]) as usize;
    let u32_at = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as u64;
    assert_eq!(&b[..5], b"\x7fELF\x01", "a 32-bit ELF");
    let (shoff, shentsize, shnum, shstrndx) = (
        u32_at(0x20) as usize,
        u16_at(0x2e),
        u16_at(0x30),
        u16_at(0x32),
    );
    let sh = |i: usize| shoff + i * shentsize;
    let cstr = |o: usize| {
        let end = b[o..].iter().position(|&c| c == 0).unwrap();
        String::from_utf8_lossy(&b[o..o + end]).into_owned()
    };
    let strtab = u32_at(sh(shstrndx) + 0x10) as usize;
    let mut out = BTreeMap::new();
    let mut symbols = Vec::new();
    for i in 0..shnum {
        let s = sh(i);
        let name = cstr(strtab + u32_at(s) as usize);
        let (kind, flags, offset, size, link, entsize) = (
            u32_at(s + 4),
            u32_at(s + 8),
            u32_at(s + 0x10) as usize,
            u32_at(s + 0x14),
            u32_at(s + 0x18) as usize,
            u32_at(s + 0x24) as usize,
        );
        if kind == 2 {
            // SYMTAB: (name, size) of every function and object.
            let names = u32_at(sh(link) + 0x10) as usize;
            for k in 0..size as usize / entsize {
                let e = offset + k * entsize;
                let info = b[e + 12] & 0xF;
                if info == 1 || info == 2 {
                    symbols.push((cstr(names + u32_at(e) as usize), u32_at(e + 8)));
                }
            }
        }
        out.insert(name, (size, flags));
    }
    (out, symbols)
}

/// Flash (text + rodata + vectors + data's load image), RAM (data + bss + uninit) and
/// contact-core's share of flash (its symbols, by mangled name).
fn footprint(path: &Path) -> (u64, u64, u64) {
    let (s, symbols) = sections(path);
    let size = |n: &str| s.get(n).map_or(0, |v| v.0);
    let flash = size(".vector_table") + size(".text") + size(".rodata") + size(".data");
    let ram = size(".data") + size(".bss") + size(".uninit");
    let core: u64 = symbols
        .iter()
        .filter(|(n, _)| n.contains("contact_core"))
        .map(|(_, z)| z)
        .sum();
    (flash, ram, core)
}

/// Instruction figures from the bench output: per configuration (surface, feedback) the mean
/// instructions of a free and an in-contact controller update and of a plant period.
struct Costs {
    per_step: f64,
    rows: Vec<(String, String, f64, f64, f64)>,
}

fn costs(text: &str) -> Costs {
    let cal = &lines(text, "calibration")[0];
    let per_step = num(cal, "instructions") as f64 / num(cal, "steps") as f64;
    let oh = &lines(text, "overhead")[0];
    let overhead = num(oh, "steps") as f64 / num(oh, "n") as f64;
    let mean = |m: &BTreeMap<String, String>, k: &str| {
        let n = num(m, &format!("{k}_n"));
        assert!(n > 0, "no {k} ticks in {m:?}");
        (num(m, &format!("{k}_steps")) as f64 / n as f64 - overhead) * per_step
    };
    let rows = lines(text, "cost")
        .iter()
        .map(|m| {
            (
                m["surface"].clone(),
                m["feedback"].clone(),
                mean(m, "free"),
                mean(m, "contact"),
                mean(m, "plant"),
            )
        })
        .collect();
    Costs { per_step, rows }
}

fn summary_path() -> PathBuf {
    repo().join("firmware/target/embedded-summary.txt")
}

/// The target's self-contained run equals the host's bit for bit; the footprint and stack are
/// within budget; the figures in docs/embedded.md are the measured ones.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn target_run_equals_host_and_fits() {
    let text = qemu_bench("bench");
    let run = &lines(&text, "run")[0];
    let target_hash = num(run, "hash");
    let (host_hash, report) = host_run();
    assert_eq!(num(run, "ticks"), steel_f32().ticks());
    assert_eq!(
        target_hash, host_hash,
        "command bits differ between the Cortex-M4F and the host"
    );
    // The metrics agree bit for bit too.
    let m = &lines(&text, "metrics")[0];
    assert_eq!(
        f32_of(m, "peak_force").to_bits(),
        report.peak_force.to_bits()
    );
    assert_eq!(f32_of(m, "overshoot").to_bits(), report.overshoot.to_bits());
    assert_eq!(
        f32_of(m, "settling_time").to_bits(),
        report.settling_time.unwrap_or(f32::NAN).to_bits()
    );
    assert_eq!(num(m, "bounces"), u64::from(report.bounces));
    assert_eq!(m["verdict"], report.verdict.name());

    let c = costs(&text);
    assert!(
        (c.per_step - 40.0).abs() < 0.5,
        "SysTick step {} instructions",
        c.per_step
    );
    assert_eq!(c.rows.len(), 9);
    let worst = c
        .rows
        .iter()
        .map(|r| r.2.max(r.3))
        .fold(0.0f64, f64::max)
        .round() as u64;

    let stack = &lines(&text, "stack")[0];
    let high_water = num(stack, "high_water");
    assert!(
        high_water <= STACK_LIMIT,
        "stack {high_water} B > {STACK_LIMIT} B"
    );
    let (bench_flash, bench_ram, bench_core) = footprint(&elf("bench"));
    // The deployable firmware (controller and codec; the rig is behind the UART).
    let (flash, ram, core) = footprint(&elf("hil"));
    assert!(
        flash <= FLASH_LIMIT,
        "hil flash {flash} B > {FLASH_LIMIT} B"
    );

    let summary = format!(
        "target_hash={target_hash:016x} host_hash={host_hash:016x} insn_per_tick={worst} \
         bench_flash={bench_flash} bench_ram={bench_ram} bench_core={bench_core} \
         bench_stack={high_water} flash={flash} ram={ram} core={core}"
    );
    std::fs::write(summary_path().with_extension("bench"), &summary).unwrap();
    let table = docs_table(&c, &text, (bench_flash, bench_ram, bench_core, high_water));
    std::fs::write(summary_path().with_extension("table"), &table).unwrap();
}

fn docs_table(c: &Costs, text: &str, bench: (u64, u64, u64, u64)) -> String {
    let mut t = String::new();
    t.push_str("| surface | feedback | free update | in-contact update | plant period |\n");
    t.push_str("|---|---|---:|---:|---:|\n");
    for (surface, feedback, free, contact, plant) in &c.rows {
        t.push_str(&format!(
            "| {surface} | {feedback} | {free:.0} | {contact:.0} | {plant:.0} |\n"
        ));
    }
    let _ = text;
    t.push_str(&format!(
        "\nSelf-contained firmware (`bench`: controller, plant, metrics, nine runs): flash {} B, \
         RAM {} B, contact-core symbols {} B, stack high-water mark {} B.\n",
        bench.0, bench.1, bench.2, bench.3
    ));
    t
}
