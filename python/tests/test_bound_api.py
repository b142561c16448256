"""contact_rs.bound as a tool calls it: ``classify`` returns typed verdicts whose certificates
and witnesses check out, refuses bad arguments with ConfigErrors naming them, and the command
line refuses bad values and detects a stale document block."""

from __future__ import annotations

import math
import os
import pathlib
import subprocess
import sys

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import bound
from contact_rs.bound import model, programs, report, witnesses


@pytest.fixture(scope="module")
def steel() -> cr.Scenario:
    """The robust preset on steel: the map's rig."""
    return cr.Scenario.robust("steel")


def zeta_point(s: cr.Scenario, k: float, zeta: float) -> tuple[float, float]:
    """``(k_e, b_e)`` of stiffness ``k`` at damping ratio ``zeta`` on the rig's tip mass."""
    m = s.inertia / s.link_length**2
    return k, 2 * zeta * math.sqrt(k * m)


@pytest.mark.parametrize("command_class", bound.COMMAND_CLASSES)
def test_classify_the_map_corners(steel: cr.Scenario, command_class: str) -> None:
    """The soft, damped corner is possible in every class, with a witness that the unilateral
    simulation confirms; the stiff, lightly damped corner is impossible, with a certificate
    whose gap numpy recomputes."""
    pts = [zeta_point(steel, 1e3, 0.5), zeta_point(steel, 1e7, 0.01)]
    m = bound.classify(steel, pts, command_class, progress=False)  # type: ignore[arg-type]
    assert isinstance(m, bound.BoundMap) and m.command_class == command_class
    assert [p.status for p in m.points] == ["possible", "impossible"]
    assert m.counts() == {"possible": 1, "impossible": 1, "undecided": 0}
    assert m.possible.tolist() == [True, False] and m.impossible.tolist() == [False, True]
    soft, stiff = m.points
    assert soft.witness is not None and soft.certificate is None
    assert len(soft.witness.force) == len(soft.witness.edges) - 1
    r = model.Rig.of(steel)
    assert np.all(soft.witness.force >= r.f_lo - 1e-9) and np.all(
        soft.witness.force <= r.f_hi + 1e-9
    )
    assert stiff.certificate is not None and stiff.witness is None and stiff.certificate.gap > 0
    assert np.all(stiff.certificate.weights >= 0)
    # The witness, rebuilt on its own cells, keeps the tip on the surface in the simulation.
    c = model.Contact(soft.k_e, soft.b_e, r)
    p = programs.Problem(
        c, soft.witness.edges, programs.constraint_times(c, soft.witness.edges[-1]), False
    )
    assert witnesses.simulate_batch([p], [soft.witness.force])[0] > 0
    if command_class == "causal":
        assert m.held_force is not None and m.s0 is not None and m.s0 > 0
        assert soft.witness.force[0] == pytest.approx(m.held_force, abs=1e-9)
    else:
        assert m.held_force is None


def test_classify_takes_map_points_and_defaults_to_the_map(steel: cr.Scenario) -> None:
    pts = bound.map_points(steel)
    assert len(pts) == 153
    one = bound.classify(steel, pts[:1], "sampled", progress=False)
    assert one.points[0].k_e == pts[0].k_e and one.points[0].b_e == pts[0].b_e
    assert one.dt == steel.dt and one.s0 == pytest.approx(0.359e-3, abs=1e-6)


@pytest.mark.parametrize(
    "kwargs, field, error",
    [
        ({"rig": "steel"}, "rig", cr.FieldTypeError),
        ({"points": "steel"}, "points", cr.FieldTypeError),
        ({"points": [(1e3,)]}, "points", cr.FieldTypeError),
        ({"points": [(1e3, "x")]}, "points", cr.FieldTypeError),
        ({"points": [(-1e3, 1.0)]}, "points", cr.OutOfRangeError),
        ({"points": [(1e3, math.nan)]}, "points", cr.OutOfRangeError),
        ({"points": [(1e3, 1e3)]}, "b_e", cr.OutOfRangeError),
        ({"command_class": "oracle"}, "command_class", cr.UnknownNameError),
        ({"limit": 0.0}, "limit", cr.OutOfRangeError),
        ({"limit": math.inf}, "limit", cr.OutOfRangeError),
        ({"s0": -1e-4}, "s0", cr.OutOfRangeError),
        ({"s0": 1e-3}, "s0", cr.OutOfRangeError),
    ],
)
def test_bad_arguments_name_themselves(
    steel: cr.Scenario, kwargs: dict[str, object], field: str, error: type[Exception]
) -> None:
    args: dict[str, object] = {"rig": steel, "points": [(1e3, 1.0)], "command_class": "sampled"}
    args.update(kwargs)
    with pytest.raises(error) as e:
        bound.classify(**args)  # type: ignore[arg-type]
    assert isinstance(e.value, cr.ConfigError) and e.value.field == field
    assert field in str(e.value) or field == "rig"


def test_check_compares_the_whole_block() -> None:
    """The document's block is replaced whole, and any difference in it is stale."""
    doc = "intro\n<!-- generated oracle by `x`: begin -->\nold\n<!-- generated oracle: end -->\nrest\n"
    new = report.write(doc, "new\nlines")
    assert report.markers(new) == "new\nlines"
    assert new.startswith("intro\n") and new.endswith("rest\n")
    assert report.markers(doc) != "new\nlines"
    with pytest.raises(ValueError, match="no generated block `oracle`"):
        report.write("no markers", "x")


def module_env() -> dict[str, str]:
    """The environment of a child ``python -m contact_rs.bound``: this package first on its
    path, whatever the child's working directory."""
    here = str(pathlib.Path(bound.__file__).resolve().parents[2])
    path = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": here + (os.pathsep + path if path else "")}


@pytest.mark.parametrize(
    "args, named",
    [(["tables"], "cmd"), (["--write", "--check"], "--check"), (["figures", "--check"], "figures")],
)
def test_the_command_line_refuses_bad_values(
    tmp_path: pathlib.Path, args: list[str], named: str
) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "contact_rs.bound", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=str(tmp_path),
        env=module_env(),
    )
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and "Traceback" not in proc.stderr


def test_the_command_line_help() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "contact_rs.bound", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        env=module_env(),
    )
    assert proc.returncode == 0 and "python -m contact_rs.bound" in proc.stdout


def test_the_module_examples_run() -> None:
    """The example in contact_rs.bound.maps's docstring gives what it shows."""
    import doctest

    from contact_rs.bound import maps

    failed, tried = doctest.testmod(maps, verbose=False)
    assert tried > 0 and failed == 0


def test_progress_bars_only_on_a_terminal_or_when_asked(monkeypatch: pytest.MonkeyPatch) -> None:
    """A tqdm bar on stderr when asked (or, by default, when stderr is a terminal); the plain
    items otherwise, and when tqdm is missing."""
    import types

    from contact_rs.bound import progress

    made: list[dict[str, object]] = []

    def fake(items: object, **kw: object) -> object:
        made.append(kw)
        return _Bar(items)

    class _Bar:
        def __init__(self, items: object) -> None:
            self.items = items

        def __iter__(self) -> object:
            return iter(self.items)  # type: ignore[call-overload]

        def close(self) -> None:
            made.append({"closed": True})

    mod = types.ModuleType("tqdm")
    mod.tqdm = fake  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "tqdm", mod)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    assert list(progress.bar(range(3), 3, "x")) == [0, 1, 2] and not made
    assert list(progress.bar(range(3), 3, "x", progress=True)) == [0, 1, 2]
    assert made[0]["file"] is sys.stderr and made[0]["total"] == 3 and made[-1] == {"closed": True}
    made.clear()
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert list(progress.bar(range(2), 2, "x")) == [0, 1] and made
    made.clear()
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert list(progress.bar(range(2), 2, "x", progress=True)) == [0, 1] and not made


def test_check_fails_on_a_stale_block_and_passes_on_a_current_one(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--check`` exits non-zero, printing the regenerated block, when one character of the
    document's block differs from what the programs give; ``--write`` makes it current."""
    (tmp_path / "docs").mkdir()
    doc = tmp_path / "docs" / "robust-law.md"
    doc.write_text(
        "a\n<!-- generated oracle by `x`: begin -->\nold\n<!-- generated oracle: end -->\nb\n"
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(report, "compute", lambda progress=None: None)
    monkeypatch.setattr(report, "render", lambda b: "the bound, today")
    with pytest.raises(SystemExit) as e:
        report.main(["--check"])
    assert "stale" in str(e.value) and "the bound, today" in capsys.readouterr().out
    report.main(["--write"])
    assert report.markers(doc.read_text()) == "the bound, today"
    report.main(["--check"])
    assert "current" in capsys.readouterr().out
    doc.write_text(doc.read_text().replace("today", "today "))
    with pytest.raises(SystemExit):
        report.main(["--check"])


def test_law_scores_count_the_samples_and_the_truth(monkeypatch: pytest.MonkeyPatch) -> None:
    """A law settles without a bounce on the samples' count where its run settles and no sample
    sees the tip out of contact, and on the truth's where the plant never leaves the surface;
    without a ``truth_bounces`` column there is no truth count."""
    points = bound.map_points(cr.Scenario.robust("steel"), nk=2, nz=3)
    rows = {
        "verdict": np.array(["settled", "settled", "bounced"]),
        "bounces": np.array([0, 0, 2]),
        "truth_bounces": np.array([0, 1, 3], np.uint64),
    }

    class Result:
        def __init__(self, columns: dict[str, np.ndarray]) -> None:
            self.columns = columns

    monkeypatch.setattr(report, "sweep", lambda s, grid: Result(rows))
    sc = report.law_scores(points)
    assert set(sc.ok) == set(report.ETA)
    # Points by stiffness: the rows of one sweep are one stiffness's damping values.
    first = [j for j, p in enumerate(points) if p.k_e == points[0].k_e]
    assert sc.ok["robust"][first].tolist() == [True, True, False]
    assert sc.truth_ok is not None and sc.truth_clean is not None
    assert sc.truth_ok["robust"][first].tolist() == [True, False, False]
    assert sc.truth_clean["robust"][first].tolist() == [True, False, False]
    del rows["truth_bounces"]
    sc = report.law_scores(points)
    assert sc.truth_ok is None and sc.truth_clean is None
