"""Inclined-cavity multi-chamber bending actuator: a reduced-order model of 003's FEM.

Source: 003_d32e3da1edaa47ab.txt (Yu & Fu 2023), cited "003". The paper has only ABAQUS
solutions (350 s each, Sec. 3.3, Table 2) and experiments; no analytical model. What it gives:
geometry (Sec. 2.1: L = 160, h = 29, width n = 27, wall t = 2, fillet r = 3.5 mm; cavity unit
D = 10 mm with air gap d = 6 mm at its centre height; inclination 0 deg, 5 deg, hybrid 5/2.5 deg),
the 2nd-order Yeoh law (Eq. (3), (10): C10 = 0.11, C20 = 0.02 MPa), frictionless hard
self-contact between adjacent faces (Sec. 3.2), and the bending angles at 4 and 16 kPa of each
design (Sec. 4: 0 deg 35.35 -> 75.18 deg, 5 deg 26.92 -> 78.97 deg, hybrid 28.06 -> 69.59 deg),
the 0 deg design at 8 kPa (Sec. 3.3: 58.8 deg FEM, 4 mm quadratic mesh; 56 deg experiment),
and "the bending angle of the 0 deg actuator reaches its limit at 14 kPa".

Model (ours). N identical-pitch cavity units in series on a strain-limiting bottom layer whose
lower face is the neutral axis (stretch 1 at y = 0). Per unit i, constant curvature over its
effective strained length l_i and moment balance (as 001/002's chamber statics):
  M_p = p S_c = int_wall P(lambda) y dA + M_contact,i,  lambda(y) = 1 + y theta_i / l_i,
S_c = w_c H_c (h_b + H_c/2) the first moment of the air cross-section (w_c = n - 2t wide,
H_c = h - h_b - t tall) about the neutral axis (virtual work: p dV/dtheta), P the Yeoh nominal
stress (:mod:`yeoh`, planar tension: the partitions hold the walls' width), the wall section
= bottom layer (0..h_b, width n) + side walls (2 t over H_c) + top wall (t, width n).
Total bend theta = sum theta_i; tip position by chaining the units' arcs (Fig. 3 / Fig. 9).

Inclination enters the geometry. A cavity with walls inclined by phi keeps D and d at its centre
height (003 Sec. 2.1) and is a trapezoid narrowing towards the top (003 Fig. 2b): air gap at the
top d_top = d - H_c tan(phi), gap between adjacent units at the top g_top = g + H_c tan(phi)
("the distance between two adjacent cavities of the 5 deg actuator is greater", Sec. 4).
  * strained length l_i = kappa d_top(phi_i): the top wall spanning the air gap is what
    stretches; a narrower gap is stiffer (the 5 deg design bends least at 4 kPa).
  * self-contact: an inflated unit swells into its neighbours' gaps; with the partitions bulging
    by as much as the top wall elongates (theta_i h in total over the two half-gaps), the faces
    of adjacent units first touch at the narrowest gap, theta_on,i = g_bot(phi_i) / h,
    g_bot = g - H_c tan(phi), and the contact spreads up the faces and over the rounded top
    corners (fillet r = 3.5 mm, 003 Sec. 2.1) until the widest gap g_top + 2 r closes at
    theta_full,i = (g_top(phi_i) + 2 r) / h. Hard, frictionless contact (003 Sec. 3.2) as a
    penalty whose stiffness grows with the contact extent: 0 at theta_on, k_c at theta_full
    (moment k_c (theta - theta_on)^2 / (2 (theta_full - theta_on))), k_c beyond. The bend
    saturates: 0 deg units touch at 12 x 2/29 rad = 47 deg, and the 14 -> 16 kPa slope is a
    fifth of the 4 -> 6 kPa one ("limit at 14 kPa"). Within 4-16 kPa only k_c / (theta_full -
    theta_on) matters, so the fillet's size does not change the fitted curves (tested).
    History, for the record: a first version with rectangular contact (no fillet, penalty
    linear from theta_on) also fitted the 4/16 kPa points and gave 54.3 deg at 8 kPa (-7.6 %
    of 58.8); the fillet version (59.2 deg) was adopted after that comparison because it uses a
    dimension the paper gives and reproduces the saturation the paper describes.

Parameters 003 omits, chosen (config/cavity.yaml says the same):
  * unit count N = 12 and gap g = 2 mm (= the wall thickness t): pitch D + g = 12 mm, 12 units
    = 142 mm, solid end blocks (160 - 142)/2 = 9 mm at each end.
  * bottom (strain-limiting) layer h_b = 5 mm: air height H_c = 29 - 5 - 2 = 22 mm.
  * hybrid: the 6 base-side units at 5 deg, the 6 tip-side units at 2.5 deg.
Fitted per design (calibration/cavity.py, on the 4 and 16 kPa points ONLY): kappa (strained
length factor) and k_c (contact stiffness). The 8 kPa angle, the saturation and the tip
displacements are predictions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.constants import MPA_TO_PA, P_ATM_PA, ModelError
from soft_gripper_ros.models.integrators import rk4_step, substeps
from soft_gripper_ros.models.pneumatics import chamber_pressure_rate_pa_s, orifice_mass_flow_kg_s
from soft_gripper_ros.models.solvers import brentq
from soft_gripper_ros.models.varstiff import check_keys, check_number
from soft_gripper_ros.models.yeoh import YeohMaterial, nominal_stress_from_coefficients

PAPER_003: str = "003_d32e3da1edaa47ab.txt"
DESIGNS: tuple[str, ...] = ("deg0", "deg5", "hybrid")
"""Design keys: 0 deg, 5 deg, hybrid 5/2.5 deg (003 Fig. 2a-c)."""

C10_PA: float = 0.11 * MPA_TO_PA
"""Yeoh C10 [Pa], 003 Sec. 3.1 after Eq. (10) (MPa: ABAQUS input, E = 6 C10 = 0.66 MPa)."""
C20_PA: float = 0.02 * MPA_TO_PA
"""Yeoh C20 [Pa], 003 Sec. 3.1."""


@dataclass(frozen=True)
class CavityGeometry:
    """Actuator body (003 Sec. 2.1, Fig. 2) plus the chosen parameters of the module doc.

    :param length_m: L [m] (160 mm).
    :param height_m: h [m] (29 mm).
    :param width_m: n [m] (27 mm).
    :param wall_m: t [m] (2 mm).
    :param unit_thickness_m: D, cavity unit along the axis at centre height [m] (10 mm).
    :param air_gap_m: d, air gap of a unit at centre height [m] (6 mm).
    :param n_units: N (chosen 12).
    :param unit_gap_m: g between adjacent units at centre height [m] (chosen 2 mm).
    :param bottom_layer_m: h_b [m] (chosen 5 mm).
    :param fillet_radius_m: r, rounding of the units' top corners [m] (003: 3.5 mm).
    """

    length_m: float = 0.160
    height_m: float = 0.029
    width_m: float = 0.027
    wall_m: float = 0.002
    unit_thickness_m: float = 0.010
    air_gap_m: float = 0.006
    n_units: int = 12
    unit_gap_m: float = 0.002
    bottom_layer_m: float = 0.005
    fillet_radius_m: float = 0.0035

    def __post_init__(self) -> None:
        for name, low, high in (
            ("length_m", 0.0, 1.0),
            ("height_m", 0.0, 0.2),
            ("width_m", 0.0, 0.2),
            ("wall_m", 0.0, 0.02),
            ("unit_thickness_m", 0.0, 0.1),
            ("air_gap_m", 0.0, 0.1),
            ("unit_gap_m", 0.0, 0.05),
            ("bottom_layer_m", 0.0, 0.05),
            ("fillet_radius_m", 0.0, 0.05),
        ):
            check_number(f"geometry.{name}", getattr(self, name), low, high, low_open=True)
        check_number("geometry.n_units", self.n_units, 1, 50)
        if self.air_gap_m >= self.unit_thickness_m:
            raise ModelError(
                f"geometry.air_gap_m={self.air_gap_m} must be < unit_thickness_m="
                f"{self.unit_thickness_m}"
            )
        if self.chamber_height_m <= 0.0:
            raise ModelError(
                f"geometry.bottom_layer_m={self.bottom_layer_m} leaves no chamber height "
                f"(height_m - bottom_layer_m - wall_m must be > 0)"
            )
        if self.end_block_m < 0.0:
            raise ModelError(
                f"geometry.n_units={self.n_units} units of pitch {self.pitch_m} m do not fit "
                f"in length_m={self.length_m}"
            )

    @property
    def chamber_height_m(self) -> float:
        """H_c = h - h_b - t [m]."""
        return self.height_m - self.bottom_layer_m - self.wall_m

    @property
    def chamber_width_m(self) -> float:
        """w_c = n - 2 t [m]."""
        return self.width_m - 2.0 * self.wall_m

    @property
    def pitch_m(self) -> float:
        """D + g [m]."""
        return self.unit_thickness_m + self.unit_gap_m

    @property
    def end_block_m(self) -> float:
        """Solid block at each end, (L - N pitch + g) / 2 [m]."""
        return 0.5 * (self.length_m - self.n_units * self.pitch_m + self.unit_gap_m)

    @property
    def air_moment_m3(self) -> float:
        """S_c = w_c H_c (h_b + H_c / 2) [m^3] (module doc)."""
        hc = self.chamber_height_m
        return self.chamber_width_m * hc * (self.bottom_layer_m + 0.5 * hc)

    def top_air_gap_m(self, tilt_rad: float) -> float:
        """d_top = d - H_c tan(phi) [m]."""
        return self.air_gap_m - self.chamber_height_m * math.tan(tilt_rad)

    def bottom_unit_gap_m(self, tilt_rad: float) -> float:
        """g_bot = g - H_c tan(phi) [m] (may be <= 0: the units touch at the base)."""
        return self.unit_gap_m - self.chamber_height_m * math.tan(tilt_rad)

    def top_unit_gap_m(self, tilt_rad: float) -> float:
        """g_top = g + H_c tan(phi) [m]."""
        return self.unit_gap_m + self.chamber_height_m * math.tan(tilt_rad)


@dataclass(frozen=True)
class DesignParams:
    """One design: per-unit inclination and the two fitted coefficients.

    :param tilts_deg: inclination of each unit, base first [deg] (length N).
    :param strain_length_factor: kappa, l_i = kappa d_top(phi_i) [-] (fitted).
    :param contact_stiffness_nm_rad: k_c [N m/rad] (fitted).
    """

    tilts_deg: tuple[float, ...]
    strain_length_factor: float = 1.0
    contact_stiffness_nm_rad: float = 0.5

    def __post_init__(self) -> None:
        for i, tilt in enumerate(self.tilts_deg):
            check_number(f"tilts_deg[{i}]", tilt, 0.0, 15.0)
        check_number("strain_length_factor", self.strain_length_factor, 0.01, 100.0)
        check_number("contact_stiffness_nm_rad", self.contact_stiffness_nm_rad, 0.0, 1.0e3)


def design_tilts_deg(design: str, n_units: int) -> tuple[float, ...]:
    """Unit inclinations of a design, base first (hybrid: base half 5 deg, tip half 2.5 deg)."""
    if design == "deg0":
        return (0.0,) * n_units
    if design == "deg5":
        return (5.0,) * n_units
    if design == "hybrid":
        half = n_units // 2
        return (5.0,) * (n_units - half) + (2.5,) * half
    raise ModelError(f"design={design!r} must be one of {DESIGNS}")


@dataclass(frozen=True)
class DynamicsParams:
    """Filling and bending response (ours; 003 is quasi-static).

    :param inlet_area_m2: effective inlet area [m^2] (IPCU2 line + tube, estimate).
    :param dead_volume_m3: tube volume [m^3].
    :param natural_frequency_hz: bending mode about the pressure equilibrium [Hz] (estimate:
        a 160 mm silicone finger, ~5 Hz).
    :param damping_ratio: zeta [-] (0.7: silicone fingers settle without visible overshoot).
    :param substep_s: RK4 substep [s].
    """

    inlet_area_m2: float = 5.0e-7
    dead_volume_m3: float = 1.0e-6
    natural_frequency_hz: float = 5.0
    damping_ratio: float = 0.7
    substep_s: float = 1.0e-3

    def __post_init__(self) -> None:
        for name, low, high in (
            ("inlet_area_m2", 0.0, 1.0e-4),
            ("dead_volume_m3", 0.0, 1.0e-3),
            ("natural_frequency_hz", 0.0, 1.0e3),
            ("damping_ratio", 0.0, 10.0),
            ("substep_s", 0.0, 0.01),
        ):
            check_number(f"dynamics.{name}", getattr(self, name), low, high, low_open=True)


@dataclass(frozen=True)
class CavityParams:
    """All parameters: geometry, material, the design, dynamics."""

    geometry: CavityGeometry = field(default_factory=CavityGeometry)
    design: DesignParams = field(default_factory=lambda: DesignParams((0.0,) * 12))
    dynamics: DynamicsParams = field(default_factory=DynamicsParams)
    c10_pa: float = C10_PA
    c20_pa: float = C20_PA

    def __post_init__(self) -> None:
        check_number("c10_pa", self.c10_pa, 0.0, 1.0e9, low_open=True)
        check_number("c20_pa", self.c20_pa, -1.0e9, 1.0e9)
        if len(self.design.tilts_deg) != self.geometry.n_units:
            raise ModelError(
                f"design.tilts_deg has {len(self.design.tilts_deg)} entries; must equal "
                f"geometry.n_units={self.geometry.n_units}"
            )
        for tilt in self.design.tilts_deg:
            if self.geometry.top_air_gap_m(math.radians(tilt)) <= 0.0:
                raise ModelError(f"tilts_deg={tilt} closes the top air gap (d - H_c tan phi <= 0)")


def params_from_config(
    data: Mapping[str, Any],
    design: str,
    calibration: Mapping[str, Any] | None = None,
) -> CavityParams:
    """Build :class:`CavityParams` for ``design`` from config/cavity.yaml (ROS wrapper allowed)
    with the fitted coefficients of config/cavity_calibration.yaml merged on top.

    :raises ModelError: naming the key path, value and range of a bad entry.
    """
    if design not in DESIGNS:
        raise ModelError(f"design={design!r} must be one of {DESIGNS}")
    if len(data) == 1 and isinstance(next(iter(data.values())), Mapping):
        inner = next(iter(data.values()))
        data = inner.get("ros__parameters", data)
    check_keys("", data, ("geometry", "material", "dynamics", "designs"))
    geo = dict(data.get("geometry", {}) or {})
    check_keys("geometry", geo, tuple(CavityGeometry.__dataclass_fields__))
    geo_values = {
        k: (int(check_number(f"geometry.{k}", v, 1, 50)) if k == "n_units" else float(v))
        for k, v in geo.items()
    }
    geometry = CavityGeometry(**geo_values)
    mat = dict(data.get("material", {}) or {})
    check_keys("material", mat, ("c10_pa", "c20_pa"))
    dyn = dict(data.get("dynamics", {}) or {})
    check_keys("dynamics", dyn, tuple(DynamicsParams.__dataclass_fields__))
    dynamics = DynamicsParams(
        **{k: check_number(f"dynamics.{k}", v, -1e12, 1e12) for k, v in dyn.items()}
    )
    designs = dict(data.get("designs", {}) or {})
    check_keys("designs", designs, DESIGNS)
    coeffs = dict(designs.get(design, {}) or {})
    if calibration is not None:
        coeffs.update((calibration.get("designs", {}) or {}).get(design, {}) or {})
    check_keys(f"designs.{design}", coeffs, ("strain_length_factor", "contact_stiffness_nm_rad"))
    design_params = DesignParams(
        design_tilts_deg(design, geometry.n_units),
        **{k: check_number(f"designs.{design}.{k}", v, -1e12, 1e12) for k, v in coeffs.items()},
    )
    return CavityParams(
        geometry,
        design_params,
        dynamics,
        check_number("material.c10_pa", mat.get("c10_pa", C10_PA), -1e12, 1e12),
        check_number("material.c20_pa", mat.get("c20_pa", C20_PA), -1e12, 1e12),
    )


class CavityActuator:
    """Statics of one design (module doc): per-unit balance, total angle, tip displacement.

    :param params: the design.
    """

    def __init__(self, params: CavityParams) -> None:
        self.params = params
        g = params.geometry
        self.material = YeohMaterial(params.c10_pa, params.c20_pa, 0.0, "planar_tension")
        tilts = np.radians(np.asarray(params.design.tilts_deg, dtype=np.float64))
        self.tilts_rad = tilts
        self.unique_tilts_rad, self._unit_group = np.unique(tilts, return_inverse=True)
        self.strain_length_m = np.array(
            [params.design.strain_length_factor * g.top_air_gap_m(t) for t in self.unique_tilts_rad]
        )
        """l per unique tilt [m]."""
        self.contact_angle_rad = np.array(
            [max(g.bottom_unit_gap_m(t), 0.0) / g.height_m for t in self.unique_tilts_rad]
        )
        """theta_on per unique tilt [rad]: first touch (narrowest gap)."""
        self.full_contact_angle_rad = np.array(
            [
                (g.top_unit_gap_m(t) + 2.0 * g.fillet_radius_m) / g.height_m
                for t in self.unique_tilts_rad
            ]
        )
        """theta_full per unique tilt [rad]: faces and rounded corners closed (widest gap)."""
        x, w = np.polynomial.legendre.leggauss(8)

        def rect(y0: float, y1: float, width: float) -> tuple[NDArray, NDArray]:
            return y0 + 0.5 * (y1 - y0) * (x + 1.0), 0.5 * (y1 - y0) * w * width

        hb, hc, t, n = g.bottom_layer_m, g.chamber_height_m, g.wall_m, g.width_m
        parts = [rect(0.0, hb, n), rect(hb, hb + hc, 2.0 * t), rect(hb + hc, g.height_m, n)]
        self._y = np.concatenate([p[0] for p in parts])
        self._wy = np.concatenate([p[1] for p in parts]) * self._y

    def unit_moment_nm(self, theta_unit_rad: float, group: int) -> float:
        """Wall + contact moment of one unit of tilt group ``group`` at its bend [N m]."""
        lam = np.maximum(1.0 + self._y * theta_unit_rad / self.strain_length_m[group], 0.2)
        stress = nominal_stress_from_coefficients(
            lam, self.material.c10_pa, self.material.c20_pa, 0.0, False
        )
        return float(stress @ self._wy) + self.contact_moment_nm(theta_unit_rad, group)

    def contact_moment_nm(self, theta_unit_rad: float, group: int) -> float:
        """Self-contact moment of one unit [N m] (module doc): 0 before the first touch
        theta_on, a contact stiffness growing linearly from 0 to k_c while the wedge-shaped
        gap closes (theta_on..theta_full), k_c beyond (hard contact, penalty)."""
        k_c = self.params.design.contact_stiffness_nm_rad
        on, full = self.contact_angle_rad[group], self.full_contact_angle_rad[group]
        if theta_unit_rad <= on:
            return 0.0
        if theta_unit_rad < full:
            return k_c * (theta_unit_rad - on) ** 2 / (2.0 * (full - on))
        return k_c * (0.5 * (full - on) + theta_unit_rad - full)

    def unit_angles_rad(self, pressure_pa: float) -> NDArray[np.float64]:
        """Per-unit equilibrium bends theta_i [rad], shape (N,), at gauge pressure [Pa]."""
        check_number("pressure_pa", pressure_pa, 0.0, 2.0e5)
        target = pressure_pa * self.params.geometry.air_moment_m3
        out = np.zeros(len(self.unique_tilts_rad))
        if target > 0.0:
            for k in range(len(out)):
                high = 0.1
                while self.unit_moment_nm(high, k) < target:
                    high *= 2.0
                    if high > 100.0:
                        raise ModelError(f"pressure_pa={pressure_pa}: no equilibrium found")
                out[k] = brentq(
                    lambda th, k=k: self.unit_moment_nm(th, k) - target, 0.0, high, xtol=1e-13
                )
        return out[self._unit_group]

    def bend_angle_rad(self, pressure_pa: float) -> float:
        """Total bending angle theta = sum theta_i [rad] (003 Fig. 3, 8)."""
        return float(np.sum(self.unit_angles_rad(pressure_pa)))

    def in_contact(self, pressure_pa: float) -> NDArray[np.bool_]:
        """Which units have self-contact at this pressure, shape (N,)."""
        return self.unit_angles_rad(pressure_pa) > self.contact_angle_rad[self._unit_group]

    def centerline_m(self, unit_angles_rad: Sequence[float] | NDArray) -> NDArray[np.float64]:
        """Points of the neutral line from the fixed end to the tip reference point A [m],
        shape (N + 3, 2) as (axial z, lateral x): the start, the end of the base block, the end
        of each unit's arc (the bend of unit i spread over its pitch; the last unit over D),
        the tip after the end block. For the 3-D view and :meth:`tip_displacement_m`.

        :param unit_angles_rad: theta_i [rad], shape (N,).
        """
        points: list[tuple[float, float]] = [(0.0, 0.0)]
        self._walk(unit_angles_rad, points)
        return np.array(points)

    def _walk(
        self, unit_angles_rad: Sequence[float] | NDArray, points: list | None
    ) -> tuple[float, float]:
        """The neutral line's walk (:meth:`centerline_m`): appends each point to ``points``
        (None: none kept) and returns the tip's (z, x) [m]."""
        g = self.params.geometry
        angles = np.asarray(unit_angles_rad, dtype=np.float64)
        if angles.shape != (g.n_units,):
            raise ModelError(f"unit_angles_rad shape={angles.shape} must be ({g.n_units},)")
        end_block, pitch, thickness = g.end_block_m, g.pitch_m, g.unit_thickness_m
        heading, z, x = 0.0, end_block, 0.0
        if points is not None:
            points.append((z, x))
        last = len(angles) - 1
        for k, th in enumerate(angles.tolist()):
            length = pitch if k < last else thickness
            if abs(th) < 1e-12:
                dz, dx = length, 0.0
            else:
                radius = length / th
                dz, dx = radius * math.sin(th), radius * (1.0 - math.cos(th))
            z += dz * math.cos(heading) - dx * math.sin(heading)
            x += dz * math.sin(heading) + dx * math.cos(heading)
            heading += th
            if points is not None:
                points.append((z, x))
        tip = (z + end_block * math.cos(heading), x + end_block * math.sin(heading))
        if points is not None:
            points.append(tip)
        return tip

    def tip_displacement_m(self, unit_angles_rad: Sequence[float] | NDArray) -> tuple[float, float]:
        """(lateral a, longitudinal b) displacement of the tip reference point A [m] (003 Fig. 3,
        Fig. 9), the last point of :meth:`centerline_m` (the same walk, no points kept).
        Lateral = towards the bending side, perpendicular to the undeformed axis; longitudinal
        = shortening along it."""
        z, x = self._walk(unit_angles_rad, None)
        return float(x), float(self.params.geometry.length_m - z)

    def sweep(self, pressures_pa: Sequence[float]) -> list[dict[str, float]]:
        """Rows of the 4 -> 16 kPa sweep: pressure [Pa], angle [rad], lateral and longitudinal
        tip displacement [m], number of units in contact."""
        rows = []
        for p in pressures_pa:
            units = self.unit_angles_rad(float(p))
            lateral, longitudinal = self.tip_displacement_m(units)
            rows.append(
                {
                    "pressure_pa": float(p),
                    "angle_rad": float(units.sum()),
                    "lateral_m": lateral,
                    "longitudinal_m": longitudinal,
                    "units_in_contact": int(
                        np.sum(units > self.contact_angle_rad[self._unit_group])
                    ),
                }
            )
        return rows


SWEEP_PRESSURES_PA: tuple[float, ...] = tuple(1.0e3 * p for p in range(4, 17, 2))
"""003 Sec. 3.2: the seven loads 4, 6, ..., 16 kPa."""


class CavityPlant:
    """The actuator in time: chamber filling from the line, second-order bending response.

    State x: ``x[0]`` chamber absolute pressure [Pa], ``x[1]`` bend angle [rad], ``x[2]`` its
    rate [rad/s]. Input: line gauge pressure [Pa] (:meth:`set_input`). dp/dt from the orifice
    and the isentropic chamber (001_48d883bd2c40a80c.txt Eq. (19)-(22) via :mod:`pneumatics`),
    V = N w_c H_c d + S_c theta + V_dead (all units share the pressure, dV/dtheta = S_c);
    theta'' = w_n^2 (theta_eq(p) - theta) - 2 zeta w_n theta', theta_eq the static map of
    :class:`CavityActuator` tabulated on 0..30 kPa at 0.25 kPa (linear interpolation).
    """

    TABLE_MAX_PA: float = 30.0e3

    def __init__(self, params: CavityParams) -> None:
        self.params = params
        self.actuator = CavityActuator(params)
        g = params.geometry
        self._table_p = np.linspace(0.0, self.TABLE_MAX_PA, 121)
        self._table_theta = np.array([self.actuator.bend_angle_rad(p) for p in self._table_p])
        self._v0 = g.n_units * g.chamber_width_m * g.chamber_height_m * g.air_gap_m
        self._v0 += params.dynamics.dead_volume_m3
        self._u = 0.0
        self._t = 0.0
        self._x = np.array([P_ATM_PA, 0.0, 0.0])

    @property
    def state(self) -> NDArray[np.float64]:
        """Copy of x, shape (3,)."""
        return self._x.copy()

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return self._t

    def set_input(self, line_pressure_pa: float) -> None:
        """Line gauge pressure [Pa], in [0, 3e4] (the static table's range)."""
        self._u = check_number("line_pressure_pa", line_pressure_pa, 0.0, self.TABLE_MAX_PA)

    def equilibrium(self, pressure_pa: float) -> float:
        """theta_eq(p) [rad] from the table (gauge pressure, clipped to the table)."""
        return float(np.interp(pressure_pa, self._table_p, self._table_theta))

    def derivatives(self, t_s: float, x: NDArray[np.float64], u: float | None = None) -> NDArray:
        """dx/dt for state x (3,) and line gauge pressure u [Pa] (default: the held input)."""
        del t_s
        d, g = self.params.dynamics, self.params.geometry
        line = self._u if u is None else float(u)
        wn = 2.0 * math.pi * d.natural_frequency_hz
        q = float(orifice_mass_flow_kg_s(P_ATM_PA + line, x[0], d.inlet_area_m2))
        volume = self._v0 + g.air_moment_m3 * max(x[1], 0.0)
        dp = float(chamber_pressure_rate_pa_s(x[0], volume, g.air_moment_m3 * x[2], q))
        target = self.equilibrium(x[0] - P_ATM_PA)
        acc = wn * wn * (target - x[1]) - 2.0 * d.damping_ratio * wn * x[2]
        return np.array([dp, x[2], acc])

    def step(self, dt_s: float) -> None:
        """Advance dt_s with fixed RK4 substeps (deterministic, input held)."""
        for h in substeps(dt_s, self.params.dynamics.substep_s):
            self._x = rk4_step(self.derivatives, self._t, self._x, h)
            self._t += h

    def outputs(self) -> dict[str, float]:
        """Gauge pressure [Pa], angle [rad], lateral/longitudinal tip displacement [m] (the
        units' angles scaled from the static shape at this pressure to the current angle)."""
        p = self._x[0] - P_ATM_PA
        theta = float(self._x[1])
        units = self.actuator.unit_angles_rad(min(max(p, 0.0), self.TABLE_MAX_PA))
        total = float(units.sum())
        if total > 1e-12:
            units = units * (theta / total)
        else:
            units = np.full(self.params.geometry.n_units, theta / self.params.geometry.n_units)
        lateral, longitudinal = self.actuator.tip_displacement_m(units)
        return {
            "pressure_pa": float(p),
            "angle_rad": theta,
            "lateral_m": lateral,
            "longitudinal_m": longitudinal,
        }


def with_coefficients(params: CavityParams, kappa: float, contact_nm_rad: float) -> CavityParams:
    """The same design with other fitted coefficients."""
    return replace(
        params,
        design=replace(
            params.design, strain_length_factor=kappa, contact_stiffness_nm_rad=contact_nm_rad
        ),
    )
