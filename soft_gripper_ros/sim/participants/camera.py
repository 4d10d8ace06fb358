"""The bench camera as a participant (the papers' HDTV camera): finger markers in, marker
positions, bending angles and small images out. Generic: any plant that publishes its markers on
``/_bench/markers`` (same tick, PoseArray, palm frame) can be filmed; the chains measured and how
are configuration.

Input: ``/_bench/markers`` (same tick: the camera images the state the plant reached at the end
of the tick). Outputs, per frame (the camera's own grid ``t_m = m / frame_rate_hz``, e.g. 30 fps
on a 10 ms tick: a frame is taken at the first tick that reaches a grid instant, of the markers of
that tick and stamped with it, so frames come 30 or 40 ms apart, 1/30 s on average), each
published ``latency_s`` after its stamp (the first tick at or after that):

* ``/camera/markers`` (PoseArray, m): the markers measured on the finger plane (pixel noise
  included); a marker outside the image is nan (out-of-frame handling: the frame is still
  published, the affected angles are nan and ``/diagnostics`` is WARN);
* ``/camera/bending`` (Float64MultiArray): per chain ``angle_rad.<chain>`` (the angles the chain's
  ``method`` derives, below), ``tip_displacement_m.<chain>`` (``lever_m`` tan(angle), the
  paper's displacement) and ``visible.<chain>`` (1 when every marker of the chain was imaged);
* ``/camera/image`` (sensor_msgs/Image, mono8, ``image.width`` x ``image.height``, e.g. 160 x 120):
  the markers' polylines (every ``polyline_markers`` consecutive markers form one finger) drawn
  from the measured pixels, for Foxglove;
* ``/diagnostics``: the camera's status (frames, hidden markers) every ``diagnostics_period_s``
  and on every change of the hidden-marker count.

Angle methods (how the papers derive the bending from the photographs):

* ``distal_link`` (000, DEA finger): the angle between the finger's root direction and the line
  through the chain's last two markers (the straight distal part beyond the electroded section
  is at the bending angle theta); the paper's displacement is delta = 35 mm tan(theta) (its pairs
  12.51 mm <-> 19.66 deg);
* ``segments`` (001, E-Gripper: 15 joint markers): the three segment angles of
  :func:`~soft_gripper_ros.devices.camera.segment_angles_from_markers`, names
  ``angle_rad.<chain>_s1 .. _s3``.

Markers published for the next tick (``markers_timing: next_tick``, e.g. the E-Gripper plant's
``/egripper/markers``, 15 joint markers per finger every ``plant.markers_period_s``): the camera
then runs its clock on the markers' own stamps (it images each delivered set at the instant it
describes, one tick after it was published), so a frame's stamp is the state's time and its
publication comes at least one tick after it; between two sets it takes no frame.

Frame drops (a fault, :mod:`~soft_gripper_ros.sim.participants.faults`): built with
``fault_input=True`` (the bench has a fault injector) the camera reads ``/_bench/faults`` (the
active :class:`~soft_gripper_ros.sim.participants.faults.FaultSet`, sent on change for the next
tick; the last one holds); while a
``camera_frame_drop`` fault with ``probability`` p is active, every frame taken is lost (no
image, marker or bending message) when a draw of that fault's own generator
(``default_rng(fault.seed)``, as every device draws its fault decisions) is below p (always
for p = 1). :func:`camera_drop_faults` is the one place that reads the fault value. The pixel
noise is drawn whatever is dropped, so the frames kept are those of a run without the fault;
without the input the camera is unchanged bit for bit.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from soft_gripper_ros.devices.camera import (
    MarkerCamera,
    MarkerCameraConfig,
    joint_angles_from_markers,
    segment_angles_from_markers,
)
from soft_gripper_ros.fields import Field, validate_section
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, diagnostics
from soft_gripper_ros.sim.participants.faults import (
    Fault,
    FaultFeed,
    FaultSet,
    fault_input,
)
from soft_gripper_ros.sim.participants.ports import (
    ImageFrame,
    LabelledArray,
    Points,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)

MARKERS_TOPIC = "/_bench/markers"
CAMERA_DROP = "camera_frame_drop"
"""The fault kind that makes the camera lose frames (sim/participants/faults.py)."""
METHODS = ("distal_link", "segments")

CAMERA_FIELDS: tuple[Field, ...] = (
    Field("seed", 0, "pixel-noise seed", type=int, low=0, high=2**62),
    Field(
        "latency_s", 0.0, "frame instant -> publication", type=float, unit="s", low=0.0, high=10.0
    ),
    Field("image", {}, "rendered frames: width, height [px]", type=dict),
    Field(
        "polyline_markers", 3, "consecutive markers drawn as one finger", type=int, low=1, high=1000
    ),
    Field("device", {}, "MarkerCameraConfig fields", type=dict),
    Field("chains", [], "measured marker chains", type=object),
    Field("markers_topic", MARKERS_TOPIC, "Points topic of the imaged markers", type=str),
    Field(
        "markers_timing",
        "same_tick",
        "its producer's timing (next_tick: frames at the markers' stamps)",
        choices=tuple(t.value for t in Timing),
    ),
)
"""Keys of a ``camera:`` section (any bench with a camera). The first six are those of the DEA
bench; ``sim/config.py`` validates the DEA bench's ``camera:`` with it."""


@dataclass(frozen=True)
class Chain:
    """A measured marker chain.

    :param name: its name in ``/camera/bending``.
    :param markers: indices into the marker list, root to tip.
    :param method: ``distal_link`` or ``segments`` (module doc).
    :param root_direction: the finger axis at the root, palm frame.
    :param hinge_axis: bending axis (angle > 0: right-hand rotation about it).
    :param lever_m: lever of the displacement ``lever_m tan(angle)`` [m] (distal_link).
    """

    name: str
    markers: tuple[int, ...]
    method: str = "distal_link"
    root_direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    hinge_axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    lever_m: float = 0.035

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Chain:
        allowed = {"name", "markers", "method", "root_direction", "hinge_axis", "lever_m"}
        unknown = sorted(set(d) - allowed)
        if unknown:
            raise ValueError(
                f"camera.chains.{unknown[0]} is an unknown key; allowed: {sorted(allowed)}"
            )
        chain = Chain(
            str(d["name"]),
            tuple(int(i) for i in d["markers"]),
            str(d.get("method", "distal_link")),
            tuple(float(v) for v in d.get("root_direction", (0.0, 0.0, -1.0))),
            tuple(float(v) for v in d.get("hinge_axis", (0.0, 1.0, 0.0))),
            float(d.get("lever_m", 0.035)),
        )
        if chain.method not in METHODS:
            raise ValueError(
                f"camera.chains[{chain.name}].method={chain.method!r} must be one "
                f"of {list(METHODS)}"
            )
        if len(chain.markers) < 2:
            raise ValueError(f"camera.chains[{chain.name}].markers must list >= 2 markers")
        return chain

    def names(self) -> tuple[str, ...]:
        if self.method == "segments":
            return tuple(f"{self.name}_s{i}" for i in (1, 2, 3))
        return (self.name,)


class BenchCamera(Participant):
    """Marker camera participant (module doc).

    :param config: the ``camera:`` section (``device`` (MarkerCameraConfig fields), ``seed``,
        ``latency_s``, ``image: {width, height}``, ``polyline_markers``, ``chains``).
    :param tick_period_s: the bench's tick [s] (for the latency).
    :param diagnostics_every_ticks: period of ``/diagnostics`` in ticks.
    """

    default_name = "bench_camera"

    def __init__(
        self,
        config: Mapping[str, Any],
        tick_period_s: float = 0.01,
        diagnostics_every_ticks: int = 100,
        fault_input: bool = False,
    ) -> None:
        config = validate_section(CAMERA_FIELDS, config, file="camera", path="camera")
        self.device_config = MarkerCameraConfig.from_dict(
            dict(config.get("device", {})), path="camera.device"
        )
        seed = int(config.get("seed", 0))
        self.dev = MarkerCamera(self.device_config, np.random.default_rng(seed))
        self.latency_ns = int(round(float(config.get("latency_s", 0.0)) * 1e9))
        if not str(config["markers_topic"]).startswith("/"):
            raise ValueError(f"camera.markers_topic={config['markers_topic']!r} must start with /")
        self.markers_topic = str(config["markers_topic"])
        self.markers_timing = Timing(config["markers_timing"])
        self._device_ns = 0  # next-tick markers: the stamp the device clock has reached
        self._fault_input = bool(fault_input)
        self._drop_faults: tuple[Fault, ...] = ()
        self._fault_feed = FaultFeed()
        self._fault_rng: dict[Fault, np.random.Generator] = {}
        self.dropped = 0
        image = dict(config.get("image", {}))
        self.image_w = int(image.get("width", 160))
        self.image_h = int(image.get("height", 120))
        if not (8 <= self.image_w <= 4096 and 8 <= self.image_h <= 4096):
            raise ValueError(f"camera.image={image} must be 8..4096 px wide and high")
        self.polyline = int(config.get("polyline_markers", 3))
        self.chains = tuple(Chain.from_dict(c) for c in config.get("chains", ()))
        self._diag_every = int(diagnostics_every_ticks)
        self._queue: deque[tuple[int, list[Published]]] = deque()
        self._hidden = -1
        self.frames = 0
        self.last_bending: LabelledArray | None = None

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        ports = [
            PortSpec(
                self.markers_topic,
                PortKind.POINTS,
                "m",
                "markers, palm frame",
                timing=self.markers_timing,
                required=True,
            )
        ]
        if self._fault_input:
            ports.append(fault_input())
        return ports

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec("/camera/markers", PortKind.POINTS, "m", "measured markers", every_ticks=0),
            PortSpec(
                "/camera/bending",
                PortKind.ARRAY,
                "rad, m, 0/1",
                "bending from markers",
                every_ticks=0,
            ),
            PortSpec("/camera/image", PortKind.IMAGE, "", "mono8 frame", every_ticks=0),
            PortSpec(DIAGNOSTICS_TOPIC, PortKind.DIAGNOSTICS, "", "camera", every_ticks=0),
        ]

    # -- measurement ------------------------------------------------------------------------
    def bending(self, points: np.ndarray, visible: np.ndarray) -> LabelledArray:
        """Angles, displacements and visibility of every chain from measured points."""
        names: list[str] = []
        values: list[float] = []
        for c in self.chains:
            idx = [i for i in c.markers if i < len(points)]
            ok = len(idx) == len(c.markers) and bool(np.all(visible[idx]))
            pts = points[idx] if len(idx) == len(c.markers) else None
            if c.method == "distal_link":
                angle = math.nan
                if ok and pts is not None:
                    angle = float(
                        joint_angles_from_markers(
                            pts[-2:], root_direction=c.root_direction, hinge_axis=c.hinge_axis
                        )[0]
                    )
                names += [f"angle_rad.{c.name}", f"tip_displacement_m.{c.name}"]
                values += [angle, c.lever_m * math.tan(angle) if math.isfinite(angle) else math.nan]
            else:
                angles = [math.nan] * 3
                if pts is not None:
                    angles = segment_angles_from_markers(
                        pts, root_direction=c.root_direction, hinge_axis=c.hinge_axis
                    ).tolist()
                names += [f"angle_rad.{n}" for n in c.names()]
                values += [float(a) for a in angles]
            names.append(f"visible.{c.name}")
            values.append(float(ok))
        return LabelledArray(tuple(names), tuple(values))

    def render(self, pixels: np.ndarray, visible: np.ndarray) -> bytes:
        """A mono8 image: background 24, finger polylines 255, marker dots 160."""
        w, h = self.image_w, self.image_h
        img = np.full((h, w), 24, dtype=np.uint8)
        sx = w / self.device_config.width_px
        sy = h / self.device_config.height_px
        px = np.column_stack((pixels[:, 0] * sx, pixels[:, 1] * sy))
        n = len(px)
        group = max(1, self.polyline)
        for start in range(0, n, group):
            for i in range(start, min(start + group, n) - 1):
                if visible[i] and visible[i + 1]:
                    a, b = px[i], px[i + 1]
                    steps = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 2
                    t = np.linspace(0.0, 1.0, steps)
                    us = np.floor(a[0] + (b[0] - a[0]) * t).astype(int)
                    vs = np.floor(a[1] + (b[1] - a[1]) * t).astype(int)
                    keep = (us >= 0) & (us < w) & (vs >= 0) & (vs < h)
                    img[vs[keep], us[keep]] = 255
        for i in range(n):
            if not visible[i]:
                continue
            u, v = int(math.floor(px[i, 0])), int(math.floor(px[i, 1]))
            img[max(0, v - 1) : min(h, v + 2), max(0, u - 1) : min(w, u + 2)] = 160
        return img.tobytes()

    # -- tick -------------------------------------------------------------------------------
    def _advance(self, tick: TickInfo, inputs: TickInputs) -> int | None:
        """Step the device; the stamp [ns] of a frame taken now, or None."""
        markers = inputs.latest(self.markers_topic)
        if self.markers_timing is Timing.SAME_TICK:
            xyz = np.asarray(markers.xyz_m if markers is not None else (), dtype=np.float64)
            self.dev.step(tick.dt_s, xyz.reshape(-1, 3))
            frame = self.dev.read()
            return int(round(frame.stamp_s * 1e9)) if frame.new else None
        if markers is None or int(markers.stamp_ns) < self._device_ns:
            return None  # no new set this tick: the camera waits for the next one
        dt_ns = int(markers.stamp_ns) - self._device_ns
        self._device_ns = int(markers.stamp_ns)
        xyz = np.asarray(markers.xyz_m, dtype=np.float64).reshape(-1, 3)
        self.dev.step(dt_ns * 1e-9, xyz)
        return self._device_ns if self.dev.read().new else None

    def _drop_frame(self) -> bool:
        """Whether the frame just taken is lost (module doc): one draw per active fault."""
        lost = False
        for fault in self._drop_faults:
            p = float(fault.param("probability"))
            if p >= 1.0:
                lost = True
                continue
            rng = self._fault_rng.get(fault)
            if rng is None:
                rng = self._fault_rng[fault] = np.random.default_rng(fault.seed)
            lost |= bool(rng.random() < p)
        self.dropped += int(lost)
        return lost

    def _read_faults(self, tick: TickInfo, inputs: TickInputs) -> None:
        if not self._fault_input:
            return
        # the injector publishes on change: the last set holds, read at each tick by time
        faults = camera_drop_faults(self._fault_feed.at_tick(tick, inputs))
        if faults != self._drop_faults:
            self._force_diag = True
            self._fault_rng = {f: r for f, r in self._fault_rng.items() if f in faults}
        self._drop_faults = faults

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        self._read_faults(tick, inputs)
        stamp = self._advance(tick, inputs)
        frame = self.dev.read()
        out: list[Published] = []
        if stamp is not None and self._drop_faults and self._drop_frame():
            stamp = None
        if stamp is not None:
            self.frames += 1
            bending = self.bending(np.asarray(frame.points_m), np.asarray(frame.visible))
            self.last_bending = bending
            data = self.render(np.asarray(frame.pixels_px), np.asarray(frame.visible))
            pubs = [
                Published("/camera/markers", Points.of(stamp, "palm", np.asarray(frame.points_m))),
                Published("/camera/bending", bending),
                Published(
                    "/camera/image",
                    ImageFrame(
                        stamp,
                        "camera_optical",
                        self.image_h,
                        self.image_w,
                        "mono8",
                        self.image_w,
                        data,
                    ),
                ),
            ]
            self._queue.append((stamp + self.latency_ns, pubs))
            hidden = int(np.count_nonzero(~np.asarray(frame.visible)))
            if hidden != self._hidden:
                self._hidden = hidden
                self._force_diag = True
        while self._queue and self._queue[0][0] <= tick.stamp_ns:
            out.extend(self._queue.popleft()[1])
        if getattr(self, "_force_diag", False) or tick.index % self._diag_every == 0:
            self._force_diag = False
            status = self.dev.status()
            if self._fault_input:  # only with an injector: the DEA bags stay as recorded
                p = max((float(f.param("probability")) for f in self._drop_faults), default=0.0)
                status = replace(
                    status,
                    values={
                        **status.values,
                        "frames_dropped": str(self.dropped),
                        "drop_probability": f"{p:g}",
                    },
                )
            out.append(
                Published(
                    DIAGNOSTICS_TOPIC,
                    diagnostics(tick.stamp_ns, self.default_name, {"camera": status}),
                )
            )
        return out


def chains_from_config(chains: Sequence[Mapping[str, Any]]) -> tuple[Chain, ...]:
    """Validated chains (for config checks)."""
    return tuple(Chain.from_dict(c) for c in chains)


def camera_drop_faults(value: FaultSet | None) -> tuple[Fault, ...]:
    """The active ``camera_frame_drop`` faults in a ``/_bench/faults`` value (None: none).

    The one place that knows the fault injector's payload (any target: a bench has one camera).
    """
    if value is None:
        return ()
    return value.of(CAMERA_DROP)


def build_egripper_camera(
    cfg: Mapping[str, Any], opt: Any = None, fault_input: bool = False
) -> BenchCamera:
    """The E-Gripper bench's camera (001 Sect. 4.1: 15 marks along finger 0, HDTV camera).

    Its section is the bench config's ``camera:`` if present, else the ``camera:`` of the file
    named by ``camera_config`` (default ``egripper_camera.yaml``). It images the plant's
    ``/egripper/markers`` (next tick); its frame rate may not exceed their rate
    (``plant.markers_period_s``): a frame between two marker sets would image a stale state.

    :param cfg: the E-Gripper bench configuration (``config/bench.yaml``).
    :param opt: BuildOptions; its ``seed`` (if set) replaces the camera's seed.
    :param fault_input: the bench has a fault injector (``camera_frame_drop``).
    :raises ValueError: naming the frame rate and the marker period when they do not fit.
    """
    from soft_gripper_ros.sim.config import read_yaml

    section = cfg.get("camera")
    if section is None:
        section = read_yaml(str(cfg.get("camera_config", "egripper_camera.yaml")))["camera"]
    cam = dict(section)
    seed = getattr(opt, "seed", None)
    if seed is not None:
        cam["seed"] = int(seed)
    tick_s = float(cfg["tick_period_s"])
    camera = BenchCamera(
        cam,
        tick_s,
        max(1, int(round(float(cfg.get("diagnostics_period_s", 1.0)) / tick_s))),
        fault_input,
    )
    if camera.markers_timing is Timing.NEXT_TICK:
        period_s = float(cfg.get("plant", {}).get("markers_period_s") or tick_s)
        rate = camera.device_config.frame_rate_hz
        if rate * period_s > 1.0 + 1e-9:
            raise ValueError(
                f"camera.device.frame_rate_hz={rate:g} must be <= {1.0 / period_s:g} Hz, the rate "
                f"of {camera.markers_topic} (plant.markers_period_s={period_s:g} s)"
            )
    return camera
