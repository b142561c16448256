//! The generated parts of docs/architecture.md, read from the source tree: the module map (each
//! source file with the first line of its module doc) and where each of the paper's 24
//! equations lives (every source file that cites it as `eq. (N)`, `eqs. (N)-(M)` or
//! `(N)/(M)`). `tests/docs_current.rs` keeps both current.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What each equation of the paper is, in the paper's words.
pub const EQUATIONS: [&str; 24] = [
    "link dynamics J theta'' + tau_e + tau_n = tau_a",
    "environment reaction f_e (Kelvin-Voigt, zero out of contact)",
    "open-loop force response f_f / tau_a",
    "proportional force law with velocity feedback",
    "energy balance E_i + E_a = E_c + E_r",
    "the energy terms (initial, actuator, contact, remaining)",
    "energy with the proportional law and velocity feedback",
    "velocity feedback's dissipation against the contact frequency",
    "force law with acceleration and velocity feedback (cascade)",
    "dissipation by acceleration and velocity feedback",
    "x-hat, the integral of the squared joint velocity",
    "frequency-dependent dissipation of eq. (10)",
    "acceleration bandwidth above velocity bandwidth",
    "dissipation over the two bandwidths",
    "the unified integral laws G_f, G_p, G_v, G_a",
    "closed loop: f_f from f_d and tau_n",
    "G_fc, f_d to f_f with both feedbacks",
    "G_rc, tau_n to f_f with both feedbacks",
    "Routh bound on k_f with both feedbacks",
    "closed loop with the integral law only",
    "G_fc, f_d to f_f, integral law only",
    "G_rc, tau_n to f_f, integral law only",
    "Routh bound on k_f, integral law only",
    "the experiment's filters G_f, G_a, G_v",
];

/// Equation numbers cited in `text`.
pub fn cited(text: &str) -> Vec<u32> {
    let mut out = Vec::new();
    for prefix in ["eq. (", "eqs. ("] {
        let mut rest = text;
        while let Some(i) = rest.find(prefix) {
            rest = &rest[i + prefix.len()..];
            let mut last = None;
            loop {
                let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
                let Ok(n) = digits.parse::<u32>() else { break };
                rest = &rest[digits.len()..];
                match last {
                    Some((l, true)) if n > l => out.extend(l + 1..=n),
                    _ => out.push(n),
                }
                let sep = ["-(", "/(", ", (", " and (", ")-(", ")/(", "), (", ") and ("]
                    .iter()
                    .find(|s| rest.starts_with(**s));
                match sep {
                    Some(s) => {
                        last = Some((n, s.contains('-')));
                        rest = &rest[s.len()..];
                    }
                    None => break,
                }
            }
        }
    }
    out.retain(|n| (1..=24).contains(n));
    out
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Unit-test files and test data, which cite equations without implementing them.
fn is_test(f: &Path) -> bool {
    let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name == "tests.rs" || name == "proptests.rs" || f.components().any(|c| c.as_os_str() == "data")
}

/// For each equation, the source files under `root`'s `crates/*/src` and `firmware/src` that
/// cite it, as paths relative to `root`.
pub fn index(root: &Path) -> BTreeMap<u32, Vec<String>> {
    let mut files = Vec::new();
    if let Ok(crates) = std::fs::read_dir(root.join("crates")) {
        let mut crates: Vec<PathBuf> = crates.filter_map(|e| e.ok().map(|e| e.path())).collect();
        crates.sort();
        for c in crates {
            sources(&c.join("src"), &mut files);
        }
    }
    sources(&root.join("firmware/src"), &mut files);
    files.retain(|f| !is_test(f));
    let mut map: BTreeMap<u32, Vec<String>> = (1..=24).map(|n| (n, Vec::new())).collect();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else {
            continue;
        };
        let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
        let mut eqs = cited(&text);
        eqs.sort_unstable();
        eqs.dedup();
        for n in eqs {
            if let Some(v) = map.get_mut(&n) {
                v.push(rel.clone());
            }
        }
    }
    map
}

/// The module map of docs/architecture.md: per crate, each source file (tests excluded) with the
/// first line of its `//!` doc.
pub fn modules(root: &Path) -> String {
    let mut t = String::new();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    dirs.sort();
    dirs.push(root.join("firmware"));
    dirs.push(root.to_path_buf());
    for dir in dirs {
        let mut files = Vec::new();
        sources(&dir.join("src"), &mut files);
        files.retain(|f| {
            let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name != "tests.rs"
                && name != "proptests.rs"
                && !f.components().any(|c| c.as_os_str() == "data")
        });
        if files.is_empty() {
            continue;
        }
        let label = if dir == root {
            "root package".to_string()
        } else {
            dir.strip_prefix(root).unwrap_or(&dir).display().to_string()
        };
        let _ = writeln!(t, "**{label}**\n\n| file | what |\n|---|---|");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap_or_default();
            let first = summary(&text).unwrap_or_else(|| "(no module doc)".into());
            let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
            let _ = writeln!(t, "| `{rel}` | {first} |");
        }
        t.push('\n');
    }
    t
}

/// Abbreviations whose full stop does not end a sentence (`Fig. 4`, `eq. (2)`, `e.g. a`).
const ABBREVIATIONS: [&str; 7] = ["Fig.", "Figs.", "eq.", "eqs.", "e.g.", "i.e.", "cf."];

/// The length of the first sentence of `text`: up to the first `. ` that does not close an
/// abbreviation, or all of it.
fn sentence_end(text: &str) -> usize {
    let mut from = 0;
    while let Some(i) = text[from..].find(". ").map(|i| from + i) {
        let word = text[..=i].rsplit(' ').next().unwrap_or("");
        let word = word.trim_start_matches(['(', '[', '`']);
        if !ABBREVIATIONS.contains(&word) {
            return i + 1;
        }
        from = i + 2;
    }
    text.len()
}

/// The first sentence of a file's module doc (`//!` lines up to the first blank one).
fn summary(text: &str) -> Option<String> {
    let para: Vec<&str> = text
        .lines()
        .map(str::trim_start)
        .skip_while(|l| !l.starts_with("//!"))
        .map_while(|l| l.strip_prefix("//!"))
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .collect();
    let joined = para.join(" ");
    let first = &joined[..sentence_end(&joined)];
    let first = first.trim_start_matches('#').trim();
    (!first.is_empty()).then(|| first.replace('|', "\\|"))
}

/// The equation table of docs/architecture.md.
pub fn table(root: &Path) -> String {
    let mut t = String::from("| eq. | what | cited in |\n|---|---|---|\n");
    for (n, files) in index(root) {
        let what = EQUATIONS[(n - 1) as usize];
        let files = if files.is_empty() {
            "(analysis in the paper only; not implemented)".to_string()
        } else {
            files
                .iter()
                .map(|f| format!("`{f}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(t, "| ({n}) | {what} | {files} |");
    }
    t
}

#[cfg(test)]
mod tests {
    use super::{cited, summary};

    #[test]
    fn a_first_sentence_runs_past_fig_and_eq() {
        let doc = "//! The nine runs of Figs. 4, 5 and 7 and eq. (2), e.g. steel. Not this.\n";
        assert_eq!(
            summary(doc).unwrap(),
            "The nine runs of Figs. 4, 5 and 7 and eq. (2), e.g. steel."
        );
        assert_eq!(summary("//! One. Two.\n").unwrap(), "One.");
        assert_eq!(summary("//! No stop\n").unwrap(), "No stop");
    }

    #[test]
    fn reads_single_ranges_and_lists() {
        assert_eq!(cited("see eq. (24) and eq. (1)"), vec![24, 1]);
        assert_eq!(cited("eqs. (5)-(7)"), vec![5, 6, 7]);
        assert_eq!(cited("eqs. (16)/(18)/(22) and eq. (99)"), vec![16, 18, 22]);
        assert_eq!(cited("eqs. (1)-(2), (9)"), vec![1, 2, 9]);
        assert_eq!(cited("equation (3)"), Vec::<u32>::new());
    }
}
