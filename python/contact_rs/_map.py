"""The stability map's grid, shared by the bound (``contact_rs.bound``) and the design tool
(``contact_rs.design``): Kelvin-Voigt surfaces over stiffness x damping ratio, as
``examples/stability_map.rs`` builds them, each with the plant sub-steps its contact mode needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._contact_rs import Scenario


def substeps_for(w_n: float, dt: float) -> int:
    """The plant's sub-steps per control period for a contact mode of natural frequency ``w_n``
    (rad/s): at least 20, doubled until one sub-step spans at most a tenth of a radian."""
    n = 20
    while w_n * dt / n > 0.1:
        n *= 2
    return n


@dataclass(frozen=True)
class MapPoint:
    """One point of the stability map: the surface's stiffness ``k_e`` (N/m), its damping
    ratio ``zeta`` on the rig's tip mass, the damping ``b_e = 2 zeta sqrt(k_e m)`` (N s/m), and
    the sub-steps the plant integrates it with."""

    k_e: float
    zeta: float
    b_e: float
    substeps: int


def map_points(
    base: Scenario,
    nk: int = 17,
    nz: int = 9,
    k_range: tuple[float, float] = (1e3, 1e7),
    zeta_range: tuple[float, float] = (0.01, 0.5),
) -> list[MapPoint]:
    """The map for the rig of ``base``: ``nk`` stiffnesses log-spaced over ``k_range`` (N/m)
    times ``nz`` damping ratios log-spaced over ``zeta_range``, the stiffness the fast index."""
    m = base.inertia / base.link_length**2
    out = []
    for z in np.geomspace(*zeta_range, nz):
        for k in np.geomspace(*k_range, nk):
            w_n = math.sqrt(k / m)
            out.append(
                MapPoint(
                    float(k), float(z), float(2 * z * math.sqrt(k * m)), substeps_for(w_n, base.dt)
                )
            )
    return out


def at_point(s: Scenario, p: MapPoint) -> Scenario:
    """``s`` in contact with the map point's environment, sub-steps raised for its stiffness."""
    m = s.inertia / s.link_length**2
    return s.replace(k_e=p.k_e, b_e=p.b_e, substeps=substeps_for(math.sqrt(p.k_e / m), s.dt))
