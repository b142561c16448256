"""MuJoCo as the plant (contact_rs.mujoco): the model has the scenario's mechanics, a free impact
on it is the unilateral Kelvin-Voigt impact of eq. (2), and its closed loop is a Run like any."""

from __future__ import annotations

import math
import pathlib
import subprocess
import sys
from types import ModuleType

import contact_rs as cr
import mujoco
import numpy as np
import pytest
from contact_rs import _docblocks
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
    # Eq. (1) over l in x = l theta: the tip mass J / l^2 (the seismic mass's share included),
    # the friction c / l^2, the motor through the lever arm l.
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    assert full[0, 0] == pytest.approx(s.inertia / s.link_length**2, rel=1e-12)
    assert m.dof_damping[0] == pytest.approx(0.01 / s.link_length**2, rel=1e-15)
    assert m.actuator_gainprm[0, 0] == s.amplifier_gain
    assert m.actuator_gear[0, 0] == pytest.approx(1 / s.link_length, rel=1e-15)
    assert tuple(m.actuator_forcerange[0]) == (-0.7, 0.7) and m.actuator_forcelimited[0]
    assert d.qpos[0] == -s.gap and d.qvel[0] == s.initial_speed
    # The direct solref is k_e and b_e per unit of the contact's effective mass.
    mc = crm.solref_scale(m)
    assert tuple(m.pair_solref[0]) == (-s.k_e * mc, -s.b_e * mc)
    # No limit: no force range.
    assert not crm.model(cr.Scenario.paper("steel", "integral")).actuator_forcelimited[0]


def test_a_static_contact_force_is_k_e_x_plus_b_e_v() -> None:
    s = cr.Scenario.paper("steel", "integral")
    m = crm.model(s)
    d = mujoco.MjData(m)
    for x, v in [(1e-4, 0.0), (2e-4, 0.05), (5e-5, -0.01)]:
        d.qpos[:] = (x, 0.0)
        d.qvel[:] = (v, 0.0)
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


def test_simulate_returns_a_run_like_any(tmp_path: pathlib.Path) -> None:
    s = cr.Scenario.paper("steel", "accel_velocity", duration=0.4)
    run = crm.simulate(s, record=tmp_path / "mujoco.mcap")
    own = cr.simulate(s)
    assert type(run) is type(own) and len(run) == len(own)
    assert run.metrics.keys() == own.metrics.keys()
    assert run.info["plant"] == "mujoco" and run.info["mujoco_version"] == mujoco.__version__
    assert run.scenario == s
    assert run.metrics["energy_e_a"] is None and run.metrics["samples"] == len(run)
    assert [e["cause"] for e in run.events][:1] == ["contact"]
    # The recording reads back as any recording: the same ticks and metrics.
    back = cr.read_run(tmp_path / "mujoco.mcap")
    assert back.info["complete"] and back.info["metadata"]["plant"] == "mujoco"
    for ch in ("force", "command", "f_e", "theta"):
        assert np.array_equal(getattr(back, ch), getattr(run, ch)), ch
    assert back.metrics["bounces"] == run.metrics["bounces"]
    assert back.metrics["verdict"] == run.metrics["verdict"]


def test_simulate_is_deterministic() -> None:
    s = cr.Scenario.paper("sponge", "velocity", duration=0.2, force_noise=0.01, seed=3)
    a, b = crm.simulate(s), crm.simulate(s)
    for ch in cr.Run.channels():
        assert np.array_equal(getattr(a, ch), getattr(b, ch)), ch


def test_the_run_follows_the_scenarios_pulse_and_disturbance() -> None:
    s = cr.Scenario.pulse(
        "steel",
        "accel_velocity",
        duration=0.8,
        disturbance_start=0.7,
        disturbance_duration=0.01,
        disturbance_amplitude=0.05,
    )
    run = crm.simulate(s)
    own = cr.simulate(s)
    assert np.array_equal(run.force_desired, own.force_desired)
    # The torque pulse moves the link on MuJoCo as on the built-in plant.
    k = int(0.7 / s.dt)
    assert abs(run.theta[k + 10] - run.theta[k]) > 0
    assert np.sign(run.theta[k + 10] - run.theta[k]) == np.sign(own.theta[k + 10] - own.theta[k])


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


def test_the_paper_run_agrees_on_both_plants() -> None:
    s = cr.Scenario.paper("steel", "accel_velocity")
    run, own = crm.simulate(s), cr.simulate(s)
    assert run.metrics["verdict"] == own.metrics["verdict"] == "settled"
    assert run.metrics["peak_force"] == pytest.approx(own.metrics["peak_force"], rel=0.05)


def test_a_diverging_loop_runs_on_to_the_fault() -> None:
    # MuJoCo would restart a run that overflows from its initial state; the model keeps it
    # running, so the controller faults on it as on the built-in plant.
    s = cr.Scenario.paper("cardboard", "accel_velocity", accelerometer_bandwidth_hz=200.0)
    run, own = crm.simulate(s), cr.simulate(s)
    assert own.metrics["verdict"] == run.metrics["verdict"] == "fault"
    assert [e["cause"] for e in run.events if e["to"] == "fault"] == ["sensor_out_of_range"]


@pytest.mark.parametrize("bad", [0.0, 1.0, float("nan"), "0.5", True])
def test_an_impedance_outside_mujocos_range_is_refused(bad: object) -> None:
    with pytest.raises(cr.ConfigError) as e:
        crm.model(PAPER, impedance=bad)  # type: ignore[arg-type]
    assert e.value.field == "impedance"


# --- scripts/mujoco_check.py, the generator of docs/mujoco.md ------------------------------


@pytest.fixture(scope="module")
def check() -> ModuleType:
    from conftest import _script

    return _script("mujoco_check")


def test_the_checks_blocks_are_in_the_documents_and_name_it(check: ModuleType) -> None:
    command = ".venv/bin/python scripts/mujoco_check.py --write"
    for name in ("summary", "contact", "impacts", "paper", "pulse", "variants", "robust", "map"):
        assert _docblocks.block(check.DOC, name).command == command, name
    assert _docblocks.block(check.REPRODUCTION, "mujoco").command == command


def test_the_map_has_the_stability_maps_sub_steps(check: ModuleType) -> None:
    # contact_rs::stability_map::substeps_for: 20, doubled until w_n h <= 0.1.
    s = cr.Scenario.paper("steel", "accel_velocity")
    wn = [math.sqrt(k / TIP_MASS) for k in check.MAP_K]
    subs = [check.substeps_for(s, k) for k in check.MAP_K]
    assert subs[0] == 20 and all(w * s.dt / n <= 0.1 for w, n in zip(wn, subs))
    assert all(n == 20 or w * s.dt / (n / 2) > 0.1 for w, n in zip(wn, subs))
    assert len(check.MAP_K) * len(check.MAP_ZETA) >= 45
    assert check.MAP_K[0] == 1e3 and check.MAP_K[-1] == pytest.approx(1e7, rel=1e-12)
