"""Plots docs/figures/*.png from the CSV files written by the Rust examples
`reproduce` and `stability_map` (see scripts/make_figures.sh, which runs everything).

Usage: python scripts/make_figures.py DATA_DIR FIGURE_DIR
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

SURFACES = ["sponge", "cardboard", "steel"]
TITLES = {
    "sponge": "(a) elastic (sponge)",
    "cardboard": "(b) less elastic (cardboard)",
    "steel": "(c) hard (steel plate)",
}
FEEDBACK_LABEL = {
    "integral": "integral force law only",
    "velocity": "velocity feedback only",
    "accel_velocity": "acceleration + velocity feedback",
}
T_WINDOW = 0.4  # s after the start of the run: the approach and the transition


def read_csv(path: Path) -> dict[str, np.ndarray]:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    out: dict[str, np.ndarray] = {}
    for key in rows[0]:
        try:
            out[key] = np.array([float(r[key]) if r[key] != "" else np.nan for r in rows])
        except ValueError:
            out[key] = np.array([r[key] for r in rows])
    return out


def summary(data: Path) -> list[dict[str, str]]:
    with (data / "summary.csv").open() as f:
        return list(csv.DictReader(f))


def metric_line(row: dict[str, str]) -> str:
    def g(k: str, fmt: str) -> str:
        return "-" if row[k] == "" else format(float(row[k]), fmt)

    n = int(row["bounces"])
    # A fault's peak (millions of newtons) in two digits, so the caption fits its panel.
    peak = g("peak_force", ".1f" if float(row["peak_force"]) < 1e4 else ".2e")
    # Two lines, so that at the caption's size each fits above its panel.
    return (
        f"{row['verdict']}, {n} {'bounce' if n == 1 else 'bounces'}, peak {peak} N\n"
        f"osc {g('oscillation_hz', '.1f')} Hz, zeta {g('damping_ratio', '.2f')}"
    )


def transition_figure(
    data: Path,
    figs: Path,
    case: str,
    feedback: str,
    name: str,
    title: str,
    window: float = T_WINDOW,
) -> None:
    """Desired force, actual (sensed) force and force error vs time, one column per surface."""
    rows = {(r["case"], r["surface"], r["feedback"]): r for r in summary(data)}
    fig, axes = plt.subplots(2, 3, figsize=(12.6, 5.8), sharex=True, squeeze=False)
    for j, s in enumerate(SURFACES):
        tr = read_csv(data / f"trace_{case}_{s}_{feedback}.csv")
        m = tr["t"] <= window
        t = tr["t"][m]
        ax = axes[0][j]
        ax.plot(t, tr["f_d"][m], "k--", lw=1.0, label="desired $f_d$")
        ax.plot(t, tr["f_f"][m], "C0", lw=1.0, label="actual $f_f$ (sensed)")
        r = rows.get((case, s, feedback))
        # Legible where a document shows the figure, about 900 px wide (0.65 of its size).
        ax.set_title(TITLES[s] + ("\n" + metric_line(r) if r is not None else ""), fontsize=10)
        ax.set_ylabel("force [N]")
        top = max(3.5, float(np.nanmax(tr["f_f"][m])) * 1.05)
        ax.set_ylim(min(-0.5, float(np.nanmin(tr["f_f"][m])) * 1.05), min(top, 40.0))
        if top > 40.0:  # a fault's force runs off any useful scale: say the axis is cut
            ax.text(
                0.5,
                0.97,
                "axis cut at 40 N",
                transform=ax.transAxes,
                ha="center",
                va="top",
                fontsize=8.5,
                color="0.3",
                bbox={"facecolor": "white", "edgecolor": "0.6", "pad": 2.0},
            )
        post = tr["mode"][m] == 2
        if post.any():
            ax.axvline(t[np.argmax(post)], color="C2", lw=0.8, ls=":", label="post-contact")
        if j == 0:
            ax.legend(fontsize=8.5, loc="best")
        ax = axes[1][j]
        ax.plot(t, tr["error"][m], "C3", lw=1.0)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel("force error $f_d - f_f$ [N]")
        ax.set_xlabel("time [s]")
        lim = max(3.5, min(40.0, float(np.nanmax(np.abs(tr["error"][m]))) * 1.05))
        ax.set_ylim(-lim, lim)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    fig.savefig(figs / f"{name}.png", dpi=110)
    plt.close(fig)


def bandwidths(data: Path) -> dict[str, float]:
    out = {}
    for r in csv.DictReader((data / "bandwidths.csv").open()):
        out[r["loop"]] = float(r["bandwidth_hz"]) if r["bandwidth_hz"] else float("nan")
    return out


def bode_figure(
    data: Path, figs: Path, name: str, loops: list[tuple[str, str]], title: str
) -> None:
    bw = bandwidths(data)
    fig, (am, ap) = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True)
    for i, (loop, label) in enumerate(loops):
        b = read_csv(data / f"bode_{loop}.csv")
        c = f"C{i}"
        am.semilogx(b["f_hz"], b["mag_db"], c, label=f"{label}: 3 dB at {bw[loop]:.1f} Hz")
        ap.semilogx(b["f_hz"], b["phase_deg"], c)
        if np.isfinite(bw[loop]):
            dc = b["mag_db"][0]
            am.plot([bw[loop]], [dc - 3.0103], "o", color=c, ms=5)
            am.axvline(bw[loop], color=c, lw=0.6, ls=":")
            ap.axvline(bw[loop], color=c, lw=0.6, ls=":")
    am.set_ylabel("magnitude [dB]")
    # Room above the highest resonance peak drawn, so no curve is clipped at the top.
    peak = max(float(np.nanmax(read_csv(data / f"bode_{loop}.csv")["mag_db"])) for loop, _ in loops)
    am.set_ylim(-40, max(15.0, 5.0 * np.ceil((peak + 3.0) / 5.0)))
    am.grid(True, which="both", lw=0.3)
    am.legend(fontsize=8, loc="lower left")
    ap.set_ylabel("phase [deg]")
    ap.set_xlabel("frequency [Hz]")
    ap.grid(True, which="both", lw=0.3)
    am.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(figs / f"{name}.png", dpi=110)
    plt.close(fig)


def pulse_figure(data: Path, figs: Path, feedback: str, name: str, title: str) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), sharey=True)
    for ax, s, lab in zip(
        axes, ["sponge", "steel"], ["(a) elastic (sponge)", "(b) hard (steel plate)"]
    ):
        tr = read_csv(data / f"trace_pulse_{s}_{feedback}.csv")
        m = (tr["t"] >= 0.5) & (tr["t"] <= 0.85)
        ax.plot(tr["t"][m], tr["f_d"][m], "k--", lw=1.0, label="desired $f_d$")
        ax.plot(tr["t"][m], tr["f_f"][m], "C0", lw=1.0, label="actual $f_f$")
        ax.set_title(lab, fontsize=10)
        ax.set_xlabel("time [s]")
        ax.grid(True, lw=0.3)
    axes[0].set_ylabel("force [N]")
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(figs / f"{name}.png", dpi=110)
    plt.close(fig)


VERDICTS = ["settled", "sustained_oscillation", "diverging", "fault"]
VERDICT_COLORS = ListedColormap(["#4caf50", "#ffb300", "#e53935", "#9e9e9e"])


CALIBRATED: dict[str, tuple[float, float]] = {}


def read_calibrated(data: Path) -> None:
    """(k_e, zeta) of the calibrated surfaces, from the reproduce example's surfaces.csv."""
    path = data / "surfaces.csv"
    if path.exists():
        for r in csv.DictReader(path.open()):
            CALIBRATED[r["surface"]] = (float(r["k_e"]), float(r["zeta"]))


def stability_map_figure(data: Path, figs: Path) -> None:
    path = data / "stability_map.csv"
    if not path.exists():
        return
    d = read_csv(path)
    ks = np.unique(d["k_e"])
    zs = np.unique(d["zeta"])
    # One panel per row, as wide as a document shows a figure, so the cell numbers stay legible.
    fig, axes = plt.subplots(3, 1, figsize=(9.0, 11.0), sharex=True)
    for ax, fb in zip(axes, ["integral", "velocity", "accel_velocity"]):
        grid = np.full((len(zs), len(ks)), 3.0)
        bounces = np.zeros((len(zs), len(ks)))
        unstable_lin = np.zeros((len(zs), len(ks)), dtype=bool)
        for i in range(len(d["k_e"])):
            if d["feedback"][i] != fb:
                continue
            a = int(np.searchsorted(zs, d["zeta"][i]))
            b = int(np.searchsorted(ks, d["k_e"][i]))
            v = str(d["verdict"][i])
            grid[a, b] = VERDICTS.index(v) if v in VERDICTS else 3
            bounces[a, b] = d["bounces"][i]
            unstable_lin[a, b] = d["spectral_radius"][i] >= 1.0
        ax.pcolormesh(
            np.arange(len(ks) + 1),
            np.arange(len(zs) + 1),
            grid,
            cmap=VERDICT_COLORS,
            vmin=-0.5,
            vmax=3.5,
            edgecolors="w",
            linewidth=0.5,
        )
        for a in range(len(zs)):
            for b in range(len(ks)):
                txt = f"{int(bounces[a, b])}" + ("*" if unstable_lin[a, b] else "")
                ax.text(b + 0.5, a + 0.5, txt, ha="center", va="center", fontsize=8)
        # The calibrated surfaces inside the grid (the sponge, ~160 N/m, lies below it): the
        # cell nearest each is outlined, so its number stays readable; the legend names them.
        for r in summary(data):
            if r["case"] == "paper" and r["feedback"] == fb and r["surface"] != "sponge":
                env = CALIBRATED.get(r["surface"])
                if env is None:
                    continue
                b = int(np.argmin(np.abs(np.log10(ks) - np.log10(env[0]))))
                a = int(np.argmin(np.abs(np.log10(zs) - np.log10(env[1]))))
                ax.add_patch(
                    plt.Rectangle(
                        (b + 0.04, a + 0.06),
                        0.92,
                        0.88,
                        fill=False,
                        ec="k",
                        lw=2.0,
                        ls=SURFACE_OUTLINE[r["surface"]],
                    )
                )
        ax.set_yticks(np.arange(len(zs)) + 0.5)
        ax.set_yticklabels([f"{z:.3g}" for z in zs], fontsize=8)
        ax.set_ylabel(r"damping ratio $\zeta$")
        ax.set_title(FEEDBACK_LABEL[fb], fontsize=10)
    axes[-1].set_xticks(np.arange(len(ks)) + 0.5)
    # Two significant digits (5.6e3, not 6e3), as the document's tables print the grid.
    axes[-1].set_xticklabels([f"{k:.1e}".replace("e+0", "e") for k in ks], fontsize=8)
    axes[-1].set_xlabel("environment stiffness $k_e$ [N/m]")
    handles = [plt.Rectangle((0, 0), 1, 1, color=VERDICT_COLORS(i)) for i in range(len(VERDICTS))]
    labels = list(VERDICTS)
    for surface, style in SURFACE_OUTLINE.items():
        handles.append(plt.Rectangle((0, 0), 1, 1, fill=False, ec="k", lw=2.0, ls=style))
        labels.append(f"{surface} (nearest cell)")
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8.5)
    fig.suptitle(
        "Stability map, eq. (24) filters unchanged, 1 s runs\n"
        r"cell: bounces; * = discrete linear force loop unstable; "
        r"$\zeta = B_e / (2\sqrt{k_e m})$",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(figs / "stability_map.png", dpi=110)
    plt.close(fig)


#: How the map outlines the cell nearest each calibrated surface.
SURFACE_OUTLINE = {"cardboard": "--", "steel": "-"}


def data_dir(v: str) -> Path:
    """An argparse type: a directory holding the examples' CSV data."""
    path = Path(v)
    if not (path / "summary.csv").is_file():
        raise argparse.ArgumentTypeError(
            f"{v} holds no summary.csv: run scripts/make_figures.sh, which writes the data first"
        )
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", type=data_dir, help="the CSV data of `reproduce` and `stability_map`")
    ap.add_argument("figures", type=Path, help="the directory the PNG files go to")
    args = ap.parse_args()
    data, figs = args.data, args.figures
    figs.mkdir(parents=True, exist_ok=True)
    transition_figure(
        data,
        figs,
        "paper",
        "integral",
        "fig4",
        "Fig. 4: contact transition under the integral force law only",
        window=0.6,
    )
    transition_figure(
        data,
        figs,
        "paper",
        "velocity",
        "fig5",
        "Fig. 5: contact transition with joint velocity feedback only",
    )
    transition_figure(
        data,
        figs,
        "paper",
        "accel_velocity",
        "fig7",
        "Fig. 7: contact transition with joint acceleration and velocity feedback",
        window=0.8,
    )
    bode_figure(
        data,
        figs,
        "fig6",
        [("velocity", "velocity loop $G_vP_v/(1+G_vP_v)$")],
        "Fig. 6: closed-loop velocity feedback control (free link, discrete, 1 kHz)",
    )
    bode_figure(
        data,
        figs,
        "fig8",
        [
            ("acceleration", "acceleration loop $G_aP_a/(1+G_aP_a)$"),
            ("velocity", "velocity loop (Fig. 6)"),
            ("acceleration_acc200", "acceleration loop, 200 Hz accelerometer"),
        ],
        "Fig. 8: closed-loop acceleration feedback control (free link, discrete, 1 kHz)",
    )
    pulse_figure(
        data, figs, "velocity", "fig9", "Fig. 9: 50 ms pulse on $f_d$, velocity feedback only"
    )
    pulse_figure(
        data,
        figs,
        "accel_velocity",
        "fig10",
        "Fig. 10: 50 ms pulse on $f_d$, acceleration + velocity feedback",
    )
    transition_figure(
        data,
        figs,
        "acc200",
        "accel_velocity",
        "variant_acc200",
        "Acceleration + velocity feedback with the accelerometer's corner at 200 Hz",
    )
    transition_figure(
        data,
        figs,
        "cascade",
        "accel_velocity",
        "variant_cascade",
        "Acceleration + velocity feedback in the cascade of eq. (9), eq. (24) filters",
    )
    transition_figure(
        data,
        figs,
        "analytic",
        "accel_velocity",
        "variant_analytic",
        "Acceleration + velocity feedback, eq. (15) laws (Laws::paper_analytic, parallel)",
    )
    read_calibrated(data)
    stability_map_figure(data, figs)
    print(f"figures written to {figs}")


if __name__ == "__main__":
    main()
