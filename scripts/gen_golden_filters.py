#!/usr/bin/env python3
"""Golden vectors for contact-core's Tustin filters.

Writes crates/contact-core/tests/data/golden_filters_data.rs (consts with full-precision f64
literals) from the reference implementations:

- transfer functions: scipy.signal.cont2discrete(..., method="bilinear"); prewarped cases
  through python-control c2d(sys, dt, "tustin", prewarp_frequency=2 pi f);
- outputs: scipy.signal.lfilter(b, a, x) for transfer functions, scipy.signal.dlsim for
  state-space models, on one committed input sequence (a step plus seeded noise).

Cases: the three laws of eq. (24) at dt = 1e-3, integrators 1/s and 5/s, seeded random stable
filters (real poles and complex pairs) and marginal ones (pole at 0, imaginary pair) of orders
1 to 4 at several dt, and random stable state-space models with N = 1..4.

Run: /tmp/probe-venv/bin/python scripts/gen_golden_filters.py
"""

import math
import pathlib
from fractions import Fraction

import control
import numpy as np
from scipy import signal

M = 5  # order bound + 1 used by the golden tests
LEN = 200
SEED = 20000524
OUT = (
    pathlib.Path(__file__).resolve().parent.parent
    / "crates/contact-core/tests/data/golden_filters_data.rs"
)

rng = np.random.default_rng(SEED)


def lit(x):
    """A Rust f64 literal that round-trips exactly (Python's repr is shortest round-trip)."""
    x = float(x)
    assert np.isfinite(x), x
    s = repr(x)
    return s if ("." in s or "e" in s) else s + ".0"


def arr(xs):
    return "[" + ", ".join(lit(x) for x in xs) + "]"


def opt(x):
    return "None" if x is None else f"Some({lit(x)})"


def input_sequence():
    n = np.arange(LEN)
    return (n >= 10).astype(float) + 0.3 * rng.standard_normal(LEN)


X = input_sequence()


def discretise_tf(num, den, dt, prewarp_hz):
    """(b, a) ascending in z^-1, a[0] == 1, each padded to M."""
    if prewarp_hz is None:
        numd, dend, _ = signal.cont2discrete((num, den), dt, method="bilinear")
        numd = np.atleast_2d(numd)[0]
    else:
        sysd = control.c2d(
            control.tf(num, den), dt, "tustin", prewarp_frequency=2 * np.pi * prewarp_hz
        )
        numd, dend = sysd.num[0][0], sysd.den[0][0]
    numd, dend = np.asarray(numd, float), np.asarray(dend, float)
    n = len(dend)
    # Left-pad the numerator (descending powers of z) so both describe z^-n-normalised sums.
    numd = np.concatenate([np.zeros(n - len(numd)), numd])
    b, a = numd / dend[0], dend / dend[0]
    assert len(a) <= M
    pad = lambda p: np.concatenate([p, np.zeros(M - len(p))])  # noqa: E731
    return pad(b), pad(a)


def exact_tustin(num, den, dt, prewarp_hz):
    """The substitution s = (2/T)(1 - q)/(1 + q) in exact rational arithmetic on the f64
    inputs (T = dt, or python-control's warped period 2 tan(w dt / 2) / w, rounded to f64),
    normalised by a[0] and rounded once to f64: the correctly rounded design."""
    if prewarp_hz is None:
        t = dt
    else:
        w = 2 * math.pi * prewarp_hz
        t = 2 * math.tan(w * dt / 2) / w
    c = 2 / Fraction(t)
    n = len(np.trim_zeros(np.asarray(den, float), "f")) - 1

    def mul(p, sign):  # p * (1 + sign q), ascending in q
        return [p[j] + (sign * p[j - 1] if j else 0) for j in range(len(p))] + [sign * p[-1]]

    b = [Fraction(0)] * (n + 1)
    a = [Fraction(0)] * (n + 1)
    num_f = [Fraction(x) for x in reversed(num)]  # ascending in s
    den_f = [Fraction(x) for x in reversed(den)]
    for k in range(n + 1):
        p = [Fraction(1)]
        for _ in range(k):
            p = mul(p, -1)
        for _ in range(n - k):
            p = mul(p, 1)
        nk = num_f[k] if k < len(num_f) else 0
        dk = den_f[k] if k < len(den_f) else 0
        for j in range(n + 1):
            b[j] += nk * c**k * p[j]
            a[j] += dk * c**k * p[j]
    pad = lambda v: np.array([float(x / a[0]) for x in v] + [0.0] * (M - len(v)))  # noqa: E731
    return pad(b), pad(a)


def output_sensitivity(b, a, y):
    """Worst relative output change over 8 random 2-ulp perturbations of b and a[1:]."""
    prng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(8):
        pb = b * (1 + 2 * np.finfo(float).eps * prng.choice([-1.0, 1.0], size=len(b)))
        pa = a * (1 + 2 * np.finfo(float).eps * prng.choice([-1.0, 1.0], size=len(a)))
        pa[0] = 1.0
        dy = signal.lfilter(pb, pa, X) - y
        worst = max(worst, np.max(np.abs(dy)) / max(np.max(np.abs(y)), 1e-300))
    return worst


def random_poles(order, marginal):
    poles = []
    if marginal:
        if order >= 2 and rng.random() < 0.5:
            w = 10 ** rng.uniform(1.0, 2.5)
            poles += [1j * w, -1j * w]
        else:
            poles.append(0.0)
    while len(poles) < order:
        if order - len(poles) >= 2 and rng.random() < 0.5:
            wn = 10 ** rng.uniform(1.0, 3.0)
            zeta = rng.uniform(0.05, 0.9)
            wd = wn * np.sqrt(1 - zeta**2)
            poles += [complex(-zeta * wn, wd), complex(-zeta * wn, -wd)]
        else:
            poles.append(-(10 ** rng.uniform(0.5, 3.0)))
    return poles


def random_tf(order, marginal):
    poles = random_poles(order, marginal)
    den = np.real(np.poly(poles))
    m = int(rng.integers(0, order + 1))
    zeros = -(10 ** rng.uniform(0.0, 3.0, size=m)) * rng.choice([-1.0, 1.0], size=m)
    num = np.real(np.poly(zeros)) if m else np.array([1.0])
    # Scale to a moderate gain: |H| ~ 1 at the largest pole magnitude.
    # Off every pole (an imaginary pair sits on the j axis).
    s0 = 1j * 1.37 * max(1.0, max(abs(p) for p in poles))
    num = num * abs(np.polyval(den, s0) / np.polyval(num, s0)) * rng.uniform(0.5, 2.0)
    return num, den


def tf_cases():
    cases = [
        ("g_f_eq24", [48.0], [1.0, 0.0], 1e-3, None),
        ("g_a_eq24", [3.96e6], [1.0, 249.0, 6570.0], 1e-3, None),
        ("g_v_eq24", [4100.0], [1.0, 75.0], 1e-3, None),
        ("g_a_eq24_prewarp_73hz", [3.96e6], [1.0, 249.0, 6570.0], 1e-3, 73.0),
        ("g_v_eq24_prewarp_12_5hz", [4100.0], [1.0, 75.0], 1e-3, 12.5),
        ("integrator_1", [1.0], [1.0, 0.0], 1e-3, None),
        ("integrator_5", [5.0], [1.0, 0.0], 1e-3, None),
        ("integrator_5_dt_1e-2", [5.0], [1.0, 0.0], 1e-2, None),
        ("integrator_5_prewarp", [5.0], [1.0, 0.0], 1e-3, 100.0),
    ]
    dts = [1e-3, 5e-4, 2e-3, 1e-2]
    k = 0
    for order in range(1, 5):
        for marginal in (False, True):
            for _ in range(3):
                num, den = random_tf(order, marginal)
                dt = dts[k % len(dts)]
                prewarp = None
                if k % 3 == 2:
                    prewarp = float(rng.uniform(0.02, 0.4) / dt)  # below Nyquist 0.5/dt
                kind = "marginal" if marginal else "stable"
                cases.append((f"random_{kind}_order{order}_{k}", list(num), list(den), dt, prewarp))
                k += 1
    return cases


def random_ss(n):
    poles = random_poles(n, False)
    blocks = np.zeros((n, n))
    i = 0
    while i < n:
        p = poles[i]
        if isinstance(p, complex) and p.imag != 0.0:
            blocks[i : i + 2, i : i + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            i += 2
        else:
            blocks[i, i] = np.real(p)
            i += 1
    q = rng.standard_normal((n, n)) + 2 * np.eye(n)  # well conditioned
    a = q @ blocks @ np.linalg.inv(q)
    b = rng.standard_normal((n, 1))
    c = rng.standard_normal((1, n))
    d = rng.standard_normal((1, 1))
    return a, b, c, d


def ss_cases():
    out = {}
    dts = [1e-3, 5e-4, 2e-3, 1e-2]
    k = 0
    for n in range(1, 5):
        rows = []
        for j in range(4):
            a, b, c, d = random_ss(n)
            dt = dts[k % len(dts)]
            prewarp = None if j < 3 else float(rng.uniform(0.02, 0.4) / dt)
            if prewarp is None:
                ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), dt, method="bilinear")
            else:
                sysd = control.c2d(
                    control.ss(a, b, c, d), dt, "tustin", prewarp_frequency=2 * np.pi * prewarp
                )
                ad, bd, cd, dd = sysd.A, sysd.B, sysd.C, sysd.D
            _, y, _ = signal.dlsim((ad, bd, cd, dd, dt), X)
            rows.append((f"ss{n}_{j}", a, b, c, d, dt, prewarp, ad, bd, cd, dd, y[:, 0]))
            k += 1
        out[n] = rows
    return out


def main():
    lines = [
        "// @generated by scripts/gen_golden_filters.py; do not edit by hand.",
        f"// numpy {np.__version__}, scipy {__import__('scipy').__version__}, "
        f"python-control {control.__version__}, seed {SEED}.",
        "",
        "/// Input sequence shared by every case: a unit step at n = 10 plus 0.3 * N(0, 1).",
        f"pub const INPUT: [f64; {LEN}] = {arr(X)};",
        "",
        "/// A transfer-function case: continuous num/den (descending powers of s) -> b, a",
        "/// (ascending powers of z^-1, a[0] == 1) and lfilter(b, a, INPUT).",
        "pub struct TfCase {",
        "    pub name: &'static str,",
        "    pub num: &'static [f64],",
        "    pub den: &'static [f64],",
        "    pub dt: f64,",
        "    pub prewarp_hz: Option<f64>,",
        f"    pub b: [f64; {M}],",
        f"    pub a: [f64; {M}],",
        "    /// The correctly rounded design (exact rational substitution, one rounding).",
        f"    pub b_exact: [f64; {M}],",
        f"    pub a_exact: [f64; {M}],",
        "    /// lfilter(b, a, INPUT) with the reference coefficients.",
        f"    pub y: [f64; {LEN}],",
        "    /// lfilter(b_exact, a_exact, INPUT).",
        f"    pub y_exact: [f64; {LEN}],",
        "    /// How far y_exact moves (max |dy| / max |y|) when every coefficient is perturbed",
        "    /// by 2 ulp (worst of 8 seeded trials): the conditioning of the direct form.",
        "    pub y_sensitivity: f64,",
        "}",
        "",
        "/// A state-space case: continuous (A, B, C, D) -> (Ad, Bd, Cd, Dd) and dlsim output.",
        "pub struct SsCase<const N: usize> {",
        "    pub name: &'static str,",
        "    pub a: [[f64; N]; N],",
        "    pub b: [f64; N],",
        "    pub c: [f64; N],",
        "    pub d: f64,",
        "    pub dt: f64,",
        "    pub prewarp_hz: Option<f64>,",
        "    pub ad: [[f64; N]; N],",
        "    pub bd: [f64; N],",
        "    pub cd: [f64; N],",
        "    pub dd: f64,",
        f"    pub y: [f64; {LEN}],",
        "}",
        "",
        "pub const TF_CASES: &[TfCase] = &[",
    ]
    for name, num, den, dt, prewarp in tf_cases():
        b, a = discretise_tf(num, den, dt, prewarp)
        y = signal.lfilter(b, a, X)
        be, ae = exact_tustin(num, den, dt, prewarp)
        ye = signal.lfilter(be, ae, X)
        sens = output_sensitivity(be, ae, ye)
        lines += [
            "    TfCase {",
            f'        name: "{name}",',
            f"        num: &{arr(num)},",
            f"        den: &{arr(den)},",
            f"        dt: {lit(dt)},",
            f"        prewarp_hz: {opt(prewarp)},",
            f"        b: {arr(b)},",
            f"        a: {arr(a)},",
            f"        b_exact: {arr(be)},",
            f"        a_exact: {arr(ae)},",
            f"        y: {arr(y)},",
            f"        y_exact: {arr(ye)},",
            f"        y_sensitivity: {lit(sens)},",
            "    },",
        ]
    lines.append("];")
    mat = lambda m: "[" + ", ".join(arr(r) for r in np.atleast_2d(m)) + "]"  # noqa: E731
    for n, rows in ss_cases().items():
        lines += ["", f"pub const SS{n}: &[SsCase<{n}>] = &["]
        for name, a, b, c, d, dt, prewarp, ad, bd, cd, dd, y in rows:
            lines += [
                "    SsCase {",
                f'        name: "{name}",',
                f"        a: {mat(a)},",
                f"        b: {arr(np.ravel(b))},",
                f"        c: {arr(np.ravel(c))},",
                f"        d: {lit(np.ravel(d)[0])},",
                f"        dt: {lit(dt)},",
                f"        prewarp_hz: {opt(prewarp)},",
                f"        ad: {mat(ad)},",
                f"        bd: {arr(np.ravel(bd))},",
                f"        cd: {arr(np.ravel(cd))},",
                f"        dd: {lit(np.ravel(dd)[0])},",
                f"        y: {arr(y)},",
                "    },",
            ]
        lines.append("];")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
