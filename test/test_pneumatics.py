"""Tests of the orifice flow and chamber pressure laws (001_48d883bd2c40a80c.txt Eq. (19)-(22))."""

from __future__ import annotations

import numpy as np
import pytest

from soft_gripper_ros.models.constants import (
    KAPPA_AIR,
    KAPPA_CRITICAL_PRESSURE_RATIO,
    P_ATM_PA,
    R_AIR_J_PER_KG_K,
    T_SOURCE_K,
    ModelError,
)
from soft_gripper_ros.models.integrators import integrate_rk4
from soft_gripper_ros.models.pneumatics import (
    PHI_CHOKED,
    chamber_pressure_rate_pa_s,
    choked_mass_flow_kg_s,
    flow_function,
    iso6358_effective_area_m2,
    iso6358_mass_flow_kg_s,
    orifice_mass_flow_kg_s,
    series_area_m2,
)

AREA = 1.0e-6
P_UP = 5.0e5


def test_choked_constant_is_flow_function_at_critical_ratio() -> None:
    # the paper's 0.2588 is the unchoked branch at its rounded 0.528
    s528 = 0.528
    raw_528 = np.sqrt(s528 ** (2 / KAPPA_AIR) - s528 ** ((KAPPA_AIR + 1) / KAPPA_AIR))
    assert raw_528 == pytest.approx(0.2588, abs=5e-5)
    assert PHI_CHOKED == pytest.approx(0.2588, abs=5e-5)
    assert float(flow_function(0.1)) == PHI_CHOKED
    assert KAPPA_CRITICAL_PRESSURE_RATIO == pytest.approx(0.52828, abs=1e-5)
    # maximum of the unchoked branch is at the critical ratio
    s = np.linspace(0.3, 0.8, 5001)
    raw = np.sqrt(s ** (2 / KAPPA_AIR) - s ** ((KAPPA_AIR + 1) / KAPPA_AIR))
    assert s[np.argmax(raw)] == pytest.approx(KAPPA_CRITICAL_PRESSURE_RATIO, abs=2e-4)


def test_flow_continuous_at_critical_ratio() -> None:
    b = KAPPA_CRITICAL_PRESSURE_RATIO
    below = orifice_mass_flow_kg_s(P_UP, P_UP * (b - 1e-9), AREA)
    above = orifice_mass_flow_kg_s(P_UP, P_UP * (b + 1e-9), AREA)
    assert above == pytest.approx(below, rel=1e-7)
    assert below == pytest.approx(choked_mass_flow_kg_s(P_UP, AREA), rel=1e-12)


def test_flow_continuous_at_laminar_ratio() -> None:
    below = orifice_mass_flow_kg_s(P_UP, P_UP * (0.999 - 1e-10), AREA)
    above = orifice_mass_flow_kg_s(P_UP, P_UP * (0.999 + 1e-10), AREA)
    assert above == pytest.approx(below, rel=1e-5)
    # linear below 0.1 % pressure difference
    q1 = orifice_mass_flow_kg_s(P_UP, P_UP * (1 - 2e-4), AREA)
    q2 = orifice_mass_flow_kg_s(P_UP, P_UP * (1 - 4e-4), AREA)
    assert q2 == pytest.approx(2 * q1, rel=1e-3)


def test_sign_and_antisymmetry() -> None:
    pa = np.array([2e5, 3e5, 1.2e5, 6e5])
    pb = np.array([1e5, 3e5, 1.1e5, 1e5])
    forward = orifice_mass_flow_kg_s(pa, pb, AREA)
    np.testing.assert_allclose(orifice_mass_flow_kg_s(pb, pa, AREA), -forward)
    assert forward[1] == 0.0
    assert np.all(forward[[0, 2, 3]] > 0)
    assert orifice_mass_flow_kg_s(3e5, 1e5, 0.0) == 0.0


def test_flow_decreases_with_downstream_pressure() -> None:
    down = np.linspace(0.0, P_UP, 400)
    q = orifice_mass_flow_kg_s(P_UP, down, AREA)
    assert np.all(np.diff(q) <= 1e-18)
    np.testing.assert_allclose(q[down < 0.5 * P_UP], choked_mass_flow_kg_s(P_UP, AREA))


def test_incompressible_limit() -> None:
    """Small dp: Q -> A sqrt(2 rho dp) (Bernoulli)."""
    dp = 0.005 * P_UP
    rho = P_UP / (R_AIR_J_PER_KG_K * T_SOURCE_K)
    q = orifice_mass_flow_kg_s(P_UP, P_UP - dp, AREA)
    assert q == pytest.approx(AREA * np.sqrt(2 * rho * dp), rel=0.01)


def test_rigid_fill_matches_closed_form_choked_rate() -> None:
    """Fixed volume, choked inflow: dp/dt = kappa R T_s Q* / V exactly (001 Eq. (19))."""
    volume = 1.0e-5

    def f(t: float, x: np.ndarray) -> np.ndarray:
        q = orifice_mass_flow_kg_s(P_UP, x, AREA)
        return chamber_pressure_rate_pa_s(x, volume, 0.0, q)

    rate = KAPPA_AIR * R_AIR_J_PER_KG_K * T_SOURCE_K * choked_mass_flow_kg_s(P_UP, AREA) / volume
    t_end = 0.9 * (KAPPA_CRITICAL_PRESSURE_RATIO * P_UP - P_ATM_PA) / rate  # still choked
    p_end = integrate_rk4(f, 0.0, np.array([P_ATM_PA]), t_end, 1e-4)[0]
    assert p_end == pytest.approx(P_ATM_PA + rate * t_end, rel=1e-9)


def test_closed_chamber_moving_volume_is_isentropic() -> None:
    """Q = 0, V(t) = V0 (1 + 0.5 sin t): p V^kappa stays constant."""
    v0 = 1.0e-5

    def volume(t: float) -> float:
        return v0 * (1 + 0.5 * np.sin(3 * t))

    def f(t: float, x: np.ndarray) -> np.ndarray:
        dv = v0 * 1.5 * np.cos(3 * t)
        return chamber_pressure_rate_pa_s(x, volume(t), dv, 0.0)

    p0 = 2.0e5
    for t_end in (0.3, 1.0, 2.0):
        p = integrate_rk4(f, 0.0, np.array([p0]), t_end, 1e-3)[0]
        assert p * volume(t_end) ** KAPPA_AIR == pytest.approx(p0 * v0**KAPPA_AIR, rel=1e-7)


def test_series_areas() -> None:
    assert series_area_m2(2e-6, 2e-6) == pytest.approx(2e-6 / np.sqrt(2))
    assert series_area_m2(3e-6) == pytest.approx(3e-6)
    assert series_area_m2(1e-6, 0.0) == 0.0
    np.testing.assert_allclose(
        series_area_m2(np.array([1e-6, 4e-6]), 3e-6), [1 / np.sqrt(1 + 1 / 9) * 1e-6, 2.4e-6]
    )
    with pytest.raises(ModelError, match="areas_m2"):
        series_area_m2(-1.0)


def test_iso6358_conversion_and_choked_agreement() -> None:
    c = 1.0e-8  # 1 dm^3/(s bar)
    area = iso6358_effective_area_m2(c)
    assert area == pytest.approx(5.0e-6, rel=0.02)  # rule of thumb S ~ 5 C
    q_iso = iso6358_mass_flow_kg_s(P_UP, 1e5, c, 0.528)
    assert q_iso == pytest.approx(choked_mass_flow_kg_s(P_UP, area), rel=1e-9)
    assert iso6358_mass_flow_kg_s(P_UP, P_UP, c, 0.3) == 0.0
    assert iso6358_mass_flow_kg_s(1e5, P_UP, c, 0.3) == pytest.approx(
        -iso6358_mass_flow_kg_s(P_UP, 1e5, c, 0.3)
    )


@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"temperature_k": -1.0}, "temperature_k=-1.0"),
        ({"laminar_ratio": 0.4}, "laminar_ratio=0.4"),
    ],
)
def test_argument_validation(kwargs: dict, text: str) -> None:
    with pytest.raises(ModelError, match=text):
        orifice_mass_flow_kg_s(2e5, 1e5, AREA, **kwargs)


def test_series_area_of_a_nearly_closed_path_is_zero_not_an_error() -> None:
    from soft_gripper_ros.models.pneumatics import series_area_scalar_m2

    assert series_area_scalar_m2(1e-200, 1e-6) == 0.0
    assert series_area_scalar_m2(2e-6, 2e-6) == pytest.approx(2e-6 / 2**0.5)
