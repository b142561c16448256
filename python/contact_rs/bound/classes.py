"""The classes of command and their verdicts: each problem is decided infeasible (a checked
certificate), feasible (a simulated witness) or undecided; a class over the map is a
:class:`Tier`, and classes that contain one another share their verdicts (:class:`Spec`).

- (a) any command signal within the limit, from the instant of impact (an oracle that knows
  the surface and the impact).
- (b) a zero-order hold at the sample period: the command changes only at the samples, the
  first of which comes ``s0`` after the impact; before it the command held since the last
  sample acts, free within the limit (an oracle too: it may depend on the surface).
- causal: (b) with the command before the first sample in contact fixed at the approach's (see
  :func:`approach`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import Scenario, simulate
from .certificates import certified
from .errors import argument_error
from .model import Contact, MapPoint, Rig
from .programs import CELLS_PER_PERIOD, Problem, horizon_cells_continuous, prove, witness
from .progress import bar
from .witnesses import simulate_batch, witness_unilateral


@dataclass
class Verdict:
    """The verdict of one problem: ``feasible`` True (a simulated witness), False (a checked
    certificate) or None (undecided); ``margin`` the least violation (infeasible) or the
    witness's margin (feasible), in impact amplitudes; ``command`` the witness (N per cell);
    ``certificate`` the Farkas weights over the constraint times; ``problem`` the problem it
    was decided on (tier (a) refines its cells when undecided) and ``found_in`` the name of its
    class (:func:`tiers` passes a smaller class's witnesses and a larger class's certificates
    on)."""

    feasible: bool | None  # None: undecided
    margin: float  # least violation (infeasible) or witness margin (feasible), impact amplitudes
    command: np.ndarray | None = None  # the witness, N per cell
    certificate: np.ndarray | None = field(default=None, repr=False)
    problem: Problem | None = field(default=None, repr=False, compare=False)
    found_in: str = ""  # the class it was decided in (a smaller one's witness, a larger's proof)


def _proved(p: Problem, viol: float, y: np.ndarray) -> Verdict:
    """The verdict of a positive least violation: certified when numpy's check of ``y``
    confirms it, else undecided."""
    if certified(p, y):
        return Verdict(False, viol, certificate=y, problem=p)
    return Verdict(None, viol, problem=p)


def decide(
    problems: list[Problem], proofs: bool = True, progress: bool | None = False, desc: str = ""
) -> list[Verdict]:
    """The verdict of every problem: infeasible with a checked certificate, feasible with a
    simulated witness, or undecided (``proofs=False``: witnesses only). Tier (a) is tried for
    a proof first and, when undecided, once more on cells four times finer; the sampled
    classes, where most points have a witness, for a witness first. ``progress``: a bar on
    stderr (see :func:`contact_rs.bound.progress.enabled`)."""
    out: list[Verdict | None] = [None] * len(problems)
    current = list(problems)
    todo = list(range(len(problems)))
    for attempt in range(2):
        wit, cmds, margins = [], [], []
        for i in bar(todo, len(todo), desc, progress):
            p = current[i]
            proof = p.continuous and proofs
            if proof:
                viol, y = prove(p)
                if y is not None:
                    out[i] = _proved(p, viol, y)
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
                    out[i] = _proved(p, viol, y)
                    continue
            out[i] = Verdict(None, t, problem=p)
        lows = simulate_batch([current[i] for i in wit], cmds)
        for i, u, t, low in zip(wit, cmds, margins, lows):
            p = current[i]
            out[i] = (
                Verdict(True, t, u, problem=p) if low > 0 else Verdict(None, float(low), problem=p)
            )
            # The linear witness left the surface in the unilateral model: follow the clamp.
            found = None if low > 0 else witness_unilateral(p)
            if found is not None:
                out[i] = Verdict(True, found[0], found[1], problem=p)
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


@dataclass
class Tier:
    """One class of command over the map: a verdict per map point."""

    name: str
    verdicts: list[Verdict]

    def count(self, value: bool | None) -> int:
        """How many points have verdict ``value`` (True, False or None: undecided)."""
        return sum(v.feasible is value for v in self.verdicts)

    @property
    def feasible(self) -> np.ndarray:
        """Per point: a bounce-free contact is possible (a simulated witness)."""
        return np.array([v.feasible is True for v in self.verdicts])

    @property
    def infeasible(self) -> np.ndarray:
        """Per point: no command of the class avoids a bounce (a checked certificate)."""
        return np.array([v.feasible is False for v in self.verdicts])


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


def tiers(specs: list[Spec], proofs: bool = True, progress: bool | None = False) -> list[Tier]:
    """The verdicts of independent classes, solved together (one simulation batch)."""
    outs: list[list[Verdict | None]] = []
    todo: list[tuple[int, int]] = []
    for k, s in enumerate(specs):
        out: list[Verdict | None] = [None] * len(s.contacts)
        for i in range(len(s.contacts)):
            # The inherited verdict keeps its witness or certificate (and the class it was
            # found in, ``found_in``).
            if any(t.feasible[i] for t in s.feasible_in):
                out[i] = next(t.verdicts[i] for t in s.feasible_in if t.feasible[i])
            elif any(t.infeasible[i] for t in s.infeasible_in):
                out[i] = next(t.verdicts[i] for t in s.infeasible_in if t.infeasible[i])
            else:
                todo.append((k, i))
        outs.append(out)
    desc = specs[0].name if len(specs) == 1 else f"{len(specs)} classes"
    got = decide([specs[k].problem(specs[k].contacts[i]) for k, i in todo], proofs, progress, desc)
    for (k, i), v in zip(todo, got):
        v.found_in = specs[k].name
        outs[k][i] = v
    return [Tier(s.name, [v for v in out if v is not None]) for s, out in zip(specs, outs)]


def tier(
    name: str,
    problem: Callable[[Contact], Problem],
    cs: list[Contact],
    feasible_in: tuple[Tier, ...] = (),
    infeasible_in: tuple[Tier, ...] = (),
    progress: bool | None = False,
) -> Tier:
    """One class of command over the map (see :class:`Spec`)."""
    return tiers([Spec(name, problem, cs, feasible_in, infeasible_in)], progress=progress)[0]


def s0_of(t_impact: float, dt: float) -> float:
    """The time from the impact to the next sample (0 when it falls on one)."""
    r = t_impact % dt
    return 0.0 if r < 1e-12 or dt - r < 1e-12 else dt - r


@dataclass(frozen=True)
class Approach:
    """The approach of a contact_rs run, the same on every surface until the tip touches it:
    the instant of impact ``t_impact`` (s), the first sample in contact ``first_contact`` (s),
    the ``command`` the controller computed at the last sample before contact (amplifier
    units), held over the impact until that first sample, and its ``force`` at the tip (N)."""

    t_impact: float
    first_contact: float
    command: float
    force: float


def approach(s: Scenario) -> Approach:
    """The approach of a contact_rs run of ``s``: the crossing of ``x = 0`` between the last
    sample out of contact and the first in it, the command held over that sample period. The
    simulation reads the sensors at sample ``k`` and applies the command computed from them
    over ``[t_k, t_k + dt)``, so the command held over the impact is the one of the last sample
    out of contact, where the measurements are those of the free approach on every surface."""
    if not isinstance(s, Scenario):
        raise argument_error(
            "rig", s, f"rig must be a contact_rs.Scenario, got {type(s).__name__}", kind="type"
        )
    run = simulate(s.replace(duration=0.1))
    first = run.metrics["first_contact"]
    if first is None:
        raise argument_error("rig", s, "the scenario's run never touches the surface in 0.1 s")
    x = s.link_length * run.theta
    v = s.link_length * run.omega
    j = int(np.argmax(x >= 0)) - 1
    a = s.amplifier_gain * run.command[j] / s.inertia * s.link_length
    if abs(a) < 1e-12:
        tau = -x[j] / v[j]
    else:
        tau = (-v[j] + math.sqrt(v[j] ** 2 - 2 * a * x[j])) / a
    command = float(run.command[j])
    return Approach(
        float(run.t[j] + tau), float(first), command, Rig.of(s).force_of_command(s, command)
    )


def impact_phase(s: Scenario) -> tuple[float, float]:
    """The instant of impact of a contact_rs run of ``s`` (s) and its first sample in contact
    (see :func:`approach`)."""
    a = approach(s)
    return a.t_impact, a.first_contact


def contact_of(rig: Rig, point: MapPoint) -> Contact:
    """The contact mode of ``point`` on ``rig``."""
    return Contact(point.k_e, point.b_e, rig)
