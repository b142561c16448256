"""Tustin against scipy, closed-loop frequency responses and bandwidths."""

from __future__ import annotations

import math

import contact_rs as cr
import numpy as np
import pytest

signal = pytest.importorskip("scipy.signal")

LAWS = [
    ([48.0], [1.0, 0.0]),
    ([3.96e6], [1.0, 249.0, 6570.0]),
    ([4100.0], [1.0, 75.0]),
    ([500.0], [1.0]),
    ([1.0, 2.0, 3.0], [1.0, 4.0, 5.0, 6.0]),
    ([2.0, 0.5], [0.5, 3.0, 100.0]),
]


@pytest.mark.parametrize("num,den", LAWS)
@pytest.mark.parametrize("dt", [1e-3, 2.5e-4])
def test_tustin_matches_scipy_bilinear(num: list[float], den: list[float], dt: float) -> None:
    b, a = cr.tustin(num, den, dt)
    bs, as_ = signal.bilinear(num, den, fs=1.0 / dt)
    assert a[0] == 1.0 and len(b) == len(a) == len(den)
    np.testing.assert_allclose(b, bs / as_[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a, as_ / as_[0], rtol=1e-12, atol=1e-15)


def test_tustin_prewarp_matches_the_warped_bilinear() -> None:
    dt, f0 = 1e-3, 100.0
    w = 2 * math.pi * f0
    fs_warped = w / (2 * math.tan(w * dt / 2))  # c = 2 fs' = w / tan(w dt / 2)
    num, den = [3.96e6], [1.0, 249.0, 6570.0]
    b, a = cr.tustin(num, den, dt, prewarp_hz=f0)
    bs, as_ = signal.bilinear(num, den, fs=fs_warped)
    np.testing.assert_allclose(b, bs / as_[0], rtol=1e-12)
    np.testing.assert_allclose(a, as_ / as_[0], rtol=1e-12)
    # The continuous and discrete responses agree exactly at the prewarp frequency.
    _, hd = signal.freqz(b, a, worN=[f0], fs=1 / dt)
    hc = num[0] / ((1j * w) ** 2 + 249 * 1j * w + 6570)
    assert abs(hd[0] - hc) < 1e-9 * abs(hc)


def test_tustin_accepts_arrays_and_ints() -> None:
    b1, a1 = cr.tustin(np.array([48]), np.array([1, 0]), 1e-3)
    b2, a2 = cr.tustin((48.0,), (1.0, 0.0), 1e-3)
    np.testing.assert_array_equal(b1, b2)
    np.testing.assert_array_equal(a1, a2)
    assert b1.dtype == np.float64


@pytest.mark.parametrize("loop", ["velocity", "acceleration"])
def test_frequency_response_arrays_and_bandwidth(loop: str) -> None:
    s = cr.Scenario.paper("steel", "accel_velocity")
    f, mag, phase = cr.frequency_response(s, loop)
    assert f.shape == mag.shape == phase.shape and f.ndim == 1 and len(f) >= 100
    assert f[0] > 0 and f[-1] < 0.5 / s.dt and np.all(np.diff(f) > 0)
    assert np.all(np.isfinite(mag)) and np.all(np.isfinite(phase))
    assert np.all(np.abs(np.diff(phase)) < 180)  # unwrapped
    bw = cr.loop_bandwidth_hz(s, loop)
    assert bw is not None and 0 < bw < 0.5 / s.dt
    # At the bandwidth the gain is 3 dB below the low-frequency gain.
    _, m, _ = cr.frequency_response(s, loop, [1e-3, bw])
    assert m[1] - m[0] == pytest.approx(-20 * math.log10(math.sqrt(2)), abs=0.05)


def test_acceleration_loop_is_faster_than_velocity_loop() -> None:
    s = cr.Scenario.paper("steel", "accel_velocity")
    v = cr.loop_bandwidth_hz(s, "velocity")
    a = cr.loop_bandwidth_hz(s, "acceleration")
    assert v is not None and a is not None and a > 2 * v  # paper: about 7x (Figs. 6, 8)


def test_bandwidth_follows_the_velocity_gain() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    slow = cr.loop_bandwidth_hz(s.replace(g_v=([2050.0], [1.0, 75.0])), "velocity")
    fast = cr.loop_bandwidth_hz(s, "velocity")
    assert slow is not None and fast is not None and slow < fast


def test_frequency_response_matches_the_force_loop_dc_gain() -> None:
    s = cr.Scenario.paper("steel", "accel_velocity")
    _, m, _ = cr.frequency_response(s, "force", [1e-4])
    assert m[0] == pytest.approx(0.0, abs=0.01)  # integral force law: f_f follows f_d at DC


def test_unknown_loop_is_an_unknown_name() -> None:
    with pytest.raises(cr.UnknownNameError, match="position"):
        cr.loop_bandwidth_hz(cr.Scenario.paper("steel", "velocity"), "position")
