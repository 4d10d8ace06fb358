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


# ------------------------------------------------ the camera participant (sim/participants/camera.py)

MS = 1_000_000


def _bench_tick(k: int):
    from soft_gripper_ros.sim.participants.base import TickInfo

    return TickInfo(k, k * 10 * MS, 0 if k == 0 else 10 * MS)


@pytest.fixture(scope="module")
def egripper_camera_run():
    """Valve bank + E-Gripper plant + its camera (noise-free), 100 kPa on every chamber."""
    from soft_gripper_ros.sim.config import load_bench_config, read_yaml
    from soft_gripper_ros.sim.lockstep.graph import Graph
    from soft_gripper_ros.sim.participants.camera import build_egripper_camera
    from soft_gripper_ros.sim.participants.grippers import build_participant

    cfg = load_bench_config("bench.yaml")
    cam = read_yaml("egripper_camera.yaml")["camera"]
    cam["device"] = {**cam["device"], "pixel_noise_sigma_px": 0.0}
    camera = build_egripper_camera({**cfg, "camera": cam})
    graph = Graph(
        [build_participant("valve_bank", cfg), build_participant("plant", cfg), camera],
        10 * MS,
        names=["valve_bank", "egripper_plant", "bench_camera"],
    )
    for ch in ("p1", "p2", "p3"):
        graph.inject(f"/valves/{ch}/set_pressure", 100e3)
        graph.inject(f"/valves/{ch}/directional", True)
    got: dict[str, list] = {}
    for k in range(45):
        for pubs in graph.step().values():
            for p in pubs:
                got.setdefault(p.topic, []).append((k, p.value))
    return camera, got


def test_egripper_camera_images_the_plants_15_markers(egripper_camera_run) -> None:
    """001 Sect. 4.1: the segment angles of finger 0 from its 15 marks, frames at the markers'
    own instants (25 Hz), published latency_s (20 ms) after them."""
    camera, got = egripper_camera_run
    (markers_in,) = camera.inputs()
    assert (markers_in.topic, markers_in.timing.value) == ("/egripper/markers", "next_tick")
    joints = {v.stamp_ns: v for _, v in got["/egripper/joint_states"]}
    frames = got["/camera/markers"]
    bending = [v for _, v in got["/camera/bending"]]
    assert len(frames) == len(bending) == 11  # stamps 0, 40, ..., 400 ms
    for (k, pts), bend in zip(frames, bending, strict=True):
        assert pts.stamp_ns % (40 * MS) == 0
        assert k * 10 * MS == pts.stamp_ns + 20 * MS  # first tick at stamp + latency
        assert len(pts.xyz_m) == 45
        angles = bend.as_dict()
        truth = joints[pts.stamp_ns].position  # f0_s1, f0_s2, f0_s3 first
        assert angles["visible.f0"] == 1.0
        # segments 2 and 3 are measured joint by joint: exact; segment 1's joint 15 is unseen
        # (extrapolated from joints 11-14: exact while the 5 joints bend equally)
        assert angles["angle_rad.f0_s2"] == pytest.approx(truth[1], abs=1e-9)
        assert angles["angle_rad.f0_s3"] == pytest.approx(truth[2], abs=1e-9)
        assert angles["angle_rad.f0_s1"] == pytest.approx(truth[0], abs=0.02)
    assert bending[-1].as_dict()["angle_rad.f0_s1"] > 0.3  # the finger did bend
    image = got["/camera/image"][-1][1]
    assert (image.width, image.height, image.encoding) == (160, 120, "mono8")
    drawn = np.frombuffer(image.data, np.uint8).reshape(120, 160) != 24  # not background
    assert drawn.sum() > 150  # three fingers' polylines and markers
    assert drawn[:, :80].any() and drawn[:, 80:].any()  # finger 0 on one side, 1 and 2 on the other


def test_egripper_camera_refuses_a_rate_above_the_markers() -> None:
    from soft_gripper_ros.sim.config import load_bench_config, read_yaml
    from soft_gripper_ros.sim.participants.camera import build_egripper_camera

    cfg = load_bench_config("bench.yaml")
    cam = read_yaml("egripper_camera.yaml")["camera"]
    cam["device"] = {**cam["device"], "frame_rate_hz": 30.0}
    with pytest.raises(ValueError, match=r"frame_rate_hz=30 must be <= 25 Hz"):
        build_egripper_camera({**cfg, "camera": cam})


def _dea_camera(fault_input: bool = False, **extra):
    from soft_gripper_ros.sim.config import load_bench_config
    from soft_gripper_ros.sim.participants.camera import BenchCamera

    cfg = {**load_bench_config("dea_bench.yaml")["camera"], **extra}
    return BenchCamera(cfg, 0.01, 100, fault_input)


def _dea_frames(camera, faults=None, ticks: int = 500):
    """Camera outputs over ``ticks`` of a slowly bending finger; ``faults``: value per tick."""
    from soft_gripper_ros.sim.participants.ports import Points, TickInputs

    out: dict[str, list] = {}
    for k in range(ticks):
        th = 0.3 * math.sin(0.01 * k)
        pts = []
        for a in (0.0, 2.0944, 4.1888):
            r = np.array([0.0115 * math.cos(a), 0.0115 * math.sin(a), 0.0])
            pts += [r, r + [-0.005 * th * math.cos(a), -0.005 * th * math.sin(a), -0.035]]
            pts += [r + [-0.03 * th * math.cos(a), -0.03 * th * math.sin(a), -0.06]]
        values = [("/_bench/markers", Points.of(k * 10 * MS, "palm", pts))]
        if faults is not None:
            values.append(("/_bench/faults", faults(k)))
        for p in camera.step(_bench_tick(k), TickInputs(values)):
            out.setdefault(p.topic, []).append(p.value)
    return out


def _drop(p: float, seed: int = 11, target: str = "bench_camera", start_s: float = 1.0):
    from soft_gripper_ros.sim.participants.faults import Fault, FaultSet

    drop = Fault("camera_frame_drop", target, start_s, None, (("probability", p),), seed)
    return FaultSet((drop,))


def test_camera_frame_drop_fault_drops_frames_by_the_faults_seed() -> None:
    from soft_gripper_ros.sim.participants.faults import NO_FAULTS, Fault, FaultSet

    plain = _dea_frames(_dea_camera())
    assert [s.topic for s in _dea_camera().inputs()] == ["/_bench/markers"]
    assert [s.topic for s in _dea_camera(True).inputs()] == ["/_bench/markers", "/_bench/faults"]
    # an injector with no active fault (and other devices' faults): the same frames
    other = FaultSet((Fault("hv_overcurrent", "hv", 0.0, None, (("conductance_us", 10.0),), 5),))
    quiet = _dea_frames(_dea_camera(True), faults=lambda k: NO_FAULTS if k % 2 else other)
    for topic in ("/camera/markers", "/camera/bending", "/camera/image"):
        assert quiet[topic] == plain[topic]
    # p = 0.5 from 1 s on: about half the later frames lost; the kept ones are the frames the
    # camera would have published (the pixel noise does not depend on the drops)
    half = _drop(0.5)
    cam = _dea_camera(True)
    dropped = _dea_frames(cam, faults=lambda k: half if k >= 100 else NO_FAULTS)
    by_stamp = {m.stamp_ns: m for m in plain["/camera/markers"]}
    kept = dropped["/camera/markers"]
    assert all(by_stamp[m.stamp_ns] == m for m in kept)
    early = [m for m in plain["/camera/markers"] if m.stamp_ns < 1_000_000_000]
    assert [m for m in kept if m.stamp_ns < 1_000_000_000] == early
    late = len(plain["/camera/markers"]) - len(early)  # 120 frames under the fault
    lost = late - (len(kept) - len(early))
    assert cam.dropped == lost
    assert abs(lost - 0.5 * late) < 4 * math.sqrt(late * 0.25)  # binomial, 4 sigma
    # the decisions are the fault's generator's: default_rng(seed), one draw per frame taken
    draws = np.random.default_rng(11).random(late) < 0.5
    assert lost == int(draws.sum())
    assert len(dropped["/camera/image"]) == len(kept) == len(dropped["/camera/bending"])
    # the diagnostics name the fault at once and count the drops
    reported = [dict(d.status[0].values) for d in dropped["/diagnostics"]]
    assert reported[0]["drop_probability"] == "0" and reported[-1]["drop_probability"] == "0.5"
    assert 0 < int(reported[-1]["frames_dropped"]) <= lost
    # another seed, other frames; p = 1: nothing while it lasts
    other_seed = _dea_frames(_dea_camera(True), faults=lambda k: _drop(0.5, seed=12))
    assert other_seed["/camera/markers"] != kept
    # (a device reads a fault by its own start: one from 0 s)
    gone = _dea_frames(_dea_camera(True), faults=lambda k: _drop(1.0, start_s=0.0), ticks=50)
    assert "/camera/markers" not in gone


def test_camera_drop_faults_reads_only_its_kind() -> None:
    from soft_gripper_ros.sim.participants.camera import camera_drop_faults
    from soft_gripper_ros.sim.participants.faults import Fault, FaultSet

    assert camera_drop_faults(None) == ()
    valve = Fault("valve_stuck", "p1", 0.0, None, (("state", "open"),), 3)
    both = FaultSet((*_drop(0.2).faults, valve))
    assert [f.kind for f in camera_drop_faults(both)] == ["camera_frame_drop"]


def test_camera_section_unknown_key_is_named() -> None:
    from soft_gripper_ros.fields import ConfigError

    with pytest.raises(
        ConfigError, match=r"camera.frame_rate=30 is an unknown key; allowed: chains"
    ):
        _dea_camera(frame_rate=30)
    with pytest.raises(ConfigError, match=r"camera.markers_timing='later' must be one of"):
        _dea_camera(markers_timing="later")
