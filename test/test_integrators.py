"""Tests of the fixed-step RK4 integrator against closed-form systems."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.integrators import (
    ETD_SERIES_BELOW,
    etdrk4_step,
    etdrk4_weights,
    integrate_rk4,
    rk4_step,
    substeps,
)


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


def test_substeps_first_split() -> None:
    """The first substep (or all of a shorter dt) in first_split equal parts, the rest as
    before; the steps still sum to dt."""
    h = 0.01 / 7
    steps = substeps(0.02, h, 2)
    assert steps[:2] == [h / 2, h / 2]
    assert steps[2:] == substeps(0.02 - h, h)
    assert len(steps) == len(substeps(0.02, h)) + 1
    assert math.fsum(steps) == pytest.approx(0.02, abs=1e-17)
    assert substeps(0.003, 0.01, 3) == [0.001, 0.001, 0.001]  # dt below one substep: all of it
    assert substeps(h, h, 2) == [h / 2, h / 2]  # exactly one substep: no empty rest
    assert substeps(0.0, h, 2) == []
    assert substeps(0.02, h, 1) == substeps(0.02, h)
    for bad in (0, -1, True, 1.5):
        with pytest.raises(ModelError, match="first_split"):
            substeps(0.02, h, bad)  # type: ignore[arg-type]


def test_substeps_sum_exact_for_many_ticks() -> None:
    assert math.fsum(substeps(0.002, 2.5e-4)) == pytest.approx(0.002, abs=1e-18)


@pytest.mark.parametrize(
    ("dt", "h", "text"), [(-1.0, 1e-3, "dt_s=-1.0"), (1.0, 0.0, "substep_s=0.0")]
)
def test_substeps_validation(dt: float, h: float, text: str) -> None:
    with pytest.raises(ModelError, match=text):
        substeps(dt, h)


# ---- ETDRK4 (integrators.etdrk4_step) -----------------------------------------------------------


def test_etd_weights_are_rk4s_at_zero_and_continuous() -> None:
    assert etdrk4_weights(0.0) == (1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 6.0)
    edge = ETD_SERIES_BELOW
    below = etdrk4_weights(-edge * (1 - 1e-15))
    above = etdrk4_weights(-edge)
    np.testing.assert_allclose(below, above, rtol=1e-13)


def test_etd_is_exact_for_a_stiff_mode_under_constant_forcing() -> None:
    """x' = L (x - x_eq): any step, z = L h far beyond RK4's stability, lands on the solution."""
    rate, x_eq = -3.0e3, 2.5e5

    def f(t: float, x: np.ndarray) -> np.ndarray:
        return rate * (x - x_eq)

    x = np.array([1.0e5])
    h = 1.0e-2 / 7
    for _ in range(20):
        x = etdrk4_step(f, 0.0, x, h, [0], [rate])
    exact = x_eq + (1.0e5 - x_eq) * math.exp(rate * 20 * h)
    assert x[0] == pytest.approx(exact, rel=1e-13)
    y = np.array([1.0e5])
    for _ in range(20):
        y = rk4_step(f, 0.0, y, h)
    assert abs(y[0] - x_eq) > 1e6  # plain RK4 at this step diverges


def test_etd_with_zero_rate_is_rk4() -> None:
    def f(t: float, x: np.ndarray) -> np.ndarray:
        return np.array([-x[1], x[0] - 0.3 * x[1]])

    x = np.array([1.0, 0.2])
    a = etdrk4_step(f, 0.0, x, 0.05, [1], [0.0])
    np.testing.assert_allclose(a, rk4_step(f, 0.0, x, 0.05), rtol=1e-14)


def test_etd_coupled_stiff_input_converges() -> None:
    """A slow state driven by a stiff one that tracks a moving set point (a hose feeding a
    chamber): u' = L (u - sin t), y' = u - y, ETD on u at z = L h = -8 .. -1. u is accurate
    to ~1e-11; y, whose RK4 stages take u's ETDRK4 stage values, converges at a reduced order
    in the stiff regime (the partitioned scheme is order 4 only as z -> 0): measured 5.2x,
    8.2x, 11x per halving from 2 ms against RK4 at 1e-5 s; asserted: better than order 2 and
    the ratio rising towards 16."""
    rate = -4.0e3

    def f(t: float, x: np.ndarray) -> np.ndarray:
        return np.array([rate * (x[0] - math.sin(t)), x[0] - x[1]])

    ref = np.array([0.0, 0.0])
    fine = 1.0e-5  # plain RK4 far inside its stability (z = -0.04): the reference
    for i in range(100_000):
        ref = rk4_step(f, i * fine, ref, fine)

    errors = []
    for h in (2.0e-3, 1.0e-3, 5.0e-4):
        x = np.array([0.0, 0.0])
        n = int(round(1.0 / h))
        for i in range(n):
            x = etdrk4_step(f, i * h, x, h, [0], [rate])
        errors.append(abs(x[1] - ref[1]))
    for h in (2.5e-4,):
        x = np.array([0.0, 0.0])
        for i in range(int(round(1.0 / h))):
            x = etdrk4_step(f, i * h, x, h, [0], [rate])
        errors.append(abs(x[1] - ref[1]))
    ratios = [a / b for a, b in zip(errors, errors[1:], strict=False)]
    assert errors[0] < 1e-4
    assert all(r > 4.0 for r in ratios) and ratios[-1] > ratios[0] and ratios[-1] > 9.0
