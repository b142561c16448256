"""Containers that lie about their length: a grid axis, a grid, a transfer function, a frequency
grid or a list of results whose ``__len__`` says one thing while iterating gives more (or
forever) or fewer. At most the stated length plus one item is read, and the mismatch is refused
with a ``FieldTypeError`` naming the axis or argument: never an abort on a huge allocation, a
hang, or a silent truncation. Each case runs in a child interpreter of its own process group
under a time limit and a 3 GiB address-space cap (see hostile_child.py)."""

from __future__ import annotations

import pytest
from hostile_child import ok_json

PRELUDE = """
    import itertools, json, resource, sys, traceback
    import concurrent.futures as cf
    import numpy as np, contact_rs as cr
    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
    S = cr.Scenario.paper("steel", "accel_velocity", duration=0.02)

    class Liar:
        '''Says it holds `n` items; iterating (or indexing) gives `values` then repeats the
        last one forever, or stops after `stop` items.'''
        def __init__(self, n, values, stop=None):
            self.n, self.values, self.stop = n, list(values), stop
        def __len__(self):
            return self.n
        def _items(self):
            it = itertools.chain(self.values, itertools.repeat(self.values[-1]))
            return it if self.stop is None else itertools.islice(it, self.stop)
        def __iter__(self):
            return self._items()
        def __getitem__(self, i):
            if self.stop is not None and i >= self.stop:
                raise IndexError(i)
            return self.values[min(i, len(self.values) - 1)]

    class LyingList(list):
        '''A list whose length and iteration disagree with its contents.'''
        def __len__(self):
            return 1
        def __iter__(self):
            return itertools.cycle(list.__iter__(self))

    class LyingMapping(dict):
        def __len__(self):
            return 1
        def keys(self):
            return Liar(1, ["seed", "k_e"])

    def outcome(fn):
        try:
            fn()
        except BaseException as e:
            return {"class": type(e).__name__, "field": getattr(e, "field", None),
                    "message": str(e), "config": isinstance(e, cr.ConfigError)}
        return {"class": None}
"""

AXES = {
    "seed": "[1, 2]",
    "k_e": "[1e5, 2e5]",
    "g_f": "[((48.0,), (1.0, 0.0)), ((24.0,), (1.0, 0.0))]",
    "environment": "['steel', 'sponge']",
    "unilateral": "[True, False]",
    "prewarp_hz": "[None, 100.0]",
}

ENTRY = {
    "sweep": "cr.sweep(S, {{{axis!r}: {value}}})",
    "check_grid": "cr.check_grid(S, {{{axis!r}: {value}}})",
    "rust_sweep": "cr._contact_rs.sweep(S, {{{axis!r}: {value}}})",
    "executor": (
        "cr.sweep(S, {{{axis!r}: {value}}}, executor=cf.ThreadPoolExecutor(1), chunk_size=1)"
    ),
    "second_axis": "cr.sweep(S, {{'duration': [0.02], {axis!r}: {value}}})",
}

LIARS = {
    "endless_len_1": "Liar(1, {values})",
    "endless_len_2": "Liar(2, {values})",
    "short_len_3": "Liar(3, {values}, stop=2)",
    "lying_list": "LyingList({values})",
}


def case(code: str, timeout: float = 60.0) -> dict[str, object]:
    return ok_json(PRELUDE + f"\n    print(json.dumps(outcome(lambda: {code})))\n", timeout=timeout)


@pytest.mark.parametrize("liar", sorted(LIARS))
@pytest.mark.parametrize("entry", sorted(ENTRY))
@pytest.mark.parametrize("axis", sorted(AXES))
def test_an_axis_that_lies_about_its_length_is_refused_naming_it(
    axis: str, entry: str, liar: str
) -> None:
    value = LIARS[liar].format(values=AXES[axis])
    r = case(ENTRY[entry].format(axis=axis, value=value))
    assert r["class"] == "FieldTypeError" and r["field"] == axis, r
    assert "length" in str(r["message"]), r


@pytest.mark.parametrize(
    "code,field",
    [
        # A length that claims more runs than a sweep may hold, beside an empty axis.
        ("cr.sweep(S, {'seed': [], 'k_e': Liar(2**62, [1e5])})", "k_e"),
        ("cr.check_grid(S, {'seed': [], 'k_e': Liar(2**62, [1e5])})", "k_e"),
        ("cr.sweep(S, {'seed': [], 'k_e': Liar(10**7, [1e5])})", "k_e"),
        # A negative or non-integer length.
        ("cr.sweep(S, {'seed': Liar(-1, [1])})", "seed"),
        ("cr.sweep(S, {'seed': Liar(-1, [1])}, executor=cf.ThreadPoolExecutor(1))", "seed"),
        # A grid mapping whose keys lie.
        ("cr.sweep(S, LyingMapping(seed=[1], k_e=[1e5]))", "grid"),
        (
            "cr.sweep(S, LyingMapping(seed=[1], k_e=[1e5]), executor=cf.ThreadPoolExecutor(1))",
            "grid",
        ),
    ],
)
def test_lengths_that_cannot_be_held_are_refused(code: str, field: str) -> None:
    r = case(code)
    assert r["config"] and r["field"] == field, r


@pytest.mark.parametrize(
    "code,field",
    [
        ("S.replace(g_f=(Liar(1, [48.0]), (1.0, 0.0)))", "g_f"),
        ("S.replace(g_f=((48.0,), Liar(2, [1.0, 0.0])))", "g_f"),
        ("S.replace(g_f=Liar(2, [(48.0,), (1.0, 0.0)]))", "g_f"),
        ("cr.tustin(Liar(1, [48.0]), [1.0, 0.0], 1e-3)", "num"),
        ("cr.tustin([48.0], Liar(2, [1.0, 0.0]), 1e-3)", "den"),
        ("cr.tustin([48.0], LyingList([1.0, 0.0]), 1e-3)", "den"),
        ("cr.frequency_response(S, 'force', Liar(3, [1.0, 2.0]))", "f_hz"),
        ("cr.frequency_response(S, 'force', Liar(3, [1.0, 2.0], stop=2))", "f_hz"),
    ],
)
def test_transfer_functions_and_frequency_grids_that_lie_are_refused(code: str, field: str) -> None:
    r = case(code)
    assert r["config"] and r["field"] == field, r


def test_a_list_of_results_that_lies_is_refused() -> None:
    r = case("cr.SweepResult.concat(Liar(1, [cr.sweep(S, {'seed': [1]})]))")
    assert r["class"] is not None and r["class"] != "MemoryError", r
    assert "length" in str(r["message"]), r
