"""Yeoh hyperelastic silicone rubber in the E-Gripper's constrained (planar) tension.

Source: 001_48d883bd2c40a80c.txt Eq. (1)-(7), coefficients in the text after Eq. (26).

Deformation (001 Eq. (5)): axial stretch lambda_1 = lambda, radial lambda_2 = 1 (fibre
restrained), circumferential/thickness lambda_3 = t'/t = 1/lambda (incompressibility Eq. (4)).
Eq. (5) prints lambda_3 = t/t'; the thickness ratio of a stretched layer is t'/t (t' < t), so the
printed ratio is the inverse: corrected here. With these stretches
I1 = I2 = lambda^2 + 1 + lambda^-2 (Eq. (2)-(3)).

Two constitutive forms, selected by ``strain_energy_form``:

``"planar_tension"`` (default): the standard Yeoh model W = C10 (I1-3) + C20 (I1-3)^2 +
C30 (I1-3)^3, which depends on I1 only. 001 Eq. (6) prints C20 (I2 - 3)^2, a misprint (the Yeoh
model is by definition a function of I1). The hydrostatic pressure p0 of Eq. (1) is fixed by the
stated boundary condition sigma_3 = 0 (radial/thickness direction free), which gives
sigma = 2 (lambda^2 - lambda^-2) (W1 + W2), W1 = dW/dI1, W2 = dW/dI2 (= 0 here). This form is
conservative: the nominal stress P = sigma/lambda equals dW/dlambda, so moments computed from it
are the derivative of a stored energy (tested in test_chamber.py). Default because it is the
physically consistent one.

``"paper"``: 001 Eq. (7) literally, with Eq. (6)'s W (C20 on I2). Eq. (7) equals
2 (lambda^2 - 1) W1 + 2 (1 - lambda^-2) W2, i.e. p0 taken from sigma_2 = 0 instead of the stated
sigma_3 = 0. Kept to reproduce the paper's numbers; it is *not* the derivative of Eq. (6)'s W
(its small-strain modulus is 4 C10 instead of the planar-tension 8 C10 = 4 mu).

Units: the paper prints C10 = 4.94e-2, C20 = -0.75e-3 (printed "-.75x10^-3"), C30 = 4.41e-2
without a unit. MPa is inferred: mu = 2 C10 = 0.099 MPa, E = 3 mu = 0.30 MPa, which is the
modulus of a Shore 10A silicone (YZ FS6600 / PS6600-10A, 001 Sec. 2.3.1); Pa or kPa would give
an absurdly soft material, GPa a rigid one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import MPA_TO_PA, ModelError

STRAIN_ENERGY_FORMS: tuple[str, ...] = ("planar_tension", "paper")
"""Allowed values of :attr:`YeohMaterial.strain_energy_form`."""

C10_PAPER_PA: float = 4.94e-2 * MPA_TO_PA
"""Yeoh C10 of PS6600-10A [Pa], 001 text after Eq. (26) (MPa inferred, see module doc)."""
C20_PAPER_PA: float = -0.75e-3 * MPA_TO_PA
"""Yeoh C20 [Pa], printed "-.75x10^-3" MPa, 001 text after Eq. (26)."""
C30_PAPER_PA: float = 4.41e-2 * MPA_TO_PA
"""Yeoh C30 [Pa], 001 text after Eq. (26)."""

MIN_STRETCH: float = 0.2
"""Stretches are clipped to >= this value before evaluating the law (a finger never gets near
it: -45 deg over 15 joints gives lambda > 0.95; the clip only keeps a diverging integrator
stage finite)."""


@dataclass(frozen=True)
class YeohMaterial:
    """Yeoh coefficients and the constitutive form.

    :param c10_pa: C10 [Pa], > 0 (initial shear modulus mu = 2 C10).
    :param c20_pa: C20 [Pa].
    :param c30_pa: C30 [Pa], >= 0.
    :param strain_energy_form: ``"planar_tension"`` (default) or ``"paper"``, see module doc.
    """

    c10_pa: float = C10_PAPER_PA
    c20_pa: float = C20_PAPER_PA
    c30_pa: float = C30_PAPER_PA
    strain_energy_form: str = "planar_tension"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.c10_pa) and 0.0 < self.c10_pa <= 1.0e9):
            raise ModelError(f"c10_pa={self.c10_pa} must be in (0, 1e9]")
        if not (np.isfinite(self.c20_pa) and abs(self.c20_pa) <= 1.0e9):
            raise ModelError(f"c20_pa={self.c20_pa} must be in [-1e9, 1e9]")
        if not (np.isfinite(self.c30_pa) and 0.0 <= self.c30_pa <= 1.0e9):
            raise ModelError(f"c30_pa={self.c30_pa} must be in [0, 1e9]")
        if self.strain_energy_form not in STRAIN_ENERGY_FORMS:
            raise ModelError(
                f"strain_energy_form={self.strain_energy_form!r} must be one of "
                f"{STRAIN_ENERGY_FORMS}"
            )
        # Monotone stress (no material instability) for x = I1 - 3 >= 0 requires
        # W1 = C10 + 2 C20 x + 3 C30 x^2 > 0: min over x >= 0 is C10 - C20^2/(3 C30) if C20 < 0.
        if self.c20_pa < 0.0:
            w1_min = (
                self.c10_pa - self.c20_pa**2 / (3.0 * self.c30_pa) if self.c30_pa > 0.0 else -np.inf
            )
            if w1_min <= 0.0:
                raise ModelError(
                    f"c20_pa={self.c20_pa} makes dW/dI1 <= 0 (unstable material); need "
                    f"c20_pa^2 < 3 c10_pa c30_pa = {3.0 * self.c10_pa * self.c30_pa:.4g} Pa^2"
                )


def _excess(stretch: NDArray[np.float64]) -> NDArray[np.float64]:
    """I1 - 3 = I2 - 3 = lambda^2 + lambda^-2 - 2 for the stretches of 001 Eq. (5)."""
    lam2 = stretch * stretch
    return lam2 + 1.0 / lam2 - 2.0


def nominal_stress_from_coefficients(
    stretch: NDArray[np.float64], c10_pa: float, c20_pa: float, c30_pa: float, paper_form: bool
) -> NDArray[np.float64]:
    """Fast kernel: nominal (first Piola) axial stress P = sigma / lambda [Pa].

    No validation or clipping: used inside the 1 kHz plant loop by :mod:`chamber`.

    :param stretch: axial stretch lambda [-], any shape, > 0.
    :param paper_form: True for 001 Eq. (7) literally, False for planar tension.
    :returns: P [Pa], same shape (force per *undeformed* area).
    """
    lam2 = stretch * stretch
    inv2 = 1.0 / lam2
    x = lam2 + inv2 - 2.0
    if paper_form:
        # 001 Eq. (7): 2(l^2-1)[C10 + 3 C30 x^2] - 4 C20 (l^-2 - 1) x
        sigma = (
            2.0 * (lam2 - 1.0) * (c10_pa + 3.0 * c30_pa * x * x) + 4.0 * c20_pa * (1.0 - inv2) * x
        )
        return sigma / stretch
    # planar tension: P = dW/dlambda = 2 (lambda - lambda^-3) W1(I1)
    w1 = c10_pa + x * (2.0 * c20_pa + 3.0 * c30_pa * x)
    return 2.0 * (stretch - inv2 / stretch) * w1


def _as_stretch(stretch: ArrayLike) -> NDArray[np.float64]:
    lam = np.asarray(stretch, dtype=np.float64)
    if not np.all(np.isfinite(lam)) or np.any(lam <= 0.0):
        raise ModelError(f"stretch={stretch} must be finite and in (0, inf)")
    return np.maximum(lam, MIN_STRETCH)


def true_stress_pa(stretch: ArrayLike, material: YeohMaterial) -> NDArray[np.float64]:
    """Axial true (Cauchy) stress sigma [Pa], 001 Eq. (7) or its planar-tension correction.

    :param stretch: axial stretch lambda [-], any shape, > 0.
    :param material: coefficients and form.
    :returns: sigma [Pa], same shape.
    """
    lam = _as_stretch(stretch)
    return lam * nominal_stress_pa(lam, material)


def nominal_stress_pa(stretch: ArrayLike, material: YeohMaterial) -> NDArray[np.float64]:
    """Axial nominal stress P = sigma / lambda [Pa]: force per undeformed cross-section area.

    With lambda_2 lambda_3 = 1/lambda the deformed area is A0/lambda, so the force sigma A0 /
    lambda = P A0 (this is 001 Eq. (12)'s sigma t' with t' = t/lambda).

    :param stretch: axial stretch lambda [-], any shape, > 0.
    :param material: coefficients and form.
    :returns: P [Pa], same shape.
    """
    lam = _as_stretch(stretch)
    return nominal_stress_from_coefficients(
        lam,
        material.c10_pa,
        material.c20_pa,
        material.c30_pa,
        material.strain_energy_form == "paper",
    )


def strain_energy_density_pa(stretch: ArrayLike, material: YeohMaterial) -> NDArray[np.float64]:
    """Strain energy per undeformed volume W [J/m^3 = Pa], 001 Eq. (6).

    For ``"planar_tension"`` W(I1) (standard Yeoh); for ``"paper"`` Eq. (6) as printed (C20 on
    I2; here I1 = I2 so the value is the same, only the derivative split W1/W2 differs).

    :param stretch: axial stretch lambda [-], any shape, > 0.
    :returns: W [Pa], same shape.
    """
    x = _excess(_as_stretch(stretch))
    return material.c10_pa * x + material.c20_pa * x**2 + material.c30_pa * x**3


def small_strain_modulus_pa(material: YeohMaterial) -> float:
    """d sigma / d lambda at lambda = 1 [Pa] (tangent modulus of the constrained tension).

    ``"planar_tension"``: 8 C10 = 4 mu (plane-strain tension modulus of an incompressible solid).
    ``"paper"``: 4 C10 (the C20 and C30 terms are of higher order in the strain).
    """
    return (8.0 if material.strain_energy_form == "planar_tension" else 4.0) * material.c10_pa
