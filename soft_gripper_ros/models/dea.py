"""Rigid-flexible DEA finger: VHB 4910 membrane wound on a compressed spring (statics).

Source: 000_8ebb97c6a9db4847.txt (Ouyang et al. 2022), cited "000": Sec. 2.2 Eq. (1)-(9),
Table 1, Sec. 2.3, Sec. 3.1. Dynamics (Eq. (5) inertia, Eq. (7) relaxation) are in
:mod:`soft_gripper_ros.models.dea_plant`; this module holds the parameters, the winding
kinematics, the section forces, the static equilibrium and the breakdown criterion.

Model (one finger; SI units)
----------------------------
*Winding* (000 Eq. (1)-(2)). n layers of VHB 4910 (t0 = 1 mm) pre-stretched equibiaxially by
lambda_p, wound on a spring of free length h0 = 80 mm compressed by c (20-40 mm) to the wound
length h_w = h0 - c = lambda_t h0. Eq. (1) lambda_1 L1 = lambda_t h0: the membrane's axial length
equals the compressed spring; Eq. (2) lambda_2 L2 = pi R: its circumference equals the spring's
(R printed "outer diameter": pi R is then the circumference). With one electrode covering half the
circumference, 20 mm wide (000 Sec. 3.1 step 2), the circumference is 40 mm and the spring outer
diameter 40 mm / pi = 12.7 mm (a derived parameter, see config/dea.yaml). The circumferential
stretch stays lambda_2 = lambda_p (the coils hold the diameter); lambda_3 = 1/(lambda_1 lambda_2).

*Active section.* The electrode is 35 mm long on the wound (pre-stretched) membrane; the finger
bends only there (the rest of the finger is a symmetric, self-equilibrated section: no moment).
The section has reference (unstretched) membrane length L1s = 35 mm / lambda_p, spring free
length s0 = 35 mm / lambda_t and axial rate K_s = K h0 / s0 (a uniform spring). Its state is the
spring-axis length s and the bending angle theta at constant curvature.

*Two-fibre kinematics* (000 Eq. (8)-(9)). Each half of the membrane is lumped into one fibre at
its centroid y_c = 2 R_m / pi (R_m = mean membrane radius): the concave (passive, "a") fibre has
length s - y_c theta, the convex (electroded, "b") fibre s + y_c theta, so lambda_1 =
(lambda_1a + lambda_1b)/2 = s / L1s (Eq. (8)) and theta = (lambda_1b - lambda_1a) L1s / (2 y_c)
(Eq. (9)). Correction: Eq. (9) calls r "the curvature radius"; for the equation to hold for an
arc (fibre lengths differing by theta x their distance) r must be the half-distance between the
two fibres, here y_c; the curvature radius is s / theta.

*Section forces* (the consistent form of 000 Eq. (5)-(6)). Fibre tension per half:

    F_h = n (t0 L2 / 2) [ s_1(lambda_1h, lambda_2) + s_B - e_h eps (U / t0)^2 lambda_1h lambda_2^2 ]

with s_1 the Ogden nominal stress (:mod:`ogden`, 000 Eq. (4), Table 1), s_B the non-equilibrium
(viscous) branch of Eq. (7) (zero at rest, :mod:`dea_plant`), e_h = 1 on the electroded half and
0 on the other, eps = eps_r eps_0. The last term is the Maxwell stress: with the ideal-dielectric
free energy W + D~^2 / (2 eps lambda_1^2 lambda_2^2) (D~ = Q / (L1 L2), nominal displacement) at
fixed voltage, d/dlambda_1 of -(eps/2) (U lambda_1 lambda_2 / t0)^2 gives eps (U/t0)^2 lambda_1
lambda_2^2, i.e. a true in-plane stress -eps E^2 with E = U / t (t = t0 / (lambda_1 lambda_2)).
Balance of the section (total potential Pi(s, theta), generalised forces):

    Q_s     = K_s (s0 - s) - F_a - F_b            = 0       (axial, Eq. (6) at rest)
    Q_theta = -(B / L_e) theta - y_c (F_b - F_a)  = 0       (bending, Eq. (8)-(9))

B = the spring's equivalent flexural rigidity at its wound length [N m^2] (not in the paper:
calibrated, config/dea_calibration.yaml), L_e = the electrode length (35 mm). The rotational
stiffness B / L_e of the coils under the electrode does not change when the section lengthens: a
helical spring's angular compliance is set by its wire length (its N coils), not by its pitch
(Wahl, Mechanical Springs, 1963, bending of helical springs: theta = M x const(N, D_m, d, E, G)).
A beam of constant B (k = B / s) was the first version; it gave 7.02 / 6.70 mm for the 1-layer
325 / 350 % fingers instead of 6.27 / 5.96 mm now; the change is physics, not a fit (either way one
of the two predictions is outside +-10 %).

*Eq. (6) correction.* 000 Eq. (6) prints the electric term as U eps lambda / L0^2, which has the
unit C/m^3, not Pa: the electrostatic energy is quadratic in U, so its stretch derivative is
quadratic in U. The consistent term, in the paper's equibiaxial notation (lambda_1 = lambda_2 =
lambda, t0 = L0, both in-plane stretches varying with lambda), is 2 eps U^2 lambda^3 / L0^2; in
this model lambda_2 is held by the spring and only lambda_1 varies, which gives the term
eps (U/t0)^2 lambda_1 lambda_2^2 above. The Ogden side of Eq. (6) as printed,
sum mu_i/alpha_i (2 lambda^a - lambda^-3a), is not the derivative of Eq. (4) either: the
derivative dW/dlambda_1 of Eq. (4) is used. Eq. (3) X = Q/(L1 L2 lambda) is replaced by the
nominal D~ = Q/(L1 L2) with the lambda_1^2 lambda_2^2 of the ideal dielectric in the energy.
Consequences tested: U = 0 -> theta = 0; theta ~ U^2 at small U; the thickness falls as
lambda_p^-2 with the pre-stretch.

*Wrinkling: modelled* (``wrinkling: true``, the default). A membrane cannot carry compression:
when the Maxwell stress exceeds the elastic stress of the electroded half, its tension is set to
0 (tension-field theory), F_h = max(F_h, 0), with the thickness still taken from the span stretch
(the material stretch of the wrinkled state is not resolved). With Table 1's soft law and
eps_r = 4.5 the electroded half reaches zero tension below 5.4 kV in all four of the paper's
fingers (at 3.97-4.54 kV), so this choice decides the bending at 5.4 kV (beyond the wrinkle voltage the bending
saturates: the moment is y_c F_a). Why: a solid film would carry compression it cannot carry.
Without the cut-off the electroded half carries a nominal stress of about -100 to -230 kPa at
5.4 kV, while a 50-70 um film spanning the ~1.3 mm gap between two coils buckles under ~1 kPa
(pi^2 E t^2 / (3 (1 - nu^2) a^2), E = 3 mu_0 = 48 kPa). Mechanically the solid film does have a
stable 12.51 mm at 5.4 kV (B = 3.03e-4 N m^2, session-6 study), but that finger breaks down at
5.29 kV with the breakdown law of config/dea.yaml, so the calibration fails there (tested).
``wrinkling: false`` keeps the compressive stress (a solid model, like the paper's COMSOL one) for
comparison; the static ramp then reports an instability (``stable`` False) when there is one.

*Why the 1-layer 350 % prediction misses* (-13.8 %; test/test_dea_prestretch.py). Once the
electroded half is slack, (B / L_e) theta = y_c F_a with F_a = n t0 (L2 / 2) s_1(lambda_1a,
lambda_p) and L2 = 40 mm / lambda_p: Table 1's law is a near constant-force string (s_1 grows
2.5 % from 325 to 350 % while lambda_p grows 7.7 %), so the saturated bending falls as the
pre-stretch rises (ratio 0.950, whatever the spring's axial rate, the number of fibres per half,
or a relaxed-energy treatment of the slack film). While the film is still taut (1-4 kV) the
model has the paper's trend (ratio 1.17-1.19; paper 1.14, its FEM 1.17). The electroded half of
the 1-layer fingers goes slack at 4.39 / 3.97 kV, below the 5.4 kV of the measurements: a
stiffer or stretch-dependent material law than Table 1's, or a lower permittivity, would keep
them taut, but nothing in 000 fixes either, and fitting them to the prediction points is not
allowed.

*Dielectric breakdown.* The field of the electroded half E = U lambda_1b lambda_2 / t0 is compared
with a strength that falls with thinner membranes,
E_b(t) = E_ref (t / t_ref)^beta f_n^(n - 1) (beta > 0; f_n < 1 for stacked layers: 000 Sec. 3.2.2,
"the extrusion between the DE membranes affects the uniformity of the carbon paste ... decrease
of the breakdown voltage"). Literature on VHB 4910 usually reports a breakdown *field* that rises
with pre-stretch; the paper reports a breakdown *voltage* that falls with thinner membranes and
attributes the low 2-layer 350 % result to it. The parameters are chosen in config/dea.yaml.
When E >= E_b the finger reports breakdown (state at the breakdown voltage) instead of bending
further.

*Reported angle and displacement.* theta is the bending angle of the active section; the tip
displacement is reported as delta = L_lever tan(theta), L_lever = 35 mm (the electrode length),
which is the pairing of the paper's numbers (12.51 mm <-> 19.66 deg, 13.01 mm <-> 20.39 deg).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.ogden import (
    PAPER_000,
    OgdenMaterial,
    nominal_stress_pa,
)
from soft_gripper_ros.models.solvers import brentq, root

VACUUM_PERMITTIVITY_F_M: float = 8.8541878128e-12
"""eps_0 [F/m] (CODATA 2018)."""


# ----------------------------------------------------------------------------- validation


def _number(path: str, value: Any, low: float, high: float, low_open: bool = False) -> float:
    """Validate a real number in [low, high] (or (low, high]); the message names the key path."""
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


def _check_fields(section: str, obj: Any, ranges: Mapping[str, tuple[float, float, bool]]) -> None:
    for name, (low, high, low_open) in ranges.items():
        object.__setattr__(
            obj, name, _number(f"{section}.{name}", getattr(obj, name), low, high, low_open)
        )


# ----------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class MembraneParams:
    """The VHB 4910 membrane (000 Sec. 2.1-2.3, Table 1).

    :param layers: number of wound layers n, 1 or 2 (000 Sec. 2.3.4).
    :param prestretch: equibiaxial pre-stretch lambda_p [-] (3.25 = "325 %"), [1.5, 5].
    :param thickness_0_m: unstretched thickness t0 [m] (VHB 4910: 1 mm), (0, 0.01].
    :param relative_permittivity: eps_r [-], [1, 20].
    :param density_kg_m3: [kg/m^3], (0, 5000].
    :param viscous_shear_modulus_pa: mu_B of the Eq. (7) branch [Pa], [0, 1e7].
    :param viscosity_pa_s: eta of the Eq. (7) dashpot [Pa s], (0, 1e9].
    :param ogden: Table 1 coefficients.
    """

    layers: int = 2
    prestretch: float = 3.25
    thickness_0_m: float = 1.0e-3
    relative_permittivity: float = 4.5
    density_kg_m3: float = 960.0
    viscous_shear_modulus_pa: float = 31.8e3
    viscosity_pa_s: float = 127.2e3
    ogden: OgdenMaterial = field(default_factory=OgdenMaterial)

    def __post_init__(self) -> None:
        if isinstance(self.layers, bool) or self.layers not in (1, 2):
            raise ModelError(f"membrane.layers={self.layers!r} must be in [1, 2] (an integer)")
        _check_fields(
            "membrane",
            self,
            {
                "prestretch": (1.5, 5.0, False),
                "thickness_0_m": (0.0, 0.01, True),
                "relative_permittivity": (1.0, 20.0, False),
                "density_kg_m3": (0.0, 5000.0, True),
                "viscous_shear_modulus_pa": (0.0, 1.0e7, False),
                "viscosity_pa_s": (0.0, 1.0e9, True),
            },
        )

    @property
    def permittivity_f_m(self) -> float:
        """eps = eps_r eps_0 [F/m]."""
        return self.relative_permittivity * VACUUM_PERMITTIVITY_F_M


@dataclass(frozen=True)
class SpringParams:
    """The helical spring (000 Sec. 2.3.2: 80 mm free length, 0.6 mm wire; Sec. 2.3.3: 20-40 mm
    compression).

    :param free_length_m: h0 [m], (0, 1].
    :param wire_diameter_m: d [m], (0, 0.01].
    :param outer_diameter_m: D (membrane circumference pi D) [m], (0, 0.1].
    :param compression_m: c = h0 - h_w at winding [m], (0, free_length_m).
    :param axial_rate_n_m: K [N/m], (0, 1e5].
    :param bending_stiffness_n_m2: B, equivalent flexural rigidity at the wound length [N m^2]
        (calibrated; the section's rotational stiffness is B / electrode length), (0, 10].
    :param shear_modulus_pa: G of the wire [Pa] (coil count from K, for the spring mass),
        (0, 1e12].
    :param density_kg_m3: wire density [kg/m^3], (0, 30000].
    """

    free_length_m: float = 0.080
    wire_diameter_m: float = 0.6e-3
    outer_diameter_m: float = 12.732e-3  # 40 mm / pi, see config/dea.yaml
    compression_m: float = 0.030
    axial_rate_n_m: float = 28.0
    bending_stiffness_n_m2: float = 3.0e-4
    shear_modulus_pa: float = 81.7e9
    density_kg_m3: float = 7850.0

    def __post_init__(self) -> None:
        _check_fields(
            "spring",
            self,
            {
                "free_length_m": (0.0, 1.0, True),
                "wire_diameter_m": (0.0, 0.01, True),
                "outer_diameter_m": (0.0, 0.1, True),
                "axial_rate_n_m": (0.0, 1.0e5, True),
                "bending_stiffness_n_m2": (0.0, 10.0, True),
                "shear_modulus_pa": (0.0, 1.0e12, True),
                "density_kg_m3": (0.0, 30000.0, True),
            },
        )
        _number("spring.compression_m", self.compression_m, 0.0, 0.999 * self.free_length_m, True)
        if self.wire_diameter_m >= 0.5 * self.outer_diameter_m:
            raise ModelError(
                f"spring.wire_diameter_m={self.wire_diameter_m} must be in (0, "
                f"{0.5 * self.outer_diameter_m:g}) (half the outer diameter)"
            )

    @property
    def mean_coil_diameter_m(self) -> float:
        """D_m = D - d [m]."""
        return self.outer_diameter_m - self.wire_diameter_m

    @property
    def active_coils(self) -> float:
        """N_a = G d^4 / (8 D_m^3 K) [-] (helical spring rate, e.g. Shigley's Mechanical
        Engineering Design, Eq. 10-9); used for the wire mass only."""
        return (
            self.shear_modulus_pa
            * self.wire_diameter_m**4
            / (8.0 * self.mean_coil_diameter_m**3 * self.axial_rate_n_m)
        )

    @property
    def mass_kg(self) -> float:
        """Wire mass rho (pi d^2 / 4) N_a pi D_m [kg]."""
        wire_len = self.active_coils * math.pi * self.mean_coil_diameter_m
        return self.density_kg_m3 * math.pi * self.wire_diameter_m**2 / 4.0 * wire_len


@dataclass(frozen=True)
class BreakdownParams:
    """Breakdown strength E_b(t) = E_ref (t / t_ref)^exponent factor^(layers - 1) [V/m].

    :param strength_ref_v_m: E_ref [V/m], (0, 1e10].
    :param thickness_ref_m: t_ref [m], (0, 0.01].
    :param exponent: beta [-], [0, 10] (> 0: thinner -> weaker).
    :param multilayer_factor: f_n [-], (0, 1].
    """

    strength_ref_v_m: float = 200.0e6
    thickness_ref_m: float = 100.0e-6
    exponent: float = 1.0
    multilayer_factor: float = 0.63

    def __post_init__(self) -> None:
        _check_fields(
            "breakdown",
            self,
            {
                "strength_ref_v_m": (0.0, 1.0e10, True),
                "thickness_ref_m": (0.0, 0.01, True),
                "exponent": (0.0, 10.0, False),
                "multilayer_factor": (0.0, 1.0, True),
            },
        )

    def strength_v_m(self, thickness_m: float | NDArray, layers: int) -> float | NDArray:
        """E_b [V/m] of a layer of thickness ``thickness_m`` in a stack of ``layers``."""
        t = np.asarray(thickness_m, dtype=np.float64)
        e = (
            self.strength_ref_v_m
            * (t / self.thickness_ref_m) ** self.exponent
            * self.multilayer_factor ** (layers - 1)
        )
        return float(e) if e.ndim == 0 else e


@dataclass(frozen=True)
class DEAFingerParams:
    """All parameters of one DEA finger (a frozen tree, usually from config/dea.yaml).

    :param membrane: the VHB membrane.
    :param spring: the spring.
    :param breakdown: the breakdown criterion.
    :param electrode_length_m: electrode length on the wound membrane [m] (000 Sec. 3.1: 35 mm),
        (0, h_w].
    :param lever_length_m: L_lever of delta = L_lever tan(theta) [m] (35 mm), (0, 1].
    :param end_cap_mass_kg: end cover at the tip [kg], [0, 0.1].
    :param damping_ratio: structural damping ratio of the two mechanical modes [-], [0, 5].
    :param wrinkling: True: a fibre carries no compression (see module doc).
    """

    membrane: MembraneParams = field(default_factory=MembraneParams)
    spring: SpringParams = field(default_factory=SpringParams)
    breakdown: BreakdownParams = field(default_factory=BreakdownParams)
    electrode_length_m: float = 0.035
    lever_length_m: float = 0.035
    end_cap_mass_kg: float = 1.0e-3
    damping_ratio: float = 0.2
    wrinkling: bool = True

    def __post_init__(self) -> None:
        wound = self.spring.free_length_m - self.spring.compression_m
        _number("finger.electrode_length_m", self.electrode_length_m, 0.0, wound, True)
        _number("finger.lever_length_m", self.lever_length_m, 0.0, 1.0, True)
        _number("finger.end_cap_mass_kg", self.end_cap_mass_kg, 0.0, 0.1)
        _number("finger.damping_ratio", self.damping_ratio, 0.0, 5.0)
        if not isinstance(self.wrinkling, bool):
            raise ModelError(f"finger.wrinkling={self.wrinkling!r} must be true or false")

    def variant(
        self,
        layers: int | None = None,
        prestretch: float | None = None,
        compression_m: float | None = None,
    ) -> DEAFingerParams:
        """A copy with another layer count / pre-stretch / compression (the paper's variants)."""
        mem = self.membrane
        spr = self.spring
        if layers is not None or prestretch is not None:
            mem = replace(
                mem,
                layers=mem.layers if layers is None else layers,
                prestretch=mem.prestretch if prestretch is None else prestretch,
            )
        if compression_m is not None:
            spr = replace(spr, compression_m=compression_m)
        return replace(self, membrane=mem, spring=spr)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> DEAFingerParams:
        """Build and validate from the layout of config/dea.yaml (``finger:`` section content).

        Missing keys take the defaults; unknown keys and out-of-range values raise
        :class:`ModelError` naming the key path, the value and the range. Keys whose name starts
        with ``source`` or ``note`` (provenance text) are ignored.
        """
        data = _mapping("finger", data)
        sections = ("membrane", "spring", "breakdown")
        scalars = (
            "electrode_length_m",
            "lever_length_m",
            "end_cap_mass_kg",
            "damping_ratio",
            "wrinkling",
        )
        _check_keys("finger", data, (*sections, *scalars))
        kwargs: dict[str, Any] = {k: data[k] for k in scalars if k in data}
        mem = dict(_mapping("finger.membrane", data.get("membrane", {})))
        _check_keys("finger.membrane", mem, (*MembraneParams.__dataclass_fields__,))
        if "ogden" in mem:
            og = _mapping("finger.membrane.ogden", mem["ogden"])
            _check_keys("finger.membrane.ogden", og, ("mu_pa", "alpha"))
            mem["ogden"] = OgdenMaterial(
                tuple(float(v) for v in og.get("mu_pa", OgdenMaterial().mu_pa)),
                tuple(float(v) for v in og.get("alpha", OgdenMaterial().alpha)),
            )
        spr = _mapping("finger.spring", data.get("spring", {}))
        _check_keys("finger.spring", spr, (*SpringParams.__dataclass_fields__,))
        brk = _mapping("finger.breakdown", data.get("breakdown", {}))
        _check_keys("finger.breakdown", brk, (*BreakdownParams.__dataclass_fields__,))
        try:
            return cls(
                membrane=MembraneParams(**_clean(mem)),
                spring=SpringParams(**_clean(spr)),
                breakdown=BreakdownParams(**_clean(brk)),
                **kwargs,
            )
        except ModelError as exc:
            msg = str(exc)
            raise ModelError(msg if msg.startswith("finger") else f"finger.{msg}") from None


def _clean(data: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in data.items() if not _is_note(k)}


def _is_note(key: str) -> bool:
    return str(key).startswith(("source", "note"))


def _mapping(path: str, value: Any) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ModelError(f"{path}={value!r} must be a mapping")
    return value


def _check_keys(path: str, data: Mapping[str, Any], allowed: Sequence[str]) -> None:
    unknown = sorted(k for k in set(data) - set(allowed) if not _is_note(k))
    if unknown:
        raise ModelError(
            f"{path}.{unknown[0]}: unknown key (allowed: {', '.join(sorted(allowed))})"
        )


# ----------------------------------------------------------------------------- kinematics


@dataclass(frozen=True)
class Winding:
    """Winding kinematics and the derived section constants (000 Eq. (1)-(2)); SI units.

    :param compression_ratio: lambda_t = h_w / h0 (000 Eq. (1)) [-].
    :param wound_length_m: h_w = lambda_t h0 [m].
    :param reference_length_m: L1 = h_w / lambda_p, axial membrane length before pre-stretch [m].
    :param reference_width_m: L2 = pi D / lambda_p per layer (000 Eq. (2)) [m].
    :param section_reference_length_m: L1s = electrode length / lambda_p [m].
    :param section_free_length_m: s0 = electrode length / lambda_t (spring under the electrode,
        unloaded) [m].
    :param section_rate_n_m: K_s = K h0 / s0 [N/m].
    :param fibre_offset_m: y_c = 2 R_m / pi, R_m = (D + n t_p) / 2 the mean membrane radius,
        t_p = t0 / lambda_p^2 [m].
    :param membrane_area_m2: n t0 L2 / 2, reference cross-section of one half (all layers) [m^2].
    """

    compression_ratio: float
    wound_length_m: float
    reference_length_m: float
    reference_width_m: float
    section_reference_length_m: float
    section_free_length_m: float
    section_rate_n_m: float
    fibre_offset_m: float
    membrane_area_m2: float


def winding(params: DEAFingerParams) -> Winding:
    """The winding kinematics of ``params`` (000 Eq. (1)-(2), see :class:`Winding`)."""
    mem, spr = params.membrane, params.spring
    lam = mem.prestretch
    h_w = spr.free_length_m - spr.compression_m
    lam_t = h_w / spr.free_length_m
    l2 = math.pi * spr.outer_diameter_m / lam
    t_p = mem.thickness_0_m / lam**2
    radius_m = 0.5 * (spr.outer_diameter_m + mem.layers * t_p)
    s0 = params.electrode_length_m / lam_t
    return Winding(
        compression_ratio=lam_t,
        wound_length_m=h_w,
        reference_length_m=h_w / lam,
        reference_width_m=l2,
        section_reference_length_m=params.electrode_length_m / lam,
        section_free_length_m=s0,
        section_rate_n_m=spr.axial_rate_n_m * spr.free_length_m / s0,
        fibre_offset_m=2.0 * radius_m / math.pi,
        membrane_area_m2=mem.layers * mem.thickness_0_m * l2 / 2.0,
    )


def balanced_spring_rate_n_m(params: DEAFingerParams) -> float:
    """K for which the finger keeps its wound length at U = 0: K c = n t0 L2 s_1(lambda_p).

    000 Eq. (6) at U = 0, at rest, with Eq. (1)'s kinematics holding after the release
    (lambda_1 = lambda_p at the wound length). config/dea.yaml takes K from this relation for the
    paper's optimal finger (2 layers, 325 %, 30 mm).
    """
    w = winding(params)
    lam = params.membrane.prestretch
    s1 = float(nominal_stress_pa(lam, lam, params.membrane.ogden))
    return 2.0 * w.membrane_area_m2 * s1 / params.spring.compression_m


# ----------------------------------------------------------------------------- forces


class SectionModel:
    """Forces of the active section, vectorised over fingers (hot path of the plant).

    :param params: one finger's parameters (the three fingers are identical).
    """

    def __init__(self, params: DEAFingerParams) -> None:
        self.params = params
        self.winding = winding(params)
        mem = params.membrane
        self._mu = np.array(mem.ogden.mu_pa)
        self._alpha = np.array(mem.ogden.alpha)
        self._lam2 = mem.prestretch
        self._area = self.winding.membrane_area_m2
        self._l1s = self.winding.section_reference_length_m
        self._yc = self.winding.fibre_offset_m
        self._eps = mem.permittivity_f_m
        self._t0 = mem.thickness_0_m
        self._mu_b = mem.viscous_shear_modulus_pa
        self._ks = self.winding.section_rate_n_m
        self._s0 = self.winding.section_free_length_m
        # rotational stiffness of the coils under the electrode, B / L_e (constant, module doc)
        self._kt = params.spring.bending_stiffness_n_m2 / params.electrode_length_m
        self._wrinkle = params.wrinkling
        # (mu_i, alpha_i, lambda_2^-alpha_i) of the Ogden terms at the fixed lambda_2
        self._terms = tuple(
            (float(m), float(a), float(self._lam2 ** (-a)))
            for m, a in zip(self._mu, self._alpha, strict=True)
        )

    def fibre_stretches(
        self, length_m: NDArray[np.float64], angle_rad: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(lambda_1a, lambda_1b): concave (passive) and convex (electroded) axial stretches,
        000 Eq. (8)-(9); each the shape of the inputs."""
        la = (length_m - self._yc * angle_rad) / self._l1s
        lb = (length_m + self._yc * angle_rad) / self._l1s
        return la, lb

    def fibre_forces_n(
        self,
        length_m: NDArray[np.float64],
        angle_rad: NDArray[np.float64],
        voltage_v: NDArray[np.float64],
        viscous_a: NDArray[np.float64] | None = None,
        viscous_b: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Fibre tensions F_a, F_b [N] (all layers) and the wrinkled flag of the electroded half.

        :param length_m: spring-axis length s of the section [m], shape (m,).
        :param angle_rad: bending angle theta [rad], shape (m,).
        :param voltage_v: voltage U across each layer [V], shape (m,).
        :param viscous_a: viscous stretch zeta of the concave half (Eq. (7)); None = relaxed.
        :param viscous_b: same for the convex half.
        """
        la, lb = self.fibre_stretches(length_m, angle_rad)
        lam2 = self._lam2
        sa = self._ogden(np.maximum(la, 1e-3))
        sb = self._ogden(np.maximum(lb, 1e-3))
        if viscous_a is not None and self._mu_b > 0.0:
            sa = sa + self.viscous_stress_pa(la, viscous_a)
        if viscous_b is not None and self._mu_b > 0.0:
            sb = sb + self.viscous_stress_pa(lb, viscous_b)
        maxwell = self._eps * (voltage_v / self._t0) ** 2 * lb * lam2 * lam2
        sb = sb - maxwell
        wrinkled = sb <= 0.0
        fa = self._area * sa
        fb = self._area * sb
        if self._wrinkle:
            fa = np.maximum(fa, 0.0)
            fb = np.maximum(fb, 0.0)
        return fa, fb, wrinkled

    def _ogden(self, stretch: NDArray[np.float64]) -> NDArray[np.float64]:
        """Ogden nominal stress s_1(lambda_1, lambda_2 = lambda_p) [Pa] (unrolled kernel of
        :func:`ogden.nominal_stress_kernel`, the plant's hot path)."""
        out = np.zeros_like(stretch)
        for mu, a, c in self._terms:
            out += mu * (stretch ** (a - 1.0) - c * stretch ** (-a - 1.0))
        return out

    def viscous_stress_pa(
        self, stretch: NDArray[np.float64], viscous: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Nominal stress of the Eq. (7) branch: mu_B (l_e^2 - l_e^-2) / lambda_1, l_e = lambda_1 /
        zeta (planar-tension neo-Hookean spring in series with the dashpot, lambda_e2 = 1)."""
        le = stretch / viscous
        return self._mu_b * (le * le - 1.0 / (le * le)) / stretch

    def generalized_forces(
        self,
        length_m: NDArray[np.float64],
        angle_rad: NDArray[np.float64],
        voltage_v: NDArray[np.float64],
        viscous_a: NDArray[np.float64] | None = None,
        viscous_b: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(Q_s [N], Q_theta [N m]) of the section balance (module doc); zero at equilibrium."""
        fa, fb, _ = self.fibre_forces_n(length_m, angle_rad, voltage_v, viscous_a, viscous_b)
        q_s = self._ks * (self._s0 - length_m) - fa - fb
        q_t = -self._kt * angle_rad - self._yc * (fb - fa)
        return q_s, q_t

    def generalized_forces_scalar(
        self,
        length_m: float,
        angle_rad: float,
        voltage_v: float,
        viscous_a: float,
        viscous_b: float,
    ) -> tuple[float, float, float, float]:
        """One finger's (Q_s [N], Q_theta [N m], lambda_1a, lambda_1b), viscous branch included.

        Same numbers as :meth:`generalized_forces` (tested) in plain floats: for one finger the
        numpy call overhead dominates, so the plant's hot loop uses this kernel per finger.
        """
        yc = self._yc
        la = (length_m - yc * angle_rad) / self._l1s
        lb = (length_m + yc * angle_rad) / self._l1s
        la_c = la if la > 1e-3 else 1e-3
        lb_c = lb if lb > 1e-3 else 1e-3
        sa = 0.0
        sb = 0.0
        for mu, a, c in self._terms:
            sa += mu * (la_c ** (a - 1.0) - c * la_c ** (-a - 1.0))
            sb += mu * (lb_c ** (a - 1.0) - c * lb_c ** (-a - 1.0))
        mu_b = self._mu_b
        if mu_b > 0.0:
            ea = (la / viscous_a) ** 2
            eb = (lb / viscous_b) ** 2
            sa += mu_b * (ea - 1.0 / ea) / la
            sb += mu_b * (eb - 1.0 / eb) / lb
        e0 = voltage_v / self._t0
        sb -= self._eps * e0 * e0 * lb * self._lam2 * self._lam2
        fa = self._area * sa
        fb = self._area * sb
        if self._wrinkle:
            fa = fa if fa > 0.0 else 0.0
            fb = fb if fb > 0.0 else 0.0
        q_s = self._ks * (self._s0 - length_m) - fa - fb
        q_t = -self._kt * angle_rad - yc * (fb - fa)
        return q_s, q_t, la, lb

    def thickness_convex_m(
        self, length_m: NDArray[np.float64], angle_rad: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Layer thickness of the electroded half t = t0 / (lambda_1b lambda_2) [m]."""
        _, lb = self.fibre_stretches(length_m, angle_rad)
        return self._t0 / (lb * self._lam2)

    def capacitance_f(
        self, length_m: NDArray[np.float64], angle_rad: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Capacitance of one finger's electroded half, all layers in parallel [F].

        C = n eps A / t, A = lambda_1b L1s lambda_2 L2 / 2, t = t0 / (lambda_1b lambda_2), i.e.
        C = n eps lambda_1b^2 lambda_2^2 L1s L2 / (2 t0) (the ideal dielectric, 000 Eq. (3)-(4)).
        """
        _, lb = self.fibre_stretches(length_m, angle_rad)
        w = self.winding
        n = self.params.membrane.layers
        return (
            n
            * self._eps
            * (lb * self._lam2) ** 2
            * w.section_reference_length_m
            * w.reference_width_m
            / (2.0 * self._t0)
        )

    def field_v_m(
        self,
        length_m: NDArray[np.float64],
        angle_rad: NDArray[np.float64],
        voltage_v: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """True field E = U / t in the electroded half [V/m]."""
        return np.abs(voltage_v) / self.thickness_convex_m(length_m, angle_rad)

    def breakdown_strength_v_m(
        self, length_m: NDArray[np.float64], angle_rad: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """E_b(t) of the electroded half [V/m] (:class:`BreakdownParams`)."""
        t = self.thickness_convex_m(length_m, angle_rad)
        return np.asarray(
            self.params.breakdown.strength_v_m(t, self.params.membrane.layers), dtype=np.float64
        )

    def bending_stiffness_nm_rad(self, length_m: float) -> float:
        """Small-angle bending stiffness at rest, -dQ_theta/dtheta [N m/rad] (spring + membrane)."""
        h = 1e-6
        s = np.array([length_m, length_m])
        th = np.array([-h, h])
        _, q = self.generalized_forces(s, th, np.zeros(2))
        return float(-(q[1] - q[0]) / (2.0 * h))

    def axial_stiffness_n_m(self, length_m: float) -> float:
        """Axial stiffness at rest, -dQ_s/ds [N/m]."""
        h = 1e-7
        s = np.array([length_m - h, length_m + h])
        q, _ = self.generalized_forces(s, np.zeros(2), np.zeros(2))
        return float(-(q[1] - q[0]) / (2.0 * h))


# ----------------------------------------------------------------------------- statics


@dataclass(frozen=True)
class FingerStatics:
    """Static state of a finger at ``voltage_v`` (or at its breakdown voltage).

    :param voltage_v: the voltage of this state [V] (the breakdown voltage if broken down).
    :param length_m: spring-axis length s of the active section [m].
    :param bending_angle_rad: theta [rad].
    :param tip_displacement_m: delta = L_lever tan(theta) [m].
    :param stretch_concave: lambda_1a [-].
    :param stretch_convex: lambda_1b [-].
    :param thickness_m: layer thickness of the electroded half [m].
    :param field_v_m: E = U / t there [V/m].
    :param breakdown_strength_v_m: E_b(t) [V/m].
    :param capacitance_f: electroded-half capacitance, all layers [F].
    :param wrinkled: the electroded half has lost its tension.
    :param broken_down: the requested voltage was not reached: breakdown at ``voltage_v``.
    :param stable: the equilibrium is a minimum of the potential (positive-definite stiffness).
    :param converged: the solver converged at every continuation step.
    """

    voltage_v: float
    length_m: float
    bending_angle_rad: float
    tip_displacement_m: float
    stretch_concave: float
    stretch_convex: float
    thickness_m: float
    field_v_m: float
    breakdown_strength_v_m: float
    capacitance_f: float
    wrinkled: bool
    broken_down: bool
    stable: bool
    converged: bool

    @property
    def bending_angle_deg(self) -> float:
        """theta [deg] (edge unit)."""
        return math.degrees(self.bending_angle_rad)


def tip_displacement_m(angle_rad: float | NDArray, lever_length_m: float) -> float | NDArray:
    """delta = L_lever tan(theta) [m] (000 Sec. 3.2.3 pairs, see module doc)."""
    return lever_length_m * np.tan(angle_rad)


def angle_from_displacement_rad(displacement_m: float, lever_length_m: float = 0.035) -> float:
    """theta = atan(delta / L_lever) [rad] (000: 12.51 mm -> 19.66 deg)."""
    return math.atan2(displacement_m, lever_length_m)


def release_length_m(params: DEAFingerParams, model: SectionModel | None = None) -> float:
    """Section length after the nut is released, U = 0 (000 Sec. 3.1 step 4: "the compression
    force of the spring and the tensile force of the DE membrane reach a new balance")."""
    sec = model if model is not None else SectionModel(params)
    s0 = sec.winding.section_free_length_m

    def q(s: float) -> float:
        return float(sec.generalized_forces(np.array([s]), np.zeros(1), np.zeros(1))[0][0])

    low = 0.05 * sec.winding.section_reference_length_m
    return float(brentq(q, low, s0, xtol=1e-12, rtol=1e-12))


class DEAStatics:
    """Static solver of one finger (continuation in voltage from the released state).

    :param params: finger parameters.
    :param steps: continuation steps from 0 V to the requested voltage, [2, 10000].
    """

    def __init__(self, params: DEAFingerParams, steps: int = 40) -> None:
        if not 2 <= steps <= 10000:
            raise ModelError(f"steps={steps} must be in [2, 10000]")
        self.params = params
        self.steps = steps
        self.model = SectionModel(params)
        self.rest_length_m = release_length_m(params, self.model)
        w = self.model.winding
        self._f_ref = max(w.membrane_area_m2 * 1e4, 1e-9)  # force scale [N]
        self._s_ref = w.section_reference_length_m

    def _residual(self, z: NDArray[np.float64], voltage_v: float) -> NDArray[np.float64]:
        s = np.array([z[0] * self._s_ref])
        th = np.array([z[1]])
        q_s, q_t = self.model.generalized_forces(s, th, np.array([voltage_v]))
        yc = self.model.winding.fibre_offset_m
        return np.array([q_s[0] / self._f_ref, q_t[0] / (self._f_ref * yc)])

    def _solve(self, z0: NDArray[np.float64], voltage_v: float) -> tuple[NDArray, bool]:
        sol = root(self._residual, z0, args=(voltage_v,), method="hybr", options={"xtol": 1e-12})
        ok = bool(sol.success) and float(np.max(np.abs(sol.fun))) < 1e-8
        return np.asarray(sol.x, dtype=np.float64), ok

    def _stable(self, z: NDArray[np.float64], voltage_v: float) -> bool:
        h = 1e-7
        jac = np.empty((2, 2))
        for j in range(2):
            dz = np.zeros(2)
            dz[j] = h
            jac[:, j] = (self._residual(z + dz, voltage_v) - self._residual(z - dz, voltage_v)) / (
                2 * h
            )
        stiffness = -0.5 * (jac + jac.T)  # Hessian of the (scaled) potential
        return bool(np.all(np.linalg.eigvalsh(stiffness) > 0.0))

    def _state(self, z: NDArray, voltage_v: float, broken: bool, conv: bool) -> FingerStatics:
        sec = self.model
        s = np.array([z[0] * self._s_ref])
        th = np.array([z[1]])
        u = np.array([voltage_v])
        la, lb = sec.fibre_stretches(s, th)
        _, _, wrinkled = sec.fibre_forces_n(s, th, u)
        return FingerStatics(
            voltage_v=float(voltage_v),
            length_m=float(s[0]),
            bending_angle_rad=float(th[0]),
            tip_displacement_m=float(tip_displacement_m(th[0], self.params.lever_length_m)),
            stretch_concave=float(la[0]),
            stretch_convex=float(lb[0]),
            thickness_m=float(sec.thickness_convex_m(s, th)[0]),
            field_v_m=float(sec.field_v_m(s, th, u)[0]),
            breakdown_strength_v_m=float(sec.breakdown_strength_v_m(s, th)[0]),
            capacitance_f=float(sec.capacitance_f(s, th)[0]),
            wrinkled=bool(wrinkled[0]) and voltage_v > 0.0,
            broken_down=broken,
            stable=self._stable(z, voltage_v),
            converged=conv,
        )

    def _margin(self, z: NDArray, voltage_v: float) -> float:
        s = np.array([z[0] * self._s_ref])
        th = np.array([z[1]])
        sec = self.model
        return float(
            sec.field_v_m(s, th, np.array([voltage_v]))[0] - sec.breakdown_strength_v_m(s, th)[0]
        )

    def _advance(
        self, z: NDArray[np.float64], u_from: float, u_to: float, steps: int, check: bool
    ) -> tuple[NDArray[np.float64], FingerStatics | None]:
        """Continuation from the solution ``z`` at ``u_from`` to ``u_to`` in ``steps`` steps.

        :returns: (z at u_to, None), or (z, the final flagged state) when the ramp stops early:
            at breakdown (``check``), at a solver failure or at an instability.
        """
        u_prev = u_from
        for k in range(1, steps + 1):
            u = u_from + (u_to - u_from) * k / steps
            z_new, ok = self._solve(z, u)
            if not ok:  # retry with finer steps
                z_try, u_try = z, u_prev
                for j in range(1, 11):
                    z_try, ok = self._solve(z_try, u_prev + (u - u_prev) * j / 10)
                    if not ok:
                        break
                    u_try = u_prev + (u - u_prev) * j / 10
                if not ok:  # give up: the state reached, flagged not converged
                    return z_try, self._state(z_try, u_try, False, False)
                z_new = z_try
            if check and self._margin(z_new, u) >= 0.0:
                z_lo = z

                def margin(v: float, z_lo: NDArray = z_lo) -> float:
                    return self._margin(self._solve(z_lo, v)[0], v)

                u_bd = float(brentq(margin, u_prev, u, xtol=1e-3)) if u_prev < u else u
                z_bd, _ = self._solve(z_lo if u_bd < u else z_new, u_bd)
                return z_bd, self._state(z_bd, u_bd, True, True)
            if not self._stable(z_new, u):
                # electromechanical instability (snap): no stable equilibrium beyond u
                return z_new, self._state(z_new, u, False, True)
            z, u_prev = z_new, u
        return z, None

    def equilibrium(self, voltage_v: float, check_breakdown: bool = True) -> FingerStatics:
        """Static state at ``voltage_v`` reached by a quasi-static ramp from 0 V.

        :param voltage_v: voltage across each layer [V], [0, 1e5].
        :param check_breakdown: stop at the breakdown voltage (the finger reports breakdown).
        :returns: the state at ``voltage_v``, or at the breakdown voltage (``broken_down``), or
            where the ramp stopped (``stable`` / ``converged`` False).
        """
        u_target = _number("voltage_v", voltage_v, 0.0, 1.0e5)
        z = np.array([self.rest_length_m / self._s_ref, 0.0])
        if u_target == 0.0:
            return self._state(z, 0.0, False, True)
        z, stopped = self._advance(z, 0.0, u_target, self.steps, check_breakdown)
        return stopped if stopped is not None else self._state(z, u_target, False, True)

    def sweep(
        self, voltages_v: Sequence[float], check_breakdown: bool = True
    ) -> list[FingerStatics]:
        """Static states along an increasing voltage sweep (000 Fig. 13: 0 -> 5.4 kV).

        :param voltages_v: non-decreasing voltages [V], each in [0, 1e5].
        :param check_breakdown: stop at the breakdown.
        :returns: one state per voltage; the list ends early with the flagged state when the
            finger breaks down (or the ramp stops), so it may be shorter than ``voltages_v``.
        """
        volts = [_number(f"voltages_v[{i}]", v, 0.0, 1.0e5) for i, v in enumerate(voltages_v)]
        if any(b < a for a, b in zip(volts, volts[1:], strict=False)):
            raise ModelError(f"voltages_v={list(voltages_v)} must be non-decreasing")
        top = max(volts, default=0.0)
        z = np.array([self.rest_length_m / self._s_ref, 0.0])
        u_prev = 0.0
        out: list[FingerStatics] = []
        for u in volts:
            if u > u_prev:
                n = max(2, math.ceil(self.steps * (u - u_prev) / top))
                z, stopped = self._advance(z, u_prev, u, n, check_breakdown)
                if stopped is not None:
                    out.append(stopped)
                    return out
            out.append(self._state(z, u, False, True))
            u_prev = u
        return out


def equilibrium(
    params: DEAFingerParams, voltage_v: float, steps: int = 40, check_breakdown: bool = True
) -> FingerStatics:
    """Static state of a finger at ``voltage_v`` (:meth:`DEAStatics.equilibrium`)."""
    return DEAStatics(params, steps).equilibrium(voltage_v, check_breakdown)


__all__ = [
    "PAPER_000",
    "VACUUM_PERMITTIVITY_F_M",
    "BreakdownParams",
    "DEAFingerParams",
    "DEAStatics",
    "FingerStatics",
    "MembraneParams",
    "SectionModel",
    "SpringParams",
    "Winding",
    "angle_from_displacement_rad",
    "balanced_spring_rate_n_m",
    "equilibrium",
    "release_length_m",
    "tip_displacement_m",
    "winding",
]
