"""MuJoCo as the plant: the scenario's link, motor and surface as a MuJoCo model, and the
closed loop with MuJoCo stepping the mechanics, :class:`contact_rs.Sensors` measuring its true
state and :class:`contact_rs.Controller` commanding.

>>> import contact_rs as cr
>>> from contact_rs import mujoco as crm
>>> crm.free_impact(cr.Scenario.paper("steel", "integral")).contact_time  # doctest: +SKIP

Needs the ``mujoco`` extra (``pip install 'contact_rs[mujoco]'``, MuJoCo 4.x from PyPI).

The model (:func:`model`):

- The link of eq. (1): a hinge with the scenario's inertia ``J`` (a point mass ``J / l^2`` at
  the tip, so MuJoCo's contact sees the tip mass the paper's model sees), its viscous joint
  friction as the hinge's damping, no gravity (the scenario has none).
- The motor: a MuJoCo actuator with the amplifier's gain and the torque limit as its force
  range; the torque disturbance ``tau_n`` of eq. (1) enters as an applied joint force.
- The surface of eq. (2): a plane touching the tip at ``theta = 0``; the link starts at
  ``theta = -gap / l`` with the tip moving at ``initial_speed`` (the model's keyframe 0).
- The contact: frictionless (``condim=1``) with MuJoCo's direct ``solref = (-K, -B)``. MuJoCo's
  contact force is ``f = (a_ref - a_0) / (A + R)``, with ``a_ref = (B v + K x) / d`` for a
  constant impedance ``d`` (``solimp``), the unforced acceleration ``a_0`` of the contact, its
  inverse effective mass ``A`` and the regularisation ``R = (1 - d) / d * A_approx``
  (``A_approx`` from MuJoCo's body weights: a third of ``A`` here). So ``K = k_e * m_c`` and
  ``B = b_e * m_c`` with ``m_c = d A + (1 - d) A_approx`` give ``f = k_e x + b_e v`` (eq. (2),
  unilateral: MuJoCo never pulls) up to ``d a_0 / (A + R)``, the part of the motor's push that
  the contact passes on at once as a rigid constraint would. ``d`` is MuJoCo's least impedance
  (``mujoco.mjMINIMP`` = 1e-4), which keeps that part below 4e-4 of the push.
- The accelerometer: a seismic mass (1e-6 of the tip mass) on a slide joint at the tip, tuned
  as the scenario's second-order Butterworth low-pass, so MuJoCo integrates the band-limited
  tip acceleration with the mechanics, as the built-in plant integrates its filter; its
  deflection is handed to :meth:`Sensors.measure` as ``a_tip``.
- Integration: RK4 with the timestep ``dt / substeps``.

A Hunt-Crossley surface or a surface that can pull (``unilateral=False``) has no MuJoCo
counterpart: :func:`model` raises :class:`contact_rs.ConfigError` naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

try:
    import mujoco as _mj  # type: ignore[import-untyped, unused-ignore]
except ImportError as _e:  # pragma: no cover - exercised in a child process by the tests
    raise ImportError(
        "contact_rs.mujoco needs MuJoCo: install the 'mujoco' extra "
        "(pip install 'contact_rs[mujoco]', which installs mujoco>=4,<5)"
    ) from _e

from ._contact_rs import ConfigError, Scenario

__all__ = [
    "IMPEDANCE",
    "SEISMIC_MASS",
    "Impact",
    "Truth",
    "contact_mass",
    "free_impact",
    "kelvin_voigt_impact",
    "model",
]

#: The contact's impedance ``d`` (``solimp``): MuJoCo's least, so the least of the motor's push
#: passes through the contact as through a rigid constraint.
IMPEDANCE: float = float(_mj.mjMINIMP)

#: The accelerometer's seismic mass as a fraction of the tip mass (its reaction on the link is
#: this fraction of the tip's inertial force).
SEISMIC_MASS: float = 1e-6


def _check(scenario: Scenario) -> None:
    """Raises the ConfigError ``simulate`` would, or one naming what MuJoCo cannot model."""
    scenario.validate()
    for field, value, why in (
        (
            "contact_model",
            scenario.contact_model,
            "MuJoCo's soft contact is a linear spring and damper (Kelvin-Voigt): "
            "contact_model must be 'kelvin_voigt'",
        ),
        (
            "unilateral",
            scenario.unilateral,
            "MuJoCo's contacts never pull: unilateral must be True",
        ),
    ):
        if value not in ("kelvin_voigt", True):
            err = ConfigError(f"{field} = {value!r}: {why}")
            err.field, err.value = field, value
            raise err


def _xml(scenario: Scenario) -> str:
    j, length, c = scenario.inertia, scenario.link_length, scenario.friction
    tip = j * (1.0 - SEISMIC_MASS) / length**2
    # A tiny rotational inertia of its own keeps MuJoCo's body valid; the point mass makes up
    # the rest, so the hinge's inertia is J (the seismic mass adds 1e-6 of it).
    own = j * SEISMIC_MASS
    ms = SEISMIC_MASS * j / length**2
    spin = ms * 1e-6  # the seismic mass's own inertia (MuJoCo needs one)
    theta0, omega0 = -scenario.gap / length, scenario.initial_speed / length
    wc = 2.0 * math.pi * scenario.accelerometer_bandwidth_hz
    limit = scenario.torque_limit
    force = (
        f'forcelimited="true" forcerange="{-limit!r} {limit!r}"'
        if math.isfinite(limit)
        else 'forcelimited="false"'
    )
    r = 1e-3  # the tip sphere's radius (the plane sits r away, so contact starts at theta = 0)
    h = scenario.dt / scenario.substeps
    d = IMPEDANCE
    return f"""<mujoco model="contact_rs link">
  <compiler angle="radian" autolimits="false"/>
  <option timestep="{h!r}" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
    <body name="link">
      <joint name="joint" type="hinge" axis="0 0 1" damping="{c!r}"/>
      <inertial pos="{length!r} 0 0" mass="{tip!r}" diaginertia="{own!r} {own!r} {own!r}"/>
      <geom name="tip" type="sphere" pos="{length!r} 0 0" size="{r}" mass="0"
            contype="0" conaffinity="0"/>
      <body name="accelerometer" pos="{length!r} 0 0">
        <joint name="seismic" type="slide" axis="0 1 0" stiffness="{ms * wc * wc!r}"
               damping="{ms * math.sqrt(2.0) * wc!r}"/>
        <inertial pos="0 0 0" mass="{ms!r}" diaginertia="{spin!r} {spin!r} {spin!r}"/>
      </body>
    </body>
    <geom name="surface" type="plane" pos="0 {r} 0" zaxis="0 -1 0" size="1 1 0.1"
          contype="0" conaffinity="0"/>
  </worldbody>
  <contact>
    <pair geom1="tip" geom2="surface" condim="1" solref="-1 -0" solimp="{d!r} {d!r} 0.001 0.5 2"/>
  </contact>
  <actuator>
    <general name="motor" joint="joint" gainprm="{scenario.amplifier_gain!r}" ctrllimited="false"
             {force}/>
  </actuator>
  <keyframe>
    <key name="start" qpos="{theta0!r} 0" qvel="{omega0!r} 0"/>
  </keyframe>
</mujoco>
"""


def contact_mass(m: Any) -> float:
    """The factor ``m_c = d A + (1 - d) A_approx`` of MuJoCo's direct ``solref`` that makes the
    contact force of ``m`` (a model from :func:`model`) ``k_e x + b_e v``: measured on MuJoCo's
    own constraint at a touching state (``A`` from the constraint's Jacobian and the mass
    matrix, ``A_approx`` from ``efc_R = (1 - d) / d * A_approx``)."""
    data = _mj.MjData(m)
    data.qpos[:] = 0.0
    data.qpos[0] = 1e-9
    _mj.mj_forward(m, data)
    if data.nefc != 1:
        raise RuntimeError(f"expected one contact row at a touching state, got {data.nefc}")
    jac = np.array(data.efc_J).reshape(data.nefc, m.nv)[0].copy()
    minv_j = np.zeros(m.nv)
    _mj.mj_solveM(m, data, minv_j.reshape(1, -1), jac.reshape(1, -1))
    a = float(jac @ minv_j)
    d = float(data.efc_KBIP[0, 2])
    a_approx = float(data.efc_R[0]) * d / (1.0 - d)
    return d * a + (1.0 - d) * a_approx


def model(scenario: Scenario) -> Any:
    """The MuJoCo model (``mujoco.MjModel``) of ``scenario``'s link, motor, accelerometer and
    Kelvin-Voigt surface (see the module's documentation); its keyframe 0 is the initial state.
    Raises the ConfigError ``simulate`` raises for the scenario, or one naming
    ``contact_model`` / ``unilateral`` when the surface has no MuJoCo counterpart."""
    _check(scenario)
    m = _mj.MjModel.from_xml_string(_xml(scenario))
    mc = contact_mass(m)
    m.pair_solref[0] = (-scenario.k_e * mc, -scenario.b_e * mc)
    return m


@dataclass(frozen=True)
class Truth:
    """MuJoCo's true state at a tick, in the built-in plant's terms (see ``Run``'s channels)."""

    theta: float
    omega: float
    alpha: float
    x: float
    f_e: float
    tau_a: float
    in_contact: bool
    a_tip: float


def _force(m: Any, data: Any, f6: np.ndarray) -> float:
    f = 0.0
    for i in range(data.ncon):
        _mj.mj_contactForce(m, data, i, f6)
        f += float(f6[0])
    return f


def _truth(m: Any, data: Any, length: float, wc2: float, f6: np.ndarray) -> Truth:
    theta = float(data.qpos[0])
    return Truth(
        theta=theta,
        omega=float(data.qvel[0]),
        alpha=float(data.qacc[0]),
        x=length * math.sin(theta),
        f_e=_force(m, data, f6),
        tau_a=float(data.actuator_force[0]),
        in_contact=data.ncon > 0,
        # The seismic mass lags the tip by z = -a_tip / wc^2 (the low-pass's output).
        a_tip=-wc2 * float(data.qpos[1]),
    )


def _start(scenario: Scenario, m: Any) -> Any:
    """MjData at the initial state, the accelerometer at rest on the initial acceleration."""
    data = _mj.MjData(m)
    _mj.mj_resetDataKeyframe(m, data, 0)
    _mj.mj_forward(m, data)
    wc = 2.0 * math.pi * scenario.accelerometer_bandwidth_hz
    data.qpos[1] = -scenario.link_length * float(data.qacc[0]) / wc**2
    _mj.mj_forward(m, data)
    return data


@dataclass(frozen=True)
class Impact:
    """One free impact: the time with a positive contact force, the speed the tip leaves with
    (m/s, positive away from the surface) and the peak force (N)."""

    contact_time: float
    exit_speed: float
    peak_force: float


def kelvin_voigt_impact(k_e: float, b_e: float, mass: float, speed: float) -> Impact:
    """The closed form of a mass ``mass`` hitting the unilateral Kelvin-Voigt surface of eq. (2)
    at ``speed`` with no other force (underdamped: damping ratio below 1): the force
    ``k_e x + b_e x'`` is positive for ``(pi - 2 asin(zeta)) / w_d``, then the tip leaves with its
    speed at that instant."""
    wn = math.sqrt(k_e / mass)
    zeta = b_e / (2.0 * math.sqrt(k_e * mass))
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"the closed form needs a damping ratio in [0, 1), got {zeta}")
    wd = wn * math.sqrt(1.0 - zeta**2)
    tc = (math.pi - 2.0 * math.asin(zeta)) / wd
    sigma = zeta * wn

    def state(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e = np.exp(-sigma * t)
        x = speed / wd * e * np.sin(wd * t)
        v = speed * e * (np.cos(wd * t) - sigma / wd * np.sin(wd * t))
        return x, v

    t = np.linspace(0.0, tc, 20001)
    x, v = state(t)
    _, v_end = state(np.array([tc]))
    return Impact(tc, float(-v_end[0]), float(np.max(k_e * x + b_e * v)))


def free_impact(scenario: Scenario) -> Impact:
    """The free impact on :func:`model` of ``scenario``: no torque, the tip arriving at
    ``initial_speed``; the contact force is sampled at every MuJoCo step and its start and end
    interpolated between steps (the start from the penetration's zero crossing)."""
    m = model(scenario)
    data = _start(scenario, m)
    length = scenario.link_length
    f6 = np.zeros(6)
    h = float(m.opt.timestep)
    prev_x, prev_f, prev_t = length * math.sin(float(data.qpos[0])), 0.0, 0.0
    before = 0.0  # the force a step before prev_f
    onset = end = None
    peak = 0.0
    # Long enough for the slowest contact of the range (1e3 N/m and a gram-scale tip: ms).
    limit = int(round((scenario.gap / scenario.initial_speed + 0.2) / h))
    for _ in range(limit):
        _mj.mj_step(m, data)
        _mj.mj_forward(m, data)
        t = float(data.time)
        x = length * math.sin(float(data.qpos[0]))
        f = _force(m, data, f6)
        if onset is None and x >= 0.0 > prev_x:
            onset = prev_t + h * (-prev_x) / (x - prev_x)
        peak = max(peak, f)
        if onset is not None and prev_f > 0.0 and f <= 0.0:
            # MuJoCo clamps the force at zero: the zero crossing is extrapolated from the last
            # two positive samples (the force falls smoothly there), within this step.
            fall = before - prev_f
            end = prev_t + (min(h, h * prev_f / fall) if fall > 0.0 else h)
            break
        before = prev_f
        prev_x, prev_f, prev_t = x, f, t
    if onset is None or end is None:
        raise RuntimeError("the tip did not hit and leave the surface within the run")
    return Impact(end - onset, float(data.qvel[0]) * -length, peak)
