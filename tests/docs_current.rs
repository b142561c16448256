//! The numbers in docs/reproduction.md and docs/calibration.md come from the code: every
//! generated block equals what `examples/reproduce.rs`, `examples/stability_map.rs` and
//! `examples/calibrate.rs` would write now, so a change to the model, the controller or the
//! metrics that moves a number fails here until the document is regenerated
//! (`bash scripts/make_figures.sh`).
use contact_rs::docblock;
use contact_rs::reproduction::{self, Figures};
use contact_rs::stability_map::Map;

const DOC: &str = include_str!("../docs/reproduction.md");
const CALIBRATION: &str = include_str!("../docs/calibration.md");

/// With `CONTACT_WRITE_DOCS=1` the check rewrites the document instead of failing.
fn assert_current_in(doc: &str, path: &str, blocks: &[(&str, String)], command: &str) {
    if std::env::var_os("CONTACT_WRITE_DOCS").is_some() {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        docblock::write_blocks(&file, blocks).expect("the document is writable");
        return;
    }
    let stale = docblock::stale(doc, blocks).expect("every block is in the document");
    assert!(
        stale.is_empty(),
        "{path} is stale in {stale:?}: run `{command}` (or bash scripts/make_figures.sh)"
    );
}

fn assert_current(blocks: &[(&str, String)], command: &str) {
    assert_current_in(DOC, "docs/reproduction.md", blocks, command);
}

const ARCHITECTURE: &str = include_str!("../docs/architecture.md");

#[test]
fn the_architecture_index_is_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    assert_current_in(
        ARCHITECTURE,
        "docs/architecture.md",
        &[
            ("equations", contact_rs::architecture::table(root)),
            ("modules", contact_rs::architecture::modules(root)),
        ],
        "CONTACT_WRITE_DOCS=1 cargo test --release --test docs_current",
    );
}

#[test]
fn the_field_tables_are_current() {
    let command = "CONTACT_WRITE_DOCS=1 cargo test --release --test docs_current";
    assert_current_in(
        include_str!("../docs/python.md"),
        "docs/python.md",
        &[("scenario-fields", contact_rs::field_docs::table())],
        command,
    );
    assert_current_in(
        include_str!("../python/contact_rs/_contact_rs.pyi"),
        "python/contact_rs/_contact_rs.pyi",
        &[("scenario-fields", contact_rs::field_docs::stubs())],
        command,
    );
}

#[test]
fn the_calibration_tables_are_current() {
    let fit = contact_rs::calibration::fit();
    assert_current_in(
        CALIBRATION,
        "docs/calibration.md",
        &contact_rs::calibration::blocks(&fit),
        "cargo run --release --example calibrate -- --write-docs docs/calibration.md",
    );
}

#[test]
fn the_reproduction_tables_are_current() {
    let fig = Figures::run();
    assert_current(
        &reproduction::blocks(&fig),
        "cargo run --release --example reproduce -- --write-docs docs/reproduction.md",
    );
}

#[test]
fn the_stability_map_tables_are_current() {
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    let map = Map::compute(17, 9, workers).expect("the map's grid is valid");
    assert_current(
        &map.blocks(),
        "cargo run --release --example stability_map -- --write-docs docs/reproduction.md",
    );
}

#[test]
fn a_moved_number_is_caught() {
    // The check itself can fail: change one digit of a generated table.
    let fig = Figures::run();
    let blocks = reproduction::blocks(&fig);
    let (name, body) = &blocks[1];
    let moved = body.replacen("| 0 |", "| 9 |", 1);
    assert_ne!(
        &moved, body,
        "the runs table has a zero-bounce row to alter"
    );
    let doc = docblock::replace(DOC, name, &moved).expect("the block exists");
    assert_eq!(
        docblock::stale(&doc, &blocks).unwrap(),
        vec![name.to_string()]
    );
}
