"""The seeded search over the law families (docs/robust-law.md, "The search"): a random
product design, then refinements around the best starts, each stage's finalists through a
reduced Monte Carlo and the map, and a final check of the best finalists with the full Monte
Carlo of the evaluation. :func:`run_search` returns the best law and the search's log.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .candidates import (
    ANCHOR,
    INCUMBENT,
    Axes,
    Candidate,
    around,
    candidates_of,
    estimate_nominals,
    grid_of,
    random_axes,
    scaled_grid,
)
from .constraints import PROJECT, FiguresOfMerit, Spec, evaluate_constraints, velocity_reference
from .montecarlo import MC_DRAWS, SEED, monte_carlo
from .stability_map import MapPoint, at_point, evaluate_map, map_points, worst_radius
from .sweeps import Grid, one, run_sweep

# The Monte Carlo of the selection: draws per surface and their seeds (distinct from the
# evaluation's), the fraction of bounce-free settled draws asked on every surface, and how many
# finalists the full Monte Carlo of the evaluation then checks.
MC_SELECT_DRAWS = 24
MC_SELECT_SEED = 3000
MC_REQUIRED = 0.95
# The timing over the spread: a finalist's reduced Monte Carlo also counts, per surface, the
# draws that meet every limit one draw is judged on (settled without a bounce within
# `SETTLE_MAX`, post-contact within `POST_MAX`, the oscillation and pulse limits), ranked after
# the bounce and before the map, as the least fraction over the hard surfaces (cardboard and
# steel: the sponge's count stays near zero for every law, docs/robust-law.md says why, so it
# would rank by noise). The nominal timing aims
# at a margin: every settle and post time `TIMING_MARGIN` (a fraction of its limit) inside it,
# so that the law the rig's spread moves is not chosen at the edge.
TIMING_MARGIN = 0.15
CHECKED = 6
PER_LAW = 3  # switch criteria of one law among a stage's finalists
STARTS = 2  # law triples of stage 1 refined separately


def search_base() -> cr.Scenario:
    """The rig the search designs for: the robust preset's on steel."""
    return cr.Scenario.robust("steel")


@dataclass(frozen=True)
class Budget:
    """How much the search runs: stage 1's product design (G_f, G_a, G_v laws and post-contact
    factors, each with the switch criteria), its finalists (a quarter of them in the later
    stages), the draws per surface of their reduced Monte Carlo, the starts refined, the later
    stages (number, log-normal sigma; stage 2 with `scaled_stage` is the grid of scaled gains),
    the perturbations per law there, and the finalists checked with `check_draws` draws."""

    stage1: tuple[int, int, int, int] = (8, 24, 8, 3)
    finalists: int = 40
    draws: int = MC_SELECT_DRAWS
    starts: int = STARTS
    stages: tuple[tuple[int, float], ...] = ((2, 0.0), (3, 0.2), (4, 0.1), (5, 0.05))
    scaled_stage: bool = True
    around: int = 5
    checked: int = CHECKED
    check_draws: int = MC_DRAWS


#: The project's search (docs/robust-law.md): minutes.
FULL = Budget()
#: A smaller search (`search --quick`), for a smoke test.
QUICK = Budget((3, 6, 3, 2), 6, 6, 2, ((2, 0.35), (3, 0.2)), False, 3, 2, 10)
#: The least search that runs every stage once: seconds on a small map.
TINY = Budget((2, 2, 1, 1), 4, 2, 1, ((3, 0.2),), False, 2, 1, 4)

LOG: list[str] = []
#: Whether `say` prints (the command line) or only keeps the log (the API).
ECHO = [True]


def say(line: str) -> None:
    """Prints `line` (unless `ECHO` is off) and keeps it for the search's log."""
    if ECHO[0]:
        print(line, flush=True)
    LOG.append(line)


@dataclass
class Scored:
    """A finalist: its nominal violation, slack and timing slack, its Monte Carlo counts per
    surface (settled without a bounce; meeting every limit of a draw, the timing too), its map
    score."""

    cand: Candidate
    violation: float
    slack: float
    mc_ok: tuple[int, ...]
    mc_timely: tuple[int, ...]
    draws: int
    score: int
    stable: bool
    timing_slack: float = 0.0
    points: int = 153  # the map's points
    surfaces: tuple[str, ...] = PROJECT.names
    hard: tuple[str, ...] = PROJECT.hard_surfaces  # the surfaces whose timing ranks

    def key(self) -> tuple[Any, ...]:
        """Stable loops, then the least nominal violation (0: every constraint), then the Monte
        Carlo's bounce-free draws (the plant's own count) on the worst surface, then, for laws at
        `MC_REQUIRED` or more there, the draws meeting every limit (the timing) on the worst
        hard surface, the nominal timing margin up to `TIMING_MARGIN` and the map, then the rest
        of the Monte Carlo."""
        worst = min(self.mc_ok) / self.draws
        hard = [n for e, n in zip(self.surfaces, self.mc_timely) if e in self.hard]
        timely = min(hard or list(self.mc_timely)) / self.draws
        return (
            self.stable,
            -round(self.violation, 6),
            worst,
            timely if worst >= MC_REQUIRED else 0.0,
            min(round(self.timing_slack, 6), TIMING_MARGIN),
            self.score if worst >= MC_REQUIRED else 0,
            sum(self.mc_ok),
            self.slack,
        )

    def line(self) -> str:
        """The finalist's figures on one line (the search's log)."""
        ok = ", ".join(f"{e} {n}/{self.draws}" for e, n in zip(self.surfaces, self.mc_ok))
        timely = ", ".join(f"{n}" for n in self.mc_timely)
        return (
            f"violation {self.violation:.3f}, timing slack {self.timing_slack:.2f}, Monte Carlo "
            f"settled without a bounce: {ok}; meeting every limit: {timely}; "
            f"map {self.score:3d}/{self.points}, linear loops stable: {self.stable}"
        )


def score_candidate(
    c: Candidate,
    base: cr.Scenario,
    ref: FiguresOfMerit,
    points: list[MapPoint],
    draws: int,
    seed: int,
    fig: FiguresOfMerit | None = None,
    spec: Spec = PROJECT,
) -> Scored:
    """`c` scored as a finalist: its nominal figures (`fig` when given), a Monte Carlo of
    `draws` noisy rigs per surface from `seed`, and the map."""
    s = base.replace(**c.controller())
    f = fig if fig is not None else evaluate_constraints(s, one(s), spec)[0]
    mc = monte_carlo(s, draws, seed, noise=True, spec=spec)
    mres = evaluate_map(base, {k: [v] for k, v in c.controller().items()}, points)
    ok = tuple(sum(g.bounce_free(e) for g in mc[e]) for e in spec.names)
    timely = tuple(sum(g.meets(e, ref) for g in mc[e]) for e in spec.names)
    return Scored(
        c,
        f.violation(ref),
        f.slack(ref),
        ok,
        timely,
        draws,
        int(mres.score[0]),
        bool((mres.radius < 1.0).all()),
        f.timing_slack(),
        len(points),
        spec.names,
        spec.hard_surfaces,
    )


#: Corner rigs of the Monte Carlo's spread, where a bounce comes first (a heavy link, a weak
#: amplifier, weak motion sensors); they are tried on the hard surfaces of the spec.
CORNERS = (
    {"inertia": 1.3, "amplifier_gain": 0.7},
    {"inertia": 1.3, "amplifier_gain": 0.7, "tachometer_gain": 0.7, "accelerometer_gain": 0.7},
    {"inertia": 1.2, "amplifier_gain": 0.8, "force_gain": 1.3},
)


def corner_score(base: cr.Scenario, grid: Grid, spec: Spec = PROJECT) -> npt.NDArray[np.int_]:
    """Per grid row, how many corner rigs (x surfaces) settle without a bounce: a cheap proxy,
    one untraced `sweep` per rig and surface over the whole product, for the Monte Carlo."""
    total = 0
    for env in spec.hard_surfaces:
        for rig in CORNERS:
            s = spec.on(base.replace(**{k: getattr(base, k) * x for k, x in rig.items()}), env)
            c = run_sweep(s, grid).columns
            total = total + ((c["verdict"] == "settled") & (c["bounces"] == 0)).astype(int)
    return np.asarray(total)


STABLE: dict[tuple[Any, ...], bool] = {}


def linear_loops_stable(base: cr.Scenario, c: Candidate, points: list[MapPoint]) -> bool:
    """The discrete force loop stable at every map point, with the transition's G_f (also
    times the stopped gain, where the loop-gain estimate is on) and with the post-contact one
    (the switch criterion does not enter the linear loop)."""
    stopped = c.stopped_gain if c.gain_window > 0 else 1.0
    law = (c.g_f(), c.g_a(), c.g_v(), c.post_contact_gain, stopped, repr(base), tuple(points))
    if law not in STABLE:
        s = base.replace(**c.controller())
        radius = max(worst_radius(at_point(s, p)) for p in points)
        STABLE[law] = radius < 1.0
    return STABLE[law]


def run_stage(
    name: str,
    axes: Axes,
    base: cr.Scenario,
    ref: FiguresOfMerit,
    points: list[MapPoint],
    finalists: int,
    draws: int,
    spec: Spec = PROJECT,
) -> list[Scored]:
    """Every candidate of the product on the nominal constraints; the `finalists` least
    violating (most slack among the feasible) through the reduced Monte Carlo and the map."""
    cands = candidates_of(axes)
    grid = grid_of(axes)
    figs = evaluate_constraints(base, grid, spec)
    viol = np.array([f.violation(ref) for f in figs])
    slack = np.array([f.slack(ref) for f in figs])
    timing = np.array([min(round(f.timing_slack(), 6), TIMING_MARGIN) for f in figs])
    corner = corner_score(base, grid, spec)
    # The finalists: least violation, then the most corner rigs settled without a bounce, then
    # the nominal timing margin up to `TIMING_MARGIN`, then most slack, among the candidates
    # whose linear loops are stable at every map point, at most `PER_LAW` switch criteria per
    # law.
    order: list[int] = []
    per_law: dict[tuple[Any, ...], int] = {}
    for i in np.lexsort((-slack, -timing, -corner, np.round(viol, 6))):
        c = cands[i]
        law = (c.g_f(), c.g_a(), c.g_v(), c.post_contact_gain, c.stopped_gain)
        if per_law.get(law, 0) >= PER_LAW or not linear_loops_stable(base, c, points):
            continue
        per_law[law] = per_law.get(law, 0) + 1
        order.append(i)
        if len(order) == finalists:
            break
    scored = [
        score_candidate(cands[i], base, ref, points, draws, MC_SELECT_SEED, figs[i], spec)
        for i in order
    ]
    feasible = int((viol == 0.0).sum())
    say(
        f"{name}: {len(cands)} candidates, {feasible} meet every constraint; {len(order)} finalists:"
    )
    for s in sorted(scored, key=Scored.key, reverse=True)[:3]:
        say(f"  {s.line()}")
        say(f"    {describe(s.cand)}")
    return scored


def describe(c: Candidate) -> str:
    """The candidate's laws as Scenario fields, on one line."""
    return (
        f"G_f = {c.g_f()}, G_a = {c.g_a()}, G_v = {c.g_v()}, "
        f"post_contact_gain = {c.post_contact_gain:.4g}, settle_dwell = {c.settle_dwell:g}, "
        f"settle_band = {c.settle_band:g}, gain_window = {c.gain_window:g}, "
        f"stopped_gain = {c.stopped_gain:.4g}"
    )


def pick(scored: list[Scored]) -> Scored:
    """The best finalist by `Scored.key`."""
    return max(scored, key=Scored.key)


def run_search(
    seed: int = SEED,
    quick: bool = False,
    *,
    budget: Budget | None = None,
    rig: cr.Scenario | None = None,
    spec: Spec = PROJECT,
    points: list[MapPoint] | None = None,
    anchors: tuple[Candidate, ...] = (ANCHOR,),
    incumbent: Candidate | None = INCUMBENT,
    echo: bool = True,
    progress: Callable[[str], None] | None = None,
) -> tuple[Scored, list[str]]:
    """The seeded search (a few minutes; `quick`: a smaller one, for a smoke test, or any
    `budget`): the best law found, scored, and the search's log (the lines it printed; `echo`:
    print them). The defaults are the project's: the preset's rig on steel, the paper's
    surfaces, the map of `map_points`, the earlier nominal optimum as the first start and the
    earlier preset beside the check's finalists; `progress` is called with each stage's name."""
    b = budget if budget is not None else (QUICK if quick else FULL)
    LOG.clear()
    ECHO[0] = echo
    try:
        return _search(seed, b, rig, spec, points, anchors, incumbent, progress)
    finally:
        ECHO[0] = True


def _search(
    seed: int,
    b: Budget,
    rig: cr.Scenario | None,
    spec: Spec,
    points: list[MapPoint] | None,
    anchors: tuple[Candidate, ...],
    incumbent: Candidate | None,
    progress: Callable[[str], None] | None,
) -> tuple[Scored, list[str]]:
    def stage(name: str) -> None:
        if progress is not None:
            progress(name)

    rng = np.random.default_rng(seed)
    base = search_base() if rig is None else rig
    # The loop-gain estimate's nominal values are the rig's (a candidate switches it on).
    base = base.replace(**estimate_nominals(base))
    ref = velocity_reference(None if rig is None else rig, spec)
    points = map_points(base) if points is None else points
    stage("stage 1")
    every = run_stage(
        "stage 1 (random product design)",
        random_axes(rng, *b.stage1),
        base,
        ref,
        points,
        b.finalists,
        b.draws,
        spec,
    )
    # Refine the best few distinct law triples of stage 1 separately (a multi-start: one
    # basin's bounce is a step the perturbations may not cross), and the nominal optimum of the
    # earlier, nominal-only search, so the search never ends below it.
    starts: list[Scored] = []
    laws: set[tuple[Any, ...]] = set()
    for a in anchors:
        anchor = score_candidate(a, base, ref, points, b.draws, MC_SELECT_SEED, spec=spec)
        say(f"anchor (the earlier nominal optimum): {anchor.line()}")
        every.append(anchor)
        starts.append(anchor)
        laws.add((a.g_f(), a.g_a(), a.g_v()))
    for s in sorted(every, key=Scored.key, reverse=True):
        triple = (s.cand.g_f(), s.cand.g_a(), s.cand.g_v())
        if triple not in laws:
            laws.add(triple)
            starts.append(s)
        if len(starts) == b.starts:
            break
    for k, best in enumerate(starts, 1):
        for n_stage, sigma in b.stages:
            if n_stage == 2 and b.scaled_stage:
                axes = scaled_grid(best.cand)
                name = f"start {k}, stage 2 (a grid of scaled gains and corners)"
            else:
                axes = around(rng, best.cand, b.around, sigma)
                name = f"start {k}, stage {n_stage} (around the best, sigma {sigma})"
            stage(f"start {k}, stage {n_stage}")
            scored = run_stage(name, axes, base, ref, points, b.finalists // 4, b.draws, spec)
            every += scored
            best = pick(scored + [best])
    # The check: the best few (distinct) finalists with the full Monte Carlo of the evaluation,
    # seeds as there, and the earlier preset beside them.
    stage("check")
    top: list[Scored] = []
    seen = set() if incumbent is None else {incumbent}
    for s in sorted(every, key=Scored.key, reverse=True):
        if s.cand not in seen:
            seen.add(s.cand)
            top.append(s)
        if len(top) == b.checked:
            break
    draws_full = b.check_draws
    checked = [score_candidate(s.cand, base, ref, points, draws_full, SEED, spec=spec) for s in top]
    say(
        f"check: the best {len(top)} finalists with {draws_full} draws per surface (the evaluation's seeds):"
    )
    for s in checked:
        say(f"  {s.line()}")
    if incumbent is not None:
        inc = score_candidate(incumbent, base, ref, points, draws_full, SEED, spec=spec)
        say(f"  the earlier preset (bounce-free, then the map): {inc.line()}")
        checked.append(inc)
    best = pick(checked)
    say(f"best (seed {seed}): {best.line()}")
    say(f"  {best.cand}")
    say(f"  {describe(best.cand)}")
    return best, list(LOG)
