"""The typed results of :func:`contact_rs.design.design` and :func:`contact_rs.design.evaluate`:
the law's nominal constraints, its maps against the rig's bound, its Monte Carlo over the rig's
spread, and the design (the law found, its search). Each has a readable ``repr``, ``to_rows()``
(a list of dicts, one per row, for pandas or polars) and ``to_table()`` (Markdown).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .candidates import Candidate
from .constraints import CONTROLLER, FiguresOfMerit, Spec
from .search import Scored
from .stability_map import MapPoint, MapResult, map_points
from .tables import fmt_s, map_text, table


def _pct(n: int, d: int) -> str:
    return f"{100 * n / d:.0f} %" if d else "-"


@dataclass(frozen=True)
class MapSpec:
    """A stability map: `nk` stiffnesses log-spaced over `k_range` (N/m) times `nz` damping
    ratios log-spaced over `zeta_range` (with the rig's tip mass). The default is the project's
    map (153 points); :meth:`held_out` is a map between its points."""

    nk: int = 17
    nz: int = 9
    k_range: tuple[float, float] = (1e3, 1e7)
    zeta_range: tuple[float, float] = (0.01, 0.5)

    @classmethod
    def held_out(cls) -> MapSpec:
        """The project's map shifted by half a grid step in both stiffness and damping: 16 x 8
        points, each between four of the project's, none of them on the project's map."""
        k = 10 ** (4 / 16 / 2)  # half of the 0.25-decade stiffness step
        z = 50 ** (1 / 8 / 2)  # half of the damping ratio's step (0.01 to 0.5 in 8 steps)
        return cls(16, 8, (1e3 * k, 1e7 / k), (0.01 * z, 0.5 / z))

    def points(self, rig: cr.Scenario) -> list[MapPoint]:
        """The map's points for `rig` (its tip mass sets the damping of each ratio)."""
        return map_points(rig, self.nk, self.nz, self.k_range, self.zeta_range)


@dataclass
class NominalReport:
    """The law's constrained figures on the nominal rig, against velocity feedback only
    (`reference`, the ratio constraints' reference)."""

    figures: FiguresOfMerit
    reference: FiguresOfMerit

    @property
    def failed(self) -> list[str]:
        """The constraints that do not hold, by name (empty: every one holds)."""
        return self.figures.failed(self.reference)

    @property
    def violation(self) -> float:
        """The sum of the relative constraint violations (0: every constraint holds)."""
        return self.figures.violation(self.reference)

    def to_rows(self) -> list[dict[str, Any]]:
        """One row per surface: verdict, bounces, settle and post times, oscillation, pulse."""
        f = self.figures
        rows = []
        for e in f.spec.names:
            rows.append(
                {
                    "surface": e,
                    "verdict": f.verdict[e],
                    "bounces": f.bounces[e],
                    "settle": f.settle[e],
                    "post": f.post[e],
                    "osc_rms": f.osc[e],
                    "osc_limit": f.spec.osc_ratio * self.reference.osc[e]
                    if e in f.spec.hard_surfaces
                    else None,
                    "pulse_deviation": f.pulse.get(e),
                    "pulse_limit": f.spec.pulse_ratio * self.reference.pulse[e]
                    if e in f.spec.pulse_surfaces
                    else None,
                    "meets": f.meets(e, self.reference),
                }
            )
        return rows

    def to_table(self) -> str:
        """The rows as a Markdown table, the limits beside the figures."""
        out = []
        for r in self.to_rows():
            osc = f"{r['osc_rms']:.3f} N" + (
                f" ({r['osc_limit']:.3f})" if r["osc_limit"] is not None else ""
            )
            pulse = (
                "-"
                if r["pulse_deviation"] is None
                else f"{r['pulse_deviation']:.2f} N ({r['pulse_limit']:.2f})"
            )
            out.append(
                [
                    r["surface"],
                    f"{r['verdict']}, {r['bounces']} b",
                    fmt_s(r["settle"]),
                    fmt_s(r["post"]),
                    osc,
                    pulse,
                    "yes" if r["meets"] else "no",
                ]
            )
        header = ["surface", "verdict", "settle", "post", "osc. rms (limit)", "pulse dev. (limit)"]
        return table([*header, "every limit"], out)

    def __repr__(self) -> str:
        failed = self.failed
        what = (
            "every constraint holds"
            if not failed
            else f"misses {len(failed)}: " + "; ".join(failed)
        )
        return f"NominalReport({what}; peak command {self.figures.command:.1f})"


#: The columns of a map's counts (:meth:`MapReport.cells`).
MAP_HEADER = [
    "map",
    "points",
    "settled without a bounce",
    "bounced",
    "linear loop unstable",
    "bound allows (1 kHz)",
    "settled without a bounce there",
]


@dataclass
class MapReport:
    """The law over one stability map, against the rig's bound where it is known: per point,
    the run's verdict and bounces and the worst spectral radius of its linear force loops;
    `possible` / `impossible`: where the bound (its class of command `bound_class`, by default
    ``"sampled"``: a 1 kHz command within the actuator's range) proves that some command keeps
    the tip on the surface / that none does (None: no bound); `other_bounds`: the same for more
    classes (such as ``"causal"``), by class."""

    name: str
    points: list[MapPoint]
    result: MapResult
    possible: npt.NDArray[np.bool_] | None = None
    impossible: npt.NDArray[np.bool_] | None = None
    bound_class: str | None = None
    other_bounds: dict[str, tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]] = field(
        default_factory=dict
    )

    @property
    def settled(self) -> npt.NDArray[np.bool_]:
        """Per point, settled without a bounce."""
        return np.asarray(self.result.settled_no_bounce[0], bool)

    @property
    def score(self) -> int:
        """The points settled without a bounce."""
        return int(self.settled.sum())

    @property
    def allowed(self) -> int | None:
        """The points where the bound allows a bounce-free contact (None: no bound)."""
        return None if self.possible is None else int(self.possible.sum())

    @property
    def at_allowed(self) -> int | None:
        """The points settled without a bounce among those the bound allows."""
        return None if self.possible is None else int((self.settled & self.possible).sum())

    @property
    def share(self) -> float | None:
        """The law's bounce-free share of the points the bound allows (None: no bound)."""
        if self.possible is None or not self.possible.any():
            return None
        return float((self.settled & self.possible).sum() / self.possible.sum())

    @property
    def stable(self) -> bool:
        """Whether every linear force loop is stable at every point."""
        return bool((self.result.radius[0] < 1.0).all())

    def to_rows(self) -> list[dict[str, Any]]:
        """One row per point: k_e, zeta, b_e, verdict, bounces, settled without a bounce, the
        worst spectral radius and the bound's verdict (possible / impossible / undecided)."""
        rows = []
        for j, p in enumerate(self.points):
            bound = None
            if self.possible is not None and self.impossible is not None:
                bound = (
                    "possible"
                    if self.possible[j]
                    else "impossible"
                    if self.impossible[j]
                    else "undecided"
                )
            rows.append(
                {
                    "k_e": p.k_e,
                    "zeta": p.zeta,
                    "b_e": p.b_e,
                    "verdict": str(self.result.verdicts[0, j]),
                    "bounces": int(self.result.bounces[0, j]),
                    "truth_bounces": None
                    if self.result.truth_bounces is None
                    else int(self.result.truth_bounces[0, j]),
                    "settled_no_bounce": bool(self.settled[j]),
                    "radius": float(self.result.radius[0, j]),
                    "bound": bound,
                }
            )
        return rows

    def to_table(self) -> str:
        """The map's counts as a Markdown table (one row)."""
        return table(self.header(), [self.cells()])

    def header(self) -> list[str]:
        """The columns of :meth:`cells` (:data:`MAP_HEADER`, and the truth's count when the
        sweep reports the plant's own contact state)."""
        head = list(MAP_HEADER)
        if self.result.truth_bounces is not None:
            head = [
                *head[:3],
                "bounced (samples)",
                "bounced between samples only (truth)",
                *head[4:],
            ]
        if self.bound_class not in (None, "sampled"):
            head[-2] = f"bound allows ({self.bound_class})"
        for cls in self.other_bounds:
            head += [f"bound allows ({cls})", "settled without a bounce there"]
        return head

    def cells(self) -> list[str]:
        """The map's counts, the cells of one row of :data:`MAP_HEADER`."""
        n = len(self.points)
        bounced = self.result.bounces[0] > 0
        cells = [
            self.name,
            f"{n}",
            f"{self.score} ({_pct(self.score, n)})",
            f"{int(bounced.sum())}",
        ]
        if self.result.truth_bounces is not None:
            cells.append(f"{int(((self.result.truth_bounces[0] > 0) & ~bounced).sum())}")
        cells.append(f"{int((self.result.radius[0] >= 1.0).sum())}")
        if self.possible is None:
            cells += ["-", "-"]
        else:
            allowed, at = int(self.allowed or 0), int(self.at_allowed or 0)
            cells += [f"{allowed}", f"{at} ({_pct(at, allowed)})"]
        for possible, _ in self.other_bounds.values():
            allowed, at = int(possible.sum()), int((self.settled & possible).sum())
            cells += [f"{allowed}", f"{at} ({_pct(at, allowed)})"]
        return cells

    def grid(self) -> str:
        """The map as text: one row per damping ratio, one column per stiffness (`S`/`O`/`D`:
        settled, oscillating, diverging without a bounce; `b`: bounced; `*`: unstable loop)."""
        return map_text(self.result, self.points)

    def __repr__(self) -> str:
        n = len(self.points)
        text = f"MapReport({self.name!r}, {n} points: settled without a bounce at {self.score} ({_pct(self.score, n)})"
        if self.possible is not None:
            allowed, at = int(self.allowed or 0), int(self.at_allowed or 0)
            text += f"; the bound allows {allowed}, the law settles bounce-free at {at} of them ({_pct(at, allowed)})"
        return text + ")"


@dataclass
class MonteCarloReport:
    """The law over `draws` rigs per surface, each scaling the inertia, the amplifier gain and
    the sensor gains by an independent factor in [0.7, 1.3] (`noise`: sensor noise on); the
    figures of every draw, judged against `reference`."""

    draws: int
    seed: int
    noise: bool
    figures: dict[str, list[FiguresOfMerit]]
    reference: FiguresOfMerit

    def counts(self, surface: str) -> dict[str, int]:
        """The draws on `surface` settled without a bounce the samples see; settled without a
        bounce on the plant's own count (its truth, between the samples too); also within the
        settle limit; switched to post-contact within the post limit; meeting every limit. The
        last three count the truth's bounces."""
        figs = self.figures[surface]
        ref = self.reference
        sampled = [f.verdict[surface] == "settled" and f.bounces[surface] == 0 for f in figs]
        ok = [f.bounce_free(surface) for f in figs]
        spec = figs[0].spec if figs else None
        settle_max = spec.settle_max if spec else math.inf
        post_max = spec.post_max if spec else math.inf
        return {
            "bounce_free": sum(sampled),
            "bounce_free_truth": sum(ok),
            "in_time": sum(a and f.settle[surface] <= settle_max for a, f in zip(ok, figs)),
            "post_in_time": sum(f.post[surface] <= post_max for f in figs),
            "every_limit": sum(f.meets(surface, ref) for f in figs),
        }

    def to_rows(self) -> list[dict[str, Any]]:
        """One row per surface: the draws and the counts of :meth:`counts`, the median and
        worst settle times, the most bounces (the samples' and the truth's)."""
        rows = []
        for e, figs in self.figures.items():
            settle = np.array([f.settle[e] for f in figs])
            rows.append(
                {
                    "surface": e,
                    "draws": len(figs),
                    **self.counts(e),
                    "settle_median": float(np.median(settle)),
                    "settle_worst": float(np.max(settle)),
                    "most_bounces": int(max(f.bounces[e] for f in figs)),
                    "most_bounces_truth": int(max(f.lost(e) for f in figs)),
                }
            )
        return rows

    def to_table(self) -> str:
        """The rows as a Markdown table."""
        out = []
        for r in self.to_rows():
            n = r["draws"]
            out.append(
                [
                    r["surface"],
                    f"{r['bounce_free']}/{n}",
                    f"{r['bounce_free_truth']}/{n}",
                    f"{r['in_time']}/{n}",
                    f"{r['post_in_time']}/{n}",
                    f"{r['every_limit']}/{n}",
                    f"{fmt_s(r['settle_median'])} / {fmt_s(r['settle_worst'])}",
                    f"{r['most_bounces']} / {r['most_bounces_truth']}",
                ]
            )
        header = [
            "surface",
            "settled, no bounce (samples)",
            "... (truth)",
            "... in time",
            "post-contact in time",
            "every limit",
            "settle median / worst",
            "most bounces (samples / truth)",
        ]
        return table(header, out)

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{e} {self.counts(e)['bounce_free_truth']}/{len(f)}" for e, f in self.figures.items()
        )
        noise = "noise on" if self.noise else "no noise"
        return f"MonteCarloReport({self.draws} draws per surface, {noise}, seed {self.seed}: settled without a bounce {parts})"


@dataclass
class Evaluation:
    """A law judged on a rig: its nominal constraints, its maps (by name: ``"map"``, and
    ``"held-out"`` when asked for) against the bound, and its Monte Carlo."""

    law: cr.Scenario
    spec: Spec
    nominal: NominalReport
    maps: dict[str, MapReport]
    monte_carlo: MonteCarloReport | None

    @property
    def map(self) -> MapReport:
        """The first map (the one asked for with ``map=``)."""
        return next(iter(self.maps.values()))

    def to_table(self) -> str:
        """The nominal constraints, the maps and the Monte Carlo, as Markdown tables."""
        parts = [self.nominal.to_table(), self.maps_table()]
        if self.monte_carlo is not None:
            parts.append(self.monte_carlo.to_table())
        return "\n\n".join(parts)

    def maps_table(self) -> str:
        """Every map's counts, one row each, as a Markdown table."""
        maps = list(self.maps.values())
        return table(maps[0].header(), [m.cells() for m in maps])

    def __repr__(self) -> str:
        lines = [f"Evaluation of a law on {', '.join(self.spec.names)}:", f"  {self.nominal!r}"]
        lines += [f"  {m!r}" for m in self.maps.values()]
        if self.monte_carlo is not None:
            lines.append(f"  {self.monte_carlo!r}")
        return "\n".join(lines)


@dataclass
class Design:
    """The law a search found for a rig: `law` (the rig with the law's controller), the
    candidate, its search log, and (unless the design skipped it) its :class:`Evaluation`."""

    law: cr.Scenario
    candidate: Candidate
    log: list[str]
    evaluation: Evaluation | None = None
    score: Scored | None = field(default=None, repr=False)  # the search's figures of the law

    @property
    def fields(self) -> dict[str, Any]:
        """The law as Scenario fields (the controller's: laws, switch, command range)."""
        return {k: getattr(self.law, k) for k in CONTROLLER}

    def to_rows(self) -> list[dict[str, Any]]:
        """One row per controller field: its name and value."""
        return [{"field": k, "value": v} for k, v in self.fields.items()]

    def to_table(self) -> str:
        """The law's fields, then its evaluation, as Markdown tables."""
        text = table(["field", "value"], [[f"`{k}`", f"`{v!r}`"] for k, v in self.fields.items()])
        if self.evaluation is not None:
            text += "\n\n" + self.evaluation.to_table()
        return text

    def __repr__(self) -> str:
        c = self.candidate
        law = (
            f"G_f = {c.g_f()}, G_a = {c.g_a()}, G_v = {c.g_v()}, post_contact_gain = "
            f"{c.post_contact_gain:.4g}, settle_dwell = {c.settle_dwell:g}, settle_band = "
            f"{c.settle_band:g}, gain_window = {c.gain_window:g}, stopped_gain = "
            f"{c.stopped_gain:.4g}"
        )
        text = f"Design({law})"
        if self.evaluation is not None:
            text += "\n" + repr(self.evaluation)
        return text
