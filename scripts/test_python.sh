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

# Every file the tests write outside the clone goes to this temporary directory: matplotlib's
# font cache and settings (MPLCONFIGDIR, else ~/.config and ~/.cache), the wheel, Ray's files.
wheels="$(mktemp -d)"
trap 'rm -rf "$wheels"' EXIT
export MPLCONFIGDIR="$wheels/matplotlib"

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

# The wheel: `maturin build --release` gives one abi3 wheel, which installs into a fresh venv
# and runs with no Rust toolchain on PATH.
(cd python && maturin build --release --quiet --out "$wheels/dist")
shopt -s nullglob
built=("$wheels"/dist/*.whl)
[ "${#built[@]}" -eq 1 ] || { echo "expected one wheel, got: ${built[*]}"; exit 1; }
case "$(basename "${built[0]}")" in
  contact_rs-*-cp311-abi3-*.whl) ;;
  *) echo "not an abi3 wheel for CPython >= 3.11: ${built[0]}"; exit 1 ;;
esac
base_python="$("$py" -c 'import sys; print(sys._base_executable)')"
"$base_python" -m venv "$wheels/venv"
"$wheels/venv/bin/python" -m pip install --quiet "${built[0]}"
env -i HOME="$HOME" PATH=/usr/bin:/bin "$wheels/venv/bin/python" - <<'PY'
import shutil
import contact_rs as cr
assert shutil.which("cargo") is None and shutil.which("rustc") is None, "Rust on PATH"
assert "site-packages" in cr.__file__, cr.__file__
run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=0.2))
assert len(run) == 200 and run.metrics["samples"] == 200, run.metrics
print("wheel:", cr.__file__, "simulate ok, verdict", run.metrics["verdict"])
PY

# Ray: examples/python/sweep_ray.py on a local Ray instance, in an environment of its own (Ray
# pins its own dependencies) with the wheel just built and its `ray` extra; kept in target/
# between runs. Ray writes its session files under RAY_TMPDIR and its settings under HOME
# (~/.ray): both point into the temporary directory, so the run leaves nothing outside it.
ray_venv="$root/target/venv-ray"
[ -x "$ray_venv/bin/python" ] || "$base_python" -m venv "$ray_venv"
"$ray_venv/bin/python" -m pip install --quiet --force-reinstall --no-deps "${built[0]}"
"$ray_venv/bin/python" -m pip install --quiet "${built[0]}[ray]"
mkdir -p "$wheels/home" "$wheels/ray"
(cd "$wheels" && HOME="$wheels/home" RAY_TMPDIR="$wheels/ray" \
    "$ray_venv/bin/python" "$root/examples/python/sweep_ray.py" --seeds 4 --chunk-size 3 | tee ray.out)
grep -q "equal to the local sweep: True" "$wheels/ray.out"
echo "python: all tests passed"
