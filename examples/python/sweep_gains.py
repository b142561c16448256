"""Sweep the force-law gain k_f (a scale on G_f) and the acceleration-law gain (a scale on G_a)
over the three environments and save a heat map of the settling time, marking runs that do not
settle with their verdict.

    python examples/python/sweep_gains.py --out docs/figures/sweep_gains.png [--n 7] [--feedback accel_velocity]
"""

from __future__ import annotations

import argparse
import pathlib
import time

import contact_rs as cr
import numpy as np
from contact_rs.cli import at_least, positive_seconds

ENVIRONMENTS = ["sponge", "cardboard", "steel"]
MARK = {"no_contact": "0", "sustained_oscillation": "~", "diverging": "x", "fault": "F"}


def scaled(
    tf: tuple[tuple[float, ...], tuple[float, ...]], k: float
) -> tuple[list[float], list[float]]:
    """`k * tf`."""
    num, den = tf
    return [k * c for c in num], list(den)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", default="docs/figures/sweep_gains.png", help="PNG path")
    ap.add_argument("--n", type=at_least(2), default=9, help="grid points per gain axis")
    ap.add_argument(
        "--feedback", default="accel_velocity", choices=["integral", "velocity", "accel_velocity"]
    )
    ap.add_argument("--duration", type=positive_seconds, default=1.0, help="run length, s")
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = cr.Scenario.paper("steel", args.feedback, duration=args.duration)
    k_f = np.geomspace(0.25, 4.0, args.n)  # scale of G_f = 48/s
    k_a = np.geomspace(0.25, 4.0, args.n)  # scale of G_a = 3.96e6/((s+30)(s+219))
    grid = {
        "environment": ENVIRONMENTS,
        "g_f": [scaled(base.g_f, k) for k in k_f],
        "g_a": [scaled(base.g_a, k) for k in k_a],
    }
    start = time.perf_counter()
    res = cr.sweep(base, grid, progress=True)
    wall = time.perf_counter() - start
    print(f"{len(res)} runs in {wall:.2f} s ({len(res) / wall:.0f} runs/s)")

    shape = (len(ENVIRONMENTS), args.n, args.n)  # rows: environment, k_f, k_a (last fastest)
    settle = res.columns["settling_time"].reshape(shape) * 1e3
    verdict = res.columns["verdict"].reshape(shape)
    vmax = float(np.nanmax(settle)) if np.isfinite(settle).any() else 1.0
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharey=True, constrained_layout=True)
    for i, (ax, env) in enumerate(zip(axes, ENVIRONMENTS)):
        data = np.ma.masked_invalid(settle[i])
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.8")
        im = ax.pcolormesh(k_a, k_f, data, shading="nearest", cmap=cmap, vmin=0, vmax=vmax)
        for r in range(args.n):
            for c in range(args.n):
                if verdict[i, r, c] != "settled":
                    ax.text(
                        k_a[c],
                        k_f[r],
                        MARK.get(str(verdict[i, r, c]), "?"),
                        ha="center",
                        va="center",
                        fontsize=8,
                    )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ticks = [0.25, 0.5, 1.0, 2.0, 4.0]
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
        ax.set_title(f"{env} ({args.feedback})")
        ax.set_xlabel("G_a scale (acceleration gain)")
        ax.plot([1.0], [1.0], "r+", ms=10)  # the paper's eq. (24)
    axes[0].set_ylabel("G_f scale (k_f / 48)")
    fig.colorbar(im, ax=axes, label="settling time (ms)")
    fig.suptitle(
        "grey: not settled (~ sustained oscillation, x diverging, F fault: a reading left its sensor range); + eq. (24)",
        fontsize=9,
    )
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
