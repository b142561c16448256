#!/usr/bin/env bash
# Builds the Python extension contact_rs into .venv (created if missing) and runs the Python
# tests: pytest (warnings are errors, see python/pyproject.toml) and mypy.stubtest of the stubs.
# Usage: bash scripts/test_python.sh  (from anywhere; idempotent; reuses target/ and .venv)
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

[ -x .venv/bin/python ] || python3 -m venv .venv
py="$root/.venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet -r python/requirements-dev.txt

# Build in the workspace target dir (shared with cargo) and install into .venv.
export CARGO_TARGET_DIR="$root/target"
export VIRTUAL_ENV="$root/.venv"
export PATH="$root/.venv/bin:$PATH"
# With the `dask` extra, as `pip install './python[dask]'` would install it.
(cd python && maturin develop --release --quiet --extras dask)

"$py" -c "import contact_rs, sys; print('contact_rs', contact_rs.__version__, 'on', sys.version.split()[0])"
(cd python && "$py" -m pytest -q -W error tests)
(cd python && "$py" -m mypy.stubtest contact_rs._contact_rs --mypy-config-file pyproject.toml)
(cd python && "$py" -m mypy contact_rs)
echo "python: all tests passed"
