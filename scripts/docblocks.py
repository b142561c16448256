#!/usr/bin/env python3
"""The generated blocks of the repository's documents: write one, check one, check them all.

    python3 scripts/docblocks.py write FILE NAME < text   # block NAME of FILE becomes the text
    python3 scripts/docblocks.py check FILE NAME < text   # exit 1, naming the command, if stale
    python3 scripts/docblocks.py show FILE NAME           # the committed text of the block
    python3 scripts/docblocks.py list                     # every block, its file, line, command
    python3 scripts/docblocks.py check-all                # every block of the repository

A block is the lines between ``<!-- generated NAME by `COMMAND`: begin -->`` and
``<!-- generated NAME: end -->`` (``#`` comments in a Python stub); COMMAND rewrites it.
``check-all`` checks every file's markers, refuses a block whose command is not in
:data:`GENERATORS`, runs each deterministic generator's check command once and reports each
stale block with the command that rewrites it; a measured block (timings of the machine it ran
on) is checked for its form only: it names its script and records the load.

Standard library only (it runs without the compiled extension). The grammar and the writer are
``python/contact_rs/_docblocks.py``, loaded here by its path and re-exported, so a script can
``import docblocks`` from this directory; ``contact_rs._docblocks`` is the same code for the
package's own document writers.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load():
    """The grammar module, from its file (importing the package would need the extension)."""
    name = "contact_rs._docblocks"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(
        name, ROOT / "python" / "contact_rs" / "_docblocks.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


_lib = _load()
Block = _lib.Block
BlockError = _lib.BlockError
Generator = _lib.Generator
body = _lib.body
check = _lib.check
parse = _lib.parse
replace = _lib.replace
scan = _lib.scan
write_or_check = _lib.write_or_check

# The deterministic Rust generators' blocks are checked by the tests that compute them.
_DOCS_CURRENT = "cargo test --release --test docs_current"

#: Every command that writes generated blocks, and its check command (None: measured).
GENERATORS: tuple[Generator, ...] = (
    Generator(
        "cargo run --release --example reproduce -- --write-docs docs/reproduction.md",
        _DOCS_CURRENT,
    ),
    Generator(
        "cargo run --release --example stability_map -- --write-docs docs/reproduction.md",
        _DOCS_CURRENT,
    ),
    Generator(
        "cargo run --release --example calibrate -- --write-docs docs/calibration.md",
        _DOCS_CURRENT,
    ),
    Generator("CONTACT_WRITE_DOCS=1 cargo test --release --test docs_current", _DOCS_CURRENT),
    Generator(
        "CONTACT_WRITE_DOCS=1 cargo test --release --test crate_parts",
        "cargo test --release --test crate_parts",
    ),
    Generator(
        "CONTACT_WRITE_DOCS=1 cargo test --release -p contact-io --test transport_delay",
        "cargo test --release -p contact-io --test transport_delay",
    ),
    Generator(
        ".venv/bin/python scripts/mujoco_check.py --write",
        ".venv/bin/python scripts/mujoco_check.py --check",
    ),
    Generator(
        ".venv/bin/python -m contact_rs.design evaluate --write",
        ".venv/bin/python -m contact_rs.design evaluate --check",
    ),
    # The seeded search (minutes); its check also asks that the preset is the law it finds.
    Generator(
        ".venv/bin/python -m contact_rs.design search --write",
        ".venv/bin/python -m contact_rs.design search --check",
    ),
    Generator(
        ".venv/bin/python -m contact_rs.bound --write",
        ".venv/bin/python -m contact_rs.bound --check",
    ),
    # QEMU's instruction counts are deterministic; the script fails while the figures are stale.
    Generator("EMBEDDED_UPDATE_DOCS=1 bash scripts/embedded.sh", "bash scripts/embedded.sh"),
    # Measured on the machine that ran them: their blocks record the command and the load.
    Generator("bash scripts/realtime_load.sh", None),
    Generator("bash scripts/trace_control_cpu.sh", None),
    Generator("bash scripts/recorder_bench.sh", None),
    Generator(".venv/bin/python scripts/soak.py", None),
    Generator(".venv/bin/python benches/python/sweep_dask.py --write docs/benchmarks.md", None),
    Generator(
        ".venv/bin/python benches/python/controller_step.py --write docs/benchmarks.md", None
    ),
    Generator(".venv/bin/python benches/python/check_grid.py --write docs/benchmarks.md", None),
)


def check_all(root: Path = ROOT, skip: tuple[str, ...] = (), run: bool = True) -> bool:
    """Checks every generated block under ``root`` against :data:`GENERATORS` (see
    ``contact_rs._docblocks.check_all``), prints the report and returns whether all is current."""
    lines: list[str] = []
    ok = _lib.check_all(root, GENERATORS, skip=skip, run=run, out=lines)
    print("\n".join(lines))
    print("check-all: every generated block is current" if ok else "check-all: FAILED")
    return ok


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module's doc); returns the exit status."""
    ap = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, helptext in (
        ("write", "replace block NAME of FILE with the text on standard input"),
        ("check", "exit 1 (naming the command that rewrites it) unless the block holds stdin"),
        ("show", "print the committed text of block NAME of FILE"),
    ):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("file", type=Path)
        p.add_argument("name")
    p = sub.add_parser("list", help="every generated block under the root")
    p.add_argument("--root", type=Path, default=ROOT)
    p = sub.add_parser("check-all", help="check every generated block under the root")
    p.add_argument("--root", type=Path, default=ROOT)
    p.add_argument(
        "--skip",
        action="append",
        default=[],
        metavar="PREFIX",
        help="do not run the check commands starting with PREFIX (checks the caller already ran)",
    )
    p.add_argument("--no-run", action="store_true", help="check the markers only")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "write":
            changed = replace(args.file, args.name, sys.stdin.read())
            print(f"{args.file}: {args.name} {'rewritten' if changed else 'current'}")
        elif args.cmd == "check":
            stale = check(args.file, args.name, sys.stdin.read())
            if stale:
                print(stale, file=sys.stderr)
                return 1
        elif args.cmd == "show":
            sys.stdout.write(body(args.file, args.name))
        elif args.cmd == "list":
            blocks, errors = scan(args.root)
            for b in blocks:
                print(f"{b.path}:{b.begin_line}: {b.name} by `{b.command}`")
            for e in errors:
                print(e, file=sys.stderr)
            return 1 if errors else 0
        else:
            return 0 if check_all(args.root, tuple(args.skip), not args.no_run) else 1
    except (BlockError, OSError) as e:
        print(f"docblocks.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
