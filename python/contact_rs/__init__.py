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
- :func:`sweep` -> :class:`SweepResult`: a cartesian grid run in parallel in Rust.
- :func:`tustin`, :func:`frequency_response`, :func:`loop_bandwidth_hz`: design and analysis.
- :mod:`contact_rs.plot` (needs matplotlib): the paper's figure layouts and Bode plots.
- The :class:`ContactError` hierarchy.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from . import _contact_rs
from ._contact_rs import (
    VERDICTS,
    AboveNyquistError,
    ArrayError,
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
    Run,
    Scenario,
    ShapeError,
    SingularError,
    SweepResult,
    UnknownFieldError,
    UnknownNameError,
    UnorderedError,
    __version__,
    frequency_response,
    loop_bandwidth_hz,
    read_run,
    simulate,
    spectral_radius,
    tustin,
)

__all__ = [
    "VERDICTS",
    "AboveNyquistError",
    "ArrayError",
    "ConfigError",
    "ContactError",
    "DtypeError",
    "FieldTypeError",
    "ImproperError",
    "NegativeError",
    "NonFiniteError",
    "NotPositiveError",
    "OrderTooHighError",
    "OutOfRangeError",
    "RecordingError",
    "Run",
    "Scenario",
    "ShapeError",
    "SingularError",
    "SweepResult",
    "UnknownFieldError",
    "UnknownNameError",
    "UnorderedError",
    "__version__",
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
) -> SweepResult:
    """Run ``scenario`` over the cartesian product of ``grid`` in parallel.

    ``grid`` maps Scenario field names (``"k_e"``, ``"environment"``, ``"feedback"``,
    ``"seed"``, ...) to sequences of values. Rows follow ``itertools.product`` order over the
    grid's keys (last key fastest); the values of one row are applied in the field table's
    order, so ``environment`` is applied before an explicit ``k_e``.

    The runs execute in Rust on ``threads`` threads (all cores when ``None``) with the GIL
    released; the results are identical whatever the number of threads. ``traces=True`` keeps a
    full :class:`Run` per row in ``SweepResult.traces``. ``progress`` is a callable
    ``progress(done, total)`` called from the calling thread about every 0.1 s, or ``True`` for a
    tqdm bar (a plain stderr line if tqdm is not installed). Ctrl-C (``KeyboardInterrupt``)
    stops the sweep: runs not yet started are cancelled and the exception propagates.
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
        return _contact_rs.sweep(scenario, dict(grid), traces=traces, threads=threads, progress=callback)
    finally:
        if bar is not None:
            bar.close()
