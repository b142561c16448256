"""The constraints of the design on the rig's surfaces (docs/robust-law.md, "Objective and
constraints"), each a function of a traced ``sweep`` row: the settling, the switch to
post-contact, the contact oscillation, the Fig. 10 pulse and the command range.

:class:`FiguresOfMerit` holds one candidate's figures; :func:`evaluate_constraints` fills them
for every candidate of a grid, and :func:`velocity_reference` gives velocity feedback only
(Figs. 5 and 9), the reference of the ratio constraints.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import contact_rs as cr

from .stability_map import substeps_for
from .sweeps import Grid, run_sweep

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
BOUNCE_SCALE = 0.005  # s off the surface that a bounce adds 1 to the violation for
#: The hard surfaces: the contact oscillation's limit applies there (and the search's corner
#: rigs are tried there).
HARD_SURFACES = ("cardboard", "steel")


@dataclass(frozen=True)
class Spec:
    """What a law is designed for and judged on: the surfaces (each a name and the Scenario
    fields that put a rig on it, such as ``{"environment": "steel"}`` or ``{"k_e": 2e5,
    "b_e": 40.0}``), the surfaces where the pulse and the oscillation limits apply, and the
    limits. :data:`PROJECT` is docs/robust-law.md's."""

    surfaces: Mapping[str, Mapping[str, Any]]
    pulse_surfaces: tuple[str, ...] = PULSE_SURFACES
    hard_surfaces: tuple[str, ...] = HARD_SURFACES
    settle_max: float = SETTLE_MAX
    post_max: float = POST_MAX
    pulse_ratio: float = PULSE_RATIO
    osc_ratio: float = OSC_RATIO
    command_limit: float = COMMAND_LIMIT

    @property
    def names(self) -> tuple[str, ...]:
        """The surfaces' names, in order."""
        return tuple(self.surfaces)

    def on(self, s: cr.Scenario, name: str) -> cr.Scenario:
        """`s` on surface `name` (its sub-steps raised for a stiff surface given by `k_e`)."""
        fields = dict(self.surfaces[name])
        k = fields.get("k_e")
        if isinstance(k, int | float) and k > 0 and "substeps" not in fields:
            w_n = math.sqrt(k / (s.inertia / s.link_length**2))
            fields["substeps"] = max(s.substeps, substeps_for(w_n, s.dt))
        return s.replace(**fields)


#: docs/robust-law.md's surfaces and limits: the paper's sponge, cardboard and steel.
PROJECT = Spec({e: {"environment": e} for e in SURFACES})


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


def f_d_of(run: cr.Run) -> float:
    """The run's desired force (its scenario's `f_d`; `F_D` for a run without one)."""
    return run.scenario.f_d if run.scenario is not None else F_D


def grip(run: cr.Run) -> float:
    """The least force from the first peak after first contact to 100 ms after contact, over
    f_d: how near the tip comes to leaving the surface (0: it does)."""
    fc = run.metrics["first_contact"]
    if fc is None:
        return 0.0
    dt = float(run.t[1] - run.t[0])
    f = run.force[int(round(fc / dt)) : int(round((fc + 0.1) / dt))]
    rising = np.flatnonzero(np.diff(f) < 0)
    return float(f[rising[0] :].min() / f_d_of(run)) if len(rising) else 1.0


def post_time(run: cr.Run) -> float:
    """Time from first contact to the switch to post-contact (inf: none)."""
    fc = run.metrics["first_contact"]
    t = [e["t"] for e in run.events if e["to"] == "post_contact"]
    return t[0] - fc if t and fc is not None else math.inf


def pulse_deviation(run: cr.Run) -> float:
    """The peak `|f_f - f_d|` from the pulse's start to `PULSE_AFTER` after its end."""
    w = (run.t >= PULSE_START) & (run.t < PULSE_START + PULSE_LEN + PULSE_AFTER)
    return float(np.abs(run.force[w] - f_d_of(run)).max())


def peak_command(run: cr.Run) -> float:
    """The largest `|command|` of the run (the four control terms summed)."""
    return float(np.abs(run.u_f + run.u_p + run.u_v + run.u_a).max())


def with_pulse(s: cr.Scenario) -> cr.Scenario:
    """`s` with the Fig. 10 pulse: +f_d (the scenario's) for `PULSE_LEN` at `PULSE_START`."""
    return s.replace(
        duration=PULSE_START + 0.5,
        pulse_start=PULSE_START,
        pulse_duration=PULSE_LEN,
        pulse_amplitude=s.f_d,
    )


@dataclass
class FiguresOfMerit:
    """The constrained figures of merit of one candidate."""

    settle: dict[str, float] = field(default_factory=dict)
    bounces: dict[str, int] = field(default_factory=dict)
    # the plant's own count of contacts lost, between samples too (at least `bounces`)
    truth: dict[str, int] = field(default_factory=dict)
    time_out: dict[str, float] = field(default_factory=dict)  # s out of contact after first contact
    grip: dict[str, float] = field(default_factory=dict)  # least force after the impact peak / f_d
    verdict: dict[str, str] = field(default_factory=dict)
    post: dict[str, float] = field(default_factory=dict)
    osc: dict[str, float] = field(default_factory=dict)
    pulse: dict[str, float] = field(default_factory=dict)
    command: float = 0.0
    spec: Spec = PROJECT  # the surfaces and the limits the figures are judged on

    def failed(self, ref: FiguresOfMerit) -> list[str]:
        """The constraints that do not hold, by name."""
        out = []
        for e in self.spec.names:
            if (
                self.lost(e)
                or self.verdict[e] != "settled"
                or self.settle[e] > self.spec.settle_max
            ):
                out.append(f"{e} settle {self.settle[e]:.3f} s, {self.lost(e)} bounces")
            if self.post[e] > self.spec.post_max:
                out.append(f"{e} post {self.post[e]:.3f} s")
        for e in self.spec.hard_surfaces:
            if self.osc[e] > self.spec.osc_ratio * ref.osc[e]:
                out.append(f"{e} oscillation rms {self.osc[e]:.3f} N")
        for e in self.spec.pulse_surfaces:
            if self.pulse[e] > self.spec.pulse_ratio * ref.pulse[e]:
                out.append(f"{e} pulse deviation {self.pulse[e]:.2f} N")
        if self.command > self.spec.command_limit:
            out.append(f"command {self.command:.1f}")
        return out

    def take_impact(self, env: str, run: cr.Run) -> None:
        """Fills in the figures of the impact run `run` on surface `env`."""
        m = run.metrics
        st = m["settling_time"]
        self.settle[env] = st if st is not None else math.inf
        self.bounces[env] = int(m["bounces"])
        truth = m.get("truth_bounces")
        self.truth[env] = self.bounces[env] if truth is None else int(truth)
        self.time_out[env] = float(m["time_out_of_contact"])
        self.grip[env] = grip(run)
        self.verdict[env] = m["verdict"]
        self.post[env] = post_time(run)
        self.osc[env] = osc_rms(run)
        self.command = max(self.command, peak_command(run))

    def lost(self, env: str) -> int:
        """The bounces on `env`: the plant's own count (between samples too) where the run
        reports it, else the samples'."""
        return max(self.bounces[env], self.truth.get(env, 0))

    def bounce_free(self, env: str) -> bool:
        """Settled on `env` without a bounce, the samples' and the plant's own count."""
        return self.verdict[env] == "settled" and self.lost(env) == 0

    def slack(self, ref: FiguresOfMerit) -> float:
        """The least relative margin to a limit (negative when one is missed; -1 per bounce or
        unsettled surface; for the bounce, the grip: how close the force comes to zero after the
        impact peak): the tie-break among the candidates that meet every constraint."""
        m = [1.0 - self.command / self.spec.command_limit]
        for e in self.spec.names:
            m += [
                1.0 - self.settle[e] / self.spec.settle_max,
                1.0 - self.post[e] / self.spec.post_max,
            ]
            m.append(-float(self.lost(e) + (self.verdict[e] != "settled")) or self.grip[e])
        m += [
            1.0 - self.osc[e] / (self.spec.osc_ratio * ref.osc[e]) for e in self.spec.hard_surfaces
        ]
        m += [
            1.0 - self.pulse[e] / (self.spec.pulse_ratio * ref.pulse[e])
            for e in self.spec.pulse_surfaces
        ]
        return max(-1e9, min(m))

    def timing_slack(self) -> float:
        """The least relative margin of the settle and post times to their limits, over the
        surfaces (negative when one is missed)."""
        m = [1.0 - self.settle[e] / self.spec.settle_max for e in self.spec.names]
        m += [1.0 - self.post[e] / self.spec.post_max for e in self.spec.names]
        return max(-1e9, min(m))

    def meets(self, env: str, ref: FiguresOfMerit) -> bool:
        """Whether the run on `env` meets every limit one surface is judged on: settled without
        a bounce (on the plant's own count too) within the settle limit, post-contact within the
        post limit, and, where they apply, the oscillation and pulse limits."""
        ok = self.bounce_free(env)
        ok = (
            ok and self.settle[env] <= self.spec.settle_max and self.post[env] <= self.spec.post_max
        )
        if env in self.spec.hard_surfaces:
            ok = ok and self.osc[env] <= self.spec.osc_ratio * ref.osc[env]
        if env in self.spec.pulse_surfaces:
            ok = ok and self.pulse[env] <= self.spec.pulse_ratio * ref.pulse[env]
        return ok

    def violation(self, ref: FiguresOfMerit) -> float:
        """Sum of the relative constraint violations (0: every constraint holds)."""
        v = 0.0
        for e in self.spec.names:
            v += max(0.0, self.settle[e] / self.spec.settle_max - 1.0)
            # A bounce costs 1, and more the longer the tip is off the surface, so the search
            # sees a shorter bounce as progress.
            v += self.lost(e) + self.time_out[e] / BOUNCE_SCALE + (self.verdict[e] != "settled")
            v += max(0.0, self.post[e] / self.spec.post_max - 1.0)
        for e in self.spec.hard_surfaces:
            v += max(0.0, self.osc[e] / (self.spec.osc_ratio * ref.osc[e]) - 1.0)
        for e in self.spec.pulse_surfaces:
            v += max(0.0, self.pulse[e] / (self.spec.pulse_ratio * ref.pulse[e]) - 1.0)
        v += max(0.0, self.command / self.spec.command_limit - 1.0)
        return v


def evaluate_constraints(
    base: cr.Scenario, grid: Grid, spec: Spec = PROJECT
) -> list[FiguresOfMerit]:
    """The constrained figures of every grid candidate (in sweep row order), with `base` on
    each surface of `spec`. Traced sweeps are run one value of the first two axes at a time, to
    bound the memory the traces take."""
    keys = list(grid)[:2]
    figs: list[FiguresOfMerit] = []
    for values in itertools.product(*(grid[k] for k in keys)):
        part = dict(grid, **{k: [v] for k, v in zip(keys, values)})
        chunk: list[FiguresOfMerit] = []
        for env in spec.names:
            res = run_sweep(spec.on(base, env), part, traces=True)
            if not chunk:
                chunk = [FiguresOfMerit(spec=spec) for _ in range(len(res))]
            for f, run in zip(chunk, res.traces or []):
                f.take_impact(env, run)
        for env in spec.pulse_surfaces:
            res = run_sweep(with_pulse(spec.on(base, env)), part, traces=True)
            for f, run in zip(chunk, res.traces or []):
                f.pulse[env] = pulse_deviation(run)
                f.command = max(f.command, peak_command(run))
        figs += chunk
    return figs


#: The controller's fields of a Scenario (what a law sets; the rest is the rig and the task).
CONTROLLER = (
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
    "settle_min_time",
    "impact_duration",
    "impact_gain",
    "impact_threshold",
    "impact_release",
    "gain_window",
    "loop_gain",
    "loop_momentum",
    "stopped_gain",
)


def velocity_reference(rig: cr.Scenario | None = None, spec: Spec = PROJECT) -> FiguresOfMerit:
    """Velocity feedback only (Figs. 5 and 9), the paper's law, on `rig` (default: the paper's
    rig): the reference of the ratio constraints."""
    paper = cr.Scenario.paper("steel", "velocity")
    base = paper if rig is None else rig.replace(**{k: getattr(paper, k) for k in CONTROLLER})
    return evaluate_constraints(base, {"feedback": ["velocity"]}, spec)[0]
