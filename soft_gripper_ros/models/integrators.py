"""Fixed-step explicit integrators for the plant (001_48d883bd2c40a80c.txt Sec. 3.3 solves
Eq. (17)-(22) with a Runge-Kutta method; here the classical 4th-order one with a fixed step so
the 1 kHz lockstep loop is deterministic)."""

from __future__ import annotations

import math
from collections.abc import Callable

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


def substeps(dt_s: float, substep_s: float) -> list[float]:
    """Split dt_s into steps of substep_s; the last one shortened if dt_s is not a multiple.

    :param dt_s: interval [s], >= 0.
    :param substep_s: nominal substep [s], > 0.
    :returns: step sizes summing to dt_s (empty for dt_s = 0).
    """
    if not (math.isfinite(dt_s) and dt_s >= 0.0):
        raise ModelError(f"dt_s={dt_s} must be in [0, inf)")
    if not (math.isfinite(substep_s) and substep_s > 0.0):
        raise ModelError(f"substep_s={substep_s} must be in (0, inf)")
    if dt_s == 0.0:
        return []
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
