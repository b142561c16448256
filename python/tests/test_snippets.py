"""Every snippet of README.md and docs/*.md as a reader meets it.

Every Python snippet runs as pasted: written to a file in an empty directory and run there by
this interpreter (the package installed, nothing else), in a child process with a time limit
whose whole process group is killed when it overruns. Every block of shell commands needs the
clone (cargo, scripts/, ./python), so each must say so on its first line
(``# from the clone's root``); a command block that does not is an error here.
"""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys

import pytest
from hostile_child import run_argv

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: What the first line of a block of commands for the clone says.
FROM_THE_CLONE = "# from the clone's root"
#: Lines that are commands (not output): a program run from the clone or a shell built-in.
COMMAND = re.compile(r"^\s*\(?(cargo|bash|python3?|pip|cd|maturin|\.venv/|valgrind|timeout)\b")
SECONDS = 600


def blocks(path: pathlib.Path) -> list[tuple[int, str, str]]:
    """The fenced blocks of a Markdown file: the line each starts on, its language, its text."""
    text = path.read_text()
    out = []
    for m in re.finditer(r"^```([a-z]*)\n(.*?)^```", text, flags=re.S | re.M):
        out.append((text.count("\n", 0, m.start()) + 1, m.group(1), m.group(2)))
    return out


def snippets(path: pathlib.Path) -> list[tuple[int, str]]:
    """The ```python blocks of a Markdown file, with the line each starts on."""
    return [(line, code) for line, lang, code in blocks(path) if lang == "python"]


CASES = [(p, line, code) for p in DOCS for line, code in snippets(p)]


def run_child(
    args: list[str], cwd: pathlib.Path, env: dict[str, str]
) -> subprocess.CompletedProcess[str]:
    """`args` in a process group of its own; past the time limit the whole group is killed
    (a snippet's worker processes too) and the test fails."""
    o = run_argv(args, timeout=SECONDS, cwd=cwd, env=env)
    if o.hung:
        pytest.fail(f"{args} ran past {SECONDS} s\n{o.out}\n{o.err}")
    return subprocess.CompletedProcess(args, o.code, o.out, o.err)


def child_env(tmp: pathlib.Path) -> dict[str, str]:
    """This environment without PYTHON* settings, with HOME and matplotlib's settings in the
    test's directory, so that nothing a snippet writes lands outside it."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    home = tmp / "home"
    home.mkdir(exist_ok=True)
    return env | {"MPLBACKEND": "Agg", "HOME": str(home), "MPLCONFIGDIR": str(home / "mpl")}


def test_every_document_is_read() -> None:
    names = {p.name for p in DOCS}
    assert {"README.md", "python.md", "foxglove.md", "robust-law.md"} <= names, names
    assert {p.name for p, _, _ in CASES} >= {"README.md", "python.md", "foxglove.md"}


@pytest.mark.parametrize(
    "path, line, code", CASES, ids=[f"{p.name}:{line}" for p, line, _ in CASES]
)
def test_snippet_runs_as_pasted(
    path: pathlib.Path, line: int, code: str, tmp_path: pathlib.Path
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    script = tmp_path / "snippet.py"
    script.write_text(code)
    proc = run_child([sys.executable, str(script)], work, child_env(tmp_path))
    assert proc.returncode == 0, f"{path.name}:{line} failed\n{proc.stdout}\n{proc.stderr}"
    # The files the snippet names are written where it runs.
    for name in re.findall(r'(?:record=|savefig\(|to_parquet\()"([^"]+)"', code):
        assert (work / name).stat().st_size > 0, name


COMMAND_BLOCKS = [
    (p, line, lang, text)
    for p in DOCS
    for line, lang, text in blocks(p)
    if lang != "python" and any(COMMAND.match(t) for t in text.splitlines())
]


@pytest.mark.parametrize(
    "path, line, lang, text",
    COMMAND_BLOCKS,
    ids=[f"{p.name}:{line}" for p, line, _, _ in COMMAND_BLOCKS],
)
def test_command_blocks_say_they_run_from_the_clone(
    path: pathlib.Path, line: int, lang: str, text: str
) -> None:
    # A transcript (`$ command` then its output) shows a run; it is not pasted.
    if text.startswith("$ "):
        return
    assert lang == "sh", f"{path.name}:{line}: commands in a ```{lang} block, not ```sh"
    assert text.startswith(FROM_THE_CLONE), (
        f"{path.name}:{line}: a block of commands for the clone must start with "
        f"{FROM_THE_CLONE!r}, or it does not work pasted into an empty directory"
    )


def test_the_readme_seed_sweep_varies_the_runs(tmp_path: pathlib.Path) -> None:
    ((line, code),) = [
        (line, code) for line, code in snippets(ROOT / "README.md") if "cr.sweep(" in code
    ]
    script = tmp_path / "snippet.py"
    # Every seed draws other sensor noise: 24 runs, 24 different peak forces.
    peaks = "res.columns['peak_force']"
    script.write_text(
        code + f"\nassert len(res) == 24 and len(set({peaks}.tolist())) == 24, {peaks}\n"
    )
    proc = run_child([sys.executable, str(script)], tmp_path, child_env(tmp_path))
    assert proc.returncode == 0, f"README.md:{line}\n{proc.stderr}"


def test_the_dask_study_shows_what_its_text_says(tmp_path: pathlib.Path) -> None:
    doc = (ROOT / "docs" / "python.md").read_text()
    code = doc.split("<!-- dask-study -->", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    # The statements of the text after the snippet, on the snippet's own result.
    checks = """
        g = df.groupby(["feedback", "k_e"])
        settled = g["verdict"].apply(lambda v: (v == "settled").mean())
        bounces, peak = g["bounces"].mean(), g["peak_force"].mean()
        half, one, two = sorted(df["k_e"].unique())
        assert (settled["velocity"] == 1.0).all(), settled
        assert bounces["velocity"][half] < bounces["velocity"][one] < bounces["velocity"][two]
        assert settled["accel_velocity"][half] == settled["accel_velocity"][one] == 1.0
        assert df[(df.feedback == "accel_velocity") & (df.k_e <= one)]["bounces"].max() <= 1
        assert settled["accel_velocity"][two] == 0.0, settled
        assert peak["accel_velocity"][two] > 5 * peak["accel_velocity"][one], peak
        print("statements hold")
    """
    body = "\n".join("        " + line[8:] for line in checks.strip("\n").splitlines())
    script = tmp_path / "study.py"
    script.write_text(code + body + "\n")
    proc = run_child([sys.executable, str(script)], tmp_path, child_env(tmp_path))
    assert proc.returncode == 0, f"{proc.stdout}\n{proc.stderr}"
    assert "statements hold" in proc.stdout


def test_the_recovery_recipe_makes_a_killed_recording_where_there_is_none(
    tmp_path: pathlib.Path,
) -> None:
    doc = (ROOT / "docs" / "foxglove.md").read_text()
    code = doc.split("<!-- recovery-recipe -->", 1)[1].split("```python\n", 1)[1].split("```")[0]
    script = tmp_path / "recipe.py"
    script.write_text(code)
    work = tmp_path / "work"
    work.mkdir()
    proc = run_child([sys.executable, str(script)], work, child_env(tmp_path))
    assert proc.returncode == 0, proc.stderr
    # The recording it made was cut mid-run: the reader stopped at the cut, after some ticks
    # and before the 600,000 of the whole run.
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith("stopped at the cut"), proc.stdout
    assert 0 < int(lines[-1].split()[0]) < 600_000, proc.stdout
