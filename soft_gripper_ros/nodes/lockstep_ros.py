"""The lockstep barrier on ROS 2 topics (see :mod:`soft_gripper_ros.sim.lockstep`).

Wire format (no custom interfaces: the PyPI ROS wheels have no rosidl generator, and standard
types keep the bench readable by every tool):

* ``/sim/tick`` (``diagnostic_msgs/DiagnosticStatus``): ``name='tick'``, ``hardware_id`` = tick
  index, ``message`` = stamp [ns], ``values`` = expected cumulative counts ``{topic: count}``
  plus one entry ``@nodes`` (:data:`NODES_KEY`) = the participants' ROS node names as the
  clock collected them from the acks' ``message``, comma-separated and sorted. Keys starting
  with ``@`` are not counts (:func:`decode_counts` skips them). A participant keeps the first
  non-empty ``@nodes`` set it receives and uses it to tell participants' messages from users'
  on ``external`` subscriptions.
* ``/sim/ack`` (``diagnostic_msgs/DiagnosticStatus``): ``name`` = participant, ``message`` = the
  participant's ROS node name (``Node.get_name()``; the clock collects these into ``@nodes``),
  ``hardware_id`` = tick index (-1 = ready), ``values`` = the participant's cumulative counts
  ``{topic: count}``.

QoS: every counted data topic is RELIABLE + TRANSIENT_LOCAL with a deep history
(:data:`LOCKSTEP_QOS`): the strongest offer, so any subscriber (best-effort sensor QoS,
volatile, latched) matches, and a reader that matched a writer late still gets its history (no
message of tick 0 is lost to discovery order). Command topics that users publish from the CLI are
subscribed RELIABLE + VOLATILE (:data:`COMMAND_QOS`), which matches every publisher.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from soft_gripper_ros.sim.lockstep.barrier import (
    READY_TICK,
    LockstepInbox,
    PublishCounter,
    Tick,
)

EXTERNAL_SUFFIX = "#external"
"""Inbox key suffix of messages from publishers outside the lockstep."""

TICK_TOPIC = "/sim/tick"
ACK_TOPIC = "/sim/ack"

LOCKSTEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""Counted data topics: reliable, transient-local, depth 1000 (no loss in 40-80 ms stalls)."""

COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""Command subscriptions: reliable, volatile (match CLI publishers and our transient-local ones)."""

SYNC_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
"""/sim/tick and /sim/ack."""


def encode_counts(counts: dict[str, int]) -> list[KeyValue]:
    """Counts as diagnostic key-values (sorted by topic)."""
    return [KeyValue(key=k, value=str(v)) for k, v in sorted(counts.items())]


NODES_KEY = "@nodes"
"""Key of the tick message's entry listing the participants' node names (comma-separated)."""


def decode_counts(values: Sequence[KeyValue]) -> dict[str, int]:
    """Inverse of :func:`encode_counts` (entries whose key starts with '@' are not counts)."""
    return {kv.key: int(kv.value) for kv in values if not kv.key.startswith("@")}


DROPPED_KEY = "@dropped"
"""Key of the tick message's entry naming the node names of participants the clock dropped."""


def tick_to_msg(
    tick: Tick, node_names: Sequence[str] = (), dropped: Sequence[str] = ()
) -> DiagnosticStatus:
    """The ``/sim/tick`` message of a tick (with the participants' node names)."""
    values = encode_counts(dict(tick.expected_counts))
    values.append(KeyValue(key=NODES_KEY, value=",".join(sorted(node_names))))
    if dropped:
        values.append(KeyValue(key=DROPPED_KEY, value=",".join(sorted(dropped))))
    if tick.final:
        values.append(KeyValue(key=FINAL_KEY, value="1"))
    return DiagnosticStatus(
        level=DiagnosticStatus.OK,
        name="tick",
        hardware_id=str(tick.index),
        message=str(tick.stamp_ns),
        values=values,
    )


def msg_dropped(msg: DiagnosticStatus) -> set[str]:
    """Node names of the participants the clock dropped, carried by a tick message."""
    for kv in msg.values:
        if kv.key == DROPPED_KEY:
            return {n for n in kv.value.split(",") if n}
    return set()


def msg_node_names(msg: DiagnosticStatus) -> set[str]:
    """The participants' node names carried by a tick message."""
    for kv in msg.values:
        if kv.key == NODES_KEY:
            return {n for n in kv.value.split(",") if n}
    return set()


FINAL_KEY = "@final"
"""Key of the tick message's entry marking the run's final tick (value ``1``)."""

STOP_KEY = "@stop"
"""Key of an ack's entry asking the clock to end the run after this tick (value ``1``)."""


def msg_to_tick(msg: DiagnosticStatus) -> Tick:
    """Inverse of :func:`tick_to_msg`."""
    final = any(kv.key == FINAL_KEY and kv.value == "1" for kv in msg.values)
    return Tick(int(msg.hardware_id), int(msg.message), decode_counts(msg.values), final)


def ack_requests_stop(msg: DiagnosticStatus) -> bool:
    """Whether an ack asks the clock to end the run."""
    return any(kv.key == STOP_KEY and kv.value == "1" for kv in msg.values)


class CountedPublisher:
    """A publisher whose messages count towards the participant's acknowledgement."""

    def __init__(self, publisher: Any, counter: PublishCounter) -> None:
        self._pub = publisher
        self._counter = counter
        self.topic_name: str = publisher.topic_name
        counter.declare(self.topic_name)

    def publish(self, msg: Any) -> None:
        """Publish a message (or serialized bytes) and count it."""
        self._pub.publish(msg)
        self._counter.add(self.topic_name)

    def get_subscription_count(self) -> int:
        """Matched subscriptions."""
        return self._pub.get_subscription_count()


OnTick = Callable[[Tick, list[tuple[str, Any]]], None]


class LockstepParticipant:
    """Makes a node a lockstep participant.

    :param node: the node.
    :param name: participant name (must appear in the sim_clock's ``participants``).
    :param on_tick: called once per tick with the tick and the delivered ``(topic, msg)`` list;
        it applies the inputs, steps and publishes through :meth:`publisher` publishers.
    :param required_inputs: topics that must have a publisher before this participant is ready.
    :param ready_check: an extra condition for readiness (e.g. the recorder has subscribed).
    """

    def __init__(
        self,
        node: Node,
        name: str,
        on_tick: OnTick,
        required_inputs: Sequence[str] = (),
        ready_check: Callable[[], bool] | None = None,
        stop_check: Callable[[], bool] | None = None,
        on_lost: Callable[[list[str]], None] | None = None,
    ) -> None:
        self._node = node
        self._stop_check = stop_check
        self._on_lost = on_lost
        self._dropped_nodes: set[str] = set()
        self._same_tick: set[str] = set()
        self._ready_check = ready_check
        self.name = name
        self._on_tick = on_tick
        self._required = list(required_inputs)
        self.external_node: Node | None = None
        """Node that carries the external (MessageInfo) subscriptions; None = ``node``."""
        self.keep_external_suffix = False
        """Deliver external messages as ``<topic>#external`` (the host echoes them)."""
        self._inbox = LockstepInbox()
        self._counter = PublishCounter()
        self._pending: Tick | None = None
        self._last_index = READY_TICK
        self._ack_pub = node.create_publisher(DiagnosticStatus, ACK_TOPIC, SYNC_QOS)
        node.create_subscription(DiagnosticStatus, TICK_TOPIC, self._on_tick_msg, SYNC_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = node.create_timer(0.1, self._send_ready, clock=steady)
        self._wait_report_timer = node.create_timer(5.0, self._report_waiting, clock=steady)
        self._ticks_seen = 0
        self._finished = False
        self._gid_is_participant: dict[bytes, bool] = {}
        self._gid_node: dict[bytes, str] = {}
        self._participant_nodes: set[str] = set()
        self._external_topics: dict[str, str] = {}

    # -- wiring -------------------------------------------------------------------------------
    def publisher(
        self, msg_type: Any, topic: str, qos: QoSProfile = LOCKSTEP_QOS
    ) -> CountedPublisher:
        """A counted publisher."""
        return CountedPublisher(self._node.create_publisher(msg_type, topic, qos), self._counter)

    def subscribe(
        self,
        msg_type: Any,
        topic: str,
        qos: QoSProfile = LOCKSTEP_QOS,
        raw: bool = False,
        external: bool | str = False,
        same_tick: bool = False,
    ) -> str:
        """Buffer ``topic`` in the inbox; its messages reach ``on_tick``.

        :param external: the topic may also be published by nodes outside the lockstep (a user's
            ``ros2 topic pub`` while the controller publishes it too). Each message's publisher
            (``MessageInfo.publisher_gid``, looked up in the graph) decides: a participant's
            message is counted, anyone else's is delivered at the next tick under
            ``<topic>#external``. ``qos`` is then the external subscription's QoS (volatile:
            matches every publisher); the counted one is :data:`LOCKSTEP_QOS`. Needs an executor
            that passes MessageInfo (``SingleThreadedExecutor``; see ``runner.py``).
            ``external="drop"``: only the participants' messages are taken (the recorder: the
            participant that applies a user's command republishes it, counted).
        :param same_tick: the producer publishes exactly one message per tick that is delivered
            in the same tick (a ``SAME_TICK`` port): tick k waits for its (k+1)-th message.
        :returns: the resolved topic name (the key in the delivered list).
        """
        holder: dict[str, str] = {}

        def callback(msg: Any) -> None:
            self._inbox.push(holder["topic"], msg)
            if self._pending is not None:
                self._try_run()

        def counted_with_info(msg: Any, info: dict) -> None:
            name = holder["topic"]
            if self._from_participant(name, info) is False:
                return  # a user's transient-local publisher: taken by the external subscription
            self._inbox.push(name, msg)
            if self._pending is not None:
                self._try_run()

        def external_with_info(msg: Any, info: dict) -> None:
            name = holder["topic"]
            if self._from_participant(name, info) is True:
                return  # a participant's message: taken (counted) by the counted subscription
            self._inbox.push(name + EXTERNAL_SUFFIX, msg)
            if self._pending is not None:
                self._try_run()

        if external == "drop":
            sub = self._node.create_subscription(msg_type, topic, counted_with_info, qos, raw=raw)
            external = False
        elif external:
            # two subscriptions: the counted one is transient-local, so it matches only the
            # participants' (transient-local) writers, never a volatile ``ros2 topic pub``, and
            # takes no MessageInfo (the fast EventsExecutor can run it); the external one is
            # volatile so every user publisher matches, and the publisher of each message
            # (MessageInfo.publisher_gid) tells users' messages from the participants' it also
            # receives. It lives on ``external_node`` when one is given (a second node on a
            # SingleThreadedExecutor: rclpy 9.1's EventsExecutor rejects MessageInfo callbacks).
            sub = self._node.create_subscription(msg_type, topic, callback, LOCKSTEP_QOS, raw=raw)
            node = self.external_node or self._node
            node.create_subscription(msg_type, topic, external_with_info, qos, raw=raw)
        else:
            sub = self._node.create_subscription(msg_type, topic, callback, qos, raw=raw)
        holder["topic"] = sub.topic_name
        self._inbox.add_topic(sub.topic_name)
        if same_tick:
            self._same_tick.add(sub.topic_name)
        if external:
            self._inbox.add_topic(sub.topic_name + EXTERNAL_SUFFIX)
            self._external_topics[topic] = sub.topic_name
            self._external_topics[sub.topic_name] = sub.topic_name
        return sub.topic_name

    def inject_external(self, topic: str, msg: Any) -> None:
        """Deliver ``msg`` as if a node outside the lockstep had published it on ``topic``.

        For in-node entry points that are not the topic itself (a service of the node, e.g. the
        controller's ``/gripper/set_closed``): the message goes into the inbox under
        ``<topic>#external`` (:data:`EXTERNAL_SUFFIX`) exactly like a user's ``ros2 topic pub``
        message received by the ``external=True`` subscription, so it reaches ``on_tick`` at the
        next tick (as ``(topic, msg)``, uncounted), and a tick already waiting for inputs is
        retried as the subscription callback does. Nothing is published: other subscribers of
        the topic (the recorder) never see the message.

        Call it from a callback of the node's executor (as the subscription callbacks run).

        :param topic: the topic as given to :meth:`subscribe` or its resolved name.
        :param msg: a message of the topic's type (raw bytes for a ``raw=True`` subscription).
        :raises ValueError: when ``topic`` was not subscribed with ``external=True``.
        """
        resolved = self._external_topics.get(topic)
        if resolved is None:
            raise ValueError(
                f"topic={topic!r} was not subscribed with external=True on participant "
                f"{self.name!r}; external topics: {sorted(set(self._external_topics.values()))}"
            )
        self._inbox.push(resolved + EXTERNAL_SUFFIX, msg)
        if self._pending is not None:
            self._try_run()

    def _from_participant(self, topic: str, info: dict) -> bool | None:
        """True: a participant's message; False: a user's; None: publisher not in the graph
        cache (participants publish only inside ticks, after discovery, so None is a new user
        publisher: the external subscription takes it, the counted one does too)."""
        gid = bytes((info.get("publisher_gid") or {}).get("data", b""))
        known = self._gid_is_participant.get(gid)
        if known is None:
            for endpoint in self._node.get_publishers_info_by_topic(topic):
                g = bytes(bytearray(endpoint.endpoint_gid))[: len(gid)]
                self._gid_node[g] = endpoint.node_name
            node = self._gid_node.get(gid)
            if node is None or not self._participant_nodes:
                return None  # not in the graph yet, or before tick 0 (participants unknown)
            known = node in self._participant_nodes
            if self._participant_nodes:
                self._gid_is_participant[gid] = known
        return known

    @property
    def last_tick_index(self) -> int:
        """Index of the last tick processed (-1 before tick 0)."""
        return self._last_index

    # -- protocol -----------------------------------------------------------------------------
    def _inputs_matched(self) -> bool:
        if self._ready_check is not None and not self._ready_check():
            return False
        return all(self._node.count_publishers(t) > 0 for t in self._required)

    def _send_ready(self) -> None:
        if self._last_index != READY_TICK:
            self._ready_timer.cancel()
            return
        if self._inputs_matched():
            self._send_ack(READY_TICK)

    def _send_ack(self, index: int) -> None:
        values = encode_counts(self._counter.snapshot())
        if index >= 0 and self._stop_check is not None and self._stop_check():
            values.append(KeyValue(key=STOP_KEY, value="1"))
        self._ack_pub.publish(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=self.name,
                message=self._node.get_name(),
                hardware_id=str(index),
                values=values,
            )
        )

    def _handle_dropped(self, dropped: set[str]) -> None:
        """The clock dropped participants: stop waiting for same-tick inputs only they
        publish, and tell the node (safe state)."""
        new = sorted(dropped - self._dropped_nodes)
        self._dropped_nodes = set(dropped)
        for topic in list(self._same_tick):
            writers = {i.node_name for i in self._node.get_publishers_info_by_topic(topic)}
            if not writers or writers <= self._dropped_nodes:
                self._same_tick.discard(topic)
                self._node.get_logger().error(
                    f"same-tick input {topic} lost its publisher ({sorted(writers)} dropped by "
                    "sim_clock): going on without it"
                )
        if new and self._on_lost is not None:
            self._on_lost(new)

    def _expected(self, tick: Tick) -> dict[str, int]:
        expected = dict(tick.expected_counts)
        if not tick.final:
            for topic in self._same_tick:
                expected[topic] = tick.index + 1
        return expected

    @property
    def finished(self) -> bool:
        """True once the run's final tick was processed."""
        return self._finished

    def _on_tick_msg(self, msg: DiagnosticStatus) -> None:
        if not self._participant_nodes:
            self._participant_nodes = msg_node_names(msg)
        dropped = msg_dropped(msg)
        if dropped != self._dropped_nodes:
            self._handle_dropped(dropped)
        tick = msg_to_tick(msg)
        if tick.index <= self._last_index:
            return  # transient-local history replay of an old tick
        self._pending = tick
        self._try_run()

    def _try_run(self) -> None:
        tick = self._pending
        if tick is None:
            return
        expected = self._expected(tick)
        if not self._inbox.ready(expected):
            return
        self._pending = None
        delivered = self._inbox.take(expected)
        if not self.keep_external_suffix:
            delivered = [
                (t[: -len(EXTERNAL_SUFFIX)] if t.endswith(EXTERNAL_SUFFIX) else t, m)
                for t, m in delivered
            ]
        self._on_tick(tick, delivered)
        self._last_index = tick.index
        self._ticks_seen += 1
        if tick.final:
            self._finished = True
        self._send_ack(tick.index)

    def _report_waiting(self) -> None:
        tick = self._pending
        if tick is None:
            if self._last_index == READY_TICK and not self._inputs_matched():
                missing = [t for t in self._required if self._node.count_publishers(t) == 0]
                self._node.get_logger().warn(
                    f"not ready: no publisher yet on {missing} (start the node that publishes "
                    "them, e.g. `ros2 run soft_gripper_ros <executable>`; same ROS_DOMAIN_ID?)"
                )
            return
        self._node.get_logger().warn(
            f"tick {tick.index} waiting for inputs {self._inbox.waiting_for(self._expected(tick))}"
            " (received, expected)"
        )
