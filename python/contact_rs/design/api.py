"""The design tool a user points at a rig: :func:`design` searches the law families for the
rig and a set of surfaces and returns the law with its :class:`~.results.Evaluation`;
:func:`evaluate` judges any law (a configured :class:`contact_rs.Scenario`) the same way: its
nominal constraints, its map (and a held-out map) against the rig's bound, its Monte Carlo.

>>> import contact_rs as cr
>>> from contact_rs import design as crd
>>> ev = crd.evaluate(cr.Scenario.robust("steel"), map=crd.MapSpec(3, 2), draws=4,
...                   bound=False, progress=False)
>>> ev.map.score <= 6
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from typing import Any

import contact_rs as cr

from ..exceptions import FieldTypeError, NotPositiveError, OutOfRangeError, UnknownNameError
from . import _bound
from .candidates import ANCHOR, Candidate, estimate_nominals
from .constraints import (
    COMMAND_LIMIT,
    HARD_SURFACES,
    PROJECT,
    PULSE_SURFACES,
    SURFACES,
    Spec,
    evaluate_constraints,
    velocity_reference,
)
from .montecarlo import MC_DRAWS, SEED, monte_carlo
from .results import Design, Evaluation, MapReport, MapSpec, MonteCarloReport, NominalReport
from .search import FULL, QUICK, TINY, Budget, run_search
from .stability_map import MapPoint, evaluate_map
from .sweeps import bar_enabled, one, track, using

#: The budgets of :func:`design` by name.
BUDGETS = {"full": FULL, "quick": QUICK, "tiny": TINY}
#: The bound's classes of command (``bound=``; True is ``"sampled"``).
BOUND_CLASSES = ("any", "sampled", "causal")
#: Surfaces at least this stiff (N/m) carry the contact oscillation's limit, by default.
HARD_STIFFNESS = 1e3

Surfaces = Spec | Sequence[str] | Mapping[str, Mapping[str, Any]] | None
Map = MapSpec | Sequence[MapPoint] | None


def _bad(cls: type[Exception], argument: str, value: Any, message: str) -> Exception:
    """`cls(message)` naming `argument` (its ``field`` and ``value``, as contact_rs's errors)."""
    err = cls(f"{argument}: {message}")
    err.field, err.value = argument, value  # type: ignore[attr-defined]
    return err


def _check_rig(rig: Any, argument: str) -> cr.Scenario:
    if not isinstance(rig, cr.Scenario):
        raise _bad(
            FieldTypeError, argument, rig, f"a contact_rs.Scenario, got {type(rig).__name__}"
        )
    try:
        rig.validate()
    except cr.ConfigError as e:
        raise _bad(type(e), argument, rig, f"{e}") from e
    return rig


def spec_of(surfaces: Surfaces, rig: cr.Scenario | None = None) -> Spec:
    """The :class:`~.constraints.Spec` of a `surfaces` argument: None (the paper's sponge,
    cardboard and steel, the project's limits); a Spec as it is; names of the paper's surfaces;
    or a mapping of names to Scenario fields (``{"foam": {"k_e": 800.0, "b_e": 1.5}}``), where
    the pulse limit applies on every surface and the oscillation limit on those of at least
    `HARD_STIFFNESS`. The command limit is the rig's command range."""
    if surfaces is None:
        spec = PROJECT
    elif isinstance(surfaces, Spec):
        return surfaces
    elif isinstance(surfaces, Mapping):
        fields: dict[str, dict[str, Any]] = {}
        for name, f in surfaces.items():
            if not isinstance(name, str) or not isinstance(f, Mapping):
                raise _bad(
                    FieldTypeError,
                    "surfaces",
                    surfaces,
                    "a mapping of surface names to Scenario fields",
                )
            unknown = set(f) - set(cr.Scenario.fields())
            if unknown:
                raise _bad(
                    UnknownNameError,
                    "surfaces",
                    surfaces,
                    f"{name!r} sets unknown fields {sorted(unknown)}",
                )
            fields[name] = dict(f)
        if not fields:
            raise _bad(NotPositiveError, "surfaces", surfaces, "no surface given")
        probe = cr.Scenario.robust("steel")
        hard = tuple(n for n, f in fields.items() if probe.replace(**f).k_e >= HARD_STIFFNESS)
        spec = Spec(fields, pulse_surfaces=tuple(fields), hard_surfaces=hard)
    elif isinstance(surfaces, Sequence) and not isinstance(surfaces, str):
        names = list(surfaces)
        if not names:
            raise _bad(NotPositiveError, "surfaces", surfaces, "no surface given")
        bad = [n for n in names if n not in SURFACES]
        if bad:
            raise _bad(
                UnknownNameError,
                "surfaces",
                surfaces,
                f"unknown surfaces {bad} (the named ones are {', '.join(SURFACES)}; give others "
                "as a mapping of names to Scenario fields)",
            )
        spec = Spec(
            {n: {"environment": n} for n in names},
            pulse_surfaces=tuple(n for n in PULSE_SURFACES if n in names),
            hard_surfaces=tuple(n for n in HARD_SURFACES if n in names),
        )
    else:
        raise _bad(
            FieldTypeError,
            "surfaces",
            surfaces,
            "None, a Spec, surface names or a mapping of names to Scenario fields",
        )
    if rig is not None:
        limit = max(abs(rig.command_min), abs(rig.command_max))
        limit = limit if math.isfinite(limit) else COMMAND_LIMIT
        if limit != spec.command_limit:
            spec = Spec(
                spec.surfaces,
                spec.pulse_surfaces,
                spec.hard_surfaces,
                spec.settle_max,
                spec.post_max,
                spec.pulse_ratio,
                spec.osc_ratio,
                limit,
            )
    return spec


def _checked_spec(surfaces: Surfaces, rig: cr.Scenario) -> Spec:
    """:func:`spec_of` with every surface's scenario on `rig` validated, an invalid one
    refused as the argument `surfaces`."""
    spec = spec_of(surfaces, rig)
    for name in spec.names:
        try:
            spec.on(rig, name).validate()
        except cr.ConfigError as e:
            raise _bad(type(e), "surfaces", surfaces, f"{name!r}: {e}") from e
    return spec


def _points(m: Map, rig: cr.Scenario, argument: str) -> list[MapPoint]:
    if m is None:
        return MapSpec().points(rig)
    if isinstance(m, MapSpec):
        if m.nk < 1 or m.nz < 1:
            raise _bad(NotPositiveError, argument, m, "a map needs at least one point")
        for lo, hi in (m.k_range, m.zeta_range):
            if not (0 < lo <= hi and math.isfinite(hi)):
                raise _bad(OutOfRangeError, argument, m, f"range ({lo}, {hi}) is not 0 < lo <= hi")
        if m.zeta_range[1] >= 1.0:
            raise _bad(OutOfRangeError, argument, m, "damping ratios must be below 1")
        return m.points(rig)
    pts = list(m)
    if not pts or not all(isinstance(p, MapPoint) for p in pts):
        raise _bad(FieldTypeError, argument, m, "a MapSpec or a non-empty sequence of MapPoints")
    return pts


def _positive_int(value: Any, argument: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _bad(FieldTypeError, argument, value, f"an integer, got {type(value).__name__}")
    if value < 1:
        raise _bad(NotPositiveError, argument, value, f"at least 1, got {value}")
    return value


def _seed(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _bad(FieldTypeError, "seed", value, f"an integer, got {type(value).__name__}")
    if value < 0:
        raise _bad(OutOfRangeError, "seed", value, f"at least 0, got {value}")
    return value


def _executor(value: Any) -> Executor | None:
    if value is not None and not isinstance(value, Executor):
        raise _bad(
            FieldTypeError,
            "executor",
            value,
            f"a concurrent.futures.Executor or None, got {type(value).__name__}",
        )
    return value


def _map_report(
    name: str,
    law: cr.Scenario,
    points: list[MapPoint],
    classes: tuple[str, ...],
    progress: bool,
) -> MapReport:
    with track(f"{name} ({len(points)} points)", len(points) + 1, progress):
        result = evaluate_map(law, one(law), points)
    found = {}
    for kind in classes:
        got = _bound.sampled_bound(law, points, kind, progress and bar_enabled(progress))
        if got is not None:
            found[kind] = got
    if not found:
        return MapReport(name, points, result)
    first, *rest = found
    possible, impossible = found[first]
    return MapReport(name, points, result, possible, impossible, first, {k: found[k] for k in rest})


def _bound_classes(bound: Any) -> tuple[str, ...]:
    """The bound's classes of command a `bound` argument asks for (the first scores)."""
    if bound is True:
        return ("sampled",)
    if bound is False:
        return ()
    classes = (bound,) if isinstance(bound, str) else bound
    if (
        not isinstance(classes, Sequence)
        or not classes
        or any(c not in BOUND_CLASSES for c in classes)
    ):
        raise _bad(
            UnknownNameError,
            "bound",
            bound,
            f"True, False, or one or more of {', '.join(BOUND_CLASSES)}",
        )
    return tuple(classes)


def evaluate(
    law: cr.Scenario,
    surfaces: Surfaces = None,
    *,
    map: Map = None,
    held_out: Map = None,
    draws: int = MC_DRAWS,
    seed: int = SEED,
    noise: bool = True,
    bound: bool | str | Sequence[str] = True,
    executor: Executor | None = None,
    progress: bool = True,
) -> Evaluation:
    """`law` (a Scenario: the rig with its controller) judged on `surfaces` (see
    :func:`spec_of`; default the paper's three): its nominal constraints against velocity
    feedback only on the same rig, its map (`map`: a :class:`~.results.MapSpec` or points;
    default the project's 153) and, if asked, a `held_out` map, each against the rig's 1 kHz
    bound (`bound`: the bound's class of command, ``"sampled"`` for True, ``"causal"``, ``"any"``,
    or several, the first scoring; False: none; needs scipy), and its Monte Carlo of `draws` rigs per surface from `seed`
    (`noise`: sensor noise on; `draws=0` skips it). The untraced sweeps run on `executor` when
    given; `progress` shows tqdm bars on stderr (only on a terminal). Errors are
    ``ValueError`` subclasses naming the argument."""
    law = _check_rig(law, "law")
    spec = _checked_spec(surfaces, law)
    points = _points(map, law, "map")
    held = None if held_out is None else _points(held_out, law, "held_out")
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 0:
        raise _bad(NotPositiveError, "draws", draws, f"a count of at least 0, got {draws!r}")
    seed = _seed(seed)
    executor = _executor(executor)
    classes = _bound_classes(bound)
    with using(executor):
        with track("constraints", 2 * (len(spec.names) + len(spec.pulse_surfaces)), progress):
            ref = velocity_reference(law, spec)
            figs = evaluate_constraints(law, one(law), spec)[0]
        nominal = NominalReport(figs, ref)
        maps = {"map": _map_report("map", law, points, classes, progress)}
        if held is not None:
            maps["held-out"] = _map_report("held-out", law, held, classes, progress)
        mc = None
        if draws:
            total = draws * (len(spec.names) + len(spec.pulse_surfaces))
            with track(f"Monte Carlo ({draws} draws per surface)", total, progress):
                runs = monte_carlo(law, draws, seed, noise=noise, spec=spec)
            mc = MonteCarloReport(draws, seed, noise, runs, ref)
    return Evaluation(law, spec, nominal, maps, mc)


def design(
    rig: cr.Scenario,
    surfaces: Surfaces = None,
    *,
    map: Map = None,
    held_out: Map = None,
    seed: int = SEED,
    budget: str | Budget = "full",
    draws: int = MC_DRAWS,
    anchors: Sequence[Candidate] = (ANCHOR,),
    incumbent: Candidate | None = None,
    evaluate_law: bool = True,
    bound: bool | str | Sequence[str] = True,
    executor: Executor | None = None,
    progress: bool = True,
    verbose: bool = False,
) -> Design:
    """A law for `rig` (a Scenario: its inertia, link, amplifier, sensors, command range and
    approach; its controller is replaced) on `surfaces` (see :func:`spec_of`): the seeded search
    of docs/robust-law.md over the law families (`budget`: ``"full"``, minutes; ``"quick"``;
    ``"tiny"``, seconds on a small map; or a :class:`~.search.Budget`), scored on `map`, started
    from `anchors` (default the project's earlier nominal optimum) with `incumbent` checked
    beside the finalists, then (`evaluate_law`) the law's :func:`evaluate` with `draws` Monte
    Carlo draws per surface and the `held_out` map. The same `seed` gives the same law.
    `verbose` prints the search's log as it goes (``Design.log`` keeps it)."""
    rig = _check_rig(rig, "rig")
    spec = _checked_spec(surfaces, rig)
    points = _points(map, rig, "map")
    if held_out is not None:
        _points(held_out, rig, "held_out")
    seed = _seed(seed)
    if isinstance(budget, str):
        if budget not in BUDGETS:
            raise _bad(
                UnknownNameError, "budget", budget, f"one of {', '.join(BUDGETS)} or a Budget"
            )
        b = BUDGETS[budget]
    elif isinstance(budget, Budget):
        b = budget
    else:
        raise _bad(FieldTypeError, "budget", budget, "a budget name or a Budget")
    if not all(isinstance(a, Candidate) for a in anchors) or not anchors:
        raise _bad(FieldTypeError, "anchors", anchors, "a non-empty sequence of Candidates")
    if incumbent is not None and not isinstance(incumbent, Candidate):
        raise _bad(FieldTypeError, "incumbent", incumbent, "a Candidate or None")
    executor = _executor(executor)
    _bound_classes(bound)
    stages = 1 + b.starts * len(b.stages) + 1
    with using(executor):
        bar = _StageBar(stages, progress)
        try:
            best, log = run_search(
                seed,
                budget=b,
                rig=rig,
                spec=spec,
                points=points,
                anchors=tuple(anchors),
                incumbent=incumbent,
                echo=verbose,
                progress=bar.step,
            )
        finally:
            bar.close()
    law = rig.replace(**estimate_nominals(rig), **best.cand.controller())
    ev = None
    if evaluate_law:
        ev = evaluate(
            law,
            spec,
            map=points,
            held_out=held_out,
            draws=draws,
            seed=SEED,
            bound=bound,
            executor=executor,
            progress=progress,
        )
    return Design(law, best.cand, log, ev, best)


class _StageBar:
    """A tqdm bar over the search's stages (nothing when progress is off or not a terminal)."""

    def __init__(self, total: int, progress: bool) -> None:
        from .sweeps import bar_enabled

        self.bar: Any = None
        if bar_enabled(progress):
            from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]

            self.bar = tqdm(total=total, desc="search", unit="stage", leave=False)

    def step(self, name: str) -> None:
        """One stage begins."""
        if self.bar is not None:
            if self.bar.n or name != "stage 1":
                self.bar.update(1)
            self.bar.set_postfix_str(name)

    def close(self) -> None:
        """Ends the bar."""
        if self.bar is not None:
            self.bar.close()
