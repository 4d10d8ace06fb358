"""Emulated bench valves: proportional pressure valve + 3/2 solenoid directional valve.

The bench of 001_48d883bd2c40a80c.txt (Fig. 9, 11, 13): proportional pressure valves set the
segment pressures, a solenoid directional valve charges/vents, behind a reducing valve (the
supply/line pressure). A :class:`ValveChannel` is one proportional valve followed by one
directional valve; it offers the chamber line a :class:`PortState` (docs/CONTRACTS.md) that the
plant turns into orifice flows (001 Eq. (21)-(22)).

What the plant integrates (``feed_model: main_stage``, the default): :meth:`ValveChannel.drive`
hands the plant a :class:`~soft_gripper_ros.models.regulator.ValveDrive` per channel (pilot set
pressure, directional state, supply, conductances, band, hose volume) and the plant integrates
the regulator's main stage (ISO 6358 conductance from the supply, relief to atmosphere, opening a
continuous function of set minus *outlet* pressure), the hose volume and the directional valve
together with the chambers (:mod:`soft_gripper_ros.models.regulator`). The device keeps what a
device does: command validation, set-point quantisation and limits, the electronics' set-point
filter, the solenoid's switching delay. This replaces the regulator loop closed on the previous
tick's line pressure, a sampled-data artefact that limit-cycled with the tip chambers.

Legacy port models (:meth:`ValveChannel.port`, kept for the ROS port topic until the nodes move
to drives):

* ``"regulated_source"``: the outlet pressure p_out(t) follows the setpoint (first order and/or
  rate limited) and the chamber line fills/exhausts through the valve area from/into p_out.
  The fill is then an approach to p_set from a source *at* p_set: the time to settle hardly
  depends on the pressure.
* ``"line_regulator"`` (default): a relieving regulator that throttles the measured line
  pressure: supply path from the supply pressure with opening clip((p_set - p_line) / band, 0, 1),
  exhaust path to atmosphere with opening clip((p_line - p_set - deadband) / band, 0, 1), both
  through a first-order spool lag. The fill is choked from the supply until p_set is reached,
  so the rise time grows ~linearly with p_set, as 001 Table 2 (66 ... 321 ms at 30 ... 150 kPa).

Bad commands (NaN, out of range, wrong type) never raise: they are rejected, the previous
command is kept, and :meth:`ValveChannel.status` reports WARN naming the field, value and range
until the next accepted command. Configuration errors raise :class:`ValveConfigError`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from soft_gripper_ros.devices.status import OK, WARN, DeviceStatus
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.pneumatics import iso6358_effective_area_m2, series_area_scalar_m2
from soft_gripper_ros.models.regulator import ValveDrive

__all__ = [
    "CLOSED_PORT",
    "DirectionalValveParams",
    "FEED_MODELS",
    "PortState",
    "ProportionalPressureValve",
    "ProportionalValveParams",
    "SolenoidDirectionalValve",
    "ValveChannel",
    "ValveChannelParams",
    "ValveConfigError",
    "ValveDrive",
    "load_valve_channels",
]

FEED_MODELS: tuple[str, ...] = ("main_stage", "line_regulator", "regulated_source")
STANDARD_CHANNELS: tuple[str, ...] = ("p1", "p2", "p3", "load")


class ValveConfigError(ValueError):
    """Invalid valve configuration (field, value and allowed range in the message)."""


@dataclass(frozen=True)
class PortState:
    """What a valve channel offers the chamber line (docs/CONTRACTS.md).

    :param source_pressure_pa: absolute upstream pressure feeding the line [Pa].
    :param source_area_m2: effective area of the feeding path [m^2] (0 = closed).
    :param sink_pressure_pa: absolute pressure the line exhausts into [Pa].
    :param sink_area_m2: effective area of the exhaust path [m^2] (0 = closed).
    """

    source_pressure_pa: float
    source_area_m2: float
    sink_pressure_pa: float
    sink_area_m2: float


CLOSED_PORT: PortState = PortState(P_ATM_PA, 0.0, P_ATM_PA, 0.0)
"""A port with both paths closed."""


def _check(name: str, value: Any, low: float, high: float, low_open: bool = False) -> float:
    bracket = "(" if low_open else "["
    if isinstance(value, bool):
        raise ValveConfigError(f"{name}={value!r} must be a number in {bracket}{low:g}, {high:g}]")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValveConfigError(
            f"{name}={value!r} must be a number in {bracket}{low:g}, {high:g}]"
        ) from None
    ok = not math.isnan(number) and (number > low if low_open else number >= low)
    if not (ok and number <= high):
        raise ValveConfigError(f"{name}={value!r} must be in {bracket}{low:g}, {high:g}]")
    return number


@dataclass(frozen=True)
class ProportionalValveParams:
    """Proportional pressure valve (relieving regulator), all pressures gauge.

    :param supply_pressure_gauge_pa: line pressure behind the reducing valve [Pa], (0, 1e6].
    :param max_setpoint_gauge_pa: largest accepted setpoint [Pa], (0, supply].
    :param time_constant_s: first-order lag of the internal reference [s], [0, 10] (0 = none).
    :param rate_limit_pa_s: slew-rate limit of the reference [Pa/s], (0, inf] (inf = none).
    :param deadband_pa: a setpoint error below this does not start a correction [Pa], [0, 1e4].
    :param resolution_pa: setpoint quantisation step [Pa], [0, 1e4] (0 = continuous).
    :param flow_area_m2: effective area of the supply path [m^2], (0, 1e-3].
    :param exhaust_area_m2: effective area of the relief (exhaust) path [m^2], (0, 1e-3].
    :param sonic_conductance_m3_s_pa: ISO 6358 C [m^3/(s Pa)]; if > 0 it replaces both areas
        by the equivalent effective area (:func:`pneumatics.iso6358_effective_area_m2`).
    :param feed_model: ``"main_stage"`` (default), ``"line_regulator"`` or
        ``"regulated_source"`` (module doc; only :meth:`ValveChannel.port` reads it).
    :param proportional_band_pa: set minus outlet pressure for full opening [Pa], (0, 1e6].
    :param spool_time_constant_s: spool lag of ``line_regulator`` [s], [0, 1].
    :param critical_ratio: ISO 6358 critical pressure ratio b of the main stage and the relief
        [-], [0, 0.99].
    :param hose_volume_m3: regulator outlet + hose + manifold up to the directional valve
        [m^3], (0, 1e-2].
    """

    supply_pressure_gauge_pa: float = 4.0e5
    max_setpoint_gauge_pa: float = 3.0e5
    time_constant_s: float = 0.005
    rate_limit_pa_s: float = math.inf
    deadband_pa: float = 200.0
    resolution_pa: float = 100.0
    flow_area_m2: float = 2.0e-6
    exhaust_area_m2: float = 2.0e-6
    sonic_conductance_m3_s_pa: float = 0.0
    feed_model: str = "main_stage"
    proportional_band_pa: float = 5.0e3
    spool_time_constant_s: float = 0.003
    critical_ratio: float = 0.3
    hose_volume_m3: float = 2.0e-5

    def __post_init__(self) -> None:
        supply = _check("supply_pressure_gauge_pa", self.supply_pressure_gauge_pa, 0, 1e6, True)
        _check("max_setpoint_gauge_pa", self.max_setpoint_gauge_pa, 0.0, supply, True)
        _check("time_constant_s", self.time_constant_s, 0.0, 10.0)
        _check("rate_limit_pa_s", self.rate_limit_pa_s, 0.0, math.inf, True)
        _check("deadband_pa", self.deadband_pa, 0.0, 1e4)
        _check("resolution_pa", self.resolution_pa, 0.0, 1e4)
        _check("flow_area_m2", self.flow_area_m2, 0.0, 1e-3, True)
        _check("exhaust_area_m2", self.exhaust_area_m2, 0.0, 1e-3, True)
        _check("sonic_conductance_m3_s_pa", self.sonic_conductance_m3_s_pa, 0.0, 1e-4)
        if self.feed_model not in FEED_MODELS:
            raise ValveConfigError(f"feed_model={self.feed_model!r} must be one of {FEED_MODELS}")
        _check("proportional_band_pa", self.proportional_band_pa, 0.0, 1e6, True)
        _check("spool_time_constant_s", self.spool_time_constant_s, 0.0, 1.0)
        _check("critical_ratio", self.critical_ratio, 0.0, 0.99)
        _check("hose_volume_m3", self.hose_volume_m3, 0.0, 1e-2, True)

    @property
    def supply_area_m2(self) -> float:
        """Effective supply-path area [m^2] (ISO 6358 conductance converted if given)."""
        if self.sonic_conductance_m3_s_pa > 0.0:
            return iso6358_effective_area_m2(self.sonic_conductance_m3_s_pa)
        return self.flow_area_m2

    @property
    def main_conductance_m3_s_pa(self) -> float:
        """ISO 6358 C of the main stage [m^3/(s Pa)]: ``sonic_conductance_m3_s_pa`` if > 0, else
        the conductance with the choked flow of ``flow_area_m2``."""
        if self.sonic_conductance_m3_s_pa > 0.0:
            return self.sonic_conductance_m3_s_pa
        return self.flow_area_m2 / iso6358_effective_area_m2(1.0)

    @property
    def relief_conductance_m3_s_pa(self) -> float:
        """ISO 6358 C of the relief path [m^3/(s Pa)] (as :attr:`main_conductance_m3_s_pa`)."""
        if self.sonic_conductance_m3_s_pa > 0.0:
            return self.sonic_conductance_m3_s_pa
        return self.exhaust_area_m2 / iso6358_effective_area_m2(1.0)

    @property
    def relief_area_m2(self) -> float:
        """Effective exhaust-path area [m^2] (ISO 6358 conductance converted if given)."""
        if self.sonic_conductance_m3_s_pa > 0.0:
            return iso6358_effective_area_m2(self.sonic_conductance_m3_s_pa)
        return self.exhaust_area_m2


@dataclass(frozen=True)
class DirectionalValveParams:
    """3/2 solenoid directional valve.

    :param switching_delay_s: delay from command to switch [s], [0, 1].
    :param flow_area_m2: effective area of the charge path P -> A [m^2], (0, 1e-3].
    :param exhaust_area_m2: effective area of the vent path A -> R [m^2], (0, 1e-3].
    """

    switching_delay_s: float = 0.008
    flow_area_m2: float = 1.5e-6
    exhaust_area_m2: float = 1.5e-6

    def __post_init__(self) -> None:
        _check("switching_delay_s", self.switching_delay_s, 0.0, 1.0)
        _check("flow_area_m2", self.flow_area_m2, 0.0, 1e-3, True)
        _check("exhaust_area_m2", self.exhaust_area_m2, 0.0, 1e-3, True)


@dataclass(frozen=True)
class ValveChannelParams:
    """One channel: proportional valve followed by a directional valve."""

    proportional: ProportionalValveParams = ProportionalValveParams()
    directional: DirectionalValveParams = DirectionalValveParams()

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], path: str = "valves") -> ValveChannelParams:
        """From ``{proportional: {...}, directional: {...}}``; missing keys take defaults."""
        if not isinstance(data, Mapping):
            raise ValveConfigError(f"{path}={data!r} must be a mapping")
        unknown = sorted(set(data) - {"proportional", "directional"})
        if unknown:
            raise ValveConfigError(f"{path}.{unknown[0]}: unknown key")
        sections: list[Any] = []
        for key, kind in (
            ("proportional", ProportionalValveParams),
            ("directional", DirectionalValveParams),
        ):
            raw = data.get(key, {}) or {}
            if not isinstance(raw, Mapping):
                raise ValveConfigError(f"{path}.{key}={raw!r} must be a mapping")
            allowed = set(kind.__dataclass_fields__)
            bad = sorted(set(raw) - allowed)
            if bad:
                raise ValveConfigError(
                    f"{path}.{key}.{bad[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
                )
            values = {
                k: (v if k == "feed_model" else _to_float(f"{path}.{key}.{k}", v))
                for k, v in raw.items()
            }
            try:
                sections.append(kind(**values))
            except ValveConfigError as error:
                raise ValveConfigError(f"{path}.{key}.{error}") from None
        return cls(proportional=sections[0], directional=sections[1])


def _to_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ValveConfigError(f"{name}={value!r} must be a number")
    try:
        return float(value)  # PyYAML reads 1e-6 as a string
    except (TypeError, ValueError):
        raise ValveConfigError(f"{name}={value!r} must be a number") from None


def setpoint_rejection(setpoint_gauge_pa: Any, max_setpoint_gauge_pa: float) -> str | None:
    """Why a proportional valve rejects this setpoint [Pa gauge] (a number in [0, max]), or None
    when it accepts it (:meth:`ProportionalPressureValve.write`, and the controller's supervision,
    which follows what the valves accept: control/supervision.py)."""
    high = max_setpoint_gauge_pa
    if isinstance(setpoint_gauge_pa, bool) or not isinstance(setpoint_gauge_pa, numbers.Real):
        return f"set_pressure_gauge_pa={setpoint_gauge_pa!r} must be a number in [0, {high:g}]"
    value = float(setpoint_gauge_pa)
    if not (math.isfinite(value) and 0.0 <= value <= high):
        return f"set_pressure_gauge_pa={value!r} must be in [0, {high:g}]"
    return None


def directional_rejection(charge: Any) -> str | None:
    """Why a directional valve rejects this command (not a bool), or None when it accepts it
    (:meth:`SolenoidDirectionalValve.write`, the supervision)."""
    if not isinstance(charge, bool | np.bool_):
        return f"directional_charge={charge!r} must be a bool (True charge, False vent)"
    return None


def load_valve_channels(
    section: Mapping[str, Any], channels: tuple[str, ...] = STANDARD_CHANNELS
) -> dict[str, ValveChannelParams]:
    """Parse the ``valves:`` section of config/egripper.yaml.

    Layout: ``default: {proportional: {...}, directional: {...}}`` applied to every channel,
    then per-channel entries (``p1``, ``p2``, ``p3``, ``load``) merged on top.

    :returns: channel name -> params, for every name in ``channels``.
    """
    if not isinstance(section, Mapping):
        raise ValveConfigError(f"valves={section!r} must be a mapping")
    unknown = sorted(set(section) - set(channels) - {"default"})
    if unknown:
        raise ValveConfigError(
            f"valves.{unknown[0]}: unknown channel (allowed: default, {', '.join(channels)})"
        )
    default = section.get("default", {}) or {}
    result = {}
    for name in channels:
        merged: dict[str, Any] = {k: dict(v or {}) for k, v in default.items()}
        for key, value in (section.get(name, {}) or {}).items():
            merged.setdefault(key, {}).update(value or {})
        result[name] = ValveChannelParams.from_dict(merged, path=f"valves.{name}")
    return result


@dataclass(frozen=True)
class ProportionalValveReading:
    """What the proportional valve reports (pressures: gauge unless the name says abs)."""

    setpoint_gauge_pa: float
    reference_gauge_pa: float
    outlet_pressure_pa: float
    spool_position: float


class ProportionalPressureValve:
    """Proportional pressure valve with the two feed models of the module doc.

    The commanded setpoint is quantised (``resolution_pa``); the internal reference follows it
    with a first-order lag (exact discretisation) and a slew-rate limit; a correction starts only
    when the error exceeds ``deadband_pa`` and then runs to the setpoint (hysteresis).
    """

    def __init__(self, params: ProportionalValveParams) -> None:
        self.params = params
        self._setpoint_gauge_pa = 0.0
        self._reference_gauge_pa = 0.0
        self._tracking = False
        self._spool = 0.0  # + supply open fraction, - exhaust open fraction
        self._line_pressure_pa = P_ATM_PA

    @property
    def setpoint_gauge_pa(self) -> float:
        """Last accepted setpoint [Pa gauge]."""
        return self._setpoint_gauge_pa

    def write(self, setpoint_gauge_pa: float) -> str | None:
        """Command a setpoint [Pa gauge]. Returns None if accepted, else the rejection text."""
        why = setpoint_rejection(setpoint_gauge_pa, self.params.max_setpoint_gauge_pa)
        if why is None:
            self._setpoint_gauge_pa = float(setpoint_gauge_pa)
        return why

    def _quantised(self) -> float:
        res = self.params.resolution_pa
        sp = self._setpoint_gauge_pa
        if res > 0.0:
            sp = round(sp / res) * res
        return min(max(sp, 0.0), self.params.max_setpoint_gauge_pa)

    def step(self, dt_s: float, line_pressure_pa: float) -> None:
        """Advance the reference and the spool by dt_s.

        :param line_pressure_pa: measured absolute line pressure (previous tick) [Pa].
        """
        p = self.params
        if math.isfinite(line_pressure_pa):
            self._line_pressure_pa = line_pressure_pa
        target = self._quantised()
        error = target - self._reference_gauge_pa
        if not self._tracking and abs(error) > p.deadband_pa:
            self._tracking = True
        if self._tracking and dt_s > 0.0:
            gain = 1.0 if p.time_constant_s == 0.0 else -math.expm1(-dt_s / p.time_constant_s)
            change = error * gain
            limit = p.rate_limit_pa_s * dt_s
            change = min(max(change, -limit), limit)
            self._reference_gauge_pa += change
            if abs(target - self._reference_gauge_pa) <= 1e-3:  # within 1 mPa: arrived
                self._reference_gauge_pa = target
                self._tracking = False
        if p.feed_model in ("main_stage", "line_regulator"):
            # main_stage: the plant integrates the main stage (ValveChannel.drive); this spool
            # only serves the legacy port() path
            measured = self._line_pressure_pa - P_ATM_PA
            supply = min(max((self._reference_gauge_pa - measured) / p.proportional_band_pa, 0), 1)
            exhaust = min(
                max(
                    (measured - self._reference_gauge_pa - p.deadband_pa) / p.proportional_band_pa,
                    0.0,
                ),
                1.0,
            )
            spool_target = supply if supply > 0.0 else -exhaust
            if p.spool_time_constant_s == 0.0:
                self._spool = spool_target
            else:
                self._spool += (spool_target - self._spool) * -math.expm1(
                    -dt_s / p.spool_time_constant_s
                )
        else:
            self._spool = 1.0

    @property
    def reference_gauge_pa(self) -> float:
        """Filtered, quantised set pressure the pilot holds [Pa gauge]."""
        return self._reference_gauge_pa

    def port(self) -> PortState:
        """Legacy: the valve outlet seen by the line (before the directional valve).

        ``main_stage`` has no port (the plant integrates the main stage); it is offered as the
        ``line_regulator`` port so the legacy port path still runs.
        """
        p = self.params
        if p.feed_model == "regulated_source":
            outlet = P_ATM_PA + self._reference_gauge_pa
            return PortState(outlet, p.supply_area_m2, outlet, p.relief_area_m2)
        return PortState(
            P_ATM_PA + p.supply_pressure_gauge_pa,
            max(self._spool, 0.0) * p.supply_area_m2,
            P_ATM_PA,
            max(-self._spool, 0.0) * p.relief_area_m2,
        )

    def read(self) -> ProportionalValveReading:
        """Setpoint, reference, outlet pressure (abs) and spool position."""
        if self.params.feed_model == "regulated_source":
            outlet = P_ATM_PA + self._reference_gauge_pa
        else:
            outlet = self._line_pressure_pa
        return ProportionalValveReading(
            self._setpoint_gauge_pa, self._reference_gauge_pa, outlet, self._spool
        )


class SolenoidDirectionalValve:
    """3/2 solenoid valve: ``charge`` connects the proportional outlet to the line, otherwise
    the line vents to atmosphere. The state follows a command after ``switching_delay_s``;
    a command that returns to the current state cancels a pending switch."""

    def __init__(self, params: DirectionalValveParams) -> None:
        self.params = params
        self._commanded = False
        self._active = False
        self._remaining_s = 0.0

    @property
    def charge_commanded(self) -> bool:
        """Last accepted command."""
        return self._commanded

    @property
    def charge_active(self) -> bool:
        """Actual spool state (after the switching delay)."""
        return self._active

    def write(self, charge: bool) -> str | None:
        """Command charge (True) or vent (False). Returns None if accepted, else the reason."""
        why = directional_rejection(charge)
        if why is not None:
            return why
        charge = bool(charge)
        if charge != self._commanded:
            self._commanded = charge
            self._remaining_s = self.params.switching_delay_s
            if charge == self._active:
                self._remaining_s = 0.0
            elif self._remaining_s == 0.0:
                self._active = charge
        return None

    def step(self, dt_s: float) -> None:
        """Advance the switching delay."""
        if self._active != self._commanded:
            self._remaining_s -= dt_s
            if self._remaining_s <= 1e-12:
                self._active = self._commanded
                self._remaining_s = 0.0

    def port(self, upstream: PortState) -> PortState:
        """Port seen by the chamber line given the proportional valve's port.

        Charging: both proportional paths in series with the charge path
        (1/A^2 = 1/A1^2 + 1/A2^2). Venting: source closed, sink atmosphere via the exhaust path.
        """
        if self._active:
            return PortState(
                upstream.source_pressure_pa,
                series_area_scalar_m2(upstream.source_area_m2, self.params.flow_area_m2),
                upstream.sink_pressure_pa,
                series_area_scalar_m2(upstream.sink_area_m2, self.params.flow_area_m2),
            )
        return PortState(upstream.source_pressure_pa, 0.0, P_ATM_PA, self.params.exhaust_area_m2)


@dataclass(frozen=True)
class ValveChannelReading:
    """Readout of one channel (pressures absolute unless the name says gauge)."""

    setpoint_gauge_pa: float
    reference_gauge_pa: float
    outlet_pressure_pa: float
    spool_position: float
    charge_commanded: bool
    charge_active: bool
    line_pressure_pa: float


class ValveChannel:
    """One bench channel: proportional pressure valve -> solenoid directional valve.

    :param params: channel parameters.
    :param name: channel name (``p1``, ``p2``, ``p3``, ``load``) used in status messages.
    """

    def __init__(self, params: ValveChannelParams | None = None, name: str = "p1") -> None:
        self.params = params if params is not None else ValveChannelParams()
        self.name = name
        self.proportional = ProportionalPressureValve(self.params.proportional)
        self.directional = SolenoidDirectionalValve(self.params.directional)
        self._line_pressure_pa = P_ATM_PA
        self._status = DeviceStatus(OK, "ok", {"channel": name})
        self.stuck: str | None = None
        """Injected fault: ``"open"`` / ``"closed"`` (the valve ignores its commands), or None."""
        self.supply_limit_gauge_pa: float | None = None
        """Injected fault: the supply dropped to this gauge pressure [Pa] (None: as configured)."""

    def set_fault(self, stuck: str | None = None, supply_gauge_pa: float | None = None) -> None:
        """Injected faults (``sim/participants/faults.py``), held until the next call.

        :param stuck: ``"open"``: the chambers are driven at the supply pressure whatever the
            commands (pilot at supply, directional valve charging); ``"closed"``: the outlet is
            blocked (charge path area 0: no flow in or out); None: normal.
        :param supply_gauge_pa: supply pressure after a drop [Pa gauge], >= 0 (never above the
            configured supply); None: as configured.
        :raises ValveConfigError: for another ``stuck`` value or a negative/non-finite supply.
        """
        if stuck not in (None, "open", "closed"):
            raise ValveConfigError(f"stuck={stuck!r} must be one of (None, 'open', 'closed')")
        if supply_gauge_pa is not None:
            _check("supply_gauge_pa", supply_gauge_pa, 0.0, math.inf)
        self.stuck = stuck
        self.supply_limit_gauge_pa = None if supply_gauge_pa is None else float(supply_gauge_pa)

    @property
    def fault_key(self) -> tuple[str | None, float | None]:
        """The injected faults as a hashable value (drive caches key on it)."""
        return (self.stuck, self.supply_limit_gauge_pa)

    def _record(self, rejection: str | None) -> bool:
        if rejection is None:
            self._status = DeviceStatus(OK, "ok", {"channel": self.name})
            return True
        self._status = DeviceStatus(
            WARN, f"{self.name}: rejected {rejection}", {"channel": self.name}
        )
        return False

    def write_setpoint(self, gauge_pa: float) -> bool:
        """Command the proportional valve [Pa gauge]; False (and WARN) if rejected."""
        return self._record(self.proportional.write(gauge_pa))

    def write_directional(self, charge: bool) -> bool:
        """Command the directional valve; False (and WARN) if rejected."""
        return self._record(self.directional.write(charge))

    def step(self, dt_s: float, line_pressure_pa: float) -> None:
        """Advance both valves by dt_s.

        :param line_pressure_pa: absolute chamber-line pressure the plant published at the
            previous tick (mean of the channel's chambers) [Pa]; a non-finite value is ignored
            (previous one kept) and reported as WARN.
        """
        if not (math.isfinite(dt_s) and dt_s >= 0.0):
            self._record(f"dt_s={dt_s!r} must be in [0, inf)")
            return
        if not (math.isfinite(line_pressure_pa) and line_pressure_pa >= 0.0):
            self._record(f"line_pressure_pa={line_pressure_pa!r} must be in [0, inf)")
        else:
            self._line_pressure_pa = line_pressure_pa
        self.proportional.step(dt_s, self._line_pressure_pa)
        self.directional.step(dt_s)

    def port(self) -> PortState:
        """Legacy port offered to each chamber of this channel (use :meth:`drive`)."""
        return self.directional.port(self.proportional.port())

    def drive(self) -> ValveDrive:
        """What the plant integrates over the next step (module doc): the pilot set pressure
        (quantised and filtered setpoint, absolute), the directional valve's actual state (after
        its switching delay), the supply, the ISO 6358 conductances, band and hose volume."""
        pp = self.params.proportional
        dp = self.params.directional
        supply_gauge = pp.supply_pressure_gauge_pa
        if self.supply_limit_gauge_pa is not None:
            supply_gauge = min(supply_gauge, self.supply_limit_gauge_pa)
        set_pa = P_ATM_PA + self.proportional.reference_gauge_pa
        charge = self.directional.charge_active
        charge_area = dp.flow_area_m2
        if self.stuck == "open":
            set_pa, charge = P_ATM_PA + supply_gauge, True
        elif self.stuck == "closed":
            charge, charge_area = True, 0.0  # outlet blocked: the chambers neither fill nor vent
        return ValveDrive(
            set_pressure_pa=set_pa,
            charge=charge,
            supply_pressure_pa=P_ATM_PA + supply_gauge,
            main_conductance_m3_s_pa=pp.main_conductance_m3_s_pa,
            relief_conductance_m3_s_pa=pp.relief_conductance_m3_s_pa,
            critical_ratio=pp.critical_ratio,
            proportional_band_pa=pp.proportional_band_pa,
            relief_offset_pa=pp.deadband_pa,
            hose_volume_m3=pp.hose_volume_m3,
            charge_area_m2=charge_area,
            exhaust_area_m2=dp.exhaust_area_m2,
        )

    def read(self) -> ValveChannelReading:
        """Setpoint, outlet pressure, spool position, directional states."""
        r = self.proportional.read()
        return ValveChannelReading(
            setpoint_gauge_pa=r.setpoint_gauge_pa,
            reference_gauge_pa=r.reference_gauge_pa,
            outlet_pressure_pa=r.outlet_pressure_pa,
            spool_position=r.spool_position,
            charge_commanded=self.directional.charge_commanded,
            charge_active=self.directional.charge_active,
            line_pressure_pa=self._line_pressure_pa,
        )

    def status(self) -> DeviceStatus:
        """OK, or WARN naming the last rejected command (cleared by the next accepted one)."""
        r = self.read()
        values = dict(self._status.values)
        values.update(
            {
                "setpoint_gauge_pa": f"{r.setpoint_gauge_pa:.1f}",
                "outlet_pressure_pa": f"{r.outlet_pressure_pa:.1f}",
                "charge": str(r.charge_active),
            }
        )
        if self.stuck is not None or self.supply_limit_gauge_pa is not None:
            # what the bench shows: the outlet no longer follows the setpoint
            if self.stuck is not None:
                values["stuck"] = self.stuck
            if self.supply_limit_gauge_pa is not None:
                values["supply_gauge_pa"] = f"{self.supply_limit_gauge_pa:.1f}"
        return replace(self._status, values=values)
