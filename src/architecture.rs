//! The generated parts of docs/architecture.md, read from the source tree: the module map (each
//! source file with the first sentence of its module doc) and where each of the paper's 24
//! equations is implemented and where it is only cited. `tests/docs_current.rs` keeps both
//! current.
//!
//! The convention: the doc comment (`///`) of the item that computes an equation says so in a
//! sentence that starts `Implements eq. (N)` (or `Implements eqs. (N)-(M)`, `(N) and (M)`,
//! `(N), (M)`); every other mention of an equation (`eq. (N)`, `Eq. (N)`, `eqs. (N)-(M)`,
//! `(N)/(M)`) only cites it. [`EQUATIONS`] says which equations the project implements, and
//! [`check`] fails when one of them has no implementing item, when an item claims one the list
//! says is not implemented, and when the phrase is not on an item's doc comment.
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Whether the project computes an equation, and if not, why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Some item computes it (its doc comment says `Implements eq. (N)`).
    Implemented,
    /// No item computes it; the reason, for the table.
    Not(&'static str),
}

/// The paper's analysis of the energy terms, which the simulation integrates instead.
const ENERGY_ANALYSIS: &str = "the paper's energy analysis; the plant integrates the energy \
     terms of eq. (6) instead";

/// Each equation of the paper: what it is, in the paper's words, and whether it is implemented.
pub const EQUATIONS: [(&str, Status); 24] = [
    (
        "link dynamics J theta'' + tau_e + tau_n = tau_a",
        Status::Implemented,
    ),
    (
        "environment reaction f_e (Kelvin-Voigt, zero out of contact)",
        Status::Implemented,
    ),
    ("open-loop force response f_f / tau_a", Status::Implemented),
    (
        "proportional force law with velocity feedback",
        Status::Not(
            "a case of the controller of Fig. 2 (static G_f and G_v, velocity feedback alone) \
             that no preset uses",
        ),
    ),
    ("energy balance E_i + E_a = E_c + E_r", Status::Implemented),
    (
        "the energy terms (initial, actuator, contact, remaining)",
        Status::Implemented,
    ),
    (
        "energy with the proportional law and velocity feedback",
        Status::Not(ENERGY_ANALYSIS),
    ),
    (
        "velocity feedback's dissipation against the contact frequency",
        Status::Not(ENERGY_ANALYSIS),
    ),
    (
        "force law with acceleration and velocity feedback (cascade)",
        Status::Implemented,
    ),
    (
        "dissipation by acceleration and velocity feedback",
        Status::Not(ENERGY_ANALYSIS),
    ),
    (
        "x-hat, the integral of the squared joint velocity",
        Status::Not(
            "x-hat itself is not integrated; the plant's friction work, beside eq. (6)'s \
             integrals, is c times it",
        ),
    ),
    (
        "frequency-dependent dissipation of eq. (10)",
        Status::Not(ENERGY_ANALYSIS),
    ),
    (
        "acceleration bandwidth above velocity bandwidth",
        Status::Not(
            "a design condition: the calibration puts the acceleration loop at seven times the \
             velocity loop's bandwidth",
        ),
    ),
    (
        "dissipation over the two bandwidths",
        Status::Not(ENERGY_ANALYSIS),
    ),
    (
        "the unified integral laws G_f, G_p, G_v, G_a",
        Status::Implemented,
    ),
    ("closed loop: f_f from f_d and tau_n", Status::Implemented),
    ("G_fc, f_d to f_f with both feedbacks", Status::Implemented),
    (
        "G_rc, tau_n to f_f with both feedbacks",
        Status::Implemented,
    ),
    (
        "Routh bound on k_f with both feedbacks",
        Status::Implemented,
    ),
    (
        "closed loop with the integral law only",
        Status::Implemented,
    ),
    ("G_fc, f_d to f_f, integral law only", Status::Implemented),
    ("G_rc, tau_n to f_f, integral law only", Status::Implemented),
    ("Routh bound on k_f, integral law only", Status::Implemented),
    (
        "the experiment's filters G_f, G_a, G_v",
        Status::Implemented,
    ),
];

/// The phrase that marks an implementing item, up to the equation list.
const PHRASE: &str = "Implements eq";

/// Equation numbers in a list at the start of `text` (just past `eq. (` or `eqs. (`):
/// `3)`, `5)-(7)`, `16)/(18)`, `1)-(2), (9)`, `19) and (23)`.
fn list_at(mut rest: &str) -> Vec<u32> {
    let mut out = Vec::new();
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
    out
}

/// Equation numbers cited in `text` (`eq. (N)`, `Eq. (N)`, `eqs. (N)-(M)` and the lists of
/// [`list_at`]), in the order they appear.
pub fn cited(text: &str) -> Vec<u32> {
    let mut out = Vec::new();
    for prefix in ["eq. (", "eqs. (", "Eq. (", "Eqs. ("] {
        let mut rest = text;
        while let Some(i) = rest.find(prefix) {
            rest = &rest[i + prefix.len()..];
            out.extend(list_at(rest));
        }
    }
    out.retain(|n| (1..=24).contains(n));
    out
}

/// The equations a sentence starting with [`PHRASE`] says it implements (the list right after
/// `Implements eq. (` or `Implements eqs. (`), or none if the sentence does not start so.
fn implemented_by(sentence: &str) -> Vec<u32> {
    ["Implements eq. (", "Implements eqs. ("]
        .iter()
        .find_map(|p| sentence.strip_prefix(p))
        .map(list_at)
        .unwrap_or_default()
        .into_iter()
        .filter(|n| (1..=24).contains(n))
        .collect()
}

/// The keywords an implementing item's first line may start with (after its visibility).
const ITEMS: [&str; 9] = [
    "fn", "const", "static", "struct", "enum", "trait", "type", "mod", "unsafe",
];

/// The name of the item declared on `line` (`pub(crate) fn eval(...)` gives `eval`), if the
/// line declares one of [`ITEMS`].
fn item_name(line: &str) -> Option<String> {
    let mut words = line.split_whitespace().peekable();
    while words.peek().is_some_and(|w| w.starts_with("pub")) {
        words.next();
    }
    let mut word = words.next()?;
    if !ITEMS.contains(&word) {
        return None;
    }
    // `const fn`, `unsafe fn`: the keyword that names the kind comes second.
    while matches!(word, "const" | "unsafe") && words.peek().is_some_and(|w| *w == "fn") {
        word = words.next()?;
    }
    let name: String = words
        .next()?
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    (!name.is_empty()).then_some(name)
}

/// What one source file says about the equations.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileEquations {
    /// Per implemented equation, the items whose doc comment says `Implements eq. (N)`.
    pub implements: BTreeMap<u32, Vec<String>>,
    /// Every equation the file mentions (implemented or cited).
    pub mentions: BTreeSet<u32>,
    /// Misuses of the convention, as `line N: what`.
    pub misuses: Vec<String>,
}

/// `text` as one line, comment markers dropped, so that a list of equations wrapped over two
/// comment lines (`eqs. (16), (18) and` / `/// (22)`) reads whole.
fn flatten(text: &str) -> String {
    text.lines()
        .map(|l| {
            let l = l.trim_start();
            let l = ["///", "//!", "//"]
                .iter()
                .find_map(|m| l.strip_prefix(m))
                .unwrap_or(l);
            l.trim()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Reads one file's text: the items that implement equations, every mention, and the phrase
/// used anywhere but an item's `///` doc.
pub fn scan(text: &str) -> FileEquations {
    let mut out = FileEquations {
        mentions: cited(&flatten(text)).into_iter().collect(),
        ..FileEquations::default()
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim_start();
        if !line.starts_with("///") {
            if line.contains(PHRASE) {
                out.misuses.push(format!(
                    "line {}: `{PHRASE}` outside an item's `///` doc comment",
                    i + 1
                ));
            }
            i += 1;
            continue;
        }
        let start = i;
        let mut doc = Vec::new();
        while i < lines.len() {
            match lines[i].trim_start().strip_prefix("///") {
                Some(l) => doc.push(l.trim()),
                None => break,
            }
            i += 1;
        }
        let joined = doc.join(" ");
        let mut claims = Vec::new();
        let mut from = 0;
        while let Some(k) = joined[from..].find(PHRASE).map(|k| from + k) {
            let sentence = &joined[k..];
            let sentence = &sentence[..sentence_end(sentence)];
            let eqs = implemented_by(sentence);
            if eqs.is_empty() {
                out.misuses.push(format!(
                    "line {}: `{sentence}` names no equation of the paper",
                    start + 1
                ));
            }
            claims.extend(eqs);
            from = k + PHRASE.len();
        }
        if claims.is_empty() {
            continue;
        }
        // The item the doc comment is on: the first line after it that is not an attribute.
        let item = lines[i..]
            .iter()
            .map(|l| l.trim_start())
            .find(|l| !l.starts_with("#[") && !l.starts_with("//"))
            .and_then(item_name);
        let Some(item) = item else {
            out.misuses.push(format!(
                "line {}: `{PHRASE}` is not on a function, constant, type or module",
                start + 1
            ));
            continue;
        };
        for n in claims {
            out.mentions.insert(n);
            let items = out.implements.entry(n).or_default();
            if !items.contains(&item) {
                items.push(item.clone());
            }
        }
    }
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

/// The source files under `root`'s `crates/*/src` and `firmware/src` (tests excluded), as
/// (path relative to `root`, text).
pub fn library_sources(root: &Path) -> Vec<(String, String)> {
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
    files
        .into_iter()
        .filter_map(|f| {
            let text = std::fs::read_to_string(&f).ok()?;
            let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
            Some((rel, text))
        })
        .collect()
}

/// Where one equation lives.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Places {
    /// The files with an implementing item, and those items' names.
    pub implemented: Vec<(String, Vec<String>)>,
    /// The files that mention it without implementing it.
    pub cited: Vec<String>,
}

/// For each equation, where it is implemented and where only cited, over `files` (path, text),
/// and every misuse of the convention (`path line N: what`).
pub fn index_of(files: &[(String, String)]) -> (BTreeMap<u32, Places>, Vec<String>) {
    let mut map: BTreeMap<u32, Places> = (1..=24).map(|n| (n, Places::default())).collect();
    let mut misuses = Vec::new();
    for (path, text) in files {
        let eqs = scan(text);
        misuses.extend(eqs.misuses.iter().map(|m| format!("{path} {m}")));
        for n in &eqs.mentions {
            let Some(places) = map.get_mut(n) else {
                continue;
            };
            match eqs.implements.get(n) {
                Some(items) => places.implemented.push((path.clone(), items.clone())),
                None => places.cited.push(path.clone()),
            }
        }
    }
    (map, misuses)
}

/// For each equation, where it is implemented and where only cited, in the library sources
/// under `root` ([`library_sources`]).
pub fn index(root: &Path) -> BTreeMap<u32, Places> {
    index_of(&library_sources(root)).0
}

/// What is wrong with the convention in `files`: an equation [`EQUATIONS`] lists as
/// implemented without an implementing item, an item implementing one it lists as not
/// implemented, and the phrase where it does not belong. Empty when all is well.
pub fn check_files(files: &[(String, String)]) -> Vec<String> {
    let (map, mut problems) = index_of(files);
    for (n, places) in &map {
        let (what, status) = EQUATIONS[(*n - 1) as usize];
        match (status, places.implemented.is_empty()) {
            (Status::Implemented, true) => problems.push(format!(
                "eq. ({n}) ({what}) is listed as implemented, but no item's doc comment says \
                 `Implements eq. ({n})`"
            )),
            (Status::Not(_), false) => problems.push(format!(
                "eq. ({n}) ({what}) is listed as not implemented, but {} say(s) \
                 `Implements eq. ({n})`: list it as implemented in `EQUATIONS`",
                places
                    .implemented
                    .iter()
                    .map(|(f, items)| format!("{f} ({})", items.join(", ")))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            _ => {}
        }
    }
    problems
}

/// [`check_files`] over the library sources under `root`.
pub fn check(root: &Path) -> Vec<String> {
    check_files(&library_sources(root))
}

/// The module map of docs/architecture.md: per crate, each source file (tests excluded) with the
/// first sentence of its `//!` doc.
pub fn modules(root: &Path) -> String {
    let mut t = String::new();
    for (label, files) in module_docs(root) {
        let _ = writeln!(t, "**{label}**\n\n| file | what |\n|---|---|");
        for (rel, first) in files {
            let first = first.unwrap_or_else(|| "(no module doc)".into());
            let _ = writeln!(t, "| `{rel}` | {first} |");
        }
        t.push('\n');
    }
    t
}

/// One crate's part of the module map: its label, then each source file (relative to the
/// root) with the first sentence of its module doc, if it has one.
pub type CrateModules = (String, Vec<(String, Option<String>)>);

/// Per crate, each source file (tests excluded) and the first sentence of its module doc.
pub fn module_docs(root: &Path) -> Vec<CrateModules> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    dirs.sort();
    dirs.push(root.join("firmware"));
    dirs.push(root.to_path_buf());
    let mut out = Vec::new();
    for dir in dirs {
        let mut files = Vec::new();
        sources(&dir.join("src"), &mut files);
        files.retain(|f| !is_test(f));
        if files.is_empty() {
            continue;
        }
        let label = if dir == root {
            "root package".to_string()
        } else {
            dir.strip_prefix(root).unwrap_or(&dir).display().to_string()
        };
        let files = files
            .into_iter()
            .map(|f| {
                let text = std::fs::read_to_string(&f).unwrap_or_default();
                let rel = f.strip_prefix(root).unwrap_or(&f).display().to_string();
                (rel, summary(&text))
            })
            .collect();
        out.push((label, files));
    }
    out
}

/// Abbreviations whose full stop does not end a sentence (`Fig. 4`, `eq. (2)`, `Sec. IV`,
/// `e.g. a`).
pub const ABBREVIATIONS: [&str; 11] = [
    "Fig.", "Figs.", "eq.", "eqs.", "Eq.", "Eqs.", "Sec.", "Secs.", "e.g.", "i.e.", "cf.",
];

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

fn code_list<T: AsRef<str>>(items: impl IntoIterator<Item = T>) -> String {
    items
        .into_iter()
        .map(|f| format!("`{}`", f.as_ref()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The equation table of docs/architecture.md: per equation, the files whose items implement
/// it (with the items) and the files that only cite it.
pub fn table(root: &Path) -> String {
    let mut t =
        String::from("| eq. | what | implemented in | only cited in |\n|---|---|---|---|\n");
    for (n, places) in index(root) {
        let (what, status) = EQUATIONS[(n - 1) as usize];
        let implemented = match status {
            Status::Not(why) if places.implemented.is_empty() => {
                format!("(not implemented: {why})")
            }
            _ if places.implemented.is_empty() => "(none: `check` fails)".to_string(),
            _ => places
                .implemented
                .iter()
                .map(|(f, items)| format!("`{f}` ({})", code_list(items)))
                .collect::<Vec<_>>()
                .join(", "),
        };
        let cited = if places.cited.is_empty() {
            "-".to_string()
        } else {
            code_list(&places.cited)
        };
        let _ = writeln!(t, "| ({n}) | {what} | {implemented} | {cited} |");
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_sentence_runs_past_fig_eq_and_sec() {
        let doc = "//! The nine runs of Figs. 4, 5 and 7 and eq. (2), e.g. steel. Not this.\n";
        assert_eq!(
            summary(doc).unwrap(),
            "The nine runs of Figs. 4, 5 and 7 and eq. (2), e.g. steel."
        );
        assert_eq!(
            summary("//! Claims (Sec. IV-A). Not this.\n").unwrap(),
            "Claims (Sec. IV-A)."
        );
        assert_eq!(summary("//! One. Two.\n").unwrap(), "One.");
        assert_eq!(summary("//! No stop\n").unwrap(), "No stop");
    }

    /// The module index of this repository: no first sentence is cut inside a parenthesis or
    /// a code span, or after an abbreviation.
    #[test]
    fn no_module_summary_is_cut_short() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut cut = Vec::new();
        for (_, files) in module_docs(root) {
            for (file, first) in files {
                let Some(first) = first else { continue };
                let open = first.matches('(').count() != first.matches(')').count()
                    || first.matches('[').count() != first.matches(']').count()
                    || first.matches('`').count() % 2 == 1;
                let last = first.rsplit(' ').next().unwrap_or("");
                let last = last.trim_start_matches(['(', '[', '`']);
                if open || ABBREVIATIONS.contains(&last) {
                    cut.push(format!("{file}: {first}"));
                }
            }
        }
        assert!(cut.is_empty(), "module summaries cut short: {cut:#?}");
    }

    #[test]
    fn reads_single_ranges_and_lists() {
        assert_eq!(cited("see eq. (24) and eq. (1)"), vec![24, 1]);
        assert_eq!(cited("eqs. (5)-(7)"), vec![5, 6, 7]);
        assert_eq!(cited("eqs. (16)/(18)/(22) and eq. (99)"), vec![16, 18, 22]);
        assert_eq!(cited("eqs. (1)-(2), (9)"), vec![1, 2, 9]);
        assert_eq!(cited("Eq. (9): the cascade"), vec![9]);
        assert_eq!(cited("equation (3)"), Vec::<u32>::new());
    }

    fn file(text: &str) -> Vec<(String, String)> {
        vec![("a.rs".to_string(), text.to_string())]
    }

    #[test]
    fn the_phrase_on_an_item_implements_other_mentions_cite() {
        let text = "//! The link of eq. (1).\n\
                    /// The derivative. Implements eqs. (1)-(2), with friction (see eq. (6)).\n\
                    #[inline]\n\
                    pub(crate) fn eval() {}\n\
                    /// The balance of eq. (5).\n\
                    pub const fn balance() {}\n";
        let eqs = scan(text);
        let wrapped = scan("/// The path. Implements eqs. (16), (18) and\n/// (22).\nfn p() {}\n");
        assert_eq!(wrapped.mentions, BTreeSet::from([16, 18, 22]));
        assert_eq!(wrapped.implements.len(), 3);
        assert_eq!(
            eqs.implements,
            BTreeMap::from([(1, vec!["eval".to_string()]), (2, vec!["eval".to_string()])])
        );
        assert_eq!(eqs.mentions, BTreeSet::from([1, 2, 5, 6]));
        assert!(eqs.misuses.is_empty(), "{:?}", eqs.misuses);
        let (map, _) = index_of(&file(text));
        assert_eq!(
            map[&1].implemented,
            vec![("a.rs".into(), vec!["eval".into()])]
        );
        assert_eq!(map[&6].cited, vec!["a.rs".to_string()]);
    }

    #[test]
    fn the_check_fails_for_an_implemented_equation_without_its_item() {
        // Every implemented equation but (24) has an item; (24) is only cited.
        let mut text = String::new();
        for (n, (_, status)) in EQUATIONS.iter().enumerate() {
            let n = n + 1;
            if *status == Status::Implemented && n != 24 {
                text.push_str(&format!("/// Implements eq. ({n}).\npub fn eq{n}() {{}}\n"));
            }
        }
        text.push_str("/// The filters of eq. (24).\npub fn laws() {}\n");
        let problems = check_files(&file(&text));
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(problems[0].starts_with("eq. (24)"), "{problems:?}");
        // With its item the check passes.
        text.push_str("/// Implements eq. (24).\npub fn paper() {}\n");
        assert_eq!(check_files(&file(&text)), Vec::<String>::new());
        // An item claiming an equation listed as not implemented fails, naming it.
        text.push_str("/// Implements eq. (7).\npub fn energy() {}\n");
        let problems = check_files(&file(&text));
        assert!(
            problems.len() == 1 && problems[0].contains("a.rs (energy)"),
            "{problems:?}"
        );
    }

    #[test]
    fn the_phrase_elsewhere_is_a_misuse() {
        for (text, what) in [
            ("//! Implements eq. (1).\n", "outside"),
            ("// Implements eq. (1).\nfn f() {}\n", "outside"),
            ("/// Implements eq. (1).\nlet x = 1;\n", "not on a function"),
            (
                "/// Implements equations.\nfn f() {}\n",
                "names no equation",
            ),
        ] {
            let misuses = scan(text).misuses;
            assert!(
                misuses.len() == 1 && misuses[0].contains(what),
                "{text:?}: {misuses:?}"
            );
        }
    }

    /// This repository keeps the convention: every equation listed as implemented has its
    /// item, and no phrase is misplaced.
    #[test]
    fn the_source_tree_keeps_the_convention() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let problems = check(root);
        assert!(problems.is_empty(), "{problems:#?}");
    }
}
