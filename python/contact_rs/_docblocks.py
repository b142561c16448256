"""Generated blocks in the repository's documents: one marker grammar, one writer, one check.

A generated block is the lines between two marker lines, each a comment of its host format (an
HTML comment in Markdown, ``#`` in a Python stub), alone on its line::

    <!-- generated NAME by `COMMAND`: begin -->
    ... lines written by COMMAND ...
    <!-- generated NAME: end -->

NAME (letters, digits, ``_ . -``) is unique in its file; COMMAND, run from the repository root,
rewrites the block. Blocks do not nest. :func:`replace` writes a block's text, :func:`check`
compares it and names COMMAND when it is stale, :func:`scan` finds every block of a tree, and
:func:`check_all` checks them all against a table of generators (``scripts/docblocks.py`` is the
command line and holds the repository's table).

Standard library only: ``scripts/docblocks.py`` loads this file by its path, so the shell
scripts and the Rust programs use it without the compiled extension.
"""

from __future__ import annotations

import os
import re
import subprocess
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

#: File suffixes whose generated blocks :func:`scan` finds, with their comment's opener and closer.
COMMENTS: dict[str, tuple[str, str]] = {".md": ("<!--", " -->"), ".pyi": ("#", "")}
#: Directories :func:`scan` never enters.
SKIP_DIRS = frozenset({".git", ".venv", "target", "node_modules", "__pycache__"})

_NAME = r"[A-Za-z0-9_.-]+"


class BlockError(ValueError):
    """A malformed, unbalanced, nested, duplicate or missing generated block; the message names
    the file and the line."""


@dataclass(frozen=True)
class Block:
    """One generated block of a file: its name, the command that writes it, its body (the text
    between the marker lines) and where it is (1-based lines of the two markers, and the
    body's character offsets)."""

    path: str
    name: str
    command: str
    begin_line: int
    end_line: int
    start: int
    end: int
    body: str


def _comment(path: str | os.PathLike[str]) -> tuple[str, str]:
    """The comment opener and closer of a file's markers (Markdown's unless a known suffix)."""
    return COMMENTS.get(Path(path).suffix, COMMENTS[".md"])


def begin_marker(name: str, command: str, path: str | os.PathLike[str] = "x.md") -> str:
    """The opening marker line (without its newline) of block ``name`` written by ``command``,
    in the comment style of ``path``."""
    if not re.fullmatch(_NAME, name) or "`" in command or not command.strip():
        raise BlockError(f"not a block name and command: {name!r} {command!r}")
    o, c = _comment(path)
    return f"{o} generated {name} by `{command}`: begin{c}"


def end_marker(name: str, path: str | os.PathLike[str] = "x.md") -> str:
    """The closing marker line (without its newline) of block ``name`` in the style of
    ``path``."""
    o, c = _comment(path)
    return f"{o} generated {name}: end{c}"


def _patterns(
    path: str | os.PathLike[str],
) -> tuple[re.Pattern[str], re.Pattern[str], re.Pattern[str], re.Pattern[str]]:
    """The begin and end markers of ``path``'s comment style, any comment line of that style
    that mentions a generated block's begin or end (well formed or not), and the markers of the
    styles this grammar replaced (``BEGIN GENERATED name: command``, ``name:begin``)."""
    o, c = (re.escape(s) for s in _comment(path))
    begin = re.compile(
        rf"^\s*{o} generated (?P<name>{_NAME}) by `(?P<command>[^`]+)`: begin{c}\s*$"
    )
    end = re.compile(rf"^\s*{o} generated (?P<name>{_NAME}): end{c}\s*$")
    loose = re.compile(rf"^\s*{o}\s*generated\b.*\b(?:begin|end)\b")
    legacy = re.compile(rf"^\s*{o}\s*(?:(?:BEGIN|END) GENERATED\b|[\w:-]+:(?:begin|end){c}\s*$)")
    return begin, end, loose, legacy


def parse(text: str, path: str | os.PathLike[str] = "<text>") -> list[Block]:
    """Every generated block of ``text`` (the contents of ``path``) in order.

    Raises :class:`BlockError`, naming ``path`` and the line, for a marker that does not follow
    the grammar, a marker of the styles it replaced, an end without its begin or of another
    block, a begin inside a block (blocks do not nest), a begin never closed, or a name used
    twice."""
    begin, end, loose, legacy = _patterns(path)
    where = str(path)
    blocks: list[Block] = []
    seen: dict[str, int] = {}
    open_: tuple[str, str, int, int] | None = None  # name, command, line, body start
    offset = 0
    for number, line in enumerate(text.splitlines(keepends=True), start=1):
        bare = line.rstrip("\r\n")
        b, e = begin.match(bare), end.match(bare)
        if b:
            if open_ is not None:
                raise BlockError(
                    f"{where}:{number}: block `{b['name']}` begins inside block `{open_[0]}` "
                    f"(line {open_[2]}); blocks do not nest"
                )
            if b["name"] in seen:
                raise BlockError(
                    f"{where}:{number}: block `{b['name']}` again (first at line "
                    f"{seen[b['name']]}); a name is used once per file"
                )
            seen[b["name"]] = number
            open_ = (b["name"], b["command"], number, offset + len(line))
        elif e:
            if open_ is None:
                raise BlockError(f"{where}:{number}: end of block `{e['name']}` without its begin")
            if e["name"] != open_[0]:
                raise BlockError(
                    f"{where}:{number}: end of block `{e['name']}` inside block `{open_[0]}` "
                    f"(line {open_[2]})"
                )
            name, command, first, start = open_
            blocks.append(
                Block(where, name, command, first, number, start, offset, text[start:offset])
            )
            open_ = None
        elif loose.match(bare):
            o, c = _comment(path)
            raise BlockError(
                f"{where}:{number}: malformed marker {bare.strip()!r}; a block is "
                f"`{o} generated NAME by `COMMAND`: begin{c}` ... `{o} generated NAME: end{c}`"
            )
        elif legacy.match(bare):
            raise BlockError(
                f"{where}:{number}: old-style marker {bare.strip()!r}; a block is "
                f"`{begin_marker('NAME', 'COMMAND', path)}` ... `{end_marker('NAME', path)}`"
            )
        offset += len(line)
    if open_ is not None:
        raise BlockError(f"{where}:{open_[2]}: block `{open_[0]}` begins and never ends")
    return blocks


def _text(text: str) -> str:
    """A body as written: ``text`` ending with one line end (nothing stays nothing)."""
    return text if text == "" or text.endswith("\n") else text + "\n"


def _read(path: str | os.PathLike[str]) -> str:
    with open(path, encoding="utf-8", newline="") as f:
        return f.read()


def block(path: str | os.PathLike[str], name: str) -> Block:
    """Block ``name`` of the file ``path``; :class:`BlockError` naming the file when it has no
    such block (or any block of it is malformed)."""
    found = {b.name: b for b in parse(_read(path), path)}
    if name not in found:
        have = ", ".join(found) or "none"
        raise BlockError(f"{path}: no generated block `{name}` (blocks: {have})")
    return found[name]


def body(path: str | os.PathLike[str], name: str) -> str:
    """The committed text of block ``name`` of ``path`` (the lines between its markers)."""
    return block(path, name).body


def render(doc: str, name: str, text: str, path: str | os.PathLike[str] = "<text>") -> str:
    """``doc`` (the contents of ``path``) with the body of block ``name`` replaced by ``text``
    (given a final line end when it has none)."""
    found = {b.name: b for b in parse(doc, path)}
    if name not in found:
        raise BlockError(
            f"{path}: no generated block `{name}` (blocks: {', '.join(found) or 'none'})"
        )
    b = found[name]
    return doc[: b.start] + _text(text) + doc[b.end :]


def replace(path: str | os.PathLike[str], name: str, text: str) -> bool:
    """Rewrites the body of block ``name`` of the file ``path`` with ``text``; returns whether the
    file changed (writing the same text twice changes it once)."""
    doc = _read(path)
    new = render(doc, name, text, path)
    if new != doc:
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(new)
    return new != doc


def check(path: str | os.PathLike[str], name: str, text: str) -> str | None:
    """``None`` when block ``name`` of ``path`` holds ``text``; else a message naming the file,
    the line, the block and the command that rewrites it."""
    b = block(path, name)
    if b.body == _text(text):
        return None
    return f"{path}:{b.begin_line}: generated block `{name}` is stale: run `{b.command}`"


def write_or_check(
    path: str | os.PathLike[str], blocks: Mapping[str, str], write: bool
) -> list[str]:
    """Every block of ``blocks`` (name: text) in ``path``: rewritten when ``write`` (returns the
    names that changed), else checked (returns the stale messages, see :func:`check`)."""
    if write:
        return [name for name, text in blocks.items() if replace(path, name, text)]
    return [m for name, text in blocks.items() if (m := check(path, name, text)) is not None]


def scan(root: str | os.PathLike[str]) -> tuple[list[Block], list[str]]:
    """Every generated block under ``root`` (Markdown files and Python stubs; paths relative to
    ``root``), and the grammar errors of the files that have malformed ones."""
    root = Path(root)
    blocks: list[Block] = []
    errors: list[str] = []
    for here, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS)
        for f in sorted(files):
            if Path(f).suffix not in COMMENTS:
                continue
            full = Path(here) / f
            rel = full.relative_to(root).as_posix()
            try:
                blocks += parse(_read(full), rel)
            except BlockError as e:
                errors.append(str(e))
            except UnicodeDecodeError:
                continue
    return blocks, errors


@dataclass(frozen=True)
class Generator:
    """A command that writes generated blocks, and how :func:`check_all` checks them:
    ``check`` is a command that fails while one of its blocks is stale (deterministic
    generators), or ``None`` for a measured one (timings of this machine, not reproducible bit
    for bit), whose blocks must name ``script`` and record the load they were measured under."""

    command: str
    check: str | None
    script: str = ""


def _measured_problem(b: Block, g: Generator) -> str | None:
    script = g.script or next((w for w in g.command.split() if w.endswith((".sh", ".py"))), "")
    if script and script not in b.body:
        return f"{b.path}:{b.begin_line}: measured block `{b.name}` does not name `{script}`"
    if not re.search(r"\bload\b", b.body, re.I):
        return f"{b.path}:{b.begin_line}: measured block `{b.name}` does not record the load"
    return None


def check_all(
    root: str | os.PathLike[str],
    generators: Sequence[Generator],
    skip: Iterable[str] = (),
    run: bool = True,
    out: list[str] | None = None,
) -> bool:
    """Checks every generated block under ``root``: the grammar of every file, a known generator
    for every block, each measured block well formed, and each deterministic generator's check
    command run once (from ``root``, unless ``run`` is false or the command starts with one of
    ``skip``: a check the caller already ran). Appends the report's lines to ``out`` (a stale
    block's line names the command that rewrites it) and returns whether everything is current."""
    lines = out if out is not None else []
    blocks, errors = scan(root)
    known = {g.command: g for g in generators}
    ok = not errors
    lines += errors
    by_check: dict[str, list[Block]] = {}
    measured = 0
    for b in blocks:
        g = known.get(b.command)
        if g is None:
            ok = False
            lines.append(
                f"{b.path}:{b.begin_line}: block `{b.name}` names `{b.command}`, which is not a "
                "registered generator (scripts/docblocks.py)"
            )
        elif g.check is None:
            measured += 1
            problem = _measured_problem(b, g)
            if problem:
                ok = False
                lines.append(problem)
        else:
            by_check.setdefault(g.check, []).append(b)
    skip = tuple(skip)
    for command, bs in by_check.items():
        names = _describe(bs)
        if not run or command.startswith(skip):
            lines.append(f"not run here: `{command}` ({names})")
            continue
        done = subprocess.run(
            command, shell=True, cwd=root, capture_output=True, text=True, check=False
        )
        if done.returncode == 0:
            lines.append(f"current: `{command}` ({names})")
            continue
        ok = False
        tail = (done.stdout + done.stderr).strip().splitlines()[-20:]
        lines.append(f"STALE or failing: `{command}` exited {done.returncode}; its blocks:")
        for b in bs:
            lines.append(f"  {b.path}:{b.begin_line}: `{b.name}`, rewritten by `{b.command}`")
        lines += [f"  | {t}" for t in tail]
    docs = len({b.path for b in blocks})
    lines.append(
        f"{len(blocks)} generated blocks in {docs} files from "
        f"{len({b.command for b in blocks})} commands: {len(blocks) - measured} checked by "
        f"{len(by_check)} check commands, {measured} measured (well formed, not re-run)"
    )
    return ok


def _describe(bs: Sequence[Block]) -> str:
    files: dict[str, list[str]] = {}
    for b in bs:
        files.setdefault(b.path, []).append(b.name)
    return "; ".join(f"{p}: {', '.join(n)}" for p, n in files.items())
