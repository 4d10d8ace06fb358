"""Emulated marker camera and the bending-angle extraction of 001 Sect. 4.1 (Fig. 9).

001_48d883bd2c40a80c.txt Sect. 4.1: "15 points were marked along the axis of the joint on the
finger surface ... A high-definition television (HDTV) camera was used to capture photographs of
the finger ... The coordinates of the marked points were extracted and analyzed to obtain the
bending angle of the three finger segments." The paper gives no optics; the camera here is an
ideal pinhole (no distortion) at HDTV resolution, placed to see the plane of finger 0.

Frames (REP 103): the camera frame is the optical frame (x right, y down, z forward along the
optical axis); ``R`` = rotation palm <- camera (columns = camera axes in the palm frame),
``C`` = camera centre in the palm frame. Pixel coordinates are continuous, origin at the top-left
corner of the image, the image covering ``[0, width_px) x [0, height_px)``.

* projection: ``X_c = R^T (X - C)``, ``u = f x_c / z_c + c_u``, ``v = f y_c / z_c + c_v``;
* back-projection onto the known finger plane ``n . (X - P0) = 0``: ray
  ``X = C + s R [(u - c_u)/f, (v - c_v)/f, 1]``, ``s = n . (P0 - C) / n . d``.

Frames are taken on the fixed grid ``t_m = m / frame_rate_hz`` with the rule of
:mod:`soft_gripper_ros.devices.sensors` (one frame per step that reaches a grid instant; one
(n, 2) pixel-noise draw per grid instant crossed, whatever the markers' visibility).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.devices.sensors import (
    DeviceConfigError,
    SampleClock,
    check_vector3,
)
from soft_gripper_ros.devices.status import OK, WARN, DeviceStatus
from soft_gripper_ros.fields import Field, Section, join_path, spec

__all__ = [
    "CameraFrame",
    "MarkerCamera",
    "MarkerCameraConfig",
    "joint_angles_from_markers",
    "look_at_rotation",
    "segment_angles_from_markers",
]

_MIN_DEPTH_M: float = 1e-6
"""Points closer than this in front of the camera (or behind it) are not imaged."""


def look_at_rotation(
    position_m: ArrayLike, look_at_m: ArrayLike, down_hint: ArrayLike
) -> NDArray[np.float64]:
    """Rotation palm <- camera optical frame for a camera looking at a point.

    :param position_m: camera centre, palm frame [m], (3,).
    :param look_at_m: a point on the optical axis, palm frame [m], (3,).
    :param down_hint: palm-frame direction that should point down in the image (+v); only its
        part orthogonal to the optical axis is used.
    :returns: ``R`` (3, 3), columns = camera x (right), y (down), z (forward) in the palm frame.
    :raises DeviceConfigError: if the camera is at the look-at point or ``down_hint`` is
        parallel to the optical axis.
    """
    position = check_vector3("position_m", position_m)
    target = check_vector3("look_at_m", look_at_m)
    down = check_vector3("down_hint", down_hint, unit=True)
    forward = target - position
    distance = float(np.linalg.norm(forward))
    if distance < 1e-9:
        raise DeviceConfigError(
            f"look_at_m={target.tolist()} must differ from position_m={position.tolist()}"
        )
    z_axis = forward / distance
    y_axis = down - float(np.dot(down, z_axis)) * z_axis
    norm = float(np.linalg.norm(y_axis))
    if norm < 1e-6:
        raise DeviceConfigError(
            f"down_hint={down.tolist()} must not be parallel to the optical axis {z_axis.tolist()}"
        )
    y_axis /= norm
    x_axis = np.cross(y_axis, z_axis)
    return np.column_stack((x_axis, y_axis, z_axis))


@dataclass(frozen=True)
class MarkerCameraConfig(Section):
    """Pinhole marker camera looking at a finger plane.

    Defaults: 1920 x 1080 (HDTV, 001 Sect. 4.1), 30 frame/s, focal length 1800 px, camera 0.6 m
    from the plane of finger 0 (the palm x-z plane: finger 0 at azimuth 0 lies in the plane
    through the palm axis and its base) looking along +y at (0.06, 0, 0.12) m, image "down" =
    +z (gravity on the bench); field of view at the plane 0.64 m x 0.36 m (x in [-0.26, 0.38],
    z in [-0.06, 0.30] m: the 0.18 m finger from its base at r = 0.055 m, straight or curled
    round the 180 mm sphere), 0.33 mm/px; marker centroid noise 0.3 px (typical sub-pixel blob
    centroiding).

    :param width_px: image width [px], integer in [1, 100000].
    :param height_px: image height [px], integer in [1, 100000].
    :param focal_length_px: focal length [px], (0, 1e6].
    :param principal_point_px: (c_u, c_v) [px] or None = image centre.
    :param frame_rate_hz: frame rate [Hz], (0, 1e4].
    :param position_m: camera centre, palm frame [m], (3,).
    :param look_at_m: point on the optical axis, palm frame [m], (3,).
    :param down_hint: palm-frame direction shown as image down, (3,).
    :param plane_point_m: a point of the finger plane, palm frame [m], (3,).
    :param plane_normal: finger-plane normal, palm frame, (3,), normalised.
    :param pixel_noise_sigma_px: std of the Gaussian marker-centroid noise [px], [0, 100].
    """

    ERROR = DeviceConfigError

    width_px: int = spec(1920, "px", "image width", low=1, high=100000)
    height_px: int = spec(1080, "px", "image height", low=1, high=100000)
    focal_length_px: float = spec(1800.0, "px", "focal length", low=0.0, high=1e6, low_open=True)
    principal_point_px: Sequence[float] | None = spec(
        None,
        "px",
        "principal point (c_u, c_v), none = image centre",
        type=list,
        item=float,
        length=2,
        optional=True,
    )
    frame_rate_hz: float = spec(30.0, "Hz", "frame rate", low=0.0, high=1e4, low_open=True)
    position_m: Sequence[float] = spec(
        (0.06, -0.6, 0.12), "m", "camera centre, palm frame", length=3, as_array=True
    )
    look_at_m: Sequence[float] = spec(
        (0.06, 0.0, 0.12), "m", "point on the optical axis, palm frame", length=3, as_array=True
    )
    down_hint: Sequence[float] = spec(
        (0.0, 0.0, 1.0),
        "",
        "palm-frame direction shown as image down",
        length=3,
        unit_vector=True,
        as_array=True,
    )
    plane_point_m: Sequence[float] = spec(
        (0.0, 0.0, 0.0), "m", "a point of the finger plane, palm frame", length=3, as_array=True
    )
    plane_normal: Sequence[float] = spec(
        (0.0, 1.0, 0.0),
        "",
        "finger-plane normal, palm frame (normalised)",
        length=3,
        unit_vector=True,
        as_array=True,
    )
    pixel_noise_sigma_px: float = spec(
        0.3, "px", "std of the Gaussian marker-centroid noise", low=0.0, high=100.0
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        file, path = self._location()
        if self.principal_point_px is None:
            centre = (self.width_px / 2.0, self.height_px / 2.0)
            object.__setattr__(self, "principal_point_px", centre)
        else:
            c_u, c_v = self.principal_point_px
            checked = tuple(
                Field(key, type=float, low=0.0, high=float(size), unit="px").check(
                    value, file=file, path=join_path(path, key), error=DeviceConfigError
                )
                for key, value, size in (
                    ("principal_point_px[0]", c_u, self.width_px),
                    ("principal_point_px[1]", c_v, self.height_px),
                )
            )
            object.__setattr__(self, "principal_point_px", checked)
        try:
            look_at_rotation(self.position_m, self.look_at_m, self.down_hint)  # the pose
        except DeviceConfigError as exc:
            raise DeviceConfigError(f"{file}: {join_path(path, str(exc))}") from None


@dataclass(frozen=True)
class CameraFrame:
    """One processed camera frame.

    :param stamp_s: device time of the frame [s] (nan before the first frame).
    :param pixels_px: measured marker centroids (u, v) [px], (n, 2); nan where not visible.
    :param points_m: markers back-projected onto the finger plane, palm frame [m], (n, 3); nan
        where not visible.
    :param visible: marker imaged inside the frame, (n,).
    :param new: the frame was taken during the last step.
    """

    stamp_s: float
    pixels_px: NDArray[np.float64]
    points_m: NDArray[np.float64]
    visible: NDArray[np.bool_]
    new: bool


def _empty_frame() -> CameraFrame:
    return CameraFrame(
        stamp_s=math.nan,
        pixels_px=np.zeros((0, 2)),
        points_m=np.zeros((0, 3)),
        visible=np.zeros(0, dtype=bool),
        new=False,
    )


class MarkerCamera:
    """Pinhole camera imaging the finger markers and measuring them on the finger plane."""

    def __init__(self, config: MarkerCameraConfig, rng: np.random.Generator) -> None:
        """:param config: validated configuration. :param rng: this device's own generator."""
        if not isinstance(config, MarkerCameraConfig):
            raise DeviceConfigError(f"config={config!r} must be a MarkerCameraConfig")
        if not isinstance(rng, np.random.Generator):
            raise DeviceConfigError(f"rng={rng!r} must be a numpy.random.Generator")
        self.config = config
        self._rng = rng
        self._rotation = look_at_rotation(config.position_m, config.look_at_m, config.down_hint)
        self._rotation.setflags(write=False)
        self._clock = SampleClock(config.frame_rate_hz)
        self._frame = _empty_frame()
        self._frames = 0
        self._hidden = 0

    # -- geometry -----------------------------------------------------------------------------

    @property
    def rotation_palm_from_camera(self) -> NDArray[np.float64]:
        """``R`` (3, 3): columns = optical-frame axes in the palm frame (read-only)."""
        return self._rotation

    @property
    def camera_matrix(self) -> NDArray[np.float64]:
        """Intrinsic matrix ``K`` (3, 3) (for ``sensor_msgs/CameraInfo.k``)."""
        f = self.config.focal_length_px
        c_u, c_v = self.config.principal_point_px  # type: ignore[misc]
        return np.array([[f, 0.0, c_u], [0.0, f, c_v], [0.0, 0.0, 1.0]])

    def project(self, points_m: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Noise-free pinhole projection.

        :param points_m: points in the palm frame [m], (n, 3).
        :returns: pixels (n, 2) [px] (nan behind the camera) and ``in_image`` (n,), True when the
            point is in front of the camera and inside ``[0, W) x [0, H)``.
        :raises ValueError: if the shape is not (n, 3).
        """
        points = _as_points3(points_m)
        camera = (points - self.config.position_m) @ self._rotation  # rows: R^T (X - C)
        depth = camera[:, 2]
        in_front = depth > _MIN_DEPTH_M
        safe_depth = np.where(in_front, depth, np.nan)
        f = self.config.focal_length_px
        c_u, c_v = self.config.principal_point_px  # type: ignore[misc]
        pixels = np.column_stack(
            (f * camera[:, 0] / safe_depth + c_u, f * camera[:, 1] / safe_depth + c_v)
        )
        return pixels, in_front & self._inside(pixels)

    def back_project(self, pixels_px: ArrayLike) -> NDArray[np.float64]:
        """Intersect the pixel rays with the finger plane.

        :param pixels_px: pixel coordinates (n, 2) [px].
        :returns: points on the finger plane, palm frame [m], (n, 3); nan for a nan pixel, a
            ray parallel to the plane or a plane behind the camera.
        :raises ValueError: if the shape is not (n, 2).
        """
        pixels = np.asarray(pixels_px, dtype=np.float64)
        if pixels.ndim != 2 or pixels.shape[1] != 2:
            raise ValueError(f"pixels_px shape={pixels.shape} must be (n, 2)")
        f = self.config.focal_length_px
        c_u, c_v = self.config.principal_point_px  # type: ignore[misc]
        rays_camera = np.column_stack(
            ((pixels[:, 0] - c_u) / f, (pixels[:, 1] - c_v) / f, np.ones(len(pixels)))
        )
        rays = rays_camera @ self._rotation.T  # rows: R d_c
        normal = self.config.plane_normal
        centre = self.config.position_m
        denominator = rays @ normal
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = float(np.dot(normal, self.config.plane_point_m - centre)) / denominator
        bad = ~np.isfinite(scale) | (np.abs(denominator) < 1e-12) | (scale <= 0.0)
        points = centre + scale[:, None] * rays
        points[bad] = np.nan
        return points

    def _inside(self, pixels: NDArray[np.float64]) -> NDArray[np.bool_]:
        with np.errstate(invalid="ignore"):
            return (
                (pixels[:, 0] >= 0.0)
                & (pixels[:, 0] < self.config.width_px)
                & (pixels[:, 1] >= 0.0)
                & (pixels[:, 1] < self.config.height_px)
            )

    # -- device API ---------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        """Device time [s]."""
        return self._clock.time_s

    def step(self, dt_s: float, markers_m: ArrayLike) -> None:
        """Advance the camera; take a frame if a grid instant was reached.

        :param dt_s: time step [s], >= 0.
        :param markers_m: true marker positions, palm frame [m], (n, 3) (n may be 0).
        :raises ValueError: on a negative ``dt_s`` or a wrong marker shape.
        """
        markers = _as_points3(markers_m)
        crossed = self._clock.advance(dt_s)
        if crossed == 0:
            if self._frame.new:
                frame = self._frame
                self._frame = CameraFrame(
                    frame.stamp_s, frame.pixels_px, frame.points_m, frame.visible, False
                )
            return
        noise = self._rng.standard_normal((crossed, len(markers), 2))[-1]
        pixels, in_front = self.project(markers)
        pixels = pixels + self.config.pixel_noise_sigma_px * noise
        visible = in_front & self._inside(pixels)
        pixels[~visible] = np.nan
        points = self.back_project(pixels)
        visible &= np.all(np.isfinite(points), axis=1)
        pixels[~visible] = np.nan
        points[~visible] = np.nan
        for array in (pixels, points, visible):
            array.setflags(write=False)
        self._frame = CameraFrame(self._clock.time_s, pixels, points, visible, True)
        self._frames += 1
        self._hidden = int(np.count_nonzero(~visible))

    def read(self) -> CameraFrame:
        """:returns: the latest frame (``new`` tells whether the last step took it)."""
        return self._frame

    def status(self) -> DeviceStatus:
        """:returns: WARN while markers are outside the image, else OK."""
        count = len(self._frame.visible)
        values = {
            "frame_rate_hz": f"{self.config.frame_rate_hz:g}",
            "frames": str(self._frames),
            "markers": str(count),
            "markers_hidden": str(self._hidden),
        }
        if self._frames == 0:
            return DeviceStatus(level=OK, message="no frame yet", values=values)
        if self._hidden:
            message = f"{self._hidden} of {count} markers outside the image"
            return DeviceStatus(level=WARN, message=message, values=values)
        return DeviceStatus(level=OK, message="ok", values=values)

    def reset(self) -> None:
        """Back to t = 0 with no frame (the generator is not rewound)."""
        self._clock.reset()
        self._frame = _empty_frame()
        self._frames = 0
        self._hidden = 0


def _as_points3(points_m: ArrayLike) -> NDArray[np.float64]:
    points = np.asarray(points_m, dtype=np.float64)
    if points.ndim == 1 and points.size == 0:
        points = points.reshape(0, 3)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"markers_m shape={points.shape} must be (n, 3)")
    return points


# --------------------------------------------------------------------------- bending angles


def _planar_coordinates(
    points: NDArray[np.float64],
    root_direction: ArrayLike | None,
    hinge_axis: ArrayLike | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Express chain points in the finger plane: returns (points (N, 2), root direction (2,))."""
    if points.shape[1] == 2:
        if hinge_axis is not None:
            raise ValueError("hinge_axis must be None for 2-D points (angles are CCW-positive)")
        if root_direction is None:
            return points, np.array([1.0, 0.0])
        root = np.asarray(root_direction, dtype=np.float64).reshape(-1)
        norm = float(np.linalg.norm(root)) if root.shape == (2,) else 0.0
        if not math.isfinite(norm) or norm < 1e-12:
            raise ValueError(f"root_direction={root_direction!r} must be a non-zero 2-vector")
        return points, root / norm
    if root_direction is None or hinge_axis is None:
        raise ValueError(
            "3-D points need root_direction (finger axis at the root, D-H X axis of Eq. 16) "
            "and hinge_axis (joint rotation axis; theta > 0 is a right-hand rotation about it)"
        )
    normal = check_vector3("hinge_axis", hinge_axis, unit=True)
    root = check_vector3("root_direction", root_direction)
    root_in_plane = root - float(np.dot(root, normal)) * normal
    norm = float(np.linalg.norm(root_in_plane))
    if norm < 1e-9:
        raise ValueError(f"root_direction={root.tolist()} must not be parallel to hinge_axis")
    e1 = root_in_plane / norm
    e2 = np.cross(normal, e1)
    return np.column_stack((points @ e1, points @ e2)), np.array([1.0, 0.0])


def joint_angles_from_markers(
    points: ArrayLike,
    *,
    root_direction: ArrayLike | None = None,
    hinge_axis: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Joint angles of a planar chain from its frame origins (inverse of 001 Eq. (15)-(16)).

    The chain is given root to tip: ``points[0]`` is the origin of the D-H frame 0 (the finger
    root, first joint), ``points[i]`` the origin of frame i, i.e. the distal end of link i
    (001 Eq. 16). Link i's direction is at ``theta_1 + ... + theta_i`` from the root direction
    (Eq. 16: ``s_{1,i}``, ``c_{1,i}``), so ``theta_1`` is the angle from ``root_direction`` to
    link 1 and ``theta_i`` the signed angle from link i-1 to link i (``atan2(cross, dot)``,
    valid for each joint in (-180, 180) deg, which covers the joints' -45..180 deg range
    except the end stop itself).

    :param points: (N, 2) in the finger plane or (N, 3) in any frame, N >= 2.
    :param root_direction: finger axis at the root (D-H X axis); 2-D default (1, 0); required
        in 3-D.
    :param hinge_axis: 3-D only, the joint axis; theta > 0 is a right-hand rotation about it
        (2-D: counter-clockwise positive, as Eq. 15).
    :returns: joint angles [rad], (N - 1,), root joint first; nan where a point is nan or a
        link has zero length.
    :raises ValueError: on a wrong shape or a missing/degenerate reference direction.
    """
    chain = np.asarray(points, dtype=np.float64)
    if chain.ndim != 2 or chain.shape[1] not in (2, 3) or chain.shape[0] < 2:
        raise ValueError(f"points shape={chain.shape} must be (N, 2) or (N, 3) with N >= 2")
    planar, root = _planar_coordinates(chain, root_direction, hinge_axis)
    links = np.diff(planar, axis=0)
    lengths = np.linalg.norm(links, axis=1)
    previous = np.vstack((root[None, :], links[:-1]))
    cross = previous[:, 0] * links[:, 1] - previous[:, 1] * links[:, 0]
    dot = np.sum(previous * links, axis=1)
    angles = np.arctan2(cross, dot)
    degenerate = ~(lengths > 1e-12)
    degenerate[1:] |= degenerate[:-1]  # the next joint's reference link is undefined too
    angles[degenerate] = np.nan
    return angles


def segment_angles_from_markers(
    points: ArrayLike,
    *,
    root_direction: ArrayLike | None = None,
    hinge_axis: ArrayLike | None = None,
    joints_per_segment: int = 5,
) -> NDArray[np.float64]:
    """The 3 segment bending angles from the finger markers (001 Sect. 4.1, Fig. 9).

    Segment angle = sum of its joints' angles (001 Eq. (14)); the joints are recovered with
    :func:`joint_angles_from_markers`. Chain order root to tip: joints 1-5 form segment 3 (root,
    at the palm), 6-10 segment 2, 11-15 segment 1 (tip), per the project's naming. The point
    order is that of ``models.kinematics`` (``finger_joint_positions``): point 0 = joint 1 (the
    finger base on the palm), points 1..14 = joints 2..15 (these 15 are the plant's
    ``marker_position_m``), point 15 = the fingertip (``fingertip_position_m``).

    * 16 points (markers + fingertip): every joint is measured, the result is exact for exact
      markers.
    * 15 points (joint markers only): the last link (joint 15 -> tip) is not seen, so joint 15
      is unknown; the tip segment is extrapolated from its 4 measured joints as
      ``5/4 * (theta_11 + ... + theta_14)`` (the kinematics model bends the 5 joints of a segment
      equally, so this is exact for the model and an estimate for a real finger).

    :param points: (16, 2|3) or (15, 2|3) points, root to tip (2-D: in the finger plane, X =
        root direction by default; 3-D: any frame, e.g. the palm frame).
    :param root_direction: finger axis at the root (D-H X axis of Eq. 16, ``kinematics.axis[k]``);
        2-D default (1, 0); required in 3-D.
    :param hinge_axis: 3-D only: joint axis, theta > 0 = right-hand rotation about it (with
        ``models.kinematics``: ``cross(axis[k], inner[k])``).
    :param joints_per_segment: joints per segment (001: 5), >= 2.
    :returns: ``[theta_s1 (tip), theta_s2, theta_s3 (root)]`` [rad], (3,) (the chamber order
        ``f*_s1, f*_s2, f*_s3``); nan for a segment touching a missing marker.
    :raises ValueError: if the number of points is not ``3 * joints_per_segment (+ 1)``.
    """
    if isinstance(joints_per_segment, bool) or not isinstance(joints_per_segment, int):
        raise ValueError(f"joints_per_segment={joints_per_segment!r} must be an int >= 2")
    if joints_per_segment < 2:
        raise ValueError(f"joints_per_segment={joints_per_segment} must be >= 2")
    chain = np.asarray(points, dtype=np.float64)
    n_joints = 3 * joints_per_segment
    if chain.ndim != 2 or chain.shape[0] not in (n_joints, n_joints + 1):
        raise ValueError(
            f"points shape={chain.shape} must be ({n_joints + 1}, 2|3) (markers + fingertip) "
            f"or ({n_joints}, 2|3) (joint markers only)"
        )
    joints = joint_angles_from_markers(chain, root_direction=root_direction, hinge_axis=hinge_axis)
    if chain.shape[0] == n_joints:  # joint 15 unseen: extrapolate the tip segment
        measured = joints[2 * joints_per_segment :].sum()
        tip = measured * joints_per_segment / (joints_per_segment - 1)
        joints = np.concatenate((joints, [np.nan]))
        root_to_tip = joints.reshape(3, joints_per_segment).sum(axis=1)
        root_to_tip[2] = tip
    else:
        root_to_tip = joints.reshape(3, joints_per_segment).sum(axis=1)  # nan propagates
    return root_to_tip[::-1].copy()
