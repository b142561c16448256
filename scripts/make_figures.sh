#!/usr/bin/env bash
# Regenerates every docs/figures/*.png from scratch:
#   1. builds and runs the Rust examples `reproduce` and `stability_map` (release), which write
#      CSV data to target/figdata and rewrite the generated tables of docs/reproduction.md
#      (and `calibrate`, those of docs/calibration.md);
#   2. plots the CSV with matplotlib from the repo's .venv (created if missing, and given
#      python/requirements-dev.txt; set FIGURES_PYTHON=/path/to/python to use another
#      interpreter that has numpy and matplotlib) into the figures of docs/reproduction.md;
#   3. with contact_rs in that interpreter (scripts/test_python.sh builds it into .venv), the
#      Python examples' figures (sweep_gains.png, stability_map_dask.png) and the robust law's
#      (design_*.png).
# Usage: bash scripts/make_figures.sh   (from anywhere; a few minutes after the build on 2 cores)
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

# The figures drawn through the Python package: the examples' (README, docs/python.md) and the
# robust law's (docs/robust-law.md). They need contact_rs in that interpreter.
if ! "$py" -c "import contact_rs" 2>/dev/null; then
    echo "make_figures.sh: $py has no contact_rs: run bash scripts/test_python.sh first (it builds it into .venv)" >&2
    exit 1
fi
export MPLBACKEND=Agg
"$py" examples/python/sweep_gains.py --out docs/figures/sweep_gains.png
"$py" examples/python/stability_map_dask.py --out "$data/dask"
cp "$data/dask/stability_map_dask.png" docs/figures/stability_map_dask.png
"$py" -m contact_rs.design figures
"$py" -m contact_rs.bound figures
