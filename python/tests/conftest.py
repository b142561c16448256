"""Shared fixtures: short runs keep the suite fast."""

from __future__ import annotations

import pytest

import contact_rs as cr


@pytest.fixture
def steel() -> cr.Scenario:
    """The steel, accel+velocity preset (1 s)."""
    return cr.Scenario.paper("steel", "accel_velocity")


@pytest.fixture
def short() -> cr.Scenario:
    """A 0.3 s steel run, for sweeps."""
    return cr.Scenario.paper("steel", "accel_velocity", duration=0.3)
