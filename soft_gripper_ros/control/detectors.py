"""Contact and stall detection from joint states (pure, deterministic).

Two criteria, either one means the fingers hold something:

* **contact** - any segment moment on the object above ``moment_threshold_nm`` for at least
  ``contact_time_s`` (the plant reports the torque a segment exerts on the object, ~0 when the
  segment is free; 001_48d883bd2c40a80c.txt Eq. (23)-(25) enveloping grip);
* **stall** - every segment speed below ``velocity_threshold_rad_s`` for ``stall_time_s`` while
  the line pressure is above ``min_pressure_pa``: the fingers are pressurized but do not move,
  as in the stall check of ros2_controllers' gripper action controller. The speeds are low-pass
  filtered first (exact first-order lag, time constant ``filter_time_constant_s``) so zero-mean
  velocity jitter does not break or fake the time window.

Stall is only meaningful while the pressure is still rising (a ramp): a free finger that has
reached its equilibrium bend under a constant pressure also stops moving.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


class DetectorError(ValueError):
    """Invalid contact-detector configuration."""


def _check_positive(name: str, value: float | None, allow_zero: bool = False) -> None:
    if value is None:
        return
    ok = math.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        bound = "[0, inf)" if allow_zero else "(0, inf)"
        raise DetectorError(f"{name}={value} must be in {bound}")


@dataclass(frozen=True)
class ContactConfig:
    """Thresholds of the contact/stall detector (SI units).

    :param moment_threshold_nm: segment moment that means contact [N m]; None disables it.
    :param velocity_threshold_rad_s: filtered segment speed below which a segment counts as
        still [rad/s]; None disables stall detection.
    :param stall_time_s: how long every segment must stay still [s].
    :param min_pressure_pa: gauge line pressure above which stall counts [Pa].
    :param filter_time_constant_s: time constant of the speed low-pass filter [s]; 0 = raw.
    :param contact_time_s: how long a moment must stay above threshold [s]; 0 = first sample.
    """

    moment_threshold_nm: float | None = 0.02
    velocity_threshold_rad_s: float | None = 0.05
    stall_time_s: float = 0.1
    min_pressure_pa: float = 5000.0
    filter_time_constant_s: float = 0.02
    contact_time_s: float = 0.01

    def __post_init__(self) -> None:
        if self.moment_threshold_nm is None and self.velocity_threshold_rad_s is None:
            raise DetectorError(
                "moment_threshold_nm=None and velocity_threshold_rad_s=None: enable at least one"
            )
        _check_positive("moment_threshold_nm", self.moment_threshold_nm)
        _check_positive("velocity_threshold_rad_s", self.velocity_threshold_rad_s)
        _check_positive("stall_time_s", self.stall_time_s)
        _check_positive("min_pressure_pa", self.min_pressure_pa, allow_zero=True)
        _check_positive("filter_time_constant_s", self.filter_time_constant_s, allow_zero=True)
        _check_positive("contact_time_s", self.contact_time_s, allow_zero=True)


@dataclass(frozen=True)
class Detection:
    """A detected contact or stall.

    :param kind: ``"contact"`` (moment criterion) or ``"stall"``.
    :param onset_time_s: start of the window that confirmed it [s].
    :param onset_pressure_pa: gauge line pressure at the onset [Pa].
    :param time_s: the instant the window was complete [s].
    """

    kind: str
    onset_time_s: float
    onset_pressure_pa: float
    time_s: float


class ContactDetector:
    """Feed one sample per tick with :meth:`update`; returns a :class:`Detection` once confirmed.

    :param config: thresholds.
    """

    def __init__(self, config: ContactConfig) -> None:
        self._config = config
        self.reset()

    @property
    def config(self) -> ContactConfig:
        """The thresholds in use."""
        return self._config

    @property
    def filtered_speed_rad_s(self) -> float:
        """Largest filtered segment speed after the last update [rad/s] (inf before any)."""
        if self._filtered is None:
            return math.inf
        return max((abs(v) for v in self._filtered), default=math.inf)

    def reset(self) -> None:
        """Forget the filter state and any open window."""
        self._filtered: list[float] | None = None
        self._last_time_s: float | None = None
        self._moment_onset: tuple[float, float] | None = None
        self._stall_onset: tuple[float, float] | None = None

    def _filter(self, time_s: float, velocity_rad_s: Sequence[float]) -> None:
        if self._filtered is None or len(self._filtered) != len(velocity_rad_s):
            self._filtered = [v if math.isfinite(v) else math.inf for v in velocity_rad_s]
            self._last_time_s = time_s
            return
        dt_s = time_s - (self._last_time_s if self._last_time_s is not None else time_s)
        self._last_time_s = time_s
        tau_s = self._config.filter_time_constant_s
        # exact discretization of the first-order lag over dt_s (sample-and-hold input)
        alpha = 1.0 if tau_s == 0.0 else 1.0 - math.exp(-max(dt_s, 0.0) / tau_s)
        for i, v in enumerate(velocity_rad_s):
            if not math.isfinite(v):
                continue  # a dropped sample keeps the filter where it is
            old = self._filtered[i]
            self._filtered[i] = v if not math.isfinite(old) else old + alpha * (v - old)

    def update(
        self,
        time_s: float,
        line_pressure_pa: float,
        velocity_rad_s: Sequence[float],
        moment_nm: Sequence[float],
    ) -> Detection | None:
        """Advance the detector by one sample.

        :param time_s: sample time [s], non-decreasing.
        :param line_pressure_pa: gauge pressure of the lines feeding the fingers [Pa].
        :param velocity_rad_s: segment angular velocities [rad/s] (9).
        :param moment_nm: segment moments on the object [N m] (9); non-finite = no contact.
        :returns: the detection when a window completes at this sample, else None. Moment
            contact wins over stall when both complete together.
        """
        cfg = self._config
        if cfg.moment_threshold_nm is not None:
            over = any(math.isfinite(x) and x > cfg.moment_threshold_nm for x in moment_nm)
            if not over:
                self._moment_onset = None
            else:
                if self._moment_onset is None:
                    self._moment_onset = (time_s, line_pressure_pa)
                t0, p0 = self._moment_onset
                if time_s - t0 >= cfg.contact_time_s - 1e-12:
                    return Detection("contact", t0, p0, time_s)
        if cfg.velocity_threshold_rad_s is not None:
            self._filter(time_s, velocity_rad_s)
            still = (
                math.isfinite(line_pressure_pa)
                and line_pressure_pa > cfg.min_pressure_pa
                and self.filtered_speed_rad_s < cfg.velocity_threshold_rad_s
            )
            if not still:
                self._stall_onset = None
            else:
                if self._stall_onset is None:
                    self._stall_onset = (time_s, line_pressure_pa)
                t0, p0 = self._stall_onset
                if time_s - t0 >= cfg.stall_time_s - 1e-12:
                    return Detection("stall", t0, p0, time_s)
        return None
