"""DEA finger (000_8ebb97c6a9db4847.txt): why the 1-layer 350 % prediction misses (issue 9).

Documents the model's behaviour behind the strict xfail of test_dea_calibration.py (~12 static
solves).
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from soft_gripper_ros.calibration.dea import PAPER_POINTS, load_params, with_bending_stiffness
from soft_gripper_ros.models.dea import DEAFingerParams, equilibrium, winding
from soft_gripper_ros.models.ogden import nominal_stress_pa

U_V = 5400.0


@pytest.fixture(scope="module")
def finger() -> DEAFingerParams:
    return load_params().finger


def _one_layer(finger: DEAFingerParams, prestretch: float, volts: float = U_V):
    params = finger.variant(layers=1, prestretch=prestretch)
    return params, equilibrium(params, volts)


def _passive_moment_nm(params: DEAFingerParams, stretch_concave: float) -> float:
    """y_c F_a, F_a = n t0 (L2 / 2) s_1(lambda_1a, lambda_p) (000 Eq. (2), (4), (8)-(9))."""
    w = winding(params)
    s1 = float(
        nominal_stress_pa(stretch_concave, params.membrane.prestretch, params.membrane.ogden)
    )
    return w.fibre_offset_m * w.membrane_area_m2 * s1


def test_at_5_4_kv_the_bending_is_the_passive_half_moment(finger: DEAFingerParams) -> None:
    """Electroded half slack: (B / L_e) theta = y_c F_a exactly, so theta ~ L2 s_1 ~ s_1 / lambda_p."""
    for prestretch in (3.25, 3.5):
        params, st = _one_layer(finger, prestretch)
        assert st.wrinkled and st.stable and not st.broken_down
        k_theta = params.spring.bending_stiffness_n_m2 / params.electrode_length_m
        moment = _passive_moment_nm(params, st.stretch_concave)
        assert k_theta * st.bending_angle_rad == pytest.approx(moment, rel=1e-8)


def test_saturated_bending_falls_with_prestretch_for_any_spring_rate(finger) -> None:
    """The 350/325 % ratio is L2 s_1 y_c of the passive half: < 1 whatever the axial rate K."""
    ratios = []
    for rate in (20.0, 28.0, 40.0):
        f = replace(finger, spring=replace(finger.spring, axial_rate_n_m=rate))
        (pa, a), (pb, b) = _one_layer(f, 3.25), _one_layer(f, 3.5)
        assert a.wrinkled and b.wrinkled
        ratio = b.bending_angle_rad / a.bending_angle_rad
        expected = _passive_moment_nm(pb, b.stretch_concave) / _passive_moment_nm(
            pa, a.stretch_concave
        )
        assert ratio == pytest.approx(expected, rel=1e-8)
        ratios.append(ratio)
    assert max(ratios) < 0.96
    assert max(ratios) - min(ratios) < 2e-3


def test_while_the_film_is_taut_the_bending_rises_with_prestretch(finger) -> None:
    """Below the slack voltage the model has the paper's trend (000 Sec. 3.2.2: 6.05 -> 6.91 mm)."""
    (_, a), (_, b) = _one_layer(finger, 3.25, 3000.0), _one_layer(finger, 3.5, 3000.0)
    assert not a.wrinkled and not b.wrinkled
    assert b.tip_displacement_m / a.tip_displacement_m > 1.1


def test_solid_film_reaches_the_calibration_point_but_breaks_down() -> None:
    """wrinkling off: a stable 12.51 mm at 5.4 kV exists mechanically (no snap); the calibration
    fails because that finger breaks down before 5.4 kV with config/dea.yaml's breakdown law."""
    (point,) = [p for p in PAPER_POINTS if p.role == "calibration"]
    solid = replace(load_params(calibration=False).finger, wrinkling=False)
    disp = {}
    for b in (2.9e-4, 3.2e-4):
        params = with_bending_stiffness(solid, b).variant(
            layers=point.layers, prestretch=point.prestretch
        )
        st = equilibrium(params, U_V, check_breakdown=False)
        assert st.voltage_v == U_V and st.stable and st.converged
        disp[b] = st.tip_displacement_m * 1e3
        broken = equilibrium(params, U_V)
        assert broken.broken_down and broken.voltage_v < U_V
    assert disp[3.2e-4] < point.displacement_mm < disp[2.9e-4]
    assert math.isfinite(disp[2.9e-4])
