"""Port values <-> standard ROS messages: one codec per :class:`PortKind`.

The only place where participant values meet rclpy message classes; the generic host
(:mod:`soft_gripper_ros.nodes.host`) encodes every output and decodes every input with these.
Each ``decode(encode(v))`` equals ``v.wire()`` (tested), which is what the in-process graph
hands over, so both run the same numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseArray, PoseStamped, WrenchStamped
from sensor_msgs.msg import FluidPressure, Image, JointState, Range
from std_msgs.msg import Bool, Float64, Float64MultiArray, MultiArrayDimension, String
from visualization_msgs.msg import Marker, MarkerArray

from soft_gripper_ros.sim.participants.ports import (
    SHAPE_TYPES,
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
)


def stamp_msg(stamp_ns: int) -> Time:
    """builtin_interfaces/Time of a stamp [ns]."""
    return Time(sec=int(stamp_ns) // 1_000_000_000, nanosec=int(stamp_ns) % 1_000_000_000)


def stamp_ns(t: Time) -> int:
    """Inverse of :func:`stamp_msg`."""
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def _header(msg: Any, stamp: int, frame: str) -> Any:
    """Set a message's header stamp and frame in place (a new message's or a reused one's)."""
    t = msg.header.stamp
    t.sec, t.nanosec = int(stamp) // 1_000_000_000, int(stamp) % 1_000_000_000
    msg.header.frame_id = frame
    return msg


def _xyz(p: Pose) -> tuple[float, float, float]:
    return (p.position.x, p.position.y, p.position.z)


def _dec_array(m: Float64MultiArray) -> LabelledArray:
    names = tuple(m.layout.dim[0].label.split(",")) if m.layout.dim and len(m.data) else ()
    return LabelledArray(names, tuple(map(float, m.data)))


def _dec_joints(m: JointState) -> Joints:
    return Joints(
        stamp_ns(m.header.stamp),
        m.header.frame_id,
        tuple(m.name),
        tuple(map(float, m.position)),
        tuple(map(float, m.velocity)),
        tuple(map(float, m.effort)),
    )


def _dec_pressure(m: FluidPressure) -> PressureSample:
    return PressureSample(
        stamp_ns(m.header.stamp), m.header.frame_id, float(m.fluid_pressure), float(m.variance)
    )


def _dec_range(m: Range) -> RangeSample:
    return RangeSample(
        stamp_ns(m.header.stamp),
        m.header.frame_id,
        float(m.range),
        float(m.min_range),
        float(m.max_range),
        float(m.field_of_view),
        int(m.radiation_type),
    )


def _dec_force(m: WrenchStamped) -> ForceSample:
    return ForceSample(stamp_ns(m.header.stamp), m.header.frame_id, float(m.wrench.force.z))


def _dec_points(m: PoseArray) -> Points:
    return Points(stamp_ns(m.header.stamp), m.header.frame_id, tuple(_xyz(p) for p in m.poses))


def _dec_point(m: PoseStamped) -> Points:
    return Points(stamp_ns(m.header.stamp), m.header.frame_id, (_xyz(m.pose),))


def _enc_status(v: StatusEntry) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=bytes([int(v.level)]),
        name=v.name,
        message=v.message,
        hardware_id=v.hardware_id,
        values=[KeyValue(key=k, value=val) for k, val in v.values],
    )


def _level(raw: Any) -> int:
    return raw[0] if isinstance(raw, (bytes, bytearray)) else int(raw)


def _dec_status(m: DiagnosticStatus) -> StatusEntry:
    return StatusEntry(
        _level(m.level),
        m.name,
        m.message,
        m.hardware_id,
        tuple((kv.key, kv.value) for kv in m.values),
    )


def _enc_diag(v: Diagnostics) -> DiagnosticArray:
    m = DiagnosticArray(status=[_enc_status(s) for s in v.status])
    m.header.stamp = stamp_msg(v.stamp_ns)
    return m


def _dec_diag(m: DiagnosticArray) -> Diagnostics:
    return Diagnostics(stamp_ns(m.header.stamp), tuple(_dec_status(s) for s in m.status))


def _enc_image(v: ImageFrame) -> Image:
    m = Image(
        height=int(v.height),
        width=int(v.width),
        encoding=v.encoding,
        is_bigendian=0,
        step=int(v.step),
        data=bytes(v.data),
    )
    return _header(m, v.stamp_ns, v.frame_id)


def _dec_image(m: Image) -> ImageFrame:
    return ImageFrame(
        stamp_ns(m.header.stamp),
        m.header.frame_id,
        int(m.height),
        int(m.width),
        m.encoding,
        int(m.step),
        bytes(m.data),
    )


_SHAPE_NAMES = {number: name for name, number in SHAPE_TYPES.items()}


def _dec_shapes(m: MarkerArray) -> Shapes:
    stamp, frame, shapes = 0, "", []
    for k in m.markers:
        stamp, frame = stamp_ns(k.header.stamp), k.header.frame_id
        if k.action != Marker.ADD:
            continue
        q = k.pose.orientation
        shapes.append(
            Shape(
                k.ns,
                int(k.id),
                _SHAPE_NAMES[int(k.type)],
                (k.pose.position.x, k.pose.position.y, k.pose.position.z),
                (q.x, q.y, q.z, q.w),
                (k.scale.x, k.scale.y, k.scale.z),
                (float(k.color.r), float(k.color.g), float(k.color.b), float(k.color.a)),
                tuple((p.x, p.y, p.z) for p in k.points),
            )
        )
    return Shapes(stamp, frame, tuple(shapes))


def _fill_pressure(m: FluidPressure, v: PressureSample) -> FluidPressure:
    m.fluid_pressure = float(v.pressure_pa)
    m.variance = float(v.variance_pa2)
    return _header(m, v.stamp_ns, v.frame_id)


def _fill_range(m: Range, v: RangeSample) -> Range:
    m.radiation_type = int(v.radiation_type)
    m.field_of_view = float(v.field_of_view_rad)
    m.min_range = float(v.min_range_m)
    m.max_range = float(v.max_range_m)
    m.range = float(v.range_m)
    return _header(m, v.stamp_ns, v.frame_id)


def _fill_force(m: WrenchStamped, v: ForceSample) -> WrenchStamped:
    m.wrench.force.z = float(v.force_z_n)
    return _header(m, v.stamp_ns, v.frame_id)


def _fill_joints(m: JointState, v: Joints) -> JointState:
    m.name = list(v.names)
    m.position = v.position
    m.velocity = v.velocity
    m.effort = v.effort
    return _header(m, v.stamp_ns, v.frame_id)


def _fill_point(m: PoseStamped, v: Points) -> PoseStamped:
    q = m.pose.position
    xyz = v.xyz_m[0]
    q.x, q.y, q.z = float(xyz[0]), float(xyz[1]), float(xyz[2])
    m.pose.orientation.w = 1.0
    return _header(m, v.stamp_ns, v.frame_id)


def _filling(msg_type: Any, fill: Callable[[Any, Any], Any]) -> Callable[[], Callable[[Any], Any]]:
    """The encoder factory of a kind whose encoder sets fixed fields (``fill(message, value)``)
    on one message, the others left at their defaults."""

    def reusing() -> Callable[[Any], Any]:
        m = msg_type()
        return lambda v: fill(m, v)

    return reusing


def _array_encoder() -> Callable[[Any], Float64MultiArray]:
    """A labelled array (or a structured value's ``to_array()``) into one reused message; the
    layout is rebuilt only when the names change (a port's names are fixed: the valve drive's
    170 once)."""
    m = Float64MultiArray()
    names: list[tuple[str, ...] | None] = [None]

    def encode(v: Any) -> Float64MultiArray:
        if not isinstance(v, LabelledArray):
            v = v.to_array()  # a structured value (PortSpec.value_type)
        if v.names != names[0]:
            n = len(v.names)
            m.layout.dim = [MultiArrayDimension(label=",".join(v.names), size=n, stride=n)]
            names[0] = v.names
        m.data = v.values
        return m

    return encode


def _shapes_encoder() -> Callable[[Shapes], MarkerArray]:
    """Shapes into a MarkerArray (DELETEALL first, then one ADD marker per shape), reusing its
    Marker, Point and array objects from call to call.

    A ``Marker()`` builds eleven nested messages (~30 us here) and a ``Point`` ~1.3 us: the
    3-D view's array (9 markers, 96 points) took ~1 ms to build afresh, 4x its serialisation.
    The same fields are set on every call and no other field is ever touched, so a reused
    marker is the fresh one's equal (``test_codecs.py``).
    """
    clear = Marker(action=Marker.DELETEALL)
    markers: list[Marker] = []
    points: list[list[Point]] = []
    array = MarkerArray()

    def encode(v: Shapes) -> MarkerArray:
        stamp = stamp_msg(v.stamp_ns)
        clear.header.stamp = stamp
        clear.header.frame_id = v.frame_id
        out = [clear]
        for i, s in enumerate(v.shapes):
            if i == len(markers):
                markers.append(Marker(action=Marker.ADD))
                points.append([])
            m = markers[i]
            m.ns, m.id, m.type = s.ns, int(s.id), SHAPE_TYPES[s.type]
            m.header.stamp = stamp
            m.header.frame_id = v.frame_id
            m.pose.position.x, m.pose.position.y, m.pose.position.z = s.position_m
            q = m.pose.orientation
            q.x, q.y, q.z, q.w = s.orientation
            m.scale.x, m.scale.y, m.scale.z = s.scale_m
            m.color.r, m.color.g, m.color.b, m.color.a = s.rgba
            pts = points[i]
            n = len(s.points_m)
            while len(pts) < n:
                pts.append(Point())
            for pt, p in zip(pts, s.points_m, strict=False):
                pt.x, pt.y, pt.z = float(p[0]), float(p[1]), float(p[2])
            m.points = pts[:n]
            out.append(m)
        array.markers = out
        return array

    return encode


def _points_encoder() -> Callable[[Points], PoseArray]:
    """Points into a PoseArray (unit orientations), reusing its Pose objects (a ``Pose()`` is
    ~4 us)."""
    poses: list[Pose] = []
    msg = PoseArray()

    def encode(v: Points) -> PoseArray:
        while len(poses) < len(v.xyz_m):
            p = Pose()
            p.orientation.w = 1.0
            poses.append(p)
        for pose, xyz in zip(poses, v.xyz_m, strict=False):
            q = pose.position
            q.x, q.y, q.z = float(xyz[0]), float(xyz[1]), float(xyz[2])
        msg.poses = poses[: len(v.xyz_m)]
        return _header(msg, v.stamp_ns, v.frame_id)

    return encode


@dataclass(frozen=True)
class Codec:
    """A port kind's message class with its encoder and decoder.

    ``encode`` returns a new message on every call. :meth:`publishing_encoder` gives a
    publisher its own encoder that may reuse one message's objects from call to call (the
    result is valid until that encoder's next call): for a caller that publishes or serialises
    each message at once, as the hosts do.
    """

    msg_type: Any
    encode: Callable[[Any], Any]
    decode: Callable[[Any], Any]
    reusing: Callable[[], Callable[[Any], Any]] | None = None

    def publishing_encoder(self) -> Callable[[Any], Any]:
        """An encoder of one publisher's messages (see the class)."""
        return self.reusing() if self.reusing is not None else self.encode


def _codec(
    msg_type: Any, decode: Callable[[Any], Any], reusing: Callable[[], Callable[[Any], Any]]
) -> Codec:
    """One encoder per kind: ``encode`` runs a fresh one (new message objects every call), a
    publisher keeps one (``reusing()``) and its objects."""
    return Codec(msg_type, lambda v: reusing()(v), decode, reusing)


CODECS: dict[PortKind, Codec] = {
    PortKind.SCALAR: Codec(Float64, lambda v: Float64(data=float(v)), lambda m: float(m.data)),
    PortKind.FLAG: Codec(Bool, lambda v: Bool(data=bool(v)), lambda m: bool(m.data)),
    PortKind.TEXT: Codec(String, lambda v: String(data=str(v)), lambda m: str(m.data)),
    PortKind.ARRAY: _codec(Float64MultiArray, _dec_array, _array_encoder),
    PortKind.JOINTS: _codec(JointState, _dec_joints, _filling(JointState, _fill_joints)),
    PortKind.PRESSURE: _codec(
        FluidPressure, _dec_pressure, _filling(FluidPressure, _fill_pressure)
    ),
    PortKind.RANGE: _codec(Range, _dec_range, _filling(Range, _fill_range)),
    PortKind.FORCE: _codec(WrenchStamped, _dec_force, _filling(WrenchStamped, _fill_force)),
    PortKind.POINTS: _codec(PoseArray, _dec_points, _points_encoder),
    PortKind.POINT: _codec(PoseStamped, _dec_point, _filling(PoseStamped, _fill_point)),
    PortKind.DIAGNOSTICS: Codec(DiagnosticArray, _enc_diag, _dec_diag),
    PortKind.STATUS: Codec(DiagnosticStatus, _enc_status, _dec_status),
    PortKind.IMAGE: Codec(Image, _enc_image, _dec_image),
    PortKind.SHAPES: _codec(MarkerArray, _dec_shapes, _shapes_encoder),
}
"""Codec of every port kind."""
