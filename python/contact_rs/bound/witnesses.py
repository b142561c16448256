"""The witnesses of the bound, checked in the unilateral model: a fine RK4 of the contact
(the surface pushes, never pulls) under the program's command, the last command held three
more contact periods, then an energy argument that the tip can never come back to the surface.
Where the linear witness leaves the surface, the clamp's push of that simulation goes back into
the program as a known outward force, for a few rounds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .programs import Problem, witness

SIM_STEPS_PER_PERIOD = 100
SIM_EXTRA_PERIODS = 3.0


def simulate_batch(
    problems: list[Problem], commands: list[np.ndarray], clamp: list[Any] | None = None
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
        out: np.ndarray = (f - fe - cf * v) / m
        return out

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
        record: list[Any] = []
        if simulate_batch([p], [u], record)[0] > 0:
            return t, u
        starts, lengths, pull = record[0]
        on = pull > 0
        d = p.times[:, None] - starts[None, on]
        pushed = (c.h(d) * (pull[on] * lengths[on])[None, :]).sum(axis=1) / c.scale
    return None
