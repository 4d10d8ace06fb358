"""Fixed-step explicit integrators for the plant (001_48d883bd2c40a80c.txt Sec. 3.3 solves
Eq. (17)-(22) with a Runge-Kutta method; here the classical 4th-order one with a fixed step so
the 1 kHz lockstep loop is deterministic)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.constants import ModelError

Derivative = Callable[[float, NDArray[np.float64]], NDArray[np.float64]]
"""f(t_s, x) -> dx/dt, same shape as x."""

_SUBSTEP_TOLERANCE: float = 1.0e-9
"""Relative tolerance when deciding that dt_s is a whole number of substeps."""


def rk4_step(f: Derivative, t_s: float, x: NDArray[np.float64], h_s: float) -> NDArray:
    """One classical Runge-Kutta step of size h_s; returns x(t_s + h_s) (new array)."""
    k1 = f(t_s, x)
    k2 = f(t_s + 0.5 * h_s, x + (0.5 * h_s) * k1)
    k3 = f(t_s + 0.5 * h_s, x + (0.5 * h_s) * k2)
    k4 = f(t_s + h_s, x + h_s * k3)
    return x + (h_s / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


# ---- exponential time differencing for stiff scalar modes (Cox and Matthews 2002, ETDRK4)


def _series(numerator: Callable[[int], Fraction], shift: int, terms: int) -> tuple[float, ...]:
    """Taylor coefficients of numerator(z) / z**shift, numerator given by its coefficients."""
    return tuple(float(numerator(n + shift)) for n in range(terms))


def _exp_c(n: int, scale: int = 1) -> Fraction:
    """Coefficient of z**n in exp(z / scale)."""
    return Fraction(1, math.factorial(n) * scale**n)


def _poly_times_exp(poly: Sequence[int], n: int) -> Fraction:
    """Coefficient of z**n in poly(z) exp(z)."""
    return sum((Fraction(c) * _exp_c(n - i) for i, c in enumerate(poly) if n - i >= 0), Fraction(0))


def _plus(poly: Sequence[int], n: int) -> Fraction:
    return Fraction(poly[n]) if n < len(poly) else Fraction(0)


_ETD_TERMS = 18
# f1 = (-4 - z + e^z (4 - 3z + z^2)) / z^3, f2 = 2 (2 + z + e^z (z - 2)) / z^3,
# f3 = (-4 - 3z - z^2 + e^z (4 - z)) / z^3, q = (e^(z/2) - 1) / z: their series (|z| small)
_ETD_F1 = _series(lambda n: _plus((-4, -1), n) + _poly_times_exp((4, -3, 1), n), 3, _ETD_TERMS)
_ETD_F2 = _series(lambda n: 2 * (_plus((2, 1), n) + _poly_times_exp((-2, 1), n)), 3, _ETD_TERMS)
_ETD_F3 = _series(lambda n: _plus((-4, -3, -1), n) + _poly_times_exp((4, -1), n), 3, _ETD_TERMS)
_ETD_Q = _series(lambda n: _exp_c(n, 2) - (1 if n == 0 else 0), 1, _ETD_TERMS)
ETD_SERIES_BELOW: float = 0.5
"""|z| below which the weights come from their series (18 terms: truncation < 1e-22); above,
the closed forms lose at most ~2.4e-15 / |z|^3 to cancellation (< 2e-14)."""


def etdrk4_weights(z: float) -> tuple[float, float, float, float, float, float]:
    """ETDRK4's weights for a scalar linear rate L at step h, z = L h (<= 0 here).

    :returns: (e^(z/2), e^z, q, f1, f2, f3): the stages take ``e^(z/2) u + h q N`` (q = (e^(z/2)
        - 1) / z) and the step ``e^z u + h (f1 N_u + f2 (N_a + N_b) + f3 N_c)`` (Cox and Matthews
        2002, Eq. (26)-(29)); for z = 0 these are classical RK4's (1, 1, 1/2, 1/6, 1/3, 1/6).
    """
    e_half = math.exp(0.5 * z)
    e_full = e_half * e_half
    if abs(z) < ETD_SERIES_BELOW:  # Horner on the four series at once
        q = f1 = f2 = f3 = 0.0
        for i in range(_ETD_TERMS - 1, -1, -1):
            q = q * z + _ETD_Q[i]
            f1 = f1 * z + _ETD_F1[i]
            f2 = f2 * z + _ETD_F2[i]
            f3 = f3 * z + _ETD_F3[i]
        return e_half, e_full, q, f1, f2, f3
    z3 = z * z * z
    return (
        e_half,
        e_full,
        (e_half - 1.0) / z,
        (-4.0 - z + e_full * (4.0 - 3.0 * z + z * z)) / z3,
        2.0 * (2.0 + z + e_full * (z - 2.0)) / z3,
        (-4.0 - 3.0 * z - z * z + e_full * (4.0 - z)) / z3,
    )


def etdrk4_step(
    f: Derivative,
    t_s: float,
    x: NDArray[np.float64],
    h_s: float,
    stiff: Sequence[int],
    rate_per_s: Sequence[float],
) -> NDArray:
    """One step of classical RK4 in which the states ``stiff`` take ETDRK4 (Cox and Matthews
    2002) with the linear rates ``rate_per_s`` (their diagonal Jacobian entries, <= 0): those
    modes are integrated exactly instead of bounding h, the rest of each state's derivative
    (N = f - L x) explicitly. With L = 0 this is RK4; for a constant N it is exact (a stable
    mode settles on its true equilibrium at any h). ETDRK4's stage layout: a = x(t + h/2) from
    x, b from a's N, c = x(t + h) from a and b's N; the other states take RK4's stages.
    """
    idx = list(stiff)
    lam = np.asarray(rate_per_s, dtype=np.float64)
    w = np.array([etdrk4_weights(float(r) * h_s) for r in lam]).T  # (6, m)
    e_half, e_full, q, f1, f2, f3 = w
    u = x[idx]
    k1 = f(t_s, x)
    n_u = k1[idx] - lam * u
    a = e_half * u + h_s * q * n_u
    y = x + (0.5 * h_s) * k1
    y[idx] = a
    k2 = f(t_s + 0.5 * h_s, y)
    n_a = k2[idx] - lam * a
    b = e_half * u + h_s * q * n_a
    y = x + (0.5 * h_s) * k2
    y[idx] = b
    k3 = f(t_s + 0.5 * h_s, y)
    n_b = k3[idx] - lam * b
    c = e_half * a + h_s * q * (2.0 * n_b - n_u)
    y = x + h_s * k3
    y[idx] = c
    k4 = f(t_s + h_s, y)
    n_c = k4[idx] - lam * c
    out = x + (h_s / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
    out[idx] = e_full * u + h_s * (f1 * n_u + f2 * (n_a + n_b) + f3 * n_c)
    return out


def substeps(dt_s: float, substep_s: float, first_split: int = 1) -> list[float]:
    """Split dt_s into steps of substep_s; the last one shortened if dt_s is not a multiple.

    :param dt_s: interval [s], >= 0.
    :param substep_s: nominal substep [s], > 0.
    :param first_split: the first substep (or all of dt_s, when it is not longer than one
        substep) is taken as this many equal steps, >= 1 (1: no split). Where the inputs
        change at the start of dt_s this resolves the fast transient they start (the
        E-Gripper's regulator outlets: models/egripper.py, ``integration.start_substeps``).
    :returns: step sizes summing to dt_s (empty for dt_s = 0).
    """
    if not (math.isfinite(dt_s) and dt_s >= 0.0):
        raise ModelError(f"dt_s={dt_s} must be in [0, inf)")
    if not (math.isfinite(substep_s) and substep_s > 0.0):
        raise ModelError(f"substep_s={substep_s} must be in (0, inf)")
    if isinstance(first_split, bool) or not isinstance(first_split, int) or first_split < 1:
        raise ModelError(f"first_split={first_split!r} must be an integer >= 1")
    if dt_s == 0.0:
        return []
    if first_split > 1:
        first = substep_s if dt_s > substep_s * (1.0 + _SUBSTEP_TOLERANCE) else dt_s
        head = [first / first_split] * first_split
        return head + substeps(dt_s - first, substep_s) if first < dt_s else head
    ratio = dt_s / substep_s
    n_full = math.floor(ratio + _SUBSTEP_TOLERANCE)
    steps = [substep_s] * n_full
    rest = dt_s - n_full * substep_s
    if rest > _SUBSTEP_TOLERANCE * substep_s:
        steps.append(rest)
    elif n_full > 0:
        steps[-1] += rest  # absorb round-off so the steps sum to dt_s
    return steps


def integrate_rk4(
    f: Derivative, t0_s: float, x0: NDArray[np.float64], dt_s: float, substep_s: float
) -> NDArray[np.float64]:
    """Integrate x' = f(t, x) from t0_s over dt_s with fixed RK4 substeps (last shortened).

    :returns: x(t0_s + dt_s) (new array).
    """
    x = np.array(x0, dtype=np.float64)
    t = t0_s
    for h in substeps(dt_s, substep_s):
        x = rk4_step(f, t, x, h)
        t += h
    return x
