"""Tests of the fixed-step RK4 integrator against closed-form systems."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.integrators import integrate_rk4, rk4_step, substeps


def lag(tau: float, u: float):
    return lambda t, x: (u - x) / tau


def test_first_order_lag_closed_form() -> None:
    tau, u = 0.05, 2.0
    x = integrate_rk4(lag(tau, u), 0.0, np.array([0.0]), 0.2, 2.5e-4)[0]
    assert x == pytest.approx(u * (1 - math.exp(-0.2 / tau)), rel=1e-10)


def test_fourth_order_convergence() -> None:
    tau, u, t_end = 0.05, 1.0, 0.1
    exact = u * (1 - math.exp(-t_end / tau))
    errors = [
        abs(integrate_rk4(lag(tau, u), 0.0, np.array([0.0]), t_end, h)[0] - exact)
        for h in (0.01, 0.005)
    ]
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.15)


def test_damped_oscillator_closed_form() -> None:
    wn, zeta = 40.0, 0.2
    wd = wn * math.sqrt(1 - zeta**2)

    def f(t: float, x: np.ndarray) -> np.ndarray:
        return np.array([x[1], -(wn**2) * x[0] - 2 * zeta * wn * x[1]])

    t_end = 0.37
    x = integrate_rk4(f, 0.0, np.array([1.0, 0.0]), t_end, 2.5e-4)
    env = math.exp(-zeta * wn * t_end)
    exact = env * (math.cos(wd * t_end) + zeta * wn / wd * math.sin(wd * t_end))
    exact_v = -env * wn**2 / wd * math.sin(wd * t_end)
    assert x[0] == pytest.approx(exact, abs=1e-9)
    assert x[1] == pytest.approx(exact_v, abs=1e-7)


def test_time_dependent_rhs_uses_stage_times() -> None:
    """x' = cos t: RK4 is Simpson's rule, exact to O(h^4)."""
    x = integrate_rk4(lambda t, x: np.array([math.cos(t)]), 0.3, np.array([0.0]), 1.0, 0.01)[0]
    assert x == pytest.approx(math.sin(1.3) - math.sin(0.3), abs=1e-10)


def test_rk4_step_does_not_mutate_input() -> None:
    x0 = np.array([1.0])
    rk4_step(lag(1.0, 0.0), 0.0, x0, 0.1)
    assert x0[0] == 1.0


def test_substeps_whole_and_shortened() -> None:
    assert substeps(0.002, 2.5e-4) == pytest.approx([2.5e-4] * 8)
    steps = substeps(0.0011, 2.5e-4)
    assert len(steps) == 5
    assert steps[-1] == pytest.approx(1e-4)
    assert sum(steps) == pytest.approx(0.0011, abs=1e-18)
    assert substeps(0.0, 2.5e-4) == []
    assert substeps(1e-4, 2.5e-4) == pytest.approx([1e-4])


def test_substeps_sum_exact_for_many_ticks() -> None:
    assert math.fsum(substeps(0.002, 2.5e-4)) == pytest.approx(0.002, abs=1e-18)


@pytest.mark.parametrize(
    ("dt", "h", "text"), [(-1.0, 1e-3, "dt_s=-1.0"), (1.0, 0.0, "substep_s=0.0")]
)
def test_substeps_validation(dt: float, h: float, text: str) -> None:
    with pytest.raises(ModelError, match=text):
        substeps(dt, h)
