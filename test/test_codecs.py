"""Every port kind: ROS decode(encode(v)) equals v.wire(), through real CDR serialization."""

from __future__ import annotations

import math

import pytest
from rclpy.serialization import deserialize_message, serialize_message

from soft_gripper_ros.nodes.codecs import CODECS
from soft_gripper_ros.sim.participants.ports import (
    Diagnostics,
    ForceSample,
    ImageFrame,
    Joints,
    LabelledArray,
    Points,
    PortKind,
    PressureSample,
    RangeSample,
    Shape,
    Shapes,
    StatusEntry,
    wire,
)

SAMPLES = {
    PortKind.SCALAR: 1.0 / 3.0,
    PortKind.FLAG: True,
    PortKind.TEXT: "close",
    PortKind.ARRAY: LabelledArray(("a", "b"), (1.5, -2.25)),
    PortKind.JOINTS: Joints(
        1_500_000_000, "palm", ("j1", "j2"), (0.1, 0.2), (1.0, 2.0), (3.0, 4.0)
    ),
    PortKind.PRESSURE: PressureSample(10, "p1_line", 101325.0 + 1 / 3, 4.0),
    PortKind.RANGE: RangeSample(20, "laser", 0.123456789, 0.05, 0.35, 0.01),
    PortKind.FORCE: ForceSample(30, "tension", 12.3456789),
    PortKind.POINTS: Points.of(40, "palm", [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]),
    PortKind.POINT: Points.of(50, "palm", [0.1, 0.2, 0.3]),
    PortKind.DIAGNOSTICS: Diagnostics(
        60, (StatusEntry(1, "valve_bank/p1", "rejected", "p1", (("field", "x"),)),)
    ),
    PortKind.STATUS: StatusEntry(2, "grasp_controller", "failed", "hw", (("phase", "failed"),)),
    PortKind.IMAGE: ImageFrame(70, "camera", 2, 3, "mono8", 3, bytes(range(6))),
    PortKind.SHAPES: Shapes(
        80,
        "palm",
        (
            Shape(
                "finger/f0",
                0,
                "line_strip",
                scale_m=(0.004, 0.0, 0.0),
                rgba=(0.1, 0.7, 1.0 / 3.0, 1.0),
                points_m=((0.0, 0.0, 0.0), (0.01, 0.02, 1.0 / 3.0)),
            ),
            Shape(
                "object",
                0,
                "sphere",
                (0.0, 0.0, 0.1),
                (0.0, 0.0, 0.3, 0.9),  # normalised on construction
                (0.18, 0.18, 0.18),
                (0.9, 0.5, 0.2, 0.6),
            ),
        ),
    ),
}


@pytest.mark.parametrize("kind", list(PortKind))
def test_round_trip_equals_wire(kind: PortKind) -> None:
    codec = CODECS[kind]
    value = SAMPLES[kind]
    data = serialize_message(codec.encode(value))
    back = codec.decode(deserialize_message(data, codec.msg_type))
    assert back == wire(value)


def test_range_keeps_rep117_infinities() -> None:
    codec = CODECS[PortKind.RANGE]
    v = RangeSample(0, "l", math.inf, 0.05, 0.35, 0.01)
    back = codec.decode(deserialize_message(serialize_message(codec.encode(v)), codec.msg_type))
    assert back.range_m == math.inf


def test_shapes_message_clears_then_adds_in_the_frame() -> None:
    """The array starts with DELETEALL (a vanished shape is not left behind in the viewer);
    every marker is stamped in the array's frame; colours are float32 on the wire."""
    from visualization_msgs.msg import Marker

    value = SAMPLES[PortKind.SHAPES]
    msg = CODECS[PortKind.SHAPES].encode(value)
    assert [m.action for m in msg.markers] == [Marker.DELETEALL, Marker.ADD, Marker.ADD]
    assert {m.header.frame_id for m in msg.markers} == {"palm"}
    assert [m.type for m in msg.markers[1:]] == [Marker.LINE_STRIP, Marker.SPHERE]
    assert wire(value).shapes[0].rgba[2] != 1.0 / 3.0  # float32, not the float64 third
    q = value.shapes[1].orientation
    assert math.isclose(sum(c * c for c in q), 1.0, rel_tol=1e-15)
    with pytest.raises(ValueError, match="shape type='arrow'"):
        Shape("x", 0, "arrow")
    with pytest.raises(ValueError, match="rgba"):
        Shape("x", 0, "cube", rgba=(1.5, 0.0, 0.0, 1.0))


def _shapes_of(n_shapes: int, n_points: int, k: int) -> Shapes:
    kinds = ("line_strip", "sphere_list", "cylinder", "sphere")
    return Shapes(
        1000 * k,
        f"frame{k % 2}",
        tuple(
            Shape(
                f"ns{i}",
                i + k,
                kinds[(i + k) % 4],
                position_m=(0.1 * i, -0.2 * k, 0.3),
                orientation=(0.0, 0.1 * i, 0.0, 1.0),
                scale_m=(0.01 * (i + 1), 0.02, 0.03),
                rgba=(0.1, 0.2, 1.0 / (k + 3), 1.0),
                points_m=tuple((0.01 * j, 0.02 * k, 1.0 / (j + 1)) for j in range(n_points - i)),
            )
            for i in range(n_shapes)
        ),
    )


@pytest.mark.parametrize("kind", list(PortKind))
def test_a_publishers_encoder_gives_the_fresh_messages_through_growing_and_shrinking_values(
    kind: PortKind,
) -> None:
    """``publishing_encoder()`` may reuse its objects from call to call (Markers, Points,
    Poses): each message it returns, serialised at once, is the message ``encode`` builds afresh
    (the shapes and points grow, shrink and change kind between calls)."""
    codec = CODECS[kind]
    enc = codec.publishing_encoder()
    if kind is PortKind.SHAPES:
        values = [
            _shapes_of(n, p, k) for k, (n, p) in enumerate([(3, 5), (5, 9), (1, 2), (0, 0), (4, 7)])
        ]
    elif kind is PortKind.POINTS:
        values = [
            Points.of(k, "palm", [[0.1 * j, 0.2 * k, 1.0 / (j + 1)] for j in range(n)])
            for k, n in enumerate([2, 6, 1, 0, 4])
        ]
    elif kind is PortKind.ARRAY:
        values = [
            LabelledArray(("a", "b"), (1.0, 2.0)),
            LabelledArray(("a", "b"), (3.0, 1.0 / 3.0)),
            LabelledArray(("c",), (5.0,)),
            LabelledArray((), ()),
            LabelledArray(("a", "b"), (6.0, 7.0)),
        ]
    elif kind is PortKind.JOINTS:
        values = [
            Joints(k, f"f{k}", tuple(f"j{i}" for i in range(n)), (0.1,) * n, (0.2,) * n, ())
            for k, n in enumerate([2, 4, 1, 0])
        ]
    else:
        values = [SAMPLES[kind]] * 2
    for v in values:
        reused = deserialize_message(serialize_message(enc(v)), codec.msg_type)
        fresh = deserialize_message(serialize_message(codec.encode(v)), codec.msg_type)
        assert reused == fresh
        assert codec.decode(reused) == wire(v)
