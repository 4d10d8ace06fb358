"""Tests of the emulated HV amplifier (soft_gripper_ros.devices.hv_amplifier)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.devices.hv_amplifier import (
    HighVoltageAmplifier,
    HighVoltageAmplifierConfig,
)
from soft_gripper_ros.devices.noise import make_generator
from soft_gripper_ros.devices.sensors import DeviceConfigError
from soft_gripper_ros.devices.status import OK, WARN

I_MAX_A = 50e-6  # 000_8ebb97c6a9db4847.txt: EMCO Q101-5, 50 uA
TICK_S = 0.002


def energised(**overrides: object) -> HighVoltageAmplifier:
    amplifier = HighVoltageAmplifier(HighVoltageAmplifierConfig.from_dict(dict(overrides)))
    amplifier.set_enabled(True)
    return amplifier


def run(amplifier: HighVoltageAmplifier, seconds: float, c_f: float, g_s: float = 0.0) -> None:
    for _ in range(round(seconds / TICK_S)):
        amplifier.step(TICK_S, c_f, g_s)


def test_defaults_follow_the_paper() -> None:
    config = HighVoltageAmplifierConfig()
    assert config.max_voltage_v == 5400.0 and config.current_limit_a == I_MAX_A


@pytest.mark.parametrize(
    ("data", "pattern"),
    [
        ({"max_voltage_v": 0.0}, r"max_voltage_v=0\.0 .*\(0, 100000\]"),
        ({"current_limit_a": -1e-6}, r"current_limit_a=-1e-06"),
        ({"max_slew_rate_v_per_s": 0.0}, r"max_slew_rate_v_per_s=0\.0"),
        ({"volts": 1.0}, r"volts=1\.0 is an unknown key; allowed: current_limit_a, "),
    ],
)
def test_invalid_config(data: dict[str, object], pattern: str) -> None:
    with pytest.raises(DeviceConfigError, match=pattern):
        HighVoltageAmplifierConfig.from_dict(data)


def test_monitor_noise_needs_a_generator() -> None:
    with pytest.raises(DeviceConfigError, match="rng=None"):
        HighVoltageAmplifier(HighVoltageAmplifierConfig(monitor_noise_v=1.0))


@pytest.mark.parametrize("bad", [6000.0, -1.0, math.nan, math.inf, "3000", None, True])
def test_bad_setpoint_rejected_previous_kept_warn(bad: object) -> None:
    amplifier = energised()
    assert amplifier.write(3000.0)
    assert amplifier.write(bad) is False  # never raises
    assert amplifier.read().setpoint_v == 3000.0
    status = amplifier.status()
    assert status.level == WARN
    assert "setpoint_v=" in status.message and "[0, 5400] V" in status.message
    assert amplifier.write(1000.0)
    assert amplifier.status().level == OK and amplifier.read().setpoint_v == 1000.0


def test_bad_enable_and_interlock_commands_rejected() -> None:
    amplifier = energised()
    assert amplifier.set_enabled("yes") is False and amplifier.read().enabled
    assert "enabled=" in amplifier.status().message
    assert amplifier.set_interlock(1) is False and amplifier.read().interlock_closed


def test_current_limited_ramp_matches_closed_form() -> None:
    """C dV/dt = I_max with G = 0: V(t) = I_max t / C while the limit is active."""
    c_f = 1e-9  # ~ a VHB 4910 film electrode (few nF)
    amplifier = energised()
    amplifier.write(5400.0)
    for k in range(1, 41):  # 80 ms; the first-order demand stays above I/C until ~4.9 kV
        amplifier.step(TICK_S, c_f)
        reading = amplifier.read()
        assert reading.output_voltage_v == pytest.approx(I_MAX_A / c_f * k * TICK_S, rel=1e-12)
        assert reading.output_current_a == pytest.approx(I_MAX_A)
        assert reading.current_limited


def test_current_limited_ramp_with_leakage_matches_closed_form() -> None:
    """C dV/dt = I_max - G V: V(t) = I_max/G (1 - exp(-G t / C))."""
    c_f, g_s = 1e-9, 1e-9
    amplifier = energised()
    amplifier.write(5400.0)
    run(amplifier, 0.05, c_f, g_s)
    expected = I_MAX_A / g_s * (1.0 - math.exp(-g_s * 0.05 / c_f))
    assert amplifier.read().output_voltage_v == pytest.approx(expected, rel=1e-9)


def test_small_load_follows_first_order_lag() -> None:
    amplifier = energised(time_constant_s=0.01)
    amplifier.write(4000.0)
    run(amplifier, 0.01, 1e-12)  # 4 kV / 10 ms * 1 pF = 0.4 uA: far below the limit
    assert amplifier.read().output_voltage_v == pytest.approx(4000.0 * (1 - math.exp(-1.0)))
    assert not amplifier.read().current_limited
    run(amplifier, 0.2, 1e-12)
    assert amplifier.read().output_voltage_v == pytest.approx(4000.0, rel=1e-6)


def test_slew_rate_limit() -> None:
    amplifier = energised(time_constant_s=0.0, max_slew_rate_v_per_s=1e5)
    amplifier.write(5000.0)
    run(amplifier, 0.02, 1e-12)
    assert amplifier.read().output_voltage_v == pytest.approx(2000.0)


def test_infinite_slew_rate_means_unlimited() -> None:
    assert HighVoltageAmplifierConfig(max_slew_rate_v_per_s=math.inf).max_slew_rate_v_per_s is None


def test_charge_conservation_over_ramp_and_tail() -> None:
    """Sum of I dt = C V_final for G = 0 (one substep per tick so the reported current is
    the mean of the tick)."""
    c_f = 2e-9
    amplifier = energised(max_substep_s=TICK_S)
    amplifier.write(5400.0)
    charge = 0.0
    for _ in range(300):
        amplifier.step(TICK_S, c_f)
        charge += amplifier.read().output_current_a * TICK_S
    assert charge == pytest.approx(c_f * amplifier.read().output_voltage_v, rel=1e-9)
    assert amplifier.read().output_voltage_v == pytest.approx(5400.0, rel=1e-3)


def test_leakage_beyond_the_limit_makes_the_output_sag() -> None:
    g_s = 1e-8  # 100 MOhm: 5400 V would need 54 uA > 50 uA
    amplifier = energised()
    amplifier.write(5400.0)
    run(amplifier, 1.0, 1e-10, g_s)
    assert amplifier.read().output_voltage_v == pytest.approx(I_MAX_A / g_s, rel=1e-6)
    assert amplifier.read().current_limited
    resistive = energised()
    resistive.write(5400.0)
    run(resistive, 0.5, 0.0, g_s)
    assert resistive.read().output_voltage_v == pytest.approx(5000.0, rel=1e-6)
    assert resistive.read().output_current_a == pytest.approx(I_MAX_A)


def test_disable_and_interlock_discharge_through_the_sink_limit() -> None:
    c_f = 1e-9
    amplifier = energised()
    amplifier.write(5400.0)
    run(amplifier, 0.5, c_f)
    v_before = amplifier.read().output_voltage_v
    amplifier.set_enabled(False)
    run(amplifier, 0.02, c_f)
    reading = amplifier.read()
    assert reading.output_voltage_v == pytest.approx(v_before - I_MAX_A / c_f * 0.02, rel=1e-9)
    assert reading.output_current_a == pytest.approx(-I_MAX_A)
    assert reading.setpoint_v == 5400.0  # setpoint kept
    run(amplifier, 0.5, c_f)
    assert amplifier.read().output_voltage_v == pytest.approx(0.0, abs=1e-6)
    amplifier.set_enabled(True)
    amplifier.set_interlock(False)
    run(amplifier, 0.2, c_f)
    assert amplifier.read().output_voltage_v == pytest.approx(0.0, abs=1e-6)
    assert amplifier.status().level == WARN and "interlock" in amplifier.status().message


def test_output_stays_zero_when_never_enabled() -> None:
    amplifier = HighVoltageAmplifier(HighVoltageAmplifierConfig())
    amplifier.write(5000.0)
    run(amplifier, 0.1, 1e-9)
    assert amplifier.read().output_voltage_v == 0.0 and not amplifier.read().enabled


def test_monitor_noise_is_reproducible() -> None:
    config = HighVoltageAmplifierConfig(monitor_noise_v=5.0)
    readings = []
    for _ in range(2):
        amplifier = HighVoltageAmplifier(config, make_generator(11, "hv"))
        amplifier.set_enabled(True)
        amplifier.write(1000.0)
        values = []
        for _ in range(100):
            amplifier.step(TICK_S, 1e-9)
            values.append(amplifier.read().output_voltage_v - amplifier.output_voltage_v)
        readings.append(np.array(values))
    np.testing.assert_array_equal(readings[0], readings[1])
    assert 2.0 < readings[0].std() < 8.0  # sigma 5 V, n = 100: SE of the std ~0.35 V


def test_step_argument_errors() -> None:
    amplifier = energised()
    with pytest.raises(ValueError, match="load_capacitance_f=-1"):
        amplifier.step(TICK_S, -1e-9)
    with pytest.raises(ValueError, match="dt_s="):
        amplifier.step(-TICK_S, 1e-9)
