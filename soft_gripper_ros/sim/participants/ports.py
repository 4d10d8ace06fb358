"""What a participant declares: its ports (inputs and outputs) and the plain values on them.

Pure (no rclpy). A :class:`PortSpec` names a port's topic, the kind of value it carries, its unit,
its rate and its timing; the in-process graph (:mod:`soft_gripper_ros.sim.lockstep.graph`) and
the generic ROS host (:mod:`soft_gripper_ros.nodes.host`) both wire participants from these
declarations alone, so nothing reaches into another participant.

Timing of a port (one lockstep tick k advances every participant from t_{k-1} to t_k):

* ``NEXT_TICK`` (default): a value published at tick k is delivered at tick k+1 (a hop between
  instruments, controller and bench: one control period, as a sampled-data system has).
* ``SAME_TICK``: a value published at tick k is delivered at tick k to participants that run
  after the producer (a coupling inside the bench hardware: valves -> plant -> sensors within one
  step, no artificial delay). A same-tick output is published exactly once every tick, so a
  consumer in another process knows how many to wait for; same-tick edges must form no cycle.

Values are plain Python/numpy objects; each value class rounds itself to the precision of its
ROS message (:meth:`wire`), so a value handed over in process equals the one a ROS subscriber
decodes (``sensor_msgs/Range.range`` is float32): the bench and the ROS graph compute the same
numbers bit for bit.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np


class Timing(enum.Enum):
    """When a published value reaches its consumers (module docstring)."""

    NEXT_TICK = "next_tick"
    SAME_TICK = "same_tick"


class PortKind(enum.Enum):
    """The value carried by a port and the standard ROS message it maps to."""

    SCALAR = "std_msgs/msg/Float64"  # float
    FLAG = "std_msgs/msg/Bool"  # bool
    TEXT = "std_msgs/msg/String"  # str
    ARRAY = "std_msgs/msg/Float64MultiArray"  # LabelledArray
    JOINTS = "sensor_msgs/msg/JointState"  # Joints
    PRESSURE = "sensor_msgs/msg/FluidPressure"  # PressureSample
    RANGE = "sensor_msgs/msg/Range"  # RangeSample
    FORCE = "geometry_msgs/msg/WrenchStamped"  # ForceSample
    POINTS = "geometry_msgs/msg/PoseArray"  # Points
    POINT = "geometry_msgs/msg/PoseStamped"  # Points with one row
    DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"  # Diagnostics
    STATUS = "diagnostic_msgs/msg/DiagnosticStatus"  # StatusEntry
    IMAGE = "sensor_msgs/msg/Image"  # ImageFrame
    SHAPES = "visualization_msgs/msg/MarkerArray"  # Shapes


@dataclass(frozen=True)
class PortSpec:
    """One input or output of a participant.

    :param topic: ROS topic name (absolute). Internal couplings use the ``/_bench/`` prefix
        (hidden from ``ros2 topic list`` by the leading underscore, never recorded by default).
    :param kind: the value kind (:class:`PortKind`).
    :param unit: unit of the values ('' for none), for docs and diagnostics.
    :param description: what it carries.
    :param timing: :class:`Timing` (outputs only; an input takes its producer's timing).
    :param every_ticks: an output is published every n-th tick (1 = every tick); 0 = only when
        the participant has something to say (commands, events). Same-tick outputs must be 1.
    :param external: an input that users may publish too (``ros2 topic pub``); those messages
        are delivered at the next tick, uncounted.
    :param required: an input that must have a publisher before the participant reports ready.
    :param optional: an input that may have no producer in the bench (a same-tick one is then
        left out of the in-process graph's order instead of refusing the bench; e.g.
        ``/_bench/faults`` in a test graph without the fault injector). Across processes a
        device declares such an input only when its producer is part of the bench.
    :param value_type: for ``ARRAY`` ports that carry a structured value: its class, with
        ``to_array() -> LabelledArray`` and ``from_array(LabelledArray)``; the value crosses a
        process as the labelled array and stays an object in process (no encoding cost).
    """

    topic: str
    kind: PortKind
    unit: str = ""
    description: str = ""
    timing: Timing = Timing.NEXT_TICK
    every_ticks: int = 1
    external: bool = False
    required: bool = False
    value_type: Any = None
    optional: bool = False

    def __post_init__(self) -> None:
        if not self.topic.startswith("/"):
            raise ValueError(f"topic={self.topic!r} must be absolute (start with '/')")
        if self.every_ticks < 0:
            raise ValueError(f"{self.topic}: every_ticks={self.every_ticks} must be >= 0")
        if self.timing is Timing.SAME_TICK and self.every_ticks != 1:
            raise ValueError(
                f"{self.topic}: a same-tick port is published every tick (every_ticks=1), "
                f"got every_ticks={self.every_ticks}"
            )

    @property
    def internal(self) -> bool:
        """A coupling inside the bench hardware (``/_bench/...``)."""
        return self.topic.startswith("/_bench/")

    def due(self, tick_index: int) -> bool:
        """Whether a periodic output is published at ``tick_index``."""
        return self.every_ticks > 0 and tick_index % self.every_ticks == 0


@dataclass(frozen=True)
class ServiceSpec:
    """A service a participant offers (the host creates it; the handler runs between ticks).

    :param name: service name.
    :param kind: ``set_bool`` (std_srvs/SetBool) or ``trigger`` (std_srvs/Trigger).
    :param description: what a call does.
    """

    name: str
    kind: str
    description: str = ""


def f32(x: float) -> float:
    """A float as it survives a float32 message field."""
    return float(np.float32(x))


@dataclass(frozen=True)
class LabelledArray:
    """``std_msgs/Float64MultiArray`` with ``layout.dim[0].label`` = comma-joined names."""

    names: tuple[str, ...]
    values: tuple[float, ...]

    def wire(self) -> LabelledArray:
        return self

    def as_dict(self) -> dict[str, float]:
        return dict(zip(self.names, self.values, strict=True))


@dataclass(frozen=True)
class Joints:
    """``sensor_msgs/JointState`` (position [rad], velocity [rad/s], effort [N m])."""

    stamp_ns: int
    frame_id: str
    names: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...] = ()
    effort: tuple[float, ...] = ()

    def wire(self) -> Joints:
        return self


@dataclass(frozen=True)
class PressureSample:
    """``sensor_msgs/FluidPressure`` [Pa abs] with its variance [Pa^2]."""

    stamp_ns: int
    frame_id: str
    pressure_pa: float
    variance_pa2: float = 0.0

    def wire(self) -> PressureSample:
        return self


@dataclass(frozen=True)
class RangeSample:
    """``sensor_msgs/Range`` [m] (float32 fields; +-inf out of range per REP 117)."""

    stamp_ns: int
    frame_id: str
    range_m: float
    min_range_m: float
    max_range_m: float
    field_of_view_rad: float
    radiation_type: int = 1  # Range.INFRARED

    def wire(self) -> RangeSample:
        return RangeSample(
            self.stamp_ns,
            self.frame_id,
            f32(self.range_m),
            f32(self.min_range_m),
            f32(self.max_range_m),
            f32(self.field_of_view_rad),
            self.radiation_type,
        )


@dataclass(frozen=True)
class ForceSample:
    """``geometry_msgs/WrenchStamped`` with only ``force.z`` [N] set."""

    stamp_ns: int
    frame_id: str
    force_z_n: float

    def wire(self) -> ForceSample:
        return self


@dataclass(frozen=True)
class Points:
    """``geometry_msgs/PoseArray`` (or ``PoseStamped`` for one row): positions [m], (n, 3)."""

    stamp_ns: int
    frame_id: str
    xyz_m: tuple[tuple[float, float, float], ...]

    @staticmethod
    def of(stamp_ns: int, frame_id: str, xyz: Any) -> Points:
        a = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        return Points(stamp_ns, frame_id, tuple(tuple(float(v) for v in row) for row in a))

    def wire(self) -> Points:
        return self


@dataclass(frozen=True)
class StatusEntry:
    """``diagnostic_msgs/DiagnosticStatus``: level 0 OK, 1 WARN, 2 ERROR, 3 STALE."""

    level: int
    name: str
    message: str
    hardware_id: str = ""
    values: tuple[tuple[str, str], ...] = ()

    def wire(self) -> StatusEntry:
        return self


@dataclass(frozen=True)
class Diagnostics:
    """``diagnostic_msgs/DiagnosticArray``."""

    stamp_ns: int
    status: tuple[StatusEntry, ...]

    def wire(self) -> Diagnostics:
        return self


@dataclass(frozen=True)
class ImageFrame:
    """``sensor_msgs/Image`` (``encoding`` e.g. mono8 / rgb8; ``data`` row-major bytes)."""

    stamp_ns: int
    frame_id: str
    height: int
    width: int
    encoding: str
    step: int
    data: bytes

    def wire(self) -> ImageFrame:
        return self


SHAPE_TYPES: dict[str, int] = {
    "cube": 1,
    "sphere": 2,
    "cylinder": 3,
    "line_strip": 4,
    "sphere_list": 7,
}
"""Shape types and their ``visualization_msgs/Marker.type`` numbers."""


def _unit_quaternion(q: Sequence[float]) -> tuple[float, float, float, float]:
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not (math.isfinite(n) and n > 0.0):
        raise ValueError(
            f"orientation={tuple(q)} must be a finite non-zero quaternion (x, y, z, w)"
        )
    if abs(n - 1.0) <= 1e-12:  # already unit: kept bit for bit (a decoded message stays equal)
        return (x, y, z, w)
    return (x / n, y / n, z / n, w / n)


@dataclass(frozen=True)
class Shape:
    """One ``visualization_msgs/Marker`` (action ADD), in its array's frame.

    :param ns: namespace (e.g. ``finger/f0``, ``object``); with ``id`` its identity in a viewer.
    :param id: id within the namespace.
    :param type: a key of :data:`SHAPE_TYPES`.
    :param position_m: pose position [m], (3,).
    :param orientation: pose orientation quaternion (x, y, z, w), unit (normalised here).
    :param scale_m: ``scale`` [m]: box/ellipsoid size (cube, sphere, cylinder), line width in x
        (line_strip), point diameter (sphere_list).
    :param rgba: colour, each in [0, 1] (``std_msgs/ColorRGBA`` is float32: :meth:`wire` rounds).
    :param points_m: vertices [m] of a line strip / sphere list (pose-relative), (n, 3).
    """

    ns: str
    id: int
    type: str
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    scale_m: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rgba: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    points_m: tuple[tuple[float, float, float], ...] = ()

    def __post_init__(self) -> None:
        if self.type not in SHAPE_TYPES:
            raise ValueError(f"shape type={self.type!r} must be one of {sorted(SHAPE_TYPES)}")
        if not all(0.0 <= c <= 1.0 for c in self.rgba):
            raise ValueError(f"{self.ns}/{self.id}: rgba={self.rgba} must be in [0, 1] each")
        object.__setattr__(self, "orientation", _unit_quaternion(self.orientation))

    def wire(self) -> Shape:
        """Colours as float32 (``ColorRGBA``); positions, scales and points are float64."""
        return Shape(
            self.ns,
            self.id,
            self.type,
            self.position_m,
            self.orientation,
            self.scale_m,
            tuple(f32(c) for c in self.rgba),  # type: ignore[arg-type]
            self.points_m,
        )


@dataclass(frozen=True)
class Shapes:
    """``visualization_msgs/MarkerArray``: a DELETEALL marker first (the viewer forgets the
    previous frame's shapes: a finger or object that disappeared is not left behind), then one
    ADD marker per :class:`Shape`, every marker stamped ``stamp_ns`` in ``frame_id``."""

    stamp_ns: int
    frame_id: str
    shapes: tuple[Shape, ...] = ()

    def wire(self) -> Shapes:
        return Shapes(self.stamp_ns, self.frame_id, tuple(s.wire() for s in self.shapes))


@dataclass(frozen=True)
class Published:
    """One output value of a participant at a tick."""

    topic: str
    value: Any


@dataclass
class TickInputs:
    """What a participant receives at a tick: ``(topic, value)`` in delivery order.

    Delivery order: per topic in sorted topic order, each topic's values in publication order
    (the order a ROS inbox delivers them; see :class:`soft_gripper_ros.sim.lockstep.LockstepInbox`).
    ``external`` holds values from publishers outside the bench (users), per topic.
    """

    values: list[tuple[str, Any]] = field(default_factory=list)

    def latest(self, topic: str, default: Any = None) -> Any:
        """The last value delivered on ``topic`` this tick (or ``default``)."""
        out = default
        for t, v in self.values:
            if t == topic:
                out = v
        return out

    def all(self, topic: str) -> list[Any]:
        """Every value delivered on ``topic`` this tick, in order."""
        return [v for t, v in self.values if t == topic]


EXTERNAL_QUEUE: dict[PortKind, int] = {PortKind.TEXT: 10}
"""Per tick and external input topic, how many users' values are applied: commands (TEXT: a
sequence name, ``cancel``) are queued up to 10 in arrival order; setpoints and switches
(everything else) follow *latest wins*. The rest are dropped and reported."""


def external_policy(spec: PortSpec, values: Sequence[Any]) -> tuple[list[Any], int]:
    """The users' values of one tick that are applied, and how many were dropped.

    External values are applied one tick after they arrive: the participant that reads the
    port republishes each applied value on the port's topic (counted, so the bag holds exactly
    the applied commands with the stamp of the tick they take effect from) and receives it
    back at the next tick like any participant's value.
    """
    keep = EXTERNAL_QUEUE.get(spec.kind, 1)
    if len(values) <= keep:
        return list(values), 0
    if keep == 1:
        return [values[-1]], len(values) - 1
    return list(values[:keep]), len(values) - keep


def wire(value: Any) -> Any:
    """``value`` rounded to its message's precision (plain bool/float/str pass unchanged)."""
    method = getattr(value, "wire", None)
    return method() if callable(method) else value


def topics(specs: Sequence[PortSpec]) -> tuple[str, ...]:
    """Topic names of a list of ports."""
    return tuple(s.topic for s in specs)
