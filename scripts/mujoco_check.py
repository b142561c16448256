"""The cross-check on MuJoCo (docs/mujoco.md): every result run on both plants side by side, the
built-in plant (contact_rs.simulate) and MuJoCo (contact_rs.mujoco.simulate), and the paper's
claims of docs/reproduction.md judged on MuJoCo too.

    python scripts/mujoco_check.py --write   # the tables into docs/mujoco.md and
                                             # docs/reproduction.md, the figure into docs/figures
    python scripts/mujoco_check.py --check   # fail if a table is stale

What runs: MuJoCo's free impacts against the closed form, the nine paper runs, the pulse runs,
the accelerometer and topology variants, the robust law on the three surfaces, and a stiffness x
damping map (9 x 5 points, 1e3-1e7 N/m, damping ratio 0.01-0.5, acceleration + velocity
feedback). The agreement rules and every disagreement's measurement are in the tables.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import contact_rs as cr
import mujoco
import numpy as np
from contact_rs import _docblocks
from contact_rs import mujoco as crm
from contact_rs.cli import at_least

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "mujoco.md"
REPRODUCTION = ROOT / "docs" / "reproduction.md"
FIGURE = ROOT / "docs" / "figures" / "mujoco_contact_force.png"

SURFACES = ("sponge", "cardboard", "steel")
FEEDBACKS = ("integral", "velocity", "accel_velocity")
# The map: the stability map's axes (examples/stability_map.rs), 9 x 5 of its points.
MAP_K = [1e3 * 1e4 ** (i / 8) for i in range(9)]
MAP_ZETA = [0.01 * 50 ** (i / 4) for i in range(5)]
# Peak force on the paper's surfaces must agree within this fraction.
PEAK_TOLERANCE = 0.05


def tip_mass(s: cr.Scenario) -> float:
    return float(s.inertia / s.link_length**2)


def substeps_for(s: cr.Scenario, k_e: float) -> int:
    """The stability map's sub-steps (contact_rs::stability_map::substeps_for): 20, doubled
    until w_n h <= 0.1."""
    wn, n = math.sqrt(k_e / tip_mass(s)), 20
    while wn * s.dt / n > 0.1:
        n *= 2
    return n


@dataclass
class Pair:
    """One scenario on both plants."""

    label: str
    scenario: cr.Scenario
    own: cr.Run
    mj: cr.Run

    @staticmethod
    def run(label: str, s: cr.Scenario) -> Pair:
        return Pair(label, s, cr.simulate(s), crm.simulate(s))


def _pair(job: tuple[str, cr.Scenario]) -> Pair:
    return Pair.run(*job)


POOL: Executor | None = None


def run_all(jobs: list[tuple[str, cr.Scenario]]) -> list[Pair]:
    """Each (label, scenario) on both plants, on the process pool when there is one (the runs
    are deterministic: the result is the same)."""
    if POOL is None:
        return [_pair(j) for j in jobs]
    return list(POOL.map(_pair, jobs))


def post_after(run: cr.Run) -> float | None:
    """Time from first contact to the switch to post-contact mode, s."""
    first = run.metrics["first_contact"]
    posts = [e["t"] for e in run.events if e["to"] == "post_contact"]
    return None if first is None or not posts else posts[0] - first


def num(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def cells(run: cr.Run) -> list[str]:
    m = run.metrics
    return [
        m["verdict"],
        str(m["bounces"]),
        f"{m['peak_force']:.3f}",
        num(m["settling_time"], ".3f"),
        num(post_after(run), ".3f"),
    ]


def side_by_side(pairs: list[Pair], first: str) -> str:
    head = ["verdict", "bounces", "peak N", "settles s", "post s"]
    cols = [first, *[f"{h} (own)" for h in head], *[f"{h} (MuJoCo)" for h in head], "peak diff"]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for p in pairs:
        diff = p.mj.metrics["peak_force"] / p.own.metrics["peak_force"] - 1.0
        out.append(
            "| " + " | ".join([p.label, *cells(p.own), *cells(p.mj), f"{100 * diff:+.1f} %"]) + " |"
        )
    return "\n".join(out)


def agree(p: Pair) -> bool:
    """The map's rule: the same verdict, and both bounce-free or both bouncing."""
    a, b = p.own.metrics, p.mj.metrics
    return a["verdict"] == b["verdict"] and (a["bounces"] == 0) == (b["bounces"] == 0)


# --- the paper's claims (the rules of src/claims.rs) -----------------------------------------


def claim_holds(
    surface: str, feedback: str, m: dict[str, Any], velocity_only: dict[str, Any]
) -> bool:
    """src/claims.rs `agrees`, on a run's metrics (checked against the Rust rule's words in the
    key table of docs/reproduction.md on the built-in plant's runs, see `claims_block`)."""
    hz = m["oscillation_hz"]

    def near(f: float) -> bool:
        return hz is not None and abs(hz / f - 1.0) <= 0.1

    settled = m["verdict"] == "settled"
    rule = {
        ("sponge", "integral"): not settled and near(14.9),
        ("cardboard", "integral"): settled and near(73.0),
        ("steel", "integral"): settled and near(100.0),
        ("sponge", "velocity"): settled,
        ("cardboard", "velocity"): m["bounces"] > 0,
        ("steel", "velocity"): m["bounces"] > 0,
        ("steel", "accel_velocity"): settled and 2 * m["bounces"] <= velocity_only["bounces"],
        ("sponge", "accel_velocity"): settled and m["bounces"] == 0,
        ("cardboard", "accel_velocity"): settled and m["bounces"] == 0,
    }
    return rule[(surface, feedback)]


def pulse_fraction(run: cr.Run) -> float:
    """Peak |f_f - f_d| while the f_d pulse is on and 100 ms after, over the pulse's height
    (src/reproduction.rs `pulse_deviation`)."""
    s = run.scenario
    assert s is not None
    start, end = s.pulse_start, s.pulse_start + s.pulse_duration
    on = (run.t >= start) & (run.t < end + 0.1)
    return float(np.max(np.abs(run.force[on] - s.f_d)) / s.pulse_amplitude)


def word(ok: bool) -> str:
    return "agree" if ok else "disagree"


def key_rows() -> dict[str, tuple[str, str]]:
    """The key table of docs/reproduction.md: {Fig.: (claim, the built-in plant's verdict)}."""
    rows = {}
    for line in _docblocks.body(REPRODUCTION, "key").splitlines()[2:]:
        fig, claim, _, verdict = [c.strip() for c in line.strip("|").split("|")]
        rows[fig] = (claim, verdict.strip("*"))
    return rows


def describe(run: cr.Run) -> str:
    m = run.metrics
    hz = m["oscillation_hz"]
    s = m["verdict"] + ("" if hz is None else f", {hz:.1f} Hz")
    s += f", {m['bounces']} bounce{'' if m['bounces'] == 1 else 's'}, peak {m['peak_force']:.1f} N"
    if m["settling_time"] is not None:
        s += f", settles in {m['settling_time']:.2f} s"
    return s


LABELS = {
    ("sponge", "integral"): "4(a)",
    ("cardboard", "integral"): "4(b)",
    ("steel", "integral"): "4(c)",
    ("sponge", "velocity"): "5(a)",
    ("cardboard", "velocity"): "5(b)",
    ("steel", "velocity"): "5(c)",
    ("sponge", "accel_velocity"): "7(a)",
    ("cardboard", "accel_velocity"): "7(b)",
    ("steel", "accel_velocity"): "7(c)",
}


def claims_block(
    paper: dict[tuple[str, str], Pair], pulses: dict[tuple[str, str], Pair], variants: list[Pair]
) -> tuple[str, tuple[int, int, int]]:
    """The MuJoCo column of the key table, and (claims holding on MuJoCo, claims judged alike
    on both plants, claims judged)."""
    rows = key_rows()
    out = [
        "| Fig. | paper's claim | built-in plant | on MuJoCo | holds on MuJoCo too |",
        "|---|---|---|---|---|",
    ]
    held = alike = judged = 0

    def row(fig: str, on_mujoco: str, ok: bool | None, own_ok: bool | None) -> None:
        nonlocal held, alike, judged
        claim, verdict = rows[fig]
        if own_ok is not None and word(own_ok) != verdict:
            raise SystemExit(
                f"the rule of {fig} here gives {word(own_ok)} on the built-in plant, "
                f"src/claims.rs gives {verdict}: the two rules differ"
            )
        if ok is None:
            out.append(f"| {fig} | {claim} | {verdict} | {on_mujoco} | - |")
            return
        judged += 1
        held += ok
        alike += ok == own_ok
        out.append(f"| {fig} | {claim} | {verdict} | {on_mujoco} | **{'yes' if ok else 'no'}** |")

    for (s, f), label in LABELS.items():
        p = paper[(s, f)]
        vo = paper[(s, "velocity")]
        row(
            label,
            describe(p.mj),
            claim_holds(s, f, p.mj.metrics, vo.mj.metrics),
            claim_holds(s, f, p.own.metrics, vo.own.metrics),
        )
    for fig in ("6", "8"):
        row(fig, "a linear analysis of the controller and the link: no plant is run", None, None)
    posts = [post_after(paper[(s, "accel_velocity")].mj) for s in SURFACES]
    own_posts = [post_after(paper[(s, "accel_velocity")].own) for s in SURFACES]
    row(
        "7, IV-D",
        ", ".join(
            f"{num(None if p is None else 1e3 * p, '.0f')} ms ({s})"
            for p, s in zip(posts, SURFACES)
        ),
        all(p is not None and p <= 0.15 for p in posts),
        all(p is not None and p <= 0.15 for p in own_posts),
    )
    frac = {k: (pulse_fraction(p.own), pulse_fraction(p.mj)) for k, p in pulses.items()}
    cell = ", ".join(
        f"{frac[(s, 'velocity')][1] * p.scenario.pulse_amplitude:.2f} N "
        f"({100 * frac[(s, 'velocity')][1]:.0f} %, {s})"
        for s, p in ((s, pulses[(s, "velocity")]) for s in ("sponge", "steel"))
    )
    row(
        "9",
        cell,
        all(frac[(s, "velocity")][1] > 0.25 for s in ("sponge", "steel")),
        all(frac[(s, "velocity")][0] > 0.25 for s in ("sponge", "steel")),
    )
    height = pulses[("steel", "accel_velocity")].scenario.pulse_amplitude
    cell = ", ".join(
        f"{frac[(s, 'accel_velocity')][1] * height:.2f} N "
        f"({100 * frac[(s, 'accel_velocity')][1]:.0f} %, {s})"
        for s in ("sponge", "steel")
    )
    row(
        "10",
        cell,
        all(
            frac[(s, "accel_velocity")][1] <= 0.5 * frac[(s, "velocity")][1]
            for s in ("sponge", "steel")
        ),
        all(
            frac[(s, "accel_velocity")][0] <= 0.5 * frac[(s, "velocity")][0]
            for s in ("sponge", "steel")
        ),
    )
    unsettled = [p.label for p in variants if p.mj.metrics["verdict"] != "settled"]
    own_unsettled = [p.label for p in variants if p.own.metrics["verdict"] != "settled"]
    row(
        "(13)",
        "every variant settles" if not unsettled else "; ".join(unsettled),
        not unsettled,
        not own_unsettled,
    )
    return "\n".join(out), (held, alike, judged)


# --- the document ----------------------------------------------------------------------------


def impacts_block() -> str:
    s0 = cr.Scenario.paper("steel", "integral", gap=1e-4)
    m = tip_mass(s0)
    out = [
        "| k_e N/m | zeta | w_n h | contact ms (closed form) | contact ms (MuJoCo) | exit m/s "
        "(closed form) | exit m/s (MuJoCo) | exit error / (2 zeta w_n h v0) | peak N (closed form) "
        "| peak N (MuJoCo) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k in (1e3, 1e4, 1e5, 1e6, 1e7):
        for z in (0.01, 0.1, 0.3):
            b = 2 * z * math.sqrt(k * m)
            s = s0.replace(k_e=k, b_e=b)
            got, want = crm.free_impact(s), crm.kelvin_voigt_impact(k, b, m, s.initial_speed)
            wn_h = math.sqrt(k / m) * s.dt / s.substeps
            rel = abs(got.exit_speed - want.exit_speed) / (2 * z * wn_h * s.initial_speed)
            out.append(
                f"| {k:.0e} | {z} | {wn_h:.3f} | {1e3 * want.contact_time:.4f} | "
                f"{1e3 * got.contact_time:.4f} | {want.exit_speed:.5f} | {got.exit_speed:.5f} | "
                f"{rel:.3f} | {want.peak_force:.3f} | {got.peak_force:.3f} |"
            )
    return "\n".join(out)


def contact_block() -> str:
    s = cr.Scenario.paper("steel", "accel_velocity")
    m = crm.model(s)
    d = mujoco.MjData(m)
    d.qpos[0] = 1e-9
    mujoco.mj_forward(m, d)
    a = s.link_length**2 / s.inertia
    sc = crm.solref_scale(m)
    imp = crm.IMPEDANCE
    # The contact passes on a_0 / (A + R) = d a_0 / s_c of an unforced acceleration a_0, i.e.
    # the share d A / s_c of the push a_0 / A that causes it.
    leak = imp * a / sc
    approx = float(d.efc_R[0]) * imp / (1 - imp)
    return "\n".join(
        [
            "| quantity | value |",
            "|---|---|",
            f"| MuJoCo | {mujoco.__version__} |",
            f"| impedance d (solimp) | {imp:g} |",
            f"| inverse effective mass A = l^2 / J, 1/kg | {a:.4f} |",
            f"| MuJoCo's approximation A_approx, 1/kg | {approx:.4f} |",
            f"| solref scale s_c = d A + (1 - d) A_approx (solref per N/m), 1/kg | {sc:.4f} |",
            f"| share of the motor's push the contact passes on at once, d A / s_c | {leak:.2e} |",
        ]
    )


def map_block(points: list[Pair]) -> tuple[str, int]:
    out = [
        "| k_e N/m | zeta | substeps | verdict (own) | bounces (own) | peak N (own) | verdict "
        "(MuJoCo) | bounces (MuJoCo) | peak N (MuJoCo) | agree |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    n = 0
    for p in points:
        ok = agree(p)
        n += ok
        s = p.scenario
        out.append(
            f"| {s.k_e:.3g} | {s.b_e / (2 * math.sqrt(s.k_e * tip_mass(s))):.3g} | {s.substeps} | "
            f"{p.own.metrics['verdict']} | {p.own.metrics['bounces']} | "
            f"{p.own.metrics['peak_force']:.2f} | {p.mj.metrics['verdict']} | "
            f"{p.mj.metrics['bounces']} | {p.mj.metrics['peak_force']:.2f} | "
            f"{'yes' if ok else '**no**'} |"
        )
    return "\n".join(out), n


def tail_growth(run: cr.Run) -> float:
    """Peak |f_f - f_d| over the last 0.1 s over the peak over the 0.1 s before: the growth the
    verdict judges on its 0.2 s tail (above 1.25: diverging)."""
    s = run.scenario
    assert s is not None
    end = s.duration
    err = np.abs(run.force - s.f_d)
    late = err[(run.t >= end - 0.1)]
    early = err[(run.t >= end - 0.2) & (run.t < end - 0.1)]
    return float(np.nanmax(late) / np.nanmax(early))


LEAKY = 1e-3
# The verdict's growth threshold (contact_core::metrics::verdict::GROWTH).
GROWTH = 1.25
# A force loop this close to the stability boundary (spectral radius 1) is marginal.
MARGINAL = 0.03


def cause(p: Pair, fine: Pair, leaky: cr.Run, rho: float | None) -> str:
    """What the measurements of a disagreeing point show."""
    if agree(fine):
        return "the step: at 4x the sub-steps the plants agree"
    moved = [
        f"{name}'s verdict changes from {a.metrics['verdict']} to {b.metrics['verdict']}"
        for name, a, b in (("the built-in plant", p.own, fine.own), ("MuJoCo", p.mj, fine.mj))
        if a.metrics["verdict"] != b.metrics["verdict"]
    ]
    if moved:
        return f"the step: at 4x the sub-steps {' and '.join(moved)}"
    if leaky.metrics["verdict"] != p.mj.metrics["verdict"]:
        return "MuJoCo's impedance: 10x d changes MuJoCo's verdict"
    if "fault" in (p.own.metrics["verdict"], p.mj.metrics["verdict"]):
        return "an overflow: one plant's loop diverges until the controller faults"
    growth = (tail_growth(p.own), tail_growth(p.mj))
    if rho is not None and abs(rho - 1.0) <= MARGINAL and min(growth) < GROWTH <= max(growth):
        return (
            f"a marginal loop: spectral radius within {MARGINAL:g} of 1, and the tail's growth "
            f"on the two plants straddles the verdict's threshold {GROWTH:g}"
        )
    return "not explained by the step, the impedance or a marginal loop"


def disagreements_block(points: list[Pair]) -> str:
    """Each disagreeing map point measured again: both plants with 4x the sub-steps (a point
    whose verdicts then agree disagreed by the step), MuJoCo with 10x the impedance (10x the
    share of the push the contact passes on at once), the tail's growth on both plants and the
    force loop's spectral radius."""
    bad = [p for p in points if not agree(p)]
    if not bad:
        return "Every map point agrees."
    out = [
        "| k_e N/m | zeta | substeps | own | MuJoCo | tail growth own / MuJoCo | own at 4x "
        f"substeps | MuJoCo at 4x substeps | MuJoCo at d = {LEAKY:g} | force loop spectral "
        "radius | measured cause |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    finer = run_all([(p.label, p.scenario.replace(substeps=4 * p.scenario.substeps)) for p in bad])
    for p, fine in zip(bad, finer):

        def v(r: cr.Run) -> str:
            return f"{r.metrics['verdict']}, {r.metrics['bounces']} bounces"

        leaky = crm.simulate(p.scenario, impedance=LEAKY)
        rho = cr.spectral_radius(p.scenario, "force")
        s = p.scenario
        out.append(
            f"| {s.k_e:.3g} | {s.b_e / (2 * math.sqrt(s.k_e * tip_mass(s))):.3g} | {s.substeps} | "
            f"{v(p.own)} | {v(p.mj)} | {tail_growth(p.own):.2f} / {tail_growth(p.mj):.2f} | "
            f"{v(fine.own)} | {v(fine.mj)} | {v(leaky)} | {num(rho, '.4f')} | "
            f"{cause(p, fine, leaky, rho)} |"
        )
    return "\n".join(out)


def summary_block(
    agreeing: int, total: int, paper: dict[tuple[str, str], Pair], claims: tuple[int, int, int]
) -> str:
    held, alike, judged = claims
    peaks = [
        abs(p.mj.metrics["peak_force"] / p.own.metrics["peak_force"] - 1.0) for p in paper.values()
    ]
    worst = max(peaks)
    return "\n".join(
        [
            "| goal | measured | met |",
            "|---|---|---|",
            f"| verdict and bounce-free contact agree at >= 95 % of the map's points | "
            f"{agreeing} of {total} ({100 * agreeing / total:.1f} %) | "
            f"{'yes' if agreeing >= 0.95 * total else 'no'} |",
            f"| peak force within {100 * PEAK_TOLERANCE:.0f} % on the paper's surfaces "
            f"(nine runs) | largest difference {100 * worst:.2f} % | "
            f"{'yes' if worst <= PEAK_TOLERANCE else 'no'} |",
            f"| the paper's claims judged alike on both plants (docs/reproduction.md) | "
            f"{alike} of {judged} ({held} hold on MuJoCo) | "
            f"{'yes' if alike == judged else 'no'} |",
        ]
    )


def figure(paper: dict[tuple[str, str], Pair]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4), sharey=True)
    for ax, s in zip(axes, SURFACES):
        p = paper[(s, "accel_velocity")]
        ax.plot(1e3 * p.own.t, p.own.f_e, lw=1.2, label="built-in plant")
        ax.plot(1e3 * p.mj.t, p.mj.f_e, "--", lw=1.0, label="MuJoCo")
        ax.plot(1e3 * p.own.t, p.own.force_desired, "k:", lw=0.7, label="f_d")
        first = p.own.metrics["first_contact"] or 0.0
        ax.set_xlim(1e3 * first - 10, 1e3 * first + 250)
        ax.set_title(f"{s}: acceleration + velocity feedback")
        ax.set_xlabel("t, ms")
    axes[0].set_ylabel("contact force f_e, N")
    axes[0].legend()
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="write the tables and the figure")
    mode.add_argument("--check", action="store_true", help="fail if a table is stale")
    ap.add_argument(
        "--processes",
        type=at_least(1),
        default=min(4, os.cpu_count() or 1),
        help="runs in parallel on a process pool (1: in this process; the tables are the same)",
    )
    args = ap.parse_args()

    global POOL
    POOL = ProcessPoolExecutor(max_workers=args.processes) if args.processes > 1 else None
    try:
        check(args.write)
    finally:
        if POOL is not None:
            POOL.shutdown(cancel_futures=True)


def check(write: bool) -> None:
    """Runs everything, then writes (``write``) or checks the tables."""

    paper_keys = [(s, f) for f in FEEDBACKS for s in SURFACES]
    pulse_keys = [
        ("sponge", "velocity"),
        ("steel", "velocity"),
        ("sponge", "accel_velocity"),
        ("steel", "accel_velocity"),
    ]
    variant_jobs = [
        (f"{v} {s}", cr.Scenario.paper(s, "accel_velocity", **kw))
        for v, kw in (
            ("acc200", {"accelerometer_bandwidth_hz": 200.0}),
            ("cascade", {"topology": "cascade"}),
        )
        for s in SURFACES
    ]
    base = cr.Scenario.paper("steel", "accel_velocity")
    map_jobs = [
        (
            f"{k:.3g}/{z:.3g}",
            base.replace(
                k_e=k, b_e=2 * z * math.sqrt(k * tip_mass(base)), substeps=substeps_for(base, k)
            ),
        )
        for k in MAP_K
        for z in MAP_ZETA
    ]
    # The costliest (most sub-steps) first, so the pool's last runs are short.
    map_order = sorted(range(len(map_jobs)), key=lambda i: -map_jobs[i][1].substeps)
    jobs = (
        [(LABELS[k], cr.Scenario.paper(*k)) for k in paper_keys]
        + [(f"{s} {f}", cr.Scenario.pulse(s, f)) for s, f in pulse_keys]
        + variant_jobs
        + [(s, cr.Scenario.robust(s)) for s in SURFACES]
        + [map_jobs[i] for i in map_order]
    )
    done = run_all(jobs)
    paper = dict(zip(paper_keys, done[:9]))
    pulses = dict(zip(pulse_keys, done[9:13]))
    variants = done[13:19]
    robust = done[19:22]
    points: list[Pair] = [done[0]] * len(map_jobs)
    for i, p in zip(map_order, done[22:]):
        points[i] = p
    claims, counts = claims_block(paper, pulses, variants)
    map_table, agreeing = map_block(points)
    blocks = {
        "summary": summary_block(agreeing, len(points), paper, counts),
        "contact": contact_block(),
        "impacts": impacts_block(),
        "paper": side_by_side([paper[(s, f)] for f in FEEDBACKS for s in SURFACES], "Fig."),
        "pulse": side_by_side(list(pulses.values()), "pulse run"),
        "variants": side_by_side(variants, "variant"),
        "robust": side_by_side(robust, "robust law on"),
        "map": map_table,
        "disagreements": disagreements_block(points),
    }
    docs = {DOC: blocks, REPRODUCTION: {"mujoco": claims}}
    found = []
    for path, bl in docs.items():
        texts = {name: body.rstrip("\n") for name, body in bl.items()}
        done = _docblocks.write_or_check(path, texts, write)
        found += [f"{path.relative_to(ROOT)}: {name}" for name in done] if write else done
    if write:
        figure(paper)
        print(f"written: {', '.join(found) or 'nothing changed'}; {FIGURE.relative_to(ROOT)}")
    elif found:
        raise SystemExit("\n".join(found))
    else:
        print("docs/mujoco.md and the MuJoCo column of docs/reproduction.md are current")


if __name__ == "__main__":
    sys.exit(main())
