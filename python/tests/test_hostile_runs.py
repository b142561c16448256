"""Runs that would exhaust memory or run for hours: a ConfigError before anything is
allocated, a MemoryError under a memory limit, and a real SIGINT that ends `simulate` at once,
with or without a recording."""

from __future__ import annotations

import pathlib
import signal
import subprocess
import sys
import textwrap
import time
from typing import Any

import contact_rs as cr
import numpy as np
import pytest


def S(**kw: Any) -> cr.Scenario:
    return cr.Scenario.paper("steel", "accel_velocity", **kw)


@pytest.mark.parametrize("duration", [1e9, 1e300, 3.6e4 * 24 * 365])
@pytest.mark.parametrize("record", [False, True])
def test_a_run_too_long_to_hold_is_refused_naming_duration(
    duration: float, record: bool, tmp_path: pathlib.Path
) -> None:
    path = tmp_path / "run.mcap" if record else None
    with pytest.raises(cr.OutOfRangeError, match=r"^duration = .*ticks.*above the 4\.0 GiB") as e:
        cr.simulate(S(duration=duration), record=path)
    assert e.value.field == "duration" and e.value.value == duration
    assert path is None or not path.exists(), "refused before the recording is created"
    with pytest.raises(cr.OutOfRangeError):
        S(duration=duration).validate()


def test_the_message_states_the_memory_needed() -> None:
    with pytest.raises(cr.OutOfRangeError) as e:
        cr.simulate(S(duration=1e9))
    # 1e12 ticks of 14 float channels and a mode byte.
    assert "1.000e12 ticks" in str(e.value) and "102.8 TiB" in str(e.value), str(e.value)


def test_a_period_too_long_to_record_names_dt(tmp_path: pathlib.Path) -> None:
    # A scenario that is valid at dt = 1e20 s (no stiffness, an accelerometer below Nyquist).
    s = S(dt=1e20, duration=1e21, accelerometer_bandwidth_hz=1e-22, k_e=0.0, b_e=0.0)
    assert len(cr.simulate(s)) == 10
    with pytest.raises(cr.OutOfRangeError, match=r"^dt = 1e\+20: too long a period to record") as e:
        cr.simulate(s, record=tmp_path / "run.mcap")
    assert e.value.field == "dt"
    s = s.replace(dt=1e10, duration=1e11, accelerometer_bandwidth_hz=1e-12)
    r = cr.simulate(s, record=tmp_path / "ok.mcap")
    # Recording changes nothing: the whole run, even one that faults (zero torque to the end).
    plain = cr.simulate(s)
    assert len(r) == len(plain) == 10 and r.metrics["verdict"] == plain.metrics["verdict"]
    assert np.array_equal(r.mode, plain.mode) and len(cr.read_run(tmp_path / "ok.mcap")) == 10


def test_memory_limit_gives_memory_error_not_an_abort() -> None:
    # Below the 4 GiB bound, above a 1 GiB address-space limit: the trace allocation fails.
    code = """
        import resource, contact_rs as cr
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        s = cr.Scenario.paper("steel", "accel_velocity", duration=3.0e4)
        try:
            cr.simulate(s)
        except MemoryError as e:
            print("MemoryError", e)
        print(len(cr.simulate(s.replace(duration=1.0))))
    """
    p = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )
    out = p.stdout
    assert p.returncode == 0, p.stderr
    assert "MemoryError duration = 30000.0: cannot allocate" in out, out
    assert out.strip().endswith("1000")


CTRL_C = """
    import sys, time, numpy as np, contact_rs as cr
    mode, path = sys.argv[1], sys.argv[2]
    s = cr.Scenario.paper("steel", "accel_velocity", duration=2.0e4)  # minutes of work
    grid = np.linspace(0.1, 400.0, 2 * 10**6)  # seconds of work
    print("running", flush=True)
    try:
        if mode == "analyse":
            cr.frequency_response(s, "force", grid)
        else:
            cr.simulate(s, record=path if mode == "record" else None)
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
    # The interpreter is intact: another run works.
    print(len(cr.simulate(s.replace(duration=0.5))), flush=True)
"""


@pytest.mark.parametrize("mode", ["simulate", "record", "analyse"])
def test_sigint_ends_the_call(mode: str, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    args = [sys.executable, "-c", textwrap.dedent(CTRL_C), mode, str(path)]
    with subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as p:
        assert p.stdout is not None and p.stderr is not None
        try:
            assert p.stdout.readline().strip() == "running"
            time.sleep(1.0)  # well inside the call
            sent = time.monotonic()
            p.send_signal(signal.SIGINT)
            line = p.stdout.readline().strip()
            latency = time.monotonic() - sent
            assert line == "interrupted", (line, p.stderr.read())
            assert p.stdout.readline().strip() == "500"
            assert p.wait(timeout=60) == 0
        finally:
            p.kill()
    # A run of 2e7 ticks takes minutes; the signal ends it at the next 10 ms poll (plus, when
    # recording, the writer draining its queue so no recorded tick is lost). The bound here is
    # loose because the machine is shared; the latency is printed for the record.
    print(f"SIGINT latency ({mode}): {latency * 1e3:.0f} ms")
    assert latency < 5.0
    if mode == "record":
        r = cr.read_run(path)
        assert 0 < len(r) < 2e7
        assert np.all(np.diff(r.t) > 0) and r.t[0] == 0.0


def test_sweep_traces_are_bounded_in_total() -> None:
    with pytest.raises(cr.OutOfRangeError, match=r"^duration = 1000000000\.0: a run of") as e:
        cr.sweep(S(duration=1e9), {"seed": [1]}, traces=True)
    assert e.value.field == "duration"
    # Each run fits, all 400 together do not (400 x 1e5 ticks x 113 bytes).
    with pytest.raises(cr.OutOfRangeError, match=r"the traces of 400 runs need 4\.2 GiB") as e:
        cr.sweep(S(duration=100.0), {"seed": range(400)}, traces=True)
    assert e.value.field == "duration"
    with pytest.raises(cr.OutOfRangeError, match="traces of 2 runs"):
        cr.sweep(S(duration=1.0), {"duration": [1.0, 3e4 * 1.5]}, traces=True)
    assert len(cr.sweep(S(duration=0.2), {"seed": range(3)}, traces=True).traces or []) == 3


def test_a_faulted_run_reports_the_fault_verdict_everywhere(tmp_path: pathlib.Path) -> None:
    # A period so long that the free-motion tip leaves the sensors' range at the first tick.
    s = S(dt=1e10, duration=1e11, accelerometer_bandwidth_hz=1e-12, k_e=0.0, b_e=0.0)
    assert cr.VERDICTS.index("fault") == 4
    run = cr.simulate(s)
    assert (run.mode == 3).any() and run.events[-1]["to"] == "fault"
    assert run.metrics["verdict"] == "fault" and run.metrics["settling_time"] is None
    assert cr.simulate(s, record=tmp_path / "f.mcap").metrics["verdict"] == "fault"
    assert cr.read_run(tmp_path / "f.mcap").metrics["verdict"] == "fault"
    col = cr.sweep(s, {"seed": [1, 2]}).columns
    assert list(col["verdict"]) == ["fault", "fault"] and list(col["verdict_code"]) == [4, 4]
