"""The valve-bank participant: one proportional + directional valve per channel.

Pure (no rclpy). Commands arrive as setpoints [Pa gauge] and directional states per channel; the
plant's line pressure per channel (previous tick) closes the regulators' loop. Out come the
ports the chambers see and each channel's health. A rejected command never raises: the channel
keeps its previous command and its status names the field, the value and the allowed range.
"""

from __future__ import annotations

from collections.abc import Mapping

from soft_gripper_ros.devices.status import DeviceStatus
from soft_gripper_ros.devices.valves import (
    PortState,
    ValveChannel,
    ValveDrive,
    load_valve_channels,
)
from soft_gripper_ros.models.constants import P_ATM_PA


class ValveBankParticipant:
    """All valve channels of the bench.

    :param valves_section: the ``valves:`` section of the model config (default + per channel).
    :param channels: channel names, in publication order.
    """

    def __init__(self, valves_section: Mapping, channels: tuple[str, ...]) -> None:
        params = load_valve_channels(valves_section, channels)
        self.channels = {ch: ValveChannel(params[ch], name=ch) for ch in channels}
        self.line_pressure_pa: dict[str, float] = {}

    def write_setpoint(self, channel: str, gauge_pa: float) -> str | None:
        """Command a channel's proportional valve. :returns: None, or why it was rejected."""
        dev = self.channels.get(channel)
        if dev is None:
            return f"channel={channel!r} is not one of {sorted(self.channels)}"
        if not dev.write_setpoint(gauge_pa):
            return dev.status().message
        return None

    def write_directional(self, channel: str, charge: bool) -> str | None:
        """Command a channel's directional valve. :returns: None, or why it was rejected."""
        dev = self.channels.get(channel)
        if dev is None:
            return f"channel={channel!r} is not one of {sorted(self.channels)}"
        if not dev.write_directional(charge):
            return dev.status().message
        return None

    def step(self, dt_s: float) -> None:
        """Advance every channel on the last line pressures."""
        for ch, dev in self.channels.items():
            dev.step(dt_s, self.line_pressure_pa.get(ch, P_ATM_PA))

    def drives(self) -> dict[str, ValveDrive]:
        """Valve drive per channel (what the plant integrates: regulator main stage, hose,
        directional valve; ``devices.valves.ValveChannel.drive``)."""
        return {ch: dev.drive() for ch, dev in self.channels.items()}

    def ports(self) -> dict[str, PortState]:
        """Port per channel."""
        return {ch: dev.port() for ch, dev in self.channels.items()}

    def statuses(self) -> dict[str, DeviceStatus]:
        """Health per channel."""
        return {ch: dev.status() for ch, dev in self.channels.items()}
