"""Argument types for command lines built with :mod:`argparse`, as the package's example
programs, benches and scripts use them.

Each is a ``type=`` for :meth:`argparse.ArgumentParser.add_argument`: it turns the text of one
argument into a value or raises :class:`argparse.ArgumentTypeError`, which argparse reports
naming the flag (``argument --n: 1 is less than 2``) before it exits with status 2.

>>> import argparse
>>> from contact_rs.cli import at_least, list_of, positive_seconds
>>> ap = argparse.ArgumentParser()
>>> _ = ap.add_argument("--n", type=at_least(2), default=9)
>>> _ = ap.add_argument("--duration", type=positive_seconds, default=1.0)
>>> _ = ap.add_argument("--workers", type=list_of(at_least(1)), default="1,2")
>>> args = ap.parse_args(["--n", "4", "--duration", "0.5", "--workers", "1,4"])
>>> (args.n, args.duration, args.workers)
(4, 0.5, [1, 4])
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

__all__ = ["at_least", "list_of", "positive_seconds"]

T = TypeVar("T")


def at_least(low: int) -> Callable[[str], int]:
    """An argument type: an integer of at least ``low``.

    >>> at_least(1)("3")
    3
    >>> at_least(2)("1")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: 1 is less than 2
    """

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if n < low:
            raise argparse.ArgumentTypeError(f"{text} is less than {low}")
        return n

    return parse


def positive_seconds(text: str) -> float:
    """An argument type: a positive, finite number of seconds.

    >>> positive_seconds("0.5")
    0.5
    >>> positive_seconds("nan")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: nan is not a positive, finite number of seconds
    """
    try:
        s = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(s) and s > 0):
        raise argparse.ArgumentTypeError(f"{text} is not a positive, finite number of seconds")
    return s


def list_of(item: Callable[[str], T]) -> Callable[[str], list[T]]:
    """An argument type: a non-empty comma-separated list, each value read by ``item`` (another
    argument type, such as :func:`at_least`).

    >>> list_of(at_least(1))("1,2,8")
    [1, 2, 8]
    >>> list_of(at_least(1))("0,2")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: '0,2': 0 is less than 1
    """

    def parse(text: str) -> list[T]:
        values = text.split(",")
        if not text or any(not v.strip() for v in values):
            raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list")
        out = []
        for v in values:
            try:
                out.append(item(v.strip()))
            except argparse.ArgumentTypeError as e:
                raise argparse.ArgumentTypeError(f"{text!r}: {e}") from None
        return out

    return parse
