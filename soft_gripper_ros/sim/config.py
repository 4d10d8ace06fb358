"""The bench configuration file (config/bench.yaml): devices, plant, sequences, tick.

Node-level ROS parameters (names, periods, file names) live in config/nodes.yaml and are loaded
with ``--ros-args --params-file``; the nested per-device and per-model parameters live here,
referenced by each node's ``bench_config`` parameter. :func:`load_bench_config` validates the
file's top-level keys and its ``plant``, ``controller`` and ``sensors`` sections (the device
sections with the device config classes) with :mod:`soft_gripper_ros.fields`: every error has
the one format ``<file>: <key.path>=<value> must be ... (<unit>): <description>``. The model and
calibration files are validated by the model classes when the plant is built.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml

from soft_gripper_ros.devices.sensors import (
    LaserDisplacementConfig,
    PressureTransducerConfig,
    TensionSensorConfig,
)
from soft_gripper_ros.fields import (
    NO_VALUE,
    REQUIRED,
    Field,
    Section,
    join_path,
    validate_section,
)
from soft_gripper_ros.fields import ConfigError as BaseConfigError
from soft_gripper_ros.names import LASERS, TENSION_SENSOR
from soft_gripper_ros.paths import config_path


class ConfigError(BaseConfigError):
    """A configuration file is missing, unreadable, lacks a section or holds an invalid value."""


PERIOD: dict[str, Any] = {"type": float, "unit": "s", "low": 0.0, "high": 3600.0, "low_open": True}
"""Field options of a period in simulated seconds, (0, 3600] s."""

BENCH_FIELDS: tuple[Field, ...] = (
    Field(
        "gripper",
        "egripper",
        "gripper whose participants the bench builds (sim/participants/grippers.py)",
    ),
    Field(
        "tick_period_s",
        REQUIRED,
        "lockstep tick; every hop between nodes costs one tick",
        type=float,
        unit="s",
        low=1e-5,
        high=0.1,
    ),
    Field(
        "diagnostics_period_s",
        None,
        "period of the devices' /diagnostics statuses (default 1 s)",
        type=float,
        unit="s",
        low=0.001,
        high=3600.0,
        optional=True,
    ),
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
        "model", REQUIRED, "plant physics + valves file (config/ or next to this file)", type=str
    ),
    Field("calibration", REQUIRED, "fitted parameters merged on the model", type=str),
    Field(
        "chamber_channels",
        REQUIRED,
        "valve channel of each chamber, in the plant's chamber order",
        type=list,
        item=str,
        min_length=1,
    ),
    Field("plant", REQUIRED, "plant participant settings", type=dict),
    Field("sensors", REQUIRED, "bench sensors: seed and one section per device", type=dict),
    Field("controller", REQUIRED, "grasp controller settings", type=dict),
    Field("camera_config", "egripper_camera.yaml", "bench camera section file", type=str),
    Field("shape_view", None, "3-D view overrides (period_s, ...)", type=dict, optional=True),
)
"""Top-level keys of a bench file (config/bench.yaml)."""

COMMON_BENCH_FIELDS: tuple[Field, ...] = (
    Field("fault_injection", True, "run the fault injector (faults role)", type=bool),
    Field("fault_seed", 0, "seed of the faults' random parts", type=int, low=0, high=2**62),
    Field(
        "fault_period_s",
        None,
        "the fault injector's step period (default one tick): users' fault commands take "
        "effect at its next step; scheduled faults show from their start in any case",
        type=float,
        unit="s",
        low=1e-5,
        high=3600.0,
        optional=True,
    ),
    Field("faults", [], "scheduled faults (sim/participants/faults.py)", type=list),
    Field(
        "disabled_roles",
        [],
        "optional roles left out: faults, camera, shape_view",
        type=list,
        item=str,
        unique=True,
    ),
)
"""Keys every gripper's bench file may have (checked in detail by the fault injector and
grippers.disabled_roles)."""

BENCH_FIELDS = BENCH_FIELDS + COMMON_BENCH_FIELDS

REQUIRED_SECTIONS: tuple[str, ...] = tuple(f.name for f in BENCH_FIELDS if f.default is REQUIRED)
"""Top-level keys every bench file must have."""

PLANT_FIELDS: tuple[Field, ...] = (
    Field("state_period_s", None, "chamber pressure topic period", optional=True, **PERIOD),
    Field(
        "truth_period_s",
        None,
        "contact, fingertips, object pose and load line topics period",
        optional=True,
        **PERIOD,
    ),
    Field("markers_period_s", None, "marker (camera-like) topic period", optional=True, **PERIOD),
)
"""Keys of the ``plant:`` section."""

CONTROLLER_FIELDS: tuple[Field, ...] = (
    Field("sequences", REQUIRED, "sequence definitions (config/ or next to this file)", type=str),
    Field("cancel_action", "hold", "what `cancel` does", choices=("hold", "vent")),
    Field("status_period_s", None, "status heartbeat period", optional=True, **PERIOD),
    Field("supervision", {}, "bench-fault detection (control/supervision.py)", type=dict),
)
"""Keys of the ``controller:`` section."""

SENSOR_SECTIONS: dict[str, type[Section]] = {
    "pressure": PressureTransducerConfig,
    **{f"laser_{name}": LaserDisplacementConfig for name in LASERS},
    TENSION_SENSOR: TensionSensorConfig,
}
"""Device sections of ``sensors:`` and the config class validating each (``pressure`` applies
to every channel's transducer)."""

SENSORS_FIELDS: tuple[Field, ...] = (
    Field("seed", 0, "seed of every sensor's noise generator", low=0, high=2**62),
    *(
        Field(name, {}, f"{cls.__name__} fields", type=dict)
        for name, cls in SENSOR_SECTIONS.items()
    ),
)
"""Keys of the ``sensors:`` section."""


DEA_BENCH_FIELDS: tuple[Field, ...] = (
    *(f for f in BENCH_FIELDS if f.name in ("gripper", "tick_period_s", "diagnostics_period_s")),
    Field("model", REQUIRED, "DEA plant physics file (config/ or next to this file)", type=str),
    Field("calibration", REQUIRED, "fitted parameters merged on the model", type=str),
    Field("amplifier", REQUIRED, "HV amplifier rack (sim/participants/hv_amplifier.py)", type=dict),
    Field("plant", {}, "DEA plant participant settings", type=dict),
    Field("objects", REQUIRED, "test objects by name (sim/participants/dea_plant.py)", type=dict),
    Field("camera", REQUIRED, "bench camera (sim/participants/camera.py)", type=dict),
    Field("controller", REQUIRED, "grasp controller settings", type=dict),
    Field("shape_view", None, "3-D view overrides (period_s, ...)", type=dict, optional=True),
    *COMMON_BENCH_FIELDS,
)
"""Top-level keys of a DEA bench file (config/dea_bench.yaml, ``gripper: dea``)."""

DEA_AMPLIFIER_FIELDS: tuple[Field, ...] = (
    Field(
        "channels",
        ["hv"],
        "amplifier output channels",
        type=list,
        item=str,
        min_length=1,
        unique=True,
    ),
    Field(
        "finger_channels", REQUIRED, "channel feeding each finger", type=list, item=str, length=3
    ),
    Field(
        "control_full_scale_v",
        5.0,
        "analogue control input at full output",
        type=float,
        unit="V",
        low=0.0,
        high=100.0,
        low_open=True,
    ),
    Field(
        "ripple_fraction_pp",
        0.0,
        "switching ripple, peak-peak fraction of the output",
        type=float,
        low=0.0,
        high=0.5,
        high_open=True,
    ),
    Field("segments_per_tick", 10, "voltage segments per tick", type=int, low=1, high=1000),
    Field(
        "overcurrent_trip_s",
        1.0,
        "current limit active this long = short",
        type=float,
        unit="s",
        low=0.0,
        high=3600.0,
        low_open=True,
    ),
    Field("seed", 0, "ripple generator seed", type=int, low=0, high=2**62),
    Field("device", {}, "HighVoltageAmplifierConfig fields", type=dict),
)
"""Keys of the ``amplifier:`` section of a DEA bench."""

DEA_PLANT_FIELDS: tuple[Field, ...] = (
    Field("state_period_s", None, "/dea/state period", optional=True, **PERIOD),
    Field(
        "floor_drop_m",
        0.05,
        "how far below the fingertips a dropped object lies",
        type=float,
        unit="m",
        low=0.0,
        high=10.0,
    ),
)
"""Keys of the ``plant:`` section of a DEA bench."""


def _camera_fields() -> tuple[Field, ...]:
    from soft_gripper_ros.sim.participants.camera import CAMERA_FIELDS

    return CAMERA_FIELDS


DEA_CONTROLLER_FIELDS: tuple[Field, ...] = (
    *CONTROLLER_FIELDS,
    Field(
        "channels",
        ["hv"],
        "amplifier channels the sequences command",
        type=list,
        item=str,
        min_length=1,
        unique=True,
    ),
)
"""Keys of the ``controller:`` section of a DEA bench."""


def validate_dea_bench(data: Mapping[str, Any], file: str) -> None:
    """Check a DEA bench file (``gripper: dea``) against :data:`DEA_BENCH_FIELDS` and its
    sections, the device sections with the device config classes.

    :raises ConfigError: in the one format of :mod:`soft_gripper_ros.fields`.
    """
    from soft_gripper_ros.devices.camera import MarkerCameraConfig
    from soft_gripper_ros.devices.hv_amplifier import HighVoltageAmplifierConfig

    top = validate_section(DEA_BENCH_FIELDS, data, file=file, error=ConfigError)
    amp = validate_section(
        DEA_AMPLIFIER_FIELDS, top["amplifier"], file=file, path="amplifier", error=ConfigError
    )
    for i, ch in enumerate(amp["finger_channels"]):
        if ch not in amp["channels"]:
            raise ConfigError.at(
                file, f"amplifier.finger_channels[{i}]", ch, f"must be one of {amp['channels']}"
            )
    HighVoltageAmplifierConfig.from_dict(amp["device"], file=file, path="amplifier.device")
    validate_section(DEA_PLANT_FIELDS, top["plant"], file=file, path="plant", error=ConfigError)
    cam = validate_section(
        _camera_fields(), top["camera"], file=file, path="camera", error=ConfigError
    )
    MarkerCameraConfig.from_dict(cam["device"], file=file, path="camera.device")
    validate_section(
        DEA_CONTROLLER_FIELDS, top["controller"], file=file, path="controller", error=ConfigError
    )
    from soft_gripper_ros.sim.participants.camera import chains_from_config
    from soft_gripper_ros.sim.participants.dea_plant import objects_from_config

    for key, check in (("objects", objects_from_config), ("camera.chains", chains_from_config)):
        value = top["objects"] if key == "objects" else cam["chains"]
        try:
            check(value)
        except (ValueError, KeyError, TypeError) as exc:
            raise ConfigError.at(file, key, NO_VALUE, f"must be valid ({exc})") from None


def validate_bench(data: Mapping[str, Any], file: str) -> None:
    """Check a bench file's content against :data:`BENCH_FIELDS` and its sections.

    :param data: the parsed file.
    :param file: its name, for the messages.
    :raises ConfigError: (a device section: the device's ``DeviceConfigError``) in the one
        format ``<file>: <key.path>=<value> must be ... (<unit>): <description>``.
    """
    if isinstance(data, Mapping) and data.get("gripper") == "dea":
        validate_dea_bench(data, file)
        return
    if isinstance(data, Mapping) and data.get("gripper") not in (None, "egripper"):
        from soft_gripper_ros.sim.participants.grippers import gripper

        spec = gripper(str(data.get("gripper")))
        if spec.validate is None:
            raise ConfigError(f"{file}: gripper={spec.name!r} has no bench-file validator")
        spec.validate(data, file)
        return
    top = validate_section(BENCH_FIELDS, data, file=file, error=ConfigError)
    chambers = next(f for f in BENCH_FIELDS if f.name == "chamber_channels")
    dataclasses.replace(chambers, choices=top["channels"]).check(
        data["chamber_channels"], file=file, error=ConfigError
    )
    validate_section(PLANT_FIELDS, data["plant"], file=file, path="plant", error=ConfigError)
    validate_section(
        CONTROLLER_FIELDS, data["controller"], file=file, path="controller", error=ConfigError
    )
    sensors = validate_section(
        SENSORS_FIELDS, data["sensors"], file=file, path="sensors", error=ConfigError
    )
    for name, cls in SENSOR_SECTIONS.items():
        cls.from_dict(sensors[name], file=file, path=join_path("sensors", name))


def read_yaml(name: str | Path) -> dict[str, Any]:
    """Load a YAML mapping from config/ (or a path).

    :raises ConfigError: when the file is missing or not a mapping.
    """
    path = config_path(str(name))
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except FileNotFoundError:
        raise ConfigError(f"config file {str(path)!r} not found") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {str(path)!r} is not valid YAML: {exc}") from None
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"config file {str(path)!r} must hold a mapping, got {type(data).__name__}"
        )
    return dict(data)


@lru_cache(maxsize=8)
def _load_cached(path: str) -> dict[str, Any]:
    data = read_yaml(path)
    validate_bench(data, path)
    # files named by the bench config: next to it if present there, else in config/
    here = Path(path).parent
    for key in ("model", "calibration"):
        local = here / str(data[key])
        data[key] = str(local if local.is_file() else config_path(str(data[key])))
    sequences = data["controller"].get("sequences")
    if sequences and (here / str(sequences)).is_file():
        data["controller"]["sequences"] = str(here / str(sequences))
    return data


def load_bench_config(name: str | Path = "bench.yaml") -> dict[str, Any]:
    """The bench configuration (a fresh copy of the cached parse)."""
    import copy

    return copy.deepcopy(_load_cached(str(config_path(str(name)))))


def model_config(bench: Mapping[str, Any]) -> dict[str, Any]:
    """The model file merged with the calibration file (missing calibration = none yet)."""
    from soft_gripper_ros.models.egripper import deep_merge

    model = read_yaml(bench["model"])
    try:
        calibration = read_yaml(bench["calibration"])
    except ConfigError as exc:
        if "not found" not in str(exc):
            raise
        calibration = {}
    calibration = {k: v for k, v in calibration.items() if k != "fit"}
    return deep_merge(model, calibration)


def plant_params(bench: Mapping[str, Any]):
    """EGripperParams from the bench's model + calibration files."""
    from soft_gripper_ros.models.egripper import EGripperParams

    data = {k: v for k, v in model_config(bench).items() if k != "valves"}
    return EGripperParams.from_dict(data)
