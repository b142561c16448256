"""Every Python program and script with arguments, from one table: the Python examples, the
scripts and the Python benches. `--help` exits 0 (Python programs), a bad value exits 2 with a
message naming the flag (or the argument) before any work starts, never a traceback or a hang.
Each case runs in a child process of its own process group with a time limit; a case that
overruns has its whole group killed (a Dask cluster or a build it started included).
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest
from hostile_child import run_argv

ROOT = pathlib.Path(__file__).resolve().parents[2]
SECONDS = 120

#: program -> its bad values: (arguments, what the message must name).
PROGRAMS: dict[str, list[tuple[list[str], str]]] = {
    "examples/python/stability_map_dask.py": [
        (["--workers", "0"], "--workers"),
        (["--workers", "-2"], "--workers"),
        (["--nk", "0"], "--nk"),
        (["--nk", "1"], "--nk"),
        (["--nz", "1"], "--nz"),
        (["--duration", "-1"], "--duration"),
        (["--duration", "nan"], "--duration"),
        (["--chunk-size", "0"], "--chunk-size"),
    ],
    "examples/python/sweep_gains.py": [
        (["--n", "0"], "--n"),
        (["--n", "1"], "--n"),
        (["--n", "many"], "--n"),
        (["--duration", "0"], "--duration"),
        (["--feedback", "position"], "--feedback"),
    ],
    "examples/python/sweep_ray.py": [
        (["--cpus", "0"], "--cpus"),
        (["--seeds", "0"], "--seeds"),
        (["--chunk-size", "-1"], "--chunk-size"),
    ],
    "scripts/docblocks.py": [
        ([], "cmd"),
        (["bogus"], "cmd"),
        (["check-all", "--root"], "--root"),
        (["show", "no/such.md", "x"], "no/such.md"),
    ],
    "scripts/design_search.py": [
        (["bogus"], "cmd"),
        (["search", "--processes", "0"], "--processes"),
        (["evaluate", "--processes", "-1"], "--processes"),
        (["search", "--seed", "-1"], "--seed"),
    ],
    "scripts/mujoco_check.py": [
        ([], "--write"),
        (["--write", "--check"], "--check"),
        (["--check", "--processes", "0"], "--processes"),
        (["--check", "--processes", "-1"], "--processes"),
    ],
    "scripts/make_figures.py": [
        ([], "data"),
        (["no/such/dir", "figs"], "data"),
    ],
    "benches/python/sweep_dask.py": [
        (["--runs", "0"], "--runs"),
        (["--workers", "0,2"], "--workers"),
        (["--chunks", "x"], "--chunks"),
        (["--overhead-chunks", "-1"], "--overhead-chunks"),
    ],
    "benches/python/check_grid.py": [
        (["--repeats", "0"], "--repeats"),
        (["--repeats", "x"], "--repeats"),
    ],
    "scripts/soak.py": [
        (["--minutes", "0"], "--minutes"),
        (["--minutes", "nan"], "--minutes"),
        (["--minutes", "-1"], "--minutes"),
        (["--port", "0"], "--port"),
        (["--port", "x"], "--port"),
    ],
    "benches/python/controller_step.py": [
        (["--repeats", "0"], "--repeats"),
        (["--repeats", "x"], "--repeats"),
    ],
    "benches/python/sweep_vs_numpy.py": [
        (["--batch", "0"], "--batch"),
        (["--duration", "-1"], "--duration"),
        (["--repeats", "0"], "--repeats"),
        (["--threads", "0"], "--threads"),
        (["--feedback", "position"], "--feedback"),
    ],
    "scripts/embedded.sh": [(["bogus"], "bogus"), (["hil", "extra"], "hil extra")],
    "scripts/realtime_load.sh": [
        (["-1"], "seconds"),
        (["soon"], "seconds"),
        (["0"], "seconds"),
        (["12", "0"], "rounds"),
    ],
    "scripts/trace_control_cpu.sh": [
        (["-1"], "seconds"),
        (["0"], "seconds"),
        (["1", "2"], "seconds"),
    ],
}

#: Programs that take no arguments (and why they are not in the table).
NO_ARGUMENTS = {
    "scripts/gen_golden_filters.py": "writes the golden filter data; a maintainer's tool",
    "scripts/make_figures.sh": "regenerates every figure",
    "scripts/recorder_bench.sh": "measures the recorder",
    "scripts/test_all.sh": "the test command",
    "scripts/test_python.sh": "the Python part of the test command",
}


def on_disk() -> set[str]:
    found: set[str] = set()
    for pattern in ["examples/python/*.py", "scripts/*.py", "scripts/*.sh", "benches/python/*.py"]:
        found |= {str(p.relative_to(ROOT)) for p in ROOT.glob(pattern)}
    return found


def command(program: str, args: list[str]) -> list[str]:
    runner = ["bash"] if program.endswith(".sh") else [sys.executable]
    return [*runner, str(ROOT / program), *args]


def run(argv: list[str], cwd: pathlib.Path) -> subprocess.CompletedProcess[str]:
    """`argv` in a process group of its own, killed whole past the time limit."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    home = cwd / "home"
    home.mkdir(exist_ok=True)
    env |= {"MPLBACKEND": "Agg", "HOME": str(home), "MPLCONFIGDIR": str(home / "mpl")}
    o = run_argv(argv, timeout=SECONDS, cwd=cwd, env=env)
    if o.hung:
        pytest.fail(f"{argv} ran past {SECONDS} s (a hang?)\n{o.out}\n{o.err}")
    return subprocess.CompletedProcess(argv, o.code, o.out, o.err)


def test_the_table_lists_every_program() -> None:
    listed = set(PROGRAMS) | set(NO_ARGUMENTS)
    assert on_disk() == listed, (
        "a program without its row in PROGRAMS (its bad values) or NO_ARGUMENTS: "
        f"{sorted(on_disk() ^ listed)}"
    )


CASES = [(prog, args, named) for prog, bad in PROGRAMS.items() for args, named in bad]


@pytest.mark.parametrize(
    "program, args, named", CASES, ids=[f"{p} {' '.join(a)}" for p, a, _ in CASES]
)
def test_a_bad_value_exits_2_naming_it(
    program: str, args: list[str], named: str, tmp_path: pathlib.Path
) -> None:
    proc = run(command(program, args), tmp_path)
    assert proc.returncode == 2, f"{program} {args}: rc {proc.returncode}\n{proc.stderr}"
    assert named in proc.stderr, f"{program} {args} does not name {named}:\n{proc.stderr}"
    assert "Traceback" not in proc.stderr, proc.stderr
    left = sorted(p.name for p in tmp_path.iterdir() if p.name != "home")
    assert not left, f"{program} {args} wrote {left} before refusing"


PYTHON_PROGRAMS = [p for p in PROGRAMS if p.endswith(".py")]


@pytest.mark.parametrize("program", PYTHON_PROGRAMS)
def test_help_exits_0(program: str, tmp_path: pathlib.Path) -> None:
    proc = run(command(program, ["--help"]), tmp_path)
    assert proc.returncode == 0, f"{program} --help:\n{proc.stderr}"
    assert "usage:" in proc.stdout, proc.stdout


def test_sweep_ray_without_ray_says_how_to_get_it(tmp_path: pathlib.Path) -> None:
    import importlib.util

    if importlib.util.find_spec("ray") is not None:
        pytest.skip("Ray is installed here")
    proc = run(command("examples/python/sweep_ray.py", ["--seeds", "2"]), tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "pip install './python[ray]'" in proc.stderr and "Traceback" not in proc.stderr
