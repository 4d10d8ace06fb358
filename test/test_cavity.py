"""Inclined-cavity actuator reduced-order model (003_d32e3da1edaa47ab.txt); fast, no ROS."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from soft_gripper_ros.calibration import cavity as cal
from soft_gripper_ros.models.cavity import (
    DESIGNS,
    SWEEP_PRESSURES_PA,
    CavityActuator,
    CavityPlant,
    params_from_config,
    with_coefficients,
)
from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.integrators import integrate_rk4

ROOT = Path(__file__).resolve().parents[1]
ACTUATORS = {d: CavityActuator(cal.load_design(d)) for d in DESIGNS}


@pytest.mark.parametrize("design", DESIGNS)
def test_calibration_points_within_5_percent(design: str) -> None:
    act = ACTUATORS[design]
    for p, ref in zip(cal.TARGET_PRESSURES_PA, cal.TARGETS_DEG[design], strict=True):
        assert math.degrees(act.bend_angle_rad(p)) == pytest.approx(
            ref, rel=cal.CALIBRATION_TOLERANCE
        )


def test_deg0_at_8kpa_prediction_within_10_percent_of_fem() -> None:
    theta = math.degrees(ACTUATORS["deg0"].bend_angle_rad(8e3))
    assert theta == pytest.approx(cal.PREDICTION_8KPA_FEM_DEG, rel=cal.PREDICTION_TOLERANCE)


def test_deg0_saturates_more_than_deg5() -> None:
    r0 = cal.saturation_ratio(ACTUATORS["deg0"])
    assert r0 < 0.3  # 14 -> 16 kPa slope under a third of the 4 -> 6 kPa one
    assert r0 < cal.saturation_ratio(ACTUATORS["deg5"])
    assert ACTUATORS["deg0"].in_contact(14e3).all()


def test_inclination_enters_geometry() -> None:
    g = ACTUATORS["deg5"].params.geometry
    assert g.top_unit_gap_m(math.radians(5)) > g.unit_gap_m > g.bottom_unit_gap_m(math.radians(5))
    assert g.top_air_gap_m(math.radians(5)) < g.air_gap_m
    hybrid = ACTUATORS["hybrid"].params.design.tilts_deg
    assert set(hybrid) == {5.0, 2.5} and hybrid[0] == 5.0
    assert all(t == 0.0 for t in ACTUATORS["deg0"].params.design.tilts_deg)


def test_angles_increase_with_pressure_for_every_design() -> None:
    for act in ACTUATORS.values():
        rows = act.sweep(SWEEP_PRESSURES_PA)
        angles = [r["angle_rad"] for r in rows]
        assert angles == sorted(angles)
        assert all(r["lateral_m"] > 0 and r["longitudinal_m"] > 0 for r in rows)


def test_tip_displacement_is_a_circular_arc_for_uniform_bend() -> None:
    act = ACTUATORS["deg0"]
    g = act.params.geometry
    n = g.n_units
    theta = 1.2
    lateral, longitudinal = act.tip_displacement_m(np.full(n, theta / n))
    assert lateral > 0 and longitudinal > 0
    # straight: no displacement
    assert act.tip_displacement_m(np.zeros(n)) == pytest.approx((0.0, 0.0), abs=1e-12)
    # arc length is conserved: tip distance from the start <= L
    z = g.length_m - longitudinal
    assert math.hypot(z, lateral) < g.length_m


def test_plant_pressure_sweep_in_time() -> None:
    plant = CavityPlant(cal.load_design("deg0"))
    settled = []
    for kpa in range(4, 17, 2):
        plant.set_input(kpa * 1e3)
        for _ in range(40):
            plant.step(0.02)
        settled.append(plant.outputs())
    for out, kpa in zip(settled, range(4, 17, 2), strict=True):
        assert out["pressure_pa"] == pytest.approx(kpa * 1e3, rel=1e-3)
        assert out["angle_rad"] == pytest.approx(plant.equilibrium(kpa * 1e3), rel=2e-3)
    assert out["lateral_m"] > settled[0]["lateral_m"]


def test_validation_rows_hold_their_tolerances() -> None:
    rows = cal.validation_rows()
    keys = {"paper", "quantity", "paper_value", "value", "unit", "error", "tolerance", "role"}
    roles = {r["role"] for r in rows}
    assert roles == {"calibration", "prediction", "reported"}
    for row in rows:
        assert set(row) == keys
        if row["tolerance"] is not None:
            assert abs(row["error"]) <= row["tolerance"], row


def test_invalid_config_names_key_path() -> None:
    data = yaml.safe_load((ROOT / "config" / "cavity.yaml").read_text())
    data["/cavity_plant"]["ros__parameters"]["geometry"]["wall_m"] = -1.0
    with pytest.raises(ModelError, match=r"geometry\.wall_m=-1\.0 must be in \(0, 0\.02\]"):
        params_from_config(data, "deg0")
    with pytest.raises(ModelError, match="design='deg7'"):
        params_from_config(data, "deg7")


def test_committed_calibration_equals_recalibration(tmp_path: Path) -> None:
    committed = ROOT / "config" / "cavity_calibration.yaml"
    assert cal.main(["--check", "--output", str(committed)]) == 0
    fit = yaml.safe_load(committed.read_text())["fit"]
    assert "4 kPa and 16 kPa" in fit["target"]


def test_plant_bending_response_is_the_damped_oscillator() -> None:
    """With the chamber pressure held, derivatives() is the closed-form 2nd-order step."""
    params = cal.load_design("deg0")
    plant = CavityPlant(params)
    p = 8e3
    target = plant.equilibrium(p)

    def bending_only(t: float, x: np.ndarray) -> np.ndarray:
        dx = plant.derivatives(t, x, p)
        dx[0] = 0.0  # pressure held at the line value
        return dx

    wn = 2 * math.pi * params.dynamics.natural_frequency_hz
    zeta = params.dynamics.damping_ratio
    wd = wn * math.sqrt(1 - zeta**2)
    x = np.array([101325.0 + p, 0.0, 0.0])
    for k in range(1, 11):
        x = integrate_rk4(bending_only, 0.02 * (k - 1), x, 0.02, 1e-3)
        t = 0.02 * k
        closed = target * (
            1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta * wn / wd * math.sin(wd * t))
        )
        assert x[1] == pytest.approx(closed, rel=1e-6, abs=1e-9)


def test_fillet_size_does_not_change_the_fitted_curve() -> None:
    """Only k_c / (theta_full - theta_on) matters in 4-16 kPa: the 8 kPa prediction is robust."""
    base = cal.load_design("deg0", use_calibration=False)
    predictions = []
    for fillet in (2.0e-3, 3.5e-3, 7.0e-3):
        params = replace(base, geometry=replace(base.geometry, fillet_radius_m=fillet))
        rec = cal.fit_design(params, "deg0")
        act = CavityActuator(
            with_coefficients(params, rec["strain_length_factor"], rec["contact_stiffness_nm_rad"])
        )
        predictions.append(math.degrees(act.bend_angle_rad(8e3)))
    assert max(predictions) - min(predictions) < 0.5


def test_centerline_preserves_length_and_ends_at_the_tip() -> None:
    act = ACTUATORS["hybrid"]
    units = act.unit_angles_rad(12e3)
    points = act.centerline_m(units)
    assert points.shape == (act.params.geometry.n_units + 3, 2)
    chords = np.hypot(*np.diff(points, axis=0).T).sum()
    assert chords <= act.params.geometry.length_m + 1e-12
    assert chords > 0.97 * act.params.geometry.length_m
    lateral, longitudinal = act.tip_displacement_m(units)
    assert points[-1] == pytest.approx((act.params.geometry.length_m - longitudinal, lateral))
