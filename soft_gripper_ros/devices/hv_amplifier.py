"""Emulated high-voltage amplifier for DEA grippers (EMCO Q101-5 style).

000_8ebb97c6a9db4847.txt Sect. 3 (text before Fig. 13): "The output voltage can be adjusted
between 0 and 5.4 kV by adjusting the voltage amplifier (EMCO Q101-5) ... The maximum operating
current is only 50 uA". That is all the paper says about the amplifier; the rest is a generic
current-limited HV supply model with stated assumptions:

* Voltage loop: the output follows the setpoint with a first-order lag ``tau = time_constant_s``
  (assumed 10 ms: DC-DC HV converters respond in milliseconds) and an optional slew-rate limit.
* Current limit (000: 50 uA): the load is a capacitance ``C`` (the DEA film) in parallel with a
  leakage conductance ``G``; the supply current is ``I = C dV/dt + G V`` (Kirchhoff at the
  output node) and is bounded to ``[-sink_current_limit_a, current_limit_a]``. When the bound is
  hit, the output ramps at ``dV/dt = (I_lim - G V) / C`` (with ``G = 0``: ``I_lim / C``), solved
  exactly per substep: ``V(t) = I/G + (V0 - I/G) exp(-G t / C)``.
* Discharge: the real converter cannot actively sink; its output bleeder discharges the load. We
  model that as a sink current limit (default 50 uA as well, an assumption).
* Enable / interlock: the output is driven to 0 V (through the sink limit) when disabled or when
  the interlock is open; the setpoint is kept.

Commands never raise (``write``, ``set_enabled``, ``set_interlock``): a bad one is rejected, the
previous command kept, and ``status()`` is WARN naming the field, the value and the range until
the next accepted command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.devices.sensors import (
    DeviceConfigError,
    SampleClock,
    check_real,
)
from soft_gripper_ros.devices.status import OK, WARN, DeviceStatus
from soft_gripper_ros.fields import Section, spec

__all__ = ["HighVoltageAmplifier", "HighVoltageAmplifierConfig", "HighVoltageReading"]


@dataclass(frozen=True)
class HighVoltageAmplifierConfig(Section):
    """Amplifier parameters.

    :param max_voltage_v: top of the command and output range [V] (000: 5.4 kV), (0, 1e5].
    :param current_limit_a: source current limit [A] (000: 50 uA), (0, 1].
    :param sink_current_limit_a: discharge (bleeder) current limit [A], (0, 1] (assumed = the
        source limit).
    :param time_constant_s: first-order voltage-loop time constant [s], [0, 10] (0 = ideal).
    :param max_slew_rate_v_per_s: slew limit [V/s], (0, 1e9], or None / inf (unlimited).
    :param max_substep_s: longest internal integration substep [s], (0, 0.01].
    :param monitor_noise_v: std of the voltage-monitor noise in ``read()`` [V], [0, 1000];
        needs a generator when > 0.
    :param monitor_noise_a: std of the current-monitor noise in ``read()`` [A], [0, 1e-3].
    """

    ERROR = DeviceConfigError

    max_voltage_v: float = spec(
        5400.0, "V", "top of the command and output range", low=0.0, high=1e5, low_open=True
    )
    current_limit_a: float = spec(
        50e-6, "A", "source current limit", low=0.0, high=1.0, low_open=True
    )
    sink_current_limit_a: float = spec(
        50e-6, "A", "discharge (bleeder) current limit", low=0.0, high=1.0, low_open=True
    )
    time_constant_s: float = spec(
        0.010, "s", "voltage-loop time constant, 0 = ideal", low=0.0, high=10.0
    )
    max_slew_rate_v_per_s: float | None = spec(
        None,
        "V/s",
        "slew-rate limit, inf = unlimited",
        type=float,
        optional=True,
        inf_is_none=True,
        low=0.0,
        high=1e9,
        low_open=True,
    )
    max_substep_s: float = spec(
        1e-4, "s", "longest internal integration substep", low=0.0, high=0.01, low_open=True
    )
    monitor_noise_v: float = spec(0.0, "V", "std of the voltage-monitor noise", low=0.0, high=1e3)
    monitor_noise_a: float = spec(0.0, "A", "std of the current-monitor noise", low=0.0, high=1e-3)


@dataclass(frozen=True)
class HighVoltageReading:
    """State of the amplifier after the last step.

    :param stamp_s: device time [s].
    :param setpoint_v: accepted output setpoint [V].
    :param output_voltage_v: output (load) voltage [V] (monitor noise included).
    :param output_current_a: output current [A], + = sourcing (monitor noise included).
    :param enabled: output enabled by command.
    :param interlock_closed: safety interlock closed (output allowed).
    :param current_limited: the current limit was active at the end of the last step.
    """

    stamp_s: float
    setpoint_v: float
    output_voltage_v: float
    output_current_a: float
    enabled: bool
    interlock_closed: bool
    current_limited: bool


class HighVoltageAmplifier:
    """Current-limited HV amplifier driving a capacitive, leaky load (see module docstring)."""

    def __init__(
        self, config: HighVoltageAmplifierConfig, rng: np.random.Generator | None = None
    ) -> None:
        """:param config: validated configuration.
        :param rng: generator for the monitor noise (required when a monitor noise is > 0).
        :raises DeviceConfigError: on a wrong config type or a missing generator.
        """
        if not isinstance(config, HighVoltageAmplifierConfig):
            raise DeviceConfigError(f"config={config!r} must be a HighVoltageAmplifierConfig")
        noisy = config.monitor_noise_v > 0.0 or config.monitor_noise_a > 0.0
        if rng is not None and not isinstance(rng, np.random.Generator):
            raise DeviceConfigError(f"rng={rng!r} must be a numpy.random.Generator or None")
        if noisy and rng is None:
            raise DeviceConfigError("rng=None: a generator is required when monitor noise > 0")
        self.config = config
        self._rng = rng
        self.reset()

    # -- commands (never raise) ---------------------------------------------------------------

    def write(self, setpoint_v: Any) -> bool:
        """Command an output voltage.

        :param setpoint_v: output setpoint [V] in [0, max_voltage_v].
        :returns: True if accepted; False if rejected (previous setpoint kept, status WARN).
        """
        limit = self.config.max_voltage_v
        ok = (
            not isinstance(setpoint_v, bool)
            and isinstance(setpoint_v, int | float | np.integer | np.floating)
            and math.isfinite(float(setpoint_v))
            and 0.0 <= float(setpoint_v) <= limit
        )
        if not ok:
            self._reject(f"setpoint_v={setpoint_v!r} must be in [0, {limit:g}] V")
            return False
        self._setpoint_v = float(setpoint_v)
        self._rejection = None
        return True

    def set_enabled(self, enabled: Any) -> bool:
        """Enable or disable the output (disabled -> discharges to 0 V).

        :param enabled: a bool.
        :returns: True if accepted, False if rejected (not a bool).
        """
        if not isinstance(enabled, bool | np.bool_):
            self._reject(f"enabled={enabled!r} must be a bool in {{True, False}}")
            return False
        self._enabled = bool(enabled)
        self._rejection = None
        return True

    def set_interlock(self, closed: Any) -> bool:
        """Set the safety-interlock input (open -> output forced to 0 V).

        :param closed: True when the interlock loop is closed (safe to energise).
        :returns: True if accepted, False if rejected (not a bool).
        """
        if not isinstance(closed, bool | np.bool_):
            self._reject(f"interlock_closed={closed!r} must be a bool in {{True, False}}")
            return False
        self._interlock_closed = bool(closed)
        return True

    # -- simulation ---------------------------------------------------------------------------

    def step(
        self, dt_s: float, load_capacitance_f: float, leakage_conductance_s: float = 0.0
    ) -> None:
        """Advance the output by ``dt_s`` into a ``C || G`` load.

        :param dt_s: time step [s], >= 0.
        :param load_capacitance_f: load capacitance [F], >= 0 (0 = purely resistive load).
        :param leakage_conductance_s: load leakage conductance [S], >= 0.
        :raises ValueError: on a negative or non-finite argument (a programming error).
        """
        dt = check_real("dt_s", dt_s, 0.0, math.inf, hi_open=True)
        capacitance = check_real("load_capacitance_f", load_capacitance_f, 0.0, 1.0)
        conductance = check_real("leakage_conductance_s", leakage_conductance_s, 0.0, 1.0)
        self._clock.advance(dt)
        if dt > 0.0:
            substeps = max(1, math.ceil(dt / self.config.max_substep_s - 1e-9))
            h = dt / substeps
            for _ in range(substeps):
                self._substep(h, capacitance, conductance)
        elif capacitance == 0.0:
            self._substep(0.0, capacitance, conductance)
        noise_v = noise_a = 0.0
        if self._rng is not None:
            noise_v, noise_a = self._rng.standard_normal(2)
        self._monitor_v = self._voltage_v + self.config.monitor_noise_v * float(noise_v)
        self._monitor_a = self._current_a + self.config.monitor_noise_a * float(noise_a)

    def _target_v(self) -> float:
        return self._setpoint_v if (self._enabled and self._interlock_closed) else 0.0

    def _substep(self, h: float, capacitance: float, conductance: float) -> None:
        """One substep: first-order + slew demand, then the current limit (exact formulas)."""
        cfg = self.config
        v0 = self._voltage_v
        target = self._target_v()
        tau = cfg.time_constant_s
        if h == 0.0 or tau == 0.0:
            v_demand = target
        else:
            v_demand = target + (v0 - target) * math.exp(-h / tau)
        if cfg.max_slew_rate_v_per_s is not None and h > 0.0:
            step_max = cfg.max_slew_rate_v_per_s * h
            v_demand = min(max(v_demand, v0 - step_max), v0 + step_max)
        i_max, i_min = cfg.current_limit_a, -cfg.sink_current_limit_a

        if capacitance == 0.0:
            # Purely resistive load: the output is static, I = G V within the limits.
            v_new = v_demand
            if conductance > 0.0:
                v_new = min(max(v_new, i_min / conductance), i_max / conductance)
            self._voltage_v = max(v_new, 0.0)
            self._current_a = conductance * self._voltage_v
            self._current_limited = not math.isclose(self._voltage_v, max(v_demand, 0.0))
            return

        # Average current the demanded move would need (C dV/dt + G V at the mid-point).
        rate = (v_demand - v0) / h
        current = capacitance * rate + conductance * 0.5 * (v0 + v_demand)
        if i_min <= current <= i_max:
            self._voltage_v = v_demand
            self._current_a = capacitance * rate + conductance * v_demand
            self._current_limited = False
            return
        i_lim = i_max if current > i_max else i_min
        if conductance > 0.0:
            v_inf = i_lim / conductance
            v_new = v_inf + (v0 - v_inf) * math.exp(-conductance * h / capacitance)
        else:
            v_new = v0 + i_lim * h / capacitance
        # Never pass the demanded voltage (the limit only slows the move down).
        clamped = min(v_new, v_demand) if i_lim > 0.0 else max(v_new, v_demand)
        clamped = max(clamped, 0.0)
        self._voltage_v = clamped
        if clamped == v_new:
            self._current_a = i_lim
            self._current_limited = True
        else:  # the demand was reached within the substep: report the consistent mean current
            self._current_a = capacitance * (clamped - v0) / h + conductance * clamped
            self._current_limited = False

    # -- outputs ------------------------------------------------------------------------------

    @property
    def output_voltage_v(self) -> float:
        """True (noise-free) output voltage [V], for coupling to the actuator model."""
        return self._voltage_v

    @property
    def output_current_a(self) -> float:
        """True (noise-free) output current [A], + = sourcing."""
        return self._current_a

    def read(self) -> HighVoltageReading:
        """:returns: the output state after the last step."""
        return HighVoltageReading(
            stamp_s=self._clock.time_s,
            setpoint_v=self._setpoint_v,
            output_voltage_v=self._monitor_v,
            output_current_a=self._monitor_a,
            enabled=self._enabled,
            interlock_closed=self._interlock_closed,
            current_limited=self._current_limited,
        )

    def status(self) -> DeviceStatus:
        """:returns: WARN after a rejected command or with the interlock open, else OK."""
        values = {
            "setpoint_v": f"{self._setpoint_v:.6g}",
            "output_voltage_v": f"{self._voltage_v:.6g}",
            "output_current_a": f"{self._current_a:.6g}",
            "enabled": str(self._enabled),
            "interlock_closed": str(self._interlock_closed),
            "current_limited": str(self._current_limited),
        }
        if self._rejection is not None:
            return DeviceStatus(level=WARN, message=f"rejected: {self._rejection}", values=values)
        if not self._interlock_closed:
            return DeviceStatus(level=WARN, message="interlock open: output off", values=values)
        return DeviceStatus(level=OK, message="ok", values=values)

    def reset(self) -> None:
        """Power-on state: 0 V, setpoint 0, disabled, interlock closed, t = 0."""
        self._clock = SampleClock(1.0)  # used for its drift-free time only
        self._setpoint_v = 0.0
        self._enabled = False
        self._interlock_closed = True
        self._voltage_v = 0.0
        self._current_a = 0.0
        self._monitor_v = 0.0
        self._monitor_a = 0.0
        self._current_limited = False
        self._rejection: str | None = None

    def _reject(self, message: str) -> None:
        self._rejection = message
