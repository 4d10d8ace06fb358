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

ROLES: tuple[str, ...] = ("valve_bank", "plant", "sensors", "controller")
"""Participant roles of the E-Gripper bench, in a valid same-tick order."""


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


def _egripper(role: str, cfg: Mapping[str, Any], opt: BuildOptions) -> Participant:
    from soft_gripper_ros.sim.config import model_config, plant_params

    tick_s = float(cfg["tick_period_s"])
    diag_every = period_ticks(float(cfg.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics")
    channels = tuple(cfg["channels"])
    if role == "valve_bank":
        from soft_gripper_ros.sim.participants.valve_bank import ValveBank

        model = model_config(cfg)
        if opt.model_overrides:
            from soft_gripper_ros.models.egripper import deep_merge

            model = deep_merge(model, opt.model_overrides)
        return ValveBank(model["valves"], channels, diag_every)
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
        )
    if role == "sensors":
        from soft_gripper_ros.sim.participants.bench_sensors import BenchSensors

        sensors_cfg = dict(cfg["sensors"])
        if opt.seed is not None:
            sensors_cfg["seed"] = int(opt.seed)
        return BenchSensors(sensors_cfg, channels, diag_every)
    if role == "controller":
        from soft_gripper_ros.control.sequences import load_sequences
        from soft_gripper_ros.paths import config_path
        from soft_gripper_ros.sim.participants.grasp_controller import GraspController

        ctl = cfg["controller"]
        sequences = load_sequences(config_path(opt.sequences_file or ctl["sequences"]))
        return GraspController(
            sequences,
            opt.cancel_action or ctl.get("cancel_action", "hold"),
            tuple(opt.autostart),
            float(opt.status_period_s or ctl.get("status_period_s", 0.5)),
            opt.stop_when_done,
            channels,
        )
    raise ValueError(f"role={role!r} must be one of {ROLES}")


DEA_ROLES: tuple[tuple[str, str], ...] = (
    ("amplifier", "hv_amplifier"),
    ("plant", "dea_plant"),
    ("camera", "bench_camera"),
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
    if role == "amplifier":
        from soft_gripper_ros.sim.participants.hv_amplifier import HVAmplifier

        return HVAmplifier(cfg["amplifier"], ("f0", "f1", "f2"), diag_every)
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
        return BenchCamera(cam, tick_s, diag_every)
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
        )
    raise ValueError(f"role={role!r} must be one of {[r for r, _ in DEA_ROLES]}")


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
        ("valve_bank", "valve_bank"),
        ("plant", "egripper_plant"),
        ("sensors", "bench_sensors"),
        ("controller", "grasp_controller"),
    )

    @property
    def node_names(self) -> tuple[str, ...]:
        """The participants' node names, in same-tick order."""
        return tuple(n for _, n in self.roles)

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
}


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
    wanted = roles if roles is not None else [r for r, _ in spec.roles]
    return [build_participant(r, bench_config, options) for r in wanted]
