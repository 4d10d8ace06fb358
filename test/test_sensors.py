"""Tests of the emulated scalar sensors (soft_gripper_ros.devices.sensors)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.devices.noise import make_generator
from soft_gripper_ros.devices.sensors import (
    DeviceConfigError,
    LaserDisplacementConfig,
    LaserDisplacementSensor,
    PressureTransducer,
    PressureTransducerConfig,
    SampleClock,
    TensionSensor,
    TensionSensorConfig,
    quantise,
)
from soft_gripper_ros.devices.status import ERROR, OK, WARN

TICK_S = 0.002


def ideal_pressure(**overrides: object) -> PressureTransducer:
    """Noise-free, unquantised, unfiltered pressure transducer (exact checks)."""
    fields = {"noise_sigma_pa": 0.0, "resolution_pa": 0.0, "bandwidth_hz": None}
    fields.update(overrides)
    config = PressureTransducerConfig.from_dict(fields)
    return PressureTransducer(config, make_generator(0, "pressure"))


# ----------------------------------------------------------------------------- configuration


def test_defaults_are_valid_and_documented_values() -> None:
    pressure = PressureTransducerConfig()
    assert (pressure.min_pa, pressure.max_pa, pressure.rate_hz) == (0.0, 1e6, 1000.0)
    tension = TensionSensorConfig()
    assert tension.capacity_n == pytest.approx(98.0665)
    laser = LaserDisplacementConfig()
    assert (laser.min_range_m, laser.max_range_m) == (0.030, 0.130)


@pytest.mark.parametrize(
    ("cls", "data", "pattern"),
    [
        (PressureTransducerConfig, {"rate_hz": 0.0}, r"rate_hz=0\.0 .*\(0, 1e\+06\]"),
        (PressureTransducerConfig, {"noise_sigma_pa": -1.0}, r"noise_sigma_pa=-1\.0 .*\[0, "),
        (PressureTransducerConfig, {"min_pa": 5e5, "max_pa": 4e5}, r"max_pa=400000\.0"),
        (PressureTransducerConfig, {"bandwidth_hz": "fast"}, r"bandwidth_hz='fast'"),
        (PressureTransducerConfig, {"rate_hz": math.nan}, r"rate_hz=nan"),
        (PressureTransducerConfig, {"rate_hz": True}, r"rate_hz=True"),
        (
            PressureTransducerConfig,
            {"rate": 1000.0},
            r"rate=1000\.0 is an unknown key; allowed: bandwidth_hz, ",
        ),
        (LaserDisplacementConfig, {"beam_direction": [0, 0, 0]}, r"beam_direction=.*norm"),
        (LaserDisplacementConfig, {"origin_m": [0, 0]}, r"origin_m=\[0, 0\] must be a list of 3"),
        (LaserDisplacementConfig, {"min_range_m": 0.2}, r"max_range_m=0\.13 .*\(0\.2, 100\]"),
        (TensionSensorConfig, {"overload_limit_n": 50.0}, r"overload_limit_n=50\.0 .*\[98\.06"),
    ],
)
def test_invalid_config_names_field_value_and_range(
    cls: type, data: dict[str, object], pattern: str
) -> None:
    with pytest.raises(DeviceConfigError, match=pattern):
        cls.from_dict(data)


def test_infinite_bandwidth_and_lateral_limit_mean_ideal() -> None:
    # ROS double parameters cannot be None: inf is the equivalent
    assert PressureTransducerConfig(bandwidth_hz=math.inf).bandwidth_hz is None
    assert LaserDisplacementConfig(max_lateral_offset_m=math.inf).max_lateral_offset_m is None


def test_config_error_is_a_value_error() -> None:
    assert issubclass(DeviceConfigError, ValueError)
    with pytest.raises(DeviceConfigError, match="mapping"):
        PressureTransducerConfig.from_dict([("rate_hz", 1.0)])  # type: ignore[arg-type]


def test_constructor_rejects_a_non_generator() -> None:
    with pytest.raises(DeviceConfigError, match="rng="):
        PressureTransducer(PressureTransducerConfig(), np.random.RandomState(0))  # type: ignore[arg-type]


def test_negative_or_nonfinite_dt_raises() -> None:
    sensor = ideal_pressure()
    for dt in (-0.001, math.inf, math.nan):
        with pytest.raises(ValueError, match="dt_s="):
            sensor.step(dt, 1e5)


# ----------------------------------------------------------------------------- sample grid


def test_no_sample_before_first_step() -> None:
    sample = ideal_pressure().read()
    assert math.isnan(sample.value) and not sample.valid and not sample.new


def test_step_zero_at_t0_takes_the_first_sample_once() -> None:
    sensor = ideal_pressure()
    sensor.step(0.0, 2e5)
    first = sensor.read()
    assert (first.stamp_s, first.value, first.valid, first.new) == (0.0, 2e5, True, True)
    sensor.step(0.0, 3e5)
    again = sensor.read()
    assert not again.new and again.value == 2e5


@pytest.mark.parametrize(("rate_hz", "every_n_ticks"), [(1000.0, 1), (500.0, 1), (100.0, 5)])
def test_sample_grid_decimation(rate_hz: float, every_n_ticks: int) -> None:
    sensor = ideal_pressure(rate_hz=rate_hz)
    sensor.step(0.0, 1e5)  # tick 0: the m = 0 sample
    new_ticks = []
    for k in range(1, 51):
        sensor.step(TICK_S, 1e5 + k)
        if sensor.read().new:
            new_ticks.append(k)
    assert new_ticks == list(range(every_n_ticks, 51, every_n_ticks))
    last = sensor.read()
    # The reported value is the latest sample's: the true value at its tick.
    assert last.value == 1e5 + new_ticks[-1]
    assert last.stamp_s == pytest.approx(new_ticks[-1] * TICK_S, abs=1e-12)


def test_first_step_without_t0_step_takes_the_overdue_sample() -> None:
    sensor = ideal_pressure(rate_hz=100.0)
    sensor.step(TICK_S, 2e5)  # the m = 0 instant was never sampled: due now
    assert sensor.read().new and sensor.read().stamp_s == pytest.approx(TICK_S)
    sensor.step(TICK_S, 2e5)
    assert not sensor.read().new


def test_30hz_grid_with_2ms_ticks_over_one_second() -> None:
    clock = SampleClock(30.0)
    frames = [clock.advance(0.0)] + [clock.advance(TICK_S) for _ in range(500)]
    taken = [k for k, crossed in enumerate(frames) if crossed]
    assert len(taken) == 31  # t = 0, 1/30, ..., 30/30 s
    # frame m is taken at the first tick at or after m / 30 s
    assert taken[:4] == [0, 17, 34, 50]


def test_clock_does_not_drift_over_many_ticks() -> None:
    clock = SampleClock(100.0)
    crossed = sum(clock.advance(TICK_S) for _ in range(100_000))  # 200 s
    assert clock.time_ns == 200 * 10**9
    assert crossed == 200 * 100 + 1  # m = 0 .. 20000


@pytest.mark.parametrize("rate_hz", [30.0, 7.0, 1000.0 / 3.0])
def test_steps_of_exactly_one_period_sample_every_step(rate_hz: float) -> None:
    clock = SampleClock(rate_hz)
    crossed = [clock.advance(0.0)] + [clock.advance(1.0 / rate_hz) for _ in range(20_000)]
    assert crossed == [1] * 20_001


def test_number_of_draws_depends_only_on_the_grid() -> None:
    """Same grid, different tick patterns -> identical samples at the common instants."""
    config = PressureTransducerConfig.from_dict({"rate_hz": 500.0, "bandwidth_hz": None})
    fine = PressureTransducer(config, make_generator(3, "pressure/p1"))
    coarse = PressureTransducer(config, make_generator(3, "pressure/p1"))
    fine.step(0.0, 2e5)
    coarse.step(0.0, 2e5)
    fine_samples, coarse_samples = [], []
    for k in range(200):
        fine.step(0.001, 2e5)  # 1 ms ticks: a sample every 2nd tick
        if k % 2 == 1:
            fine_samples.append(fine.read().value)
        if k % 4 == 3:
            coarse.step(0.004, 2e5)  # 4 ms ticks: 2 grid instants per tick
            coarse_samples.append(coarse.read().value)
    np.testing.assert_array_equal(fine_samples[1::2], coarse_samples)


# ----------------------------------------------------------------------------- noise model


def run_constant(sensor: PressureTransducer, value: float, n: int) -> np.ndarray:
    samples = []
    for k in range(n):
        sensor.step(0.0 if k == 0 else 0.001, value)
        samples.append(sensor.read().value)
    return np.array(samples)


def test_same_seed_same_samples_different_stream_differs() -> None:
    config = PressureTransducerConfig()
    a = run_constant(PressureTransducer(config, make_generator(9, "pressure/p1")), 2e5, 200)
    b = run_constant(PressureTransducer(config, make_generator(9, "pressure/p1")), 2e5, 200)
    c = run_constant(PressureTransducer(config, make_generator(9, "pressure/p2")), 2e5, 200)
    np.testing.assert_array_equal(a, b)
    assert np.count_nonzero(a != c) > 150


def test_noise_statistics_mean_and_std() -> None:
    n = 20_000
    sigma = 200.0
    config = PressureTransducerConfig.from_dict(
        {"noise_sigma_pa": sigma, "resolution_pa": 0.0, "bandwidth_hz": None, "offset_pa": 150.0}
    )
    samples = run_constant(PressureTransducer(config, make_generator(1, "stats")), 2e5, n)
    # Standard errors: mean sigma/sqrt(n) = 1.41 Pa, std sigma/sqrt(2n) = 1.0 Pa; allow 5 of
    # them (a fixed seed makes the test deterministic; 5 SE keeps it seed-independent).
    assert abs(samples.mean() - (2e5 + 150.0)) < 5 * sigma / math.sqrt(n)
    assert abs(samples.std(ddof=1) - sigma) < 5 * sigma / math.sqrt(2 * n)


def test_variance_includes_quantisation() -> None:
    sensor = PressureTransducer(
        PressureTransducerConfig(noise_sigma_pa=100.0, resolution_pa=60.0),
        make_generator(0, "x"),
    )
    assert sensor.variance_pa2 == pytest.approx(100.0**2 + 60.0**2 / 12.0)


def test_quantisation_to_resolution() -> None:
    sensor = ideal_pressure(resolution_pa=100.0)
    sensor.step(0.0, 123_456.7)
    assert sensor.read().value == pytest.approx(123_500.0)
    values = run_constant(
        PressureTransducer(
            PressureTransducerConfig(noise_sigma_pa=300.0, resolution_pa=100.0),
            make_generator(2, "q"),
        ),
        2e5,
        500,
    )
    steps = values / 100.0
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert quantise(0.26, 0.1) == pytest.approx(0.3)
    assert quantise(-0.26, 0.1) == pytest.approx(-0.3)
    assert quantise(5.0, 0.0) == 5.0
    assert math.isinf(quantise(math.inf, 0.1))


def test_first_order_bandwidth_step_response_is_exact() -> None:
    bandwidth_hz = 10.0
    tau = 1.0 / (2.0 * math.pi * bandwidth_hz)
    sensor = ideal_pressure(bandwidth_hz=bandwidth_hz)
    sensor.step(0.0, 1e5)  # settled at 1e5
    t = 0.0
    for _ in range(100):
        sensor.step(0.001, 2e5)
        t += 0.001
        expected = 2e5 - 1e5 * math.exp(-t / tau)
        assert sensor.read().value == pytest.approx(expected, rel=1e-12)
    # the filter keeps running between samples: a 100 Hz sensor sees the same curve
    slow = ideal_pressure(bandwidth_hz=bandwidth_hz, rate_hz=100.0)
    slow.step(0.0, 1e5)
    for _ in range(50):
        slow.step(0.002, 2e5)
    assert slow.read().value == pytest.approx(2e5 - 1e5 * math.exp(-0.1 / tau), rel=1e-12)


# ----------------------------------------------------------------------------- pressure range


@pytest.mark.parametrize(
    ("true_pa", "expected", "word"), [(1.2e6, 1e6, "above"), (2e4, 5e4, "below")]
)
def test_pressure_saturates_with_warn(true_pa: float, expected: float, word: str) -> None:
    sensor = ideal_pressure(min_pa=5e4)
    sensor.step(0.0, true_pa)
    sample = sensor.read()
    assert sample.value == expected and not sample.valid
    status = sensor.status()
    assert status.level == WARN
    assert "pressure_pa=" in status.message and word in status.message
    assert "[50000, 1e+06]" in status.message
    sensor.step(0.001, 2e5)
    assert sensor.read().valid and sensor.status().level == OK


def test_pressure_nan_input_gives_invalid_sample() -> None:
    sensor = ideal_pressure()
    sensor.step(0.0, math.nan)
    assert not sensor.read().valid and math.isnan(sensor.read().value)
    assert sensor.status().level == WARN


def test_reset_restarts_the_clock() -> None:
    sensor = ideal_pressure()
    sensor.step(0.0, 2e5)
    sensor.step(0.5, 2e5)
    sensor.reset()
    assert sensor.time_s == 0.0 and not sensor.read().new
    sensor.step(0.0, 3e5)
    assert sensor.read().stamp_s == 0.0 and sensor.read().value == 3e5


# ----------------------------------------------------------------------------- laser


def ideal_laser(**overrides: object) -> LaserDisplacementSensor:
    fields = {"noise_sigma_m": 0.0, "resolution_m": 0.0, "rate_hz": 2000.0}
    fields.update(overrides)
    return LaserDisplacementSensor(
        LaserDisplacementConfig.from_dict(fields), make_generator(0, "laser")
    )


def test_laser_measures_the_projection_on_the_beam() -> None:
    laser = ideal_laser(origin_m=[0.1, 0.0, 0.0], beam_direction=[0.0, 0.0, 2.0])
    laser.step(0.0, [0.13, 0.02, 0.08])  # off-axis point: only the projection counts
    sample = laser.read()
    assert sample.valid and sample.value == pytest.approx(0.08)
    # an oblique beam (not normalised in the config)
    oblique = ideal_laser(beam_direction=[1.0, 1.0, 0.0])
    oblique.step(0.0, [0.05, 0.05, 0.3])
    assert oblique.read().value == pytest.approx(math.hypot(0.05, 0.05))
    assert oblique.true_distance_m([0.05, 0.05, 0.3]) == pytest.approx(0.1 / math.sqrt(2.0))


@pytest.mark.parametrize(
    ("target_z", "expected"),
    [(0.02, -math.inf), (-0.05, -math.inf), (0.2, math.inf), (0.03, 0.03), (0.13, 0.13)],
)
def test_laser_rep117_out_of_range_codes(target_z: float, expected: float) -> None:
    laser = ideal_laser()
    laser.step(0.0, [0.0, 0.0, target_z])
    sample = laser.read()
    assert sample.value == pytest.approx(expected)
    assert sample.valid == math.isfinite(expected)
    assert laser.status().level == (OK if math.isfinite(expected) else WARN)


def test_laser_off_beam_gives_no_return() -> None:
    laser = ideal_laser(max_lateral_offset_m=0.002)
    laser.step(0.0, [0.001, 0.0, 0.08])
    assert laser.read().valid
    laser.step(0.001, [0.01, 0.0, 0.08])
    assert laser.read().value == math.inf and not laser.read().valid
    assert "no return" in laser.status().message


def test_laser_range_message_properties_and_nan_target() -> None:
    laser = ideal_laser(field_of_view_rad=0.01)
    assert (laser.min_range_m, laser.max_range_m, laser.field_of_view_rad) == (0.03, 0.13, 0.01)
    laser.step(0.0, [math.nan, 0.0, 0.08])
    assert math.isnan(laser.read().value) and not laser.read().valid
    with pytest.raises(ValueError, match="target_position_m"):
        laser.step(0.001, [0.0, 0.08])


def test_laser_noise_and_resolution() -> None:
    config = LaserDisplacementConfig(noise_sigma_m=20e-6, resolution_m=10e-6)
    laser = LaserDisplacementSensor(config, make_generator(4, "laser/fingertip"))
    values = []
    for k in range(4000):
        laser.step(0.0 if k == 0 else 0.0005, [0.0, 0.0, 0.08])
        values.append(laser.read().value)
    values_array = np.array(values)
    np.testing.assert_allclose(values_array / 10e-6, np.round(values_array / 10e-6), atol=1e-6)
    # SE of the mean 20 um / sqrt(4000) = 0.32 um; of the std ~0.22 um (+ quantisation 2.9 um^2)
    assert abs(values_array.mean() - 0.08) < 2e-6
    assert math.sqrt(laser.variance) == pytest.approx(values_array.std(), rel=0.05)


# ----------------------------------------------------------------------------- tension


def ideal_tension(**overrides: object) -> TensionSensor:
    fields = {"noise_sigma_n": 0.0, "resolution_n": 0.0, "bandwidth_hz": None}
    fields.update(overrides)
    return TensionSensor(TensionSensorConfig.from_dict(fields), make_generator(0, "tension"))


def test_tension_in_range_and_saturation_warn() -> None:
    cell = ideal_tension()
    cell.step(0.0, 35.0)
    assert cell.read().value == 35.0 and cell.read().valid
    cell.step(0.001, 110.0)  # above capacity, below the 147 N overload limit
    assert cell.read().value == pytest.approx(98.0665) and not cell.read().valid
    assert cell.status().level == WARN and "force_n=110" in cell.status().message
    cell.step(0.001, -120.0)
    assert cell.read().value == pytest.approx(-98.0665)
    cell.step(0.001, 10.0)
    assert cell.status().level == OK and not cell.overloaded


def test_tension_overload_latches_error_even_between_samples() -> None:
    cell = ideal_tension(rate_hz=100.0)
    cell.step(0.0, 10.0)
    cell.step(TICK_S, 200.0)  # not a sample tick (100 Hz): the cell still feels it
    assert not cell.read().new
    assert cell.overloaded and cell.status().level == ERROR
    assert "overload limit" in cell.status().message and "200" in cell.status().message
    for _ in range(10):
        cell.step(TICK_S, 10.0)
    assert cell.status().level == ERROR  # latched
    cell.clear_overload()
    assert cell.status().level == OK and cell.read().value == 10.0


def test_tension_resolution_and_variance() -> None:
    cell = TensionSensor(TensionSensorConfig(), make_generator(5, "tension"))
    cell.step(0.0, 12.3456)
    assert cell.read().value / 0.01 == pytest.approx(round(cell.read().value / 0.01), abs=1e-9)
    assert cell.variance_n2 == pytest.approx(0.02**2 + 0.01**2 / 12.0)
