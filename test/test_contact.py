"""Tests of the grasp mechanics: sphere contact, friction, object and loading rig (contact.py)."""

from __future__ import annotations

import math
import timeit
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml

from soft_gripper_ros.models.constants import GRAVITY_M_S2, ModelError
from soft_gripper_ros.models.contact import (
    IDX_BRISTLE,
    IDX_SEPARATED,
    IDX_SLIP,
    IDX_SLIP_VELOCITY,
    GraspMechanics,
    MechanicsError,
    MechanicsParams,
    MechanicsResult,
    RigPhase,
    predict_first_contact_pressure,
)
from soft_gripper_ros.models.kinematics import joint_angles_rad

SEGMENTS_M = (0.055, 0.06, 0.065)
ROOT = Path(__file__).resolve().parents[1]
ZERO = np.zeros((3, 3))
# a pose whose tip and middle segments press into the seated sphere (rigid-finger tests)
GRIP_THETA = np.tile([0.9, 0.5, 0.16], (3, 1))


def make(**overrides: float) -> GraspMechanics:
    return GraspMechanics(MechanicsParams(**overrides), SEGMENTS_M)


def rk4(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float) -> np.ndarray:
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# ---------------------------------------------------------------------------- parameters


def test_defaults_and_derived_values() -> None:
    p = MechanicsParams()
    outer, inner = 0.09, 0.088
    assert p.sphere_mass_kg == pytest.approx(2700.0 * 4.0 / 3.0 * math.pi * (outer**3 - inner**3))
    assert 0.5 < p.sphere_mass_kg < 0.56  # hollow 2 mm shell, not the 8 kg solid sphere
    assert p.seat_height_m == pytest.approx(0.09 + p.palm_pad_offset_m)
    assert MechanicsParams.from_dict(p.to_dict()) == p


def test_yaml_snippet_matches_defaults_and_covers_every_key() -> None:
    with open(ROOT / "config" / "egripper_mechanics.yaml", encoding="utf-8") as stream:
        section = yaml.safe_load(stream)["mechanics"]
    assert set(section) == set(MechanicsParams().to_dict())
    # no "1e-3" strings; the one switch is a bool
    assert all(isinstance(v, float) for k, v in section.items() if k != "object_mounted")
    assert section["object_mounted"] is True
    assert MechanicsParams.from_dict(section) == MechanicsParams()


@pytest.mark.parametrize(
    ("key", "value", "text"),
    [
        ("mu_static", -0.1, "mechanics.mu_static=-0.1 must be in (0, 3]"),
        ("mu_kinetic", 0.0, "mechanics.mu_kinetic=0.0 must be in (0, 3]"),
        ("palm_radius_m", 0.5, "mechanics.palm_radius_m=0.5 must be in [0.02, 0.15]"),
        ("stick_displacement_m", 0.0, "mechanics.stick_displacement_m=0.0 must be in (0, 0.01]"),
        ("release_slip_m", float("nan"), "mechanics.release_slip_m=nan"),
        ("mu_kinetic", 0.9, "mechanics.mu_kinetic=0.9 must be in (0, mu_static=0.8]"),
        ("sphere_shell_thickness_m", 0.1, "sphere_shell_thickness_m=0.1 must be in (0, sphere"),
        ("contact_stiffness_n_m", "stiff", "mechanics.contact_stiffness_n_m='stiff' must be a"),
        ("mu_static", True, "mechanics.mu_static=True must be a number"),
    ],
)
def test_from_dict_rejects_with_field_value_and_range(key: str, value: object, text: str) -> None:
    with pytest.raises(MechanicsError) as info:
        MechanicsParams.from_dict({key: value})
    assert text in str(info.value)
    assert isinstance(info.value, ModelError)


def test_from_dict_rejects_unknown_key() -> None:
    with pytest.raises(MechanicsError, match="unknown key.*'mu'"):
        MechanicsParams.from_dict({"mu": 0.5})
    with pytest.raises(MechanicsError, match="must be a mapping"):
        MechanicsParams.from_dict([("mu_static", 0.5)])  # type: ignore[arg-type]


def test_constructor_checks() -> None:
    with pytest.raises(MechanicsError, match="params="):
        GraspMechanics({"mu_static": 0.5}, SEGMENTS_M)  # type: ignore[arg-type]
    with pytest.raises(MechanicsError, match="segment_length_m"):
        GraspMechanics(MechanicsParams(), (0.05, 0.05))


# ---------------------------------------------------------------------------- contact forces


def test_no_contact_gives_zero_forces_and_rest_at_seat() -> None:
    mech = make()
    assert np.all(mech.contact_gap_m(np.zeros(3)) > 0.0)  # open fingers clear the seated sphere
    r = mech.evaluate(ZERO, ZERO, mech.initial_state(), 0.0)
    assert np.all(r.segment_torque_nm == 0.0)
    assert np.all(r.normal_force_n == 0.0)
    assert not r.in_contact.any()
    assert r.grip_capacity_n == 0.0
    assert r.rig_phase is RigPhase.SUPPORTED
    np.testing.assert_array_equal(r.state_derivative, 0.0)
    np.testing.assert_allclose(r.object_position_m, [0.0, 0.0, mech.seat_height_m])
    assert r.marker_position_m.shape == (3, 15, 3)
    assert r.fingertip_position_m.shape == (3, 3)
    assert r.state_derivative.shape == (mech.n_states,)


def test_symmetric_fingers_give_symmetric_forces() -> None:
    mech = make()
    r = mech.evaluate(GRIP_THETA, ZERO, mech.initial_state(), 0.0)
    assert r.in_contact[0, 0] and r.normal_force_n[0, 0] > 1.0
    np.testing.assert_allclose(r.normal_force_n, np.tile(r.normal_force_n[0], (3, 1)))
    np.testing.assert_allclose(r.segment_torque_nm, np.tile(r.segment_torque_nm[0], (3, 1)))
    assert np.all(r.segment_torque_nm[:, 0] < 0.0)  # the object resists closing
    # the fingertips are 120 deg apart around the palm axis
    tips = r.fingertip_position_m
    angle = math.atan2(tips[1, 1], tips[1, 0]) - math.atan2(tips[0, 1], tips[0, 0])
    assert angle == pytest.approx(2.0 * math.pi / 3.0)


def _reference_forces(
    mech: GraspMechanics, theta: np.ndarray, slip: float, bristle: np.ndarray
) -> tuple[np.ndarray, float]:
    """Independent (real arithmetic, Jacobian matrix) J^T F and axial sphere force, static case.

    Valid with omega = 0, slip velocity = 0 (no damping, bristles not moving).
    """
    p = mech.params
    kin = mech.kinematics
    link = mech.contact_link_index
    chain = kin.planar_positions(theta)  # (3, 16, 2)
    cum = np.cumsum(joint_angles_rad(theta), axis=-1)[:, link]
    along = mech.contact_along_m
    skin = p.skin_thickness_m
    q = chain[:, link] + np.stack(
        (along * np.cos(cum) - skin * np.sin(cum), along * np.sin(cum) + skin * np.cos(cum)),
        axis=-1,
    )
    centre = kin.axis_point_planar(mech.seat_height_m + slip)
    offset = q - centre
    dist = np.linalg.norm(offset, axis=-1)
    n = offset / dist[..., None]
    t = np.stack((-n[..., 1], n[..., 0]), axis=-1)
    normal = p.contact_stiffness_n_m * np.maximum(p.sphere_radius_m - dist, 0.0)
    mu = np.clip(bristle / p.stick_displacement_m, -p.mu_static, p.mu_static)
    force = normal[..., None] * (n + mu[..., None] * t)  # on the finger
    jac = kin.segment_jacobian_planar(theta, q, link)  # (3, P, 2, 3)
    torque = np.einsum("fpks,fpk->fs", jac, force)
    axial = -float(np.sum(force @ kin.palm_axis_planar))
    return torque, axial


@pytest.mark.parametrize("with_friction", [False, True])
def test_torque_matches_independent_jacobian_transpose(with_friction: bool) -> None:
    mech = make()
    x = mech.initial_state()
    rng = np.random.default_rng(4)
    if with_friction:
        x[IDX_BRISTLE:] = rng.uniform(-7.5e-4, 7.5e-4, mech.n_states - IDX_BRISTLE)
    theta = GRIP_THETA + rng.uniform(-0.05, 0.05, (3, 3))
    slip = 0.003
    x[IDX_SLIP] = slip
    r = mech.evaluate(theta, ZERO, x, 5.0)  # FREE phase: the sphere feels the fingers
    assert r.rig_phase is RigPhase.FREE
    bristle = x[IDX_BRISTLE:].reshape(3, -1)
    torque, axial = _reference_forces(mech, theta, slip, bristle)
    np.testing.assert_allclose(r.segment_torque_nm, torque, rtol=1e-9, atol=1e-12)
    weight = mech.sphere_mass_kg * GRAVITY_M_S2
    accel = r.state_derivative[IDX_SLIP_VELOCITY]
    assert accel * mech.sphere_mass_kg == pytest.approx(weight + 5.0 + axial, rel=1e-9)


def test_torque_is_virtual_work_of_the_penalty_potential() -> None:
    """Without damping and friction the contact is conservative: tau = -dU/dtheta, F = -dU/dz."""
    mech = make(contact_damping_s_m=0.0)
    k = mech.params.contact_stiffness_n_m
    x = mech.initial_state()
    x[IDX_SLIP] = 0.002

    def energy(theta: np.ndarray, slip: float) -> float:
        # potential from the gaps: U = sum k d^2 / 2 over contact points, finger by finger
        q = mech._positions(mech.joint_angles(theta))[2]
        gap = np.abs(q - mech._centre_planar(slip)) - mech.params.sphere_radius_m
        return float(0.5 * k * np.sum(np.minimum(gap, 0.0) ** 2))

    theta = GRIP_THETA + np.array([[0.02, -0.01, 0.0], [0.0, 0.0, 0.01], [-0.02, 0.01, 0.0]])
    # unequal joints: every joint angle perturbed on its own
    joints = mech.joint_angles(theta) + np.random.default_rng(5).uniform(-0.01, 0.01, (3, 15))
    r = mech.evaluate(joints, np.zeros((3, 15)), x, 5.0)
    eps = 1e-6
    for f in range(3):
        for j in range(15):
            d = np.zeros((3, 15))
            d[f, j] = eps
            numeric = -(energy(joints + d, 0.002) - energy(joints - d, 0.002)) / (2 * eps)
            assert r.joint_torque_nm[f, j] == pytest.approx(numeric, rel=1e-5, abs=1e-9)
    # segment torque = virtual work along equal joint increments (mean of its joint torques)
    r = mech.evaluate(theta, ZERO, x, 5.0)
    for f in range(3):
        for s in range(3):
            d = np.zeros((3, 3))
            d[f, s] = eps
            numeric = -(energy(theta + d, 0.002) - energy(theta - d, 0.002)) / (2 * eps)
            assert r.segment_torque_nm[f, s] == pytest.approx(numeric, rel=1e-5, abs=1e-9)
    axial = -(energy(theta, 0.002 + eps) - energy(theta, 0.002 - eps)) / (2 * eps)
    weight = mech.sphere_mass_kg * GRAVITY_M_S2
    accel = r.state_derivative[IDX_SLIP_VELOCITY]
    assert accel * mech.sphere_mass_kg - weight - 5.0 == pytest.approx(axial, rel=1e-5)


def test_grip_capacity_is_wedge_plus_linear_friction() -> None:
    """capacity = sum N (mu_s |t_z| + n_z): affine in mu_s at fixed normal forces."""
    x = make().initial_state()
    caps = [
        make(mu_static=mu, mu_kinetic=0.3).evaluate(GRIP_THETA, ZERO, x, 0.0).grip_capacity_n
        for mu in (0.4, 0.8, 1.6)
    ]
    assert caps[0] > 0.0
    assert caps[2] - caps[1] == pytest.approx(2.0 * (caps[1] - caps[0]))
    friction_per_mu = (caps[1] - caps[0]) / 0.4
    normal_total = make().evaluate(GRIP_THETA, ZERO, x, 0.0).normal_force_n.sum()
    assert 0.0 < friction_per_mu <= normal_total  # |t_z| <= 1


def test_penetration_damping_is_capped_and_force_unilateral() -> None:
    mech = make()
    x = mech.initial_state()
    slow = mech.evaluate(GRIP_THETA, ZERO, x, 0.0).normal_force_n
    opening = mech.evaluate(GRIP_THETA, -np.full((3, 3), 50.0), x, 0.0).normal_force_n
    assert np.all(opening >= 0.0)  # a fast opening finger never pulls the sphere
    assert opening.sum() < slow.sum()
    closing = mech.evaluate(GRIP_THETA, np.full((3, 3), 0.5), x, 0.0).normal_force_n
    assert closing.sum() > slow.sum()


def test_palm_pushes_a_sphere_that_enters_it() -> None:
    mech = make()
    x = mech.initial_state()
    x[IDX_SLIP] = -1e-3
    r = mech.evaluate(ZERO, ZERO, x, 5.0)
    assert r.rig_phase is RigPhase.FREE
    expected = (mech.sphere_mass_kg * GRAVITY_M_S2 + 5.0 + 1e5 * 1e-3) / mech.sphere_mass_kg
    assert r.state_derivative[IDX_SLIP_VELOCITY] == pytest.approx(expected)


# ---------------------------------------------------------------------------- friction law


def test_bristle_sticks_without_creep_and_slides_at_kinetic_limit() -> None:
    mech = make()
    p = mech.params
    touching = np.ones((3, mech.n_points), dtype=bool)
    z = np.zeros((3, mech.n_points))
    # elastic range: dz/dt = v exactly (pure spring, no creep at v = 0)
    small = np.full_like(z, 0.3 * p.mu_kinetic * p.stick_displacement_m)
    np.testing.assert_allclose(mech._bristle_rate(small, np.full_like(z, 0.01), touching), 0.01)
    np.testing.assert_array_equal(mech._bristle_rate(small, np.zeros_like(z), touching), 0.0)
    # steady sliding: z -> mu(v) * stick (kinetic at v >> Stribeck velocity)
    v = np.full_like(z, 0.2)
    for _ in range(4000):
        z = rk4(lambda b: mech._bristle_rate(b, v, touching), z, 2.5e-5)
    np.testing.assert_allclose(z, p.mu_kinetic * p.stick_displacement_m, rtol=1e-6)
    # reversal unloads elastically
    np.testing.assert_allclose(mech._bristle_rate(z, -v, touching), -v)
    # out of contact the bristle relaxes to 0
    rate = mech._bristle_rate(z, v, np.zeros_like(touching))
    np.testing.assert_allclose(rate, -z / p.bristle_relax_time_s)


# ---------------------------------------------------------------------------- hold / slip


class _CompliantFingers:
    """Test plant: segments as torsional springs towards a closed target pose + contact."""

    stiffness_nm_rad = 1.0
    inertia_kg_m2 = 1.0e-4
    damping_nm_s_rad = 0.02
    target_rad = np.tile([1.3, 1.0, 0.6], (3, 1))

    def __init__(self, mech: GraspMechanics) -> None:
        self.mech = mech
        self.x = np.concatenate((np.zeros(18), mech.initial_state()))

    def deriv(self, y: np.ndarray, pull: float) -> np.ndarray:
        theta = y[:9].reshape(3, 3)
        omega = y[9:18].reshape(3, 3)
        r = self.mech.evaluate(theta, omega, y[18:], pull)
        accel = (
            self.stiffness_nm_rad * (self.target_rad - theta)
            - self.damping_nm_s_rad * omega
            + r.segment_torque_nm
        ) / self.inertia_kg_m2
        return np.concatenate((omega.ravel(), accel.ravel(), r.state_derivative))

    def run(self, pull: float, duration_s: float, dt_s: float = 2.5e-4) -> list[float]:
        slips = []
        for _ in range(round(duration_s / dt_s)):
            self.x = rk4(lambda y: self.deriv(y, pull), self.x, dt_s)
            slips.append(float(self.x[18 + IDX_SLIP]))
        return slips

    def result(self, pull: float) -> MechanicsResult:
        y = self.x
        return self.mech.evaluate(y[:9].reshape(3, 3), y[9:18].reshape(3, 3), y[18:], pull)


@pytest.fixture(scope="module")
def settled_grip() -> _CompliantFingers:
    rig = _CompliantFingers(make())
    rig.run(0.0, 0.3)  # close on the sphere held at the seat by the rig
    return rig


def test_settled_grip_is_symmetric_and_strong(settled_grip: _CompliantFingers) -> None:
    r = settled_grip.result(0.0)
    assert r.rig_phase is RigPhase.SUPPORTED
    assert r.in_contact[:, 0].all()
    np.testing.assert_allclose(r.normal_force_n, np.tile(r.normal_force_n[0], (3, 1)), rtol=1e-9)
    weight = settled_grip.mech.sphere_mass_kg * GRAVITY_M_S2
    assert r.grip_capacity_n > weight + 15.0


def test_pull_below_capacity_is_held(settled_grip: _CompliantFingers) -> None:
    rig = _CompliantFingers(settled_grip.mech)
    rig.x = settled_grip.x.copy()
    weight = rig.mech.sphere_mass_kg * GRAVITY_M_S2
    pull = 0.5 * (rig.result(0.0).grip_capacity_n - weight)
    slips = rig.run(pull, 0.4)
    r = rig.result(pull)
    assert r.rig_phase is RigPhase.FREE
    assert max(abs(s) for s in slips) < 1.5e-3  # a sub-mm elastic settle, no creep
    assert abs(rig.x[18 + IDX_SLIP_VELOCITY]) < 1e-4
    assert abs(slips[-1] - slips[-400]) < 1e-6  # no drift over the last 0.1 s
    assert r.pull_force_n == pytest.approx(pull)


def test_pull_above_capacity_slips_and_separates(settled_grip: _CompliantFingers) -> None:
    rig = _CompliantFingers(settled_grip.mech)
    rig.x = settled_grip.x.copy()
    pull = 3.0 * rig.result(0.0).grip_capacity_n
    slips = rig.run(pull, 0.3)
    r = rig.result(pull)
    assert max(slips) > rig.mech.params.release_slip_m
    assert r.rig_phase is RigPhase.SEPARATED
    assert rig.x[18 + IDX_SEPARATED] > 0.99
    assert r.pull_force_n == 0.0  # the line is slack, the sphere rests on the rig


# ---------------------------------------------------------------------------- rig cycle


def test_rig_release_fall_catch_and_reseat_cycle() -> None:
    mech = make()
    p = mech.params
    x = mech.initial_state()
    dt = 2.5e-4

    def run(pull: float, duration_s: float) -> list[tuple[float, float, RigPhase]]:
        nonlocal x
        trace = []
        for _ in range(round(duration_s / dt)):
            x = rk4(lambda y: mech.evaluate(ZERO, ZERO, y, pull).state_derivative, x, dt)
            trace.append((float(x[IDX_SLIP]), float(x[IDX_SLIP_VELOCITY]), mech.rig_phase(x, pull)))
        return trace

    # below the release force the rig holds the sphere at the seat
    trace = run(0.5 * p.rig_release_force_n, 0.05)
    assert all(phase is RigPhase.SUPPORTED and s == 0.0 for s, _, phase in trace)
    # above it the open gripper cannot hold: the throttled rod lowers it until it is separated
    trace = run(5.0, 0.8)
    phases = [phase for _, _, phase in trace]
    assert phases[0] is RigPhase.FREE and phases[-1] is RigPhase.SEPARATED
    caught_at = trace[-1][0]
    assert p.release_slip_m < caught_at < p.release_slip_m + 0.01
    assert abs(trace[-1][1]) < 1e-6
    # pull released: the rig lifts it back at the reseat speed
    trace = run(0.0, 0.2)
    assert trace[0][2] is RigPhase.RESEATING
    mid = [v for s, v, _ in trace if 0.3 * caught_at < s < 0.7 * caught_at]
    assert mid and np.allclose(mid, -p.reseat_speed_m_s, rtol=1e-3)
    trace = run(0.0, 0.5)
    assert trace[-1][2] is RigPhase.SUPPORTED
    assert abs(x[IDX_SLIP]) < 1e-4 and x[IDX_SEPARATED] < 1e-3


# ---------------------------------------------------------------------------- predictions


def test_first_contact_prediction_matches_gap_bisection() -> None:
    mech = make()

    def equilibrium(pressure_pa: float) -> np.ndarray:  # a linear free-bending stand-in
        return np.full(3, pressure_pa * 1.0e-5)

    pressure = predict_first_contact_pressure(mech, equilibrium)
    assert 0.0 < pressure < 150e3
    assert np.min(mech.contact_gap_m(equilibrium(pressure))) == pytest.approx(0.0, abs=1e-6)
    assert np.min(mech.contact_gap_m(equilibrium(pressure - 500.0))) > 0.0
    envelope = predict_first_contact_pressure(mech, equilibrium, segments="all")
    assert envelope > pressure
    assert math.isnan(predict_first_contact_pressure(mech, lambda _: np.zeros(3)))  # never
    touching = make(palm_radius_m=0.045)
    assert predict_first_contact_pressure(touching, equilibrium) == 0.0
    with pytest.raises(MechanicsError, match="segments='some'"):
        predict_first_contact_pressure(mech, equilibrium, segments="some")


def test_first_contact_gap_grows_with_palm_radius() -> None:
    gaps = [make(palm_radius_m=r).contact_gap_m(np.zeros(3)).min() for r in (0.05, 0.055, 0.06)]
    assert gaps[0] < gaps[1] < gaps[2]


def test_evaluate_timing_report() -> None:
    """Benchmark print (no assertion on time): the plant calls evaluate 4x per RK4 substep."""
    mech = make()
    x = mech.initial_state()
    n = 300
    seconds = timeit.timeit(lambda: mech.evaluate(GRIP_THETA, ZERO, x, 0.0), number=n) / n
    print(f"GraspMechanics.evaluate: {seconds * 1e6:.1f} us per call")
    assert np.isfinite(seconds)


# ---------------------------------------------------------------------------- fast path, mount


def test_fast_path_equals_evaluate() -> None:
    """torques_and_rates (the plant's hot path) gives evaluate()'s numbers, in and out of contact."""
    mech = make()
    rng = np.random.default_rng(3)
    x = mech.initial_state()
    x[IDX_BRISTLE:] = rng.normal(0.0, 2e-4, x.size - IDX_BRISTLE)
    for theta in (ZERO, GRIP_THETA):
        joints = mech.joint_angles(theta) + rng.uniform(-0.01, 0.01, (3, 15))
        omega = rng.normal(0.0, 0.3, (3, 15))
        full = mech.evaluate(joints, omega, x, 5.0)
        torque, rate = mech.torques_and_rates(joints.reshape(-1), omega.reshape(-1), x, 5.0)
        np.testing.assert_array_equal(torque, full.joint_torque_nm.reshape(-1))
        np.testing.assert_array_equal(rate, full.state_derivative)


def test_unmounted_object_gives_no_contact() -> None:
    """object_mounted: false is the free-finger bench of 001 Fig. 11 (response-time test)."""
    mounted = make()
    assert mounted.evaluate(GRIP_THETA, ZERO, mounted.initial_state(), 0.0).in_contact.any()
    free = GraspMechanics(MechanicsParams(object_mounted=False), SEGMENTS_M)
    r = free.evaluate(GRIP_THETA, ZERO, free.initial_state(), 0.0)
    assert not r.in_contact.any()
    assert np.all(r.segment_torque_nm == 0.0) and r.grip_capacity_n == 0.0
    free.set_object_mounted(True)
    assert free.evaluate(GRIP_THETA, ZERO, free.initial_state(), 0.0).in_contact.any()
    with pytest.raises(MechanicsError, match="mounted=1 must be a bool"):
        free.set_object_mounted(1)  # type: ignore[arg-type]
    with pytest.raises(MechanicsError, match="object_mounted='no' must be a bool"):
        MechanicsParams.from_dict({"object_mounted": "no"})


def test_throttled_rod_lowers_a_free_sphere_and_the_sensor_reads_minus_its_weight() -> None:
    """FREE with nothing holding the sphere: rod speed (W + pull) / b, sensor ~ -W (compression);
    with the damping at 0 the rod is an ideal force source and the sensor reads the pull."""
    for damping in (300.0, 0.0):
        mech = make(rig_damping_n_s_m=damping)
        weight = mech.sphere_mass_kg * GRAVITY_M_S2
        x = mech.initial_state()
        pull = 5.0
        steps = 200 if damping > 0.0 else 80  # 50 ms >> m / b = 1.8 ms; 20 ms of free fall
        for _ in range(steps):
            x = rk4(
                lambda y, m=mech, f=pull: m.evaluate(ZERO, ZERO, y, f).state_derivative, x, 2.5e-4
            )
        r = mech.evaluate(ZERO, ZERO, x, pull)
        assert r.rig_phase is RigPhase.FREE
        if damping > 0.0:
            assert x[IDX_SLIP_VELOCITY] == pytest.approx((weight + pull) / damping, rel=1e-6)
            assert r.pull_force_n == pytest.approx(-weight, rel=1e-6)
        else:
            assert x[IDX_SLIP_VELOCITY] == pytest.approx(
                0.02 * (weight + pull) / mech.sphere_mass_kg, rel=1e-6
            )
            assert r.pull_force_n == pull
