"""Benchmark: a parameter sweep with `contact_rs.sweep` against the same
closed loop hand-vectorised in numpy over the batch - what a user would write instead.

The numpy loop is the model of contact-core, written out for a batch of runs:
- plant: the link of eq. (1), J theta'' = tau_a - l f_e - c theta', against the unilateral
  Kelvin-Voigt surface of eq. (2), integrated with `substeps` RK4 sub-steps per 1 ms period
  (zero-order hold on the command), plus the tip accelerometer's 2nd-order Butterworth low-pass
  and its quantisation; sensors f_f = k_s f_e, tachometer, accelerometer in joint units.
- controller: the Tustin designs of G_f, G_a, G_v, G_p (taken from `contact_rs.tustin`) run as
  DF2T filters; the switches K1-K3 of Fig. 2 with the mode machine (contact at f_f >= epsilon,
  contact loss after the dwell), bumpless switching of G_f and G_p, the eq. (9) cascade.
What it leaves out (so it is, if anything, faster than an exact copy): locating the contact
instant inside a sub-step, the located force peak, the energy integrals, noise, command limits
and the metrics other than the peak force.

Checked first: on a few runs the numpy peak force agrees with contact_rs within a few percent.

    python benches/python/sweep_vs_numpy.py [--batch 64] [--duration 1.0]
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from typing import Any

import numpy as np

import contact_rs as cr


def params(scenarios: list[cr.Scenario]) -> dict[str, Any]:
    """Per-run parameters as arrays (batch axis first)."""
    a = lambda name: np.array([getattr(s, name) for s in scenarios], dtype=float)  # noqa: E731
    p: dict[str, Any] = {n: a(n) for n in ["k_e", "b_e", "inertia", "link_length", "friction", "force_gain",
                                          "tachometer_gain", "accelerometer_gain", "accelerometer_bandwidth_hz",
                                          "accelerometer_resolution", "amplifier_gain", "gap", "initial_speed",
                                          "approach_speed", "f_d", "epsilon", "loss_threshold", "loss_dwell"]}
    s0 = scenarios[0]
    for law in ["g_f", "g_a", "g_v", "g_p"]:
        bs, as_ = [], []
        for s in scenarios:
            num, den = getattr(s, law)
            b, a_ = cr.tustin(num, den, s.dt, s.prewarp_hz)
            # Powers of z^-1: a lower order pads with zeros at the end.
            bs.append(np.pad(b, (0, 3 - len(b))))
            as_.append(np.pad(a_, (0, 3 - len(a_))))
        p[law] = (np.array(bs), np.array(as_))
    p["dt"], p["substeps"], p["ticks"] = s0.dt, s0.substeps, round(s0.duration / s0.dt)
    p["feedback"], p["cascade"] = s0.feedback, s0.topology == "cascade"
    return p


class DF2T:
    """A batch of second-order DF2T filters (lfilter's operation order)."""

    def __init__(self, ba: tuple[np.ndarray, np.ndarray]) -> None:
        b, a = ba
        self.b0, self.b1, self.b2 = b[:, 0], b[:, 1], b[:, 2]
        self.a1, self.a2 = a[:, 1], a[:, 2]
        self.s1 = np.zeros(len(b))
        self.s2 = np.zeros(len(b))

    def process(self, x: np.ndarray) -> np.ndarray:
        y = self.b0 * x + self.s1
        self.s1 = self.b1 * x - self.a1 * y + self.s2
        self.s2 = self.b2 * x - self.a2 * y
        return y


def simulate_numpy(p: dict[str, Any]) -> np.ndarray:
    """Runs the batch; returns the peak sensed force of each run."""
    n = len(p["k_e"])
    dt, m = p["dt"], p["substeps"]
    h = dt / m
    l, J, c = p["link_length"], p["inertia"], p["friction"]
    k, b = p["k_e"], p["b_e"]
    wc = 2 * math.pi * p["accelerometer_bandwidth_hz"]
    res = p["accelerometer_resolution"]
    theta = -p["gap"] / l
    omega = p["initial_speed"] / l
    y = np.zeros(n)  # accelerometer low-pass output (tip acceleration, m/s^2) and its rate
    yd = np.zeros(n)
    g_f, g_a, g_v, g_p = (DF2T(p[law]) for law in ("g_f", "g_a", "g_v", "g_p"))
    omega_app = p["approach_speed"] / l
    v_ref = omega_app * p["tachometer_gain"]
    loss_ticks = np.round(p["loss_dwell"] / dt)
    contact = np.zeros(n, dtype=bool)
    below = np.zeros(n)
    theta_ref = theta.copy()
    last_cmd = np.zeros(n)
    integral_only = p["feedback"] == "integral"
    velocity_only = p["feedback"] == "velocity"
    peak = np.zeros(n)
    force = np.zeros(n)
    first = True

    def deriv(th: np.ndarray, om: np.ndarray, yy: np.ndarray, yyd: np.ndarray, tau: np.ndarray):
        x = l * th
        f = np.where(x >= 0, np.maximum(k * x + b * l * om, 0.0), 0.0)
        alpha = (tau - l * f - c * om) / J
        return om, alpha, yyd, wc * wc * (l * alpha - yy) - math.sqrt(2) * wc * yyd

    for _ in range(p["ticks"]):
        # Read the state.
        f_f = p["force_gain"] * force
        a_tip = np.round(y / res) * res if np.all(res > 0) else y
        acc = p["accelerometer_gain"] * a_tip / l
        vel = p["tachometer_gain"] * omega
        pos = theta
        np.maximum(peak, f_f, out=peak)
        # Mode machine: Free -> contact at epsilon; contact -> Free after the loss dwell.
        below = np.where(contact & (f_f < p["loss_threshold"]), below + 1, 0)
        lost = contact & (below > loss_ticks)
        touched = ~contact & (f_f >= p["epsilon"])
        contact = (contact & ~lost) | touched
        below = np.where(lost | touched, 0, below)
        free = ~contact
        if integral_only and lost.any():
            for law in (g_a, g_v):
                law.s1 = np.where(lost, 0.0, law.s1)
                law.s2 = np.where(lost, 0.0, law.s2)
        # Feedback chain (K3): on in free motion, and in contact unless integral only.
        k3 = free | (not integral_only)
        u_v = g_v.process(np.where(free, v_ref - vel, -vel))
        if velocity_only:
            u_fb = u_v
        elif p["cascade"]:
            u_fb = g_a.process(u_v - acc)
        else:
            u_fb = u_v + g_a.process(-acc)
        u_fb = np.where(k3, u_fb, 0.0)
        # K1: force law, bumpless at the switch (the integrator takes up the command).
        if touched.any():
            g_f.s1 = np.where(touched, last_cmd - u_fb - g_f.b0 * (p["f_d"] - f_f), g_f.s1)
        u_f = g_f.process(p["f_d"] - f_f)
        # K2: position law of free motion; the reference advances at the approach speed.
        if first:
            theta_ref = pos.copy()
            first = False
        else:
            theta_ref = np.where(free & ~lost, theta_ref + omega_app * dt, pos)
        g_p0 = g_p.b0
        theta_ref = np.where(lost, pos + (last_cmd - u_fb) / g_p0, theta_ref)
        u_p = g_p.process(theta_ref - pos)
        cmd = np.where(contact, u_f, 0.0) + np.where(free, u_p, 0.0) + u_fb
        last_cmd = cmd
        # Write the command and integrate one period with RK4 sub-steps (ZOH).
        tau = p["amplifier_gain"] * cmd
        for _ in range(m):
            k1 = deriv(theta, omega, y, yd, tau)
            k2 = deriv(theta + h / 2 * k1[0], omega + h / 2 * k1[1], y + h / 2 * k1[2], yd + h / 2 * k1[3], tau)
            k3_ = deriv(theta + h / 2 * k2[0], omega + h / 2 * k2[1], y + h / 2 * k2[2], yd + h / 2 * k2[3], tau)
            k4 = deriv(theta + h * k3_[0], omega + h * k3_[1], y + h * k3_[2], yd + h * k3_[3], tau)
            theta = theta + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3_[0] + k4[0])
            omega = omega + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3_[1] + k4[1])
            y = y + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3_[2] + k4[2])
            yd = yd + h / 6 * (k1[3] + 2 * k2[3] + 2 * k3_[3] + k4[3])
        x = l * theta
        force = np.where(x >= 0, np.maximum(k * x + b * l * omega, 0.0), 0.0)
    return peak


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=64, help="runs in the sweep (k_e x b_e grid)")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated seconds per run")
    ap.add_argument("--feedback", default="accel_velocity")
    args = ap.parse_args()

    base = cr.Scenario.paper("cardboard", args.feedback, duration=args.duration)
    side = max(1, round(math.sqrt(args.batch)))
    k_e = list(np.geomspace(5e4, 2e5, side))
    b_e = list(np.linspace(10.0, 40.0, max(1, args.batch // side)))
    grid = {"k_e": k_e, "b_e": b_e}
    scenarios = [base.replace(k_e=float(k), b_e=float(bb)) for k, bb in itertools.product(k_e, b_e)]
    n = len(scenarios)

    # Honesty check: the two loops agree on the peak force of a few runs.
    check = [scenarios[0], scenarios[n // 2], scenarios[-1]]
    ref = [cr.simulate(s).metrics["peak_force"] for s in check]
    mine = simulate_numpy(params(check))
    for s, r, v in zip(check, ref, mine):
        print(f"check k_e={s.k_e:9.0f} b_e={s.b_e:5.1f}: peak force contact_rs {r:.4f} N, numpy {v:.4f} N ({100 * (v / r - 1):+.2f} %)")

    t0 = time.perf_counter()
    simulate_numpy(params(scenarios))
    t_np = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = cr.sweep(base, grid)
    t_rs = time.perf_counter() - t0
    assert len(res) == n
    sim_s = n * args.duration
    print(f"{n} runs x {args.duration} s, feedback {args.feedback}, {base.substeps} sub-steps")
    print(f"numpy (vectorised over the batch): {t_np:8.3f} s  {n / t_np:9.1f} runs/s  {sim_s / t_np:9.1f} simulated s/s")
    print(f"contact_rs.sweep (all cores)     : {t_rs:8.3f} s  {n / t_rs:9.1f} runs/s  {sim_s / t_rs:9.1f} simulated s/s")
    print(f"ratio: contact_rs is {t_np / t_rs:.1f}x faster")


if __name__ == "__main__":
    main()
