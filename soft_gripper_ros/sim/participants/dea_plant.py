"""The 3-finger DEA gripper plant as a participant (000_8ebb97c6a9db4847.txt): voltage in, physics
out, with a contact and holding model of a grasped object.

Inputs: ``/_bench/hv_drive`` (same tick, from the HV amplifier: the voltage across each finger
over the tick), ``/rig/object`` (String: an object of the object table, or ``none``),
``/rig/support`` (Bool: the object rests on the rig's support), ``/rig/payload_kg`` (Float64:
mass hung on the object). Outputs, stamped with the tick's time, frame ``palm`` (z up, fingers
hang along -z):

* ``/dea/joint_states`` (JointState): fingers ``f0, f1, f2``: position = bending angle [rad],
  velocity [rad/s], effort = moment the finger presses on the object with [N m];
* ``/dea/tip_displacement`` (Float64MultiArray, m): delta = 35 mm tan(theta) per finger;
* ``/dea/state`` (Float64MultiArray): per finger voltage, field, breakdown strength,
  capacitance, section length, wrinkled, broken down;
* ``/dea/breakdown`` (Float64MultiArray, on a new breakdown only): ``broken.<f>``,
  ``breakdown_time_s.<f>``;
* ``/dea/fingertips`` (PoseArray), ``/dea/object_pose`` (PoseStamped: the object's centre; nan
  when none), ``/dea/grasp`` (Float64MultiArray: ``normal_force_n.<f>``, ``in_contact.<f>``,
  ``capacity_n`` (friction limit), ``weight_n``, ``held``, ``object_z_m``, ``object_mass_kg``,
  ``payload_kg``, ``slip_m``, ``support``);
* ``/_bench/markers`` (same tick, PoseArray): 3 markers per finger (root, end of the
  electroded section, fingertip), finger-major, what the camera images;
* ``/_bench/dea_load`` (next tick): capacitance, leakage, breakdown per finger for the amplifier.

Contact and holding model (assumptions; none of it is in 000 beyond the objects and sizes):

* The object is rigid, centred on the gripper axis, and is touched by the fingertips only (000:
  "grab objects with its fingertip"); its horizontal half-width ``half_width_m`` at the fingertip
  height is the cube's half side, the cylinder's or sphere's radius (the 55 mm balloon is
  treated as rigid too: its compliance is not modelled). The finger roots are moved to
  ``half_width_m + mount_gap_m`` from the axis for each object (000 Sec. 3.3: "the position of
  three soft fingers are flexibly adjusted"); ``mount_gap_m`` is the fingertip gap at 0 V.
* A fingertip is a unilateral constraint: when its radial position reaches the object's face the
  bending angle is projected back onto the contact angle (every ``integration.substep_s``; the
  angular velocity into the object is removed: a perfectly inelastic touch). The section's
  length and the membrane's viscous stretches stay free. The normal force is the generalised
  bending force the blocked finger exerts, N = Q_theta / (d r_tip / d theta) (virtual work of the
  fingertip force over the constrained coordinate), the moment Q_theta being reported as the
  joint effort.
* Holding: Coulomb friction at the three fingertips, capacity mu (N_0 + N_1 + N_2) against the
  weight (object + payload) g. With the support removed the object is held while the weight is
  below the capacity; above it, it slides down with kinetic friction mu N (same mu) and counts as
  dropped once it has slid by its half-width below the fingertips (it then lies on the rig,
  ``floor_drop_m`` below).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.models.dea_plant import N_FINGERS, STATES_PER_FINGER, DEAGripperPlant
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.hv_amplifier import (
    DRIVE_TOPIC,
    LOAD_TOPIC,
    VoltageSchedule,
)
from soft_gripper_ros.sim.participants.ports import (
    Joints,
    LabelledArray,
    Points,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)

FINGERS: tuple[str, ...] = tuple(f"f{i}" for i in range(N_FINGERS))
MARKERS_TOPIC = "/_bench/markers"
OBJECT_TOPIC = "/rig/object"
SUPPORT_TOPIC = "/rig/support"
PAYLOAD_TOPIC = "/rig/payload_kg"
JOINT_STATES_TOPIC = "/dea/joint_states"
TIP_TOPIC = "/dea/tip_displacement"
GRASP_TOPIC = "/dea/grasp"
NO_OBJECT = "none"
G_M_S2 = 9.80665
MARKERS_PER_FINGER = 3


@dataclass(frozen=True)
class GraspObject:
    """A test object of 000 Fig. 15 (see the module doc for the assumptions).

    :param name: its name on ``/rig/object``.
    :param half_width_m: half-width at the fingertips [m] (cube half side, radius).
    :param mass_kg: its mass [kg].
    :param friction: Coulomb coefficient fingertip / object [-].
    :param mount_gap_m: fingertip gap at 0 V (the roots are moved to half_width + gap) [m].
    """

    name: str
    half_width_m: float
    mass_kg: float
    friction: float
    mount_gap_m: float

    @staticmethod
    def from_dict(name: str, d: Mapping[str, Any]) -> GraspObject:
        allowed = {"half_width_m", "mass_kg", "friction", "mount_gap_m", "source", "note"}
        unknown = sorted(set(d) - allowed)
        if unknown:
            raise ValueError(
                f"objects.{name}.{unknown[0]} is an unknown key; allowed: "
                f"{sorted(allowed - {'source', 'note'})}"
            )
        out = GraspObject(
            name,
            float(d["half_width_m"]),
            float(d["mass_kg"]),
            float(d.get("friction", 0.8)),
            float(d.get("mount_gap_m", 0.0015)),
        )
        for key, lo, hi in (
            ("half_width_m", 1e-4, 0.2),
            ("mass_kg", 0.0, 1.0),
            ("friction", 0.0, 5.0),
            ("mount_gap_m", 0.0, 0.05),
        ):
            v = getattr(out, key)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"objects.{name}.{key}={v} must be in [{lo}, {hi}]")
        return out


class DEAPlantParticipant(Participant):
    """The DEA gripper plant on the bench.

    :param plant: the dynamics (:class:`DEAGripperPlant`).
    :param objects: the object table by name.
    :param state_every_ticks: period of ``/dea/state`` [ticks].
    :param floor_drop_m: how far below the fingertips a dropped object lies [m].
    :param frame_id: frame of positions.
    """

    default_name = "dea_plant"

    def __init__(
        self,
        plant: DEAGripperPlant,
        objects: Mapping[str, GraspObject],
        state_every_ticks: int = 1,
        floor_drop_m: float = 0.05,
        frame_id: str = "palm",
    ) -> None:
        self.plant = plant
        self.objects = dict(objects)
        self.frame_id = frame_id
        self._state_every = int(state_every_ticks)
        self.floor_drop_m = float(floor_drop_m)
        p = plant.params
        self._yc = plant.section._yc  # noqa: SLF001 - the section's electrode lever (dea.py)
        self._l_d = plant.inertia.distal_length_m
        self._palm_r = p.palm_radius_m
        az = np.radians(p.finger_azimuth_deg)
        self._radial = np.stack([np.cos(az), np.sin(az), np.zeros(N_FINGERS)], axis=1)
        self._substep = p.substep_s
        self._short_g = p.short_conductance_s
        self.object: GraspObject | None = None
        self.support = True
        self.payload_kg = 0.0
        self.object_z_m = math.nan
        self.object_v_m_s = 0.0
        self.reference_z_m = math.nan
        self.dropped = False
        self.normal_force_n = np.zeros(N_FINGERS)
        self.contact_moment_nm = np.zeros(N_FINGERS)
        self.in_contact = np.zeros(N_FINGERS, dtype=bool)
        self._reported_broken = np.zeros(N_FINGERS, dtype=bool)
        self.rejections: list[tuple[int, str, str]] = []
        """(tick, topic, reason) of every rejected rig command (the node logs them)."""

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                DRIVE_TOPIC,
                PortKind.ARRAY,
                "V",
                "voltage per finger over the tick",
                timing=Timing.SAME_TICK,
                required=True,
                value_type=VoltageSchedule,
            ),
            PortSpec(
                OBJECT_TOPIC,
                PortKind.TEXT,
                "",
                "object on the rig ('none' = empty)",
                every_ticks=0,
                external=True,
            ),
            PortSpec(
                SUPPORT_TOPIC,
                PortKind.FLAG,
                "",
                "object rests on the rig's support",
                every_ticks=0,
                external=True,
            ),
            PortSpec(
                PAYLOAD_TOPIC,
                PortKind.SCALAR,
                "kg",
                "mass hung on the object",
                every_ticks=0,
                external=True,
            ),
        ]

    def outputs(self) -> list[PortSpec]:
        s = self._state_every
        return [
            PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad, rad/s, N m", "finger bending"),
            PortSpec(TIP_TOPIC, PortKind.ARRAY, "m", "tip displacement 35 mm tan(theta)"),
            PortSpec("/dea/state", PortKind.ARRAY, "V, V/m, F, m, 0/1", every_ticks=s),
            PortSpec("/dea/breakdown", PortKind.ARRAY, "0/1, s", "new breakdowns", every_ticks=0),
            PortSpec("/dea/fingertips", PortKind.POINTS, "m"),
            PortSpec("/dea/object_pose", PortKind.POINT, "m", "object centre (nan: none)"),
            PortSpec(GRASP_TOPIC, PortKind.ARRAY, "N, 0/1, kg, m", "contact and holding"),
            PortSpec(
                MARKERS_TOPIC,
                PortKind.POINTS,
                "m",
                "finger markers (internal)",
                timing=Timing.SAME_TICK,
            ),
            PortSpec(LOAD_TOPIC, PortKind.ARRAY, "F, S, 0/1", "electrical load (internal)"),
        ]

    # -- geometry ---------------------------------------------------------------------------
    def mount_radius_m(self) -> float:
        """Radius of the finger roots [m] (moved per object, module doc)."""
        if self.object is None:
            return self._palm_r
        return self.object.half_width_m + self.object.mount_gap_m

    def _arc(self, s: float, th: float) -> tuple[float, float]:
        """(inward, down) of the end of the electroded section from the root [m]."""
        if abs(th) < 1e-9:
            return 0.5 * s * th, s
        return s * (1.0 - math.cos(th)) / th, s * math.sin(th) / th

    def _tip(self, s: float, th: float) -> tuple[float, float]:
        """(inward, down) of the fingertip from the root [m]."""
        i, d = self._arc(s, th)
        return i + self._l_d * math.sin(th), d + self._l_d * math.cos(th)

    def _points(self, x: np.ndarray) -> np.ndarray:
        """Markers (3 fingers x [root, section end, tip], 3) in the palm frame."""
        f = x.reshape(N_FINGERS, STATES_PER_FINGER)
        r = self.mount_radius_m()
        out = np.zeros((N_FINGERS, MARKERS_PER_FINGER, 3))
        for i in range(N_FINGERS):
            s, th = float(f[i, 0]), float(f[i, 1])
            root = r * self._radial[i]
            out[i, 0] = root
            for j, (inward, down) in ((1, self._arc(s, th)), (2, self._tip(s, th))):
                out[i, j] = root - inward * self._radial[i]
                out[i, j, 2] -= down
        return out

    def rest_tip_z_m(self) -> float:
        """Fingertip height at rest [m] (where the rig puts an object's centre)."""
        return -self._tip(self.plant.rest_length_m, 0.0)[1]

    # -- contact ----------------------------------------------------------------------------
    def _tip_slope(self, s: float, th: float) -> float:
        """d(inward of the tip) / d theta [m/rad]."""
        if abs(th) < 1e-6:
            arc = 0.5 * s
        else:
            arc = s * (math.sin(th) / th - (1.0 - math.cos(th)) / (th * th))
        return arc + self._l_d * math.cos(th)

    def _contact_angle(self, s: float, th: float, gap_room: float) -> float:
        """The angle in [0, th] at which the tip's inward travel equals ``gap_room`` (Newton
        from ``th``; the inward travel is smooth and increasing there)."""
        x = th
        for _ in range(20):
            slope = self._tip_slope(s, x)
            if slope <= 1e-12:
                break
            step = (self._tip(s, x)[0] - gap_room) / slope
            x = min(th, max(0.0, x - step))
            if abs(step) < 1e-13:
                break
        return x

    def _project(self) -> None:
        """Apply the fingertip constraints after a substep (module doc)."""
        obj = self.object
        self.in_contact[:] = False
        self.normal_force_n[:] = 0.0
        self.contact_moment_nm[:] = 0.0
        if obj is None or self.dropped:
            return
        x = self.plant.state
        f = x.reshape(N_FINGERS, STATES_PER_FINGER)
        room = obj.mount_gap_m  # inward travel of a tip until it touches
        u = self.plant.voltage_v
        changed = False
        for i in range(N_FINGERS):
            s, th = float(f[i, 0]), float(f[i, 1])
            inward, down = self._tip(s, th)
            if abs(-down - self.object_z_m) > obj.half_width_m or inward < room - 1e-12:
                continue
            if inward > room:
                th = self._contact_angle(s, th, room)
                f[i, 1] = th
                changed = True
            if f[i, 3] > 0.0:
                f[i, 3] = 0.0
                changed = True
            q_t = self.plant.section.generalized_forces_scalar(
                s, th, float(u[i]), float(f[i, 4]), float(f[i, 5])
            )[1]
            if q_t > 0.0:
                lever = self._tip_slope(s, th)
                self.in_contact[i] = True
                self.contact_moment_nm[i] = q_t
                self.normal_force_n[i] = q_t / lever if lever > 1e-9 else 0.0
        if changed:
            self.plant.set_state(x)

    def _hold(self, h: float) -> None:
        """Vertical motion of the object over ``h`` [s] (module doc)."""
        obj = self.object
        if obj is None or self.dropped:
            return
        if self.support:
            self.object_v_m_s = 0.0
            return
        mass = obj.mass_kg + self.payload_kg
        friction = obj.friction * float(np.sum(self.normal_force_n))
        weight = mass * G_M_S2
        if self.object_v_m_s <= 0.0 and weight <= friction:
            self.object_v_m_s = 0.0
            return
        accel = G_M_S2 - (friction / mass if mass > 0 else 0.0)
        self.object_v_m_s = max(0.0, self.object_v_m_s + accel * h)
        self.object_z_m -= self.object_v_m_s * h
        tips = self._points(self.plant.state)[:, 2, 2]
        if self.object_z_m < float(np.mean(tips)) - obj.half_width_m:
            self.dropped = True
            self.object_z_m = float(np.mean(tips)) - self.floor_drop_m
            self.object_v_m_s = 0.0

    # -- rig --------------------------------------------------------------------------------
    def _rig(self, tick: TickInfo, topic: str, value: Any) -> None:
        if topic == OBJECT_TOPIC:
            name = str(value).strip()
            if name == NO_OBJECT:
                self.object = None
                self.object_z_m = math.nan
            elif name in self.objects:
                self.object = self.objects[name]
                self.object_z_m = self.rest_tip_z_m()
                self.reference_z_m = self.object_z_m
                self.dropped = False
                self.payload_kg = 0.0
                self.object_v_m_s = 0.0
            else:
                self.rejections.append(
                    (
                        tick.index,
                        topic,
                        f"{topic}={name!r} must be one of {sorted(self.objects) + [NO_OBJECT]}",
                    )
                )
        elif topic == SUPPORT_TOPIC:
            self.support = bool(value)
            if self.support and self.object is not None:  # the rig puts it back in place
                self.object_z_m = self.rest_tip_z_m()
                self.dropped = False
                self.object_v_m_s = 0.0
        else:
            v = float(value)
            if math.isfinite(v) and 0.0 <= v <= 1.0:
                self.payload_kg = v
            else:
                self.rejections.append((tick.index, topic, f"{topic}={v!r} must be in [0, 1] kg"))

    # -- tick -------------------------------------------------------------------------------
    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        schedule: list[tuple[float, tuple[float, ...]]] = []
        for topic, value in inputs.values:
            if topic == DRIVE_TOPIC:
                schedule = value.segments
            else:
                self._rig(tick, topic, value)
        for duration_s, volts in schedule:
            self.plant.set_voltage(np.asarray(volts, dtype=np.float64))
            if tick.index == 0 or duration_s <= 0.0:
                continue
            n = max(1, math.ceil(duration_s / self._substep - 1e-9))
            h = duration_s / n
            for _ in range(n):
                self.plant.step(h)
                self._project()
                self._hold(h)
        if tick.index == 0:
            self._project()
        return self._publish(tick)

    def _publish(self, tick: TickInfo) -> list[Published]:
        out = self.plant.outputs()
        stamp, frame = tick.stamp_ns, self.frame_id
        x = self.plant.state.reshape(N_FINGERS, STATES_PER_FINGER)
        markers = self._points(self.plant.state)
        broken = out.broken_down
        pubs = [
            Published(
                JOINT_STATES_TOPIC,
                Joints(
                    stamp,
                    frame,
                    FINGERS,
                    tuple(out.bending_angle_rad.tolist()),
                    tuple(x[:, 3].tolist()),
                    tuple(self.contact_moment_nm.tolist()),
                ),
            ),
            Published(TIP_TOPIC, LabelledArray(FINGERS, tuple(out.tip_displacement_m.tolist()))),
            Published("/dea/fingertips", Points.of(stamp, frame, markers[:, 2, :])),
        ]
        obj = self.object
        centre = (0.0, 0.0, self.object_z_m) if obj is not None else (math.nan,) * 3
        pubs.append(Published("/dea/object_pose", Points.of(stamp, frame, centre)))
        mass = obj.mass_kg if obj is not None else 0.0
        capacity = obj.friction * float(np.sum(self.normal_force_n)) if obj is not None else 0.0
        weight = (mass + self.payload_kg) * G_M_S2 if obj is not None else 0.0
        held = obj is not None and not self.dropped and (self.support or weight <= capacity)
        names = (
            *(f"normal_force_n.{f}" for f in FINGERS),
            *(f"in_contact.{f}" for f in FINGERS),
            "capacity_n",
            "weight_n",
            "held",
            "object_z_m",
            "object_mass_kg",
            "payload_kg",
            "slip_m",
            "support",
        )
        slip = self.reference_z_m - self.object_z_m if obj is not None else math.nan
        values = (
            *self.normal_force_n.tolist(),
            *self.in_contact.astype(float).tolist(),
            capacity,
            weight,
            float(held),
            self.object_z_m,
            mass,
            self.payload_kg,
            slip,
            float(self.support),
        )
        pubs.append(Published(GRASP_TOPIC, LabelledArray(names, tuple(float(v) for v in values))))
        pubs.append(Published(MARKERS_TOPIC, Points.of(stamp, frame, markers.reshape(-1, 3))))
        load_names, load_values = [], []
        for i, f in enumerate(FINGERS):
            load_names += [
                f"capacitance_f.{f}",
                f"leakage_s.{f}",
                f"broken.{f}",
                f"breakdown_time_s.{f}",
            ]
            load_values += [
                float(out.capacitance_f[i]),
                self._short_g if broken[i] else 0.0,
                float(broken[i]),
                float(out.breakdown_time_s[i]),
            ]
        pubs.append(Published(LOAD_TOPIC, LabelledArray(tuple(load_names), tuple(load_values))))
        if tick.index % self._state_every == 0:
            names, values = [], []
            for i, f in enumerate(FINGERS):
                for key, arr in (
                    ("voltage_v", out.voltage_v),
                    ("field_v_m", out.field_v_m),
                    ("breakdown_strength_v_m", out.breakdown_strength_v_m),
                    ("capacitance_f", out.capacitance_f),
                    ("section_length_m", out.section_length_m),
                    ("wrinkled", out.wrinkled),
                    ("broken_down", out.broken_down),
                ):
                    names.append(f"{key}.{f}")
                    values.append(float(arr[i]))
            pubs.append(Published("/dea/state", LabelledArray(tuple(names), tuple(values))))
        new = broken & ~self._reported_broken
        if np.any(new):
            self._reported_broken = broken.copy()
            names = tuple(f"broken.{f}" for f in FINGERS) + tuple(
                f"breakdown_time_s.{f}" for f in FINGERS
            )
            values = tuple(float(b) for b in broken) + tuple(float(t) for t in out.breakdown_time_s)
            pubs.append(Published("/dea/breakdown", LabelledArray(names, values)))
        return pubs


def objects_from_config(section: Mapping[str, Any]) -> dict[str, GraspObject]:
    """The object table (``objects:`` of the DEA bench config)."""
    return {str(n): GraspObject.from_dict(str(n), d) for n, d in section.items()}
