"""The paper's figure layouts with matplotlib (an optional extra: ``pip install contact_rs[plot]``).

- :func:`transition` - Figs. 4, 5, 7, 9, 10: desired force, actual force and force error against
  time, one column per run (or overlaid), as in the paper.
- :func:`bode` - Figs. 6 and 8: magnitude and phase of a closed loop from
  :func:`contact_rs.frequency_response`, with the 3-dB bandwidth marked.

Both return the matplotlib ``Figure`` and never call ``show()``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._contact_rs import Run, Scenario, frequency_response, loop_bandwidth_hz

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["bode", "transition"]


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError("contact_rs.plot needs matplotlib: pip install 'contact_rs[plot]'") from e
    return plt


def _label(run: Run, i: int) -> str:
    s = run.scenario
    if s is None:
        return f"run {i}"
    return f"{s.environment}, {s.feedback}"


def transition(
    runs: Run | Sequence[Run],
    *,
    labels: Sequence[str] | None = None,
    overlay: bool = False,
    t_max: float | None = None,
    title: str | None = None,
) -> Figure:
    """The paper's transition figure: for each run, three panels against time (ms) - the desired
    force f_d, the actual (sensed) force f_f, and the force error f_d - f_f.

    ``runs`` is one :class:`Run` or several. With ``overlay=False`` (default) each run gets its
    own column, like the sponge / cardboard / steel columns of Figs. 4, 5 and 7; with
    ``overlay=True`` all runs share one column of three panels. The figure has ``3 * columns``
    axes; each run adds one line per panel.
    """
    plt = _pyplot()
    runs = [runs] if isinstance(runs, Run) else list(runs)
    if not runs:
        raise ValueError("transition() needs at least one run")
    names = list(labels) if labels is not None else [_label(r, i) for i, r in enumerate(runs)]
    if len(names) != len(runs):
        raise ValueError(f"{len(names)} labels for {len(runs)} runs")
    cols = 1 if overlay else len(runs)
    fig, axes = plt.subplots(3, cols, sharex=True, squeeze=False, figsize=(4.0 * cols, 6.5))
    rows = (("f_d", "desired force (N)"), ("f_f", "actual force (N)"), ("e", "force error (N)"))
    for i, (run, name) in enumerate(zip(runs, names)):
        col = 0 if overlay else i
        t_ms = np.asarray(run.t) * 1e3
        keep = slice(None) if t_max is None else t_ms <= t_max * 1e3
        for row, data in enumerate((run.force_desired, run.force, run.error)):
            ax = axes[row][col]
            ax.plot(t_ms[keep], np.asarray(data)[keep], lw=0.9, label=name)
        axes[0][col].set_title(name if not overlay else (title or ""))
    for col in range(cols):
        for row, (_, ylabel) in enumerate(rows):
            ax = axes[row][col]
            ax.grid(True, lw=0.3)
            if col == 0:
                ax.set_ylabel(ylabel)
        axes[2][col].set_xlabel("time (ms)")
    if overlay and len(runs) > 1:
        axes[1][0].legend(fontsize="small")
    if title and not overlay:
        fig.suptitle(title)
    fig.tight_layout()
    figure: Figure = fig
    return figure


def bode(
    scenario: Scenario | Sequence[Scenario],
    loop: str = "velocity",
    *,
    f_hz: Any = None,
    labels: Sequence[str] | None = None,
    mark_bandwidth: bool = True,
) -> Figure:
    """Bode plot (magnitude in dB and phase in degrees against log frequency) of a closed loop
    of one or several scenarios, as in Figs. 6 and 8; ``loop`` is ``"velocity"``,
    ``"acceleration"``, ``"velocity_with_acceleration"`` or ``"force"``. Two axes; one line per
    scenario on each, and a dotted vertical line at each 3-dB bandwidth when it exists.
    """
    plt = _pyplot()
    scenarios = [scenario] if isinstance(scenario, Scenario) else list(scenario)
    names = (
        list(labels)
        if labels is not None
        else [f"{s.environment}, {s.feedback}" for s in scenarios]
    )
    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(6.0, 5.0))
    for s, name in zip(scenarios, names):
        f, mag, phase = frequency_response(s, loop, f_hz)
        (line,) = ax_m.semilogx(f, mag, label=name)
        ax_p.semilogx(f, phase, color=line.get_color())
        bw = loop_bandwidth_hz(s, loop) if mark_bandwidth else None
        if bw is not None:
            ax_m.axvline(bw, ls=":", color=line.get_color(), lw=0.8)
    ax_m.set_ylabel("magnitude (dB)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_xlabel("frequency (Hz)")
    ax_m.set_title(f"{loop} loop")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", lw=0.3)
    if len(scenarios) > 1:
        ax_m.legend(fontsize="small")
    fig.tight_layout()
    figure: Figure = fig
    return figure
