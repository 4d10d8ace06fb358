"""Node parameters from the one field spec (soft_gripper_ros.nodes.params)."""

from __future__ import annotations

import math

import pytest

from soft_gripper_ros.fields import ConfigError, Field
from soft_gripper_ros.nodes.params import (
    BENCH_CONFIG_PARAM,
    DIAGNOSTICS_PERIOD_PARAM,
    ParameterError,
    ParamSpec,
    declare_and_read,
    participant_param,
    section_params,
)

TICK = ParamSpec("tick_period_s", 0.002, "Simulated time per tick [s].", low=1e-5, high=0.1)


def test_paramspec_is_a_field_with_the_old_signature() -> None:
    assert isinstance(TICK, Field) and TICK.read_only and TICK.kind is None
    assert participant_param("plant").default == "plant"
    assert BENCH_CONFIG_PARAM.name == "bench_config"
    assert DIAGNOSTICS_PERIOD_PARAM.validate(2) == 2.0  # ints promoted for float parameters
    assert ParamSpec("topics", [], "Topics.", kind="string_array").validate(("a",)) == ["a"]
    with pytest.raises(ValueError, match="kind="):
        ParamSpec("x", [], "X.", kind="strings")


def test_descriptor_carries_description_unit_range_and_read_only() -> None:
    d = TICK.descriptor()
    assert d.description == "Simulated time per tick [s]. Range [1e-05, 0.1]." and d.read_only
    (fp,) = d.floating_point_range
    assert (fp.from_value, fp.to_value) == (1e-5, 0.1)
    seed = ParamSpec("seed", 1, "Seed.", low=0, read_only=False).descriptor()
    assert seed.integer_range[0].from_value == 0 and not seed.read_only
    assert not ParamSpec("flag", True, "Flag.").descriptor().floating_point_range
    choice = ParamSpec("cancel_action", "hold", "What cancel does.", choices=("hold", "vent"))
    assert choice.descriptor().description == "What cancel does. One of: hold, vent."


def test_parameter_from_a_config_field() -> None:
    rate = Field("rate_hz", 1000.0, "sample rate", unit="Hz", low=0.0, high=1e6, low_open=True)
    param = ParamSpec.from_field(rate, read_only=False)
    d = param.descriptor()
    assert d.description == "sample rate [Hz]. Range (0, 1e+06]." and not d.read_only
    assert d.floating_point_range[0].to_value == 1e6
    with pytest.raises(ParameterError) as info:
        param.validate(0.0)
    assert str(info.value) == "ros parameter: rate_hz=0.0 must be in (0, 1e+06] (Hz): sample rate"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (-0.5, "ros parameter: tick_period_s=-0.5 must be in [1e-05, 0.1]: Simulated time"),
        (math.nan, "ros parameter: tick_period_s=nan must be a finite number in [1e-05, 0.1]"),
    ],
)
def test_validation_error_has_the_one_format(value: float, message: str) -> None:
    with pytest.raises(ParameterError) as info:
        TICK.validate(value)
    assert str(info.value).startswith(message)
    assert isinstance(info.value, ConfigError) and isinstance(info.value, ValueError)


def test_declare_and_read_validates_overrides_before_rclpy_does(rclpy_context) -> None:
    import rclpy
    from rclpy.parameter import Parameter

    specs = [TICK, ParamSpec("topics", [], "Topics.", kind="string_array")]
    good = rclpy.create_node(
        "params_good",
        context=rclpy_context,
        parameter_overrides=[Parameter("topics", value=["/a"])],
        start_parameter_services=False,
    )
    try:
        assert declare_and_read(good, specs) == {"tick_period_s": 0.002, "topics": ["/a"]}
        assert good.describe_parameter("tick_period_s").read_only
    finally:
        good.destroy_node()
    bad = rclpy.create_node(
        "params_bad",
        context=rclpy_context,
        parameter_overrides=[Parameter("tick_period_s", value=-0.5)],
        start_parameter_services=False,
    )
    try:
        with pytest.raises(ParameterError) as info:
            declare_and_read(bad, specs)
        assert str(info.value) == (
            "/params_bad: tick_period_s=-0.5 must be in [1e-05, 0.1]: Simulated time per tick [s]."
        )
    finally:
        bad.destroy_node()


def test_section_params_expose_a_device_config() -> None:
    from soft_gripper_ros.devices.sensors import LaserDisplacementConfig

    specs = {p.name: p for p in section_params(LaserDisplacementConfig, "laser.")}
    assert specs["laser.rate_hz"].default == 2000.0 and specs["laser.rate_hz"].unit == "Hz"
    assert specs["laser.bandwidth_hz"].default == math.inf  # None = ideal; ROS has no None
    assert specs["laser.origin_m"].default == [0.0, 0.0, 0.0]
    assert specs["laser.max_range_m"].descriptor().description == (
        "farthest measurable distance [m]. Range (min_range_m, 100]."
    )
    values = {k.removeprefix("laser."): p.default for k, p in specs.items()}
    assert LaserDisplacementConfig.from_dict(values).bandwidth_hz is None
