"""The inclined-cavity actuator bench (003_d32e3da1edaa47ab.txt, issue 10): how its participants
are built from config/cavity_bench.yaml (``gripper: cavity``).

Same-tick order: ``valve_bank`` (the unchanged :class:`ValveBank`: IPCU2-like proportional +
directional valve per channel) -> ``plant`` (:class:`CavityPlantParticipant`: one actuator per
design on the stand) -> ``sensors`` (the unchanged :class:`BenchSensors`: chamber transducers, a
laser on one actuator's tip) ; ``shape_view`` (the 3-D view,
:class:`~soft_gripper_ros.sim.participants.shape_view.ShapeView` of ``/cavity/centerline``,
configured by the ``shape_view:`` section, :func:`cavity_shape_view_section` if there is none)
and ``controller`` (:class:`CavityController`, the unchanged
:class:`GraspController` reading the actuators' joint states) one tick away.

Choice (documented in config/cavity_bench.yaml): the stand holds **one actuator per design**
(0 deg, 5 deg, hybrid) side by side, each on its own valve channel, as 003 tests three separate
actuators on one platform (Sec. 2.4, Fig. 5-6). One run then gives every design's sweep, and a
single bag holds the three curves of Fig. 8/9. ``actuators:`` can hold any list of designs
(one design alone, two of one design, ...).

Channel names: one valve channel per actuator, p1 (0 deg), p2 (5 deg), p3 (hybrid): the grasp
sequencer commands only the E-Gripper's channel names (``control/sequencer.py`` keys its
setpoints by ``control.types.CHANNELS``); the actuators' own names are their joint names.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from soft_gripper_ros.fields import NO_VALUE, REQUIRED, ConfigError, Field, validate_section
from soft_gripper_ros.models.cavity import DESIGNS
from soft_gripper_ros.sim.participants.base import Participant
from soft_gripper_ros.sim.participants.cavity_plant import (
    CENTERLINE_TOPIC,
    JOINT_STATES_TOPIC,
    TABLE_MAX_PA,
    Actuator,
    CavityPlantParticipant,
    CavityStand,
)
from soft_gripper_ros.sim.participants.common import period_ticks
from soft_gripper_ros.sim.participants.grasp_controller import (
    JOINT_STATES_TOPIC as EGRIPPER_JOINT_STATES_TOPIC,
)
from soft_gripper_ros.sim.participants.grasp_controller import GraspController
from soft_gripper_ros.sim.participants.grippers import CAVITY_ROLES
from soft_gripper_ros.sim.participants.ports import Joints, PortSpec

if TYPE_CHECKING:
    from soft_gripper_ros.sim.participants.grippers import BuildOptions, GripperSpec

BENCH_FILE = "cavity_bench.yaml"
DEFAULT_SEQUENCES: tuple[str, ...] = ("pressure_sweep",)
SEGMENT_SLOTS = 9
"""The sequencer's joint vector length (the E-Gripper's 9 segments): actuator k of the stand
fills slot k (``f0_s1`` = the first actuator, ``f0_s2`` the second, ...), the rest stay 0."""


class CavityBenchError(ConfigError):
    """config/cavity_bench.yaml holds an invalid value."""


_PERIOD: dict[str, Any] = {"type": float, "unit": "s", "low": 0.0, "high": 3600.0, "low_open": True}

CAVITY_BENCH_FIELDS: tuple[Field, ...] = (
    Field("gripper", "cavity", "gripper whose participants the bench builds", choices=("cavity",)),
    Field("tick_period_s", REQUIRED, "lockstep tick", type=float, unit="s", low=1e-5, high=0.1),
    Field("diagnostics_period_s", 1.0, "period of the devices' /diagnostics", **_PERIOD),
    Field("model", REQUIRED, "actuator physics (config/cavity.yaml)", type=str),
    Field("calibration", REQUIRED, "fitted coefficients merged on the model", type=str),
    Field(
        "channels",
        REQUIRED,
        "valve channels (proportional + directional valve each)",
        type=list,
        item=str,
        min_length=1,
        unique=True,
    ),
    Field(
        "actuators",
        REQUIRED,
        "the actuators on the stand (mappings)",
        type=list,
        item=object,
        min_length=1,
    ),
    Field("plant", {}, "plant participant settings", type=dict),
    Field(
        "valves", REQUIRED, "valve channels: default + per channel (devices/valves.py)", type=dict
    ),
    Field("sensors", REQUIRED, "bench sensors: seed and one section per device", type=dict),
    Field("controller", REQUIRED, "grasp controller settings", type=dict),
    Field(
        "shape_view",
        None,
        "3-D view (sim/participants/shape_view.py; none: cavity_shape_view_section)",
        type=dict,
        optional=True,
    ),
)
"""Top-level keys of config/cavity_bench.yaml."""

ACTUATOR_FIELDS: tuple[Field, ...] = (
    Field("name", REQUIRED, "joint and label name", type=str, min_length=1),
    Field("design", REQUIRED, "003 design (models/cavity.py DESIGNS)", choices=DESIGNS),
    Field("channel", REQUIRED, "valve channel feeding it", type=str),
    Field(
        "mount_m",
        [0.0, 0.0, 0.0],
        "fixed end in the stand frame (hangs along -z, bends towards +x)",
        type=list,
        item=float,
        length=3,
        unit="m",
    ),
)
"""Keys of one ``actuators:`` entry."""

CAVITY_PLANT_FIELDS: tuple[Field, ...] = (
    Field(
        "state_period_s",
        None,
        "pressure / displacement / contact / tips period",
        optional=True,
        **_PERIOD,
    ),
    Field(
        "laser_actuator",
        None,
        "actuator whose tip the fingertip laser sees",
        optional=True,
        type=str,
    ),
    Field(
        "centerline_period_s",
        None,
        "/cavity/centerline period (none: shape_view.period_s, else 0.04 s)",
        optional=True,
        **_PERIOD,
    ),
)
"""Keys of the ``plant:`` section."""

CAVITY_CONTROLLER_FIELDS: tuple[Field, ...] = (
    Field("sequences", REQUIRED, "sequence definitions (config/ or next to this file)", type=str),
    Field("cancel_action", "vent", "what `cancel` does", choices=("hold", "vent")),
    Field("status_period_s", None, "status heartbeat period", optional=True, **_PERIOD),
)
"""Keys of the ``controller:`` section."""


def validate_cavity_bench(data: Mapping[str, Any], file: str) -> dict[str, Any]:
    """Check a cavity bench file against :data:`CAVITY_BENCH_FIELDS` and its sections (the
    valves with :func:`load_valve_channels`, the sensors with the E-Gripper bench's sensor
    schema). :returns: the validated top level. :raises CavityBenchError: in the one format."""
    from soft_gripper_ros.devices.valves import ValveConfigError, load_valve_channels
    from soft_gripper_ros.sim.config import SENSOR_SECTIONS, SENSORS_FIELDS

    top = validate_section(CAVITY_BENCH_FIELDS, data, file=file, error=CavityBenchError)
    names: list[str] = []
    for i, raw in enumerate(top["actuators"]):
        path = f"actuators[{i}]"
        a = validate_section(ACTUATOR_FIELDS, raw, file=file, path=path, error=CavityBenchError)
        if a["channel"] not in top["channels"]:
            raise CavityBenchError.at(
                file, f"{path}.channel", a["channel"], f"must be one of {top['channels']}"
            )
        if a["name"] in names:
            raise CavityBenchError.at(file, f"{path}.name", a["name"], "must be unique")
        names.append(a["name"])
    plant = validate_section(
        CAVITY_PLANT_FIELDS, top["plant"], file=file, path="plant", error=CavityBenchError
    )
    if plant["laser_actuator"] is not None and plant["laser_actuator"] not in names:
        raise CavityBenchError.at(
            file, "plant.laser_actuator", plant["laser_actuator"], f"must be one of {names}"
        )
    if top["shape_view"] is not None:
        view = dict(top["shape_view"])
        if "centerlines" not in view:  # overrides of the default view (period_s, ...)
            view = {**cavity_shape_view_section(top), **view}
        _validate_shape_view(view, names, file)
    try:
        load_valve_channels(top["valves"], tuple(top["channels"]))
    except ValveConfigError as exc:
        raise CavityBenchError.at(file, "valves", NO_VALUE, f"must be valid ({exc})") from None
    sensors = validate_section(
        SENSORS_FIELDS, top["sensors"], file=file, path="sensors", error=CavityBenchError
    )
    for name, cls in SENSOR_SECTIONS.items():
        cls.from_dict(sensors[name], file=file, path=f"sensors.{name}")
    validate_section(
        CAVITY_CONTROLLER_FIELDS,
        top["controller"],
        file=file,
        path="controller",
        error=CavityBenchError,
    )
    return top


CENTERLINE_PERIOD_S: float = 0.04
"""Default period of ``/cavity/centerline`` and of the view [s] (25 Hz)."""


def cavity_shape_view_section(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The 3-D view of the stand when the bench file has no ``shape_view:`` section: one
    line per actuator of ``/cavity/centerline`` (stand frame), no object (003's stand holds
    none)."""
    return {
        "frame_id": "stand",
        "period_s": CENTERLINE_PERIOD_S,
        "centerlines": [
            {
                "topic": CENTERLINE_TOPIC,
                "timing": "next_tick",
                "fingers": [str(a["name"]) for a in cfg["actuators"]],
            }
        ],
    }


def _validate_shape_view(section: Mapping[str, Any], names: Sequence[str], file: str) -> None:
    """The ``shape_view:`` section (:func:`parse_shape_view`); a ``/cavity/centerline`` source
    must name one finger per actuator (the plant publishes that many lines)."""
    from soft_gripper_ros.sim.participants.shape_view import parse_shape_view

    try:
        view = parse_shape_view(section, file=file)
    except ConfigError as exc:
        raise CavityBenchError(str(exc)) from None
    for i, line in enumerate(view["centerlines"]):
        if line.topic == CENTERLINE_TOPIC and len(line.fingers) != len(names):
            raise CavityBenchError.at(
                file,
                f"shape_view.centerlines[{i}].fingers",
                list(line.fingers),
                f"must name {len(names)} fingers, one per actuator {list(names)}",
            )


def load_cavity_bench(name: str | Path = BENCH_FILE) -> dict[str, Any]:
    """config/cavity_bench.yaml (or a path), validated, with ``model``, ``calibration`` and
    ``controller.sequences`` resolved like :func:`soft_gripper_ros.sim.config.load_bench_config`
    (next to the file if there, else in config/)."""
    from soft_gripper_ros.paths import config_path
    from soft_gripper_ros.sim.config import read_yaml

    path = config_path(str(name))
    data = read_yaml(path)
    validate_cavity_bench(data, str(path))
    here = path.parent
    for key in ("model", "calibration"):
        local = here / str(data[key])
        data[key] = str(local if local.is_file() else config_path(str(data[key])))
    seq = str(data["controller"]["sequences"])
    if (here / seq).is_file():
        data["controller"]["sequences"] = str(here / seq)
    return data


def cavity_actuators(
    cfg: Mapping[str, Any], overrides: Mapping[str, Any] | None = None
) -> list[Actuator]:
    """The stand's actuators: config/cavity.yaml + calibration per design, ``overrides`` (key
    paths of config/cavity.yaml) merged on top."""
    from soft_gripper_ros.calibration.cavity import read_yaml
    from soft_gripper_ros.models.cavity import params_from_config
    from soft_gripper_ros.models.egripper import deep_merge

    model = read_yaml(Path(cfg["model"]))
    calibration = read_yaml(Path(cfg["calibration"])) if Path(cfg["calibration"]).is_file() else {}
    calibration = {k: v for k, v in calibration.items() if k != "fit"}
    if len(model) == 1 and isinstance(next(iter(model.values())), Mapping):
        model = dict(next(iter(model.values())).get("ros__parameters", model))
    data = deep_merge(deep_merge(model, calibration), overrides or {})
    out = []
    for raw in cfg["actuators"]:
        mount = raw.get("mount_m", (0.0, 0.0, 0.0))
        out.append(
            Actuator(
                str(raw["name"]),
                params_from_config(data, str(raw["design"])),
                str(raw["channel"]),
                (float(mount[0]), float(mount[1]), float(mount[2])),
            )
        )
    return out


class CavityController(GraspController):
    """The E-Gripper's :class:`GraspController`, reading the stand's ``/cavity/joint_states``
    instead of ``/egripper/joint_states``: actuator k fills the sequencer's segment slot k
    (:data:`SEGMENT_SLOTS`), so ``wait: stall`` means every actuator has stopped bending (the
    sweep's "settled") and ``wait: angle`` with ``segments: [f0_s1]`` watches the first one.
    Moments are 0 (the actuators touch no object).

    :param actuator_names: joint names of the stand in slot order (at most 9).
    Other parameters: :class:`GraspController`.
    """

    default_name = "cavity_controller"

    def __init__(
        self,
        sequences: Mapping[str, object],
        cancel_action: str,
        autostart: Sequence[str],
        status_period_s: float,
        stop_when_done: bool,
        channels: Sequence[str],
        actuator_names: Sequence[str],
    ) -> None:
        super().__init__(
            sequences, cancel_action, autostart, status_period_s, stop_when_done, channels
        )
        if not 0 < len(actuator_names) <= SEGMENT_SLOTS:
            raise ValueError(
                f"actuator_names={list(actuator_names)} must hold 1..{SEGMENT_SLOTS} names"
            )
        self.actuator_names = tuple(actuator_names)
        self._handlers.pop(EGRIPPER_JOINT_STATES_TOPIC)
        self._handlers[JOINT_STATES_TOPIC] = self._on_actuator_states

    def inputs(self) -> list[PortSpec]:
        out = []
        for spec in super().inputs():
            if spec.topic == EGRIPPER_JOINT_STATES_TOPIC:
                spec = replace(
                    spec, topic=JOINT_STATES_TOPIC, description="bend angle per actuator"
                )
            out.append(spec)
        return out

    def _on_actuator_states(self, msg: Joints) -> None:
        index = {n: i for i, n in enumerate(msg.names)}
        missing = [n for n in self.actuator_names if n not in index]
        if missing:
            self.log.append(("warn", f"joint_states names {list(msg.names)} lack {missing}"))
            return
        angle = [0.0] * SEGMENT_SLOTS
        rate = [0.0] * SEGMENT_SLOTS
        for k, name in enumerate(self.actuator_names):
            angle[k] = msg.position[index[name]]
            rate[k] = msg.velocity[index[name]] if msg.velocity else 0.0
        self.core.on_joint_state(angle, rate, [0.0] * SEGMENT_SLOTS, msg.stamp_ns * 1e-9)


def build_cavity(role: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant:
    """One participant of the cavity bench (the ``GripperSpec.build`` of gripper ``cavity``).

    :param role: one of :data:`CAVITY_ROLES`.
    :param cfg: the bench config (:func:`load_cavity_bench`).
    :param opt: build options (seed, autostart, model overrides on config/cavity.yaml, ...).
    :raises ValueError: for an unknown role.
    """
    tick_s = float(cfg["tick_period_s"])
    diag_every = period_ticks(float(cfg.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics")
    channels = tuple(cfg["channels"])
    if role == "valve_bank":
        from soft_gripper_ros.sim.participants.valve_bank import ValveBank

        return ValveBank(cfg["valves"], channels, diag_every)
    view = cfg.get("shape_view") or {}
    if role == "plant":
        plant_cfg = cfg.get("plant", {}) or {}
        period = plant_cfg.get("state_period_s") or tick_s
        lines_s = plant_cfg.get("centerline_period_s") or view.get("period_s")
        return CavityPlantParticipant(
            CavityStand(cavity_actuators(cfg, opt.model_overrides)),
            period_ticks(float(period), tick_s, "state_period_s"),
            plant_cfg.get("laser_actuator"),
            centerline_every_ticks=period_ticks(
                float(lines_s or CENTERLINE_PERIOD_S), tick_s, "centerline_period_s"
            ),
        )
    if role == "shape_view":
        from soft_gripper_ros.sim.participants.shape_view import build_shape_view

        if "centerlines" not in view:
            view = {**cavity_shape_view_section(cfg), **view}
        return build_shape_view("cavity", {**cfg, "shape_view": view}, opt)
    if role == "sensors":
        from soft_gripper_ros.sim.participants.bench_sensors import BenchSensors

        sensors_cfg = dict(cfg["sensors"])
        if opt.seed is not None:
            sensors_cfg["seed"] = int(opt.seed)
        return BenchSensors(sensors_cfg, channels, diag_every)
    if role == "controller":
        from soft_gripper_ros.control.sequences import load_sequences
        from soft_gripper_ros.paths import config_path

        ctl = cfg["controller"]
        limit_kpa = TABLE_MAX_PA / 1e3
        sequences = load_sequences(
            config_path(opt.sequences_file or ctl["sequences"]),
            max_pressure_kpa={ch: limit_kpa for ch in channels},
        )
        return CavityController(
            sequences,
            opt.cancel_action or ctl.get("cancel_action", "vent"),
            tuple(opt.autostart),
            float(opt.status_period_s or ctl.get("status_period_s") or 0.5),
            opt.stop_when_done,
            channels,
            [str(a["name"]) for a in cfg["actuators"]],
        )
    raise ValueError(f"role={role!r} must be one of {[r for r, _ in CAVITY_ROLES]}")


def cavity_spec() -> GripperSpec:
    """The ``GripperSpec`` of the cavity bench (``grippers.GRIPPERS["cavity"]``)."""
    from soft_gripper_ros.sim.participants.grippers import gripper

    return gripper("cavity")
