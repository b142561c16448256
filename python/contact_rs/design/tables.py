"""Plain-text formatting of the design's results: Markdown tables, times, and the map as a
grid of one-letter verdicts.
"""

from __future__ import annotations

import math

from .stability_map import MapPoint, MapResult


def fmt_s(x: float) -> str:
    """A time in whole milliseconds (`-` when not finite)."""
    return "-" if not math.isfinite(x) else f"{x * 1000:.0f} ms"


def table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def map_text(m: MapResult, points: list[MapPoint], i: int = 0) -> str:
    """Candidate `i` of `m` over the map: one row per damping ratio, one column per stiffness."""
    ks = sorted({p.k_e for p in points})
    zs = sorted({p.zeta for p in points})
    lines = ["   zeta " + " ".join(f"{k:7.1e}" for k in ks)]
    for z in zs:
        row = []
        for k in ks:
            j = next(n for n, p in enumerate(points) if p.k_e == k and p.zeta == z)
            star = "*" if m.radius[i, j] >= 1.0 else ""
            # A run with bounces is an impact oscillator: its count and even its verdict move
            # with the last bit of b_e, so the map shows only that it bounced.
            cell = "b" if m.bounces[i, j] > 0 else m.verdicts[i, j]
            if cell != "b" and m.truth_bounces is not None and m.truth_bounces[i, j] > 0:
                cell = "t"
            row.append(f"{cell}{star}".rjust(7))
        lines.append(f"  {z:.3f} " + " ".join(row))
    return "\n".join(lines)
