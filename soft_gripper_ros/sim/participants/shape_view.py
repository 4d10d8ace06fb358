"""The 3-D view of a gripper: finger shapes and the object as a MarkerArray in the palm frame.

Pure (no rclpy). :class:`ShapeView` reads only what the plants already publish and draws it:

* **centerlines**: a ``Points`` topic per source whose points are split equally among the
  source's fingers, finger-major (the E-Gripper's ``/egripper/markers``: 15 joint markers per
  finger; the DEA plant's ``/_bench/markers``: root, end of the electroded section, fingertip;
  a varstiff or cavity plant's centerline per finger). A source may append a ``tips_topic``
  (one point per finger: the E-Gripper's fingertips, which its markers do not include) and may
  draw its first link as the constant-curvature arc tangent to ``arc_root_direction`` at the
  root (the DEA finger's electroded section, 000_8ebb97c6a9db4847.txt Eq. (1)-(2): a circular
  arc from the root, then the straight distal part);
* **object**: a ``POINT`` topic (the centre; nan = no object) drawn as a sphere, cube or
  cylinder of ``size_m``; optionally a ``FLAG`` topic that mounts / removes it
  (``/rig/object_mounted``) and a ``TEXT`` topic naming it in a ``catalog`` of shapes
  (``/rig/object``: the DEA bench's test objects);
* **palm**: an optional disc of ``radius_m`` below z = 0.

Output ``/<gripper>/shape`` (``visualization_msgs/MarkerArray``, frame ``palm``) every
``period_s`` (a whole number of ticks, e.g. 0.04 s = 25 Hz on the 10 ms tick; NEXT_TICK,
counted and recorded like every user-facing topic). Values published at different ticks are
assembled by their stamps: the view takes the newest stamp at which every centerline topic
(and its tips) has a value, and the object's newest pose not after it, and stamps the array
with that instant, so the drawn shape is one consistent state even when sources come at
different rates (the E-Gripper's markers every 4 ticks, its fingertips every tick). Before the
first complete set it publishes an array holding only the DELETEALL marker.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.fields import REQUIRED, ConfigError, Field, validate_section
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import period_ticks
from soft_gripper_ros.sim.participants.ports import (
    Points,
    PortKind,
    PortSpec,
    Published,
    Shape,
    Shapes,
    TickInputs,
    Timing,
)

OBJECT_SHAPES = ("sphere", "cube", "cylinder")
TIMINGS = {t.value: t for t in Timing}
FINGER_COLOURS: tuple[tuple[float, float, float, float], ...] = (
    (0.20, 0.60, 1.00, 1.0),
    (0.30, 0.85, 0.40, 1.0),
    (1.00, 0.75, 0.20, 1.0),
    (0.85, 0.40, 0.90, 1.0),
)
OBJECT_COLOUR = (0.95, 0.45, 0.25, 0.55)
PALM_COLOUR = (0.55, 0.55, 0.60, 1.0)
_HISTORY = 16  # values kept per topic for the stamp matching (> the slowest source's period)

CENTERLINE_FIELDS: tuple[Field, ...] = (
    Field("topic", REQUIRED, "Points topic of the centerline points, finger-major", type=str),
    Field("timing", "next_tick", "the producer's timing of the topic", choices=tuple(TIMINGS)),
    Field("fingers", REQUIRED, "finger names; the points split equally", type=list, item=str),
    Field(
        "tips_topic", None, "Points topic, one tip per finger, appended", type=str, optional=True
    ),
    Field(
        "arc_root_direction",
        None,
        "draw the first link as the arc tangent to this at the root (palm frame)",
        type=list,
        item=float,
        length=3,
        optional=True,
        unit_vector=True,
    ),
    Field("arc_samples", 8, "points on the first-link arc", type=int, low=2, high=1000),
)
"""Keys of one ``shape_view.centerlines[i]`` entry."""

OBJECT_FIELDS: tuple[Field, ...] = (
    Field("topic", REQUIRED, "POINT topic of the object centre (nan: none)", type=str),
    Field("timing", "next_tick", "the producer's timing of the topic", choices=tuple(TIMINGS)),
    Field("shape", "sphere", "drawn shape", choices=OBJECT_SHAPES),
    Field(
        "size_m",
        [0.05, 0.05, 0.05],
        "box size / diameters",
        type=list,
        item=float,
        length=3,
        unit="m",
        low=0.0,
        high=10.0,
    ),
    Field("mounted_topic", None, "FLAG topic mounting the object", type=str, optional=True),
    Field("mounted", True, "mounted before the first FLAG", type=bool),
    Field("selector_topic", None, "TEXT topic naming the object", type=str, optional=True),
    Field("catalog", {}, "name -> {shape, size_m} for the selector", type=dict),
)
"""Keys of ``shape_view.object``."""

SHAPE_VIEW_FIELDS: tuple[Field, ...] = (
    Field("topic", None, "output topic (default /<gripper>/shape)", type=str, optional=True),
    Field("frame_id", "palm", "frame of every marker", type=str, min_length=1),
    Field(
        "period_s",
        0.04,
        "publication period (whole ticks)",
        type=float,
        unit="s",
        low=0.0,
        high=10.0,
        low_open=True,
    ),
    Field(
        "line_width_m",
        0.004,
        "finger line width",
        type=float,
        unit="m",
        low=0.0,
        high=1.0,
        low_open=True,
    ),
    Field(
        "marker_diameter_m",
        0.006,
        "diameter of the drawn centerline points (0: none)",
        type=float,
        unit="m",
        low=0.0,
        high=1.0,
    ),
    Field("centerlines", REQUIRED, "centerline sources", type=object),
    Field("object", None, "object source", type=dict, optional=True),
    Field("palm", None, "palm disc: {radius_m, thickness_m}", type=dict, optional=True),
)
"""Keys of a ``shape_view:`` section."""


@dataclass(frozen=True)
class CenterlineSource:
    """One ``Points`` topic carrying the centerline points of ``fingers`` (module doc)."""

    topic: str
    fingers: tuple[str, ...]
    timing: Timing = Timing.NEXT_TICK
    tips_topic: str | None = None
    arc_root_direction: tuple[float, float, float] | None = None
    arc_samples: int = 8


@dataclass(frozen=True)
class ObjectSource:
    """The object's pose topic and how to draw it (module doc)."""

    topic: str
    timing: Timing = Timing.NEXT_TICK
    shape: str = "sphere"
    size_m: tuple[float, float, float] = (0.05, 0.05, 0.05)
    mounted_topic: str | None = None
    mounted: bool = True
    selector_topic: str | None = None
    catalog: Mapping[str, tuple[str, tuple[float, float, float]]] | None = None


def _check_topic(value: Any, path: str, file: str) -> str:
    if not isinstance(value, str) or not value.startswith("/"):
        raise ConfigError.at(file, path, value, "must be an absolute topic name ('/...')")
    return value


def parse_shape_view(
    section: Mapping[str, Any], file: str = "shape_view", path: str = "shape_view"
) -> dict[str, Any]:
    """The validated ``shape_view:`` section: the top keys, ``centerlines`` as
    :class:`CenterlineSource` and ``object`` as :class:`ObjectSource` (or None).

    :raises ConfigError: naming the key path, the value and the allowed range.
    """
    top = validate_section(SHAPE_VIEW_FIELDS, section, file=file, path=path)
    if not top["centerlines"]:
        raise ConfigError.at(file, f"{path}.centerlines", top["centerlines"], "must list >= 1")
    lines = []
    for i, raw in enumerate(top["centerlines"]):
        p = f"{path}.centerlines[{i}]"
        c = validate_section(CENTERLINE_FIELDS, raw, file=file, path=p)
        if not c["fingers"]:
            raise ConfigError.at(file, f"{p}.fingers", c["fingers"], "must name >= 1 finger")
        lines.append(
            CenterlineSource(
                _check_topic(c["topic"], f"{p}.topic", file),
                tuple(c["fingers"]),
                TIMINGS[c["timing"]],
                None
                if c["tips_topic"] is None
                else _check_topic(c["tips_topic"], f"{p}.tips_topic", file),
                None if c["arc_root_direction"] is None else tuple(c["arc_root_direction"]),
                int(c["arc_samples"]),
            )
        )
    top["centerlines"] = tuple(lines)
    if top["object"] is not None:
        p = f"{path}.object"
        o = validate_section(OBJECT_FIELDS, top["object"], file=file, path=p)
        catalog = {}
        for name, entry in dict(o["catalog"]).items():
            e = validate_section(OBJECT_FIELDS[2:4], entry, file=file, path=f"{p}.catalog.{name}")
            catalog[str(name)] = (e["shape"], tuple(float(v) for v in e["size_m"]))
        top["object"] = ObjectSource(
            _check_topic(o["topic"], f"{p}.topic", file),
            TIMINGS[o["timing"]],
            o["shape"],
            tuple(float(v) for v in o["size_m"]),
            None
            if o["mounted_topic"] is None
            else _check_topic(o["mounted_topic"], f"{p}.mounted_topic", file),
            bool(o["mounted"]),
            None
            if o["selector_topic"] is None
            else _check_topic(o["selector_topic"], f"{p}.selector_topic", file),
            catalog,
        )
    if top["palm"] is not None:
        palm = validate_section(
            (
                Field(
                    "radius_m",
                    REQUIRED,
                    "palm radius",
                    type=float,
                    unit="m",
                    low=0.0,
                    high=1.0,
                    low_open=True,
                ),
                Field(
                    "thickness_m",
                    0.01,
                    "palm thickness",
                    type=float,
                    unit="m",
                    low=0.0,
                    high=1.0,
                    low_open=True,
                ),
            ),
            top["palm"],
            file=file,
            path=f"{path}.palm",
        )
        top["palm"] = (float(palm["radius_m"]), float(palm["thickness_m"]))
    return top


def arc_points(
    root_m: Sequence[float], end_m: Sequence[float], tangent: Sequence[float], samples: int
) -> np.ndarray:
    """Points of the circular arc from ``root_m`` to ``end_m`` tangent to ``tangent`` at the root.

    A constant-curvature arc of bending angle theta makes theta/2 with its chord at the root:
    with phi the angle between the tangent t and the chord c (length |c|), radius
    R = |c| / (2 sin phi) and the point at fraction s is ``root + R sin(2 phi s) t +
    R (1 - cos(2 phi s)) n`` (n: the unit part of c orthogonal to t). A chord along t is a
    straight line.

    :returns: (samples, 3) points [m], the first ``root_m``, the last ``end_m``.
    """
    p0 = np.asarray(root_m, dtype=np.float64)
    p1 = np.asarray(end_m, dtype=np.float64)
    t = np.asarray(tangent, dtype=np.float64)
    t = t / np.linalg.norm(t)
    chord = p1 - p0
    length = float(np.linalg.norm(chord))
    s = np.linspace(0.0, 1.0, int(samples))
    along = float(chord @ t)
    normal = chord - along * t
    side = float(np.linalg.norm(normal))
    if length < 1e-12 or side < 1e-9 * length:
        return p0 + s[:, None] * chord
    n = normal / side
    phi = math.atan2(side, along)
    radius = length / (2.0 * math.sin(phi))
    theta = 2.0 * phi * s
    pts = p0 + radius * np.sin(theta)[:, None] * t + radius * (1.0 - np.cos(theta))[:, None] * n
    pts[-1] = p1
    return pts


class ShapeView(Participant):
    """Publishes the finger shapes and the object of a gripper (module doc).

    :param section: a ``shape_view:`` section (:func:`parse_shape_view` format, or already
        parsed).
    :param topic: the output topic (``/<gripper>/shape``) when the section names none.
    :param tick_period_s: the bench's tick [s] (for ``period_s``).
    """

    default_name = "shape_view"

    def __init__(self, section: Mapping[str, Any], topic: str, tick_period_s: float) -> None:
        cfg = dict(section)
        lines = cfg.get("centerlines") or ()
        if not (lines and all(isinstance(c, CenterlineSource) for c in lines)):
            cfg = parse_shape_view(section)
        self.topic = _check_topic(cfg.get("topic") or topic, "shape_view.topic", "shape_view")
        self.frame_id = str(cfg.get("frame_id", "palm"))
        self.every = period_ticks(float(cfg.get("period_s", 0.04)), tick_period_s, "period_s")
        self.line_width_m = float(cfg.get("line_width_m", 0.004))
        self.marker_diameter_m = float(cfg.get("marker_diameter_m", 0.006))
        self.centerlines: tuple[CenterlineSource, ...] = tuple(cfg["centerlines"])
        self.object: ObjectSource | None = cfg.get("object")
        self.palm: tuple[float, float] | None = cfg.get("palm")
        self._history: dict[str, OrderedDict[int, Points]] = {}
        self._object_pose: OrderedDict[int, Points] = OrderedDict()
        self._mounted = self.object.mounted if self.object is not None else True
        self._selected: str | None = None
        self.published = 0
        self.last: Shapes | None = None

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        specs: dict[str, PortSpec] = {}
        for c in self.centerlines:
            specs[c.topic] = PortSpec(c.topic, PortKind.POINTS, "m", "centerline", timing=c.timing)
            if c.tips_topic:
                specs[c.tips_topic] = PortSpec(
                    c.tips_topic, PortKind.POINTS, "m", "fingertips", timing=c.timing
                )
        o = self.object
        if o is not None:
            specs[o.topic] = PortSpec(o.topic, PortKind.POINT, "m", "object", timing=o.timing)
            if o.mounted_topic:
                specs[o.mounted_topic] = PortSpec(o.mounted_topic, PortKind.FLAG, every_ticks=0)
            if o.selector_topic:
                specs[o.selector_topic] = PortSpec(o.selector_topic, PortKind.TEXT, every_ticks=0)
        return list(specs.values())

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                self.topic,
                PortKind.SHAPES,
                "m",
                "finger shapes and object, palm frame",
                every_ticks=self.every,
            )
        ]

    @property
    def step_every_ticks(self) -> int:
        """The view steps at its output rate (``period_s``): it keeps only the newest values."""
        return self.every

    def _source_topics(self) -> list[str]:
        out = []
        for c in self.centerlines:
            out.append(c.topic)
            if c.tips_topic:
                out.append(c.tips_topic)
        return out

    # -- tick -------------------------------------------------------------------------------
    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        sources = set(self._source_topics())
        o = self.object
        for topic, value in inputs.values:
            if topic in sources:
                h = self._history.setdefault(topic, OrderedDict())
                h[int(value.stamp_ns)] = value
                while len(h) > _HISTORY:
                    h.popitem(last=False)
            elif o is not None and topic == o.topic:
                self._object_pose[int(value.stamp_ns)] = value
                while len(self._object_pose) > _HISTORY:
                    self._object_pose.popitem(last=False)
            elif o is not None and topic == o.mounted_topic:
                self._mounted = bool(value)
            elif o is not None and topic == o.selector_topic:
                self._selected = str(value).strip()
        if tick.index % self.every != 0:
            return []
        shapes = self.assemble(tick.stamp_ns)
        self.last = shapes
        self.published += 1
        return [Published(self.topic, shapes)]

    def _common_stamp(self) -> int | None:
        stamps: set[int] | None = None
        for topic in self._source_topics():
            have = set(self._history.get(topic, {}))
            stamps = have if stamps is None else stamps & have
        return max(stamps) if stamps else None

    def assemble(self, fallback_stamp_ns: int) -> Shapes:
        """The array of the newest complete set of centerlines (module doc)."""
        stamp = self._common_stamp()
        if stamp is None:
            return Shapes(fallback_stamp_ns, self.frame_id, ())
        shapes: list[Shape] = []
        if self.palm is not None:
            radius, thickness = self.palm
            shapes.append(
                Shape(
                    "palm",
                    0,
                    "cylinder",
                    (0.0, 0.0, -0.5 * thickness),
                    scale_m=(2.0 * radius, 2.0 * radius, thickness),
                    rgba=PALM_COLOUR,
                )
            )
        finger = 0
        for c in self.centerlines:
            pts = np.asarray(self._history[c.topic][stamp].xyz_m, dtype=np.float64).reshape(-1, 3)
            n = len(c.fingers)
            per = len(pts) // n if n else 0
            tips = None
            if c.tips_topic:
                tips = np.asarray(self._history[c.tips_topic][stamp].xyz_m).reshape(-1, 3)
            for i, name in enumerate(c.fingers):
                chain = pts[i * per : (i + 1) * per]
                if tips is not None and i < len(tips):
                    chain = np.vstack((chain, tips[i : i + 1]))
                chain = chain[np.all(np.isfinite(chain), axis=1)]
                if len(chain) < 2:
                    finger += 1
                    continue
                line = chain
                if c.arc_root_direction is not None:
                    arc = arc_points(chain[0], chain[1], c.arc_root_direction, c.arc_samples)
                    line = np.vstack((arc, chain[2:]))
                colour = FINGER_COLOURS[finger % len(FINGER_COLOURS)]
                shapes.append(
                    Shape(
                        f"finger/{name}",
                        0,
                        "line_strip",
                        scale_m=(self.line_width_m, 0.0, 0.0),
                        rgba=colour,
                        points_m=_rows(line),
                    )
                )
                if self.marker_diameter_m > 0.0:
                    d = self.marker_diameter_m
                    shapes.append(
                        Shape(
                            f"points/{name}",
                            0,
                            "sphere_list",
                            scale_m=(d, d, d),
                            rgba=colour,
                            points_m=_rows(chain),
                        )
                    )
                finger += 1
        obj = self._object_shape(stamp)
        if obj is not None:
            shapes.append(obj)
        return Shapes(stamp, self.frame_id, tuple(shapes))

    def _object_shape(self, stamp: int) -> Shape | None:
        o = self.object
        if o is None or not self._mounted:
            return None
        poses = [s for s in self._object_pose if s <= stamp]
        if not poses:
            return None
        centre = tuple(float(v) for v in self._object_pose[max(poses)].xyz_m[0])
        if not all(math.isfinite(v) for v in centre):
            return None
        shape, size = o.shape, o.size_m
        if o.selector_topic and o.catalog:
            if self._selected not in o.catalog:
                return None
            shape, size = o.catalog[self._selected]
        return Shape("object", 0, shape, centre, scale_m=tuple(size), rgba=OBJECT_COLOUR)


def _rows(a: np.ndarray) -> tuple[tuple[float, float, float], ...]:
    return tuple(map(tuple, np.asarray(a, dtype=np.float64).tolist()))


def shape_topic(gripper_name: str) -> str:
    """The shape view's output topic of a gripper."""
    return f"/{gripper_name}/shape"


def _egripper_section(cfg: Mapping[str, Any]) -> dict[str, Any]:
    from soft_gripper_ros.sim.config import plant_params

    mech = plant_params(cfg).mechanics
    markers_period = float(cfg.get("plant", {}).get("markers_period_s") or cfg["tick_period_s"])
    d = 2.0 * mech.sphere_radius_m
    return {
        "period_s": markers_period,  # the markers' period: every array is a new state
        "centerlines": [
            {
                "topic": "/egripper/markers",
                "timing": "next_tick",
                "fingers": ["f0", "f1", "f2"],
                "tips_topic": "/egripper/fingertips",
            }
        ],
        "object": {
            "topic": "/egripper/object_pose",
            "shape": "sphere",
            "size_m": [d, d, d],
            "mounted_topic": "/rig/object_mounted",
            "mounted": bool(mech.object_mounted),
        },
        "palm": {"radius_m": float(mech.palm_radius_m)},
    }


def _dea_section(cfg: Mapping[str, Any]) -> dict[str, Any]:
    catalog = {}
    for name, obj in dict(cfg.get("objects", {})).items():
        w = 2.0 * float(obj["half_width_m"])
        shape = "cube" if name.startswith("cube") else "sphere"
        size = [w, w, w]
        if name.startswith("cylinder"):
            # upright (axis along the palm axis), as tall as wide: 000 gives no length
            shape = "cylinder"
        catalog[name] = {"shape": shape, "size_m": size}
    return {
        "period_s": 0.03,  # 33 Hz: the markers come every tick
        "centerlines": [
            {
                "topic": "/_bench/markers",
                "timing": "same_tick",
                "fingers": ["f0", "f1", "f2"],
                "arc_root_direction": [0.0, 0.0, -1.0],  # the fingers hang along -z
            }
        ],
        "object": {
            "topic": "/dea/object_pose",
            "selector_topic": "/rig/object",
            "catalog": catalog,
        },
    }


def build_shape_view(gripper_name: str, cfg: Mapping[str, Any], opt: Any = None) -> ShapeView:
    """The shape view of a gripper's bench.

    A ``shape_view:`` section of the bench config is used as given (how the varstiff and
    cavity benches plug in: their centerline ``Points`` topics per finger); otherwise the
    E-Gripper and DEA benches derive it from their plant configuration (sphere size, palm
    radius, object table). ``shape_view.period_s`` of the bench config overrides the period.

    :param gripper_name: the gripper (``/<gripper_name>/shape``).
    :param cfg: the bench configuration.
    :param opt: :class:`~soft_gripper_ros.sim.participants.grippers.BuildOptions` (unused: the
        view has no noise and no sequences).
    :raises ConfigError: on an invalid section; ValueError for a gripper without one.
    """
    given = cfg.get("shape_view")
    if given is not None and "centerlines" in given:
        section = dict(given)
    elif gripper_name == "egripper":
        section = {**_egripper_section(cfg), **dict(given or {})}
    elif gripper_name == "dea":
        section = {**_dea_section(cfg), **dict(given or {})}
    else:
        raise ValueError(
            f"gripper={gripper_name!r} has no shape view: add a shape_view: section with "
            "its centerline Points topics (soft_gripper_ros.sim.participants.shape_view)"
        )
    return ShapeView(section, shape_topic(gripper_name), float(cfg["tick_period_s"]))
