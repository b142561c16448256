"""Progress bars of the bound's long loops: tqdm on stderr when it is installed and stderr is
a terminal, nothing otherwise (the output on stdout never depends on them)."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import Any, TypeVar

T = TypeVar("T")


def enabled(progress: bool | None) -> bool:
    """Whether to draw bars: ``progress`` when given, else whether stderr is a terminal."""
    if progress is None:
        return sys.stderr.isatty()
    return bool(progress)


def bar(
    items: Iterable[T], total: int | None = None, desc: str = "", progress: bool | None = None
) -> Iterator[T]:
    """``items`` under a tqdm bar on stderr (``progress``: see :func:`enabled`); the plain
    iterator when bars are off or tqdm is missing."""
    if not enabled(progress):
        yield from items
        return
    try:
        from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]
    except ImportError:
        yield from items
        return
    b: Any = tqdm(items, total=total, desc=desc, file=sys.stderr, leave=False, unit="point")
    try:
        yield from b
    finally:
        b.close()
