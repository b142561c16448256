"""SweepResult.to_arrow / to_polars / to_parquet keep every column bit for bit."""

from __future__ import annotations

import json
import math
import pathlib

import contact_rs as cr
import numpy as np
import pytest

pa = pytest.importorskip("pyarrow")


@pytest.fixture(scope="module")
def res() -> cr.SweepResult:
    s = cr.Scenario.paper("steel", "integral", duration=0.3, force_noise=0.02, command_max=math.inf)
    grid = {
        "environment": ["sponge", "steel"],
        "g_f": [([24.0], [1.0, 0.0]), ([48.0], [1.0, 0.0])],
        "unilateral": [True, False],
        "seed": range(2),
    }
    return cr.sweep(s, grid)


def check_columns(res: cr.SweepResult, table: object) -> None:
    names = list(res.columns)
    assert table.column_names == names  # type: ignore[attr-defined]
    for k, col in res.columns.items():
        got = table.column(k)  # type: ignore[attr-defined]
        if col.dtype == object:
            assert [
                ((tuple(v["num"]), tuple(v["den"]))) for v in got.to_pylist()
            ] == col.tolist(), k
        elif col.dtype.kind == "U":
            assert got.to_pylist() == col.tolist(), k
        else:
            arr = got.to_numpy()
            assert arr.dtype == col.dtype and arr.tobytes() == col.tobytes(), k  # NaN stays NaN


def test_to_arrow_keeps_every_column_and_describes_the_sweep(res: cr.SweepResult) -> None:
    table = res.to_arrow()
    assert isinstance(table, pa.Table) and table.num_rows == len(res) == 16
    check_columns(res, table)
    assert any(
        np.isnan(c).any() for c in res.columns.values() if c.dtype.kind == "f"
    )  # NaNs checked too
    meta = {k.decode(): v.decode() for k, v in table.schema.metadata.items()}
    assert json.loads(meta["contact_rs.axes"]) == res.axes and json.loads(
        meta["contact_rs.rows"]
    ) == [0, 16]
    base = json.loads(meta["contact_rs.scenario"])
    assert (
        base["command_max"] == "inf"
        and base["force_noise"] == 0.02
        and base["environment"] == "steel"
    )
    fields = {
        k: (
            float(v)
            if isinstance(v, str)
            and k not in {"feedback", "topology", "contact_model", "environment"}
            else v
        )
        for k, v in base.items()
    }
    fields = {
        k: (tuple(tuple(x) for x in v) if isinstance(v, list) else v) for k, v in fields.items()
    }
    assert cr.Scenario.from_dict(fields) == res.base
    # Every row is the base with its axis values, the environment before its k_e and b_e.
    for i in (0, 5, 9, 15):
        row = {k: res.columns[k][i] for k in res.axes}
        row["g_f"] = tuple(tuple(x) for x in row["g_f"])
        assert res.base.replace(
            **{k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()}
        ) == res.scenario(i), i


def test_to_parquet_round_trips(res: cr.SweepResult, tmp_path: pathlib.Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    path = tmp_path / "map.parquet"
    res.to_parquet(path)
    back = pq.read_table(path)
    check_columns(res, back)
    assert (
        back.schema.metadata[b"contact_rs.axes"]
        == res.to_arrow().schema.metadata[b"contact_rs.axes"]
    )
    with pytest.raises(OSError):
        res.to_parquet(tmp_path / "no" / "such" / "dir" / "x.parquet")


def test_to_polars(res: cr.SweepResult) -> None:
    pl = pytest.importorskip("polars")
    df = res.to_polars()
    assert isinstance(df, pl.DataFrame) and df.shape == (16, len(res.columns))
    assert df["environment"].to_list() == res.columns["environment"].tolist()
    assert df["peak_force"].to_numpy().tobytes() == res.columns["peak_force"].tobytes()
    assert df["seed"].dtype == pl.UInt64 and df["verdict_code"].dtype == pl.UInt8


def test_an_empty_sweep_gives_an_empty_table() -> None:
    res = cr.sweep(cr.Scenario.paper("steel", "integral"), {"seed": []})
    table = res.to_arrow()
    assert table.num_rows == 0 and "peak_force" in table.column_names
