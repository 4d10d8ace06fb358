"""The E-Gripper plant as a participant (001_48d883bd2c40a80c.txt): valve drive in, physics out.

Inputs: ``/_bench/valve_drive`` (same tick, from the valve bank) and ``/rig/object_mounted``
(Bool, the loading rig mounts / removes the sphere; the controller's sequence ``rig`` step).
Outputs, stamped with the tick's simulated time, frame ``palm``:

* ``/egripper/joint_states`` (JointState, every tick): the 9 segments ``f<finger>_s<segment>``,
  position = bending angle [rad], velocity [rad/s], effort = moment the segment exerts on the
  object [N m].
* ``/egripper/chamber_pressure`` (Float64MultiArray, Pa abs, labelled; every
  ``state_every_ticks``, ``plant.state_period_s``: the control rate by default, the pneumatic
  state the response and hold-ripple figures are read from).
* every ``truth_every_ticks`` (``plant.truth_period_s``, 25 Hz by default: the frame rate of the
  bench's camera, 001 Sec. 4.1, the rate the real bench observes the fingers at; no instrument
  of the real bench measures these, and the instruments that see positions and the pull sample
  at the control rate): ``/egripper/contact`` (normal force per segment [N], in contact 0/1,
  grip capacity [N], slip [m]), ``/egripper/fingertips`` (PoseArray), ``/egripper/object_pose``
  (PoseStamped: sphere centre), ``/egripper/load_line`` (WrenchStamped: force.z = pull in the
  tension line [N]).
* ``/egripper/markers`` (PoseArray: the 15 joint markers per finger, finger-major; every
  ``markers_every_ticks``).
* ``/_bench/plant_truth`` (same tick, internal): what the bench instruments measure (line
  pressure per channel, finger 0's fingertip, the sphere centre, the line force), encoded and
  decoded here only (:class:`PlantTruth`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from soft_gripper_ros.models.egripper import CHAMBER_NAMES, EGripperParams, PlantOutputs
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.faults import (
    FAULTS_TOPIC,
    NO_FAULTS,
    FaultFeed,
    FaultSet,
    fault_input,
)
from soft_gripper_ros.sim.participants.ports import (
    ForceSample,
    Joints,
    LabelledArray,
    Points,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.participants.valve_bank import drive_input
from soft_gripper_ros.sim.plant import PlantParticipant

SEGMENT_NAMES = CHAMBER_NAMES[:9]
RIG_TOPIC = "/rig/object_mounted"
TRUTH_TOPIC = "/_bench/plant_truth"
CONTACT_LABELS = (
    tuple(f"normal_force_n.{n}" for n in SEGMENT_NAMES)
    + tuple(f"in_contact.{n}" for n in SEGMENT_NAMES)
    + ("grip_capacity_n", "object_slip_m")
)


@dataclass(frozen=True)
class PlantTruth:
    """What the instruments see, one value per tick (the ``/_bench/plant_truth`` payload).

    :param line_pressure_pa: absolute line pressure per channel [Pa].
    :param fingertip_m: finger 0's fingertip in the palm frame [m], (3,).
    :param object_m: the sphere centre in the palm frame [m], (3,) (nan when none is mounted).
    :param pull_force_n: force in the tension line [N].
    """

    line_pressure_pa: dict[str, float]
    fingertip_m: tuple[float, float, float]
    object_m: tuple[float, float, float]
    pull_force_n: float

    def wire(self) -> PlantTruth:
        return self

    def to_array(self) -> LabelledArray:
        names = [f"line_pressure_pa.{ch}" for ch in self.line_pressure_pa]
        values = list(self.line_pressure_pa.values())
        names += ["fingertip_m.x", "fingertip_m.y", "fingertip_m.z"]
        values += list(self.fingertip_m)
        names += ["object_m.x", "object_m.y", "object_m.z", "pull_force_n"]
        values += [*self.object_m, self.pull_force_n]
        return LabelledArray(tuple(names), tuple(float(v) for v in values))

    @staticmethod
    def from_array(array: LabelledArray) -> PlantTruth:
        d = array.as_dict()
        line = {n.split(".", 1)[1]: v for n, v in d.items() if n.startswith("line_pressure_pa.")}
        return PlantTruth(
            line,
            (d["fingertip_m.x"], d["fingertip_m.y"], d["fingertip_m.z"]),
            (d["object_m.x"], d["object_m.y"], d["object_m.z"]),
            d["pull_force_n"],
        )


class EGripperPlantParticipant(Participant):
    """The E-Gripper plant on the bench.

    :param params: physical parameters (model + calibration).
    :param chamber_channels: valve channel of each chamber (10, chamber order).
    :param state_every_ticks: period of ``chamber_pressure`` [ticks].
    :param markers_every_ticks: period of ``markers`` [ticks].
    :param truth_every_ticks: period of ``contact``, ``fingertips``, ``object_pose`` and
        ``load_line`` [ticks].
    :param frame_id: frame of positions and wrenches.
    :param fault_input: read the injected faults (``/_bench/faults``, the last set holds):
        ``chamber_leak`` opens a leak orifice on the chamber
        (:meth:`~soft_gripper_ros.models.egripper.EGripperPlant.set_leak_area_m2`, clipped to
        the chamber's inlet area). False: the port is not declared and nothing changes.
    """

    default_name = "egripper_plant"

    def __init__(
        self,
        params: EGripperParams,
        chamber_channels: Sequence[str],
        state_every_ticks: int = 1,
        markers_every_ticks: int = 5,
        frame_id: str = "palm",
        fault_input: bool = False,
        truth_every_ticks: int = 1,
    ) -> None:
        self.core = PlantParticipant(params, chamber_channels)
        # warm up: the first step loads (or compiles) the plant's kernel; do it now, before the
        # node reports ready, not inside the first tick; reset() restores the initial state
        self.core.plant.step(1e-3)
        self.core.plant.reset()
        self.frame_id = frame_id
        self._state_every = int(state_every_ticks)
        self._markers_every = int(markers_every_ticks)
        self._truth_every = int(truth_every_ticks)
        self.last_outputs: PlantOutputs | None = None
        self._last_drives: dict | None = None
        self._fault_input = bool(fault_input)
        self._faults: FaultSet = NO_FAULTS
        self._fault_feed = FaultFeed()
        self.log: list[tuple[str, str]] = []
        """(level, line) for the host to log."""
        # per channel, the chamber indices whose mean is its line pressure (PlantParticipant)
        self._line_members = tuple(
            (ch, tuple(int(i) for i in idx))
            for ch, idx in self.core._members.items()  # noqa: SLF001 - built once
        )

    def _apply_faults(self, faults: FaultSet) -> None:
        """Leak areas per chamber from the active ``chamber_leak`` faults."""
        self._faults = faults
        plant = self.core.plant
        inlet = plant._inlet_area_m2  # noqa: SLF001 - the bound set_leak_area_m2 checks
        areas = np.zeros(len(CHAMBER_NAMES))
        for f in faults.of("chamber_leak"):
            if f.target in CHAMBER_NAMES:
                i = CHAMBER_NAMES.index(f.target)
                areas[i] = 1e-6 * float(f.param("area_mm2"))
                if areas[i] > inlet[i]:
                    self.log.append(
                        (
                            "warn",
                            f"chamber_leak on {f.target}: area {areas[i]:.3g} m^2 clipped to "
                            f"the chamber's inlet area {inlet[i]:.3g} m^2",
                        )
                    )
                    areas[i] = inlet[i]
            else:
                self.log.append(("warn", f"chamber_leak: unknown chamber {f.target!r}"))
        if not np.array_equal(areas, plant.leak_area_m2):
            plant.set_leak_area_m2(areas)

    def inputs(self) -> list[PortSpec]:
        return [
            drive_input(),
            PortSpec(
                RIG_TOPIC,
                PortKind.FLAG,
                description="loading rig: true mounts the sphere, false removes it",
                every_ticks=0,
            ),
        ] + ([fault_input()] if self._fault_input else [])

    def outputs(self) -> list[PortSpec]:
        s, m, g = self._state_every, self._markers_every, self._truth_every
        return [
            PortSpec("/egripper/joint_states", PortKind.JOINTS, "rad, rad/s, N m", "segments"),
            PortSpec("/egripper/chamber_pressure", PortKind.ARRAY, "Pa abs", every_ticks=s),
            PortSpec("/egripper/contact", PortKind.ARRAY, "N, 0/1, N, m", every_ticks=g),
            PortSpec("/egripper/fingertips", PortKind.POINTS, "m", every_ticks=g),
            PortSpec("/egripper/object_pose", PortKind.POINT, "m", "sphere centre", every_ticks=g),
            PortSpec(
                "/egripper/load_line",
                PortKind.FORCE,
                "N",
                "pull in the tension line",
                every_ticks=g,
            ),
            PortSpec("/egripper/markers", PortKind.POINTS, "m", "joint markers", every_ticks=m),
            PortSpec(
                TRUTH_TOPIC,
                PortKind.ARRAY,
                description="instrument truth",
                timing=Timing.SAME_TICK,
                value_type=PlantTruth,
            ),
        ]

    def _line_pressure_pa(self, chamber_pa: list[float]) -> dict[str, float]:
        """Absolute line pressure per channel: mean of its chambers [Pa]. Bit for bit
        ``PlantParticipant.line_pressure_pa`` (numpy's mean of < 8 values: the sum in index
        order, divided by the count), without a numpy reduction per channel."""
        out = {}
        for ch, members in self._line_members:
            total = 0.0
            first = True
            for i in members:
                if first:
                    total = chamber_pa[i]
                    first = False
                else:
                    total += chamber_pa[i]
            out[ch] = total / len(members)
        return out

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        schedule = []
        if self._fault_input:
            faults = self._fault_feed.at_tick(tick, inputs)
            if faults != self._faults:
                self._apply_faults(faults)
        for topic, value in inputs.values:
            if topic == RIG_TOPIC:
                self.core.plant.set_object_mounted(bool(value))
            elif topic == FAULTS_TOPIC:
                pass
            else:
                schedule = value.segments
        core = self.core
        for duration_s, drives in schedule:
            if drives != self._last_drives:  # same objects when unchanged: cheap comparison
                core.apply_drives(drives)
                self._last_drives = drives
            if tick.index > 0 and duration_s > 0.0:
                core.plant.step(duration_s)
        out = core.plant.outputs()
        self.last_outputs = out
        stamp, frame, k = tick.stamp_ns, self.frame_id, tick.index
        # python floats straight from tolist() (the same values as float(v) per element)
        chamber_pa = out.chamber_pressure_pa.tolist()
        tips = out.fingertip_position_m.tolist()
        obj = out.object_position_m.tolist()
        pull = float(out.pull_force_n)
        truth = PlantTruth(self._line_pressure_pa(chamber_pa), tuple(tips[0]), tuple(obj), pull)
        pubs = [
            Published(
                "/egripper/joint_states",
                Joints(
                    stamp,
                    frame,
                    SEGMENT_NAMES,
                    tuple(out.segment_angle_rad.ravel().tolist()),
                    tuple(out.segment_velocity_rad_s.ravel().tolist()),
                    tuple(out.segment_moment_nm.ravel().tolist()),
                ),
            ),
            Published(TRUTH_TOPIC, truth),
        ]
        if k % self._state_every == 0:
            pubs.append(
                Published(
                    "/egripper/chamber_pressure", LabelledArray(CHAMBER_NAMES, tuple(chamber_pa))
                )
            )
        if k % self._truth_every == 0:
            pubs += [
                Published("/egripper/fingertips", Points(stamp, frame, tuple(map(tuple, tips)))),
                Published("/egripper/object_pose", Points(stamp, frame, (tuple(obj),))),
                Published("/egripper/load_line", ForceSample(stamp, frame, pull)),
            ]
            pubs.append(
                Published(
                    "/egripper/contact",
                    LabelledArray(
                        CONTACT_LABELS,
                        (
                            *out.normal_force_n.ravel().tolist(),
                            *out.in_contact.ravel().astype(float).tolist(),
                            float(out.grip_capacity_n),
                            float(out.object_slip_m),
                        ),
                    ),
                )
            )
        if k % self._markers_every == 0:
            markers = np.asarray(out.marker_position_m, dtype=np.float64).reshape(-1, 3)
            pubs.append(
                Published(
                    "/egripper/markers", Points(stamp, frame, tuple(map(tuple, markers.tolist())))
                )
            )
        return pubs
