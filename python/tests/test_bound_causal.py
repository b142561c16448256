"""The causal class of contact_rs.bound: the command before the first sample in contact is the
approach's, as contact_rs's loop computes it (a measurement at sample k drives the command over
the period that follows k), and its verdicts agree with the closed form of an undamped surface
(any command after the first sample, against the energy the impact leaves), and sit inside
the sampled class's."""

from __future__ import annotations

import math

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import bound
from contact_rs.bound import certificates, classes, model, programs


@pytest.fixture(scope="module")
def steel() -> cr.Scenario:
    """The robust preset on steel: the map's rig."""
    return cr.Scenario.robust("steel")


def test_the_command_of_sample_k_acts_from_k(steel: cr.Scenario) -> None:
    """contact_rs's loop, stepped by hand (read the plant's measurement, update the
    controller, step the plant with its command), is simulate's run tick for tick: the record
    at index k holds the measurement at ``t_k`` and the command computed from it, which the
    plant holds over ``[t_k, t_k + dt)``. The command held over the impact is therefore the one
    of the last sample out of contact, where every surface reads the same."""
    s = steel.replace(duration=0.04)
    run = cr.simulate(s)
    plant, ctrl = cr.Plant(s), cr.Controller(s)
    for k in range(len(run)):
        m = plant.measurement()
        assert m.force == run.force[k] and m.position == run.position[k]
        out = ctrl.update(m.position, m.velocity, m.acceleration, m.force)
        assert out.command == run.command[k]
        plant.step(out.command)
    a = bound.approach(steel)
    j = int(np.argmax(s.link_length * run.theta >= 0)) - 1
    assert run.t[j] < a.t_impact < run.t[j + 1] == pytest.approx(a.first_contact)
    assert a.command == run.command[j]
    # The same held command on another surface: the approach does not see it.
    soft = cr.simulate(model.at_point(s, model.map_points(s)[0]))
    assert soft.command[j] == run.command[j]


def test_the_held_cell_is_the_approachs_closed_form(steel: cr.Scenario) -> None:
    """Before the first sample the causal problem's response is the free impact plus the held
    force's step response, in closed form, and the cell is fixed."""
    r = model.Rig.of(steel)
    c = model.Contact(1e5, 2 * 0.1 * math.sqrt(1e5 * r.m), r)
    s0, held = 0.6e-3, 0.5 * r.f_hi
    p = programs.horizon_cells_causal(c, 1e-3, s0, held)
    assert p.lo[0] == p.hi[0] == pytest.approx(held / p.f_s)
    assert np.all(p.lo[1:] == r.f_lo / p.f_s) and np.all(p.hi[1:] == r.f_hi / p.f_s)
    early = p.times < s0
    t = p.times[early]
    x = (p.x_free[early] + p.G[early, 0] * p.lo[0]) * c.scale
    np.testing.assert_allclose(x, c.free(t)[0] + held * c.step(t), rtol=1e-9, atol=1e-15)
    # The later cells act only after their start.
    assert np.all(p.G[early, 1:] == 0)
    with pytest.raises(ValueError, match="held force"):
        p.hold(1, 2 * r.f_hi)


def undamped_after(rig: model.Rig, k: float, s0: float, held: float) -> float:
    """The closed form on an undamped surface with no friction: ``E1 + F x1 - 4 F^2 / k``,
    with ``(x1, v1)`` the state at ``s0`` under ``held`` and ``E1 = m v1^2 / 2 + k x1^2 / 2``.
    Some command within ``+-F`` after ``s0`` keeps the tip on iff it is at most zero (``v1 >
    0``): braking at ``-F`` stops the tip at ``x_max`` with ``k x_max^2 / 2 + F x_max = E1 + F
    x1``, and pushing at ``+F`` then holds it on iff ``x_max <= 2 F / k``; no command does
    better, since moving out from ``x_max > 2 F / k`` the net force is outward and
    ``m v^2 / 2 + k x^2 / 2 - F x`` cannot fall, so the tip reaches ``x = 0``."""
    w = math.sqrt(k / rig.m)
    x1 = rig.v0 / w * math.sin(w * s0) + held / k * (1 - math.cos(w * s0))
    v1 = rig.v0 * math.cos(w * s0) + held / (rig.m * w) * math.sin(w * s0)
    assert v1 > 0
    f = rig.f_hi
    return 0.5 * rig.m * v1**2 + 0.5 * k * x1**2 + f * x1 - 4 * f**2 / k


def critical_speed(rig: model.Rig, k: float, s0: float, held: float) -> float:
    """The impact speed at which :func:`undamped_after` is zero (bisection)."""
    lo, hi = 1e-4, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        r = model.Rig(rig.m, 0.0, rig.f_lo, rig.f_hi, mid)
        lo, hi = (mid, hi) if undamped_after(r, k, s0, held) <= 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("held_share", [1.0, 0.0, -1.0])
@pytest.mark.parametrize("factor, feasible", [(1.05, False), (0.85, True)])
def test_undamped_closed_form_of_the_causal_class(
    steel: cr.Scenario, held_share: float, factor: float, feasible: bool
) -> None:
    """On a soft undamped surface (a contact period of 29 samples) the causal class is
    certified infeasible 5 % above the closed form's impact speed, whatever the held command,
    and has a simulated witness 15 % below it (the 1 kHz hold costs less than that there)."""
    r0 = model.Rig.of(steel)
    rig = model.Rig(r0.m, 0.0, -r0.f_hi, r0.f_hi, r0.v0)
    k, s0, held = 1e3, 0.7e-3, held_share * rig.f_hi
    v = factor * critical_speed(rig, k, s0, held)
    r = model.Rig(rig.m, 0.0, rig.f_lo, rig.f_hi, v)
    assert (undamped_after(r, k, s0, held) <= 0) is feasible
    c = model.Contact(k, 0.0, r)
    (verdict,) = classes.decide([programs.horizon_cells_causal(c, 1e-3, s0, held)])
    assert verdict.feasible is feasible
    if not feasible:
        assert verdict.certificate is not None and verdict.problem is not None
        assert certificates.certified(verdict.problem, verdict.certificate)


def test_the_held_command_decides_on_an_undamped_surface(steel: cr.Scenario) -> None:
    """At 1e4 N/m, undamped, with the impact 0.7 ms before the first sample (a thirteenth of
    the contact period), the fastest impact that a command after that sample can still turn
    into a bounce-free contact depends on the held command: braking over the impact gives the
    closed form of any command from the impact, pushing in a far slower one. Just above the
    slower speed the sampled class (the held command free) has a witness that brakes over the
    impact, the causal class pushing in is certified to bounce, and its certificate fails the
    sampled class's check."""
    r0 = model.Rig.of(steel)
    rig = model.Rig(r0.m, 0.0, -r0.f_hi, r0.f_hi, r0.v0)
    k, s0 = 1e4, 0.7e-3
    push = critical_speed(rig, k, s0, rig.f_hi)
    brake = critical_speed(rig, k, s0, -rig.f_hi)
    assert brake == pytest.approx(model.undamped_speed_limit(rig, k), rel=1e-9)
    assert push < 0.8 * brake
    v = 1.05 * push
    r = model.Rig(rig.m, 0.0, rig.f_lo, rig.f_hi, v)
    c = model.Contact(k, 0.0, r)
    causal = programs.horizon_cells_causal(c, 1e-3, s0, rig.f_hi)
    free = programs.horizon_cells_sampled(c, 1e-3, s0)
    vc, vf = classes.decide([causal, free])
    assert vc.feasible is False and vc.certificate is not None
    assert vf.feasible is True and vf.command is not None and vf.command[0] < 0
    assert not certificates.certified(free, vc.certificate)


def test_the_causal_class_sits_inside_the_sampled_one(steel: cr.Scenario) -> None:
    """Over a row of the map (zeta 0.188), every point possible for the causal class is
    possible for the sampled class, and every point impossible for the sampled class is
    impossible for the causal one."""
    pts = [p for p in bound.map_points(steel) if abs(p.zeta - 0.188) < 1e-3]
    causal = bound.classify(steel, pts, "causal", progress=False)
    sampled = bound.classify(steel, pts, "sampled", progress=False)
    assert not np.any(causal.possible & ~sampled.possible)
    assert not np.any(sampled.impossible & ~causal.impossible)
    assert causal.s0 == sampled.s0 and causal.held_force is not None
