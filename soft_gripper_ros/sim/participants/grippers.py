"""The grippers the bench knows: for each, how its participants are built from its config.

Adding a gripper = a plant participant, a bench config (``config/<gripper>_bench.yaml`` or
``bench.yaml``), its sequences, and one :class:`GripperSpec` entry here. The in-process graph,
the node executables and the launcher build every participant through :func:`build_participant`;
none of them routes anything by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.sim.participants.base import Participant
from soft_gripper_ros.sim.participants.common import period_ticks

ROLES: tuple[str, ...] = (
    "faults",
    "valve_bank",
    "plant",
    "sensors",
    "camera",
    "shape_view",
    "controller",
)
"""Participant roles of the E-Gripper bench, in a valid same-tick order."""

OPTIONAL_ROLES: frozenset[str] = frozenset({"faults", "camera", "shape_view"})
"""Roles a bench config may leave out (``disabled_roles: [...]``): the fault injector (also
``fault_injection: false``), the camera, the 3-D view. The others make the bench."""


def fault_input(cfg: Mapping[str, Any]) -> bool:
    """Whether the bench runs the fault injector (its devices then read ``/_bench/faults``)."""
    from soft_gripper_ros.sim.participants.faults import fault_injection_enabled

    return "faults" not in disabled_roles(cfg) and fault_injection_enabled(cfg)


def disabled_roles(cfg: Mapping[str, Any]) -> frozenset[str]:
    """The optional roles the bench config leaves out.

    :raises ValueError: naming the entry and the roles that may be disabled.
    """
    value = cfg.get("disabled_roles") or []
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"disabled_roles={value!r} must be a list of {sorted(OPTIONAL_ROLES)}")
    for i, role in enumerate(value):
        if role not in OPTIONAL_ROLES:
            raise ValueError(
                f"disabled_roles[{i}]={role!r} must be one of {sorted(OPTIONAL_ROLES)}"
            )
    return frozenset(value)


@dataclass(frozen=True)
class BuildOptions:
    """What a caller may set on top of the bench config.

    :param seed: sensor noise seed (None: the config's).
    :param autostart: sequences the controller runs from tick 0.
    :param model_overrides: key-path overrides merged on model + calibration.
    :param stop_when_done: the controller asks the clock to stop when autostart is done.
    :param sequences_file: override of the controller's sequences file.
    :param cancel_action: override of the controller's cancel action.
    :param status_period_s: override of the status heartbeat period [s].
    """

    seed: int | None = None
    autostart: Sequence[str] = ()
    model_overrides: Mapping[str, Any] | None = None
    stop_when_done: bool = False
    sequences_file: str | None = None
    cancel_action: str | None = None
    status_period_s: float | None = None


def _common(role: str, name: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant | None:
    """The roles every gripper builds the same way: the fault injector and the 3-D view."""
    if role == "faults":
        from soft_gripper_ros.sim.participants.faults import build_fault_injector

        return build_fault_injector(cfg, opt)
    if role == "shape_view":
        from soft_gripper_ros.sim.participants.shape_view import build_shape_view

        return build_shape_view(name, cfg, opt)
    return None


def _valves_section(cfg: Mapping[str, Any], opt: BuildOptions) -> Mapping[str, Any]:
    """The E-Gripper model's ``valves`` section with the options' model overrides merged on
    top: what the valve bank emulates and what the controller's supervision knows of it."""
    from soft_gripper_ros.sim.config import model_config

    model = model_config(cfg)
    if opt.model_overrides:
        from soft_gripper_ros.models.egripper import deep_merge

        model = deep_merge(model, opt.model_overrides)
    return model["valves"]


def _egripper(role: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant:
    from soft_gripper_ros.sim.config import model_config, plant_params

    tick_s = float(cfg["tick_period_s"])
    diag_every = period_ticks(float(cfg.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics")
    channels = tuple(cfg["channels"])
    fi = fault_input(cfg)
    common = _common(role, "egripper", cfg, opt)
    if common is not None:
        return common
    if role == "camera":
        from soft_gripper_ros.sim.participants.camera import build_egripper_camera

        return build_egripper_camera(cfg, opt, fault_input=fi)
    if role == "valve_bank":
        from soft_gripper_ros.sim.participants.valve_bank import ValveBank

        return ValveBank(_valves_section(cfg, opt), channels, diag_every, fault_input=fi)
    if role == "plant":
        from soft_gripper_ros.sim.participants.egripper_plant import EGripperPlantParticipant

        if opt.model_overrides:
            from soft_gripper_ros.models.egripper import EGripperParams, deep_merge

            model = deep_merge(model_config(cfg), opt.model_overrides)
            params = EGripperParams.from_dict({k: v for k, v in model.items() if k != "valves"})
        else:
            params = plant_params(cfg)
        plant_cfg = cfg["plant"]
        return EGripperPlantParticipant(
            params,
            cfg["chamber_channels"],
            period_ticks(float(plant_cfg.get("state_period_s", tick_s)), tick_s, "state_period_s"),
            period_ticks(
                float(plant_cfg.get("markers_period_s", tick_s)), tick_s, "markers_period_s"
            ),
            fault_input=fi,
            truth_every_ticks=period_ticks(
                float(plant_cfg.get("truth_period_s", tick_s)), tick_s, "truth_period_s"
            ),
        )
    if role == "sensors":
        from soft_gripper_ros.sim.participants.bench_sensors import BenchSensors

        sensors_cfg = dict(cfg["sensors"])
        if opt.seed is not None:
            sensors_cfg["seed"] = int(opt.seed)
        return BenchSensors(sensors_cfg, channels, diag_every, fault_input=fi)
    if role == "controller":
        from soft_gripper_ros.control.sequences import load_sequences
        from soft_gripper_ros.devices.valves import load_valve_channels
        from soft_gripper_ros.paths import config_path
        from soft_gripper_ros.sim.participants.grasp_controller import GraspController

        ctl = cfg["controller"]
        sequences = load_sequences(config_path(opt.sequences_file or ctl["sequences"]))
        valves = load_valve_channels(_valves_section(cfg, opt), channels)
        return GraspController(
            sequences,
            opt.cancel_action or ctl.get("cancel_action", "hold"),
            tuple(opt.autostart),
            float(opt.status_period_s or ctl.get("status_period_s", 0.5)),
            opt.stop_when_done,
            channels,
            supervision=ctl.get("supervision"),
            diagnostics_every_ticks=diag_every,
            valve_max_setpoint_pa={
                ch: p.proportional.max_setpoint_gauge_pa for ch, p in valves.items()
            },
        )
    raise ValueError(f"role={role!r} must be one of {ROLES}")


DEA_ROLES: tuple[tuple[str, str], ...] = (
    ("faults", "dea_fault_injector"),
    ("amplifier", "hv_amplifier"),
    ("plant", "dea_plant"),
    ("camera", "bench_camera"),
    ("shape_view", "dea_shape_view"),
    ("controller", "dea_controller"),
)
"""Participant roles of the DEA bench and their node names, in a valid same-tick order."""


def dea_params(cfg: Mapping[str, Any], overrides: Mapping[str, Any] | None = None):
    """DEAGripperParams from the bench's model + calibration files, ``overrides`` (key paths
    of config/dea.yaml) merged on top."""
    from soft_gripper_ros.models.dea_plant import DEAGripperParams, _deep_merge, _read_yaml

    data = _deep_merge(_read_yaml(cfg["model"]), _read_yaml(cfg["calibration"]))
    data.pop("fit", None)
    if overrides:
        data = _deep_merge(data, overrides)
    return DEAGripperParams.from_dict(data)


def _dea(role: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant:
    tick_s = float(cfg["tick_period_s"])
    diag_every = period_ticks(float(cfg.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics")
    fi = fault_input(cfg)
    common = _common(role, "dea", cfg, opt)
    if common is not None:
        return common
    if role == "amplifier":
        from soft_gripper_ros.sim.participants.hv_amplifier import HVAmplifier

        return HVAmplifier(cfg["amplifier"], ("f0", "f1", "f2"), diag_every, fault_input=fi)
    if role == "plant":
        from soft_gripper_ros.models.dea_plant import DEAGripperPlant
        from soft_gripper_ros.sim.participants.dea_plant import (
            DEAPlantParticipant,
            objects_from_config,
        )

        plant_cfg = cfg.get("plant", {})
        return DEAPlantParticipant(
            DEAGripperPlant(dea_params(cfg, opt.model_overrides)),
            objects_from_config(cfg["objects"]),
            period_ticks(float(plant_cfg.get("state_period_s", tick_s)), tick_s, "state_period_s"),
            float(plant_cfg.get("floor_drop_m", 0.05)),
        )
    if role == "camera":
        from soft_gripper_ros.sim.participants.camera import BenchCamera

        cam = dict(cfg["camera"])
        if opt.seed is not None:
            cam["seed"] = int(opt.seed)
        return BenchCamera(cam, tick_s, diag_every, fault_input=fi)
    if role == "controller":
        from soft_gripper_ros.control.sequences import load_sequences
        from soft_gripper_ros.control.voltage_steps import VOLTAGE_STEPS
        from soft_gripper_ros.paths import config_path
        from soft_gripper_ros.sim.participants.dea_controller import DEAController

        ctl = cfg["controller"]
        sequences = load_sequences(
            config_path(opt.sequences_file or ctl["sequences"]), extensions=(VOLTAGE_STEPS,)
        )
        return DEAController(
            sequences,
            opt.cancel_action or ctl.get("cancel_action", "vent"),
            tuple(opt.autostart),
            float(opt.status_period_s or ctl.get("status_period_s", 0.5)),
            opt.stop_when_done,
            tuple(ctl.get("channels", ("hv",))),
            diagnostics_every_ticks=diag_every,
        )
    raise ValueError(f"role={role!r} must be one of {[r for r, _ in DEA_ROLES]}")


VARSTIFF_ROLES: tuple[tuple[str, str], ...] = (
    ("valve_bank", "varstiff_valve_bank"),
    ("vacuum", "vacuum_valve"),
    ("plant", "varstiff_plant"),
    ("sensors", "varstiff_sensors"),
    ("shape_view", "varstiff_shape_view"),
    ("controller", "varstiff_controller"),
)
"""Participant roles of the variable-stiffness bench and their node names, in a valid same-tick
order (the valve bank is the E-Gripper bench's participant under its own node name, so that the
``valve_bank`` executable keeps the E-Gripper's default config)."""


def _varstiff_fields() -> tuple[Any, ...]:
    from soft_gripper_ros.fields import Field

    def f(name: str, default: Any, description: str, **kw: Any) -> Field:
        return Field(name, default, description, **kw)

    period = {"type": float, "unit": "s", "low": 0.0, "high": 60.0, "low_open": True}
    top = (
        f("gripper", "varstiff", "which gripper the file is for", choices=("varstiff",)),
        f("tick_period_s", 0.01, "control period", **{**period, "high": 1.0}),
        f("diagnostics_period_s", 1.0, "period of /diagnostics", **period),
        f("model", "varstiff.yaml", "finger physics (config/ file or path)", type=str),
        f("calibration", "varstiff_calibration.yaml", "fitted parameters", type=str),
        f("actuator_channel", "pa", "valve-bank channel of the actuator", type=str, min_length=1),
        f("vacuum_channel", "vac", "vacuum channel of the cavity", type=str, min_length=1),
        f("valves", {}, "valve bank: default + per channel (devices.valves)", type=dict),
        f("vacuum", {}, "vacuum channel: default + per channel (devices.vacuum)", type=dict),
        f("plant", {}, "plant participant settings", type=dict),
        f("sensors", {}, "pressure transducers: seed, pressure", type=dict),
        f("controller", {}, "controller settings", type=dict),
        f(
            "shape_view",
            None,
            "3-D view (sim/participants/shape_view.py)",
            type=dict,
            optional=True,
        ),
        f("disabled_roles", [], "optional roles left out (shape_view)", type=list, item=str),
    )
    plant = (
        f("state_period_s", 0.01, "period of /varstiff/state", **period),
        f(
            "substep_s",
            None,
            "RK4 substep (none = the model's)",
            optional=True,
            **{**period, "high": 0.01},
        ),
    )
    sensors = (
        f("seed", 1, "seed of the transducers' noise", type=int, low=0, high=2**62),
        f("pressure", {}, "devices.sensors.PressureTransducerConfig", type=dict),
    )
    controller = (
        f("sequences", "varstiff_sequences.yaml", "sequence definitions", type=str),
        f("cancel_action", "vent", "what cancel / a failure does", choices=("hold", "vent")),
        f("status_period_s", 0.5, "status heartbeat period", **period),
        f("max_pressure_kpa", {}, "largest setpoint per channel [kPa gauge]", type=dict),
    )
    return top, plant, sensors, controller


def validate_varstiff_bench(data: Any, file: str) -> dict[str, Any]:
    """Check a variable-stiffness bench file (``gripper: varstiff``): top-level keys and the
    ``plant``, ``sensors``, ``controller`` sections with :mod:`soft_gripper_ros.fields`, the
    ``valves`` / ``vacuum`` / ``sensors.pressure`` device sections with their device classes.

    :returns: the validated top level (defaults filled).
    :raises ConfigError: in the one format ``<file>: <key.path>=<value> must be ...``.
    """
    from soft_gripper_ros.devices.sensors import PressureTransducerConfig
    from soft_gripper_ros.devices.valves import ValveConfigError, load_valve_channels
    from soft_gripper_ros.fields import ConfigError, validate_section
    from soft_gripper_ros.sim.participants.vacuum_valve import vacuum_channels

    top_f, plant_f, sensors_f, ctl_f = _varstiff_fields()
    top = validate_section(top_f, data, file=file, error=ConfigError)
    top["plant"] = validate_section(plant_f, top["plant"], file=file, path="plant")
    top["sensors"] = validate_section(sensors_f, top["sensors"], file=file, path="sensors")
    PressureTransducerConfig.from_dict(
        top["sensors"]["pressure"], file=file, path="sensors.pressure"
    )
    top["controller"] = validate_section(ctl_f, top["controller"], file=file, path="controller")
    try:
        load_valve_channels(top["valves"], (top["actuator_channel"],))
        vacuum_channels(top["vacuum"], (top["vacuum_channel"],))
    except (ValveConfigError, ConfigError) as exc:
        raise ConfigError(f"{file}: {exc}") from None
    return top


def load_varstiff_bench(name: str = "varstiff_bench.yaml") -> dict[str, Any]:
    """The variable-stiffness bench config, validated (:func:`validate_varstiff_bench`), with
    its model, calibration and sequences files resolved (next to it if present there, else in
    config/), as :func:`soft_gripper_ros.sim.config.load_bench_config` does for the others.

    :raises ConfigError: in the one format of :mod:`soft_gripper_ros.fields`.
    """
    from pathlib import Path

    import yaml

    from soft_gripper_ros.fields import ConfigError
    from soft_gripper_ros.paths import config_path

    path = config_path(str(name))
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError.at(str(path), "", None, f"cannot be read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError.at(str(path), "", None, f"is not valid YAML: {exc}") from None
    top = validate_varstiff_bench(data, str(path))
    here = Path(path).parent
    for key in ("model", "calibration"):
        local = here / str(top[key])
        top[key] = str(local if local.is_file() else config_path(str(top[key])))
    seq = here / str(top["controller"]["sequences"])
    if seq.is_file():
        top["controller"]["sequences"] = str(seq)
    return top


def varstiff_params(cfg: Mapping[str, Any], overrides: Mapping[str, Any] | None = None):
    """VarStiffParams from the bench's model + calibration files, ``overrides`` (key paths of
    config/varstiff.yaml) merged on top."""
    from pathlib import Path

    from soft_gripper_ros.calibration.varstiff import _merge, read_yaml
    from soft_gripper_ros.models.varstiff import VarStiffParams

    data = read_yaml(Path(cfg["model"]))
    if len(data) == 1 and isinstance(next(iter(data.values())), Mapping):
        data = next(iter(data.values())).get("ros__parameters", data)
    cal = {k: v for k, v in read_yaml(Path(cfg["calibration"])).items() if k != "fit"}
    data = _merge(data, cal)
    if overrides:
        data = _merge(data, overrides)
    return VarStiffParams.from_dict(data)


def _varstiff(role: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant:
    tick_s = float(cfg["tick_period_s"])
    diag_every = period_ticks(float(cfg.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics")
    actuator = str(cfg.get("actuator_channel", "pa"))
    vacuum = str(cfg.get("vacuum_channel", "vac"))
    view = cfg.get("shape_view") or {}
    if role == "shape_view":
        from soft_gripper_ros.sim.participants.varstiff_plant import varstiff_shape_view_section

        # the bench file's section if it has one, else the plant's view (varstiff_plant.py)
        if "centerlines" not in view:
            params = varstiff_params(cfg, opt.model_overrides)
            view = {**varstiff_shape_view_section(params), **view}
        return _common(role, "varstiff", {**cfg, "shape_view": view}, opt)
    if role == "valve_bank":
        from soft_gripper_ros.sim.participants.valve_bank import ValveBank

        return ValveBank(cfg.get("valves", {}), (actuator,), diag_every)
    if role == "vacuum":
        from soft_gripper_ros.sim.participants.vacuum_valve import VacuumValve

        return VacuumValve(cfg.get("vacuum", {}), (vacuum,), diag_every)
    if role == "plant":
        from soft_gripper_ros.sim.participants.varstiff_plant import (
            CENTERLINE_PERIOD_S,
            VarStiffPlantParticipant,
        )

        plant_cfg = cfg.get("plant", {})
        view_s = float(view.get("period_s", CENTERLINE_PERIOD_S))
        return VarStiffPlantParticipant(
            varstiff_params(cfg, opt.model_overrides),
            actuator,
            vacuum,
            period_ticks(float(plant_cfg.get("state_period_s", tick_s)), tick_s, "state_period_s"),
            plant_cfg.get("substep_s"),
            centerline_every_ticks=period_ticks(view_s, tick_s, "shape_view.period_s"),
        )
    if role == "sensors":
        from soft_gripper_ros.sim.participants.varstiff_plant import VarStiffSensors

        sensors_cfg = dict(cfg.get("sensors", {}))
        if opt.seed is not None:
            sensors_cfg["seed"] = int(opt.seed)
        return VarStiffSensors(sensors_cfg, (actuator, vacuum), diag_every)
    if role == "controller":
        from soft_gripper_ros.control.sequences import load_sequences
        from soft_gripper_ros.control.varstiff_steps import VARSTIFF_STEPS
        from soft_gripper_ros.paths import config_path
        from soft_gripper_ros.sim.participants.varstiff_controller import VarStiffController

        ctl = cfg["controller"]
        sequences = load_sequences(
            config_path(opt.sequences_file or ctl["sequences"]),
            ctl.get("max_pressure_kpa") or None,
            extensions=(VARSTIFF_STEPS,),
            channels=(actuator, vacuum),
        )
        return VarStiffController(
            sequences,
            opt.cancel_action or ctl.get("cancel_action", "vent"),
            tuple(opt.autostart),
            float(opt.status_period_s or ctl.get("status_period_s", 0.5)),
            opt.stop_when_done,
            (actuator, vacuum),
        )
    raise ValueError(f"role={role!r} must be one of {[r for r, _ in VARSTIFF_ROLES]}")


CAVITY_ROLES: tuple[tuple[str, str], ...] = (
    ("valve_bank", "cavity_valves"),
    ("plant", "cavity_plant"),
    ("sensors", "cavity_sensors"),
    ("shape_view", "cavity_shape_view"),
    ("controller", "cavity_controller"),
)
"""Participant roles of the cavity bench (sim/participants/cavity_bench.py) and their node names
(= executables), in a valid same-tick order. The role names are the E-Gripper's, so
``nodes/roles.py`` gives the sensors their ``seed`` and the controller its sequence parameters;
the node names are the bench's own, so the E-Gripper executables keep their default bench file."""


@dataclass(frozen=True)
class GripperSpec:
    """A gripper of the bench.

    :param name: the name users pass (``--gripper``).
    :param description: one line for ``--help``.
    :param bench_config: its bench config file in config/.
    :param build: ``build(role, bench_config_dict, options) -> Participant``.
    :param default_sequences: what the demo runs.
    :param roles: ``(role, node name)`` of every participant, in same-tick order; the node
        name is also the executable (``ros2 run soft_gripper_ros <node name>``).
    """

    name: str
    description: str
    bench_config: str
    build: Callable[[str, Mapping[str, Any], BuildOptions], Participant]
    default_sequences: tuple[str, ...]
    roles: tuple[tuple[str, str], ...] = (
        ("faults", "fault_injector"),
        ("valve_bank", "valve_bank"),
        ("plant", "egripper_plant"),
        ("sensors", "bench_sensors"),
        ("camera", "egripper_camera"),
        ("shape_view", "egripper_shape_view"),
        ("controller", "grasp_controller"),
    )
    validate: Callable[[Any, str], Any] | None = None

    @property
    def node_names(self) -> tuple[str, ...]:
        """Every participant's node name, in same-tick order (the executables)."""
        return tuple(n for _, n in self.roles)

    def active_roles(self, cfg: Mapping[str, Any]) -> tuple[tuple[str, str], ...]:
        """The ``(role, node name)`` a bench with config ``cfg`` runs: every role but the
        optional ones it disables (``disabled_roles``, ``fault_injection: false``)."""
        off = set(disabled_roles(cfg))
        if not fault_input(cfg):
            off.add("faults")
        return tuple((r, n) for r, n in self.roles if r not in off)

    def active_node_names(self, cfg: Mapping[str, Any]) -> tuple[str, ...]:
        """The node names of :meth:`active_roles`."""
        return tuple(n for _, n in self.active_roles(cfg))

    def node_name(self, role: str) -> str:
        """The node name of ``role``. :raises ValueError: naming the gripper's roles."""
        for r, n in self.roles:
            if r == role:
                return n
        raise ValueError(
            f"role={role!r} is not a role of gripper {self.name!r}; roles: "
            f"{[r for r, _ in self.roles]}"
        )


GRIPPERS: dict[str, GripperSpec] = {
    "egripper": GripperSpec(
        "egripper",
        "pneumatic E-Gripper with a jointed endoskeleton (Wu, Li, Guo 2019)",
        "bench.yaml",
        _egripper,
        ("response_time_test", "sphere_grasp_load_test"),
    ),
    "dea": GripperSpec(
        "dea",
        "3-finger dielectric-elastomer gripper, 0-5.4 kV (Ouyang et al. 2022)",
        "dea_bench.yaml",
        _dea,
        ("voltage_sweep", "cube_grasp", "payload_test"),
        DEA_ROLES,
    ),
    "varstiff": GripperSpec(
        "varstiff",
        "fiber-reinforced actuator with a vacuum-jamming module (Zhao et al. 2024)",
        "varstiff_bench.yaml",
        _varstiff,
        ("stiffen_and_hold", "load_test_general", "load_test_vs"),
        VARSTIFF_ROLES,
        validate_varstiff_bench,
    ),
    "cavity": GripperSpec(
        "cavity",
        "inclined-cavity bending actuators 0 / 5 / hybrid 5-2.5 deg (Yu & Fu 2023)",
        "cavity_bench.yaml",
        lambda role, cfg, opt: _cavity_build()(role, cfg, opt),  # lazy: imports the controller
        ("pressure_sweep",),
        CAVITY_ROLES,
        lambda data, file: _cavity_validate()(data, file),
    ),
}


def _cavity_build():
    from soft_gripper_ros.sim.participants.cavity_bench import build_cavity

    return build_cavity


def _cavity_validate():
    from soft_gripper_ros.sim.participants.cavity_bench import validate_cavity_bench

    return validate_cavity_bench


def gripper(name: str) -> GripperSpec:
    """The gripper called ``name``. :raises ValueError: naming the known ones."""
    try:
        return GRIPPERS[name]
    except KeyError:
        raise ValueError(f"gripper={name!r} must be one of {sorted(GRIPPERS)}") from None


def build_participant(
    role: str,
    bench_config: Mapping[str, Any],
    options: BuildOptions | None = None,
    gripper_name: str | None = None,
) -> Participant:
    """One participant of a bench from its config (``bench_config['gripper']`` names the
    gripper, default ``egripper``)."""
    name = gripper_name or str(bench_config.get("gripper", "egripper"))
    return gripper(name).build(role, bench_config, options or BuildOptions())


def gripper_of(bench_config: Mapping[str, Any]) -> GripperSpec:
    """The gripper a bench config is for (``gripper:``, default ``egripper``)."""
    return gripper(str(bench_config.get("gripper", "egripper")))


def build_bench(
    bench_config: Mapping[str, Any],
    options: BuildOptions | None = None,
    roles: Sequence[str] | None = None,
) -> list[Participant]:
    """Every participant of a bench (default: every role of its gripper, in order)."""
    spec = gripper_of(bench_config)
    wanted = roles if roles is not None else [r for r, _ in spec.active_roles(bench_config)]
    return [build_participant(r, bench_config, options) for r in wanted]
