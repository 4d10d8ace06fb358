"""What the grasp controller reads and writes (docs/CONTRACTS.md, controller contract).

Pure data, no ROS: the controller node fills :class:`Measurements` from the transducer, laser,
tension and joint-state topics and turns :class:`ValveCommands` into valve-bank messages.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from soft_gripper_ros import names

# The names are defined once, in soft_gripper_ros.names; re-exported here for the controller.
FINGER_CHANNELS: tuple[str, ...] = names.FINGER_CHANNELS
"""Finger valve channels: segment 1 (tip), 2 (middle), 3 (root) of all three fingers."""

LOAD_CHANNEL: str = names.LOAD_CHANNEL
"""Valve channel of the loading cylinder (001_48d883bd2c40a80c.txt Fig. 13, items 10-12)."""

CHANNELS: tuple[str, ...] = names.VALVE_CHANNELS
"""Every valve channel of the bench, in configuration order."""

SEGMENT_NAMES: tuple[str, ...] = names.SEGMENT_NAMES
"""The 9 finger chambers/segments in joint-state order f0_s1, f0_s2, f0_s3, f1_s1, ... f2_s3."""

LASERS: tuple[str, ...] = names.LASERS
"""Laser displacement sensors ('fingertip', 'object'), see :data:`soft_gripper_ros.names.LASERS`."""


@dataclass(frozen=True)
class Measurements:
    """One tick of bench measurements as the controller sees them.

    :param time_s: simulated time of the measurements [s].
    :param channel_pressure_pa: absolute line pressure per valve channel [Pa] (transducers).
    :param laser_distance_m: distance per laser ('fingertip', 'object') [m]; inf/nan when the
        target is out of range.
    :param tension_n: force in the tension-sensor line [N], + pulling the sphere off the palm.
    :param segment_angle_rad: 9 segment bending angles [rad], order :data:`SEGMENT_NAMES`.
    :param segment_velocity_rad_s: 9 segment angular velocities [rad/s].
    :param segment_moment_nm: 9 moments the segments exert on the object [N m], ~0 when free.
    """

    time_s: float
    channel_pressure_pa: Mapping[str, float]
    laser_distance_m: Mapping[str, float]
    tension_n: float
    segment_angle_rad: Sequence[float]
    segment_velocity_rad_s: Sequence[float]
    segment_moment_nm: Sequence[float]
    joint_time_s: float | None = None
    """Stamp of the joint state (the plant's state at that instant, one control period before
    it reached the controller); None = ``time_s``."""
    laser_time_s: Mapping[str, float] = field(default_factory=dict)
    """Sample instant of each laser reading [s] (a reading arrives one control period after it
    was taken; timing metrics use this, not ``time_s``). Missing = ``time_s``."""
    aux: Mapping[str, object] = field(default_factory=dict)
    """Measurements of other benches by key (empty on the E-Gripper bench), e.g. the DEA bench's
    ``hv/voltage_v/<ch>`` [V], ``dea/angle_rad`` [rad] (:mod:`voltage_steps`)."""


@dataclass(frozen=True)
class ValveCommands:
    """Valve commands for one tick; a channel appears only when its command changes.

    :param set_pressure_gauge_pa: proportional-valve setpoint per channel [Pa gauge].
    :param directional_charge: solenoid directional valve per channel: True connects the
        proportional valve to the chamber line, False vents the line to atmosphere.
    """

    set_pressure_gauge_pa: Mapping[str, float] = field(default_factory=dict)
    directional_charge: Mapping[str, bool] = field(default_factory=dict)
    object_mounted: bool | None = None
    """Loading-rig command when it changes: True mounts the test object (the sphere) in the
    gripper's workspace, False takes it away (the paper's response-time test is on a free
    finger, 001 Sec. 4.2); None = no change."""

    aux: Mapping[str, object] = field(default_factory=dict)
    """Other benches' commands that changed this tick, by key (empty on the E-Gripper bench),
    e.g. the DEA bench's ``voltage_v/<ch>`` [V], ``hv/arm`` (:mod:`voltage_steps`)."""

    @property
    def empty(self) -> bool:
        """True when the tick changes nothing."""
        return (
            not self.set_pressure_gauge_pa
            and not self.directional_charge
            and self.object_mounted is None
            and not self.aux
        )
