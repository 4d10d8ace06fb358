"""Grasp mechanics of the E-Gripper load test: sphere contact with friction, object and rig.

The bench of 001_48d883bd2c40a80c.txt section 4.3 (Fig. 13): a 180 mm aluminium sphere hangs
below the palm (palm facing down, gravity +z), a tension sensor connects its bottom to a
pneumatic cylinder that pulls it away from the palm; the fingers are pressurised and the pull is
raised until the sphere separates. The model here provides the forces between the three fingers
(the D-H chains of :mod:`soft_gripper_ros.models.kinematics`) and the sphere, the sphere's axial
motion and the loading-rig state machine, for the plant in ``models/egripper.py``.

Model summary
-------------
* Object: hollow aluminium sphere, centre on the palm axis (the three-finger grasp is
  symmetric; radial resultants of unsymmetric finger forces are taken by the line/guide), one
  axial degree of freedom ``slip`` = centre height above the seat.
* Seat: the rig pushes the sphere against the palm face, centre at
  ``z_seat = sphere radius + palm_pad_offset_m``.
* Normal contact: penalty ``N = k d + c d_dot`` (>= 0, d = penetration) with the Hunt-Crossley
  damping ``c = min(k c_hc d, damping_cap_n_s_m)`` (saturated so that the fixed RK4 substep stays
  stable with the light tip segment), between the sphere and inner-surface points of every link
  (joint and link midpoint of each of the 15 links plus the fingertip), offset by
  ``skin_thickness_m`` from the hinge line along the link's inner normal. The sphere's section by
  a finger plane (which contains the palm axis, hence the sphere centre) is a great circle, so
  each finger's contact problem is planar.
* Friction: elasto-plastic bristle model (Dupont et al. 2002) per contact point, along the
  surface tangent in the finger plane. The tangential stiffness is proportional to the normal
  force, ``k_t = N / stick_displacement_m``, so the steady bristle deflection
  ``z_ss = mu(v) * stick_displacement_m`` does not depend on N (no stiff ODE at light contact).
  Below the breakaway deflection the bristle is a pure spring: a static pull below the grip
  capacity is held without creep. Stribeck curve between ``mu_static`` and ``mu_kinetic``; the
  elastic friction force is bounded by ``mu_static N``.
* Grip capacity: ``sum N (mu_static |t_z| + n_z)`` over the contacts (friction + wedge: the
  axial component of the normal forces of contacts beyond the equator), the total axial load
  (pull + weight) the current normal forces could hold. Pulling the sphere into the curled
  fingers raises the normal forces (self-reinforcing wedge), so the pull at separation found by
  simulation exceeds the capacity at rest.
* Generalised torques: the contact force on each point is mapped to the 15 joint angles of its
  finger with ``J^T F`` (001 Eq. 24-25: ``M_e = M_N + M_f = J_N^T F_N + J_f^T F_f``). The joints
  are independent (001 Sec. 3.2: "each finger joint is regarded as a robot joint"), so a joint
  distal to a contact keeps bending after a proximal one is stopped (the finger wraps, 001
  Eq. 23: at contact the angle freezes and further pressure becomes torque). Segment angles
  (001 Eq. 14, the sum of the 5 joint angles) are accepted too and split equally.
* Palm: unilateral penalty spring-damper at the seat.

Rig state machine (paper Fig. 13; the phase is a function of the pull force, the slip and the
``separated`` latch kept in the state vector)::

    SUPPORTED --pull >= rig_release_force_n--> FREE --slip > release_slip_m--> SEPARATED
        ^                                        |                               |
        |                              pull < rig_release_force_n       pull < release force
        +---- slip < seat_tolerance_m ------ RESEATING <-------------------------+

* SUPPORTED / RESEATING (pull below ``rig_release_force_n``): the rig drives the sphere
  kinematically (prescribed velocity ``-reseat_speed_m_s``, slowed linearly inside
  ``seat_tolerance_m``) back to / holds it at the seat; contact forces are reacted by the rig.
* FREE: gravity + rod force + finger contact + friction + palm act on the sphere mass. The rod
  is tied to the sphere through the tension sensor (a threaded S-type cell: tension and
  compression) and throttled (001 Fig. 13, throttle valve 9): it acts as the cylinder force
  ``pull`` less a damper ``rig_damping_n_s_m * slip_velocity``, and the sensor reads that rod
  force. A sphere the grip holds does not move (the sensor reads the pull, up to the breakaway);
  a sphere nothing holds is lowered by the rod at ``(weight + pull) / rig_damping_n_s_m`` while
  the sensor reads about minus its weight, so the largest tension of a pull is the larger of
  the grip's and the pull at the release (``rig_release_force_n``, smoothed by the sensor).
  What the sensor reads per phase: SUPPORTED / RESEATING the cylinder pull (below the release
  force), FREE the rod force above, SEPARATED 0 (the sphere rests on the rig's stop, the cell
  unloaded).
* SEPARATED: the sphere has slipped more than ``release_slip_m``: it left the grip and rests on
  the rig at the end of the cylinder stroke (held where it is); the tension line is slack and the
  sensor reads 0. The latch is set when ``slip > release_slip_m`` and reset when the sphere is
  back at the seat with the pull below the release force.

Bench set-up: ``object_mounted`` (parameter, or :meth:`GraspMechanics.set_object_mounted` at run
time) removes the sphere altogether for the free-finger response-time rig of 001 Sec. 4.2
(Fig. 11); no contact point then exists.

Speed: :meth:`GraspMechanics.torques_and_rates` is the plant's hot path (the ODE right-hand
side only); when no contact point penetrates the sphere every contact force is exactly zero and
only the bristle relaxation and the rig are computed. :meth:`GraspMechanics.evaluate` adds the
output quantities (markers, fingertips, normal forces per segment, grip capacity).

The rig servo and the latch are first-order systems (time constants ``rig_time_constant_s``,
``latch_time_constant_s``), so the whole state is continuous and integrates with the plant's RK4.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from soft_gripper_ros.models.constants import GRAVITY_M_S2
from soft_gripper_ros.models.kinematics import (
    JOINT_SEGMENT_INDEX,
    N_FINGERS,
    N_JOINTS,
    N_SEGMENTS,
    SEGMENT_TO_JOINT,
    GripperKinematics,
    MechanicsError,
)
from soft_gripper_ros.models.solvers import brentq

__all__ = [
    "GraspMechanics",
    "MechanicsError",
    "MechanicsParams",
    "MechanicsResult",
    "RigPhase",
    "predict_first_contact_pressure",
]

# Index layout of the mechanics state vector (see GraspMechanics).
IDX_SLIP: int = 0
"""State index: sphere slip from the seat [m], + away from the palm."""
IDX_SLIP_VELOCITY: int = 1
"""State index: slip velocity [m/s]."""
IDX_SEPARATED: int = 2
"""State index: separation latch [-] (0 = in the grip / seated, 1 = separated)."""
IDX_BRISTLE: int = 3
"""State index of the first bristle deflection [m]; (3, P) row-major follow."""

_S2J_T: NDArray[np.float64] = SEGMENT_TO_JOINT.T.copy()  # (3, 15) segment -> equal joints

CONTACT_FRACTIONS: tuple[float, ...] = (0.0, 0.5)
"""Contact points per link, as fractions of the link length (joint + link midpoint)."""


class RigPhase(enum.IntEnum):
    """Phase of the loading rig (see the module docstring)."""

    SUPPORTED = 0
    FREE = 1
    SEPARATED = 2
    RESEATING = 3


# name: (default, low, high, low_inclusive, high_inclusive)
_FIELDS: dict[str, tuple[float, float, float, bool, bool]] = {
    "palm_radius_m": (0.055, 0.02, 0.15, True, True),
    "finger_tilt_deg": (35.0, 0.0, 80.0, True, True),
    "palm_pad_offset_m": (0.005, 0.0, 0.05, True, True),
    "skin_thickness_m": (0.005, 0.0, 0.03, True, True),
    "sphere_diameter_m": (0.18, 0.01, 0.5, True, True),
    "sphere_shell_thickness_m": (0.002, 0.0, 0.25, False, True),
    "sphere_density_kg_m3": (2700.0, 100.0, 20000.0, True, True),
    "contact_stiffness_n_m": (5000.0, 1.0, 1.0e7, True, True),
    "contact_damping_s_m": (2.0, 0.0, 100.0, True, True),
    "damping_cap_n_s_m": (1.0, 0.0, 1.0e4, True, True),
    "palm_stiffness_n_m": (1.0e5, 1.0, 1.0e8, True, True),
    "palm_damping_n_s_m": (300.0, 0.0, 1.0e5, True, True),
    "mu_static": (0.8, 0.0, 3.0, False, True),
    "mu_kinetic": (0.6, 0.0, 3.0, False, True),
    "stribeck_velocity_m_s": (0.005, 0.0, 1.0, False, True),
    "stick_displacement_m": (1.0e-3, 0.0, 0.01, False, True),
    "breakaway_ratio": (0.8, 0.0, 1.0, False, False),
    "friction_damping_s_m": (2.0, 0.0, 100.0, True, True),
    "bristle_relax_time_s": (0.002, 0.0, 1.0, False, True),
    "rig_release_force_n": (2.0, 0.0, 1000.0, True, True),
    "rig_damping_n_s_m": (300.0, 0.0, 1.0e4, True, True),
    "release_slip_m": (0.02, 0.0, 0.5, False, True),
    "reseat_speed_m_s": (0.05, 0.0, 2.0, False, True),
    "seat_tolerance_m": (1.0e-3, 0.0, 0.01, False, True),
    "rig_time_constant_s": (0.002, 0.0, 1.0, False, True),
    "latch_time_constant_s": (0.001, 0.0, 1.0, False, True),
}


def _range_text(low: float, high: float, low_incl: bool, high_incl: bool) -> str:
    return f"{'[' if low_incl else '('}{low:g}, {high:g}{']' if high_incl else ')'}"


@dataclass(frozen=True)
class MechanicsParams:
    """Parameters of the grasp mechanics (the ``mechanics:`` section of config/egripper.yaml).

    Provenance of every default: config/egripper_mechanics.yaml. SI units except
    ``finger_tilt_deg`` (config edge).

    :param palm_radius_m: finger-base circle radius [m] (design value; paper omits it).
    :param finger_tilt_deg: finger axis to palm axis [deg], 001 section 2.2.2.
    :param palm_pad_offset_m: palm face (pad surface) height above the finger-base plane [m].
    :param skin_thickness_m: hinge line to inner finger surface [m].
    :param sphere_diameter_m: test sphere diameter [m], 001 section 4.3.1.
    :param sphere_shell_thickness_m: wall of the hollow aluminium sphere [m].
    :param sphere_density_kg_m3: aluminium density [kg/m^3].
    :param contact_stiffness_n_m: normal penalty stiffness per contact point [N/m].
    :param contact_damping_s_m: Hunt-Crossley damping factor [s/m].
    :param damping_cap_n_s_m: upper bound of the normal and of the friction damping coefficient
        per contact point [N s/m] (stability of the explicit RK4 substep).
    :param palm_stiffness_n_m: palm-face penalty stiffness [N/m].
    :param palm_damping_n_s_m: palm-face damping [N s/m].
    :param mu_static: static friction coefficient silicone/aluminium [-] (calibrated).
    :param mu_kinetic: kinetic friction coefficient [-], <= mu_static.
    :param stribeck_velocity_m_s: Stribeck velocity [m/s].
    :param stick_displacement_m: tangential pre-sliding compliance: k_t = N / this [m].
    :param breakaway_ratio: elastic (no-creep) bristle range as a fraction of mu_kinetic*stick.
    :param friction_damping_s_m: bristle damping, force min(N * this, cap) * dz/dt [s/m].
    :param bristle_relax_time_s: bristle reset time constant out of contact [s].
    :param rig_release_force_n: pull above which the rig lets the sphere free [N].
    :param rig_damping_n_s_m: throttled-cylinder damping of the pulling rod [N s/m]: the sensor
        carries ``pull - rig_damping_n_s_m * slip_velocity`` (0 = an ideal force source).
    :param release_slip_m: slip beyond which the sphere counts as separated [m].
    :param reseat_speed_m_s: speed of the rig returning the sphere to the seat [m/s].
    :param seat_tolerance_m: seat capture distance (reseat slow-down, latch reset) [m].
    :param rig_time_constant_s: velocity time constant of the rig servo [s].
    :param latch_time_constant_s: time constant of the separation latch [s].
    :param object_mounted: True: the sphere hangs in the loading rig (001 Fig. 13); False: no
        object on the bench (the free-finger response-time bench of 001 Fig. 11), no contact.
    """

    palm_radius_m: float = _FIELDS["palm_radius_m"][0]
    finger_tilt_deg: float = _FIELDS["finger_tilt_deg"][0]
    palm_pad_offset_m: float = _FIELDS["palm_pad_offset_m"][0]
    skin_thickness_m: float = _FIELDS["skin_thickness_m"][0]
    sphere_diameter_m: float = _FIELDS["sphere_diameter_m"][0]
    sphere_shell_thickness_m: float = _FIELDS["sphere_shell_thickness_m"][0]
    sphere_density_kg_m3: float = _FIELDS["sphere_density_kg_m3"][0]
    contact_stiffness_n_m: float = _FIELDS["contact_stiffness_n_m"][0]
    contact_damping_s_m: float = _FIELDS["contact_damping_s_m"][0]
    damping_cap_n_s_m: float = _FIELDS["damping_cap_n_s_m"][0]
    palm_stiffness_n_m: float = _FIELDS["palm_stiffness_n_m"][0]
    palm_damping_n_s_m: float = _FIELDS["palm_damping_n_s_m"][0]
    mu_static: float = _FIELDS["mu_static"][0]
    mu_kinetic: float = _FIELDS["mu_kinetic"][0]
    stribeck_velocity_m_s: float = _FIELDS["stribeck_velocity_m_s"][0]
    stick_displacement_m: float = _FIELDS["stick_displacement_m"][0]
    breakaway_ratio: float = _FIELDS["breakaway_ratio"][0]
    friction_damping_s_m: float = _FIELDS["friction_damping_s_m"][0]
    bristle_relax_time_s: float = _FIELDS["bristle_relax_time_s"][0]
    rig_release_force_n: float = _FIELDS["rig_release_force_n"][0]
    rig_damping_n_s_m: float = _FIELDS["rig_damping_n_s_m"][0]
    release_slip_m: float = _FIELDS["release_slip_m"][0]
    reseat_speed_m_s: float = _FIELDS["reseat_speed_m_s"][0]
    seat_tolerance_m: float = _FIELDS["seat_tolerance_m"][0]
    rig_time_constant_s: float = _FIELDS["rig_time_constant_s"][0]
    latch_time_constant_s: float = _FIELDS["latch_time_constant_s"][0]
    object_mounted: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.object_mounted, bool | np.bool_):
            raise MechanicsError(
                f"mechanics.object_mounted={self.object_mounted!r} must be a bool (true: the "
                "sphere hangs in the rig, false: no object, the free-finger bench of 001 Fig. 11)"
            )
        object.__setattr__(self, "object_mounted", bool(self.object_mounted))
        for name, (_, low, high, low_incl, high_incl) in _FIELDS.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise MechanicsError(
                    f"mechanics.{name}={value!r} must be a number in "
                    f"{_range_text(low, high, low_incl, high_incl)}"
                )
            number = float(value)
            ok_low = number >= low if low_incl else number > low
            ok_high = number <= high if high_incl else number < high
            if not (math.isfinite(number) and ok_low and ok_high):
                raise MechanicsError(
                    f"mechanics.{name}={value!r} must be in "
                    f"{_range_text(low, high, low_incl, high_incl)}"
                )
            object.__setattr__(self, name, number)
        if self.mu_kinetic > self.mu_static:
            raise MechanicsError(
                f"mechanics.mu_kinetic={self.mu_kinetic!r} must be in (0, mu_static="
                f"{self.mu_static!r}]"
            )
        radius = 0.5 * self.sphere_diameter_m
        if self.sphere_shell_thickness_m > radius:
            raise MechanicsError(
                f"mechanics.sphere_shell_thickness_m={self.sphere_shell_thickness_m!r} must be "
                f"in (0, sphere radius={radius!r}]"
            )

    @classmethod
    def from_dict(cls, d: Mapping[str, object]) -> MechanicsParams:
        """Build from the flat ``mechanics:`` mapping; missing keys take the defaults.

        :param d: mapping of field name to value.
        :returns: validated parameters.
        :raises MechanicsError: unknown key, non-number or out-of-range value (message names the
            field, the value and the allowed range).
        """
        if not isinstance(d, Mapping):
            raise MechanicsError(f"mechanics={d!r} must be a mapping of parameter names")
        unknown = sorted(set(d) - set(_FIELDS) - {"object_mounted"})
        if unknown:
            raise MechanicsError(
                f"mechanics has unknown key(s) {unknown}; allowed keys: "
                f"{sorted([*_FIELDS, 'object_mounted'])}"
            )
        return cls(**dict(d))  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, float | bool]:
        """:returns: the flat mapping accepted by :meth:`from_dict`."""
        return dataclasses.asdict(self)

    @property
    def sphere_radius_m(self) -> float:
        """Sphere outer radius [m]."""
        return 0.5 * self.sphere_diameter_m

    @property
    def sphere_mass_kg(self) -> float:
        """Mass of the hollow sphere ``rho 4/3 pi (R^3 - (R - t)^3)`` [kg]."""
        outer = self.sphere_radius_m
        inner = outer - self.sphere_shell_thickness_m
        return self.sphere_density_kg_m3 * 4.0 / 3.0 * math.pi * (outer**3 - inner**3)

    @property
    def seat_height_m(self) -> float:
        """Sphere centre height at the seat (sphere against the palm face) [m]."""
        return self.sphere_radius_m + self.palm_pad_offset_m


@dataclass(frozen=True)
class MechanicsResult:
    """Output of :meth:`GraspMechanics.evaluate` (protocol of docs/CONTRACTS.md).

    :param segment_torque_nm: (3, 3) generalised contact torque on each segment angle at equal
        joints (``SEGMENT_TO_JOINT^T`` of the joint torques, the mean over its 5 joints);
        negative when the object resists closing [N m].
    :param joint_torque_nm: (3, 15) generalised contact torque on each joint angle, root first
        (``J^T F``, 001 Eq. 25) [N m].
    :param normal_force_n: (3, 3) total normal force on each segment [N].
    :param in_contact: (3, 3) bool, segment touches the sphere.
    :param state_derivative: (n_states,) time derivative of the mechanics state.
    :param object_position_m: (3,) sphere centre, palm frame [m].
    :param object_slip_m: axial displacement from the seat, + away from the palm [m].
    :param pull_force_n: force in the tension-sensor line (what the sensor measures) [N].
    :param grip_capacity_n: total axial load (pull + weight) the grip could hold at the current
        normal forces [N]; the sensor reads about ``grip_capacity_n - m g`` at separation.
    :param marker_position_m: (3, 15, 3) joint markers (001 Fig. 9), palm frame [m].
    :param fingertip_position_m: (3, 3) fingertips, palm frame [m].
    :param rig_phase: current :class:`RigPhase`.
    """

    segment_torque_nm: NDArray[np.float64]
    joint_torque_nm: NDArray[np.float64]
    normal_force_n: NDArray[np.float64]
    in_contact: NDArray[np.bool_]
    state_derivative: NDArray[np.float64]
    object_position_m: NDArray[np.float64]
    object_slip_m: float
    pull_force_n: float
    grip_capacity_n: float
    marker_position_m: NDArray[np.float64]
    fingertip_position_m: NDArray[np.float64]
    rig_phase: RigPhase = field(default=RigPhase.SUPPORTED)


class GraspMechanics:
    """Fingers + sphere + loading rig (see the module docstring for the model).

    State vector (``n_states = 3 + 3 P``, P = contact points per finger = 31):
    ``[slip_m, slip_velocity_m_s, separated_latch, bristle_m (3, P) row-major]``.

    :param params: validated :class:`MechanicsParams`.
    :param segment_length_m: ``(L1, L2, L3)`` [m], segment 1 = tip, 3 = root; each segment is
        5 D-H links of ``L_j / 5`` (001 Eq. 15).
    :raises MechanicsError: on bad arguments.
    """

    def __init__(self, params: MechanicsParams, segment_length_m: Sequence[float]) -> None:
        if not isinstance(params, MechanicsParams):
            raise MechanicsError(f"params={params!r} must be a MechanicsParams")
        self.params: MechanicsParams = params
        tilt = math.radians(params.finger_tilt_deg)
        self.kinematics: GripperKinematics = GripperKinematics(
            segment_length_m, params.palm_radius_m, tilt
        )
        self.sphere_mass_kg: float = params.sphere_mass_kg
        self.seat_height_m: float = params.seat_height_m
        n_frac = len(CONTACT_FRACTIONS)
        link = np.repeat(np.arange(N_JOINTS), n_frac)
        frac = np.tile(np.array(CONTACT_FRACTIONS), N_JOINTS)
        # fingertip point: end of the last link
        self._pt_link: NDArray[np.intp] = np.append(link, N_JOINTS - 1).astype(np.intp)
        frac = np.append(frac, 1.0)
        self._pt_along: NDArray[np.float64] = frac * self.kinematics.joint_length_m[self._pt_link]
        self.n_points: int = int(self._pt_link.size)
        """Contact points per finger (P)."""
        self.contact_link_index: NDArray[np.intp] = self._pt_link.copy()
        """(P,) link (0..14, root first) carrying each contact point."""
        self.contact_along_m: NDArray[np.float64] = self._pt_along.copy()
        """(P,) distance of each contact point from its link's joint along the link [m]; the
        point lies ``skin_thickness_m`` off the hinge line along the inner normal."""
        self.n_states: int = IDX_BRISTLE + N_FINGERS * self.n_points
        """Length of the mechanics state vector."""
        # (P, 15): point i is moved by joint j when j <= link(i)
        self._mask: NDArray[np.float64] = (
            np.arange(N_JOINTS)[None, :] <= self._pt_link[:, None]
        ).astype(np.float64)
        # (P, 3): segment column of each point
        self._pt_segment: NDArray[np.float64] = np.zeros((self.n_points, N_SEGMENTS))
        self._pt_segment[np.arange(self.n_points), JOINT_SEGMENT_INDEX[self._pt_link]] = 1.0
        self._len: NDArray[np.float64] = self.kinematics.joint_length_m
        # planar vectors are complex numbers X + iY (finger frame of kinematics). Contact point i
        # = chain point link(i) + (along_i + i skin) * unit(link(i)) (see _positions)
        local = self._pt_along + 1j * params.skin_thickness_m
        ez = self.kinematics.palm_axis_planar
        self._ez: complex = complex(ez[0], ez[1])
        axis0 = self.kinematics.axis_point_planar(0.0)
        self._axis0: complex = complex(axis0[0], axis0[1])
        # palm-frame mapping of planar points: base + Re((X + iY) (axis - i inner))
        self._frame: NDArray[np.complex128] = (self.kinematics.axis - 1j * self.kinematics.inner)[
            :, None, :
        ]  # (3, 1, 3)
        self._base: NDArray[np.float64] = self.kinematics.base_m[:, None, :]  # (3, 1, 3)
        self._weight_n: float = self.sphere_mass_kg * GRAVITY_M_S2
        self._inv_stick: float = 1.0 / params.stick_displacement_m
        self._inv_relax: float = 1.0 / params.bristle_relax_time_s
        self.object_mounted: bool = params.object_mounted
        """False: no object on the bench (no contact at all); see :meth:`set_object_mounted`."""
        self._local_pt: NDArray[np.complex128] = local  # (P,) along + i skin

    # ------------------------------------------------------------------ state helpers
    def set_object_mounted(self, mounted: bool) -> None:
        """Mount (True) or remove (False) the sphere: the response-time test of 001 Sec. 4.2
        (Fig. 11) runs with free fingers, the load test of Sec. 4.3.1 (Fig. 13) with the sphere.

        :param mounted: whether the sphere hangs in the rig.
        :raises MechanicsError: if ``mounted`` is not a bool.
        """
        if not isinstance(mounted, bool | np.bool_):
            raise MechanicsError(f"mounted={mounted!r} must be a bool")
        self.object_mounted = bool(mounted)

    def initial_state(self) -> NDArray[np.float64]:
        """:returns: (n_states,) sphere at the seat, at rest, not separated, bristles relaxed."""
        return np.zeros(self.n_states)

    def rig_phase(self, state: ArrayLike, pull_force_n: float) -> RigPhase:
        """Phase of the loading rig for a state and pull (module docstring).

        :param state: (n_states,) mechanics state.
        :param pull_force_n: cylinder force on the line [N], + away from the palm.
        :returns: the phase.
        """
        x = np.asarray(state, dtype=np.float64)
        return self._phase(float(x[IDX_SLIP]), float(x[IDX_SEPARATED]), float(pull_force_n))

    def _phase(self, slip_m: float, latch: float, pull_force_n: float) -> RigPhase:
        p = self.params
        if pull_force_n < p.rig_release_force_n:
            if latch < 0.5 and slip_m < p.seat_tolerance_m:
                return RigPhase.SUPPORTED
            return RigPhase.RESEATING
        if latch >= 0.5:
            return RigPhase.SEPARATED
        return RigPhase.FREE

    # ------------------------------------------------------------------ geometry
    @staticmethod
    def joint_angles(angle_rad: ArrayLike) -> NDArray[np.float64]:
        """(3, 15) joint angles from (3, 15) joint angles, (9,)/(3, 3) segment angles (split
        equally, 001 Eq. 14) or (3,) segment angles applied to every finger.

        :param angle_rad: angles [rad] or rates [rad/s] in one of the shapes above.
        :returns: (3, 15) array, root joint first.
        :raises MechanicsError: on another shape.
        """
        a = np.asarray(angle_rad, dtype=np.float64)
        if a.shape in ((N_FINGERS, N_JOINTS), (N_FINGERS * N_JOINTS,)):
            return a.reshape(N_FINGERS, N_JOINTS)
        if a.shape in ((N_FINGERS, N_SEGMENTS), (N_FINGERS * N_SEGMENTS,), (N_SEGMENTS,)):
            seg = np.broadcast_to(a.reshape(-1, N_SEGMENTS), (N_FINGERS, N_SEGMENTS))
            return seg @ _S2J_T
        raise MechanicsError(
            f"angle shape={a.shape} must be (3, 15) joints or (3, 3)/(9,)/(3,) segments"
        )

    def _positions(
        self, theta: NDArray[np.float64]
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128]]:
        """Planar chain and contact points as complex numbers X + iY (001 Eq. 15-16).

        :param theta: (3, 15) joint angles [rad].
        :returns: ``(unit, chain, q)``: link directions (3, 15), chain points (3, 16) and contact
            points (3, P).
        """
        angle = np.add.accumulate(theta, axis=1)  # theta_{1,i} of Eq. (16)
        unit = np.exp(1j * angle)
        chain = np.zeros((N_FINGERS, N_JOINTS + 1), dtype=np.complex128)
        np.add.accumulate(self._len * unit, axis=1, out=chain[:, 1:])
        q = chain[:, self._pt_link] + unit[:, self._pt_link] * self._local_pt
        return unit, chain, q

    def near_contact(self, theta_rad: ArrayLike, state: ArrayLike, margin_m: float) -> bool:
        """Whether any contact point is within ``margin_m`` of the sphere surface (or in it).

        The plant integrates with its finer contact substep then (``EGripperPlant.substep_now_s``).

        :param theta_rad: (3, 15) joint angles or segment angles (:meth:`joint_angles`).
        :param state: (n_states,) mechanics state (the slip moves the sphere).
        :param margin_m: distance [m], >= 0.
        :returns: False when no object is mounted.
        """
        if not self.object_mounted:
            return False
        x = np.asarray(state, dtype=np.float64)
        q = self._positions(self.joint_angles(theta_rad))[2]
        dist = np.abs(q - self._centre_planar(float(x[IDX_SLIP])))
        return bool(dist.min() < self.params.sphere_radius_m + float(margin_m))

    def _centre_planar(self, slip_m: float) -> complex:
        return self._axis0 + (self.seat_height_m + slip_m) * self._ez

    def contact_gap_m(self, theta_rad: ArrayLike, slip_m: float = 0.0) -> NDArray[np.float64]:
        """Smallest gap between each segment's inner surface points and the sphere.

        :param theta_rad: (3, 15) joint angles, (3, 3) segment angles [rad], or (3,) segment
            angles applied to every finger (see :meth:`joint_angles`).
        :param slip_m: sphere slip from the seat [m].
        :returns: (3, 3) gap [m] [finger, segment-1]; negative = penetration.
        """
        q = self._positions(self.joint_angles(theta_rad))[2]
        gap = np.abs(q - self._centre_planar(slip_m)) - self.params.sphere_radius_m  # (3, P)
        out = np.full((N_FINGERS, N_SEGMENTS), np.inf)
        seg = JOINT_SEGMENT_INDEX[self._pt_link]
        for s in range(N_SEGMENTS):
            out[:, s] = gap[:, seg == s].min(axis=1)
        return out

    # ------------------------------------------------------------------ main entry
    def evaluate(
        self,
        theta_rad: ArrayLike,
        omega_rad_s: ArrayLike,
        state: ArrayLike,
        pull_force_n: float,
    ) -> MechanicsResult:
        """Contact forces, generalised torques, state derivative and the output quantities.

        :param theta_rad: (3, 15) joint angles [rad], root first, or segment angles (3, 3)
            [finger, segment-1] split equally over their joints (:meth:`joint_angles`).
        :param omega_rad_s: joint (or segment) angular velocities [rad/s], same shape.
        :param state: (n_states,) mechanics state (class docstring).
        :param pull_force_n: cylinder force on the tension line [N] (>= 0 pulls away).
        :returns: :class:`MechanicsResult`.
        """
        theta = self.joint_angles(theta_rad)
        omega = self.joint_angles(omega_rad_s)
        x = np.asarray(state, dtype=np.float64)
        q = self.output_quantities(theta, omega, x, float(pull_force_n))
        torque = q[0]
        slip = q[5]
        return MechanicsResult(
            segment_torque_nm=torque @ SEGMENT_TO_JOINT,
            joint_torque_nm=torque,
            normal_force_n=q[2],
            in_contact=q[3],
            state_derivative=q[1],
            object_position_m=q[4],
            object_slip_m=slip,
            pull_force_n=q[6],
            grip_capacity_n=q[7],
            marker_position_m=q[8],
            fingertip_position_m=q[9],
            rig_phase=self._phase(slip, float(x[IDX_SEPARATED]), float(pull_force_n)),
        )

    def output_quantities(
        self,
        theta: NDArray[np.float64],
        omega: NDArray[np.float64],
        x: NDArray[np.float64],
        pull: float,
    ) -> tuple[Any, ...]:
        """Hot path of the plant's outputs: :meth:`evaluate` without validating the inputs,
        without the segment torques and the rig phase (the plant publishes neither), as a tuple
        (identical numbers).

        :param theta: (3, 15) float64 joint angles [rad], root first. Not validated.
        :param omega: (3, 15) float64 joint rates [rad/s].
        :param x: (n_states,) float64 mechanics state.
        :param pull: cylinder force on the tension line [N].
        :returns: ``(joint_torque_nm (3, 15), state_derivative, normal_force_n (3, 3),
            in_contact (3, 3), object_position_m (3,), object_slip_m, pull_force_n,
            grip_capacity_n, marker_position_m (3, 15, 3) view, fingertip_position_m (3, 3))``,
            fresh arrays (the markers a view of a fresh array).
        """
        torque, deriv, normal, normal_dir, chain, line_force, _ = self._core(theta, omega, x, pull)
        return self.assemble_outputs(torque, deriv, normal, normal_dir, chain, line_force, x)

    def line_force_n(self, x: NDArray[np.float64], pull: float) -> float:
        """The force on the tension line [N] at mechanics state ``x`` (as :meth:`_core`)."""
        phase = self._phase(float(x[IDX_SLIP]), float(x[IDX_SEPARATED]), pull)
        return self._line_force(phase, pull, float(x[IDX_SLIP_VELOCITY]))

    def _line_force(self, phase: RigPhase, pull: float, slip_v: float) -> float:
        if phase is RigPhase.SEPARATED:
            return 0.0
        if phase is RigPhase.FREE:
            # the throttled rod moves with the sphere: the sensor carries the cylinder force less
            # the throttle's damping (negative = the rod holds a sphere nothing else holds)
            return max(pull, 0.0) - self.params.rig_damping_n_s_m * slip_v
        return max(pull, 0.0)

    def assemble_outputs(
        self,
        torque: NDArray[np.float64],
        deriv: NDArray[np.float64] | None,
        normal: NDArray[np.float64] | None,
        normal_dir: NDArray[np.complex128] | None,
        chain: NDArray[np.complex128],
        line_force: float,
        x: NDArray[np.float64],
    ) -> tuple[Any, ...]:
        """:meth:`output_quantities`' tuple from the contact quantities (``normal`` (3, P) and
        ``normal_dir`` (3, P) None without contact, ``chain`` (3, 16)): from :meth:`_core`, or
        from the compiled kernel's ``contact_outputs`` (``EGripperPlant.outputs``)."""
        p = self.params
        slip = float(x[IDX_SLIP])
        if normal is None:
            normal_seg = np.zeros((N_FINGERS, N_SEGMENTS))
            capacity = 0.0
        else:
            normal_seg = normal @ self._pt_segment
            n_ez = normal_dir * self._ez.conjugate()  # n_axial = real, t_axial = -imag
            capacity = float((normal * (p.mu_static * np.abs(n_ez.imag) + n_ez.real)).sum())
            capacity = max(capacity, 0.0)
        palm_xyz = self._base + (chain[:, :, None] * self._frame).real  # (3, 16, 3)
        return (
            torque,
            deriv,
            normal_seg,
            normal_seg > 0.0,
            np.array([0.0, 0.0, self.seat_height_m + slip]),
            slip,
            line_force,
            capacity,
            palm_xyz[:, :N_JOINTS, :],
            palm_xyz[:, N_JOINTS, :].copy(),
        )

    def torques_and_rates(
        self,
        theta_rad: NDArray[np.float64],
        omega_rad_s: NDArray[np.float64],
        state: NDArray[np.float64],
        pull_force_n: float,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Hot path of the plant's derivatives: only what the ODE needs (no output quantities).

        Same physics as :meth:`evaluate` (identical numbers); skips the markers, the fingertips,
        the per-segment normal forces and the grip capacity.

        :param theta_rad: (45,) or (3, 15) joint angles [rad], finger-major, root joint first.
            Not validated.
        :param omega_rad_s: (45,) or (3, 15) joint rates [rad/s].
        :param state: (n_states,) mechanics state.
        :param pull_force_n: cylinder force on the tension line [N].
        :returns: ``(joint_torque_nm (45,), state_derivative (n_states,))``.
        """
        torque, deriv, *_ = self._core(
            theta_rad.reshape(N_FINGERS, N_JOINTS),
            omega_rad_s.reshape(N_FINGERS, N_JOINTS),
            state,
            pull_force_n,
        )
        return torque.reshape(-1), deriv

    def _core(
        self,
        theta: NDArray[np.float64],
        omega: NDArray[np.float64],
        x: NDArray[np.float64],
        pull: float,
    ) -> tuple[Any, ...]:
        """Forces and derivative (the model of the module docstring), shared by both entries.

        :returns: ``(joint_torque (3, 15), state_derivative, normal (3, P) or None,
            normal_dir (3, P) or None, chain (3, 16), line_force, phase)``; ``normal`` is None
            when no contact point penetrates the sphere (all contact forces are then exactly 0).
        """
        p = self.params
        slip = float(x[IDX_SLIP])
        slip_v = float(x[IDX_SLIP_VELOCITY])
        latch = float(x[IDX_SEPARATED])
        bristle = x[IDX_BRISTLE:].reshape(N_FINGERS, self.n_points)
        deriv = np.empty(self.n_states)

        unit, chain, q = self._positions(theta)
        link = self._pt_link
        offset = q - self._centre_planar(slip)
        dist = np.abs(offset)
        pen = p.sphere_radius_m - dist
        touching = pen > 0.0
        if not (self.object_mounted and touching.any()):
            # early out: every normal and friction force is exactly 0 (no penetration)
            torque = np.zeros((N_FINGERS, N_JOINTS))
            finger_axial = 0.0
            normal = normal_dir = None
            np.multiply(bristle, -self._inv_relax, out=deriv[IDX_BRISTLE:].reshape(bristle.shape))
        else:
            rate = np.add.accumulate(omega, axis=1)
            dunit = (1j * rate) * unit  # time derivative of the link directions
            dchain = np.zeros((N_FINGERS, N_JOINTS + 1), dtype=np.complex128)
            np.add.accumulate(self._len * dunit, axis=1, out=dchain[:, 1:])
            v_q = dchain[:, link] + dunit[:, link] * self._local_pt
            normal_dir = offset / np.maximum(dist, 1e-9)  # n: centre -> point; tangent t = i n
            # sphere surface velocity relative to the finger point, in the (n, t) basis
            rel = (slip_v * self._ez - v_q) * normal_dir.conj()
            pen_rate = rel.real
            v_rel = rel.imag
            # normal contact: N = k d + c d_dot, Hunt-Crossley c = k c_hc d saturated at the cap
            spring = p.contact_stiffness_n_m * np.maximum(pen, 0.0)
            damping = np.minimum(p.contact_damping_s_m * spring, p.damping_cap_n_s_m)
            normal = np.maximum(spring + damping * pen_rate, 0.0)
            # friction: elasto-plastic bristle along t, k_t = N / stick, damping saturated
            bristle_dot = self._bristle_rate(bristle, v_rel, touching)
            # the elastic part is bounded by the Coulomb limit mu_static N
            elastic = np.minimum(np.maximum(bristle * self._inv_stick, -p.mu_static), p.mu_static)
            friction = normal * elastic
            friction += (
                np.minimum(p.friction_damping_s_m * normal, p.damping_cap_n_s_m) * bristle_dot
            )
            # force on the finger points: normal pushes out along n, friction along +v_rel (t)
            force = normal_dir * (normal + 1j * friction)
            # generalised torques J^T F (001 Eq. 25): tau_j = sum_{i: link(i) >= j}
            # (q_i - o_j) x F_i on every joint j
            torque = (q.conj() * force).imag @ self._mask
            torque -= (chain[:, :N_JOINTS].conj() * (force @ self._mask)).imag
            # axial resultant on the sphere (reaction of the finger forces)
            finger_axial = -(complex(force.sum()) * self._ez.conjugate()).real
            deriv[IDX_BRISTLE:] = bristle_dot.ravel()

        # sphere + rig
        phase = self._phase(slip, latch, pull)
        line_force = self._line_force(phase, pull, slip_v)
        if phase is RigPhase.FREE:
            palm = 0.0
            if slip < 0.0:
                palm = max(-p.palm_stiffness_n_m * slip - p.palm_damping_n_s_m * slip_v, 0.0)
            accel = (self._weight_n + line_force + finger_axial + palm) / self.sphere_mass_kg
        else:
            if phase is RigPhase.SEPARATED:
                v_cmd = 0.0
            else:
                v_cmd = -p.reseat_speed_m_s * min(max(slip / p.seat_tolerance_m, -1.0), 1.0)
            accel = (v_cmd - slip_v) / p.rig_time_constant_s
        if slip > p.release_slip_m:
            latch_dot = (1.0 - latch) / p.latch_time_constant_s
        elif pull < p.rig_release_force_n and slip < p.seat_tolerance_m:
            latch_dot = -latch / p.latch_time_constant_s
        else:
            latch_dot = 0.0
        deriv[IDX_SLIP] = slip_v
        deriv[IDX_SLIP_VELOCITY] = accel
        deriv[IDX_SEPARATED] = latch_dot
        return torque, deriv, normal, normal_dir, chain, line_force, phase

    def _bristle_rate(
        self,
        bristle: NDArray[np.float64],
        v_rel: NDArray[np.float64],
        touching: NDArray[np.bool_],
    ) -> NDArray[np.float64]:
        """Elasto-plastic bristle rate (Dupont, Hayward, Armstrong, Altpeter 2002).

        ``dz/dt = v (1 - alpha(z, v) z / z_ss(v))`` with ``z_ss = mu(v) d_stick`` (Stribeck
        ``mu(v) = mu_k + (mu_s - mu_k) exp(-(v/v_s)^2)``), ``alpha = 0`` below the breakaway
        deflection ``z_ba = breakaway_ratio mu_k d_stick`` or when unloading, 1 above ``z_ss`` and a
        smooth sine in between. A deflection beyond ``z_ss`` also relaxes (time constant
        ``bristle_relax_time_s``) towards ``z_ss`` without sliding (after a re-contact or a drop of
        ``z_ss``); out of contact the bristle relaxes to 0.

        :param bristle: (3, P) deflections [m].
        :param v_rel: (3, P) tangential sliding velocity of the sphere on the finger [m/s].
        :param touching: (3, P) contact mask.
        :returns: (3, P) deflection rates [m/s].
        """
        p = self.params
        ratio = v_rel / p.stribeck_velocity_m_s
        z_ss = p.stick_displacement_m * (
            p.mu_kinetic + (p.mu_static - p.mu_kinetic) * np.exp(-ratio * ratio)
        )
        z_ba = p.breakaway_ratio * p.mu_kinetic * p.stick_displacement_m
        mag = np.abs(bristle)
        # 0 below z_ba, 1 above z_ss, sine in between (Dupont 2002 Eq. 9)
        phase = np.minimum(np.maximum((mag - 0.5 * (z_ss + z_ba)) / (z_ss - z_ba), -0.5), 0.5)
        alpha = 0.5 + 0.5 * np.sin(np.pi * phase)
        alpha *= bristle * v_rel > 0.0  # unloading / sign reversal: purely elastic
        rate = v_rel * (1.0 - alpha * bristle / z_ss)
        # a deflection beyond z_ss (re-contact with a deflected bristle, Stribeck drop) relaxes to
        # z_ss even without sliding; out of contact the bristle relaxes to 0
        excess = np.maximum(mag - z_ss, 0.0) * np.sign(bristle)
        rate -= excess / p.bristle_relax_time_s
        return np.where(touching, rate, -bristle / p.bristle_relax_time_s)


def predict_first_contact_pressure(
    mechanics: GraspMechanics,
    equilibrium_angle_rad: Callable[[float], ArrayLike],
    pressure_max_pa: float = 150.0e3,
    n_grid: int = 61,
    segments: str = "any",
) -> float:
    """Quasi-static prediction of the gauge pressure at which the free fingers reach the seated
    sphere (001 section 4.3: enveloping grip at about 43 kPa).

    At each pressure the free segment angles solve ``M_p = M_theta`` (001 Eq. 8, 13), supplied by
    ``equilibrium_angle_rad``; contact occurs when the gap of
    :meth:`GraspMechanics.contact_gap_m` reaches 0. ``segments="any"`` is the first touch of any
    segment (the physical first contact); ``segments="all"`` the pressure at which every segment
    of the *free* finger would reach the sphere surface (an envelope indicator: once one segment
    touches, the real finger no longer follows its free equilibrium).

    :param mechanics: the grasp model (geometry, seat).
    :param equilibrium_angle_rad: gauge pressure [Pa] (the same on the 3 segments, as in the
        load test) -> (3,) free segment angles [rad], segment 1 first.
    :param pressure_max_pa: upper end of the search [Pa], (0, 1e6].
    :param n_grid: grid points for bracketing, >= 2.
    :param segments: ``"any"`` or ``"all"``.
    :returns: contact gauge pressure [Pa]; ``nan`` when no contact up to the maximum; 0 when the
        fingers already touch at zero pressure.
    :raises MechanicsError: on a bad argument.
    """
    if segments not in ("any", "all"):
        raise MechanicsError(f"segments={segments!r} must be one of ['any', 'all']")
    if not (math.isfinite(pressure_max_pa) and 0.0 < pressure_max_pa <= 1.0e6):
        raise MechanicsError(f"pressure_max_pa={pressure_max_pa!r} must be in (0, 1e6]")
    if int(n_grid) < 2:
        raise MechanicsError(f"n_grid={n_grid!r} must be in [2, inf)")

    def gap(pressure_pa: float) -> float:
        per_segment = mechanics.contact_gap_m(equilibrium_angle_rad(pressure_pa))[0]
        return float(np.min(per_segment) if segments == "any" else np.max(per_segment))

    pressures = np.linspace(0.0, float(pressure_max_pa), int(n_grid))
    if gap(0.0) <= 0.0:
        return 0.0
    for low, high in zip(pressures[:-1], pressures[1:], strict=True):
        if gap(float(high)) <= 0.0:
            return float(brentq(gap, float(low), float(high), xtol=1.0))
    return float("nan")
