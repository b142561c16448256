"""Benchmark: a parameter sweep with `contact_rs.sweep` against the same closed loop
hand-vectorised in numpy over the batch - what a user would write instead.

The numpy loop is the model of contact-core, written out for a batch of runs:
- plant: the link of eq. (1), J theta'' = tau_a - l f_e - c theta', against the unilateral
  Kelvin-Voigt surface of eq. (2), with the tip accelerometer's 2nd-order Butterworth low-pass
  and its quantisation; sensors f_f = k_s f_e, tachometer, accelerometer in joint units. It is
  integrated with the plant's own scheme: `substeps` classical RK4 sub-steps per 1 ms period
  (zero-order hold on the command), each sub-step on one side of the surface, and where a
  sub-step leaves its side the crossing is located (Illinois regula falsi on the RK4 step
  length, on the subset of runs that crossed) and the rest of the sub-step integrated on the
  other side. The constants are folded as contact-core folds them (`k_e l`, `l / J`, ...).
- controller: the Tustin designs of G_f, G_a, G_v, G_p (taken from `contact_rs.tustin`) run as
  DF2T filters; the switches K1-K3 of Fig. 2 with the mode machine (contact at f_f >= epsilon,
  contact loss after the dwell), bumpless switching of G_f and G_p, the eq. (9) cascade.
What it leaves out (so it is, if anything, faster than an exact copy): a second crossing inside
one sub-step, the quiet-period maps (contact-core takes a period with no crossing and no clamp as
one precomputed map of the same sub-steps; a vectorised loop would have to split the batch every
period), the located force peak between sub-steps, the energy integrals, noise, command limits
and the metrics other than the peak force.

`--peer plain` is a cheaper, less faithful peer: the same RK4 sub-steps without the crossing
search (each RK4 stage takes the force law of the side its own theta is on), as a user in a hurry
would write it; it smears the jump of eq. (2) at x = 0 across a sub-step.

Checked first, on three runs of the grid: the sensed force of each peer against contact_rs's,
tick by tick (the RK4 peer follows it to rounding on most runs).

Both sides are timed in one process, pair by pair (numpy then contact_rs), with the wall clock
and the process CPU time: on a shared machine the CPU time of each side is the steadier figure
(the wall clock counts the time other processes and the hypervisor took), and the CPU ratio is
the per-core speed-up (contact_rs's CPU time sums its threads).

    python benches/python/sweep_vs_numpy.py [--batch 2000 10000] [--duration 0.5]
        [--surface steel] [--peer rk4 plain] [--repeats 2] [--threads N]"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import time
from typing import Any

import contact_rs as cr
import numpy as np
from contact_rs.cli import at_least, positive_seconds


def params(scenarios: list[cr.Scenario]) -> dict[str, Any]:
    """Per-run parameters as arrays (batch axis first)."""
    a = lambda name: np.array([getattr(s, name) for s in scenarios], dtype=float)  # noqa: E731
    p: dict[str, Any] = {
        n: a(n)
        for n in [
            "k_e",
            "b_e",
            "inertia",
            "link_length",
            "friction",
            "force_gain",
            "tachometer_gain",
            "accelerometer_gain",
            "accelerometer_bandwidth_hz",
            "accelerometer_resolution",
            "amplifier_gain",
            "gap",
            "initial_speed",
            "approach_speed",
            "f_d",
            "epsilon",
            "loss_threshold",
            "loss_dwell",
        ]
    }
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


# The plant's crossing search: Illinois regula falsi with a bisection fallback, stopped at
# `8 eps h` like contact-core's (iteration bound as there).
ROOT_ITERS = 60


class Plant:
    """The batch's constants in contact-core's folded form (`k_e l`, `l / J`, ...), so both
    loops evaluate the same expressions; `take(i)` is the constants of a subset of runs."""

    def __init__(self, c: dict[str, np.ndarray]) -> None:
        self.c = c

    @classmethod
    def of(cls, p: dict[str, Any]) -> Plant:
        l, J = p["link_length"], p["inertia"]
        wc = 2 * math.pi * p["accelerometer_bandwidth_hz"]
        return cls(
            {
                "kl": p["k_e"] * l,
                "bl": p["b_e"] * l,
                "l_j": l / J,
                "c_j": p["friction"] / J,
                "l_wc2": l * wc * wc,
                "wc2": wc * wc,
                "s2wc": math.sqrt(2) * wc,
            }
        )

    def take(self, i: np.ndarray) -> Plant:
        return Plant({k: v[i] for k, v in self.c.items()})

    def rk4(
        self, z: tuple[np.ndarray, ...], a0: np.ndarray, side: np.ndarray | None, h: Any
    ) -> tuple[np.ndarray, ...]:
        """One classical RK4 step of length `h` (scalar or per run) of the motion
        `z = (theta, omega, y, y')` on the side `side` of the boundary (the force law of the
        contact side, clamped at >= 0, or zero), as contact-core's sub-step; with `side` None,
        each stage takes the side its own theta is on (no crossing search: the plain peer)."""
        c = self.c

        def deriv(
            th: np.ndarray, om: np.ndarray, yy: np.ndarray, yyd: np.ndarray
        ) -> tuple[np.ndarray, ...]:
            on = th >= 0 if side is None else side
            f = np.where(on, np.maximum(c["kl"] * th + c["bl"] * om, 0.0), 0.0)
            alpha = a0 - c["l_j"] * f - c["c_j"] * om
            return om, alpha, yyd, c["l_wc2"] * alpha - c["wc2"] * yy - c["s2wc"] * yyd

        half = h / 2
        k1 = deriv(*z)
        k2 = deriv(*(zi + half * ki for zi, ki in zip(z, k1)))
        k3 = deriv(*(zi + half * ki for zi, ki in zip(z, k2)))
        k4 = deriv(*(zi + h * ki for zi, ki in zip(z, k3)))
        sixth = h / 6
        return tuple(
            zi + sixth * (a + 2 * (b + c_) + d) for zi, a, b, c_, d in zip(z, k1, k2, k3, k4)
        )

    def substep(
        self, z: tuple[np.ndarray, ...], a0: np.ndarray, side: np.ndarray, h: float
    ) -> tuple[np.ndarray, ...]:
        """One sub-step with contact-core's crossing treatment, vectorised: the runs whose
        trial step leaves their side get the crossing located (regula falsi on the RK4 step
        length, on that subset only) and the rest of the sub-step integrated on the other
        side; `side` is updated in place. (contact-core also handles a second crossing inside
        the same sub-step; here the remainder stays on the new side.)"""
        trial = self.rk4(z, a0, side, h)
        crossed = np.where(side, trial[0], -trial[0]) < 0
        if not crossed.any():
            return trial
        i = np.flatnonzero(crossed)
        sub, s0, sd, a = self.take(i), tuple(zi[i] for zi in z), side[i], a0[i]
        lo, hi = np.zeros(len(i)), np.full(len(i), h)
        d_lo = np.maximum(np.where(sd, s0[0], -s0[0]), 0.0)
        d_hi = np.where(sd, trial[0][i], -trial[0][i])
        s_hi = tuple(t[i] for t in trial)
        last = np.zeros(len(i), dtype=np.int8)
        tol = h * np.finfo(float).eps * 8
        for _ in range(ROOT_ITERS):
            run = hi - lo > tol
            if not run.any():
                break
            with np.errstate(invalid="ignore", divide="ignore"):
                t = lo + (hi - lo) * d_lo / (d_lo - d_hi)
            t = np.where((t > lo) & (t < hi), t, (lo + hi) / 2)
            st = sub.rk4(s0, a, sd, t)
            d = np.where(sd, st[0], -st[0])
            neg = run & (d <= 0)
            pos = run & ~neg
            hi, lo = np.where(neg, t, hi), np.where(pos, t, lo)
            d_lo = np.where(neg & (last == -1), d_lo / 2, np.where(pos, d, d_lo))
            d_hi = np.where(pos & (last == 1), d_hi / 2, np.where(neg, np.minimum(d, 0.0), d_hi))
            s_hi = tuple(np.where(neg, a_, b_) for a_, b_ in zip(st, s_hi))
            last = np.where(neg, -1, np.where(pos, 1, last)).astype(np.int8)
        sd = ~sd
        side[i] = sd
        rest = sub.rk4(s_hi, a, sd, h - hi)
        out = tuple(t.copy() for t in trial)
        for o, r in zip(out, rest):
            o[i] = r
        return out


def simulate_numpy(p: dict[str, Any], trace: bool = False, locate: bool = True) -> np.ndarray:
    """Runs the batch; returns the peak sensed force of each run (or, with `trace`, the sensed
    force of every run at every tick, shape ticks x runs). `locate=False` is the plain peer:
    the same RK4 sub-steps without the crossing search."""
    n = len(p["k_e"])
    dt, m = p["dt"], p["substeps"]
    h = dt / m
    l, J = p["link_length"], p["inertia"]
    k, b = p["k_e"], p["b_e"]
    plant = Plant.of(p)
    res = p["accelerometer_resolution"]
    theta = -p["gap"] / l
    omega = p["initial_speed"] / l
    side = l * theta >= 0  # the side of the boundary each run's sub-steps integrate
    # Accelerometer low-pass output (tip acceleration, m/s^2), started at rest on the initial
    # acceleration as the plant does, and its rate.
    y = l * (-(p["friction"] / J) * omega)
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
    forces = []
    first = True

    for _ in range(p["ticks"]):
        # Read the state.
        f_f = p["force_gain"] * force
        if trace:
            forces.append(f_f)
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
        # Write the command and integrate one period: `substeps` RK4 sub-steps (ZOH).
        a0 = p["amplifier_gain"] * cmd / J
        z = (theta, omega, y, yd)
        for _ in range(m):
            z = plant.substep(z, a0, side, h) if locate else plant.rk4(z, a0, None, h)
        theta, omega, y, yd = z
        x = l * theta
        force = np.where(x >= 0, np.maximum(k * x + b * l * omega, 0.0), 0.0)
    return np.array(forces) if trace else peak


def cpu_stat() -> list[int]:
    """The machine's cumulative CPU counters (`/proc/stat`: user nice system idle iowait irq
    softirq steal), or an empty list where there is no /proc."""
    try:
        with open("/proc/stat") as f:
            return [int(v) for v in f.readline().split()[1:9]]
    except OSError:
        return []


def machine(before: list[int], after: list[int]) -> str:
    """Load average and the share of busy, stolen and idle CPU time between two readings."""
    load = "load average " + " ".join(f"{x:.1f}" for x in os.getloadavg())
    if not before or not after:
        return load
    d = [a - b for a, b in zip(after, before)]
    total = sum(d) or 1
    busy = d[0] + d[1] + d[2] + d[5] + d[6]
    return f"{load}; busy {100 * busy / total:.0f} %, steal {100 * d[7] / total:.0f} %, idle {100 * (d[3] + d[4]) / total:.0f} %"


def timed(f: Any) -> tuple[float, float]:
    """Wall-clock and process CPU time (all threads) of `f()`, s."""
    w, c = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - w, time.process_time() - c


def scenarios_of(base: cr.Scenario, batch: int) -> tuple[dict[str, list[float]], list[cr.Scenario]]:
    """A stiffness x damping grid of about `batch` runs around `base`'s surface (k_e from 0.5x
    to 2x, b_e from 0.5x to 2x), as the sweep's grid and as the scenarios it expands to."""
    side = max(1, round(math.sqrt(batch)))
    k_e = [float(v) for v in np.geomspace(0.5, 2.0, side) * base.k_e]
    b_e = [float(v) for v in np.linspace(0.5, 2.0, max(1, batch // side)) * base.b_e]
    grid = {"k_e": k_e, "b_e": b_e}
    return grid, [base.replace(k_e=k, b_e=bb) for k, bb in itertools.product(k_e, b_e)]


def check(base: cr.Scenario) -> None:
    """Honesty check: on three runs of the grid the numpy sensed force follows contact_rs's
    tick for tick (largest difference over the run, against the peak force)."""
    _, scen = scenarios_of(base, 100)
    picks = [scen[0], scen[len(scen) // 2], scen[-1]]
    for locate in (True, False):
        mine = simulate_numpy(params(picks), trace=True, locate=locate)
        for j, s in enumerate(picks):
            ref = cr.simulate(s)
            peak = float(np.max(ref.force))
            dev = float(np.max(np.abs(mine[:, j] - ref.force)))
            print(
                f"check {'numpy RK4' if locate else 'plain peer'}, k_e={s.k_e:9.1f} b_e={s.b_e:5.2f}: peak force contact_rs {peak:.4f} N, "
                f"numpy {np.max(mine[:, j]):.4f} N; largest force difference over the run {dev:.1e} N ({100 * dev / peak:.2g} % of the peak)"
            )


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--batch",
        type=at_least(1),
        nargs="+",
        default=[2000, 10000],
        help="runs per sweep (k_e x b_e grid)",
    )
    ap.add_argument(
        "--duration", type=positive_seconds, default=0.5, help="simulated seconds per run"
    )
    ap.add_argument("--surface", default="steel", choices=["sponge", "cardboard", "steel"])
    ap.add_argument(
        "--feedback", default="accel_velocity", choices=["integral", "velocity", "accel_velocity"]
    )
    ap.add_argument(
        "--repeats",
        type=at_least(1),
        default=2,
        help="numpy / contact_rs pairs per batch, interleaved",
    )
    ap.add_argument(
        "--peer",
        nargs="+",
        default=["rk4", "plain"],
        choices=["rk4", "plain"],
        help="rk4: the plant's integrator with the crossing search; plain: RK4 sub-steps without it",
    )
    ap.add_argument(
        "--threads", type=at_least(1), default=None, help="contact_rs threads (default: all cores)"
    )
    args = ap.parse_args()

    base = cr.Scenario.paper(args.surface, args.feedback, duration=args.duration)
    check(base)
    cores = os.cpu_count()
    print(
        f"{args.surface}, feedback {args.feedback}, {args.duration} s runs, {base.substeps} RK4 sub-steps; "
        f"{cores} cores, contact_rs threads {args.threads or 'all'}; numpy {np.__version__} (one thread)"
    )
    print("Times: wall clock and process CPU time (all threads), s; ratios numpy / contact_rs.")
    print(
        "| batch | peer | numpy wall | numpy CPU | contact_rs wall | contact_rs CPU | wall ratio | CPU ratio | machine during the pair |"
    )
    print(
        "|------:|------|-----------:|----------:|----------------:|---------------:|-----------:|----------:|---------|"
    )
    for batch in args.batch:
        grid, scen = scenarios_of(base, batch)
        n = len(scen)
        p = params(scen)
        for _ in range(args.repeats):
            for peer in args.peer:
                st = cpu_stat()
                w_np, c_np = timed(lambda p=p, peer=peer: simulate_numpy(p, locate=peer == "rk4"))
                w_rs, c_rs = timed(lambda grid=grid: cr.sweep(base, grid, threads=args.threads))
                print(
                    f"| {n} | {peer} | {w_np:.2f} | {c_np:.2f} | {w_rs:.3f} | {c_rs:.3f} | {w_np / w_rs:.1f}x | {c_np / c_rs:.1f}x | "
                    f"{machine(st, cpu_stat())} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
