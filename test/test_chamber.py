"""Tests of the chamber statics (001_48d883bd2c40a80c.txt Eq. (8)-(13), (20))."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy import integrate

from soft_gripper_ros.models.chamber import (
    ChamberGeometry,
    WallQuadrature,
    driving_moment_nm,
    equilibrium_angle_rad,
    volume_m3,
)
from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.yeoh import YeohMaterial, nominal_stress_pa

GEOM = ChamberGeometry(radius_m=7e-3, height_m=6e-3, length_m=60e-3, wall_thickness_m=4.5e-3)
PLANAR = YeohMaterial()
PAPER = YeohMaterial(strain_energy_form="paper")


def test_first_moment_is_eq20_coefficient() -> None:
    r, h = GEOM.radius_m, GEOM.height_m
    assert GEOM.first_moment_m3 == pytest.approx(
        (4 * r**3 + 3 * np.pi * h * r**2 + 6 * h**2 * r) / 6
    )
    assert GEOM.end_face_area_m2 == pytest.approx((4 * h * r + np.pi * r**2) / 2)


def test_driving_moment_is_area_integral() -> None:
    """M_p / p = int y dA over the rectangle + half-disc of Fig. 6b (independent integral)."""
    r, h = GEOM.radius_m, GEOM.height_m
    rect, _ = integrate.dblquad(lambda y, x: y, -r, r, 0.0, h)
    # half-disc in polar coordinates about its centre (h above the hinge)
    disc, _ = integrate.dblquad(lambda rho, phi: (h + rho * np.sin(phi)) * rho, 0.0, np.pi, 0.0, r)
    p = 1.0e5
    assert driving_moment_nm(p, GEOM) == pytest.approx(p * (rect + disc), rel=1e-8)


@pytest.mark.parametrize("theta", [0.0, 0.4, 1.2])
def test_driving_moment_is_p_dv_dtheta(theta: float) -> None:
    p, d = 1.2e5, 1e-6
    dv = (volume_m3(theta + d, GEOM) - volume_m3(theta - d, GEOM)) / (2 * d)
    assert driving_moment_nm(p, GEOM) == pytest.approx(p * dv, rel=1e-8)


def test_volume_at_rest_is_area_times_length() -> None:
    assert volume_m3(0.0, GEOM) == pytest.approx(GEOM.end_face_area_m2 * GEOM.length_m)


def _wall_moment_reference(theta: float, material: YeohMaterial) -> float:
    """Adaptive-quadrature reference of 001 Eq. (12) (exact fibre heights)."""
    r, h, t, length = GEOM.radius_m, GEOM.height_m, GEOM.wall_thickness_m, GEOM.length_m

    def stress_y(y: float) -> float:
        return float(nominal_stress_pa(1 + y * theta / length, material)) * y

    strips, _ = integrate.quad(stress_y, 0.0, h, epsabs=0, epsrel=1e-11)
    arch, _ = integrate.dblquad(
        lambda rho, phi: stress_y(h + rho * np.sin(phi)) * rho,
        0.0,
        np.pi,
        r,
        r + t,
        epsabs=0,
        epsrel=1e-11,
    )
    return 2 * t * strips + arch


@pytest.mark.parametrize("material", [PLANAR, PAPER])
@pytest.mark.parametrize("theta", [-0.3, 0.2, 0.8, 1.5])
def test_gauss_quadrature_matches_adaptive(material: YeohMaterial, theta: float) -> None:
    quad = WallQuadrature([GEOM], material)
    value = quad.resistance_moment_nm(np.array([theta]))[0]
    assert value == pytest.approx(_wall_moment_reference(theta, material), rel=1e-6)


def test_wall_area_is_exact() -> None:
    r, h, t = GEOM.radius_m, GEOM.height_m, GEOM.wall_thickness_m
    area = 2 * t * h + 0.5 * np.pi * ((r + t) ** 2 - r**2)
    assert WallQuadrature([GEOM], PLANAR).wall_area_m2()[0] == pytest.approx(area, rel=1e-12)


@pytest.mark.parametrize("theta", [-0.2, 0.3, 1.0, 1.6])
def test_resistance_moment_is_energy_derivative(theta: float) -> None:
    quad = WallQuadrature([GEOM], PLANAR)
    d = 1e-6
    du = (
        quad.stored_energy_j(np.array([theta + d]))[0]
        - quad.stored_energy_j(np.array([theta - d]))[0]
    ) / (2 * d)
    assert quad.resistance_moment_nm(np.array([theta]))[0] == pytest.approx(du, rel=1e-6)


def test_zero_angle_zero_moment_and_monotone() -> None:
    quad = WallQuadrature([GEOM], PLANAR)
    thetas = np.linspace(-0.5, 2.0, 60)
    moments = np.array([quad.resistance_moment_nm(np.array([t]))[0] for t in thetas])
    assert quad.resistance_moment_nm(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(moments) > 0)


def test_equivalent_segment_is_five_joints_in_series() -> None:
    """Chamber of 5 l at theta_j = 5 theta_i: same moment as one joint at theta_i, 5x volume."""
    joint = ChamberGeometry(7e-3, 6e-3, 12e-3, 4.5e-3)
    theta_i = 0.15
    m_joint = WallQuadrature([joint], PLANAR).resistance_moment_nm(np.array([theta_i]))[0]
    m_seg = WallQuadrature([GEOM], PLANAR).resistance_moment_nm(np.array([5 * theta_i]))[0]
    assert m_seg == pytest.approx(m_joint, rel=1e-12)
    assert volume_m3(5 * theta_i, GEOM) == pytest.approx(5 * volume_m3(theta_i, joint), rel=1e-12)
    assert driving_moment_nm(1e5, GEOM) == pytest.approx(driving_moment_nm(1e5, joint))


def test_vectorised_equals_single() -> None:
    geoms = [
        GEOM,
        ChamberGeometry(6e-3, 5e-3, 55e-3, 4e-3),
        ChamberGeometry(8e-3, 7e-3, 65e-3, 5e-3),
    ]
    thetas = np.array([0.3, 0.9, -0.1])
    many = WallQuadrature(geoms, PLANAR).resistance_moment_nm(thetas)
    singles = [
        WallQuadrature([g], PLANAR).resistance_moment_nm(np.array([t]))[0]
        for g, t in zip(geoms, thetas, strict=True)
    ]
    np.testing.assert_allclose(many, singles, rtol=1e-13)


@pytest.mark.parametrize("material", [PLANAR, PAPER])
def test_equilibrium_monotone_and_balanced(material: YeohMaterial) -> None:
    pressures = np.linspace(0.0, 150e3, 11)
    angles = np.array([equilibrium_angle_rad(p, GEOM, material) for p in pressures])
    assert angles[0] == 0.0
    assert np.all(np.diff(angles) > 0)
    quad = WallQuadrature([GEOM], material)
    for p, theta in zip(pressures[1:], angles[1:], strict=True):
        assert quad.resistance_moment_nm(np.array([theta]))[0] == pytest.approx(
            driving_moment_nm(p, GEOM), rel=1e-9
        )


def test_equilibrium_vacuum_bends_backwards() -> None:
    assert equilibrium_angle_rad(-20e3, GEOM, PLANAR) < 0.0


def test_equilibrium_rejects_bad_pressure() -> None:
    with pytest.raises(ModelError, match="pressure_gauge_pa=nan"):
        equilibrium_angle_rad(float("nan"), GEOM, PLANAR)


@pytest.mark.parametrize(
    ("field", "value"),
    [("radius_m", 0.0), ("height_m", -1e-3), ("length_m", 2.0), ("wall_thickness_m", float("nan"))],
)
def test_geometry_validation(field: str, value: float) -> None:
    kwargs = {"radius_m": 7e-3, "height_m": 6e-3, "length_m": 0.06, "wall_thickness_m": 4e-3}
    kwargs[field] = value
    with pytest.raises(ModelError, match=f"{field}={value}"):
        ChamberGeometry(**kwargs)


def test_benchmark_ten_chambers(capsys: pytest.CaptureFixture[str]) -> None:
    """Benchmark-style print (no timing assertion): M_theta of 10 chambers."""
    quad = WallQuadrature([GEOM] * 10, PLANAR)
    thetas = np.full(10, 0.7)
    n = 2000
    start = time.perf_counter()
    for _ in range(n):
        quad.resistance_moment_nm(thetas)
    per_call_us = (time.perf_counter() - start) / n * 1e6
    with capsys.disabled():
        print(f"\n[benchmark] M_theta for 10 chambers: {per_call_us:.1f} us per call")
    assert np.all(np.isfinite(quad.resistance_moment_nm(thetas)))
