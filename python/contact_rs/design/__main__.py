"""Design of the robust law (docs/robust-law.md): a seeded search over law families inside the
structure of Fig. 2, and the evaluation of the chosen law (the stability map, the constraints,
the Monte Carlo over the rig, the bounds), all through ``contact_rs.sweep``.

    python -m contact_rs.design search            # the seeded search (a few minutes)
    python -m contact_rs.design evaluate --write  # tables of the preset into docs/robust-law.md
    python -m contact_rs.design evaluate --check  # fail if docs/robust-law.md is stale
    python -m contact_rs.design figures           # docs/figures/design_*.png

``search`` prints the best law found; ``Laws::robust()`` (crates/contact-core/src/controller/
robust.rs) holds it, and ``Scenario.robust(environment)`` is that preset in Python. The search
and the evaluation are deterministic: the same seed gives the same candidates and the same
numbers, whatever the thread count. Run from the clone (or give ``--doc`` / ``--out``).
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Sequence
from concurrent.futures import Executor
from pathlib import Path

from ..cli import at_least
from .document import DOC, ROOT, evaluate_document, search_document
from .montecarlo import SEED
from .sweeps import using


def parser() -> argparse.ArgumentParser:
    """The command line of ``python -m contact_rs.design``."""
    ap = argparse.ArgumentParser(
        prog="python -m contact_rs.design",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("search", help="the seeded search")
    s.add_argument("--seed", type=at_least(0), default=SEED)
    s.add_argument("--quick", action="store_true", help="a smaller search (for a smoke test)")
    s.add_argument("--write", action="store_true", help="the summary into docs/robust-law.md")
    s.add_argument(
        "--check", action="store_true", help="fail if docs/robust-law.md's summary is stale"
    )
    e = sub.add_parser("evaluate", help="the preset's tables")
    e.add_argument("--write", action="store_true")
    e.add_argument("--check", action="store_true")
    f = sub.add_parser("figures", help="docs/figures/design_*.png")
    f.add_argument(
        "--out", type=Path, default=ROOT / "docs" / "figures", help="the figures' directory"
    )
    for p in (s, e):
        p.add_argument(
            "--processes", type=at_least(1), help="run the sweeps on a local process pool"
        )
        p.add_argument("--dask", metavar="ADDRESS", help="run the sweeps on a Dask cluster")
        p.add_argument("--doc", type=Path, default=DOC, help="the document (docs/robust-law.md)")
    return ap


def executor_of(args: argparse.Namespace) -> contextlib.AbstractContextManager[Executor | None]:
    """The executor that `--processes` or `--dask` asks for (none: the sweeps run here)."""
    if getattr(args, "dask", None):
        from dask.distributed import Client

        client = Client(args.dask)  # type: ignore[no-untyped-call]
        return contextlib.nullcontext(client.get_executor())  # type: ignore[no-untyped-call]
    if getattr(args, "processes", None):
        from concurrent.futures import ProcessPoolExecutor

        return ProcessPoolExecutor(args.processes)
    return contextlib.nullcontext(None)


def main(argv: Sequence[str] | None = None) -> None:
    """Runs the command line `argv` (default: the process's arguments)."""
    args = parser().parse_args(argv)
    if args.cmd == "figures":
        from .figures import write_figures

        write_figures(args.out)
        return
    with executor_of(args) as executor, using(executor):
        if args.cmd == "search":
            import contact_rs as cr

            from .api import design
            from .candidates import INCUMBENT

            d = design(
                cr.Scenario.robust("steel"),
                budget="quick" if args.quick else "full",
                seed=args.seed,
                incumbent=INCUMBENT,
                evaluate_law=False,
                executor=executor,
                verbose=True,
            )
            assert d.score is not None
            search_document(d.score, d.log, args.doc, write=args.write, check=args.check)
        else:
            evaluate_document(args.doc, write=args.write, check=args.check)


if __name__ == "__main__":
    main()
