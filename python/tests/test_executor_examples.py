"""The cluster examples and the Dask benchmark run (small grids) and write what they say."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
pytest.importorskip("distributed")


def run(*args: str, cwd: pathlib.Path) -> str:
    env = os.environ | {"MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_stability_map_dask_writes_parquet_and_a_figure(tmp_path: pathlib.Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    out = run(str(ROOT / "examples/python/stability_map_dask.py"), "--nk", "3", "--nz", "2", "--duration", "0.3", "--out", "map", cwd=tmp_path)
    assert "18 runs on 2 workers" in out
    table = pq.read_table(tmp_path / "map" / "stability_map.parquet")
    assert table.num_rows == 18 and {"feedback", "b_e", "verdict", "peak_force"} <= set(table.column_names)
    assert len(set(table.column("k_e").to_pylist())) == 3
    assert (tmp_path / "map" / "stability_map_dask.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_dask_benchmark_fills_its_table(tmp_path: pathlib.Path) -> None:
    doc = tmp_path / "bench.md"
    doc.write_text("# B\n\n<!-- sweep_dask:begin -->\nold\n<!-- sweep_dask:end -->\n\nafter\n")
    run(str(ROOT / "benches/python/sweep_dask.py"), "--runs", "8", "--chunks", "4", "--workers", "1", "--overhead-chunks", "4", "--write", str(doc), cwd=tmp_path)
    text = doc.read_text()
    assert "old" not in text and text.endswith("after\n")
    assert "| Dask, 1 worker | 4 (2 chunks) |" in text and "Overhead per chunk" in text and "load average before" in text

