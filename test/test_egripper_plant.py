"""Tests of the E-Gripper plant (001_48d883bd2c40a80c.txt Eq. (17)-(22) assembled)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from soft_gripper_ros.models.constants import KAPPA_AIR, P_ATM_PA, ModelError
from soft_gripper_ros.models.egripper import (
    CHAMBER_CHANNELS,
    CHAMBER_NAMES,
    JOINT_SEGMENT,
    JOINT_TO_SEGMENT_SUM,
    MAX_PRESSURE_STIFFNESS_STEP,
    N_PLANT_STATES,
    EGripperParams,
    EGripperPlant,
    channel_pressures_pa,
)

CONFIG = Path(__file__).resolve().parents[1] / "config" / "egripper.yaml"


@dataclass(frozen=True)
class Port:
    source_pressure_pa: float
    source_area_m2: float
    sink_pressure_pa: float
    sink_area_m2: float


@dataclass
class StubResult:
    joint_torque_nm: np.ndarray
    state_derivative: np.ndarray
    normal_force_n: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    in_contact: np.ndarray = field(default_factory=lambda: np.zeros((3, 3), bool))
    object_position_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    object_slip_m: float = 0.0
    pull_force_n: float = 0.0
    grip_capacity_n: float = 0.0
    marker_position_m: np.ndarray = field(default_factory=lambda: np.zeros((3, 15, 3)))
    fingertip_position_m: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


class FreeFinger:
    """Free-finger stub of the mechanics protocol with one 'clock' state (derivative 1).

    ``torque_nm``: (3, 15) contact torque on every joint (root first).
    """

    n_states = 1

    def __init__(self, torque_nm: np.ndarray | None = None) -> None:
        self.torque = np.zeros((3, 15)) if torque_nm is None else torque_nm
        self.pulls: list[float] = []

    def initial_state(self) -> np.ndarray:
        return np.zeros(1)

    def evaluate(self, theta, omega, state, pull_force_n):  # noqa: ANN001, ANN201
        assert theta.shape == (3, 15) and omega.shape == (3, 15)
        self.pulls.append(pull_force_n)
        return StubResult(
            joint_torque_nm=self.torque.copy(),
            state_derivative=np.ones(1),
            pull_force_n=pull_force_n,
        )


def fast_params(**segment_overrides: float) -> EGripperParams:
    """Config with big inlets and a coarse substep so the tests settle quickly."""
    seg = {"inlet_area_m2": 5.0e-7, **segment_overrides}
    return EGripperParams.from_yaml(
        CONFIG,
        overrides={
            "segments": {"s1": seg, "s2": seg, "s3": seg},
            "integration": {"substep_s": 5.0e-4},
        },
    )


def source_ports(gauge_pa: list[float], area: float = 1e-5) -> list[Port]:
    """Regulated sources at the given gauge pressure per chamber (source = sink)."""
    return [Port(P_ATM_PA + g, area, P_ATM_PA + g, area) for g in gauge_pa]


def test_names_channels_and_state_layout() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    assert plant.chamber_names == CHAMBER_NAMES
    assert CHAMBER_NAMES[:4] == ("f0_s1", "f0_s2", "f0_s3", "f1_s1")
    assert CHAMBER_NAMES[9] == "load_cylinder"
    assert CHAMBER_CHANNELS[:3] == ("p1", "p2", "p3") and CHAMBER_CHANNELS[9] == "load"
    # 10 p + 45 joint angles + 45 rates, the mechanics' 1, then the 4 hose pressures
    assert plant.n_states == N_PLANT_STATES + 1 + 4 == 105
    assert plant.hose_slice == slice(101, 105)
    x = plant.state()
    np.testing.assert_allclose(x[:10], P_ATM_PA)
    np.testing.assert_allclose(x[10:101], 0.0)
    np.testing.assert_allclose(x[101:], P_ATM_PA)


def test_zero_pressure_stays_at_rest() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    for ports in (None, source_ports([0.0] * 10)):
        plant.reset()
        if ports is not None:
            plant.set_ports(ports)
        for _ in range(20):
            plant.step(0.002)
        out = plant.outputs()
        np.testing.assert_allclose(out.chamber_pressure_pa, P_ATM_PA, atol=1e-9)
        np.testing.assert_allclose(out.segment_angle_rad, 0.0, atol=1e-12)
        np.testing.assert_allclose(out.segment_velocity_rad_s, 0.0, atol=1e-12)
        assert out.time_s == pytest.approx(0.04)


def test_steady_state_equals_equilibrium_and_symmetry() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    gauge = [40e3, 80e3, 120e3]
    plant.set_ports(source_ports(gauge * 3 + [0.0]))
    for _ in range(150):
        plant.step(0.01)
    out = plant.outputs()
    expected = plant.equilibrium(gauge)
    for finger in range(3):
        np.testing.assert_allclose(out.segment_angle_rad[finger], expected, rtol=2e-4)
    np.testing.assert_allclose(out.chamber_pressure_pa[:9], P_ATM_PA + np.tile(gauge, 3), rtol=1e-6)
    # symmetric inputs: the three fingers are identical to round-off
    np.testing.assert_allclose(out.segment_angle_rad[1], out.segment_angle_rad[0], rtol=1e-13)
    np.testing.assert_allclose(out.segment_angle_rad[2], out.segment_angle_rad[0], rtol=1e-13)
    assert np.all(np.abs(out.segment_velocity_rad_s) < 1e-4)
    np.testing.assert_allclose(out.segment_moment_nm, 0.0)


def test_equilibrium_monotone_and_tens_of_degrees() -> None:
    plant = EGripperPlant(EGripperParams.from_yaml(CONFIG), mechanics=FreeFinger())
    angles = np.array([plant.equilibrium([p, p, p]) for p in np.linspace(0, 150e3, 6)])
    assert np.all(np.diff(angles, axis=0) > 0)
    assert np.all(np.degrees(angles[-1]) > 20) and np.all(np.degrees(angles[-1]) < 120)
    with pytest.raises(ModelError, match="p_gauge_pa shape"):
        plant.equilibrium([1.0, 2.0])


def test_closed_chambers_compress_isentropically() -> None:
    """Ports closed, pressurised start: while the finger bends, p V^kappa is constant."""
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    x = plant.state()
    x[:9] = P_ATM_PA + 100e3
    plant.set_state(x)
    v0 = plant.chamber_volume_m3(x[10:55])
    for _ in range(25):
        plant.step(0.002)
    x1 = plant.state()
    assert np.all(x1[10:55] > 0.01)  # every joint moved
    v1 = plant.chamber_volume_m3(x1[10:55])
    np.testing.assert_allclose(v1, plant.chamber_volume_m3(plant.outputs().segment_angle_rad))
    np.testing.assert_allclose(x1[:9] * v1[:9] ** KAPPA_AIR, x[:9] * v0[:9] ** KAPPA_AIR, rtol=1e-6)
    assert np.all(x1[:9] < x[:9])


def test_contact_torque_enters_dynamics_and_moment_output() -> None:
    torque = np.full((3, 15), -0.01)
    torque[:, 12:] = 0.0  # the 3 distal joints of the tip segment are free
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger(torque))
    plant.set_ports(source_ports([0.0] * 10))  # lines open to atmosphere
    for _ in range(100):
        plant.step(0.01)
    out = plant.outputs()
    joint = out.joint_angle_rad
    assert np.all(joint[:, :12] < 0)  # pushed backwards at zero pressure
    np.testing.assert_allclose(joint[:, 12:], 0.0, atol=1e-12)  # joints are independent
    # segment moment = mean joint torque of the segment (virtual work at equal joints)
    np.testing.assert_allclose(out.segment_moment_nm[:, 1:], 0.01)
    np.testing.assert_allclose(out.segment_moment_nm[:, 0], 0.01 * 2 / 5)
    quad_m = plant._quadrature.resistance_moment_nm(joint.ravel())
    np.testing.assert_allclose(quad_m.reshape(3, 15)[:, :12], -0.01, rtol=1e-3)
    np.testing.assert_allclose(out.segment_angle_rad, joint @ JOINT_TO_SEGMENT_SUM)


def test_load_cylinder_pull_force_and_mechanics_state() -> None:
    mech = FreeFinger()
    plant = EGripperPlant(fast_params(), mechanics=mech)
    plant.set_ports(source_ports([0.0] * 9 + [50e3], area=1e-5))
    for _ in range(100):
        plant.step(0.01)
    out = plant.outputs()
    area = np.pi * 0.032**2 / 4
    assert out.chamber_pressure_pa[9] == pytest.approx(P_ATM_PA + 50e3, rel=1e-6)
    assert out.pull_force_n == pytest.approx(50e3 * area, rel=1e-6)
    assert plant.state()[100] == pytest.approx(1.0)  # mechanics 'clock' state integrated
    assert plant.pull_force_command_n(P_ATM_PA - 1e4) == 0.0


def test_step_not_a_multiple_of_substep() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    plant.step(0.0013)
    assert plant.time_s == pytest.approx(0.0013, abs=1e-15)
    assert plant.state()[100] == pytest.approx(0.0013, rel=1e-12)


def test_line_fill_is_choked_through_inlet() -> None:
    """Default (thin) inlets: a 500 kPa line fills a chamber at the closed-form choked rate."""
    params = EGripperParams.from_yaml(CONFIG)
    plant = EGripperPlant(params, mechanics=FreeFinger())
    plant.set_ports([Port(5e5, 1.0, P_ATM_PA, 0.0)] * 10)
    plant.step(0.002)
    seg = params.segments[2]
    from soft_gripper_ros.models.pneumatics import choked_mass_flow_kg_s

    q = choked_mass_flow_kg_s(5e5, float(0.8 * seg.inlet_area_m2))
    v0 = seg.geometry.end_face_area_m2 * seg.length_m + seg.dead_volume_m3
    rate = 1.4 * 287.1 * 298.5 * q / v0
    dp = plant.state()[2] - P_ATM_PA
    assert dp == pytest.approx(rate * 0.002, rel=0.01)  # volume barely grows in 2 ms


def test_from_yaml_overrides_and_ros_wrapper(tmp_path: Path) -> None:
    base = EGripperParams.from_yaml(CONFIG)
    assert base.segments[0].length_m == pytest.approx(0.055)
    assert base.segment_length_m == pytest.approx((0.055, 0.060, 0.065))
    cal = EGripperParams.from_yaml(CONFIG, overrides={"segments": {"s2": {"inertia_kg_m2": 1e-4}}})
    assert cal.segments[1].inertia_kg_m2 == 1e-4
    assert cal.segments[1].radius_m == base.segments[1].radius_m
    wrapped = tmp_path / "wrapped.yaml"
    wrapped.write_text("/plant:\n  ros__parameters:\n    integration: {substep_s: 1.0e-4}\n")
    assert EGripperParams.from_yaml(wrapped).substep_s == 1e-4


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("segments: {s1: {radius_m: -0.01}}", r"segments\.s1\.radius_m=-0\.01 must be in \(0"),
        ("segments: {s4: {}}", r"segments\.s4: unknown key"),
        ("material: {strain_energy_form: mooney}", r"material\.strain_energy_form='mooney'"),
        ("integration: {substep_s: 0.5}", r"integration\.substep_s=0\.5 must be in"),
        ("load_cylinder: {bore_m: abc}", r"load_cylinder\.bore_m='abc' must be a number"),
        ("bogus: 1", r"bogus: unknown key"),
    ],
)
def test_invalid_config_names_field(tmp_path: Path, text: str, message: str) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text + "\n")
    with pytest.raises(ModelError, match=message):
        EGripperParams.from_yaml(bad)


def test_substep_too_coarse_for_inlet_is_rejected() -> None:
    params = fast_params(inlet_area_m2=2.0e-5)
    with pytest.raises(ModelError, match=r"integration\.substep_s=0\.0005 too large for chamber"):
        EGripperPlant(params, mechanics=FreeFinger())
    default = EGripperPlant(EGripperParams.from_yaml(CONFIG), mechanics=FreeFinger())
    # the configured substep (10/7 ms) is accepted
    stiffness = default.pressure_stiffness_per_s() * default.params.substep_s
    assert np.all(stiffness <= MAX_PRESSURE_STIFFNESS_STEP)
    # the hoses on plain RK4 need <= 1 ms
    rk4_hoses = dataclasses.replace(default.params, hose_exponential=False)
    with pytest.raises(ModelError, match=r"hose_exponential=false: must be in \(0, 0\.001\]"):
        EGripperPlant(rk4_hoses, mechanics=FreeFinger())
    EGripperPlant(dataclasses.replace(rk4_hoses, substep_s=1e-3), mechanics=FreeFinger())


def test_set_ports_validation() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    with pytest.raises(ModelError, match="len"):
        plant.set_ports(source_ports([0.0] * 9))
    bad = source_ports([0.0] * 10)
    bad[3] = Port(float("nan"), 1e-6, P_ATM_PA, 0.0)
    with pytest.raises(ModelError, match=r"ports\[3\] \(f1_s1\)"):
        plant.set_ports(bad)


def test_with_real_grasp_mechanics_at_rest() -> None:
    contact = pytest.importorskip("soft_gripper_ros.models.contact")
    params = EGripperParams.from_yaml(CONFIG)
    assert isinstance(params.mechanics, contact.MechanicsParams)
    plant = EGripperPlant(params)
    for _ in range(5):
        plant.step(0.002)
    out = plant.outputs()
    assert out.marker_position_m.shape == (3, 15, 3)
    assert out.fingertip_position_m.shape == (3, 3)
    np.testing.assert_allclose(out.chamber_pressure_pa, P_ATM_PA)
    assert np.all(np.isfinite(out.segment_angle_rad))


def test_channel_pressures_follow_the_chamber_map() -> None:
    p = np.arange(10, dtype=float) * 1e3 + P_ATM_PA
    lines = channel_pressures_pa(p)
    for name in ("p1", "p2", "p3", "load"):
        members = [i for i, c in enumerate(CHAMBER_CHANNELS) if c == name]
        assert lines[name] == pytest.approx(p[members].mean())
    with pytest.raises(ModelError, match="chamber_pressure_pa shape"):
        channel_pressures_pa(p[:9])


def test_object_mount_needs_a_mechanics_model_with_an_object() -> None:
    plant = EGripperPlant(fast_params(), mechanics=FreeFinger())
    with pytest.raises(ModelError, match="no object to mount"):
        plant.set_object_mounted(False)
    default = EGripperPlant(fast_params())
    default.set_object_mounted(False)  # contact.GraspMechanics supports it
    assert not default.outputs().in_contact.any()


def test_equal_joints_reproduce_the_lumped_segment_equation() -> None:
    """Free fingers: the 5 joint ODEs of a segment are 001 Eq. (17)-(18) of its equivalent chamber.

    At any state with equal joints, sum of the joint accelerations = (M_p - M_theta - C w) / J of
    the lumped segment (inertia J_j, damping C_j, moments of the equivalent chamber at theta_j).
    """
    params = fast_params()
    plant = EGripperPlant(params, mechanics=FreeFinger())
    rng = np.random.default_rng(11)
    theta_seg = rng.uniform(0.1, 0.8, (3, 3))
    omega_seg = rng.uniform(-2.0, 2.0, (3, 3))
    x = plant.state()
    x[:9] = P_ATM_PA + rng.uniform(20e3, 150e3, 9)
    x[10:55] = (theta_seg[:, JOINT_SEGMENT] / 5).ravel()
    x[55:100] = (omega_seg[:, JOINT_SEGMENT] / 5).ravel()
    dx = plant.derivatives(0.0, x)
    accel = (dx[55:100].reshape(3, 15) @ JOINT_TO_SEGMENT_SUM).ravel()
    for c in range(9):
        seg = params.segments[c % 3]
        quad = plant._quadrature_segment[c % 3]
        m_p = (x[c] - P_ATM_PA) * seg.geometry.first_moment_m3
        m_theta = quad.resistance_moment_nm(np.array([theta_seg.ravel()[c]]))[0]
        lumped = (m_p - m_theta - seg.damping_nm_s_rad * omega_seg.ravel()[c]) / seg.inertia_kg_m2
        assert accel[c] == pytest.approx(lumped, rel=1e-9)
    # and a free run keeps the joints of each segment equal
    plant.set_ports(source_ports([40e3, 80e3, 120e3] * 3 + [0.0]))
    for _ in range(50):
        plant.step(0.002)
    joints = plant.outputs().joint_angle_rad
    assert np.all(joints > 0.02)  # every joint moved (0.05-0.08 rad after 0.1 s)
    for s in range(3):
        group = joints[:, JOINT_SEGMENT == s]
        np.testing.assert_allclose(group, group[:, :1].repeat(5, axis=1), rtol=1e-12)


def test_a_finger_stopped_by_the_sphere_keeps_bending_distal_joints() -> None:
    """001 Eq. (23) / Sec. 3.2: a joint stops at contact, the joints beyond it keep bending."""
    plant = EGripperPlant(EGripperParams.from_yaml(CONFIG))  # the sphere is mounted
    plant.set_ports(source_ports([60e3] * 9 + [0.0]))
    for _ in range(400):
        plant.step(0.002)
    out = plant.outputs()
    assert out.in_contact[:, 1].all() and not out.in_contact[:, 0].any()  # the middle touches
    joints = out.joint_angle_rad
    free = plant.equilibrium([60e3] * 3) / 5  # free joint angle per segment (tip, mid, root)
    # beyond the contact (distal middle joints, the whole tip) the joints bend as if free; 1e-4
    # is the residual of the 0.8 s settling (damped transient), far below the contact's effect
    np.testing.assert_allclose(joints[:, 7:10], free[1], rtol=1e-4)
    np.testing.assert_allclose(joints[:, 10:], free[0], rtol=1e-4)
    # proximal to it the contact force pushes the joints back, more the closer to the root
    root = joints[:, JOINT_SEGMENT == 2]
    assert np.all(np.diff(root, axis=1) > 1e-3)
    # the root segment is held at about half its free angle (11.6 vs 23.8 deg)
    assert np.all(out.segment_angle_rad[:, 2] < 0.6 * 5 * free[2])


def test_default_substep_is_converged_in_contact() -> None:
    """The default substeps against a 4x finer fixed one on a 150 kPa step grasp of the sphere
    (the stiffest contact case): grip capacity and segment angles within 0.3 % (measured at the
    10/7 ms default with its split first substep, session 13: 0.19 % and 0.02 %; the capacity
    is path-dependent, sticking bristles keep the transient's trace, and wanders by +-0.1-0.4 %
    down to h / 16 rather than converging as h^4; 2e-3 s is rejected by the constructor)."""
    results = []
    default = EGripperParams.from_yaml(CONFIG)
    fine = (default.contact_substep_s or default.substep_s) / 4
    for integration in ({}, {"substep_s": fine, "contact_substep_s": fine}):
        params = EGripperParams.from_yaml(CONFIG, overrides={"integration": integration})
        plant = EGripperPlant(params)
        plant.set_ports(source_ports([150e3] * 9 + [0.0]))
        for _ in range(300):
            plant.step(0.002)
        out = plant.outputs()
        assert out.in_contact[:, :2].all()  # tip and middle segments press on the sphere
        results.append(out)
    coarse, fine_out = results
    assert coarse.grip_capacity_n == pytest.approx(fine_out.grip_capacity_n, rel=3e-3)
    np.testing.assert_allclose(coarse.segment_angle_rad, fine_out.segment_angle_rad, rtol=3e-3)


def test_substep_follows_the_distance_to_the_object() -> None:
    """A finer contact substep (a user's choice; the default is the same 1 ms) is taken near and
    in contact only."""
    params = EGripperParams.from_yaml(
        CONFIG, overrides={"integration": {"contact_substep_s": 5e-4}}
    )
    assert params.contact_substep_s < params.substep_s
    plant = EGripperPlant(params)
    # straight fingers: the root segment's skin is 4.6 mm from the seated sphere (< 5 mm margin)
    assert plant.substep_now_s() == params.contact_substep_s
    tight = EGripperPlant(
        EGripperParams.from_yaml(
            CONFIG,
            overrides={"integration": {"contact_substep_s": 5e-4, "contact_margin_m": 0.004}},
        )
    )
    assert tight.substep_now_s() == params.substep_s  # 4.6 mm > 4 mm margin
    plant.set_ports(source_ports([60e3] * 9 + [0.0]))
    for _ in range(200):
        plant.step(0.002)
    assert plant.outputs().in_contact.any()
    assert plant.substep_now_s() == params.contact_substep_s
    plant.set_object_mounted(False)
    assert plant.substep_now_s() == params.substep_s  # nothing to touch
    stub = EGripperPlant(fast_params(), mechanics=FreeFinger())  # no near_contact: always fine
    assert stub.substep_now_s() == (stub.params.contact_substep_s or stub.params.substep_s)
    with pytest.raises(ModelError, match="contact_substep_s"):
        EGripperParams.from_yaml(CONFIG, overrides={"integration": {"contact_substep_s": 2e-3}})
