#!/usr/bin/env python3
"""The controller-independent bound of the stability map (docs/robust-law.md, "What no
controller can do"): at each map point, a linear program decides whether ANY command within the
actuator's limit keeps the tip on the surface after the impact.

    python scripts/contact_bound.py            # print the tables
    python scripts/contact_bound.py --write    # the generated block into docs/robust-law.md
    python scripts/contact_bound.py --check    # fail if that block is stale (the test command)
    python scripts/contact_bound.py figures    # docs/figures/design_oracle.png

The argument. In contact (penetration ``x >= 0``), the tip of the link obeys
``m x'' = F - (k_e x + B_e x') - c x' - p``, with ``m = J / l^2``, ``c`` the joint friction at
the tip, ``F = tau_a / l`` the actuator's force (``|tau_a|`` within its range, positive into
the surface) and ``p >= 0`` the pull that the unilateral clamp of the surface takes away when
``k_e x + B_e x'`` is negative (an outward force, then). Without ``p`` the motion is linear in ``F``: ``x(t) = x_free(t) + integral of h(t - s) F(s) ds``, with
``x_free`` the impact at the approach speed and ``h`` the contact's impulse response. Every
``x(t_i) >= 0`` at a constraint time of a finite horizon is therefore a linear inequality in
the command, and each is NECESSARY for a bounce-free contact. ``p`` is bounded: the clamp acts
only while the tip moves out, and a tip that can still stop before it leaves moves out at
most at ``sqrt(2 a x)`` (``a`` the largest inward acceleration the actuator gives), so
``p <= B_e sqrt(2 a x) - k_e x <= a B_e^2 / (2 k_e)``; the programs take ``p`` as a second,
outward input, any signal in ``[0, p_max]``. When the inequalities have no solution, a Farkas
certificate (a nonnegative combination of them that no command can meet) proves that no
controller of that class avoids a bounce there, whatever its structure, gains or knowledge of
the surface. The certificate is checked in numpy, apart from the solver. When they have one, a
second program finds a command with a margin that also keeps the contact force nonnegative, and
a fine RK4 of the unilateral model under that command (the last command held for three more
contact periods) checks that the tip never leaves the surface, and that the energy left about
the held command's equilibrium can never bring it back there (where the linear witness leaves
in the unilateral model, the clamp's push of that simulation goes back into the program for a
few rounds). Neither: undecided.

The classes of command (tiers):

- (a) any command signal within the limit, as fast as it likes, from the instant of impact
  (an oracle that knows the surface and the impact). The programs use cells of a 32nd of the
  contact period (at least 10 us; four times finer when undecided); the certificates are
  checked against every measurable command, the supremum in closed form.
- (b) a 1 kHz zero-order hold: the command changes only at sample instants, the first of
  which comes ``s0`` after the impact; before it, the command held since the last sample (free,
  within the limit) acts. ``s0`` is read from a contact_rs run; the best and the worst ``s0``
  over the sample period are scanned too.
- (c) the same at 2 and 4 kHz (their phases scanned too), and at 1 kHz with the actuator's
  limit x2 and x4.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import contact_rs as cr
import numpy as np
from scipy.optimize import linprog

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "robust-law.md"
FIGURE = ROOT / "docs" / "figures" / "design_oracle.png"
MARK = "oracle"
TARGET = 0.9

sys.path.insert(0, str(ROOT / "scripts"))
import design_search as ds  # noqa: E402  (the map points and the laws of the design)

CELL_MIN = 1e-5  # the finest command cell of tier (a), s
CELLS_PER_PERIOD = 32  # tier (a)'s command cells; four times finer when undecided
CLAMP_CELLS_PER_PERIOD = 48  # cells of the clamp's force in the proofs
TIMES_PER_PERIOD = 48  # constraint times per contact period
PERIODS = 4.0  # the horizon: contact periods after the impact ...
TAIL = 1.5  # ... and then this many periods with the command held (the witness settles there)
SIM_STEPS_PER_PERIOD = 100
SIM_EXTRA_PERIODS = 3.0
PHASES = 10  # s0 scanned over [0, 1) sample periods
A1 = "(a) any command, limit x1"
B1 = "(b) 1 kHz, the runs' phase"
LP_TOL = 1e-7  # least violation (in impact amplitudes) that counts as infeasible


# ---------------------------------------------------------------------------------------------
# The rig and the contact.


@dataclass(frozen=True)
class Rig:
    """What the bound needs of a scenario: the tip mass, the joint friction at the tip and the
    actuator's force range at the tip (N, positive into the surface), the impact speed."""

    m: float
    c: float
    f_lo: float
    f_hi: float
    v0: float

    @staticmethod
    def of(s: cr.Scenario, limit: float = 1.0) -> Rig:
        """The rig of scenario ``s``, its actuator range scaled by ``limit``: the command range
        (``command_min``/``command_max``) through the amplifier gain, within ``torque_limit``."""
        l = s.link_length
        a, b = s.amplifier_gain * s.command_min, s.amplifier_gain * s.command_max
        lo, hi = min(a, b), max(a, b)
        lo, hi = max(lo, -s.torque_limit), min(hi, s.torque_limit)
        return Rig(
            s.inertia / l**2, s.friction / l**2, limit * lo / l, limit * hi / l, s.approach_speed
        )


@dataclass(frozen=True)
class Contact:
    """The linear contact mode of a Kelvin-Voigt point, ``m x'' + (B_e + c) x' + k_e x = F``."""

    k: float
    b_e: float
    rig: Rig

    @property
    def sigma(self) -> float:
        return (self.b_e + self.rig.c) / (2 * self.rig.m)

    @property
    def wn(self) -> float:
        return math.sqrt(self.k / self.rig.m)

    @property
    def wd(self) -> float:
        if self.sigma >= self.wn:
            raise ValueError("contact_bound handles underdamped contact modes only")
        return math.sqrt(self.wn**2 - self.sigma**2)

    @property
    def period(self) -> float:
        return 2 * math.pi / self.wd

    @property
    def scale(self) -> float:
        """The impact's amplitude ``v0 / w_n``, m: the unit of every constraint."""
        return self.rig.v0 / self.wn

    def h(self, tau: np.ndarray) -> np.ndarray:
        """``x`` per unit force impulse (zero for ``tau <= 0``)."""
        t = np.maximum(tau, 0.0)
        return np.exp(-self.sigma * t) * np.sin(self.wd * t) / (self.rig.m * self.wd)

    def hdot(self, tau: np.ndarray) -> np.ndarray:
        t = np.maximum(tau, 0.0)
        s, w = self.sigma, self.wd
        return np.where(
            tau > 0,
            np.exp(-s * t) * (w * np.cos(w * t) - s * np.sin(w * t)) / (self.rig.m * w),
            0.0,
        )

    def step(self, tau: np.ndarray) -> np.ndarray:
        """``x`` per unit force held from ``tau = 0``."""
        t = np.maximum(tau, 0.0)
        s, w = self.sigma, self.wd
        return (1.0 - np.exp(-s * t) * (np.cos(w * t) + s / w * np.sin(w * t))) / self.k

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


# ---------------------------------------------------------------------------------------------
# The programs.


@dataclass
class Problem:
    """One map point in one class of command: cell edges (the command is constant on each
    cell), constraint times and the response matrices, in impact amplitudes per unit of the
    scaled force ``F / F_s``. The clamp's outward force ``p`` (within ``[0, p_max]``, any
    signal) gets cells of its own, ``CLAMP_CELLS_PER_PERIOD`` to a period."""

    contact: Contact
    edges: np.ndarray
    times: np.ndarray
    continuous: bool  # the command may be any signal (tier (a)): certificates checked so

    def __post_init__(self) -> None:
        c, r = self.contact, self.contact.rig
        self.f_s = max(abs(r.f_lo), abs(r.f_hi))
        self.lo = np.full(len(self.edges) - 1, r.f_lo / self.f_s)
        self.hi = np.full(len(self.edges) - 1, r.f_hi / self.f_s)
        self.G, self.Gv = self.response(self.edges)
        x, xd = c.free(self.times)
        self.x_free = x / c.scale
        self.v_free = xd / c.scale
        self.p_max = c.clamp_bound() / self.f_s
        self._gp: np.ndarray | None = None

    @property
    def Gp(self) -> np.ndarray:
        """The clamp's force on cells of its own (none for tier (a), which folds it into the
        command's bound: both are any signal)."""
        if self._gp is None:
            if self.p_max > 0 and not self.continuous:
                c = self.contact
                n = max(1, math.ceil(self.times[-1] / (c.period / CLAMP_CELLS_PER_PERIOD)))
                self._gp = self.response(np.linspace(0.0, self.times[-1], n + 1))[0]
            else:
                self._gp = np.zeros((len(self.times), 0))
        return self._gp

    def response(self, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = self.contact
        d = self.times[:, None] - edges[None, :]
        s, v = c.step(d), c.h(d)
        u = self.f_s / c.scale
        return (s[:, :-1] - s[:, 1:]) * u, (v[:, :-1] - v[:, 1:]) * u


def cells_continuous(c: Contact, per_period: int) -> np.ndarray:
    cell = max(CELL_MIN, math.floor(c.period / per_period / CELL_MIN) * CELL_MIN)
    main = math.ceil(PERIODS * c.period / cell) * cell
    return np.append(np.arange(0.0, main - 0.5 * cell, cell), [main, main + TAIL * c.period])


def horizon_cells_continuous(c: Contact, per_period: int = CELLS_PER_PERIOD) -> Problem:
    edges = cells_continuous(c, per_period)
    return Problem(c, edges, constraint_times(c, edges[-1]), True)


def horizon_cells_sampled(c: Contact, dt: float, s0: float) -> Problem:
    """Cells of a zero-order hold at period ``dt`` whose first sample comes ``s0`` after the
    impact (``s0 = 0``: at the impact)."""
    n = max(3, math.ceil((PERIODS * c.period - s0) / dt))
    tail = max(1, math.ceil(TAIL * c.period / dt))
    first = [0.0] if s0 > 0 else []
    edges = np.array(first + [s0 + j * dt for j in range(n + 1)] + [s0 + (n + tail) * dt])
    return Problem(c, edges, constraint_times(c, edges[-1]), False)


def constraint_times(c: Contact, end: float) -> np.ndarray:
    step = c.period / TIMES_PER_PERIOD
    return np.arange(1, math.floor(end / step) + 1) * step


@dataclass
class Verdict:
    feasible: bool | None  # None: undecided
    margin: float  # least violation (infeasible) or witness margin (feasible), impact amplitudes
    command: np.ndarray | None = None  # the witness, N per cell


def prove(p: Problem) -> tuple[float, np.ndarray | None]:
    """The least uniform violation of ``x(t_i) >= 0`` over the class, the clamp's force
    included, and when it is positive the dual weights (the candidate Farkas certificate)."""
    n, q = len(p.lo), p.Gp.shape[1]
    m = len(p.times)
    # x = x_free + G F - Gp p: the clamp's force p pushes out.
    A = np.hstack([-p.G, p.Gp, -np.ones((m, 1))])
    cost = np.zeros(n + q + 1)
    cost[-1] = 1.0
    lo = p.lo - p.p_max if p.continuous else p.lo
    bounds = list(zip(lo, p.hi)) + [(0.0, p.p_max)] * q + [(0.0, None)]
    res = linprog(cost, A_ub=A, b_ub=p.x_free, bounds=bounds, method="highs")
    if res.status != 0:
        raise RuntimeError(f"the bound's program failed: {res.message}")
    if res.fun <= LP_TOL:
        return float(res.fun), None
    return float(res.fun), np.maximum(-res.ineqlin.marginals, 0.0)


def quadrature_sup(p: Problem, y: np.ndarray, lo: float, hi: float) -> float:
    """``sup`` over every signal ``u(s)`` in ``[lo, hi]`` of ``sum_i y_i x_u(t_i)``: the
    integral of ``max(lo c(s), hi c(s))`` with ``c(s) = sum_{t_i > s} y_i h(t_i - s)``, in
    closed form. On ``(t_(j-1), t_j]``, with ``tau = t_j - s``, ``c = Im(e^(lambda tau) A_j) /
    (m w_d) = R_j e^(-sigma tau) sin(w_d tau + phi_j) / (m w_d)``, ``lambda = -sigma + i w_d``
    and ``A_j = y_j + e^(lambda (t_(j+1) - t_j)) A_(j+1)`` (a stable backward sum). An interval
    shorter than half a period holds at most one zero of ``c``; the integral is exact on each
    side of it."""
    c = p.contact
    s, w = c.sigma, c.wd
    lam = complex(-s, w)
    t = p.times
    left = np.concatenate([[0.0], t[:-1]])
    span = t - left
    if np.any(w * span >= math.pi):
        raise ValueError("constraint times more than half a contact period apart")
    A = np.zeros(len(t), complex)
    acc = 0j
    for j in range(len(t) - 1, -1, -1):
        acc = y[j] + (np.exp(lam * (t[j + 1] - t[j])) * acc if j + 1 < len(t) else 0j)
        A[j] = acc
    R, phi = np.abs(A), np.angle(A)

    def prim(tau: np.ndarray) -> np.ndarray:
        """An antiderivative of ``e^(-sigma tau) sin(w tau + phi)``."""
        a = w * tau + phi
        return -np.exp(-s * tau) * (s * np.sin(a) + w * np.cos(a)) / (s * s + w * w)

    # The first zero of sin(w tau + phi) after tau = 0, clipped to the interval.
    zero = np.clip(((np.floor(phi / math.pi) + 1) * math.pi - phi) / w, 0.0, span)
    first = prim(zero) - prim(np.zeros_like(zero))  # on [0, zero): the sign of sin(phi+)
    second = prim(span) - prim(zero)
    sign = np.where(np.sin(phi + 0.5 * w * zero) >= 0, 1.0, -1.0)
    f1 = np.where(sign > 0, hi, lo) * first
    f2 = np.where(sign > 0, lo, hi) * second
    return float(np.sum(R * (f1 + f2))) * p.f_s / c.scale / (c.rig.m * w)


def certificate_gap(p: Problem, y: np.ndarray) -> float:
    """How far the nonnegative combination ``y`` of the constraints ``x(t_i) >= 0`` is from
    being met by any command of the class: ``-(y . x_free) - sup y . x_F - sup y . x_p``
    (positive: no command meets them all, a proof of infeasibility that does not rest on the
    solver). The command's supremum is over the cells' box for a sampled class and over every
    signal within the limit for tier (a); the clamp's is over every outward signal up to
    ``p_max``."""
    if np.any(y < 0) or not np.any(y > 0):
        return -math.inf
    need = -float(y @ p.x_free)
    if p.continuous:
        # The command and the clamp's force are both any signal: the net force F - p lies in
        # [lo - p_max, hi].
        return need - quadrature_sup(p, y, p.lo[0] - p.p_max, p.hi[0])
    cc = p.G.T @ y
    have = float(np.maximum(cc * p.lo, cc * p.hi).sum())
    if p.p_max > 0:
        have += quadrature_sup(p, y, -p.p_max, 0.0)
    return need - have


def certified(p: Problem, y: np.ndarray | None) -> bool:
    return y is not None and certificate_gap(p, y) > 1e-9 * (1.0 + float(np.abs(y).sum()))


def witness(
    p: Problem, force: bool = True, pushed: np.ndarray | None = None
) -> tuple[float, np.ndarray]:
    """The command that keeps the tip in (``x >= t g_i``), with the contact force nonnegative
    (``x + B_e x' / k_e >= t g_i``) when ``force``, with the largest margin ``t``. ``pushed``:
    a known outward displacement at the constraint times (the clamp's, from a simulation)."""
    c = p.contact
    n = len(p.lo)
    g = np.minimum(1.0, p.times / (c.period / 4))
    x_free = p.x_free if pushed is None else p.x_free - pushed
    rows, rhs = [np.hstack([-p.G, g[:, None]])], [x_free]
    if force:
        ratio = c.b_e / c.k
        rows.append(np.hstack([-(p.G + ratio * p.Gv), g[:, None]]))
        rhs.append(p.x_free + ratio * p.v_free)
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = list(zip(p.lo, p.hi)) + [(None, 0.2)]
    res = linprog(
        cost, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), bounds=bounds, method="highs"
    )
    if res.status != 0:
        return -math.inf, np.zeros(n)
    return float(res.x[-1]), res.x[:-1] * p.f_s


def simulate_batch(
    problems: list[Problem], commands: list[np.ndarray], clamp: list | None = None
) -> np.ndarray:
    """The least penetration after the impact (in impact amplitudes) of the unilateral contact
    model under each command, by RK4 on steps fitted to the cells, the last command held for
    ``SIM_EXTRA_PERIODS`` more periods. Between steps the tip may dip by ``h^2 |x''| / 8``, which
    is taken off. At the end the command is held for ever: with ``E = m x'^2 / 2 + k_e (x -
    x_e)^2 / 2`` about its equilibrium ``x_e = F / k_e``, ``E`` never grows while the tip is on
    the surface (damping dissipates, the clamp acts only while the tip moves out), so the tip
    stays on for ever when ``sqrt(2 E / k_e) < x_e``; else the result is negative. Positive: the
    tip never leaves the surface. ``clamp``, when given, receives per problem the times, the
    lengths and the clamp's force of the steps (the pull the surface did not give)."""
    if not problems:
        return np.zeros(0)
    hs, fs = [], []
    for p, u in zip(problems, commands):
        edges = np.append(p.edges, p.edges[-1] + SIM_EXTRA_PERIODS * p.contact.period)
        u = np.append(u, u[-1])
        target = p.contact.period / SIM_STEPS_PER_PERIOD
        n = np.maximum(2, np.ceil(np.diff(edges) / target).astype(int))
        hs.append(np.repeat(np.diff(edges) / n, n))
        fs.append(np.repeat(u, n))
    width = max(len(h) for h in hs)
    H = np.zeros((len(problems), width))
    F = np.zeros((len(problems), width))
    for i, (h, f) in enumerate(zip(hs, fs)):
        H[i, : len(h)], F[i, : len(f)] = h, f
    k = np.array([p.contact.k for p in problems])
    b = np.array([p.contact.b_e for p in problems])
    m = problems[0].contact.rig.m
    cf = problems[0].contact.rig.c
    x = np.zeros(len(problems))
    v = np.array([p.contact.rig.v0 for p in problems])
    low = np.full(len(problems), np.inf)

    def acc(x: np.ndarray, v: np.ndarray, f: np.ndarray) -> np.ndarray:
        fe = np.where(x >= 0, np.maximum(k * x + b * v, 0.0), 0.0)
        return (f - fe - cf * v) / m

    pulls = []
    for j in range(width):
        h, f = H[:, j], F[:, j]
        if clamp is not None:
            pulls.append(np.where(x >= 0, np.maximum(-(k * x + b * v), 0.0), 0.0))
        a1 = acc(x, v, f)
        x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
        a2 = acc(x2, v2, f)
        x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = acc(x3, v3, f)
        x4, v4 = x + h * v3, v + h * a3
        a4 = acc(x4, v4, f)
        x_new = x + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        amax = np.maximum.reduce([np.abs(a1), np.abs(a2), np.abs(a3), np.abs(a4)])
        if j == 0:
            # From the impact, x >= v0 tau - amax tau^2 / 2 > 0 while tau < 2 v0 / amax.
            here = np.where(h < 2 * v / amax, x_new, -np.inf)
        else:
            here = np.minimum(x, x_new) - h * h / 8 * amax
        low = np.where(h > 0, np.minimum(low, here), low)
        x, v = x_new, v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    if clamp is not None:
        starts = np.cumsum(H, axis=1) - H
        P = np.array(pulls).T
        clamp.extend((starts[i], H[i], P[i]) for i in range(len(problems)))
    last = np.array([u[-1] for u in commands])
    x_e = last / k
    energy = 0.5 * m * v**2 + 0.5 * k * (x - x_e) ** 2
    settled = (last > 0) & (np.sqrt(2 * energy / k) < x_e)
    scale = np.array([p.contact.scale for p in problems])
    return np.where(settled, low, -np.abs(low) - 1.0) / np.where(settled, scale, 1.0)


def witness_unilateral(p: Problem, rounds: int = 4) -> tuple[float, np.ndarray] | None:
    """A witness for the unilateral model where the linear one fails in it: the clamp's force
    of the last simulation enters the next program as a known outward push, for a few rounds.
    Returns the margin and the command when a simulation keeps the tip on the surface."""
    c = p.contact
    pushed = np.zeros(len(p.times))
    for _ in range(rounds):
        t, u = witness(p, False, pushed)
        if t <= 0:
            return None
        record: list = []
        if simulate_batch([p], [u], record)[0] > 0:
            return t, u
        starts, lengths, pull = record[0]
        on = pull > 0
        d = p.times[:, None] - starts[None, on]
        pushed = (c.h(d) * (pull[on] * lengths[on])[None, :]).sum(axis=1) / c.scale
    return None


def decide(problems: list[Problem], proofs: bool = True) -> list[Verdict]:
    """The verdict of every problem: infeasible with a checked certificate, feasible with a
    simulated witness, or undecided (``proofs=False``: witnesses only). Tier (a) is tried for
    a proof first and, when undecided, once more on cells four times finer; the sampled
    classes, where most points have a witness, for a witness first."""
    out: list[Verdict | None] = [None] * len(problems)
    current = list(problems)
    todo = list(range(len(problems)))
    for attempt in range(2):
        wit, cmds, margins = [], [], []
        for i in todo:
            p = current[i]
            proof = p.continuous and proofs
            if proof:
                viol, y = prove(p)
                if y is not None:
                    out[i] = Verdict(False, viol) if certified(p, y) else Verdict(None, viol)
                    continue
            for force in (True, False):
                t, u = witness(p, force)
                if t > 0:
                    break
            if t > 0:
                wit.append(i)
                cmds.append(u)
                margins.append(t)
                continue
            if proofs and not proof:
                viol, y = prove(p)
                if y is not None:
                    out[i] = Verdict(False, viol) if certified(p, y) else Verdict(None, viol)
                    continue
            out[i] = Verdict(None, t)
        lows = simulate_batch([current[i] for i in wit], cmds)
        for i, u, t, low in zip(wit, cmds, margins, lows):
            out[i] = Verdict(True, t, u) if low > 0 else Verdict(None, float(low))
            # The linear witness left the surface in the unilateral model: follow the clamp.
            found = None if low > 0 else witness_unilateral(current[i])
            if found is not None:
                out[i] = Verdict(True, found[0], found[1])
        todo = [
            i
            for i in todo
            if (v := out[i]) is not None and v.feasible is None and current[i].continuous
        ]
        if not todo or attempt == 1:
            break
        for i in todo:
            current[i] = horizon_cells_continuous(current[i].contact, 4 * CELLS_PER_PERIOD)
    return [v for v in out if v is not None]


# ---------------------------------------------------------------------------------------------
# The tiers over the map.


def impact_phase(s: cr.Scenario) -> tuple[float, float]:
    """The instant of impact of a contact_rs run of ``s`` (s) and its first sample in contact:
    the crossing of ``x = 0`` between the last sample out of contact and the first in it, the
    command held over that sample period."""
    run = cr.simulate(s.replace(duration=0.1))
    first = run.metrics["first_contact"]
    if first is None:
        raise SystemExit("the reference run never touches the surface")
    x = s.link_length * run.theta
    v = s.link_length * run.omega
    j = int(np.argmax(x >= 0)) - 1
    a = s.amplifier_gain * run.command[j] / s.inertia * s.link_length
    if abs(a) < 1e-12:
        tau = -x[j] / v[j]
    else:
        tau = (-v[j] + math.sqrt(v[j] ** 2 - 2 * a * x[j])) / a
    return float(run.t[j] + tau), float(first)


@dataclass
class Tier:
    """One class of command over the map: a verdict per map point."""

    name: str
    verdicts: list[Verdict]

    def count(self, value: bool | None) -> int:
        return sum(v.feasible is value for v in self.verdicts)

    @property
    def feasible(self) -> np.ndarray:
        return np.array([v.feasible is True for v in self.verdicts])

    @property
    def infeasible(self) -> np.ndarray:
        return np.array([v.feasible is False for v in self.verdicts])


def undamped_speed_limit(rig: Rig, k: float) -> float:
    """The fastest impact that some command within the limit turns into a bounce-free contact
    on an undamped surface: ``2 sqrt(2) F / sqrt(k m)``. Energy: on the way in the command can
    absorb at most ``F x_max``, so ``m v0^2 / 2 <= k x_max^2 / 2 + F x_max``; on the way out it
    must absorb the spring's ``k x_max^2 / 2`` before the tip leaves, at most ``F x_max``, so
    ``x_max <= 2 F / k``; pushing out while the tip goes in and in while it goes out meets
    both with equality."""
    return 2 * math.sqrt(2) * rig.f_hi / math.sqrt(k * rig.m)


def contacts(points: list[ds.MapPoint], rig: Rig) -> list[Contact]:
    """The contact mode of every map point on ``rig``."""
    return [Contact(p.k_e, p.b_e, rig) for p in points]


def horizon_constant(c: Contact) -> Problem:
    """One cell over the whole horizon: a constant command (in every class of command)."""
    end = (PERIODS + TAIL) * c.period
    return Problem(c, np.array([0.0, end]), constraint_times(c, end), False)


@dataclass(frozen=True)
class Spec:
    """One class of command over the map: its problem at a point, and the classes that settle
    points for it. Where a smaller class (``feasible_in``) has a witness, so has this one;
    where a larger class (``infeasible_in``) is certified infeasible, so is this one."""

    name: str
    problem: Callable[[Contact], Problem]
    contacts: list[Contact]
    feasible_in: tuple[Tier, ...] = ()
    infeasible_in: tuple[Tier, ...] = ()


def tiers(specs: list[Spec], proofs: bool = True) -> list[Tier]:
    """The verdicts of independent classes, solved together (one simulation batch)."""
    outs: list[list[Verdict | None]] = []
    todo: list[tuple[int, int]] = []
    for k, s in enumerate(specs):
        out: list[Verdict | None] = [None] * len(s.contacts)
        for i in range(len(s.contacts)):
            if any(t.feasible[i] for t in s.feasible_in):
                out[i] = Verdict(True, math.nan)
            elif any(t.infeasible[i] for t in s.infeasible_in):
                out[i] = Verdict(False, math.nan)
            else:
                todo.append((k, i))
        outs.append(out)
    got = decide([specs[k].problem(specs[k].contacts[i]) for k, i in todo], proofs)
    for (k, i), v in zip(todo, got):
        outs[k][i] = v
    return [Tier(s.name, [v for v in out if v is not None]) for s, out in zip(specs, outs)]


def tier(
    name: str,
    problem: Callable[[Contact], Problem],
    cs: list[Contact],
    feasible_in: tuple[Tier, ...] = (),
    infeasible_in: tuple[Tier, ...] = (),
) -> Tier:
    """One class of command over the map (see :class:`Spec`)."""
    return tiers([Spec(name, problem, cs, feasible_in, infeasible_in)])[0]


def s0_of(t_impact: float, dt: float) -> float:
    """The time from the impact to the next sample (0 when it falls on one)."""
    r = t_impact % dt
    return 0.0 if r < 1e-12 or dt - r < 1e-12 else dt - r


@dataclass
class Bound:
    """Everything the report shows: the classes over the map, the phase scans and the laws'
    map results."""

    points: list[ds.MapPoint]
    t_impact: float
    first_contact: float
    tiers: dict[str, Tier]
    constant: int  # points where a constant command is a witness
    phases: dict[float, list[tuple[float, Tier]]]  # dt -> [(s0, the class at that phase)]
    laws: dict[str, np.ndarray]  # settled without a bounce, per point
    no_bounce: dict[str, np.ndarray]  # no bounce seen, any verdict


def law_scores(points: list[ds.MapPoint]) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Each law's map result at every point (settled without a bounce; no bounce seen, any
    verdict), as scripts/design_search.py's map runs them: one ``contact_rs.sweep`` per
    stiffness over its damping values."""
    ok, clean = {}, {}
    ks = sorted({p.k_e for p in points})
    for name, s in ds.configurations().items():
        a = np.zeros(len(points), bool)
        c = np.zeros(len(points), bool)
        for k in ks:
            idx = [j for j, p in enumerate(points) if p.k_e == k]
            col = cr.sweep(
                ds.at_point(s, points[idx[0]]), {"b_e": [points[j].b_e for j in idx]}
            ).columns
            for n, j in enumerate(idx):
                a[j] = col["verdict"][n] == "settled" and col["bounces"][n] == 0
                c[j] = col["bounces"][n] == 0
        ok[name], clean[name] = a, c
    return ok, clean


def compute() -> Bound:
    base = cr.Scenario.robust("steel")
    points = ds.map_points(base)
    t_imp, first = impact_phase(base)
    cs = {lim: contacts(points, Rig.of(base, lim)) for lim in (1.0, 2.0, 4.0)}
    # Where a constant command keeps the tip on the surface, every class can.
    const = tiers([Spec("a constant command", horizon_constant, cs[1.0])], proofs=False)[0]
    a1 = tier(A1, horizon_cells_continuous, cs[1.0], (const,))
    a2 = tier("(a) any command, limit x2", horizon_cells_continuous, cs[2.0], (a1,))
    a4 = tier("(a) any command, limit x4", horizon_cells_continuous, cs[4.0], (a2,))

    def sampled(dt: float, s0: float) -> Callable[[Contact], Problem]:
        return lambda c: horizon_cells_sampled(c, dt, s0)

    s0 = {dt: s0_of(t_imp, dt) for dt in (1e-3, 5e-4, 2.5e-4)}
    # The runs' sample grids nest (1 kHz within 2 kHz within 4 kHz, the same impact), so a
    # witness at a slower rate is one at the faster.
    b1 = tier(B1, sampled(1e-3, s0[1e-3]), cs[1.0], (const,), (a1,))
    c2 = tier("(c) 2 kHz, the runs' phase", sampled(5e-4, s0[5e-4]), cs[1.0], (b1,), (a1,))
    c4 = tier("(c) 4 kHz, the runs' phase", sampled(2.5e-4, s0[2.5e-4]), cs[1.0], (c2,), (a1,))
    b1x2 = tier(
        "(c) 1 kHz, limit x2, the runs' phase", sampled(1e-3, s0[1e-3]), cs[2.0], (b1,), (a2,)
    )
    b1x4 = tier(
        "(c) 1 kHz, limit x4, the runs' phase", sampled(1e-3, s0[1e-3]), cs[4.0], (b1x2,), (a4,)
    )
    found = {t.name: t for t in (a1, b1, c2, c4, a2, a4, b1x2, b1x4)}
    # The phase scans. A slower grid nests in a faster one whose phase is its own modulo the
    # faster period, so the faster scan inherits those witnesses.
    scans: dict[float, list[tuple[float, Tier]]] = {}
    slower: list[tuple[float, Tier]] = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        phases = [j * dt / PHASES for j in range(PHASES)]
        specs = []
        for x in phases:
            inherit = tuple(t for y, t in slower if abs((y - x + dt / 2) % dt - dt / 2) < 1e-12)
            specs.append(Spec(f"s0 = {x}", sampled(dt, x), cs[1.0], (const, *inherit), (a1,)))
        scans[dt] = list(zip(phases, tiers(specs)))
        slower = scans[dt]
    laws, clean = law_scores(points)
    return Bound(points, t_imp, first, found, int(const.feasible.sum()), scans, laws, clean)


# ---------------------------------------------------------------------------------------------
# The report.


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(out + ["| " + " | ".join(r) + " |" for r in rows])


def grid_text(b: Bound) -> str:
    """One cell per map point: the most demanding class in which a bounce-free contact is
    possible, and the robust law's map result there."""
    ks = sorted({p.k_e for p in b.points})
    zs = sorted({p.zeta for p in b.points})
    a = b.tiers[A1]
    t1 = b.tiers[B1]
    lines = ["   zeta " + " ".join(f"{k:7.1e}" for k in ks)]
    for z in zs:
        row = []
        for k in ks:
            j = next(n for n, p in enumerate(b.points) if p.k_e == k and p.zeta == z)
            va, vb = a.verdicts[j].feasible, t1.verdicts[j].feasible
            if vb:
                mark = "b"
            elif va:
                mark = "a" if vb is False else "a?"
            else:
                mark = "-" if va is False else "?"
            mark += ":" + ("S" if b.laws["robust"][j] else "x")
            row.append(mark.rjust(7))
        lines.append(f"  {z:.3f} " + " ".join(row))
    return "\n".join(lines)


def render(b: Bound) -> str:
    n = len(b.points)
    rows = []
    for name, t in b.tiers.items():
        f = t.feasible
        cells = [name, f"{int(f.sum())} ({100 * f.sum() / n:.0f} %)"]
        for law in ds.ETA:
            s = b.laws[law]
            cells.append(f"{int((s & f).sum())} / {int((s & t.infeasible).sum())}")
        cells.append(f"{t.count(None)}")
        rows.append(cells)
    header = ["class of command", "bounce-free contact possible: the most any law can score"]
    header += [
        f"{law}: settled without a bounce, at possible / impossible points" for law in ds.ETA
    ]
    header += ["undecided"]
    text = table(header, rows)
    ph = []
    for dt, scan in b.phases.items():
        counts = [(int(t.feasible.sum()), x) for x, t in scan]
        best, worst = max(counts), min(counts)
        every = np.logical_and.reduce([t.feasible for _, t in scan])
        some = np.logical_or.reduce([t.feasible for _, t in scan])
        ph.append(
            [
                f"{1e-3 / dt:g} kHz",
                f"{s0_of(b.t_impact, dt) * 1e3:.3f} ms",
                f"{best[0]} (s0 = {best[1] * 1e3:.3f} ms)",
                f"{worst[0]} (s0 = {worst[1] * 1e3:.3f} ms)",
                f"{int(some.sum())} / {int(every.sum())}",
                f"{sum(t.count(None) for _, t in scan)}",
            ]
        )
    text += (
        f"\n\nA constant command keeps the tip on the surface at {b.constant} points (so does every "
        f"class there). The map runs touch the surface at t = {b.t_impact * 1e3:.3f} ms, their first sample in "
        f"contact is at {b.first_contact * 1e3:.3f} ms. The phase s0 (impact to the next sample) in "
        f"{PHASES} steps over each sample period, limit x1:\n\n"
    )
    text += table(
        [
            "sampling",
            "s0 of the runs",
            "best phase: possible at",
            "worst phase",
            "possible at some / every phase",
            "undecided, all phases",
        ],
        ph,
    )
    a = b.tiers[A1]
    imp = a.infeasible
    robust_missed = imp & b.no_bounce["robust"]
    half = [
        math.pi / Contact(p.k_e, p.b_e, Rig.of(cr.Scenario.robust("steel"))).wd
        for p, m in zip(b.points, robust_missed)
        if m
    ]
    rig = Rig.of(cr.Scenario.robust("steel"))
    k_star = 8 * rig.f_hi**2 / (rig.m * rig.v0**2)
    text += (
        f"\n\nThe actuator's range at the tip is {rig.f_lo:+.2f} to {rig.f_hi:+.2f} N, the tip mass "
        f"{rig.m * 1e3:.1f} g, the impact {rig.v0} m/s. On an undamped surface some command keeps the tip "
        f"on it only when v0 <= 2 sqrt(2) F / sqrt(k_e m), that is up to k_e = 8 F^2 / (m v0^2) = "
        f"{k_star:.2e} N/m; the surface's damping moves that edge up (the grid below)."
    )
    clear = [name for name, t in b.tiers.items() if t.feasible.sum() >= TARGET * n]
    most = int(a.feasible.sum() + (~a.feasible & ~a.infeasible).sum())
    text += (
        f"\n\nThe target is {TARGET * n:.0f} of {n} points ({TARGET * 100:.0f} %). With its undecided points "
        f'counted as possible, the class "{A1}" allows at most {most} ({100 * most / n:.0f} %). The classes that '
        f"reach the target: {', '.join(clear) if clear else 'none'}."
    )
    text += (
        f" No command within the "
        f"actuator's limit avoids a bounce at {int(imp.sum())} points; the robust law's map nonetheless "
        f"records no bounce at {int(robust_missed.sum())} of them "
        f"({int((imp & b.laws['robust']).sum())} settled), eq. (24)'s at {int((imp & b.no_bounce['eq. (24)']).sum())}, "
        f"eq. (15)'s at {int((imp & b.no_bounce['eq. (15)']).sum())}."
    )
    if half:
        text += (
            f" There the contact's half period is {min(half) * 1e3:.2f}-{max(half) * 1e3:.2f} ms: "
            "the tip leaves and returns between two 1 kHz samples."
        )
    text += (
        "\n\nThe map by class (`b`: bounce-free contact possible at 1 kHz, the runs' phase; `a`: "
        "only for a command that may change at any instant; `-`: for no command within the limit; "
        "`?`: undecided), and the robust law's map result (`S`: settled without a bounce, `x`: not):"
        "\n\n```\n" + grid_text(b) + "\n```"
    )
    return text


def markers(text: str) -> str | None:
    m = re.search(rf"<!-- design:{MARK}:begin -->\n(.*?)\n<!-- design:{MARK}:end -->", text, re.S)
    return m.group(1) if m else None


def write(text: str, body: str) -> str:
    pat = re.compile(rf"(<!-- design:{MARK}:begin -->\n).*?(\n<!-- design:{MARK}:end -->)", re.S)
    if not pat.search(text):
        raise SystemExit(f"docs/robust-law.md has no markers for {MARK!r}")
    return pat.sub(lambda m: m.group(1) + body + m.group(2), text)


def figures(b: Bound) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    ks = sorted({p.k_e for p in b.points})
    zs = sorted({p.zeta for p in b.points})
    names = [
        A1,
        B1,
        "(c) 4 kHz, the runs' phase",
        "(c) 1 kHz, limit x4, the runs' phase",
    ]
    cmap = ListedColormap(["#d7191c", "#bbbbbb", "#2c7bb6"])
    # Two by two, so that at the width a document shows it the labels and the S marks stay legible.
    fig, grid = plt.subplots(2, 2, figsize=(11, 8), sharex=True, sharey=True)
    axes = list(grid.ravel())
    for ax, name in zip(axes, names):
        t = b.tiers[name]
        img = np.zeros((len(zs), len(ks)))
        for j, p in enumerate(b.points):
            v = t.verdicts[j].feasible
            img[zs.index(p.zeta), ks.index(p.k_e)] = 2 if v else 0 if v is False else 1
            if b.laws["robust"][j]:
                ax.text(
                    ks.index(p.k_e), zs.index(p.zeta), "S", ha="center", va="center", fontsize=8
                )
        ax.imshow(img, origin="lower", cmap=cmap, vmin=-0.5, vmax=2.5, aspect="auto")
        ax.set_xticks(range(0, len(ks), 4), [f"{ks[i]:.0e}" for i in range(0, len(ks), 4)])
        ax.set_yticks(range(0, len(zs), 2), [f"{zs[i]:.3f}" for i in range(0, len(zs), 2)])
        ax.set_title(f"{name}: {int(t.feasible.sum())}/{len(b.points)}", fontsize=10)
    for ax in grid[1]:
        ax.set_xlabel("k_e, N/m")
    for ax in grid[:, 0]:
        ax.set_ylabel("zeta")
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(i)) for i in (2, 0, 1)]
    fig.legend(
        handles,
        ["bounce-free contact possible", "impossible (certified)", "undecided"],
        loc="lower center",
        ncol=3,
    )
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)
    print(FIGURE.relative_to(ROOT))


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("cmd", nargs="?", choices=["figures"], help="the figure instead of the tables")
    ap.add_argument(
        "--write", action="store_true", help="the generated block into docs/robust-law.md"
    )
    ap.add_argument(
        "--check", action="store_true", help="fail if docs/robust-law.md's block is stale"
    )
    args = ap.parse_args()
    t0 = time.monotonic()
    b = compute()
    if args.cmd == "figures":
        figures(b)
        return
    body = render(b)
    doc = DOC.read_text()
    if args.check:
        if markers(doc) != body:
            print(f"--- docs/robust-law.md [{MARK}] is stale; regenerated:\n{body}\n")
            raise SystemExit("docs/robust-law.md is stale: run scripts/contact_bound.py --write")
        print(f"docs/robust-law.md: the bound is current ({time.monotonic() - t0:.0f} s)")
    elif args.write:
        DOC.write_text(write(doc, body))
        print("docs/robust-law.md: the bound written")
    else:
        print(body)


if __name__ == "__main__":
    main()
