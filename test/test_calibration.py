"""Calibration file and command (soft_gripper_ros/calibration/egripper.py); fast, no ROS."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from soft_gripper_ros.calibration.egripper import (
    FORCE_SEQUENCE,
    MU_BOUNDS,
    MU_KINETIC_RATIO,
    RESPONSE_SEQUENCE,
    CalibratedValues,
    CalibrationError,
    Targets,
    dump_calibration,
    load_calibration,
    model_overrides,
    nominal_model,
    values_from_file,
)
from soft_gripper_ros.control.sequences import load_sequences
from soft_gripper_ros.devices.valves import load_valve_channels
from soft_gripper_ros.models.egripper import EGripperParams, deep_merge
from soft_gripper_ros.sim.bench import Bench
from soft_gripper_ros.sim.config import load_bench_config

ROOT = Path(__file__).resolve().parents[1]
CALIBRATION = ROOT / "config" / "egripper_calibration.yaml"
PAPER = "001_48d883bd2c40a80c.txt"


@pytest.fixture(scope="module")
def calibration() -> dict:
    return load_calibration(CALIBRATION)


def test_file_parses_and_its_fit_section_names_the_targets(calibration: dict) -> None:
    fit = calibration["fit"]
    assert fit["paper"] == PAPER
    assert fit["command"].startswith("soft-gripper calibrate")
    assert "Table 2" in fit["response_time"]["target"]
    assert fit["response_time"]["paper_s"] == [0.066, 0.138, 0.192, 0.277, 0.321]
    assert len(fit["response_time"]["relative_residuals"]) == 5
    assert "Sec. 4.3.1" in fit["gripping_force"]["target"]
    assert fit["gripping_force"]["paper_n"] == 35.0
    assert "least_squares" in fit["response_time"]["optimizer"]
    assert "brentq" in fit["gripping_force"]["optimizer"]
    # only the fitted key paths besides the record
    assert set(calibration) == {"segments", "valves", "mechanics", "fit"}
    assert set(calibration["valves"]) == {"p1", "p2", "p3"}
    assert set(calibration["mechanics"]) <= {"mu_static", "mu_kinetic", "palm_pad_offset_m"}
    assert {"mu_static", "mu_kinetic"} <= set(calibration["mechanics"])
    # the damping ratio is held (not fitted) and recorded as such
    assert "damping" in " ".join(fit["response_time"]["held"])


def test_file_merges_into_the_model(calibration: dict) -> None:
    params = EGripperParams.from_yaml(ROOT / "config" / "egripper.yaml", calibration)
    assert params.mechanics.mu_static == pytest.approx(calibration["mechanics"]["mu_static"])
    channels = load_valve_channels(
        deep_merge(nominal_model()["valves"], calibration["valves"]), ("p1", "p2", "p3", "load")
    )
    for ch in ("p1", "p2", "p3"):
        assert channels[ch].proportional.main_conductance_m3_s_pa == pytest.approx(
            calibration["valves"][ch]["proportional"]["sonic_conductance_m3_s_pa"]
        )
    for index, key in enumerate(("s1", "s2", "s3")):
        seg = params.segments[index]
        assert seg.damping_nm_s_rad == pytest.approx(
            calibration["segments"][key]["damping_nm_s_rad"]
        )


def test_mu_stays_in_its_physical_bound(calibration: dict) -> None:
    mu = calibration["mechanics"]["mu_static"]
    assert MU_BOUNDS[0] <= mu <= MU_BOUNDS[1] <= 1.0
    assert calibration["mechanics"]["mu_kinetic"] == pytest.approx(MU_KINETIC_RATIO * mu)


def test_one_scale_factor_per_quantity(calibration: dict) -> None:
    values = values_from_file(calibration, nominal_model())
    assert values.conductance_scale == pytest.approx(
        calibration["fit"]["response_time"]["conductance_scale"], rel=1e-5
    )
    assert values.damping_scale == pytest.approx(
        calibration["fit"]["response_time"]["damping_scale"], rel=1e-5
    )
    broken = yaml.safe_load(yaml.safe_dump(calibration))
    broken["valves"]["p2"]["proportional"]["sonic_conductance_m3_s_pa"] *= 2.0
    with pytest.raises(CalibrationError, match="scale factors"):
        values_from_file(broken, nominal_model())


def test_yaml_writer_round_trips(tmp_path: Path, calibration: dict) -> None:
    text = dump_calibration(calibration)
    assert text.startswith("# Calibrated parameters")
    path = tmp_path / "cal.yaml"
    path.write_text(text, encoding="utf-8")
    back = load_calibration(path)
    assert back == calibration
    tiny = {"segments": {"s1": {"inlet_area_m2": 2.0e-7}}}
    assert yaml.safe_load(dump_calibration(tiny)) == tiny  # "2.0e-07" read back as a float


def test_missing_file_names_the_command(tmp_path: Path) -> None:
    with pytest.raises(CalibrationError, match="soft-gripper calibrate"):
        load_calibration(tmp_path / "none.yaml")


def test_values_are_validated() -> None:
    with pytest.raises(CalibrationError, match=r"mu_static=1.5 must be in \[0.2, 1\]"):
        CalibratedValues(mu_static=1.5)
    with pytest.raises(CalibrationError, match="conductance_scale=0"):
        CalibratedValues(conductance_scale=0.0)


def test_targets_and_sequences_exist() -> None:
    targets = Targets.from_reference()
    assert targets.pressures_kpa == (30.0, 60.0, 90.0, 120.0, 150.0)
    assert targets.force_n == 35.0
    sequences = load_sequences(ROOT / "config" / "sequences.yaml")
    assert {RESPONSE_SEQUENCE, FORCE_SEQUENCE} <= set(sequences)
    points = [s for s in sequences[FORCE_SEQUENCE].steps if type(s).__name__ == "LoadTestPointStep"]
    assert [p.pressure_pa for p in points] == [150.0e3]


def test_bench_reproduces_a_response_time_point(tmp_path: Path, calibration: dict) -> None:
    """The calibrated bench (free finger, 001 Fig. 11) gives the fitted 30 kPa point back.

    One pressure of response_time_test only (a copy of its steps), to keep the test fast. The
    tolerance is the fit's own residual at that point plus 2 ms (one lockstep tick) of margin.
    """
    fit = calibration["fit"]["response_time"]
    index = fit["pressures_kpa"].index(30.0)
    model_s = fit["model_s"][index]
    sequences = tmp_path / "sequences.yaml"
    sequences.write_text(
        yaml.safe_dump(
            {
                "sequences": {
                    "rt30": {
                        "description": "response_time_test at 30 kPa only",
                        "steps": [
                            {"kind": "release", "channels": ["p1", "p2", "p3", "load"]},
                            {"kind": "hold", "duration_s": 0.2},
                            {
                                "kind": "measure_response_time",
                                "channels": ["p1", "p2", "p3"],
                                "pressure_kpa": 30,
                                "settle_s": 0.15,
                                "hold_s": 0.6,
                                "vent_s": 0.2,
                                "laser": "fingertip",
                            },
                        ],
                    }
                }
            }
        ),
        encoding="utf-8",
    )
    config = load_bench_config()
    config["controller"]["sequences"] = str(sequences)
    values = values_from_file(calibration, nominal_model())
    bench = Bench(
        config=config,
        model_overrides=model_overrides(values, nominal_model(), object_mounted=False),
        autostart=["rt30"],
    )
    rows = [r for r in bench.run(max_sim_time_s=5.0).results if r.quantity == "response_time"]
    assert len(rows) == 1 and math.isfinite(rows[0].value)
    assert rows[0].value == pytest.approx(model_s, abs=2.0e-3)
    paper_s = fit["paper_s"][index]
    assert abs(rows[0].value / paper_s - 1.0) <= abs(fit["relative_residuals"][index]) + 0.03
