"""`simulate(record=)` as a writer: a full disk raises `RecordingError` naming the file, the
error and how much reached it; a path that cannot be a recording is refused and left as it
was; two writers on one path get a clear error for the second, never a mixed file. Each case
runs in a child process of its own process group, killed whole past its time limit."""

from __future__ import annotations

import pathlib
from typing import Any

import contact_rs as cr
import pytest
from hostile_child import ok_json

LIMIT_S = 120.0


def in_child(code: str, *args: str) -> dict[str, Any]:
    """Run `code` in a child process (own process group, killed whole past the limit); its
    last line of output is JSON."""
    return ok_json(code, *args, timeout=LIMIT_S)


FULL_DISK = """
    import json, resource, signal, sys
    import contact_rs as cr
    # The file may not grow past 48 KiB: the write past it fails (EFBIG), as a full disk's
    # does (ENOSPC); the signal is ignored so the write returns the error.
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (48 * 1024, 48 * 1024))
    s = cr.Scenario.paper("steel", "accel_velocity", duration=3.0)
    try:
        cr.simulate(s, record=sys.argv[1])
    except cr.RecordingError as e:
        print(json.dumps({"error": str(e), "field": getattr(e, "field", None)}))
    else:
        print(json.dumps({"error": None}))
"""


def test_a_full_disk_raises_naming_the_file_and_what_reached_it(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "full.mcap"
    got = in_child(FULL_DISK, str(path))
    assert got["error"], "a recording that did not reach the disk was reported as made"
    assert str(path) in got["error"] and "reached it" in got["error"], got
    assert "too large" in got["error"], got
    r = cr.read_run(path)
    assert r.info["complete"] is False and r.info["damage"], r.info


def test_a_directory_as_the_recording_is_refused_and_left_alone(tmp_path: pathlib.Path) -> None:
    d = tmp_path / "run.mcap"
    d.mkdir()
    with pytest.raises(cr.RecordingError, match="not a regular file"):
        cr.simulate(cr.Scenario.paper("steel", "integral", duration=0.05), record=d)
    assert d.is_dir() and not any(tmp_path.glob(".*partial"))


TWO_THREADS = """
    import json, os, sys, threading, time
    import contact_rs as cr
    path = sys.argv[1]
    long = cr.Scenario.paper("steel", "accel_velocity", duration=200.0)
    results = {}
    def record(name, scenario):
        try:
            cr.simulate(scenario, record=path)
            results[name] = None
        except cr.RecordingError as e:
            results[name] = str(e)
    first = threading.Thread(target=record, args=("first", long))
    first.start()
    # The path names a file from the moment the first writer holds it.
    while not os.path.exists(path) and first.is_alive():
        time.sleep(0.001)
    record("second", long.replace(duration=0.05))
    first.join()
    r = cr.read_run(path)
    print(json.dumps({"results": results, "complete": r.info["complete"], "n": len(r)}))
"""


def test_two_writers_on_one_path_refuse_the_second(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "both.mcap"
    got = in_child(TWO_THREADS, str(path))
    assert got["results"]["first"] is None, got
    assert "another recorder is writing it" in got["results"]["second"], got
    # The file is the first writer's, whole.
    assert got["complete"] is True and got["n"] == 200_000, got
