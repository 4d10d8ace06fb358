"""Three-term Ogden hyperelastic law of the VHB 4910 membrane (incompressible, plane stress).

Source: 000_8ebb97c6a9db4847.txt Eq. (4) (the mechanical part of the free energy) and Table 1
(mu_1..3, alpha_1..3; the paper's COMSOL fit of VHB 4910).

Stretches: lambda_1 (axial, along the finger), lambda_2 (circumferential), lambda_3 = 1 /
(lambda_1 lambda_2) (thickness, incompressibility; 000 Sec. 2.2 writes lambda_0 = lambda^-2 for
the equibiaxial pre-stretch lambda_1 = lambda_2 = lambda). Strain energy per reference volume,
000 Eq. (4) without its electric term:

    W = sum_i mu_i / alpha_i (lambda_1^a_i + lambda_2^a_i + (lambda_1 lambda_2)^-a_i - 3).

Nominal (first Piola) stress in direction 1, force per *reference* area t0 x L2:

    s_1 = dW/dlambda_1 = sum_i mu_i (lambda_1^(a_i - 1) - lambda_1^(-a_i - 1) lambda_2^-a_i),

true (Cauchy) stress sigma_1 = lambda_1 s_1 (plane stress, sigma_3 = 0 eliminates the pressure).

Note on Table 1: mu_2 = 57.34 kPa, alpha_2 = 3.0164 and mu_3 = -57.40 kPa, alpha_3 = 3.0158 nearly
cancel for every stretch of interest, so the law behaves like a one-term Ogden solid (mu_1 =
24.94 kPa, alpha_1 = 1.28): the initial shear modulus mu_0 = sum mu_i alpha_i / 2 = 15.9 kPa, and
the axial tangent at the 300-350 % pre-stretch is only ~3 kPa. The membrane is therefore close to
a constant-force string along the finger (see :mod:`soft_gripper_ros.models.dea`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import ModelError

PAPER_000: str = "000_8ebb97c6a9db4847.txt"
"""Seed file of the DEA finger paper (Ouyang et al. 2022, Micromachines 13, 2030)."""

MU_TABLE1_PA: tuple[float, float, float] = (24940.0, 57340.0, -57400.0)
"""Ogden shear parameters mu_1..3 [Pa], 000 Table 1."""

ALPHA_TABLE1: tuple[float, float, float] = (1.2814, 3.0164, 3.0158)
"""Ogden exponents alpha_1..3 [-], 000 Table 1."""


@dataclass(frozen=True)
class OgdenMaterial:
    """Three-term Ogden coefficients (000 Eq. (4), Table 1).

    :param mu_pa: (mu_1, mu_2, mu_3) [Pa], each finite, |mu_i| <= 1e9.
    :param alpha: (alpha_1, alpha_2, alpha_3) [-], each finite, non-zero, |alpha_i| <= 50.

    Stability (Drucker, small strain): the initial shear modulus mu_0 = sum mu_i alpha_i / 2 must
    be > 0 (checked; Table 1 gives 15.9 kPa).
    """

    mu_pa: tuple[float, float, float] = MU_TABLE1_PA
    alpha: tuple[float, float, float] = ALPHA_TABLE1

    def __post_init__(self) -> None:
        if len(self.mu_pa) != 3 or len(self.alpha) != 3:
            raise ModelError(
                f"ogden mu_pa={self.mu_pa} and alpha={self.alpha} must have 3 terms each"
            )
        for i, (mu, al) in enumerate(zip(self.mu_pa, self.alpha, strict=True)):
            if not (np.isfinite(mu) and abs(mu) <= 1.0e9):
                raise ModelError(f"membrane.ogden.mu_pa[{i}]={mu} must be in [-1e9, 1e9]")
            if not (np.isfinite(al) and 0.0 < abs(al) <= 50.0):
                raise ModelError(
                    f"membrane.ogden.alpha[{i}]={al} must be in [-50, 50] and non-zero"
                )
        object.__setattr__(self, "mu_pa", tuple(float(v) for v in self.mu_pa))
        object.__setattr__(self, "alpha", tuple(float(v) for v in self.alpha))
        if self.initial_shear_modulus_pa <= 0.0:
            raise ModelError(
                f"membrane.ogden: initial shear modulus sum(mu_i alpha_i)/2="
                f"{self.initial_shear_modulus_pa:.4g} Pa must be in (0, inf) (unstable law)"
            )

    @property
    def initial_shear_modulus_pa(self) -> float:
        """mu_0 = sum_i mu_i alpha_i / 2 [Pa] (small-strain shear modulus)."""
        return 0.5 * float(np.dot(self.mu_pa, self.alpha))


def _stretches(lambda_1: ArrayLike, lambda_2: ArrayLike) -> tuple[NDArray, NDArray]:
    l1 = np.asarray(lambda_1, dtype=np.float64)
    l2 = np.asarray(lambda_2, dtype=np.float64)
    if not (np.all(np.isfinite(l1)) and np.all(l1 > 0.0)):
        raise ModelError(f"lambda_1={lambda_1} must be finite and in (0, inf)")
    if not (np.all(np.isfinite(l2)) and np.all(l2 > 0.0)):
        raise ModelError(f"lambda_2={lambda_2} must be finite and in (0, inf)")
    return l1, l2


def strain_energy_density_pa(
    lambda_1: ArrayLike, lambda_2: ArrayLike, material: OgdenMaterial
) -> NDArray[np.float64]:
    """W(lambda_1, lambda_2) per reference volume [J/m^3 = Pa], 000 Eq. (4) (mechanical part).

    :param lambda_1: axial stretch [-], any shape, > 0.
    :param lambda_2: circumferential stretch [-], broadcastable, > 0.
    :returns: W [Pa], broadcast shape.
    """
    l1, l2 = _stretches(lambda_1, lambda_2)
    w = np.zeros(np.broadcast(l1, l2).shape)
    for mu, al in zip(material.mu_pa, material.alpha, strict=True):
        w = w + mu / al * (l1**al + l2**al + (l1 * l2) ** (-al) - 3.0)
    return w


def nominal_stress_kernel(
    lambda_1: NDArray[np.float64],
    lambda_2: float,
    mu_pa: NDArray[np.float64],
    alpha: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Fast kernel of :func:`nominal_stress_pa` (no validation; the plant's hot loop).

    :param lambda_1: axial stretches, shape (...,), > 0.
    :param lambda_2: circumferential stretch, > 0.
    :param mu_pa: shape (3,).
    :param alpha: shape (3,).
    :returns: s_1 = dW/dlambda_1 [Pa], shape of ``lambda_1``.
    """
    l1 = lambda_1[..., None]
    return np.sum(mu_pa * (l1 ** (alpha - 1.0) - l1 ** (-alpha - 1.0) * lambda_2 ** (-alpha)), -1)


def nominal_stress_pa(
    lambda_1: ArrayLike, lambda_2: ArrayLike, material: OgdenMaterial
) -> NDArray[np.float64]:
    """Axial nominal stress s_1 = dW/dlambda_1 [Pa] (force per reference area t0 L2).

    :param lambda_1: axial stretch [-], any shape, > 0.
    :param lambda_2: circumferential stretch [-], broadcastable, > 0.
    :returns: s_1 [Pa], broadcast shape.
    """
    l1, l2 = _stretches(lambda_1, lambda_2)
    out = np.zeros(np.broadcast(l1, l2).shape)
    for mu, al in zip(material.mu_pa, material.alpha, strict=True):
        out = out + mu * (l1 ** (al - 1.0) - l1 ** (-al - 1.0) * l2 ** (-al))
    return out


def tangent_modulus_pa(
    lambda_1: ArrayLike, lambda_2: ArrayLike, material: OgdenMaterial
) -> NDArray[np.float64]:
    """d s_1 / d lambda_1 at fixed lambda_2 [Pa] (axial tangent of the nominal stress)."""
    l1, l2 = _stretches(lambda_1, lambda_2)
    out = np.zeros(np.broadcast(l1, l2).shape)
    for mu, al in zip(material.mu_pa, material.alpha, strict=True):
        out = out + mu * ((al - 1.0) * l1 ** (al - 2.0) + (al + 1.0) * l1 ** (-al - 2.0) * l2**-al)
    return out


def true_stress_pa(
    lambda_1: ArrayLike, lambda_2: ArrayLike, material: OgdenMaterial
) -> NDArray[np.float64]:
    """Axial true (Cauchy) stress sigma_1 = lambda_1 dW/dlambda_1 [Pa] (plane stress)."""
    l1, _ = _stretches(lambda_1, lambda_2)
    return l1 * nominal_stress_pa(lambda_1, lambda_2, material)


def equibiaxial_true_stress_pa(stretch: ArrayLike, material: OgdenMaterial) -> NDArray:
    """In-plane true stress of the equibiaxial pre-stretch, sigma = sum mu_i (l^a_i - l^-2a_i) [Pa].

    The membrane stress of 000 Fig. 3b (rises with the pre-stretch ratio).

    :param stretch: pre-stretch lambda [-] (3.25 for "325 %"), any shape.
    """
    lam = np.asarray(stretch, dtype=np.float64)
    return true_stress_pa(lam, lam, material)


def thickness_m(thickness_0_m: float, lambda_1: ArrayLike, lambda_2: ArrayLike) -> NDArray:
    """Deformed thickness t = t0 lambda_3 = t0 / (lambda_1 lambda_2) [m] (incompressible).

    000 Sec. 2.2: lambda_0 = lambda^-2 under the equibiaxial pre-stretch; 000 Sec. 2.3.1 quotes
    0.0625 mm at 400 % for the 1 mm VHB 4910 (= 1 mm / 4^2, tested).
    """
    l1, l2 = _stretches(lambda_1, lambda_2)
    if not (np.isfinite(thickness_0_m) and thickness_0_m > 0.0):
        raise ModelError(f"thickness_0_m={thickness_0_m} must be in (0, inf)")
    return thickness_0_m / (l1 * l2)


__all__ = [
    "ALPHA_TABLE1",
    "MU_TABLE1_PA",
    "OgdenMaterial",
    "PAPER_000",
    "equibiaxial_true_stress_pa",
    "nominal_stress_kernel",
    "nominal_stress_pa",
    "strain_energy_density_pa",
    "tangent_modulus_pa",
    "thickness_m",
    "true_stress_pa",
]
