"""The vacuum valve channel as a participant: vacuum commands in, vacuum drive out.

Inputs (users may publish them too, like the valve bank's): ``/valves/<ch>/set_pressure``
(std_msgs/Float64, **Pa gauge, <= 0**: a vacuum is a negative gauge pressure, the unit of every
``/valves/*/set_pressure`` topic; range ``[min_setpoint_gauge_pa, 0]``, default [-80 kPa, 0];
a rejected command is reported on ``/diagnostics`` with field, value and range and the previous
one kept) and ``/valves/<ch>/directional`` (std_msgs/Bool: true connects the cavity to the
vacuum regulator, false vents it to atmosphere). Outputs: the drive for the plant on
``/_bench/vacuum_drive`` (same tick: the regulator's outlet line is integrated with the cavity
in the plant) and ``/diagnostics`` (periodic and at once after a rejection or the safe state).

Safe state (``on_participants_lost``): set point 0 and cavity vented to atmosphere, as a valve
terminal on loss of its controller's heartbeat; reported ERROR on ``/diagnostics``.

The drive of a tick is a schedule of segments (a solenoid switching inside the tick starts a new
segment at its switching instant, as :class:`valve_bank.DriveSchedule`); its wire format is
encoded and decoded here only (:class:`VacuumSchedule`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from soft_gripper_ros.devices.status import ERROR, WARN, DeviceStatus
from soft_gripper_ros.devices.vacuum import VacuumChannel, VacuumChannelConfig, VacuumDrive
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, diagnostics
from soft_gripper_ros.sim.participants.ports import (
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.participants.valve_bank import (
    SegmentSchedule,
    directional_topic,
    setpoint_topic,
)

VACUUM_DRIVE_TOPIC = "/_bench/vacuum_drive"

VacuumSegments = list[tuple[float, dict[str, VacuumDrive]]]


class VacuumSchedule(SegmentSchedule):
    """The vacuum drive of one tick: ``[(duration_s, {channel: drive}), ...]`` covering it,
    in the valve bank's schedule format (:class:`SegmentSchedule`)."""

    __slots__ = ()
    drive_type = VacuumDrive


def vacuum_channels(
    section: Mapping[str, Any], channels: Sequence[str]
) -> dict[str, VacuumChannel]:
    """The channels of a ``vacuum:`` bench section (``default:`` + per-channel overrides).

    :raises VacuumConfigError: naming the key path of a bad entry.
    """
    from soft_gripper_ros.devices.vacuum import VacuumConfigError

    if not isinstance(section, Mapping):
        raise VacuumConfigError(f"vacuum={section!r} must be a mapping")
    unknown = sorted(set(section) - set(channels) - {"default"})
    if unknown:
        raise VacuumConfigError(
            f"vacuum.{unknown[0]}: unknown channel (allowed: default, {', '.join(channels)})"
        )
    out = {}
    for ch in channels:
        merged = {**dict(section.get("default") or {}), **dict(section.get(ch) or {})}
        cfg = VacuumChannelConfig.from_dict(merged, path=f"vacuum.{ch}")
        out[ch] = VacuumChannel(cfg, ch)
    return out


class VacuumValve(Participant):
    """Vacuum pump + vacuum proportional regulator + solenoid valve per channel.

    :param section: the ``vacuum:`` section of the bench config.
    :param channels: vacuum channel names.
    :param diagnostics_every_ticks: period of ``/diagnostics`` in ticks.
    """

    default_name = "vacuum_valve"

    def __init__(
        self,
        section: Mapping[str, Any],
        channels: Sequence[str] = ("vac",),
        diagnostics_every_ticks: int = 100,
    ) -> None:
        self.channels = tuple(channels)
        self.devices = vacuum_channels(section, self.channels)
        self._diag_every = int(diagnostics_every_ticks)
        self._force_diag = False
        self._safe_state_reason = ""
        self._lost: list[str] = []
        """Every participant whose loss sent the bank to its safe state, in order (a second
        loss before the next tick must not hide the first from /diagnostics)."""
        self.rejections: list[tuple[int, str, str]] = []
        """(tick, topic, reason) of every rejected command."""
        self.log: list[tuple[str, str]] = []
        """(level, line) for the host to log."""
        self._handlers = {}
        for ch, dev in self.devices.items():
            self._handlers[setpoint_topic(ch)] = dev.write_setpoint
            self._handlers[directional_topic(ch)] = dev.write_connect

    def inputs(self) -> list[PortSpec]:
        out = []
        for ch, dev in self.devices.items():
            lo = dev.config.min_setpoint_gauge_pa
            out.append(
                PortSpec(
                    setpoint_topic(ch),
                    PortKind.SCALAR,
                    "Pa gauge",
                    f"vacuum regulator setpoint of channel {ch}, in [{lo:g}, 0] (negative = vacuum)",
                    every_ticks=0,
                    external=True,
                )
            )
            out.append(
                PortSpec(
                    directional_topic(ch),
                    PortKind.FLAG,
                    "",
                    f"solenoid valve of channel {ch}: true = cavity on the regulator, false = vent",
                    every_ticks=0,
                    external=True,
                )
            )
        return out

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                VACUUM_DRIVE_TOPIC,
                PortKind.ARRAY,
                "",
                "vacuum drive schedule of the tick for the plant (internal coupling)",
                timing=Timing.SAME_TICK,
                value_type=VacuumSchedule,
            ),
            PortSpec(
                DIAGNOSTICS_TOPIC,
                PortKind.DIAGNOSTICS,
                "",
                "health of every vacuum channel",
                every_ticks=0,
            ),
        ]

    def on_participants_lost(self, nodes: Sequence[str]) -> list[Published]:
        """Safe state: every set point to 0 (atmosphere) and every cavity vented."""
        for dev in self.devices.values():
            dev.vent()
        self._lost.extend(n for n in nodes if n not in self._lost)
        self._safe_state_reason = f"participants {self._lost} lost: every cavity vented"
        self.log.append(("warn", f"safe state: {self._safe_state_reason}"))
        self._force_diag = True
        return []

    def _schedule(self, dt_s: float) -> VacuumSegments:
        if dt_s <= 0.0:
            return [(0.0, {ch: d.drive() for ch, d in self.devices.items()})]
        out: VacuumSegments = []
        t = 0.0
        while t < dt_s - 1e-12:
            h = dt_s - t
            for dev in self.devices.values():
                h = dev.next_switch_s(h)
            out.append((h, {ch: d.drive() for ch, d in self.devices.items()}))
            for dev in self.devices.values():
                dev.step(h)
            t += h
        return out

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        rejected: dict[str, DeviceStatus] = {}
        for topic, value in inputs.values:
            if not self._handlers[topic](value):
                ch = topic.split("/")[2]
                dev = self.devices[ch]
                reason = dev.status().message
                allowed = (
                    f"[{dev.config.min_setpoint_gauge_pa:g}, 0] Pa gauge"
                    if topic == setpoint_topic(ch)
                    else "true | false"
                )
                rejected[ch] = DeviceStatus(
                    WARN, reason, {"field": topic, "value": repr(value), "range": allowed}
                )
                self.rejections.append((tick.index, topic, reason))
                self.log.append(("warn", reason))
                self._force_diag = True
        out = [Published(VACUUM_DRIVE_TOPIC, VacuumSchedule(self._schedule(tick.dt_s)))]
        if self._force_diag or tick.index % self._diag_every == 0:
            self._force_diag = False
            # a rejection of this tick is reported even if a later command was accepted
            statuses = {ch: rejected.get(ch) or d.status() for ch, d in self.devices.items()}
            if self._safe_state_reason:
                statuses["safe_state"] = DeviceStatus(
                    ERROR, self._safe_state_reason, {"cause": "participant lost"}
                )
            out.append(
                Published(
                    DIAGNOSTICS_TOPIC, diagnostics(tick.stamp_ns, self.default_name, statuses)
                )
            )
        return out
