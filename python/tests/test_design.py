"""contact_rs.design, the design tool: its command line (``python -m contact_rs.design`` and the
project's thin ``scripts/design_search.py``), its API on a small map (:func:`evaluate`,
:func:`design` on a rig unlike the paper's, end to end on a tiny budget), the typed results,
the errors that name the argument, and that importing it needs none of its extras."""

from __future__ import annotations

import io
import math
import os
import pathlib
import subprocess
import sys

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import design as crd
from contact_rs.design import constraints, stability_map, sweeps

ROOT = pathlib.Path(__file__).resolve().parents[2]
SMALL = crd.MapSpec(3, 2)  # 6 points: 1e3, 1e5, 1e7 N/m x zeta 0.01, 0.5


def run(argv: list[str], tmp_path: pathlib.Path) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON") or k == "PYTHONPATH"}
    env["MPLBACKEND"] = "Agg"
    return subprocess.run(
        argv, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120, check=False
    )


# ---------------------------------------------------------------------------------------------
# The command line.


@pytest.mark.parametrize(
    "entry",
    [
        [sys.executable, "-m", "contact_rs.design"],
        [sys.executable, str(ROOT / "scripts" / "design_search.py")],
    ],
    ids=["module", "script"],
)
def test_the_entry_points_take_the_same_commands(entry: list[str], tmp_path: pathlib.Path) -> None:
    proc = run([*entry, "--help"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    for cmd in ("search", "evaluate", "figures"):
        assert cmd in proc.stdout
    for cmd in ("search", "evaluate"):
        sub = run([*entry, cmd, "--help"], tmp_path)
        assert sub.returncode == 0, sub.stderr
        for flag in ("--write", "--check", "--processes", "--dask", "--doc"):
            assert flag in sub.stdout, (cmd, flag)


@pytest.mark.parametrize(
    "args, named",
    [
        (["bogus"], "cmd"),
        (["search", "--processes", "0"], "--processes"),
        (["evaluate", "--processes", "-1"], "--processes"),
        (["search", "--seed", "-1"], "--seed"),
        (["search", "--seed", "x"], "--seed"),
    ],
)
def test_a_bad_value_exits_2_naming_it(args: list[str], named: str, tmp_path: pathlib.Path) -> None:
    proc = run([sys.executable, "-m", "contact_rs.design", *args], tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    assert not list(tmp_path.iterdir())


def test_the_document_is_found_from_the_clone() -> None:
    from contact_rs.design import document

    assert document.DOC == ROOT / "docs" / "robust-law.md"
    blocks = document.markers(document.DOC.read_text())
    for name in ("headline", "search", "map", "montecarlo", "tool"):
        assert name in blocks, name


def test_a_stale_block_fails_the_check_naming_it(tmp_path: pathlib.Path) -> None:
    from contact_rs.design import document

    doc = tmp_path / "robust-law.md"
    text = document.DOC.read_text()
    body = document.markers(text)["preset"]
    doc.write_text(text.replace(body, body.replace("0.002", "0.003")))
    sections = {"preset": document.section_preset()}
    have = document.markers(doc.read_text())
    assert [k for k, v in sections.items() if have.get(k) != v] == ["preset"]
    # Written back, the block is the generator's again, the rest of the document unchanged.
    doc.write_text(document.replace_sections(doc.read_text(), sections))
    assert doc.read_text() == text


def test_importing_the_tool_needs_none_of_its_extras(tmp_path: pathlib.Path) -> None:
    code = (
        "import sys, contact_rs.design, contact_rs.design.__main__\n"
        "extras = {'tqdm', 'scipy', 'matplotlib'} & {m.split('.')[0] for m in sys.modules}\n"
        "assert not extras, extras\n"
    )
    proc = run([sys.executable, "-c", code], tmp_path)
    assert proc.returncode == 0, proc.stderr


# ---------------------------------------------------------------------------------------------
# The API on a small map.


@pytest.fixture(scope="module")
def small() -> crd.Evaluation:
    return crd.evaluate(
        cr.Scenario.robust("steel"),
        map=SMALL,
        draws=3,
        bound=("sampled", "causal"),
        progress=False,
    )


def test_evaluate_is_the_design_s_own_figures(small: crd.Evaluation) -> None:
    law = cr.Scenario.robust("steel")
    points = stability_map.map_points(law, 3, 2)
    assert [(p.k_e, p.b_e) for p in small.map.points] == [(p.k_e, p.b_e) for p in points]
    direct = stability_map.evaluate_map(law, sweeps.one(law), points)
    assert small.map.score == int(direct.score[0])
    assert (small.map.result.radius == direct.radius).all()
    ref = constraints.velocity_reference()
    figs = constraints.evaluate_constraints(law, sweeps.one(law))[0]
    assert small.nominal.violation == figs.violation(ref) == 0.0
    assert small.nominal.failed == []
    mc = small.monte_carlo
    assert mc is not None and set(mc.figures) == {"sponge", "cardboard", "steel"}
    assert all(len(v) == 3 for v in mc.figures.values())


def test_the_results_read_and_tabulate(small: crd.Evaluation) -> None:
    text = repr(small)
    assert text.startswith("Evaluation of a law on sponge, cardboard, steel")
    assert "every constraint holds" in text and "MapReport('map', 6 points" in text
    assert "MonteCarloReport(3 draws per surface, noise on" in text
    rows = small.map.to_rows()
    assert len(rows) == 6 and {"k_e", "zeta", "verdict", "bound"} <= set(rows[0])
    assert [r["surface"] for r in small.nominal.to_rows()] == ["sponge", "cardboard", "steel"]
    assert small.monte_carlo is not None
    assert [r["draws"] for r in small.monte_carlo.to_rows()] == [3, 3, 3]
    for t in (small.to_table(), small.map.to_table(), small.nominal.to_table()):
        lines = t.splitlines()
        assert lines[0].startswith("| ") and set(lines[1]) <= {"|", "-"}
    assert len(small.map.grid().splitlines()) == 3


def test_the_bound_is_counted_where_it_is_known(small: crd.Evaluation) -> None:
    m = small.map
    if m.possible is None:
        pytest.skip("the bound needs scipy and the bound's module")
    assert m.impossible is not None and not (m.possible & m.impossible).any()
    # A soft surface: even a constant command keeps the tip on it.
    assert m.possible[0] and m.allowed is not None and m.allowed >= 1
    assert m.at_allowed == int((m.settled & m.possible).sum())
    assert m.share is not None and 0.0 <= m.share <= 1.0
    assert f"the bound allows {m.allowed}" in repr(m)
    # The causal class is inside the sampled one: it allows no more points.
    assert m.bound_class == "sampled" and set(m.other_bounds) == {"causal"}
    causal, _ = m.other_bounds["causal"]
    assert not (causal & ~m.possible).any()
    assert m.header()[-2:] == ["bound allows (causal)", "settled without a bounce there"]
    assert m.cells()[-2].isdigit() and len(m.cells()) == len(m.header())


def test_the_held_out_map_lies_between_the_project_s_points() -> None:
    law = cr.Scenario.robust("steel")
    seen = crd.MapSpec().points(law)
    held = crd.MapSpec.held_out().points(law)
    assert len(seen) == 153 and len(held) == 128
    ks, zs = sorted({p.k_e for p in seen}), sorted({p.zeta for p in seen})
    for p in held:
        i = np.searchsorted(ks, p.k_e)
        j = np.searchsorted(zs, p.zeta)
        assert 0 < i < len(ks) and 0 < j < len(zs)
        assert math.isclose(p.k_e, math.sqrt(ks[i - 1] * ks[i]), rel_tol=1e-9)
        assert math.isclose(p.zeta, math.sqrt(zs[j - 1] * zs[j]), rel_tol=1e-9)


def test_surfaces_of_your_own() -> None:
    spec = crd.spec_of({"foam": {"k_e": 500.0, "b_e": 1.0}, "plate": {"k_e": 2e5, "b_e": 30.0}})
    assert spec.names == ("foam", "plate")
    assert spec.pulse_surfaces == ("foam", "plate") and spec.hard_surfaces == ("plate",)
    rig = cr.Scenario.robust("steel")
    plate = spec.on(rig, "plate")
    assert (plate.k_e, plate.b_e) == (2e5, 30.0) and plate.substeps > rig.substeps
    named = crd.spec_of(["steel", "sponge"])
    assert named.pulse_surfaces == ("sponge", "steel") and named.hard_surfaces == ("steel",)
    assert crd.spec_of(None) is crd.PROJECT
    wide = crd.spec_of(None, rig.replace(command_min=-30.0, command_max=30.0))
    assert wide.command_limit == 30.0 and wide.surfaces == crd.PROJECT.surfaces


def test_no_progress_output_off_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    crd.evaluate(
        cr.Scenario.robust("steel"), ["steel"], map=crd.MapSpec(1, 1), draws=1, bound=False
    )
    out, err = capsys.readouterr()
    assert out == "" and err == ""


# ---------------------------------------------------------------------------------------------
# A rig unlike the paper's, end to end.


def test_a_heavier_link_is_designed_end_to_end() -> None:
    rig = cr.Scenario.robust("steel", inertia=0.003, amplifier_gain=0.09)
    d = crd.design(
        rig,
        ["cardboard", "steel"],
        map=SMALL,
        budget="tiny",
        draws=2,
        bound=False,
        progress=False,
    )
    assert isinstance(d, crd.Design)
    assert d.law.inertia == 0.003 and d.law.amplifier_gain == 0.09
    assert d.fields == {k: getattr(d.law, k) for k in constraints.CONTROLLER}
    for k, v in d.candidate.controller().items():
        assert getattr(d.law, k) == v, k
    assert d.log[0].startswith("stage 1 (random product design)")
    assert d.log[-3].startswith("best (seed 2000)") and "/6, linear loops" in d.log[-3]
    ev = d.evaluation
    assert ev is not None and ev.spec.names == ("cardboard", "steel")
    assert ev.monte_carlo is not None and set(ev.monte_carlo.figures) == {"cardboard", "steel"}
    assert repr(d).startswith("Design(G_f = ") and "MapReport('map', 6 points" in repr(d)
    assert d.to_table().startswith("| field | value |")
    # Deterministic: the same seed gives the same law.
    again = crd.design(
        rig,
        ["cardboard", "steel"],
        map=SMALL,
        budget="tiny",
        evaluate_law=False,
        progress=False,
    )
    assert again.candidate == d.candidate and again.log == d.log


# ---------------------------------------------------------------------------------------------
# Errors name the argument.


@pytest.mark.parametrize(
    "call, argument, kind",
    [
        (lambda: crd.evaluate("steel"), "law", cr.FieldTypeError),
        (lambda: crd.evaluate(cr.Scenario.robust("steel", dt=-1.0)), "law", cr.ConfigError),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), ["wood"]),
            "surfaces",
            cr.UnknownNameError,
        ),
        (lambda: crd.evaluate(cr.Scenario.robust("steel"), []), "surfaces", cr.ConfigError),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), {"x": {"stiffness": 1.0}}),
            "surfaces",
            cr.UnknownNameError,
        ),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), {"x": {"k_e": -1.0}}),
            "surfaces",
            cr.ConfigError,
        ),
        (lambda: crd.evaluate(cr.Scenario.robust("steel"), draws=-1), "draws", cr.ConfigError),
        (lambda: crd.evaluate(cr.Scenario.robust("steel"), seed=-1), "seed", cr.ConfigError),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), map=crd.MapSpec(0, 2)),
            "map",
            cr.ConfigError,
        ),
        (
            lambda: crd.evaluate(
                cr.Scenario.robust("steel"), held_out=crd.MapSpec(zeta_range=(0.1, 2.0))
            ),
            "held_out",
            cr.ConfigError,
        ),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), executor=4),
            "executor",
            cr.FieldTypeError,
        ),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), bound="oracle"),
            "bound",
            cr.UnknownNameError,
        ),
        (
            lambda: crd.evaluate(cr.Scenario.robust("steel"), bound=["sampled", "x"]),
            "bound",
            cr.UnknownNameError,
        ),
        (lambda: crd.design(cr.Scenario.robust("steel"), bound=3), "bound", cr.UnknownNameError),
        (lambda: crd.design(3.0), "rig", cr.FieldTypeError),
        (
            lambda: crd.design(cr.Scenario.robust("steel"), budget="huge"),
            "budget",
            cr.UnknownNameError,
        ),
        (lambda: crd.design(cr.Scenario.robust("steel"), anchors=()), "anchors", cr.FieldTypeError),
    ],
)
def test_errors_name_the_argument(call: object, argument: str, kind: type[Exception]) -> None:
    with pytest.raises(kind) as e:
        call()  # type: ignore[operator]
    assert isinstance(e.value, ValueError)
    assert getattr(e.value, "field", None) == argument
    assert str(e.value).startswith(f"{argument}: "), str(e.value)


class _Terminal(io.StringIO):
    """A stderr that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_progress_bars_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("tqdm")
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    crd.evaluate(
        cr.Scenario.robust("steel"), ["steel"], map=crd.MapSpec(2, 1), draws=1, bound=False
    )
    text = err.getvalue()
    assert "map (2 points)" in text and "Monte Carlo (1 draws per surface)" in text, text
    err.truncate(0)
    crd.evaluate(
        cr.Scenario.robust("steel"),
        ["steel"],
        map=crd.MapSpec(2, 1),
        draws=1,
        bound=False,
        progress=False,
    )
    assert err.getvalue() == ""


def test_every_public_name_has_a_docstring() -> None:
    import inspect

    for name in crd.__all__:
        obj = getattr(crd, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert inspect.getdoc(obj), name
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and (callable(member) or isinstance(member, property)):
                    assert inspect.getdoc(member), f"{name}.{attr}"


def test_the_map_reports_the_truth_beside_the_samples() -> None:
    points = stability_map.map_points(cr.Scenario.robust("steel"), 3, 1)
    sampled = np.array([[0, 0, 2]])
    truth = np.array([[0, 1, 3]])
    settled = np.array([[True, True, True]]) & (sampled == 0) & (truth == 0)
    verdicts = np.array([["S", "S", "D"]])
    result = stability_map.MapResult(settled, sampled, verdicts, np.zeros((1, 3)), truth)
    m = crd.MapReport("map", points, result)
    assert m.score == 1
    assert m.header()[3:5] == ["bounced (samples)", "bounced between samples only (truth)"]
    assert m.cells()[2:6] == ["1 (33 %)", "1", "1", "0"]
    assert m.grid().splitlines()[1].split()[1:] == ["S", "t", "b"]
    assert [r["truth_bounces"] for r in m.to_rows()] == [0, 1, 3]
    plain = crd.MapReport(
        "map", points, stability_map.MapResult(settled, sampled, verdicts, np.zeros((1, 3)))
    )
    assert "bounced" in plain.header() and len(plain.cells()) == len(plain.header())


def test_the_figures_follow_the_rig_s_desired_force() -> None:
    s = constraints.with_pulse(cr.Scenario.robust("steel", f_d=2.0))
    assert s.pulse_amplitude == 2.0 and s.f_d == 2.0
    run = cr.simulate(s)
    dev = constraints.pulse_deviation(run)
    w = (run.t >= constraints.PULSE_START) & (
        run.t < constraints.PULSE_START + constraints.PULSE_LEN + constraints.PULSE_AFTER
    )
    assert dev == float(np.abs(run.force[w] - 2.0).max())
    assert 0.0 < constraints.grip(run) <= 1.5


def test_an_executor_gives_the_same_evaluation() -> None:
    from concurrent.futures import ProcessPoolExecutor

    law = cr.Scenario.robust("steel")
    kw = {"map": crd.MapSpec(3, 1), "draws": 1, "bound": False, "progress": False}
    here = crd.evaluate(law, ["steel"], **kw)  # type: ignore[arg-type]
    with ProcessPoolExecutor(2) as pool:
        there = crd.evaluate(law, ["steel"], executor=pool, **kw)  # type: ignore[arg-type]
    assert there.map.to_rows() == here.map.to_rows()
    assert there.nominal.to_rows() == here.nominal.to_rows()
    assert sweeps.SWEEP_KW == {}
