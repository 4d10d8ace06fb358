"""Statics of the DEA finger (000_8ebb97c6a9db4847.txt Eq. (1)-(9), Table 1, Sec. 3.1-3.2)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.dea import (
    DEAFingerParams,
    DEAStatics,
    SectionModel,
    angle_from_displacement_rad,
    balanced_spring_rate_n_m,
    equilibrium,
    release_length_m,
    winding,
)
from soft_gripper_ros.models.dea_plant import DEAGripperParams
from soft_gripper_ros.models.ogden import strain_energy_density_pa
from soft_gripper_ros.paths import config_path

CONFIG = config_path("dea.yaml")
CALIBRATION = config_path("dea_calibration.yaml")


@pytest.fixture(scope="module")
def finger() -> DEAFingerParams:
    """The calibrated finger (config/dea.yaml + config/dea_calibration.yaml)."""
    return DEAGripperParams.from_yaml(CONFIG, CALIBRATION).finger


# ----------------------------------------------------------------------------- kinematics


def test_winding_kinematics_eq1_eq2(finger: DEAFingerParams) -> None:
    w = winding(finger)
    assert w.compression_ratio == pytest.approx(50.0 / 80.0)  # lambda_t, Eq. (1)
    lam = finger.membrane.prestretch
    # Eq. (1): lambda_1 L1 = lambda_t h0 ; Eq. (2): lambda_2 L2 = pi D (the 40 mm circumference)
    assert lam * w.reference_length_m == pytest.approx(w.compression_ratio * 0.080)
    assert lam * w.reference_width_m == pytest.approx(math.pi * finger.spring.outer_diameter_m)
    assert math.pi * finger.spring.outer_diameter_m == pytest.approx(0.040, rel=1e-4)
    # half the circumference = the 20 mm electrode width of 000 Sec. 3.1
    assert lam * w.reference_width_m / 2 == pytest.approx(0.020, rel=1e-4)


def test_config_spring_rate_is_the_balanced_rate(finger: DEAFingerParams) -> None:
    """config/dea.yaml: K from Eq. (6) at U = 0 with the optimal finger at its wound length."""
    assert finger.spring.axial_rate_n_m == pytest.approx(balanced_spring_rate_n_m(finger), rel=2e-3)
    # ... so the released 2-layer 325 % section keeps its wound 35 mm
    assert release_length_m(finger) == pytest.approx(finger.electrode_length_m, rel=2e-3)
    assert 15 < finger.spring.active_coils < 40  # a plausible 80 mm spring


def test_code_defaults_equal_config() -> None:
    """The dataclass defaults are config/dea.yaml (the calibrated B aside)."""
    from_file = DEAGripperParams.from_yaml(CONFIG)
    assert from_file == DEAGripperParams()


# ----------------------------------------------------------------------------- limits


@pytest.mark.parametrize(("layers", "prestretch"), [(1, 3.25), (2, 3.25), (1, 3.5), (2, 3.0)])
def test_zero_voltage_zero_bending(finger: DEAFingerParams, layers: int, prestretch: float) -> None:
    state = equilibrium(finger.variant(layers=layers, prestretch=prestretch), 0.0)
    assert state.bending_angle_rad == 0.0
    assert state.tip_displacement_m == 0.0
    assert state.stretch_concave == pytest.approx(state.stretch_convex)


def test_bending_grows_as_voltage_squared_at_small_voltage(finger: DEAFingerParams) -> None:
    statics = DEAStatics(finger)
    volts = np.array([50.0, 100.0, 200.0, 400.0])
    theta = np.array([statics.equilibrium(u).bending_angle_rad for u in volts])
    ratio = theta / volts**2
    np.testing.assert_allclose(ratio, ratio[0], rtol=0.01)
    # and is superquadratic (softening) well above: not a linear law in disguise
    high = statics.equilibrium(3000.0).bending_angle_rad
    assert high / 3000.0**2 > 1.05 * ratio[0]


def test_more_prestretch_thins_the_membrane(finger: DEAFingerParams) -> None:
    rest = [equilibrium(finger.variant(prestretch=p), 0.0) for p in (3.0, 3.25, 3.5)]
    thickness = [s.thickness_m for s in rest]
    assert thickness[0] > thickness[1] > thickness[2]
    # the wound (pre-stretched) thickness is t0 / lambda_p^2 (000 Sec. 2.2, lambda_0 = lambda^-2)
    at_design = rest[1]
    lam_axial = at_design.stretch_convex
    assert at_design.thickness_m == pytest.approx(1e-3 / (lam_axial * 3.25))
    fields = [equilibrium(finger.variant(prestretch=p), 1000.0).field_v_m for p in (3.0, 3.5)]
    assert fields[1] > fields[0]


def test_bends_towards_the_side_without_electrode_eq8_eq9(finger: DEAFingerParams) -> None:
    """000 Sec. 2.3.2: 'the bending deformation ... towards the direction without the electrode'."""
    s = equilibrium(finger, 3000.0)
    assert s.bending_angle_rad > 0
    assert s.stretch_convex > s.stretch_concave  # the electroded half is the convex one
    w = winding(finger)
    # Eq. (8): lambda_1 = (lambda_1a + lambda_1b) / 2 ; Eq. (9): theta = (l_b - l_a) L1 / (2 r)
    lam_mean = 0.5 * (s.stretch_concave + s.stretch_convex)
    assert lam_mean == pytest.approx(s.length_m / w.section_reference_length_m)
    theta = (s.stretch_convex - s.stretch_concave) * w.section_reference_length_m
    assert theta / (2 * w.fibre_offset_m) == pytest.approx(s.bending_angle_rad)


# ----------------------------------------------------------------------------- consistency


def _potential_j(model: SectionModel, s: float, theta: float, voltage_v: float) -> float:
    """Pi = spring + membrane energy - U Q + (1/2) C U^2 = ... - (1/2) C U^2 at fixed voltage."""
    w = model.winding
    p = model.params
    la, lb = model.fibre_stretches(np.array([s]), np.array([theta]))
    lam2 = p.membrane.prestretch
    volume = w.membrane_area_m2 * w.section_reference_length_m  # one half, all layers
    membrane = volume * float(
        strain_energy_density_pa(la, lam2, p.membrane.ogden)[0]
        + strain_energy_density_pa(lb, lam2, p.membrane.ogden)[0]
    )
    spring = 0.5 * w.section_rate_n_m * (w.section_free_length_m - s) ** 2
    spring += 0.5 * p.spring.bending_stiffness_n_m2 / p.electrode_length_m * theta**2
    cap = float(model.capacitance_f(np.array([s]), np.array([theta]))[0])
    return spring + membrane - 0.5 * cap * voltage_v**2


@pytest.mark.parametrize("voltage_v", [0.0, 2000.0, 3500.0])
def test_forces_are_the_gradient_of_the_potential(
    finger: DEAFingerParams, voltage_v: float
) -> None:
    """The consistent Eq. (5)-(6): Q = -grad Pi, with the electric term (1/2) U^2 grad C (the
    U dQ of Eq. (5) at fixed voltage), i.e. quadratic in U (Eq. (6)'s U eps lambda / L0^2 is not)."""
    model = SectionModel(finger)
    s, theta = 0.037, 0.2
    q_s, q_t = model.generalized_forces(np.array([s]), np.array([theta]), np.array([voltage_v]))
    _, fb, wrinkled = model.fibre_forces_n(np.array([s]), np.array([theta]), np.array([voltage_v]))
    assert not wrinkled[0]
    h = 1e-8
    ds = _potential_j(model, s + h, theta, voltage_v) - _potential_j(model, s - h, theta, voltage_v)
    dt = _potential_j(model, s, theta + h, voltage_v) - _potential_j(model, s, theta - h, voltage_v)
    assert q_s[0] == pytest.approx(-ds / (2 * h), rel=1e-4, abs=1e-9)
    assert q_t[0] == pytest.approx(-dt / (2 * h), rel=1e-4, abs=1e-11)


def test_scalar_kernel_equals_vectorised(finger: DEAFingerParams) -> None:
    model = SectionModel(finger)
    s = np.array([0.034, 0.038, 0.045])
    th = np.array([0.0, 0.2, -0.1])
    u = np.array([0.0, 3000.0, 5400.0])
    za = np.array([3.1, 3.4, 4.0])
    zb = np.array([3.2, 3.3, 4.5])
    q_s, q_t = model.generalized_forces(s, th, u, za, zb)
    for i in range(3):
        qs_i, qt_i, _, _ = model.generalized_forces_scalar(s[i], th[i], u[i], za[i], zb[i])
        assert qs_i == pytest.approx(q_s[i], rel=1e-12, abs=1e-15)
        assert qt_i == pytest.approx(q_t[i], rel=1e-12, abs=1e-15)


# ----------------------------------------------------------------------------- wrinkling


def test_wrinkling_modelled_tension_lost_and_bending_saturates(finger: DEAFingerParams) -> None:
    """Choice: a slack membrane carries no compression. With Table 1 the electroded half of the
    2-layer 325 % finger goes slack at ~4.5 kV; past that the bending no longer grows."""
    statics = DEAStatics(finger)
    below = statics.equilibrium(4000.0)
    at_50 = statics.equilibrium(5000.0)
    at_54 = statics.equilibrium(5400.0)
    assert not below.wrinkled
    assert at_50.wrinkled and at_54.wrinkled
    assert at_54.tip_displacement_m == pytest.approx(at_50.tip_displacement_m, rel=1e-9)
    model = statics.model
    s, th, u = np.array([at_54.length_m]), np.array([at_54.bending_angle_rad]), np.array([5400.0])
    _, fb, _ = model.fibre_forces_n(s, th, u)
    assert fb[0] == 0.0  # no compression carried


def test_without_wrinkling_the_film_would_carry_compression(finger: DEAFingerParams) -> None:
    """Why wrinkling is on (1/2, see test_dea_calibration for 2/2): switched off, the electroded
    half of the calibrated finger carries a compressive stress at 5.4 kV far above the ~1 kPa a
    70 um film between two coils 1.3 mm apart can take before buckling."""
    solid = replace(finger, wrinkling=False)
    state = equilibrium(solid, 5400.0, check_breakdown=False)
    model = SectionModel(solid)
    s, th = np.array([state.length_m]), np.array([state.bending_angle_rad])
    _, fb, slack = model.fibre_forces_n(s, th, np.array([5400.0]))
    stress_pa = fb[0] / model.winding.membrane_area_m2
    assert slack[0] and stress_pa < -10e3
    # a membrane strip clamped on two coils: Euler stress pi^2 E t^2 / (3 (1 - nu^2) a^2)
    e_pa = 3 * finger.membrane.ogden.initial_shear_modulus_pa
    gap_m = (0.080 - 0.030) / finger.spring.active_coils - finger.spring.wire_diameter_m
    buckling_pa = math.pi**2 * e_pa * state.thickness_m**2 / (3 * 0.75 * gap_m**2)
    assert buckling_pa < 2e3 < -stress_pa


# ----------------------------------------------------------------------------- breakdown


def test_breakdown_strength_falls_with_thinner_membranes(finger: DEAFingerParams) -> None:
    b = finger.breakdown
    t = np.array([100e-6, 80e-6, 60e-6])
    e1 = b.strength_v_m(t, 1)
    assert np.all(np.diff(e1) < 0)
    assert np.all(b.strength_v_m(t, 2) < e1)  # stacked layers: lower (000 Sec. 3.2.2)


def test_two_layer_350_breaks_down_and_stops_bending(finger: DEAFingerParams) -> None:
    variant = finger.variant(layers=2, prestretch=3.5)
    state = equilibrium(variant, 5400.0)
    assert state.broken_down
    assert 3000.0 < state.voltage_v < 5400.0
    assert state.field_v_m == pytest.approx(state.breakdown_strength_v_m, rel=1e-3)
    assert state.field_v_m >= state.breakdown_strength_v_m * (1 - 1e-3)


@pytest.mark.parametrize(("layers", "prestretch"), [(2, 3.25), (1, 3.25), (1, 3.5)])
def test_other_paper_fingers_reach_5p4kv(
    finger: DEAFingerParams, layers: int, prestretch: float
) -> None:
    state = equilibrium(finger.variant(layers=layers, prestretch=prestretch), 5400.0)
    assert not state.broken_down
    assert state.voltage_v == 5400.0
    assert state.field_v_m < state.breakdown_strength_v_m


# ----------------------------------------------------------------------------- angle


@pytest.mark.parametrize(("delta_mm", "angle_deg"), [(12.51, 19.66), (13.01, 20.39)])
def test_angle_displacement_pairs_of_the_paper(delta_mm: float, angle_deg: float) -> None:
    assert math.degrees(angle_from_displacement_rad(delta_mm * 1e-3)) == pytest.approx(
        angle_deg, abs=0.01
    )


# ----------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    ("data", "pattern"),
    [
        ({"membrane": {"layers": 3}}, r"membrane\.layers=3 must be in \[1, 2\]"),
        ({"membrane": {"prestretch": 9.0}}, r"membrane\.prestretch=9\.0 must be in \[1\.5, 5\]"),
        ({"spring": {"compression_m": 0.09}}, r"spring\.compression_m=0\.09 must be in \(0, "),
        ({"spring": {"axial_rate_n_m": -1}}, r"spring\.axial_rate_n_m=-1 must be in \(0, "),
        (
            {"breakdown": {"multilayer_factor": 0}},
            r"breakdown\.multilayer_factor=0 must be in \(0, 1\]",
        ),
        ({"membrane": {"colour": "red"}}, r"finger\.membrane\.colour: unknown key"),
        ({"electrode_length_m": 0.2}, r"finger\.electrode_length_m=0\.2 must be in \(0, 0\.05\]"),
        ({"wrinkling": "yes"}, r"finger\.wrinkling='yes' must be true or false"),
    ],
)
def test_invalid_finger_names_key_value_range(data: dict, pattern: str) -> None:
    with pytest.raises(ModelError, match=pattern):
        DEAFingerParams.from_dict(data)


def test_invalid_config_file_fails_with_key_path(tmp_path: Path) -> None:
    bad = tmp_path / "invalid_dea.yaml"
    bad.write_text(
        "finger:\n  membrane:\n    relative_permittivity: 0.5\ngripper:\n  palm_radius_m: 0.02\n",
        encoding="utf-8",
    )
    with pytest.raises(ModelError, match=r"relative_permittivity=0\.5 must be in \[1, 20\]"):
        DEAGripperParams.from_yaml(bad)
    with pytest.raises(ModelError, match="not found"):
        DEAGripperParams.from_yaml(tmp_path / "missing.yaml")


def test_voltage_out_of_range_rejected(finger: DEAFingerParams) -> None:
    with pytest.raises(ModelError, match=r"voltage_v=-1\.0 must be in \[0, 100000\]"):
        equilibrium(finger, -1.0)


def test_voltage_sweep_fig13(finger: DEAFingerParams) -> None:
    """000 Fig. 13: deformations from 0 to 5.4 kV; the sweep is one continuation."""
    volts = np.linspace(0.0, 5400.0, 10)
    states = DEAStatics(finger).sweep(volts)
    assert len(states) == 10
    disp = np.array([s.tip_displacement_m for s in states])
    assert disp[0] == 0.0 and np.all(np.diff(disp) >= -1e-12)
    assert disp[-1] == pytest.approx(equilibrium(finger, 5400.0).tip_displacement_m, rel=1e-6)
    broken = DEAStatics(finger.variant(prestretch=3.5)).sweep(volts)
    assert len(broken) < 10 and broken[-1].broken_down
    with pytest.raises(ModelError, match="must be non-decreasing"):
        DEAStatics(finger).sweep([0.0, 2000.0, 1000.0])
