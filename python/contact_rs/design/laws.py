"""The laws compared throughout the design: the paper's eq. (24) filters, the eq. (15) analytic
laws and the robust preset, each on the paper's rig, and the paper's feedback configurations.
"""

from __future__ import annotations

import contact_rs as cr

ETA = ("eq. (24)", "eq. (15)", "robust")
FEEDBACKS = ("integral", "velocity", "accel_velocity")


def configurations() -> dict[str, cr.Scenario]:
    """The three laws compared, on steel (the environment is replaced per point or surface)."""
    eq24 = cr.Scenario.paper("steel", "accel_velocity")
    eq15 = cr.Scenario.paper_analytic("steel", "accel_velocity")
    return {"eq. (24)": eq24, "eq. (15)": eq15, "robust": cr.Scenario.robust("steel")}
