"""Tests of the marker camera and the segment-angle extraction (devices.camera)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.devices.camera import (
    MarkerCamera,
    MarkerCameraConfig,
    joint_angles_from_markers,
    look_at_rotation,
    segment_angles_from_markers,
)
from soft_gripper_ros.devices.noise import make_generator
from soft_gripper_ros.devices.sensors import DeviceConfigError
from soft_gripper_ros.devices.status import OK, WARN

TICK_S = 0.002


def dh_chain(joint_angles: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Frame origins O_0..O_n of a planar chain by the product of 001 Eq. (15) matrices."""
    transform = np.eye(4)
    points = [transform[:2, 3].copy()]
    for theta, length in zip(joint_angles, lengths, strict=True):
        c, s = math.cos(theta), math.sin(theta)
        link = np.array([[c, -s, 0, length * c], [s, c, 0, length * s], [0, 0, 1, 0], [0, 0, 0, 1]])
        transform = transform @ link
        points.append(transform[:2, 3].copy())
    return np.array(points)


def finger_frame(azimuth_rad: float, tilt_rad: float = math.radians(35.0)):
    """Root direction and hinge axis of a finger at an azimuth (palm frame), bending inwards."""
    radial = np.array([math.cos(azimuth_rad), math.sin(azimuth_rad), 0.0])
    root = math.sin(tilt_rad) * radial + math.cos(tilt_rad) * np.array([0.0, 0.0, 1.0])
    hinge = np.array([math.sin(azimuth_rad), -math.cos(azimuth_rad), 0.0])
    return root, hinge


def embed(planar: np.ndarray, base: np.ndarray, root: np.ndarray, hinge: np.ndarray):
    """Planar (x along root, y = hinge x root) points -> 3-D."""
    e2 = np.cross(hinge, root)
    return base + planar[:, :1] * root + planar[:, 1:2] * e2


# Joint angles of a bent finger: segment 3 (root) 5 x 4 deg, segment 2 5 x 9 deg, segment 1
# 5 x 15 deg, with a little scatter; link lengths taper from root to tip (001 Sect. 2.2.1).
RNG = np.random.default_rng(0)
JOINTS = np.radians(np.repeat([4.0, 9.0, 15.0], 5) + RNG.uniform(-1.0, 1.0, 15))
LENGTHS = np.linspace(0.012, 0.008, 15)
TRUE_SEGMENTS = np.array([JOINTS[10:].sum(), JOINTS[5:10].sum(), JOINTS[:5].sum()])


# ----------------------------------------------------------------------------- angles


def test_straight_finger_has_zero_angles() -> None:
    points = dh_chain(np.zeros(15), LENGTHS)
    np.testing.assert_allclose(segment_angles_from_markers(points), 0.0, atol=1e-15)


def test_segment_angles_from_exact_planar_markers() -> None:
    points = dh_chain(JOINTS, LENGTHS)
    np.testing.assert_allclose(joint_angles_from_markers(points), JOINTS, atol=1e-12)
    np.testing.assert_allclose(segment_angles_from_markers(points), TRUE_SEGMENTS, atol=1e-12)


def test_large_bending_beyond_180_degrees_total() -> None:
    joints = np.radians(np.full(15, 20.0))  # 300 deg in total: no wrap-around
    angles = segment_angles_from_markers(dh_chain(joints, LENGTHS))
    np.testing.assert_allclose(angles, np.radians(100.0), atol=1e-12)


def test_rotation_and_translation_invariance_with_root_direction() -> None:
    points = dh_chain(JOINTS, LENGTHS)
    phi = 0.7
    rotation = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    moved = points @ rotation.T + np.array([0.3, -0.2])
    angles = segment_angles_from_markers(moved, root_direction=[math.cos(phi), math.sin(phi)])
    np.testing.assert_allclose(angles, TRUE_SEGMENTS, atol=1e-12)


def test_mirror_image_flips_the_sign() -> None:
    points = dh_chain(JOINTS, LENGTHS) * np.array([1.0, -1.0])
    np.testing.assert_allclose(segment_angles_from_markers(points), -TRUE_SEGMENTS, atol=1e-12)


@pytest.mark.parametrize("finger", [0, 1, 2])
def test_segment_angles_from_exact_3d_markers(finger: int) -> None:
    azimuth = math.radians(120.0 * finger)
    root, hinge = finger_frame(azimuth)
    base = 0.04 * np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    points = embed(dh_chain(JOINTS, LENGTHS), base, root, hinge)
    angles = segment_angles_from_markers(points, root_direction=root, hinge_axis=hinge)
    np.testing.assert_allclose(angles, TRUE_SEGMENTS, atol=1e-12)
    # positive bending curls the finger towards the palm axis
    tip_radius = np.hypot(points[-1, 0], points[-1, 1])
    straight = embed(dh_chain(np.zeros(15), LENGTHS), base, root, hinge)
    assert tip_radius < np.hypot(straight[-1, 0], straight[-1, 1])


def test_missing_marker_gives_nan_only_for_affected_segments() -> None:
    points = dh_chain(JOINTS, LENGTHS)
    points[13] = np.nan  # inside segment 1 (tip)
    angles = segment_angles_from_markers(points)
    assert math.isnan(angles[0])
    np.testing.assert_allclose(angles[1:], TRUE_SEGMENTS[1:], atol=1e-12)


def test_angle_argument_errors() -> None:
    points = dh_chain(JOINTS, LENGTHS)
    with pytest.raises(ValueError, match=r"\(16, 2\|3\) \(markers \+ fingertip\)"):
        segment_angles_from_markers(points[:14])
    with pytest.raises(ValueError, match="root_direction"):
        segment_angles_from_markers(np.column_stack((points, np.zeros(16))))
    with pytest.raises(ValueError, match="hinge_axis must be None"):
        segment_angles_from_markers(points, hinge_axis=[0, 0, 1])
    with pytest.raises(ValueError, match="joints_per_segment"):
        segment_angles_from_markers(points, joints_per_segment=0)
    short = segment_angles_from_markers(dh_chain(JOINTS[:6], LENGTHS[:6]), joints_per_segment=2)
    assert short[2] == pytest.approx(JOINTS[:2].sum())


def test_joint_markers_only_extrapolate_the_tip_segment() -> None:
    """15 joint markers (no fingertip): exact for equal joints, which the model assumes."""
    equal = np.radians(np.repeat([12.0, 7.0, 3.0][::-1], 5))  # root 3 deg ... tip 12 deg
    angles = segment_angles_from_markers(dh_chain(equal, LENGTHS)[:15])
    np.testing.assert_allclose(angles, np.radians([60.0, 35.0, 15.0]), atol=1e-12)
    scattered = segment_angles_from_markers(dh_chain(JOINTS, LENGTHS)[:15])
    np.testing.assert_allclose(scattered[1:], TRUE_SEGMENTS[1:], atol=1e-12)
    assert scattered[0] == pytest.approx(JOINTS[10:14].sum() * 5 / 4)


# ----------------------------------------------------------------------------- camera geometry


def ideal_camera(**overrides: object) -> MarkerCamera:
    fields = {
        "pixel_noise_sigma_px": 0.0,
        "position_m": [0.08, -0.5, 0.10],
        "look_at_m": [0.08, 0.0, 0.10],
    }
    fields.update(overrides)
    return MarkerCamera(MarkerCameraConfig.from_dict(fields), make_generator(0, "camera"))


def test_look_at_rotation_is_proper_and_aims() -> None:
    rotation = look_at_rotation([0.1, -0.5, 0.2], [0.1, 0.0, 0.2], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-15)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation[:, 2], [0.0, 1.0, 0.0], atol=1e-15)  # forward
    np.testing.assert_allclose(rotation[:, 1], [0.0, 0.0, 1.0], atol=1e-15)  # image down
    with pytest.raises(DeviceConfigError, match="down_hint"):
        look_at_rotation([0, 0, 0], [0, 0, 1], [0, 0, 2])
    with pytest.raises(DeviceConfigError, match="look_at_m"):
        look_at_rotation([0, 0, 0], [0, 0, 0], [0, 0, 1])


def test_pinhole_projection_closed_form() -> None:
    camera = ideal_camera()  # 0.5 m from the plane y = 0, f = 1800 px, centre (960, 540)
    pixels, visible = camera.project([[0.08, 0.0, 0.10], [0.13, 0.0, 0.15]])
    np.testing.assert_allclose(pixels[0], [960.0, 540.0], atol=1e-9)
    # x_cam = -x_palm (camera at -y looking +y, image down = +z): u = 960 - 1800 * 0.05 / 0.5
    np.testing.assert_allclose(pixels[1], [780.0, 720.0], atol=1e-9)
    assert visible.all()
    np.testing.assert_allclose(camera.camera_matrix[0], [1800.0, 0.0, 960.0])


def test_back_projection_round_trip_on_the_plane() -> None:
    camera = ideal_camera()
    points = np.column_stack(
        (RNG.uniform(-0.1, 0.25, 50), np.zeros(50), RNG.uniform(-0.03, 0.22, 50))
    )
    pixels, visible = camera.project(points)
    assert visible.all()
    np.testing.assert_allclose(camera.back_project(pixels), points, atol=1e-12)


def test_markers_outside_the_image_or_behind_are_dropped() -> None:
    camera = ideal_camera()
    markers = np.array([[0.08, 0.0, 0.10], [2.0, 0.0, 0.1], [0.08, -1.0, 0.10]])
    camera.step(0.0, markers)
    frame = camera.read()
    np.testing.assert_array_equal(frame.visible, [True, False, False])
    assert np.isnan(frame.pixels_px[1:]).all() and np.isnan(frame.points_m[1:]).all()
    np.testing.assert_allclose(frame.points_m[0], markers[0], atol=1e-12)
    status = camera.status()
    assert status.level == WARN and status.message.startswith("2 of 3 markers")
    camera.step(1.0, markers[:1])
    assert camera.status().level == OK


def test_frame_grid_at_30hz_with_2ms_ticks() -> None:
    camera = ideal_camera()
    markers = np.array([[0.08, 0.0, 0.10]])
    camera.step(0.0, markers)
    count = 1
    for _ in range(500):
        camera.step(TICK_S, markers)
        count += camera.read().new
    assert count == 31
    assert camera.read().stamp_s == pytest.approx(1.0)


def test_pixel_noise_statistics_and_reproducibility() -> None:
    sigma = 0.3
    config = MarkerCameraConfig(pixel_noise_sigma_px=sigma)
    n = 4000
    markers = np.column_stack(
        (RNG.uniform(-0.1, 0.25, n), np.zeros(n), RNG.uniform(-0.03, 0.22, n))
    )
    frames = []
    for stream in ("camera/finger0", "camera/finger0", "camera/other"):
        camera = MarkerCamera(config, make_generator(21, stream))
        camera.step(0.0, markers)
        frames.append(camera.read())
    np.testing.assert_array_equal(frames[0].pixels_px, frames[1].pixels_px)
    assert not np.allclose(frames[0].pixels_px, frames[2].pixels_px)
    true_pixels, _ = MarkerCamera(config, make_generator(0, "x")).project(markers)
    error = frames[0].pixels_px - true_pixels
    # 2n = 8000 draws: SE of the mean 0.0034 px, of the std 0.0024 px; 5 SE tolerances.
    assert abs(error.mean()) < 5 * sigma / math.sqrt(2 * n)
    assert abs(error.std() - sigma) < 5 * sigma / math.sqrt(4 * n)
    # back-projected points stay on the finger plane
    np.testing.assert_allclose(frames[0].points_m[:, 1], 0.0, atol=1e-12)


def test_camera_to_segment_angles_pipeline() -> None:
    """Markers of finger 0 (plane y = 0) -> camera -> segment angles (Fig. 9 method)."""
    root, hinge = finger_frame(0.0)
    base = np.array([0.04, 0.0, 0.0])
    chain = embed(dh_chain(JOINTS, LENGTHS), base, root, hinge)
    exact = ideal_camera()
    exact.step(0.0, chain)
    assert exact.read().visible.all()
    angles = segment_angles_from_markers(
        exact.read().points_m, root_direction=root, hinge_axis=hinge
    )
    np.testing.assert_allclose(angles, TRUE_SEGMENTS, atol=1e-9)
    # With pixel noise: linearised propagation. A point error of sigma_p per in-plane axis
    # (sigma_px * depth / f, frontal view) turns link k's direction by 2 sigma_p^2 / L_k^2 in
    # variance; segment 3 = phi_5 - root (exact), segment 2 = phi_10 - phi_5, segment 1 =
    # phi_15 - phi_10 (links without shared points). RMS over 300 frames: SE ~4 %, allow 15 %.
    config = MarkerCameraConfig(position_m=(0.08, -0.5, 0.10), look_at_m=(0.08, 0.0, 0.10))
    sigma_p = config.pixel_noise_sigma_px * 0.5 / config.focal_length_px
    var_link = 2.0 * sigma_p**2 / LENGTHS**2
    predicted = np.sqrt([var_link[14] + var_link[9], var_link[9] + var_link[4], var_link[4]])
    noisy = MarkerCamera(config, make_generator(5, "camera/finger0"))
    errors = []
    for k in range(300):
        noisy.step(0.0 if k == 0 else 1.0 / 30.0, chain)
        measured = segment_angles_from_markers(
            noisy.read().points_m, root_direction=root, hinge_axis=hinge
        )
        errors.append(measured - TRUE_SEGMENTS)
    assert noisy.status().values["frames"] == "300"
    rms = np.sqrt(np.mean(np.square(errors), axis=0))
    np.testing.assert_allclose(rms, predicted, rtol=0.15)
    assert np.all(rms < math.radians(1.5))


def test_default_camera_sees_the_kinematics_finger_straight_and_curled() -> None:
    kinematics = pytest.importorskip("soft_gripper_ros.models.kinematics")
    kin = kinematics.GripperKinematics((0.055, 0.06, 0.065), 0.055)
    camera = MarkerCamera(MarkerCameraConfig(pixel_noise_sigma_px=0.0), make_generator(0, "c"))
    hinge = np.cross(kin.axis[0], kin.inner[0])
    for k, theta in enumerate(([0.0, 0.0, 0.0], [1.2, 0.9, 0.5], [1.6, 1.2, 0.8])):
        chain = kin.finger_joint_positions(theta, 0)  # (16, 3): 15 joint markers + fingertip
        camera.step(0.0 if k == 0 else 0.05, chain)
        assert camera.read().new
        frame = camera.read()
        assert frame.visible.all()
        angles = segment_angles_from_markers(
            frame.points_m, root_direction=kin.axis[0], hinge_axis=hinge
        )
        np.testing.assert_allclose(angles, theta, atol=1e-9)


def test_empty_marker_set_and_shape_errors() -> None:
    camera = ideal_camera()
    camera.step(0.0, np.zeros((0, 3)))
    assert camera.read().points_m.shape == (0, 3) and camera.read().new
    with pytest.raises(ValueError, match="markers_m shape"):
        camera.step(0.1, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="pixels_px shape"):
        camera.back_project(np.zeros(3))


@pytest.mark.parametrize(
    ("data", "pattern"),
    [
        ({"width_px": 0}, r"width_px=0"),
        ({"width_px": 1920.5}, r"width_px=1920\.5 must be an integer"),
        ({"focal_length_px": -1.0}, r"focal_length_px=-1\.0"),
        ({"principal_point_px": [1.0]}, r"principal_point_px="),
        ({"plane_normal": [0, 0, 0]}, r"plane_normal="),
        ({"look_at_m": [0.06, -0.6, 0.12]}, r"look_at_m=.* must differ"),
        ({"fps": 30}, r"fps=30 is an unknown key; allowed: "),
    ],
)
def test_invalid_camera_config(data: dict[str, object], pattern: str) -> None:
    with pytest.raises(DeviceConfigError, match=pattern):
        MarkerCameraConfig.from_dict(data)
