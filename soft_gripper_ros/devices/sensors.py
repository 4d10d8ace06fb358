"""Emulated bench sensors of the E-Gripper test rig (001_48d883bd2c40a80c.txt, Sect. 4).

The bench of 001 (Figs. 9, 11, 13) measures the chamber pressure (proportional-valve loop), the
motion of a finger segment with a laser displacement sensor (Fig. 11, response times of Table 2)
and the gripping force with a JHBM-10 kg tension sensor between the sphere and the loading
cylinder (Fig. 13, Sect. 4.3.1). The paper gives no sensor specifications beyond the load cell's
capacity; the defaults below are those of typical industrial parts and are stated per field.

Common measurement model (every scalar sensor here), applied in this order:

1. optional first-order bandwidth ``bandwidth_hz`` (``None`` = ideal): the internal state ``y``
   follows the true value ``x`` with ``tau = 1 / (2 pi bandwidth_hz)``, discretised exactly for a
   zero-order-held input, ``y <- x + (y - x) exp(-dt / tau)``, updated on *every* ``step`` (also
   between samples); it starts settled on the first true value;
2. at a sample: ``m = y + offset + sigma * z`` with ``z ~ N(0, 1)``;
3. quantisation to ``resolution`` (``round(m / resolution) * resolution``; 0 = none);
4. range check on the quantised value: saturation (pressure, tension) or REP 117 codes (laser).

Sample grid rule (identical for all devices here, camera included): sample instants are
``t_m = m / rate_hz`` for ``m = 0, 1, 2, ...`` from ``t = 0``. The device keeps its own time (sum
of the ``dt_s`` it was stepped with, a compensated sum so ticks never drift off the grid). A
``step`` that crosses (reaches) one or more grid instants takes **one** sample, of the true
value passed to that ``step``, stamped with the device time after the step, and reports it with
``new = True``; otherwise ``read()`` repeats the latest sample with ``new = False``. One noise
draw is consumed per grid instant crossed (only the last is used), so the number of draws
depends only on the grid and the elapsed time, never on the tick pattern. Examples with 2 ms
ticks: 1 kHz -> a sample every tick; 500 Hz -> every tick; 100 Hz -> every 5th tick; 30 Hz ->
at the first tick at or after each 33.3 ms instant. ``step(0.0, x)`` at ``t = 0`` takes the
``m = 0`` sample (the lockstep bench publishes at tick 0 without stepping, so a participant
that wants a t = 0 reading calls ``step(0.0, x)`` once).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, NamedTuple, TypeVar

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.devices.status import ERROR, OK, WARN, DeviceStatus
from soft_gripper_ros.fields import ConfigError, Field, Section, build, join_path, spec
from soft_gripper_ros.models.constants import GRAVITY_M_S2

__all__ = [
    "DeviceConfigError",
    "FirstOrderLag",
    "LaserDisplacementConfig",
    "LaserDisplacementSensor",
    "PressureTransducer",
    "PressureTransducerConfig",
    "Sample",
    "SampleClock",
    "TensionSensor",
    "TensionSensorConfig",
    "check_real",
    "check_vector3",
    "config_from_dict",
    "quantise",
]

_NS_PER_S: int = 1_000_000_000
_GRID_EPS: float = 1e-6
"""Tolerance (in sample periods) when deciding that a grid instant has been reached."""


class DeviceConfigError(ConfigError):
    """Invalid device configuration (root error of the devices in this package)."""


# --------------------------------------------------------------------------- validation helpers

BANDWIDTH: dict[str, Any] = {
    "type": float,
    "optional": True,
    "inf_is_none": True,
    "low": 0.0,
    "high": 1e9,
    "low_open": True,
}
"""Field options of an optional first-order bandwidth: None / inf (ideal) or (0, 1e9] Hz."""


def check_real(
    name: str,
    value: Any,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Validate a finite real number in a range (a function argument; see :mod:`fields`).

    :param name: field name used in the error message.
    :param value: candidate value (int or float, not bool).
    :param lo: lower bound.
    :param hi: upper bound.
    :param lo_open: exclude ``lo`` itself.
    :param hi_open: exclude ``hi`` itself.
    :returns: ``value`` as float.
    :raises DeviceConfigError: naming the field, the value and the allowed range.
    """
    if type(value) is float and (
        lo < value < hi or (value == lo and not lo_open) or (value == hi and not hi_open)
    ):
        return value  # hot path (every device step): a float inside the range, no error text
    spec_ = Field(
        name,
        type=float,
        low=None if lo == -math.inf else lo,
        high=None if hi == math.inf else hi,
        low_open=lo_open,
        high_open=hi_open,
    )
    return float(spec_.check(value, file="", error=DeviceConfigError))


def check_vector3(name: str, value: Any, *, unit: bool = False) -> NDArray[np.float64]:
    """Validate a finite 3-vector (a function argument; see :mod:`fields`).

    :param name: field name used in the error message.
    :param value: sequence of 3 numbers.
    :param unit: normalise to unit length (a zero vector is rejected).
    :returns: a new read-only float64 array of shape (3,).
    :raises DeviceConfigError: if the shape is not (3,), an entry is not finite, or ``unit`` and
        the norm is below 1e-12.
    """
    spec_ = Field(name, type=list, item=float, length=3, unit_vector=unit, as_array=True)
    return spec_.check(value, file="", error=DeviceConfigError)


def _check_optional_bandwidth(name: str, value: Any) -> float | None:
    """Validate an optional bandwidth: ``None`` or ``inf`` (ideal) or a number in (0, 1e9] Hz."""
    return Field(name, unit="Hz", **BANDWIDTH).check(value, file="", error=DeviceConfigError)


_ConfigT = TypeVar("_ConfigT")


def config_from_dict(
    cls: type[_ConfigT], data: Mapping[str, Any], *, file: str | None = None, path: str = ""
) -> _ConfigT:
    """Build a config dataclass from a mapping (YAML/ROS parameters), rejecting unknown keys.

    A :class:`~soft_gripper_ros.fields.Section` is validated field by field (file and key path
    in the message); another dataclass gets its defaults for missing keys and validates itself
    in ``__post_init__``.

    :param cls: a dataclass type.
    :param data: field name -> value.
    :param file: source for error messages (default: the class name).
    :param path: key path of the section in the file.
    :returns: the validated configuration.
    :raises DeviceConfigError: on an unknown key or an invalid value.
    """
    if isinstance(cls, type) and issubclass(cls, Section):
        return build(cls, data, file=file, path=path, error=DeviceConfigError)
    source = file or cls.__name__
    if not isinstance(data, Mapping):
        raise DeviceConfigError.at(source, path, data, "must be a mapping of key -> value")
    known = sorted(f.name for f in fields(cls))  # type: ignore[arg-type]
    unknown = sorted(str(k) for k in data if k not in known)
    if unknown:
        raise DeviceConfigError.at(
            source,
            join_path(path, unknown[0]),
            data[unknown[0]],
            f"is an unknown key; allowed: {', '.join(known)}",
        )
    return cls(**dict(data))


# --------------------------------------------------------------------------- building blocks


def quantise(value: float, resolution: float) -> float:
    """Round ``value`` to the nearest multiple of ``resolution`` (0 = no quantisation).

    :param value: measured value (any unit).
    :param resolution: step in the same unit, >= 0.
    :returns: the quantised value; non-finite values pass through unchanged.
    """
    if resolution <= 0.0 or not math.isfinite(value):
        return value
    return round(value / resolution) * resolution


@dataclass(frozen=True)
class Sample:
    """One sensor reading.

    :param stamp_s: device time of the sample [s] (``nan`` before the first sample).
    :param value: measured value in SI units (Pa, m, N); ``+-inf`` per REP 117 for a laser out
        of range, ``nan`` when there is no reading.
    :param valid: the value is inside the measuring range and usable.
    :param new: the sample was taken during the last ``step``.
    """

    stamp_s: float
    value: float
    valid: bool
    new: bool


_NO_SAMPLE = Sample(stamp_s=math.nan, value=math.nan, valid=False, new=False)


class SampleClock:
    """Device time and the fixed sample grid ``t_m = m / rate_hz`` (see the module docstring).

    The time is the compensated (Neumaier) sum of the steps, so it stays within a few ulp of
    the exact sum for any step pattern (2 ms ticks, 1/30 s frames, ...) and never drifts off
    the grid; a grid instant counts as reached ``1e-6`` periods early to absorb rounding.
    """

    def __init__(self, rate_hz: float) -> None:
        """:param rate_hz: sample rate [Hz], > 0."""
        self._rate_hz = check_real("rate_hz", rate_hz, 0.0, 1e9, lo_open=True)
        self._time_s = 0.0
        self._compensation_s = 0.0
        self._last_index = -1

    @property
    def rate_hz(self) -> float:
        """Sample rate [Hz]."""
        return self._rate_hz

    @property
    def time_s(self) -> float:
        """Device time [s] (compensated sum of the steps)."""
        return self._time_s + self._compensation_s

    @property
    def time_ns(self) -> int:
        """Device time rounded to integer nanoseconds (for message stamps)."""
        return round(self.time_s * _NS_PER_S)

    def advance(self, dt_s: float) -> int:
        """Advance the device time and count the grid instants reached.

        :param dt_s: time step [s], finite and >= 0.
        :returns: number of grid instants in (t_before, t_after] (plus ``m = 0`` on the first
            call); 0 means no sample is due.
        :raises ValueError: if ``dt_s`` is negative or not finite.
        """
        dt_checked = check_real("dt_s", dt_s, 0.0, math.inf, hi_open=True)
        total = self._time_s + dt_checked
        if abs(self._time_s) >= dt_checked:
            self._compensation_s += (self._time_s - total) + dt_checked
        else:
            self._compensation_s += (dt_checked - total) + self._time_s
        self._time_s = total
        index = math.floor(self.time_s * self._rate_hz + _GRID_EPS)
        crossed = index - self._last_index
        if crossed > 0:
            self._last_index = index
            return crossed
        return 0

    def reset(self) -> None:
        """Back to t = 0 with no sample taken."""
        self._time_s = 0.0
        self._compensation_s = 0.0
        self._last_index = -1


class FirstOrderLag:
    """First-order sensor bandwidth, exact for a zero-order-held input.

    ``tau dy/dt = x - y`` with ``tau = 1 / (2 pi f_c)``, so over a step ``dt`` with ``x`` held:
    ``y <- x + (y - x) exp(-dt / tau)``. ``bandwidth_hz = None`` is an ideal (pass-through)
    sensor. The first input initialises ``y`` (the sensor starts settled).
    """

    def __init__(self, bandwidth_hz: float | None) -> None:
        """:param bandwidth_hz: -3 dB bandwidth [Hz] (> 0) or ``None`` for no lag."""
        bandwidth = _check_optional_bandwidth("bandwidth_hz", bandwidth_hz)
        self._tau_s = None if bandwidth is None else 1.0 / (2.0 * math.pi * bandwidth)
        self._state: float | None = None

    @property
    def time_constant_s(self) -> float:
        """Time constant tau [s] (0 for an ideal sensor)."""
        return 0.0 if self._tau_s is None else self._tau_s

    def update(self, dt_s: float, true_value: float) -> float:
        """Advance by ``dt_s`` with the input held at ``true_value``.

        :param dt_s: step [s], >= 0.
        :param true_value: input (a non-finite input resets the state to it).
        :returns: the filtered value.
        """
        if self._tau_s is None or self._state is None or not math.isfinite(self._state):
            self._state = float(true_value)
        elif not math.isfinite(true_value):
            self._state = float(true_value)
        else:
            decay = math.exp(-dt_s / self._tau_s)
            self._state = true_value + (self._state - true_value) * decay
        return self._state

    def reset(self) -> None:
        """Forget the state (next input initialises it)."""
        self._state = None


class _Reading(NamedTuple):
    """Outcome of the range check of one quantised measurement (a tuple: built every sample)."""

    value: float
    valid: bool
    level: int
    message: str


class _ScalarSensor:
    """Shared sampling, bandwidth, noise and quantisation of the scalar sensors."""

    _quantity: str = "value"

    def __init__(
        self,
        *,
        rng: np.random.Generator,
        rate_hz: float,
        bandwidth_hz: float | None,
        noise_sigma: float,
        offset: float,
        resolution: float,
    ) -> None:
        if not isinstance(rng, np.random.Generator):
            raise DeviceConfigError(f"rng={rng!r} must be a numpy.random.Generator")
        self._rng = rng
        self._clock = SampleClock(rate_hz)
        self._lag = FirstOrderLag(bandwidth_hz)
        self._noise_sigma = noise_sigma
        self._offset = offset
        self._resolution = resolution
        self._sample = _NO_SAMPLE
        self._level = OK
        self._message = "no sample yet"
        self._sample_count = 0

    # -- public API -----------------------------------------------------------------------

    @property
    def rate_hz(self) -> float:
        """Sample rate [Hz]."""
        return self._clock.rate_hz

    @property
    def time_s(self) -> float:
        """Device time [s]."""
        return self._clock.time_s

    @property
    def variance(self) -> float:
        """Measurement variance in squared SI units: ``sigma^2 + resolution^2 / 12``.

        The second term is the variance of a uniform quantisation error.
        """
        return self._noise_sigma**2 + self._resolution**2 / 12.0

    def read(self) -> Sample:
        """:returns: the latest sample (``new`` tells whether the last step took it)."""
        return self._sample

    def status(self) -> DeviceStatus:
        """:returns: health from the latest sample (WARN out of range / saturated)."""
        return DeviceStatus(level=self._level, message=self._message, values=self._values())

    def reset(self) -> None:
        """Back to t = 0, no sample, filter unset (the generator is not rewound)."""
        self._clock.reset()
        self._lag.reset()
        self._sample = _NO_SAMPLE
        self._level = OK
        self._message = "no sample yet"
        self._sample_count = 0

    # -- shared machinery -----------------------------------------------------------------

    def _advance(self, dt_s: float, true_value: float) -> None:
        """Filter, and take a sample if a grid instant was reached (see module docstring)."""
        clock = self._clock
        crossed = clock.advance(dt_s)
        filtered = self._lag.update(dt_s, float(true_value))
        if crossed == 0:
            sample = self._sample
            if sample.new:
                self._sample = Sample(sample.stamp_s, sample.value, sample.valid, False)
            return
        # one draw per grid instant crossed (the stream stays the device's), the last one used;
        # a scalar draw is the same number as a 1-element array draw
        rng = self._rng
        z = rng.standard_normal() if crossed == 1 else float(rng.standard_normal(crossed)[-1])
        measured = quantise(filtered + self._offset + self._noise_sigma * z, self._resolution)
        value, valid, self._level, self._message = self._classify(measured)
        self._sample = Sample(clock._time_s + clock._compensation_s, value, valid, True)  # noqa: SLF001
        self._sample_count += 1

    def _classify(self, measured: float) -> _Reading:
        raise NotImplementedError

    def _values(self) -> dict[str, str]:
        return {
            "rate_hz": f"{self.rate_hz:g}",
            "samples": str(self._sample_count),
            "stamp_s": f"{self._sample.stamp_s:.6f}",
            self._quantity: f"{self._sample.value:.9g}",
            "valid": str(self._sample.valid),
        }


def _saturate(name: str, measured: float, lo: float, hi: float) -> _Reading:
    """Range check of a saturating sensor: clip to [lo, hi], invalid + WARN outside."""
    if math.isnan(measured):
        return _Reading(math.nan, False, WARN, f"{name}: no reading (input not a number)")
    if measured < lo:
        return _Reading(
            lo, False, WARN, f"{name}={measured:.6g} below range [{lo:g}, {hi:g}]: saturated"
        )
    if measured > hi:
        return _Reading(
            hi, False, WARN, f"{name}={measured:.6g} above range [{lo:g}, {hi:g}]: saturated"
        )
    return _Reading(measured, True, OK, "ok")


# --------------------------------------------------------------------------- pressure


@dataclass(frozen=True)
class PressureTransducerConfig(Section):
    """Absolute pressure transducer on a valve channel / chamber line.

    Defaults (the paper gives no transducer data): a 0-1 MPa absolute piezoresistive
    transmitter, which covers 001's working range (0-150 kPa gauge, ~250 kPa abs) with margin;
    sigma 200 Pa (0.02 % FS noise), 16-bit converter over the span (1e6 / 65536 = 15.26 Pa),
    500 Hz bandwidth (sub-ms response, negligible against the 66-321 ms of 001 Table 2),
    sampled at 1 kHz.

    :param rate_hz: sample rate [Hz], (0, 1e6].
    :param bandwidth_hz: first-order bandwidth [Hz], (0, 1e9], or None / inf (ideal).
    :param noise_sigma_pa: std of the additive Gaussian noise [Pa], [0, 1e5].
    :param offset_pa: zero offset added to every sample [Pa], [-1e5, 1e5].
    :param resolution_pa: quantisation step [Pa], [0, 1e5] (0 = none).
    :param min_pa: lower end of the measuring range, absolute [Pa], >= 0.
    :param max_pa: upper end of the measuring range, absolute [Pa], (min_pa, 1e8].
    """

    ERROR = DeviceConfigError

    rate_hz: float = spec(1000.0, "Hz", "sample rate", low=0.0, high=1e6, low_open=True)
    bandwidth_hz: float | None = spec(
        500.0, "Hz", "first-order bandwidth, inf = ideal", **BANDWIDTH
    )
    noise_sigma_pa: float = spec(200.0, "Pa", "std of the Gaussian noise", low=0.0, high=1e5)
    offset_pa: float = spec(0.0, "Pa", "zero offset of every sample", low=-1e5, high=1e5)
    resolution_pa: float = spec(
        1e6 / 65536.0, "Pa", "quantisation step, 0 = none", low=0.0, high=1e5
    )
    min_pa: float = spec(0.0, "Pa", "lower end of the range, absolute", low=0.0, high=1e8)
    max_pa: float = spec(
        1e6, "Pa", "upper end of the range, absolute", low="min_pa", high=1e8, low_open=True
    )


class PressureTransducer(_ScalarSensor):
    """Absolute pressure transducer: absolute Pa in, absolute Pa out.

    Outside ``[min_pa, max_pa]`` the output saturates at the rail, ``valid = False`` and the
    status is WARN. :attr:`variance_pa2` is the value for ``sensor_msgs/FluidPressure.variance``.
    """

    _quantity = "pressure_pa"

    def __init__(self, config: PressureTransducerConfig, rng: np.random.Generator) -> None:
        """:param config: validated configuration. :param rng: this device's own generator."""
        if not isinstance(config, PressureTransducerConfig):
            raise DeviceConfigError(f"config={config!r} must be a PressureTransducerConfig")
        self.config = config
        super().__init__(
            rng=rng,
            rate_hz=config.rate_hz,
            bandwidth_hz=config.bandwidth_hz,
            noise_sigma=config.noise_sigma_pa,
            offset=config.offset_pa,
            resolution=config.resolution_pa,
        )

    @property
    def variance_pa2(self) -> float:
        """Measurement variance [Pa^2] (noise + quantisation), for FluidPressure.variance."""
        return self.variance

    def step(self, dt_s: float, pressure_pa: float) -> None:
        """Advance the sensor.

        :param dt_s: time step [s], >= 0.
        :param pressure_pa: true absolute pressure at the end of the step [Pa].
        """
        self._advance(dt_s, pressure_pa)

    def _classify(self, measured: float) -> _Reading:
        return _saturate("pressure_pa", measured, self.config.min_pa, self.config.max_pa)


# --------------------------------------------------------------------------- laser


@dataclass(frozen=True)
class LaserDisplacementConfig(Section):
    """Laser triangulation displacement sensor (001 Fig. 11, item 7).

    Defaults (no data in the paper): a 30-130 mm triangulation head (100 mm span), 10 um
    resolution, 20 um noise, sampled at 2 kHz, no extra bandwidth limit (the head's averaging is
    inside the sample period), spot divergence 5 mrad. The sensor sits at ``origin_m`` in the
    palm frame and looks along ``beam_direction`` (normalised on construction).

    :param origin_m: beam origin in the palm frame [m], (3,).
    :param beam_direction: beam direction in the palm frame, (3,), non-zero (normalised).
    :param min_range_m: nearest measurable distance [m], [0, 100).
    :param max_range_m: farthest measurable distance [m], (min_range_m, 100].
    :param rate_hz: sample rate [Hz], (0, 1e6].
    :param bandwidth_hz: first-order bandwidth [Hz], (0, 1e9], or None / inf (ideal).
    :param noise_sigma_m: std of the additive Gaussian noise [m], [0, 0.01].
    :param offset_m: zero offset [m], [-0.01, 0.01].
    :param resolution_m: quantisation step [m], [0, 0.01].
    :param field_of_view_rad: beam divergence for sensor_msgs/Range [rad], [0, pi).
    :param max_lateral_offset_m: a target farther than this from the beam axis gives no return
        (+inf); None / inf = the target is always on the beam (pure projection).
    """

    ERROR = DeviceConfigError

    origin_m: Sequence[float] = spec(
        (0.0, 0.0, 0.0), "m", "beam origin in the palm frame", length=3, as_array=True
    )
    beam_direction: Sequence[float] = spec(
        (0.0, 0.0, 1.0),
        "",
        "beam direction in the palm frame (normalised)",
        length=3,
        unit_vector=True,
        as_array=True,
    )
    min_range_m: float = spec(
        0.030, "m", "nearest measurable distance", low=0.0, high=100.0, high_open=True
    )
    max_range_m: float = spec(
        0.130, "m", "farthest measurable distance", low="min_range_m", high=100.0, low_open=True
    )
    rate_hz: float = spec(2000.0, "Hz", "sample rate", low=0.0, high=1e6, low_open=True)
    bandwidth_hz: float | None = spec(None, "Hz", "first-order bandwidth, inf = ideal", **BANDWIDTH)
    noise_sigma_m: float = spec(20e-6, "m", "std of the Gaussian noise", low=0.0, high=0.01)
    offset_m: float = spec(0.0, "m", "zero offset", low=-0.01, high=0.01)
    resolution_m: float = spec(10e-6, "m", "quantisation step, 0 = none", low=0.0, high=0.01)
    field_of_view_rad: float = spec(
        0.005, "rad", "beam divergence", low=0.0, high=math.pi, high_open=True
    )
    max_lateral_offset_m: float | None = spec(
        None,
        "m",
        "largest distance of the target from the beam axis with a return, inf = any",
        type=float,
        optional=True,
        inf_is_none=True,
        low=0.0,
        high=100.0,
    )


class LaserDisplacementSensor(_ScalarSensor):
    """Laser displacement sensor measuring the distance to a target point along its beam.

    True distance = projection of the target on the beam, ``(target - origin) . beam_direction``.
    Out of range follows REP 117 / ``sensor_msgs/Range``: ``-inf`` when closer than
    ``min_range_m`` (also a target behind the head), ``+inf`` when beyond ``max_range_m`` or off
    the beam (no return), ``nan`` for a non-finite target; ``valid = False`` and status WARN in
    all three cases.
    """

    _quantity = "distance_m"

    def __init__(self, config: LaserDisplacementConfig, rng: np.random.Generator) -> None:
        """:param config: validated configuration. :param rng: this device's own generator."""
        if not isinstance(config, LaserDisplacementConfig):
            raise DeviceConfigError(f"config={config!r} must be a LaserDisplacementConfig")
        self.config = config
        self._no_return = False
        super().__init__(
            rng=rng,
            rate_hz=config.rate_hz,
            bandwidth_hz=config.bandwidth_hz,
            noise_sigma=config.noise_sigma_m,
            offset=config.offset_m,
            resolution=config.resolution_m,
        )

    @property
    def field_of_view_rad(self) -> float:
        """Beam divergence [rad] (``sensor_msgs/Range.field_of_view``)."""
        return self.config.field_of_view_rad

    @property
    def min_range_m(self) -> float:
        """Nearest measurable distance [m] (``sensor_msgs/Range.min_range``)."""
        return self.config.min_range_m

    @property
    def max_range_m(self) -> float:
        """Farthest measurable distance [m] (``sensor_msgs/Range.max_range``)."""
        return self.config.max_range_m

    def true_distance_m(self, target_position_m: Sequence[float] | NDArray[np.float64]) -> float:
        """Noise-free distance along the beam.

        :param target_position_m: target point in the palm frame [m], (3,).
        :returns: ``(target - origin) . beam_direction`` [m] (nan if the target is not finite).
        :raises ValueError: if the target does not have 3 entries.
        """
        return float(np.dot(self._relative(target_position_m), self.config.beam_direction))

    @staticmethod
    def _target(target_position_m: Sequence[float] | NDArray[np.float64]) -> NDArray[np.float64]:
        """The target as a (3,) float64 array (a (3,) float64 array passes as it is)."""
        if (
            type(target_position_m) is np.ndarray
            and target_position_m.dtype == np.float64
            and target_position_m.shape == (3,)
        ):
            return target_position_m
        target = np.asarray(target_position_m, dtype=np.float64).reshape(-1)
        if target.shape != (3,):
            raise ValueError(f"target_position_m shape={target.shape} must be (3,)")
        return target

    def _relative(
        self, target_position_m: Sequence[float] | NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``target - origin`` [m], (3,)."""
        return self._target(target_position_m) - self.config.origin_m

    def step(self, dt_s: float, target_position_m: Sequence[float] | NDArray[np.float64]) -> None:
        """Advance the sensor.

        :param dt_s: time step [s], >= 0.
        :param target_position_m: true target point at the end of the step, palm frame [m], (3,).
        """
        config = self.config
        relative = self._relative(target_position_m)
        distance = float(np.dot(relative, config.beam_direction))  # = true_distance_m
        self._no_return = False
        limit = config.max_lateral_offset_m
        if limit is not None and math.isfinite(distance):
            lateral = relative - distance * config.beam_direction
            # = np.linalg.norm(lateral): sqrt of lateral . lateral
            self._no_return = bool(math.sqrt(float(lateral.dot(lateral))) > limit)
        self._advance(dt_s, distance)

    def _classify(self, measured: float) -> _Reading:
        lo, hi = self.config.min_range_m, self.config.max_range_m
        if math.isnan(measured):
            return _Reading(math.nan, False, WARN, "distance_m: no reading (target not finite)")
        if self._no_return:
            return _Reading(math.inf, False, WARN, "distance_m: target off the beam, no return")
        if measured < lo:
            return _Reading(
                -math.inf, False, WARN, f"distance_m={measured:.6g} too close, range [{lo}, {hi}]"
            )
        if measured > hi:
            return _Reading(
                math.inf, False, WARN, f"distance_m={measured:.6g} too far, range [{lo}, {hi}]"
            )
        return _Reading(measured, True, OK, "ok")


# --------------------------------------------------------------------------- tension


TENSION_CAPACITY_N: float = 10.0 * GRAVITY_M_S2
"""Rated capacity of the JHBM-10 kg tension sensor (001 Sect. 4.3.1): 10 kgf = 98.07 N."""


@dataclass(frozen=True)
class TensionSensorConfig(Section):
    """S-type load cell in the sphere's pull line (001 Fig. 13 item 11, "JHBM-10 kg").

    Defaults: capacity 10 kgf = 98.07 N (the part name); safe overload 150 % of capacity (the
    usual limit load of such load cells; beyond it the cell may be damaged -> latched ERROR);
    sigma 0.02 N (0.02 % FS), resolution 0.01 N, 100 Hz amplifier bandwidth, sampled at 1 kHz.

    :param capacity_n: rated capacity [N], (0, 1e5]; the range is [-capacity, +capacity].
    :param overload_limit_n: true force magnitude that latches an overload ERROR [N],
        [capacity_n, 1e6].
    :param rate_hz: sample rate [Hz], (0, 1e6].
    :param bandwidth_hz: first-order bandwidth [Hz], (0, 1e9], or None / inf (ideal).
    :param noise_sigma_n: std of the additive Gaussian noise [N], [0, 100].
    :param offset_n: zero offset [N], [-100, 100].
    :param resolution_n: quantisation step [N], [0, 100].
    """

    ERROR = DeviceConfigError

    capacity_n: float = spec(
        TENSION_CAPACITY_N, "N", "rated capacity", low=0.0, high=1e5, low_open=True
    )
    overload_limit_n: float = spec(
        1.5 * TENSION_CAPACITY_N,
        "N",
        "true force magnitude that latches an overload ERROR",
        low="capacity_n",
        high=1e6,
    )
    rate_hz: float = spec(1000.0, "Hz", "sample rate", low=0.0, high=1e6, low_open=True)
    bandwidth_hz: float | None = spec(
        100.0, "Hz", "first-order bandwidth, inf = ideal", **BANDWIDTH
    )
    noise_sigma_n: float = spec(0.02, "N", "std of the Gaussian noise", low=0.0, high=100.0)
    offset_n: float = spec(0.0, "N", "zero offset", low=-100.0, high=100.0)
    resolution_n: float = spec(0.01, "N", "quantisation step, 0 = none", low=0.0, high=100.0)


class TensionSensor(_ScalarSensor):
    """Load cell in the pull line: force [N], + = tension (pulling the sphere from the palm).

    Beyond ``+-capacity_n`` the reading saturates at the rail, ``valid = False``, status WARN.
    A true force beyond ``overload_limit_n`` (checked on every step, sampled or not, since the
    cell feels it regardless of the converter) latches :attr:`overloaded` and status ERROR until
    :meth:`clear_overload` or :meth:`reset`.
    """

    _quantity = "force_n"

    def __init__(self, config: TensionSensorConfig, rng: np.random.Generator) -> None:
        """:param config: validated configuration. :param rng: this device's own generator."""
        if not isinstance(config, TensionSensorConfig):
            raise DeviceConfigError(f"config={config!r} must be a TensionSensorConfig")
        self.config = config
        self._overloaded = False
        self._peak_overload_n = 0.0
        super().__init__(
            rng=rng,
            rate_hz=config.rate_hz,
            bandwidth_hz=config.bandwidth_hz,
            noise_sigma=config.noise_sigma_n,
            offset=config.offset_n,
            resolution=config.resolution_n,
        )

    @property
    def overloaded(self) -> bool:
        """An overload beyond ``overload_limit_n`` happened (latched)."""
        return self._overloaded

    @property
    def variance_n2(self) -> float:
        """Measurement variance [N^2] (noise + quantisation)."""
        return self.variance

    def step(self, dt_s: float, force_n: float) -> None:
        """Advance the sensor.

        :param dt_s: time step [s], >= 0.
        :param force_n: true force in the line at the end of the step [N], + = tension.
        """
        if math.isfinite(force_n) and abs(force_n) > self.config.overload_limit_n:
            self._overloaded = True
            self._peak_overload_n = max(self._peak_overload_n, abs(force_n))
        self._advance(dt_s, force_n)

    def clear_overload(self) -> None:
        """Acknowledge a latched overload (the operator checked the cell)."""
        self._overloaded = False
        self._peak_overload_n = 0.0

    def reset(self) -> None:
        """Back to t = 0, no sample, overload cleared."""
        super().reset()
        self.clear_overload()

    def status(self) -> DeviceStatus:
        """:returns: ERROR while an overload is latched, else the saturation WARN/OK."""
        base = super().status()
        if not self._overloaded:
            return base
        limit = self.config.overload_limit_n
        message = (
            f"force_n={self._peak_overload_n:.6g} exceeded overload limit "
            f"[-{limit:g}, {limit:g}] N: check the load cell, then clear_overload()"
        )
        values = dict(base.values, overloaded="True")
        return DeviceStatus(level=ERROR, message=message, values=values)

    def _classify(self, measured: float) -> _Reading:
        capacity = self.config.capacity_n
        return _saturate("force_n", measured, -capacity, capacity)
