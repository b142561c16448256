//! The numbers in docs/reproduction.md and docs/calibration.md come from the code: every
//! generated block equals what `examples/reproduce.rs`, `examples/stability_map.rs` and
//! `examples/calibrate.rs` would write now, so a change to the model, the controller or the
//! metrics that moves a number fails here until the document is regenerated
//! (`bash scripts/make_figures.sh`).
use contact_rs::docblock;
use contact_rs::reproduction::{self, Figures};
use contact_rs::stability_map::Map;
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Fails naming each stale block and the command that rewrites it; with `CONTACT_WRITE_DOCS=1`
/// rewrites the document instead.
fn assert_current_in(path: &str, blocks: &[(&str, String)]) {
    let file = repo(path);
    if std::env::var_os("CONTACT_WRITE_DOCS").is_some() {
        docblock::write_blocks(&file, blocks).expect("the document is writable");
        return;
    }
    let stale = docblock::stale(&file, blocks).expect("every block is in the document");
    assert!(
        stale.is_empty(),
        "{path} is stale:\n{}\n(or bash scripts/make_figures.sh)",
        stale.join("\n")
    );
}

fn assert_current(blocks: &[(&str, String)]) {
    assert_current_in("docs/reproduction.md", blocks);
}

#[test]
fn the_architecture_index_is_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    assert_current_in(
        "docs/architecture.md",
        &[
            ("equations", contact_rs::architecture::table(root)),
            ("modules", contact_rs::architecture::modules(root)),
        ],
    );
}

#[test]
fn the_field_tables_are_current() {
    assert_current_in(
        "docs/python.md",
        &[("scenario-fields", contact_rs::field_docs::table())],
    );
    assert_current_in(
        "python/contact_rs/_contact_rs.pyi",
        &[("scenario-fields", contact_rs::field_docs::stubs())],
    );
}

#[test]
fn the_calibration_tables_are_current() {
    let fit = contact_rs::calibration::fit();
    assert_current_in(
        "docs/calibration.md",
        &contact_rs::calibration::blocks(&fit),
    );
}

#[test]
fn the_reproduction_tables_are_current() {
    let fig = Figures::run();
    assert_current(&reproduction::blocks(&fig));
}

#[test]
fn the_stability_map_tables_are_current() {
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let map = Map::compute(17, 9, workers).expect("the map's grid is valid");
    assert_current(&map.blocks());
}

#[test]
fn a_moved_number_is_caught() {
    // The check itself can fail: change one digit of a generated table in a copy of the
    // document, and the check names the block and the command that rewrites it.
    let fig = Figures::run();
    let blocks = reproduction::blocks(&fig);
    let (name, body) = &blocks[1];
    let moved = body.replacen("| 0 |", "| 9 |", 1);
    assert_ne!(
        &moved, body,
        "the runs table has a zero-bounce row to alter"
    );
    let copy = std::env::temp_dir().join(format!("docs_current-{}.md", std::process::id()));
    std::fs::copy(repo("docs/reproduction.md"), &copy).expect("a copy of the document");
    docblock::write_blocks(&copy, &[(*name, moved)]).expect("the block exists");
    let stale = docblock::stale(&copy, &blocks).unwrap();
    std::fs::remove_file(&copy).unwrap();
    assert_eq!(stale.len(), 1, "{stale:?}");
    assert!(
        stale[0].contains(&format!("block `{name}` is stale"))
            && stale[0].contains("run `cargo run --release --example reproduce"),
        "{stale:?}"
    );
}
