"""The bound's report: every class over the stability map, the phase scans and the laws' map
results, rendered as the generated block of docs/robust-law.md ("What no controller can do")
and as its figure, and the command line of ``python -m contact_rs.bound``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import Scenario, _docblocks, sweep
from .classes import Approach, Spec, Tier, approach, s0_of, tier, tiers
from .model import Contact, MapPoint, Rig, at_point, contacts, map_points
from .programs import (
    Problem,
    horizon_cells_causal,
    horizon_cells_continuous,
    horizon_cells_sampled,
    horizon_constant,
)
from .progress import bar

USAGE = """The controller-independent bound of the stability map (docs/robust-law.md, "What no
controller can do"): at each map point, linear programs decide whether any command of a class
(any signal, a 1 kHz hold, a causal 1 kHz law) within the actuator's limit keeps the tip on
the surface after the impact.

    python -m contact_rs.bound            # print the tables
    python -m contact_rs.bound --write    # the generated block into docs/robust-law.md
    python -m contact_rs.bound --check    # fail if that block is stale (the test command)
    python -m contact_rs.bound figures    # docs/figures/design_oracle.png
"""
MARK = "oracle"
TARGET = 0.9
PHASES = 10  # s0 scanned over [0, 1) sample periods
A1 = "(a) any command, limit x1"
B1 = "(b) 1 kHz, the runs' phase"
BC = "(b') causal at 1 kHz, the runs' phase"
CAUSAL_TARGET = 0.95  # the share of the causal class's points a law is asked to reach
FIGURE = Path("docs") / "figures" / "design_oracle.png"
DOC = Path("docs") / "robust-law.md"

#: The laws of the report, by name (the environment is replaced per map point).
ETA = ("eq. (24)", "eq. (15)", "robust")


def configurations() -> dict[str, Scenario]:
    """The three laws compared, on steel (the environment is replaced per point)."""
    eq24 = Scenario.paper("steel", "accel_velocity")
    eq15 = Scenario.paper_analytic("steel", "accel_velocity")
    return {"eq. (24)": eq24, "eq. (15)": eq15, "robust": Scenario.robust("steel")}


@dataclass
class Bound:
    """Everything the report shows: the classes over the map, the phase scans and the laws'
    map results."""

    points: list[MapPoint]
    t_impact: float
    first_contact: float
    tiers: dict[str, Tier]
    constant: int  # points where a constant command is a witness
    phases: dict[float, list[tuple[float, Tier]]]  # dt -> [(s0, the class at that phase)]
    laws: dict[str, np.ndarray]  # settled without a bounce, per point
    no_bounce: dict[str, np.ndarray]  # no bounce seen, any verdict
    approach: Approach  # the map runs' approach: the causal class's held command
    truth: dict[str, np.ndarray] | None = None  # settled, no contact lost (the plant's truth)
    truth_clean: dict[str, np.ndarray] | None = None  # no contact lost, any verdict
    causal_phases: list[tuple[float, Tier]] | None = None  # (b') over the 1 kHz phases


@dataclass
class Scores:
    """The laws' map results, per law and point: settled without a bounce the samples see
    (``ok``), no bounce seen whatever the verdict (``clean``), and the same on the plant's own
    contact state between samples (``truth_ok``, ``truth_clean``; None when the sweep's rows
    have no ``truth_bounces``)."""

    ok: dict[str, np.ndarray]
    clean: dict[str, np.ndarray]
    truth_ok: dict[str, np.ndarray] | None
    truth_clean: dict[str, np.ndarray] | None


def law_scores(points: list[MapPoint], progress: bool | None = False) -> Scores:
    """Each law's map result at every point, as the design's map runs them: one
    ``contact_rs.sweep`` per stiffness over its damping values (see :class:`Scores`)."""
    ok, clean = {}, {}
    t_ok: dict[str, np.ndarray] = {}
    t_clean: dict[str, np.ndarray] = {}
    truth = True
    ks = sorted({p.k_e for p in points})
    laws = configurations()
    for name, s in bar(laws.items(), len(laws), "the laws' maps", progress):
        a = np.zeros(len(points), bool)
        c = np.zeros(len(points), bool)
        ta = np.zeros(len(points), bool)
        tc = np.zeros(len(points), bool)
        for k in ks:
            idx = [j for j, p in enumerate(points) if p.k_e == k]
            col = sweep(at_point(s, points[idx[0]]), {"b_e": [points[j].b_e for j in idx]}).columns
            tb = col.get("truth_bounces")
            truth = truth and tb is not None
            for n, j in enumerate(idx):
                settled = col["verdict"][n] == "settled"
                a[j] = settled and col["bounces"][n] == 0
                c[j] = col["bounces"][n] == 0
                if tb is not None:
                    ta[j] = settled and tb[n] == 0
                    tc[j] = tb[n] == 0
        ok[name], clean[name] = a, c
        t_ok[name], t_clean[name] = ta, tc
    return Scores(ok, clean, t_ok if truth else None, t_clean if truth else None)


def compute(progress: bool | None = None) -> Bound:
    """Every class over the map of ``Scenario.robust("steel")``, the phase scans and the laws'
    map results. ``progress``: bars on stderr (default: when stderr is a terminal)."""
    base = Scenario.robust("steel")
    points = map_points(base)
    app = approach(base)
    t_imp, first = app.t_impact, app.first_contact
    cs = {lim: contacts(points, Rig.of(base, lim)) for lim in (1.0, 2.0, 4.0)}
    # Where a constant command keeps the tip on the surface, every class can.
    const = tiers(
        [Spec("a constant command", horizon_constant, cs[1.0])], proofs=False, progress=progress
    )[0]
    a1 = tier(A1, horizon_cells_continuous, cs[1.0], (const,), progress=progress)
    a2 = tier(
        "(a) any command, limit x2", horizon_cells_continuous, cs[2.0], (a1,), progress=progress
    )
    a4 = tier(
        "(a) any command, limit x4", horizon_cells_continuous, cs[4.0], (a2,), progress=progress
    )

    def sampled(dt: float, s0: float) -> Callable[[Contact], Problem]:
        return lambda c: horizon_cells_sampled(c, dt, s0)

    def causal(dt: float, s0: float, f: float) -> Callable[[Contact], Problem]:
        return lambda c: horizon_cells_causal(c, dt, s0, f)

    s0 = {dt: s0_of(t_imp, dt) for dt in (1e-3, 5e-4, 2.5e-4)}
    # The runs' sample grids nest (1 kHz within 2 kHz within 4 kHz, the same impact), so a
    # witness at a slower rate is one at the faster.
    b1 = tier(B1, sampled(1e-3, s0[1e-3]), cs[1.0], (const,), (a1,), progress=progress)
    c2 = tier(
        "(c) 2 kHz, the runs' phase",
        sampled(5e-4, s0[5e-4]),
        cs[1.0],
        (b1,),
        (a1,),
        progress=progress,
    )
    c4 = tier(
        "(c) 4 kHz, the runs' phase",
        sampled(2.5e-4, s0[2.5e-4]),
        cs[1.0],
        (c2,),
        (a1,),
        progress=progress,
    )
    b1x2 = tier(
        "(c) 1 kHz, limit x2, the runs' phase",
        sampled(1e-3, s0[1e-3]),
        cs[2.0],
        (b1,),
        (a2,),
        progress=progress,
    )
    b1x4 = tier(
        "(c) 1 kHz, limit x4, the runs' phase",
        sampled(1e-3, s0[1e-3]),
        cs[4.0],
        (b1x2,),
        (a4,),
        progress=progress,
    )
    # The causal class: (b) with the approach's command held to the first sample in contact.
    r1 = Rig.of(base)
    held = min(max(app.force, r1.f_lo), r1.f_hi)
    bc = tier(
        BC,
        causal(1e-3, s0[1e-3], held),
        cs[1.0],
        (),
        (b1,),
        progress=progress,
    )
    found = {t.name: t for t in (a1, b1, bc, c2, c4, a2, a4, b1x2, b1x4)}
    # The phase scans. A slower grid nests in a faster one whose phase is its own modulo the
    # faster period, so the faster scan inherits those witnesses.
    scans: dict[float, list[tuple[float, Tier]]] = {}
    slower: list[tuple[float, Tier]] = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        phases = [j * dt / PHASES for j in range(PHASES)]
        specs = []
        for x in phases:
            inherit = tuple(t for y, t in slower if abs((y - x + dt / 2) % dt - dt / 2) < 1e-12)
            specs.append(Spec(f"s0 = {x}", sampled(dt, x), cs[1.0], (const, *inherit), (a1,)))
        scans[dt] = list(zip(phases, tiers(specs, progress=progress)))
        slower = scans[dt]
    # The causal class over the 1 kHz phases, inside (b) at the same phase.
    causal_specs = [
        Spec(
            f"causal, s0 = {x}",
            causal(1e-3, x, held),
            cs[1.0],
            (),
            (t,),
        )
        for x, t in scans[1e-3]
    ]
    causal_scan = [(x, t) for (x, _), t in zip(scans[1e-3], tiers(causal_specs, progress=progress))]
    sc = law_scores(points, progress)
    return Bound(
        points,
        t_imp,
        first,
        found,
        int(const.feasible.sum()),
        scans,
        sc.ok,
        sc.clean,
        app,
        sc.truth_ok,
        sc.truth_clean,
        causal_scan,
    )


# ---------------------------------------------------------------------------------------------
# The report.


def table(header: list[str], rows: list[list[str]]) -> str:
    """A markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(out + ["| " + " | ".join(r) + " |" for r in rows])


def grid_text(b: Bound) -> str:
    """One cell per map point: the most demanding class in which a bounce-free contact is
    possible, and the robust law's map result there."""
    ks = sorted({p.k_e for p in b.points})
    zs = sorted({p.zeta for p in b.points})
    a = b.tiers[A1]
    t1 = b.tiers[B1]
    tc = b.tiers[BC]
    lines = ["   zeta " + " ".join(f"{k:7.1e}" for k in ks)]
    for z in zs:
        row = []
        for k in ks:
            j = next(n for n, p in enumerate(b.points) if p.k_e == k and p.zeta == z)
            va, vb = a.verdicts[j].feasible, t1.verdicts[j].feasible
            if tc.verdicts[j].feasible:
                mark = "c"
            elif vb:
                mark = "b" if tc.verdicts[j].feasible is False else "b?"
            elif va:
                mark = "a" if vb is False else "a?"
            else:
                mark = "-" if va is False else "?"
            mark += ":" + ("S" if b.laws["robust"][j] else "x")
            row.append(mark.rjust(7))
        lines.append(f"  {z:.3f} " + " ".join(row))
    return "\n".join(lines)


def phase_row(label: str, s0: float, scan: list[tuple[float, Tier]]) -> list[str]:
    """One row of the phase table: a class over the phases of its sample period."""
    counts = [(int(t.feasible.sum()), x) for x, t in scan]
    best, worst = max(counts), min(counts)
    every = np.logical_and.reduce([t.feasible for _, t in scan])
    some = np.logical_or.reduce([t.feasible for _, t in scan])
    return [
        label,
        f"{s0 * 1e3:.3f} ms",
        f"{best[0]} (s0 = {best[1] * 1e3:.3f} ms)",
        f"{worst[0]} (s0 = {worst[1] * 1e3:.3f} ms)",
        f"{int(some.sum())} / {int(every.sum())}",
        f"{sum(t.count(None) for _, t in scan)}",
    ]


def causal_text(b: Bound) -> str:
    """The causal class: its held command, how many points it allows beside (a) and (b), and
    the laws' share of them."""
    n = len(b.points)
    a, t1, tc = b.tiers[A1], b.tiers[B1], b.tiers[BC]
    app = b.approach
    fc, f1, fa = int(tc.feasible.sum()), int(t1.feasible.sum()), int(a.feasible.sum())
    need = math.ceil(CAUSAL_TARGET * fc)
    shares = ", ".join(
        f"{law} at {int((b.laws[law] & tc.feasible).sum())} ({100 * (b.laws[law] & tc.feasible).sum() / max(fc, 1):.0f} %)"
        for law in ETA
    )
    lost = t1.feasible & tc.infeasible
    return (
        f"\n\nThe causal class (b'): the command at a sample depends only on the measurements up to it. "
        f"contact_rs reads the sensors at t_k and holds the command computed from them over [t_k, t_k + dt), "
        f"and before the first sample in contact every surface gives the same measurements, so the command "
        f"held over the impact, from t = {app.t_impact * 1e3:.3f} to {app.first_contact * 1e3:.3f} ms, is the "
        f"approach's: {app.command:.3g} units ({app.force:+.3g} N at the tip), the map runs' command at their "
        f"last sample out of contact. From the first sample in contact on the class lets the command depend on "
        f"the surface itself, so it bounds every causal law from above, whatever range of surfaces the law "
        f"was designed for. It allows {fc} points ({100 * fc / n:.0f} %), against {f1} for (b) and {fa} for "
        f"(a); it is certified impossible at {int(lost.sum())} points where (b) is possible (a command "
        f"braking over the impact, before any sample could see it), undecided at {tc.count(None)}. "
        f"{CAUSAL_TARGET * 100:.0f} % of it is {need} points; settled without a bounce at its points: "
        f"{shares}."
    )


def truth_text(b: Bound, truth: dict[str, np.ndarray], clean: dict[str, np.ndarray]) -> str:
    """The laws at the possible and impossible points of (a), (b) and (b') on both counts: the
    bounces the 1 kHz samples see, and the contacts the plant itself loses between them."""
    rows = []
    for name in (A1, B1, BC):
        t = b.tiers[name]
        cells = [name]
        for law in ETA:
            s, u = b.laws[law], truth[law]
            cells.append(
                f"{int((s & t.feasible).sum())} / {int((s & t.infeasible).sum())}; "
                f"{int((u & t.feasible).sum())} / {int((u & t.infeasible).sum())}"
            )
        rows.append(cells)
    header = ["class of command"] + [
        f"{law}: settled, at possible / impossible points; samples; truth" for law in ETA
    ]
    imp = b.tiers[A1].infeasible
    seen = ", ".join(
        f"{law} {int((imp & b.no_bounce[law]).sum())} / {int((imp & clean[law]).sum())}"
        for law in ETA
    )
    return (
        "\n\nThe laws' map scored on both counts: a bounce the 1 kHz samples see (`samples`: settled "
        "and no sample out of contact), and a contact the plant itself loses, between samples included "
        "(`truth`: settled and the tip never off the surface):\n\n"
        + table(header, rows)
        + "\n\nAt the points where no command avoids a bounce, the runs without a bounce on the samples "
        f"/ on the truth: {seen}."
    )


def render(b: Bound) -> str:
    """The generated block of docs/robust-law.md: the classes' table with the laws' map
    results, the phase scans, the closed form, the target and the map by class."""
    n = len(b.points)
    rows = []
    for name, t in b.tiers.items():
        f = t.feasible
        cells = [name, f"{int(f.sum())} ({100 * f.sum() / n:.0f} %)"]
        for law in ETA:
            s = b.laws[law]
            cells.append(f"{int((s & f).sum())} / {int((s & t.infeasible).sum())}")
        cells.append(f"{t.count(None)}")
        rows.append(cells)
    header = ["class of command", "bounce-free contact possible: the most any law can score"]
    header += [f"{law}: settled without a bounce, at possible / impossible points" for law in ETA]
    header += ["undecided"]
    text = table(header, rows)
    ph = [
        phase_row(f"{1e-3 / dt:g} kHz", s0_of(b.t_impact, dt), scan)
        for dt, scan in b.phases.items()
    ]
    if b.causal_phases is not None:
        ph.append(phase_row("1 kHz, causal (b')", s0_of(b.t_impact, 1e-3), b.causal_phases))
    text += (
        f"\n\nA constant command keeps the tip on the surface at {b.constant} points (so does every "
        f"class there). The map runs touch the surface at t = {b.t_impact * 1e3:.3f} ms, their first sample in "
        f"contact is at {b.first_contact * 1e3:.3f} ms. The phase s0 (impact to the next sample) in "
        f"{PHASES} steps over each sample period, limit x1:\n\n"
    )
    text += table(
        [
            "sampling",
            "s0 of the runs",
            "best phase: possible at",
            "worst phase",
            "possible at some / every phase",
            "undecided, all phases",
        ],
        ph,
    )
    text += causal_text(b)
    if b.truth is not None and b.truth_clean is not None:
        text += truth_text(b, b.truth, b.truth_clean)
    a = b.tiers[A1]
    imp = a.infeasible
    robust_missed = imp & b.no_bounce["robust"]
    half = [
        math.pi / Contact(p.k_e, p.b_e, Rig.of(Scenario.robust("steel"))).wd
        for p, m in zip(b.points, robust_missed)
        if m
    ]
    rig = Rig.of(Scenario.robust("steel"))
    k_star = 8 * rig.f_hi**2 / (rig.m * rig.v0**2)
    text += (
        f"\n\nThe actuator's range at the tip is {rig.f_lo:+.2f} to {rig.f_hi:+.2f} N, the tip mass "
        f"{rig.m * 1e3:.1f} g, the impact {rig.v0} m/s. On an undamped surface some command keeps the tip "
        f"on it only when v0 <= 2 sqrt(2) F / sqrt(k_e m), that is up to k_e = 8 F^2 / (m v0^2) = "
        f"{k_star:.2e} N/m; the surface's damping moves that edge up (the grid below)."
    )
    clear = [name for name, t in b.tiers.items() if t.feasible.sum() >= TARGET * n]
    most = int(a.feasible.sum() + (~a.feasible & ~a.infeasible).sum())
    text += (
        f"\n\nThe target is {TARGET * n:.0f} of {n} points ({TARGET * 100:.0f} %). With its undecided points "
        f'counted as possible, the class "{A1}" allows at most {most} ({100 * most / n:.0f} %). The classes that '
        f"reach the target: {', '.join(clear) if clear else 'none'}."
    )
    text += (
        f" No command within the "
        f"actuator's limit avoids a bounce at {int(imp.sum())} points; the robust law's map nonetheless "
        f"records no bounce at {int(robust_missed.sum())} of them "
        f"({int((imp & b.laws['robust']).sum())} settled), eq. (24)'s at {int((imp & b.no_bounce['eq. (24)']).sum())}, "
        f"eq. (15)'s at {int((imp & b.no_bounce['eq. (15)']).sum())}."
    )
    if half:
        text += (
            f" There the contact's half period is {min(half) * 1e3:.2f}-{max(half) * 1e3:.2f} ms: "
            "the tip leaves and returns between two 1 kHz samples."
        )
    text += (
        "\n\nThe map by class (`c`: bounce-free contact possible for a causal 1 kHz law; `b`: only "
        "for a 1 kHz command that may differ from the approach's before the first sample in contact; `a`: "
        "only for a command that may change at any instant; `-`: for no command within the limit; "
        "`?`: undecided), and the robust law's map result (`S`: settled without a bounce, `x`: not):"
        "\n\n```\n" + grid_text(b) + "\n```"
    )
    return text


def markers(text: str) -> str | None:
    """The body of the bound's generated block in ``text`` (None without it), without its final
    line end (``contact_rs._docblocks``, the repository's one block grammar)."""
    found = {b.name: b for b in _docblocks.parse(text, DOC)}
    return found[MARK].body.removesuffix("\n") if MARK in found else None


def write(text: str, body: str) -> str:
    """``text`` with the bound's generated block replaced by ``body`` (a ``ValueError`` naming
    the block when ``text`` has none)."""
    return _docblocks.render(text, MARK, body, DOC)


def figures(b: Bound, path: Path) -> None:
    """The map in four of the classes, with the robust law's map result, as a PNG at
    ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Rectangle

    ks = sorted({p.k_e for p in b.points})
    zs = sorted({p.zeta for p in b.points})
    names = [
        A1,
        B1,
        BC,
        "(c) 1 kHz, limit x4, the runs' phase",
    ]
    cmap = ListedColormap(["#d7191c", "#bbbbbb", "#2c7bb6"])
    # Two by two, so that at the width a document shows it the labels and the S marks stay legible.
    fig, grid = plt.subplots(2, 2, figsize=(11, 8), sharex=True, sharey=True)
    axes = list(grid.ravel())
    for ax, name in zip(axes, names):
        t = b.tiers[name]
        img = np.zeros((len(zs), len(ks)))
        for j, p in enumerate(b.points):
            v = t.verdicts[j].feasible
            img[zs.index(p.zeta), ks.index(p.k_e)] = 2 if v else 0 if v is False else 1
            if b.laws["robust"][j]:
                ax.text(
                    ks.index(p.k_e), zs.index(p.zeta), "S", ha="center", va="center", fontsize=8
                )
        ax.imshow(img, origin="lower", cmap=cmap, vmin=-0.5, vmax=2.5, aspect="auto")
        ax.set_xticks(range(0, len(ks), 4), [f"{ks[i]:.0e}" for i in range(0, len(ks), 4)])
        ax.set_yticks(range(0, len(zs), 2), [f"{zs[i]:.3f}" for i in range(0, len(zs), 2)])
        ax.set_title(f"{name}: {int(t.feasible.sum())}/{len(b.points)}", fontsize=10)
    for ax in grid[1]:
        ax.set_xlabel("k_e, N/m")
    for ax in grid[:, 0]:
        ax.set_ylabel("zeta")
    handles = [Rectangle((0, 0), 1, 1, color=cmap(i)) for i in (2, 0, 1)]
    fig.legend(
        handles,
        ["bounce-free contact possible", "impossible (certified)", "undecided"],
        loc="lower center",
        ncol=3,
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def repository() -> Path:
    """The clone's root: the working directory when it holds docs/robust-law.md, else the clone
    this package is installed from in development mode."""
    here = Path.cwd()
    if (here / DOC).is_file():
        return here
    up = Path(__file__).resolve().parents[3]
    return up if (up / DOC).is_file() else here


def main(argv: list[str] | None = None) -> None:
    """``python -m contact_rs.bound [--write | --check | figures]``."""
    ap = argparse.ArgumentParser(
        prog="python -m contact_rs.bound",
        description=USAGE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("cmd", nargs="?", choices=["figures"], help="the figure instead of the tables")
    ap.add_argument(
        "--write", action="store_true", help="the generated block into docs/robust-law.md"
    )
    ap.add_argument(
        "--check", action="store_true", help="fail if docs/robust-law.md's block is stale"
    )
    ap.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bars on stderr (default: when stderr is a terminal; needs tqdm)",
    )
    args = ap.parse_args(argv)
    if args.write and args.check:
        ap.error("--check: give one of --write and --check")
    if args.cmd == "figures" and (args.write or args.check):
        ap.error("figures: --write and --check apply to the tables")
    root = repository()
    doc = root / DOC
    if (args.write or args.check) and not doc.is_file():
        ap.error(f"--write/--check: no {DOC} here (run from the clone's root)")
    t0 = time.monotonic()
    b = compute(args.progress)
    if args.cmd == "figures":
        figures(b, root / FIGURE)
        print(FIGURE)
        return
    body = render(b)
    if args.check:
        stale = _docblocks.check(doc, MARK, body)
        if stale:
            print(f"--- docs/robust-law.md [{MARK}] is stale; regenerated:\n{body}\n")
            sys.exit(stale)
        print(f"docs/robust-law.md: the bound is current ({time.monotonic() - t0:.0f} s)")
    elif args.write:
        doc.write_text(write(doc.read_text(), body))
        print("docs/robust-law.md: the bound written")
    else:
        print(body)
