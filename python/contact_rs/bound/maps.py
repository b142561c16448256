"""The bound of a set of surfaces for a rig, as a tool can call it: :func:`classify` decides at
every point whether a command of the class keeps the tip on the surface after the impact, and
returns a :class:`BoundMap` of typed verdicts with their certificates and witnesses.

>>> import contact_rs as cr
>>> from contact_rs import bound
>>> m = bound.classify(cr.Scenario.robust("steel"), [(1e3, 0.5), (1e7, 0.01)], "causal")
>>> [p.status for p in m.points]
['possible', 'impossible']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from .. import Scenario
from .certificates import certificate_gap
from .classes import Spec, Verdict, approach, s0_of, tier, tiers
from .errors import argument_error
from .model import Contact, MapPoint, Rig, map_points
from .programs import (
    horizon_cells_causal,
    horizon_cells_continuous,
    horizon_cells_sampled,
    horizon_constant,
)

CommandClass = Literal["any", "sampled", "causal"]
#: The classes of command :func:`classify` knows, from the largest to the smallest.
COMMAND_CLASSES: tuple[CommandClass, ...] = ("any", "sampled", "causal")
Status = Literal["possible", "impossible", "undecided"]


@dataclass(frozen=True)
class Certificate:
    """A Farkas certificate: nonnegative ``weights`` on the constraints ``x(t_i) >= 0`` at
    ``times`` (s after the impact) whose combination no command of the class meets; ``gap``
    (impact amplitudes, positive) is by how much, as numpy checks it apart from the solver.
    ``found_in``: the class it was proved in (``"any"``, ``"sampled"`` or ``"causal"``; a
    larger class's certificate holds in every class it contains)."""

    times: np.ndarray
    weights: np.ndarray
    gap: float
    found_in: str


@dataclass(frozen=True)
class Witness:
    """A command that keeps the tip on the surface in the unilateral model: ``force`` (N at
    the tip, into the surface) on each cell between consecutive ``edges`` (s after the impact),
    the last held for ever; ``margin`` the linear program's margin in impact amplitudes;
    ``found_in`` the class it was found in (``"constant"``: one command over the whole
    horizon, a witness in every class; ``"any"``, ``"sampled"``, ``"causal"``)."""

    edges: np.ndarray
    force: np.ndarray
    margin: float
    found_in: str


@dataclass(frozen=True)
class PointBound:
    """The verdict at one surface: ``possible`` (a :class:`Witness`), ``impossible`` (a
    :class:`Certificate`) or ``undecided`` (neither)."""

    k_e: float
    b_e: float
    status: Status
    certificate: Certificate | None
    witness: Witness | None


@dataclass(frozen=True)
class BoundMap:
    """The verdicts of one class of command over a set of surfaces, in their order.

    ``dt`` and ``s0`` (s) are the sample period and the time from the impact to the first
    sample in contact of the sampled classes (None for ``"any"``); ``held_force`` (N) the
    causal class's command before that sample (the approach's), else None."""

    command_class: CommandClass
    limit: float
    dt: float | None
    s0: float | None
    held_force: float | None
    points: tuple[PointBound, ...]

    def _is(self, status: Status) -> np.ndarray:
        return np.array([p.status == status for p in self.points], dtype=bool)

    @property
    def possible(self) -> np.ndarray:
        """Per point: a bounce-free contact is possible (bool array)."""
        return self._is("possible")

    @property
    def impossible(self) -> np.ndarray:
        """Per point: no command of the class avoids a bounce (bool array)."""
        return self._is("impossible")

    @property
    def undecided(self) -> np.ndarray:
        """Per point: neither proved (bool array)."""
        return self._is("undecided")

    def counts(self) -> dict[Status, int]:
        """How many points have each status."""
        return {
            "possible": int(self.possible.sum()),
            "impossible": int(self.impossible.sum()),
            "undecided": int(self.undecided.sum()),
        }


def _surfaces(points: Any, rig: Scenario) -> list[tuple[float, float]]:
    """``points`` as (k_e, b_e) pairs: objects with ``k_e`` and ``b_e`` (a :class:`MapPoint`)
    or pairs of numbers; None: the map's points on the rig."""
    if points is None:
        return [(p.k_e, p.b_e) for p in map_points(rig)]
    if isinstance(points, str | bytes) or not isinstance(points, Sequence | np.ndarray):
        raise argument_error(
            "points",
            points,
            f"points must be a sequence of map points or (k_e, b_e) pairs, got {type(points).__name__}",
            kind="type",
        )
    out = []
    for j, p in enumerate(points):
        if hasattr(p, "k_e") and hasattr(p, "b_e"):
            k, b = p.k_e, p.b_e
        else:
            try:
                k, b = p
            except (TypeError, ValueError):
                raise argument_error(
                    "points",
                    p,
                    f"points[{j}] must be a map point or a (k_e, b_e) pair, got {p!r}",
                    kind="type",
                ) from None
        for name, x in (("k_e", k), ("b_e", b)):
            if isinstance(x, bool) or not isinstance(x, int | float | np.floating | np.integer):
                raise argument_error(
                    "points", p, f"points[{j}].{name} must be a real number, got {x!r}", "type"
                )
        k, b = float(k), float(b)
        if not (math.isfinite(k) and k > 0):
            raise argument_error(
                "points", p, f"points[{j}].k_e must be positive and finite, got {k}"
            )
        if not (math.isfinite(b) and b >= 0):
            raise argument_error(
                "points", p, f"points[{j}].b_e must be nonnegative and finite, got {b}"
            )
        out.append((k, b))
    return out


def classify(
    rig: Scenario,
    points: Sequence[MapPoint] | Sequence[tuple[float, float]] | None = None,
    command_class: CommandClass = "causal",
    *,
    limit: float = 1.0,
    s0: float | None = None,
    progress: bool | None = None,
) -> BoundMap:
    """Whether any command of ``command_class`` within ``rig``'s actuator range (scaled by
    ``limit``) keeps the tip on the surface after an impact at ``rig.approach_speed``, at each
    of ``points`` (map points, or ``(k_e, b_e)`` pairs in N/m and N s/m; None: the stability
    map's 153 points on the rig).

    The classes: ``"any"``, any command signal from the instant of impact (an oracle that
    knows the surface); ``"sampled"``, a zero-order hold at ``rig.dt`` whose first sample in
    contact comes ``s0`` after the impact, the command before it free within the range;
    ``"causal"``, the same with the command before that first sample the approach's (read
    from a contact_rs run of ``rig``; before contact every surface gives the same
    measurements), surface-aware from that sample on (an upper bound for every causal law).
    ``s0`` defaults to the phase of ``rig``'s own run. ``progress``: a bar on stderr (default:
    when stderr is a terminal; needs tqdm).

    Raises a :class:`~contact_rs.ConfigError` (a ``ValueError``) naming the bad argument:
    ``rig``, ``points``, ``command_class``, ``limit`` or ``s0``; a point whose contact is at or
    past critical damping names ``b_e``.
    """
    if not isinstance(rig, Scenario):
        raise argument_error(
            "rig", rig, f"rig must be a contact_rs.Scenario, got {type(rig).__name__}", "type"
        )
    if command_class not in COMMAND_CLASSES:
        raise argument_error(
            "command_class",
            command_class,
            f"command_class must be one of {', '.join(COMMAND_CLASSES)}, got {command_class!r}",
            "name",
        )
    surfaces = _surfaces(points, rig)
    r = Rig.of(rig, limit)
    dt = rig.dt
    held: float | None = None
    phase: float | None = None
    if command_class != "any":
        if s0 is not None:
            if isinstance(s0, bool) or not isinstance(s0, int | float) or not 0 <= s0 < dt:
                raise argument_error("s0", s0, f"s0 must be in [0, dt = {dt}) s, got {s0!r}")
            phase = float(s0)
        if command_class == "causal" or phase is None:
            a = approach(rig)
            if phase is None:
                phase = s0_of(a.t_impact, dt)
            if command_class == "causal":
                held = min(max(a.force, r.f_lo), r.f_hi)
    cs = [Contact(k, b, r) for k, b in surfaces]
    for c in cs:
        c.wd  # noqa: B018  (refuses an overdamped contact, naming b_e)
    # The classes nest as in the document's table: a constant command's witnesses hold in
    # every class, (a)'s certificates in the sampled ones, (b)'s in the causal one.
    const = tiers([Spec("constant", horizon_constant, cs)], False, progress)[0]
    found = tier("any", horizon_cells_continuous, cs, (const,), progress=progress)
    if command_class != "any":
        assert phase is not None
        s = phase
        found = tier(
            "sampled",
            lambda c: horizon_cells_sampled(c, dt, s),
            cs,
            (const,),
            (found,),
            progress=progress,
        )
    if command_class == "causal":
        assert held is not None
        f = held
        found = tier(
            "causal",
            lambda c: horizon_cells_causal(c, dt, s, f),
            cs,
            (),
            (found,),
            progress=progress,
        )
    return BoundMap(
        command_class,
        float(limit),
        None if command_class == "any" else dt,
        phase,
        held,
        tuple(_point(k, b, v) for (k, b), v in zip(surfaces, found.verdicts)),
    )


def _point(k: float, b: float, v: Verdict) -> PointBound:
    p = v.problem
    if v.feasible is True and v.command is not None and p is not None:
        w = Witness(
            p.edges.copy(), np.asarray(v.command, float).copy(), float(v.margin), v.found_in
        )
        return PointBound(k, b, "possible", None, w)
    if v.feasible is False and v.certificate is not None and p is not None:
        y = v.certificate
        c = Certificate(p.times.copy(), y.copy(), float(certificate_gap(p, y)), v.found_in)
        return PointBound(k, b, "impossible", c, None)
    return PointBound(k, b, "undecided", None, None)
