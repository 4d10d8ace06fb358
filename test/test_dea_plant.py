"""Dynamics of the 3-finger DEA gripper (000_8ebb97c6a9db4847.txt Eq. (5), (7); Sec. 3.2.3)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.dea import VACUUM_PERMITTIVITY_F_M, winding
from soft_gripper_ros.models.dea_plant import (
    N_STATES,
    DEAGripperParams,
    DEAGripperPlant,
)
from soft_gripper_ros.paths import config_path

I_LIMIT_A = 50e-6  # 000 Sec. 3.2.3: EMCO Q101-5, "maximum operating current is only 50 uA"


@pytest.fixture(scope="module")
def params() -> DEAGripperParams:
    return DEAGripperParams.from_yaml(config_path("dea.yaml"), config_path("dea_calibration.yaml"))


@pytest.fixture(scope="module")
def step_response(params: DEAGripperParams) -> dict[str, np.ndarray | float]:
    """Ideal voltage steps at t = 0: finger 0 to 3 kV (electroded half taut), finger 1 to 5.4 kV
    (slack, 000's operating point), finger 2 at 0 V; 15 s at a 10 ms output period."""
    plant = DEAGripperPlant(params)
    plant.set_voltage([3000.0, 5400.0, 0.0])
    times, disp = [], []
    for _ in range(1500):
        plant.step(0.01)
        out = plant.outputs()
        times.append(out.time_s)
        disp.append(out.tip_displacement_m.copy())
    return {
        "t": np.array(times),
        "d": np.array(disp),
        "static_3kv": plant.equilibrium(3000.0).tip_displacement_m,
        "static_5kv": plant.equilibrium(5400.0).tip_displacement_m,
        "broken": plant.broken_down,
    }


def test_rest_state_layout(params: DEAGripperParams) -> None:
    plant = DEAGripperPlant(params)
    assert plant.n_states == N_STATES == 18
    x = plant.state.reshape(3, 6)
    assert np.all(x[:, 1:4] == 0.0)  # theta, velocities
    lam = plant.rest_length_m / winding(params.finger).section_reference_length_m
    np.testing.assert_allclose(x[:, 4:], lam)  # relaxed dashpots (zeta = lambda_1)
    out = plant.outputs()
    assert np.all(out.bending_angle_rad == 0.0) and np.all(out.tip_displacement_m == 0.0)
    # the released finger at 0 V is an equilibrium
    dx = plant.derivatives(0.0, plant.state, np.zeros(3))
    assert np.max(np.abs(dx)) < 1e-9


def test_step_is_a_rise_and_a_creep_not_a_jump(step_response: dict) -> None:
    t, d, static = step_response["t"], step_response["d"][:, 0], step_response["static_3kv"]
    assert d[0] < 0.3 * static  # after 10 ms: inertia (Eq. (5)), no jump
    peak = int(np.argmax(d[:50]))
    assert 0.02 <= t[peak] <= 0.2 and d[peak] > 0.8 * static  # fast mechanical rise
    at_05 = d[np.searchsorted(t, 0.5)]
    at_10 = d[np.searchsorted(t, 10.0)]
    assert at_05 < 0.95 * static  # the viscous branch (Eq. (7)) still holds part of it back
    assert at_10 > at_05 + 0.05 * static  # creep
    assert d[-1] == pytest.approx(static, rel=0.01)  # -> the static equilibrium of Eq. (6)


def test_operating_point_settles_on_the_calibrated_statics(step_response: dict) -> None:
    d = step_response["d"][:, 1]
    assert d[-1] == pytest.approx(step_response["static_5kv"], rel=0.01)
    assert step_response["static_5kv"] == pytest.approx(12.51e-3, rel=0.05)
    assert not np.any(step_response["broken"])


def test_unpowered_finger_does_not_move(step_response: dict) -> None:
    assert np.all(step_response["d"][:, 2] == 0.0)


def test_deterministic(params: DEAGripperParams) -> None:
    runs = []
    for _ in range(2):
        plant = DEAGripperPlant(params)
        for k in range(60):
            plant.set_voltage([90.0 * k, 45.0 * k, 0.0])
            plant.step(0.005)
        runs.append((plant.state, plant.time_s))
    assert np.array_equal(runs[0][0], runs[1][0]) and runs[0][1] == runs[1][1]


def test_substep_convergence(params: DEAGripperParams) -> None:
    finals = []
    for sub in (1e-3, 2.5e-4):
        plant = DEAGripperPlant(replace(params, substep_s=sub))
        plant.set_voltage(4000.0)
        plant.step(0.3)
        finals.append(plant.outputs().tip_displacement_m[0])
    assert finals[0] == pytest.approx(finals[1], rel=1e-4)


def test_capacitance_and_charge(params: DEAGripperParams) -> None:
    plant = DEAGripperPlant(params)
    fp = params.finger
    w = winding(fp)
    lam1 = plant.rest_length_m / w.section_reference_length_m
    lam2 = fp.membrane.prestretch
    eps = fp.membrane.relative_permittivity * VACUUM_PERMITTIVITY_F_M
    area = lam1 * w.section_reference_length_m * lam2 * w.reference_width_m / 2
    thick = fp.membrane.thickness_0_m / (lam1 * lam2)
    expected = fp.membrane.layers * eps * area / thick  # layers in parallel
    np.testing.assert_allclose(plant.capacitance_f(), expected, rtol=1e-12)
    assert plant.total_capacitance_f() == pytest.approx(3 * expected)
    plant.set_voltage([2000.0, 0.0, 0.0])
    plant.step(1.0)
    c = plant.capacitance_f()
    assert c[0] > c[1] == pytest.approx(expected)  # the electroded half stretches: C rises
    np.testing.assert_allclose(plant.charge_c(), c * np.array([2000.0, 0.0, 0.0]))
    # capacitance as a function of an arbitrary state
    np.testing.assert_allclose(plant.capacitance_f(plant.rest_state()), expected)


def test_current_limited_charging_couples_through_the_capacitance(params: DEAGripperParams) -> None:
    """A 50 uA source charging the three fingers in parallel (dQ <= I dt per tick, Q = C(x) U):
    the 0 -> 5.4 kV step is slew-limited by the state-dependent capacitance."""
    plant = DEAGripperPlant(params)
    dt = 1e-3
    volts, charge = 0.0, 0.0
    currents, t_reach = [], None
    for k in range(1500):
        cap = plant.total_capacitance_f()
        q_new = min(charge + I_LIMIT_A * dt, 5400.0 * cap)
        volts = q_new / cap
        currents.append((q_new - charge) / dt)
        charge = q_new
        plant.set_voltage(volts)
        plant.step(dt)  # Q is held while C(x) changes: every coulomb went through the source
        if t_reach is None and volts >= 5400.0 * (1 - 1e-9):
            t_reach = (k + 1) * dt
    assert max(currents) <= I_LIMIT_A * (1 + 1e-9)
    c0 = DEAGripperPlant(params).total_capacitance_f()
    assert t_reach is not None and t_reach >= c0 * 5400.0 / I_LIMIT_A
    assert 1e-10 < c0 / 3 < 1e-8  # ~0.6 nF per finger


def test_breakdown_latches_shorts_and_springs_back(params: DEAGripperParams) -> None:
    """The 2-layer 350 % finger (000: early breakdown): a 0 -> 5.4 kV ramp over 2 s."""
    variant = replace(params, finger=params.finger.variant(layers=2, prestretch=3.5))
    plant = DEAGripperPlant(variant)
    peak = 0.0
    for k in range(1, 201):
        plant.set_voltage([min(5400.0, 27.0 * k), 0.0, 0.0])
        plant.step(0.01)
        out = plant.outputs()
        peak = max(peak, float(out.tip_displacement_m[0]))
        if out.broken_down[0]:
            break
    out = plant.outputs()
    assert out.broken_down[0] and not out.broken_down[1]
    assert math.isfinite(out.breakdown_time_s[0]) and 0.0 < out.breakdown_time_s[0] <= 2.0
    assert out.voltage_v[0] == 0.0  # shorted
    assert plant.leakage_conductance_s() == pytest.approx(variant.short_conductance_s)
    plant.set_voltage([5400.0, 0.0, 0.0])  # still commanded: the finger does not bend further
    plant.step(3.0)
    assert plant.outputs().broken_down[0]
    assert abs(plant.outputs().tip_displacement_m[0]) < 0.1 * peak


def test_fingertips_at_120_deg_move_inwards(params: DEAGripperParams) -> None:
    plant = DEAGripperPlant(params)
    rest = plant.outputs().fingertip_position_m
    np.testing.assert_allclose(np.hypot(rest[:, 0], rest[:, 1]), params.palm_radius_m)
    az = np.degrees(np.arctan2(rest[:, 1], rest[:, 0])) % 360
    np.testing.assert_allclose(az, [0.0, 120.0, 240.0], atol=1e-9)
    plant.set_voltage(3000.0)
    plant.step(1.0)
    tips = plant.outputs().fingertip_position_m
    radius = np.hypot(tips[:, 0], tips[:, 1])
    assert np.all(radius < params.palm_radius_m)
    np.testing.assert_allclose(radius, radius[0], rtol=1e-12)


@pytest.mark.parametrize("bad", [float("nan"), -1.0, 2.0e5])
def test_bad_voltage_rejected_with_field_value_range(params: DEAGripperParams, bad: float) -> None:
    plant = DEAGripperPlant(params)
    with pytest.raises(ModelError, match=r"voltage_v\[0\]=.* must be in \[0, 100000\]"):
        plant.set_voltage([bad, 0.0, 0.0])


def test_bad_state_rejected(params: DEAGripperParams) -> None:
    plant = DEAGripperPlant(params)
    with pytest.raises(ModelError, match=r"state shape=\(3,\) must be \(18,\)"):
        plant.set_state(np.zeros(3))
