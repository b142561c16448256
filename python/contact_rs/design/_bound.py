"""The rig's bound at the map's points, for the design's map report: where some command of a
class keeps the tip on the surface after the impact at the approach speed (docs/robust-law.md,
"What no controller can do"), from :func:`contact_rs.bound.classify` (its linear programs need
scipy; without it there is no bound).
"""

from __future__ import annotations

import importlib.util

import numpy as np
import numpy.typing as npt

import contact_rs as cr

from .stability_map import MapPoint

Verdicts = tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]


def available() -> bool:
    """Whether the bound can be computed here (scipy is installed)."""
    return importlib.util.find_spec("scipy") is not None


def sampled_bound(
    rig: cr.Scenario, points: list[MapPoint], command_class: str = "sampled", progress: bool = False
) -> Verdicts | None:
    """At every point, (bounce-free contact possible, proved impossible) for the bound's
    `command_class` (default ``"sampled"``: a command held over the rig's sample period from the
    runs' phase of the impact, class (b) of docs/robust-law.md); a point that is neither is
    undecided. None when the bound is not available."""
    if not available():
        return None
    from contact_rs import bound

    m = bound.classify(rig, points, command_class, progress=progress)  # type: ignore[arg-type]
    return np.asarray(m.possible, bool), np.asarray(m.impossible, bool)
