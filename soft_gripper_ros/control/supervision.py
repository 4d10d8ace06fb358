"""Fault detection a bench controller can do from its own commands and sensors (pure).

A real controller cannot see an injected fault; it sees what its transducers read after what
was commanded. :class:`PressureSupervisor` watches every valve channel the controller commands,
against the last command the valve accepted from anyone (the controller's own, or a user's
command on the valve's topic: :meth:`PressureSupervisor.observed`):

* **no pressure rise**: the channel charges to a setpoint of at least ``min_setpoint_kpa`` and
  the measured gauge pressure stays below ``rise_fraction`` x the setpoint for ``rise_time_s``
  (a valve stuck closed, a supply that dropped below the setpoint, a leak the valve cannot make
  up; the bench's healthy rise to 90 % takes 66-321 ms at 30-150 kPa, 001 Table 2);
* **pressure above the command**: the measured gauge pressure stays more than
  ``overpressure_margin_kpa`` above the commanded one (0 while venting) for ``rise_time_s``
  (a valve stuck open);
* **lost sensor**: no valid (finite) sample of a channel that had delivered one for
  ``sensor_timeout_s`` (a silent or NaN-reporting transducer; 0.05 s = 5 periods of the 100 Hz
  DAQ).

Each check returns the cause as one line naming the channel, the measured and commanded
values and the threshold; the controller aborts with it (``sim/participants/grasp_controller``).
The thresholds live in the bench config, ``controller.supervision`` (:class:`SupervisionParams`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.devices.valves import directional_rejection, setpoint_rejection
from soft_gripper_ros.fields import ConfigError, Section, spec
from soft_gripper_ros.models.constants import P_ATM_PA


class SupervisionConfigError(ConfigError):
    """Invalid ``controller.supervision`` section."""


@dataclass(frozen=True)
class SupervisionParams(Section):
    """Thresholds of :class:`PressureSupervisor` (module doc).

    :param enabled: run the checks.
    :param min_setpoint_kpa: smallest charged setpoint whose rise is checked [kPa gauge].
    :param rise_fraction: fraction of the setpoint the pressure must reach within
        ``rise_time_s`` [-].
    :param rise_time_s: how long a pressure may stay too low / too high [s].
    :param overpressure_margin_kpa: measured minus commanded gauge pressure that counts as too
        high [kPa].
    :param sensor_timeout_s: longest time without a valid sample of a channel [s].
    """

    ERROR = SupervisionConfigError

    enabled: bool = spec(True, "", "run the bench-fault checks")
    min_setpoint_kpa: float = spec(
        10.0, "kPa", "smallest charged setpoint whose rise is checked", low=0.0, high=1000.0
    )
    rise_fraction: float = spec(
        0.5,
        "",
        "fraction of the setpoint the pressure must reach within rise_time_s",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    rise_time_s: float = spec(
        1.0, "s", "longest time a pressure may stay too low / too high", low=0.0, high=60.0,
        low_open=True,
    )  # fmt: skip
    overpressure_margin_kpa: float = spec(
        50.0, "kPa", "measured above commanded pressure that counts as too high", low=0.0,
        high=1000.0, low_open=True,
    )  # fmt: skip
    sensor_timeout_s: float = spec(
        0.05, "s", "longest time without a valid sample of a channel", low=0.0, high=60.0,
        low_open=True,
    )  # fmt: skip


def supervision_params(data: Any, file: str = "bench config") -> SupervisionParams | None:
    """``controller.supervision`` of a bench config: None/absent = no supervision, a mapping =
    validated :class:`SupervisionParams` (``enabled: false`` also gives None)."""
    if data is None:
        return None
    if isinstance(data, SupervisionParams):
        params = data
    else:
        if not isinstance(data, Mapping):
            raise SupervisionConfigError.at(
                file, "controller.supervision", data, "must be a mapping of key -> value"
            )
        params = SupervisionParams.from_dict(data, file=file, path="controller.supervision")
    return params if params.enabled else None


@dataclass
class _Channel:
    setpoint_pa: float = 0.0  # last commanded, gauge
    charge: bool = False
    low_since: float | None = None
    high_since: float | None = None
    last_valid_s: float | None = None
    measured_pa: float = math.nan  # last valid sample, gauge


class PressureSupervisor:
    """The checks of the module doc over the controller's valve channels.

    :param params: thresholds.
    :param channels: the valve channels (each has a transducer ``/sensors/pressure/<ch>``).
    """

    def __init__(
        self,
        params: SupervisionParams,
        channels: Sequence[str],
        max_setpoint_pa: Mapping[str, float] | None = None,
    ) -> None:
        self.params = params
        self._ch = {ch: _Channel() for ch in channels}
        self._max_setpoint_pa = dict(max_setpoint_pa or {})
        """Per channel: the largest setpoint its valve accepts [Pa gauge] (absent: no bound)."""

    def command(
        self, channel: str, setpoint_gauge_pa: float | None = None, charge: bool | None = None
    ) -> None:
        """The controller commanded a channel (either field may be None: unchanged)."""
        c = self._ch.get(channel)
        if c is None:
            return
        if setpoint_gauge_pa is not None:
            c.setpoint_pa = float(setpoint_gauge_pa)
        if charge is not None:
            c.charge = bool(charge)

    def observed(self, channel: str, setpoint_gauge_pa: Any = None, charge: Any = None) -> None:
        """A command seen on the channel's valve topic, from any publisher: the controller's
        own, or a user's (``ros2 topic pub /valves/p1/set_pressure ...`` while no sequence
        runs). The valve applies it, so the checks follow it as they follow the controller's
        own; a value the valve rejects (a setpoint that is not a number in [0, its
        ``max_setpoint_gauge_pa``], a directional value that is not a bool) changes nothing,
        as it changes nothing at the valve."""
        high = self._max_setpoint_pa.get(channel, math.inf)
        if setpoint_gauge_pa is not None and setpoint_rejection(setpoint_gauge_pa, high) is None:
            self.command(channel, setpoint_gauge_pa=float(setpoint_gauge_pa))
        if charge is not None and directional_rejection(charge) is None:
            self.command(channel, charge=bool(charge))

    def reset(self, vented: bool = False) -> None:
        """Forget the running timers (a ``reset``: the checks start afresh); ``vented``: every
        channel was commanded to 0 and vented (an abort)."""
        for c in self._ch.values():
            c.low_since = c.high_since = None
            if vented:
                c.setpoint_pa, c.charge = 0.0, False

    def sample(self, channel: str, time_s: float, pressure_pa: float) -> None:
        """A transducer sample [Pa abs] (NaN: an invalid one) received at ``time_s``."""
        c = self._ch.get(channel)
        if c is None:
            return
        if math.isfinite(pressure_pa):
            c.last_valid_s = time_s
            c.measured_pa = pressure_pa - P_ATM_PA

    def check(self, time_s: float) -> str | None:
        """The first fault found at ``time_s`` (one line naming it), or None."""
        p = self.params
        for name, c in self._ch.items():
            if c.last_valid_s is not None and time_s - c.last_valid_s > p.sensor_timeout_s + 1e-9:
                return (
                    f"lost sensor /sensors/pressure/{name}: no valid sample for "
                    f"{time_s - c.last_valid_s:.3f} s (more than sensor_timeout_s="
                    f"{p.sensor_timeout_s:g} s)"
                )
            if c.last_valid_s is None:
                continue
            target = c.setpoint_pa if c.charge else 0.0
            low = (
                c.charge
                and c.setpoint_pa >= 1e3 * p.min_setpoint_kpa
                and c.measured_pa < p.rise_fraction * c.setpoint_pa
            )
            c.low_since = (time_s if c.low_since is None else c.low_since) if low else None
            if c.low_since is not None and time_s - c.low_since >= p.rise_time_s - 1e-9:
                return (
                    f"no pressure rise on {name}: {c.measured_pa / 1e3:.1f} kPa measured, "
                    f"{c.setpoint_pa / 1e3:.1f} kPa commanded, below {p.rise_fraction:g} of it "
                    f"for {time_s - c.low_since:.2f} s (rise_time_s={p.rise_time_s:g}; valve "
                    "stuck closed, supply drop or leak?)"
                )
            high = c.measured_pa > target + 1e3 * p.overpressure_margin_kpa
            c.high_since = (time_s if c.high_since is None else c.high_since) if high else None
            if c.high_since is not None and time_s - c.high_since >= p.rise_time_s - 1e-9:
                return (
                    f"pressure above the command on {name}: {c.measured_pa / 1e3:.1f} kPa "
                    f"measured, {target / 1e3:.1f} kPa commanded"
                    f"{'' if c.charge else ' (venting)'} for {time_s - c.high_since:.2f} s "
                    f"(overpressure_margin_kpa={p.overpressure_margin_kpa:g}; valve stuck open?)"
                )
        return None


__all__ = [
    "PressureSupervisor",
    "SupervisionConfigError",
    "SupervisionParams",
    "supervision_params",
]
