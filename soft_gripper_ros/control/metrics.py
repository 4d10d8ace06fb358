"""Metrics computed from measured traces (pure functions, no ROS).

The response time of 001_48d883bd2c40a80c.txt Table 2 is not defined in the paper. We define it
as the 90 % rise time from the command: the time from the directional-valve command ``t_cmd_s``
until the measured fingertip displacement first covers 90 % of its final change,
``|y(t) - y0| >= 0.9 |y_final - y0|``, with ``y0`` the mean before the command and ``y_final``
the mean over the last ``final_window_fraction`` of the record. The crossing instant is linearly
interpolated between samples.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class MetricError(ValueError):
    """A trace cannot give the requested metric (too short, no change, bad arguments)."""


def response_time_s(
    time_s: Sequence[float],
    value: Sequence[float],
    t_cmd_s: float,
    fraction: float = 0.9,
    final_window_fraction: float = 0.1,
) -> float:
    """Rise time from a command to ``fraction`` of the final change of a measured trace.

    :param time_s: sample stamps [s], strictly increasing, shape (n,).
    :param value: measured samples (any unit), shape (n,); non-finite samples are ignored.
    :param t_cmd_s: the command instant [s]; samples before it give the initial value.
    :param fraction: part of the final change that counts as responded, in (0, 1].
    :param final_window_fraction: trailing part of the record averaged for the final value, in
        (0, 0.5].
    :returns: the response time [s] (>= 0).
    :raises MetricError: when the trace has no samples before/after the command, no finite
        change, or never reaches the threshold.
    """
    if not 0.0 < fraction <= 1.0:
        raise MetricError(f"fraction={fraction} must be in (0, 1]")
    if not 0.0 < final_window_fraction <= 0.5:
        raise MetricError(f"final_window_fraction={final_window_fraction} must be in (0, 0.5]")
    t = np.asarray(time_s, dtype=np.float64)
    y = np.asarray(value, dtype=np.float64)
    if t.shape != y.shape or t.ndim != 1:
        raise MetricError(f"time_s and value must be 1-D of equal length, got {t.shape}, {y.shape}")
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    before = t < t_cmd_s
    after = ~before
    if not before.any() or after.sum() < 4:
        raise MetricError(
            f"trace needs samples before and after t_cmd_s={t_cmd_s}: "
            f"{int(before.sum())} before, {int(after.sum())} after"
        )
    y0 = float(y[before][-5:].mean())
    t_a, y_a = t[after], y[after]
    n_final = max(1, int(round(final_window_fraction * t_a.size)))
    y_final = float(y_a[-n_final:].mean())
    change = y_final - y0
    if change == 0.0:
        raise MetricError("trace shows no change after the command")
    progress = (y_a - y0) / change
    hit = np.flatnonzero(progress >= fraction)
    if hit.size == 0:
        raise MetricError(f"trace never reaches {fraction:.0%} of its final change")
    i = int(hit[0])
    if i == 0:
        t_hit = float(t_a[0])
    else:
        p0, p1 = progress[i - 1], progress[i]
        t_hit = float(t_a[i - 1] + (fraction - p0) / (p1 - p0) * (t_a[i] - t_a[i - 1]))
    return max(0.0, t_hit - t_cmd_s)


def linear_fit_r2(x: Sequence[float], y: Sequence[float]) -> tuple[float, float, float]:
    """Least-squares line ``y = slope x + intercept`` and its coefficient of determination.

    :param x: abscissae, shape (n,), n >= 3.
    :param y: ordinates, shape (n,).
    :returns: ``(slope, intercept, r2)``.
    :raises MetricError: for fewer than 3 points or constant ``y``.
    """
    xa = np.asarray(x, dtype=np.float64)
    ya = np.asarray(y, dtype=np.float64)
    if xa.size < 3 or xa.shape != ya.shape:
        raise MetricError(f"need >= 3 paired points, got {xa.size} and {ya.size}")
    slope, intercept = np.polyfit(xa, ya, 1)
    residual = ya - (slope * xa + intercept)
    ss_tot = float(((ya - ya.mean()) ** 2).sum())
    if ss_tot == 0.0:
        raise MetricError("y is constant: R^2 undefined")
    return float(slope), float(intercept), 1.0 - float((residual**2).sum()) / ss_tot


def segment_response_times_s(
    time_s: Sequence[float],
    segment_angle_rad: Sequence[Sequence[float]],
    t_cmd_s: float,
    fraction: float = 0.9,
    final_window_fraction: float = 0.1,
) -> list[float]:
    """Per-segment response times (001 Sec. 4.2, Fig. 12): :func:`response_time_s` of each
    segment's bending angle, segment 1 (tip) first.

    001 follows each finger segment with the laser; here the segment angle (the sum of its 5
    joint angles, 001 Eq. (14)) of one finger is the measured trace.

    :param time_s: sample stamps [s], shape (n,).
    :param segment_angle_rad: (n, 3) segment angles [rad], column s-1 = segment s.
    :param t_cmd_s: directional-valve command instant [s].
    :returns: ``[t_tip, t_middle, t_root]`` [s]; nan where a segment gives no time.
    """
    angles = np.asarray(segment_angle_rad, dtype=np.float64)
    if angles.ndim != 2 or angles.shape[1] != 3:
        raise MetricError(f"segment_angle_rad shape={angles.shape} must be (n, 3)")
    out = []
    for s in range(3):
        try:
            out.append(
                response_time_s(time_s, angles[:, s], t_cmd_s, fraction, final_window_fraction)
            )
        except MetricError:
            out.append(float("nan"))
    return out
