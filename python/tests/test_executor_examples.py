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
    proc = subprocess.run(
        [sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_stability_map_dask_writes_parquet_and_a_figure(tmp_path: pathlib.Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    out = run(
        str(ROOT / "examples/python/stability_map_dask.py"),
        "--nk",
        "3",
        "--nz",
        "2",
        "--duration",
        "0.3",
        "--out",
        "map",
        cwd=tmp_path,
    )
    assert "18 runs on 2 workers" in out
    table = pq.read_table(tmp_path / "map" / "stability_map.parquet")
    assert table.num_rows == 18 and {"feedback", "b_e", "verdict", "peak_force"} <= set(
        table.column_names
    )
    assert len(set(table.column("k_e").to_pylist())) == 3
    assert (tmp_path / "map" / "stability_map_dask.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_dask_benchmark_fills_its_table(tmp_path: pathlib.Path) -> None:
    doc = tmp_path / "bench.md"
    doc.write_text(
        "# B\n\n<!-- generated sweep_dask by `x`: begin -->\nold\n"
        "<!-- generated sweep_dask: end -->\n\nafter\n"
    )
    run(
        str(ROOT / "benches/python/sweep_dask.py"),
        "--runs",
        "8",
        "--chunks",
        "4",
        "--workers",
        "1",
        "--overhead-chunks",
        "4",
        "--write",
        str(doc),
        cwd=tmp_path,
    )
    text = doc.read_text()
    assert "old" not in text and text.endswith("after\n")
    assert (
        "| Dask, 1 worker | 4 (2 chunks) |" in text
        and "Overhead per chunk" in text
        and "load average before" in text
    )


def test_the_python_map_on_the_rust_grid_is_the_documented_map(tmp_path: pathlib.Path) -> None:
    """On the Rust example's 17 x 9 grid, the Python map (chunked sweeps on an executor) gives
    every cell of the table in docs/reproduction.md: the verdict without a bounce, `b` where
    the samples see a bounce, `t` where only the plant's truth does, `*` kept apart."""
    import concurrent.futures as cf
    import importlib.util
    import re

    import contact_rs as cr

    spec = importlib.util.spec_from_file_location(
        "stability_map_dask", ROOT / "examples/python/stability_map_dask.py"
    )
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    from contact_rs import _docblocks

    block = _docblocks.body(ROOT / "docs" / "reproduction.md", "map").split("```")[1]
    tables = {}
    for part in block.strip().split("\n\n"):
        name, _header, *rows = part.splitlines()
        tables[name] = [
            [re.match(r"([A-Zbt-])\*?$", cell).group(1) for cell in row.split()[1:]] for row in rows
        ]  # type: ignore[union-attr]
    letters = {
        "settled": "S",
        "sustained_oscillation": "O",
        "diverging": "D",
        "no_contact": "-",
        "fault": "F",
    }
    with cf.ThreadPoolExecutor(2) as pool:
        cells = example.compute(pool, 17, 9, 1.0, 40, tmp_path)
    for fb in example.FEEDBACKS:
        got = [
            ["b" if b else "t" if t else letters[cr.VERDICTS[c]] for c, b, t in zip(*row)]
            for row in zip(cells[fb], cells[f"{fb}_bounces"], cells[f"{fb}_truth_bounces"])
        ]
        assert got == tables[fb], fb


def test_stability_map_dask_joins_a_running_scheduler(tmp_path: pathlib.Path) -> None:
    import distributed

    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=":0", silence_logs=40
    ) as cluster:
        out = run(
            str(ROOT / "examples/python/stability_map_dask.py"),
            "--scheduler",
            cluster.scheduler_address,
            "--nk",
            "2",
            "--nz",
            "2",
            "--duration",
            "0.2",
            "--out",
            "map",
            cwd=tmp_path,
        )
    assert "12 runs on 1 worker in" in out
