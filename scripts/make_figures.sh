#!/usr/bin/env bash
# Regenerates docs/figures/*.png (docs/reproduction.md) from scratch:
#   1. builds and runs the Rust examples `reproduce` and `stability_map` (release), which write
#      CSV data to target/figdata and rewrite the generated tables of docs/reproduction.md
#      (and `calibrate`, those of docs/calibration.md);
#   2. plots the CSV with matplotlib from the repo's .venv (created if missing, and given
#      python/requirements-dev.txt; set FIGURES_PYTHON=/path/to/python to use another
#      interpreter that has numpy and matplotlib).
# Usage: bash scripts/make_figures.sh   (from anywhere; about 10 s after the build on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
data="target/figdata"
mkdir -p "$data"

cargo build --release --example reproduce --example stability_map --example calibrate
./target/release/examples/calibrate --write-docs docs/calibration.md > "$data/calibrate.txt"
./target/release/examples/reproduce --out "$data" --search --write-docs docs/reproduction.md | tee "$data/reproduce.txt"
./target/release/examples/stability_map --out "$data" --write-docs docs/reproduction.md | tee "$data/stability_map.txt"

py="${FIGURES_PYTHON:-}"
if [ -z "$py" ]; then
    [ -x .venv/bin/python ] || python3 -m venv .venv
    py=".venv/bin/python"
    if ! "$py" -c "import matplotlib, numpy" 2>/dev/null; then
        "$py" -m pip install --quiet --upgrade pip
        "$py" -m pip install --quiet -r python/requirements-dev.txt
    fi
fi
MPLBACKEND=Agg "$py" scripts/make_figures.py "$data" docs/figures
