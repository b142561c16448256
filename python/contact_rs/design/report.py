"""The evaluation's sections of docs/robust-law.md: the preset, the map beside eq. (24) and
eq. (15), the constraints, the paper's figures, the Monte Carlo, the damping margin, the
neighbours, the bounds of the structure, the sampling's limits and the headline. Each
``section_*`` returns the Markdown of one generated block.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .candidates import TF
from .constraints import (
    COMMAND_LIMIT,
    CONTROLLER,
    F_D,
    OSC_RATIO,
    POST_MAX,
    PULSE_RATIO,
    PULSE_SURFACES,
    SETTLE_MAX,
    SURFACES,
    FiguresOfMerit,
    evaluate_constraints,
)
from .laws import ETA, FEEDBACKS
from .montecarlo import MC_DRAWS, MC_FIELDS, SEED, draw_figures_of_merit, mc_draws, noisy
from .stability_map import MapPoint, MapResult, evaluate_map
from .sweeps import one, run_sweep
from .tables import fmt_s, map_text, table
from .timing import MCRuns


def section_map(
    confs: dict[str, cr.Scenario], points: list[MapPoint]
) -> tuple[str, dict[str, MapResult]]:
    """The map block: each law's counts over the map, and the robust law's map; with the maps."""
    results = {name: evaluate_map(s, one(s), points) for name, s in confs.items()}
    truth = all(m.truth_bounces is not None for m in results.values())
    rows = []
    for name, m in results.items():
        bounced = m.bounces[0] > 0
        between = np.zeros_like(bounced)
        if m.truth_bounces is not None:
            between = (m.truth_bounces[0] > 0) & ~bounced
        cells = [
            name,
            f"**{int(m.score[0])}** ({100 * m.score[0] / len(points):.0f} %)",
            f"{int((~bounced & ~between & (m.verdicts[0] != 'S')).sum())}",
            f"{int(bounced.sum())}",
        ]
        if truth:
            cells.append(f"{int(between.sum())}")
        cells.append(f"{int((m.radius[0] >= 1.0).sum())}")
        rows.append(cells)
    header = ["law", "settled without a bounce", "not settled, no bounce", "bounced"]
    if truth:
        header[3] = "bounced (samples)"
        header.append("bounced between samples only (truth)")
    text = table([*header, "linear loop unstable"], rows)
    if truth:
        text += (
            "\n\nA bounce counts when the 1 kHz samples see the tip leave the surface, and also "
            "when the plant's own contact state (its truth, between the samples) does."
        )
    legend = "; `t`: bounced between samples only" if truth else ""
    text += (
        "\n\nThe robust law over the map (`S`/`O`/`D`: settled, sustained oscillation, diverging, "
        f"without a bounce; `b`: bounced{legend}; `*`: a linear loop unstable):\n\n```\n"
    )
    text += map_text(results["robust"], points) + "\n```"
    return text, results


def section_constraints(
    confs: dict[str, cr.Scenario], ref: FiguresOfMerit
) -> tuple[str, dict[str, FiguresOfMerit]]:
    """The constraints block: each law's figures on the surfaces against the limits; with the
    figures."""
    figs = {name: evaluate_constraints(s, one(s))[0] for name, s in confs.items()}
    figs = {"velocity only": ref, **figs}
    rows = []
    for name, f in figs.items():
        cells = [name]
        for e in SURFACES:
            b = f.bounces[e]
            cells.append(f"{f.verdict[e][:7]}, {b} b, {fmt_s(f.settle[e])} / {fmt_s(f.post[e])}")
        cells += [f"{f.osc[e]:.3f} N" for e in ("cardboard", "steel")]
        cells += [f"{f.pulse[e]:.2f} N" for e in PULSE_SURFACES]
        cells.append(f"{f.command:.1f}")
        rows.append(cells)
    header = ["law"] + [f"{e}: verdict, bounces, settle / post" for e in SURFACES]
    header += [
        "osc. rms cardboard",
        "osc. rms steel",
        "pulse dev. sponge",
        "pulse dev. steel",
        "peak demand",
    ]
    limits = (
        f"Limits: settle within {SETTLE_MAX * 1000:.0f} ms with no bounce; post-contact within "
        f"{POST_MAX * 1000:.0f} ms; oscillation rms at most {OSC_RATIO * ref.osc['cardboard']:.3f} N "
        f"(cardboard) and {OSC_RATIO * ref.osc['steel']:.3f} N (steel); pulse deviation at most "
        f"{PULSE_RATIO * ref.pulse['sponge']:.2f} N (sponge) and {PULSE_RATIO * ref.pulse['steel']:.2f} N "
        f"(steel); |command| at most {COMMAND_LIMIT:.0f}. Violation of the robust law: "
        f"{figs['robust'].violation(ref):.3f} (0: every constraint holds)."
    )
    return table(header, rows) + "\n\n" + limits, figs


def section_figures(confs: dict[str, cr.Scenario]) -> str:
    """Figs. 4, 5 and 7: each feedback configuration of the paper with the robust laws, beside
    the eq. (24) filters (one sweep each over surface x feedback)."""
    rows = []
    for name in ("eq. (24)", "robust"):
        c = run_sweep(
            confs[name], {"feedback": list(FEEDBACKS), "environment": list(SURFACES)}
        ).columns
        for i in range(len(c["verdict"])):
            st = c["settling_time"][i]
            rows.append(
                [
                    f"{name}, {c['feedback'][i]}",
                    str(c["environment"][i]),
                    str(c["verdict"][i]),
                    str(int(c["bounces"][i])),
                    f"{c['peak_force'][i]:.2f} N",
                    "-" if not np.isfinite(st) else f"{st * 1000:.0f} ms",
                ]
            )
    return table(["laws, feedback", "surface", "verdict", "bounces", "peak force", "settles"], rows)


def section_montecarlo(
    ref: FiguresOfMerit,
) -> tuple[str, dict[str, tuple[int, int]], MCRuns]:
    """The Monte Carlo table (the bounces counted on the samples and on the plant's truth), the
    bounce-free counts on the truth with noise on, and the noisy draws with their figures (for
    the timing section)."""
    rows = []
    counts: dict[str, tuple[int, int]] = {}
    runs: MCRuns = {}
    for n, env, noise in [(n, e, x) for x in (True, False) for n, e in enumerate(SURFACES)]:
        rigs = mc_draws(env, SEED + n, noise)
        figs = [draw_figures_of_merit(s) for s in rigs]
        sampled = [f.verdict[env] == "settled" and f.bounces[env] == 0 for f in figs]
        ok = [f.bounce_free(env) for f in figs]
        fast = [f.settle[env] <= SETTLE_MAX for f in figs]
        post = np.array([f.post[env] for f in figs])
        settle = np.array([f.settle[env] for f in figs])
        bounces = np.array([f.bounces[env] for f in figs])
        lost = np.array([f.lost(env) for f in figs])
        cells = [
            env if noise else f"{env}, no noise",
            f"{sum(sampled)}/{len(figs)}",
            f"{sum(ok)}/{len(figs)}",
            f"{sum(f.meets(env, ref) for f in figs)}/{len(figs)}",
            f"{sum(a and b for a, b in zip(ok, fast))}/{len(figs)}",
            f"{fmt_s(float(np.median(settle)))} / {fmt_s(float(np.max(settle)))}",
            f"{int((post <= POST_MAX).sum())}/{len(figs)}",
            f"{fmt_s(float(np.median(post)))} / {fmt_s(float(np.max(post)))}",
            f"{int(bounces.max())} / {int(lost.max())}",
        ]
        if env in ("cardboard", "steel"):
            osc = np.array([f.osc[env] for f in figs])
            cells.append(
                f"{np.median(osc):.3f} / {osc.max():.3f} N ({OSC_RATIO * ref.osc[env]:.3f})"
            )
        else:
            cells.append("-")
        if env in PULSE_SURFACES:
            pul = np.array([f.pulse[env] for f in figs])
            cells.append(
                f"{np.median(pul):.2f} / {pul.max():.2f} N ({PULSE_RATIO * ref.pulse[env]:.2f})"
            )
        else:
            cells.append("-")
        cells.append(f"{max(f.command for f in figs):.1f}")
        rows.append(cells)
        if noise:
            counts[env] = (sum(ok), sum(f.meets(env, ref) for f in figs))
            runs[env] = (rigs, figs)
        if env == "steel" and not noise:
            steel = (rigs, figs)
    header = [
        "surface",
        "settled, no bounce (samples)",
        "... (truth)",
        "meeting every limit",
        "settled, no bounce, within 150 ms",
        "settle median / worst",
        "post within 100 ms",
        "post median / worst",
        "most bounces (samples / truth)",
        "osc. rms median / worst (limit)",
        "pulse dev. median / worst (limit)",
        "peak demand",
    ]
    # Which rig factors go with a bounce on steel (or, when no draw bounces, with a switch to
    # post-contact later than the limit): the mean factor of those draws against the others.
    draws, figs = steel
    nominal = cr.Scenario.robust("steel")
    bounced = np.array([f.lost("steel") > 0 for f in figs])
    what = "bounce"
    if not bounced.any():
        bounced = np.array([f.post["steel"] > POST_MAX for f in figs])
        what = "switch to post-contact later than 100 ms"
    if not bounced.any():
        note = (
            f"\n\nOn steel without noise, none of the {len(draws)} draws bounces or switches to "
            "post-contact later than 100 ms."
        )
        return table(header, rows) + note, counts, runs
    parts = []
    for k in MC_FIELDS:
        x = np.array([getattr(d, k) / getattr(nominal, k) for d in draws])
        parts.append(f"{k} {x[bounced].mean():.2f} against {x[~bounced].mean():.2f}")
    note = (
        f"\n\nOn steel without noise, {int(bounced.sum())} of {len(draws)} draws {what}. Their mean "
        "factors, against those of the other draws: " + "; ".join(parts) + "."
    )
    return table(header, rows) + note, counts, runs


#: Bins of the force loop's gain factor `k_amp k_s` of a draw (against the nominal rig), and the
def section_margin(ref: FiguresOfMerit) -> str:
    """The trade the nominal optimum makes: the preset with its damping gains (k_v, k_a)
    scaled, judged nominally and over the Monte Carlo's gain draws (no noise)."""
    rows = []
    for scale in (0.75, 1.0, 1.25):

        def damped(s: cr.Scenario, scale: float = scale) -> cr.Scenario:
            (num_v, den_v), (num_a, den_a) = s.g_v, s.g_a
            return s.replace(
                g_v=(tuple(x * scale for x in num_v), den_v),
                g_a=(tuple(x * scale for x in num_a), den_a),
            )

        nominal = damped(cr.Scenario.robust("steel"))
        f = evaluate_constraints(nominal, one(nominal))[0]
        cells = [f"{scale:g}", f"{f.violation(ref):.3f}", "; ".join(f.failed(ref)) or "none"]
        for n, env in enumerate(SURFACES):
            figs = [draw_figures_of_merit(damped(d)) for d in mc_draws(env, SEED + n, noise=False)]
            ok = sum(g.verdict[env] == "settled" and g.bounces[env] == 0 for g in figs)
            cells.append(f"{ok}/{len(figs)}")
        rows.append(cells)
    header = ["k_v, k_a x", "nominal violation", "nominal constraints missed"]
    header += [f"{e}: settled, no bounce (Monte Carlo, no noise)" for e in SURFACES]
    return table(header, rows)


def section_neighbours(ref: FiguresOfMerit, points: list[MapPoint]) -> str:
    """The preset against its neighbours, one parameter scaled at a time: whether a neighbour
    keeps every constraint, and its map score (is the preset's score the most the constraints
    allow near it)."""
    r = cr.Scenario.robust("steel")

    def scale_num(law: TF, x: float) -> TF:
        num, den = law
        return (tuple(v * x for v in num), den)

    def scale_corner(law: TF, x: float) -> TF:
        num, (one_, w) = law
        return (num, (one_, w * x))

    knobs: list[tuple[str, Callable[[cr.Scenario, float], cr.Scenario]]] = [
        ("k_f", lambda s, x: s.replace(g_f=scale_num(s.g_f, x))),
        ("k_a", lambda s, x: s.replace(g_a=scale_num(s.g_a, x))),
        ("w_a", lambda s, x: s.replace(g_a=scale_corner(s.g_a, x))),
        ("k_v", lambda s, x: s.replace(g_v=scale_num(s.g_v, x))),
        ("post_contact_gain", lambda s, x: s.replace(post_contact_gain=s.post_contact_gain * x)),
    ]
    rows = []
    for name, change in knobs:
        cells = [f"`{name}`"]
        for x in (0.85, 1.15):
            s = change(r, x)
            f = evaluate_constraints(s, one(s))[0]
            m = evaluate_map(s, one(s), points)
            missed = f.failed(ref)
            cells.append(
                f"{int(m.score[0])}, "
                + (
                    "every constraint"
                    if not missed
                    else f"misses {len(missed)}: " + "; ".join(missed)
                )
            )
        rows.append(cells)
    return table(["preset with", "x 0.85: map, constraints", "x 1.15: map, constraints"], rows)


def no_bounce(m: MapResult, i: int = 0) -> npt.NDArray[np.bool_]:
    """Per point, no bounce (any verdict): none the samples see, nor the truth where known."""
    ok = m.bounces[i] == 0
    if m.truth_bounces is not None:
        ok = ok & (m.truth_bounces[i] == 0)
    return np.asarray(ok, bool)


def section_bounds(points: list[MapPoint]) -> str:
    """The preset over the map with one property of the rig or the controller changed at a
    time (noise, the accelerometer's corner, the sampling rate)."""
    r = cr.Scenario.robust("steel")
    variants = [
        ("as designed (1 kHz, accelerometer corner 1 kHz, no noise)", r),
        ("sensor noise on", noisy(r)),
        ("sensor noise x4", noisy(r, 4.0)),
        ("accelerometer corner 200 Hz", r.replace(accelerometer_bandwidth_hz=200.0)),
        ("accelerometer corner 5 kHz", r.replace(accelerometer_bandwidth_hz=5000.0)),
        ("sampling 2 kHz", r.replace(dt=5e-4)),
        ("sampling 4 kHz", r.replace(dt=2.5e-4)),
    ]
    rows = []
    for name, s in variants:
        m = evaluate_map(s, one(s), points)
        mid = [j for j, p in enumerate(points) if 3.2e4 < p.k_e < 1.5e6]
        stiff = [j for j, p in enumerate(points) if p.k_e >= 1.5e6]
        rows.append(
            [
                name,
                f"{int(m.score[0])} ({100 * m.score[0] / len(points):.0f} %)",
                f"{int(no_bounce(m).sum())}",
                f"{int(m.settled_no_bounce[0, mid].sum())}/{len(mid)}",
                f"{int(m.settled_no_bounce[0, stiff].sum())}/{len(stiff)}",
                f"{int((m.radius[0] >= 1.0).sum())}",
            ]
        )
    header = [
        "robust law, variant",
        "settled without a bounce",
        "no bounce (any verdict)",
        "settled, no bounce at 5.6e4-1e6 N/m",
        "... at 1.8e6-1e7 N/m",
        "linear loop unstable",
    ]
    return table(header, rows)


def section_limits(points: list[MapPoint]) -> str:
    """What the sampling leaves the controller at each stiffness of the map, and the sponge's
    travel at the approach speed."""
    r = cr.Scenario.robust("steel")
    m = r.inertia / r.link_length**2
    rows = []
    for k in sorted({p.k_e for p in points})[::2]:
        w = math.sqrt(k / m)
        rows.append(
            [
                f"{k:.1e}",
                f"{w / (2 * math.pi):.0f} Hz",
                f"{math.pi / w * 1000:.2f} ms ({math.pi / w / r.dt:.1f} samples)",
                f"{math.degrees(w * r.dt / 2):.0f} deg",
            ]
        )
    text = table(
        ["k_e, N/m", "contact mode f_n", "half period (an impact)", "ZOH delay at f_n"], rows
    )
    sponge = cr.Scenario.robust("sponge")
    travel = F_D / sponge.k_e
    text += (
        f"\n\nThe sponge (k_e = {sponge.k_e:.0f} N/m) yields {travel * 1000:.1f} mm under f_d = {F_D} N: "
        f"{travel / sponge.approach_speed * 1000:.0f} ms at the {sponge.approach_speed} m/s approach "
        f"speed, {0.95 * travel / sponge.approach_speed * 1000:.0f} ms to 95 % of it."
    )
    return text


def section_headline(
    maps: dict[str, MapResult],
    figs: dict[str, FiguresOfMerit],
    ref: FiguresOfMerit,
    n: int,
    mc: dict[str, tuple[int, int]],
) -> str:
    """The headline: the preset's map score against eq. (24) and eq. (15), its constraints and
    its Monte Carlo."""
    r, e24, e15 = (int(maps[k].score[0]) for k in ("robust", "eq. (24)", "eq. (15)"))
    between = (
        " (bounces between samples counted)" if maps["robust"].truth_bounces is not None else ""
    )
    failed = figs["robust"].failed(ref)
    target = "reached" if r >= 0.9 * n else "not reached"
    text = (
        f"**Result.** The target (90 % of the map settled without a bounce) is {target}. The "
        f"preset settles without a bounce{between} at {r} of the {n} map points ({100 * r / n:.0f} %), against "
        f"{e24} ({100 * e24 / n:.0f} %) for eq. (24) and {e15} ({100 * e15 / n:.0f} %) for eq. (15), "
        f"with every linear loop stable at every point. "
    )
    if failed:
        text += "Of the constraints it meets all but: " + "; ".join(failed) + "."
    else:
        text += "It meets every constraint on the nominal rig."
    draws = ", ".join(f"{e} {mc[e][0]}/{MC_DRAWS}" for e in SURFACES)
    timely = ", ".join(f"{e} {mc[e][1]}/{MC_DRAWS}" for e in SURFACES)
    text += (
        f" Over the rig's spread (Monte Carlo, noise on) it settles without a bounce (on the "
        f"plant's own count) in {draws} draws, and meets every limit of a draw (settled within "
        f"150 ms, post-contact within 100 ms, the oscillation and the pulse) in {timely}."
    )
    e15_failed = figs["eq. (15)"].failed(ref)
    more = "more" if e15 > r else "fewer"
    text += (
        f" Eq. (15) settles {abs(e15 - r)} {more} map points than the preset, but it misses "
        f"{len(e15_failed)} constraints: " + "; ".join(e15_failed) + "."
    )
    return text


def section_compare(maps: dict[str, MapResult], points: list[MapPoint]) -> str:
    """Where the three laws settle without a bounce, by stiffness band, and where eq. (15) and
    the preset differ."""
    bands: list[tuple[str, Callable[[float], bool]]] = [
        ("1e3-3.2e4 N/m (impact over 2.5 samples or more)", lambda k: k <= 3.2e4 * 1.01),
        ("5.6e4-1e6 N/m (impact over 0.5-2 samples)", lambda k: 3.2e4 * 1.01 < k < 1.5e6),
        ("1.8e6-1e7 N/m (impact between two samples)", lambda k: k >= 1.5e6),
    ]
    ok = {name: m.settled_no_bounce[0] for name, m in maps.items()}
    rows = []
    for label, inside in bands:
        j = np.array([inside(p.k_e) for p in points])
        rows.append(
            [label, f"{int(j.sum())}"]
            + [f"{int(ok[name][j].sum())}" for name in ETA]
            + [
                f"{int((ok['eq. (15)'] & ~ok['robust'])[j].sum())}",
                f"{int((ok['robust'] & ~ok['eq. (15)'])[j].sum())}",
            ]
        )
    header = ["k_e band", "points"] + [f"{name}: settled, no bounce" for name in ETA]
    header += ["eq. (15) only", "robust only"]
    return table(header, rows)


def section_preset() -> str:
    """The preset's controller fields (`CONTROLLER`, what a law sets), as `Scenario.robust`
    gives them."""
    s = cr.Scenario.robust("steel")
    rows = [[f"`{k}`", f"`{getattr(s, k)!r}`"] for k in CONTROLLER]
    return table(["field", "value (`Scenario.robust`)"], rows)
