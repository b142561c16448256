"""Simulate -> Run (numpy arrays, metrics, events), MCAP recording, read_run."""

from __future__ import annotations

import pathlib

import contact_rs as cr
import numpy as np
import pytest

ARRAYS = ["t", "force", "force_desired", "command", "position", "velocity", "acceleration", "mode"]
METRICS = [
    "peak_force",
    "first_contact",
    "bounces",
    "time_out_of_contact",
    "truth_bounces",
    "truth_time_out_of_contact",
    "oscillation_hz",
    "damping_ratio",
    "settling_time",
    "overshoot",
    "steady_state_error",
    "rms_error",
    "verdict",
    "energy_e_i",
    "energy_e_a",
    "energy_e_c",
    "energy_e_r",
    "energy_e_other",
    "energy_closure_error",
    "energy_relative_closure_error",
    "samples",
]


def test_run_arrays_are_numpy_one_row_per_tick(steel: cr.Scenario) -> None:
    run = cr.simulate(steel)
    n = round(steel.duration / steel.dt)
    assert len(run) == n
    for name in ARRAYS + ["f_e", "u_f", "u_a", "u_v", "u_p", "theta", "omega", "error"]:
        a = getattr(run, name)
        assert isinstance(a, np.ndarray) and a.shape == (n,), name
        assert a.dtype == (np.uint8 if name == "mode" else np.float64), name
        assert a.flags.c_contiguous and a.dtype != object
    np.testing.assert_allclose(run.t, np.arange(n) * steel.dt, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(run.error, run.force_desired - run.force)
    assert set(cr.Run.channels()) >= set(ARRAYS)


def test_run_tells_the_transition_story(steel: cr.Scenario) -> None:
    run = cr.simulate(steel)
    assert run.mode[0] == 0  # free motion first
    first = int(np.argmax(run.mode > 0))
    assert run.force[first] >= steel.epsilon  # Transition on f_f >= epsilon
    assert np.all(run.force[:first] < steel.epsilon)
    ev = run.events[0]
    assert set(ev) == {"tick", "t", "from", "to", "cause"}
    assert (ev["tick"], ev["from"], ev["to"], ev["cause"]) == (
        first,
        "free",
        "transition",
        "contact",
    )
    assert ev["t"] == pytest.approx(run.t[first])
    # Every mode change in the array is an event, and vice versa.
    changes = np.flatnonzero(np.diff(run.mode.astype(int))) + 1
    assert [e["tick"] for e in run.events] == changes.tolist()
    assert run.scenario == steel
    assert run.info == {}


def test_metrics_cover_the_report(steel: cr.Scenario) -> None:
    run = cr.simulate(steel)
    m = run.metrics
    assert list(m) == METRICS
    assert m["verdict"] in cr.VERDICTS
    assert m["peak_force"] == pytest.approx(run.force.max())
    assert m["first_contact"] == pytest.approx(run.t[np.argmax(run.f_e > 0)], abs=2e-3)
    assert isinstance(m["bounces"], int) and m["samples"] == len(run)
    assert abs(m["energy_relative_closure_error"]) < 0.05  # eq. (5) closes


def test_feedback_tames_the_sponge() -> None:
    # Fig. 4 vs Figs. 5/7: integral-only is unstable on the sponge, the feedbacks shrink the
    # late force error (the calibration is provisional, so compare rather than pin values).
    def late_error(fb: str) -> tuple[str, float]:
        run = cr.simulate(cr.Scenario.paper("sponge", fb))
        tail = run.t > run.t[-1] - 0.3
        return run.metrics["verdict"], float(np.abs(run.error[tail]).max())

    v_int, e_int = late_error("integral")
    assert v_int in {"diverging", "sustained_oscillation"}
    for fb in ("velocity", "accel_velocity"):
        _, e = late_error(fb)
        assert e < 0.5 * e_int, (fb, e, e_int)


def test_simulate_is_deterministic_and_seeded(steel: cr.Scenario) -> None:
    noisy = steel.replace(force_noise=0.01, duration=0.3)
    a, b = cr.simulate(noisy), cr.simulate(noisy)
    np.testing.assert_array_equal(a.force, b.force)
    c = cr.simulate(noisy.replace(seed=1))
    assert not np.array_equal(a.force, c.force)


def test_record_writes_mcap_and_read_run_gives_the_same_run(
    steel: cr.Scenario, tmp_path: pathlib.Path
) -> None:
    path = tmp_path / "steel.mcap"
    run = cr.simulate(steel, record=path)
    assert path.stat().st_size > 0
    plain = cr.simulate(steel)
    for name in cr.Run.channels():
        np.testing.assert_array_equal(getattr(run, name), getattr(plain, name), err_msg=name)
    back = cr.read_run(str(path))
    for name in cr.Run.channels():
        np.testing.assert_array_equal(getattr(back, name), getattr(run, name), err_msg=name)
    assert back.events == run.events
    for k, v in run.metrics.items():
        if k.startswith(("energy_", "truth_")):
            assert back.metrics[k] is None  # not recorded
        else:
            assert back.metrics[k] == v, k
    assert back.scenario == steel  # rebuilt from the recorded configuration
    assert back.info["complete"] is True and back.info["has_truth"] is True
    assert back.info["dropped_records"] == 0
    assert '"k_e"' in back.info["config_json"] or "k_e" in back.info["config_json"]


def test_recording_is_readable_with_the_mcap_package(
    steel: cr.Scenario, tmp_path: pathlib.Path
) -> None:
    mcap_reader = pytest.importorskip("mcap.reader")
    path = tmp_path / "r.mcap"
    cr.simulate(steel.replace(duration=0.1), record=path)
    with open(path, "rb") as f:
        topics = {ch.topic for _, ch, _ in mcap_reader.make_reader(f).iter_messages()}
    assert any("state" in t for t in topics), topics
