"""Chamber statics of the E-Gripper: volume, driving moment, rubber resistance moment.

Source: 001_48d883bd2c40a80c.txt Eq. (8)-(13), (17)-(20); cross-section of Fig. 6b.

Geometry (Fig. 6b): the chamber cross-section is a rectangle 2r wide and h tall standing on the
hinge line (y = 0 is the joint axle), topped by a half-disc of radius r. The rubber wall of
thickness t is two side strips x in [r, r+t], y in [0, h] and the arch annulus rho in [r, r+t],
phi in [0, pi] at height y = h + rho sin(phi). The base (hinge side) is the inextensible
endoskeleton and carries no rubber strain.

Equivalent segment chamber (001 Sec. 3.3): a segment of 5 identical joints of length l in series
under one pressure is represented by one chamber (r_j, h_j, L_j = 5 l, t_j). Its stretch
lambda = 1 + y theta_j / L_j equals the joint stretch 1 + y theta_i / l with theta_j = 5 theta_i
= sum of the joint angles (001 Eq. (14)), the moment is the same in every joint of the series, so
M_p and M_theta of the equivalent chamber at theta_j are exactly those of one joint at theta_i,
and the volume is exactly 5 joint volumes. The representation is exact for the statics and the
pneumatics; only the inertia is lumped (001 Eq. (17)).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.solvers import brentq
from soft_gripper_ros.models.yeoh import (
    MIN_STRETCH,
    YeohMaterial,
    nominal_stress_from_coefficients,
    strain_energy_density_pa,
)


@dataclass(frozen=True)
class ChamberGeometry:
    """Equivalent chamber of one finger segment (001 Sec. 3.3, Fig. 6b).

    :param radius_m: r, half-width of the chamber and radius of its arch [m], (0, 0.1].
    :param height_m: h, height of the rectangular part above the hinge line [m], [0, 0.1].
    :param length_m: L, initial axial length [m] (segment: 5 joint lengths), (0, 1].
    :param wall_thickness_m: t, rubber wall thickness [m], (0, 0.05].
    """

    radius_m: float
    height_m: float
    length_m: float
    wall_thickness_m: float

    def __post_init__(self) -> None:
        _check_range("radius_m", self.radius_m, 0.0, 0.1, low_open=True)
        _check_range("height_m", self.height_m, 0.0, 0.1)
        _check_range("length_m", self.length_m, 0.0, 1.0, low_open=True)
        _check_range("wall_thickness_m", self.wall_thickness_m, 0.0, 0.05, low_open=True)

    @property
    def end_face_area_m2(self) -> float:
        """Cross-section area A = (4 h r + pi r^2) / 2 [m^2] (001 Eq. (20), second term / L)."""
        r, h = self.radius_m, self.height_m
        return 0.5 * (4.0 * h * r + np.pi * r * r)

    @property
    def first_moment_m3(self) -> float:
        """First moment of the end face about the hinge, S = int y dA [m^3].

        S = r h^2 + pi r^2 h / 2 + 2 r^3 / 3 = (4 r^3 + 3 pi h r^2 + 6 h^2 r) / 6, which is the
        coefficient of theta in 001 Eq. (20): dV/dtheta = S (the end face sweeps y theta dA).
        """
        r, h = self.radius_m, self.height_m
        return r * h * h + 0.5 * np.pi * r * r * h + 2.0 * r**3 / 3.0

    @property
    def max_wall_height_m(self) -> float:
        """Height of the outermost rubber fibre above the hinge, h + r + t [m]."""
        return self.height_m + self.radius_m + self.wall_thickness_m


def _check_range(name: str, value: float, low: float, high: float, low_open: bool = False) -> None:
    ok = np.isfinite(value) and (value > low if low_open else value >= low) and value <= high
    if not ok:
        bracket = "(" if low_open else "["
        raise ModelError(f"{name}={value} must be in {bracket}{low:g}, {high:g}]")


def volume_m3(theta_rad: ArrayLike, geometry: ChamberGeometry) -> NDArray[np.float64]:
    """Chamber volume V(theta) = S theta + A L [m^3], 001 Eq. (20).

    :param theta_rad: bending angle of the (equivalent) chamber [rad], any shape.
    :returns: V [m^3], same shape.
    """
    theta = np.asarray(theta_rad, dtype=np.float64)
    return geometry.first_moment_m3 * theta + geometry.end_face_area_m2 * geometry.length_m


def driving_moment_nm(pressure_gauge_pa: ArrayLike, geometry: ChamberGeometry) -> NDArray:
    """Driving moment of the pressure on the end face about the hinge [N m].

    001 Eq. (9) is garbled in print (its second integral is not dimensionally a moment). The
    area integral over Fig. 6b's cross-section is M_p = p int y dA = p (r h^2 + pi r^2 h/2 +
    2 r^3/3); by virtual work it equals p dV/dtheta of Eq. (20) (tested).

    :param pressure_gauge_pa: gauge pressure p - P_ATM [Pa], any shape.
    :returns: M_p [N m], same shape.
    """
    return np.asarray(pressure_gauge_pa, dtype=np.float64) * geometry.first_moment_m3


class WallQuadrature:
    """Resistance moment of the rubber wall of N chambers, vectorised (001 Eq. (10)-(12)).

    M_theta = int_wall P(lambda(y)) y dA0, lambda(y) = (L + y theta)/L (001 Eq. (10)-(11), with
    the exact fibre height y = h + rho sin(phi) in the arch, where Eq. (11) uses r), P the
    nominal stress (:mod:`yeoh`) and dA0 the undeformed wall cross-section. This is Eq. (12)
    with force = sigma t' = P t. For the ``planar_tension`` form M_theta = dU/dtheta with
    U = L int W(lambda) dA0 (tested).

    Fixed Gauss-Legendre rule precomputed at construction: ``n_height`` nodes on each side strip
    (x-integration exact: the integrand does not depend on x), ``n_radial`` x ``n_angle`` nodes on
    the quarter arch phi in [0, pi/2] (mirrored). Default 6 + 3*8 = 30 nodes per chamber.

    :param geometries: the N chambers.
    :param material: Yeoh material shared by the chambers.
    """

    def __init__(
        self,
        geometries: Sequence[ChamberGeometry],
        material: YeohMaterial,
        n_height: int = 6,
        n_radial: int = 3,
        n_angle: int = 8,
    ) -> None:
        for name, n in (("n_height", n_height), ("n_radial", n_radial), ("n_angle", n_angle)):
            if not 1 <= n <= 64:
                raise ModelError(f"{name}={n} must be in [1, 64]")
        if len(geometries) == 0:
            raise ModelError("geometries=[] must hold at least 1 chamber")
        self.material = material
        self._paper = material.strain_energy_form == "paper"
        gy, wy = np.polynomial.legendre.leggauss(n_height)
        gr, wr = np.polynomial.legendre.leggauss(n_radial)
        ga, wa = np.polynomial.legendre.leggauss(n_angle)
        heights, weights = [], []
        for g in geometries:
            r, h, t = g.radius_m, g.height_m, g.wall_thickness_m
            # side strips: y in [0, h], width t, two of them
            y_s = 0.5 * h * (gy + 1.0)
            w_s = 0.5 * h * wy * t * 2.0
            # arch: rho in [r, r+t], phi in [0, pi/2], mirrored (x2), dA = rho drho dphi
            rho = r + 0.5 * t * (gr + 1.0)
            phi = 0.25 * np.pi * (ga + 1.0)
            rho_g, phi_g = np.meshgrid(rho, phi, indexing="ij")
            w_g = np.outer(0.5 * t * wr, 0.25 * np.pi * wa) * rho_g * 2.0
            y_a = h + rho_g * np.sin(phi_g)
            heights.append(np.concatenate([y_s, y_a.ravel()]))
            weights.append(np.concatenate([w_s, w_g.ravel()]))
        self.height_m: NDArray[np.float64] = np.array(heights)  # (N, Q)
        self.weight_m2: NDArray[np.float64] = np.array(weights)  # (N, Q)
        self.length_m: NDArray[np.float64] = np.array([g.length_m for g in geometries])
        self._y_over_l = self.height_m / self.length_m[:, None]
        self._wy = self.weight_m2 * self.height_m  # P * y * dA0 summed -> moment
        self._lam_floor = MIN_STRETCH

    @property
    def n_chambers(self) -> int:
        """Number of chambers N."""
        return int(self.length_m.shape[0])

    def wall_area_m2(self) -> NDArray[np.float64]:
        """Undeformed wall cross-section area per chamber [m^2], shape (N,)."""
        return self.weight_m2.sum(axis=1)

    def stretch(self, theta_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """Fibre stretches lambda at the quadrature nodes, shape (N, Q) (001 Eq. (10)-(11))."""
        return np.maximum(1.0 + self._y_over_l * theta_rad[:, None], self._lam_floor)

    def resistance_moment_nm(self, theta_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """M_theta per chamber [N m], shape (N,), 001 Eq. (12) (see class doc).

        :param theta_rad: chamber angles [rad], shape (N,). Not validated (hot loop).
        """
        m = self.material
        stress = nominal_stress_from_coefficients(
            self.stretch(theta_rad), m.c10_pa, m.c20_pa, m.c30_pa, self._paper
        )
        return np.einsum("ij,ij->i", stress, self._wy)

    def stored_energy_j(self, theta_rad: NDArray[np.float64]) -> NDArray[np.float64]:
        """Elastic energy U = L int W(lambda(y)) dA0 per chamber [J], shape (N,)."""
        w = strain_energy_density_pa(self.stretch(theta_rad), self.material)
        return self.length_m * np.einsum("ij,ij->i", w, self.weight_m2)


def equilibrium_angle_rad(
    pressure_gauge_pa: float,
    geometry: ChamberGeometry,
    material: YeohMaterial,
    quadrature: WallQuadrature | None = None,
) -> float:
    """Static bending angle theta = delta(r, h, L, t, p), 001 Eq. (8) and (13).

    Solves M_p(p) = M_theta(theta) with Brent's method. M_theta is strictly increasing in
    theta (the material check of :class:`YeohMaterial` keeps dW/dI1 > 0), so the root is unique.

    :param pressure_gauge_pa: gauge pressure [Pa], in [-1e5, 1e7].
    :param geometry: chamber.
    :param material: Yeoh material.
    :param quadrature: optional prebuilt single-chamber quadrature for ``geometry``.
    :returns: theta [rad] (free chamber, no external load).
    """
    if not (np.isfinite(pressure_gauge_pa) and -1.0e5 <= pressure_gauge_pa <= 1.0e7):
        raise ModelError(f"pressure_gauge_pa={pressure_gauge_pa} must be in [-1e5, 1e7]")
    quad = quadrature if quadrature is not None else WallQuadrature([geometry], material)
    target = float(driving_moment_nm(pressure_gauge_pa, geometry))
    if target == 0.0:
        return 0.0

    def residual(theta: float) -> float:
        return float(quad.resistance_moment_nm(np.array([theta]))[0]) - target

    if target > 0.0:
        low, high = 0.0, 0.1
        while residual(high) < 0.0:
            low, high = high, 2.0 * high
            if high > 1.0e3:
                raise ModelError(f"pressure_gauge_pa={pressure_gauge_pa}: no equilibrium found")
    else:
        # compression side: fibres at y_max reach lambda = MIN_STRETCH at theta_min
        theta_min = -(1.0 - MIN_STRETCH) * geometry.length_m / geometry.max_wall_height_m
        low, high = theta_min, 0.0
        if residual(low) > 0.0:
            return theta_min
    return float(brentq(residual, low, high, xtol=1e-12, rtol=1e-12))
