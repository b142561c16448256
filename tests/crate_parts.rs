//! The public surface each user of the library crates pulls in, by crate and cargo feature,
//! counted from the source: the generated `parts` block of docs/architecture.md is what this
//! counts now (`CONTACT_WRITE_DOCS=1 cargo test --release --test crate_parts` rewrites it).
//!
//! A public item is a `pub` declaration (function or method, struct, enum, trait, constant,
//! static, type alias, module, re-export; fields and variants are not counted) outside test
//! code. An item belongs to a feature when its module, or the item itself, is compiled only
//! with that feature (`#[cfg(feature = "...")]`).
//!
//! `CONTACT_PARTS_ROOT=<checkout>` prints the table of another checkout instead, e.g. of an
//! older commit to compare with.
use contact_rs::docblock;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Public items of one crate: the count of each feature gate (`""` for the ungated part).
type Counts = BTreeMap<String, usize>;

/// The `feature = "x"` of a `#[cfg(feature = "x")]` line.
fn gate(line: &str) -> Option<String> {
    let rest = line.trim().strip_prefix("#[cfg(feature = \"")?;
    Some(rest.split('"').next()?.to_string())
}

fn is_item(line: &str) -> bool {
    let t = line.trim_start();
    let Some(rest) = t.strip_prefix("pub ") else {
        return false;
    };
    [
        "fn ",
        "const fn ",
        "struct ",
        "enum ",
        "trait ",
        "const ",
        "static ",
        "type ",
        "mod ",
        "use ",
    ]
    .iter()
    .any(|k| rest.starts_with(k))
}

/// The source files of module `file` (a `mod.rs` or `name.rs`), submodules included.
fn module_files(file: &Path) -> Vec<PathBuf> {
    let mut out = vec![file.to_path_buf()];
    // A `mod.rs` keeps its submodules beside it, a `name.rs` in `name/`.
    let dir = if file.ends_with("mod.rs") {
        file.parent().map(Path::to_path_buf)
    } else {
        Some(file.with_extension(""))
    };
    let (Some(dir), Ok(text)) = (dir, std::fs::read_to_string(file)) else {
        return out;
    };
    for (name, _) in submodules(&text) {
        for candidate in [
            dir.join(format!("{name}.rs")),
            dir.join(&name).join("mod.rs"),
        ] {
            if candidate.exists() {
                out.extend(module_files(&candidate));
            }
        }
    }
    out
}

/// The non-test submodules declared in `text`, each with its feature gate.
fn submodules(text: &str) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let mut pending: Option<String> = None;
    let mut test = false;
    for line in text.lines() {
        let t = line.trim();
        if t == "#[cfg(test)]" {
            test = true;
            continue;
        }
        if let Some(g) = gate(t) {
            pending = Some(g);
            continue;
        }
        let decl = t
            .strip_prefix("pub mod ")
            .or_else(|| t.strip_prefix("mod "))
            .and_then(|r| r.strip_suffix(';'));
        if let Some(name) = decl {
            if !test {
                out.push((name.to_string(), pending.take()));
            }
        }
        if !t.starts_with("#[") && !t.starts_with("//") {
            pending = None;
            test = false;
        }
    }
    out
}

/// Public items of one file, by feature gate (`within`: the gate of the whole module).
fn count_file(text: &str, within: &str, counts: &mut Counts) {
    let mut pending: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        // Unit tests sit at the end of a module.
        if t == "#[cfg(test)]" {
            break;
        }
        if let Some(g) = gate(t) {
            pending = Some(g);
            continue;
        }
        if is_item(line) {
            let key = pending.clone().unwrap_or_else(|| within.to_string());
            *counts.entry(key).or_default() += 1;
        }
        if !t.starts_with("#[") && !t.starts_with("//") {
            pending = None;
        }
    }
}

/// Public items of the crate whose `lib.rs` is `lib`, by feature gate.
fn count_crate(lib: &Path) -> Counts {
    let mut counts = Counts::new();
    let text = std::fs::read_to_string(lib).expect("lib.rs is readable");
    count_file(&text, "", &mut counts);
    let dir = lib.parent().expect("lib.rs has a directory");
    for (name, g) in submodules(&text) {
        let within = g.unwrap_or_default();
        for candidate in [
            dir.join(format!("{name}.rs")),
            dir.join(&name).join("mod.rs"),
        ] {
            if !candidate.exists() {
                continue;
            }
            for file in module_files(&candidate) {
                if file
                    .file_stem()
                    .is_some_and(|s| s == "tests" || s == "proptests")
                {
                    continue;
                }
                let text = std::fs::read_to_string(&file).expect("module is readable");
                count_file(&text, &within, &mut counts);
            }
        }
    }
    counts
}

/// The users of each crate and the feature gates each one compiles (a feature implies the
/// gates listed before it on its row).
const USERS: &[(&str, &str, &[&str])] = &[
    (
        "contact-core",
        "controller on a microcontroller (no features; contact-wire, the firmware's `hil`)",
        &[""],
    ),
    ("contact-core", "`plant`", &["", "plant"]),
    (
        "contact-core",
        "`sim` (contact-io, the firmware's `steel` and `bench`)",
        &["", "plant", "sim"],
    ),
    (
        "contact-core",
        "`analysis` (contact-py, the workspace's examples)",
        &["", "plant", "sim", "analysis"],
    ),
    ("contact-wire", "the codec (host and firmware)", &[""]),
    (
        "contact-io",
        "host simulation, runner, recorder (no features; contact-py)",
        &[""],
    ),
    (
        "contact-io",
        "default `serial`, `cli` (the programs)",
        &["", "serial", "cli"],
    ),
    (
        "contact-io",
        "`fault` (its tests)",
        &["", "serial", "cli", "fault"],
    ),
    (
        "contact-io",
        "`live` (Foxglove live view)",
        &["", "serial", "cli", "live"],
    ),
];

fn table(root: &Path) -> String {
    let mut out = String::from("| crate | user (features) | public items |\n|---|---|---:|\n");
    let mut counted: BTreeMap<&str, Counts> = BTreeMap::new();
    for (krate, user, gates) in USERS {
        let counts = counted
            .entry(krate)
            .or_insert_with(|| count_crate(&root.join("crates").join(krate).join("src/lib.rs")));
        let n: usize = gates
            .iter()
            .map(|g| counts.get(*g).copied().unwrap_or(0))
            .sum();
        out.push_str(&format!("| {krate} | {user} | {n} |\n"));
    }
    out
}

#[test]
fn the_public_item_counts_are_current() {
    if let Some(other) = std::env::var_os("CONTACT_PARTS_ROOT") {
        println!("{}", table(Path::new(&other)));
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("docs/architecture.md");
    let blocks = [("parts", table(root))];
    if std::env::var_os("CONTACT_WRITE_DOCS").is_some() {
        docblock::write_blocks(&path, &blocks).expect("the document is writable");
        return;
    }
    let stale = docblock::stale(&path, &blocks).expect("the block is in the document");
    assert!(stale.is_empty(), "{}", stale.join("\n"));
}

#[test]
fn the_count_sees_gates_and_skips_tests() {
    let mut c = Counts::new();
    let text = "pub fn a() {}\n#[cfg(feature = \"x\")]\n/// doc\npub struct B;\n\
                pub(crate) fn c() {}\nfn d() {}\n    pub const E: u8 = 1;\n\
                #[cfg(test)]\nmod tests {\n    pub fn f() {}\n}\n";
    count_file(text, "", &mut c);
    assert_eq!(c, Counts::from([(String::new(), 2), ("x".to_string(), 1)]));
    let mods =
        submodules("#[cfg(feature = \"x\")]\npub mod a;\nmod b;\n#[cfg(test)]\nmod tests;\n");
    assert_eq!(
        mods,
        [
            ("a".to_string(), Some("x".to_string())),
            ("b".to_string(), None)
        ]
    );
}
