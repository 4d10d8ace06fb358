"""The E-Gripper plant participant: valve ports in, physics stepped, true outputs out.

Pure (no rclpy). Maps the valve channels onto the 10 chambers (config ``chamber_channels``) and
derives the per-channel line pressure (mean of the channel's chambers) the valves regulate on.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from soft_gripper_ros.devices.valves import PortState, ValveDrive
from soft_gripper_ros.models.constants import P_ATM_PA, ModelError
from soft_gripper_ros.models.egripper import (
    CHAMBER_CHANNELS,
    CHAMBER_NAMES,
    EGripperParams,
    EGripperPlant,
    PlantOutputs,
)

CLOSED = PortState(P_ATM_PA, 0.0, P_ATM_PA, 0.0)


class PlantParticipant:
    """The plant on the bench.

    :param params: physical parameters (config/egripper.yaml + calibration).
    :param chamber_channels: valve channel of each chamber, in chamber order (10).
    """

    def __init__(
        self, params: EGripperParams, chamber_channels: Sequence[str] = CHAMBER_CHANNELS
    ) -> None:
        if len(chamber_channels) != len(CHAMBER_NAMES):
            raise ValueError(
                f"chamber_channels has {len(chamber_channels)} entries, must be "
                f"{len(CHAMBER_NAMES)} (one per chamber {CHAMBER_NAMES})"
            )
        self.plant = EGripperPlant(params)
        self.chamber_channels = tuple(str(c) for c in chamber_channels)
        self.channels = tuple(dict.fromkeys(chamber_channels))
        self._members = {
            ch: np.array([i for i, c in enumerate(chamber_channels) if c == ch])
            for ch in self.channels
        }
        self._ports: dict[str, PortState] = {}

    def apply_ports(self, ports: Mapping[str, PortState]) -> None:
        """New ports per channel (channels not given keep their previous port)."""
        self._ports.update(ports)
        self.plant.set_ports([self._ports.get(ch, CLOSED) for ch in self.chamber_channels])

    def apply_drives(self, drives: Mapping[str, ValveDrive]) -> None:
        """New valve drives per channel (channels not given keep theirs); see
        ``EGripperPlant.set_drives``. Needs the standard chamber-channel map."""
        if self.chamber_channels != CHAMBER_CHANNELS:
            raise ModelError(
                f"chamber_channels={self.chamber_channels} must be {CHAMBER_CHANNELS} for drives"
            )
        self.plant.set_drives(drives)

    def step(self, dt_s: float) -> None:
        """Integrate the plant by ``dt_s``."""
        self.plant.step(dt_s)

    def outputs(self) -> PlantOutputs:
        """The plant's outputs now."""
        return self.plant.outputs()

    def line_pressure_pa(self, out: PlantOutputs | None = None) -> dict[str, float]:
        """Absolute line pressure per channel: mean of its chambers [Pa]."""
        p = (out or self.outputs()).chamber_pressure_pa
        return {ch: float(p[idx].mean()) for ch, idx in self._members.items()}
