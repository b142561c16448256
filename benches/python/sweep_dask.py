"""Sweep throughput on a Dask LocalCluster against workers and chunk size, and the overhead per
chunk, beside the local sweep on the same grid (one run of this script, side by side, so the
machine's load moves every figure alike).

    python benches/python/sweep_dask.py                         # prints a Markdown table
    python benches/python/sweep_dask.py --write docs/benchmarks.md   # and into its generated block

The grid: the steel, accel_velocity paper run (1 s, sensor noise on) over ``--runs`` seeds. The
overhead per chunk is timed on runs of a single control period (no work to speak of), in
chunks of one run: the wall time per chunk, with the given number of workers.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import time
from typing import Any

import contact_rs as cr
from contact_rs import _docblocks
from contact_rs.cli import at_least, list_of


def timed(fn: Any) -> tuple[float, Any]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def load() -> str:
    return " / ".join(f"{x:.1f}" for x in os.getloadavg())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=at_least(1), default=2000)
    ap.add_argument(
        "--chunks",
        type=list_of(at_least(1)),
        default="16,64,250,1000",
        help="chunk sizes, comma-separated",
    )
    ap.add_argument(
        "--workers", type=list_of(at_least(1)), default="1,2", help="worker counts, comma-separated"
    )
    ap.add_argument("--overhead-chunks", type=at_least(1), default=200)
    ap.add_argument("--write", type=pathlib.Path, help="a document to update between its markers")
    args = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    s = cr.Scenario.paper("steel", "accel_velocity", force_noise=0.02)
    grid = {"seed": range(args.runs)}
    tiny = s.replace(duration=s.dt)
    tiny_grid = {"seed": range(args.overhead_chunks)}
    before = load()
    rows: list[tuple[str, str, str, str]] = []
    t1, ref = timed(lambda: cr.sweep(s, grid, threads=1))
    rows.append(("local, 1 thread", "-", f"{t1:.2f}", f"{args.runs / t1:.0f}"))
    t2, _ = timed(lambda: cr.sweep(s, grid, threads=2))
    rows.append(("local, 2 threads", "-", f"{t2:.2f}", f"{args.runs / t2:.0f}"))
    overhead: list[tuple[int, float]] = []
    for w in args.workers:
        with (
            LocalCluster(
                n_workers=w, threads_per_worker=1, dashboard_address=":0", silence_logs=40
            ) as cluster,
            Client(cluster) as client,
        ):
            client.wait_for_workers(w)
            ex = client.get_executor()
            cr.sweep(
                tiny, {"seed": range(2 * w)}, executor=ex, chunk_size=1
            )  # import contact_rs on every worker
            for size in args.chunks:
                t, res = timed(
                    lambda ex=ex, size=size: cr.sweep(s, grid, executor=ex, chunk_size=size)
                )
                assert res.columns["peak_force"].tobytes() == ref.columns["peak_force"].tobytes()
                n_chunks = -(-args.runs // size)
                rows.append(
                    (
                        f"Dask, {w} worker{'s' if w > 1 else ''}",
                        f"{size} ({n_chunks} chunks)",
                        f"{t:.2f}",
                        f"{args.runs / t:.0f}",
                    )
                )
            t, _ = timed(lambda ex=ex: cr.sweep(tiny, tiny_grid, executor=ex, chunk_size=1))
            overhead.append((w, t / args.overhead_chunks))
    after = load()
    lines = [
        f"`python benches/python/sweep_dask.py` ({args.runs} runs of the steel, accel_velocity paper run, 1 s each, sensor noise on; "
        f"LocalCluster of 1-thread worker processes on this 2-core machine; load average before {before}, after {after}; "
        "every Dask result checked equal to the local sweep's, bit for bit):",
        "",
        "| where | chunk size | wall s | runs/s |",
        "|---|---|---|---|",
        *[f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows],
        "",
        "Overhead per chunk (runs of one control period, chunks of one run, wall time per chunk): "
        + ", ".join(f"{w} worker{'s' if w > 1 else ''}: {1e3 * o:.1f} ms" for w, o in overhead)
        + ".",
    ]
    table = "\n".join(lines)
    print(table)
    if args.write:
        _docblocks.replace(args.write, "sweep_dask", table + "\n")
        print(f"wrote {args.write}")


if __name__ == "__main__":
    main()
