"""Per-segment response times (001 Sec. 4.2, Fig. 12) from segment-angle traces."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.control.metrics import MetricError, segment_response_times_s


def test_first_order_segments_give_their_rise_times() -> None:
    t = np.arange(-0.05, 1.0, 0.001)
    taus = (0.02, 0.04, 0.08)  # tip, middle, root
    angles = np.stack([np.where(t < 0, 0.0, 1.0 - np.exp(-t / tau)) for tau in taus], axis=1)
    times = segment_response_times_s(t, angles, 0.0)
    for got, tau in zip(times, taus, strict=True):
        assert got == pytest.approx(tau * math.log(10.0), rel=0.02)  # 90 % of a first-order lag
    assert times[0] < times[1] < times[2]


def test_a_segment_without_a_response_is_nan_and_shapes_are_checked() -> None:
    t = np.arange(-0.05, 0.5, 0.001)
    angles = np.zeros((t.size, 3))
    angles[:, 0] = np.where(t < 0, 0.0, 1.0)
    times = segment_response_times_s(t, angles, 0.0)
    assert times[0] == pytest.approx(0.0, abs=1e-3) and math.isnan(times[1])
    with pytest.raises(MetricError, match="must be"):
        segment_response_times_s(t, angles[:, :2], 0.0)
