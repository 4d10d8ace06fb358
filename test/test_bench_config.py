"""Validation of the bench file (soft_gripper_ros.sim.config) in the one error format."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from soft_gripper_ros.devices.sensors import DeviceConfigError
from soft_gripper_ros.fields import ConfigError as AnyConfigError
from soft_gripper_ros.sim.config import REQUIRED_SECTIONS, ConfigError, load_bench_config

ROOT = Path(__file__).resolve().parents[1]
RESOURCES = ROOT / "test" / "resources"


def write_bench(tmp_path: Path, **changes: Any) -> Path:
    """config/bench.yaml with top-level ``changes`` (None deletes a key), next to its files."""
    data = yaml.safe_load((ROOT / "config" / "bench.yaml").read_text(encoding="utf-8"))
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    for key in ("model", "calibration"):
        data[key] = str(ROOT / "config" / data[key])
    path = tmp_path / "bench.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_shipped_bench_is_valid_and_unchanged_by_validation() -> None:
    bench = load_bench_config()
    raw = yaml.safe_load((ROOT / "config" / "bench.yaml").read_text(encoding="utf-8"))
    assert set(REQUIRED_SECTIONS) <= set(bench)
    assert bench["channels"] == raw["channels"] and bench["sensors"] == raw["sensors"]
    assert Path(bench["model"]).is_file()


def test_invalid_fixture_names_file_key_path_value_range_unit() -> None:
    path = RESOURCES / "invalid_bench_sensors.yaml"
    with pytest.raises(DeviceConfigError) as info:
        load_bench_config(path)
    assert str(info.value) == (
        f"{path}: sensors.laser_object.rate_hz=0.0 must be in (0, 1e+06] (Hz): sample rate"
    )
    assert isinstance(info.value, AnyConfigError) and isinstance(info.value, ValueError)
    assert info.value.path == "sensors.laser_object.rate_hz" and info.value.value == 0.0


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"tick_period_s": 0.5},
            "tick_period_s=0.5 must be in [1e-05, 0.1] (s): lockstep tick; every hop between "
            "nodes costs one tick",
        ),
        (
            {"tick_period_s": None},
            "tick_period_s must be given (s): lockstep tick; every hop between nodes costs "
            "one tick",
        ),
        (
            {"tick": 0.01},
            "tick=0.01 is an unknown key; allowed: calibration, camera_config, chamber_channels, ",
        ),
        (
            {"chamber_channels": ["p1", "p9"]},
            "chamber_channels=['p1', 'p9'] must be a non-empty list of strings from "
            "{'p1', 'p2', 'p3', 'load'}",
        ),
        (
            {"plant": {"state_period_ticks": 5}},
            "plant.state_period_ticks=5 is an unknown key; allowed: markers_period_s, "
            "state_period_s, truth_period_s",
        ),
        (
            {"plant": {"state_period_s": -1}},
            "plant.state_period_s=-1 must be in (0, 3600] (s): chamber pressure topic period",
        ),
        (
            {"controller": {"sequences": "sequences.yaml", "cancel_action": "drop"}},
            "controller.cancel_action='drop' must be one of {'hold', 'vent'}: what `cancel` does",
        ),
        ({"sensors": {"camera": {}}}, "sensors.camera={} is an unknown key; allowed: laser_"),
        (
            {"sensors": {"tension": {"capacity_n": 10.0, "overload_limit_n": 5.0}}},
            "sensors.tension.overload_limit_n=5.0 must be in [10, 1e+06] (N): true force",
        ),
        ({"diagnostics_period_s": "1s"}, "diagnostics_period_s='1s' must be a number in [0.001"),
    ],
)
def test_bench_errors_have_the_one_format(tmp_path: Path, changes: dict, message: str) -> None:
    path = write_bench(tmp_path, **changes)
    with pytest.raises(AnyConfigError) as info:
        load_bench_config(path)
    assert str(info.value).startswith(f"{path}: {message}"), str(info.value)


def test_unreadable_files_are_config_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not found"):
        load_bench_config(tmp_path / "missing.yaml")
    bad = tmp_path / "list.yaml"
    bad.write_text("[1, 2]\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="must hold a mapping"):
        load_bench_config(bad)
