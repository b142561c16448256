"""The linear programs of the bound: one map point in one class of command, as cells of
constant command, constraint times ``x(t_i) >= 0`` and the response matrices; the program that
proves infeasibility (its dual weights are the candidate Farkas certificate) and the one that
finds a witness command with a margin.

Every ``x(t_i) >= 0`` is necessary for a bounce-free contact, and with the clamp's pull ``p``
taken as a second, outward input (any signal in ``[0, p_max]``) each is linear in the command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .model import Contact

try:
    from scipy.optimize import linprog  # type: ignore[import-untyped, unused-ignore]
except ImportError as e:  # pragma: no cover - the extra's message
    raise ImportError(
        "contact_rs.bound needs scipy: pip install './python[bound]' (or scipy>=1.10)"
    ) from e

CELL_MIN = 1e-5  # the finest command cell of tier (a), s
CELLS_PER_PERIOD = 32  # tier (a)'s command cells; four times finer when undecided
CLAMP_CELLS_PER_PERIOD = 48  # cells of the clamp's force in the proofs
TIMES_PER_PERIOD = 48  # constraint times per contact period
PERIODS = 4.0  # the horizon: contact periods after the impact ...
TAIL = 1.5  # ... and then this many periods with the command held (the witness settles there)
LP_TOL = 1e-7  # least violation (in impact amplitudes) that counts as infeasible


@dataclass
class Problem:
    """One map point in one class of command: cell edges (the command is constant on each
    cell), constraint times and the response matrices, in impact amplitudes per unit of the
    scaled force ``F / F_s``. The clamp's outward force ``p`` (within ``[0, p_max]``, any
    signal) gets cells of its own, ``CLAMP_CELLS_PER_PERIOD`` to a period. ``lo``/``hi`` bound
    each cell's scaled command (equal on a cell whose command the class fixes)."""

    contact: Contact
    edges: np.ndarray
    times: np.ndarray
    continuous: bool  # the command may be any signal (tier (a)): certificates checked so
    f_s: float = field(init=False)
    lo: np.ndarray = field(init=False)
    hi: np.ndarray = field(init=False)
    G: np.ndarray = field(init=False)
    Gv: np.ndarray = field(init=False)
    x_free: np.ndarray = field(init=False)
    v_free: np.ndarray = field(init=False)
    p_max: float = field(init=False)
    _gp: np.ndarray | None = field(init=False, default=None, repr=False)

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
        self._gp = None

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
        """``x`` and ``x'`` at the constraint times per unit scaled force on each cell of
        ``edges``, in impact amplitudes (and per second)."""
        c = self.contact
        d = self.times[:, None] - edges[None, :]
        s, v = c.step(d), c.h(d)
        u = self.f_s / c.scale
        return (s[:, :-1] - s[:, 1:]) * u, (v[:, :-1] - v[:, 1:]) * u

    def hold(self, cells: int, force: float) -> None:
        """Fix the command of the first ``cells`` cells at ``force`` (N): a command the class
        does not choose (a causal law's before its first sample in contact)."""
        r = self.contact.rig
        if not r.f_lo - 1e-12 <= force <= r.f_hi + 1e-12:
            raise ValueError(f"a held force of {force} N outside the range {r.f_lo}..{r.f_hi} N")
        self.lo[:cells] = force / self.f_s
        self.hi[:cells] = force / self.f_s


def cells_continuous(c: Contact, per_period: int) -> np.ndarray:
    """Cell edges of tier (a): ``per_period`` cells to a contact period (at least
    ``CELL_MIN``) over ``PERIODS`` periods, then one cell over ``TAIL`` periods."""
    cell = max(CELL_MIN, math.floor(c.period / per_period / CELL_MIN) * CELL_MIN)
    main = math.ceil(PERIODS * c.period / cell) * cell
    edges: np.ndarray = np.append(
        np.arange(0.0, main - 0.5 * cell, cell), [main, main + TAIL * c.period]
    )
    return edges


def horizon_cells_continuous(c: Contact, per_period: int = CELLS_PER_PERIOD) -> Problem:
    """Tier (a)'s problem: any command signal from the impact."""
    edges = cells_continuous(c, per_period)
    return Problem(c, edges, constraint_times(c, edges[-1]), True)


def horizon_cells_sampled(c: Contact, dt: float, s0: float) -> Problem:
    """Cells of a zero-order hold at period ``dt`` whose first sample comes ``s0`` after the
    impact (``s0 = 0``: at the impact). With ``s0 > 0`` the first cell, ``[0, s0)``, is the
    command held from the last sample before the impact."""
    n = max(3, math.ceil((PERIODS * c.period - s0) / dt))
    tail = max(1, math.ceil(TAIL * c.period / dt))
    first = [0.0] if s0 > 0 else []
    edges = np.array(first + [s0 + j * dt for j in range(n + 1)] + [s0 + (n + tail) * dt])
    return Problem(c, edges, constraint_times(c, edges[-1]), False)


def horizon_cells_causal(c: Contact, dt: float, s0: float, held: float) -> Problem:
    """The causal class's cells: :func:`horizon_cells_sampled` with the command before the
    first sample in contact fixed at ``held`` (N, the approach's). Until that sample every
    surface gives a causal law the same measurements, so it commands the same; the simulation
    applies the command computed from sample ``k`` over ``[t_k, t_k + dt)``, so from the first
    sample in contact on the command may depend on the surface, and the class lets it do so
    freely (an upper bound for every causal law). ``s0 = 0``: the first sample is at the
    impact, and nothing is held."""
    p = horizon_cells_sampled(c, dt, s0)
    if s0 > 0:
        p.hold(1, held)
    return p


def horizon_constant(c: Contact) -> Problem:
    """One cell over the whole horizon: a constant command (in every class of command)."""
    end = (PERIODS + TAIL) * c.period
    return Problem(c, np.array([0.0, end]), constraint_times(c, end), False)


def constraint_times(c: Contact, end: float) -> np.ndarray:
    """``TIMES_PER_PERIOD`` constraint times to a contact period, up to ``end``."""
    step = c.period / TIMES_PER_PERIOD
    out: np.ndarray = np.arange(1, math.floor(end / step) + 1) * step
    return out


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
