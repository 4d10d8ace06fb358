"""Tests of the 3-term Ogden law (000_8ebb97c6a9db4847.txt Eq. (4), Table 1)."""

from __future__ import annotations

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.ogden import (
    ALPHA_TABLE1,
    MU_TABLE1_PA,
    OgdenMaterial,
    equibiaxial_true_stress_pa,
    nominal_stress_kernel,
    nominal_stress_pa,
    strain_energy_density_pa,
    tangent_modulus_pa,
    thickness_m,
    true_stress_pa,
)

TABLE1 = OgdenMaterial()
STRETCH = np.linspace(0.8, 6.0, 40)


def test_table1_values() -> None:
    assert TABLE1.mu_pa == (24940.0, 57340.0, -57400.0)
    assert TABLE1.alpha == (1.2814, 3.0164, 3.0158)
    assert MU_TABLE1_PA == TABLE1.mu_pa and ALPHA_TABLE1 == TABLE1.alpha
    # mu_0 = sum mu_i alpha_i / 2 = 15.9 kPa (see the module doc)
    assert TABLE1.initial_shear_modulus_pa == pytest.approx(15906.0, rel=1e-3)


def test_undeformed_state_is_stress_and_energy_free() -> None:
    assert strain_energy_density_pa(1.0, 1.0, TABLE1) == pytest.approx(0.0, abs=1e-9)
    assert nominal_stress_pa(1.0, 1.0, TABLE1) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("lambda_2", [1.0, 3.0, 3.25, 3.5])
def test_nominal_stress_is_the_derivative_of_eq4(lambda_2: float) -> None:
    h = 1e-6
    w_plus = strain_energy_density_pa(STRETCH + h, lambda_2, TABLE1)
    w_minus = strain_energy_density_pa(STRETCH - h, lambda_2, TABLE1)
    np.testing.assert_allclose(
        nominal_stress_pa(STRETCH, lambda_2, TABLE1), (w_plus - w_minus) / (2 * h), rtol=1e-6
    )
    s_plus = nominal_stress_pa(STRETCH + h, lambda_2, TABLE1)
    s_minus = nominal_stress_pa(STRETCH - h, lambda_2, TABLE1)
    np.testing.assert_allclose(
        tangent_modulus_pa(STRETCH, lambda_2, TABLE1), (s_plus - s_minus) / (2 * h), rtol=1e-5
    )


def test_kernel_matches_validated_function() -> None:
    np.testing.assert_allclose(
        nominal_stress_kernel(STRETCH, 3.25, np.array(TABLE1.mu_pa), np.array(TABLE1.alpha)),
        nominal_stress_pa(STRETCH, 3.25, TABLE1),
        rtol=1e-12,
    )


def test_small_strain_limit_is_neo_hookean_mu0() -> None:
    # uniaxial-free planar test: lambda_2 = 1, s_1 ~ 4 mu_0 (lambda - 1) near 1 (plane strain)
    eps = 1e-4
    assert nominal_stress_pa(1 + eps, 1.0, TABLE1) / eps == pytest.approx(
        4 * TABLE1.initial_shear_modulus_pa, rel=1e-3
    )


def test_true_stress_and_equibiaxial() -> None:
    lam = np.array([3.0, 3.25, 3.5])
    np.testing.assert_allclose(
        true_stress_pa(lam, 2.0, TABLE1), lam * nominal_stress_pa(lam, 2.0, TABLE1)
    )
    sigma = equibiaxial_true_stress_pa(lam, TABLE1)
    closed = sum(
        m * (lam**a - lam ** (-2 * a)) for m, a in zip(TABLE1.mu_pa, TABLE1.alpha, strict=True)
    )
    np.testing.assert_allclose(sigma, closed, rtol=1e-12)
    # 000 Sec. 2.3.1 / Fig. 3b: the membrane stress rises with the pre-stretch ratio
    assert np.all(np.diff(sigma) > 0)


def test_thickness_incompressible_and_paper_value() -> None:
    # 000 Sec. 2.3.1: "When the pre-stretching ratio is 400 %, the thickness ... is 0.0625 mm"
    assert thickness_m(1e-3, 4.0, 4.0) == pytest.approx(0.0625e-3, rel=1e-12)
    t = thickness_m(1e-3, np.array([3.0, 3.25, 3.5]), np.array([3.0, 3.25, 3.5]))
    assert np.all(np.diff(t) < 0)  # more pre-stretch -> thinner membrane


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"mu_pa": (1.0, 2.0)}, "3 terms"),
        ({"mu_pa": (float("nan"), 0.0, 0.0)}, r"membrane\.ogden\.mu_pa\[0\]=nan must be in"),
        ({"alpha": (1.0, 0.0, 2.0)}, r"membrane\.ogden\.alpha\[1\]=0.0 must be in"),
        ({"mu_pa": (-1.0, 0.0, 0.0)}, "initial shear modulus"),
    ],
)
def test_invalid_material_names_field_value_range(kwargs: dict, pattern: str) -> None:
    with pytest.raises(ModelError, match=pattern):
        OgdenMaterial(**kwargs)


def test_bad_stretch_rejected() -> None:
    with pytest.raises(ModelError, match="lambda_1"):
        nominal_stress_pa(-1.0, 1.0, TABLE1)
    with pytest.raises(ModelError, match="lambda_2"):
        strain_energy_density_pa(1.0, float("nan"), TABLE1)
