"""Sweeps on an executor: the grid is cut into chunks of consecutive rows, each chunk runs the
Rust sweep (``sweep(..., rows=range(start, stop))``) on a worker of any
``concurrent.futures.Executor`` (a ``ProcessPoolExecutor``, Dask's
``Client.get_executor()``, ...), and the chunks' results are joined in grid order by
``SweepResult.concat``. Every run is determined by its row's configuration alone, so the result
equals the local sweep's bit for bit, whatever the chunking or the workers.

The client validates every row before it submits anything (configuration errors name the row,
as in a local sweep); a chunk whose worker fails (a worker process that dies, a lost connection,
an exception) is submitted once more, and a second failure raises :class:`ChunkError` naming the
chunk and the worker's exception. ``KeyboardInterrupt`` cancels every chunk not yet finished.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ._contact_rs import ContactError, Scenario, SweepResult, check_grid
from ._contact_rs import sweep as _rust_sweep

#: Chunks per sweep aimed at by the default chunk size (a few per worker on a small cluster,
#: so a slow or lost worker delays little), within the bounds below.
TARGET_CHUNKS = 64
#: Smallest default chunk: below this the per-chunk overhead (pickling, scheduling) dominates.
MIN_CHUNK = 16
#: Largest default chunk.
MAX_CHUNK = 10_000


class ChunkError(ContactError, RuntimeError):
    """A chunk of a sweep on an executor failed twice. ``chunk`` is its index, ``rows`` its
    ``range`` of grid rows and ``__cause__`` the worker's last exception."""

    chunk: int
    rows: range

    def __init__(self, message: str, chunk: int, rows: range) -> None:
        super().__init__(message)
        self.chunk = chunk
        self.rows = rows
        self.field = None
        self.value = None

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.args[0], self.chunk, self.rows))


def default_chunk_size(runs: int) -> int:
    """The chunk size used when none is given: about ``TARGET_CHUNKS`` chunks, each of
    ``MIN_CHUNK`` to ``MAX_CHUNK`` runs."""
    return max(MIN_CHUNK, min(MAX_CHUNK, math.ceil(runs / TARGET_CHUNKS)))


def chunks(runs: int, chunk_size: int) -> list[range]:
    """Consecutive row ranges of at most ``chunk_size`` rows covering ``range(runs)``."""
    return [range(start, min(start + chunk_size, runs)) for start in range(0, runs, chunk_size)]


Chunk = tuple[dict[str, Any], "list[Any] | None"]


def run_chunk(
    scenario: Scenario, grid: dict[str, Any], rows: range, traces: bool, threads: int | None
) -> Chunk:
    """What a worker runs: rows ``rows`` of the sweep (module-level, so it pickles by name).
    It sends back the columns (numpy arrays) and the traces, not the grid."""
    res = _rust_sweep(scenario, grid, rows=rows, traces=traces, threads=threads)
    return res.columns, res.traces


def _portable(values: Any) -> Any:
    """An axis as it travels to the workers: ranges and numpy arrays as they are (small
    pickles), any other sized sequence as a list."""
    if isinstance(values, (range, np.ndarray, list, tuple)):
        return values
    return list(values)


def _check_chunk_size(chunk_size: Any) -> int:
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        from ._contact_rs import FieldTypeError

        err = FieldTypeError(f"chunk_size = {chunk_size!r}: must be a positive integer or None")
        err.field, err.value = "chunk_size", chunk_size
        raise err
    if chunk_size <= 0:
        from ._contact_rs import NotPositiveError

        err2 = NotPositiveError(f"chunk_size = {chunk_size!r}: must be positive (or None)")
        err2.field, err2.value = "chunk_size", chunk_size
        raise err2
    return int(chunk_size)


def sweep_on(
    executor: cf.Executor,
    scenario: Scenario,
    grid: Mapping[str, Sequence[Any]],
    *,
    chunk_size: int | None,
    traces: bool,
    threads: int | None,
    progress: Callable[[int, int], object] | None,
) -> SweepResult:
    """The sweep of ``scenario`` over ``grid`` in chunks on ``executor`` (see the module doc)."""
    portable = {k: _portable(v) for k, v in grid.items()}
    runs = check_grid(scenario, portable)
    # The grid parsed once on the client; the chunks' columns are attached to it.
    template = _rust_sweep(scenario, portable, rows=range(0, 0), traces=traces, threads=1)
    if runs == 0:
        return template
    size = default_chunk_size(runs) if chunk_size is None else _check_chunk_size(chunk_size)
    parts = chunks(runs, size)
    # Parallelism comes from the executor's workers; one thread per chunk unless asked.
    per_chunk = 1 if threads is None else threads

    def submit(k: int) -> cf.Future[Chunk]:
        return executor.submit(run_chunk, scenario, portable, parts[k], traces, per_chunk)

    results: list[SweepResult | None] = [None] * len(parts)
    failures = [0] * len(parts)
    pending: dict[cf.Future[Chunk], int] = {}
    done_runs = 0
    try:
        for k in range(len(parts)):
            pending[submit(k)] = k
        if progress is not None:
            progress(0, runs)
        while pending:
            finished, _ = cf.wait(list(pending), timeout=0.1, return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                k = pending.pop(fut)
                try:
                    columns, chunk_traces = fut.result()
                    results[k] = template._part(parts[k], columns, chunk_traces)
                except Exception as e:  # a worker's failure, whatever its kind
                    failures[k] += 1
                    if failures[k] >= 2:
                        r = parts[k]
                        raise ChunkError(
                            f"sweep chunk {k} (rows {r.start}..{r.stop - 1}) failed twice; the worker's exception: {type(e).__name__}: {e}",
                            k,
                            r,
                        ) from e
                    try:
                        pending[submit(k)] = k
                    except Exception as again:
                        r = parts[k]
                        raise ChunkError(
                            f"sweep chunk {k} (rows {r.start}..{r.stop - 1}) failed ({type(e).__name__}: {e}) and could not be submitted again: {type(again).__name__}: {again}",
                            k,
                            r,
                        ) from again
                    continue
                done_runs += len(parts[k])
                if progress is not None:
                    progress(done_runs, runs)
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    return SweepResult.concat([r for r in results if r is not None])
