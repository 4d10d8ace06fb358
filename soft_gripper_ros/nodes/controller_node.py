"""``grasp_controller``: runs grasp sequences (config/sequences.yaml) on the bench.

Subscribes (counted lockstep inputs): ``/sensors/pressure/<ch>`` (FluidPressure, Pa abs),
``/sensors/laser/<name>`` (Range, m), ``/sensors/tension`` (WrenchStamped, N),
``/egripper/joint_states`` (JointState), and ``/grasp/command`` (String: a sequence name or
``cancel``; reliable volatile so ``ros2 topic pub`` works). Publishes ``/valves/<ch>/set_pressure``
(Float64, Pa gauge), ``/valves/<ch>/directional`` (Bool, true = charge),
``/rig/object_mounted`` (Bool: the loading rig mounts / removes the sphere), ``/grasp/status``
(DiagnosticStatus on every change and every ``status_period_s``) and ``/grasp/result`` (String,
one strict JSON result row per message: a failed measurement's nan ``value`` is ``null``).

Services (the plain boolean interface of real soft-gripper drivers, so the bench can be swapped
for hardware): ``/gripper/set_closed`` (``std_srvs/SetBool``: true starts the sequence ``close``,
false starts ``open``) and ``/grasp/cancel`` (``std_srvs/Trigger``: the ``cancel`` command). A
service call is a ``/grasp/command`` message by another route: the callback pushes the command
text as a std_msgs/String into the lockstep inbox as an external ``/grasp/command`` message
(:meth:`LockstepParticipant.inject_external`), so it is applied at the next tick, logged and
answered on ``/grasp/status`` exactly like a ``ros2 topic pub`` command (a new sequence preempts
the running one; ``cancel`` with nothing running is REJECTED on ``/grasp/status``). The response
only says the command was queued (``success=True``, naming the sequence and that it runs from the
next tick); ``success=False`` when ``close``/``open`` is not a loaded sequence (a user's
``sequences_file`` without it: nothing is queued). Nothing is published on ``/grasp/command``, so
a bag holds no ``/grasp/command`` message for a service command, only its effects (valve
commands, ``/grasp/status``, ``/grasp/result``).
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_msgs.msg import Bool, Float64, String
from std_srvs.srv import SetBool, Trigger

from soft_gripper_ros.control.outcomes import Outcome, Phase, ResultRow, Status
from soft_gripper_ros.control.sequencer import CANCEL_COMMAND
from soft_gripper_ros.control.sequences import load_sequences
from soft_gripper_ros.control.types import CHANNELS, LASERS, SEGMENT_NAMES
from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS, LockstepParticipant
from soft_gripper_ros.nodes.params import ParamSpec, declare_and_read, participant_param
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.sim.controller import ControllerParticipant

COMMAND_TOPIC = "/grasp/command"
STATUS_TOPIC = "/grasp/status"
RESULT_TOPIC = "/grasp/result"
RIG_TOPIC = "/rig/object_mounted"
SET_CLOSED_SERVICE = "/gripper/set_closed"
"""std_srvs/SetBool: true runs :data:`CLOSE_SEQUENCE`, false :data:`OPEN_SEQUENCE`."""
CANCEL_SERVICE = "/grasp/cancel"
"""std_srvs/Trigger: the ``cancel`` command."""
CLOSE_SEQUENCE = "close"
OPEN_SEQUENCE = "open"

PARAMS = [
    participant_param("grasp_controller"),
    ParamSpec(
        "sequences_file", "sequences.yaml", "Sequence definitions (file name in config/ or a path)."
    ),
    ParamSpec(
        "cancel_action",
        "hold",
        "What `cancel` does: hold the setpoints or vent all.",
        choices=("hold", "vent"),
    ),
    ParamSpec(
        "autostart", [], "Sequences to run one after the other from tick 0.", kind="string_array"
    ),
    ParamSpec(
        "status_period_s",
        0.5,
        "Status heartbeat period in simulated time [s].",
        low=0.001,
        high=3600.0,
    ),
]


def status_to_msg(status: Status, time_s: float, autostart_done: bool) -> DiagnosticStatus:
    """The ``/grasp/status`` message of a status."""
    if status.phase in (Phase.FAILED,) or status.outcome in (Outcome.ERROR, Outcome.TIMEOUT):
        level = DiagnosticStatus.ERROR
    elif status.outcome in (Outcome.REJECTED, Outcome.CANCELED, Outcome.PREEMPTED):
        level = DiagnosticStatus.WARN
    else:
        level = DiagnosticStatus.OK
    values = {
        "sequence": status.sequence,
        "phase": status.phase.value,
        "outcome": status.outcome.value,
        "step_index": str(status.step_index),
        "step_count": str(status.step_count),
        "step_name": status.step_name,
        "progress": f"{status.progress:.4f}",
        "elapsed_s": f"{status.elapsed_s:.4f}",
        "time_s": f"{time_s:.4f}",
        "autostart_done": "true" if autostart_done else "false",
    }
    return DiagnosticStatus(
        level=level,
        name="grasp_controller",
        message=status.message,
        hardware_id="soft_gripper_ros",
        values=[KeyValue(key=k, value=v) for k, v in values.items()],
    )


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
    """One result row as strict JSON (the ``/grasp/result`` payload).

    Non-finite floats (a failed measurement's nan ``value``) are written as ``null``; never
    ``NaN``/``Infinity``, which strict JSON parsers reject.
    """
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


class GraspControllerNode(Node):
    """Thin adapter around :class:`ControllerParticipant`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("grasp_controller", **kwargs)
        p = declare_and_read(self, PARAMS)
        sequences = load_sequences(config_path(p["sequences_file"]))
        self.core = ControllerParticipant(
            sequences, p["cancel_action"], p["autostart"], p["status_period_s"]
        )
        self.lock = LockstepParticipant(
            self,
            p["participant_name"],
            self._on_tick,
            required_inputs=["/egripper/joint_states", "/sensors/tension"],
        )
        self._handlers = {}
        for ch in CHANNELS:
            t = self.lock.subscribe(FluidPressure, f"/sensors/pressure/{ch}")
            self._handlers[t] = lambda m, ch=ch: self.core.on_pressure(ch, m.fluid_pressure)
        for name in LASERS:
            t = self.lock.subscribe(Range, f"/sensors/laser/{name}")
            self._handlers[t] = lambda m, name=name: self.core.on_laser(name, m.range)
        t = self.lock.subscribe(WrenchStamped, "/sensors/tension")
        self._handlers[t] = lambda m: self.core.on_tension(m.wrench.force.z)
        t = self.lock.subscribe(JointState, "/egripper/joint_states")
        self._handlers[t] = self._on_joint_state
        t = self.lock.subscribe(String, COMMAND_TOPIC, COMMAND_QOS, external=True)
        self._handlers[t] = self._on_command
        self._sequences_file = p["sequences_file"]
        self.create_service(SetBool, SET_CLOSED_SERVICE, self._on_set_closed)
        self.create_service(Trigger, CANCEL_SERVICE, self._on_cancel)
        self._setpoint_pub = {
            ch: self.lock.publisher(Float64, f"/valves/{ch}/set_pressure") for ch in CHANNELS
        }
        self._directional_pub = {
            ch: self.lock.publisher(Bool, f"/valves/{ch}/directional") for ch in CHANNELS
        }
        self._rig_pub = self.lock.publisher(Bool, RIG_TOPIC)
        self._status_pub = self.lock.publisher(DiagnosticStatus, STATUS_TOPIC)
        self._result_pub = self.lock.publisher(String, RESULT_TOPIC)
        self.get_logger().info(
            f"sequences: {sorted(sequences)}; autostart {p['autostart']}; send a name on "
            f"{COMMAND_TOPIC} to start one (or call {SET_CLOSED_SERVICE} / {CANCEL_SERVICE})"
        )

    def _on_joint_state(self, msg: JointState) -> None:
        index = {n: i for i, n in enumerate(msg.name)}
        order = [index[n] for n in SEGMENT_NAMES if n in index]
        if len(order) != len(SEGMENT_NAMES):
            self.get_logger().warn(f"joint_states names {list(msg.name)} lack {SEGMENT_NAMES}")
            return
        self.core.on_joint_state(
            [msg.position[i] for i in order],
            [msg.velocity[i] for i in order] if msg.velocity else [0.0] * len(order),
            [msg.effort[i] for i in order] if msg.effort else [0.0] * len(order),
        )

    def _on_command(self, msg: String) -> None:
        self.get_logger().info(f"command {msg.data!r}")
        self.core.on_command(msg.data)

    def _queue_command(self, text: str) -> None:
        """Queue ``text`` exactly as an external ``/grasp/command`` message (next tick)."""
        self.lock.inject_external(COMMAND_TOPIC, String(data=text))

    def _on_set_closed(self, request: SetBool.Request, response: SetBool.Response):
        """``/gripper/set_closed``: true queues ``close``, false queues ``open``."""
        name = CLOSE_SEQUENCE if request.data else OPEN_SEQUENCE
        call = f"{SET_CLOSED_SERVICE} {'true' if request.data else 'false'}"
        known = self.core.sequencer.sequence_names
        if name not in known:
            response.success = False
            response.message = (
                f"{call}: sequence {name!r} is not loaded (sequences_file "
                f"{self._sequences_file!r} has [{', '.join(known) or 'none'}]); nothing queued"
            )
            self.get_logger().warning(response.message)
            return response
        self._queue_command(name)
        response.success = True
        response.message = (
            f"queued sequence {name!r}; it runs from the next tick (progress on {STATUS_TOPIC})"
        )
        self.get_logger().info(f"{call}: {response.message}")
        return response

    def _on_cancel(self, request: Trigger.Request, response: Trigger.Response):
        """``/grasp/cancel``: queues the ``cancel`` command."""
        self._queue_command(CANCEL_COMMAND)
        response.success = True
        response.message = (
            f"queued {CANCEL_COMMAND!r}; applied at the next tick (cancel_action "
            f"{self.core.sequencer.cancel_action}; outcome on {STATUS_TOPIC}"
            + ("" if self.core.sequencer.running else ", rejected there if nothing runs then")
            + ")"
        )
        self.get_logger().info(f"{CANCEL_SERVICE}: {response.message}")
        return response

    def _on_tick(self, tick, delivered) -> None:
        for topic, msg in delivered:
            self._handlers[topic](msg)
        time_s = tick.stamp_ns * 1e-9
        out = self.core.tick(time_s)
        for ch, value in out.commands.set_pressure_gauge_pa.items():
            self._setpoint_pub[ch].publish(Float64(data=float(value)))
        for ch, charge in out.commands.directional_charge.items():
            self._directional_pub[ch].publish(Bool(data=bool(charge)))
        if out.commands.object_mounted is not None:
            self._rig_pub.publish(Bool(data=bool(out.commands.object_mounted)))
        for row in out.new_results:
            self._result_pub.publish(String(data=result_to_json(row)))
            self.get_logger().info(
                f"result {row.quantity} {row.condition} = {row.value:.6g} {row.unit}"
            )
        for reply in out.replies:
            self.get_logger().warn(f"{reply.message}")
            self._status_pub.publish(status_to_msg(reply, time_s, self.core.autostart_done))
        if out.status is not None:
            self._status_pub.publish(status_to_msg(out.status, time_s, self.core.autostart_done))
            if out.status.phase.terminal and out.status.event_key != getattr(self, "_last", None):
                self.get_logger().info(
                    f"{out.status.sequence}: {out.status.phase.value} ({out.status.outcome.value})"
                    f" {out.status.message}"
                )
            self._last = out.status.event_key


def main(args: list[str] | None = None) -> int:
    """Console script ``grasp_controller``."""
    # SingleThreadedExecutor: /grasp/command needs MessageInfo (see LockstepParticipant)
    return run_node(GraspControllerNode, args, executor="single")


if __name__ == "__main__":
    sys.exit(main())
