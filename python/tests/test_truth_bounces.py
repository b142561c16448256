"""The two contact counts: `bounces` (what the 1 kHz samples see) and `truth_bounces` (the
plant's own crossings out of the surface, located between samples), on `Run`, in a sweep's
columns, through a recording and through pickle."""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import contact_rs as cr
import numpy as np
import pytest


def stiff(**fields: object) -> cr.Scenario:
    """1e7 N/m, damping ratio 0.01, under the integral law: the contact chatters faster than
    the samples (a half period of 0.14 ms under the 21 g tip), 320 sub-steps as the map."""
    s = cr.Scenario.paper("steel", "integral", **fields)
    m = s.inertia / s.link_length**2
    return s.replace(k_e=1e7, b_e=2 * 0.01 * math.sqrt(1e7 * m), substeps=320)


def test_a_run_carries_both_counts() -> None:
    run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity"))
    m = run.metrics
    assert isinstance(m["truth_bounces"], int) and isinstance(m["truth_time_out_of_contact"], float)
    assert (run.bounces, run.truth_bounces) == (m["bounces"], m["truth_bounces"]) == (1, 1)
    assert m["truth_time_out_of_contact"] == pytest.approx(m["time_out_of_contact"], abs=1e-3)
    calm = cr.simulate(cr.Scenario.robust("steel"))
    off = calm.metrics["truth_time_out_of_contact"]
    assert (calm.bounces, calm.truth_bounces, off) == (0, 0, 0.0)


def test_the_truth_counts_bounces_that_fall_between_samples() -> None:
    run = cr.simulate(stiff())
    assert run.truth_bounces > run.bounces > 0
    assert 0.0 < run.metrics["truth_time_out_of_contact"] < 1.0


def test_a_run_that_never_touches_has_zero_of_both() -> None:
    # 5 mm at 0.195 m/s: the surface is 25.6 ms away.
    run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=0.02))
    assert run.metrics["first_contact"] is None
    assert (run.bounces, run.truth_bounces, run.metrics["truth_time_out_of_contact"]) == (0, 0, 0.0)


def test_sweep_columns_hold_both_counts_as_the_runs_do() -> None:
    base = stiff(duration=0.3)
    grid = {"k_e": [1e5, 1.8e6, 1e7], "b_e": [base.b_e, 4 * base.b_e]}
    res = cr.sweep(base, grid, traces=True)
    c = res.columns
    assert c["truth_bounces"].dtype == np.uint64 and c["bounces"].dtype == np.uint64
    assert c["truth_time_out_of_contact"].dtype == np.float64
    assert np.all(c["truth_bounces"] >= c["bounces"])
    assert np.any(c["truth_bounces"] > c["bounces"])
    assert res.traces is not None
    for i, run in enumerate(res.traces):
        assert run.truth_bounces == c["truth_bounces"][i]
        assert run.metrics["truth_time_out_of_contact"] == c["truth_time_out_of_contact"][i]
    untraced = cr.sweep(base, grid)
    for name in ("truth_bounces", "truth_time_out_of_contact"):
        assert untraced.columns[name].tobytes() == c[name].tobytes(), name


def test_a_recorded_run_reports_the_truth_and_reads_back_without_it(tmp_path: Path) -> None:
    s = stiff(duration=0.2)
    plain = cr.simulate(s)
    recorded = cr.simulate(s, record=tmp_path / "stiff.mcap")
    assert recorded.metrics == plain.metrics
    back = cr.read_run(tmp_path / "stiff.mcap")
    assert back.bounces == plain.bounces
    assert back.truth_bounces is None and back.metrics["truth_time_out_of_contact"] is None


def test_a_run_pickled_before_the_truth_counts_unpickles_with_them_as_none() -> None:
    run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=0.1))
    ctor, (state,) = run.__reduce__()
    old = dict(state)
    added = ("truth_bounces", "truth_time_out_of_contact")
    old["metrics"] = {k: v for k, v in run.metrics.items() if k not in added}
    back = ctor(old)
    assert list(back.metrics) == list(run.metrics)
    assert back.truth_bounces is None and back.bounces == run.bounces
    assert pickle.loads(pickle.dumps(run)).metrics == run.metrics
    # Any other set of keys is still refused.
    old["metrics"] = dict(list(old["metrics"].items())[1:])
    with pytest.raises(cr.ConfigError, match="metrics"):
        ctor(old)
