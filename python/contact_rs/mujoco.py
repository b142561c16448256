"""MuJoCo as the plant: the scenario's link, motor and surface as a MuJoCo model, and the
closed loop with MuJoCo stepping the mechanics, :class:`contact_rs.Sensors` measuring its true
state and :class:`contact_rs.Controller` commanding.

>>> import contact_rs as cr
>>> from contact_rs import mujoco as crm
>>> run = crm.simulate(cr.Scenario.paper("steel", "accel_velocity"))
>>> run.info["plant"], run.metrics["verdict"]
('mujoco', 'settled')

Needs the ``mujoco`` extra (``pip install './python[mujoco]'`` from the clone: MuJoCo 4.x from
PyPI).

The model (:func:`model`):

- The link of eq. (1) in the tip coordinate ``x = l theta`` (eq. (1) over ``l``): a slide
  joint along the surface's normal carrying the tip mass ``J / l^2``, the joint friction as
  its damping ``c / l^2``, no gravity (the scenario has none). This is the paper's linear
  geometry, as the built-in plant's: a hinge against a plane would bound the penetration by
  ``l sin(theta) <= l``, which a diverging loop reaches (its force would stop near ``k_e l``).
- The motor: a MuJoCo actuator with the amplifier's gain and the torque limit as its force
  range, acting through the lever arm ``l`` (gear ``1 / l``); the torque disturbance ``tau_n``
  of eq. (1) enters as an applied force ``-tau_n / l``.
- The surface of eq. (2): a plane touching the tip at ``x = 0``; the tip starts at
  ``x = -gap`` moving at ``initial_speed`` (the model's keyframe 0).
- The contact: frictionless (``condim=1``) with MuJoCo's direct ``solref = (-K, -B)``. MuJoCo's
  contact force is ``f = (a_ref - a_0) / (A + R)``, with ``a_ref = (B v + K x) / d`` for a
  constant impedance ``d`` (``solimp``), the unforced acceleration ``a_0`` of the contact, its
  inverse effective mass ``A`` and the regularisation ``R = (1 - d) / d * A_approx``
  (``A_approx`` from MuJoCo's body weights, a third of ``A`` here). So ``K = k_e * s_c`` and
  ``B = b_e * s_c`` with ``s_c = d A + (1 - d) A_approx`` give ``f = k_e x + b_e v`` (eq. (2),
  unilateral: MuJoCo never pulls) up to ``d a_0 / (A + R)``, the part of the motor's push that
  the contact passes on at once as a rigid constraint would. ``d`` is MuJoCo's least impedance
  (``mujoco.mjMINIMP`` = 1e-4), which keeps that part below 4e-4 of the push.
- The accelerometer: a seismic mass (1e-6 of the tip mass) on a slide joint on the tip, tuned
  as the scenario's second-order Butterworth low-pass, so MuJoCo integrates the band-limited
  tip acceleration with the mechanics, as the built-in plant integrates its filter; its
  deflection is handed to :meth:`Sensors.measure` as ``a_tip``.
- Integration: RK4 with the timestep ``dt / substeps``; MuJoCo's automatic reset is off, so a
  diverging loop runs on until the controller faults on it, as on the built-in plant.

A Hunt-Crossley surface or a surface that can pull (``unilateral=False``) has no MuJoCo
counterpart: :func:`model` raises :class:`contact_rs.ConfigError` naming the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from os import PathLike
from typing import Any

import numpy as np

try:
    import mujoco as _mj  # type: ignore[import-untyped, unused-ignore]
except ImportError as _e:  # pragma: no cover - exercised in a child process by the tests
    raise ImportError(
        "contact_rs.mujoco needs MuJoCo: install the 'mujoco' extra "
        "(pip install 'contact_rs[mujoco]'; from the clone pip install './python[mujoco]')"
    ) from _e

from . import _contact_rs
from ._contact_rs import ConfigError, Controller, Run, Scenario, Sensors

__all__ = [
    "IMPEDANCE",
    "SEISMIC_MASS",
    "Impact",
    "solref_scale",
    "free_impact",
    "kelvin_voigt_impact",
    "model",
    "simulate",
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


def _xml(scenario: Scenario, impedance: float) -> str:
    j, length, c = scenario.inertia, scenario.link_length, scenario.friction
    # Eq. (1) in the tip coordinate x = l theta: J / l^2 of mass (the seismic mass's share
    # included), the friction c / l^2, the motor's torque through the lever arm l.
    m = j / length**2
    ms = SEISMIC_MASS * m
    tip = m - ms
    spin = ms * 1e-6  # the bodies' own rotational inertia (MuJoCo needs one; nothing turns)
    wc = 2.0 * math.pi * scenario.accelerometer_bandwidth_hz
    limit = scenario.torque_limit
    force = (
        f'forcelimited="true" forcerange="{-limit!r} {limit!r}"'
        if math.isfinite(limit)
        else 'forcelimited="false"'
    )
    r = 1e-3  # the tip sphere's radius (the plane sits r away, so contact starts at x = 0)
    h = scenario.dt / scenario.substeps
    d = impedance
    return f"""<mujoco model="contact_rs link">
  <compiler angle="radian" autolimits="false"/>
  <option timestep="{h!r}" integrator="RK4" gravity="0 0 0">
    <!-- A loop that diverges runs on to overflow, as on the built-in plant (where the
         controller faults on it), rather than restarting from the initial state. -->
    <flag autoreset="disable"/>
  </option>
  <worldbody>
    <body name="link">
      <joint name="joint" type="slide" axis="0 1 0" damping="{c / length**2!r}"/>
      <inertial pos="0 0 0" mass="{tip!r}" diaginertia="{spin!r} {spin!r} {spin!r}"/>
      <geom name="tip" type="sphere" size="{r}" mass="0" contype="0" conaffinity="0"/>
      <body name="accelerometer">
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
    <general name="motor" joint="joint" gear="{1.0 / length!r}"
             gainprm="{scenario.amplifier_gain!r}" ctrllimited="false" {force}/>
  </actuator>
  <keyframe>
    <key name="start" qpos="{-scenario.gap!r} 0" qvel="{scenario.initial_speed!r} 0"/>
  </keyframe>
</mujoco>
"""


def solref_scale(m: Any) -> float:
    """The scale ``s_c = d A + (1 - d) A_approx`` of MuJoCo's direct ``solref`` that makes the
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


def model(scenario: Scenario, *, impedance: float = IMPEDANCE) -> Any:
    """The MuJoCo model (``mujoco.MjModel``) of ``scenario``'s link, motor, accelerometer and
    Kelvin-Voigt surface (see the module's documentation); its keyframe 0 is the initial state.
    ``impedance``: the contact's ``d`` (MuJoCo's least by default; a larger one passes more of
    the motor's push on at once). Raises the ConfigError ``simulate`` raises for the scenario,
    or one naming ``contact_model`` / ``unilateral`` when the surface has no MuJoCo
    counterpart, or ``impedance`` outside MuJoCo's range."""
    _check(scenario)
    lo, hi = float(_mj.mjMINIMP), float(_mj.mjMAXIMP)
    if not (isinstance(impedance, int | float) and lo <= impedance <= hi):
        err = ConfigError(f"impedance = {impedance!r}: must be a number in [{lo}, {hi}]")
        err.field, err.value = "impedance", impedance
        raise err
    m = _mj.MjModel.from_xml_string(_xml(scenario, float(impedance)))
    mc = solref_scale(m)
    m.pair_solref[0] = (-scenario.k_e * mc, -scenario.b_e * mc)
    return m


@dataclass(frozen=True)
class _Truth:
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


def _truth(m: Any, data: Any, length: float, wc2: float, f6: np.ndarray) -> _Truth:
    x = float(data.qpos[0])
    return _Truth(
        theta=x / length,
        omega=float(data.qvel[0]) / length,
        alpha=float(data.qacc[0]) / length,
        x=x,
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
    data.qpos[1] = -float(data.qacc[0]) / wc**2
    _mj.mj_forward(m, data)
    return data


def _disturbance(scenario: Scenario, t: float) -> float:
    start, duration = scenario.disturbance_start, scenario.disturbance_duration
    amplitude = scenario.disturbance_amplitude
    if start is None or duration is None or amplitude is None:
        return 0.0
    return float(amplitude) if start <= t < start + duration else 0.0


_FLOATS = (
    "position",
    "velocity",
    "acceleration",
    "force",
    "command",
    "theta",
    "omega",
    "alpha",
    "x",
    "f_e",
    "tau_a",
)


def simulate(
    scenario: Scenario,
    record: str | PathLike[str] | None = None,
    *,
    impedance: float = IMPEDANCE,
) -> Run:
    """Runs ``scenario`` with MuJoCo as the plant: every control period, the scenario's
    :class:`Sensors` read MuJoCo's true state, the scenario's :class:`Controller` commands, and
    MuJoCo integrates ``substeps`` RK4 steps with the command held. The result is the ``Run``
    ``contact_rs.simulate`` returns (metrics, events and the MCAP recording with ``record``,
    from the same Rust code; the energy terms are None), with ``info["plant"] == "mujoco"``,
    MuJoCo's version, its contact parameters and the counts of the warnings it raised
    (``mujoco_warnings``: a diverging loop's overflow) in ``info``. ``impedance``: see
    :func:`model`."""
    m = model(scenario, impedance=impedance)
    sensors, controller = Sensors(scenario), Controller(scenario)
    # MuJoCo's warnings (a diverging loop's overflow) go to info, not to stderr and a log file
    # in the working directory.
    messages: list[str] = []
    previous = _mj.get_mju_user_warning()
    _mj.set_mju_user_warning(messages.append)
    try:
        return _loop(scenario, m, sensors, controller, impedance, messages, record)
    finally:
        _mj.set_mju_user_warning(previous)


def _loop(
    scenario: Scenario,
    m: Any,
    sensors: Sensors,
    controller: Controller,
    impedance: float,
    messages: list[str],
    record: str | PathLike[str] | None,
) -> Run:
    data = _start(scenario, m)
    dt, substeps, length = scenario.dt, scenario.substeps, scenario.link_length
    wc2 = (2.0 * math.pi * scenario.accelerometer_bandwidth_hz) ** 2
    n = round(scenario.duration / dt)
    ticks = {name: np.empty(n) for name in _FLOATS}
    contact = np.empty(n, dtype=bool)
    cols = [ticks[name] for name in _FLOATS]
    f6 = np.zeros(6)
    step, forward = _mj.mj_step, _mj.mj_forward
    for k in range(n):
        s = _truth(m, data, length, wc2, f6)
        meas = sensors.measure(s.theta, s.omega, s.alpha, s.f_e, a_tip=s.a_tip)
        out = controller.update(meas.position, meas.velocity, meas.acceleration, meas.force)
        command = out.command
        for col, v in zip(
            cols,
            (
                meas.position,
                meas.velocity,
                meas.acceleration,
                meas.force,
                command,
                s.theta,
                s.omega,
                s.alpha,
                s.x,
                s.f_e,
                s.tau_a,
            ),
        ):
            col[k] = v
        contact[k] = s.in_contact
        # The controller never commands NaN (a fault commands zero); MuJoCo would reset on it.
        data.ctrl[0] = command if math.isfinite(command) else 0.0
        data.qfrc_applied[0] = -_disturbance(scenario, k * dt) / length
        step(m, data, substeps)
        forward(m, data)
    ticks_arg: dict[str, Any] = dict(ticks)
    ticks_arg["in_contact"] = contact
    warnings = {
        _mj.mjtWarning(i).name: int(w.number) for i, w in enumerate(data.warning) if w.number
    }
    info = {
        "mujoco_version": _mj.__version__,
        "mujoco_warnings": warnings,
        "mujoco_first_warning": messages[0] if messages else None,
        "timestep": float(m.opt.timestep),
        "impedance": float(impedance),
        "solref": tuple(float(x) for x in m.pair_solref[0][:2]),
        "solref_scale": solref_scale(m),
    }
    return _contact_rs.external_run(
        scenario,
        ticks_arg,
        plant="mujoco",
        info=info,
        record=None if record is None else str(record),
    )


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
    f6 = np.zeros(6)
    h = float(m.opt.timestep)
    prev_x, prev_f, prev_t = float(data.qpos[0]), 0.0, 0.0
    before = 0.0  # the force a step before prev_f
    onset = end = None
    peak = 0.0
    # Long enough for the slowest contact of the range (1e3 N/m and a gram-scale tip: ms).
    limit = int(round((scenario.gap / scenario.initial_speed + 0.2) / h))
    for _ in range(limit):
        _mj.mj_step(m, data)
        _mj.mj_forward(m, data)
        t = float(data.time)
        x = float(data.qpos[0])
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
    return Impact(end - onset, -float(data.qvel[0]), peak)
