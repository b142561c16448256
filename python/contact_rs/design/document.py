"""The design's generated blocks of docs/robust-law.md: the evaluation's sections and the
search's log, written into the document's generated blocks (``contact_rs._docblocks``, the
repository's one block grammar), or checked against them (the test command's check).
"""

from __future__ import annotations

from pathlib import Path

import contact_rs as cr

from .. import _docblocks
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


def write_or_check(doc: Path, sections: dict[str, str], write: bool) -> list[str]:
    """Each named block of `doc` rewritten with its section (`write`: returns the names that
    changed) or checked against it (returns the stale blocks' messages, each naming the command
    that rewrites it); `SystemExit` naming the file and line when a block is missing or broken."""
    try:
        return _docblocks.write_or_check(doc, sections, write)
    except _docblocks.BlockError as e:
        raise SystemExit(str(e)) from None


def project_evaluation() -> Evaluation:
    """The preset judged by the design tool (:func:`contact_rs.design.evaluate`): the paper's
    surfaces, the project's map and the held-out map against the rig's 1 kHz bound, the Monte
    Carlo of the evaluation."""
    return evaluate(
        cr.Scenario.robust("steel"), map=MapSpec(), held_out=MapSpec.held_out(), progress=False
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
        f"{z_lo:.3f}-{z_hi:.3f}), each between four of the project's map and none on it. The "
        f"bound allows a bounce-free contact at {held.allowed} of them; the preset settles without "
        f"a bounce at {held.at_allowed} of those ({100 * (held.share or 0.0):.0f} %), against "
        f"{seen.at_allowed} of {seen.allowed} ({100 * (seen.share or 0.0):.0f} %) on the "
        f"project's map."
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
    if check:
        stale = write_or_check(doc, sections, write=False)
        if stale:
            for message in stale:
                name = message.split("`")[1]
                print(f"--- {message}; regenerated:\n{sections[name]}\n")
            raise SystemExit("\n".join(stale))
        print("docs/robust-law.md: every table is current")
    elif write:
        write_or_check(doc, sections, write=True)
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
        if check:
            stale = write_or_check(doc, {"search": body}, write=False)
            if stale:
                raise SystemExit("\n".join(stale))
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
            write_or_check(doc, {"search": body}, write=True)
