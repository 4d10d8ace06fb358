"""Variable-stiffness gripper physics (002_355e6b7c7f7f9547.txt); fast, no ROS."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import integrate

from soft_gripper_ros.calibration import varstiff as cal
from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.varstiff import (
    TABLE1_MM,
    ActuatorGeometry,
    DesignResult,
    VarStiffParams,
    VarStiffPlant,
    VarStiffStatics,
    limit_point,
    literal_friction_moment_nm,
    optimise_design,
    series_angle_rad,
    series_coefficients,
)

ROOT = Path(__file__).resolve().parents[1]
PARAMS = cal.load_params()
GEOM = PARAMS.geometry
MU = PARAMS.shear_modulus_pa


def _paper_integrals(g: ActuatorGeometry) -> tuple[float, float]:
    """I1, I2 of 002 Eq. (11)-(12) by scipy dblquad (independent of the Gauss sections)."""
    r0, t0, b0 = g.chamber_radius_m, g.wall_thickness_m, g.bottom_thickness_m

    def f(alpha: float, tau: float, power: int) -> float:
        y = b0 + (r0 + tau) * math.sin(alpha)
        return y**power * ((r0 + tau) ** 2 * math.sin(alpha) + b0 * (r0 + tau))

    i1 = integrate.dblquad(lambda a, t: f(a, t, 1), 0.0, t0, 0.0, math.pi)[0]
    i2 = integrate.dblquad(lambda a, t: f(a, t, 2), 0.0, t0, 0.0, math.pi)[0]
    return i1, i2


def test_k1_k2_match_eq11_eq12_with_k2_negative() -> None:
    r0, t0, b0, l0 = (
        GEOM.chamber_radius_m,
        GEOM.wall_thickness_m,
        GEOM.bottom_thickness_m,
        GEOM.length_m,
    )
    i1, i2 = _paper_integrals(GEOM)
    den = r0 * r0 * (math.pi * b0 / 4.0 + r0 / 3.0)
    k1_paper = MU * (4.0 * (r0 + t0) * b0**3 + 6.0 * i1) / (3.0 * den * l0)
    k2_paper = -MU * (3.0 * (r0 + t0) * b0**4 + 6.0 * i2) / (2.0 * den * l0**2)
    k1, k2 = series_coefficients(GEOM, MU)
    assert k1 == pytest.approx(k1_paper, rel=1e-9)
    assert k2 == pytest.approx(k2_paper, rel=1e-9)
    assert k2 < 0.0


def test_limit_point_and_eq13_root() -> None:
    k1, k2 = series_coefficients(GEOM, MU)
    theta_star, p_star = limit_point(GEOM, MU)
    assert p_star == pytest.approx(k1**2 / (4.0 * abs(k2)))
    assert k1 * theta_star + k2 * theta_star**2 == pytest.approx(p_star)
    theta = series_angle_rad(0.5 * p_star, GEOM, MU)
    assert k1 * theta + k2 * theta**2 == pytest.approx(0.5 * p_star)
    assert theta < theta_star
    assert series_angle_rad(1e3, GEOM, MU) == pytest.approx(1e3 / k1, rel=2e-2)  # small P
    assert math.isnan(series_angle_rad(1.01 * p_star, GEOM, MU))
    # the exact form has no limit point: it bends on above P*
    exact = VarStiffStatics(replace(PARAMS, statics_form="exact", mode="general"))
    assert math.isfinite(exact.equilibrium_angle_rad(1.5 * p_star))


def test_series_against_direct_quadrature_of_moment_integrals() -> None:
    """M_b + M_t of 002 Eq. (7)-(8) by dblquad vs the series and the exact sections."""
    r0, t0, b0, l0 = (
        GEOM.chamber_radius_m,
        GEOM.wall_thickness_m,
        GEOM.bottom_thickness_m,
        GEOM.length_m,
    )

    def moment(theta: float) -> float:
        def s(lam: float) -> float:
            return MU * (lam - lam**-3)

        mb = 2.0 * (r0 + t0) * integrate.quad(lambda b: s(1 + b * theta / l0) * b, 0.0, b0)[0]

        def wall(alpha: float, tau: float) -> float:
            y = b0 + (r0 + tau) * math.sin(alpha)
            return s(1 + y * theta / l0) * y * (r0 + tau)

        return mb + integrate.dblquad(wall, 0.0, t0, 0.0, math.pi)[0]

    exact = VarStiffStatics(replace(PARAMS, statics_form="exact", mode="general"))
    series = VarStiffStatics(replace(PARAMS, statics_form="series", mode="general"))
    for theta in (0.05, 0.5, 1.5, 3.0):
        direct = moment(theta)
        assert float(exact.elastic_moment_nm(theta)) == pytest.approx(direct, rel=1e-8)
    small = moment(0.05)
    assert float(series.elastic_moment_nm(0.05)) == pytest.approx(small, rel=1e-3)
    # they diverge: 5 % apart from ~1.7 rad (~99 deg), the series peaks at theta*
    divergence = cal.series_divergence_rad(PARAMS)
    assert 1.2 < divergence < 2.2
    assert float(series.elastic_moment_nm(1.0)) == pytest.approx(moment(1.0), rel=0.05)


def test_literal_friction_moment_dwarfs_pressure_moment() -> None:
    """The printed M_k (002 Eq. (20)-(23)) is 20-100x the pressure moment: why eta exists."""
    vs = VarStiffStatics(replace(PARAMS, mode="variable_stiffness", neutral_axis="module_face"))
    ma = vs.pressure_moment_nm(60e3)
    for theta in (0.3, 0.6, 1.0):
        mk = literal_friction_moment_nm(theta, 90e3, GEOM, PARAMS.module)
        assert 15.0 < mk / ma < 150.0


def test_friction_integral_closed_form_matches_quadrature() -> None:
    theta, ps = 0.7, 5e4
    l0, m = GEOM.length_m, PARAMS.module
    rho0 = l0 / theta

    def arc(offset: float) -> float:
        r = rho0 + offset
        return integrate.quad(
            lambda a: r * r * math.sin(a) ** 2 - r * (rho0 - r * math.cos(a)) * math.cos(a),
            0.0,
            theta,
        )[0]

    r0, b1, b2 = GEOM.chamber_radius_m, m.bottom_wall_m, m.cavity_height_m
    direct = (
        m.friction_coefficient
        * ps
        * (2 * r0 * arc(b1) + 2 * b2 * arc(b1 + b2 / 2) + 2 * r0 * arc(b1 + b2))
    )
    assert literal_friction_moment_nm(theta, ps, GEOM, m) == pytest.approx(direct, rel=1e-9)
    assert literal_friction_moment_nm(1e-6, ps, GEOM, m) == pytest.approx(
        literal_friction_moment_nm(2e-4, ps, GEOM, m), rel=1e-2
    )


def test_stiffness_vs_pa_and_pv() -> None:
    general = VarStiffStatics(PARAMS.with_mode("general"))
    vs = VarStiffStatics(PARAMS.with_mode("variable_stiffness"))
    for pa in (30e3, 60e3, 90e3):
        k0, k30, k60 = (vs.stiffness_nm_rad(pa, pv) for pv in (0.0, -30e3, -60e3))
        assert general.stiffness_nm_rad(pa) < k0 < k30 < k60  # 002 Fig. 18 ordering
    assert vs.stiffness_nm_rad(30e3, -30e3) < vs.stiffness_nm_rad(90e3, -30e3)
    # the module stiffens: the VS finger bends less at the same pressure (002 Fig. 15)
    assert vs.equilibrium_angle_rad(60e3) < general.equilibrium_angle_rad(60e3)


def test_load_capacity_calibration_and_report() -> None:
    general = VarStiffStatics(PARAMS.with_mode("general"))
    assert general.max_load_kg(60e3) == pytest.approx(cal.GENERAL_LOAD_KG, rel=cal.LOAD_TOLERANCE)
    loads = [general.max_load_kg(p) for p in (30e3, 45e3, 60e3)]
    assert loads == sorted(loads)  # 002 Fig. 20a: rises with pressure
    vs = VarStiffStatics(PARAMS.with_mode("variable_stiffness"))
    assert vs.max_load_kg(60e3, -30e3) > general.max_load_kg(60e3)
    assert vs.max_load_kg(60e3, -60e3) > vs.max_load_kg(60e3, -30e3)


@pytest.fixture(scope="module")
def ga_result() -> DesignResult:
    return optimise_design(**cal.QUICK_GA)


def test_ga_recovers_table1_small_seeded_population(ga_result: DesignResult) -> None:
    result = ga_result
    assert abs(result.t0_mm - TABLE1_MM["t0"]) <= cal.GA_TOLERANCE_MM
    assert abs(result.r0_mm - TABLE1_MM["r0"]) <= cal.GA_TOLERANCE_MM
    assert abs(result.b0_mm - TABLE1_MM["b0"]) <= cal.GA_TOLERANCE_MM


def test_validation_rows_hold_their_tolerances(ga_result: DesignResult) -> None:
    rows = cal.validation_rows(PARAMS, design=ga_result)
    keys = {"paper", "quantity", "paper_value", "value", "unit", "error", "tolerance", "role"}
    for row in rows:
        assert set(row) == keys
        assert row["paper"] == "002_355e6b7c7f7f9547.txt"
        assert row["role"] in ("calibration", "prediction", "reported")
        if row["tolerance"] is not None:
            assert abs(row["error"]) <= row["tolerance"], row
    assert any(r["role"] == "prediction" for r in rows)


def test_plant_general_settles_on_equilibrium() -> None:
    plant = VarStiffPlant(PARAMS.with_mode("general"))
    plant.set_input(40e3)
    for _ in range(80):
        plant.step(0.01)
    out = plant.outputs()
    assert out["actuator_pressure_pa"] == pytest.approx(40e3, rel=1e-3)
    assert out["theta_rad"] == pytest.approx(plant.equilibrium(40e3), rel=1e-3)


def test_plant_stiffen_and_hold_resists_a_load_better() -> None:
    """Bend at Pa, apply Pv, then an opening moment: the jammed finger yields less."""
    load = 0.02
    drops = {}
    for mode in ("general", "variable_stiffness"):
        plant = VarStiffPlant(PARAMS.with_mode(mode))
        plant.set_input(60e3, 0.0)
        for _ in range(60):
            plant.step(0.01)
        plant.set_input(60e3, -30e3)
        for _ in range(20):
            plant.step(0.01)
        before = plant.outputs()["theta_rad"]
        plant.set_input(60e3, -30e3, load)
        for _ in range(30):
            plant.step(0.01)
        drops[mode] = before - plant.outputs()["theta_rad"]
    assert drops["general"] > 0.0
    assert 0.0 <= drops["variable_stiffness"] < 0.5 * drops["general"]


def test_plant_step_is_deterministic() -> None:
    states = []
    for _ in range(2):
        plant = VarStiffPlant(PARAMS.with_mode("variable_stiffness"))
        plant.set_input(50e3, -20e3)
        for _ in range(20):
            plant.step(0.01)
        states.append(plant.state)
    np.testing.assert_array_equal(states[0], states[1])


def test_invalid_config_names_key_path(tmp_path: Path) -> None:
    data = yaml.safe_load((ROOT / "config" / "varstiff.yaml").read_text())
    data["/varstiff_plant"]["ros__parameters"]["module"]["porosity"] = 1.5
    with pytest.raises(ModelError, match=r"module\.porosity=1\.5 must be in \[0\.05, 0\.95\]"):
        VarStiffParams.from_dict(data)
    data["/varstiff_plant"]["ros__parameters"]["module"]["porosity"] = 0.4
    data["/varstiff_plant"]["ros__parameters"]["mode"] = "stiff"
    with pytest.raises(ModelError, match="mode='stiff'"):
        VarStiffParams.from_dict(data)
    with pytest.raises(ModelError, match="pv_line_pa"):
        VarStiffPlant(PARAMS).set_input(10e3, 5e3)


def test_committed_calibration_equals_recalibration(tmp_path: Path) -> None:
    out = tmp_path / "cal.yaml"
    assert cal.main(["--output", str(out)]) == 0
    fresh = yaml.safe_load(out.read_text())
    committed = yaml.safe_load((ROOT / "config" / "varstiff_calibration.yaml").read_text())
    assert fresh["load"]["lever_m"] == pytest.approx(committed["load"]["lever_m"], rel=1e-6)
    assert "710.9 g" in committed["fit"]["load_lever"]["target"]


@pytest.mark.parametrize(("mode", "pv"), [("general", 0.0), ("variable_stiffness", -30e3)])
def test_plant_load_test_detaches_at_the_static_capacity(mode: str, pv: float) -> None:
    """Bend onto the container at 60 kPa, (jam), add mass until it detaches (002 Sec. 7.3)."""
    plant = VarStiffPlant(PARAMS.with_mode(mode))
    plant.set_container(True)
    plant.set_input(60e3, 0.0)
    for _ in range(60):
        plant.step(0.01)
    plant.set_input(60e3, pv)
    for _ in range(30):
        plant.step(0.01)
    assert plant.outputs()["contact_moment_nm"] < 0.0  # squeezing the container
    static = VarStiffStatics(PARAMS.with_mode(mode)).max_load_kg(60e3, pv)
    mass = 0.8 * static  # well inside the capacity: held (checked below), then add mass
    plant.set_input(60e3, pv, plant.mass_to_moment_nm(mass))
    for _ in range(20):
        plant.step(0.01)
    assert not plant.detached()
    while not plant.detached() and mass < 3.0:
        mass += 0.01
        plant.set_input(60e3, pv, plant.mass_to_moment_nm(mass))
        plant.step(0.04)
    assert mass == pytest.approx(static, rel=0.08)


def test_centerline_is_a_circular_arc() -> None:
    from soft_gripper_ros.models.varstiff import centerline_m

    theta = 1.3
    points = centerline_m(theta, GEOM.length_m, 41)
    radius = GEOM.length_m / theta
    centre = np.array([0.0, radius])
    np.testing.assert_allclose(np.hypot(*(points - centre).T), radius, rtol=1e-12)
    np.testing.assert_allclose(centerline_m(0.0, 0.2, 3)[:, 0], [0.0, 0.1, 0.2])
