"""The design's figures (matplotlib, the ``design`` extra): the map of the three laws, the
paper's transitions (Figs. 4, 5 and 7) and the f_d pulse (Figs. 9 and 10), with the robust laws
beside the eq. (24) filters.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import contact_rs as cr

from .constraints import F_D, PULSE_SURFACES, SURFACES, with_pulse
from .laws import FEEDBACKS, configurations
from .stability_map import evaluate_map, map_points
from .sweeps import one


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError as e:
        raise ImportError(
            "contact_rs.design's figures need matplotlib: pip install 'contact_rs[design]'"
        ) from e
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_figures(out: Path) -> None:
    """docs/figures/design_map.png, design_transitions.png and design_pulse.png into `out`."""
    plt = _pyplot()
    from matplotlib.colors import ListedColormap

    confs = configurations()
    points = map_points(confs["robust"])
    ks = sorted({p.k_e for p in points})
    zs = sorted({p.zeta for p in points})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    cmap = ListedColormap(["#2c7bb6", "#abd9e9", "#fdae61", "#d7191c"])
    for ax, (name, s) in zip(axes, confs.items()):
        m = evaluate_map(s, one(s), points)
        img = np.zeros((len(zs), len(ks)))
        for j, p in enumerate(points):
            v, b = m.verdicts[0, j], m.bounces[0, j]
            code = 0 if (v == "S" and b == 0) else 1 if v == "S" else 2 if v == "O" else 3
            img[zs.index(p.zeta), ks.index(p.k_e)] = code
        ax.imshow(
            img,
            origin="lower",
            cmap=cmap,
            vmin=-0.5,
            vmax=3.5,
            aspect="auto",
            extent=(-0.5, len(ks) - 0.5, -0.5, len(zs) - 0.5),
        )
        for j, p in enumerate(points):
            if m.radius[0, j] >= 1.0:
                ax.text(ks.index(p.k_e), zs.index(p.zeta), "*", ha="center", va="center")
        ax.set_xticks(range(0, len(ks), 4), [f"{ks[i]:.0e}" for i in range(0, len(ks), 4)])
        ax.set_yticks(range(0, len(zs), 2), [f"{zs[i]:.3f}" for i in range(0, len(zs), 2)])
        ax.set_title(f"{name}: {int(m.score[0])}/{len(points)} settled without a bounce")
        ax.set_xlabel("k_e, N/m")
    axes[0].set_ylabel("zeta")
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(i)) for i in range(4)]
    fig.legend(
        handles,
        ["settled, no bounce", "settled after bounces", "sustained", "diverging"],
        loc="lower center",
        ncol=4,
    )
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(out / "design_map.png", dpi=110)
    plt.close(fig)

    # Figs. 4/5/7 layout: each feedback configuration on the three surfaces, robust laws against
    # the paper's eq. (24) filters.
    fig, axes = plt.subplots(3, 3, figsize=(15, 8.5), sharex=True)
    for row, fb in enumerate(FEEDBACKS):
        for col, env in enumerate(SURFACES):
            ax = axes[row, col]
            for name, colour in (("eq. (24)", "0.6"), ("robust", "C0")):
                run = cr.simulate(confs[name].replace(environment=env, feedback=fb))
                ax.plot(1000 * run.t, run.force, color=colour, label=name)
            ax.axhline(F_D, color="k", lw=0.5)
            ax.set_title(f"{env}, {fb}")
            ax.set_xlim(0, 600)
        axes[row, 0].set_ylabel("f_f, N")
    for col in range(3):
        axes[2, col].set_xlabel("t, ms")
    axes[0, 0].legend()
    fig.tight_layout()
    fig.savefig(out / "design_transitions.png", dpi=110)
    plt.close(fig)

    # Figs. 9/10 layout: the f_d pulse, velocity only and robust.
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), sharey=True)
    vel = cr.Scenario.paper("steel", "velocity")
    for ax, env in zip(axes, PULSE_SURFACES):
        for name, s, colour in (
            ("velocity only", vel, "0.6"),
            ("eq. (24)", confs["eq. (24)"], "C1"),
            ("robust", confs["robust"], "C0"),
        ):
            run = cr.simulate(with_pulse(s.replace(environment=env)))
            ax.plot(1000 * run.t, run.force, color=colour, label=name)
        run = cr.simulate(with_pulse(confs["robust"].replace(environment=env)))
        ax.plot(1000 * run.t, run.force_desired, "k--", lw=0.7, label="f_d")
        ax.set_xlim(900, 1400)
        ax.set_title(f"{env}: 50 ms f_d pulse")
        ax.set_xlabel("t, ms")
    axes[0].set_ylabel("f_f, N")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(out / "design_pulse.png", dpi=110)
    plt.close(fig)
    print("docs/figures/design_map.png, design_transitions.png, design_pulse.png")
