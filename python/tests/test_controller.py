"""The stepping API: Controller, Plant and Sensors written out as a Python loop are simulate's
loop bit for bit; a controller faults on bad readings instead of raising; it pickles mid-run."""

from __future__ import annotations

import copy
import pathlib
import pickle
import re

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import _docblocks

SURFACES = ("sponge", "cardboard", "steel")
FEEDBACKS = ("integral", "velocity", "accel_velocity")


def loop_scenarios() -> list[tuple[str, cr.Scenario]]:
    """The nine paper runs, the pulse runs, a noisy seeded run and a Hunt-Crossley run (with a
    torque disturbance, so the plant's disturbance timing is checked too)."""
    runs = [(f"paper-{s}-{f}", cr.Scenario.paper(s, f)) for s in SURFACES for f in FEEDBACKS]
    runs += [(f"pulse-{s}-{f}", cr.Scenario.pulse(s, f)) for s in SURFACES for f in FEEDBACKS[1:]]
    runs.append(
        (
            "noisy",
            cr.Scenario.paper(
                "steel",
                "accel_velocity",
                force_noise=0.02,
                tachometer_noise=0.01,
                accelerometer_noise=0.05,
                encoder_counts_per_rev=4096.0,
                seed=7,
            ),
        )
    )
    runs.append(
        (
            "hunt-crossley",
            cr.Scenario.paper(
                "cardboard",
                "velocity",
                contact_model="hunt_crossley",
                disturbance_start=0.5,
                disturbance_duration=0.05,
                disturbance_amplitude=0.05,
            ),
        )
    )
    return runs


def python_loop(s: cr.Scenario) -> tuple[np.ndarray, list[str], list[dict[str, object]]]:
    """simulate's loop in Python: read the plant, update the controller, step the plant; and
    check Sensors reads the plant's truth as the plant does. Returns the command and its terms
    (u_f, u_p, u_v, u_a) of every tick, the modes and the events."""
    plant, controller, sensors = cr.Plant(s), cr.Controller(s), cr.Sensors(s)
    ticks = round(s.duration / s.dt)
    commands = np.empty((ticks, 5))
    modes, events = [], []
    m = plant.measurement()
    for k in range(ticks):
        t = plant.truth
        read = sensors.measure(t.theta, t.omega, t.alpha, t.f_e, a_tip=t.a_tip)
        assert read == m, f"tick {k}: {read} != {m}"
        out = controller.update(m.position, m.velocity, m.acceleration, m.force)
        commands[k] = out.command, out.u_f, out.u_p, out.u_v, out.u_a
        modes.append(out.mode)
        if out.event is not None:
            events.append(out.event)
        m = plant.step(out.command)
    return commands, modes, events


@pytest.mark.parametrize(("name", "scenario"), loop_scenarios(), ids=lambda x: str(x)[:24])
def test_a_python_loop_is_simulate_bit_for_bit(name: str, scenario: cr.Scenario) -> None:
    run = cr.simulate(scenario)
    commands, modes, events = python_loop(scenario)
    want = np.stack([run.command, run.u_f, run.u_p, run.u_v, run.u_a], axis=1)
    assert np.array_equal(commands.view(np.uint64), want.view(np.uint64)), name
    assert modes == [cr.MODES[c] for c in run.mode]
    assert events == run.events
    assert run.events, "every run makes contact"


def test_the_reference_follows_the_pulse_and_a_number_overrides_it() -> None:
    s = cr.Scenario.pulse("steel", "velocity")
    a, b = cr.Controller(s), cr.Controller(s)
    start = round(s.pulse_start / s.dt)
    seen = set()
    for k in range(start + 60):
        f_d = a.f_d
        seen.add(f_d)
        oa = a.update(0.0, 0.0, 0.0, 2.9)
        ob = b.update(0.0, 0.0, 0.0, 2.9, f_d)
        assert oa.command == ob.command and oa.mode == ob.mode, k
    assert seen == {s.f_d, s.f_d + s.pulse_amplitude}
    own, override = cr.Controller(s), cr.Controller(s)
    for _ in range(2):
        u_own, u_override = own.update(0.0, 0.0, 0.0, 3.0), override.update(0.0, 0.0, 0.0, 3.0, 9.0)
    assert u_own.command < 0.0 < u_override.command


@pytest.mark.parametrize(
    ("reading", "cause"),
    [
        ((float("nan"), 0.0, 0.0, 0.0), "non_finite_sensor"),
        ((0.0, float("inf"), 0.0, 0.0), "non_finite_sensor"),
        ((0.0, 0.0, 10**400, 0.0), "non_finite_sensor"),
        ((0.0, 0.0, 0.0, -1e7), "sensor_out_of_range"),
    ],
)
def test_a_bad_reading_latches_the_fault_and_never_raises(
    reading: tuple[float, float, float, float], cause: str
) -> None:
    c = cr.Controller(cr.Scenario.paper("steel", "velocity"))
    for _ in range(3):
        c.update(0.0, 0.0, 0.0, 0.0)
    out = c.update(*reading)
    assert (out.command, out.mode) == (0.0, "fault")
    assert out.event == {"tick": 3, "t": 3e-3, "from": "free", "to": "fault", "cause": cause}
    assert c.fault == out.event
    # Latched: good readings keep it, with no new event, until reset.
    again = c.update(0.0, 0.0, 0.0, 0.0)
    assert (again.command, again.mode, again.event, c.tick) == (0.0, "fault", None, 5)
    c.reset()
    assert (c.mode, c.tick, c.fault) == ("free", 0, None)
    assert c.update(0.0, 0.0, 0.0, 0.0).mode == "free"


def test_an_out_of_range_desired_force_faults_too() -> None:
    c = cr.Controller(cr.Scenario.paper("steel", "velocity"))
    assert c.update(0.0, 0.0, 0.0, 0.0, f_d=float("nan")).event["cause"] == "non_finite_sensor"


@pytest.mark.parametrize(
    ("fields", "error"),
    [
        ({"dt": -1.0}, cr.NotPositiveError),
        ({"k_e": float("nan")}, cr.NonFiniteError),
        ({"loss_threshold": 10.0}, cr.UnorderedError),
        ({"accelerometer_bandwidth_hz": 1e4}, cr.AboveNyquistError),
    ],
)
def test_construction_raises_what_simulate_raises(fields: dict, error: type) -> None:
    s = cr.Scenario.paper("steel", "accel_velocity", **fields)
    with pytest.raises(error) as expected:
        cr.simulate(s)
    for cls in (cr.Controller, cr.Plant, cr.Sensors, lambda s: cr.Controllers(s, 4)):
        with pytest.raises(error) as got:
            cls(s)
        assert got.value.field == expected.value.field
        assert str(got.value) == str(expected.value)


def test_a_pickled_controller_continues_bit_for_bit() -> None:
    s = cr.Scenario.paper("cardboard", "accel_velocity", post_contact_gain=0.5)
    run = cr.simulate(s)
    c = cr.Controller(s)
    readings = np.stack([run.position, run.velocity, run.acceleration, run.force], axis=1)
    for k, r in enumerate(readings):
        if k % 97 == 0:
            c = pickle.loads(pickle.dumps(c))
        assert c.update(*r).command == run.command[k], k
    assert c.tick == len(run.t) and c.mode == cr.MODES[run.mode[-1]]
    # A faulted controller pickles with its fault.
    c.update(float("nan"), 0.0, 0.0, 0.0)
    d = pickle.loads(pickle.dumps(c))
    assert (d.mode, d.fault, d.tick) == ("fault", c.fault, c.tick)


def test_reprs_say_what_it_is() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    c = cr.Controller(s)
    assert repr(c) == f"Controller({s!r}, mode='free', tick=0)"
    out = c.update(0.0, 0.0, 0.0, 1.0)
    assert repr(out).startswith(f"Output(command={out.command!r}, mode='transition', event={{")
    p = cr.Plant(s)
    assert repr(p) == f"Plant({s!r}, tick=0)"
    m = p.measurement()
    assert eval(repr(m), {"Measurement": cr.Measurement}) == m
    assert pickle.loads(pickle.dumps(m)) == m
    assert repr(p.truth).startswith("Truth(time=0.0, theta=")
    assert repr(cr.Sensors(s)) == f"Sensors({s!r})"
    assert repr(cr.Controllers(s, 3)) == f"Controllers({s!r}, n=3)"


def test_sensors_read_as_the_plant_and_restart_on_reset() -> None:
    s = cr.Scenario.paper("steel", "accel_velocity", force_noise=0.1, seed=3)
    plant, sensors = cr.Plant(s), cr.Sensors(s)
    first = [sensors.measure(0.1, 0.2, 0.3, 0.4, a_tip=0.5) for _ in range(3)]
    sensors.reset()
    assert [sensors.measure(0.1, 0.2, 0.3, 0.4, a_tip=0.5) for _ in range(3)] == first
    assert len({m.force for m in first}) == 3, "seeded noise on the force"
    plant.step(1.0)
    plant.reset()
    assert plant.tick == 0 and plant.measurement() == cr.Plant(s).measurement()


def test_the_sampled_accelerometer_band_passes_slow_motion_and_stops_fast() -> None:
    """Without `a_tip` the accelerometer's low-pass runs on the tick samples: a 20 Hz joint
    acceleration passes, a 450 Hz one (near the 500 Hz Nyquist frequency of 1 kHz ticks) is cut
    by more than 10x, as a 200 Hz second-order Butterworth does."""
    s = cr.Scenario.paper(
        "steel",
        "velocity",
        accelerometer_bandwidth_hz=200.0,
        accelerometer_resolution=0.0,
        accelerometer_gain=1.0,
    )

    def gain(f_hz: float) -> float:
        sensors = cr.Sensors(s)
        t = np.arange(2000) * s.dt
        alpha = np.sin(2 * np.pi * f_hz * t)
        out = np.array([sensors.measure(0.0, 0.0, a, 0.0).acceleration for a in alpha])
        return float(np.abs(out[1000:]).max())

    assert abs(gain(20.0) - 1.0) < 0.02
    assert gain(450.0) < 0.1


def test_sub_step_samples_run_the_band_at_their_rate() -> None:
    """Samples of the joint acceleration between the ticks (20 per period here, as a simulator
    with sub-steps has them) run the low-pass at their rate: the paper's 1 kHz band at 1 kHz
    ticks, transparent on one sample per tick, then has the continuous Butterworth's gain
    1 / sqrt(1 + (f / f_c)^4) within 1 % at 230 Hz and 1.13 kHz; at 2.87 kHz Tustin's frequency
    warping at 20 kHz rolls it off faster, below the continuous gain by less than 15 %."""
    s = cr.Scenario.paper("steel", "velocity", accelerometer_resolution=0.0, accelerometer_gain=1.0)
    fc, k = s.accelerometer_bandwidth_hz, 20

    def gain(f_hz: float) -> float:
        sensors = cr.Sensors(s)
        t = (np.arange(400 * k) + 1) * s.dt / k
        alpha = np.sin(2 * np.pi * f_hz * t).reshape(400, k)
        out = [sensors.measure(0.0, 0.0, a, 0.0).acceleration for a in alpha]
        return float(np.abs(out[200:]).max())

    for f_hz in (230.0, 1130.0):
        want = 1 / np.sqrt(1 + (f_hz / fc) ** 4)
        assert abs(gain(f_hz) / want - 1) < 0.01, f_hz
    assert 0.85 < gain(2870.0) * np.sqrt(1 + (2870.0 / fc) ** 4) < 1.0
    # One sample per tick: the band is above their Nyquist frequency and passes them unchanged.
    sensors = cr.Sensors(s)
    alpha = np.sin(2 * np.pi * 230.0 * np.arange(50) * s.dt)
    out = [sensors.measure(0.0, 0.0, a, 0.0).acceleration for a in alpha]
    assert np.allclose(out, alpha, rtol=1e-12, atol=1e-15)


def test_controllers_are_n_controllers_bit_for_bit() -> None:
    s = cr.Scenario.pulse("steel", "accel_velocity")
    n = 6
    # Each controller reads its own plant (different gaps and surfaces: different switch ticks).
    plants = [
        cr.Plant(s.replace(gap=0.002 + 0.001 * i, k_e=[1e3, 1e4, 1e5][i % 3])) for i in range(n)
    ]
    singles = [cr.Controller(s) for _ in range(n)]
    many = cr.Controllers(s, n)
    out = np.empty(n)
    switches = 0
    for k in range(1500):
        ms = [p.measurement() for p in plants]
        cols = [
            np.array([getattr(m, a) for m in ms])
            for a in ("position", "velocity", "acceleration", "force")
        ]
        if k == 700:
            cols[3][4] = np.nan  # one controller faults, the others go on
        if k == 900:
            many.reset(2)
            singles[2].reset()
        f_d = None if k < 1200 else np.linspace(1.0, 3.0, n)
        got = many.update(*cols, f_d, out=out)
        assert got is out
        want = [
            c.update(*(col[i] for col in cols), None if f_d is None else f_d[i])
            for i, c in enumerate(singles)
        ]
        assert np.array_equal(
            out.view(np.uint64), np.array([w.command for w in want]).view(np.uint64)
        ), k
        assert [cr.MODES[m] for m in many.mode] == [w.mode for w in want]
        assert list(many.tick) == [c.tick for c in singles]
        events = [dict(e, index=i) for i, w in enumerate(want) if (e := w.event) is not None]
        assert many.events == events
        switches += len(events)
        for p, c in zip(plants, out):
            p.step(c)
    assert switches > n, "each made contact, one faulted"
    assert cr.MODES[many.mode[4]] == "fault"
    again = pickle.loads(pickle.dumps(many))
    assert list(again.mode) == list(many.mode) and list(again.tick) == list(many.tick)
    cols = [np.full(n, 0.1) for _ in range(4)]
    assert np.array_equal(again.update(*cols), many.update(*cols))


def test_controllers_read_any_real_arrays_and_name_bad_ones() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    n = 4
    a, b = cr.Controllers(s, n), cr.Controllers(s, n)
    wide = np.zeros((n, 3))
    wide[:, 1] = [0.0, 0.1, 0.2, 0.3]
    # Non-contiguous float64, int and list inputs are converted.
    got = a.update(wide[:, 1], np.zeros(n, dtype=np.int64), [0.0] * n, np.zeros(n, np.float32))
    want = b.update(np.array([0.0, 0.1, 0.2, 0.3]), np.zeros(n), np.zeros(n), np.zeros(n))
    assert np.array_equal(got, want)
    assert len(a) == n and a.dt == s.dt
    with pytest.raises(cr.ShapeError) as e:
        a.update(np.zeros(n + 1), np.zeros(n), np.zeros(n), np.zeros(n))
    assert e.value.field == "position"
    with pytest.raises(cr.DtypeError) as e:
        a.update(np.zeros(n), np.zeros(n), np.array(["x"] * n), np.zeros(n))
    assert e.value.field == "acceleration"
    with pytest.raises(cr.ShapeError) as e:
        a.update(np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), out=np.zeros(n + 1))
    assert e.value.field == "out"
    with pytest.raises(cr.NotPositiveError) as e:
        cr.Controllers(s, 0)
    assert e.value.field == "n"
    with pytest.raises(IndexError):
        a.reset(n)


def test_the_benchmark_section_says_what_its_table_says() -> None:
    """docs/benchmarks.md's generated stepping-API block: its summary line and its reading (the
    batched cost per controller below the criterion tick) follow from its own table."""
    doc = pathlib.Path(__file__).resolve().parents[2] / "docs" / "benchmarks.md"
    block = _docblocks.body(doc, "controller_step")
    rows = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in block.splitlines()
        if line.startswith("| ") and not line.startswith("| configuration")
    ]
    assert len(rows) == 6
    walls, ratios = [], []
    for row in rows:
        rust = float(row[2])
        walls += [float(x) for x in row[4].split(",")]
        copies, staggered = ([float(x) for x in row[i].split(",")] for i in (7, 8))
        assert abs(max(sum(copies), sum(staggered)) / 2 / rust - float(row[9])) < 0.03, row
        ratios.append(float(row[9]))
    summary = re.search(r"at most (\d+) ns of wall time.*?: ([\d.]+)-([\d.]+) times", block)
    assert summary is not None
    assert float(summary[1]) == max(walls)
    assert (float(summary[2]), float(summary[3])) == (min(ratios), max(ratios))
    assert max(ratios) < 1.0, "the reading below the block says the batched loop is cheaper"


def test_bad_states_and_sizes_are_errors_naming_them() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    c = cr.Controller(s)
    state = c.__reduce__()[2]
    for bad in [(9, *state[1:]), (*state[:3], [0.0] * 11, *state[4:])]:
        with pytest.raises(cr.OutOfRangeError) as e:
            cr.Controller(s).__setstate__(bad)
        assert e.value.field == "state"
    with pytest.raises(cr.OutOfRangeError) as e:
        cr.Controllers(s, 10**12)  # refused before anything is allocated
    assert e.value.field == "n"
    many = cr.Controllers(s, 3)
    with pytest.raises(cr.OutOfRangeError):
        many.__setstate__([state] * 2)
    assert list(copy.deepcopy(many).tick) == [0, 0, 0]
