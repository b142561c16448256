"""Python values that a conversion must not take at face value: complex numbers of any kind
(their real part is not the value), sets and mappings where the order of the values matters,
exceptions raised inside ``__float__`` / ``__index__`` / ``__len__`` / ``__iter__`` that must
propagate as themselves (Ctrl-C, ``MemoryError``), NaN fields in equality, and pickled ``Run``
and ``SweepResult`` states that no run can have. Each case runs in a child interpreter of its
own process group under a time limit (see hostile_child.py)."""

from __future__ import annotations

import pathlib

import pytest
from hostile_child import ok_json

PRELUDE = """
    import json, pickle, copyreg, math, itertools
    import concurrent.futures as cf
    import numpy as np, contact_rs as cr
    S = cr.Scenario.paper("steel", "accel_velocity", duration=0.02)

    class Raises:
        '''Raises `exc` from every conversion hook.'''
        def __init__(self, exc):
            self.exc = exc
        def __float__(self):
            raise self.exc
        def __index__(self):
            raise self.exc
        def __len__(self):
            raise self.exc
        def __iter__(self):
            raise self.exc

    class FloatRaises:
        def __init__(self, exc):
            self.exc = exc
        def __float__(self):
            raise self.exc

    def outcome(fn):
        try:
            fn()
        except BaseException as e:
            return {"class": type(e).__name__, "field": getattr(e, "field", None),
                    "message": str(e)[:300], "config": isinstance(e, cr.ConfigError)}
        return {"class": None}
"""


def case(code: str, timeout: float = 60.0) -> dict[str, object]:
    return ok_json(PRELUDE + f"\n    print(json.dumps(outcome(lambda: {code})))\n", timeout=timeout)


COMPLEX = ["np.complex128(2.0)", "np.complex64(2.0)", "np.array(2.0 + 0j)", "np.clongdouble(2)"]


@pytest.mark.parametrize("value", COMPLEX)
@pytest.mark.parametrize(
    "code,field",
    [
        ("S.replace(k_e={v})", "k_e"),
        ("S.replace(prewarp_hz={v})", "prewarp_hz"),
        ("S.replace(g_f=(({v},), (1.0, 0.0)))", "g_f"),
        ("S.replace(g_f=((48.0,), (1.0, {v})))", "g_f"),
        ("cr.sweep(S, {{'k_e': [1e5, {v}]}})", "k_e"),
        ("cr.check_grid(S, {{'dt': [{v}]}})", "dt"),
        ("cr.sweep(S, {{'k_e': [{v}]}}, executor=cf.ThreadPoolExecutor(1))", "k_e"),
        ("cr.tustin([{v}], [1.0, 0.0], 1e-3)", "num"),
        ("cr.tustin([48.0], [1.0, 0.0], {v})", "dt"),
        ("cr.tustin([48.0], [1.0, 0.0], 1e-3, prewarp_hz={v})", "prewarp_hz"),
    ],
)
def test_a_complex_value_is_refused_as_a_python_complex_is(
    code: str, field: str, value: str
) -> None:
    r = case(code.format(v=value))
    assert r["config"] and r["field"] == field, r
    python = case(code.format(v="complex(2.0)"))
    assert python["class"] == r["class"], (python, r)


UNORDERED = ["{48.0}", "frozenset([48.0])", "{48.0: 1}", "{48.0: 1}.keys()"]


@pytest.mark.parametrize("value", UNORDERED)
@pytest.mark.parametrize(
    "code,field",
    [
        ("S.replace(g_f=({v}, (1.0, 0.0)))", "g_f"),
        ("S.replace(g_v=((4100.0,), {v}))", "g_v"),
        ("S.replace(g_f={{(48.0,), (1.0, 0.0)}})", "g_f"),
        ("cr.tustin({v}, [1.0, 0.0], 1e-3)", "num"),
        ("cr.frequency_response(S, 'force', {v})", "f_hz"),
        ("cr.sweep(S, {{'k_e': {v}}})", "k_e"),
        ("cr.check_grid(S, {{'k_e': {v}}})", "k_e"),
        ("cr.sweep(S, {{'k_e': {v}}}, executor=cf.ThreadPoolExecutor(1))", "k_e"),
    ],
)
def test_unordered_values_are_refused_where_order_matters(
    code: str, field: str, value: str
) -> None:
    r = case(code.format(v=value))
    assert r["config"] and r["field"] == field, r
    assert r["class"] == "FieldTypeError", r


EXCEPTIONS = ["KeyboardInterrupt()", "MemoryError()", "SystemExit(3)"]


@pytest.mark.parametrize("exc", EXCEPTIONS)
@pytest.mark.parametrize(
    "code",
    [
        "S.replace(k_e=FloatRaises({e}))",
        "S.replace(prewarp_hz=FloatRaises({e}))",
        "S.replace(seed=Raises({e}))",
        "S.replace(g_f=((FloatRaises({e}),), (1.0, 0.0)))",
        "S.replace(g_f=(Raises({e}), (1.0, 0.0)))",
        "S.replace(g_f=Raises({e}))",
        "cr.sweep(S, {{'k_e': [FloatRaises({e})]}})",
        "cr.sweep(S, {{'seed': [Raises({e})]}})",
        "cr.sweep(S, {{'seed': Raises({e})}})",
        "cr.check_grid(S, {{'k_e': Raises({e})}})",
        "cr.sweep(S, {{'seed': Raises({e})}}, executor=cf.ThreadPoolExecutor(1))",
        "cr.sweep(S, {{'seed': [1]}}, threads=Raises({e}))",
        "cr.tustin(Raises({e}), [1.0, 0.0], 1e-3)",
        "cr.tustin([48.0], [1.0, 0.0], FloatRaises({e}))",
        "cr.frequency_response(S, 'force', Raises({e}))",
    ],
)
def test_ctrl_c_and_memory_errors_in_conversions_propagate_as_themselves(
    code: str, exc: str
) -> None:
    r = case(code.format(e=exc))
    assert r["class"] == exc.split("(")[0], r


@pytest.mark.parametrize(
    "fields",
    [
        "k_e=math.nan",
        "f_d=math.nan, command_max=math.nan",
        "accelerometer_noise=math.nan",
        "prewarp_hz=math.nan",
        "hc_n=math.nan, contact_model='hunt_crossley'",
    ],
)
def test_a_scenario_with_nan_fields_equals_its_copies(fields: str) -> None:
    r = case(
        f"(lambda s: (s == s.copy() and s == pickle.loads(pickle.dumps(s))"
        f" and s == eval(repr(s), {{'Scenario': cr.Scenario}}) and not (s != s.copy())"
        f" and s != S) or 1 / 0)(S.replace({fields}))"
    )
    assert r["class"] is None, r


def test_nan_equality_still_tells_values_apart() -> None:
    r = case(
        "(S.replace(k_e=math.nan) != S.replace(k_e=1e5) and S.replace(k_e=0.0) =="
        " S.replace(k_e=-0.0) and S.replace(f_d=math.nan, k_e=math.nan) !="
        " S.replace(f_d=math.nan)) or 1 / 0"
    )
    assert r["class"] is None, r


RUN_STATE = """
    def run_state(**changes):
        fn, (state,) = cr.simulate(S.replace(duration=1.0)).__reduce__()
        state = dict(state)
        for k, v in changes.items():
            if v is KeyError:
                del state[k]
            else:
                state[k] = v(state[k]) if callable(v) else v
        return fn(state)
"""


@pytest.mark.parametrize(
    "change,field",
    [
        ("t=lambda t: t[::-1].copy()", "t"),
        ("t=lambda t: np.where(np.arange(len(t)) == 3, np.nan, t)", "t"),
        ("mode=lambda m: np.full_like(m, 7)", "mode"),
        ("mode=lambda m: m.astype(np.int64)", "mode"),
        ("force=lambda f: f[:-1].copy()", "force"),
        ("force=lambda f: f.astype(np.float32)", "force"),
        ("force=KeyError", "force"),
        ("extra=1", "'extra'"),
        ("metrics=lambda m: {**m, 'verdict': 'great'}", "metrics"),
        ("metrics=lambda m: {k: v for k, v in m.items() if k != 'rms_error'}", "metrics"),
        ("metrics=lambda m: {**m, 'rms_error': 'small'}", "metrics"),
        ("metrics=[1, 2]", "metrics"),
        ("events=lambda e: [{**e[0], 'to': 'flying'}] + e[1:]", "events"),
        ("events=lambda e: e[::-1] if len(e) > 1 else e + [dict(e[0], tick=0)]", "events"),
        ("events=lambda e: [{**e[0], 'tick': 10**6}]", "events"),
        ("events=lambda e: ['free -> transition']", "events"),
        ("scenario='steel'", "scenario"),
        ("info=None", "info"),
    ],
)
def test_a_run_state_no_run_can_have_is_refused(change: str, field: str) -> None:
    r = ok_json(
        PRELUDE + RUN_STATE + f"\n    print(json.dumps(outcome(lambda: run_state({change}))))\n"
    )
    assert r["config"] and str(r["field"]) == field.strip("'"), r


def test_a_run_and_a_recorded_run_pickle_back() -> None:
    r = case(
        "(lambda a: (len(pickle.loads(pickle.dumps(a))) == len(a) and len(pickle.loads("
        "pickle.dumps(cr.sweep(S, {'seed': [1, 2]}, traces=True)))) == 2) or 1 / 0)"
        "(cr.simulate(S))"
    )
    assert r["class"] is None, r


SWEEP_STATE = """
    def sweep_state(change, traces=False):
        res = cr.sweep(S, {"seed": [1, 2, 3], "k_e": [1e5, 2e5]}, traces=traces)
        fn, args = res.__reduce__()
        scenario, grid, rows, columns, runs = args
        columns = dict(columns)
        scenario, grid, rows, columns, runs = change(scenario, dict(grid), rows, columns, runs)
        return fn(scenario, grid, rows, columns, runs)
"""


@pytest.mark.parametrize(
    "change",
    [
        "lambda s, g, r, c, t: (s, g, r, {k: v for k, v in c.items() if k != 'bounces'}, t)",
        "lambda s, g, r, c, t: (s, g, r, {**c, 'rms_error': c['rms_error'][:-1]}, t)",
        "lambda s, g, r, c, t: (s, g, r, {**c, 'rms_error': c['rms_error'].astype(np.float32)}, t)",
        "lambda s, g, r, c, t: (s, g, r, {**c, 'verdict_code': c['verdict_code'] + 9}, t)",
        "lambda s, g, r, c, t: (s, g, r, {**c, 'seed': c['seed'][::-1].copy()}, t)",
        "lambda s, g, r, c, t: (s.replace(k_e=3e5), {'seed': g['seed']}, r, c, t)",
        "lambda s, g, r, c, t: (s, g, (0, 3), c, t)",
        "lambda s, g, r, c, t: (s, g, r, c, [])",
    ],
)
def test_a_sweep_result_state_that_is_not_its_grids_runs_is_refused(change: str) -> None:
    r = ok_json(
        PRELUDE + SWEEP_STATE + f"\n    print(json.dumps(outcome(lambda: sweep_state({change}))))\n"
    )
    assert r["config"], r


def test_a_traced_sweep_result_state_with_another_scenarios_runs_is_refused() -> None:
    code = (
        "sweep_state(lambda s, g, r, c, t: (s, g, r, c, cr.sweep(s.replace(f_d=4.0),"
        " g, traces=True).traces), traces=True)"
    )
    r = ok_json(PRELUDE + SWEEP_STATE + f"\n    print(json.dumps(outcome(lambda: {code})))\n")
    assert r["config"] and r["field"] == "traces", r


@pytest.mark.parametrize("edit,field", [("cfg['plant']['substeps'] = 20000", "substeps")])
def test_a_recorded_value_a_scenario_refuses_is_refused_at_read(
    edit: str, field: str, tmp_path: pathlib.Path
) -> None:
    # Without the check the file reads, and its Scenario pickles but does not unpickle.
    pytest.importorskip("mcap")
    code = f"""
        import json, pathlib, pickle, sys
        sys.path.insert(0, {str(pathlib.Path(__file__).parent)!r})
        import contact_rs as cr
        from test_recording_consistency import Recording, signed
        path, bad = pathlib.Path({str(tmp_path)!r}) / "run.mcap", pathlib.Path({str(tmp_path)!r}) / "bad.mcap"
        cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=0.05), record=path)
        r = Recording(path)
        for k, (name, entries) in enumerate(r.metadata):
            if name == "contact_rs.config":
                cfg = json.loads(entries["json"])
                {edit}
                r.metadata[k] = (name, signed({{**entries, "json": json.dumps(cfg)}}))
        r.write(bad)
        try:
            pickle.loads(pickle.dumps(cr.read_run(bad).scenario))
            print(json.dumps({{"class": None}}))
        except Exception as e:
            print(json.dumps({{"class": type(e).__name__, "field": getattr(e, "field", None)}}))
    """
    r = ok_json(code)
    # contact-io's reader may refuse it first, naming the recorded path (plant.substeps).
    assert r["class"] == "RecordingError" and str(r["field"]).split(".")[-1] == field, r
