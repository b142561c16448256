"""Replay: a recording carries its configuration, `read_run(p).scenario` is the Scenario that
ran (`==`), `simulate` of it gives the recorded trace bit for bit, and a `Run` pickles."""

from __future__ import annotations

import json
import pathlib
import pickle
import subprocess
import sys

import contact_rs as cr
import numpy as np
import pytest

SURFACES = ["sponge", "cardboard", "steel"]
FEEDBACKS = ["integral", "velocity", "accel_velocity"]


def assert_same_bits(a: np.ndarray, b: np.ndarray, name: str) -> None:
    assert a.dtype == b.dtype and a.shape == b.shape, name
    # By bits: NaN == NaN and -0.0 != 0.0 here.
    assert a.tobytes() == b.tobytes(), name


def replayed(s: cr.Scenario, path: pathlib.Path) -> tuple[cr.Run, cr.Run, cr.Run]:
    recorded = cr.simulate(s, record=path)
    back = cr.read_run(path)
    assert back.info["complete"] is True and back.info["damage"] is None
    assert back.scenario is not None
    again = cr.simulate(back.scenario)
    return recorded, back, again


def assert_replays(s: cr.Scenario, path: pathlib.Path) -> None:
    recorded, back, again = replayed(s, path)
    assert back.scenario == s, f"{back.scenario!r} != {s!r}"
    for name in cr.Run.channels():
        assert_same_bits(getattr(back, name), getattr(recorded, name), f"read_run {name}")
        assert_same_bits(getattr(again, name), getattr(back, name), f"replay {name}")
    assert back.events == recorded.events == again.events


@pytest.mark.parametrize("environment", SURFACES)
@pytest.mark.parametrize("feedback", FEEDBACKS)
def test_the_nine_paper_runs_replay_bit_for_bit(
    environment: str, feedback: str, tmp_path: pathlib.Path
) -> None:
    assert_replays(cr.Scenario.paper(environment, feedback), tmp_path / "run.mcap")


def test_a_pulse_run_replays_bit_for_bit(tmp_path: pathlib.Path) -> None:
    s = cr.Scenario.pulse("cardboard", "accel_velocity")
    assert s.pulse_start is not None
    assert_replays(s, tmp_path / "pulse.mcap")


def test_a_noisy_seeded_run_replays_bit_for_bit(tmp_path: pathlib.Path) -> None:
    s = cr.Scenario.paper(
        "steel",
        "accel_velocity",
        force_noise=0.02,
        tachometer_noise=1e-3,
        accelerometer_noise=1e-3,
        seed=2**64 - 3,
        duration=0.6,
    )
    assert_replays(s, tmp_path / "noisy.mcap")
    # The seed matters: another seed is another trace, so replay equality is not vacuous.
    other = cr.simulate(s.replace(seed=1))
    assert other.force.tobytes() != cr.read_run(tmp_path / "noisy.mcap").force.tobytes()


def test_edited_and_non_finite_fields_replay(tmp_path: pathlib.Path) -> None:
    s = cr.Scenario.paper(
        "sponge",
        "velocity",
        duration=0.4,
        command_min=-float("inf"),
        command_max=float("inf"),
        prewarp_hz=25.0,
        topology="parallel",
        disturbance_start=0.2,
        disturbance_duration=0.05,
        disturbance_amplitude=-0.1,
        k_e=1234.5,
        hc_k=2.5e6,
        hc_n=1.25,
    )
    assert_replays(s, tmp_path / "edited.mcap")
    hc = s.replace(contact_model="hunt_crossley", k_e=999.0)
    assert_replays(hc, tmp_path / "hc.mcap")


def test_a_recording_with_unknown_or_missing_fields_names_them(tmp_path: pathlib.Path) -> None:
    # Rewrite the configuration of a real recording with the mcap package's writer.
    mcap_reader = pytest.importorskip("mcap.reader")
    mcap_writer = pytest.importorskip("mcap.writer")
    src = tmp_path / "good.mcap"
    cr.simulate(cr.Scenario.paper("steel", "integral", duration=0.05), record=src)
    with open(src, "rb") as f:
        reader = mcap_reader.make_reader(f)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        f.seek(0)
        messages = list(mcap_reader.make_reader(f).iter_messages(log_time_order=False))
    config = json.loads(meta["contact_rs.config"]["json"])
    del config["plant"]["link"]["inertia"]
    config["plant"]["sensors"]["force"]["offset"] = 0.5
    bad = tmp_path / "bad.mcap"
    with open(bad, "wb") as f:
        w = mcap_writer.Writer(f)
        w.start()
        ids: dict[str, int] = {}
        for schema, channel, message in messages:
            if channel.topic not in ids:
                sid = w.register_schema(schema.name, schema.encoding, schema.data)
                ids[channel.topic] = w.register_channel(
                    channel.topic, channel.message_encoding, sid
                )
            w.add_message(ids[channel.topic], message.log_time, message.data, message.publish_time)
        w.add_metadata("contact_rs.config", {"json": json.dumps(config)})
        w.add_metadata("contact_rs.run", meta["contact_rs.run"])
        w.finish()
    with pytest.raises(cr.RecordingError) as e:
        cr.read_run(bad)
    assert "plant.link.inertia" in str(e.value) and "plant.sensors.force.offset" in str(e.value)
    assert isinstance(e.value, OSError)


def test_a_run_pickles_with_its_arrays_metrics_events_scenario_and_info(
    tmp_path: pathlib.Path,
) -> None:
    s = cr.Scenario.paper("cardboard", "accel_velocity", duration=0.5)
    for run in (
        cr.simulate(s),
        cr.simulate(s, record=tmp_path / "p.mcap"),
        cr.read_run(tmp_path / "p.mcap"),
    ):
        back = pickle.loads(pickle.dumps(run))
        assert isinstance(back, cr.Run) and len(back) == len(run)
        for name in cr.Run.channels():
            assert_same_bits(getattr(back, name), getattr(run, name), name)
        assert back.metrics == run.metrics
        assert back.events == run.events
        assert back.scenario == run.scenario
        assert back.info == run.info
        assert repr(back) == repr(run)
    # Across processes too (what an executor does).
    blob = pickle.dumps(cr.simulate(s))
    code = "import pickle, sys; r = pickle.loads(sys.stdin.buffer.read()); print(len(r), r.metrics['verdict'])"
    out = subprocess.run([sys.executable, "-c", code], input=blob, capture_output=True, check=True)
    assert out.stdout.decode().split() == [
        str(len(cr.simulate(s))),
        cr.simulate(s).metrics["verdict"],
    ]


def test_a_bad_pickle_state_is_refused() -> None:
    run = cr.simulate(cr.Scenario.paper("steel", "integral", duration=0.05))
    ctor, (state,) = run.__reduce__()
    short = dict(state, force=state["force"][:-1])
    with pytest.raises(cr.ConfigError, match=r"force.*49 values beside 50 times") as e:
        ctor(short)
    assert e.value.field == "force"
    with pytest.raises(cr.ConfigError, match="missing") as e:
        ctor({k: v for k, v in state.items() if k != "t"})
    assert e.value.field == "t"


def test_the_documented_replay_recipe_runs_as_pasted(tmp_path: pathlib.Path) -> None:
    doc = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "foxglove.md").read_text()
    code = doc.split("<!-- replay-recipe -->", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True)
    assert (tmp_path / "sponge.mcap").stat().st_size > 0
