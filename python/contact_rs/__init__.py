"""Contact-transition force control after Xu, Han and Tso (2000), simulated in Rust.

>>> import contact_rs as cr
>>> run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity"))
>>> run.metrics["verdict"]
'settled'

The public names:

- :class:`Scenario` - a plain, picklable, editable configuration with flat fields
  (``Scenario.fields()``; see ``docs/python.md`` for the mapping to the Rust ``SimConfig``).
- :func:`simulate` -> :class:`Run` (numpy arrays, ``metrics`` dict, ``events``), optionally
  recorded to MCAP; :func:`read_run` reads a recording back.
- :func:`sweep` -> :class:`SweepResult`: a cartesian grid run in parallel in Rust, on this
  machine or in chunks on any ``concurrent.futures.Executor`` (a process pool, a Dask cluster);
  :func:`check_grid` counts and validates a grid's runs without running them.
- :class:`Controller` (one tick per call), :class:`Controllers` (n at once on numpy arrays),
  :class:`Plant` and :class:`Sensors`: the loop of :func:`simulate` one tick at a time, to put
  the controller around another plant or to measure other mechanics with the same sensors.
- :func:`external_run`: the :class:`Run` of a loop stepped outside Rust (another plant, such as
  :mod:`contact_rs.mujoco` (needs the ``mujoco`` extra), with :class:`Sensors` and
  :class:`Controller`).
- :func:`tustin`, :func:`frequency_response`, :func:`loop_bandwidth_hz`: design and analysis.
- :mod:`contact_rs.plot` (needs matplotlib): the paper's figure layouts and Bode plots.
- :mod:`contact_rs.design`: the design tool (a law for your rig, its map, its Monte Carlo).
- :mod:`contact_rs.exceptions`: the :class:`ContactError` hierarchy (also top-level names).
- :mod:`contact_rs.cli`: the argparse argument types of the example programs.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor as _Executor
from typing import Any

from . import _contact_rs
from . import exceptions as exceptions
from ._contact_rs import (
    MODES,
    VERDICTS,
    Controller,
    Controllers,
    Measurement,
    Output,
    Plant,
    Run,
    Scenario,
    Sensors,
    SweepResult,
    Truth,
    __version__,
    check_grid,
    external_run,
    frequency_response,
    loop_bandwidth_hz,
    read_run,
    simulate,
    spectral_radius,
    tustin,
)
from ._executor import grid_dict as _grid_dict
from ._executor import sweep_on as _sweep_on
from .exceptions import (
    AboveNyquistError,
    ArrayError,
    ChunkError,
    ConfigError,
    ContactError,
    DtypeError,
    FieldTypeError,
    ImproperError,
    NegativeError,
    NonFiniteError,
    NotPositiveError,
    OrderTooHighError,
    OutOfRangeError,
    RecordingError,
    ShapeError,
    SingularError,
    UnknownFieldError,
    UnknownNameError,
    UnorderedError,
)

__all__ = [
    "MODES",
    "VERDICTS",
    "AboveNyquistError",
    "ArrayError",
    "ChunkError",
    "ConfigError",
    "ContactError",
    "Controller",
    "Controllers",
    "DtypeError",
    "FieldTypeError",
    "ImproperError",
    "Measurement",
    "NegativeError",
    "NonFiniteError",
    "NotPositiveError",
    "OrderTooHighError",
    "OutOfRangeError",
    "Output",
    "Plant",
    "RecordingError",
    "Run",
    "Scenario",
    "Sensors",
    "ShapeError",
    "SingularError",
    "SweepResult",
    "Truth",
    "UnknownFieldError",
    "UnknownNameError",
    "UnorderedError",
    "__version__",
    "check_grid",
    "external_run",
    "frequency_response",
    "loop_bandwidth_hz",
    "read_run",
    "simulate",
    "spectral_radius",
    "sweep",
    "tustin",
]

Progress = Callable[[int, int], object]


def _text_bar() -> Progress:
    """A minimal stderr progress line, used when tqdm is not installed."""

    def report(done: int, total: int) -> None:
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\rsweep: {done}/{total} runs{end}")
        sys.stderr.flush()

    return report


def sweep(
    scenario: Scenario,
    grid: Mapping[str, Sequence[Any]],
    *,
    traces: bool = False,
    threads: int | None = None,
    progress: bool | Progress | None = None,
    executor: _Executor | None = None,
    chunk_size: int | None = None,
    rows: range | tuple[int, int] | None = None,
) -> SweepResult:
    """Run ``scenario`` over the cartesian product of ``grid`` in parallel.

    ``grid`` maps Scenario field names (``"k_e"``, ``"environment"``, ``"feedback"``,
    ``"seed"``, ...) to sized sequences of values (lists, tuples, ranges, numpy arrays; an
    iterator without a length, such as ``itertools.count()``, is refused). Rows follow
    ``itertools.product`` order over the grid's keys (last key fastest); the values of one row
    are applied in the field table's order, so ``environment`` is applied before an explicit
    ``k_e``. A sweep has at most 10,000,000 runs (about 6 GB at the peak of one call); rows are built and validated on worker
    threads (GIL released), and an invalid row raises the error ``simulate`` would, naming the
    row and its values, before anything runs.

    The runs execute in Rust on ``threads`` threads (all cores when ``None``, at most 1024) with
    the GIL released; the results are identical whatever the number of threads.
    ``traces=True`` keeps a full :class:`Run` per row in ``SweepResult.traces``. ``progress``
    is a callable ``progress(done, total)`` called from the calling thread about every 0.1 s
    (after each chunk with an executor), or ``True`` for a tqdm bar (a plain stderr line if
    tqdm is not installed). Ctrl-C (``KeyboardInterrupt``) stops the sweep: runs in progress
    stop within a few hundred control periods, runs not started are cancelled, and the
    exception propagates.

    ``executor``: any ``concurrent.futures.Executor`` (``ProcessPoolExecutor``, Dask's
    ``Client.get_executor()``, ...). The grid is cut into chunks of ``chunk_size`` consecutive
    rows (default: about 64 chunks of 16 to 10,000 runs), each chunk runs the Rust sweep on a
    worker (``threads`` threads per chunk, default 1), and the result is identical to the
    local sweep's, column for column. A chunk that fails is submitted once more; a second
    failure raises :class:`ChunkError`, as do a result that is not its chunk's rows (checked
    before it is joined) and a chunk the executor cancels. Ctrl-C cancels the chunks not
    finished. Sweeps work in a forked child (a child builds a thread pool of its own), so a
    ``ProcessPoolExecutor`` works with any start method (``fork`` included, after sweeps in the
    parent).

    ``rows=range(start, stop)`` runs only those consecutive rows of the grid (the unit of work
    of a chunk; ``SweepResult.concat`` joins such parts).
    """
    callback: Progress | None
    bar: Any = None
    if progress is True:
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped, unused-ignore]
        except ImportError:
            callback = _text_bar()
        else:
            bar = tqdm(total=0, unit="run", desc="sweep")

            def callback(done: int, total: int) -> None:
                bar.total = total
                bar.update(done - bar.n)

    elif progress is False or progress is None:
        callback = None
    elif callable(progress):
        callback = progress
    else:
        raise FieldTypeError(f"progress must be a callable, True, False or None, got {progress!r}")
    try:
        if executor is not None:
            if not isinstance(executor, _Executor):
                err = FieldTypeError(
                    f"executor must be a concurrent.futures.Executor or None, got {type(executor).__name__}"
                )
                err.field, err.value = "executor", executor
                raise err
            if rows is not None:
                err = FieldTypeError(
                    "rows and executor do not combine: the executor's chunks choose the rows"
                )
                err.field, err.value = "rows", rows
                raise err
            return _sweep_on(
                executor,
                scenario,
                grid,
                chunk_size=chunk_size,
                traces=traces,
                threads=threads,
                progress=callback,
            )
        if chunk_size is not None:
            err = FieldTypeError("chunk_size needs an executor (the local sweep is not chunked)")
            err.field, err.value = "chunk_size", chunk_size
            raise err
        return _contact_rs.sweep(
            scenario, _grid_dict(grid), traces=traces, threads=threads, progress=callback, rows=rows
        )
    finally:
        if bar is not None:
            bar.close()
