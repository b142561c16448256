"""The law families of the search (docs/robust-law.md, "The structure and the law families"):
a :class:`Candidate` is one controller inside Fig. 2 (G_f, G_a, G_v of at most second order,
the post-contact factor, the switch criterion, and the loop-gain estimate with its factor on a
surface that stopped the tip), and the product designs of the search's
stages are built here: random ones (:func:`random_axes`), perturbations around a candidate
(:func:`around`) and grids of scaled gains (:func:`scaled_grid`), with :func:`grid_of` turning
them into ``sweep`` grids and :func:`candidates_of` into candidates in the grid's row order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

TF = tuple[tuple[float, ...], tuple[float, ...]]
Axes = dict[str, list[Any]]

# The switch to post-contact searched: settle dwells, s (the paper's machine: 20 ms), and settle
# bands, fractions of f_d (the paper's: 5 %). The switch comes at the band's first entry plus the
# dwell.
DWELLS = (0.0, 0.002, 0.005, 0.01, 0.02)
BANDS = (0.05, 0.065, 0.08)
# The refinements' bands: narrower too, so that the slow post-contact loop takes over nearer f_d
# (where a fast transition reaches the band in time).
FINE_BANDS = (0.03, 0.035, 0.04, 0.05)
# The loop-gain estimate's window, s (0: none): 20 ms after contact, long enough that the
# momentum balance's correction (the tip's lost approach speed) stays a small part of the
# impulse, short enough to leave the force loop most of the 100 ms to post-contact.
GAIN_WINDOW = 0.02
# The factors on the transition's G_f where the window saw the tip stop (1: none) of the grid
# stage.
STOPPED_GAINS = (1.0, 1.5, 2.0)


def tf(num: list[float], den: list[float]) -> TF:
    """A transfer function as Scenario fields take it: (numerator, denominator), floats."""
    return (tuple(float(x) for x in num), tuple(float(x) for x in den))


@dataclass(frozen=True)
class Candidate:
    """One controller of the search. Every law is at most second order (`LAW_LEN`)."""

    k_f: float  # integral gain of G_f = k_f (1 + s / z_f) / (s (1 + s / p_f))
    z_f: float  # 0: no zero (pure integral)
    p_f: float  # 0: no pole (PI when z_f > 0)
    k_a: float
    w_a: float  # G_a = k_a / (s + w_a), 0: the eq. (15) integrator k_a / s
    w_h: float  # > 0: high-passed, G_a = k_a s / ((s + w_h)(s + w_a))
    z_l: float  # > 0: a lead, G_a = k_a (1 + s / z_l) / ((s + w_a)(1 + s / p_l))
    p_l: float
    k_v: float
    w_v: float  # > 0: a roll-off, G_v = k_v w_v / (s + w_v); 0: G_v = k_v
    w_hv: float  # > 0: high-passed, G_v's numerator gains s / (s + w_hv)
    post_contact_gain: float
    settle_dwell: float = 0.02  # s in the settle band before the switch to post-contact
    settle_band: float = 0.05  # the band, a fraction of f_d
    gain_window: float = 0.0  # s of the loop-gain estimate after contact (0: none)
    stopped_gain: float = 1.0  # G_f's factor in the transition where the window saw the tip stop

    def g_f(self) -> TF:
        """G_f as a Scenario field."""
        if self.z_f > 0 and self.p_f > 0:
            return tf([self.k_f * self.p_f / self.z_f, self.k_f * self.p_f], [1, self.p_f, 0])
        if self.z_f > 0:
            return tf([self.k_f / self.z_f, self.k_f], [1, 0])
        return tf([self.k_f], [1, 0])

    def g_a(self) -> TF:
        """G_a as a Scenario field."""
        if self.w_h > 0:
            return tf([self.k_a, 0], [1, self.w_h + self.w_a, self.w_h * self.w_a])
        if self.z_l > 0:
            p = self.p_l
            return tf([self.k_a * p / self.z_l, self.k_a * p], [1, self.w_a + p, self.w_a * p])
        return tf([self.k_a], [1, self.w_a])

    def g_v(self) -> TF:
        """G_v as a Scenario field."""
        if self.w_hv > 0 and self.w_v > 0:
            return tf([self.k_v * self.w_v, 0], [1, self.w_hv + self.w_v, self.w_hv * self.w_v])
        if self.w_hv > 0:
            return tf([self.k_v, 0], [1, self.w_hv])
        return tf([self.k_v * self.w_v], [1, self.w_v]) if self.w_v > 0 else tf([self.k_v], [1])

    def controller(self) -> dict[str, Any]:
        """The candidate as Scenario fields."""
        return {
            "g_f": self.g_f(),
            "g_a": self.g_a(),
            "g_v": self.g_v(),
            "post_contact_gain": self.post_contact_gain,
            "settle_dwell": self.settle_dwell,
            "settle_band": self.settle_band,
            "gain_window": self.gain_window,
            "stopped_gain": self.stopped_gain,
        }


def estimate_nominals(rig: Any) -> dict[str, float]:
    """The loop-gain estimate's nominal values for `rig` (a Scenario): the force-loop gain
    `k_s k_amp / l` (`loop_gain`) and the tip's momentum per tachometer unit `k_s m l / k_t`
    with `m = J / l^2` (`loop_momentum`), as the robust preset holds them for the paper's rig."""
    return {
        "loop_gain": rig.force_gain * rig.amplifier_gain / rig.link_length,
        "loop_momentum": rig.force_gain * rig.inertia / (rig.link_length * rig.tachometer_gain),
    }


#: The nominal optimum of the earlier search (constraints on the nominal rig only, 10 ms dwell).
ANCHOR = Candidate(
    k_f=94.13230010391455,
    z_f=0.0,
    p_f=0.0,
    k_a=6695.8311897948315,
    w_a=349.4209795300525,
    w_h=0.0,
    z_l=0.0,
    p_l=0.0,
    k_v=127.23669031200644,
    w_v=0.0,
    w_hv=0.0,
    post_contact_gain=0.17006192073337756,
    settle_dwell=0.01,
    settle_band=0.05,
)

#: The preset chosen before the timing over the spread entered the ranking (bounce-free first,
#: then the map): the check runs it beside the finalists, so the search never ends below it.
INCUMBENT = Candidate(
    k_f=108.25214511950172,
    z_f=0.0,
    p_f=0.0,
    k_a=16739.577974487078,
    w_a=209.65258771803147,
    w_h=0.0,
    z_l=0.0,
    p_l=0.0,
    k_v=101.78935224960516,
    w_v=0.0,
    w_hv=0.0,
    post_contact_gain=0.14795387103803848,
    settle_dwell=0.002,
    settle_band=0.05,
)

#: The finalist of the search's check with the most draws in time, at the cost of bounce-free
#: draws and map points (its acceleration gain is the anchor's doubled, the preset's x 0.8).
TIMELIER = replace(INCUMBENT, k_a=ANCHOR.k_a * 2.0)

F_AXIS = ("k_f", "z_f", "p_f")
A_AXIS = ("k_a", "w_a", "w_h", "z_l", "p_l")
V_AXIS = ("k_v", "w_v", "w_hv")


def log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A draw log-uniform in [lo, hi]."""
    return float(np.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_force_law(rng: np.random.Generator) -> tuple[float, ...]:
    """G_f: the eq. (15) integral, PI, or PI with a roll-off."""
    k_f = log_uniform(rng, 30, 300)
    z_f = log_uniform(rng, 5, 300) if rng.uniform() < 0.6 else 0.0
    p_f = log_uniform(rng, max(z_f, 5) * 1.5, 3000) if z_f > 0 and rng.uniform() < 0.6 else 0.0
    return (k_f, z_f, p_f)


def random_accel_law(rng: np.random.Generator) -> tuple[float, ...]:
    """One of the four G_a families: the eq. (15) integrator, band-limited, high-passed, lead."""
    k_a = log_uniform(rng, 3e3, 6e4)
    family = rng.choice(4, p=(0.15, 0.35, 0.25, 0.25))
    if family == 0:
        return (k_a, 0.0, 0.0, 0.0, 0.0)
    w_a = log_uniform(rng, 5, 1500)
    if family == 1:
        return (k_a, w_a, 0.0, 0.0, 0.0)
    if family == 2:
        return (k_a, w_a, log_uniform(rng, 0.5, 300), 0.0, 0.0)
    z_l = log_uniform(rng, 30, 1000)
    return (k_a, w_a, 0.0, z_l, min(3000.0, z_l * log_uniform(rng, 2, 10)))


def random_velocity_law(rng: np.random.Generator) -> tuple[float, ...]:
    """G_v: proportional (eq. (15)), rolled off (eq. (24)'s form), or high-passed."""
    k_v = log_uniform(rng, 5, 600)
    family = rng.choice(3, p=(0.4, 0.3, 0.3))
    if family == 0:
        return (k_v, 0.0, 0.0)
    if family == 1:
        return (k_v, log_uniform(rng, 50, 2000), 0.0)
    w_v = log_uniform(rng, 100, 2000) if rng.uniform() < 0.5 else 0.0
    return (k_v, w_v, log_uniform(rng, 2, 100))


def random_axes(rng: np.random.Generator, n_f: int, n_a: int, n_v: int, n_p: int) -> Axes:
    """Independent random values per law (a random product design: every G_f with every G_a,
    G_v, post-contact factor and switch criterion)."""
    return {
        "g_f": [random_force_law(rng) for _ in range(n_f)],
        "g_a": [random_accel_law(rng) for _ in range(n_a)],
        "g_v": [random_velocity_law(rng) for _ in range(n_v)],
        "post_contact_gain": [log_uniform(rng, 0.02, 0.5) for _ in range(n_p)],
        "settle_dwell": list(DWELLS[1:4]),
        "settle_band": list(BANDS[:2]),
        "gain_window": [0.0],
        "stopped_gain": [1.0],
    }


def candidates_of(axes: Axes) -> list[Candidate]:
    """The candidates in sweep row order (last axis fastest)."""
    out = []
    for f in axes["g_f"]:
        for a in axes["g_a"]:
            for v in axes["g_v"]:
                for pg in axes["post_contact_gain"]:
                    for dwell in axes["settle_dwell"]:
                        for band in axes["settle_band"]:
                            for w in axes["gain_window"]:
                                for sg in axes["stopped_gain"]:
                                    out.append(
                                        Candidate(*f, *a, *v, pg, dwell, band, w, sg)  # type: ignore[call-arg]
                                    )
    return out


NEUTRAL = Candidate(1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1)


def grid_of(axes: Axes) -> Axes:
    """The `sweep` grid of a product design: each law's parameters as its transfer function."""

    def law(kind: str, fields: tuple[str, ...], values: tuple[float, ...]) -> TF:
        tf_: TF = getattr(replace(NEUTRAL, **dict(zip(fields, values))), kind)()
        return tf_

    return {
        "g_f": [law("g_f", F_AXIS, x) for x in axes["g_f"]],
        "g_a": [law("g_a", A_AXIS, x) for x in axes["g_a"]],
        "g_v": [law("g_v", V_AXIS, x) for x in axes["g_v"]],
        "post_contact_gain": list(axes["post_contact_gain"]),
        "settle_dwell": list(axes["settle_dwell"]),
        "settle_band": list(axes["settle_band"]),
        "gain_window": list(axes["gain_window"]),
        "stopped_gain": list(axes["stopped_gain"]),
    }


def around(rng: np.random.Generator, c: Candidate, n: int, sigma: float) -> Axes:
    """A product design of log-normal perturbations of `c` in its own families (the first
    value of each axis is `c` itself), with every dwell and band (the narrower bands where the
    loop-gain estimate is on, its stopped gain then perturbed too)."""

    def jitter(x: float) -> float:
        return x * float(np.exp(rng.normal(0.0, sigma))) if x > 0 else 0.0

    def force_law() -> tuple[float, float, float]:
        # A pure integral may also gain a zero (a PI law), so the refinement can leave it.
        z = (
            jitter(c.z_f)
            if c.z_f > 0
            else (log_uniform(rng, 100, 800) if rng.uniform() < 0.5 else 0.0)
        )
        p = max(jitter(c.p_f), 1.5 * z) if c.p_f > 0 else 0.0
        return (jitter(c.k_f), z, p)

    def accel_law() -> tuple[float, ...]:
        z = jitter(c.z_l)
        p = min(3000.0, max(jitter(c.p_l), 1.5 * z)) if z > 0 else 0.0
        return (jitter(c.k_a), jitter(c.w_a), jitter(c.w_h), z, p)

    return {
        "g_f": [(c.k_f, c.z_f, c.p_f)] + [force_law() for _ in range(n - 1)],
        "g_a": [(c.k_a, c.w_a, c.w_h, c.z_l, c.p_l)] + [accel_law() for _ in range(n - 1)],
        "g_v": [(c.k_v, c.w_v, c.w_hv)]
        + [(jitter(c.k_v), jitter(c.w_v), jitter(c.w_hv)) for _ in range(n - 1)],
        "post_contact_gain": [c.post_contact_gain]
        + [min(1.0, jitter(c.post_contact_gain)) for _ in range(max(1, n // 2))],
        "settle_dwell": list(DWELLS),
        "settle_band": list(FINE_BANDS if c.gain_window > 0 else BANDS),
        "gain_window": [c.gain_window],
        "stopped_gain": [c.stopped_gain] + ([jitter(c.stopped_gain)] if c.gain_window > 0 else []),
    }


def scaled_grid(c: Candidate) -> Axes:
    """A grid around `c` in its own families: the gains and corners of its laws scaled by
    fixed factors (more acceleration damping from a lower corner, less velocity damping, a
    faster force law with a slower post-contact one), with the switch criteria of a few dwells
    and the narrower bands, and the loop-gain estimate on with each of `STOPPED_GAINS`."""
    return {
        "g_f": [(c.k_f * x, c.z_f, c.p_f) for x in (1.0, 1.15, 1.3)],
        "g_a": [
            (c.k_a * x, c.w_a * y, c.w_h, c.z_l, c.p_l)
            for x in (1.0, 1.5, 2.0, 2.5, 3.0)
            for y in (0.3, 0.45, 0.6, 1.0)
        ],
        "g_v": [(c.k_v * x, c.w_v, c.w_hv) for x in (0.6, 0.8, 1.0)],
        "post_contact_gain": [c.post_contact_gain * x for x in (0.75, 0.87, 1.0)],
        "settle_dwell": list(DWELLS[1:4]),
        "settle_band": list(FINE_BANDS),
        "gain_window": [GAIN_WINDOW],
        "stopped_gain": list(STOPPED_GAINS),
    }
