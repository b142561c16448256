//! The numbers in docs/reproduction.md come from the code: every generated block equals what
//! `examples/reproduce.rs` and `examples/stability_map.rs` would write now, so a change to the
//! model, the controller or the metrics that moves a number fails here until the document is
//! regenerated (`bash scripts/make_figures.sh`).
use contact_rs::docblock;
use contact_rs::reproduction::{self, Figures};
use contact_rs::stability_map::Map;

const DOC: &str = include_str!("../docs/reproduction.md");

fn assert_current(blocks: &[(&str, String)], command: &str) {
    let stale = docblock::stale(DOC, blocks).expect("every block is in the document");
    assert!(
        stale.is_empty(),
        "docs/reproduction.md is stale in {stale:?}: run `{command}` (or bash scripts/make_figures.sh)"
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
