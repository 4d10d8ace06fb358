"""Smoke test of the plant benchmark (soft_gripper_ros/perf/plant.py): tiny spans, no ROS.

Not a speed test (figures come from ``soft-gripper benchmark``): it checks the measurement runs
and returns the benchmark keys with sane values.
"""

from __future__ import annotations

import math

from soft_gripper_ros.perf.plant import measure_plant


def test_measure_plant_tiny_returns_the_benchmark_keys() -> None:
    result = measure_plant(tiny=True)
    for key in (
        "plant_rtf_9ch",
        "plant_angle_error_rad",
        "plant_speedup_vs_lsoda",
        "plant_rtf_90ch",
    ):
        assert math.isfinite(result[key]) and result[key] >= 0.0, key
    assert result["plant_angle_error_rad"] < 1e-3  # substep / 10 reference, RK4: h^4
    assert result["plant_steps"] > 0 and result["plant_rk4_steps"] >= result["plant_steps"]
