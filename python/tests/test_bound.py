"""contact_rs.bound: the linear programs that bound the stability map for any controller
agree with closed forms, their certificates are checked apart from the solver (and a wrong one
is rejected), and the map's corners come out as the physics says."""

from __future__ import annotations

import math

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import bound
from contact_rs.bound import certificates, classes, model, programs, witnesses


@pytest.fixture(scope="module")
def rig() -> model.Rig:
    """The rig of the robust preset on steel."""
    return model.Rig.of(cr.Scenario.robust("steel"))


def test_rig_follows_the_scenario() -> None:
    s = cr.Scenario.robust("steel")
    r = model.Rig.of(s)
    l = s.link_length
    assert r.m == pytest.approx(s.inertia / l**2)
    assert r.f_hi == pytest.approx(s.amplifier_gain * s.command_max / l)
    assert r.f_lo == pytest.approx(s.amplifier_gain * s.command_min / l)
    assert r.v0 == s.approach_speed
    # The torque limit clamps the range, and the limit factor scales it.
    tight = model.Rig.of(s.replace(torque_limit=0.5))
    assert tight.f_hi == pytest.approx(0.5 / l) and tight.f_lo == pytest.approx(-0.5 / l)
    assert model.Rig.of(s, 2.0).f_hi == pytest.approx(2 * r.f_hi)


def test_response_matches_the_closed_form(rig) -> None:
    """The response matrix is the step response of the contact mode: a force held on one cell
    from the impact, against the damped oscillator's closed form."""
    c = model.Contact(2e4, 2.0, rig)
    p = programs.horizon_constant(c)
    F = rig.f_hi
    t = p.times
    s, w = c.sigma, c.wd
    step = F / c.k * (1 - np.exp(-s * t) * (np.cos(w * t) + s / w * np.sin(w * t)))
    free = rig.v0 * np.exp(-s * t) * np.sin(w * t) / w
    x = (p.x_free + p.G[:, 0] * (F / p.f_s)) * c.scale
    np.testing.assert_allclose(x, free + step, rtol=1e-9, atol=1e-12 * c.scale)


def test_constant_push_on_an_undamped_surface_always_rebounds(rig) -> None:
    """Held at the limit from the impact, an undamped contact oscillates about F/k with the
    amplitude sqrt((F/k)^2 + (v0/w)^2) > F/k: the least penetration is F/k minus that, and
    the program's least violation is its negative (on its grid of times)."""
    k = 1e4
    fixed = model.Rig(rig.m, 0.0, rig.f_hi, rig.f_hi, rig.v0)  # the command held at the limit
    c = model.Contact(k, 0.0, fixed)
    p = programs.horizon_constant(c)
    viol, y = programs.prove(p)
    x_e = fixed.f_hi / k
    least = x_e - math.hypot(x_e, fixed.v0 / c.wn)
    assert least < 0
    # Its times sample the trajectory, so the program sees at most the true violation.
    assert -least / c.scale * 0.99 <= viol <= -least / c.scale * (1 + 1e-9)
    assert y is not None and certificates.certified(p, y)


@pytest.mark.parametrize("factor, feasible", [(0.9, True), (1.1, False)])
def test_undamped_limit_of_any_command(rig, factor: float, feasible: bool) -> None:
    """No separation is possible iff v0 <= 2 sqrt(2) F / sqrt(k m) (undamped): below it the
    program finds a command and the simulation of the unilateral model confirms it; above it
    the certificate proves that no command signal within the limit exists."""
    k = 2e4
    v = factor * model.undamped_speed_limit(rig, k)
    r = model.Rig(rig.m, 0.0, rig.f_lo, rig.f_hi, v)
    (verdict,) = classes.decide([programs.horizon_cells_continuous(model.Contact(k, 0.0, r))])
    assert verdict.feasible is feasible
    if feasible:
        # The witness pushes out while the tip goes in, then in while it comes back.
        u = verdict.command
        assert u.min() <= 0.9 * r.f_lo and u.max() >= 0.9 * r.f_hi


def test_a_horizon_before_the_rebound_proves_nothing(rig) -> None:
    """Before the first half period the tip is still in, whatever the command: constraints
    that end there are met even at the stiffest, least damped point."""
    c = model.Contact(1e7, 2 * 0.01 * math.sqrt(1e7 * rig.m), rig)
    full = programs.horizon_cells_continuous(c)
    short = programs.Problem(c, full.edges, full.times[full.times < 0.4 * c.period], True)
    viol, y = programs.prove(short)
    assert y is None and viol <= programs.LP_TOL
    viol, y = programs.prove(full)
    assert y is not None and viol > 0.5 and certificates.certified(full, y)


def test_certificate_check_rejects_wrong_certificates(rig) -> None:
    c = model.Contact(1e7, 2 * 0.01 * math.sqrt(1e7 * rig.m), rig)
    p = programs.horizon_cells_sampled(c, 1e-3, 0.359e-3)
    viol, y = programs.prove(p)
    assert y is not None and certificates.certified(p, y)
    # Weights on the first constraints only (the tip is still in there): no contradiction.
    early = np.zeros_like(y)
    early[:5] = 1.0
    assert not certificates.certified(p, early)
    # A negative weight is no certificate, whatever it sums to.
    bad = y.copy()
    bad[int(np.argmax(y))] *= -1.0
    assert not certificates.certified(p, bad)
    assert not certificates.certified(p, np.zeros_like(y))
    # The right certificate for a slower impact, where a command exists, fails its check.
    slow = model.Contact(1e4, 2 * 0.5 * math.sqrt(1e4 * rig.m), rig)
    q = programs.horizon_cells_sampled(slow, 1e-3, 0.359e-3)
    assert programs.prove(q)[1] is None
    assert not certificates.certified(q, np.ones(len(q.times)) / len(q.times))


def test_witness_simulation_agrees_with_the_linear_model(rig) -> None:
    """Where the contact force stays positive, the RK4 of the unilateral model follows the
    closed form; where the command lets the tip leave, the simulation says so."""
    c = model.Contact(1e3, 2 * 0.1 * math.sqrt(1e3 * rig.m), rig)
    p = programs.horizon_constant(c)
    u = np.array([rig.f_hi])
    low = witnesses.simulate_batch([p], [u])[0]
    # The simulation's steps: a hundredth of a period, to the horizon and three periods on.
    t = (
        np.arange(
            1, round((programs.PERIODS + programs.TAIL + witnesses.SIM_EXTRA_PERIODS) * 100) + 1
        )
        * c.period
        / 100
    )
    lin = c.free(t)[0] + rig.f_hi * c.step(t)
    # The least penetration, less the most the tip can dip between two steps.
    assert 0.9 * lin.min() / c.scale < low <= lin.min() / c.scale
    # Off the step points too, from the first step on (before it, x > 0 since x' > 0).
    far = np.arange(10, 20001) * c.period / 1000
    assert (c.free(far)[0] + rig.f_hi * c.step(far)).min() / c.scale >= low
    assert witnesses.simulate_batch([p], [np.array([rig.f_lo])])[0] < 0


def test_map_corners(rig) -> None:
    """The soft corner keeps the tip on at 1 kHz; 1e7 N/m at zeta 0.01 is certified to bounce
    for every 1 kHz command within the limit (its own proof, and for any command signal)."""
    m = rig.m
    for z in (0.01, 0.5):
        soft = model.Contact(1e3, 2 * z * math.sqrt(1e3 * m), rig)
        (v,) = classes.decide([programs.horizon_cells_sampled(soft, 1e-3, 0.359e-3)])
        assert v.feasible is True
    steel = model.Contact(1e7, 2 * 0.01 * math.sqrt(1e7 * m), rig)
    (v,) = classes.decide([programs.horizon_cells_sampled(steel, 1e-3, 0.359e-3)])
    assert v.feasible is False and v.margin > 0
    (v,) = classes.decide([programs.horizon_cells_continuous(steel)])
    assert v.feasible is False
    # The soft, damped corner needs no control at all: a constant push at the limit suffices.
    (v,) = classes.decide(
        [programs.horizon_constant(model.Contact(1e3, 2 * 0.5 * math.sqrt(1e3 * m), rig))]
    )
    assert v.feasible is True


def test_impact_phase_is_read_from_a_run() -> None:
    s = cr.Scenario.robust("steel")
    t_impact, first = classes.impact_phase(s)
    # The approach covers the gap at the approach speed; the first sample in contact follows.
    assert t_impact == pytest.approx(s.gap / s.approach_speed, rel=1e-6)
    assert 0 < first - t_impact <= s.dt
    assert classes.s0_of(t_impact, s.dt) == pytest.approx(first - t_impact)


def test_the_clamp_pushes_out_and_the_proofs_allow_for_it(rig) -> None:
    """The unilateral surface never pulls: on a heavily damped contact the tip under no command
    leaves earlier than the linear model (which pulls it back) says. The proofs therefore give
    the clamp's force room on the outward side: tier (a) widens the command's outward bound by
    ``p_max``, the sampled classes give it columns of its own, entering outward."""
    z = 0.5
    c = model.Contact(1e5, 2 * z * math.sqrt(1e5 * rig.m), rig)
    p = programs.horizon_constant(c)
    lin = p.x_free.min()
    assert witnesses.simulate_batch([p], [np.array([0.0])])[0] < lin < 0
    # The bound: 2 zeta^2 of the inward range when the joint has no friction.
    assert c.clamp_bound() == pytest.approx(2 * z**2 * rig.f_hi)
    q = programs.horizon_cells_sampled(c, 1e-3, 0.359e-3)
    assert q.Gp.shape[1] > 0 and programs.horizon_cells_continuous(c).Gp.shape[1] == 0
    # An infeasible point stays certified, and its certificate accounts for the clamp: with
    # the clamp's room set much larger, the same weights no longer prove anything.
    steel = model.Contact(1e7, 2 * 0.3 * math.sqrt(1e7 * rig.m), rig)
    s = programs.horizon_cells_sampled(steel, 1e-3, 0.359e-3)
    viol, y = programs.prove(s)
    assert y is not None and certificates.certified(s, y)
    s.p_max *= 1e3
    assert not certificates.certified(s, y)


def test_certificate_supremum_is_the_integral(rig) -> None:
    """The supremum over every command signal, in closed form, against a brute-force
    trapezoid of ``max(lo c(s), hi c(s))`` on a very fine grid."""
    rng = np.random.default_rng(1)
    for k, z in ((1e7, 0.01), (1e6, 0.3), (1e4, 0.5)):
        c = model.Contact(k, 2 * z * math.sqrt(k * rig.m), rig)
        p = programs.horizon_cells_continuous(c)
        y = rng.uniform(0.0, 1.0, len(p.times))
        exact = certificates.quadrature_sup(p, y, -0.3, 1.0)
        s = np.linspace(0.0, p.times[-1], 200001)
        cs = sum(w * c.h(t - s) for w, t in zip(y, p.times))
        f = np.maximum(-0.3 * cs, cs) * p.f_s / c.scale
        assert exact == pytest.approx(float(np.sum((f[1:] + f[:-1]) * np.diff(s)) / 2), rel=1e-8)


def test_a_witness_that_follows_the_clamp(rig) -> None:
    """At 3.2e5 N/m, zeta 0.188, 1 kHz with the impact 0.8 ms before a sample, the linear
    program's command lets the tip leave in the unilateral model (the surface cannot pull it
    back); with the clamp's push of that simulation fed back, the next command keeps it on."""
    k = 10**5.5
    c = model.Contact(k, 2 * 0.188 * math.sqrt(k * rig.m), rig)
    p = programs.horizon_cells_sampled(c, 1e-3, 0.8e-3)
    t, u = programs.witness(p, False)
    assert t > 0 and witnesses.simulate_batch([p], [u])[0] < 0
    found = witnesses.witness_unilateral(p)
    assert found is not None and witnesses.simulate_batch([p], [found[1]])[0] > 0
    (v,) = classes.decide([p])
    assert v.feasible is True


@pytest.mark.parametrize("k, zeta", [(1e3, 0.115), (1e4, 0.5), (1e4, 0.01)])
def test_the_contact_model_is_the_plants(k: float, zeta: float) -> None:
    """The bound's contact model is contact_rs's plant at the map's points: with the amplifier
    off, the map's run (the point, its sub-steps) follows the free
    impact of the model, sample for sample, until the clamp can act."""
    base = cr.Scenario.robust("steel")
    (p,) = [
        q
        for q in model.map_points(base)
        if math.isclose(q.k_e, k) and abs(q.zeta - zeta) < 1e-3 * zeta + 2e-3
    ]
    s = model.at_point(base, p).replace(amplifier_gain=0.0, duration=0.05)
    run = cr.simulate(s)
    t_impact, _ = classes.impact_phase(base)
    c = model.Contact(p.k_e, p.b_e, model.Rig.of(base))
    t = run.t - t_impact
    lobe = (t > 0) & (t < 0.4 * c.period)
    assert lobe.sum() >= 3
    x = s.link_length * run.theta[lobe]
    np.testing.assert_allclose(x / c.scale, c.free(t[lobe])[0] / c.scale, atol=1e-8)


def test_no_run_stays_on_a_surface_the_bound_certifies_impossible() -> None:
    """The bound against the plant's truth: at the stiff points where the robust law's samples
    see no bounce, the bound certifies that no command within the limit avoids one, and the
    plant's own contact state confirms it: the tip leaves the surface between two samples."""
    base = cr.Scenario.robust("steel")
    pts = [
        p
        for p in model.map_points(base)
        if (p.k_e, round(p.zeta, 3)) in {(1e7, 0.027), (10**6.75, 0.071), (10**6.5, 0.115)}
    ]
    assert len(pts) == 3
    m = bound.classify(base, pts, "any", progress=False)
    assert m.impossible.all()
    for p in pts:
        run = cr.simulate(model.at_point(base, p).replace(duration=0.3))
        assert run.metrics["bounces"] == 0
        assert run.metrics["truth_bounces"] >= 1
