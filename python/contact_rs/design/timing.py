"""The timing over the rig's spread: how the settle and post-contact times of the Monte Carlo's
draws follow their force-loop gain factor, and how far any speed of the two force loops gets
(docs/robust-law.md, the timing block).
"""

from __future__ import annotations

import numpy as np

import contact_rs as cr

from .candidates import INCUMBENT, TIMELIER, Candidate
from .constraints import F_D, POST_MAX, SETTLE_MAX, SURFACES, FiguresOfMerit, evaluate_constraints
from .montecarlo import MC_DRAWS, MC_SPREAD, SEED, draw_figures_of_merit, mc_draws
from .stability_map import MapPoint, evaluate_map
from .sweeps import one
from .tables import fmt_s, table

MCRuns = dict[str, tuple[list[cr.Scenario], list[FiguresOfMerit]]]

#: Bins of the force loop's gain factor `k_amp k_s` of a draw (against the nominal rig), and the
#: speeds of the transition's force law tried on the draws (`k_f` scaled, the post-contact loop
#: kept).
LOOP_BINS = (0.49, 0.7, 0.85, 1.0, 1.15, 1.3, 1.69)
#: The settling time's band about f_d, a fraction of it (the metric's, not the switch's).
SETTLED_BAND = 0.05
LOOP_SCALES = tuple(float(x) for x in np.geomspace(0.63, 2.0, 6))
POST_SCALES = tuple(float(x) for x in np.geomspace(0.5, 2.0, 5))


def loop_factor(s: cr.Scenario, nominal: cr.Scenario) -> float:
    """How much a draw moves the force loop's gain `k_amp k_s k_f / l`: its amplifier factor
    times its force-sensor factor (the law and the link are the nominal ones)."""
    return (s.amplifier_gain / nominal.amplifier_gain) * (s.force_gain / nominal.force_gain)


def spread_above(q: float) -> float:
    """The fraction of the rig's spread whose factor `k_amp k_s` is at least `q`: the product
    of two independent uniform factors in [1 - MC_SPREAD, 1 + MC_SPREAD], integrated exactly
    over the first (midpoint rule on a fine grid, closed form in the second)."""
    lo, hi = 1.0 - MC_SPREAD, 1.0 + MC_SPREAD
    u = lo + (hi - lo) * (np.arange(20000) + 0.5) / 20000
    return float(np.mean(np.clip((hi - q / u) / (hi - lo), 0.0, 1.0)))


def without_estimate(s: cr.Scenario) -> cr.Scenario:
    """`s` without the loop-gain estimate (and so without the stopped gain): its transition's
    G_f alone, as the preset ran before the estimate was switched on."""
    return s.replace(gain_window=0.0)


def speed_scaled(s: cr.Scenario, g: float, h: float = 1.0) -> cr.Scenario:
    """`s` with the transition's force law `g` times faster and the post-contact force loop `h`
    times faster (its factor times `h / g`)."""
    num, den = s.g_f
    return s.replace(
        g_f=(tuple(x * g for x in num), den), post_contact_gain=s.post_contact_gain * h / g
    )


def timing_counts(
    figs: list[FiguresOfMerit], env: str, ref: FiguresOfMerit
) -> tuple[int, int, int]:
    """Draws settled without a bounce within `SETTLE_MAX`, post-contact within `POST_MAX`, and
    meeting every limit."""
    settle = sum(f.bounce_free(env) and f.settle[env] <= SETTLE_MAX for f in figs)
    return settle, sum(f.post[env] <= POST_MAX for f in figs), sum(f.meets(env, ref) for f in figs)


def section_timing(ref: FiguresOfMerit, runs: MCRuns, points: list[MapPoint]) -> str:
    """The timing over the rig's spread: settle and post times against the draws' force-loop
    factor, what speed of the transition's force law covers most of the spread, and the preset
    against the earlier one (bounce-free, then the map)."""
    nominal = cr.Scenario.robust("steel")
    rows = []
    hard: dict[str, np.ndarray] = {}
    for env in SURFACES:
        rigs, figs = runs[env]
        p = np.array([loop_factor(s, nominal) for s in rigs])
        settle = np.array([f.settle[env] for f in figs])
        post = np.array([f.post[env] for f in figs])
        if env != "sponge":
            hard[env] = post * p
        for k, (lo, hi) in enumerate(zip(LOOP_BINS[:-1], LOOP_BINS[1:])):
            last = k == len(LOOP_BINS) - 2
            j = np.flatnonzero((p >= lo) & ((p <= hi) if last else (p < hi)))
            if not len(j):
                rows.append([env, f"{lo:.2f}-{hi:.2f}", "0", "-", "-", "-"])
                continue
            sub = [figs[i] for i in j]
            n_settle, n_post, n_all = timing_counts(sub, env, ref)
            rows.append(
                [
                    env,
                    f"{lo:.2f}-{hi:.2f}",
                    f"{len(j)}",
                    f"{fmt_s(float(np.median(settle[j])))} / {n_settle}",
                    f"{fmt_s(float(np.median(post[j])))} / {n_post}",
                    f"{n_all}",
                ]
            )
    text = table(
        [
            "surface",
            "k_amp k_s factor",
            "draws",
            "settle median / within 150 ms, no bounce",
            "post median / within 100 ms",
            "meeting every limit",
        ],
        rows,
    )
    # On the hard surfaces, without the loop-gain estimate, the switch comes at about C / p: the
    # post time times the factor. With it, the post time no longer follows the factor.
    parts: list[str] = []
    spread_with: list[str] = []
    spread_without: list[str] = []
    for env in SURFACES:
        if env not in hard:
            continue
        rigs, figs = runs[env]
        factor = np.array([loop_factor(s, nominal) for s in rigs])
        post0 = np.array([draw_figures_of_merit(without_estimate(s)).post[env] for s in rigs])
        c = (post0 * factor)[np.isfinite(post0)]
        q = float(np.median(c)) / POST_MAX
        parts.append(
            f"{env} {np.median(c) * 1000:.0f} ms (5-95 %: {np.percentile(c, 5) * 1000:.0f}-"
            f"{np.percentile(c, 95) * 1000:.0f} ms), so post-contact within 100 ms needs a factor of "
            f"{q:.2f} or more, {100 * spread_above(q):.0f} % of the spread"
        )
        post = np.array([f.post[env] for f in figs])
        for out, x in ((spread_with, post), (spread_without, post0)):
            x = x[np.isfinite(x)]
            out.append(
                f"{env} {np.percentile(x, 5) * 1000:.0f}-{np.percentile(x, 95) * 1000:.0f} ms"
            )
    text += (
        "\n\nOn cardboard and steel, without the loop-gain estimate (the preset with "
        "`gain_window` 0: its transition's G_f alone), the switch to post-contact comes at about "
        "C / p for a draw of factor p: the post time times the factor has a median of "
        + "; ".join(parts)
        + ". With the estimate, and the stopped gain where its window saw the tip stop, the "
        "post time no longer follows the factor: from first contact, 5-95 % of the draws switch "
        "within "
        + ", ".join(spread_with)
        + ", against "
        + ", ".join(spread_without)
        + " without it."
    )
    # The same law with its transition's and its post-contact force loops faster or slower: the
    # most of the spread any speeds of the two loops cover.
    srows, best, most = [], (0, 0.0, 0.0, ""), [0, 0, 0]
    for g in LOOP_SCALES:
        cells = [f"{g:.2f}"]
        for h in POST_SCALES:
            counts = []
            for env in SURFACES:
                figs = [draw_figures_of_merit(speed_scaled(s, g, h)) for s in runs[env][0]]
                counts.append(timing_counts(figs, env, ref)[2])
            cells.append(f"{sum(counts)} ({' / '.join(str(n) for n in counts)})")
            best = max(best, (sum(counts), g, h, " / ".join(str(n) for n in counts)))
            most = [max(a, b) for a, b in zip(most, counts)]
        srows.append(cells)
    text += (
        "\n\nThe preset with its two force loops faster or slower, on the same draws, noise on: "
        "the draws meeting every limit, of 600 (sponge / cardboard / steel, of 200 each):\n\n"
    )
    text += table(
        ["transition `k_f` x"] + [f"post-contact loop x {h:.2f}" for h in POST_SCALES], srows
    )
    text += (
        f"\n\nThe best pair of speeds (transition x {best[1]:.2f}, post-contact x {best[2]:.2f}) "
        f"meets every limit in {best[0]} of {3 * MC_DRAWS} draws ({best[3]}). The most any pair "
        f"covers on one surface: "
        + ", ".join(f"{e} {n}/{MC_DRAWS}" for e, n in zip(SURFACES, most))
        + "."
    )
    sponge = cr.Scenario.robust("sponge")
    travel = F_D / sponge.k_e
    band = SETTLED_BAND * F_D / sponge.k_e
    text += (
        f" On the sponge, the force reaches f_d at the approach speed "
        f"{travel / sponge.approach_speed * 1000:.0f} ms after contact, so a law meets the 100 ms "
        f"post-contact limit there only by driving the tip in faster than the approach speed, and "
        f"the 150 ms settling only by stopping it within the settle band of "
        f"+-{band * 1000:.1f} mm about the {travel * 1000:.1f} mm yield and holding it there against "
        f"the force noise."
    )
    # The preset against the earlier one: what the timing over the spread costs on the map.
    rows = []
    laws: tuple[tuple[str, Candidate | None], ...] = (
        ("preset", None),
        ("preset without the loop-gain estimate (`gain_window` 0)", None),
        ("earlier preset (bounce-free, then the map)", INCUMBENT),
        ("the earlier check's timeliest finalist (`k_a` x 0.8)", TIMELIER),
    )
    for k, (name, cand) in enumerate(laws):
        s = nominal if cand is None else nominal.replace(**cand.controller())
        if k == 1:
            s = without_estimate(nominal)
        m = evaluate_map(s, one(s), points)
        f = evaluate_constraints(s, one(s))[0]
        cells = [
            name,
            f"{int(m.score[0])}",
            f"{fmt_s(f.settle['sponge'])}",
            f"{f.timing_slack():.2f}",
        ]
        for n, env in enumerate(SURFACES):
            figs = (
                runs[env][1]
                if k == 0
                else [draw_figures_of_merit(d) for d in mc_draws(env, SEED + n, True, s)]
            )
            ok = sum(g.bounce_free(env) for g in figs)
            cells.append(f"{ok} / {timing_counts(figs, env, ref)[2]}")
        rows.append(cells)
    header = ["law", "map: settled, no bounce", "nominal sponge settle", "nominal timing slack"]
    header += [f"{e}: no bounce / every limit" for e in SURFACES]
    text += (
        "\n\nThe preset against the earlier one, and against the law that buys the most timing with "
        "bounce-free draws and map points (Monte Carlo, noise on, 200 draws per surface):\n\n"
    )
    return text + table(header, rows)
