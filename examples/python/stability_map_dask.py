"""The stability map of the three feedback configurations on a Dask cluster.

The map of ``examples/stability_map.rs`` (the eq. (24) filters and the calibrated rig unchanged,
a 1 s impact at 0.195 m/s on a Kelvin-Voigt surface of stiffness ``k_e`` and damping ratio
``zeta = b_e / (2 sqrt(k_e m))``, m = J / l^2 the tip mass), at ten times its resolution: by
default 60 stiffnesses (log-spaced, 1e3-1e7 N/m) x 30 damping ratios (0.01-0.5) x 3
configurations = 5,400 runs. The plant's RK4 sub-steps per period follow the Rust example's
rule (20, doubled until ``w_n dt / substeps <= 0.1``).

Each stiffness is one sweep over ``feedback x b_e`` (its sub-steps and damping values depend on
it); the sixty sweeps run at once, in chunks on the cluster's workers. Each sweep's columns are
written with ``SweepResult.to_parquet`` into one Parquet dataset (a directory, one file per
stiffness; ``pyarrow.parquet.read_table(dir)`` reads it whole), and a figure shows the verdict
over (k_e, zeta) for each configuration. On the Rust example's grid (``--nk 17 --nz 9``) every
cell's verdict and bounce counts (as the samples see them and on the plant's truth between
samples) give the table of docs/reproduction.md (a test checks it).

    python examples/python/stability_map_dask.py                       # a LocalCluster here
    python examples/python/stability_map_dask.py --scheduler tcp://host:8786
    python examples/python/stability_map_dask.py --nk 17 --nz 9        # the Rust example's grid
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import math
import pathlib
import time

import contact_rs as cr
import numpy as np
from contact_rs.cli import at_least, positive_seconds

FEEDBACKS = ["integral", "velocity", "accel_velocity"]


def substeps_for(w_n: float, dt: float) -> int:
    """RK4 sub-steps per period for a contact of natural frequency ``w_n`` (rad/s)."""
    n = 20
    while w_n * dt / n > 0.1:
        n *= 2
    return n


def log_grid(lo: float, hi: float, n: int) -> list[float]:
    """``n`` log-spaced points from ``lo`` to ``hi``, computed as the Rust example does (so the
    grid of ``--nk 17 --nz 9`` is its grid, to the last bit)."""
    return [lo * (hi / lo) ** (i / (max(n, 2) - 1)) for i in range(n)]


def sweep_stiffness(
    base: cr.Scenario, k_e: float, zetas: list[float], executor: cf.Executor, chunk_size: int | None
) -> cr.SweepResult:
    """The three configurations over the damping ratios at one stiffness."""
    m = base.inertia / base.link_length**2
    s = base.replace(k_e=k_e, substeps=substeps_for(math.sqrt(k_e / m), base.dt))
    while True:
        try:
            s.validate()
            break
        except cr.OutOfRangeError as e:  # the plant refuses a sub-step too long for stability
            if e.field != "substeps" or s.substeps >= 5000:
                raise
            s.substeps *= 2
    b_e = [2.0 * z * math.sqrt(k_e * m) for z in zetas]
    # Single-value axes put k_e and the sub-steps in the columns (and the Parquet files).
    grid = {"k_e": [k_e], "substeps": [s.substeps], "feedback": FEEDBACKS, "b_e": b_e}
    return cr.sweep(s, grid, executor=executor, chunk_size=chunk_size)


def compute(
    executor: cf.Executor,
    nk: int,
    nz: int,
    duration: float,
    chunk_size: int | None,
    out: pathlib.Path,
) -> dict[str, np.ndarray]:
    """Runs the map, writes the Parquet dataset, returns the grid (``k_e``, ``zeta``) and, per
    configuration, the verdict codes, the bounces the samples see and the plant's own count
    (``truth_bounces``), shaped (damping ratio, stiffness)."""
    base = cr.Scenario.paper("steel", "integral", duration=duration)
    stiffness, zetas = log_grid(1e3, 1e7, nk), log_grid(0.01, 0.5, nz)
    dataset = out / "stability_map.parquet"
    dataset.mkdir(parents=True, exist_ok=True)
    for old in dataset.glob("*.parquet"):
        old.unlink()
    codes = {fb: np.zeros((nz, nk), dtype=np.uint8) for fb in FEEDBACKS}
    bounces = {
        f"{fb}_{count}": np.zeros((nz, nk), dtype=np.uint64)
        for fb in FEEDBACKS
        for count in ("bounces", "truth_bounces")
    }
    # One sweep per stiffness, all at once: the client threads only wait on the cluster.
    with cf.ThreadPoolExecutor(max_workers=16) as client_threads:
        futures = {
            client_threads.submit(sweep_stiffness, base, k, zetas, executor, chunk_size): j
            for j, k in enumerate(stiffness)
        }
        for fut in cf.as_completed(futures):
            j = futures[fut]
            res = fut.result()
            res.to_parquet(dataset / f"k_e_{j:03d}.parquet")
            for i, fb in enumerate(FEEDBACKS):
                codes[fb][:, j] = res.columns["verdict_code"][i * nz : (i + 1) * nz]
                for count in ("bounces", "truth_bounces"):
                    bounces[f"{fb}_{count}"][:, j] = res.columns[count][i * nz : (i + 1) * nz]
    return {"k_e": np.array(stiffness), "zeta": np.array(zetas), **codes, **bounces}


def figure(cells: dict[str, np.ndarray], path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    colours = ["#bbbbbb", "#4c9a2a", "#e0a100", "#c0392b", "#6c3483"][: len(cr.VERDICTS)]
    cmap = ListedColormap(colours)
    norm = BoundaryNorm(np.arange(len(colours) + 1) - 0.5, len(colours))
    k, z = cells["k_e"], cells["zeta"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True, constrained_layout=True)
    for ax, fb in zip(axes, FEEDBACKS):
        mesh = ax.pcolormesh(k, z, cells[fb], cmap=cmap, norm=norm, shading="nearest")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(fb)
        ax.set_xlabel("k_e, N/m")
    axes[0].set_ylabel("damping ratio zeta")
    bar = fig.colorbar(mesh, ax=axes, ticks=range(len(colours)))
    bar.ax.set_yticklabels(cr.VERDICTS[: len(colours)])
    fig.suptitle(f"Verdict of a 1 s impact, {len(k)} x {len(z)} x 3 = {3 * len(k) * len(z)} runs")
    fig.savefig(path, dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)"
    )
    ap.add_argument(
        "--workers", type=at_least(1), default=2, help="worker processes of the LocalCluster"
    )
    ap.add_argument(
        "--nk", type=at_least(2), default=60, help="stiffness points, log-spaced over 1e3-1e7 N/m"
    )
    ap.add_argument(
        "--nz", type=at_least(2), default=30, help="damping-ratio points, log-spaced over 0.01-0.5"
    )
    ap.add_argument(
        "--duration", type=positive_seconds, default=1.0, help="simulated seconds per run"
    )
    ap.add_argument(
        "--chunk-size", type=at_least(1), default=None, help="runs per chunk (default: the sweep's)"
    )
    ap.add_argument(
        "--out",
        type=pathlib.Path,
        default=pathlib.Path("target/stability_map_dask"),
        help="output directory",
    )
    args = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    args.out.mkdir(parents=True, exist_ok=True)
    cluster = (
        None
        if args.scheduler
        else LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=":0")
    )
    with Client(args.scheduler or cluster) as client:
        start = time.perf_counter()
        cells = compute(
            client.get_executor(), args.nk, args.nz, args.duration, args.chunk_size, args.out
        )
        elapsed = time.perf_counter() - start
        workers = len(client.scheduler_info()["workers"])
    if cluster is not None:
        cluster.close()
    runs = 3 * args.nk * args.nz
    figure(cells, args.out / "stability_map_dask.png")
    print(
        f"{runs} runs on {workers} worker{'s' if workers != 1 else ''} in {elapsed:.1f} s ({runs / elapsed:.0f} runs/s)"
    )
    for fb in FEEDBACKS:
        counts = np.bincount(cells[fb].ravel(), minlength=len(cr.VERDICTS))
        print(f"{fb:>15}: " + ", ".join(f"{name} {n}" for name, n in zip(cr.VERDICTS, counts)))
    print(f"wrote {args.out / 'stability_map.parquet'} and {args.out / 'stability_map_dask.png'}")


if __name__ == "__main__":
    main()
