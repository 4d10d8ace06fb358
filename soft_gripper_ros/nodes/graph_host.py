"""Every bench participant a ROS node, all in one process, stepped by the in-process graph.

The composition mode of ``bench_all`` (``mode:=graph``, the default): one ROS node per
participant (same node names, topics, services and parameters as the separate executables), but
the lockstep between them is the in-process :class:`~soft_gripper_ros.sim.lockstep.graph.Graph`
instead of ``/sim/tick`` round trips: values pass between participants as objects (what
rclcpp's intra-process communication does for composed nodes), each output is published on its
ROS topic for whoever subscribes (skipped when nobody does), ``/clock`` is published every tick,
and the bag is written in process from the serialized messages, with the same order and log
times as the recorder node writes them (``test/test_multiprocess.py`` compares the bags).
Users' messages on external inputs and service calls enter the graph exactly like across
processes (republished at the next tick, applied the tick after).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg

from soft_gripper_ros.nodes.codecs import CODECS, stamp_msg
from soft_gripper_ros.nodes.lockstep_ros import (
    COMMAND_QOS,
    LOCKSTEP_QOS,
    adopt_clock,
    drain_users,
    no_pub_events,
    users_node,
)
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.base import Participant
from soft_gripper_ros.sim.participants.ports import PortSpec, Published

FAST_SPIN_TICKS = 50
"""As fast as possible (``real_time_factor`` 0), one executor pass (services, parameters) every
this many ticks: a ``SingleThreadedExecutor.spin_once(0)`` over these nodes builds a wait set of
~100 entities in Python, ~1 ms here, as much as a tick. Paced runs spin while they wait."""

FAST_PASS_TICKS = 10
"""As fast as possible, the users' command subscriptions are drained (~45 us: one take per
topic) and the subscriber counts that decide what is published (~2.5 us a topic) are refreshed
every this many ticks; paced runs do both every tick. A user's command then takes effect at
the first pass after it arrives: as fast as possible, when that is in simulated time depends
on wall time anyway."""


def _recorder_qos() -> list[dict]:
    from soft_gripper_ros.bag.qos import make_qos_profile

    return [
        make_qos_profile(
            history="keep_last", depth=1000, reliability="reliable", durability="transient_local"
        )
    ]


class GraphHost:
    """Hosts a graph of participants on ROS nodes (one per participant) in one process.

    :param participants: the participants.
    :param nodes: the ROS node of each participant (its parameters already read).
    :param tick_period_ns: control period [ns].
    :param clock_node: the node that publishes ``/clock``.
    :param record_topics: topics written to ``recorder`` (None = every topic the graph
        publishes except the internal ``/_...`` couplings).
    :param recorder: a :class:`soft_gripper_ros.bag.recorder.RecorderCore` (or None).
    """

    def __init__(
        self,
        participants: Sequence[Participant],
        nodes: Sequence[Node],
        tick_period_ns: int,
        clock_node: Node,
        record_topics: Sequence[str] | None = None,
        recorder: Any = None,
    ) -> None:
        self.graph = Graph(participants, tick_period_ns, [n.get_name() for n in nodes])
        self.nodes: list[Node] = [clock_node, *nodes]
        self._pubs: dict[str, Any] = {}
        self._codec: dict[str, Any] = {}
        # one encoder per topic, which may reuse its message's objects (each message is
        # published and serialised at once: Codec.publishing_encoder)
        self._encode: dict[str, Any] = {}
        self._sub_counts: dict[str, int] = {}  # matched subscriptions per topic, per pass
        self._recorder = recorder
        self._record = set(record_topics or ())
        self.clock_node = clock_node
        self._own_names = {n.get_name() for n in nodes} | {clock_node.get_name()}
        self.side_nodes: dict[str, Node] = {}
        """Per participant node, the node of its users' command subscriptions (no executor
        spins it: :meth:`drain_users` takes their messages directly, as the multi-process host
        does)."""
        self._clock_pub = clock_node.create_publisher(
            ClockMsg, "/clock", 10, event_callbacks=no_pub_events()
        )
        for part, node in zip(participants, nodes, strict=True):
            name = node.get_name()
            for spec in part.outputs():
                self._add_output(node, spec)
            for spec in part.inputs():
                if spec.external:
                    self._add_external(node, spec)
            for svc in part.services():
                self._add_service(node, name, svc.name, svc.kind)
        self._user_subs = [sub for n in self.side_nodes.values() for sub in n.subscriptions]
        self._clocks: list[Any] = []
        self.adopt_clocks(self.nodes)
        if recorder is not None and record_topics is None:
            # no list given (the recorder's ``topics`` empty = all): every topic the graph
            # publishes, its outputs and the applied users' commands; internal couplings excluded
            self._record = {t for t in self._codec if not t.startswith("/_")}
        if recorder is not None:
            for topic in sorted(self._record):
                codec = self._codec.get(topic)
                if codec is not None:
                    recorder.add_topic(topic, _type_name(codec.msg_type), _recorder_qos())

    def adopt_clocks(self, nodes: Sequence[Node]) -> None:
        """Set these nodes' ROS clocks each tick (the ``use_sim_time`` ones), instead of their
        ``/clock`` subscriptions (the hosted nodes are adopted by the constructor; the process's
        other nodes, e.g. ``bench_all`` and ``recorder``, by the caller).

        Each ``use_sim_time`` node's time source subscribes to ``/clock``; in one process that is
        one callback per node and tick, each a full executor turn (wait set built in Python):
        most of the CPU at ``real_time_factor`` 1.0. The host sets the tick's time on every clock
        directly (``ROSClock.set_ros_time_override``, what the time source does on a ``/clock``
        message) and drops those subscriptions (:func:`lockstep_ros.adopt_clock`, as a
        multi-process participant does); ``/clock`` is still published for every other process.
        """
        for node in nodes:
            clock = adopt_clock(node)
            if clock is not None and clock not in self._clocks:
                self._clocks.append(clock)

    # -- wiring -------------------------------------------------------------------------------
    def _add_output(self, node: Node, spec: PortSpec) -> None:
        if spec.topic in self._pubs:
            return
        codec = CODECS[spec.kind]
        self._codec[spec.topic] = codec
        self._pubs[spec.topic] = node.create_publisher(
            codec.msg_type, spec.topic, LOCKSTEP_QOS, event_callbacks=no_pub_events()
        )

    def _add_external(self, node: Node, spec: PortSpec) -> None:
        codec = CODECS[spec.kind]
        self._codec.setdefault(spec.topic, codec)
        if spec.topic not in self._pubs:  # the republished (applied) users' commands
            self._pubs[spec.topic] = node.create_publisher(
                codec.msg_type, spec.topic, LOCKSTEP_QOS, event_callbacks=no_pub_events()
            )

        # our own publications on the topic (the controller's commands, the republished
        # users' commands) come back on this subscription: skip them by publisher
        ours = {n.get_name() for n in self.nodes} | {node.get_name()}
        gid_node: dict[bytes, str] = {}

        def on_msg_info(msg: Any, info: dict, topic: str = spec.topic) -> None:
            gid = bytes((info.get("publisher_gid") or {}).get("data", b""))
            name = gid_node.get(gid)
            if name is None:
                for e in node.get_publishers_info_by_topic(topic):
                    gid_node[bytes(bytearray(e.endpoint_gid))[: len(gid)]] = e.node_name
                name = gid_node.get(gid, "")
            if name in ours or name in self._own_names:
                return
            self.graph.inject(topic, codec.decode(msg))

        self._side_node(node).create_subscription(
            codec.msg_type, spec.topic, on_msg_info, COMMAND_QOS
        )

    def _side_node(self, node: Node) -> Node:
        """The ``<name>_users`` node of ``node``'s command subscriptions (created once).

        In one executor, every message on a command topic is an executor turn (a wait set built
        in Python, ~1 ms with this graph's entities), and the bench's own commands (the
        controller's setpoints, 8 per tick) come back on these subscriptions only to be skipped:
        at ``real_time_factor`` 1.0 that was most of the process's CPU. Direct takes cost
        microseconds.
        """
        name = node.get_name()
        if name not in self.side_nodes:
            self.side_nodes[name] = users_node(node)
        return self.side_nodes[name]

    def drain_users(self) -> int:
        """Take the users' messages on command topics (into the graph). :returns: how many."""
        return drain_users(self._user_subs)

    def _add_service(self, node: Node, owner: str, name: str, kind: str) -> None:
        from std_srvs.srv import SetBool, Trigger

        srv_type = SetBool if kind == "set_bool" else Trigger

        def handler(request: Any, response: Any) -> Any:
            reply = self.graph.call_service(owner, name, getattr(request, "data", None))
            response.success = bool(reply.success)
            response.message = reply.message
            return response

        node.create_service(srv_type, name, handler, qos_profile=QoSProfile(depth=1000))

    # -- ticking ------------------------------------------------------------------------------
    def step(self) -> dict[str, list[Published]]:
        """One tick: the graph steps, outputs are published and recorded."""
        produced = self.graph.step()
        stamp = self.graph.tick_index * self.graph.tick_period_ns
        now = Time(nanoseconds=stamp, clock_type=ClockType.ROS_TIME)
        for clock in self._clocks:
            clock.set_ros_time_override(now)
        self._clock_pub.publish(ClockMsg(clock=stamp_msg(stamp)))
        record = self._recorder is not None
        per_topic: dict[str, list[bytes]] = {}
        from rclpy.serialization import serialize_message

        for topic, values in self.graph.last_external.items():  # republished first
            if record and topic in self._record:
                for v in values:
                    data = serialize_message(self._encode_of(topic)(v))
                    per_topic.setdefault(topic, []).append(data)
        for name in self.graph.names:
            for pub in produced.get(name, ()):
                if pub.topic.startswith("/_"):
                    continue
                msg = None
                if self._matched(pub.topic):
                    msg = self._encode_of(pub.topic)(pub.value)
                    self._pubs[pub.topic].publish(msg)
                if record and pub.topic in self._record:
                    msg = msg if msg is not None else self._encode_of(pub.topic)(pub.value)
                    per_topic.setdefault(pub.topic, []).append(serialize_message(msg))
        if record:
            self._write(per_topic, stamp)
        return produced

    def _matched(self, topic: str) -> bool:
        """Whether ``topic`` has subscribers (a DDS query, ~2-3 us: cached between passes)."""
        n = self._sub_counts.get(topic)
        if n is None:
            n = self._sub_counts[topic] = self._pubs[topic].get_subscription_count()
        return n > 0

    def _encode_of(self, topic: str) -> Any:
        if topic not in self._encode:
            self._encode[topic] = self._codec[topic].publishing_encoder()
        return self._encode[topic]

    def _write(self, per_topic: dict[str, list[bytes]], stamp_ns: int) -> None:
        # the recorder node's order: topics sorted, each in publication order, several
        # writers of one topic (/diagnostics) in a canonical order
        batch: list[tuple[str, bytes]] = []
        for topic in sorted(per_topic):
            items = per_topic[topic]
            if topic == "/diagnostics" and len(items) > 1:
                from rclpy.serialization import deserialize_message

                cls = self._codec[topic].msg_type
                items = sorted(items, key=lambda d: repr(deserialize_message(d, cls)))
            batch.extend((topic, d) for d in items)
        if batch:
            self._recorder.record_many(batch, stamp_ns)

    def run(
        self,
        spin_once,
        real_time_factor: float = 0.0,
        max_sim_time_s: float = 0.0,
        should_stop=lambda: False,
    ) -> None:
        """Tick until a participant asks to stop, ``max_sim_time_s`` or ``should_stop()``.

        :param spin_once: processes pending ROS callbacks (users' messages, service calls).
        """
        period_s = self.graph.tick_period_ns * 1e-9
        start = time.monotonic()
        paced = real_time_factor > 0
        while not should_stop():
            k = self.graph.tick_index + 1
            if max_sim_time_s and k * period_s > max_sim_time_s + 1e-12:
                break
            if paced:
                # wall-clock pace: wait for the tick's due time inside the executor (services,
                # parameters; a wait returns as soon as a callback is ready); a late tick gets
                # one pass
                due = start + k * period_s / real_time_factor
                waited = False
                while (now := time.monotonic()) < due and not should_stop():
                    spin_once(min(0.05, due - now))
                    waited = True
                if not waited:
                    spin_once(0.0)
            elif k % FAST_SPIN_TICKS == 0:
                spin_once(0.0)
            if paced or k % FAST_PASS_TICKS == 0:
                self.drain_users()
                self._sub_counts.clear()
            self.step()
            if self.graph.wants_stop:
                break

    def destroy(self) -> None:
        for n in [*self.side_nodes.values(), *self.nodes]:
            n.destroy_node()

    @property
    def sim_time_s(self) -> float:
        """Time of the last tick [s]."""
        return max(0, self.graph.tick_index) * self.graph.tick_period_ns * 1e-9


def _type_name(msg_type: Any) -> str:
    module = msg_type.__module__.split(".")[0]
    return f"{module}/msg/{msg_type.__name__}"
