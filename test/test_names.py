"""The bench names are defined once (soft_gripper_ros.names); every copy must agree."""

from __future__ import annotations

from soft_gripper_ros import names


def test_names_follow_the_chamber_contract() -> None:
    assert names.FINGER_CHANNELS == ("p1", "p2", "p3")
    assert names.VALVE_CHANNELS == ("p1", "p2", "p3", "load")
    assert names.SEGMENT_NAMES[:4] == ("f0_s1", "f0_s2", "f0_s3", "f1_s1")
    assert len(names.SEGMENT_NAMES) == names.N_FINGERS * names.SEGMENTS_PER_FINGER == 9
    assert names.CHAMBER_NAMES[-1] == names.LOAD_CYLINDER
    assert names.CHAMBER_CHANNELS == (*names.FINGER_CHANNELS * names.N_FINGERS, "load")
    assert names.segment_name(2, 3) == "f2_s3" and names.finger_channel(1) == "p1"


def test_the_aliases_are_the_same_objects() -> None:
    from soft_gripper_ros.control import types
    from soft_gripper_ros.sim import sensors

    assert types.CHANNELS is names.VALVE_CHANNELS
    assert types.FINGER_CHANNELS is names.FINGER_CHANNELS
    assert types.LOAD_CHANNEL is names.LOAD_CHANNEL
    assert types.SEGMENT_NAMES is names.SEGMENT_NAMES
    assert types.LASERS is names.LASERS and sensors.LASER_TARGETS is names.LASERS


def test_copies_not_yet_switched_to_names_agree() -> None:
    """Until these modules import soft_gripper_ros.names, they must define the same names."""
    from soft_gripper_ros.calibration import egripper as calibration
    from soft_gripper_ros.devices import valves
    from soft_gripper_ros.models import egripper, kinematics

    assert egripper.CHAMBER_NAMES == names.CHAMBER_NAMES
    assert egripper.CHAMBER_CHANNELS == names.CHAMBER_CHANNELS
    assert egripper.CHANNEL_NAMES == names.VALVE_CHANNELS
    assert (egripper.N_FINGERS, egripper.N_SEGMENTS) == (names.N_FINGERS, names.SEGMENTS_PER_FINGER)
    assert (kinematics.N_FINGERS, kinematics.N_SEGMENTS) == (
        names.N_FINGERS,
        names.SEGMENTS_PER_FINGER,
    )
    assert valves.STANDARD_CHANNELS == names.VALVE_CHANNELS
    assert calibration.FINGER_CHANNELS == names.FINGER_CHANNELS
