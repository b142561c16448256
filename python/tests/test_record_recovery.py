"""Cut-short and damaged recordings from Python: `read_run` reads the complete chunks and says
what stopped it, and the recovery recipe of docs/foxglove.md, pasted as is, recovers the same."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import contact_rs as cr
import pytest

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "foxglove.md"


def recipe() -> str:
    after = DOC.read_text().split("<!-- recovery-recipe -->", 1)[1]
    return after.split("```python\n", 1)[1].split("```", 1)[0]


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[bytes, cr.Run]:
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    run = cr.simulate(cr.Scenario.paper("cardboard", "accel_velocity", duration=4.0), record=path)
    return path.read_bytes(), run


def test_the_documented_recipe_recovers_every_complete_chunk(
    recording: tuple[bytes, cr.Run], tmp_path: pathlib.Path
) -> None:
    pytest.importorskip("mcap.reader")
    data, run = recording
    recovered = []
    for cut in (0.3, 0.55, 0.8, 0.97):
        d = tmp_path / f"cut{cut}"
        d.mkdir()
        (d / "killed.mcap").write_bytes(data[: int(len(data) * cut)])
        out = subprocess.run(
            [sys.executable, "-c", recipe()], cwd=d, capture_output=True, text=True, check=True
        )
        n = int(out.stdout.strip().splitlines()[-1].split()[0])
        back = cr.read_run(d / "killed.mcap")
        assert back.info["complete"] is False and back.info["damage"]
        assert n == len(back), f"cut at {cut}: recipe {n} ticks, read_run {len(back)}"
        assert back.force.tobytes() == run.force[: len(back)].tobytes()
        recovered.append(n)
    assert recovered == sorted(recovered) and len(set(recovered)) >= 3 and recovered[-1] == len(run)


def test_a_damaged_chunk_is_reported_not_read_as_other_values(
    recording: tuple[bytes, cr.Run], tmp_path: pathlib.Path
) -> None:
    data, run = recording
    changed = 0
    for k in range(20):
        damaged = bytearray(data)
        at = len(data) // 3 + k * 997
        damaged[at] ^= 1 << (k % 8)
        p = tmp_path / f"flip{k}.mcap"
        p.write_bytes(bytes(damaged))
        try:
            back = cr.read_run(p)
        except cr.RecordingError:
            continue
        assert back.info["complete"] is False, f"flip at byte {at} read as a whole file"
        assert back.info["damage"], "no reason given"
        assert back.force.tobytes() == run.force[: len(back)].tobytes(), "a changed value"
        changed += len(back) < len(run)
    assert changed > 0


@pytest.mark.parametrize(
    "content", [b"", b"\x89MCAP0\r\n", b"\x89MCAP0\r\n" * 2, b"not an mcap file"]
)
def test_files_that_are_not_recordings_raise(content: bytes, tmp_path: pathlib.Path) -> None:
    p = tmp_path / "x.mcap"
    p.write_bytes(content)
    with pytest.raises(cr.RecordingError):
        cr.read_run(p)


def test_dev_zero_and_a_fifo_raise_at_once(tmp_path: pathlib.Path) -> None:
    import os

    with pytest.raises(cr.RecordingError, match="character device"):
        cr.read_run("/dev/zero")
    fifo = tmp_path / "pipe.mcap"
    os.mkfifo(fifo)
    with pytest.raises(cr.RecordingError, match="FIFO"):
        cr.read_run(fifo)
