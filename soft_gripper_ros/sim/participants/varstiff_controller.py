"""The grasp controller on the variable-stiffness bench: the same sequencer, its channels.

:class:`~soft_gripper_ros.sim.controller.ControllerParticipant` (autostart, status on change plus
heartbeat, result rows) around the :class:`~soft_gripper_ros.control.sequencer.GraspSequencer`
with the bench's valve channels (``pa``: actuator, ``vac``: particle cavity) and the step kinds
of :mod:`soft_gripper_ros.control.varstiff_steps`. Topics and services mirror the E-Gripper
controller (:mod:`grasp_controller`): ``/grasp/command``, ``/grasp/status``, ``/grasp/result``
(one strict JSON row, SI units), ``/gripper/set_closed``, ``/grasp/cancel``.

Inputs (the previous tick's values: one control period): ``/sensors/pressure/<ch>``,
``/varstiff/joint_states``, ``/varstiff/state``, ``/varstiff/load`` and ``/grasp/command``.
Outputs (when they change): ``/valves/<ch>/set_pressure`` (Float64, Pa gauge; negative on the
vacuum channel), ``/valves/<ch>/directional`` (Bool), ``/rig/module_attached``,
``/rig/container`` (Bool), ``/rig/mass_kg``, ``/rig/probe_moment_nm`` (Float64), status, result.

The sequencer keeps its setpoints per channel of :data:`control.types.CHANNELS` (the
E-Gripper's); :class:`ChannelSequencer` is the same state machine on another bench's channels
(its command diff and its ``vent`` cancel action on those channels, the rig's test loads back to
0), until ``GraspSequencer`` takes a ``channels`` argument itself.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from soft_gripper_ros.control import varstiff_steps
from soft_gripper_ros.control.sequencer import GraspSequencer
from soft_gripper_ros.control.types import Measurements, ValveCommands
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.sim.controller import ControllerOutput, ControllerParticipant
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.bench_sensors import pressure_topic
from soft_gripper_ros.sim.participants.common import RejectionReporter
from soft_gripper_ros.sim.participants.grasp_controller import (
    COMMAND_TOPIC,
    GraspController,
    command_input,
    sequencer_outputs,
)
from soft_gripper_ros.sim.participants.ports import (
    Joints,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
)
from soft_gripper_ros.sim.participants.valve_bank import directional_topic, setpoint_topic
from soft_gripper_ros.sim.participants.varstiff_plant import (
    CONTAINER_TOPIC,
    JOINT_STATES_TOPIC,
    LOAD_TOPIC,
    MASS_TOPIC,
    MODULE_TOPIC,
    PROBE_TOPIC,
    STATE_TOPIC,
)

_AUX_TOPICS: dict[str, tuple[str, PortKind]] = {
    "rig/module_attached": (MODULE_TOPIC, PortKind.FLAG),
    "rig/container": (CONTAINER_TOPIC, PortKind.FLAG),
    "rig/mass_kg": (MASS_TOPIC, PortKind.SCALAR),
    "rig/probe_moment_nm": (PROBE_TOPIC, PortKind.SCALAR),
}
_RIG_LOADS = ("rig/mass_kg", "rig/probe_moment_nm")


class ChannelSequencer(GraspSequencer):
    """:class:`GraspSequencer` on the valve channels ``channels`` (module doc).

    :param sequences: the validated sequences (``load_sequences(..., channels=channels)``).
    :param cancel_action: ``hold`` or ``vent`` (every channel to 0 and vented, test loads off).
    :param channels: the bench's valve channels.
    """

    def __init__(
        self, sequences: Mapping[str, Any], cancel_action: str, channels: Sequence[str]
    ) -> None:
        super().__init__(sequences, cancel_action)
        self.channels = tuple(channels)
        self._setpoint_pa = {ch: None for ch in self.channels}
        self._charge = {ch: None for ch in self.channels}
        self.resend_all()

    def resend_all(self) -> None:
        super().resend_all()
        self._sent_setpoint_pa = {ch: None for ch in self.channels}
        self._sent_charge = {ch: None for ch in self.channels}

    def _apply_cancel_action(self) -> str:
        if self.cancel_action == "vent":
            for ch in self.channels:
                self._setpoint_pa[ch] = 0.0
                self._charge[ch] = False
            for key in _RIG_LOADS:
                if key in self._aux:
                    self._aux[key] = 0.0
            return "vent: every channel vented, test loads off"
        return "hold: setpoints kept"

    def _diff_commands(self) -> ValveCommands:
        setpoints: dict[str, float] = {}
        charges: dict[str, bool] = {}
        for ch in self.channels:
            sp = self._setpoint_pa[ch]
            if sp is not None and sp != self._sent_setpoint_pa[ch]:
                setpoints[ch] = sp
                self._sent_setpoint_pa[ch] = sp
            charge = self._charge[ch]
            if charge is not None and charge != self._sent_charge[ch]:
                charges[ch] = charge
                self._sent_charge[ch] = charge
        aux: dict[str, object] = {}
        for key, value in self._aux.items():
            if key not in self._sent_aux or self._sent_aux[key] != value:
                aux[key] = value
                self._sent_aux[key] = value
        return ValveCommands(setpoints, charges, None, aux)


class _Core(ControllerParticipant):
    """The controller core with the bench's measurements in ``Measurements.aux``."""

    def __init__(self, sequences: Mapping[str, Any], cancel_action: str, channels, *args: Any):
        super().__init__(sequences, cancel_action, *args)
        self.sequencer = ChannelSequencer(sequences, cancel_action, channels)
        self.channel_pressure_pa = {ch: P_ATM_PA for ch in channels}
        self.aux: dict[str, Any] = {}

    def measurements(self, time_s: float) -> Measurements:
        return dataclasses.replace(super().measurements(time_s), aux=dict(self.aux))


class VarStiffController(Participant):
    """Runs the variable-stiffness sequences (config/varstiff_sequences.yaml) on the bench.

    :param sequences: loaded sequences by name (``channels=channels``, with
        :data:`varstiff_steps.VARSTIFF_STEPS`).
    :param cancel_action: ``hold`` or ``vent``.
    :param autostart: sequences run one after the other from tick 0.
    :param status_period_s: status heartbeat period [s].
    :param stop_when_done: ask the clock to end the run when the autostart list is done.
    :param channels: the bench's valve channels (actuator, vacuum).
    """

    default_name = "varstiff_controller"

    def __init__(
        self,
        sequences: Mapping[str, Any],
        cancel_action: str = "vent",
        autostart: Sequence[str] = (),
        status_period_s: float = 0.5,
        stop_when_done: bool = False,
        channels: Sequence[str] = varstiff_steps.CHANNELS,
        diagnostics_every_ticks: int = 100,
    ) -> None:
        self.channels = tuple(channels)
        used: set[str] = set()
        for seq in sequences.values():
            used |= varstiff_steps.step_channels(seq.steps)
        unknown = sorted(used - set(self.channels))
        if unknown:
            raise ValueError(
                f"sequences command channels {unknown}; the bench has {list(self.channels)}"
            )
        self.core = _Core(sequences, cancel_action, self.channels, autostart, status_period_s)
        self.stop_when_done = bool(stop_when_done) and bool(autostart)
        self.last_output: ControllerOutput | None = None
        self.log: list[tuple[str, str]] = []
        self._local_replies: list[Any] = []
        self._logged_terminal: tuple | None = None
        self.fault_cause = ""
        """The latched bench fault ('' = none; this bench has no supervisor yet)."""
        self._tick = TickInfo(0, 0, 0)
        self.reporter = RejectionReporter(self.default_name, diagnostics_every_ticks)
        core = self.core
        self._handlers: dict[str, Any] = {}
        for ch in self.channels:
            self._handlers[pressure_topic(ch)] = lambda m, ch=ch: core.on_pressure(
                ch, m.pressure_pa
            )
        self._handlers[JOINT_STATES_TOPIC] = self._on_joints
        self._handlers[STATE_TOPIC] = lambda m: core.aux.__setitem__("varstiff/state", m.as_dict())
        self._handlers[LOAD_TOPIC] = lambda m: core.aux.__setitem__("varstiff/load", m.as_dict())
        self._handlers[COMMAND_TOPIC] = self._on_command

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        out = [PortSpec(pressure_topic(ch), PortKind.PRESSURE, "Pa abs") for ch in self.channels]
        out.append(PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad", required=True))
        out.append(PortSpec(STATE_TOPIC, PortKind.ARRAY, "", required=True))
        out.append(PortSpec(LOAD_TOPIC, PortKind.ARRAY, ""))
        out.append(command_input())
        return out

    def outputs(self) -> list[PortSpec]:
        out = []
        for ch in self.channels:
            out.append(PortSpec(setpoint_topic(ch), PortKind.SCALAR, "Pa gauge", every_ticks=0))
            out.append(PortSpec(directional_topic(ch), PortKind.FLAG, every_ticks=0))
        for topic, kind in _AUX_TOPICS.values():
            out.append(PortSpec(topic, kind, every_ticks=0))
        out += sequencer_outputs()
        return out

    # the E-Gripper controller's service replies, command checks and abort on a lost participant
    services = GraspController.services
    call_service = GraspController.call_service
    _on_command = GraspController._on_command
    on_participants_lost = GraspController.on_participants_lost
    _report = GraspController._report
    _command_choices = GraspController._command_choices
    autostart_done = GraspController.autostart_done

    def _on_joints(self, m: Joints) -> None:
        self.core.aux["varstiff/angle_rad"] = tuple(m.position)
        self.core.aux["varstiff/velocity_rad_s"] = tuple(m.velocity)

    # -- tick -------------------------------------------------------------------------------
    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        self._tick = tick
        for topic, value in inputs.values:
            self._handlers[topic](value)
        time_s = tick.time_s
        out = self.core.tick(time_s)
        self.last_output = out
        pubs: list[Published] = []
        for ch, value in out.commands.set_pressure_gauge_pa.items():
            pubs.append(Published(setpoint_topic(ch), float(value)))
        for ch, charge in out.commands.directional_charge.items():
            pubs.append(Published(directional_topic(ch), bool(charge)))
        for key, value in out.commands.aux.items():
            topic, kind = _AUX_TOPICS[key]
            cast = {PortKind.FLAG: bool, PortKind.SCALAR: float}[kind]
            pubs.append(Published(topic, cast(value)))
        return pubs + self._report(out, time_s)

    @property
    def wants_stop(self) -> bool:
        return self.stop_when_done and self.core.autostart_done


__all__ = ["ChannelSequencer", "VarStiffController"]
