"""The generic node that hosts any participant: ports in, ports out, lockstep.

:class:`ParticipantNode` reads nothing but the participant's declarations
(:meth:`~soft_gripper_ros.sim.participants.base.Participant.inputs`, ``outputs``,
``services``): it subscribes every input (counted; ``external`` inputs also take users'
messages, delivered at the next tick), publishes every output through counted publishers,
creates the services, and at every tick decodes the delivered messages, steps the participant
and publishes what it returned. Every executable of the bench (``valve_bank``,
``egripper_plant``, ``bench_sensors``, ``grasp_controller``) is this node around one participant;
``bench_all`` puts several of them in one process on one executor (ROS 2 composition).

QoS: outputs RELIABLE + TRANSIENT_LOCAL, depth 1000 (the strongest offer: every subscriber
matches, a late reader still gets tick 0); counted inputs the same; external inputs RELIABLE +
VOLATILE so a plain ``ros2 topic pub`` (volatile) matches.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.node import Node

from soft_gripper_ros.nodes.codecs import CODECS
from soft_gripper_ros.nodes.lockstep_ros import (
    COMMAND_QOS,
    EXTERNAL_SUFFIX,
    LOCKSTEP_QOS,
    LockstepParticipant,
    users_node,
)
from soft_gripper_ros.sim.lockstep.barrier import Tick
from soft_gripper_ros.sim.participants.base import (
    Participant,
    ServiceReply,
    TickInfo,
    step_period,
)
from soft_gripper_ros.sim.participants.ports import (
    EXTERNAL_QUEUE,
    PortKind,
    TickInputs,
    Timing,
    external_policy,
)


class ParticipantNode(Node):
    """A ROS node around one participant.

    :param participant: the participant (its ports decide every subscription and publisher).
    :param node_name: ROS node name (default the participant's ``default_name``).
    :param participant_name: name in the sim_clock's ``participants`` list (default node name).
    :param kwargs: passed to :class:`rclpy.node.Node` (e.g. ``context``).
    """

    def __init__(
        self,
        participant: Participant | Callable[[Node], Participant],
        node_name: str | None = None,
        participant_name: str | None = None,
        **kwargs: Any,
    ) -> None:
        if not isinstance(participant, Participant):
            # a factory: it declares and reads the node's parameters, then builds the participant
            super().__init__(node_name or "participant", **kwargs)
            participant = participant(self)
        else:
            super().__init__(node_name or participant.default_name, **kwargs)
        self.participant = participant
        pname = participant_name or self.get_name()
        if self.has_parameter("participant_name"):
            pname = participant_name or str(self.get_parameter("participant_name").value)
        self._prev_ns = 0
        required = [s.topic for s in participant.inputs() if s.required]
        self.lock = LockstepParticipant(
            self,
            pname,
            self._on_tick,
            required_inputs=required,
            stop_check=lambda: participant.wants_stop,
            on_lost=self._on_lost,
            on_clock_lost=self._on_clock_lost,
            step_every_ticks=step_period(participant, pname),
        )
        self._decode: dict[str, Callable[[Any], Any]] = {}
        self._specs = {s.topic: s for s in participant.inputs()}
        self.message_info_nodes: list[Node] = []
        """Nodes whose callbacks take MessageInfo (run_node drains their subscriptions by direct
        takes; this node runs on the EventsExecutor)."""
        if any(s.external for s in participant.inputs()):
            ext = users_node(self)
            self.lock.external_node = ext
            self.message_info_nodes.append(ext)
        for spec in participant.inputs():
            codec = CODECS[spec.kind]
            topic = self.lock.subscribe(
                codec.msg_type,
                spec.topic,
                COMMAND_QOS if spec.external else LOCKSTEP_QOS,
                external=spec.external,
                same_tick=spec.timing is Timing.SAME_TICK,
            )
            decode = codec.decode
            if spec.value_type is not None:
                decode = lambda m, d=codec.decode, t=spec.value_type: t.from_array(d(m))  # noqa: E731
            self._decode[topic] = decode
        self._port_pubs = {}
        self._same_outputs = frozenset(
            s.topic for s in participant.outputs() if s.timing is Timing.SAME_TICK
        )
        self._encode: dict[str, Callable[[Any], Any]] = {}
        # external inputs: the applied users' messages are republished (counted) on the topic
        self.lock.keep_external_suffix = True
        self._echo = {
            spec.topic: self.lock.publisher(CODECS[spec.kind].msg_type, spec.topic)
            for spec in participant.inputs()
            if spec.external
        }
        self._queued: dict[str, int] = {}  # service commands queued since the last tick
        self.dropped_external: dict[str, int] = {}
        """Users' messages dropped by the external policy, per topic (reported in the log)."""
        for spec in participant.outputs():
            if spec.topic in self._port_pubs:
                continue
            codec = CODECS[spec.kind]
            self._port_pubs[spec.topic] = self.lock.publisher(codec.msg_type, spec.topic)
            self._encode[spec.topic] = codec.publishing_encoder()  # published at once
        for svc in participant.services():
            self._make_service(svc.name, svc.kind)
        # the 3-D view: /tf of every Shapes value too, where tf2_msgs imports (a ROS 2 install)
        self._shape_topics = {s.topic for s in participant.outputs() if s.kind is PortKind.SHAPES}
        self._tf = None
        if self._shape_topics:
            from soft_gripper_ros.nodes.tf_publisher import TfPublisher

            self._tf = TfPublisher.create(self)

    def destroy_node(self) -> None:
        for n in self.message_info_nodes:
            n.destroy_node()
        self.lock.destroy()
        super().destroy_node()

    def _make_service(self, name: str, kind: str) -> None:
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_srvs.srv import SetBool, Trigger

        srv_type = SetBool if kind == "set_bool" else Trigger
        # keep every request: a burst of calls is answered, none dropped (keep-last 10 by
        # default, and a keep-last 1000 queue dropped the oldest of 2,000 calls in a burst)
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)

        def handler(request: Any, response: Any) -> Any:
            reply = self.participant.call_service(name, getattr(request, "data", None))
            full = [
                t
                for t, _ in reply.inject
                if self._queued.get(t, 0) >= EXTERNAL_QUEUE.get(self._specs[t].kind, 1) > 1
            ]
            if reply.success and full:
                reply = ServiceReply(
                    False,
                    f"rejected: {self._queued[full[0]]} commands already queued on {full[0]} "
                    f"for the next tick (at most {EXTERNAL_QUEUE[self._specs[full[0]].kind]} "
                    "per tick); call again",
                )
            for topic, value in reply.inject:
                spec = self._specs[topic]
                self._queued[topic] = self._queued.get(topic, 0) + 1
                self.lock.inject_external(topic, CODECS[spec.kind].encode(value))
            response.success = bool(reply.success)
            response.message = reply.message
            # rclpy pins a severity to its call site: one call per severity
            if reply.success:
                self.get_logger().info(f"{name}: {reply.message}")
            else:
                self.get_logger().warning(f"{name}: {reply.message}")
            return response

        self.create_service(srv_type, name, handler, qos_profile=qos)

    def _on_tick(self, tick: Tick, delivered: list[tuple[str, Any]]) -> None:
        if tick.final:
            return  # the run ended at the previous tick: nothing steps any more
        # dt = 0 on the first step of an admission: tick 0, or the tick the participant rejoined
        # at (from its initial state, or from its safe state after it hung)
        dt = tick.stamp_ns - self._prev_ns if tick.index > self.lock.first_tick_index else 0
        self._prev_ns = tick.stamp_ns
        self._queued.clear()
        counted: list[tuple[str, Any]] = []
        external: dict[str, list[Any]] = {}
        for t, m in delivered:
            if t.endswith(EXTERNAL_SUFFIX):
                external.setdefault(t[: -len(EXTERNAL_SUFFIX)], []).append(m)
            else:
                counted.append((t, m))
        for topic, msgs in external.items():
            # users' messages take effect from the next tick: republish the applied ones
            kept, dropped = external_policy(self._specs[topic], msgs)
            for m in kept:
                self._echo[topic].publish(m)
            if dropped:
                total = self.dropped_external.get(topic, 0) + dropped
                self.dropped_external[topic] = total
                self.get_logger().warning(
                    f"tick {tick.index}: {dropped} message(s) on {topic} from outside the bench "
                    f"superseded in this tick ({total} so far; policy: "
                    f"{'latest wins' if len(kept) == 1 else 'first 10 applied'})",
                    throttle_duration_sec=1.0,
                )
        values = [(t, self._decode[t](m)) for t, m in counted]
        outs = self.participant.step(TickInfo(tick.index, tick.stamp_ns, dt), TickInputs(values))
        if self._same_outputs and len(outs) > 1:
            # same-tick couplings first: the next participant of the chain starts sooner (each
            # publish is ~0.1 ms here); per topic the order is unchanged
            outs = sorted(outs, key=lambda o: o.topic not in self._same_outputs)
        for pub in outs:
            self._port_pubs[pub.topic].publish(self._encode[pub.topic](pub.value))
            if self._tf is not None and pub.topic in self._shape_topics:
                self._tf.publish(pub.value)
        self._drain_log()

    def _on_lost(self, nodes: list[str]) -> None:
        self.get_logger().error(
            f"sim_clock dropped participants {nodes} (stopped acknowledging): safe state"
        )
        for pub in self.participant.on_participants_lost(nodes):
            self._port_pubs[pub.topic].publish(self._encode[pub.topic](pub.value))
        self._drain_log()

    def _on_clock_lost(self, silent_s: float) -> None:
        """The clock watchdog fired (the lockstep said so on /diagnostics): the participant goes
        to its safe state through the hook the clock's drops use, ``sim_clock`` as the lost
        participant, and publishes what it returns."""
        for pub in self.participant.on_participants_lost(["sim_clock"]):
            self._port_pubs[pub.topic].publish(self._encode[pub.topic](pub.value))
        self._drain_log()

    def _drain_log(self) -> None:
        log = getattr(self.participant, "log", None)
        rejections = getattr(self.participant, "rejections", None)
        logger = self.get_logger()
        if log:
            for level, line in log:
                if level == "warn":
                    logger.warning(line)
                else:
                    logger.info(line)
            log.clear()
        if rejections:
            for index, topic, reason in rejections:
                logger.warning(f"tick {index} {topic}: {reason}")
            rejections.clear()
