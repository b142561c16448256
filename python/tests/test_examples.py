"""The sweep_gains example runs and writes its heat map."""

from __future__ import annotations

import pathlib
import runpy
import sys

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "sweep_gains.py"


def test_sweep_gains_writes_a_png(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "heat.png"
    monkeypatch.setattr(
        sys, "argv", [str(EXAMPLE), "--out", str(out), "--n", "2", "--duration", "0.3"]
    )
    runpy.run_path(str(EXAMPLE), run_name="__main__")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "12 runs" in capsys.readouterr().out  # 3 environments x 2 x 2
