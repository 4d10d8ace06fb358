"""Tests of the E-Gripper D-H kinematics (001_48d883bd2c40a80c.txt Eq. 14-16)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.kinematics import (
    JOINT_SEGMENT_INDEX,
    N_JOINTS,
    SEGMENT_TO_JOINT,
    GripperKinematics,
    MechanicsError,
    dh_transform,
    finger_joint_positions,
    gripper_joint_positions,
    joint_angles_rad,
    joint_lengths_m,
    planar_chain_positions,
    point_jacobian_planar,
)

SEGMENTS_M = (0.05, 0.06, 0.07)  # tip, middle, root
PALM_M = 0.055
TILT = math.radians(35.0)


def test_joint_lengths_root_first() -> None:
    lengths = joint_lengths_m(SEGMENTS_M)
    assert lengths.shape == (15,)
    np.testing.assert_allclose(lengths[:5], 0.07 / 5)
    np.testing.assert_allclose(lengths[5:10], 0.06 / 5)
    np.testing.assert_allclose(lengths[10:], 0.05 / 5)
    assert lengths.sum() == pytest.approx(sum(SEGMENTS_M))


@pytest.mark.parametrize("bad", [(0.05, 0.06), (0.05, -0.01, 0.07), (0.05, float("nan"), 0.07)])
def test_joint_lengths_reject(bad: tuple[float, ...]) -> None:
    with pytest.raises(MechanicsError, match="segment_length_m"):
        joint_lengths_m(bad)


def test_mechanics_error_is_model_error() -> None:
    assert issubclass(MechanicsError, ModelError)
    assert issubclass(MechanicsError, ValueError)


def test_joint_angles_sum_to_segment_angle() -> None:
    theta = np.array([0.3, -0.2, 0.9])
    joints = joint_angles_rad(theta)
    # Eq. (14): segment angle = sum of its 5 joint angles
    for seg in range(3):
        assert joints[JOINT_SEGMENT_INDEX == seg].sum() == pytest.approx(theta[seg])
    np.testing.assert_allclose(SEGMENT_TO_JOINT @ theta, joints)
    # root joints belong to segment 3 (column 2)
    assert joints[0] == pytest.approx(0.9 / 5)
    assert joints[-1] == pytest.approx(0.3 / 5)


def test_straight_chain_is_a_line() -> None:
    lengths = joint_lengths_m(SEGMENTS_M)
    pts = planar_chain_positions(np.zeros(N_JOINTS), lengths)
    assert pts.shape == (16, 2)
    np.testing.assert_allclose(pts[:, 1], 0.0)
    np.testing.assert_allclose(pts[:, 0], np.concatenate(([0.0], np.cumsum(lengths))))


def test_one_joint_bent_hand_computed() -> None:
    lengths = np.full(4, 0.01)
    angles = np.array([0.0, math.pi / 2, 0.0, 0.0])  # joint 2 bent 90 deg
    pts = planar_chain_positions(angles, lengths)
    expected = np.array([[0, 0], [0.01, 0], [0.01, 0.01], [0.01, 0.02], [0.01, 0.03]])
    np.testing.assert_allclose(pts, expected, atol=1e-15)


def test_closed_form_matches_product_of_eq15_transforms() -> None:
    rng = np.random.default_rng(1)
    angles = rng.uniform(-0.8, 1.5, N_JOINTS)
    lengths = joint_lengths_m(SEGMENTS_M)
    pts = planar_chain_positions(angles, lengths)
    transform = np.eye(4)
    for i in range(N_JOINTS):
        transform = transform @ dh_transform(angles[i], lengths[i])  # Eq. (16) = prod Eq. (15)
        np.testing.assert_allclose(transform[:2, 3], pts[i + 1], atol=1e-14)
    total = angles.sum()
    np.testing.assert_allclose(transform[:2, :2], [[math.cos(total), -math.sin(total)],
                                                   [math.sin(total), math.cos(total)]],
                               atol=1e-14)  # fmt: skip


def test_unbent_finger_tilted_35_deg_outward() -> None:
    pts = finger_joint_positions(np.zeros(3), SEGMENTS_M, PALM_M, finger_index=0)
    assert pts.shape == (16, 3)
    np.testing.assert_allclose(pts[0], [PALM_M, 0.0, 0.0])
    direction = pts[-1] - pts[0]
    direction /= np.linalg.norm(direction)
    np.testing.assert_allclose(direction, [math.sin(TILT), 0.0, math.cos(TILT)], atol=1e-14)
    assert np.linalg.norm(pts[-1] - pts[0]) == pytest.approx(sum(SEGMENTS_M))


def test_bending_curls_towards_the_axis() -> None:
    kin = GripperKinematics(SEGMENTS_M, PALM_M, TILT)
    straight = kin.finger_joint_positions(np.zeros(3))
    bent = kin.finger_joint_positions(np.full(3, 0.6))
    assert np.hypot(*bent[-1, :2]) < np.hypot(*straight[-1, :2])
    # total bend = tilt: the last link is parallel to +z
    tip = kin.finger_joint_positions(np.array([0.0, 0.0, TILT]))
    last = tip[-1] - tip[-2]
    np.testing.assert_allclose(last / np.linalg.norm(last), [0, 0, 1], atol=1e-12)
    # the inner normal of the palm-frame fingers points towards the axis
    assert kin.inner[0, 0] < 0.0 and kin.inner[0, 2] > 0.0


def test_120_deg_symmetry() -> None:
    theta = np.array([0.4, 0.7, 0.2])
    pts = gripper_joint_positions(np.tile(theta, (3, 1)), SEGMENTS_M, PALM_M)
    assert pts.shape == (3, 16, 3)
    for k in range(3):
        angle = 2.0 * math.pi * k / 3.0
        rot = np.array(
            [[math.cos(angle), -math.sin(angle), 0], [math.sin(angle), math.cos(angle), 0],
             [0, 0, 1]]
        )  # fmt: skip
        np.testing.assert_allclose(pts[k], pts[0] @ rot.T, atol=1e-14)
    # each finger stays in its plane through the palm axis
    for k in range(3):
        normal = np.cross([0, 0, 1], pts[k, 0])
        np.testing.assert_allclose(pts[k] @ normal, 0.0, atol=1e-14)


def test_single_finger_equals_vectorised() -> None:
    rng = np.random.default_rng(2)
    theta = rng.uniform(-0.3, 1.2, (3, 3))
    kin = GripperKinematics(SEGMENTS_M, PALM_M, TILT)
    all_pts = kin.joint_positions(theta)
    for k in range(3):
        np.testing.assert_allclose(kin.finger_joint_positions(theta[k], k), all_pts[k])


def test_axis_point_planar_consistent() -> None:
    kin = GripperKinematics(SEGMENTS_M, PALM_M, TILT)
    xy = kin.axis_point_planar(0.12)
    palm = kin.to_palm(np.tile(xy, (3, 1)))
    np.testing.assert_allclose(palm, np.tile([0, 0, 0.12], (3, 1)), atol=1e-15)
    ez = kin.palm_axis_planar
    np.testing.assert_allclose(
        kin.to_palm(np.tile(xy + 0.01 * ez, (3, 1))), np.tile([0, 0, 0.13], (3, 1)), atol=1e-15
    )


def test_point_jacobian_matches_finite_difference() -> None:
    rng = np.random.default_rng(3)
    theta = rng.uniform(0.0, 1.0, (3, 3))
    kin = GripperKinematics(SEGMENTS_M, PALM_M, TILT)
    link = np.array([0, 4, 7, 14])
    frac = np.array([0.5, 0.0, 0.3, 1.0])
    skin = 0.004

    def points(th: np.ndarray) -> np.ndarray:
        chain = kin.planar_positions(th)
        cum = np.cumsum(joint_angles_rad(th), axis=-1)[:, link]
        along = frac * kin.joint_length_m[link]
        dx = along * np.cos(cum) - skin * np.sin(cum)
        dy = along * np.sin(cum) + skin * np.cos(cum)
        return chain[:, link] + np.stack((dx, dy), axis=-1)

    jac = kin.segment_jacobian_planar(theta, points(theta), link)
    assert jac.shape == (3, 4, 2, 3)
    eps = 1e-6
    for s in range(3):
        d = np.zeros((3, 3))
        d[:, s] = eps
        numeric = (points(theta + d) - points(theta - d)) / (2 * eps)
        np.testing.assert_allclose(jac[..., s], numeric, atol=1e-8)


def test_point_on_root_link_ignores_distal_joints() -> None:
    chain = planar_chain_positions(np.zeros(N_JOINTS), joint_lengths_m(SEGMENTS_M))
    jac = point_jacobian_planar(chain, chain[[1]], np.array([0]))
    assert np.count_nonzero(jac[0, :, 1:]) == 0
    np.testing.assert_allclose(jac[0, :, 0], [0.0, 0.07 / 5])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"palm_radius_m": 0.0}, "palm_radius_m"), ({"finger_tilt_rad": 2.0}, "finger_tilt_rad")],
)
def test_kinematics_rejects_bad_arguments(kwargs: dict[str, float], field: str) -> None:
    args = {"segment_length_m": SEGMENTS_M, "palm_radius_m": PALM_M, "finger_tilt_rad": TILT}
    args.update(kwargs)
    with pytest.raises(MechanicsError, match=field):
        GripperKinematics(**args)  # type: ignore[arg-type]


def test_bad_finger_index() -> None:
    kin = GripperKinematics(SEGMENTS_M, PALM_M, TILT)
    with pytest.raises(MechanicsError, match="finger_index=3"):
        kin.finger_joint_positions(np.zeros(3), 3)
