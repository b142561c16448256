"""The stability map: the rig in contact with a grid of Kelvin-Voigt surfaces (stiffness x
damping ratio, as ``examples/stability_map.rs`` builds it), each point one impact run.

:func:`map_points` lays the grid out for a rig, :func:`at_point` puts a scenario on one point
(its sub-steps raised for the stiffness), and :func:`evaluate_map` runs every candidate of a
grid at every point, with the worst spectral radius of its linear force loops there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .._map import MapPoint as MapPoint
from .._map import at_point as at_point
from .._map import map_points as map_points
from .._map import substeps_for as substeps_for
from .sweeps import Grid, run_sweep


def post_contact_view(s: cr.Scenario) -> cr.Scenario:
    """The same scenario with the post-contact factor folded into G_f, for the linear loop."""
    num, den = s.g_f
    return s.replace(g_f=(tuple(x * s.post_contact_gain for x in num), den))


def stopped_view(s: cr.Scenario) -> cr.Scenario:
    """The same scenario with the transition's factor where the loop-gain estimate's window saw
    the tip stop (`stopped_gain`) folded into G_f, for the linear loop (the scenario itself
    when the estimate is off)."""
    if s.gain_window <= 0 or s.loop_gain <= 0 or s.stopped_gain == 1.0:
        return s
    num, den = s.g_f
    return s.replace(g_f=(tuple(x * s.stopped_gain for x in num), den))


def views(s: cr.Scenario) -> tuple[cr.Scenario, ...]:
    """The scenario's linear force loops: the transition's G_f, the one where the window saw
    the tip stop, and the post-contact one."""
    return (s, stopped_view(s), post_contact_view(s))


def worst_radius(s: cr.Scenario) -> float:
    """The largest spectral radius of the scenario's linear force loops (`views`; inf where one
    has none)."""
    r = [cr.spectral_radius(v, "force") for v in views(s)]
    return max(x if x is not None else math.inf for x in r)


@dataclass
class MapResult:
    """Every candidate (rows) at every map point (columns): settled without a bounce, the
    bounces the samples see, the verdicts' one-letter codes, the worst spectral radius of the
    transition's and the post-contact's linear force loops, and, where the sweep reports it,
    the plant's own count of contacts lost (`truth_bounces`, between samples too). With the
    truth, "without a bounce" means neither count saw one."""

    settled_no_bounce: npt.NDArray[np.bool_]
    bounces: npt.NDArray[Any]
    verdicts: npt.NDArray[np.str_]
    radius: npt.NDArray[np.float64]
    truth_bounces: npt.NDArray[Any] | None = None

    @property
    def score(self) -> npt.NDArray[np.int_]:
        """Per candidate, the points settled without a bounce."""
        return self.settled_no_bounce.sum(axis=1)  # type: ignore[no-any-return]


def evaluate_map(base: cr.Scenario, grid: Grid, points: list[MapPoint]) -> MapResult:
    """Every grid candidate at every map point: one `sweep` per point over the candidates."""
    cols = []
    for p in points:
        c = run_sweep(at_point(base, p), grid).columns
        cols.append(c)
    n = len(cols[0]["verdict"])
    ok = np.stack([(c["verdict"] == "settled") & (c["bounces"] == 0) for c in cols], axis=1)
    bounces = np.stack([c["bounces"] for c in cols], axis=1)
    truth = None
    if all("truth_bounces" in c for c in cols):
        truth = np.stack([np.asarray(c["truth_bounces"]) for c in cols], axis=1)
        ok = ok & (truth == 0)
    verdicts = np.stack([np.array([v[0].upper() for v in c["verdict"]]) for c in cols], axis=1)
    radius = np.zeros((n, len(points)))
    # The linear loops need the candidate scenarios: rebuild them from the grid order.
    res = run_sweep(base.replace(duration=1e-3), grid)
    for i in range(n):
        s = res.scenario(i).replace(duration=base.duration)
        for j, p in enumerate(points):
            radius[i, j] = worst_radius(at_point(s, p))
    return MapResult(ok, bounces, verdicts, radius, truth)
