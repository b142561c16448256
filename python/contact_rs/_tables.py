"""Sweep results as Arrow tables, polars frames and Parquet files (``SweepResult.to_arrow``,
``to_polars``, ``to_parquet``).

Columns keep their numpy values bit for bit (undefined figures stay NaN, not null). A
transfer-function axis (``g_f``, ...) becomes a struct of ``num`` and ``den`` float lists. The
schema metadata holds ``contact_rs.axes`` (JSON list of the swept fields, in grid order),
``contact_rs.rows`` (``[start, stop]``) and ``contact_rs.scenario`` (``SweepResult.base``, the scenario the grid's values are applied to,
as JSON: tuples as lists, non-finite floats as the strings ``inf``, ``-inf``, ``nan``).
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

import numpy as np

from ._contact_rs import SweepResult


def _pyarrow() -> Any:
    try:
        import pyarrow  # type: ignore[import-untyped, unused-ignore]
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ModuleNotFoundError(
            "to_arrow / to_parquet need pyarrow: pip install 'contact_rs[arrow]'"
        ) from e
    return pyarrow


def _json_value(v: Any) -> Any:
    """JSON for a field value: tuples as lists, non-finite floats as strings Python reads back."""
    if isinstance(v, tuple):
        return [_json_value(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)  # 'inf', '-inf', 'nan': float('inf') reads them back
    return v


def to_arrow(result: SweepResult) -> Any:
    """The columns of ``result`` as a ``pyarrow.Table``."""
    pa = _pyarrow()
    arrays: dict[str, Any] = {}
    tf = pa.struct([("num", pa.list_(pa.float64())), ("den", pa.list_(pa.float64()))])
    for name, col in result.columns.items():
        if col.dtype == object:
            arrays[name] = pa.array([{"num": list(n), "den": list(d)} for n, d in col], type=tf)
        elif col.dtype.kind == "U":
            arrays[name] = pa.array(col.tolist(), type=pa.string())
        else:
            arrays[name] = pa.array(np.ascontiguousarray(col))
    meta = {
        "contact_rs.axes": json.dumps(result.axes),
        "contact_rs.rows": json.dumps([result.rows.start, result.rows.stop]),
        "contact_rs.scenario": json.dumps(
            {k: _json_value(v) for k, v in result.base.to_dict().items()}
        ),
    }
    return pa.table(arrays, metadata=meta) if arrays else pa.table({}, metadata=meta)


def to_polars(result: SweepResult) -> Any:
    """The columns of ``result`` as a ``polars.DataFrame`` (through Arrow, no copy of the
    numeric columns)."""
    try:
        import polars
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ModuleNotFoundError("to_polars needs polars: pip install 'contact_rs[polars]'") from e
    return polars.from_arrow(to_arrow(result))


def to_parquet(result: SweepResult, path: str | os.PathLike[str]) -> None:
    """Writes ``to_arrow(result)`` to the Parquet file ``path``."""
    _pyarrow()
    import pyarrow.parquet as pq  # type: ignore[import-untyped, unused-ignore]

    pq.write_table(to_arrow(result), os.fspath(path))
