"""MuJoCo as the plant (contact_rs.mujoco): the model has the scenario's mechanics, a free impact
on it is the unilateral Kelvin-Voigt impact of eq. (2), and its closed loop is a Run like any."""

from __future__ import annotations

import math
import subprocess
import sys

import contact_rs as cr
import mujoco
import numpy as np
import pytest
from contact_rs import mujoco as crm

PAPER = cr.Scenario.paper("steel", "integral")
TIP_MASS = PAPER.inertia / PAPER.link_length**2


def test_import_without_mujoco_names_the_extra() -> None:
    # A child process where `import mujoco` fails, as in an environment without the extra.
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "try:\n    import contact_rs.mujoco\nexcept ImportError as e:\n    print(e)\n"
        "else:\n    raise SystemExit('imported')\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        start_new_session=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "'mujoco' extra" in proc.stdout and "contact_rs[mujoco]" in proc.stdout


def test_the_model_has_the_scenarios_mechanics() -> None:
    s = cr.Scenario.paper(
        "cardboard", "accel_velocity", friction=0.01, torque_limit=0.7, substeps=40
    )
    m = crm.model(s)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    assert m.opt.timestep == s.dt / 40 and m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert tuple(m.opt.gravity) == (0.0, 0.0, 0.0)
    # The hinge's inertia is J (the seismic mass adds its 1e-6), its damping the friction.
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    assert full[0, 0] == pytest.approx(s.inertia, rel=2e-6)
    assert m.dof_damping[0] == 0.01
    assert m.actuator_gainprm[0, 0] == s.amplifier_gain
    assert tuple(m.actuator_forcerange[0]) == (-0.7, 0.7) and m.actuator_forcelimited[0]
    assert d.qpos[0] == -s.gap / s.link_length
    assert d.qvel[0] * s.link_length == pytest.approx(s.initial_speed, rel=1e-15)
    # The direct solref is k_e and b_e per unit of the contact's effective mass.
    mc = crm.contact_mass(m)
    assert tuple(m.pair_solref[0]) == (-s.k_e * mc, -s.b_e * mc)
    # No limit: no force range.
    assert not crm.model(cr.Scenario.paper("steel", "integral")).actuator_forcelimited[0]


def test_a_static_contact_force_is_k_e_x_plus_b_e_v() -> None:
    s = cr.Scenario.paper("steel", "integral")
    m = crm.model(s)
    d = mujoco.MjData(m)
    for x, v in [(1e-4, 0.0), (2e-4, 0.05), (5e-5, -0.01)]:
        d.qpos[:] = (math.asin(x / s.link_length), 0.0)
        d.qvel[:] = (v / s.link_length / math.cos(d.qpos[0]), 0.0)
        mujoco.mj_forward(m, d)
        f = np.zeros(6)
        mujoco.mj_contactForce(m, d, 0, f)
        assert f[0] == pytest.approx(s.k_e * x + s.b_e * v, rel=1e-6)


@pytest.mark.parametrize(
    "field, value",
    [("contact_model", "hunt_crossley"), ("unilateral", False)],
)
def test_surfaces_without_a_mujoco_counterpart_are_refused(field: str, value: object) -> None:
    with pytest.raises(cr.ConfigError) as e:
        crm.model(PAPER.replace(**{field: value}))
    assert e.value.field == field and e.value.value == value


def test_an_invalid_scenario_raises_what_simulate_raises() -> None:
    with pytest.raises(cr.NotPositiveError) as e:
        crm.model(PAPER.replace(inertia=0.0))
    assert e.value.field == "inertia"


def impact(k_e: float, zeta: float, substeps: int = 20) -> tuple[crm.Impact, crm.Impact, float]:
    """(MuJoCo's free impact, the closed form, the step) at k_e and zeta, 0.195 m/s."""
    b_e = 2.0 * zeta * math.sqrt(k_e * TIP_MASS)
    s = PAPER.replace(k_e=k_e, b_e=b_e, gap=1e-4, substeps=substeps)
    got = crm.free_impact(s)
    want = crm.kelvin_voigt_impact(k_e, b_e, TIP_MASS, s.initial_speed)
    return got, want, s.dt / substeps


def within_the_step(got: crm.Impact, want: crm.Impact, h: float, k_e: float, zeta: float) -> None:
    """MuJoCo steps a fixed h and does not locate the contact's onset inside a step, where the
    force jumps by b_e v0: the impulse is off by at most about b_e v0 h, so the exit speed by
    b_e v0 h / m = 2 zeta w_n h v0 and the peak force by 2 zeta w_n h of itself (measured over
    onsets at every tenth of a step: at most a third of that), plus the step's second-order
    error (w_n h)^2 of a sampled peak. The crossings are interpolated between steps."""
    v0 = PAPER.initial_speed
    wn_h = math.sqrt(k_e / TIP_MASS) * h
    first = 2.0 * zeta * wn_h
    assert abs(got.contact_time - want.contact_time) <= h / 2
    assert abs(got.exit_speed - want.exit_speed) <= (first + wn_h**2) * v0
    assert abs(got.peak_force - want.peak_force) <= (first + wn_h**2) * want.peak_force


@pytest.mark.parametrize("k_e", [1e3, 1e4, 1e5, 1e6])
@pytest.mark.parametrize("zeta", [0.01, 0.1, 0.3])
def test_a_free_impact_is_the_unilateral_kelvin_voigt_impact(k_e: float, zeta: float) -> None:
    got, want, h = impact(k_e, zeta)
    within_the_step(got, want, h, k_e, zeta)


@pytest.mark.parametrize("substeps", [40, 80, 320])
def test_the_impacts_error_falls_with_the_step(substeps: int) -> None:
    # The stiffest, most damped point of the range, with the bound shrinking with h.
    got, want, h = impact(1e6, 0.3, substeps=substeps)
    within_the_step(got, want, h, 1e6, 0.3)


def test_the_closed_form_is_the_undamped_half_sine_at_zero_damping() -> None:
    k, v0 = 1e4, 0.2
    c = crm.kelvin_voigt_impact(k, 0.0, TIP_MASS, v0)
    wn = math.sqrt(k / TIP_MASS)
    assert c.contact_time == pytest.approx(math.pi / wn, rel=1e-12)
    assert c.exit_speed == pytest.approx(v0, rel=1e-12)
    assert c.peak_force == pytest.approx(math.sqrt(k * TIP_MASS) * v0, rel=1e-6)


# --- the closed loop -------------------------------------------------------------------------


def test_ticks_from_another_controller_are_refused() -> None:
    s = cr.Scenario.paper("steel", "accel_velocity", duration=0.05)
    run = cr.simulate(s)
    measured = ("position", "velocity", "acceleration", "force", "command", "theta", "omega")
    ticks = {ch: np.array(getattr(run, ch)) for ch in measured + ("f_e",)}
    n = len(run)
    ticks |= {"alpha": np.zeros(n), "x": np.zeros(n), "tau_a": np.zeros(n)}
    ticks["in_contact"] = np.zeros(n, dtype=bool)
    # The built-in plant's own ticks replay through the controller to the same commands.
    assert np.array_equal(cr.external_run(s, ticks, plant="own").command, run.command)
    ticks["command"] = ticks["command"].copy()
    ticks["command"][7] += 1e-9
    with pytest.raises(cr.ConfigError, match=r"\[7\]") as e:
        cr.external_run(s, ticks, plant="own")
    assert e.value.field == "command"
    with pytest.raises(cr.ShapeError):
        cr.external_run(s, ticks | {"force": np.zeros(3)}, plant="own")
    with pytest.raises(cr.DtypeError):
        cr.external_run(s, ticks | {"force": np.zeros(n, dtype=np.float32)}, plant="own")
