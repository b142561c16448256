"""The controller-independent bound of the stability map: at each surface, linear programs
decide whether ANY command of a class within the actuator's range keeps the tip on the surface
after the impact at the approach speed, whatever computes that command (needs the ``bound``
extra: scipy, and tqdm for progress bars).

- :func:`classify` -> :class:`BoundMap`: one class of command (``"any"``, ``"sampled"``,
  ``"causal"``) over a set of surfaces, each point ``possible`` with a simulated
  :class:`Witness`, ``impossible`` with a :class:`Certificate` checked apart from the solver,
  or ``undecided``.
- ``python -m contact_rs.bound [--write | --check | figures]``: the report of
  docs/robust-law.md ("What no controller can do").

The modules, by job: :mod:`~contact_rs.bound.model` (the rig, the contact mode, the map's
points), :mod:`~contact_rs.bound.programs` (the linear programs),
:mod:`~contact_rs.bound.certificates` (Farkas certificates checked in numpy),
:mod:`~contact_rs.bound.witnesses` (the witnesses simulated in the unilateral model),
:mod:`~contact_rs.bound.classes` (the classes of command and their verdicts),
:mod:`~contact_rs.bound.maps` (:func:`classify`), :mod:`~contact_rs.bound.report` (the
document's block, the figure, the command line).
"""

from __future__ import annotations

from .classes import Approach, approach
from .maps import (
    COMMAND_CLASSES,
    BoundMap,
    Certificate,
    CommandClass,
    PointBound,
    Status,
    Witness,
    classify,
)
from .model import Contact, MapPoint, Rig, at_point, map_points

__all__ = [
    "COMMAND_CLASSES",
    "Approach",
    "BoundMap",
    "Certificate",
    "CommandClass",
    "Contact",
    "MapPoint",
    "PointBound",
    "Rig",
    "Status",
    "Witness",
    "approach",
    "at_point",
    "classify",
    "map_points",
]
