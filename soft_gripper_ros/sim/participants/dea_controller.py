"""The grasp controller on the DEA bench: the same sequencer, voltage commands out.

It is :class:`~soft_gripper_ros.sim.controller.ControllerParticipant` (autostart, status on
change plus heartbeat, result rows) around the same
:class:`~soft_gripper_ros.control.sequencer.GraspSequencer`; the DEA sequences use the voltage
step kinds of :mod:`soft_gripper_ros.control.voltage_steps`, whose commands and measurements
travel in the sequencer's ``aux`` maps. Topics and services mirror the E-Gripper controller
(:mod:`grasp_controller`): the same ``/grasp/command``, ``/grasp/status``, ``/grasp/result``
(one strict JSON row, SI units), ``/gripper/set_closed`` and ``/grasp/cancel``.

Inputs (the previous tick's values: one control period): ``/hv/<ch>/voltage``,
``/hv/<ch>/current``, ``/hv/state``, ``/dea/joint_states``, ``/dea/tip_displacement``,
``/dea/grasp``, ``/camera/bending`` and ``/grasp/command`` (users publish it). Outputs (when
they change): ``/hv/<ch>/set_voltage`` (Float64, V), ``/hv/arm_command`` (Bool),
``/rig/object`` (String), ``/rig/support`` (Bool), ``/rig/payload_kg`` (Float64, kg),
``/grasp/status``, ``/grasp/result``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from soft_gripper_ros.control import voltage_steps  # noqa: F401 - registers the runners
from soft_gripper_ros.control.types import Measurements
from soft_gripper_ros.sim.controller import ControllerOutput, ControllerParticipant
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import RejectionReporter
from soft_gripper_ros.sim.participants.dea_plant import (
    GRASP_TOPIC,
    JOINT_STATES_TOPIC,
    OBJECT_TOPIC,
    PAYLOAD_TOPIC,
    SUPPORT_TOPIC,
    TIP_TOPIC,
)
from soft_gripper_ros.sim.participants.grasp_controller import (
    COMMAND_TOPIC,
    GraspController,
    command_input,
    sequencer_outputs,
)
from soft_gripper_ros.sim.participants.hv_amplifier import (
    ARM_TOPIC,
    STATE_TOPIC,
    current_topic,
    set_voltage_topic,
    voltage_topic,
)
from soft_gripper_ros.sim.participants.ports import (
    Joints,
    LabelledArray,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
)

CAMERA_TOPIC = "/camera/bending"

_AUX_TOPICS: dict[str, tuple[str, PortKind]] = {
    "hv/arm": (ARM_TOPIC, PortKind.FLAG),
    "rig/object": (OBJECT_TOPIC, PortKind.TEXT),
    "rig/support": (SUPPORT_TOPIC, PortKind.FLAG),
    "rig/payload_kg": (PAYLOAD_TOPIC, PortKind.SCALAR),
}


class _Core(ControllerParticipant):
    """The controller core with the DEA measurements in ``Measurements.aux``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.aux: dict[str, Any] = {}

    def measurements(self, time_s: float) -> Measurements:
        return dataclasses.replace(super().measurements(time_s), aux=dict(self.aux))


class DEAController(Participant):
    """Runs the DEA sequences (config/dea_sequences.yaml) on the bench.

    :param sequences: loaded sequences by name (with :data:`voltage_steps.VOLTAGE_STEPS`).
    :param cancel_action: ``hold`` or ``vent`` (vent also sets every voltage to 0).
    :param autostart: sequences run one after the other from tick 0.
    :param status_period_s: status heartbeat period [s].
    :param stop_when_done: ask the clock to end the run when the autostart list is done.
    :param channels: amplifier channels.
    :param diagnostics_every_ticks: rate limit of the rejected-command statuses on
        ``/diagnostics`` [ticks].

    An amplifier trip while a step that does not check it runs (set_voltage, hold, wait, rig)
    cancels the sequence (FAILED / error naming the tripped channels) and latches like the
    grasp controller's bench faults (``reset`` on ``/grasp/command`` clears it).
    """

    default_name = "dea_controller"

    def __init__(
        self,
        sequences: Mapping[str, object],
        cancel_action: str = "vent",
        autostart: Sequence[str] = (),
        status_period_s: float = 0.5,
        stop_when_done: bool = False,
        channels: Sequence[str] = voltage_steps.DEFAULT_CHANNELS,
        diagnostics_every_ticks: int = 100,
    ) -> None:
        self.channels = tuple(channels)
        used = set()
        for seq in sequences.values():
            used |= voltage_steps.step_channels(seq.steps)  # type: ignore[attr-defined]
        unknown = sorted(used - set(self.channels))
        if unknown:
            raise ValueError(
                f"sequences command amplifier channels {unknown}; the bench has "
                f"{list(self.channels)}"
            )
        self.core = _Core(sequences, cancel_action, autostart, status_period_s)
        self.stop_when_done = bool(stop_when_done) and bool(autostart)
        self.last_output: ControllerOutput | None = None
        self.log: list[tuple[str, str]] = []
        self._local_replies: list[Any] = []
        """Statuses of refused commands / bench faults published at the next tick."""
        self._logged_terminal: tuple | None = None
        self.fault_cause = ""
        """The latched bench fault ('' = none): an amplifier trip while a sequence ran."""
        self._tick = TickInfo(0, 0, 0)
        self._tripped: tuple[str, ...] = ()
        self.reporter = RejectionReporter(self.default_name, diagnostics_every_ticks)
        self._handlers: dict[str, Any] = {}
        aux = self.core.aux
        for ch in self.channels:
            self._handlers[voltage_topic(ch)] = lambda v, ch=ch: aux.__setitem__(
                f"hv/voltage_v/{ch}", float(v)
            )
            self._handlers[current_topic(ch)] = lambda v, ch=ch: aux.__setitem__(
                f"hv/current_a/{ch}", float(v)
            )
        self._handlers[STATE_TOPIC] = self._on_hv_state
        self._handlers[JOINT_STATES_TOPIC] = self._on_joints
        self._handlers[TIP_TOPIC] = lambda m: aux.__setitem__("dea/tip_m", tuple(m.values))
        self._handlers[GRASP_TOPIC] = lambda m: aux.__setitem__("dea/grasp", m.as_dict())
        self._handlers[CAMERA_TOPIC] = self._on_camera
        self._handlers[COMMAND_TOPIC] = self._on_command

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        out = []
        for ch in self.channels:
            out.append(PortSpec(voltage_topic(ch), PortKind.SCALAR, "V"))
            out.append(PortSpec(current_topic(ch), PortKind.SCALAR, "A"))
        out.append(PortSpec(STATE_TOPIC, PortKind.ARRAY, "", required=True))
        out.append(PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad", required=True))
        out.append(PortSpec(TIP_TOPIC, PortKind.ARRAY, "m"))
        out.append(PortSpec(GRASP_TOPIC, PortKind.ARRAY, ""))
        out.append(PortSpec(CAMERA_TOPIC, PortKind.ARRAY, "rad, m", every_ticks=0))
        out.append(command_input())
        return out

    def outputs(self) -> list[PortSpec]:
        out = [
            PortSpec(set_voltage_topic(ch), PortKind.SCALAR, "V", every_ticks=0)
            for ch in self.channels
        ]
        for topic, kind in _AUX_TOPICS.values():
            out.append(PortSpec(topic, kind, every_ticks=0))
        out += sequencer_outputs()
        return out

    # the E-Gripper controller's service replies, command checks and abort on a lost participant
    services = GraspController.services
    call_service = GraspController.call_service
    _on_command = GraspController._on_command
    on_participants_lost = GraspController.on_participants_lost
    _command_choices = GraspController._command_choices

    # -- inputs -----------------------------------------------------------------------------
    def _on_hv_state(self, m: LabelledArray) -> None:
        d = m.as_dict()
        self.core.aux["hv/armed"] = d.get("armed", 0.0) >= 0.5
        self._tripped = tuple(
            k.split(".", 1)[1] for k, v in d.items() if k.startswith("tripped.") and v >= 0.5
        )
        self.core.aux["hv/tripped"] = bool(self._tripped)

    def _on_joints(self, m: Joints) -> None:
        self.core.aux["dea/angle_rad"] = tuple(m.position)
        self.core.aux["dea/velocity_rad_s"] = tuple(m.velocity)

    def _on_camera(self, m: LabelledArray) -> None:
        for name, value in m.as_dict().items():
            key, _, chain = name.partition(".")
            if key == "angle_rad":
                self.core.aux[f"camera/angle_rad/{chain}"] = value
            elif key == "tip_displacement_m":
                self.core.aux[f"camera/tip_m/{chain}"] = value

    # -- tick -------------------------------------------------------------------------------
    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        self._tick = tick
        for topic, value in inputs.values:
            self._handlers[topic](value)
        time_s = tick.time_s
        out = self.core.tick(time_s)
        self.last_output = out
        if self._tripped and self.core.sequencer.running:
            # a step that does not check the amplifier (set_voltage, wait, rig): abort here
            # (the ramp/measure/payload steps fail on their own, voltage_steps._tripped)
            # (every voltage to 0, FAILED/ERROR; the status and commands go out next tick)
            cause = f"HV amplifier tripped on channel(s) {list(self._tripped)} (output dumped)"
            self.fault_cause = cause
            self.core.sequencer.abort(cause, time_s)
            self.log.append(("warn", f"bench fault: {cause}"))
        pubs: list[Published] = []
        for key, value in out.commands.aux.items():
            if key.startswith("voltage_v/"):
                pubs.append(Published(set_voltage_topic(key.split("/", 1)[1]), float(value)))
            else:
                topic, kind = _AUX_TOPICS[key]
                cast = {PortKind.FLAG: bool, PortKind.TEXT: str, PortKind.SCALAR: float}[kind]
                pubs.append(Published(topic, cast(value)))
        pubs.sort(key=lambda p: p.topic)
        return pubs + self._report(out, time_s)

    _report = GraspController._report
    autostart_done = GraspController.autostart_done

    @property
    def wants_stop(self) -> bool:
        return self.stop_when_done and self.core.autostart_done
