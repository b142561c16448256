"""The one way the design runs simulations: ``contact_rs.sweep``, locally or on an executor.

Every simulation of the design goes through :func:`run_sweep`, so the numbers do not depend on
the thread count, and :func:`using` sends the untraced sweeps to a
``concurrent.futures.Executor`` (a process pool, a Dask cluster) for the duration of a block.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator
from concurrent.futures import Executor
from typing import Any

import contact_rs as cr

#: Keyword arguments of every untraced sweep: ``executor=`` inside :func:`using`.
SWEEP_KW: dict[str, Any] = {}

Grid = dict[str, list[Any]]


#: The progress bar the sweeps advance (one step per sweep), inside :func:`track`.
BAR: list[Any] = []


def run_sweep(scenario: cr.Scenario, grid: Grid, **kw: Any) -> cr.SweepResult:
    """`contact_rs.sweep`, locally or on the executor of :func:`using`. Traced sweeps stay
    local: their `Run` objects do not cross processes."""
    if kw.get("traces"):
        res = cr.sweep(scenario, grid, **kw)
    else:
        res = cr.sweep(scenario, grid, **SWEEP_KW, **kw)
    for bar in BAR:
        bar.update(1)
    return res


def bar_enabled(progress: bool) -> bool:
    """Whether a progress bar shows: asked for, on a terminal's stderr, and tqdm installed."""
    if not progress or not sys.stderr.isatty():
        return False
    try:
        import tqdm  # type: ignore[import-untyped, unused-ignore]  # noqa: F401
    except ImportError:
        return False
    return True


@contextlib.contextmanager
def track(desc: str, total: int | None, progress: bool) -> Iterator[None]:
    """Within the block, a tqdm bar on stderr (`desc`, `total` sweeps) that every sweep
    advances; nothing when `progress` is off, stderr is not a terminal or tqdm is missing."""
    if not bar_enabled(progress):
        yield
        return
    from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]

    bar = tqdm(total=total, desc=desc, unit="sweep", file=sys.stderr, leave=False)
    BAR.append(bar)
    try:
        yield
    finally:
        BAR.remove(bar)
        bar.close()


@contextlib.contextmanager
def using(executor: Executor | None) -> Iterator[None]:
    """Within the block, the untraced sweeps run on ``executor`` (locally when ``None``)."""
    saved = dict(SWEEP_KW)
    SWEEP_KW.clear()
    if executor is not None:
        SWEEP_KW["executor"] = executor
    try:
        yield
    finally:
        SWEEP_KW.clear()
        SWEEP_KW.update(saved)


def one(s: cr.Scenario) -> Grid:
    """A one-row grid: `s` as it is."""
    return {"seed": [s.seed]}
