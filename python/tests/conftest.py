"""Shared fixtures: short runs keep the suite fast; the repository's scripts as modules."""

from __future__ import annotations

import importlib.util
import signal
import sys
from pathlib import Path
from types import ModuleType

import contact_rs as cr
import pytest

# The Ctrl-C tests send SIGINT to the suite and to its children. A shell without job control
# starts a background command with SIGINT ignored, and Python keeps an ignored SIGINT (as do
# the children it executes). Python's own handler here restores what a terminal's user gets:
# this process raises KeyboardInterrupt, and every child starts with the default disposition,
# because exec resets a handled signal to its default.
signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def steel() -> cr.Scenario:
    """The steel, accel+velocity preset (1 s)."""
    return cr.Scenario.paper("steel", "accel_velocity")


@pytest.fixture
def short() -> cr.Scenario:
    """A 0.3 s steel run, for sweeps."""
    return cr.Scenario.paper("steel", "accel_velocity", duration=0.3)


ROOT = Path(__file__).resolve().parents[2]


def _script(name: str) -> ModuleType:
    """`scripts/<name>.py` imported as module `name` (registered, so one script can import
    the other)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod
