"""Scenario presets, flat fields by Rust name, pickling, repr, dicts, equality."""

from __future__ import annotations

import copy
import math
import pickle

import contact_rs as cr
import pytest

ENVIRONMENTS = ["sponge", "cardboard", "steel"]
FEEDBACKS = ["integral", "velocity", "accel_velocity"]


@pytest.mark.parametrize("env", ENVIRONMENTS)
@pytest.mark.parametrize("fb", FEEDBACKS)
def test_paper_presets_name_what_they_are(env: str, fb: str) -> None:
    s = cr.Scenario.paper(env, fb)
    assert (s.environment, s.feedback) == (env, fb)
    assert s.dt == 1e-3 and s.f_d == pytest.approx(2.9) and s.epsilon == pytest.approx(0.29)
    assert s.pulse_start is None and s.pulse_duration is None
    assert s.g_f == ((48.0,), (1.0, 0.0))  # eq. (24)
    assert s.g_a == ((3.96e6,), (1.0, 249.0, 6570.0))
    assert s.g_v == ((4100.0,), (1.0, 75.0))
    s.validate()


def test_environments_differ_in_stiffness() -> None:
    k = [cr.Scenario.paper(e, "integral").k_e for e in ENVIRONMENTS]
    assert k[0] < k[1] < k[2]


def test_pulse_preset_has_the_50ms_pulse() -> None:
    s = cr.Scenario.pulse("cardboard", "velocity")
    assert s.pulse_duration == pytest.approx(0.05)
    assert s.pulse_start is not None and s.pulse_start + 0.05 < s.duration
    assert s.pulse_amplitude is not None and s.pulse_amplitude > 0


def test_every_field_round_trips_get_and_set() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    for name in cr.Scenario.fields():
        value = getattr(s, name)
        setattr(s, name, value)
        assert getattr(s, name) == value, name
    assert s == cr.Scenario.paper("steel", "velocity")


def test_setting_fields_changes_the_configuration() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    s.k_e = 3e5
    s.seed = 7
    s.feedback = "accel_velocity"
    s.g_f = ([96.0], [1.0, 0.0])
    s.prewarp_hz = 50.0
    s.unilateral = False
    assert (s.k_e, s.seed, s.feedback, s.prewarp_hz, s.unilateral) == (
        3e5,
        7,
        "accel_velocity",
        50.0,
        False,
    )
    assert s.g_f == ((96.0,), (1.0, 0.0))
    assert s.environment == "custom"  # no longer the calibrated steel
    s.environment = "steel"
    assert s.environment == "steel" and s.k_e == cr.Scenario.paper("steel", "integral").k_e


def test_pulse_fields_create_and_remove_the_pulse() -> None:
    s = cr.Scenario.paper("sponge", "integral")
    s.pulse_start = 0.5
    assert (s.pulse_start, s.pulse_duration, s.pulse_amplitude) == (0.5, 0.0, 0.0)
    s.pulse_duration, s.pulse_amplitude = 0.05, 1.0
    run = cr.simulate(s)
    inside = (run.t >= 0.5) & (run.t < 0.55)
    assert set(run.force_desired[inside]) == {s.f_d + 1.0}
    assert set(run.force_desired[~inside]) == {s.f_d}
    s.pulse_amplitude = None
    assert s.pulse_start is None and s.pulse_duration is None


def test_contact_model_switch_keeps_both_parameter_sets() -> None:
    s = cr.Scenario.paper("steel", "integral")
    k_e = s.k_e
    s.contact_model = "hunt_crossley"
    s.hc_k, s.hc_n = 2e7, 1.5
    assert s.environment == "custom"
    r_hc = cr.simulate(s.replace(duration=0.2))
    s.contact_model = "kelvin_voigt"
    assert s.k_e == k_e and s.environment == "steel" and s.hc_k == 2e7
    r_kv = cr.simulate(s.replace(duration=0.2))
    assert r_hc.metrics["peak_force"] != r_kv.metrics["peak_force"]


def test_pickle_copy_equality() -> None:
    s = cr.Scenario.paper("cardboard", "velocity", seed=3, k_e=2e5, pulse_start=0.4)
    for t in (pickle.loads(pickle.dumps(s)), s.copy(), copy.copy(s), copy.deepcopy(s)):
        assert t == s and t is not s
    t = s.copy()
    t.seed = 4
    assert t != s and s.seed == 3  # copies are independent
    assert s.replace(seed=4) == t
    assert s != "not a scenario"


def test_to_dict_from_dict_round_trip() -> None:
    s = cr.Scenario.pulse(
        "sponge", "accel_velocity", friction=0.01, torque_limit=5.0, command_min=-10.0
    )
    d = s.to_dict()
    assert list(d) == cr.Scenario.fields()
    assert (
        d["friction"] == 0.01
        and d["environment"] == "sponge"
        and d["pulse_duration"] == pytest.approx(0.05)
    )
    assert cr.Scenario.from_dict(d) == s
    # Order-independent: an explicit k_e wins over the environment preset.
    t = cr.Scenario.from_dict({"k_e": 1234.0, "environment": "steel"})
    assert t.k_e == 1234.0


def test_repr_shows_preset_and_changes_and_evaluates_back() -> None:
    s = cr.Scenario.paper("cardboard", "velocity")
    assert repr(s) == 'Scenario.paper("cardboard", "velocity")'
    s.seed, s.k_e, s.torque_limit = 5, 1.5e5, math.inf
    r = repr(s)
    assert "seed=5" in r and "k_e=150000.0" in r and "torque_limit" not in r  # inf is the preset
    s.torque_limit = 2.0
    back = eval(repr(s), {"Scenario": cr.Scenario})
    assert back == s
    p = cr.Scenario.pulse("steel", "integral")
    assert repr(p) == 'Scenario.pulse("steel", "integral")'


def test_fields_are_listed_and_documented() -> None:
    names = cr.Scenario.fields()
    for expected in [
        "dt",
        "duration",
        "f_d",
        "epsilon",
        "inertia",
        "link_length",
        "k_e",
        "b_e",
        "hc_k",
        "force_gain",
        "tachometer_gain",
        "accelerometer_gain",
        "amplifier_gain",
        "torque_limit",
        "substeps",
        "gap",
        "seed",
        "feedback",
        "topology",
        "g_f",
        "g_a",
        "g_v",
        "g_p",
        "command_min",
        "command_max",
        "prewarp_hz",
        "pulse_start",
        "disturbance_amplitude",
    ]:
        assert expected in names
    assert len(set(names)) == len(names)
    assert set(names) <= set(dir(cr.Scenario.paper("steel", "integral")))
    docs = {n: (rust, ty, doc) for n, rust, ty, doc in cr.Scenario.field_docs()}
    assert (
        docs["inertia"][0] == "plant.link.inertia"
        and docs["k_e"][0] == "plant.environment.model.k_e"
    )


def test_paper_keyword_overrides() -> None:
    s = cr.Scenario.paper("steel", "integral", duration=0.5, seed=9)
    assert (s.duration, s.seed) == (0.5, 9)


def test_scenarios_are_unhashable_values() -> None:
    with pytest.raises(TypeError):
        hash(cr.Scenario.paper("steel", "integral"))


def test_the_sensor_range_is_a_field_and_errors_name_it() -> None:
    s = cr.Scenario.paper("steel", "integral")
    assert s.sensor_range_force > s.f_d
    narrow = s.replace(sensor_range_force=s.f_d / 2)
    with pytest.raises(cr.OutOfRangeError) as e:
        narrow.validate()
    assert e.value.field == "sensor_range_force"
    with pytest.raises(cr.NotPositiveError) as e:
        s.replace(sensor_range_velocity=0.0).validate()
    assert e.value.field == "sensor_range_velocity"
