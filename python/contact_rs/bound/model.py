"""The contact model of the bound: the rig at the tip, the linear contact mode of a map point,
and the map's points.

In contact (penetration ``x >= 0``) the tip of the link obeys
``m x'' = F - (k_e x + B_e x') - c x' - p``, with ``m = J / l^2``, ``c`` the joint friction at
the tip, ``F = tau_a / l`` the actuator's force (positive into the surface) and ``p >= 0`` the
pull that the unilateral clamp of the surface takes away when ``k_e x + B_e x'`` is negative.
Without ``p`` the motion is linear in ``F``: the free impact plus the contact's impulse
response convolved with the command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import Scenario
from .._map import MapPoint as MapPoint
from .._map import at_point as at_point
from .._map import map_points as grid
from .._map import substeps_for as substeps_for
from .errors import argument_error


@dataclass(frozen=True)
class Rig:
    """What the bound needs of a scenario: the tip mass ``m`` (kg), the joint friction at the
    tip ``c`` (N s/m), the actuator's force range at the tip ``f_lo..f_hi`` (N, positive into
    the surface) and the impact speed ``v0`` (m/s)."""

    m: float
    c: float
    f_lo: float
    f_hi: float
    v0: float

    @staticmethod
    def of(s: Scenario, limit: float = 1.0) -> Rig:
        """The rig of scenario ``s``, its actuator range scaled by ``limit``: the command range
        (``command_min``/``command_max``) through the amplifier gain, within ``torque_limit``."""
        if not isinstance(s, Scenario):
            raise argument_error(
                "rig", s, f"rig must be a contact_rs.Scenario, got {type(s).__name__}", kind="type"
            )
        if not (isinstance(limit, int | float) and math.isfinite(limit) and limit > 0):
            raise argument_error(
                "limit", limit, f"limit must be a positive finite factor, got {limit!r}"
            )
        l = s.link_length
        a, b = s.amplifier_gain * s.command_min, s.amplifier_gain * s.command_max
        lo, hi = min(a, b), max(a, b)
        lo, hi = max(lo, -s.torque_limit), min(hi, s.torque_limit)
        return Rig(
            s.inertia / l**2, s.friction / l**2, limit * lo / l, limit * hi / l, s.approach_speed
        )

    def force_of_command(self, s: Scenario, command: float) -> float:
        """The tip force (N) that ``command`` (amplifier units) gives on scenario ``s``: through
        the amplifier gain, clamped to ``torque_limit``, over the link length."""
        tau = max(-s.torque_limit, min(s.torque_limit, s.amplifier_gain * command))
        return tau / s.link_length


@dataclass(frozen=True)
class Contact:
    """The linear contact mode of a Kelvin-Voigt point, ``m x'' + (B_e + c) x' + k_e x = F``."""

    k: float
    b_e: float
    rig: Rig

    @property
    def sigma(self) -> float:
        """The decay rate ``(B_e + c) / (2 m)``, 1/s."""
        return (self.b_e + self.rig.c) / (2 * self.rig.m)

    @property
    def wn(self) -> float:
        """The undamped natural frequency ``sqrt(k_e / m)``, rad/s."""
        return math.sqrt(self.k / self.rig.m)

    @property
    def wd(self) -> float:
        """The damped natural frequency, rad/s (underdamped modes only)."""
        if self.sigma >= self.wn:
            raise argument_error(
                "b_e",
                self.b_e,
                f"the bound handles underdamped contact modes only: b_e = {self.b_e} N s/m is "
                f"at or past critical damping for k_e = {self.k} N/m",
            )
        return math.sqrt(self.wn**2 - self.sigma**2)

    @property
    def period(self) -> float:
        """The damped period ``2 pi / w_d``, s."""
        return 2 * math.pi / self.wd

    @property
    def scale(self) -> float:
        """The impact's amplitude ``v0 / w_n``, m: the unit of every constraint."""
        return self.rig.v0 / self.wn

    def h(self, tau: np.ndarray) -> np.ndarray:
        """``x`` per unit force impulse (zero for ``tau <= 0``)."""
        t = np.maximum(tau, 0.0)
        out: np.ndarray = np.exp(-self.sigma * t) * np.sin(self.wd * t) / (self.rig.m * self.wd)
        return out

    def hdot(self, tau: np.ndarray) -> np.ndarray:
        """``x'`` per unit force impulse (zero for ``tau <= 0``)."""
        t = np.maximum(tau, 0.0)
        s, w = self.sigma, self.wd
        out: np.ndarray = np.where(
            tau > 0,
            np.exp(-s * t) * (w * np.cos(w * t) - s * np.sin(w * t)) / (self.rig.m * w),
            0.0,
        )
        return out

    def step(self, tau: np.ndarray) -> np.ndarray:
        """``x`` per unit force held from ``tau = 0``."""
        t = np.maximum(tau, 0.0)
        s, w = self.sigma, self.wd
        out: np.ndarray = (1.0 - np.exp(-s * t) * (np.cos(w * t) + s / w * np.sin(w * t))) / self.k
        return out

    def free(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``x``, ``x'`` after an impact at ``v0`` with no force."""
        return self.rig.v0 * self.rig.m * self.h(tau), self.rig.v0 * self.rig.m * self.hdot(tau)

    def clamp_bound(self) -> float:
        """``p_max``: the most pull the unilateral clamp can take from the contact force of a
        trajectory that stays on the surface (zero for an undamped surface). The clamp acts
        only while the tip moves out (``w = -x' > k_e x / B_e``), and a tip that can still stop
        before leaving has ``w^2 <= 2 a x``, ``a`` the largest inward acceleration. Then
        ``p = B_e w - k_e x <= B_e sqrt(2 a x) - k_e x <= a B_e^2 / (2 k_e)``; the friction in
        ``a`` is bounded by the clamp's fastest outward speed ``w <= 2 a B_e / k_e``."""
        r = self.rig
        if self.b_e == 0:
            return 0.0
        den = r.m * self.k - 2 * self.b_e * r.c
        if den <= 0 or r.f_hi <= 0:
            return math.inf
        w = 2 * self.b_e * r.f_hi / den
        a = (r.f_hi + r.c * w) / r.m
        return a * self.b_e**2 / (2 * self.k)


def undamped_speed_limit(rig: Rig, k: float) -> float:
    """The fastest impact that some command within the limit turns into a bounce-free contact
    on an undamped surface: ``2 sqrt(2) F / sqrt(k m)``. Energy: on the way in the command can
    absorb at most ``F x_max``, so ``m v0^2 / 2 <= k x_max^2 / 2 + F x_max``; on the way out it
    must absorb the spring's ``k x_max^2 / 2`` before the tip leaves, at most ``F x_max``, so
    ``x_max <= 2 F / k``; pushing out while the tip goes in and in while it goes out meets
    both with equality."""
    return 2 * math.sqrt(2) * rig.f_hi / math.sqrt(k * rig.m)


# ---------------------------------------------------------------------------------------------
# The stability map's points (as examples/stability_map.rs builds them).


def map_points(base: Scenario, nk: int = 17, nz: int = 9) -> list[MapPoint]:
    """The map's grid on ``base``'s rig: ``nk`` stiffnesses from 1e3 to 1e7 N/m by ``nz``
    damping ratios from 0.01 to 0.5, both geometric, the damping ratio the slow index."""
    for name, n in (("nk", nk), ("nz", nz)):
        if not isinstance(n, int) or isinstance(n, bool) or n < 2:
            raise argument_error(name, n, f"{name} must be an integer of at least 2, got {n!r}")
    return grid(base, nk, nz)


def contacts(points: list[MapPoint], rig: Rig) -> list[Contact]:
    """The contact mode of every map point on ``rig``."""
    return [Contact(p.k_e, p.b_e, rig) for p in points]
