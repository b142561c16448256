"""The design's generated blocks of docs/robust-law.md: the evaluation's sections and the
search's log, written between ``<!-- design:NAME:begin -->`` and ``<!-- design:NAME:end -->``
markers, or checked against the document (the test command's check).
"""

from __future__ import annotations

from pathlib import Path

import contact_rs as cr
from contact_rs import _docblocks

from .api import evaluate
from .constraints import velocity_reference
from .laws import configurations
from .report import (
    section_bounds,
    section_compare,
    section_constraints,
    section_figures,
    section_headline,
    section_limits,
    section_map,
    section_margin,
    section_montecarlo,
    section_neighbours,
    section_preset,
)
from .results import Evaluation, MapSpec
from .search import Scored
from .stability_map import map_points
from .timing import section_timing

#: The clone's root when the package runs from a clone (``python/contact_rs/design``), else the
#: working directory.
ROOT = next(
    (p for p in Path(__file__).resolve().parents if (p / "docs" / "robust-law.md").is_file()),
    Path.cwd(),
)
DOC = ROOT / "docs" / "robust-law.md"


#: The commands that write the design's blocks (their markers name them).
EVALUATE_COMMAND = ".venv/bin/python -m contact_rs.design evaluate --write"
SEARCH_COMMAND = ".venv/bin/python -m contact_rs.design search --write"


def markers(text: str) -> dict[str, str]:
    """The generated blocks of `text` written by the design's commands, by name (each body
    without its final line end)."""
    mine = (EVALUATE_COMMAND, SEARCH_COMMAND)
    return {
        b.name: b.body.removesuffix("\n")
        for b in _docblocks.parse(text, "robust-law.md")
        if b.command in mine
    }


def replace_sections(text: str, sections: dict[str, str]) -> str:
    """`text` with each named block's body replaced (`SystemExit` when its markers are missing)."""
    for name, body in sections.items():
        try:
            text = _docblocks.render(text, name, body, "robust-law.md")
        except _docblocks.BlockError as e:
            raise SystemExit(f"docs/robust-law.md has no markers for {name!r} ({e})") from None
    return text


def project_evaluation() -> Evaluation:
    """The preset judged by the design tool (:func:`contact_rs.design.evaluate`): the paper's
    surfaces, the project's map and the held-out map against the rig's 1 kHz bound, the Monte
    Carlo of the evaluation."""
    return evaluate(
        cr.Scenario.robust("steel"),
        map=MapSpec(),
        held_out=MapSpec.held_out(),
        bound=("sampled", "causal"),
        progress=False,
    )


def section_tool(ev: Evaluation) -> str:
    """The design tool's evaluation of the preset: its tables, and the held-out map's share of
    the points the bound allows."""
    text = ev.to_table()
    seen, held = ev.maps["map"], ev.maps["held-out"]
    if held.allowed is None or seen.allowed is None:
        return text + "\n\nThe bound is not available here (it needs scipy)."
    k_lo, k_hi = held.points[0].k_e, held.points[-1].k_e
    z_lo, z_hi = held.points[0].zeta, held.points[-1].zeta
    text += (
        f"\n\nThe held-out map has {len(held.points)} points ({k_lo:.2e}-{k_hi:.2e} N/m, zeta "
        f"{z_lo:.3f}-{z_hi:.3f}), each amid four points of the project's map and none on it. The "
        f"bound allows a bounce-free contact at {held.allowed} of them; the preset settles without "
        f"a bounce at {held.at_allowed} of those ({100 * (held.share or 0.0):.0f} %), against "
        f"{seen.at_allowed} of {seen.allowed} ({100 * (seen.share or 0.0):.0f} %) on the "
        f"project's map."
    )
    if "causal" in held.other_bounds and "causal" in seen.other_bounds:
        hc, sc = held.other_bounds["causal"][0], seen.other_bounds["causal"][0]
        text += (
            f" Against the causal bound (the approach's command held until the first sample in "
            f"contact) it settles without a bounce at {int((held.settled & hc).sum())} of "
            f"{int(hc.sum())} held-out points ({100 * (held.settled & hc).sum() / max(1, hc.sum()):.0f} %) "
            f"and at {int((seen.settled & sc).sum())} of {int(sc.sum())} on the project's map."
        )
    return text


def evaluation_sections() -> dict[str, str]:
    """Every generated block of the evaluation, by marker name (under a minute of runs)."""
    confs = configurations()
    points = map_points(confs["robust"])
    ref = velocity_reference()
    sections: dict[str, str] = {"preset": section_preset()}
    sections["map"], maps = section_map(confs, points)
    sections["constraints"], figs = section_constraints(confs, ref)
    sections["compare"] = section_compare(maps, points)
    sections["figures"] = section_figures(confs)
    sections["montecarlo"], mc, runs = section_montecarlo(ref)
    sections["timing"] = section_timing(ref, runs, points)
    sections["headline"] = section_headline(maps, figs, ref, len(points), mc)
    sections["margin"] = section_margin(ref)
    sections["bounds"] = section_bounds(points)
    sections["neighbours"] = section_neighbours(ref, points)
    sections["limits"] = section_limits(points)
    sections["tool"] = section_tool(project_evaluation())
    return sections


def evaluate_document(doc: Path = DOC, write: bool = False, check: bool = False) -> None:
    """The evaluation's blocks: printed, written into `doc` (`write`), or checked against it
    (`check`: `SystemExit` naming the stale blocks)."""
    sections = evaluation_sections()
    text = doc.read_text()
    if check:
        have = markers(text)
        stale = [k for k, v in sections.items() if have.get(k) != v]
        if stale:
            for k in stale:
                print(f"--- docs/robust-law.md [{k}] is stale; regenerated:\n{sections[k]}\n")
            raise SystemExit(
                f"docs/robust-law.md is stale ({', '.join(stale)}): run python -m contact_rs.design evaluate --write"
            )
        print("docs/robust-law.md: every table is current")
    elif write:
        doc.write_text(replace_sections(text, sections))
        print("docs/robust-law.md: tables written")
    else:
        for k, v in sections.items():
            print(f"[{k}]\n{v}\n")


def search_document(
    best: Scored, log: list[str], doc: Path = DOC, write: bool = False, check: bool = False
) -> None:
    """The search's log into `doc` (`write`), or checked against it and the preset against the
    law found (`check`)."""
    c = best.cand
    body = "```\n" + "\n".join(log) + "\n```"
    if write or check:
        text = doc.read_text()
        if check:
            if markers(text).get("search") != body:
                raise SystemExit("docs/robust-law.md: the search section is stale (search --write)")
            print("docs/robust-law.md: the search section is current")
            preset = cr.Scenario.robust("steel")
            found = tuple(c.controller().values())
            have = tuple(getattr(preset, k) for k in c.controller())
            if found != have:
                raise SystemExit(
                    f"Laws::robust() is not the law the search finds: {have} != {found}"
                )
            print("Laws::robust() is the law the search finds")
        else:
            doc.write_text(replace_sections(text, {"search": body}))
