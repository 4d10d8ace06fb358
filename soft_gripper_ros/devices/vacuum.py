"""Emulated vacuum channel: vacuum pump -> vacuum proportional regulator -> 3/2 solenoid valve.

The variable-stiffness bench of 002_355e6b7c7f7f9547.txt (Sec. 7, Fig. 19-20) jams the particle
cavity with a vacuum Pv of 0 to -60 kPa gauge; 002 names neither pump nor valve. Emulated here as
the usual bench circuit: a vacuum pump holding ``pump_pressure_gauge_pa`` (ultimate vacuum),
a vacuum proportional regulator (SMC ITV2090 class: set pressure -100..-1.3 kPa, electronic
pilot, main stage towards the pump, bleed from atmosphere) and a 3/2 solenoid valve that
connects the regulator's outlet line to the cavity (``connected``) or vents the cavity to
atmosphere.

Units: setpoints are **Pa gauge, <= 0** (the README's valve topics carry Pa gauge; a vacuum is a
negative gauge pressure), range ``[min_setpoint_gauge_pa, 0]``; 0 = atmosphere. Pressures inside
the drive are absolute [Pa].

What the plant integrates (as :mod:`soft_gripper_ros.models.regulator` for the pressure
regulator, mirrored): the outlet line ("hose") pressure p_h is a plant state,

* pump path (hose -> pump), ISO 6358 conductance ``C_pump`` times the opening
  ``u_p = clip((p_h - p_set) / band, 0, 1)`` (open while the line is above the set pressure);
* bleed path (atmosphere -> hose), ``C_bleed`` times ``u_b = clip((p_set - p_h - offset) /
  band, 0, 1)`` (open while the line is below the set pressure);
* ``dp_h/dt = kappa R T_s (Q_bleed - Q_pump + Q_from_cavity) / V_hose`` (001_48d883bd2c40a80c.txt
  Eq. (19) at constant volume; ISO 6358-1 for both paths, :func:`regulator.iso6358_flow_kg_s`);
* the solenoid valve connects the cavity to the hose through ``connect_area_m2`` or vents it
  through ``vent_area_m2`` (each in series with the cavity's own inlet, orifice law 001
  Eq. (21)-(22)).

The device keeps what a device does: command validation (a bad command is rejected, the
previous one kept, :meth:`VacuumChannel.status` names field, value and range), set-point
quantisation and the electronics' first-order set-point filter, the solenoid's switching delay.
Configuration errors raise :class:`VacuumConfigError`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.devices.status import OK, WARN, DeviceStatus
from soft_gripper_ros.fields import ConfigError, Section, spec
from soft_gripper_ros.models.constants import P_ATM_PA, ModelError
from soft_gripper_ros.models.regulator import iso6358_flow_kg_s, regulator_openings

__all__ = [
    "VacuumChannel",
    "VacuumChannelConfig",
    "VacuumConfigError",
    "VacuumDrive",
    "vacuum_hose_flows_kg_s",
]


class VacuumConfigError(ConfigError):
    """Invalid vacuum-channel configuration (field, value and range in the message)."""


@dataclass(frozen=True)
class VacuumChannelConfig(Section):
    """One vacuum channel (pump, vacuum regulator, solenoid valve). 002 gives none of these:
    the defaults are a small diaphragm pump and an ITV2090-class regulator (chosen).

    :param pump_pressure_gauge_pa: what the pump holds at the regulator inlet [Pa gauge].
    :param min_setpoint_gauge_pa: most negative accepted setpoint [Pa gauge].
    :param time_constant_s: first-order filter of the set point (regulator electronics) [s].
    :param resolution_pa: set-point quantisation [Pa] (0 = continuous).
    :param pump_conductance_m3_s_pa: ISO 6358 C of the main stage towards the pump.
    :param bleed_conductance_m3_s_pa: ISO 6358 C of the bleed from atmosphere.
    :param critical_ratio: ISO 6358 b of both paths [-].
    :param proportional_band_pa: set minus outlet pressure for full opening [Pa].
    :param bleed_offset_pa: outlet below set at which the bleed starts to open [Pa].
    :param hose_volume_m3: regulator outlet + tube + filter up to the solenoid valve [m^3].
    :param switching_delay_s: solenoid valve switching delay [s].
    :param connect_area_m2: effective area of the valve path regulator -> cavity [m^2].
    :param vent_area_m2: effective area of the valve's vent path cavity -> atmosphere [m^2].
    """

    ERROR = VacuumConfigError

    pump_pressure_gauge_pa: float = spec(
        -9.0e4,
        "Pa",
        "pump vacuum at the regulator inlet, gauge",
        low=-1.0e5,
        high=0.0,
        high_open=False,
    )
    min_setpoint_gauge_pa: float = spec(
        -8.0e4,
        "Pa",
        "most negative accepted setpoint, gauge",
        low="pump_pressure_gauge_pa",
        high=0.0,
        high_open=True,
    )
    time_constant_s: float = spec(5.0e-3, "s", "set-point filter", low=0.0, high=10.0)
    resolution_pa: float = spec(1.0e2, "Pa", "set-point quantisation", low=0.0, high=1.0e4)
    pump_conductance_m3_s_pa: float = spec(
        1.0e-9, "m^3/(s Pa)", "ISO 6358 C towards the pump", low=0.0, high=1.0e-6, low_open=True
    )
    bleed_conductance_m3_s_pa: float = spec(
        1.0e-9, "m^3/(s Pa)", "ISO 6358 C of the bleed", low=0.0, high=1.0e-6, low_open=True
    )
    critical_ratio: float = spec(0.3, "", "ISO 6358 b", low=0.0, high=0.99)
    proportional_band_pa: float = spec(
        2.0e3, "Pa", "set minus outlet for full opening", low=0.0, high=1.0e5, low_open=True
    )
    bleed_offset_pa: float = spec(0.0, "Pa", "bleed opening offset", low=0.0, high=1.0e4)
    hose_volume_m3: float = spec(
        2.0e-5, "m^3", "outlet line volume", low=0.0, high=1.0e-2, low_open=True
    )
    switching_delay_s: float = spec(3.0e-3, "s", "solenoid switching delay", low=0.0, high=1.0)
    connect_area_m2: float = spec(
        2.0e-5, "m^2", "valve path to the cavity", low=0.0, high=1.0e-3, low_open=True
    )
    vent_area_m2: float = spec(
        2.0e-5, "m^2", "valve vent path", low=0.0, high=1.0e-3, low_open=True
    )


@dataclass(frozen=True)
class VacuumDrive:
    """What a vacuum channel hands the plant for a segment of a tick (held over it).

    Pressures absolute [Pa]; the other fields as :class:`VacuumChannelConfig`.

    :param set_pressure_pa: filtered, quantised set pressure [Pa abs], in (0, P_ATM].
    :param connected: True: cavity <- hose; False: cavity vented to atmosphere.
    :param pump_pressure_pa: pump pressure [Pa abs], > 0.
    """

    set_pressure_pa: float
    connected: bool
    pump_pressure_pa: float
    pump_conductance_m3_s_pa: float
    bleed_conductance_m3_s_pa: float
    critical_ratio: float
    proportional_band_pa: float
    bleed_offset_pa: float
    hose_volume_m3: float
    connect_area_m2: float
    vent_area_m2: float

    def __post_init__(self) -> None:
        for name in (
            "set_pressure_pa",
            "pump_pressure_pa",
            "proportional_band_pa",
            "hose_volume_m3",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ModelError(f"VacuumDrive.{name}={value!r} must be in (0, inf)")
        for name in (
            "pump_conductance_m3_s_pa",
            "bleed_conductance_m3_s_pa",
            "bleed_offset_pa",
            "connect_area_m2",
            "vent_area_m2",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ModelError(f"VacuumDrive.{name}={value!r} must be in [0, inf)")
        if not (math.isfinite(self.critical_ratio) and 0.0 <= self.critical_ratio < 0.999):
            raise ModelError(
                f"VacuumDrive.critical_ratio={self.critical_ratio!r} must be in [0, 0.999)"
            )
        object.__setattr__(self, "connected", bool(self.connected))


def vacuum_hose_flows_kg_s(
    drive: VacuumDrive, hose_pa: float, laminar_ratio: float
) -> tuple[float, float]:
    """Pump outflow and bleed inflow of the regulator's outlet line [kg/s] (module doc).

    :param hose_pa: outlet line pressure [Pa abs].
    :returns: ``(to_pump, from_atmosphere)``, both >= 0 while the paths are open.
    """
    # the bleed opens like a pressure regulator's main stage (set above outlet), the pump path
    # like its relief (outlet above set): regulator_openings(set, outlet) gives exactly these
    bleed_open, pump_open = regulator_openings(
        drive.set_pressure_pa, hose_pa, drive.proportional_band_pa, drive.bleed_offset_pa
    )
    to_pump = float(pump_open) * float(
        iso6358_flow_kg_s(
            hose_pa,
            drive.pump_pressure_pa,
            drive.pump_conductance_m3_s_pa,
            drive.critical_ratio,
            laminar_ratio,
        )
    )
    from_atm = float(bleed_open) * float(
        iso6358_flow_kg_s(
            P_ATM_PA, hose_pa, drive.bleed_conductance_m3_s_pa, drive.critical_ratio, laminar_ratio
        )
    )
    return to_pump, from_atm


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    return float(value)


class VacuumChannel:
    """One vacuum channel: :meth:`write_setpoint`, :meth:`write_connect`, :meth:`step`,
    :meth:`drive`, :meth:`status`.

    :param config: validated configuration.
    :param name: channel name (status messages).
    """

    def __init__(self, config: VacuumChannelConfig, name: str = "vac") -> None:
        if not isinstance(config, VacuumChannelConfig):
            raise VacuumConfigError(f"config={config!r} must be a VacuumChannelConfig")
        self.config = config
        self.name = name
        self.setpoint_gauge_pa = 0.0
        """Last accepted setpoint [Pa gauge]."""
        self.reference_gauge_pa = 0.0
        """Filtered set point the regulator's pilot holds [Pa gauge]."""
        self.connect_commanded = False
        self.connected = False
        """Solenoid state now (True: cavity on the regulator)."""
        self.remaining_switch_s = 0.0
        """Time until the solenoid reaches the commanded state [s] (0 = there)."""
        self._warning = ""
        self._drive_key: tuple[float, bool] | None = None
        self._drive: VacuumDrive | None = None

    # -- commands -------------------------------------------------------------------------
    def write_setpoint(self, gauge_pa: Any) -> bool:
        """Command the regulator [Pa gauge, <= 0]. :returns: False (and WARN) if rejected."""
        lo = self.config.min_setpoint_gauge_pa
        value = _number(gauge_pa)
        if value is None or not math.isfinite(value) or not lo <= value <= 0.0:
            self._warning = (
                f"rejected {self.name}.setpoint_gauge_pa={gauge_pa!r}: must be in "
                f"[{lo:g}, 0] Pa gauge (vacuum is negative); kept {self.setpoint_gauge_pa:g}"
            )
            return False
        res = self.config.resolution_pa
        self.setpoint_gauge_pa = round(value / res) * res if res > 0.0 else value
        self._warning = ""
        return True

    def write_connect(self, connect: Any) -> bool:
        """Command the solenoid (True: cavity on the regulator, False: vent)."""
        if not isinstance(connect, bool | np.bool_):
            self._warning = (
                f"rejected {self.name}.connect={connect!r}: must be a bool; kept "
                f"{self.connect_commanded}"
            )
            return False
        connect = bool(connect)
        if connect != self.connect_commanded:
            self.connect_commanded = connect
            self.remaining_switch_s = (
                self.config.switching_delay_s if connect != self.connected else 0.0
            )
        self._warning = ""
        return True

    def vent(self) -> None:
        """Safe state: set point 0 (atmosphere), cavity vented (after the switching delay)."""
        self.write_setpoint(0.0)
        self.write_connect(False)

    # -- time -----------------------------------------------------------------------------
    def next_switch_s(self, horizon_s: float) -> float:
        """Time to the solenoid's pending switch if within ``horizon_s``, else ``horizon_s``."""
        if self.connected != self.connect_commanded and 0.0 < self.remaining_switch_s < horizon_s:
            return self.remaining_switch_s
        return horizon_s

    def step(self, dt_s: float) -> None:
        """Advance the set-point filter and the solenoid by ``dt_s`` [s]."""
        if dt_s <= 0.0:
            return
        tau = self.config.time_constant_s
        target = self.setpoint_gauge_pa
        if tau <= 0.0:
            self.reference_gauge_pa = target
        else:
            self.reference_gauge_pa += (target - self.reference_gauge_pa) * (
                1.0 - math.exp(-dt_s / tau)
            )
        if self.connected != self.connect_commanded:
            self.remaining_switch_s -= dt_s
            if self.remaining_switch_s <= 1e-12:
                self.connected = self.connect_commanded
                self.remaining_switch_s = 0.0

    # -- outputs --------------------------------------------------------------------------
    def drive(self) -> VacuumDrive:
        """The drive now (the same object while nothing changed)."""
        key = (self.reference_gauge_pa, self.connected)
        if self._drive is None or key != self._drive_key:
            c = self.config
            self._drive_key = key
            self._drive = VacuumDrive(
                set_pressure_pa=P_ATM_PA + self.reference_gauge_pa,
                connected=self.connected,
                pump_pressure_pa=P_ATM_PA + c.pump_pressure_gauge_pa,
                pump_conductance_m3_s_pa=c.pump_conductance_m3_s_pa,
                bleed_conductance_m3_s_pa=c.bleed_conductance_m3_s_pa,
                critical_ratio=c.critical_ratio,
                proportional_band_pa=c.proportional_band_pa,
                bleed_offset_pa=c.bleed_offset_pa,
                hose_volume_m3=c.hose_volume_m3,
                connect_area_m2=c.connect_area_m2,
                vent_area_m2=c.vent_area_m2,
            )
        return self._drive

    def status(self) -> DeviceStatus:
        """WARN with the last rejected command (field, value, range) until the next accepted
        one; else OK with the set point and the valve state."""
        values = {
            "setpoint_gauge_pa": f"{self.setpoint_gauge_pa:g}",
            "reference_gauge_pa": f"{self.reference_gauge_pa:.1f}",
            "connected": str(self.connected).lower(),
            "range_gauge_pa": f"[{self.config.min_setpoint_gauge_pa:g}, 0]",
        }
        if self._warning:
            return DeviceStatus(WARN, self._warning, values)
        return DeviceStatus(OK, "ok", values)
