"""Tests of the Yeoh material (001_48d883bd2c40a80c.txt Eq. (5)-(7))."""

from __future__ import annotations

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.yeoh import (
    C10_PAPER_PA,
    C20_PAPER_PA,
    C30_PAPER_PA,
    YeohMaterial,
    nominal_stress_pa,
    small_strain_modulus_pa,
    strain_energy_density_pa,
    true_stress_pa,
)

PLANAR = YeohMaterial()
PAPER = YeohMaterial(strain_energy_form="paper")
STRETCHES = np.linspace(0.7, 2.0, 27)


def eq7_printed(lam: np.ndarray) -> np.ndarray:
    """001 Eq. (7) typed in independently from the print."""
    c10, c20, c30 = C10_PAPER_PA, C20_PAPER_PA, C30_PAPER_PA
    x = lam**2 + 1 / lam**2 - 2
    return 2 * (lam**2 - 1) * (c10 + 3 * c30 * x**2) - 4 * c20 * (1 / lam**2 - 1) * x


def test_coefficients_are_the_paper_values_in_pa() -> None:
    assert PLANAR.c10_pa == pytest.approx(4.94e4)
    assert PLANAR.c20_pa == pytest.approx(-7.5e2)
    assert PLANAR.c30_pa == pytest.approx(4.41e4)
    assert PLANAR.strain_energy_form == "planar_tension"


def test_paper_form_is_eq7_literally() -> None:
    np.testing.assert_allclose(true_stress_pa(STRETCHES, PAPER), eq7_printed(STRETCHES), rtol=1e-12)


def test_planar_form_is_sigma3_zero_closed_form() -> None:
    lam = STRETCHES
    x = lam**2 + lam**-2 - 2
    w1 = C10_PAPER_PA + 2 * C20_PAPER_PA * x + 3 * C30_PAPER_PA * x**2
    np.testing.assert_allclose(true_stress_pa(lam, PLANAR), 2 * (lam**2 - lam**-2) * w1, rtol=1e-12)


@pytest.mark.parametrize("material", [PLANAR, PAPER])
def test_nominal_is_true_over_stretch(material: YeohMaterial) -> None:
    np.testing.assert_allclose(
        nominal_stress_pa(STRETCHES, material) * STRETCHES,
        true_stress_pa(STRETCHES, material),
        rtol=1e-12,
    )


def test_planar_nominal_stress_is_energy_derivative() -> None:
    h = 1e-6
    dw = (
        strain_energy_density_pa(STRETCHES + h, PLANAR)
        - strain_energy_density_pa(STRETCHES - h, PLANAR)
    ) / (2 * h)
    np.testing.assert_allclose(nominal_stress_pa(STRETCHES, PLANAR), dw, rtol=1e-6, atol=1e-3)


def test_paper_form_is_not_the_energy_derivative() -> None:
    """Documents the paper's inconsistency: Eq. (7) != dW/dlambda of Eq. (6)."""
    lam = np.array([1.3])
    h = 1e-6
    dw = (strain_energy_density_pa(lam + h, PAPER) - strain_energy_density_pa(lam - h, PAPER)) / (
        2 * h
    )
    assert abs(nominal_stress_pa(lam, PAPER)[0] - dw[0]) > 0.1 * abs(dw[0])


@pytest.mark.parametrize(("material", "factor"), [(PLANAR, 8.0), (PAPER, 4.0)])
def test_small_strain_modulus(material: YeohMaterial, factor: float) -> None:
    eps = 1e-5
    slope = (true_stress_pa(1 + eps, material) - true_stress_pa(1 - eps, material)) / (2 * eps)
    assert slope == pytest.approx(factor * C10_PAPER_PA, rel=1e-6)
    assert small_strain_modulus_pa(material) == pytest.approx(factor * C10_PAPER_PA)


@pytest.mark.parametrize("material", [PLANAR, PAPER])
def test_stress_free_at_rest_and_signed(material: YeohMaterial) -> None:
    assert true_stress_pa(1.0, material) == pytest.approx(0.0, abs=1e-9)
    assert np.all(true_stress_pa(np.array([1.1, 1.5, 2.0]), material) > 0)
    assert np.all(true_stress_pa(np.array([0.6, 0.9]), material) < 0)
    assert np.all(np.diff(nominal_stress_pa(STRETCHES, material)) > 0)


def test_energy_zero_at_rest_and_positive() -> None:
    assert strain_energy_density_pa(1.0, PLANAR) == pytest.approx(0.0, abs=1e-12)
    assert np.all(strain_energy_density_pa(np.array([0.8, 1.2, 1.8]), PLANAR) > 0)


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"c10_pa": 0.0}, "c10_pa=0.0"),
        ({"c30_pa": -1.0}, "c30_pa=-1.0"),
        ({"c20_pa": -1.0e5}, "c20_pa=-100000.0"),
        ({"strain_energy_form": "neo"}, "strain_energy_form='neo'"),
    ],
)
def test_invalid_material_names_field(kwargs: dict, text: str) -> None:
    with pytest.raises(ModelError, match=text):
        YeohMaterial(**kwargs)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_invalid_stretch(bad: float) -> None:
    with pytest.raises(ValueError, match="stretch"):
        true_stress_pa(bad, PLANAR)
