"""The switch to post-contact is not taken on the impact spike: with a short settle dwell, the
force of a stiff-enough impact passes through the settle band on its way up and down within a
few milliseconds of contact, and the mode machine must not take that for settled tracking.
`settle_min_time` (the least time from contact before the switch) is the rule; these tests run
the noisy cardboard draws of the Monte Carlo (drawn as docs/robust-law.md draws them) with and
without it."""

from __future__ import annotations

import contact_rs as cr
import numpy as np
import pytest

F_D = 2.9
SEED = 2001  # the Monte Carlo's cardboard seed
DRAWS = 200
SPREAD = 0.3
FIELDS = ("inertia", "amplifier_gain", "force_gain", "tachometer_gain", "accelerometer_gain")
NOISE = {"force": 0.02, "velocity": 0.005, "acceleration": 0.1}
DWELL = 0.002
# The law that showed the early switches: the robust laws of the time with a 2 ms dwell, no
# impact push, no loop-gain estimate and no least time.
EARLIER = {
    "g_f": ((108.25214511950172,), (1.0, 0.0)),
    "g_a": ((16739.577974487078,), (1.0, 209.65258771803147)),
    "g_v": ((101.78935224960516,), (1.0,)),
    "post_contact_gain": 0.13886940612755658,
    "settle_dwell": DWELL,
    "settle_band": 0.05,
    "command_min": -20.0,
    "command_max": 20.0,
    "impact_duration": 0.0,
    "gain_window": 0.0,
    "settle_min_time": 0.0,
}
# What the spike leaves in the force after a switch taken on it: the force falls 2 N and more
# below f_d within 10 ms; after a switch on settled tracking it stays within noise of the band.
AFTER = 0.01
SPIKE_DEVIATION = 1.5
SETTLED_DEVIATION = 0.5


def draws(**fields: object) -> list[cr.Scenario]:
    """The Monte Carlo's noisy cardboard rigs: each draw scales the link inertia, the amplifier
    gain and each sensor gain by an independent factor in [0.7, 1.3]; the draw's index seeds
    the noise."""
    rng = np.random.default_rng(SEED)
    base = cr.Scenario.robust("cardboard", **EARLIER).replace(**fields)
    base = base.replace(
        force_noise=NOISE["force"] * base.force_gain,
        tachometer_noise=NOISE["velocity"] * base.tachometer_gain,
        accelerometer_noise=NOISE["acceleration"],
    )
    return [
        base.replace(
            seed=i,
            **{k: getattr(base, k) * (1.0 + rng.uniform(-SPREAD, SPREAD)) for k in FIELDS},
        )
        for i in range(DRAWS)
    ]


def switches(rigs: list[cr.Scenario]) -> list[tuple[float, float]]:
    """Per draw: the switch to post-contact after first contact (s), and the largest
    |f_f - f_d| in the `AFTER` that follows it."""
    out = []
    for s in rigs:
        run = cr.simulate(s)
        fc = run.metrics["first_contact"]
        t = next(e["t"] for e in run.events if e["to"] == "post_contact")
        window = (run.t >= t) & (run.t < t + AFTER)
        out.append((t - fc, float(np.abs(run.force[window] - F_D).max())))
    return out


@pytest.fixture(scope="module")
def without_rule() -> list[tuple[float, float]]:
    return switches(draws())


def test_without_a_least_time_draws_switch_on_the_spike(
    without_rule: list[tuple[float, float]],
) -> None:
    early = [(t, d) for t, d in without_rule if t < 0.01]
    # 17 draws switch 4-6 ms after contact, and the force then falls far out of the band.
    assert len(early) == 17
    assert all(0.0035 < t < 0.0065 and d > SPIKE_DEVIATION for t, d in early)
    # Every other switch is on settled tracking.
    assert all(d < SETTLED_DEVIATION for t, d in without_rule if t >= 0.01)


@pytest.mark.parametrize("least", [0.01, 0.02])
def test_a_least_time_from_contact_keeps_every_draw_off_the_spike(least: float) -> None:
    for t, d in switches(draws(settle_min_time=least)):
        assert t >= least - 1e-3
        assert d < SETTLED_DEVIATION, f"switch {t * 1e3:.0f} ms after contact, then {d:.2f} N off"


def test_the_least_time_moves_no_switch_that_was_sound(
    without_rule: list[tuple[float, float]],
) -> None:
    # A draw that switched on settled tracking switches at the same time with the rule.
    with_rule = switches(draws(settle_min_time=0.01))
    for (t0, _), (t1, _) in zip(without_rule, with_rule):
        if t0 >= 0.01:
            assert t1 == pytest.approx(t0, abs=1e-9)
