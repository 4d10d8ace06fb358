"""Variable-stiffness gripper: fiber-reinforced actuator + Velcro-attached particle-jamming module.

Source: 002_355e6b7c7f7f9547.txt (Zhao et al. 2024), cited "002". Statics Sec. 4 Eq. (1)-(15),
stiffness Sec. 5 Eq. (16)-(31), load capacity Sec. 7.3, design optimisation Table 1.

Geometry (002 Fig. 4): semicircular chamber of radius r0 and wall t0 standing on a flat bottom
layer of thickness b0 whose lower face is the inextensible fabric (hook Velcro): the neutral
axis, stretch 1 at y = 0 (002 Eq. (3)-(4)). Fibre stretch lambda(y) = 1 + y theta / L0.
Axial nominal stress of the coil-restrained neo-Hookean wall (plane strain) s = mu (lambda -
lambda^-3) (002 text after Eq. (4); the print lost the mu and the minus sign).

Corrections (each one tested):

* **Series k2 < 0** (002 Eq. (9)-(12)). (1 + q)^-3 = 1 - 3 q + 6 q^2 + O(q^3), so
  lambda - lambda^-3 = 4 q - 6 q^2: the q^2 term is negative. The print lost every minus sign
  of Eq. (9)-(12). Derived here: M_b = 2 mu (r0+t0) (4 b0^3 theta/(3 L0) - 3 b0^4 theta^2 /
  (2 L0^2)), M_t = mu int int (4 q - 6 q^2) y (r0+tau) dalpha dtau, and with
  M_P = P S, S = 2 r0^2 (pi b0/4 + r0/3) (the first moment of the half-disc air section about
  the fabric, 002 Eq. (2) integrated):
  k1 = mu [4 (r0+t0) b0^3 + 6 I1] / (3 r0^2 L0 (pi b0/4 + r0/3)),
  k2 = -mu [3 (r0+t0) b0^4 + 6 I2] / (2 r0^2 L0^2 (pi b0/4 + r0/3)),
  I1 = int int y^2 (r0+tau), I2 = int int y^3 (r0+tau) over the wall (y = b0 + (r0+tau) sin a).
  Eq. (11) matches the print; Eq. (12) gets its minus sign (the operator between its two terms
  is a "+" inside the bracket). P(theta) = k1 theta + k2 theta^2 then has a limit point at
  theta* = k1 / (2 |k2|), P* = k1^2 / (4 |k2|) (no equilibrium above P*), which the exact
  neo-Hookean balance (``statics_form="exact"``, M_P = int mu (lambda - lambda^-3) y dA,
  monotone for every theta) does not have. Eq. (13) with k2 < 0: theta = (-k1 + sqrt(k1^2 +
  4 k2 P)) / (2 k2), the root that tends to P / k1 at small P.
* **Pressure moment = P x first moment of the air section** (002 Eq. (2), (24)-(26)). Taking
  the free body distal to a cross-section *with the air in it*, the pressure on the walls is
  internal; the only air force crossing the cut is P dA on the cut face, so M_a = sum_c P_c
  int_c y dA exactly and independently of theta (virtual work: P dV/dtheta, dV/dtheta = int y
  dA under constant curvature). 002 Eq. (24)-(26) (moments about the base point O of the lateral
  pressure, partly garbled) are replaced by this. The vacuum term Pv 2 r0 b2 (b1 + b2/2) of
  Eq. (26) is dropped: the particle skeleton carries the differential pressure (Terzaghi
  effective stress |Pv|), so the jammed cavity content transmits no net axial gauge stress
  across a cut; the vacuum only raises Ps.
* **General actuator about its own fabric** (002 Eq. (30)-(31)). Eq. (30) keeps the module's
  lever arm b1 + b2 + b3 - b0 for the actuator without module, inconsistent with Eq. (3)-(4);
  the general mode uses Eq. (3)-(8).
* **Neutral axis of the variable-stiffness finger** (002 Eq. (27)-(28)). The paper puts it at
  the module's lower face (every part stretched). The inextensible layer is the actuator's hook
  Velcro (002 Sec. 2: the constraint layer), with the loop layer glued to it (assumption (1)):
  default ``neutral_axis="actuator_fabric"``, the module below it is compressed by the bend and
  the actuator's pressure lever arm stays S of Eq. (11). ``"module_face"`` is Eq. (28) literally
  (it raises the pressure lever arm 2.3x: the 60/-30 kPa load comes out +61 % of 1313 g instead
  of -34 %; both are reported). For surfaces below the neutral axis the signed Eq. (20)-(22)
  integrals change sign; each surface's friction resists the rotation, so magnitudes are
  summed.
* **Eq. (21)** prints (L0/theta + b1 + b2/2)^2 sin^2 a - (L0/theta - (...) cos a) cos a, a
  length^2 minus a length; the factor (L0/theta + b1 + b2/2) of the second term (present in
  Eq. (20) and (22)) is restored. With sin^2 + cos^2 = 1 each Eq. (20)-(22) integral is
  R^2 theta - R rho0 sin(theta), rho0 = L0/theta, evaluated in closed form.
* **The particle friction moment M_k** (002 Eq. (20)-(23)). Literal, it sums *fully mobilised
  sliding* friction mu_f Ps over the whole cavity surface with moment arms about O of the order
  of the bend radius: with mu_f = 0.5 it is 20-60x the pressure moment at 60 kPa (tested; the
  issue's "~100x"), so a load would never rotate the jammed finger. Static friction is reactive
  and is mobilised only where the particles slip. What is done: ``jamming_form="mobilised"``
  (default) keeps the paper's dependence on geometry, theta and Ps = Pa + |Pv| and scales it by
  a mobilisation factor eta (config ``module.friction_mobilisation``, default 0.01 = the
  inverse of the stated over-prediction, an order-of-magnitude choice, NOT fitted to anything);
  ``jamming_form="paper"`` is the literal moment (eta = 1). M_k is a *capacity*: in the
  stiffness test (Eq. (29)) it resists the imposed rotation delta; in the plant it caps an
  elasto-plastic lock (see :class:`VarStiffPlant`).

Stiffness (002 Eq. (16), (29), (31)): K = [M_a + M_k - M_e](theta - delta) / delta with theta the
free equilibrium (M_a = M_e(theta)); M_a does not depend on theta (above), so
K = [M_e(theta) - M_e(theta - delta)] / delta + M_k(theta - delta) / delta, delta the test
rotation (config, 5 deg). For the general mode the first term only (Eq. (31), M_k = 0).
Note: with a neo-Hookean wall (softening: d s/d lambda = mu (1 + 3 lambda^-4) falls from 4 mu to
mu) the general K decreases with Pa; 002 Fig. 18 shows it increasing, which comes from its
theta-dependent (garbled) M_a of Eq. (24)-(26). Reported, not hidden.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.constants import GRAVITY_M_S2, P_ATM_PA, ModelError
from soft_gripper_ros.models.integrators import rk4_step, substeps
from soft_gripper_ros.models.pneumatics import _orifice_kernel, chamber_pressure_rate_pa_s
from soft_gripper_ros.models.solvers import brentq

PAPER_002: str = "002_355e6b7c7f7f9547.txt"
STATICS_FORMS: tuple[str, ...] = ("series", "exact")
JAMMING_FORMS: tuple[str, ...] = ("mobilised", "paper")
MODES: tuple[str, ...] = ("general", "variable_stiffness")
NEUTRAL_AXES: tuple[str, ...] = ("actuator_fabric", "module_face")
MIN_STRETCH: float = 0.2
"""Stretches are clipped to >= this (compression side of a strongly unbent finger only)."""


# ----------------------------------------------------------------------------- validation


def check_number(path: str, value: Any, low: float, high: float, low_open: bool = False) -> float:
    """A real number in [low, high] (or (low, high]); the message names the key path.

    :raises ModelError: with ``path=value must be in [low, high]``.
    """
    bracket = "(" if low_open else "["
    if isinstance(value, bool):
        raise ModelError(f"{path}={value!r} must be a number in {bracket}{low:g}, {high:g}]")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(
            f"{path}={value!r} must be a number in {bracket}{low:g}, {high:g}]"
        ) from None
    ok = math.isfinite(number) and (number > low if low_open else number >= low) and number <= high
    if not ok:
        raise ModelError(f"{path}={value!r} must be in {bracket}{low:g}, {high:g}]")
    return number


def check_choice(path: str, value: Any, allowed: tuple[str, ...]) -> str:
    """A string among ``allowed``; the message names the key path."""
    if value not in allowed:
        raise ModelError(f"{path}={value!r} must be one of {allowed}")
    return str(value)


def check_keys(path: str, data: Mapping[str, Any], allowed: tuple[str, ...]) -> None:
    """Reject unknown keys of a config mapping (message names the first one)."""
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        prefix = f"{path}." if path else ""
        raise ModelError(f"{prefix}{unknown[0]}: unknown key (allowed: {', '.join(allowed)})")


def _validate_fields(
    obj: Any, prefix: str, ranges: Mapping[str, tuple[float, float, bool]]
) -> None:
    for name, (low, high, low_open) in ranges.items():
        check_number(f"{prefix}{name}", getattr(obj, name), low, high, low_open)


# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class ActuatorGeometry:
    """Fiber-reinforced actuator (002 Fig. 4, Table 1 values as defaults).

    :param length_m: L0 [m] (Table 1: 200 mm).
    :param chamber_radius_m: r0 [m] (Table 1: 15 mm).
    :param wall_thickness_m: t0, semicircular wall [m] (Table 1: 2.5 mm).
    :param bottom_thickness_m: b0, flat bottom layer [m] (Table 1: 3 mm).
    """

    length_m: float = 0.200
    chamber_radius_m: float = 15.0e-3
    wall_thickness_m: float = 2.5e-3
    bottom_thickness_m: float = 3.0e-3

    def __post_init__(self) -> None:
        _validate_fields(
            self,
            "geometry.",
            {
                "length_m": (0.0, 1.0, True),
                "chamber_radius_m": (0.0, 0.1, True),
                "wall_thickness_m": (0.0, 0.05, True),
                "bottom_thickness_m": (0.0, 0.05, True),
            },
        )

    @property
    def pressure_first_moment_m3(self) -> float:
        """S = int y dA of the half-disc air section about the fabric, 2 r0^2 (pi b0/4 + r0/3)
        [m^3] (002 Eq. (2) integrated; the denominator of Eq. (11)-(12))."""
        r0, b0 = self.chamber_radius_m, self.bottom_thickness_m
        return 2.0 * r0 * r0 * (math.pi * b0 / 4.0 + r0 / 3.0)

    @property
    def chamber_area_m2(self) -> float:
        """Air cross-section pi r0^2 / 2 [m^2]."""
        return 0.5 * math.pi * self.chamber_radius_m**2


@dataclass(frozen=True)
class JammingModule:
    """Particle-jamming module under the actuator (002 Fig. 2, 9). 002 gives no dimensions.

    :param bottom_wall_m: b1, silicone wall under the particle cavity [m] (chosen 2 mm).
    :param cavity_height_m: b2, particle cavity height [m] (chosen 8 mm).
    :param middle_layer_m: b3, module top wall + actuator bottom layer [m] (chosen 2 mm + b0);
        must be >= b0 (002 Eq. (30) subtracts b0 from it).
    :param friction_coefficient: mu_f, particle/cavity-wall friction [-] (chosen 0.5).
    :param friction_mobilisation: eta, fraction of the literal M_k mobilised (see module doc).
    :param porosity: air fraction of the particle bed [-] (0.4, random loose packing).
    """

    bottom_wall_m: float = 2.0e-3
    cavity_height_m: float = 8.0e-3
    middle_layer_m: float = 5.0e-3
    friction_coefficient: float = 0.5
    friction_mobilisation: float = 0.01
    porosity: float = 0.4

    def __post_init__(self) -> None:
        _validate_fields(
            self,
            "module.",
            {
                "bottom_wall_m": (0.0, 0.05, True),
                "cavity_height_m": (0.0, 0.05, True),
                "middle_layer_m": (0.0, 0.05, True),
                "friction_coefficient": (0.0, 2.0, False),
                "friction_mobilisation": (0.0, 1.0, False),
                "porosity": (0.05, 0.95, False),
            },
        )

    @property
    def stack_height_m(self) -> float:
        """b1 + b2 + b3: height of the actuator's air section base above the module face [m]."""
        return self.bottom_wall_m + self.cavity_height_m + self.middle_layer_m


@dataclass(frozen=True)
class LoadParams:
    """Load-capacity model (ours; 002 Sec. 7.3 gives only the measurements).

    m_max g = n_f M_hold / lever, M_hold = max(0, M_a - M_e(theta_d)) + M_k(theta_d) (jammed
    module only), theta_d = theta_c - ``detach_rotation_rad``: the container is touched at
    ``contact_pressure_pa`` (theta_c = free angle of that mode there); the weight's opening
    moment first relieves the squeeze, then opens the finger against its net moment and the
    jamming lock; the container is lost once the finger has opened by the detach rotation.
    ``lever_m`` (effective lever / grip friction coefficient) is calibrated on 710.9 g at
    60 kPa (general gripper). :class:`VarStiffPlant` runs the same test in time.

    :param n_fingers: fingers (002 Fig. 12 shows 4; cancels in the calibration).
    :param contact_pressure_pa: gauge pressure at which the fingers touch the container [Pa].
    :param lever_m: effective lever [m] (calibrated).
    :param detach_rotation_rad: opening past contact at which the container is lost [rad]
        (chosen 10 deg: the lip of 002 Fig. 20's container, twice the lock rotation).
    """

    n_fingers: int = 4
    contact_pressure_pa: float = 20.0e3
    lever_m: float = 0.08
    detach_rotation_rad: float = math.radians(10.0)

    def __post_init__(self) -> None:
        check_number("load.n_fingers", self.n_fingers, 1, 8)
        _validate_fields(
            self,
            "load.",
            {
                "contact_pressure_pa": (0.0, 2.0e5, False),
                "lever_m": (0.0, 1.0, True),
                "detach_rotation_rad": (0.0, 1.0, True),
            },
        )


@dataclass(frozen=True)
class DynamicsParams:
    """Bending and filling dynamics (ours; 002 has no dynamics).

    :param inertia_kg_m2: J of the finger about its base [kg m^2] (m L0^2/20 of a 52 g bending
        silicone body plus the module, estimate).
    :param damping_nm_s_rad: C [N m s/rad] (about critical at the small-angle stiffness).
    :param actuator_inlet_area_m2: effective inlet area of the actuator chamber [m^2].
    :param vacuum_inlet_area_m2: effective area of the vacuum valve channel [m^2].
    :param actuator_dead_volume_m3: tube + fitting [m^3].
    :param vacuum_dead_volume_m3: tube + filter [m^3].
    :param substep_s: fixed RK4 substep [s].
    :param lock_rotation_rad: rotation at which the jammed lock reaches its friction capacity
        (its elastic stiffness is capacity / this; = the stiffness-test rotation delta).
    """

    inertia_kg_m2: float = 2.5e-4
    damping_nm_s_rad: float = 0.012
    actuator_inlet_area_m2: float = 1.0e-6
    vacuum_inlet_area_m2: float = 1.0e-6
    actuator_dead_volume_m3: float = 2.0e-6
    vacuum_dead_volume_m3: float = 2.0e-6
    substep_s: float = 1.0e-3
    lock_rotation_rad: float = math.radians(5.0)

    def __post_init__(self) -> None:
        _validate_fields(
            self,
            "dynamics.",
            {
                "inertia_kg_m2": (0.0, 1.0, True),
                "damping_nm_s_rad": (0.0, 10.0, True),
                "actuator_inlet_area_m2": (0.0, 1.0e-4, False),
                "vacuum_inlet_area_m2": (0.0, 1.0e-4, False),
                "actuator_dead_volume_m3": (0.0, 1.0e-3, False),
                "vacuum_dead_volume_m3": (0.0, 1.0e-3, False),
                "substep_s": (0.0, 0.01, True),
                "lock_rotation_rad": (0.0, 1.0, True),
            },
        )


@dataclass(frozen=True)
class VarStiffParams:
    """All parameters of the variable-stiffness finger.

    :param shear_modulus_pa: neo-Hookean mu [Pa]. 002 names no silicone and gives no modulus.
        Chosen 0.3 MPa (E = 0.9 MPa, a Shore ~30A casting silicone): it puts the series limit
        point of the Table 1 design at P* = 98 kPa, just above the 90 kPa top of 002 Fig. 13,
        whose angle "increases exponentially between 70-90 kPa" (Sec. 7.1).
    :param statics_form: ``"series"`` (002 Eq. (10)-(13)) or ``"exact"`` (Eq. (7)-(8)).
    :param jamming_form: ``"mobilised"`` or ``"paper"`` (module doc).
    :param mode: ``"general"`` (module detached) or ``"variable_stiffness"`` (attached).
    :param test_rotation_rad: delta of the stiffness test, 002 Eq. (16) (chosen 5 deg).
    :param neutral_axis: variable-stiffness mode: ``"actuator_fabric"`` (default) or
        ``"module_face"`` (002 Eq. (28)), see :func:`module_section`.
    """

    geometry: ActuatorGeometry = field(default_factory=ActuatorGeometry)
    module: JammingModule = field(default_factory=JammingModule)
    load: LoadParams = field(default_factory=LoadParams)
    dynamics: DynamicsParams = field(default_factory=DynamicsParams)
    shear_modulus_pa: float = 0.3e6
    statics_form: str = "exact"
    jamming_form: str = "mobilised"
    mode: str = "general"
    test_rotation_rad: float = math.radians(5.0)
    neutral_axis: str = "actuator_fabric"

    def __post_init__(self) -> None:
        check_choice("neutral_axis", self.neutral_axis, NEUTRAL_AXES)
        check_number("shear_modulus_pa", self.shear_modulus_pa, 1.0e3, 1.0e8)
        check_choice("statics_form", self.statics_form, STATICS_FORMS)
        check_choice("jamming_form", self.jamming_form, JAMMING_FORMS)
        check_choice("mode", self.mode, MODES)
        check_number("test_rotation_rad", self.test_rotation_rad, 0.0, 0.5, True)
        if self.module.middle_layer_m < self.geometry.bottom_thickness_m:
            raise ModelError(
                f"module.middle_layer_m={self.module.middle_layer_m} must be >= "
                f"geometry.bottom_thickness_m={self.geometry.bottom_thickness_m} (b3 holds b0)"
            )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> VarStiffParams:
        """Build from a config mapping (config/varstiff.yaml layout, ROS wrapper optional).

        :raises ModelError: naming the key path, value and range of a bad entry.
        """
        if "ros__parameters" in data:
            data = data["ros__parameters"]
        elif len(data) == 1 and isinstance(next(iter(data.values())), Mapping):
            inner = next(iter(data.values()))
            if "ros__parameters" in inner:
                data = inner["ros__parameters"]
        top = (
            "geometry",
            "module",
            "load",
            "dynamics",
            "shear_modulus_pa",
            "statics_form",
            "jamming_form",
            "mode",
            "test_rotation_rad",
            "neutral_axis",
        )
        check_keys("", data, top)
        kwargs: dict[str, Any] = {}
        for key, klass in (
            ("geometry", ActuatorGeometry),
            ("module", JammingModule),
            ("load", LoadParams),
            ("dynamics", DynamicsParams),
        ):
            sub = data.get(key, {}) or {}
            if not isinstance(sub, Mapping):
                raise ModelError(f"{key}={sub!r} must be a mapping")
            names = tuple(klass.__dataclass_fields__)
            check_keys(key, sub, names)
            values = {}
            for name, value in sub.items():
                if name == "n_fingers":
                    values[name] = int(check_number(f"{key}.{name}", value, 1, 8))
                else:
                    values[name] = check_number(f"{key}.{name}", value, -1e12, 1e12)
            kwargs[key] = klass(**values)
        for key in ("shear_modulus_pa", "test_rotation_rad"):
            if key in data:
                kwargs[key] = check_number(key, data[key], -1e12, 1e12)
        for key in ("statics_form", "jamming_form", "mode", "neutral_axis"):
            if key in data:
                kwargs[key] = data[key]
        return cls(**kwargs)

    def with_mode(self, mode: str) -> VarStiffParams:
        """The same finger in another mode (``"general"`` / ``"variable_stiffness"``)."""
        return replace(self, mode=mode)


# ----------------------------------------------------------------------------- sections


def _gauss(a: float, b: float, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    x, w = np.polynomial.legendre.leggauss(n)
    return a + 0.5 * (b - a) * (x + 1.0), 0.5 * (b - a) * w


@dataclass(frozen=True)
class Section:
    """Elastic cross-section as quadrature nodes: fibre heights y above the neutral axis [m]
    and area weights dA [m^2], shapes (Q,). M_e = sum s(lambda(y)) y dA."""

    height_m: NDArray[np.float64]
    weight_m2: NDArray[np.float64]


def _rect(y0: float, y1: float, width: float, n: int = 8) -> tuple[NDArray, NDArray]:
    y, w = _gauss(y0, y1, n)
    return y, w * width


def _arch(base: float, r0: float, t0: float, n_r: int = 8, n_a: int = 32) -> tuple:
    """Semicircular wall rho in [r0, r0+t0], alpha in [0, pi] at y = base + rho sin(alpha)."""
    tau, wt = _gauss(0.0, t0, n_r)
    alpha, wa = _gauss(0.0, math.pi, n_a)
    t_g, a_g = np.meshgrid(tau, alpha, indexing="ij")
    rho = r0 + t_g
    return (base + rho * np.sin(a_g)).ravel(), (np.outer(wt, wa) * rho).ravel()


def _section(parts: list[tuple[NDArray, NDArray]]) -> Section:
    return Section(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))


def general_section(geometry: ActuatorGeometry) -> Section:
    """Bottom layer (002 Eq. (3), width 2(r0+t0)) + semicircular wall (Eq. (4)), about the
    fabric. Gauss rules exact for the series polynomials to round-off (tested)."""
    r0, t0, b0 = geometry.chamber_radius_m, geometry.wall_thickness_m, geometry.bottom_thickness_m
    return _section([_rect(0.0, b0, 2.0 * (r0 + t0)), _arch(b0, r0, t0)])


def module_offset_m(geometry: ActuatorGeometry, module: JammingModule, neutral_axis: str) -> float:
    """Height of the module's lower face relative to the neutral axis [m]: 0 for
    ``"module_face"`` (002 Eq. (28)), -(b1 + b2 + b3 - b0) for ``"actuator_fabric"``."""
    if neutral_axis == "module_face":
        return 0.0
    return -(module.stack_height_m - geometry.bottom_thickness_m)


def module_section(
    geometry: ActuatorGeometry, module: JammingModule, neutral_axis: str = "actuator_fabric"
) -> Section:
    """The four parts of 002 Eq. (27)-(28): bottom wall b1, side walls (2 x t0 over the cavity
    height b2: the module is as wide as the actuator, 2(r0+t0), around a 2 r0 cavity, the width
    of Eq. (20)), middle layer b3 (module top wall + actuator bottom b0), semicircular wall.
    The particles carry no tension (002 assumption (3)); their friction is M_k.

    ``neutral_axis="module_face"``: heights from the module's lower face (002 Eq. (28)).
    ``"actuator_fabric"`` (default): from the actuator's hook/fabric layer, the inextensible
    constraint layer of 002 Sec. 2 (the loop layer glued to it does not slip, assumption (1));
    the module then lies below the neutral axis and is *compressed* by the bend, the actuator
    keeps the sections of Eq. (3)-(4).
    """
    r0, t0 = geometry.chamber_radius_m, geometry.wall_thickness_m
    b1, b2 = module.bottom_wall_m, module.cavity_height_m
    base = module_offset_m(geometry, module, neutral_axis)
    top = base + module.stack_height_m
    return _section(
        [
            _rect(base, base + b1, 2.0 * (r0 + t0)),
            _rect(base + b1, base + b1 + b2, 2.0 * t0),
            _rect(base + b1 + b2, top, 2.0 * (r0 + t0)),
            _arch(top, r0, t0),
        ]
    )


# ----------------------------------------------------------------------------- statics


def series_coefficients(geometry: ActuatorGeometry, shear_modulus_pa: float) -> tuple[float, float]:
    """k1 [Pa/rad] and k2 [Pa/rad^2] of P = k1 theta + k2 theta^2, 002 Eq. (10)-(12) with the
    sign correction of the module doc (k2 < 0)."""
    sec = general_section(geometry)
    y, w = sec.height_m, sec.weight_m2
    s = geometry.pressure_first_moment_m3 * geometry.length_m
    k1 = 4.0 * shear_modulus_pa * float(np.sum(w * y * y)) / s
    k2 = -6.0 * shear_modulus_pa * float(np.sum(w * y**3)) / (s * geometry.length_m)
    return k1, k2


def limit_point(geometry: ActuatorGeometry, shear_modulus_pa: float) -> tuple[float, float]:
    """(theta* [rad], P* [Pa]) of the series form: theta* = k1/(2|k2|), P* = k1^2/(4|k2|)."""
    k1, k2 = series_coefficients(geometry, shear_modulus_pa)
    return k1 / (2.0 * abs(k2)), k1 * k1 / (4.0 * abs(k2))


def series_angle_rad(
    pressure_pa: float, geometry: ActuatorGeometry, shear_modulus_pa: float
) -> float:
    """002 Eq. (13) with k2 < 0: theta = (-k1 + sqrt(k1^2 + 4 k2 P)) / (2 k2) [rad].

    :returns: nan above the limit point P* (no equilibrium of the series form).
    """
    k1, k2 = series_coefficients(geometry, shear_modulus_pa)
    disc = k1 * k1 + 4.0 * k2 * pressure_pa
    if disc < 0.0:
        return math.nan
    return (-k1 + math.sqrt(disc)) / (2.0 * k2) if pressure_pa != 0.0 else 0.0


def elastic_moment_nm(
    theta_rad: float | NDArray[np.float64],
    section: Section,
    length_m: float,
    shear_modulus_pa: float,
    form: str = "exact",
) -> NDArray[np.float64]:
    """M_e = int s(lambda) y dA [N m], s = mu (lambda - lambda^-3) (exact, 002 Eq. (7)-(8),
    (27)-(28)) or mu (4 q - 6 q^2), q = y theta/L0 (series, Eq. (9)-(10)).

    :param theta_rad: bend angle(s) [rad], scalar or shape (K,).
    :returns: shape of ``theta_rad``.
    """
    th = np.asarray(theta_rad, dtype=np.float64)
    q = np.multiply.outer(th, section.height_m / length_m)
    if form == "series":
        s = 4.0 * q - 6.0 * q * q
    else:
        lam = np.maximum(1.0 + q, MIN_STRETCH)
        s = lam - lam**-3
    return shear_modulus_pa * (s @ (section.height_m * section.weight_m2))


class VarStiffStatics:
    """Statics and stiffness of one finger in its mode (002 Sec. 4-5); precomputes sections.

    :param params: the finger.
    """

    def __init__(self, params: VarStiffParams) -> None:
        self.params = params
        g, m = params.geometry, params.module
        self.general = general_section(g)
        self.module = module_section(g, m, params.neutral_axis)
        self.section = self.general if params.mode == "general" else self.module
        vs_face = params.mode != "general" and params.neutral_axis == "module_face"
        self.air_moment_m3 = (
            0.5 * math.pi * g.chamber_radius_m**2 * m.stack_height_m
            + 2.0 * g.chamber_radius_m**3 / 3.0
            if vs_face
            else g.pressure_first_moment_m3
        )
        """S_a [m^3]: first moment of the actuator's air section about the neutral axis."""
        self.module_offset_m = module_offset_m(g, m, params.neutral_axis)
        """Height of the module's lower face above the neutral axis [m] (VS mode)."""
        self._scalar_section: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    # --- moments -------------------------------------------------------------------------
    def pressure_moment_nm(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """M_a = Pa S_a [N m] (gauge; module doc correction of 002 Eq. (24)-(26)).

        The Pv term of Eq. (26) (Pv on the cavity's cut face) is dropped: the particle skeleton
        carries the differential pressure (effective stress sigma' = |Pv|, Terzaghi), so the
        total axial stress of the jammed cavity content on a cut is 0 gauge and the vacuum
        exerts no net moment; it only raises Ps. ``pv_pa`` is accepted for symmetry.
        """
        del pv_pa
        return pa_pa * self.air_moment_m3

    def elastic_moment_nm(self, theta_rad: float | NDArray) -> NDArray[np.float64]:
        """M_e(theta) of this mode's section [N m] (002 Eq. (7)-(8) or (27)-(28)); a scalar
        angle takes the compiled quadrature (varstiff_kernel.elastic_moment: the same nodes,
        summed in index order), an array the numpy one."""
        p = self.params
        if isinstance(theta_rad, float):
            from soft_gripper_ros.models.varstiff_kernel import elastic_moment

            if self._scalar_section is None:
                sec, length = self.section, p.geometry.length_m
                self._scalar_section = (
                    np.ascontiguousarray(sec.height_m / length, dtype=np.float64),
                    np.ascontiguousarray(sec.height_m * sec.weight_m2, dtype=np.float64),
                )
            hl, hw = self._scalar_section
            return np.float64(elastic_moment(
                theta_rad, hl, hw, p.shear_modulus_pa, p.statics_form == "series", MIN_STRETCH
            ))  # fmt: skip
        return elastic_moment_nm(
            theta_rad, self.section, p.geometry.length_m, p.shear_modulus_pa, p.statics_form
        )

    def friction_capacity_nm(self, theta_rad: float, pa_pa: float, pv_pa: float) -> float:
        """M_k [N m], 002 Eq. (20)-(23) (Eq. (21) corrected), times eta for ``"mobilised"``.

        Zero in the general mode. Ps = max(Pa, 0) + |min(Pv, 0)| (002 text after Eq. (20)).
        """
        p = self.params
        if p.mode == "general":
            return 0.0
        eta = 1.0 if p.jamming_form == "paper" else p.module.friction_mobilisation
        return eta * literal_friction_moment_nm(
            theta_rad,
            max(pa_pa, 0.0) + abs(min(pv_pa, 0.0)),
            p.geometry,
            p.module,
            self.module_offset_m,
        )

    # --- equilibrium, stiffness ------------------------------------------------------------
    def equilibrium_angle_rad(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """Free bending angle: M_a(Pa, Pv) = M_e(theta) [rad] (002 Eq. (1) / (17) with M_F = 0,
        M_k = 0: friction is reactive and carries nothing in free bending).

        :returns: nan for the series form above its limit point.
        """
        target = self.pressure_moment_nm(pa_pa, pv_pa)
        if target == 0.0:
            return 0.0
        if self.params.statics_form == "series" and self.params.mode == "general":
            return series_angle_rad(pa_pa, self.params.geometry, self.params.shear_modulus_pa)
        f = lambda th: float(self.elastic_moment_nm(th)) - target  # noqa: E731
        if self.params.statics_form == "series":
            k = self._series_peak()
            if not math.isfinite(k) or target > float(self.elastic_moment_nm(k)):
                return math.nan
            return float(brentq(f, -1.0, k, xtol=1e-12))
        length = self.params.geometry.length_m
        low = -(1.0 - MIN_STRETCH) * length / float(self.section.height_m.max())
        if f(low) > 0.0:
            return low
        high = 1.0
        while f(high) < 0.0:
            high *= 2.0
            if high > 1.0e3:
                raise ModelError(f"pa_pa={pa_pa}: no equilibrium found")
        return float(brentq(f, low, high, xtol=1e-12))

    def _series_peak(self) -> float:
        """theta of the series moment's maximum, L0 sum(w y^2) / (3 sum(w y^3)) [rad] (nan if
        the series moment has none)."""
        y, w = self.section.height_m, self.section.weight_m2
        cubic = float(np.sum(w * y**3))
        if cubic <= 0.0:
            return math.nan
        return float(self.params.geometry.length_m * np.sum(w * y * y) / (3.0 * cubic))

    def stiffness_nm_rad(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """Rotational stiffness K [N m/rad], 002 Eq. (29) (variable stiffness) / (31) (general):
        K = [M_e(theta) - M_e(theta - delta) + M_k(theta - delta)] / delta (module doc)."""
        delta = self.params.test_rotation_rad
        theta = self.equilibrium_angle_rad(pa_pa, pv_pa)
        if not math.isfinite(theta):
            return math.nan
        me = self.elastic_moment_nm(np.array([theta, theta - delta]))
        mk = self.friction_capacity_nm(theta - delta, pa_pa, pv_pa)
        return float((me[0] - me[1] + mk) / delta)

    # --- load capacity -------------------------------------------------------------------
    def holding_moment_nm(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """M_hold = max(0, M_a - M_e(theta_d)) + M_k(theta_d) [N m] (see :class:`LoadParams`)."""
        load = self.params.load
        theta_c = self.equilibrium_angle_rad(load.contact_pressure_pa, 0.0)
        if not math.isfinite(theta_c):
            return math.nan
        theta_d = theta_c - load.detach_rotation_rad
        net = self.pressure_moment_nm(pa_pa, pv_pa) - float(self.elastic_moment_nm(theta_d))
        return max(net, 0.0) + self.friction_capacity_nm(theta_d, pa_pa, pv_pa)

    def max_load_kg(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """Maximum held mass m_max = n_f M_hold / (g lever) [kg] (002 Sec. 7.3 quantity)."""
        load = self.params.load
        return load.n_fingers * self.holding_moment_nm(pa_pa, pv_pa) / (GRAVITY_M_S2 * load.lever_m)


def centerline_m(theta_rad: float, length_m: float, n_points: int = 21) -> NDArray[np.float64]:
    """Constant-curvature neutral line (002 Sec. 4 assumption) from the base, shape
    (n_points, 2) as (axial z, lateral x towards the bending side) [m]; for the 3-D view."""
    s = np.linspace(0.0, 1.0, int(check_number("n_points", n_points, 2, 10000)))
    th = float(theta_rad)
    if abs(th) < 1e-9:
        return np.column_stack([s * length_m, np.zeros_like(s)])
    radius = length_m / th
    return np.column_stack([radius * np.sin(th * s), radius * (1.0 - np.cos(th * s))])


def literal_friction_moment_nm(
    theta_rad: float,
    ps_pa: float,
    geometry: ActuatorGeometry,
    module: JammingModule,
    face_offset_m: float = 0.0,
) -> float:
    """002 Eq. (20)-(23) literally (fully mobilised friction, moments about O) [N m].

    Each integral int_0^theta [R^2 sin^2 a - R (rho0 - R cos a) cos a] da = R^2 theta -
    R rho0 sin(theta), rho0 = L0/theta, R = rho0 + offset; evaluated stably as
    L0^2 (theta - sin theta)/theta^2 + c L0 (2 theta - sin theta)/theta + c^2 theta.

    :param face_offset_m: height of the module's lower face above the neutral axis (0 in the
        paper's Eq. (20)-(22); negative with the neutral axis at the actuator fabric).
    :returns: the capacity, >= 0 (sum of the surfaces' moment magnitudes).
    """
    th = abs(float(theta_rad))
    length = geometry.length_m
    if th < 1.0e-4:
        t_minus_s = th / 6.0 - th**3 / 120.0  # (theta - sin theta) / theta^2
        two_minus = 1.0 + th * th / 6.0  # (2 theta - sin theta) / theta
    else:
        t_minus_s = (th - math.sin(th)) / (th * th)
        two_minus = (2.0 * th - math.sin(th)) / th

    def arc(offset: float) -> float:
        return length * length * t_minus_s + offset * length * two_minus + offset * offset * th

    b1, b2, c = module.bottom_wall_m, module.cavity_height_m, face_offset_m
    r0 = geometry.chamber_radius_m
    mu_ps = module.friction_coefficient * ps_pa
    # each surface's friction resists the rotation: its moment magnitude counts (below the
    # neutral axis, offset < 0, the signed integral of Eq. (20)-(22) changes sign)
    return mu_ps * (
        2.0 * r0 * abs(arc(c + b1))
        + 2.0 * b2 * abs(arc(c + b1 + 0.5 * b2))
        + 2.0 * r0 * abs(arc(c + b1 + b2))
    )


# ----------------------------------------------------------------------------- plant

STATE_NAMES: tuple[str, ...] = (
    "actuator_pressure_pa",
    "cavity_pressure_pa",
    "theta_rad",
    "omega_rad_s",
    "lock_moment_nm",
)
"""State layout of :class:`VarStiffPlant` (absolute pressures)."""


class VarStiffPlant:
    """One finger in time: chamber filling through the valves, bending, jamming lock.

    State x (SI), :data:`STATE_NAMES`: ``x[0]`` actuator chamber absolute pressure [Pa],
    ``x[1]`` particle-cavity absolute pressure [Pa], ``x[2]`` bend angle theta [rad],
    ``x[3]`` angular velocity [rad/s], ``x[4]`` moment of the jamming lock on the finger [N m].

    Input u = (Pa line gauge pressure [Pa], Pv line gauge pressure [Pa], external opening
    moment on the finger [N m]); set with :meth:`set_input`, held over a :meth:`step`. The load
    test: :meth:`set_container`, then raise the moment of the mass (:meth:`mass_to_moment_nm`)
    until :meth:`detached`; it detaches at the static :meth:`VarStiffStatics.max_load_kg`
    (tested).

    Equations: chambers filled through the valve orifice from the line (002 has no valve model:
    001_48d883bd2c40a80c.txt Eq. (19)-(22) via :mod:`pneumatics`), actuator volume
    V = A L0 + S_a theta + V_dead (dV/dtheta = S_a, virtual work), cavity air volume
    porosity 2 r0 b2 L0 + V_dead (particles fill the rest, fixed); bending
    J theta'' + C theta' = M_a(Pa) - M_e(theta) + M_lock - M_ext. The jammed module (mode
    ``variable_stiffness``, cavity below ``-jam_onset_pa``) is an elasto-plastic lock:
    dM_lock/dt = -K_l omega (stick), held at +-M_k(theta, Ps) while pushed beyond it (slip),
    K_l = M_k / lock_rotation (the stiffness-test rotation: Eq. (29)'s M_k / delta). Without
    vacuum the loose bed flows and the finger bends freely (002 Sec. 7.1: the VS finger "bends
    well"); bending at Pa then applying Pv stiffens and holds the shape.
    """

    jam_onset_pa: float = 5.0e3
    """|Pv| [Pa] above which the particle bed counts as jammed in the plant."""
    container_stiffness_nm_rad: float = 50.0
    """Penalty stiffness of the finger/container contact [N m/rad] (stiff against the finger's
    ~0.1-1 N m/rad; with J = 2.5e-4 kg m^2 its period is 14 ms, resolved by the 1 ms RK4)."""
    container_damping_ratio: float = 0.7
    """Damping ratio of the contact penalty [-]."""

    def __init__(self, params: VarStiffParams) -> None:
        self.params = params
        self.statics = VarStiffStatics(params)
        g, m, d = params.geometry, params.module, params.dynamics
        self._v0_a = g.chamber_area_m2 * g.length_m + d.actuator_dead_volume_m3
        self._v_cav = (
            m.porosity * 2.0 * g.chamber_radius_m * m.cavity_height_m * g.length_m
            + d.vacuum_dead_volume_m3
        )
        self._inlet_area_m2 = np.array([d.actuator_inlet_area_m2, d.vacuum_inlet_area_m2])
        self.contact_angle_rad = self.statics.equilibrium_angle_rad(params.load.contact_pressure_pa)
        """theta_c [rad]: the finger touches the container there (this mode's free angle at
        ``load.contact_pressure_pa``, as :meth:`VarStiffStatics.holding_moment_nm`)."""
        self._contact_damping = (
            2.0
            * self.container_damping_ratio
            * math.sqrt(self.container_stiffness_nm_rad * d.inertia_kg_m2)
        )
        self.container_present = False
        self._u = np.zeros(3)
        self._t = 0.0
        self._x = self.initial_state()

    @staticmethod
    def initial_state() -> NDArray[np.float64]:
        """Vented, straight, at rest, lock free: (P_ATM, P_ATM, 0, 0, 0)."""
        return np.array([P_ATM_PA, P_ATM_PA, 0.0, 0.0, 0.0])

    @property
    def state(self) -> NDArray[np.float64]:
        """Copy of x, shape (5,)."""
        return self._x.copy()

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return self._t

    def set_state(self, x: NDArray[np.float64]) -> None:
        """Replace x (shape (5,))."""
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (5,):
            raise ModelError(f"state shape={x.shape} must be (5,)")
        self._x = x.copy()

    def set_input(self, pa_line_pa: float, pv_line_pa: float = 0.0, load_nm: float = 0.0) -> None:
        """Line pressures (gauge) [Pa] and the external opening moment [N m].

        :raises ModelError: Pa outside [0, 3e5], Pv outside [-9e4, 0], load outside [-100, 100].
        """
        check_number("pa_line_pa", pa_line_pa, 0.0, 3.0e5)
        check_number("pv_line_pa", pv_line_pa, -9.0e4, 0.0)
        check_number("load_nm", load_nm, -100.0, 100.0)
        self._u = np.array([pa_line_pa, pv_line_pa, load_nm])

    def set_container(self, present: bool) -> None:
        """Put the container of the load test (002 Sec. 7.3) between the fingers, or remove it.
        Present, it blocks the bend at :attr:`contact_angle_rad` (the squeeze is the contact
        moment)."""
        self.container_present = bool(present)

    def mass_to_moment_nm(self, mass_kg: float) -> float:
        """Opening moment per finger of a held mass, m g lever / n_f [N m] (the load model of
        :class:`LoadParams`, inverted)."""
        load = self.params.load
        return (
            check_number("mass_kg", mass_kg, 0.0, 100.0)
            * GRAVITY_M_S2
            * load.lever_m
            / (load.n_fingers)
        )

    def contact_moment_nm(self, x: NDArray[np.float64]) -> float:
        """Container reaction on the finger [N m] (<= 0: it only pushes the finger open)."""
        if not self.container_present or x[2] <= self.contact_angle_rad:
            return 0.0
        push = self.container_stiffness_nm_rad * (x[2] - self.contact_angle_rad)
        return -max(push + self._contact_damping * x[3], 0.0)

    def detached(self) -> bool:
        """The container is lost: with a container present, the finger opened by more than
        ``load.detach_rotation_rad`` past the contact angle."""
        slip = self.params.load.detach_rotation_rad
        return self.container_present and self._x[2] < self.contact_angle_rad - slip

    def lock_capacity_nm(self, x: NDArray[np.float64]) -> float:
        """M_k capacity of the lock at state x [N m] (0: general mode or bed not jammed)."""
        pv = x[1] - P_ATM_PA
        if pv > -self.jam_onset_pa:
            return 0.0
        return self.statics.friction_capacity_nm(x[2], x[0] - P_ATM_PA, pv)

    def derivatives(self, t_s: float, x: NDArray[np.float64], u: NDArray | None = None) -> NDArray:
        """dx/dt for state x, shape (5,), and input u = (Pa line, Pv line, M_ext) (default: the
        input held by :meth:`set_input`)."""
        del t_s
        u = self._u if u is None else np.asarray(u, dtype=np.float64)
        d = self.params.dynamics
        st = self.statics
        cap = self.lock_capacity_nm(x)
        lock = min(max(x[4], -cap), cap)
        moment = st.pressure_moment_nm(x[0] - P_ATM_PA) - float(st.elastic_moment_nm(x[2]))
        moment += lock + self.contact_moment_nm(x) - u[2]
        alpha = (moment - d.damping_nm_s_rad * x[3]) / d.inertia_kg_m2
        dlock = -cap / d.lock_rotation_rad * x[3] if cap > 0.0 else -x[4] / d.substep_s
        if cap > 0.0 and abs(lock) >= cap and dlock * lock > 0.0:
            dlock = 0.0  # slipping: held at the capacity
        # both chambers at once: the unchecked orifice kernel of 001 Eq. (21)-(22) (as the
        # E-Gripper plant's hot loop); the checked API is orifice_mass_flow_kg_s
        flow = _orifice_kernel(P_ATM_PA + u[:2], x[:2], self._inlet_area_m2)
        volume = np.array([self._v0_a + st.air_moment_m3 * x[2], self._v_cav])
        rate = np.array([st.air_moment_m3 * x[3], 0.0])
        dpa, dpv = chamber_pressure_rate_pa_s(x[:2], volume, rate, flow)
        return np.array([dpa, dpv, x[3], alpha, dlock])

    def step(self, dt_s: float) -> None:
        """Advance dt_s with fixed RK4 substeps (deterministic; input held); the lock moment is
        clipped to its capacity after each substep."""
        for h in substeps(dt_s, self.params.dynamics.substep_s):
            self._x = rk4_step(self.derivatives, self._t, self._x, h)
            cap = self.lock_capacity_nm(self._x)
            self._x[4] = min(max(self._x[4], -cap), cap)
            self._t += h

    def outputs(self) -> dict[str, float]:
        """Gauge pressures [Pa], theta [rad], omega [rad/s], lock and container moments [N m],
        ``detached`` (1.0 / 0.0)."""
        x = self._x
        return {
            "actuator_pressure_pa": float(x[0] - P_ATM_PA),
            "cavity_pressure_pa": float(x[1] - P_ATM_PA),
            "theta_rad": float(x[2]),
            "omega_rad_s": float(x[3]),
            "lock_moment_nm": float(x[4]),
            "contact_moment_nm": self.contact_moment_nm(x),
            "detached": float(self.detached()),
        }

    def equilibrium(self, pa_pa: float, pv_pa: float = 0.0) -> float:
        """Static free angle at gauge pressures (Pa, Pv) [rad] (:class:`VarStiffStatics`)."""
        return self.statics.equilibrium_angle_rad(pa_pa, pv_pa)


# ----------------------------------------------------------------------------- design (GA)

TABLE1_MM: dict[str, float] = {"t0": 2.5, "r0": 15.0, "b0": 3.0}
"""002 Table 1: optimised wall t0, chamber radius r0, bottom layer b0 [mm] (L0 = 200, n = 35)."""

DESIGN_BOUNDS_MM: tuple[tuple[float, float], ...] = ((2.5, 4.0), (10.0, 15.0), (3.0, 4.5))
"""Box constraints of 002 Eq. (15) on (t0, r0, b0) [mm]."""

DESIGN_PRESSURE_PA: float = 60.0e3
"""Pressure at which the GA maximises theta (002 does not say; 60 kPa, the load-test pressure,
below the limit point P* of every feasible design with the chosen mu)."""


@dataclass(frozen=True)
class DesignResult:
    """Outcome of :func:`optimise_design`: optimum (t0, r0, b0) [mm], theta there [rad], the
    optimiser's message and number of evaluations."""

    t0_mm: float
    r0_mm: float
    b0_mm: float
    theta_rad: float
    message: str
    nfev: int


def design_objective(
    x_mm: NDArray[np.float64],
    length_m: float = 0.200,
    shear_modulus_pa: float = 0.3e6,
    pressure_pa: float = DESIGN_PRESSURE_PA,
) -> float:
    """002 Eq. (14): min 1/theta, theta = Eq. (13) at ``pressure_pa`` for (t0, r0, b0) [mm].

    Beyond the series limit point (no equilibrium) the value is 1/theta* + (P/P* - 1) (worse
    than any design that still has an equilibrium, continuous at P*).
    """
    t0, r0, b0 = (float(v) * 1e-3 for v in x_mm)
    geometry = ActuatorGeometry(length_m, r0, t0, b0)
    theta = series_angle_rad(pressure_pa, geometry, shear_modulus_pa)
    if math.isfinite(theta) and theta > 0.0:
        return 1.0 / theta
    theta_star, p_star = limit_point(geometry, shear_modulus_pa)
    return 1.0 / theta_star + (pressure_pa / p_star - 1.0)


def optimise_design(
    seed: int = 0,
    popsize: int = 15,
    maxiter: int = 200,
    length_m: float = 0.200,
    shear_modulus_pa: float = 0.3e6,
    pressure_pa: float = DESIGN_PRESSURE_PA,
    polish: bool = True,
) -> DesignResult:
    """The paper's GA (002 Sec. 4, Eq. (14)-(15)) with scipy's differential evolution.

    Constraints of Eq. (15): the box :data:`DESIGN_BOUNDS_MM`, 1 < b0/t0 <= 2.5 and
    15 <= r0 + t0 <= 20 mm as linear constraints (b0 - t0 >= 1e-6, b0 - 2.5 t0 <= 0). The
    default budget is the full run; the test uses a small seeded population.

    :returns: the optimum, expected at Table 1 (t0 = 2.5, r0 = 15, b0 = 3 mm).
    """
    from scipy.optimize import LinearConstraint, differential_evolution

    constraints = LinearConstraint(
        np.array([[-1.0, 0.0, 1.0], [-2.5, 0.0, 1.0], [1.0, 1.0, 0.0]]),
        np.array([1.0e-6, -np.inf, 15.0]),
        np.array([np.inf, 0.0, 20.0]),
    )
    result = differential_evolution(
        design_objective,
        DESIGN_BOUNDS_MM,
        args=(length_m, shear_modulus_pa, pressure_pa),
        constraints=constraints,
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        tol=1e-10,
        polish=polish,
    )
    t0, r0, b0 = (float(v) for v in result.x)
    return DesignResult(t0, r0, b0, 1.0 / float(result.fun), str(result.message), int(result.nfev))
