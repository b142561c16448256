"""The rig's bound at the map's points, for the design's map report: where some 1 kHz
command within the actuator's range keeps the tip on the surface after the impact at the
approach speed (docs/robust-law.md, "What no controller can do"), from the bound's linear
programs (scipy). It comes from :func:`contact_rs.bound.classify` when the package has it, else from the
clone's ``scripts/contact_bound.py``; without either (or without scipy) there is no bound.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .stability_map import MapPoint

Verdicts = tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]


def _module() -> ModuleType | None:
    """The bound's module: the package's, else the clone's script, else None."""
    if importlib.util.find_spec("scipy") is None:
        return None
    try:
        return importlib.import_module("contact_rs.bound")
    except ImportError:
        pass
    for parent in Path(__file__).resolve().parents:
        script = parent / "scripts" / "contact_bound.py"
        if script.is_file():
            break
    else:
        return None
    if "contact_bound" in sys.modules:
        return sys.modules["contact_bound"]
    spec = importlib.util.spec_from_file_location("contact_bound", script)
    if spec is None or spec.loader is None:
        return None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["contact_bound"] = mod
    spec.loader.exec_module(mod)
    return mod


def available() -> bool:
    """Whether the bound can be computed here."""
    return _module() is not None


def sampled_bound(
    rig: cr.Scenario, points: list[MapPoint], command_class: str = "sampled", progress: bool = False
) -> Verdicts | None:
    """At every point, (bounce-free contact possible, proved impossible) for the bound's
    `command_class` (default ``"sampled"``: a command held over the rig's sample period from the
    runs' phase of the impact, class (b) of docs/robust-law.md); a point that is neither is
    undecided. None when the bound is not available."""
    cb = _module()
    if cb is None:
        return None
    if hasattr(cb, "classify"):
        m = cb.classify(rig, points, command_class, progress=progress)
        return np.asarray(m.possible, bool), np.asarray(m.impossible, bool)
    cs = cb.contacts(points, cb.Rig.of(rig))
    t_imp, _ = cb.impact_phase(rig)
    const = cb.tiers([cb.Spec("a constant command", cb.horizon_constant, cs)], proofs=False)[0]
    a1 = cb.tier(cb.A1, cb.horizon_cells_continuous, cs, (const,))
    s0 = cb.s0_of(t_imp, rig.dt)
    sampled: Callable[[Any], Any] = lambda c: cb.horizon_cells_sampled(c, rig.dt, s0)  # noqa: E731
    b1 = cb.tier(cb.B1, sampled, cs, (const,), (a1,))
    return np.asarray(b1.feasible, bool), np.asarray(b1.infeasible, bool)
