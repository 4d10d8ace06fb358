"""The grasp controller as a participant: measurements in, valve commands, status, results out.

Inputs: ``/sensors/pressure/<ch>``, ``/sensors/laser/<name>``, ``/sensors/tension``,
``/egripper/joint_states`` (the previous tick's samples: one control period, a sampled-data
controller) and ``/grasp/command`` (String: a sequence name or ``cancel``; users publish it).
Outputs (when they change): ``/valves/<ch>/set_pressure`` (Float64, Pa gauge),
``/valves/<ch>/directional`` (Bool), ``/rig/object_mounted`` (Bool), ``/grasp/status``
(DiagnosticStatus on every change and every ``status_period_s``), ``/grasp/result`` (String: one
strict JSON result row; a failed measurement's nan ``value`` is ``null``).

Services, the plain interface of real soft-gripper drivers: ``/gripper/set_closed``
(std_srvs/SetBool: true runs the sequence ``close``, false ``open``) and ``/grasp/cancel``
(std_srvs/Trigger). A call queues the command exactly as a ``/grasp/command`` message from a user
(applied at the next tick, answered on ``/grasp/status``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from soft_gripper_ros.control.outcomes import Outcome, Phase, ResultRow, Status
from soft_gripper_ros.control.sequencer import CANCEL_COMMAND
from soft_gripper_ros.control.supervision import (
    PressureSupervisor,
    SupervisionParams,
    supervision_params,
)
from soft_gripper_ros.control.types import CHANNELS, LASERS, SEGMENT_NAMES
from soft_gripper_ros.sim.controller import ControllerOutput, ControllerParticipant
from soft_gripper_ros.sim.participants.base import Participant, ServiceReply, TickInfo
from soft_gripper_ros.sim.participants.bench_sensors import (
    TENSION_TOPIC,
    laser_topic,
    pressure_topic,
)
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, RejectionReporter
from soft_gripper_ros.sim.participants.egripper_plant import RIG_TOPIC
from soft_gripper_ros.sim.participants.ports import (
    Diagnostics,
    Joints,
    PortKind,
    PortSpec,
    Published,
    ServiceSpec,
    StatusEntry,
    TickInputs,
)
from soft_gripper_ros.sim.participants.valve_bank import directional_topic, setpoint_topic

MAX_COMMAND_CHARS = 256
"""Longest accepted /grasp/command text; longer ones are rejected with a bounded echo."""
COMMAND_TOPIC = "/grasp/command"
STATUS_TOPIC = "/grasp/status"
RESULT_TOPIC = "/grasp/result"
JOINT_STATES_TOPIC = "/egripper/joint_states"
SET_CLOSED_SERVICE = "/gripper/set_closed"
CANCEL_SERVICE = "/grasp/cancel"
CLOSE_SEQUENCE = "close"
OPEN_SEQUENCE = "open"
RESET_COMMAND = "reset"
"""Clears a latched bench fault (``/grasp/command``); new sequences are refused until then."""


def status_entry(status: Status, time_s: float, autostart_done: bool) -> StatusEntry:
    """The ``/grasp/status`` message of a status."""
    if status.phase in (Phase.FAILED,) or status.outcome in (Outcome.ERROR, Outcome.TIMEOUT):
        level = 2
    elif status.outcome in (Outcome.REJECTED, Outcome.CANCELED, Outcome.PREEMPTED):
        level = 1
    else:
        level = 0
    values = (
        ("sequence", status.sequence),
        ("phase", status.phase.value),
        ("outcome", status.outcome.value),
        ("step_index", str(status.step_index)),
        ("step_count", str(status.step_count)),
        ("step_name", status.step_name),
        ("progress", f"{status.progress:.4f}"),
        ("elapsed_s", f"{status.elapsed_s:.4f}"),
        ("time_s", f"{time_s:.4f}"),
        ("autostart_done", "true" if autostart_done else "false"),
    )
    return StatusEntry(level, "grasp_controller", status.message, "soft_gripper_ros", values)


def _finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (nan, inf) replaced by None, recursively."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def result_to_json(row: ResultRow) -> str:
    """One result row as strict JSON (the ``/grasp/result`` payload; nan/inf -> null)."""
    return json.dumps(
        _finite_or_none(
            {
                "sequence": row.sequence,
                "quantity": row.quantity,
                "condition": dict(row.condition),
                "value": row.value,
                "unit": row.unit,
                "time_s": row.time_s,
                "note": row.note,
            }
        ),
        allow_nan=False,
    )


def command_input() -> PortSpec:
    """``/grasp/command`` of every gripper's controller: users may publish it too."""
    return PortSpec(
        COMMAND_TOPIC,
        PortKind.TEXT,
        description="a sequence name or 'cancel'",
        every_ticks=0,
        external=True,
    )


def sequencer_outputs() -> list[PortSpec]:
    """Status, result and the rejections' diagnostics of every gripper's controller."""
    return [
        PortSpec(STATUS_TOPIC, PortKind.STATUS, every_ticks=0),
        PortSpec(RESULT_TOPIC, PortKind.TEXT, "JSON", every_ticks=0),
        PortSpec(DIAGNOSTICS_TOPIC, PortKind.DIAGNOSTICS, "", "rejected commands", every_ticks=0),
    ]


class GraspController(Participant):
    """Runs grasp sequences (config/sequences.yaml) on the bench.

    :param sequences: loaded sequences by name.
    :param cancel_action: ``hold`` or ``vent``.
    :param autostart: sequences run one after the other from tick 0.
    :param status_period_s: status heartbeat period [s].
    :param stop_when_done: ask the clock to end the run when the autostart list is done.
    :param channels: valve channels.
    :param supervision: bench-fault checks (``controller.supervision`` of the bench config,
        :class:`~soft_gripper_ros.control.supervision.SupervisionParams`; None = none). On a
        fault (no pressure rise, pressure above the command, lost sensor) the controller
        aborts (the expected pressure is the last command each valve accepted, the
        controller's own or a user's on the valve's topic): the running sequence is cancelled, every channel vented (setpoint 0,
        directional vent), ``/grasp/status`` reports FAILED/ERROR with the cause, and the
        fault latches (new sequences refused) until ``reset`` on ``/grasp/command``.
    :param diagnostics_every_ticks: rate limit of the rejected-command statuses on
        ``/diagnostics`` (at most one per period, with the count of the burst) [ticks].
    :param valve_max_setpoint_pa: per channel, the largest setpoint its valve accepts [Pa
        gauge] (the bench config's valves; a user's setpoint above it is rejected by the valve
        and ignored by the supervision); None = no bound.
    """

    default_name = "grasp_controller"

    def __init__(
        self,
        sequences: Mapping[str, object],
        cancel_action: str = "hold",
        autostart: Sequence[str] = (),
        status_period_s: float = 0.5,
        stop_when_done: bool = False,
        channels: Sequence[str] = CHANNELS,
        supervision: SupervisionParams | Mapping[str, Any] | None = None,
        diagnostics_every_ticks: int = 100,
        valve_max_setpoint_pa: Mapping[str, float] | None = None,
    ) -> None:
        self.core = ControllerParticipant(sequences, cancel_action, autostart, status_period_s)
        self.channels = tuple(channels)
        params = supervision_params(supervision)
        self.supervisor = (
            None
            if params is None
            else PressureSupervisor(params, self.channels, valve_max_setpoint_pa)
        )
        self.fault_cause = ""
        """The latched bench fault ('' = none)."""
        self._now_s = 0.0
        self._tick = TickInfo(0, 0, 0)
        self.reporter = RejectionReporter(self.default_name, diagnostics_every_ticks)
        self.stop_when_done = bool(stop_when_done) and bool(autostart)
        self.last_output: ControllerOutput | None = None
        self.log: list[tuple[str, str]] = []
        self._local_replies: list[Status] = []
        self._logged_terminal: tuple | None = None
        """(level, line) for the host to log; the host drains it."""
        self._joint_order: tuple[tuple[str, ...], list[int]] | None = None
        """(joint names, index of each of SEGMENT_NAMES in them) of the last joint state."""
        self._handlers: dict[str, Any] = {}
        for ch in self.channels:
            self._handlers[pressure_topic(ch)] = lambda m, ch=ch: self._on_pressure(ch, m)
        for name in LASERS:
            self._handlers[laser_topic(name)] = lambda m, n=name: self.core.on_laser(
                n, m.range_m, m.stamp_ns * 1e-9
            )
        self._handlers[TENSION_TOPIC] = lambda m: self.core.on_tension(m.force_z_n)
        self._handlers[JOINT_STATES_TOPIC] = self._on_joint_state
        self._handlers[COMMAND_TOPIC] = self._on_command
        sup = self.supervisor
        if sup is not None:  # what the valves were told, by anyone (supervision.observed)
            for ch in self.channels:
                self._handlers[setpoint_topic(ch)] = lambda v, ch=ch: sup.observed(
                    ch, setpoint_gauge_pa=v
                )
                self._handlers[directional_topic(ch)] = lambda v, ch=ch: sup.observed(ch, charge=v)

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        out = [PortSpec(pressure_topic(ch), PortKind.PRESSURE, "Pa abs") for ch in self.channels]
        out += [PortSpec(laser_topic(n), PortKind.RANGE, "m") for n in LASERS]
        out.append(PortSpec(TENSION_TOPIC, PortKind.FORCE, "N", required=True))
        out.append(PortSpec(JOINT_STATES_TOPIC, PortKind.JOINTS, "rad", required=True))
        out.append(command_input())
        if self.supervisor is not None:
            # the valves' commands as the valve bank receives them: this controller's own and
            # the users' it republishes (not external here: one participant republishes them)
            for ch in self.channels:
                out.append(PortSpec(setpoint_topic(ch), PortKind.SCALAR, "Pa gauge", every_ticks=0))
                out.append(PortSpec(directional_topic(ch), PortKind.FLAG, every_ticks=0))
        return out

    def outputs(self) -> list[PortSpec]:
        out = []
        for ch in self.channels:
            out.append(PortSpec(setpoint_topic(ch), PortKind.SCALAR, "Pa gauge", every_ticks=0))
            out.append(PortSpec(directional_topic(ch), PortKind.FLAG, every_ticks=0))
        out.append(PortSpec(RIG_TOPIC, PortKind.FLAG, every_ticks=0))
        out += sequencer_outputs()
        return out

    def services(self) -> list[ServiceSpec]:
        return [
            ServiceSpec(SET_CLOSED_SERVICE, "set_bool", "true runs 'close', false runs 'open'"),
            ServiceSpec(CANCEL_SERVICE, "trigger", "the 'cancel' command"),
        ]

    def _command_choices(self) -> str:
        """What ``/grasp/command`` accepts (the ``allowed`` of a rejection)."""
        names = [*self.core.sequencer.sequence_names, CANCEL_COMMAND, RESET_COMMAND]
        return (
            "{" + ", ".join(names) + "}"
            + f" (printable, at most {MAX_COMMAND_CHARS} characters)"
        )  # fmt: skip

    # -- inputs -----------------------------------------------------------------------------
    def _on_pressure(self, channel: str, msg: Any) -> None:
        self.core.on_pressure(channel, msg.pressure_pa)
        if self.supervisor is not None:
            self.supervisor.sample(channel, self._now_s, msg.pressure_pa)

    def _on_joint_state(self, msg: Joints) -> None:
        names = msg.names
        cached = self._joint_order
        if cached is not None and cached[0] == names:  # the plant sends the same names
            order = cached[1]
        else:
            index = {n: i for i, n in enumerate(names)}
            order = [index[n] for n in SEGMENT_NAMES if n in index]
            if len(order) != len(SEGMENT_NAMES):
                self.log.append(("warn", f"joint_states names {list(names)} lack {SEGMENT_NAMES}"))
                return
            self._joint_order = (tuple(names), order)
        n = len(order)
        self.core.on_joint_state(
            [msg.position[i] for i in order],
            [msg.velocity[i] for i in order] if msg.velocity else [0.0] * n,
            [msg.effort[i] for i in order] if msg.effort else [0.0] * n,
            msg.stamp_ns * 1e-9,
        )

    def _on_command(self, text: str) -> None:
        shown = text if len(text) <= MAX_COMMAND_CHARS else text[:MAX_COMMAND_CHARS] + "..."
        if len(text) > MAX_COMMAND_CHARS or "\x00" in text or not text.isprintable():
            why = (
                f"command of {len(text)} characters (at most {MAX_COMMAND_CHARS})"
                if len(text) > MAX_COMMAND_CHARS
                else "command with non-printable characters (e.g. NUL)"
            )
            msg = f"rejected {why}: {shown!r}; send a sequence name or 'cancel'"
            self.log.append(("warn", msg))
            self._local_replies.append(
                Status(
                    sequence=shown[:64],
                    phase=Phase.IDLE,
                    outcome=Outcome.REJECTED,
                    message=msg,
                )
            )
            return
        if text.strip() == RESET_COMMAND:
            msg = (
                f"reset: bench fault cleared ({self.fault_cause})"
                if self.fault_cause
                else "reset: no bench fault latched"
            )
            self.fault_cause = ""
            if self.supervisor is not None:
                self.supervisor.reset()
            self.core.sequencer.show_idle(RESET_COMMAND, msg)
            self.log.append(("info", msg))
            self._local_replies.append(
                Status(sequence=RESET_COMMAND, phase=Phase.IDLE, message=msg)
            )
            return
        if self.fault_cause and text.strip() != CANCEL_COMMAND:
            msg = (
                f"rejected {text.strip()[:64]!r}: bench fault latched ({self.fault_cause}); "
                f"send {RESET_COMMAND!r} once fixed"
            )
            self.log.append(("warn", msg))
            self._local_replies.append(
                Status(
                    sequence=text.strip()[:64],
                    phase=Phase.IDLE,
                    outcome=Outcome.REJECTED,
                    message=msg,
                )
            )
            return
        self.log.append(("info", f"command {text!r}"))
        self.core.on_command(text)

    def on_participants_lost(self, nodes: Sequence[str]) -> list[Published]:
        """Abort: a bench participant stopped; cancel the running sequence (the valve bank
        vents on its own) and say which participants were lost."""
        if list(nodes) == ["sim_clock"]:
            msg = "bench fault: sim_clock silent (no tick within clock_timeout_s); bench in safe state"
        else:
            msg = f"bench fault: participants {list(nodes)} stopped acknowledging (sim_clock)"
        self.log.append(("warn", msg))
        if self.core.sequencer.running:
            self.core.on_command("cancel")
        status = Status(
            sequence=self.core.sequencer.status.sequence,
            phase=Phase.FAILED,
            outcome=Outcome.ERROR,
            message=msg,
        )
        # published now (the host sends what this returns): without ticks there is no next step
        return [
            Published(
                STATUS_TOPIC,
                # the DEA controller keeps no tick time of its own
                status_entry(status, getattr(self, "_now_s", 0.0), self.core.autostart_done),
            )
        ]

    def call_service(self, name: str, request: Any) -> ServiceReply:
        if name == SET_CLOSED_SERVICE:
            seq = CLOSE_SEQUENCE if request else OPEN_SEQUENCE
            call = f"{SET_CLOSED_SERVICE} {'true' if request else 'false'}"
            known = self.core.sequencer.sequence_names
            if seq not in known:
                return ServiceReply(
                    False,
                    f"{call}: sequence {seq!r} is not loaded (loaded: "
                    f"[{', '.join(known) or 'none'}]); nothing queued",
                )
            return ServiceReply(
                True,
                f"queued sequence {seq!r}; it runs from the next tick (progress on {STATUS_TOPIC})",
                ((COMMAND_TOPIC, seq),),
            )
        if name == CANCEL_SERVICE:
            running = self.core.sequencer.running
            return ServiceReply(
                True,
                f"queued {CANCEL_COMMAND!r}; applied at the next tick (cancel_action "
                f"{self.core.sequencer.cancel_action}; outcome on {STATUS_TOPIC}"
                + ("" if running else ", rejected there if nothing runs then")
                + ")",
                ((COMMAND_TOPIC, CANCEL_COMMAND),),
            )
        return super().call_service(name, request)

    # -- tick -------------------------------------------------------------------------------
    def _abort(self, cause: str, time_s: float) -> None:
        """A bench fault: latch, vent every channel and end the running sequence FAILED/ERROR
        naming the cause (``GraspSequencer.abort``; published with this tick's status)."""
        self.fault_cause = cause
        self.log.append(("warn", f"bench fault: {cause}; every channel vented"))
        status = self.core.sequencer.abort(cause, time_s)
        if self.supervisor is not None:
            self.supervisor.reset(vented=True)
        if not self.core.sequencer.running and status is not self.core.sequencer.status:
            self._local_replies.append(status)  # nothing ran: a reply names the fault

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        self._tick = tick
        self._now_s = time_s = tick.time_s
        for topic, value in inputs.values:
            self._handlers[topic](value)
        sup = self.supervisor
        if sup is not None and not self.fault_cause:
            cause = sup.check(time_s)
            if cause is not None:
                self._abort(cause, time_s)
        out = self.core.tick(time_s)
        self.last_output = out
        pubs: list[Published] = []
        for ch, value in out.commands.set_pressure_gauge_pa.items():
            pubs.append(Published(setpoint_topic(ch), float(value)))
        for ch, charge in out.commands.directional_charge.items():
            pubs.append(Published(directional_topic(ch), bool(charge)))
        if sup is not None:
            for p in pubs:
                ch = p.topic.split("/")[2]
                if p.topic.endswith("/set_pressure"):
                    sup.command(ch, setpoint_gauge_pa=p.value)
                else:
                    sup.command(ch, charge=p.value)
        if out.commands.object_mounted is not None:
            pubs.append(Published(RIG_TOPIC, bool(out.commands.object_mounted)))
        return pubs + self._report(out, time_s)

    def _report(self, out: ControllerOutput, time_s: float) -> list[Published]:
        """Result rows, replies to refused commands and the status of one tick (shared with
        the DEA controller)."""
        pubs = []
        for row in out.new_results:
            pubs.append(Published(RESULT_TOPIC, result_to_json(row)))
            self.log.append(
                ("info", f"result {row.quantity} {row.condition} = {row.value:.6g} {row.unit}")
            )
        done = self.core.autostart_done
        for reply in out.replies:  # the local replies were logged where they were made
            self.log.append(("warn", reply.message))
        replies, self._local_replies = [*self._local_replies, *out.replies], []
        for reply in replies:
            pubs.append(Published(STATUS_TOPIC, status_entry(reply, time_s, done)))
            if reply.outcome == Outcome.REJECTED:
                self.reporter.reject(
                    COMMAND_TOPIC, reply.sequence, self._command_choices(), reply.message
                )
        if out.status is not None:
            pubs.append(Published(STATUS_TOPIC, status_entry(out.status, time_s, done)))
            if out.status.phase.terminal and out.status.event_key != self._logged_terminal:
                self._logged_terminal = out.status.event_key  # once, not every heartbeat
                self.log.append(
                    (
                        "info",
                        f"{out.status.sequence}: {out.status.phase.value} "
                        f"({out.status.outcome.value}) {out.status.message}",
                    )
                )
        rejected = self.reporter.due(self._tick.index)
        if rejected:
            pubs.append(Published(DIAGNOSTICS_TOPIC, Diagnostics(self._tick.stamp_ns, rejected)))
        return pubs

    @property
    def autostart_done(self) -> bool:
        """True once every autostart sequence ended."""
        return self.core.autostart_done

    @property
    def wants_stop(self) -> bool:
        return self.stop_when_done and self.core.autostart_done
