"""E-Gripper finger kinematics: the planar D-H chain of 001_48d883bd2c40a80c.txt Eq. (14)-(16).

Geometry (001 section 2.2): three fingers evenly spaced at 120 deg on the palm circumference,
each finger axis at 35 deg to the palm axis; 16 endoskeleton units hinged into 15 joints, grouped
into 3 independently pressurised segments of 5 joints (segment 1 = tip, segment 3 = root).

Frames and conventions (docs/CONTRACTS.md):

* Palm frame: origin at the palm centre, +z along the palm axis from the palm towards the object.
  Finger k has its base (joint 1) at radius ``palm_radius_m`` and azimuth ``120 k`` deg in the
  z = 0 plane.
* Each finger moves in the plane spanned by the palm axis and its base radius. Its planar frame
  (the fixed reference XOY of 001 Fig. 7) has X along the unbent finger, which points away from
  the palm tilted ``finger_tilt`` (35 deg) *outward* from +z, and Y along the inner normal (towards
  the palm axis; the hinge side that touches the object). A positive joint angle rotates X towards
  Y, i.e. bending curls the finger towards the axis.
* Joints are numbered from the root: joints 1-5 belong to segment 3, 6-10 to segment 2, 11-15 to
  segment 1. Joint i sits at the origin of D-H frame i-1 and is followed by link i of length
  ``L_j / 5`` (Eq. 15). A segment angle is the sum of its 5 joint angles (Eq. 14); the 5 joints
  of a segment share the same chamber pressure and bend equally while free, each then at
  ``theta_segment / 5`` (:func:`joint_angles_rad`); in contact the plant resolves them one by one
  (``models/egripper.py``).
* Chain points: point 0 is joint 1 (the finger base, fixed to the palm), points 1..14 are joints
  2..15 and point 15 is the fingertip (end of link 15). The 15 joint points are the camera
  markers of 001 Fig. 9.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import ModelError

N_FINGERS: int = 3
"""Number of fingers (001 section 2.2.2)."""

N_SEGMENTS: int = 3
"""Segments per finger; column ``s - 1`` of a (3, 3) angle array is segment ``s``."""

JOINTS_PER_SEGMENT: int = 5
"""Joints per segment (001 Eq. 14 sums 5 joint angles)."""

N_JOINTS: int = N_SEGMENTS * JOINTS_PER_SEGMENT
"""Joints per finger (15, 001 section 2.2.1)."""

N_CHAIN_POINTS: int = N_JOINTS + 1
"""Chain points per finger: 15 joints + fingertip."""

FINGER_TILT_DEG: float = 35.0
"""Angle between finger axis and palm axis [deg] (001 section 2.2.2)."""

JOINT_SEGMENT_INDEX: NDArray[np.intp] = np.repeat(
    np.arange(N_SEGMENTS - 1, -1, -1, dtype=np.intp), JOINTS_PER_SEGMENT
)
"""(15,) column (segment - 1) of each joint, root first: 2,2,2,2,2,1,...,0."""

SEGMENT_TO_JOINT: NDArray[np.float64] = np.zeros((N_JOINTS, N_SEGMENTS))
"""(15, 3) map of segment angles to joint angles: ``joint = SEGMENT_TO_JOINT @ theta_segment``.

Its transpose maps joint torques to segment generalised torques (virtual work).
"""
SEGMENT_TO_JOINT[np.arange(N_JOINTS), JOINT_SEGMENT_INDEX] = 1.0 / JOINTS_PER_SEGMENT


class MechanicsError(ModelError):
    """Error of the mechanics models (kinematics, contact): bad argument or parameter."""


def _check_positive(name: str, value: float, upper: float) -> float:
    """Validate ``0 < value <= upper`` and return it as float.

    :param name: field name for the message.
    :param value: value to check.
    :param upper: inclusive upper bound.
    :returns: ``float(value)``.
    :raises MechanicsError: when the value is not finite or out of range.
    """
    number = float(value)
    if not np.isfinite(number) or number <= 0.0 or number > upper:
        raise MechanicsError(f"{name}={value!r} must be in (0, {upper:g}]")
    return number


def joint_lengths_m(segment_length_m: Sequence[float]) -> NDArray[np.float64]:
    """Link lengths of the 15 D-H links, root first (001 Eq. 15 ``L_i``).

    :param segment_length_m: ``(L1, L2, L3)`` segment lengths [m], segment 1 = tip.
    :returns: (15,) link lengths [m]: 5 x L3/5, 5 x L2/5, 5 x L1/5.
    :raises MechanicsError: wrong count or a length outside (0, 1] m.
    """
    lengths = list(segment_length_m)
    if len(lengths) != N_SEGMENTS:
        raise MechanicsError(
            f"segment_length_m has {len(lengths)} values, must have exactly {N_SEGMENTS}"
        )
    checked = np.array(
        [_check_positive(f"segment_length_m[{i}]", v, 1.0) for i, v in enumerate(lengths)]
    )
    return checked[JOINT_SEGMENT_INDEX] / JOINTS_PER_SEGMENT


def joint_angles_rad(theta_segment_rad: ArrayLike) -> NDArray[np.float64]:
    """Joint angles from segment angles (001 Eq. 14 with 5 equal joints per segment).

    :param theta_segment_rad: (..., 3) segment angles [rad], column s-1 = segment s.
    :returns: (..., 15) joint angles [rad], root first.
    """
    theta = np.asarray(theta_segment_rad, dtype=np.float64)
    return theta[..., JOINT_SEGMENT_INDEX] / JOINTS_PER_SEGMENT


def dh_transform(joint_angle_rad: float, link_length_m: float) -> NDArray[np.float64]:
    """Homogeneous transform between adjacent joint frames, 001 Eq. (15).

    :param joint_angle_rad: joint angle ``theta_i`` [rad].
    :param link_length_m: link length ``L_i`` [m].
    :returns: (4, 4) matrix ``T_i^{i-1}``.
    """
    c = np.cos(joint_angle_rad)
    s = np.sin(joint_angle_rad)
    return np.array(
        [
            [c, -s, 0.0, link_length_m * c],
            [s, c, 0.0, link_length_m * s],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def planar_chain_positions(
    joint_angle_rad: ArrayLike, link_length_m: ArrayLike
) -> NDArray[np.float64]:
    """Planar joint positions of a serial chain, closed form of 001 Eq. (16).

    Point ``i`` (i >= 1) is ``sum_{k<=i} L_k (cos theta_{1,k}, sin theta_{1,k})`` with
    ``theta_{1,k} = theta_1 + ... + theta_k``; point 0 is the origin (joint 1).

    :param joint_angle_rad: (..., n) joint angles [rad], root first.
    :param link_length_m: (n,) link lengths [m].
    :returns: (..., n + 1, 2) positions [m] in the finger's planar frame XOY.
    """
    angles = np.asarray(joint_angle_rad, dtype=np.float64)
    lengths = np.asarray(link_length_m, dtype=np.float64)
    cumulative = np.cumsum(angles, axis=-1)
    steps = np.stack((lengths * np.cos(cumulative), lengths * np.sin(cumulative)), axis=-1)
    zeros = np.zeros(angles.shape[:-1] + (1, 2))
    return np.concatenate((zeros, np.cumsum(steps, axis=-2)), axis=-2)


def point_jacobian_planar(
    chain_positions_m: ArrayLike, point_m: ArrayLike, link_index: ArrayLike
) -> NDArray[np.float64]:
    """Joint-space Jacobian of points rigidly attached to chain links (planar revolute chain).

    A point attached to link ``l`` (0-based, root first) moves with every joint ``j <= l``:
    column j is ``perp(q - o_j)`` with ``perp(x, y) = (-y, x)``. The generalised forces of a
    force F applied at q are ``J^T F`` (001 Eq. 25, ``M_N = J_N^T F_N``).

    :param chain_positions_m: (..., 16, 2) chain points (joint j at index j) [m].
    :param point_m: (..., P, 2) points [m].
    :param link_index: (P,) link (0..14) each point is attached to.
    :returns: (..., P, 2, 15) d q / d joint angle [m/rad].
    """
    chain = np.asarray(chain_positions_m, dtype=np.float64)
    points = np.asarray(point_m, dtype=np.float64)
    links = np.asarray(link_index, dtype=np.intp)
    n_joints = chain.shape[-2] - 1
    rel = points[..., :, None, :] - chain[..., None, :n_joints, :]  # (..., P, 15, 2)
    mask = (np.arange(n_joints)[None, :] <= links[:, None]).astype(np.float64)  # (P, 15)
    jac = np.stack((-rel[..., 1], rel[..., 0]), axis=-2)  # (..., P, 2, 15)
    return jac * mask[:, None, :]


class GripperKinematics:
    """Forward kinematics of the three E-Gripper fingers (001 Eq. 14-16 + section 2.2.2).

    :param segment_length_m: ``(L1, L2, L3)`` segment lengths [m], segment 1 = tip.
    :param palm_radius_m: radius of the finger-base circle on the palm [m].
    :param finger_tilt_rad: outward tilt of the unbent finger from the palm axis [rad].
    :raises MechanicsError: on an out-of-range argument.
    """

    def __init__(
        self,
        segment_length_m: Sequence[float],
        palm_radius_m: float,
        finger_tilt_rad: float = float(np.deg2rad(FINGER_TILT_DEG)),
    ) -> None:
        self.joint_length_m: NDArray[np.float64] = joint_lengths_m(segment_length_m)
        """(15,) link lengths [m], root first."""
        self.palm_radius_m: float = _check_positive("palm_radius_m", palm_radius_m, 1.0)
        tilt = float(finger_tilt_rad)
        if not np.isfinite(tilt) or not 0.0 <= tilt < np.pi / 2:
            raise MechanicsError(f"finger_tilt_rad={finger_tilt_rad!r} must be in [0, pi/2)")
        self.finger_tilt_rad: float = tilt
        azimuth = 2.0 * np.pi * np.arange(N_FINGERS) / N_FINGERS
        radial = np.stack((np.cos(azimuth), np.sin(azimuth), np.zeros(N_FINGERS)), axis=-1)
        axial = np.array([0.0, 0.0, 1.0])
        self.base_m: NDArray[np.float64] = self.palm_radius_m * radial
        """(3, 3) finger base (joint 1) positions in the palm frame [m]."""
        self.axis: NDArray[np.float64] = np.sin(tilt) * radial + np.cos(tilt) * axial
        """(3, 3) unit vector of planar X (unbent finger direction) per finger, palm frame."""
        self.inner: NDArray[np.float64] = -np.cos(tilt) * radial + np.sin(tilt) * axial
        """(3, 3) unit vector of planar Y (inner normal, towards the palm axis), palm frame."""
        self.palm_axis_planar: NDArray[np.float64] = np.array([np.cos(tilt), np.sin(tilt)])
        """(2,) the palm +z direction expressed in every finger's planar frame."""

    def axis_point_planar(self, z_m: float) -> NDArray[np.float64]:
        """Planar coordinates of the palm-axis point (0, 0, z) (the same in every finger plane).

        :param z_m: height on the palm axis [m].
        :returns: (2,) planar (X, Y) [m].
        """
        tilt = self.finger_tilt_rad
        return np.array(
            [
                -self.palm_radius_m * np.sin(tilt) + z_m * np.cos(tilt),
                self.palm_radius_m * np.cos(tilt) + z_m * np.sin(tilt),
            ]
        )

    def planar_positions(self, theta_rad: ArrayLike) -> NDArray[np.float64]:
        """Chain points of every finger in its planar frame (001 Eq. 16).

        :param theta_rad: (3, 3) segment angles [rad] [finger, segment-1].
        :returns: (3, 16, 2) planar positions [m].
        """
        return planar_chain_positions(joint_angles_rad(theta_rad), self.joint_length_m)

    def to_palm(self, planar_m: ArrayLike) -> NDArray[np.float64]:
        """Map planar points of each finger to the palm frame.

        :param planar_m: (3, ..., 2) planar points, leading axis = finger [m].
        :returns: (3, ..., 3) palm-frame points [m].
        """
        xy = np.asarray(planar_m, dtype=np.float64)
        extra = (1,) * (xy.ndim - 2)
        base = self.base_m.reshape((N_FINGERS,) + extra + (3,))
        axis = self.axis.reshape((N_FINGERS,) + extra + (3,))
        inner = self.inner.reshape((N_FINGERS,) + extra + (3,))
        return base + xy[..., 0:1] * axis + xy[..., 1:2] * inner

    def joint_positions(self, theta_rad: ArrayLike) -> NDArray[np.float64]:
        """All chain points (15 joints + fingertip) of the three fingers in the palm frame.

        :param theta_rad: (3, 3) segment angles [rad].
        :returns: (3, 16, 3) positions [m]; ``[:, :15]`` are the markers, ``[:, 15]`` the tips.
        """
        return self.to_palm(self.planar_positions(theta_rad))

    def finger_joint_positions(
        self, theta_segment_rad: ArrayLike, finger_index: int = 0
    ) -> NDArray[np.float64]:
        """Chain points of one finger in the palm frame.

        :param theta_segment_rad: (3,) segment angles [rad] of that finger.
        :param finger_index: 0, 1 or 2 (azimuth 120 k deg).
        :returns: (16, 3) positions [m].
        :raises MechanicsError: on a bad finger index.
        """
        if finger_index not in range(N_FINGERS):
            raise MechanicsError(f"finger_index={finger_index!r} must be in [0, {N_FINGERS - 1}]")
        planar = planar_chain_positions(joint_angles_rad(theta_segment_rad), self.joint_length_m)
        k = finger_index
        return self.base_m[k] + planar[:, 0:1] * self.axis[k] + planar[:, 1:2] * self.inner[k]

    def segment_jacobian_planar(
        self, theta_rad: ArrayLike, point_m: ArrayLike, link_index: ArrayLike
    ) -> NDArray[np.float64]:
        """Segment-space Jacobian of points attached to links (for ``J^T F``, 001 Eq. 25).

        :param theta_rad: (3, 3) segment angles [rad].
        :param point_m: (3, P, 2) planar points [m].
        :param link_index: (P,) link of each point.
        :returns: (3, P, 2, 3) d q / d theta_segment [m/rad].
        """
        jac = point_jacobian_planar(self.planar_positions(theta_rad), point_m, link_index)
        return jac @ SEGMENT_TO_JOINT


def finger_joint_positions(
    theta_segment_rad: ArrayLike,
    segment_length_m: Sequence[float],
    palm_radius_m: float,
    finger_index: int = 0,
    finger_tilt_rad: float = float(np.deg2rad(FINGER_TILT_DEG)),
) -> NDArray[np.float64]:
    """Chain points (15 joints + fingertip) of one finger in the palm frame (001 Eq. 14-16).

    :param theta_segment_rad: (3,) segment angles [rad], segment 1 (tip) first.
    :param segment_length_m: ``(L1, L2, L3)`` [m].
    :param palm_radius_m: finger-base circle radius [m].
    :param finger_index: finger 0, 1 or 2.
    :param finger_tilt_rad: outward tilt of the unbent finger [rad].
    :returns: (16, 3) positions [m].
    """
    kin = GripperKinematics(segment_length_m, palm_radius_m, finger_tilt_rad)
    return kin.finger_joint_positions(theta_segment_rad, finger_index)


def gripper_joint_positions(
    theta_rad: ArrayLike,
    segment_length_m: Sequence[float],
    palm_radius_m: float,
    finger_tilt_rad: float = float(np.deg2rad(FINGER_TILT_DEG)),
) -> NDArray[np.float64]:
    """Chain points of the three fingers in the palm frame (vectorised 001 Eq. 16).

    :param theta_rad: (3, 3) segment angles [rad] [finger, segment-1].
    :param segment_length_m: ``(L1, L2, L3)`` [m].
    :param palm_radius_m: finger-base circle radius [m].
    :param finger_tilt_rad: outward tilt of the unbent finger [rad].
    :returns: (3, 16, 3) positions [m].
    """
    return GripperKinematics(segment_length_m, palm_radius_m, finger_tilt_rad).joint_positions(
        theta_rad
    )
