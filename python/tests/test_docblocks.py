"""The one generated-block tool (contact_rs._docblocks, scripts/docblocks.py): its grammar, the
writer's idempotence, the check naming the command that rewrites a stale block, and check-all
over the repository's documents and over a staled copy of them."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from contact_rs import _docblocks as db

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "scripts" / "docblocks.py"

DOC = (
    "# Title\n\n"
    "<!-- generated a by `make a`: begin -->\n| old |\n<!-- generated a: end -->\n\n"
    "between\n\n"
    "<!-- generated b by `make b --write`: begin -->\n<!-- generated b: end -->\n"
    "after\n"
)


def write(tmp_path: Path, text: str, name: str = "doc.md") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_grammar_reads_names_commands_bodies_and_lines() -> None:
    a, b = db.parse(DOC, "doc.md")
    assert (a.name, a.command, a.begin_line, a.end_line, a.body) == (
        "a",
        "make a",
        3,
        5,
        "| old |\n",
    )
    assert (b.name, b.command, b.begin_line, b.end_line, b.body) == (
        "b",
        "make b --write",
        9,
        10,
        "",
    )
    assert db.begin_marker("a", "make a") == "<!-- generated a by `make a`: begin -->"
    assert db.end_marker("a", "x.pyi") == "# generated a: end"


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        ("x\n<!-- generated a by `c`: begin -->\nbody\n", 2, "begins and never ends"),
        ("x\n\n<!-- generated a: end -->\n", 3, "without its begin"),
        (
            "<!-- generated a by `c`: begin -->\n<!-- generated b by `c`: begin -->\n"
            "<!-- generated b: end -->\n<!-- generated a: end -->\n",
            2,
            "blocks do not nest",
        ),
        (
            "<!-- generated a by `c`: begin -->\n<!-- generated b: end -->\n",
            2,
            "end of block `b` inside block `a`",
        ),
        (
            "<!-- generated a by `c`: begin -->\n<!-- generated a: end -->\n"
            "<!-- generated a by `c`: begin -->\n<!-- generated a: end -->\n",
            3,
            "again (first at line 1)",
        ),
        ("ok\n<!-- generated a: begin -->\n", 2, "malformed marker"),
        ("<!-- generated a by `c`: begin\n", 1, "malformed marker"),
        ("x\n<!-- BEGIN GENERATED a: cmd -->\n", 2, "old-style marker"),
        ("x\n\n<!-- design:a:begin -->\n", 3, "old-style marker"),
        ("<!-- a:end -->\n", 1, "old-style marker"),
    ],
)
def test_broken_blocks_are_refused_naming_the_file_and_line(
    tmp_path: Path, text: str, line: int, what: str
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(db.BlockError, match=rf"doc\.md:{line}: .*{re.escape(what)}"):
        db.parse(text, path)
    with pytest.raises(db.BlockError, match=rf"doc\.md:{line}: "):
        db.replace(path, "a", "new")


def test_a_missing_block_is_refused_naming_the_file_and_the_blocks_it_has(tmp_path: Path) -> None:
    path = write(tmp_path, DOC)
    with pytest.raises(db.BlockError, match=r"doc\.md: no generated block `c` \(blocks: a, b\)"):
        db.replace(path, "c", "x")
    with pytest.raises(db.BlockError, match="no generated block `c`"):
        db.check(path, "c", "x")


def test_replace_rewrites_the_body_only_and_is_idempotent(tmp_path: Path) -> None:
    path = write(tmp_path, DOC)
    assert db.replace(path, "a", "| new |") is True
    once = path.read_text()
    assert once == DOC.replace("| old |", "| new |")
    assert db.replace(path, "a", "| new |\n") is False
    assert db.replace(path, "a", "| new |") is False
    assert path.read_text() == once
    assert db.replace(path, "b", "two\nlines") is True
    assert db.body(path, "b") == "two\nlines\n"
    assert db.body(path, "a") == "| new |\n"
    assert path.read_text().endswith("two\nlines\n<!-- generated b: end -->\nafter\n")


def test_python_stubs_use_hash_comments_indented(tmp_path: Path) -> None:
    stub = "class S:\n    # generated f by `gen`: begin\n    x: int\n    # generated f: end\n    y: int\n"
    path = write(tmp_path, stub, "s.pyi")
    assert db.body(path, "f") == "    x: int\n"
    assert db.replace(path, "f", "    x: float") is True
    assert path.read_text() == stub.replace("x: int", "x: float")
    # An HTML marker in a stub is not one of its markers.
    assert db.parse("<!-- generated f by `gen`: begin -->\n", "s.pyi") == []


def test_check_names_the_file_line_and_the_command_that_rewrites_a_stale_block(
    tmp_path: Path,
) -> None:
    path = write(tmp_path, DOC)
    assert db.check(path, "a", "| old |") is None
    stale = db.check(path, "b", "moved")
    assert stale == f"{path}:9: generated block `b` is stale: run `make b --write`"
    assert db.write_or_check(path, {"a": "| old |", "b": "moved"}, write=False) == [stale]
    assert db.write_or_check(path, {"a": "| old |", "b": "moved"}, write=True) == ["b"]
    assert db.write_or_check(path, {"a": "| old |", "b": "moved"}, write=False) == []


def run_tool(*args: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(TOOL), *args], input=stdin, capture_output=True, text=True
    )


def test_the_command_line_writes_checks_and_shows(tmp_path: Path) -> None:
    path = write(tmp_path, DOC)
    done = run_tool("check", str(path), "a", stdin="| new |\n")
    assert done.returncode == 1 and "is stale: run `make a`" in done.stderr
    assert run_tool("write", str(path), "a", stdin="| new |\n").stdout.endswith("a rewritten\n")
    assert run_tool("write", str(path), "a", stdin="| new |\n").stdout.endswith("a current\n")
    assert run_tool("check", str(path), "a", stdin="| new |").returncode == 0
    assert run_tool("show", str(path), "a").stdout == "| new |\n"
    broken = run_tool("show", str(write(tmp_path, "<!-- generated a by `c`: begin -->\n")), "a")
    assert broken.returncode == 2 and "doc.md:1: block `a` begins and never ends" in broken.stderr


def test_every_block_of_the_repository_is_well_formed_and_registered() -> None:
    tool = _tool()
    blocks, errors = db.scan(ROOT)
    assert errors == []
    assert len(blocks) >= 53
    commands = {g.command for g in tool.GENERATORS}
    assert {b.command for b in blocks} <= commands, {b.command for b in blocks} - commands
    out: list[str] = []
    assert db.check_all(ROOT, tool.GENERATORS, run=False, out=out), out


def _tool():  # type: ignore[no-untyped-def]
    import importlib.util

    spec = importlib.util.spec_from_file_location("docblocks", TOOL)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _copy_docs(tmp_path: Path) -> Path:
    """The repository's documents and stubs, copied into a tree of their own."""
    root = tmp_path / "repo"
    for path in [*ROOT.glob("*.md"), *ROOT.glob("docs/*.md"), *ROOT.glob("python/**/*.pyi")]:
        rel = path.relative_to(ROOT)
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, root / rel)
    return root


def test_check_all_fails_on_a_staled_copy_and_names_the_rewriting_command(tmp_path: Path) -> None:
    root = _copy_docs(tmp_path)
    # A deterministic generator of the copy: it checks its block as the repository's do.
    (root / "gen.py").write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(ROOT / 'python' / 'contact_rs')!r})\n"
        "import _docblocks\n"
        "stale = _docblocks.write_or_check('docs/calibration.md', {'fitted': TEXT}, "
        "write=sys.argv[1] == '--write')\n"
        "sys.exit('\\n'.join(stale) if sys.argv[1] == '--check' and stale else 0)\n".replace(
            "TEXT", repr(db.body(ROOT / "docs" / "calibration.md", "fitted"))
        )
    )
    command = "python3 gen.py --write"
    doc = root / "docs" / "calibration.md"
    doc.write_text(doc.read_text().replace(db.block(doc, "fitted").command, command))
    tool = _tool()
    gens = [
        *tool.GENERATORS,
        db.Generator(command, f"{sys.executable} gen.py --check"),
    ]
    # Only the copy's own generator runs: the repository's checks work on the repository.
    skip = tuple(g.check for g in tool.GENERATORS if g.check)
    out: list[str] = []
    assert db.check_all(root, gens, skip=skip, out=out), out
    # Stale one number of the generated table.
    body = db.body(doc, "fitted")
    moved = body.replace("|", "| 9", 1)
    assert moved != body
    db.replace(doc, "fitted", moved)
    out = []
    assert not db.check_all(root, gens, skip=skip, out=out)
    report = "\n".join(out)
    assert "STALE or failing: " in report and "gen.py --check" in report
    line = db.block(doc, "fitted").begin_line
    assert f"docs/calibration.md:{line}: `fitted`, rewritten by `{command}`" in report
    assert f"generated block `fitted` is stale: run `{command}`" in report
    # The command line over the same copy fails too (its registry has no gen.py: it says so).
    done = run_tool("check-all", "--root", str(root), "--no-run")
    assert done.returncode == 1
    assert f"names `{command}`, which is not a registered generator" in done.stdout


def test_check_all_checks_measured_blocks_for_their_command_and_load(tmp_path: Path) -> None:
    root = _copy_docs(tmp_path)
    out: list[str] = []
    tool = _tool()
    assert db.check_all(root, tool.GENERATORS, run=False, out=out), out
    doc = root / "docs" / "realtime.md"
    body = db.body(doc, "realtime-trace")
    db.replace(doc, "realtime-trace", body.replace("load", "lo ad"))
    out = []
    assert not db.check_all(root, tool.GENERATORS, run=False, out=out)
    assert any("measured block `realtime-trace` does not record the load" in x for x in out), out
    db.replace(doc, "realtime-trace", body.replace("scripts/trace_control_cpu.sh", "it"))
    out = []
    assert not db.check_all(root, tool.GENERATORS, run=False, out=out)
    assert any("does not name `scripts/trace_control_cpu.sh`" in x for x in out), out
    # A broken marker in any document fails the whole check, naming the file and line.
    (root / "docs" / "new.md").write_text("x\n<!-- generated t by `bash scripts/x.sh`: begin -->\n")
    out = []
    assert not db.check_all(root, tool.GENERATORS, run=False, out=out)
    assert "docs/new.md:2: block `t` begins and never ends" in out
