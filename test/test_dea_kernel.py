"""The compiled DEA step (models/dea_kernel.py) against the plain-Python reference
(``DEAGripperPlant.derivatives`` / ``step_reference``): bit-identical states, times and breakdown
latches (000_8ebb97c6a9db4847.txt Eq. (5), (7)-(9) and the breakdown criterion of models/dea.py).

Exact equality is asserted (the kernel keeps the reference's operation order and libm pow), so
any change to the model in one path only (a sign, a factor, a pow replaced by a product) fails.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from soft_gripper_ros.models import dea_kernel
from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.dea import BreakdownParams
from soft_gripper_ros.models.dea_plant import N_STATES, DEAGripperParams, DEAGripperPlant
from soft_gripper_ros.paths import config_path


@pytest.fixture(scope="module")
def params() -> DEAGripperParams:
    return DEAGripperParams.from_yaml(config_path("dea.yaml"), config_path("dea_calibration.yaml"))


def _pair(params: DEAGripperParams) -> tuple[DEAGripperPlant, DEAGripperPlant]:
    fast = DEAGripperPlant(params)
    ref = DEAGripperPlant(params)
    ref.use_kernel = False
    return fast, ref


def _run(
    fast: DEAGripperPlant,
    ref: DEAGripperPlant,
    schedule: list[tuple[object, float, float]],
) -> np.ndarray:
    """Apply (voltage, duration, dt) phases to both plants; assert equality after every step;
    return the kernel plant's states (n, 18)."""
    states = []
    for volts, duration_s, dt_s in schedule:
        fast.set_voltage(volts)
        ref.set_voltage(volts)
        for _ in range(round(duration_s / dt_s)):
            fast.step(dt_s)
            ref.step(dt_s)
            x = fast.state
            np.testing.assert_array_equal(x, ref.state)
            assert fast.time_s == ref.time_s
            np.testing.assert_array_equal(fast.broken_down, ref.broken_down)
            states.append(x)
    np.testing.assert_array_equal(fast.outputs().breakdown_time_s, ref.outputs().breakdown_time_s)
    return np.array(states)


def test_rhs_equals_derivatives_on_scattered_states(params: DEAGripperParams) -> None:
    """Kernel rhs == derivatives bit for bit: taut, slack (wrinkled), the stretch clamp
    (lambda_1a < 1e-3), moving and creeping states, several voltages per finger."""
    plant = DEAGripperPlant(params)
    km = plant._kernel
    rng = np.random.default_rng(7)
    rest = plant.rest_state()
    out = np.empty(N_STATES)
    clamp_hit = False
    for n in range(300):
        x = rest * (1.0 + 0.1 * rng.standard_normal(N_STATES))
        x[0::6] = np.abs(x[0::6])
        x[1::6] = rng.uniform(-1.5, 1.5, 3)
        x[2::6] = 0.1 * rng.standard_normal(3)
        x[3::6] = 10.0 * rng.standard_normal(3)
        x[4::6] = np.abs(x[4::6])
        x[5::6] = np.abs(x[5::6])
        if n % 10 == 0:  # concave fibre below the 1e-3 stretch clamp (or folded over)
            x[1] = (1.0 + 0.2 * rng.random()) * x[0] / km.fp[dea_kernel.F_YC]
        u = rng.uniform(0.0, 6000.0, 3)
        la = (x[0::6] - km.fp[dea_kernel.F_YC] * x[1::6]) / km.fp[dea_kernel.F_L1S]
        clamp_hit |= bool(np.any(la < 1e-3))
        dea_kernel.rhs(x, u, out, km.fp, km.ogden)
        np.testing.assert_array_equal(out, plant.derivatives(0.0, x, u))
    assert clamp_hit


def test_voltage_step_rise_and_creep(params: DEAGripperParams) -> None:
    """3 kV / 5.4 kV / 0 V steps: the fast rise then the Eq. (7) creep, then the release; odd
    step sizes exercise the shortened last substep and the absorbed round-off."""
    fast, ref = _pair(params)
    x = _run(
        fast,
        ref,
        [
            ([3000.0, 5400.0, 0.0], 0.6, 1e-3),
            ([3000.0, 5400.0, 0.0], 0.37, 0.0037),
            ([3000.0, 5400.0, 0.0], 0.09, 0.009),  # last substep absorbs -1.7e-18 s
            (0.0, 0.2, 2.5e-4),
        ],
    )
    theta = x[:, 1::6]
    rise, crept = theta[200], theta[699]  # t = 0.2 s (after the overshoot), 0.97 s
    assert 0.0 < rise[0] < crept[0] - 0.005  # 3 kV: creeps on under the held step (Eq. (7))
    assert crept[1] > 0.3  # 5.4 kV: bent
    assert np.all(x[:710, 13] == 0.0)  # finger 2 at 0 V stays put
    assert abs(theta[-1, 0]) < 0.5 * crept[0]  # released: springs back
    assert not fast.broken_down.any()


def test_breakdown_latch_and_spring_back(params: DEAGripperParams) -> None:
    """2-layer 350 % (breaks down below 5.4 kV, config/dea_calibration.yaml): fingers 0 and 2
    stepped to 5.4 kV break down during the rise, finger 1 at 4 kV does not; the broken ones
    get 0 V from the next substep on and spring back."""
    p = replace(params, finger=params.finger.variant(layers=2, prestretch=3.5))
    fast, ref = _pair(p)
    x = _run(fast, ref, [(3000.0, 0.1, 1e-3), ([5400.0, 4000.0, 5400.0], 0.5, 1e-3)])
    out = fast.outputs()
    np.testing.assert_array_equal(out.broken_down, [True, False, True])
    t_bd = out.breakdown_time_s
    assert 0.1 < t_bd[0] < 0.2 and t_bd[0] == t_bd[2] and np.isnan(t_bd[1])
    np.testing.assert_array_equal(out.voltage_v, [0.0, 4000.0, 0.0])
    k_bd = round(t_bd[0] / 1e-3) - 1  # index of the substep that latched
    theta = x[:, 1::6]
    assert abs(theta[-1, 0]) < 0.1 * theta[k_bd, 0]  # sprang back towards 0
    assert theta[-1, 1] > theta[k_bd, 1]  # the intact finger keeps bending
    assert fast.leakage_conductance_s() == 2 * p.short_conductance_s


@pytest.mark.parametrize(
    "case",
    ["wrinkled", "solid", "no_viscous_branch", "weaker_breakdown_exponent"],
)
def test_branches_of_the_model(params: DEAGripperParams, case: str) -> None:
    """Wrinkled electroded half (tension field), wrinkling off, mu_B = 0, a breakdown exponent
    of 2 (numpy's squaring path of ``t ** exponent``)."""
    f = params.finger
    volts = 5400.0
    if case == "solid":
        f = replace(f, wrinkling=False)
        volts = 3000.0
    elif case == "no_viscous_branch":
        f = replace(f, membrane=replace(f.membrane, viscous_shear_modulus_pa=0.0))
        volts = 4000.0  # the purely elastic finger breaks down at 5.4 kV
    elif case == "weaker_breakdown_exponent":
        # E_b falls as t^2: the finger breaks down while it thins during the rise (~9 ms)
        f = replace(f, breakdown=BreakdownParams(strength_ref_v_m=1.5e8, exponent=2.0))
    fast, ref = _pair(replace(params, finger=f))
    _run(fast, ref, [(volts, 0.3, 1e-3)])
    out = fast.outputs()
    if case == "wrinkled":
        assert out.wrinkled.all()
    if case == "weaker_breakdown_exponent":
        assert out.broken_down.all() and np.all(out.breakdown_time_s > 2e-3)
    else:
        assert not out.broken_down.any()


def test_non_finite_state_raises_and_keeps_the_state(params: DEAGripperParams) -> None:
    plant = DEAGripperPlant(params)
    x = plant.rest_state()
    x[2] = 1.0e306  # ds/dt: overflows within one substep
    plant.set_state(x)
    with pytest.raises(ModelError, match=r"non-finite at t=0\.001000 s"):
        plant.step(1e-3)
    np.testing.assert_array_equal(plant.state, x)
    assert plant.time_s == 0.0
    for bad in (-1e-3, float("nan")):
        with pytest.raises(ModelError, match="dt_s="):
            plant.step(bad)
    plant.step(0.0)
    assert plant.time_s == 0.0
