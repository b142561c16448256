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

A chunk's result is checked before it is joined (:func:`accept`): the worker sends back the
rows it ran and a digest of the scenario and grid it parsed beside the columns and traces, and a
result for other rows, of another scenario or grid, with other column names, lengths or dtypes,
swept values that are not its rows' values, verdict codes out of range, or traces that are not
its rows' runs is refused with a :class:`ChunkError` naming the chunk (a worker that returns a
wrong result is not retried: it would be joined silently the next time). A chunk that the
executor cancels (``shutdown(cancel_futures=True)`` from another thread) ends the sweep with a
:class:`ChunkError` instead of a wait for a result that never comes.
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import math
from collections.abc import Callable, Mapping, Sequence, Set
from typing import Any

import numpy as np

from ._contact_rs import (
    ConfigError,
    ContactError,
    FieldTypeError,
    NotPositiveError,
    Scenario,
    SweepResult,
    check_grid,
)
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


#: What a worker sends back: ``{"rows": (start, stop), "digest": str, "columns": {name:
#: array}, "traces": [Run] | None}``.
Chunk = dict[str, Any]

#: The keys of a chunk's result.
CHUNK_KEYS = ("rows", "digest", "columns", "traces")


def run_chunk(
    scenario: Scenario, grid: dict[str, Any], rows: range, traces: bool, threads: int | None
) -> Chunk:
    """What a worker runs: rows ``rows`` of the sweep (module-level, so it pickles by name).
    It sends back the columns (numpy arrays) and the traces, not the grid, with the rows it ran
    and the digest of the scenario and grid it parsed, so the client can check them."""
    res = _rust_sweep(scenario, grid, rows=rows, traces=traces, threads=threads)
    return {
        "rows": (res.rows.start, res.rows.stop),
        "digest": res._digest(),
        "columns": res.columns,
        "traces": res.traces,
    }


def _type_error(field: str, value: Any, message: str) -> FieldTypeError:
    err = FieldTypeError(message)
    err.field, err.value = field, value
    return err


def bounded(values: Any, what: str, field: str) -> list[Any]:
    """The items of a sized iterable whose length may lie: at most ``len(values) + 1`` items
    are drawn, and a count that differs from the stated length is refused naming ``what``
    (so a ``__len__`` of 2 over an endless iterator fails at once instead of filling memory)."""
    try:
        n = len(values)
    except (ValueError, OverflowError) as e:  # a negative or huge __len__
        raise _type_error(field, values, f"{what} has no valid length: {e}") from None
    except TypeError:
        raise _type_error(
            field,
            values,
            f"{what} must be a sized sequence of values, got a {type(values).__name__} object, "
            "which has no length; pass list(...) of a finite iterator",
        ) from None
    items = list(itertools.islice(iter(values), n + 1))
    if len(items) != n:
        said = "more than" if len(items) > n else f"only {len(items)} of"
        raise _type_error(
            field, values, f"{what} says its length is {n} but it gave {said} {n} values"
        )
    return items


def portable(values: Any, name: str) -> Any:
    """An axis as it travels to the workers: ranges, lists, tuples and 1-d numpy arrays as they
    are (small pickles; exact types only, so a subclass cannot change what iterating gives), any
    other sized iterable as a list of at most its stated length (see :func:`bounded`)."""
    if type(values) in (range, list, tuple) or (type(values) is np.ndarray and values.ndim == 1):
        return values
    if isinstance(values, (str, bytes, Set, Mapping)):
        return values  # refused by the grid parser, with the field's name
    return bounded(values, f"grid[{name!r}]", name)


def grid_dict(grid: Any) -> dict[Any, Any]:
    """A grid mapping as a plain dict (its axes as they are); a mapping whose length lies is
    refused like an axis that lies."""
    if type(grid) is dict:
        return dict(grid)
    if not isinstance(grid, Mapping):
        raise _type_error(
            "grid",
            grid,
            f"grid must be a mapping of field names to sequences, got {type(grid).__name__}",
        )
    return {k: grid[k] for k in bounded(grid.keys(), "grid", "grid")}


def portable_grid(grid: Any) -> dict[Any, Any]:
    """A grid as a plain dict of portable axes (see :func:`grid_dict` and :func:`portable`)."""
    return {k: portable(v, k) if isinstance(k, str) else v for k, v in grid_dict(grid).items()}


def _check_chunk_size(chunk_size: Any) -> int:
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)):
        err = FieldTypeError(f"chunk_size = {chunk_size!r}: must be a positive integer or None")
        err.field, err.value = "chunk_size", chunk_size
        raise err
    if chunk_size <= 0:
        err2 = NotPositiveError(f"chunk_size = {chunk_size!r}: must be positive (or None)")
        err2.field, err2.value = "chunk_size", chunk_size
        raise err2
    return int(chunk_size)


def _refuse(k: int, part: range, why: str) -> ChunkError:
    return ChunkError(
        f"sweep chunk {k} (rows {part.start}..{part.stop - 1}) returned a result that is not "
        f"its rows' runs: {why}; refused",
        k,
        part,
    )


def accept(k: int, part: range, result: Any, template: SweepResult, digest: str) -> SweepResult:
    """Chunk ``k``'s result checked against what rows ``part`` of ``template``'s grid must give
    (see the module doc; ``SweepResult._part`` checks the columns and traces), as a part ready
    to join; a :class:`ChunkError` naming the chunk if it is not."""
    if type(result) is not dict or set(result) != set(CHUNK_KEYS):
        keys = sorted(map(repr, result)) if isinstance(result, dict) else type(result).__name__
        raise _refuse(k, part, f"expected a dict with keys {list(CHUNK_KEYS)}, got {keys}")
    if result["rows"] != (part.start, part.stop):
        raise _refuse(k, part, f"it ran rows {result['rows']!r}")
    if result["digest"] != digest:
        raise _refuse(k, part, "it ran another scenario or grid (its digest differs)")
    try:
        return template._part(part, result["columns"], result["traces"])
    except (ConfigError, TypeError) as e:
        raise _refuse(k, part, str(e)) from e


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
    grid = portable_grid(grid)
    runs = check_grid(scenario, grid)
    # The grid parsed once on the client; the chunks' columns are attached to it.
    template = _rust_sweep(scenario, grid, rows=range(0, 0), traces=traces, threads=1)
    if runs == 0:
        return template
    digest = template._digest()
    size = default_chunk_size(runs) if chunk_size is None else _check_chunk_size(chunk_size)
    parts = chunks(runs, size)
    # Parallelism comes from the executor's workers; one thread per chunk unless asked.
    per_chunk = 1 if threads is None else threads

    def submit(k: int, why: str = "") -> cf.Future[Chunk]:
        try:
            return executor.submit(run_chunk, scenario, grid, parts[k], traces, per_chunk)
        except Exception as e:
            r = parts[k]
            raise ChunkError(
                f"sweep chunk {k} (rows {r.start}..{r.stop - 1}){why} could not be submitted: "
                f"{type(e).__name__}: {e}",
                k,
                r,
            ) from e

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
            # A future the executor cancelled (shut down with cancel_futures=True) may never
            # count as done: it would be waited for forever.
            cancelled = [fut for fut in pending if fut.cancelled()]
            if cancelled:
                k = pending[cancelled[0]]
                r = parts[k]
                raise ChunkError(
                    f"sweep chunk {k} (rows {r.start}..{r.stop - 1}) was cancelled by the "
                    "executor (was it shut down?); the sweep cannot finish",
                    k,
                    r,
                )
            for fut in finished:
                k = pending.pop(fut)
                try:
                    result = fut.result()
                except Exception as e:  # a worker's failure, whatever its kind
                    failures[k] += 1
                    if failures[k] >= 2:
                        r = parts[k]
                        raise ChunkError(
                            f"sweep chunk {k} (rows {r.start}..{r.stop - 1}) failed twice; the "
                            f"worker's exception: {type(e).__name__}: {e}",
                            k,
                            r,
                        ) from e
                    pending[submit(k, f" failed ({type(e).__name__}: {e}) and")] = k
                    continue
                results[k] = accept(k, parts[k], result, template, digest)
                done_runs += len(parts[k])
                if progress is not None:
                    progress(done_runs, runs)
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    return SweepResult.concat([r for r in results if r is not None])
