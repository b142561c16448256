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
/// The flash and stack budgets of every firmware program.
const FLASH_LIMIT: u64 = 64 * 1024;
const STACK_LIMIT: u64 = 8 * 1024;
/// The budget of the mean `Controller::update` (f32) in instructions over a phase (free
/// motion, contact), for every configuration `bench` measures: its SysTick mean and its exact
/// mean both.
/// QEMU's `-icount` counts instructions exactly, so this is a deterministic check, not a timing.
const INSN_LIMIT: u64 = 200;
/// The budget of the worst single `Controller::update` call (its exact count), for every
/// configuration.
const WORST_LIMIT: u64 = 300;
/// The largest difference between an update's SysTick mean (quantised to 40 instructions a
/// reading, averaged over the run's ticks) and its exact mean, instructions: the two
/// measurements on the target agree.
const MEAN_AGREEMENT: f64 = 12.0;

fn repo() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    root.canonicalize().unwrap_or_else(|_| root.to_path_buf())
}

/// Every program of `firmware/src/bin`, the cargo profile it is built with and the firmware
/// features it requires: `bench` (the instruction counts) and `hil` (the deployable
/// controller) for speed, `steel` (the self-contained run) for size; `bench` and `steel` run
/// the plant on the target (`sim`), `hil` links only the controller and the codec. Each must
/// fit the flash and stack budgets.
const PROGRAMS: [(&str, &str, &[&str]); 3] = [
    ("bench", "release", &["sim"]),
    ("hil", "release", &[]),
    ("steel", "release-size", &["sim"]),
];

fn elf(bin: &str) -> PathBuf {
    let profile = PROGRAMS
        .iter()
        .find(|p| p.0 == bin)
        .unwrap_or_else(|| panic!("{bin} is not in PROGRAMS"))
        .1;
    let p = repo()
        .join("firmware/target/thumbv7em-none-eabihf")
        .join(profile)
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
        .args([
            "-semihosting-config",
            "enable=on,target=native,arg=bench",
            "-kernel",
        ])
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

/// The laws of `steel`'s self-contained runs, by the name its lines carry: the paper's
/// acceleration and velocity feedback, and the robust preset (impact phase, loop-gain estimate).
const STEEL_LAWS: [&str; 2] = ["accel_velocity", "robust"];

/// The steel scenario of `law` (one of [`STEEL_LAWS`]) in `f32`, as the target runs it.
fn steel_f32(law: &str) -> SimConfig<f32> {
    let mut c = if law == "robust" {
        scenario::robust::<f32>(Surface::Steel)
    } else {
        scenario::paper::<f32>(Surface::Steel, Feedback::AccelVelocity)
    };
    c.duration = DURATION;
    c
}

/// The host's run of `law`'s scenario: hash and the metrics report.
fn host_run(law: &str) -> (u64, contact_core::metrics::Report<f32>) {
    let mut sim = Simulation::new(&steel_f32(law)).unwrap();
    let mut commands = Vec::new();
    let report = sim.run(|r| commands.push(r.output.command));
    (fnv1a(commands), report)
}

/// No firmware program escapes the footprint check: `PROGRAMS` lists exactly the binaries of
/// `firmware/src/bin`.
#[test]
fn every_firmware_program_has_a_budget_check() {
    let mut found: Vec<String> = std::fs::read_dir(repo().join("firmware/src/bin"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let listed: Vec<String> = PROGRAMS.iter().map(|p| p.0.to_string()).collect();
    assert_eq!(found, listed);
    let manifest = std::fs::read_to_string(repo().join("firmware/Cargo.toml")).unwrap();
    for (bin, _, features) in PROGRAMS {
        assert_eq!(
            required_features(&manifest, bin),
            features,
            "{bin}: firmware/Cargo.toml's required-features"
        );
    }
}

/// The `required-features` of the `[[bin]]` named `bin` in a manifest (none when the program
/// has no `[[bin]]` section or no such line).
fn required_features(manifest: &str, bin: &str) -> Vec<String> {
    let name = format!("name = \"{bin}\"");
    manifest
        .split("[[bin]]")
        .skip(1)
        .map(|s| s.split("\n[").next().unwrap_or(""))
        .find(|s| s.lines().any(|l| l.trim() == name))
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.trim().strip_prefix("required-features = "))
        })
        .map(|list| {
            list.trim_matches(['[', ']'])
                .split(',')
                .map(|f| f.trim().trim_matches('"').to_string())
                .filter(|f| !f.is_empty())
                .collect()
        })
        .unwrap_or_default()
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

/// A function or object of an ELF's symbol table.
struct Symbol {
    name: String,
    address: u64,
    size: u64,
}

/// Section name -> (size, flags).
type Sections = BTreeMap<String, (u64, u64)>;

/// The sections and symbols of a 32-bit little-endian ELF.
fn sections(path: &Path) -> (Sections, Vec<Symbol>) {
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
                    symbols.push(Symbol {
                        name: cstr(names + u32_at(e) as usize),
                        address: u32_at(e + 4),
                        size: u32_at(e + 8),
                    });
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
        .filter(|s| s.name.contains("contact_core"))
        .map(|s| s.size)
        .sum();
    (flash, ram, core)
}

/// The figures of one phase (free motion or contact) of one configuration: the SysTick mean
/// of an update, the exact mean, the worst single update (exact) and its tick.
struct Phase {
    mean: f64,
    exact: f64,
    worst: u64,
    worst_tick: u64,
}

/// Instruction figures from the bench output, per configuration (surface, feedback): a free
/// and an in-contact controller update, and the mean plant period.
struct Costs {
    per_step: f64,
    rows: Vec<(String, String, Phase, Phase, f64)>,
}

fn costs(text: &str) -> Costs {
    let cal = &lines(text, "calibration")[0];
    let per_step = num(cal, "instructions") as f64 / num(cal, "steps") as f64;
    let oh = &lines(text, "overhead")[0];
    let overhead = num(oh, "steps") as f64 / num(oh, "n") as f64;
    // The exact length of an empty bracket: the SysTick reads themselves.
    let empty = num(oh, "exact");
    let mean = |m: &BTreeMap<String, String>, k: &str| {
        let n = num(m, &format!("{k}_n"));
        assert!(n > 0, "no {k} ticks in {m:?}");
        (num(m, &format!("{k}_steps")) as f64 / n as f64 - overhead) * per_step
    };
    let phase = |m: &BTreeMap<String, String>, k: &str| {
        let n = num(m, &format!("{k}_n"));
        let worst = num(m, &format!("{k}_exact_max"));
        assert!(worst > empty, "{k}: {m:?}");
        Phase {
            mean: mean(m, k),
            exact: num(m, &format!("{k}_exact")) as f64 / n as f64 - empty as f64,
            worst: worst - empty,
            worst_tick: num(m, &format!("{k}_exact_max_tick")),
        }
    };
    let rows = lines(text, "cost")
        .iter()
        .map(|m| {
            (
                m["surface"].clone(),
                m["feedback"].clone(),
                phase(m, "free"),
                phase(m, "contact"),
                mean(m, "plant"),
            )
        })
        .collect();
    Costs { per_step, rows }
}

fn summary_path() -> PathBuf {
    repo().join("firmware/target/embedded-summary.txt")
}

/// The target's self-contained run (`steel`) equals the host's bit for bit; every program's
/// flash and stack are within budget; the figures in docs/embedded.md are the measured ones.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn target_run_equals_host_and_fits() {
    let text = qemu_bench("steel");
    let (runs, metrics) = (lines(&text, "run"), lines(&text, "metrics"));
    assert_eq!(runs.len(), STEEL_LAWS.len(), "{text}");
    let (mut target_hashes, mut host_hashes) = (Vec::new(), Vec::new());
    for law in STEEL_LAWS {
        let of_law = |l: &Vec<BTreeMap<String, String>>| {
            l.iter()
                .find(|m| m.get("feedback").map(String::as_str) == Some(law))
                .unwrap_or_else(|| panic!("no line of {law} in {text}"))
                .clone()
        };
        let (run, m) = (of_law(&runs), of_law(&metrics));
        let target_hash = num(&run, "hash");
        let (host_hash, report) = host_run(law);
        assert_eq!(num(&run, "ticks"), steel_f32(law).ticks(), "{law}");
        assert_eq!(
            target_hash, host_hash,
            "{law}: command bits differ between the Cortex-M4F and the host"
        );
        // The metrics agree bit for bit too.
        assert_eq!(
            f32_of(&m, "peak_force").to_bits(),
            report.peak_force.to_bits(),
            "{law}"
        );
        assert_eq!(
            f32_of(&m, "overshoot").to_bits(),
            report.overshoot.to_bits(),
            "{law}"
        );
        assert_eq!(
            f32_of(&m, "settling_time").to_bits(),
            report.settling_time.unwrap_or(f32::NAN).to_bits(),
            "{law}"
        );
        assert_eq!(num(&m, "bounces"), u64::from(report.bounces), "{law}");
        assert_eq!(m["verdict"], report.verdict.name(), "{law}");
        target_hashes.push(format!("{target_hash:016x}"));
        host_hashes.push(format!("{host_hash:016x}"));
    }
    let steel_stack = num(&lines(&text, "stack")[0], "high_water");

    let text = qemu_bench("bench");
    let c = costs(&text);
    assert!(
        (c.per_step - 40.0).abs() < 0.5,
        "SysTick step {} instructions",
        c.per_step
    );
    // The paper's nine configurations, the robust preset on each surface, the robust preset
    // with the loop-gain estimate.
    assert_eq!(c.rows.len(), 13);
    let (mut worst_mean, mut worst_call) = (0.0f64, 0u64);
    for (surface, feedback, free, contact, _) in &c.rows {
        for (name, p) in [("free", free), ("contact", contact)] {
            let what = format!("{surface} {feedback}, {name}");
            assert!(
                p.mean.round() as u64 <= INSN_LIMIT && p.exact.round() as u64 <= INSN_LIMIT,
                "{what}: Controller::update {:.1} (SysTick) / {:.1} (exact) instructions a \
                 call > {INSN_LIMIT}",
                p.mean,
                p.exact
            );
            assert!(
                p.worst <= WORST_LIMIT,
                "{what}: worst Controller::update {} instructions (tick {}) > {WORST_LIMIT}",
                p.worst,
                p.worst_tick
            );
            assert!(
                (p.mean - p.exact).abs() <= MEAN_AGREEMENT,
                "{what}: SysTick mean {:.1} and exact mean {:.1} disagree",
                p.mean,
                p.exact
            );
            // The worst call is one of the calls the mean is taken over.
            assert!(p.worst as f64 >= p.exact, "{what}");
            worst_mean = worst_mean.max(p.mean).max(p.exact);
            worst_call = worst_call.max(p.worst);
        }
    }
    let worst = worst_mean.round() as u64;
    let bench_stack = num(&lines(&text, "stack")[0], "high_water");

    // Every program within budget (hil's stack is checked in its sessions).
    let mut rows = Vec::new();
    for (bin, profile, features) in PROGRAMS {
        let (flash, ram, core) = footprint(&elf(bin));
        assert!(
            flash <= FLASH_LIMIT,
            "{bin} flash {flash} B > {FLASH_LIMIT} B"
        );
        let stack = match bin {
            "bench" => Some(bench_stack),
            "steel" => Some(steel_stack),
            _ => None,
        };
        if let Some(stack) = stack {
            assert!(
                stack <= STACK_LIMIT,
                "{bin} stack {stack} B > {STACK_LIMIT} B"
            );
        }
        rows.push((bin, profile, features, flash, ram, core, stack));
    }
    let (flash, ram, _) = footprint(&elf("hil"));
    let summary = format!(
        "target_hash={} host_hash={} insn_per_tick={worst} \
         insn_worst={worst_call} bench_stack={} flash={flash} ram={ram}",
        target_hashes.join(","),
        host_hashes.join(","),
        bench_stack.max(steel_stack)
    );
    std::fs::write(summary_path().with_extension("bench"), &summary).unwrap();
    std::fs::write(
        summary_path().with_extension("table"),
        docs_table(&c, &rows),
    )
    .unwrap();
}

/// Per program: name, cargo profile, firmware features, flash, RAM, contact-core's share, stack
/// high-water mark.
type FootprintRow<'a> = (&'a str, &'a str, &'a [&'a str], u64, u64, u64, Option<u64>);

fn docs_table(c: &Costs, rows: &[FootprintRow]) -> String {
    let mut t = String::new();
    t.push_str("Instructions of `Controller::update` (QEMU `-icount shift=0`, SysTick step ");
    t.push_str(&format!(
        "{:.1} instructions): the mean per call from SysTick, the exact mean, and the worst \
         single call (exact; its tick in brackets), in free motion and in contact; and the mean \
         plant period:\n\n",
        c.per_step
    ));
    t.push_str(
        "| surface | feedback | free: mean | free: exact mean | free: worst | contact: mean \
         | contact: exact mean | contact: worst | plant period |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (surface, feedback, free, contact, plant) in &c.rows {
        t.push_str(&format!("| {surface} | {feedback} |"));
        for p in [free, contact] {
            t.push_str(&format!(
                " {:.0} | {:.1} | {} ({}) |",
                p.mean, p.exact, p.worst, p.worst_tick
            ));
        }
        t.push_str(&format!(" {plant:.0} |\n"));
    }
    t.push_str(
        "\nFootprint (bytes; flash = vectors + text + rodata + data image, RAM = data + bss; \
         budget 64 KiB flash, 8 KiB stack):\n\n\
         | program | profile | firmware features | flash | RAM | contact-core symbols in flash | stack high-water mark |\n\
         |---|---|---|---:|---:|---:|---:|\n",
    );
    for (bin, profile, features, flash, ram, core, stack) in rows {
        let what = match *bin {
            "bench" => "`bench` (instruction counts: controller + plant, thirteen runs)",
            "hil" => "`hil` (controller + codec; the deployable part)",
            _ => "`steel` (self-contained run: controller + plant + metrics)",
        };
        let stack = stack.map_or("checked per session".to_string(), |s| s.to_string());
        let features = std::iter::once("panic-never")
            .chain(features.iter().copied())
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(", ");
        t.push_str(&format!(
            "| {what} | `{profile}` | {features} | {flash} | {ram} | {core} | {stack} |\n"
        ));
    }
    t
}

/// Cortex-M4 cycles of one instruction, (best, worst), from its disassembly: ARM Cortex-M4
/// Technical Reference Manual r0p1, Table 3-1 (integer: 1 for data processing and multiply,
/// 2 for a load or store, 1 when pipelined behind another, 1 + N for multiple transfers,
/// 1 + P for a taken branch with P = 1 to 3 pipeline refill) and Table 7-1 (FPU: 1 for
/// VADD/VSUB/VMUL/VABS/VNEG/VCMP/VCVT/VMOV/VMRS, 3 for VMLA/VMLS/VFMA/VFMS, 14 for
/// VDIV/VSQRT, 2 for VLDR/VSTR, 1 + N for VLDM/VSTM/VPUSH/VPOP). Zero flash wait states
/// (at 168 MHz an STM32F4's ART accelerator hides most of them).
fn cycles(text: &str) -> (u32, u32, &'static str) {
    let mut it = text.split_whitespace();
    let mnemonic = it.next().unwrap_or("");
    let operands: String = it.collect::<Vec<_>>().join(" ");
    let base = mnemonic.trim_end_matches(".w").trim_end_matches(".n");
    let registers = || {
        // {r4, r5, r7, lr} or {d8-d9}: words transferred.
        let inner = operands
            .split('{')
            .nth(1)
            .and_then(|r| r.split('}').next())
            .unwrap_or("");
        inner
            .split(',')
            .map(|r| {
                let r = r.trim();
                let words = if r.starts_with('d') { 2 } else { 1 };
                match r.split_once('-') {
                    Some((a, b)) => {
                        let n = |x: &str| {
                            x.trim_start_matches(|c: char| c.is_alphabetic())
                                .parse::<u32>()
                                .unwrap_or(0)
                        };
                        words * (n(b) + 1).saturating_sub(n(a))
                    }
                    None => words,
                }
            })
            .sum::<u32>()
    };
    let conditional_branch =
        base.len() == 3 && base.starts_with('b') && !matches!(base, "bic" | "blx");
    match base {
        _ if base.starts_with("vdiv") || base.starts_with("vsqrt") => (14, 14, "fp div/sqrt"),
        _ if ["vmla", "vmls", "vfma", "vfms", "vnml", "vfnm"]
            .iter()
            .any(|p| base.starts_with(p)) =>
        {
            (3, 3, "fp multiply-accumulate")
        }
        _ if base.starts_with("vldr") || base.starts_with("vstr") => (2, 2, "fp load/store"),
        _ if ["vldm", "vstm", "vpush", "vpop"]
            .iter()
            .any(|p| base.starts_with(p)) =>
        {
            let n = registers();
            (1 + n, 1 + n, "fp load/store")
        }
        _ if base.starts_with('v') => (1, 1, "fp arithmetic/move"),
        "push" | "pop" | "ldm" | "ldmia" | "stm" | "stmia" | "stmdb" | "ldmdb" => {
            let n = registers();
            if base == "pop" && operands.contains("pc") {
                (2 + n, 4 + n, "load/store multiple")
            } else {
                (1 + n, 1 + n, "load/store multiple")
            }
        }
        "b" | "bl" | "bx" | "blx" => (2, 4, "branch"),
        "cbz" | "cbnz" => (1, 4, "branch"),
        _ if conditional_branch => (1, 4, "branch"),
        _ if base.starts_with("ldrd") || base.starts_with("strd") => (2, 3, "load/store"),
        _ if base.starts_with("ldr") || base.starts_with("str") => (1, 2, "load/store"),
        _ if base.starts_with("sdiv") || base.starts_with("udiv") => (2, 12, "integer divide"),
        _ => (1, 1, "integer"),
    }
}

/// The dynamic instruction mix of `Controller::update` (every call of the bench's thirteen
/// configurations), from QEMU's per-instruction trace restricted to the controller's
/// functions; cross-checked against the exact count on the target.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn target_instruction_mix_gives_cycle_estimate() {
    let bench = elf("bench");
    let (_, symbols) = sections(&bench);
    let find = |needle: &str| {
        symbols
            .iter()
            .find(|s| s.name.contains(needle))
            .unwrap_or_else(|| panic!("no symbol {needle}"))
    };
    // LTO may keep `Controller::update` out of line (then its calls are counted at its entry
    // and the wrapper's own instructions left out) or inline it into the wrapper (then the
    // wrapper is the update).
    let update = symbols
        .iter()
        .find(|s| s.name.contains("Controller$LT$T$GT$6update"));
    let tick = find("controller_tick");
    // The tick path: every function of contact-core's controller module that is not
    // construction (new, validate, design, paper), and the bench's out-of-line wrapper.
    let construction = ["3new", "8validate", "6design", "5paper"];
    let path: Vec<&Symbol> = symbols
        .iter()
        .filter(|s| {
            (s.name.contains("12contact_core10controller")
                && !construction.iter().any(|c| s.name.contains(c)))
                || s.name.contains("controller_tick")
        })
        .collect();
    assert!(!path.is_empty(), "controller_tick");
    let ranges: Vec<String> = path
        .iter()
        .map(|s| format!("0x{:x}+0x{:x}", s.address & !1, s.size))
        .collect();
    let log = repo().join("firmware/target/mix.log");
    let out = Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args(["-monitor", "none", "-serial", "null"])
        .args(["-icount", "shift=0,sleep=off", "-singlestep"])
        .args(["-d", "in_asm,exec,nochain", "-dfilter", &ranges.join(",")])
        .arg("-D")
        .arg(&log)
        // Without the exact counts, which run every update forty times more.
        .args([
            "-semihosting-config",
            "enable=on,target=native,arg=bench,arg=no-exact",
            "-kernel",
        ])
        .arg(&bench)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&log).unwrap();
    let _ = std::fs::remove_file(&log);
    // "0x000009c0:  b5f0       push     {r4, r5, r6, r7, lr}" once per translation;
    // "Trace 0: 0x... [00800400/000009c0/...] symbol" once per execution.
    let mut disasm: BTreeMap<u64, String> = BTreeMap::new();
    let mut executed: BTreeMap<u64, u64> = BTreeMap::new();
    // Instructions from one entry of the wrapper to the next: one call each; the longest.
    let entry = tick.address & !1;
    let (mut call, mut longest) = (0u64, 0u64);
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("0x") {
            if let Some((addr, ins)) = rest.split_once(":  ") {
                let a = u64::from_str_radix(addr, 16).unwrap();
                // Skip the encoding (hex halfwords) to the mnemonic.
                let ins = ins
                    .split_whitespace()
                    .skip_while(|w| w.len() == 4 && w.chars().all(|c| c.is_ascii_hexdigit()))
                    .collect::<Vec<_>>()
                    .join(" ");
                disasm.insert(a, ins);
            }
        } else if line.starts_with("Trace ") {
            let pc = line
                .split('[')
                .nth(1)
                .and_then(|r| r.split('/').nth(1))
                .unwrap();
            let pc = u64::from_str_radix(pc, 16).unwrap();
            if pc == entry {
                longest = longest.max(call);
                call = 0;
            }
            call += 1;
            *executed.entry(pc).or_default() += 1;
        }
    }
    let longest = longest.max(call);
    let tick_calls = executed[&(tick.address & !1)];
    let calls = update.map_or(tick_calls, |u| executed[&(u.address & !1)]);
    let wrapper = tick.address & !1..(tick.address & !1) + tick.size;
    let counted = |pc: &u64| update.is_none() || !wrapper.contains(pc);
    let total: u64 = executed.values().sum();
    let inside: u64 = executed
        .iter()
        .filter(|(pc, _)| counted(pc))
        .map(|(_, n)| n)
        .sum();
    let per_update = inside as f64 / calls as f64;
    let (mut lo, mut hi) = (0u64, 0u64);
    let mut classes: BTreeMap<&str, u64> = BTreeMap::new();
    for (pc, n) in &executed {
        if !counted(pc) {
            continue;
        }
        let ins = disasm
            .get(pc)
            .unwrap_or_else(|| panic!("no disassembly at {pc:#x}"));
        let (a, b, class) = cycles(ins);
        lo += u64::from(a) * n;
        hi += u64::from(b) * n;
        *classes.entry(class).or_default() += n;
    }
    // The exact count on the target agrees: its bracket holds the wrapper's call and the
    // second SysTick read, its empty bracket the two reads, so the difference is the call
    // instruction, which the trace does not see, against the one read, which the empty
    // bracket takes off twice over.
    let bench_text = qemu_bench("bench");
    let c = costs(&bench_text);
    let rows = lines(&bench_text, "cost");
    let n: u64 = rows
        .iter()
        .map(|m| num(m, "free_n") + num(m, "contact_n"))
        .sum();
    let exact: f64 = c
        .rows
        .iter()
        .zip(&rows)
        .map(|(r, m)| r.2.exact * num(m, "free_n") as f64 + r.3.exact * num(m, "contact_n") as f64)
        .sum::<f64>()
        / n as f64;
    let traced = total as f64 / tick_calls as f64;
    assert!(
        (exact - traced).abs() <= 1.0,
        "trace {traced:.1} vs exact count {exact:.1} instructions per update"
    );
    // And so does the worst single call.
    let worst = c.rows.iter().map(|r| r.2.worst.max(r.3.worst)).max();
    assert!(
        worst.is_some_and(|w| w.abs_diff(longest) <= 1),
        "longest traced call {longest} vs worst exact count {worst:?} instructions"
    );
    let (lo, hi) = (lo as f64 / calls as f64, hi as f64 / calls as f64);
    let mut t = format!(
        "Instruction mix of `Controller::update` over its {calls} calls in `bench` (QEMU \
         `-singlestep -d in_asm,exec` restricted to the controller's functions): \
         {per_update:.1} instructions per call inside the controller's functions (the exact \
         count on the target, the wrapper's call included: {exact:.1}).\n\n\
         | class | share |\n|---|---:|\n"
    );
    for (class, k) in &classes {
        t.push_str(&format!(
            "| {class} | {:.1} % |\n",
            100.0 * *k as f64 / inside as f64
        ));
    }
    t.push_str(&format!(
        "\nEstimated Cortex-M4F cycles per update: {lo:.0} to {hi:.0} (best: every load \
         pipelined, every branch not taken or refilled in one cycle; worst: no pipelining, \
         3-cycle refills), {:.2} to {:.2} us at 168 MHz.\n",
        lo / 168.0,
        hi / 168.0
    ));
    std::fs::write(summary_path().with_extension("mix"), t).unwrap();
}

// ---- hardware in the loop: the firmware's controller against the host's device emulator ----

use contact_core::controller::{Controller, Measurement};
use contact_core::plant::Plant;
use contact_core::sim::{TickRecord, Truth};
use contact_io::emulator::{Emulator, EmulatorConfig, EmulatorReport, Faults, SessionEnd};
use contact_io::recorder::{run_metadata, RecorderOptions, StateMsg};
use contact_io::serial::Port;
use contact_io::wire::{CommandFrame, ControllerMsg, Decoder, RigMsg, SensorFrame};
use std::io::{self, Read, Write};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// Control periods of the firmware's run (as `firmware/src/bin/hil.rs`).
const HIL_TICKS: usize = 500;

/// A port that copies what crosses it: the sensor frames the emulator sends and the commands
/// the firmware answers, decoded with the same codec.
struct Tap<P> {
    inner: P,
    from_device: Decoder<RigMsg>,
    from_host: Decoder<ControllerMsg>,
    sensors: Vec<SensorFrame>,
    commands: Vec<CommandFrame>,
}

impl<P> Tap<P> {
    fn new(inner: P) -> Self {
        Self {
            inner,
            from_device: Decoder::new(),
            from_host: Decoder::new(),
            sensors: Vec::new(),
            commands: Vec::new(),
        }
    }
}

impl<P: Read> Read for Tap<P> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if let Some(Ok(ControllerMsg::Command(c))) = self.from_host.feed(b) {
                self.commands.push(c);
            }
        }
        Ok(n)
    }
}

impl<P: Write> Write for Tap<P> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        for &b in &buf[..n] {
            if let Some(Ok(RigMsg::Sensor(s))) = self.from_device.feed(b) {
                self.sensors.push(s);
            }
        }
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

impl<P: Port> Port for Tap<P> {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        self.inner.set_read_timeout(timeout)
    }
}

/// The rig the emulator serves: the steel impact of the robust preset, which `hil` runs
/// (`f64` plant; the plant is the paper's, the controller the recording names is the preset).
fn rig_f64() -> SimConfig<f64> {
    let mut c = scenario::robust::<f64>(Surface::Steel);
    c.duration = DURATION;
    c
}

/// The host's end of the firmware's UART: a TCP connection from QEMU
/// (`-serial tcp:127.0.0.1:PORT`). A pseudo-terminal (`-serial pty`) works too, but QEMU
/// polls a pty's connection state on a timer and stalls delivery now and then, which a
/// lockstep test cannot tell from a lost frame.
struct Line(std::net::TcpStream);

impl Read for Line {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        self.0.read(buf)
    }
}

impl Write for Line {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.0.flush()
    }
}

impl Port for Line {
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        self.0
            .set_read_timeout(Some(timeout.max(Duration::from_millis(1))))
    }
}

/// QEMU running `hil`, its UART0 connected to a TCP listener on 127.0.0.1: the process, the
/// line, and a thread collecting what the firmware prints.
fn qemu_hil(elf: &Path) -> (Child, Line, std::thread::JoinHandle<String>) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let mut child = Command::new("qemu-system-arm")
        .args([
            "-M",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
            "-nographic",
            "-monitor",
            "none",
        ])
        .arg("-serial")
        .arg(format!("tcp:127.0.0.1:{port},nodelay=on"))
        .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("qemu-system-arm runs (scripts/embedded.sh installs it)");
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stdout.read_to_string(&mut text);
        text
    });
    listener.set_nonblocking(false).unwrap();
    let (stream, _) = listener.accept().unwrap();
    stream.set_nodelay(true).unwrap();
    (child, Line(stream), reader)
}

/// What the firmware printed, once QEMU has exited (killed after `limit`).
fn finish(
    mut child: Child,
    reader: std::thread::JoinHandle<String>,
    limit: Duration,
) -> BTreeMap<String, String> {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = child.wait().unwrap();
    let text = reader.join().unwrap();
    assert!(status.success(), "firmware failed ({status}): {text}");
    lines(&text, "hil")
        .pop()
        .unwrap_or_else(|| panic!("no counters from the firmware: {text}"))
}

/// One session: the emulator (`config`) on QEMU's UART; the tapped traffic, the emulator's
/// report and the firmware's counters. The firmware's stack stayed within budget.
fn hil_session(config: EmulatorConfig) -> (Tap<Line>, EmulatorReport, BTreeMap<String, String>) {
    hil_session_of(&elf("hil"), config)
}

/// The `hil` firmware as a user builds it with their own lost-period limit:
/// `scripts/embedded.sh` builds it with `CONTACT_LOST_PERIODS=3` and keeps it under this name.
const USER_BUILD: (&str, u64) = ("hil-lost3", 3);

/// [`hil_session`] with the firmware at `elf`.
fn hil_session_of(
    elf: &Path,
    config: EmulatorConfig,
) -> (Tap<Line>, EmulatorReport, BTreeMap<String, String>) {
    let (child, mut line, reader) = qemu_hil(elf);
    // The firmware waits for a first byte: an empty frame, ignored by every decoder.
    line.write_all(&[0]).unwrap();
    let mut tap = Tap::new(line);
    let report = Emulator::new(&rig_f64(), config).unwrap().run(&mut tap);
    let counters = finish(child, reader, Duration::from_secs(20));
    let stack = num(&counters, "stack");
    assert!(
        stack <= STACK_LIMIT,
        "hil stack {stack} B > {STACK_LIMIT} B"
    );
    (tap, report, counters)
}

/// The commands of the in-process arrangement when the controller does not act on the frames
/// of the device ticks in `missed` (the plant holds the last command through them, as the
/// emulator does): one per tick acted on, over `ticks` device ticks.
fn commands_missing(ticks: u64, missed: &[u64]) -> Vec<f64> {
    let rig = rig_f64();
    let cfg = steel_f32("robust");
    let mut plant = Plant::new(&rig.plant, rig.dt).unwrap();
    let kinematics = cfg.plant.kinematics();
    let mut controller = Controller::<f32>::new(&cfg.controller, &kinematics, cfg.dt).unwrap();
    let (mut command, mut out) = (0.0f64, Vec::new());
    for k in 0..ticks {
        if !missed.contains(&k) {
            let m = plant.measurement();
            let m32 = Measurement {
                position: m.position as f32,
                velocity: m.velocity as f32,
                acceleration: m.acceleration as f32,
                force: m.force as f32,
            };
            command = f64::from(controller.update(&m32, cfg.force.f_d).command);
            out.push(command);
        }
        plant.step(command, 0.0);
    }
    out
}

/// The in-process simulation of the same arrangement: the `f64` plant, an `f32` controller fed
/// the readings rounded to `f32`, its command widened to `f64`. Per tick: the sensor frame's
/// measurement, the command, and the record for the recording.
fn in_process(ticks: usize) -> Vec<(Measurement<f64>, f64, TickRecord<f64>)> {
    let rig = rig_f64();
    let cfg = steel_f32("robust");
    let mut plant = Plant::new(&rig.plant, rig.dt).unwrap();
    let kinematics = cfg.plant.kinematics();
    let mut controller = Controller::<f32>::new(&cfg.controller, &kinematics, cfg.dt).unwrap();
    let mut out = Vec::new();
    for k in 0..ticks {
        let m = plant.measurement();
        let m32 = Measurement {
            position: m.position as f32,
            velocity: m.velocity as f32,
            acceleration: m.acceleration as f32,
            force: m.force as f32,
        };
        let o = controller.update(&m32, cfg.force.f_d);
        let command = f64::from(o.command);
        let t = k as f64 * rig.dt;
        let record = TickRecord {
            tick: k as u64,
            t,
            measurement: m,
            force_desired: rig.force.f_d,
            disturbance: 0.0,
            output: contact_core::controller::Output {
                command,
                mode: o.mode,
                event: o.event,
                terms: contact_core::controller::Terms {
                    u_f: f64::from(o.terms.u_f),
                    u_p: f64::from(o.terms.u_p),
                    u_v: f64::from(o.terms.u_v),
                    u_a: f64::from(o.terms.u_a),
                    theta_ref: f64::from(o.terms.theta_ref),
                    unsaturated: f64::from(o.terms.unsaturated),
                    saturated: o.terms.saturated,
                },
            },
            truth: Truth::of(plant.state()),
        };
        out.push((m, command, record));
        plant.step(command, 0.0);
    }
    out
}

fn same_measurement(s: &SensorFrame, m: &Measurement<f64>) -> bool {
    let r = s.measurement();
    [r.position, r.velocity, r.acceleration, r.force]
        .iter()
        .zip([m.position, m.velocity, m.acceleration, m.force])
        .all(|(a, b)| a.to_bits() == b.to_bits())
}

/// The robust preset over a real (emulated) serial line: the Cortex-M4F runs the
/// controller, the host's emulator the rig. Every command equals the in-process simulation's
/// bit for bit; the run is recorded to MCAP and reads back.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn hil_run_equals_in_process_simulation() {
    let (tap, report, counters) = hil_session(EmulatorConfig::lockstep());
    assert_eq!(report.end, SessionEnd::Stopped, "{report:?}");
    assert!(report.stop_received);
    assert_eq!(num(&counters, "ticks"), HIL_TICKS as u64, "{counters:?}");
    assert_eq!(counters["end"], "completed", "{counters:?}");
    for k in [
        "framing",
        "checksum",
        "sequence",
        "non_finite",
        "restarts",
        "lost_max",
    ] {
        assert_eq!(num(&counters, k), 0, "{k}: {counters:?}");
    }
    assert_eq!(
        report.wire_errors + report.sequence_errors + report.bad_commands,
        0
    );

    let reference = in_process(HIL_TICKS);
    // HIL_TICKS commands, then the STOP answering the last frame (repeated until the emulator
    // acknowledged it).
    assert!(tap.commands.len() > HIL_TICKS);
    assert!(tap.commands[HIL_TICKS..]
        .iter()
        .all(|c| c.is_stop() && c.command == 0.0));
    assert_eq!(num(&counters, "stop_acked"), 1, "{counters:?}");
    let mut differ = None;
    for (k, (m, command, _)) in reference.iter().enumerate() {
        assert!(
            same_measurement(&tap.sensors[k], m),
            "sensor frame {k} differs"
        );
        assert_eq!(tap.commands[k].seq, k as u32);
        if tap.commands[k].command.to_bits() != command.to_bits() && differ.is_none() {
            differ = Some(k);
        }
    }
    let hil = if differ.is_none() { "equal" } else { "differ" };
    let target_hash = num(&counters, "hash");
    assert_eq!(
        target_hash,
        fnv1a(reference.iter().map(|r| r.1 as f32)),
        "firmware hash"
    );

    // Record on the host, as a lab run would be, and read it back.
    let path = repo().join("firmware/target/hil.mcap");
    let config = contact_io::config_json(&rig_f64());
    let meta = run_metadata(
        rig_f64().dt,
        &[("backend", "qemu-mps2-an386-uart0".to_string())],
    );
    let mut recorder = RecorderOptions::new(config)
        .run_metadata(meta)
        .create(&path)
        .unwrap();
    for (k, (_, _, record)) in reference.iter().enumerate() {
        let mut r = *record;
        // What crossed the line: the frame's readings and the firmware's command.
        r.measurement = tap.sensors[k].measurement();
        r.output.command = tap.commands[k].command;
        assert!(recorder.record_state(StateMsg {
            record: r,
            has_truth: false
        }));
    }
    let summary = recorder.finish();
    let _ = summary;
    let run = contact_io::read_run(&path).unwrap();
    assert_eq!(run.ticks.len(), HIL_TICKS);
    for (k, t) in run.ticks.iter().enumerate() {
        assert_eq!(
            t.output.command.to_bits(),
            tap.commands[k].command.to_bits()
        );
    }
    std::fs::write(
        summary_path().with_extension("hil"),
        format!(
            "hil={hil} hil_stack={} mcap={}",
            num(&counters, "stack"),
            path.display()
        ),
    )
    .unwrap();
    assert_eq!(differ, None, "first differing command at tick {differ:?}");
}

/// The firmware's counters that count bad frames, by kind.
const BAD_FRAME_COUNTERS: [&str; 4] = ["framing", "checksum", "sequence", "non_finite"];

/// Device tick of the first bad frame.
const AT: u64 = 200;

/// Every kind of bad frame from the emulator reaches the firmware over the UART: it counts it
/// under its kind and never acts on it (no controller update, no command answers it). The
/// emulator lets the periods the firmware cannot answer elapse with the held command (as a
/// rig would), so the number of periods lost is exact on any machine: below the firmware's
/// limit it carries on, and every command it sends equals the in-process arrangement's with
/// those ticks missed, bit for bit.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn hil_bad_frames_are_counted_by_kind_and_never_acted_on() {
    let at = Some(AT);
    let none = Faults::default();
    // (fault, the counter it moves, device ticks not acted on, periods lost as the firmware
    // counts them, the sequence numbers skipped from AT on)
    let cases = [
        (
            Faults {
                corrupt_crc: at,
                ..none
            },
            "checksum",
            vec![AT],
            1,
            0,
        ),
        (
            Faults {
                truncate_frame: at,
                ..none
            },
            "framing",
            vec![AT],
            1,
            0,
        ),
        (
            Faults {
                nan_force: at,
                ..none
            },
            "non_finite",
            vec![AT],
            1,
            0,
        ),
        // Nothing arrives for AT; frame AT + 1 shows the gap and is not acted on either.
        (
            Faults {
                drop_frame: at,
                ..none
            },
            "sequence",
            vec![AT, AT + 1],
            2,
            0,
        ),
        // Frame AT - 1 again, then AT in sequence: no device period is lost.
        (
            Faults {
                repeat_frame: at,
                ..none
            },
            "sequence",
            vec![],
            1,
            0,
        ),
        // Frame AT numbered AT + 1 (a gap of one), then numbering goes on from there.
        (
            Faults {
                skip_sequence: at,
                ..none
            },
            "sequence",
            vec![AT],
            2,
            1,
        ),
    ];
    for (faults, counter, missed, lost, skipped) in cases {
        let config = EmulatorConfig::lockstep()
            .with_faults(faults)
            .elapsing_lost_periods();
        let (tap, report, counters) = hil_session(config);
        let name = format!("{faults:?}");
        assert_eq!(report.end, SessionEnd::Stopped, "{name}: {report:?}");
        assert_eq!(counters["end"], "completed", "{name}: {counters:?}");
        assert_eq!(
            num(&counters, "ticks"),
            HIL_TICKS as u64,
            "{name}: {counters:?}"
        );
        for k in BAD_FRAME_COUNTERS {
            let expected = u64::from(k == counter);
            assert_eq!(num(&counters, k), expected, "{name} {k}: {counters:?}");
        }
        assert_eq!(num(&counters, "lost_max"), lost, "{name}: {counters:?}");
        assert!(
            lost < num(&counters, "lost_limit"),
            "{name}: the firmware's lost-period limit is too small for this test"
        );
        assert_eq!(
            report.lost_periods,
            missed.len() as u64,
            "{name}: {report:?}"
        );
        let ticks = HIL_TICKS as u64 + missed.len() as u64;
        assert_eq!(report.ticks, ticks, "{name}: {report:?}");
        // The answers, then STOP (repeated until acknowledged).
        let (answers, stops) = tap.commands.split_at(HIL_TICKS);
        assert!(!stops.is_empty() && stops.iter().all(|c| c.is_stop() && c.command == 0.0));
        let reference = commands_missing(ticks, &missed);
        let acted: Vec<u64> = (0..ticks).filter(|k| !missed.contains(k)).collect();
        for ((c, want), k) in answers.iter().zip(&reference).zip(&acted) {
            assert_eq!(c.command.to_bits(), want.to_bits(), "{name}: tick {k}");
            // Each answers the frame of its tick: none answers a bad frame.
            let seq = k + if *k >= AT { skipped } else { 0 };
            assert_eq!(u64::from(c.seq), seq, "{name}: tick {k}");
        }
        assert_eq!(num(&counters, "stop_acked"), 1, "{name}: {counters:?}");
    }
}

/// The firmware commands zero torque (STOP answering the last good frame) once the periods
/// it could not act on reach its configured limit, a few periods (`CONTACT_LOST_PERIODS` at
/// build time: the default build and a user's build with 3), counted deterministically in
/// lockstep: a burst of one less is ridden out; a burst of the limit, or a gap that shows as
/// many periods lost, ends the run.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn hil_lost_periods_end_in_zero_torque_at_the_configured_limit() {
    let user = elf("hil").with_file_name(USER_BUILD.0);
    assert!(
        user.exists(),
        "{} missing: build it with `bash scripts/embedded.sh`",
        user.display()
    );
    let default = lost_periods_at_the_limit(&elf("hil"), None);
    let set = lost_periods_at_the_limit(&user, Some(USER_BUILD.1));
    assert_ne!(
        default, set,
        "the user's build has the user's limit, the default build its own"
    );
}

/// The limit cases against one build of the firmware (`set`: the limit it was built with, if
/// not the default).
fn lost_periods_at_the_limit(firmware: &Path, set: Option<u64>) -> u64 {
    let (_, _, counters) = hil_session_of(firmware, EmulatorConfig::lockstep());
    let limit = num(&counters, "lost_limit");
    if let Some(set) = set {
        assert_eq!(
            limit, set,
            "the firmware reports the limit it was built with"
        );
    }
    assert!(
        (3..=10).contains(&limit),
        "lost-period limit {limit}: a rig sets a few periods"
    );
    let none = Faults::default();
    let burst = |span| Faults {
        corrupt_crc: Some(AT),
        span,
        ..none
    };
    let drops = Faults {
        drop_frame: Some(AT),
        span: limit - 1,
        ..none
    };
    // (fault, ends for lost periods, checksum errors counted)
    let cases = [
        (burst(limit - 1), false, limit - 1),
        (burst(limit), true, limit),
        (drops, true, 0),
    ];
    let reference = commands_missing(AT, &[]);
    for (faults, ends, checksum) in cases {
        let config = EmulatorConfig::lockstep()
            .with_faults(faults)
            .elapsing_lost_periods();
        let (tap, report, counters) = hil_session_of(firmware, config);
        let name = format!("{}: {faults:?}", firmware.display());
        assert_eq!(report.end, SessionEnd::Stopped, "{name}: {report:?}");
        assert_eq!(num(&counters, "checksum"), checksum, "{name}: {counters:?}");
        if !ends {
            assert_eq!(counters["end"], "completed", "{name}: {counters:?}");
            assert_eq!(
                num(&counters, "lost_max"),
                limit - 1,
                "{name}: {counters:?}"
            );
            continue;
        }
        assert_eq!(counters["end"], "lost", "{name}: {counters:?}");
        assert_eq!(num(&counters, "lost_max"), limit, "{name}: {counters:?}");
        assert_eq!(num(&counters, "ticks"), AT, "{name}: {counters:?}");
        // The simulation's commands up to the bad frames, then only zero torque with STOP
        // answering the last good frame.
        for (k, want) in reference.iter().enumerate() {
            assert_eq!(
                tap.commands[k].command.to_bits(),
                want.to_bits(),
                "{name}: {k}"
            );
        }
        let after = &tap.commands[AT as usize..];
        assert!(!after.is_empty(), "{name}");
        for c in after {
            assert!(c.is_stop() && c.command == 0.0, "{name}: {c:?}");
            assert_eq!(u64::from(c.seq), AT - 1, "{name}");
        }
        assert_eq!(report.last_command, tap.commands.last().copied());
        assert_eq!(num(&counters, "stop_acked"), 1, "{name}: {counters:?}");
    }
    limit
}

/// A device that waits (plain lockstep) after a dropped frame leaves the line quiet: no frame
/// arrives to count, and the firmware's own clock ends the run after its silence limit, with
/// zero torque and STOP answering the last good frame. The plant never advanced past it.
#[test]
#[ignore = "needs the firmware and qemu-system-arm: run by scripts/embedded.sh"]
fn hil_quiet_line_ends_in_zero_torque_on_the_firmware_clock() {
    let faults = Faults {
        drop_frame: Some(AT),
        ..Faults::default()
    };
    let (tap, report, counters) = hil_session(EmulatorConfig::lockstep().with_faults(faults));
    assert_eq!(report.end, SessionEnd::Stopped, "{report:?}");
    assert_eq!(
        report.ticks, AT,
        "the plant advanced past the dropped frame"
    );
    assert_eq!(counters["end"], "silent", "{counters:?}");
    assert_eq!(num(&counters, "ticks"), AT, "{counters:?}");
    for k in BAD_FRAME_COUNTERS {
        assert_eq!(num(&counters, k), 0, "{k}: {counters:?}");
    }
    let reference = commands_missing(AT, &[]);
    for (k, want) in reference.iter().enumerate() {
        assert_eq!(
            tap.commands[k].command.to_bits(),
            want.to_bits(),
            "tick {k}"
        );
    }
    for c in &tap.commands[AT as usize..] {
        assert!(c.is_stop() && c.command == 0.0, "{c:?}");
        assert_eq!(u64::from(c.seq), AT - 1);
    }
    assert_eq!(num(&counters, "stop_acked"), 1, "{counters:?}");
}
