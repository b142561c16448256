#!/usr/bin/env bash
# Installs what the tests need and runs every test: Rust (fmt, clippy, unit, property, golden,
# integration, benches in test mode, the thumbv7em build) and Python (pytest, stubtest).
# Usage: bash scripts/test_all.sh        (from anywhere; idempotent, reuses target/ and .venv)
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
# Property tests draw from a fixed seed so that every run of this script is reproducible;
# set PROPTEST_RNG_SEED to another u64 to explore further cases.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-2000}"

step() { printf '\n=== %s ===\n' "$*"; }

step "toolchain"
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || rustup target add thumbv7em-none-eabihf
rustup component add clippy rustfmt >/dev/null 2>&1 || true

step "python venv (.venv)"
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r python/requirements-dev.txt
export CONTACT_PYTHON="$PWD/.venv/bin/python"

step "strace (the runner's syscall-count test traces itself)"
command -v strace >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq strace >/dev/null; }

step "format"
cargo fmt --all --check

step "python style (ruff format --check, ruff check)"
# The Python code's style, configured in python/pyproject.toml (the Rust code's line length).
py_dirs=(python scripts benches/python examples/python)
.venv/bin/ruff format --check --config python/pyproject.toml "${py_dirs[@]}"
.venv/bin/ruff check --config python/pyproject.toml "${py_dirs[@]}"

step "clippy (-D warnings)"
cargo clippy --workspace --all-targets --release -- -D warnings

step "contact-core and contact-wire for thumbv7em-none-eabihf (no_std, no alloc)"
# Without features (the controller alone, as `hil` links it), with `sim` (the firmware's `steel`
# and `bench`), and with everything.
cargo build -p contact-core --release --target thumbv7em-none-eabihf
cargo build -p contact-core --release --target thumbv7em-none-eabihf --features sim
cargo build -p contact-core --release --target thumbv7em-none-eabihf --features analysis
cargo build -p contact-wire --release --target thumbv7em-none-eabihf

step "the library crates' feature combinations (each user's part builds alone, clippy -D warnings)"
# The libraries only: their tests enable every feature (a dev-dependency on themselves), so a
# featureless `cargo test` of either would still build it with every feature. The featureless
# builds run elsewhere: contact-core's in the firmware's `hil` on QEMU, checked bit for bit
# against the host (scripts/embedded.sh, below); contact-io's in contact-py, whose unit tests
# and the Python suite use it without features (`cargo tree -p contact-py -e features`).
for features in "" plant sim; do
    cargo clippy -q -p contact-core --release --no-default-features --features "$features" -- -D warnings
done
cargo clippy -q -p contact-io --release --no-default-features -- -D warnings
cargo clippy -q -p contact-io --release --no-default-features --features serial -- -D warnings
cargo clippy -q -p contact-io --release --no-default-features --features cli -- -D warnings
cargo clippy -q -p contact-io --release -- -D warnings

step "cargo test (unit, property, golden, integration, benches in test mode)"
# The command-line tests run the examples' own binaries, which `cargo test --all-targets` builds
# only as test harnesses: build them as programs first.
cargo build --workspace --exclude contact-py --release --examples --bins
cargo test --workspace --exclude contact-py --release --all-targets --no-fail-fast
cargo test --workspace --exclude contact-py --release --doc
# contact-py's unit tests link against libpython (the `extension-module` feature is maturin's);
# the interpreter's LIBDIR lets the test binary load it where it is not on the default path.
pylib="$(python3 -c 'import sysconfig; print(sysconfig.get_config_var("LIBDIR") or "")')"
LD_LIBRARY_PATH="$pylib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" cargo test -p contact-py --release --lib

step "contact-io live view (feature live: Foxglove WebSocket, a real client on 127.0.0.1)"
cargo clippy -p contact-io --features live --release --all-targets -- -D warnings
# Its busy-port test runs record_run with --live.
cargo build -p contact-io --features live --release --example record_run
cargo test -p contact-io --features live --release --test live_view

step "cargo package (the library crates, verified from their packaged sources)"
# Verification builds the packed crates as registry crates, which cargo never rebuilds while the
# version stays 0.1.0: clear the earlier run's unpacked copies and their debug artifacts so it
# builds today's sources.
rm -rf target/package "${CARGO_HOME:-$HOME/.cargo}"/registry/src/-*/contact-{core,wire,io}-* \
    target/debug/.fingerprint/contact-{core,wire,io}-* target/debug/deps/libcontact_{core,wire,io}-*
cargo package --workspace --exclude contact-py --exclude contact-rs --quiet

step "firmware on QEMU's Cortex-M4F (scripts/embedded.sh)"
bash scripts/embedded.sh

step "python (build, pytest, stubtest)"
bash scripts/test_python.sh

step "every generated block of the documents current (scripts/docblocks.py check-all)"
# The markers of every document, the measured blocks' form, and each generator's check (among them
# docs/robust-law.md's: contact_rs.design evaluate, contact_rs.bound; and scripts/mujoco_check.py).
# Not run here: the Rust tests (docs_current, crate_parts, transport_delay) and scripts/embedded.sh
# ran above, and the design's seeded search (minutes) is checked by `check-all` run alone.
.venv/bin/python scripts/docblocks.py check-all --skip "cargo test" --skip "bash scripts/embedded.sh" \
    --skip ".venv/bin/python -m contact_rs.design search"

step "all tests passed"
