"""How long `check_grid` takes to validate a grid, by the kind of its axes: ten million rows
of a seed axis (a `range`, a numpy array and a list; rows that share one design), and grids
whose every row is a design of its own (a `k_e` axis, a `dt` axis) for the rate of designs.
Every figure is the median of `--repeats` calls in this one process; all cores (the default
thread count).

    .venv/bin/python benches/python/check_grid.py [--repeats 5]
    .venv/bin/python benches/python/check_grid.py --write docs/benchmarks.md  # the markers
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import time
from collections.abc import Callable
from typing import Any

import contact_rs as cr
import numpy as np
from contact_rs import _docblocks

SEEDS = 10_000_000
DESIGNS = 100_000


def loadavg() -> str:
    return " / ".join(pathlib.Path("/proc/loadavg").read_text().split()[:3])


def timed(repeats: int, make: Callable[[], dict[str, Any]]) -> tuple[float, int]:
    """The median wall time of `check_grid` over `repeats` calls (the grid built outside the
    clock) and its run count."""
    s = cr.Scenario.paper("steel", "accel_velocity")
    times, runs = [], 0
    for _ in range(repeats):
        grid = make()
        t0 = time.perf_counter()
        runs = cr.check_grid(s, grid)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5, choices=range(1, 101), metavar="N")
    ap.add_argument("--write", type=pathlib.Path, help="a document to update between its markers")
    args = ap.parse_args()
    cases: list[tuple[str, Callable[[], dict[str, Any]]]] = [
        ("`seed`: `range(10**7)`", lambda: {"seed": range(SEEDS)}),
        ("`seed`: numpy `arange(10**7)`", lambda: {"seed": np.arange(SEEDS, dtype=np.uint64)}),
        ("`seed`: a list of 10**7 ints", lambda: {"seed": list(range(SEEDS))}),
        (
            "`seed` x `duration`: 10**6 x 10 (one design)",
            lambda: {"seed": range(SEEDS // 10), "duration": np.linspace(0.5, 5.0, 10)},
        ),
        (
            "`k_e`: 10**5 values (a design a row)",
            lambda: {"k_e": np.linspace(1e4, 1e6, DESIGNS)},
        ),
        (
            "`k_e` x `seed`: 100 x 10**5 (100 designs)",
            lambda: {"k_e": np.linspace(1e4, 1e6, 100), "seed": range(DESIGNS)},
        ),
    ]
    before = loadavg()
    rows = []
    for name, make in cases:
        t, runs = timed(args.repeats, make)
        rows.append(f"| {name} | {runs:,} | {t:.3f} | {runs / t:,.0f} |")
    after = loadavg()
    block = "\n".join(
        [
            f"`.venv/bin/python benches/python/check_grid.py --repeats {args.repeats}` "
            f"({os.cpu_count()} CPUs, all used; median of {args.repeats} calls; load average "
            f"(1 / 5 / 15 min) before {before}, after {after}):",
            "",
            "| grid | rows | check_grid, s | rows/s |",
            "|---|---:|---:|---:|",
            *rows,
        ]
    )
    print(block)
    if args.write:
        _docblocks.replace(args.write, "check_grid", block + "\n")


if __name__ == "__main__":
    main()
