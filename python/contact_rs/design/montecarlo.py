"""The Monte Carlo over the rig's spread: each draw scales the link inertia, the amplifier gain
and each sensor gain by an independent factor in [1 - MC_SPREAD, 1 + MC_SPREAD], with sensor
noise in physical units, and runs the constraints' impact (and, on the pulse surfaces, the
pulse) on its own surface.
"""

from __future__ import annotations

import numpy as np

import contact_rs as cr

from .constraints import (
    PROJECT,
    FiguresOfMerit,
    Spec,
    peak_command,
    pulse_deviation,
    with_pulse,
)
from .sweeps import one, run_sweep

#: The evaluation's seed (the Monte Carlo's draws on the surfaces are `SEED`, `SEED + 1`, ...).
SEED = 2000
MC_DRAWS = 200
MC_SPREAD = 0.3
MC_FIELDS = ("inertia", "amplifier_gain", "force_gain", "tachometer_gain", "accelerometer_gain")
# Sensor noise in physical units: force (N), joint velocity (rad/s), tip acceleration (m/s^2).
NOISE = {"force": 0.02, "velocity": 0.005, "acceleration": 0.1}


def noisy(s: cr.Scenario, scale: float = 1.0) -> cr.Scenario:
    """`s` with the sensor noise of `NOISE` times `scale` (force and velocity through their
    sensor gains)."""
    return s.replace(
        force_noise=scale * NOISE["force"] * s.force_gain,
        tachometer_noise=scale * NOISE["velocity"] * s.tachometer_gain,
        accelerometer_noise=scale * NOISE["acceleration"],
    )


def mc_draws(
    env: str,
    seed: int,
    noise: bool = True,
    base: cr.Scenario | None = None,
    draws: int | None = None,
    spec: Spec = PROJECT,
) -> list[cr.Scenario]:
    """The Monte Carlo's rigs on surface `env` of `spec`: each draw scales the link inertia,
    the amplifier gain and each sensor gain of `base` (default: the preset) by an independent
    factor in [0.7, 1.3]."""
    rng = np.random.default_rng(seed)
    base = spec.on(base or cr.Scenario.robust(env), env)
    base = noisy(base) if noise else base
    out = []
    for i in range(MC_DRAWS if draws is None else draws):
        f = {k: getattr(base, k) * (1.0 + rng.uniform(-MC_SPREAD, MC_SPREAD)) for k in MC_FIELDS}
        out.append(base.replace(seed=i, **f))
    return out


def draw_figures_of_merit(
    s: cr.Scenario, env: str | None = None, spec: Spec = PROJECT
) -> FiguresOfMerit:
    """The constrained figures of one rig on its own surface `env` (default: its
    `environment`): the impact, and on the pulse surfaces (sponge and steel) the pulse run."""
    env = s.environment if env is None else env
    f = FiguresOfMerit(spec=spec)
    f.take_impact(env, (run_sweep(s, one(s), traces=True).traces or [])[0])
    if env in spec.pulse_surfaces:
        p = with_pulse(s)
        run = (run_sweep(p, one(p), traces=True).traces or [])[0]
        f.pulse[env] = pulse_deviation(run)
        f.command = max(f.command, peak_command(run))
    return f


def monte_carlo(
    s: cr.Scenario, draws: int, seed: int, noise: bool = True, spec: Spec = PROJECT
) -> dict[str, list[FiguresOfMerit]]:
    """The controller of `s` over `draws` rigs per surface of `spec` (seeds `seed`,
    `seed + 1`, ... per surface)."""
    return {
        env: [
            draw_figures_of_merit(d, env, spec)
            for d in mc_draws(env, seed + n, noise, s, draws, spec)
        ]
        for n, env in enumerate(spec.names)
    }
