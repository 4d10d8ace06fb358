"""The bench configuration file (config/bench.yaml): devices, plant, sequences, tick.

Node-level ROS parameters (names, periods, file names) live in config/nodes.yaml and are loaded
with ``--ros-args --params-file``; the nested per-device and per-model parameters live here,
referenced by each node's ``bench_config`` parameter and validated by the device/model config
classes (every error names the field, the value and the allowed range).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml

from soft_gripper_ros.paths import config_path


class ConfigError(ValueError):
    """A configuration file is missing, unreadable or lacks a section."""


REQUIRED_SECTIONS = (
    "tick_period_s",
    "channels",
    "model",
    "calibration",
    "chamber_channels",
    "plant",
    "sensors",
    "controller",
)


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
    missing = [k for k in REQUIRED_SECTIONS if k not in data]
    if missing:
        raise ConfigError(f"bench config {path!r} lacks sections {missing}")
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
