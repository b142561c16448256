"""The stepping API's cost per controller per tick beside the Rust tick, measured in one run.

Python side: `Controller.update` (one call per tick) and `Controllers.update` at n = 1, 64 and
4096 replay the ticks the Rust `controller` bench replays (benches/controller.rs): the paper
steel run with a 6 cm gap, a 256-tick window in free motion (from tick 0) and one in contact
(from 50 ticks after the transition settled), each controller restored to its recorded state at
the start of every window repetition (not timed). Every controller of a `Controllers` reads the
same window. The clock is the thread's CPU time, as the Rust benches' default (the GIL is
released inside `Controllers.update` on this same thread, so its work is counted).

Rust side: `cargo bench --bench controller -- --quick controller_tick/f64`, run by this script
between two Python passes, so both sides see the same load; `--no-rust` skips it.

    .venv/bin/python benches/python/controller_step.py [--repeats 7] [--no-rust]
    .venv/bin/python benches/python/controller_step.py --write docs/benchmarks.md  # the markers
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import pickle
import subprocess
import time

import contact_rs as cr
import numpy as np
from contact_rs import _docblocks
from contact_rs.cli import at_least

ROOT = pathlib.Path(__file__).resolve().parents[2]
WINDOW = 256
FEEDBACKS = ("integral", "velocity", "accel_velocity")


def windows(feedback: str) -> dict[str, tuple[bytes, np.ndarray]]:
    """The free and contact windows: the pickled controller before each and its inputs
    (position, velocity, acceleration, force, f_d per tick)."""
    s = cr.Scenario.paper("steel", feedback, gap=0.06, duration=1.5)
    run = cr.simulate(s)
    modes = [cr.MODES[m] for m in run.mode]
    settled = next((k for k, m in enumerate(modes) if m == "post_contact"), None)
    contact = next(k for k, m in enumerate(modes) if m in ("transition", "post_contact"))
    starts = {"free": 0, "contact": (settled if settled is not None else contact) + 50}
    inputs = np.stack(
        [run.position, run.velocity, run.acceleration, run.force, run.force_desired], axis=1
    )
    out = {}
    for phase, first in starts.items():
        c = cr.Controller(s)
        for r in inputs[:first]:
            c.update(*r)
        out[phase] = (pickle.dumps(c), inputs[first : first + WINDOW])
        want = ("free",) if phase == "free" else ("transition", "post_contact")
        assert all(m in want for m in modes[first : first + WINDOW]), (feedback, phase)
    return out


def time_single(saved: bytes, inputs: np.ndarray, repeats: int) -> tuple[float, float]:
    """Median CPU and wall ns per `Controller.update` call over window replays."""
    rows = [tuple(float(x) for x in r) for r in inputs]
    cpu, wall = [], []
    for _ in range(repeats * 20):
        c = pickle.loads(saved)
        update = c.update
        w0, t0 = time.perf_counter_ns(), time.thread_time_ns()
        for p, v, a, f, f_d in rows:
            update(p, v, a, f, f_d)
        cpu.append((time.thread_time_ns() - t0) / len(rows))
        wall.append((time.perf_counter_ns() - w0) / len(rows))
    return float(np.median(cpu)), float(np.median(wall))


def time_many(saved: bytes, inputs: np.ndarray, n: int, repeats: int) -> float:
    """Median CPU ns per controller per tick of `Controllers(n).update` over window replays."""
    one = pickle.loads(saved)
    many = cr.Controllers(one.scenario, n)
    state = pickle.loads(pickle.dumps(one)).__reduce__()[2]
    cols = [[np.full(n, x) for x in r] for r in inputs]
    out = np.empty(n)
    reps = max(3, repeats * (20 if n < 64 else 4 if n < 4096 else 1))
    per = []
    for _ in range(reps):
        many.__setstate__([state] * n)
        t0 = time.thread_time_ns()
        for p, v, a, f, f_d in cols:
            many.update(p, v, a, f, f_d, out=out)
        per.append((time.thread_time_ns() - t0) / (len(cols) * n))
    return float(np.median(per))


def time_staggered(saved: bytes, inputs: np.ndarray, n: int, repeats: int) -> float:
    """As `time_many`, but controller i starts at tick i mod 256 of the window (its recorded
    state there) and reads the window from there on, wrapping round: n different states and
    inputs per call rather than n copies of one."""
    c = pickle.loads(saved)
    states = []
    for r in inputs:
        states.append(c.__reduce__()[2])
        c.update(*r)
    many = cr.Controllers(c.scenario, n)
    offset = np.arange(n) % len(inputs)
    start = [states[k] for k in offset]
    cols = [
        [np.ascontiguousarray(inputs[(offset + k) % len(inputs), j]) for j in range(5)]
        for k in range(len(inputs))
    ]
    out = np.empty(n)
    per = []
    for _ in range(max(3, repeats)):
        many.__setstate__(start)
        t0 = time.thread_time_ns()
        for p, v, a, f, f_d in cols:
            many.update(p, v, a, f, f_d, out=out)
        per.append((time.thread_time_ns() - t0) / (len(cols) * n))
    return float(np.median(per))


def python_pass(repeats: int) -> dict[tuple[str, str], dict[str, float]]:
    res = {}
    for fb in FEEDBACKS:
        for phase, (saved, inputs) in windows(fb).items():
            cpu, wall = time_single(saved, inputs, repeats)
            row = {"Controller": cpu, "Controller wall": wall}
            for n in (1, 64, 4096):
                row[f"n={n}"] = time_many(saved, inputs, n, repeats)
            row["n=4096 staggered"] = time_staggered(saved, inputs, 4096, repeats)
            res[(fb, phase)] = row
    return res


def rust_pass() -> dict[tuple[str, str], float]:
    env = dict(os.environ)
    subprocess.run(
        ["cargo", "bench", "--bench", "controller", "--", "--quick", "controller_tick/f64"],
        cwd=ROOT,
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    target = pathlib.Path(env.get("CARGO_TARGET_DIR", ROOT / "target"))
    res = {}
    for fb in FEEDBACKS:
        for phase in ("free", "contact"):
            est = target / "criterion" / f"controller_tick_f64_{phase}" / fb / "new"
            est = est / "estimates.json"
            res[(fb, phase)] = json.loads(est.read_text())["median"]["point_estimate"]
    return res


def loadavg() -> str:
    return " / ".join(pathlib.Path("/proc/loadavg").read_text().split()[:3])


def report(first: dict, second: dict, rust: dict, load: list[str], repeats: int) -> str:
    """The generated block: the command, the load, the table and the goals against it."""
    cols = ["Controller", "Controller wall", "n=1", "n=64", "n=4096", "n=4096 staggered"]
    lines = [
        f"`.venv/bin/python benches/python/controller_step.py --repeats {repeats}` (two Python "
        "passes with the Rust bench between them; each cell gives the two passes' medians, CPU "
        "time of the thread unless marked wall, ns per controller per tick; the Rust tick is "
        "criterion's median of `controller_tick/f64`; load average (1 / 5 / 15 min) before "
        f"{load[0]}, between {load[1]}, after {load[2]}):",
        "",
        "| configuration | phase | Rust tick | "
        + " | ".join(
            f"Python {c}" if c.startswith("Controller") else f"`Controllers` {c}" for c in cols
        )
        + " | n=4096 (slower of the two) / Rust tick |",
        "|---|---|---:|" + "---:|" * (len(cols) + 1),
    ]
    ratios, single = [], []
    for key in first:
        r = rust.get(key, float("nan"))
        cells = [f"{first[key][c]:.0f}, {second[key][c]:.0f}" for c in cols]
        ratio = (
            max((first[key][c] + second[key][c]) / 2 for c in ("n=4096", "n=4096 staggered")) / r
        )
        ratios.append(ratio)
        single += [first[key]["Controller wall"], second[key]["Controller wall"]]
        lines.append(
            f"| {key[0]} | {key[1]} | {r:.1f} | " + " | ".join(cells) + f" | {ratio:.2f} |"
        )
    lines += [
        "",
        f"One `Controller.update` call: at most {max(single):.0f} ns of wall time (goal 1 µs). "
        f"`Controllers` at n = 4096: {min(ratios):.2f}-{max(ratios):.2f} times the Rust tick "
        "per controller (goal: within 1.5).",
    ]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=at_least(1), default=7)
    ap.add_argument("--no-rust", action="store_true")
    ap.add_argument("--write", type=pathlib.Path, help="a document to update between its markers")
    args = ap.parse_args()
    load = [loadavg()]
    first = python_pass(args.repeats)
    rust = {} if args.no_rust else rust_pass()
    load.append(loadavg())
    second = python_pass(args.repeats)
    load.append(loadavg())
    text = report(first, second, rust, load, args.repeats)
    print(text)
    if args.write:
        _docblocks.replace(args.write, "controller_step", text + "\n")
        print(f"wrote {args.write}")


if __name__ == "__main__":
    main()
