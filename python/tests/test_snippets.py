"""Every Python snippet of README.md and docs/python.md runs as pasted: written to a file in an
empty directory and run there by this interpreter (the package installed, nothing else)."""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "docs" / "python.md"]


def snippets(path: pathlib.Path) -> list[tuple[int, str]]:
    """The ```python blocks of a Markdown file, with the line each starts on."""
    text = path.read_text()
    out = []
    for m in re.finditer(r"^```python\n(.*?)^```", text, flags=re.S | re.M):
        out.append((text.count("\n", 0, m.start()) + 1, m.group(1)))
    return out


CASES = [(p, line, code) for p in DOCS for line, code in snippets(p)]


def test_the_documents_have_python_snippets() -> None:
    assert {p.name for p, _, _ in CASES} == {"README.md", "python.md"}


@pytest.mark.parametrize(
    "path, line, code", CASES, ids=[f"{p.name}:{line}" for p, line, _ in CASES]
)
def test_snippet_runs_as_pasted(
    path: pathlib.Path, line: int, code: str, tmp_path: pathlib.Path
) -> None:
    script = tmp_path / "snippet.py"
    script.write_text(code)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["MPLBACKEND"] = "Agg"
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"{path.name}:{line} failed\n{proc.stdout}\n{proc.stderr}"
    # The files the snippet names are written where it runs.
    for name in re.findall(r'(?:record=|savefig\(|to_parquet\()"([^"]+)"', code):
        assert (tmp_path / name).stat().st_size > 0, name


def test_the_readme_seed_sweep_varies_the_runs(tmp_path: pathlib.Path) -> None:
    ((line, code),) = [
        (line, code) for line, code in snippets(ROOT / "README.md") if "cr.sweep(" in code
    ]
    script = tmp_path / "snippet.py"
    # Every seed draws other sensor noise: 24 runs, 24 different peak forces.
    script.write_text(
        code
        + "\nassert len(res) == 24 and len(set(res.columns['peak_force'].tolist())) == 24, res.columns['peak_force']\n"
    )
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=os.environ | {"MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, f"README.md:{line}\n{proc.stderr}"
