"""The paper's figure layouts (Agg backend)."""

from __future__ import annotations

import pathlib

import contact_rs as cr
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from contact_rs import plot  # noqa: E402


@pytest.fixture(autouse=True)
def _close() -> None:
    plt.close("all")


def test_transition_one_run_three_panels() -> None:
    run = cr.simulate(cr.Scenario.paper("steel", "accel_velocity", duration=0.3))
    fig = plot.transition(run)
    axes = fig.get_axes()
    assert len(axes) == 3
    assert [a.get_ylabel() for a in axes] == [
        "desired force (N)",
        "actual force (N)",
        "force error (N)",
    ]
    assert axes[-1].get_xlabel() == "time (ms)"
    for ax, data in zip(axes, (run.force_desired, run.force, run.error)):
        (line,) = ax.get_lines()
        assert list(line.get_ydata()) == list(data)
        assert line.get_xdata()[-1] == pytest.approx(run.t[-1] * 1e3)
    assert axes[0].get_title() == "steel, accel_velocity"


def test_transition_columns_and_overlay(tmp_path: pathlib.Path) -> None:
    runs = [
        cr.simulate(cr.Scenario.paper(e, "velocity", duration=0.2))
        for e in ("sponge", "cardboard", "steel")
    ]
    fig = plot.transition(runs)
    assert len(fig.get_axes()) == 9
    assert [fig.get_axes()[i].get_title() for i in range(3)] == [
        f"{e}, velocity" for e in ("sponge", "cardboard", "steel")
    ]
    over = plot.transition(runs, overlay=True, labels=["a", "b", "c"], t_max=0.1)
    axes = over.get_axes()
    assert len(axes) == 3 and all(len(a.get_lines()) == 3 for a in axes)
    assert max(axes[0].get_lines()[0].get_xdata()) <= 100.0
    out = tmp_path / "fig.png"
    over.savefig(out)
    assert out.stat().st_size > 1000
    with pytest.raises(ValueError):
        plot.transition(runs, labels=["only one"])


def test_bode_layout_and_bandwidth_marker() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    fig = plot.bode(s, "velocity")
    mag, phase = fig.get_axes()
    assert (
        mag.get_xscale() == "log"
        and mag.get_ylabel() == "magnitude (dB)"
        and phase.get_ylabel() == "phase (deg)"
    )
    curve, marker = mag.get_lines()
    f, m, _ = cr.frequency_response(s, "velocity")
    assert list(curve.get_ydata()) == list(m)
    assert marker.get_xdata()[0] == pytest.approx(cr.loop_bandwidth_hz(s, "velocity"))
    assert len(phase.get_lines()) == 1
    two = plot.bode([s, s.replace(g_v=([2050.0], [1.0, 75.0]))], "velocity", mark_bandwidth=False)
    assert len(two.get_axes()[0].get_lines()) == 2
