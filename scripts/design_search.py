#!/usr/bin/env python3
"""Design of the robust law (docs/robust-law.md): a seeded search over law families inside the
structure of Fig. 2, and the evaluation of the chosen law (the stability map, the constraints,
the Monte Carlo over the rig, the bounds), all through ``contact_rs.sweep``.

    python scripts/design_search.py search            # the seeded search (a few minutes)
    python scripts/design_search.py evaluate --write  # tables of the preset into docs/robust-law.md
    python scripts/design_search.py evaluate --check  # fail if docs/robust-law.md is stale
    python scripts/design_search.py figures           # docs/figures/design_*.png

``search`` prints the best law found; ``Laws::robust()`` (crates/contact-core/src/controller/
robust.rs) holds it, and ``Scenario.robust(environment)`` is that preset in Python. The search
and the evaluation are deterministic: the same seed gives the same candidates and the same
numbers, whatever the thread count.
"""

from __future__ import annotations

import argparse
import itertools
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import contact_rs as cr
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "robust-law.md"
SEED = 2000
SURFACES = ("sponge", "cardboard", "steel")
PULSE_SURFACES = ("sponge", "steel")
F_D = 2.9

# Constraints (docs/robust-law.md, "Objective and constraints").
SETTLE_MAX = 0.150  # s after first contact, within +-5 % of f_d, no bounce
POST_MAX = 0.100  # s from first contact to the switch to post-contact
PULSE_RATIO = 0.5  # pulse deviation against velocity feedback only
OSC_RATIO = 0.5  # contact oscillation rms against velocity feedback only
COMMAND_LIMIT = 20.0  # the amplifier's command range, +-; the preset clamps to it
OSC_SPAN, OSC_WINDOW = 0.3, 20  # s after first contact; samples of the moving mean
PULSE_START, PULSE_LEN, PULSE_AFTER = 1.0, 0.05, 0.1
# The switch to post-contact searched: settle dwells, s (the paper's machine: 20 ms), and settle
# bands, fractions of f_d (the paper's: 5 %). The switch comes at the band's first entry plus the
# dwell.
DWELLS = (0.0, 0.002, 0.005, 0.01, 0.02)
BANDS = (0.05, 0.065, 0.08)
# The Monte Carlo of the selection: draws per surface and their seeds (distinct from the
# evaluation's), the fraction of bounce-free settled draws asked on every surface, and how many
# finalists the full Monte Carlo of the evaluation then checks.
MC_SELECT_DRAWS = 24
BOUNCE_SCALE = 0.005  # s off the surface that a bounce adds 1 to the violation for
MC_SELECT_SEED = 3000
MC_REQUIRED = 0.95
# The timing over the spread: a finalist's reduced Monte Carlo also counts, per surface, the
# draws that meet every limit one draw is judged on (settled without a bounce within
# `SETTLE_MAX`, post-contact within `POST_MAX`, the oscillation and pulse limits), ranked after
# the bounce and before the map, as a fraction of all the draws (the sponge's count stays near
# zero for every law, so a least count over the surfaces would rank by noise). The nominal timing aims
# at a margin: every settle and post time `TIMING_MARGIN` (a fraction of its limit) inside it,
# so that the law the rig's spread moves is not chosen at the edge.
TIMING_MARGIN = 0.15
CHECKED = 6
PER_LAW = 3  # switch criteria of one law among a stage's finalists
STARTS = 2  # law triples of stage 1 refined separately


#: Keyword arguments of every sweep: `executor=` when the script runs on an executor.
SWEEP_KW: dict[str, Any] = {}


def run_sweep(scenario: cr.Scenario, grid: dict[str, list[Any]], **kw: Any) -> cr.SweepResult:
    """`contact_rs.sweep`, locally or on the executor of `--processes` / `--dask`. Traced
    sweeps stay local: their `Run` objects do not cross processes."""
    if kw.get("traces"):
        return cr.sweep(scenario, grid, **kw)
    return cr.sweep(scenario, grid, **SWEEP_KW, **kw)


def at_least(low: int) -> Callable[[str], int]:
    """An argparse type: an integer of at least ``low`` (argparse names the flag and exits 2)."""

    def parse(v: str) -> int:
        try:
            n = int(v)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{v!r} is not an integer") from None
        if n < low:
            raise argparse.ArgumentTypeError(f"{v} is less than {low}")
        return n

    return parse


def use_executor(args: argparse.Namespace) -> None:
    if getattr(args, "dask", None):
        from dask.distributed import Client

        SWEEP_KW["executor"] = Client(args.dask).get_executor()
    elif getattr(args, "processes", None):
        from concurrent.futures import ProcessPoolExecutor

        SWEEP_KW["executor"] = ProcessPoolExecutor(args.processes)


def tf(num: list[float], den: list[float]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    return (tuple(float(x) for x in num), tuple(float(x) for x in den))


# ---------------------------------------------------------------------------------------------
# The stability map (as examples/stability_map.rs builds it).


def substeps_for(w_n: float, dt: float) -> int:
    n = 20
    while w_n * dt / n > 0.1:
        n *= 2
    return n


@dataclass(frozen=True)
class MapPoint:
    k_e: float
    zeta: float
    b_e: float
    substeps: int


def map_points(base: cr.Scenario, nk: int = 17, nz: int = 9) -> list[MapPoint]:
    m = base.inertia / base.link_length**2
    out = []
    for z in np.geomspace(0.01, 0.5, nz):
        for k in np.geomspace(1e3, 1e7, nk):
            w_n = math.sqrt(k / m)
            out.append(
                MapPoint(
                    float(k), float(z), float(2 * z * math.sqrt(k * m)), substeps_for(w_n, base.dt)
                )
            )
    return out


def at_point(s: cr.Scenario, p: MapPoint) -> cr.Scenario:
    """`s` in contact with the map point's environment, sub-steps raised for its stiffness."""
    m = s.inertia / s.link_length**2
    return s.replace(k_e=p.k_e, b_e=p.b_e, substeps=substeps_for(math.sqrt(p.k_e / m), s.dt))


def post_contact_view(s: cr.Scenario) -> cr.Scenario:
    """The same scenario with the post-contact factor folded into G_f, for the linear loop."""
    num, den = s.g_f
    return s.replace(g_f=(tuple(x * s.post_contact_gain for x in num), den))


@dataclass
class MapResult:
    settled_no_bounce: np.ndarray  # bool per candidate x point
    bounces: np.ndarray
    verdicts: np.ndarray  # one-letter codes
    radius: np.ndarray  # worst spectral radius (transition and post-contact loops)

    @property
    def score(self) -> np.ndarray:
        return self.settled_no_bounce.sum(axis=1)


def evaluate_map(
    base: cr.Scenario, grid: dict[str, list[Any]], points: list[MapPoint]
) -> MapResult:
    """Every grid candidate at every map point: one `sweep` per point over the candidates."""
    cols = []
    for p in points:
        c = run_sweep(at_point(base, p), grid).columns
        cols.append(c)
    n = len(cols[0]["verdict"])
    ok = np.stack([(c["verdict"] == "settled") & (c["bounces"] == 0) for c in cols], axis=1)
    bounces = np.stack([c["bounces"] for c in cols], axis=1)
    verdicts = np.stack([np.array([v[0].upper() for v in c["verdict"]]) for c in cols], axis=1)
    radius = np.zeros((n, len(points)))
    # The linear loops need the candidate scenarios: rebuild them from the grid order.
    res = run_sweep(base.replace(duration=1e-3), grid)
    for i in range(n):
        s = res.scenario(i).replace(duration=base.duration)
        for j, p in enumerate(points):
            q = at_point(s, p)
            r = [cr.spectral_radius(q, "force"), cr.spectral_radius(post_contact_view(q), "force")]
            radius[i, j] = max(x if x is not None else math.inf for x in r)
    return MapResult(ok, bounces, verdicts, radius)


# ---------------------------------------------------------------------------------------------
# The constraints on the paper's surfaces.


def osc_rms(run: cr.Run) -> float:
    """RMS of f_f about its 20 ms moving mean over the first 0.3 s of contact: the contact
    oscillation (bounces and ringing), not the slow rise to f_d."""
    fc = run.metrics["first_contact"]
    if fc is None:
        return math.inf
    dt = float(run.t[1] - run.t[0])
    i0 = int(round(fc / dt))
    f = run.force[i0 : i0 + int(round(OSC_SPAN / dt))]
    w = OSC_WINDOW
    mean = np.convolve(
        np.pad(f, (w // 2, w - 1 - w // 2), mode="edge"), np.ones(w) / w, mode="valid"
    )
    return float(np.sqrt(np.mean((f - mean) ** 2)))


def grip(run: cr.Run) -> float:
    """The least force from the first peak after first contact to 100 ms after contact, over
    f_d: how near the tip comes to leaving the surface (0: it does)."""
    fc = run.metrics["first_contact"]
    if fc is None:
        return 0.0
    dt = float(run.t[1] - run.t[0])
    f = run.force[int(round(fc / dt)) : int(round((fc + 0.1) / dt))]
    rising = np.flatnonzero(np.diff(f) < 0)
    return float(f[rising[0] :].min() / F_D) if len(rising) else 1.0


def post_time(run: cr.Run) -> float:
    fc = run.metrics["first_contact"]
    t = [e["t"] for e in run.events if e["to"] == "post_contact"]
    return t[0] - fc if t and fc is not None else math.inf


def pulse_deviation(run: cr.Run) -> float:
    w = (run.t >= PULSE_START) & (run.t < PULSE_START + PULSE_LEN + PULSE_AFTER)
    return float(np.abs(run.force[w] - F_D).max())


def peak_command(run: cr.Run) -> float:
    return float(np.abs(run.u_f + run.u_p + run.u_v + run.u_a).max())


def with_pulse(s: cr.Scenario) -> cr.Scenario:
    return s.replace(
        duration=PULSE_START + 0.5,
        pulse_start=PULSE_START,
        pulse_duration=PULSE_LEN,
        pulse_amplitude=F_D,
    )


@dataclass
class FiguresOfMerit:
    """The constrained figures of merit of one candidate."""

    settle: dict[str, float] = field(default_factory=dict)
    bounces: dict[str, int] = field(default_factory=dict)
    time_out: dict[str, float] = field(default_factory=dict)  # s out of contact after first contact
    grip: dict[str, float] = field(default_factory=dict)  # least force after the impact peak / f_d
    verdict: dict[str, str] = field(default_factory=dict)
    post: dict[str, float] = field(default_factory=dict)
    osc: dict[str, float] = field(default_factory=dict)
    pulse: dict[str, float] = field(default_factory=dict)
    command: float = 0.0

    def failed(self, ref: FiguresOfMerit) -> list[str]:
        """The constraints that do not hold, by name."""
        out = []
        for e in SURFACES:
            if self.bounces[e] or self.verdict[e] != "settled" or self.settle[e] > SETTLE_MAX:
                out.append(f"{e} settle {self.settle[e]:.3f} s, {self.bounces[e]} bounces")
            if self.post[e] > POST_MAX:
                out.append(f"{e} post {self.post[e]:.3f} s")
        for e in ("cardboard", "steel"):
            if self.osc[e] > OSC_RATIO * ref.osc[e]:
                out.append(f"{e} oscillation rms {self.osc[e]:.3f} N")
        for e in PULSE_SURFACES:
            if self.pulse[e] > PULSE_RATIO * ref.pulse[e]:
                out.append(f"{e} pulse deviation {self.pulse[e]:.2f} N")
        if self.command > COMMAND_LIMIT:
            out.append(f"command {self.command:.1f}")
        return out

    def take_impact(self, env: str, run: cr.Run) -> None:
        """Fills in the figures of the impact run `run` on surface `env`."""
        m = run.metrics
        st = m["settling_time"]
        self.settle[env] = st if st is not None else math.inf
        self.bounces[env] = int(m["bounces"])
        self.time_out[env] = float(m["time_out_of_contact"])
        self.grip[env] = grip(run)
        self.verdict[env] = m["verdict"]
        self.post[env] = post_time(run)
        self.osc[env] = osc_rms(run)
        self.command = max(self.command, peak_command(run))

    def slack(self, ref: FiguresOfMerit) -> float:
        """The least relative margin to a limit (negative when one is missed; -1 per bounce or
        unsettled surface; for the bounce, the grip: how close the force comes to zero after the
        impact peak): the tie-break among the candidates that meet every constraint."""
        m = [1.0 - self.command / COMMAND_LIMIT]
        for e in SURFACES:
            m += [1.0 - self.settle[e] / SETTLE_MAX, 1.0 - self.post[e] / POST_MAX]
            m.append(-float(self.bounces[e] + (self.verdict[e] != "settled")) or self.grip[e])
        m += [1.0 - self.osc[e] / (OSC_RATIO * ref.osc[e]) for e in ("cardboard", "steel")]
        m += [1.0 - self.pulse[e] / (PULSE_RATIO * ref.pulse[e]) for e in PULSE_SURFACES]
        return max(-1e9, min(m))

    def timing_slack(self) -> float:
        """The least relative margin of the settle and post times to their limits, over the
        surfaces (negative when one is missed)."""
        m = [1.0 - self.settle[e] / SETTLE_MAX for e in SURFACES]
        m += [1.0 - self.post[e] / POST_MAX for e in SURFACES]
        return max(-1e9, min(m))

    def meets(self, env: str, ref: FiguresOfMerit) -> bool:
        """Whether the run on `env` meets every limit one surface is judged on: settled without
        a bounce within `SETTLE_MAX`, post-contact within `POST_MAX`, and, where they apply, the
        oscillation and pulse limits."""
        ok = self.verdict[env] == "settled" and self.bounces[env] == 0
        ok = ok and self.settle[env] <= SETTLE_MAX and self.post[env] <= POST_MAX
        if env in ("cardboard", "steel"):
            ok = ok and self.osc[env] <= OSC_RATIO * ref.osc[env]
        if env in PULSE_SURFACES:
            ok = ok and self.pulse[env] <= PULSE_RATIO * ref.pulse[env]
        return ok

    def violation(self, ref: FiguresOfMerit) -> float:
        """Sum of the relative constraint violations (0: every constraint holds)."""
        v = 0.0
        for e in SURFACES:
            v += max(0.0, self.settle[e] / SETTLE_MAX - 1.0)
            # A bounce costs 1, and more the longer the tip is off the surface, so the search
            # sees a shorter bounce as progress.
            v += self.bounces[e] + self.time_out[e] / BOUNCE_SCALE + (self.verdict[e] != "settled")
            v += max(0.0, self.post[e] / POST_MAX - 1.0)
        for e in ("cardboard", "steel"):
            v += max(0.0, self.osc[e] / (OSC_RATIO * ref.osc[e]) - 1.0)
        for e in PULSE_SURFACES:
            v += max(0.0, self.pulse[e] / (PULSE_RATIO * ref.pulse[e]) - 1.0)
        v += max(0.0, self.command / COMMAND_LIMIT - 1.0)
        return v


def evaluate_constraints(base: cr.Scenario, grid: dict[str, list[Any]]) -> list[FiguresOfMerit]:
    """The constrained figures of every grid candidate (in sweep row order), with `base` on
    each paper surface. Traced sweeps are run one value of the first two axes at a time, to
    bound the memory the traces take."""
    keys = list(grid)[:2]
    figs: list[FiguresOfMerit] = []
    for values in itertools.product(*(grid[k] for k in keys)):
        part = dict(grid, **{k: [v] for k, v in zip(keys, values)})
        chunk: list[FiguresOfMerit] = []
        for env in SURFACES:
            res = run_sweep(base.replace(environment=env), part, traces=True)
            if not chunk:
                chunk = [FiguresOfMerit() for _ in range(len(res))]
            for f, run in zip(chunk, res.traces or []):
                f.take_impact(env, run)
        for env in PULSE_SURFACES:
            res = run_sweep(with_pulse(base.replace(environment=env)), part, traces=True)
            for f, run in zip(chunk, res.traces or []):
                f.pulse[env] = pulse_deviation(run)
                f.command = max(f.command, peak_command(run))
        figs += chunk
    return figs


def velocity_reference() -> FiguresOfMerit:
    """Velocity feedback only (Figs. 5 and 9): the reference of the ratio constraints."""
    return evaluate_constraints(cr.Scenario.paper("steel", "velocity"), {"feedback": ["velocity"]})[
        0
    ]


# ---------------------------------------------------------------------------------------------
# The search.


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

    def g_f(self):
        if self.z_f > 0 and self.p_f > 0:
            return tf([self.k_f * self.p_f / self.z_f, self.k_f * self.p_f], [1, self.p_f, 0])
        if self.z_f > 0:
            return tf([self.k_f / self.z_f, self.k_f], [1, 0])
        return tf([self.k_f], [1, 0])

    def g_a(self):
        if self.w_h > 0:
            return tf([self.k_a, 0], [1, self.w_h + self.w_a, self.w_h * self.w_a])
        if self.z_l > 0:
            p = self.p_l
            return tf([self.k_a * p / self.z_l, self.k_a * p], [1, self.w_a + p, self.w_a * p])
        return tf([self.k_a], [1, self.w_a])

    def g_v(self):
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
    return float(np.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_force_law(rng: np.random.Generator) -> tuple[float, ...]:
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


def random_axes(
    rng: np.random.Generator, n_f: int, n_a: int, n_v: int, n_p: int
) -> dict[str, list]:
    """Independent random values per law (a random product design: every G_f with every G_a,
    G_v, post-contact factor and switch criterion)."""
    return {
        "g_f": [random_force_law(rng) for _ in range(n_f)],
        "g_a": [random_accel_law(rng) for _ in range(n_a)],
        "g_v": [random_velocity_law(rng) for _ in range(n_v)],
        "post_contact_gain": [log_uniform(rng, 0.02, 0.5) for _ in range(n_p)],
        "settle_dwell": list(DWELLS[1:4]),
        "settle_band": list(BANDS[:2]),
    }


def candidates_of(axes: dict[str, list]) -> list[Candidate]:
    """The candidates in sweep row order (last axis fastest)."""
    out = []
    for f in axes["g_f"]:
        for a in axes["g_a"]:
            for v in axes["g_v"]:
                for pg in axes["post_contact_gain"]:
                    for dwell in axes["settle_dwell"]:
                        for band in axes["settle_band"]:
                            out.append(Candidate(*f, *a, *v, pg, dwell, band))
    return out


NEUTRAL = Candidate(1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1)


def grid_of(axes: dict[str, list]) -> dict[str, list]:
    def law(kind: str, fields: tuple[str, ...], values: tuple[float, ...]):
        return getattr(replace(NEUTRAL, **dict(zip(fields, values))), kind)()

    return {
        "g_f": [law("g_f", F_AXIS, x) for x in axes["g_f"]],
        "g_a": [law("g_a", A_AXIS, x) for x in axes["g_a"]],
        "g_v": [law("g_v", V_AXIS, x) for x in axes["g_v"]],
        "post_contact_gain": list(axes["post_contact_gain"]),
        "settle_dwell": list(axes["settle_dwell"]),
        "settle_band": list(axes["settle_band"]),
    }


def around(rng: np.random.Generator, c: Candidate, n: int, sigma: float) -> dict[str, list]:
    """A product design of log-normal perturbations of `c` in its own families (the first
    value of each axis is `c` itself), with every switch criterion."""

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
        "settle_band": list(BANDS),
    }


def scaled_grid(c: Candidate) -> dict[str, list]:
    """A grid around `c` in its own families: the gains and corners of its laws scaled by
    fixed factors (more acceleration damping from a lower corner, less velocity damping, a
    faster force law with a slower post-contact one), with every switch criterion."""
    return {
        "g_f": [(c.k_f * x, c.z_f, c.p_f) for x in (1.0, 1.15, 1.3)],
        "g_a": [
            (c.k_a * x, c.w_a * y, c.w_h, c.z_l, c.p_l)
            for x in (1.0, 1.5, 2.0, 2.5, 3.0)
            for y in (0.3, 0.45, 0.6, 1.0)
        ],
        "g_v": [(c.k_v * x, c.w_v, c.w_hv) for x in (0.6, 0.8, 1.0)],
        "post_contact_gain": [c.post_contact_gain * x for x in (0.75, 0.87, 1.0)],
        "settle_dwell": list(DWELLS),
        "settle_band": list(BANDS),
    }


def search_base() -> cr.Scenario:
    return cr.Scenario.robust("steel")


LOG: list[str] = []


def say(line: str) -> None:
    print(line, flush=True)
    LOG.append(line)


@dataclass
class Scored:
    """A finalist: its nominal violation, slack and timing slack, its Monte Carlo counts per
    surface (settled without a bounce; meeting every limit of a draw, the timing too), its map
    score."""

    cand: Candidate
    violation: float
    slack: float
    mc_ok: tuple[int, ...]
    mc_timely: tuple[int, ...]
    draws: int
    score: int
    stable: bool
    timing_slack: float = 0.0

    def key(self) -> tuple:
        """Stable loops, then the least nominal violation (0: every constraint), then the Monte
        Carlo's bounce-free draws on the worst surface, then, for laws at `MC_REQUIRED` or more
        there, the draws meeting every limit (the timing) of all surfaces' draws, the nominal
        timing margin up to `TIMING_MARGIN` and the map, then the rest of the Monte Carlo."""
        worst = min(self.mc_ok) / self.draws
        timely = sum(self.mc_timely) / (len(self.mc_timely) * self.draws)
        return (
            self.stable,
            -round(self.violation, 6),
            worst,
            timely if worst >= MC_REQUIRED else 0.0,
            min(round(self.timing_slack, 6), TIMING_MARGIN),
            self.score if worst >= MC_REQUIRED else 0,
            sum(self.mc_ok),
            self.slack,
        )

    def line(self) -> str:
        ok = ", ".join(f"{e} {n}/{self.draws}" for e, n in zip(SURFACES, self.mc_ok))
        timely = ", ".join(f"{n}" for n in self.mc_timely)
        return (
            f"violation {self.violation:.3f}, timing slack {self.timing_slack:.2f}, Monte Carlo "
            f"settled without a bounce: {ok}; meeting every limit: {timely}; "
            f"map {self.score:3d}/153, linear loops stable: {self.stable}"
        )


def score_candidate(
    c: Candidate,
    base: cr.Scenario,
    ref: FiguresOfMerit,
    points,
    draws: int,
    seed: int,
    fig: FiguresOfMerit | None = None,
) -> Scored:
    s = base.replace(**c.controller())
    f = fig if fig is not None else evaluate_constraints(s, one(s))[0]
    mc = monte_carlo(s, draws, seed, noise=True)
    mres = evaluate_map(base, {k: [v] for k, v in c.controller().items()}, points)
    ok = tuple(
        sum(g.verdict[e] == "settled" and g.bounces[e] == 0 for g in mc[e]) for e in SURFACES
    )
    timely = tuple(sum(g.meets(e, ref) for g in mc[e]) for e in SURFACES)
    return Scored(
        c,
        f.violation(ref),
        f.slack(ref),
        ok,
        timely,
        draws,
        int(mres.score[0]),
        bool((mres.radius < 1.0).all()),
        f.timing_slack(),
    )


#: Corner rigs of the Monte Carlo's spread, where a bounce comes first (a heavy link, a weak
#: amplifier, weak motion sensors), and the surfaces they are tried on.
CORNERS = (
    {"inertia": 1.3, "amplifier_gain": 0.7},
    {"inertia": 1.3, "amplifier_gain": 0.7, "tachometer_gain": 0.7, "accelerometer_gain": 0.7},
    {"inertia": 1.2, "amplifier_gain": 0.8, "force_gain": 1.3},
)
CORNER_SURFACES = ("cardboard", "steel")


def corner_score(base: cr.Scenario, grid: dict[str, list[Any]]) -> np.ndarray:
    """Per grid row, how many corner rigs (x surfaces) settle without a bounce: a cheap proxy,
    one untraced `sweep` per rig and surface over the whole product, for the Monte Carlo."""
    total = 0
    for env in CORNER_SURFACES:
        for rig in CORNERS:
            s = base.replace(environment=env, **{k: getattr(base, k) * x for k, x in rig.items()})
            c = run_sweep(s, grid).columns
            total = total + ((c["verdict"] == "settled") & (c["bounces"] == 0)).astype(int)
    return np.asarray(total)


STABLE: dict[tuple, bool] = {}


def linear_loops_stable(base: cr.Scenario, c: Candidate, points: list[MapPoint]) -> bool:
    """The discrete force loop stable at every map point, with the transition's G_f and with
    the post-contact one (the switch criterion does not enter the linear loop)."""
    law = (c.g_f(), c.g_a(), c.g_v(), c.post_contact_gain)
    if law not in STABLE:
        s = base.replace(**c.controller())
        radius = 0.0
        for p in points:
            q = at_point(s, p)
            for r in (
                cr.spectral_radius(q, "force"),
                cr.spectral_radius(post_contact_view(q), "force"),
            ):
                radius = max(radius, r if r is not None else math.inf)
        STABLE[law] = radius < 1.0
    return STABLE[law]


def run_stage(name, axes, base, ref, points, finalists, draws):
    """Every candidate of the product on the nominal constraints; the `finalists` least
    violating (most slack among the feasible) through the reduced Monte Carlo and the map."""
    cands = candidates_of(axes)
    grid = grid_of(axes)
    figs = evaluate_constraints(base, grid)
    viol = np.array([f.violation(ref) for f in figs])
    slack = np.array([f.slack(ref) for f in figs])
    timing = np.array([min(round(f.timing_slack(), 6), TIMING_MARGIN) for f in figs])
    corner = corner_score(base, grid)
    # The finalists: least violation, then the most corner rigs settled without a bounce, then
    # the nominal timing margin up to `TIMING_MARGIN`, then most slack, among the candidates
    # whose linear loops are stable at every map point, at most `PER_LAW` switch criteria per
    # law.
    order, per_law = [], {}
    for i in np.lexsort((-slack, -timing, -corner, np.round(viol, 6))):
        c = cands[i]
        law = (c.g_f(), c.g_a(), c.g_v(), c.post_contact_gain)
        if per_law.get(law, 0) >= PER_LAW or not linear_loops_stable(base, c, points):
            continue
        per_law[law] = per_law.get(law, 0) + 1
        order.append(i)
        if len(order) == finalists:
            break
    scored = [
        score_candidate(cands[i], base, ref, points, draws, MC_SELECT_SEED, figs[i]) for i in order
    ]
    feasible = int((viol == 0.0).sum())
    say(
        f"{name}: {len(cands)} candidates, {feasible} meet every constraint; {len(order)} finalists:"
    )
    for s in sorted(scored, key=Scored.key, reverse=True)[:3]:
        say(f"  {s.line()}")
        say(f"    {describe(s.cand)}")
    return scored


def describe(c: Candidate) -> str:
    return (
        f"G_f = {c.g_f()}, G_a = {c.g_a()}, G_v = {c.g_v()}, "
        f"post_contact_gain = {c.post_contact_gain:.4g}, settle_dwell = {c.settle_dwell:g}, "
        f"settle_band = {c.settle_band:g}"
    )


def pick(scored: list[Scored]) -> Scored:
    """The best finalist by `Scored.key`."""
    return max(scored, key=Scored.key)


def cmd_search(args) -> None:
    rng = np.random.default_rng(args.seed)
    base = search_base()
    ref = velocity_reference()
    points = map_points(base)
    n = (3, 6, 3, 2) if args.quick else (8, 24, 8, 3)
    finalists = 6 if args.quick else 40
    draws = 6 if args.quick else MC_SELECT_DRAWS
    every = run_stage(
        "stage 1 (random product design)", random_axes(rng, *n), base, ref, points, finalists, draws
    )
    # Refine the best few distinct law triples of stage 1 separately (a multi-start: one
    # basin's bounce is a step the perturbations may not cross), and the nominal optimum of the
    # earlier, nominal-only search, so the search never ends below it.
    anchor = score_candidate(ANCHOR, base, ref, points, draws, MC_SELECT_SEED)
    say(f"anchor (the earlier nominal optimum): {anchor.line()}")
    every.append(anchor)
    starts, laws = [anchor], {(ANCHOR.g_f(), ANCHOR.g_a(), ANCHOR.g_v())}
    for s in sorted(every, key=Scored.key, reverse=True):
        triple = (s.cand.g_f(), s.cand.g_a(), s.cand.g_v())
        if triple not in laws:
            laws.add(triple)
            starts.append(s)
        if len(starts) == (2 if args.quick else STARTS):
            break
    stages = ((2, 0.35), (3, 0.2)) if args.quick else ((2, 0.0), (3, 0.2), (4, 0.1), (5, 0.05))
    for k, best in enumerate(starts, 1):
        for stage, sigma in stages:
            if stage == 2 and not args.quick:
                axes = scaled_grid(best.cand)
                name = f"start {k}, stage 2 (a grid of scaled gains and corners)"
            else:
                axes = around(rng, best.cand, 3 if args.quick else 5, sigma)
                name = f"start {k}, stage {stage} (around the best, sigma {sigma})"
            scored = run_stage(name, axes, base, ref, points, finalists // 4, draws)
            every += scored
            best = pick(scored + [best])
    # The check: the best few (distinct) finalists with the full Monte Carlo of the evaluation,
    # seeds as there, and the earlier preset beside them.
    top, seen = [], {INCUMBENT}
    for s in sorted(every, key=Scored.key, reverse=True):
        if s.cand not in seen:
            seen.add(s.cand)
            top.append(s)
        if len(top) == (2 if args.quick else CHECKED):
            break
    draws_full = 10 if args.quick else MC_DRAWS
    checked = [score_candidate(s.cand, base, ref, points, draws_full, SEED) for s in top]
    say(
        f"check: the best {len(top)} finalists with {draws_full} draws per surface (the evaluation's seeds):"
    )
    for s in checked:
        say(f"  {s.line()}")
    incumbent = score_candidate(INCUMBENT, base, ref, points, draws_full, SEED)
    say(f"  the earlier preset (bounce-free, then the map): {incumbent.line()}")
    checked.append(incumbent)
    best = pick(checked)
    say(f"best (seed {args.seed}): {best.line()}")
    say(f"  {best.cand}")
    say(f"  {describe(best.cand)}")
    c = best.cand
    body = "```\n" + "\n".join(LOG) + "\n```"
    if args.write or args.check:
        doc = DOC.read_text()
        if args.check:
            if markers(doc).get("search") != body:
                raise SystemExit("docs/robust-law.md: the search section is stale (search --write)")
            print("docs/robust-law.md: the search section is current")
            preset = cr.Scenario.robust("steel")
            found = tuple(c.controller().values())
            have = tuple(getattr(preset, k) for k in c.controller())
            if found != have:
                raise SystemExit(
                    f"Laws::robust() is not the law the search finds: {have} != {found}"
                )
            print("Laws::robust() is the law the search finds")
        else:
            DOC.write_text(replace_sections(doc, {"search": body}))


# ---------------------------------------------------------------------------------------------
# The evaluation of the preset.

ETA = ("eq. (24)", "eq. (15)", "robust")
MC_DRAWS = 200
MC_SPREAD = 0.3
MC_FIELDS = ("inertia", "amplifier_gain", "force_gain", "tachometer_gain", "accelerometer_gain")
# Sensor noise in physical units: force (N), joint velocity (rad/s), tip acceleration (m/s^2).
NOISE = {"force": 0.02, "velocity": 0.005, "acceleration": 0.1}


def configurations() -> dict[str, cr.Scenario]:
    """The three laws compared, on steel (the environment is replaced per point or surface)."""
    eq24 = cr.Scenario.paper("steel", "accel_velocity")
    eq15 = cr.Scenario.paper_analytic("steel", "accel_velocity")
    return {"eq. (24)": eq24, "eq. (15)": eq15, "robust": cr.Scenario.robust("steel")}


def noisy(s: cr.Scenario, scale: float = 1.0) -> cr.Scenario:
    return s.replace(
        force_noise=scale * NOISE["force"] * s.force_gain,
        tachometer_noise=scale * NOISE["velocity"] * s.tachometer_gain,
        accelerometer_noise=scale * NOISE["acceleration"],
    )


def one(s: cr.Scenario) -> dict[str, list[Any]]:
    """A one-row grid: `s` as it is."""
    return {"seed": [s.seed]}


def fmt_s(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{x * 1000:.0f} ms"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def map_text(m: MapResult, points: list[MapPoint], i: int = 0) -> str:
    ks = sorted({p.k_e for p in points})
    zs = sorted({p.zeta for p in points})
    lines = ["   zeta " + " ".join(f"{k:7.1e}" for k in ks)]
    for z in zs:
        row = []
        for k in ks:
            j = next(n for n, p in enumerate(points) if p.k_e == k and p.zeta == z)
            star = "*" if m.radius[i, j] >= 1.0 else ""
            # A run with bounces is an impact oscillator: its count and even its verdict move
            # with the last bit of b_e, so the map shows only that it bounced.
            cell = "b" if m.bounces[i, j] > 0 else m.verdicts[i, j]
            row.append(f"{cell}{star}".rjust(7))
        lines.append(f"  {z:.3f} " + " ".join(row))
    return "\n".join(lines)


def section_map(
    confs: dict[str, cr.Scenario], points: list[MapPoint]
) -> tuple[str, dict[str, MapResult]]:
    results = {name: evaluate_map(s, one(s), points) for name, s in confs.items()}
    rows = []
    for name, m in results.items():
        bounced = m.bounces[0] > 0
        rows.append(
            [
                name,
                f"**{int(m.score[0])}** ({100 * m.score[0] / len(points):.0f} %)",
                f"{int((~bounced & (m.verdicts[0] != 'S')).sum())}",
                f"{int(bounced.sum())}",
                f"{int((m.radius[0] >= 1.0).sum())}",
            ]
        )
    text = table(
        [
            "law",
            "settled without a bounce",
            "not settled, no bounce",
            "bounced",
            "linear loop unstable",
        ],
        rows,
    )
    text += (
        "\n\nThe robust law over the map (`S`/`O`/`D`: settled, sustained oscillation, diverging, "
        "without a bounce; `b`: bounced; `*`: a linear loop unstable):\n\n```\n"
    )
    text += map_text(results["robust"], points) + "\n```"
    return text, results


def section_constraints(
    confs: dict[str, cr.Scenario], ref: FiguresOfMerit
) -> tuple[str, dict[str, FiguresOfMerit]]:
    figs = {name: evaluate_constraints(s, one(s))[0] for name, s in confs.items()}
    figs = {"velocity only": ref, **figs}
    rows = []
    for name, f in figs.items():
        cells = [name]
        for e in SURFACES:
            b = f.bounces[e]
            cells.append(f"{f.verdict[e][:7]}, {b} b, {fmt_s(f.settle[e])} / {fmt_s(f.post[e])}")
        cells += [f"{f.osc[e]:.3f} N" for e in ("cardboard", "steel")]
        cells += [f"{f.pulse[e]:.2f} N" for e in PULSE_SURFACES]
        cells.append(f"{f.command:.1f}")
        rows.append(cells)
    header = ["law"] + [f"{e}: verdict, bounces, settle / post" for e in SURFACES]
    header += [
        "osc. rms cardboard",
        "osc. rms steel",
        "pulse dev. sponge",
        "pulse dev. steel",
        "peak demand",
    ]
    limits = (
        f"Limits: settle within {SETTLE_MAX * 1000:.0f} ms with no bounce; post-contact within "
        f"{POST_MAX * 1000:.0f} ms; oscillation rms at most {OSC_RATIO * ref.osc['cardboard']:.3f} N "
        f"(cardboard) and {OSC_RATIO * ref.osc['steel']:.3f} N (steel); pulse deviation at most "
        f"{PULSE_RATIO * ref.pulse['sponge']:.2f} N (sponge) and {PULSE_RATIO * ref.pulse['steel']:.2f} N "
        f"(steel); |command| at most {COMMAND_LIMIT:.0f}. Violation of the robust law: "
        f"{figs['robust'].violation(ref):.3f} (0: every constraint holds)."
    )
    return table(header, rows) + "\n\n" + limits, figs


def mc_draws(
    env: str,
    seed: int,
    noise: bool = True,
    base: cr.Scenario | None = None,
    draws: int | None = None,
) -> list[cr.Scenario]:
    """The Monte Carlo's rigs on `env`: each draw scales the link inertia, the amplifier gain
    and each sensor gain of `base` (the preset) by an independent factor in [0.7, 1.3]."""
    rng = np.random.default_rng(seed)
    base = (base or cr.Scenario.robust(env)).replace(environment=env)
    base = noisy(base) if noise else base
    out = []
    for i in range(MC_DRAWS if draws is None else draws):
        f = {k: getattr(base, k) * (1.0 + rng.uniform(-MC_SPREAD, MC_SPREAD)) for k in MC_FIELDS}
        out.append(base.replace(seed=i, **f))
    return out


def draw_figures_of_merit(s: cr.Scenario) -> FiguresOfMerit:
    """The constrained figures of one rig on its own surface: the impact, and on sponge and
    steel the pulse run."""
    env = s.environment
    f = FiguresOfMerit()
    f.take_impact(env, (run_sweep(s, one(s), traces=True).traces or [])[0])
    if env in PULSE_SURFACES:
        p = with_pulse(s)
        run = (run_sweep(p, one(p), traces=True).traces or [])[0]
        f.pulse[env] = pulse_deviation(run)
        f.command = max(f.command, peak_command(run))
    return f


def monte_carlo(
    s: cr.Scenario, draws: int, seed: int, noise: bool = True
) -> dict[str, list[FiguresOfMerit]]:
    """The controller of `s` over `draws` rigs per surface (seeds `seed`, `seed + 1`, ... per
    surface)."""
    return {
        env: [draw_figures_of_merit(d) for d in mc_draws(env, seed + n, noise, s, draws)]
        for n, env in enumerate(SURFACES)
    }


FEEDBACKS = ("integral", "velocity", "accel_velocity")


def section_figures(confs: dict[str, cr.Scenario]) -> str:
    """Figs. 4, 5 and 7: each feedback configuration of the paper with the robust laws, beside
    the eq. (24) filters (one sweep each over surface x feedback)."""
    rows = []
    for name in ("eq. (24)", "robust"):
        c = run_sweep(
            confs[name], {"feedback": list(FEEDBACKS), "environment": list(SURFACES)}
        ).columns
        for i in range(len(c["verdict"])):
            st = c["settling_time"][i]
            rows.append(
                [
                    f"{name}, {c['feedback'][i]}",
                    str(c["environment"][i]),
                    str(c["verdict"][i]),
                    str(int(c["bounces"][i])),
                    f"{c['peak_force'][i]:.2f} N",
                    "-" if not np.isfinite(st) else f"{st * 1000:.0f} ms",
                ]
            )
    return table(["laws, feedback", "surface", "verdict", "bounces", "peak force", "settles"], rows)


MCRuns = dict[str, tuple[list[cr.Scenario], list[FiguresOfMerit]]]


def section_montecarlo(ref: FiguresOfMerit) -> tuple[str, dict[str, int], MCRuns]:
    """The Monte Carlo table, the bounce-free counts with noise on, and the noisy draws with
    their figures (for the timing section)."""
    rows = []
    counts: dict[str, int] = {}
    runs: MCRuns = {}
    for n, env, noise in [(n, e, x) for x in (True, False) for n, e in enumerate(SURFACES)]:
        rigs = mc_draws(env, SEED + n, noise)
        figs = [draw_figures_of_merit(s) for s in rigs]
        ok = [f.verdict[env] == "settled" and f.bounces[env] == 0 for f in figs]
        fast = [f.settle[env] <= SETTLE_MAX for f in figs]
        post = np.array([f.post[env] for f in figs])
        settle = np.array([f.settle[env] for f in figs])
        bounces = np.array([f.bounces[env] for f in figs])
        cells = [
            env if noise else f"{env}, no noise",
            f"{sum(ok)}/{len(figs)}",
            f"{sum(a and b for a, b in zip(ok, fast))}/{len(figs)}",
            f"{fmt_s(float(np.median(settle)))} / {fmt_s(float(np.max(settle)))}",
            f"{int((post <= POST_MAX).sum())}/{len(figs)}",
            f"{fmt_s(float(np.median(post)))} / {fmt_s(float(np.max(post)))}",
            f"{int(bounces.max())}",
        ]
        if env in ("cardboard", "steel"):
            osc = np.array([f.osc[env] for f in figs])
            cells.append(
                f"{np.median(osc):.3f} / {osc.max():.3f} N ({OSC_RATIO * ref.osc[env]:.3f})"
            )
        else:
            cells.append("-")
        if env in PULSE_SURFACES:
            pul = np.array([f.pulse[env] for f in figs])
            cells.append(
                f"{np.median(pul):.2f} / {pul.max():.2f} N ({PULSE_RATIO * ref.pulse[env]:.2f})"
            )
        else:
            cells.append("-")
        cells.append(f"{max(f.command for f in figs):.1f}")
        rows.append(cells)
        if noise:
            counts[env] = sum(ok)
            runs[env] = (rigs, figs)
        if env == "steel" and not noise:
            steel = (rigs, figs)
    header = [
        "surface",
        "settled, no bounce",
        "... within 150 ms",
        "settle median / worst",
        "post within 100 ms",
        "post median / worst",
        "most bounces",
        "osc. rms median / worst (limit)",
        "pulse dev. median / worst (limit)",
        "peak demand",
    ]
    # Which rig factors go with a bounce on steel (or, when no draw bounces, with a switch to
    # post-contact later than the limit): the mean factor of those draws against the others.
    draws, figs = steel
    nominal = cr.Scenario.robust("steel")
    bounced = np.array([f.bounces["steel"] > 0 for f in figs])
    what = "bounce"
    if not bounced.any():
        bounced = np.array([f.post["steel"] > POST_MAX for f in figs])
        what = "switch to post-contact later than 100 ms"
    parts = []
    for k in MC_FIELDS:
        x = np.array([getattr(d, k) / getattr(nominal, k) for d in draws])
        parts.append(f"{k} {x[bounced].mean():.2f} against {x[~bounced].mean():.2f}")
    note = (
        f"\n\nOn steel without noise, {int(bounced.sum())} of {len(draws)} draws {what}. Their mean "
        "factors, against those of the other draws: " + "; ".join(parts) + "."
    )
    return table(header, rows) + note, counts, runs


#: Bins of the force loop's gain factor `k_amp k_s` of a draw (against the nominal rig), and the
#: speeds of the transition's force law tried on the draws (`k_f` scaled, the post-contact loop
#: kept).
LOOP_BINS = (0.49, 0.7, 0.85, 1.0, 1.15, 1.3, 1.69)
LOOP_SCALES = tuple(float(x) for x in np.geomspace(0.63, 2.0, 6))
POST_SCALES = tuple(float(x) for x in np.geomspace(0.5, 2.0, 5))


def loop_factor(s: cr.Scenario, nominal: cr.Scenario) -> float:
    """How much a draw moves the force loop's gain `k_amp k_s k_f / l`: its amplifier factor
    times its force-sensor factor (the law and the link are the nominal ones)."""
    return (s.amplifier_gain / nominal.amplifier_gain) * (s.force_gain / nominal.force_gain)


def spread_above(q: float) -> float:
    """The fraction of the rig's spread whose factor `k_amp k_s` is at least `q`: the product
    of two independent uniform factors in [1 - MC_SPREAD, 1 + MC_SPREAD], integrated exactly
    over the first (midpoint rule on a fine grid, closed form in the second)."""
    lo, hi = 1.0 - MC_SPREAD, 1.0 + MC_SPREAD
    u = lo + (hi - lo) * (np.arange(20000) + 0.5) / 20000
    return float(np.mean(np.clip((hi - q / u) / (hi - lo), 0.0, 1.0)))


def speed_scaled(s: cr.Scenario, g: float, h: float = 1.0) -> cr.Scenario:
    """`s` with the transition's force law `g` times faster and the post-contact force loop `h`
    times faster (its factor times `h / g`)."""
    num, den = s.g_f
    return s.replace(
        g_f=(tuple(x * g for x in num), den), post_contact_gain=s.post_contact_gain * h / g
    )


def timing_counts(
    figs: list[FiguresOfMerit], env: str, ref: FiguresOfMerit
) -> tuple[int, int, int]:
    """Draws settled without a bounce within `SETTLE_MAX`, post-contact within `POST_MAX`, and
    meeting every limit."""
    settle = sum(
        f.verdict[env] == "settled" and f.bounces[env] == 0 and f.settle[env] <= SETTLE_MAX
        for f in figs
    )
    return settle, sum(f.post[env] <= POST_MAX for f in figs), sum(f.meets(env, ref) for f in figs)


def section_timing(ref: FiguresOfMerit, runs: MCRuns, points: list[MapPoint]) -> str:
    """The timing over the rig's spread: settle and post times against the draws' force-loop
    factor, what speed of the transition's force law covers most of the spread, and the preset
    against the earlier one (bounce-free, then the map)."""
    nominal = cr.Scenario.robust("steel")
    rows = []
    hard: dict[str, np.ndarray] = {}
    for env in SURFACES:
        rigs, figs = runs[env]
        p = np.array([loop_factor(s, nominal) for s in rigs])
        settle = np.array([f.settle[env] for f in figs])
        post = np.array([f.post[env] for f in figs])
        if env != "sponge":
            hard[env] = post * p
        for k, (lo, hi) in enumerate(zip(LOOP_BINS[:-1], LOOP_BINS[1:])):
            last = k == len(LOOP_BINS) - 2
            j = np.flatnonzero((p >= lo) & ((p <= hi) if last else (p < hi)))
            if not len(j):
                rows.append([env, f"{lo:.2f}-{hi:.2f}", "0", "-", "-", "-"])
                continue
            sub = [figs[i] for i in j]
            n_settle, n_post, n_all = timing_counts(sub, env, ref)
            rows.append(
                [
                    env,
                    f"{lo:.2f}-{hi:.2f}",
                    f"{len(j)}",
                    f"{fmt_s(float(np.median(settle[j])))} / {n_settle}",
                    f"{fmt_s(float(np.median(post[j])))} / {n_post}",
                    f"{n_all}",
                ]
            )
    text = table(
        [
            "surface",
            "k_amp k_s factor",
            "draws",
            "settle median / within 150 ms, no bounce",
            "post median / within 100 ms",
            "meeting every limit",
        ],
        rows,
    )
    # On the hard surfaces the switch comes at about C / p: the post time times the factor.
    parts = []
    for env, c in hard.items():
        c = c[np.isfinite(c)]
        q = float(np.median(c)) / POST_MAX
        parts.append(
            f"{env} {np.median(c) * 1000:.0f} ms (5-95 %: {np.percentile(c, 5) * 1000:.0f}-"
            f"{np.percentile(c, 95) * 1000:.0f} ms), so post-contact within 100 ms needs a factor of "
            f"{q:.2f} or more, {100 * spread_above(q):.0f} % of the spread"
        )
    text += (
        "\n\nOn cardboard and steel the switch to post-contact comes at about C / p for a draw of "
        "factor p: the post time times the factor has a median of " + "; ".join(parts) + "."
    )
    # The same law with its transition's and its post-contact force loops faster or slower: the
    # most of the spread any speeds of the two loops cover.
    srows, best, most = [], (0, 0.0, 0.0, ""), [0, 0, 0]
    for g in LOOP_SCALES:
        cells = [f"{g:.2f}"]
        for h in POST_SCALES:
            counts = []
            for env in SURFACES:
                figs = [draw_figures_of_merit(speed_scaled(s, g, h)) for s in runs[env][0]]
                counts.append(timing_counts(figs, env, ref)[2])
            cells.append(f"{sum(counts)} ({' / '.join(str(n) for n in counts)})")
            best = max(best, (sum(counts), g, h, " / ".join(str(n) for n in counts)))
            most = [max(a, b) for a, b in zip(most, counts)]
        srows.append(cells)
    text += (
        "\n\nThe preset with its two force loops faster or slower, on the same draws, noise on: "
        "the draws meeting every limit, of 600 (sponge / cardboard / steel, of 200 each):\n\n"
    )
    text += table(
        ["transition `k_f` x"] + [f"post-contact loop x {h:.2f}" for h in POST_SCALES], srows
    )
    text += (
        f"\n\nThe best pair of speeds (transition x {best[1]:.2f}, post-contact x {best[2]:.2f}) "
        f"meets every limit in {best[0]} of {3 * MC_DRAWS} draws ({best[3]}). The most any pair "
        f"covers on one surface: "
        + ", ".join(f"{e} {n}/{MC_DRAWS}" for e, n in zip(SURFACES, most))
        + "."
    )
    sponge = cr.Scenario.robust("sponge")
    travel = F_D / sponge.k_e
    band = nominal.settle_band * F_D / sponge.k_e
    text += (
        f" On the sponge, the force reaches f_d at the approach speed "
        f"{travel / sponge.approach_speed * 1000:.0f} ms after contact, so a law meets the 100 ms "
        f"post-contact limit there only by driving the tip in faster than the approach speed, and "
        f"the 150 ms settling only by stopping it within the settle band of "
        f"+-{band * 1000:.1f} mm about the {travel * 1000:.1f} mm yield and holding it there against "
        f"the force noise."
    )
    # The preset against the earlier one: what the timing over the spread costs on the map.
    rows = []
    laws = (
        ("preset", None),
        ("earlier preset (bounce-free, then the map)", INCUMBENT),
        ("the check's timeliest finalist (`k_a` x 0.8)", TIMELIER),
    )
    for name, c in laws:
        s = nominal if c is None else nominal.replace(**c.controller())
        m = evaluate_map(s, one(s), points)
        f = evaluate_constraints(s, one(s))[0]
        cells = [
            name,
            f"{int(m.score[0])}",
            f"{fmt_s(f.settle['sponge'])}",
            f"{f.timing_slack():.2f}",
        ]
        for n, env in enumerate(SURFACES):
            figs = (
                runs[env][1]
                if c is None
                else [draw_figures_of_merit(d) for d in mc_draws(env, SEED + n, True, s)]
            )
            ok = sum(g.verdict[env] == "settled" and g.bounces[env] == 0 for g in figs)
            cells.append(f"{ok} / {timing_counts(figs, env, ref)[2]}")
        rows.append(cells)
    header = ["law", "map: settled, no bounce", "nominal sponge settle", "nominal timing slack"]
    header += [f"{e}: no bounce / every limit" for e in SURFACES]
    text += (
        "\n\nThe preset against the earlier one, and against the law that buys the most timing with "
        "bounce-free draws and map points (Monte Carlo, noise on, 200 draws per surface):\n\n"
    )
    return text + table(header, rows)


def section_margin(ref: FiguresOfMerit) -> str:
    """The trade the nominal optimum makes: the preset with its damping gains (k_v, k_a)
    scaled, judged nominally and over the Monte Carlo's gain draws (no noise)."""
    rows = []
    for scale in (0.75, 1.0, 1.25):

        def damped(s: cr.Scenario, scale: float = scale) -> cr.Scenario:
            (num_v, den_v), (num_a, den_a) = s.g_v, s.g_a
            return s.replace(
                g_v=(tuple(x * scale for x in num_v), den_v),
                g_a=(tuple(x * scale for x in num_a), den_a),
            )

        nominal = damped(cr.Scenario.robust("steel"))
        f = evaluate_constraints(nominal, one(nominal))[0]
        cells = [f"{scale:g}", f"{f.violation(ref):.3f}", "; ".join(f.failed(ref)) or "none"]
        for n, env in enumerate(SURFACES):
            figs = [draw_figures_of_merit(damped(d)) for d in mc_draws(env, SEED + n, noise=False)]
            ok = sum(g.verdict[env] == "settled" and g.bounces[env] == 0 for g in figs)
            cells.append(f"{ok}/{len(figs)}")
        rows.append(cells)
    header = ["k_v, k_a x", "nominal violation", "nominal constraints missed"]
    header += [f"{e}: settled, no bounce (Monte Carlo, no noise)" for e in SURFACES]
    return table(header, rows)


def section_neighbours(ref: FiguresOfMerit, points: list[MapPoint]) -> str:
    """The preset against its neighbours, one parameter scaled at a time: whether a neighbour
    keeps every constraint, and its map score (is the preset's score the most the constraints
    allow near it)."""
    r = cr.Scenario.robust("steel")

    def scale_num(law, x):
        num, den = law
        return (tuple(v * x for v in num), den)

    def scale_corner(law, x):
        num, (one_, w) = law
        return (num, (one_, w * x))

    knobs = [
        ("k_f", lambda s, x: s.replace(g_f=scale_num(s.g_f, x))),
        ("k_a", lambda s, x: s.replace(g_a=scale_num(s.g_a, x))),
        ("w_a", lambda s, x: s.replace(g_a=scale_corner(s.g_a, x))),
        ("k_v", lambda s, x: s.replace(g_v=scale_num(s.g_v, x))),
        ("post_contact_gain", lambda s, x: s.replace(post_contact_gain=s.post_contact_gain * x)),
    ]
    rows = []
    for name, change in knobs:
        cells = [f"`{name}`"]
        for x in (0.85, 1.15):
            s = change(r, x)
            f = evaluate_constraints(s, one(s))[0]
            m = evaluate_map(s, one(s), points)
            missed = f.failed(ref)
            cells.append(
                f"{int(m.score[0])}, "
                + (
                    "every constraint"
                    if not missed
                    else f"misses {len(missed)}: " + "; ".join(missed)
                )
            )
        rows.append(cells)
    return table(["preset with", "x 0.85: map, constraints", "x 1.15: map, constraints"], rows)


def section_bounds(points: list[MapPoint]) -> str:
    r = cr.Scenario.robust("steel")
    variants = [
        ("as designed (1 kHz, accelerometer corner 1 kHz, no noise)", r),
        ("sensor noise on", noisy(r)),
        ("sensor noise x4", noisy(r, 4.0)),
        ("accelerometer corner 200 Hz", r.replace(accelerometer_bandwidth_hz=200.0)),
        ("accelerometer corner 5 kHz", r.replace(accelerometer_bandwidth_hz=5000.0)),
        ("sampling 2 kHz", r.replace(dt=5e-4)),
        ("sampling 4 kHz", r.replace(dt=2.5e-4)),
    ]
    rows = []
    for name, s in variants:
        m = evaluate_map(s, one(s), points)
        mid = [j for j, p in enumerate(points) if 3.2e4 < p.k_e < 1.5e6]
        stiff = [j for j, p in enumerate(points) if p.k_e >= 1.5e6]
        rows.append(
            [
                name,
                f"{int(m.score[0])} ({100 * m.score[0] / len(points):.0f} %)",
                f"{int((m.bounces[0] == 0).sum())}",
                f"{int(m.settled_no_bounce[0, mid].sum())}/{len(mid)}",
                f"{int(m.settled_no_bounce[0, stiff].sum())}/{len(stiff)}",
                f"{int((m.radius[0] >= 1.0).sum())}",
            ]
        )
    header = [
        "robust law, variant",
        "settled without a bounce",
        "no bounce (any verdict)",
        "settled, no bounce at 5.6e4-1e6 N/m",
        "... at 1.8e6-1e7 N/m",
        "linear loop unstable",
    ]
    return table(header, rows)


def section_limits(points: list[MapPoint]) -> str:
    """What the sampling leaves the controller at each stiffness of the map, and the sponge's
    travel at the approach speed."""
    r = cr.Scenario.robust("steel")
    m = r.inertia / r.link_length**2
    rows = []
    for k in sorted({p.k_e for p in points})[::2]:
        w = math.sqrt(k / m)
        rows.append(
            [
                f"{k:.1e}",
                f"{w / (2 * math.pi):.0f} Hz",
                f"{math.pi / w * 1000:.2f} ms ({math.pi / w / r.dt:.1f} samples)",
                f"{math.degrees(w * r.dt / 2):.0f} deg",
            ]
        )
    text = table(
        ["k_e, N/m", "contact mode f_n", "half period (an impact)", "ZOH delay at f_n"], rows
    )
    sponge = cr.Scenario.robust("sponge")
    travel = F_D / sponge.k_e
    text += (
        f"\n\nThe sponge (k_e = {sponge.k_e:.0f} N/m) yields {travel * 1000:.1f} mm under f_d = {F_D} N: "
        f"{travel / sponge.approach_speed * 1000:.0f} ms at the {sponge.approach_speed} m/s approach "
        f"speed, {0.95 * travel / sponge.approach_speed * 1000:.0f} ms to 95 % of it."
    )
    return text


def section_headline(
    maps: dict[str, MapResult],
    figs: dict[str, FiguresOfMerit],
    ref: FiguresOfMerit,
    n: int,
    mc: dict[str, int],
) -> str:
    r, e24, e15 = (int(maps[k].score[0]) for k in ("robust", "eq. (24)", "eq. (15)"))
    failed = figs["robust"].failed(ref)
    target = "reached" if r >= 0.9 * n else "not reached"
    text = (
        f"**Result.** The target (90 % of the map settled without a bounce) is {target}. The "
        f"preset settles without a bounce at {r} of the {n} map points ({100 * r / n:.0f} %), against "
        f"{e24} ({100 * e24 / n:.0f} %) for eq. (24) and {e15} ({100 * e15 / n:.0f} %) for eq. (15), "
        f"with every linear loop stable at every point. "
    )
    if failed:
        text += "Of the constraints it meets all but: " + "; ".join(failed) + "."
    else:
        text += "It meets every constraint on the nominal rig."
    draws = ", ".join(f"{e} {mc[e]}/{MC_DRAWS}" for e in SURFACES)
    text += f" Over the rig's spread (Monte Carlo, noise on) it settles without a bounce in {draws} draws."
    e15_failed = figs["eq. (15)"].failed(ref)
    more = "more" if e15 > r else "fewer"
    text += (
        f" Eq. (15) settles {abs(e15 - r)} {more} map points than the preset, but it misses "
        f"{len(e15_failed)} constraints: " + "; ".join(e15_failed) + "."
    )
    return text


def section_compare(maps: dict[str, MapResult], points: list[MapPoint]) -> str:
    """Where the three laws settle without a bounce, by stiffness band, and where eq. (15) and
    the preset differ."""
    bands = [
        ("1e3-3.2e4 N/m (impact over 2.5 samples or more)", lambda k: k <= 3.2e4 * 1.01),
        ("5.6e4-1e6 N/m (impact over 0.5-2 samples)", lambda k: 3.2e4 * 1.01 < k < 1.5e6),
        ("1.8e6-1e7 N/m (impact between two samples)", lambda k: k >= 1.5e6),
    ]
    ok = {name: m.settled_no_bounce[0] for name, m in maps.items()}
    rows = []
    for label, inside in bands:
        j = np.array([inside(p.k_e) for p in points])
        rows.append(
            [label, f"{int(j.sum())}"]
            + [f"{int(ok[name][j].sum())}" for name in ETA]
            + [
                f"{int((ok['eq. (15)'] & ~ok['robust'])[j].sum())}",
                f"{int((ok['robust'] & ~ok['eq. (15)'])[j].sum())}",
            ]
        )
    header = ["k_e band", "points"] + [f"{name}: settled, no bounce" for name in ETA]
    header += ["eq. (15) only", "robust only"]
    return table(header, rows)


def section_preset() -> str:
    s = cr.Scenario.robust("steel")
    rows = [
        [f"`{k}`", f"`{getattr(s, k)!r}`"]
        for k in (
            "g_f",
            "g_a",
            "g_v",
            "g_p",
            "feedback",
            "topology",
            "post_contact_gain",
            "settle_dwell",
            "settle_band",
            "command_min",
            "command_max",
        )
    ]
    return table(["field", "value (`Scenario.robust`)"], rows)


def markers(text: str) -> dict[str, str]:
    return dict(
        re.findall(r"<!-- design:(\w+):begin -->\n(.*?)\n<!-- design:\1:end -->", text, re.S)
    )


def replace_sections(text: str, sections: dict[str, str]) -> str:
    for name, body in sections.items():
        pat = re.compile(
            rf"(<!-- design:{name}:begin -->\n).*?(\n<!-- design:{name}:end -->)", re.S
        )
        if not pat.search(text):
            raise SystemExit(f"docs/robust-law.md has no markers for {name!r}")
        text = pat.sub(lambda m, body=body: m.group(1) + body + m.group(2), text)
    return text


def cmd_evaluate(args) -> None:
    confs = configurations()
    points = map_points(confs["robust"])
    ref = velocity_reference()
    sections: dict[str, str] = {"preset": section_preset()}
    sections["map"], maps = section_map(confs, points)
    sections["constraints"], figs = section_constraints(confs, ref)
    sections["compare"] = section_compare(maps, points)
    sections["figures"] = section_figures(confs)
    sections["montecarlo"], mc, runs = section_montecarlo(ref)
    sections["timing"] = section_timing(ref, runs, points)
    sections["headline"] = section_headline(maps, figs, ref, len(points), mc)
    sections["margin"] = section_margin(ref)
    sections["bounds"] = section_bounds(points)
    sections["neighbours"] = section_neighbours(ref, points)
    sections["limits"] = section_limits(points)
    doc = DOC.read_text()
    if args.check:
        have = markers(doc)
        stale = [k for k, v in sections.items() if have.get(k) != v]
        if stale:
            for k in stale:
                print(f"--- docs/robust-law.md [{k}] is stale; regenerated:\n{sections[k]}\n")
            raise SystemExit(
                f"docs/robust-law.md is stale ({', '.join(stale)}): run scripts/design_search.py evaluate --write"
            )
        print("docs/robust-law.md: every table is current")
    elif args.write:
        DOC.write_text(replace_sections(doc, sections))
        print("docs/robust-law.md: tables written")
    else:
        for k, v in sections.items():
            print(f"[{k}]\n{v}\n")


# ---------------------------------------------------------------------------------------------
# FiguresOfMerit.


def cmd_figures(args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    out = ROOT / "docs" / "figures"
    confs = configurations()
    points = map_points(confs["robust"])
    ks = sorted({p.k_e for p in points})
    zs = sorted({p.zeta for p in points})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    cmap = ListedColormap(["#2c7bb6", "#abd9e9", "#fdae61", "#d7191c"])
    for ax, (name, s) in zip(axes, confs.items()):
        m = evaluate_map(s, one(s), points)
        img = np.zeros((len(zs), len(ks)))
        for j, p in enumerate(points):
            v, b = m.verdicts[0, j], m.bounces[0, j]
            code = 0 if (v == "S" and b == 0) else 1 if v == "S" else 2 if v == "O" else 3
            img[zs.index(p.zeta), ks.index(p.k_e)] = code
        ax.imshow(
            img,
            origin="lower",
            cmap=cmap,
            vmin=-0.5,
            vmax=3.5,
            aspect="auto",
            extent=(-0.5, len(ks) - 0.5, -0.5, len(zs) - 0.5),
        )
        for j, p in enumerate(points):
            if m.radius[0, j] >= 1.0:
                ax.text(ks.index(p.k_e), zs.index(p.zeta), "*", ha="center", va="center")
        ax.set_xticks(range(0, len(ks), 4), [f"{ks[i]:.0e}" for i in range(0, len(ks), 4)])
        ax.set_yticks(range(0, len(zs), 2), [f"{zs[i]:.3f}" for i in range(0, len(zs), 2)])
        ax.set_title(f"{name}: {int(m.score[0])}/{len(points)} settled without a bounce")
        ax.set_xlabel("k_e, N/m")
    axes[0].set_ylabel("zeta")
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(i)) for i in range(4)]
    fig.legend(
        handles,
        ["settled, no bounce", "settled after bounces", "sustained", "diverging"],
        loc="lower center",
        ncol=4,
    )
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(out / "design_map.png", dpi=110)
    plt.close(fig)

    # Figs. 4/5/7 layout: each feedback configuration on the three surfaces, robust laws against
    # the paper's eq. (24) filters.
    fig, axes = plt.subplots(3, 3, figsize=(15, 8.5), sharex=True)
    for row, fb in enumerate(FEEDBACKS):
        for col, env in enumerate(SURFACES):
            ax = axes[row, col]
            for name, colour in (("eq. (24)", "0.6"), ("robust", "C0")):
                run = cr.simulate(confs[name].replace(environment=env, feedback=fb))
                ax.plot(1000 * run.t, run.force, color=colour, label=name)
            ax.axhline(F_D, color="k", lw=0.5)
            ax.set_title(f"{env}, {fb}")
            ax.set_xlim(0, 600)
        axes[row, 0].set_ylabel("f_f, N")
    for col in range(3):
        axes[2, col].set_xlabel("t, ms")
    axes[0, 0].legend()
    fig.tight_layout()
    fig.savefig(out / "design_transitions.png", dpi=110)
    plt.close(fig)

    # Figs. 9/10 layout: the f_d pulse, velocity only and robust.
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), sharey=True)
    vel = cr.Scenario.paper("steel", "velocity")
    for ax, env in zip(axes, PULSE_SURFACES):
        for name, s, colour in (
            ("velocity only", vel, "0.6"),
            ("eq. (24)", confs["eq. (24)"], "C1"),
            ("robust", confs["robust"], "C0"),
        ):
            run = cr.simulate(with_pulse(s.replace(environment=env)))
            ax.plot(1000 * run.t, run.force, color=colour, label=name)
        run = cr.simulate(with_pulse(confs["robust"].replace(environment=env)))
        ax.plot(1000 * run.t, run.force_desired, "k--", lw=0.7, label="f_d")
        ax.set_xlim(900, 1400)
        ax.set_title(f"{env}: 50 ms f_d pulse")
        ax.set_xlabel("t, ms")
    axes[0].set_ylabel("f_f, N")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(out / "design_pulse.png", dpi=110)
    plt.close(fig)
    print("docs/figures/design_map.png, design_transitions.png, design_pulse.png")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("search", help="the seeded search")
    s.add_argument("--seed", type=at_least(0), default=SEED)
    s.add_argument("--quick", action="store_true", help="a smaller search (for a smoke test)")
    s.add_argument("--write", action="store_true", help="the summary into docs/robust-law.md")
    s.add_argument(
        "--check", action="store_true", help="fail if docs/robust-law.md's summary is stale"
    )
    e = sub.add_parser("evaluate", help="the preset's tables")
    e.add_argument("--write", action="store_true")
    e.add_argument("--check", action="store_true")
    sub.add_parser("figures", help="docs/figures/design_*.png")
    for p in (s, e):
        p.add_argument(
            "--processes", type=at_least(1), help="run the sweeps on a local process pool"
        )
        p.add_argument("--dask", metavar="ADDRESS", help="run the sweeps on a Dask cluster")
    args = ap.parse_args()
    use_executor(args)
    if args.cmd == "search":
        cmd_search(args)
    elif args.cmd == "evaluate":
        cmd_evaluate(args)
    else:
        cmd_figures(args)


if __name__ == "__main__":
    main()
