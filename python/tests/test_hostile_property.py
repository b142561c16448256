"""A property over every Scenario field: set one to three fields to values drawn from the
extremes (0, negatives, subnormals, 1e308, inf, nan, huge integers, wrong types, objects with
odd ``__index__`` / ``__float__``), then validate, simulate (sometimes recording) or analyse.
The outcome must be a project exception naming a field the case set, or a Run whose arrays are
finite and whose verdict agrees with its events (and a recorded run equal to the unrecorded one); never a crash, a hang, a PanicException or a bare
Python error.

Cases run in a child interpreter under a memory cap, many per child with a per-case alarm
(the run is interruptible, so the alarm ends a hang as a reported failure); a case that breaks
the contract, or the case a child died in, is run again alone and reported with its source.
Values travel to the child as Python expressions, so every case can be pasted into a shell.
Set HYPOTHESIS_BATCHES to explore more batches than the CI default.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from typing import Any

import pytest

hypothesis = pytest.importorskip("hypothesis")
import contact_rs as cr  # noqa: E402
from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

CASES_PER_BATCH = 40
BATCHES = int(os.environ.get("HYPOTHESIS_BATCHES", "6"))
CASE_SECONDS = 20  # per-case alarm in the child
MEMORY_CAP = 3 << 30  # address-space limit of the child, bytes

FLOATS = [
    "0.0",
    "-0.0",
    "-1.0",
    "5e-324",
    "1e-320",
    "2.2250738585072014e-308",
    "1e-300",
    "1e-9",
    "1e-3",
    "0.5",
    "2.0",
    "1e6",
    "-1e6",
    "1e300",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "float('inf')",
    "-float('inf')",
    "float('nan')",
    "np.float64('nan')",
    "np.float32(3.5)",
    "Fraction(1, 3)",
    "Decimal('1e400')",
    "10**400",
    "2**64",
    "3",
]
INTS = [
    "0",
    "1",
    "-1",
    "7",
    "20",
    "10000",
    "10001",
    "2**31",
    "2**32 - 1",
    "2**32",
    "2**63",
    "2**64 - 1",
    "2**64",
    "10**400",
    "-(2**70)",
    "np.int64(-1)",
    "np.uint64(2**64 - 1)",
    "np.int32(3)",
    "IndexSeven()",
    "IndexHuge()",
]
WRONG = [
    "None",
    "'x'",
    "'1.0'",
    "True",
    "False",
    "[]",
    "{}",
    "object()",
    "1j",
    "b'1'",
    "IndexSelf()",
    "IndexRaises()",
    "FloatSelf()",
    "FloatRaises()",
    "np.bool_(True)",
    "np.array([1.0, 2.0])",
    "itertools.count()",
    "(1.0,)",
]
NAMES = {
    "environment": ["'sponge'", "'cardboard'", "'steel'", "'custom'"],
    "feedback": ["'integral'", "'velocity'", "'accel_velocity'"],
    "topology": ["'cascade'", "'parallel'"],
    "contact_model": ["'kelvin_voigt'", "'hunt_crossley'"],
}
COEFFICIENTS = [
    "0.0",
    "1.0",
    "-1.0",
    "48.0",
    "1e-300",
    "5e-324",
    "1e300",
    "1e308",
    "float('inf')",
    "float('nan')",
    "2000.0",
    "-2000.0",
    "True",
    "'a'",
    "None",
]

#: Helpers defined in the child before any case runs (odd number-like objects).
PRELUDE = """
import itertools, json, math, os, resource, signal, sys, tempfile, traceback
from decimal import Decimal
from fractions import Fraction
import numpy as np
import contact_rs as cr

class IndexSelf:
    def __index__(self): return self
class IndexRaises:
    def __index__(self): raise RuntimeError("no index")
class IndexSeven:
    def __index__(self): return 7
class IndexHuge:
    def __index__(self): return 10**100
class FloatSelf:
    def __float__(self): return self
class FloatRaises:
    def __float__(self): raise ArithmeticError("no float")
"""

CHILD = (
    PRELUDE
    + """
class CaseTimeout(Exception):
    pass

def on_alarm(signum, frame):
    raise CaseTimeout("case took longer than %d s" % SECONDS)

SECONDS, CAP = int(sys.argv[1]), int(sys.argv[2])
resource.setrlimit(resource.RLIMIT_AS, (CAP, CAP))
signal.signal(signal.SIGALRM, on_alarm)
FIELDS = set(cr.Scenario.fields())
tmp = tempfile.mkdtemp()

def problem(case, run):
    # A Run: finite arrays, one row per tick, and a verdict that agrees with its events.
    for name in cr.Run.channels():
        a = np.asarray(getattr(run, name))
        if a.dtype.kind == "f" and not np.isfinite(a).all():
            return "non-finite values in Run.%s" % name
    verdict = run.metrics.get("verdict")
    if verdict not in cr.VERDICTS:
        return "unknown verdict %r" % verdict
    modes = np.asarray(run.mode)
    if (modes == 3).any() and verdict != "fault":
        return "the controller faulted but the verdict is %r" % verdict
    entered = [e for e in run.events if e["to"] == "transition"]
    if verdict == "no_contact" and entered:
        return "verdict no_contact with a contact event %r" % entered[0]
    if verdict == "settled" and run.metrics.get("settling_time") is None:
        return "verdict settled without a settling time"
    return None

def one(case):
    s = cr.Scenario.paper(case["environment"], case["feedback"])
    step = "set"
    try:
        for field, expr in case["fields"]:
            value = eval(expr)
            setattr(s, field, value)
        step = case["action"]
        if step == "validate":
            s.validate()
            return {"outcome": "valid"}
        if step == "analyse":
            f, mag, phase = cr.frequency_response(s, "velocity_with_acceleration")
            cr.loop_bandwidth_hz(s, "force")
            return {"outcome": "analysed"}
        path = os.path.join(tmp, "run.mcap") if step == "record" else None
        run = cr.simulate(s, record=path)
        bad = problem(case, run)
        if bad is None and path is not None and len(cr.read_run(path)) != len(run):
            bad = "the recording holds %d of %d ticks" % (len(cr.read_run(path)), len(run))
        if bad is None and path is not None:
            plain = cr.simulate(s)
            if (len(plain), plain.metrics["verdict"]) != (len(run), run.metrics["verdict"]):
                bad = "recording changes the run: %d ticks, %s without" % (len(plain), plain.metrics["verdict"])
        return {"outcome": "run", "problem": bad, "verdict": run.metrics.get("verdict")}
    except CaseTimeout as e:
        return {"outcome": "hang", "step": step, "message": str(e)}
    except BaseException as e:
        # The error names a field this case set (the memory bound always names duration).
        field = getattr(e, "field", None)
        named = field in [f for f, _ in case["fields"]] or (field == "duration" and "trace" in str(e))
        ok = isinstance(e, cr.ContactError) and field in FIELDS and named
        if isinstance(e, MemoryError) and str(e).startswith("duration = "):
            ok = True
        return {"outcome": "error", "step": step, "ok": ok, "class": type(e).__name__,
                "field": getattr(e, "field", None), "message": str(e)[:300],
                "traceback": "" if ok else traceback.format_exc()[-1500:]}

for i, case in enumerate(json.loads(sys.stdin.read())):
    print(json.dumps({"start": i}), flush=True)
    signal.alarm(SECONDS)
    try:
        result = one(case)
    finally:
        signal.alarm(0)
    result["case"] = i
    print(json.dumps(result), flush=True)
"""
)


#: Finite but huge settings that give inf/NaN runs, and faulted runs with another verdict, are
#: contact-core's to refuse at construction (and to report as `fault`). Until its `fault`
#: verdict exists, such runs are an expected failure here (crashes, hangs, bare or misnamed
#: errors never are); once it exists, they fail the test.
CORE_PENDING_ACTIVE = "fault" not in cr.VERDICTS
RUN_PROBLEM = "a run that breaks the contract: "


def run_batch(cases: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], int, str]:
    """Results of the cases run in one child, its return code and stderr."""
    p = subprocess.run(
        [sys.executable, "-c", CHILD, str(CASE_SECONDS), str(MEMORY_CAP)],
        input=json.dumps(cases),
        capture_output=True,
        text=True,
        timeout=CASE_SECONDS * len(cases) + 60,
    )
    lines = [json.loads(line) for line in p.stdout.splitlines() if line.startswith("{")]
    return lines, p.returncode, p.stderr


def source(case: dict[str, Any]) -> str:
    """The case as Python a maintainer can paste (after the child's prelude)."""
    sets = "; ".join(f"s.{f} = {e}" for f, e in case["fields"])
    action = {
        "validate": "s.validate()",
        "analyse": "cr.frequency_response(s, 'velocity_with_acceleration')",
        "record": "cr.simulate(s, record='run.mcap')",
        "simulate": "cr.simulate(s)",
    }[case["action"]]
    return f"s = cr.Scenario.paper({case['environment']!r}, {case['feedback']!r}); {sets}; {action}"


def verdict_of(result: dict[str, Any] | None) -> str | None:
    """Why a result breaks the contract, or None."""
    if result is None:
        return "the child died in this case (crash or abort)"
    if result["outcome"] == "hang":
        return f"hang in {result['step']}: {result['message']}"
    if result["outcome"] == "error" and not result["ok"]:
        return f"{result['class']} in {result['step']}: {result['message']}\n{result['traceback']}"
    if result["outcome"] == "run" and result["problem"]:
        return RUN_PROBLEM + str(result["problem"])
    return None


def check(cases: list[dict[str, Any]]) -> None:
    results: dict[int, dict[str, Any] | None] = {}
    first = 0
    while first < len(cases):
        lines, code, stderr = run_batch(cases[first:])
        for r in lines:
            if "outcome" in r:
                results[first + r["case"]] = r
        started = [first + r["start"] for r in lines if "start" in r]
        if code == 0 and len(started) == len(cases) - first:
            break
        # The child died: in the last case it started (or before the first one).
        died = started[-1] if started else first
        assert started, f"the child failed before any case: {stderr[-2000:]}"
        results[died] = None
        first = died + 1
    failures, runs_only = [], True
    for i, case in enumerate(cases):
        why = verdict_of(results.get(i))
        if why is None:
            continue
        # Confirm alone, in a fresh child, so the report is about this case only.
        alone, code_alone, stderr_alone = run_batch([case])
        why_alone = verdict_of(next((r for r in alone if "outcome" in r), None))
        if why_alone is not None:
            failures.append(
                f"{source(case)}\n  -> {why_alone}\n  (exit {code_alone}) {stderr_alone[-800:]}"
            )
            runs_only = runs_only and why_alone.startswith(RUN_PROBLEM)
    if failures and runs_only and CORE_PENDING_ACTIVE:
        pytest.xfail(
            "runs that contact-core should refuse at construction:\n" + "\n\n".join(failures)
        )
    assert not failures, "\n\n".join(failures)


@st.composite
def value_for(draw: st.DrawFn, field: str, annotation: str) -> str:
    if field in NAMES:
        return draw(st.sampled_from(NAMES[field] + ["'glass'", "''", "'STEEL'"] + WRONG[:4]))
    if annotation.startswith("tuple"):
        coefficients = st.lists(st.sampled_from(COEFFICIENTS), min_size=0, max_size=4)
        num, den = draw(coefficients), draw(coefficients)
        shape = draw(st.sampled_from(["tuple", "tuple", "tuple", "wrong"]))
        if shape == "wrong":
            return draw(st.sampled_from(WRONG))
        return f"(({', '.join(num)}{',' if len(num) == 1 else ''}), ({', '.join(den)}{',' if len(den) == 1 else ''}))"
    if annotation == "int":
        return draw(st.sampled_from(INTS * 2 + WRONG))
    if annotation == "bool":
        return draw(
            st.sampled_from(["True", "False", "np.bool_(False)", "1", "0", "None", "'True'"])
        )
    # Mostly numbers: a wrong type is refused at once and tells little about the run.
    return draw(st.sampled_from(FLOATS * 3 + WRONG))


DOCS = {name: annotation for name, _rust, annotation, _doc in cr.Scenario.field_docs()}


@st.composite
def case(draw: st.DrawFn) -> dict[str, Any]:
    fields = draw(st.lists(st.sampled_from(sorted(DOCS)), min_size=1, max_size=3, unique=True))
    return {
        "environment": draw(st.sampled_from(["sponge", "cardboard", "steel"])),
        "feedback": draw(st.sampled_from(["integral", "velocity", "accel_velocity"])),
        "fields": [(f, draw(value_for(f, DOCS[f]))) for f in fields],
        "action": draw(
            st.sampled_from(["simulate", "simulate", "simulate", "record", "validate", "analyse"])
        ),
    }


@settings(
    max_examples=BATCHES,
    deadline=None,
    derandomize=True,
    database=None,
    phases=[Phase.explicit, Phase.generate],
    suppress_health_check=list(HealthCheck),
)
@given(st.lists(case(), min_size=CASES_PER_BATCH, max_size=CASES_PER_BATCH))
def test_hostile_scenarios_fail_cleanly_or_run_clean(cases: list[dict[str, Any]]) -> None:
    check(cases)


#: The findings this property generalises, as regression cases (those contact-core must still
#: refuse are expected failures while CORE_PENDING_ACTIVE holds, as in the property).
FINDINGS = [
    ([("substeps", "IndexSelf()")], "simulate"),
    ([("duration", "1e9")], "simulate"),
    ([("duration", "1e300")], "record"),
    ([("dt", "1e20"), ("duration", "1e21")], "record"),
    (
        [
            ("dt", "1e20"),
            ("duration", "1e21"),
            ("accelerometer_bandwidth_hz", "1e-22"),
            ("k_e", "0.0"),
        ],
        "record",
    ),
    (
        [
            ("dt", "1e20"),
            ("duration", "1e21"),
            ("accelerometer_bandwidth_hz", "1e-22"),
            ("k_e", "0.0"),
            ("b_e", "0.0"),
        ],
        "record",
    ),
    ([("inertia", "5e-324"), ("b_e", "1e308")], "analyse"),
    ([("substeps", "2**31")], "validate"),
    ([("substeps", "True")], "validate"),
    ([("tachometer_gain", "0.0")], "analyse"),
    ([("tachometer_gain", "-1.0")], "analyse"),
    ([("inertia", "1e-300")], "analyse"),
    ([("command_max", "-float('inf')")], "simulate"),
    ([("inertia", "1e-300")], "simulate"),
    ([("link_length", "1e308")], "simulate"),
    ([("k_e", "1e308")], "simulate"),
    ([("g_f", "((1e308, 1e308), (1.0, 1e308))")], "simulate"),
    ([("accelerometer_resolution", "1e-320")], "simulate"),
    ([("f_d", "1e300")], "simulate"),
    ([("f_d", "1e308")], "simulate"),
    ([("gap", "1e308")], "simulate"),
    ([("initial_speed", "1e308")], "simulate"),
    ([("force_noise", "1e308")], "simulate"),
    ([("force_gain", "1e308")], "simulate"),
]


@pytest.mark.parametrize("fields,action", FINDINGS)
def test_hostile_findings(fields: list[tuple[str, str]], action: str) -> None:
    check(
        [{"environment": "steel", "feedback": "accel_velocity", "fields": fields, "action": action}]
    )


def test_the_harness_reports_a_crash() -> None:
    # The contract check itself: a child that dies mid-case is a failure naming that case.
    crash = {
        "environment": "steel",
        "feedback": "integral",
        "fields": [("seed", "os.abort()")],
        "action": "simulate",
    }
    with pytest.raises(AssertionError, match=r"os\.abort\(\).*child died"):
        check(
            [
                {
                    "environment": "steel",
                    "feedback": "integral",
                    "fields": [("seed", "3")],
                    "action": "validate",
                },
                crash,
            ]
        )
    assert textwrap.dedent(source(crash)).startswith(
        "s = cr.Scenario.paper('steel', 'integral'); s.seed = os.abort()"
    )
