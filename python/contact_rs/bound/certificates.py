"""The Farkas certificates of the bound, checked apart from the solver with numpy: a
nonnegative combination ``y`` of the constraints ``x(t_i) >= 0`` that no command of the class
can meet proves that no controller of that class avoids a bounce. For a sampled class the
command's supremum is over the cells' box; for tier (a) over every measurable command signal
within the limit, in closed form.
"""

from __future__ import annotations

import math

import numpy as np

from .programs import Problem


def quadrature_sup(p: Problem, y: np.ndarray, lo: float, hi: float) -> float:
    """``sup`` over every signal ``u(s)`` in ``[lo, hi]`` of ``sum_i y_i x_u(t_i)``: the
    integral of ``max(lo c(s), hi c(s))`` with ``c(s) = sum_{t_i > s} y_i h(t_i - s)``, in
    closed form. On ``(t_(j-1), t_j]``, with ``tau = t_j - s``, ``c = Im(e^(lambda tau) A_j) /
    (m w_d) = R_j e^(-sigma tau) sin(w_d tau + phi_j) / (m w_d)``, ``lambda = -sigma + i w_d``
    and ``A_j = y_j + e^(lambda (t_(j+1) - t_j)) A_(j+1)`` (a stable backward sum). An interval
    shorter than half a period holds at most one zero of ``c``; the integral is exact on each
    side of it."""
    c = p.contact
    s, w = c.sigma, c.wd
    lam = complex(-s, w)
    t = p.times
    left = np.concatenate([[0.0], t[:-1]])
    span = t - left
    if np.any(w * span >= math.pi):
        raise ValueError("constraint times more than half a contact period apart")
    A = np.zeros(len(t), complex)
    acc = 0j
    for j in range(len(t) - 1, -1, -1):
        acc = y[j] + (np.exp(lam * (t[j + 1] - t[j])) * acc if j + 1 < len(t) else 0j)
        A[j] = acc
    R, phi = np.abs(A), np.angle(A)

    def prim(tau: np.ndarray) -> np.ndarray:
        """An antiderivative of ``e^(-sigma tau) sin(w tau + phi)``."""
        a = w * tau + phi
        out: np.ndarray = -np.exp(-s * tau) * (s * np.sin(a) + w * np.cos(a)) / (s * s + w * w)
        return out

    # The first zero of sin(w tau + phi) after tau = 0, clipped to the interval.
    zero = np.clip(((np.floor(phi / math.pi) + 1) * math.pi - phi) / w, 0.0, span)
    first = prim(zero) - prim(np.zeros_like(zero))  # on [0, zero): the sign of sin(phi+)
    second = prim(span) - prim(zero)
    sign = np.where(np.sin(phi + 0.5 * w * zero) >= 0, 1.0, -1.0)
    f1 = np.where(sign > 0, hi, lo) * first
    f2 = np.where(sign > 0, lo, hi) * second
    return float(np.sum(R * (f1 + f2))) * p.f_s / c.scale / (c.rig.m * w)


def certificate_gap(p: Problem, y: np.ndarray) -> float:
    """How far the nonnegative combination ``y`` of the constraints ``x(t_i) >= 0`` is from
    being met by any command of the class: ``-(y . x_free) - sup y . x_F - sup y . x_p``
    (positive: no command meets them all, a proof of infeasibility that does not rest on the
    solver). The command's supremum is over the cells' box for a sampled class and over every
    signal within the limit for tier (a); the clamp's is over every outward signal up to
    ``p_max``."""
    if np.any(y < 0) or not np.any(y > 0):
        return -math.inf
    need = -float(y @ p.x_free)
    if p.continuous:
        # The command and the clamp's force are both any signal: the net force F - p lies in
        # [lo - p_max, hi].
        return need - quadrature_sup(p, y, p.lo[0] - p.p_max, p.hi[0])
    cc = p.G.T @ y
    have = float(np.maximum(cc * p.lo, cc * p.hi).sum())
    if p.p_max > 0:
        have += quadrature_sup(p, y, -p.p_max, 0.0)
    return need - have


def certified(p: Problem, y: np.ndarray | None) -> bool:
    return y is not None and certificate_gap(p, y) > 1e-9 * (1.0 + float(np.abs(y).sum()))
