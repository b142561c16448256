"""The installed layout, the explicit __all__, typing marker, stubs, docstrings."""

from __future__ import annotations

import importlib.resources
import inspect
import pathlib

import contact_rs as cr
import contact_rs._contact_rs as ext
import contact_rs.plot as plot


def test_extension_is_the_abi3_submodule() -> None:
    assert ext.__name__ == "contact_rs._contact_rs"
    so = pathlib.Path(ext.__file__ or "")
    assert so.name.startswith("_contact_rs") and so.suffix in {".so", ".pyd"}
    assert ".abi3." in so.name, so.name  # one wheel for every CPython >= 3.11


def test_all_is_explicit_and_complete() -> None:
    public = {n for n in dir(cr) if not n.startswith("_")} - {
        "annotations",
        "sys",
        "plot",
        "mujoco",
        "exceptions",
        "bound",
        "design",
        "cli",
        "Any",
        "Callable",
        "Mapping",
        "Sequence",
        "Progress",
    }
    assert set(cr.__all__) - {"__version__"} == public
    for name in cr.__all__:
        assert hasattr(cr, name), name
    for name in [
        "Scenario",
        "simulate",
        "sweep",
        "SweepResult",
        "tustin",
        "loop_bandwidth_hz",
        "frequency_response",
        "read_run",
        "ContactError",
        "ConfigError",
    ]:
        assert name in cr.__all__
    assert plot.__all__ == ["bode", "transition"]


def test_typing_marker_and_stub_ship_with_the_package() -> None:
    files = importlib.resources.files("contact_rs")
    assert files.joinpath("py.typed").is_file()
    stub = files.joinpath("_contact_rs.pyi").read_text()
    for name in cr.__all__:
        # sweep and ChunkError are defined in Python (contact_rs/__init__.py, _executor.py).
        if name not in {"sweep", "ChunkError", "__version__"}:
            assert name in stub, name


def test_every_public_name_has_a_docstring() -> None:
    missing = []
    for name in cr.__all__:
        obj = getattr(cr, name)
        if name in {"VERDICTS", "__version__"}:
            continue
        if not (inspect.getdoc(obj) or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for meth, member in vars(obj).items():
                if (
                    not meth.startswith("_")
                    and callable(member)
                    and not (inspect.getdoc(member) or "").strip()
                ):
                    missing.append(f"{name}.{meth}")
    for name in plot.__all__:
        if not (inspect.getdoc(getattr(plot, name)) or "").strip():
            missing.append(f"plot.{name}")
    assert not missing, missing


def test_every_field_property_documents_its_rust_path() -> None:
    for name, rust, annotation, doc in cr.Scenario.field_docs():
        prop = inspect.getattr_static(cr.Scenario, name)
        assert isinstance(prop, property), name
        assert rust in (prop.__doc__ or "") and doc in (prop.__doc__ or ""), name
        assert annotation


def test_exceptions_module_holds_every_error_also_at_top_level() -> None:
    import contact_rs.exceptions as exc

    errors = {
        n
        for n in dir(cr)
        if isinstance(getattr(cr, n), type) and issubclass(getattr(cr, n), Exception)
    }
    assert set(exc.__all__) == errors, set(exc.__all__) ^ errors
    for name in exc.__all__:
        cls = getattr(exc, name)
        assert getattr(cr, name) is cls, name
        assert issubclass(cls, cr.ContactError), name
    # Every error class the extension defines is listed (a new one cannot be forgotten).
    native = {
        n
        for n in dir(ext)
        if isinstance(getattr(ext, n), type) and issubclass(getattr(ext, n), Exception)
    }
    assert native <= set(exc.__all__), native - set(exc.__all__)
