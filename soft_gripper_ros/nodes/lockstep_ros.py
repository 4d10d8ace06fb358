"""The lockstep barrier on ROS 2 topics (see :mod:`soft_gripper_ros.sim.lockstep`).

Wire format (no custom interfaces: the PyPI ROS wheels have no rosidl generator, and standard
types keep the bench readable by every tool):

* ``/sim/tick`` (``diagnostic_msgs/DiagnosticStatus``): ``name='tick'``, ``hardware_id`` = tick
  index, ``message`` = stamp [ns], ``values`` = one entry ``@counts`` (:data:`COUNTS_KEY`):
  the expected cumulative counts as ``topic=count`` pairs joined by ``;``, sorted, plus one
  entry ``@nodes`` (:data:`NODES_KEY`) = the participants' ROS node names as the clock
  collected them from the acks' ``message``, comma-separated and sorted. A participant keeps the first
  non-empty ``@nodes`` set it receives and uses it to tell participants' messages from users'
  on ``external`` subscriptions.
* ``/sim/ack`` (``diagnostic_msgs/DiagnosticStatus``): ``name`` = participant, ``message`` = the
  participant's ROS node name (``Node.get_name()``; the clock collects these into ``@nodes``),
  ``hardware_id`` = tick index (-1 = ready), ``values`` = the participant's cumulative counts
  (one ``@counts`` entry, as the tick's).

  Acks may carry ``@same_tick`` (the participant's same-tick input topics, with its ready
  ack), ``@rebased`` (the index of the rebase it applied) and ``@instance`` (an id of the
  process: a restarted node has a new one).
* Other messages of the clock on ``/sim/tick`` (``name``): ``rebase`` (before tick
  ``hardware_id``: ``@rejoin`` = ``participant:instance`` of the rejoiners, the counts through
  the previous tick; every participant rebases its inbox and acks with ``@rebased``),
  ``dropped`` (sent at once when the clock drops a participant during a tick, so consumers
  blocked on its same-tick output are released within that tick) and ``heartbeat`` (sent while
  no tick goes out, e.g. paused or waiting: the participants' clock watchdog sees the clock is
  alive). Every one carries ``@dropped``.

Watchdog of the clock (:class:`LockstepParticipant`, parameter ``clock_timeout_s``): after the
first tick and before the final one, no message of the clock for ``clock_timeout_s`` of wall
time calls ``on_clock_lost`` (the host puts its participant in its safe state and says so on
``/diagnostics``); the next message of the clock calls ``on_clock_back``.

QoS: every counted data topic is RELIABLE + TRANSIENT_LOCAL with a deep history
(:data:`LOCKSTEP_QOS`): the strongest offer, so any subscriber (best-effort sensor QoS,
volatile, latched) matches, and a reader that matched a writer late still gets its history (no
message of tick 0 is lost to discovery order). Command topics that users publish from the CLI are
subscribed RELIABLE + VOLATILE (:data:`COMMAND_QOS`), which matches every publisher.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.time import Time

from soft_gripper_ros.sim.lockstep.barrier import (
    READY_TICK,
    LockstepInbox,
    PublishCounter,
    Tick,
)

EXTERNAL_SUFFIX = "#external"
"""Inbox key suffix of messages from publishers outside the lockstep."""
UNDECIDED_TICKS = 5
"""Ticks an external message from an unresolved publisher waits before it counts as a user's."""
OWN_STALL_S = 0.5
"""A watchdog timer (period <= 0.1 s) that fires this much later than its last call means its
own process did not run (SIGSTOP, a starved machine): that time is not counted as the silence
of the others, whose messages may sit unread in this process's queue."""

TICK_TOPIC = "/sim/tick"
ACK_TOPIC = "/sim/ack"
WAIT_REPORT_AFTER_S = 1.0
"""A tick pending this long (wall) is named in the 5-s waiting report; a shorter wait is an input
in flight (the same-tick chain takes milliseconds every tick), not worth a warning."""
POLL_RETRY_S = 0.001
"""Wall time between two looks for a polled input still missing when its tick came [s]."""

LOCKSTEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
)
"""Counted data topics: reliable, transient-local, depth 1000 (no loss in 40-80 ms stalls),
liveliness MANUAL_BY_TOPIC. The strongest offer: every subscriber matches a writer with it
(best effort, volatile, automatic liveliness). A counted *subscription* requesting it matches
only writers offering it, i.e. the participants': a user's publisher (automatic liveliness, the
default of every ROS 2 tool), volatile or transient-local, never reaches the counted inbox, only
the external subscription (a transient-local one was taken twice before, once counted)."""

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
    liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
)
"""/sim/tick and /sim/ack."""


def tick_topic(step_every_ticks: int = 1) -> str:
    """The clock's topic for participants with a step period of ``step_every_ticks`` ticks.

    ``/sim/tick`` (every tick) for 1; ``/sim/tick/every_<n>`` for n > 1, which carries only the
    ticks such a participant steps (k % n == 0 and the final tick) and every other message of
    the clock (rebase, dropped, heartbeat): a participant that steps one tick in n is not woken
    by the n - 1 it passes over (a wake-up of a process costs about as much CPU as a small
    step: docs/PERFORMANCE.md, session 12)."""
    n = int(step_every_ticks)
    if n < 1:
        raise ValueError(f"step_every_ticks={step_every_ticks} must be >= 1")
    return TICK_TOPIC if n == 1 else f"{TICK_TOPIC}/every_{n}"


def no_pub_events() -> PublisherEventCallbacks:
    """``event_callbacks`` of the bench's own publishers: no QoS event handlers. rclpy's default
    ones (incompatible QoS, matched) are a waitable each that every executor turn adds to its
    wait set in Python: with 30 publishers and subscriptions a SingleThreadedExecutor turn cost
    880 us with them, 305 us without (measured here). A reliable transient-local writer is
    compatible with every reader, so they would never report anything here."""
    return PublisherEventCallbacks(use_default_callbacks=False)


def no_sub_events() -> SubscriptionEventCallbacks:
    """``event_callbacks`` of the lockstep's own subscriptions (see :func:`no_pub_events`); a
    user's volatile publisher that does not match a counted (transient-local) subscription is
    expected (the external subscription takes its messages), not a warning. The users' command
    subscriptions take them too: they live on a side node that no executor spins (its messages
    are taken directly), so a handler there would never run; a user's incompatible publisher is
    warned about in the user's own process (rclpy's default publisher handler)."""
    return SubscriptionEventCallbacks(use_default_callbacks=False)


SIDE_BATCH = 200
"""At most this many users' messages taken per :func:`drain_users` (every 10 ms or tick)."""


def take_direct(subscription: Any) -> tuple[Any, Any] | None:
    """One message of a subscription no executor spins, ``(message, info)``, or None when it has
    none (or was destroyed while stopping): a direct take, a few microseconds when empty."""
    from rclpy.exceptions import InvalidHandle

    try:
        with subscription.handle:
            return subscription.handle.take_message(subscription.msg_type, subscription.raw)
    except InvalidHandle:
        return None


def drain_users(subscriptions: Sequence[Any]) -> int:
    """Take the messages of users' command subscriptions (on :func:`users_node` nodes, callbacks
    with MessageInfo) until none is left, at most :data:`SIDE_BATCH`, and run their callbacks: a flood is taken as
    it arrives, so the per-tick policy (latest wins) sees the newest messages, not a backlog.

    Direct takes, round robin over the subscriptions (each topic in order), instead of an
    executor's ``spin_once``: an empty ``spin_once(0)`` of a SingleThreadedExecutor cost ~400 us
    here (it builds a wait set in Python), three per 10 ms in every participant process; an
    empty take costs a few microseconds.

    :returns: the number of messages taken.
    """
    from rclpy.subscription import Subscription

    taken = 0
    progress = True
    while progress and taken < SIDE_BATCH:
        progress = False
        for sub in subscriptions:
            got = take_direct(sub)
            if got is None:
                continue
            progress = True
            taken += 1
            if sub._callback_type is Subscription.CallbackType.MessageOnly:  # noqa: SLF001
                sub.callback(got[0])
            else:
                sub.callback(*got)
    return taken


def inputs_node(owner: Node) -> Node:
    """The ``<name>_inputs`` node beside ``owner`` that carries a participant's polled input
    subscriptions (:class:`LockstepParticipant`, ``poll_inputs``): no executor spins it, so a
    message arriving on them wakes no thread of the process but Fast DDS's own; the participant
    takes them when a tick arrives. No ``/clock`` time source, services or rosout."""
    return _side_node(owner, "inputs")


def users_node(owner: Node) -> Node:
    """The ``<name>_users`` node beside ``owner`` that carries its users' command subscriptions
    (callbacks with MessageInfo). No executor spins it (:func:`drain_users` takes its messages
    directly: rclpy 9.1's EventsExecutor rejects MessageInfo callbacks, and in a
    SingleThreadedExecutor each message is a full turn), so nothing on it needs one: no
    ``/clock`` time source, no parameter or type-description services, no rosout."""
    return _side_node(owner, "users")


def _side_node(owner: Node, suffix: str) -> Node:
    from rclpy.parameter import Parameter

    return Node(
        f"{owner.get_name()}_{suffix}",
        namespace=owner.get_namespace(),
        context=owner.context,
        start_parameter_services=False,
        enable_rosout=False,
        parameter_overrides=[
            Parameter("use_sim_time", value=False),
            Parameter("start_type_description_service", value=False),
        ],
    )


def adopt_clock(node: Node) -> Any:
    """Take a ``use_sim_time`` node's clock off ``/clock``: returns its ROS clock (None when the
    node runs on another time) after destroying the ``/clock`` subscription its time source
    made; the caller sets the tick's time on it (``set_ros_time_override``, what the time source
    does on a ``/clock`` message).

    A participant's time is the tick's: ``/sim/tick`` carries t_k, published with the ``/clock``
    message of the same t_k, and the node does nothing between ticks that reads the time. The
    ``/clock`` subscription was one more cross-process delivery per node and tick (a wake-up, a
    message conversion, an executor dispatch: ~0.1-0.2 ms of CPU each here, 7 per tick: six
    participants and the recorder); the lean variant of the floor measurement of the bench's
    message set ran x2.3 without them instead of x1.7-2.1 (``bench/bench_ros_floor.py``). ``sim_clock`` still publishes ``/clock`` for every other
    node (a user's, rviz, the player's consumers).
    """
    clock = node.get_clock()
    if not getattr(clock, "ros_time_is_active", False):
        return None
    for sub in list(node.subscriptions):
        if sub.topic_name == "/clock":
            node.destroy_subscription(sub)
    return clock


COUNTS_KEY = "@counts"
"""Key of the one entry carrying the cumulative counts: ``topic=count`` pairs joined by ``;``,
sorted by topic (ROS names hold neither character)."""


def encode_counts(counts: dict[str, int]) -> list[KeyValue]:
    """Counts as one diagnostic key-value (:data:`COUNTS_KEY`, sorted by topic).

    One entry, not one per topic: every participant converts each tick message to Python
    objects, and a ``KeyValue`` object per counted topic (31 in the E-Gripper bench) made
    that conversion ~190 us and its decoding ~60 us, per receiver and tick (7: six
    participants and the recorder); one string is ~30 us for both (measured here)."""
    return [KeyValue(key=COUNTS_KEY, value=";".join(f"{k}={v}" for k, v in sorted(counts.items())))]


NODES_KEY = "@nodes"
"""Key of the tick message's entry listing the participants' node names (comma-separated)."""


def decode_counts(values: Sequence[KeyValue]) -> dict[str, int]:
    """Inverse of :func:`encode_counts` (the other entries, keys starting with '@', are not
    counts)."""
    for kv in values:
        if kv.key == COUNTS_KEY:
            if not kv.value:
                return {}
            pairs = (item.rpartition("=") for item in kv.value.split(";"))
            return {topic: int(count) for topic, _, count in pairs}
    return {}


DROPPED_KEY = "@dropped"
"""Key of the tick message's entry naming the node names of participants the clock dropped."""


REJOIN_KEY = "@rejoin"
"""Key of a rebase message's entry: ``participant:instance`` of each rejoiner, comma-separated."""

SAME_TICK_KEY = "@same_tick"
"""Key of an ack's entry: the participant's same-tick input topics, comma-separated."""

EVERY_KEY = "@every"
"""Key of a ready ack's entry: the participant's step period in ticks (absent: every tick)."""

REBASED_KEY = "@rebased"
"""Key of an ack's entry: the index of the rebase the participant applied."""

INSTANCE_KEY = "@instance"
"""Key of an ack's entry: an id of the participant's process (new after a restart)."""

OUT_KEY = "@out"
"""Key of the clock's messages: the participant names of every dropped participant (optional
ones included); a participant that finds its own name there was dropped while it hung."""

INSTANCES_KEY = "@instances"
"""Key of tick 0's entry: ``participant:instance`` of every participant it was issued to."""

TICK_KIND, REBASE_KIND, DROPPED_KIND, HEARTBEAT_KIND = "tick", "rebase", "dropped", "heartbeat"
"""``name`` of the clock's messages on ``/sim/tick``."""


def tick_to_msg(
    tick: Tick,
    node_names: Sequence[str] = (),
    dropped: Sequence[str] = (),
    instances: dict[str, str] | None = None,
    out: Sequence[str] = (),
) -> DiagnosticStatus:
    """The ``/sim/tick`` message of a tick (with the participants' node names), or of a rebase
    (``tick.rebase``; ``instances``: the participants' process ids; ``out``: the names of every
    dropped participant)."""
    values = encode_counts(dict(tick.expected_counts))
    values.append(KeyValue(key=NODES_KEY, value=",".join(sorted(node_names))))
    if dropped:
        values.append(KeyValue(key=DROPPED_KEY, value=",".join(sorted(dropped))))
    if out:
        values.append(KeyValue(key=OUT_KEY, value=",".join(sorted(out))))
    if tick.final:
        values.append(KeyValue(key=FINAL_KEY, value="1"))
    ids = instances or {}
    if tick.rebase is not None:
        rejoin = ",".join(f"{p}:{ids.get(p, '')}" for p in tick.rebase)
        values.append(KeyValue(key=REJOIN_KEY, value=rejoin))
    elif tick.index == 0 and ids:
        # who tick 0 is for: a process started later (its transient-local history holds this
        # message) waits for a rebase instead of stepping a tick the clock will not count
        everyone = ",".join(f"{p}:{i}" for p, i in sorted(ids.items()))
        values.append(KeyValue(key=INSTANCES_KEY, value=everyone))
    return DiagnosticStatus(
        level=DiagnosticStatus.OK,
        name=REBASE_KIND if tick.rebase is not None else TICK_KIND,
        hardware_id=str(tick.index),
        message=str(tick.stamp_ns),
        values=values,
    )


def notice_msg(
    kind: str, index: int, dropped: Sequence[str], text: str, out: Sequence[str] = ()
) -> DiagnosticStatus:
    """A ``dropped`` or ``heartbeat`` message of the clock (no counts, not a tick)."""
    values = [KeyValue(key=DROPPED_KEY, value=",".join(sorted(dropped)))] if dropped else []
    if out:
        values.append(KeyValue(key=OUT_KEY, value=",".join(sorted(out))))
    return DiagnosticStatus(
        level=DiagnosticStatus.OK, name=kind, hardware_id=str(index), message=text, values=values
    )


def msg_value(msg: DiagnosticStatus, key: str) -> str | None:
    """The value of key ``key`` in a lockstep message (None when absent)."""
    for kv in msg.values:
        if kv.key == key:
            return kv.value
    return None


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
    """Inverse of :func:`tick_to_msg` (a rebase's ``rebase`` holds the rejoiners'
    ``participant:instance`` entries)."""
    final = any(kv.key == FINAL_KEY and kv.value == "1" for kv in msg.values)
    rebase = None
    if msg.name == REBASE_KIND:
        rebase = tuple(n for n in (msg_value(msg, REJOIN_KEY) or "").split(",") if n)
    return Tick(int(msg.hardware_id), int(msg.message), decode_counts(msg.values), final, rebase)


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

REBASE_WAIT_S = 2.0
"""Wall seconds a participant waits, at a rebase, for messages the counts say were published
(a writer that died after acknowledging them may never deliver them) before rebasing anyway."""


def _clock_timeout_param():
    from soft_gripper_ros.nodes.params import ParamSpec

    return ParamSpec(
        "clock_timeout_s",
        3.0,
        "Wall seconds without any message of sim_clock (ticks, or its heartbeat every "
        "0.25 s while no tick goes out) after the first tick and before the final one, before "
        "this participant goes to its safe state and says so on /diagnostics; 0 = no watchdog.",
        low=0.0,
        high=3600.0,
    )


CLOCK_TIMEOUT_PARAM = _clock_timeout_param()
"""The ``clock_timeout_s`` parameter of every lockstep participant (default 3 s)."""


class LockstepParticipant:
    """Makes a node a lockstep participant.

    :param node: the node.
    :param name: participant name (must appear in the sim_clock's ``participants``).
    :param on_tick: called once per tick with the tick and the delivered ``(topic, msg)`` list;
        it applies the inputs, steps and publishes through :meth:`publisher` publishers.
    :param required_inputs: topics that must have a publisher before this participant is ready.
    :param ready_check: an extra condition for readiness (e.g. the recorder has subscribed).
    :param stop_check: true once the participant asks the clock to end the run.
    :param on_lost: called with the node names of participants the clock dropped (safe state).
    :param on_clock_lost: called with the wall seconds without any message of the clock, once,
        when the clock watchdog fires (``clock_timeout_s``); ``on_clock_back`` when the clock's
        messages come back.
    :param clock_timeout_s: the watchdog's time; None = the node's ``clock_timeout_s``
        parameter (declared here when the node has none), 0 = no watchdog.
    :param poll_inputs: the next-tick inputs (every counted input but the same-tick ones and
        the external ones) are subscribed on a side node no executor spins
        (:func:`inputs_node`) and taken when a tick arrives, instead of waking the process at
        each message: a process woken per arriving message cost more CPU than the messages
        themselves with every node its own process (docs/PERFORMANCE.md, session 12). Their
        producers published them before they acknowledged the previous tick, so they are
        normally in the reader's queue when the tick comes; one still missing is looked for
        again every :data:`POLL_RETRY_S` until it is there (the counts decide, never a time).
    :param step_every_ticks: step (and acknowledge) only the ticks k with k % n == 0 and the
        final tick (:mod:`soft_gripper_ros.sim.lockstep.barrier`); the clock sends only those on
        this participant's tick topic (:func:`tick_topic`), and the messages of the ticks
        between are delivered at the next step.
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
        on_clock_lost: Callable[[float], None] | None = None,
        on_clock_back: Callable[[], None] | None = None,
        clock_timeout_s: float | None = None,
        step_every_ticks: int = 1,
        poll_inputs: bool = True,
    ) -> None:
        self.tick_topic = tick_topic(step_every_ticks)  # raises for a period < 1
        """The clock's topic this participant takes (:func:`tick_topic`)."""
        self.step_every_ticks = int(step_every_ticks)
        self.poll_inputs = bool(poll_inputs)
        self._poll_node: Node | None = None
        self._polled: list[tuple[str, Any]] = []  # (inbox topic, subscription) taken per tick
        self._node = node
        self._stop_check = stop_check
        self._on_lost = on_lost
        self._on_clock_lost = on_clock_lost
        self._on_clock_back = on_clock_back
        if clock_timeout_s is None:
            if not node.has_parameter(CLOCK_TIMEOUT_PARAM.name):
                from soft_gripper_ros.nodes.params import declare_and_read

                declare_and_read(node, [CLOCK_TIMEOUT_PARAM])
            clock_timeout_s = float(node.get_parameter(CLOCK_TIMEOUT_PARAM.name).value)
        self.clock_timeout_s = float(clock_timeout_s)
        self._last_clock_wall: float | None = None
        self.clock_lost = False
        """True while the clock watchdog has fired and no message of the clock came since."""
        self._instance = f"{os.getpid()}-{time.monotonic_ns()}"
        self._admitted = False  # stepped tick 0, or re-admitted by a rebase naming it
        self.first_tick_index = 0
        """The first tick this participant steps in its current admission (0, or the tick it
        rejoined at): its step has dt = 0 there."""
        self._pending_rebase: Tick | None = None
        self._rebase_since = 0.0
        self._released: dict[str, set[str]] = {}  # same-tick topic -> its lost writers
        self._dropped_nodes: set[str] = set()
        self._clock_dropped: set[str] = set()  # as the clock's last message said
        self._same_tick: set[str] = set()
        self._ready_check = ready_check
        self.name = name
        self._on_tick = on_tick
        self._required = list(required_inputs)
        self.external_node: Node | None = None
        """Node that carries the external (MessageInfo) subscriptions; None = ``node``."""
        self._undecided: list[tuple[str, Any, dict, int]] = []
        """External messages from a publisher not resolved yet (``_resolve_undecided``)."""
        self.keep_external_suffix = False
        """Deliver external messages as ``<topic>#external`` (the host echoes them)."""
        self._inbox = LockstepInbox()
        self._counter = PublishCounter()
        self._pending: Tick | None = None
        self._pending_since = 0.0  # wall time the pending tick arrived
        self._last_index = READY_TICK
        self._ros_clock = adopt_clock(node)
        self._ack_pub = node.create_publisher(
            DiagnosticStatus, ACK_TOPIC, SYNC_QOS, event_callbacks=no_pub_events()
        )
        node.create_subscription(
            DiagnosticStatus,
            self.tick_topic,
            self._on_tick_msg,
            SYNC_QOS,
            event_callbacks=no_sub_events(),
        )
        self._diag_pub = CountedPublisher(
            node.create_publisher(
                DiagnosticArray, "/diagnostics", LOCKSTEP_QOS, event_callbacks=no_pub_events()
            ),
            self._counter,
        )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._steady = steady
        self._ready_timer = node.create_timer(0.1, self._send_ready, clock=steady)
        self._wait_report_timer = node.create_timer(5.0, self._report_waiting, clock=steady)
        self._last_watchdog_wall = time.monotonic()
        self._watchdog_timer = node.create_timer(0.1, self._watchdog, clock=steady)
        self._retry_timer = node.create_timer(POLL_RETRY_S, self._on_retry, clock=steady)
        self._retry_timer.cancel()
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
        return CountedPublisher(
            self._node.create_publisher(msg_type, topic, qos, event_callbacks=no_pub_events()),
            self._counter,
        )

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
            if self._pending is not None or self._pending_rebase is not None:
                self._try_run()

        def counted_with_info(msg: Any, info: dict) -> None:
            name = holder["topic"]
            if self._from_participant(name, info) is False:
                return  # a user's transient-local publisher: taken by the external subscription
            self._inbox.push(name, msg)
            if self._pending is not None or self._pending_rebase is not None:
                self._try_run()

        def external_with_info(msg: Any, info: dict) -> None:
            name = holder["topic"]
            source = self._from_participant(name, info)
            if source is True:
                return  # a participant's message: taken (counted) by the counted subscription
            if source is None:
                # publisher not resolved yet (before tick 0 the participants are unknown): a
                # participant's message here would be taken twice; decided at the next tick
                self._undecided.append((name, msg, info, 0))
                return
            self._inbox.push(name + EXTERNAL_SUFFIX, msg)
            if self._pending is not None or self._pending_rebase is not None:
                self._try_run()

        if external == "drop":
            sub = self._node.create_subscription(
                msg_type, topic, counted_with_info, qos, raw=raw, event_callbacks=no_sub_events()
            )
            external = False
        elif external:
            # two subscriptions: the counted one requests LOCKSTEP_QOS (transient-local, manual-
            # by-topic liveliness), so it matches only the participants' writers, never a user's
            # (volatile or transient-local: automatic liveliness), and takes no MessageInfo (the
            # fast EventsExecutor can run it); the external one is
            # volatile so every user publisher matches, and the publisher of each message
            # (MessageInfo.publisher_gid) tells users' messages from the participants' it also
            # receives. It lives on ``external_node`` when one is given (a second node on a
            # SingleThreadedExecutor: rclpy 9.1's EventsExecutor rejects MessageInfo callbacks).
            sub = self._node.create_subscription(
                msg_type, topic, callback, LOCKSTEP_QOS, raw=raw, event_callbacks=no_sub_events()
            )
            node = self.external_node or self._node
            node.create_subscription(
                msg_type, topic, external_with_info, qos, raw=raw, event_callbacks=no_sub_events()
            )
        elif self.poll_inputs and not same_tick:
            if self._poll_node is None:
                self._poll_node = inputs_node(self._node)
            # the owner's resolution of the name (a relative name in its namespace)
            resolved = self._node.resolve_topic_name(topic)
            sub = self._poll_node.create_subscription(
                msg_type, resolved, callback, qos, raw=raw, event_callbacks=no_sub_events()
            )
            self._polled.append((sub.topic_name, sub))
        else:
            sub = self._node.create_subscription(
                msg_type, topic, callback, qos, raw=raw, event_callbacks=no_sub_events()
            )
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
        if self._pending is not None or self._pending_rebase is not None:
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
        if self._admitted:
            self._ready_timer.cancel()
            return
        if self._inputs_matched():
            self._send_ack(READY_TICK)

    def _send_ack(self, index: int, rebased: int | None = None) -> None:
        values = encode_counts(self._counter.snapshot())
        if index >= 0 and self._stop_check is not None and self._stop_check():
            values.append(KeyValue(key=STOP_KEY, value="1"))
        if index == READY_TICK:
            values.append(KeyValue(key=SAME_TICK_KEY, value=",".join(sorted(self._same_tick))))
            if self.step_every_ticks > 1:
                values.append(KeyValue(key=EVERY_KEY, value=str(self.step_every_ticks)))
        if rebased is not None:
            values.append(KeyValue(key=REBASED_KEY, value=str(rebased)))
        values.append(KeyValue(key=INSTANCE_KEY, value=self._instance))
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
        """The clock's set of dropped participants changed: stop waiting for same-tick inputs
        only lost participants publish (the input is missing from then on), wait for them again
        once their producer rejoined, and tell the node about new losses (safe state)."""
        new = sorted(dropped - self._dropped_nodes)
        self._dropped_nodes = set(dropped)
        for topic in list(self._same_tick):
            writers = {i.node_name for i in self._node.get_publishers_info_by_topic(topic)}
            if not writers or writers <= self._dropped_nodes:
                self._same_tick.discard(topic)
                self._released[topic] = writers & self._dropped_nodes or set(new)
                self._node.get_logger().error(
                    f"same-tick input {topic} lost its publisher ({sorted(writers)} dropped by "
                    "sim_clock): stepping without it"
                )
        for topic, lost in list(self._released.items()):
            if not lost & self._dropped_nodes:
                del self._released[topic]
                self._same_tick.add(topic)
                self._node.get_logger().info(
                    f"same-tick input {topic}: its publisher {sorted(lost)} rejoined"
                )
        if new and self._on_lost is not None:
            self._on_lost(new)

    def _expected(self, tick: Tick) -> dict[str, int]:
        expected = dict(tick.expected_counts)
        if not tick.final:
            for topic in self._same_tick:
                # one message per tick from the producer: this tick's on top of the counts
                # through the previous one (the counts survive a producer's rejoin); a topic
                # absent from the counts has no producer among the participants (an optional
                # input without its producer in the bench): nothing to wait for
                if topic in expected:
                    expected[topic] += 1
        return expected

    @property
    def finished(self) -> bool:
        """True once the run's final tick was processed."""
        return self._finished

    @property
    def admitted(self) -> bool:
        """True once the participant stepped tick 0 or was re-admitted by a rebase."""
        return self._admitted

    def publish_diagnostics(self, level: int, message: str, values: dict[str, str]) -> None:
        """A ``/diagnostics`` status of this participant's lockstep (counted)."""
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.status.append(
            DiagnosticStatus(
                level=level,
                name=f"{self._node.get_name()}/lockstep",
                message=message,
                hardware_id=self._node.get_name(),
                values=[KeyValue(key=k, value=v) for k, v in values.items()],
            )
        )
        self._diag_pub.publish(msg)

    def _clock_alive(self) -> None:
        self._last_clock_wall = time.monotonic()
        if self.clock_lost:
            self.clock_lost = False
            text = f"sim_clock is back after tick {self._last_index}: stepping again"
            self._node.get_logger().warning(text)
            self.publish_diagnostics(
                DiagnosticStatus.OK, text, {"cause": "clock back", "tick": str(self._last_index)}
            )
            if self._on_clock_back is not None:
                self._on_clock_back()

    def _watchdog(self) -> None:
        """Wall-time watchdog of the clock (between the first tick and the final one)."""
        now = time.monotonic()
        gap = now - self._last_watchdog_wall
        self._last_watchdog_wall = now
        if gap > OWN_STALL_S and self._last_clock_wall is not None:
            # this process did not run: not the clock's silence
            self._last_clock_wall = min(self._last_clock_wall + gap, now)
        reb = self._pending_rebase
        if reb is not None and now - self._rebase_since > REBASE_WAIT_S:
            # inputs that a dead writer acknowledged but never delivered: rebase without them
            self._apply_rebase(reb, force=True)
        if (
            not self.clock_timeout_s
            or self._last_clock_wall is None
            or not self._admitted
            or self._finished
            or self.clock_lost
        ):
            return
        silent = now - self._last_clock_wall
        if silent < self.clock_timeout_s:
            return
        self.clock_lost = True
        text = (
            f"no message from sim_clock for {silent:.2f} s (clock_timeout_s "
            f"{self.clock_timeout_s:g}) after tick {self._last_index}: "
            + ("safe state" if self._on_clock_lost is not None else "waiting")
        )
        self._node.get_logger().error(text)
        self.publish_diagnostics(
            DiagnosticStatus.ERROR,
            text,
            {
                "cause": "clock lost",
                "lost": "sim_clock",
                "silent_s": f"{silent:.3f}",
                "clock_timeout_s": f"{self.clock_timeout_s:g}",
                "tick": str(self._last_index),
            },
        )
        if self._on_clock_lost is not None:
            self._on_clock_lost(silent)

    def _on_tick_msg(self, msg: DiagnosticStatus) -> None:
        kind = msg.name or TICK_KIND
        if kind in (TICK_KIND, REBASE_KIND) and not self._participant_nodes:
            self._participant_nodes = msg_node_names(msg)
        if self._ticks_seen or self._admitted:
            self._clock_alive()
        self._clock_dropped = msg_dropped(msg) - {self._node.get_name()}
        if self._admitted and self.name in (msg_value(msg, OUT_KEY) or "").split(","):
            self._dropped_while_hung(msg)
            return
        if self._admitted and self._clock_dropped != self._dropped_nodes:
            self._handle_dropped(self._clock_dropped)
        if kind == HEARTBEAT_KIND:
            return
        if kind == DROPPED_KIND:
            self._try_run()  # a same-tick input may have been released
            return
        tick = msg_to_tick(msg)
        if tick.rebase is not None:
            self._on_rebase_msg(tick)
            return
        if tick.index <= self._last_index:
            return  # transient-local history replay of an old tick
        if not self._admitted and (tick.index != 0 or not self._tick0_is_mine(msg)):
            return  # a run in progress (or its history): wait to be re-admitted by a rebase
        if self._pending_rebase is not None:
            self._apply_rebase(self._pending_rebase, force=True)
        if self._ros_clock is not None:
            self._ros_clock.set_ros_time_override(
                Time(nanoseconds=tick.stamp_ns, clock_type=ClockType.ROS_TIME)
            )
        self._pending = tick
        self._pending_since = time.monotonic()
        self._try_run()

    def _dropped_while_hung(self, msg: DiagnosticStatus) -> None:
        """The clock dropped this participant (it hung past the timeout) and it runs again:
        safe state (its own loss, through ``on_lost``), then rejoin like a restarted process
        (counts from 0, the inbox reset at the rebase) from the state it is in."""
        me = self._node.get_name()
        text = (
            f"dropped by sim_clock at tick {msg.hardware_id} (no acknowledgement in time) after "
            f"tick {self._last_index}: safe state, rejoining"
        )
        self._node.get_logger().error(text)
        self.publish_diagnostics(
            DiagnosticStatus.ERROR, text, {"cause": "dropped", "tick": str(self._last_index)}
        )
        if self._on_lost is not None:
            self._on_lost([me])
        self._admitted = False
        self._pending = None
        self._pending_rebase = None
        self._counter.reset()
        self._instance = f"{os.getpid()}-{time.monotonic_ns()}"
        self._ready_timer.reset()

    def _tick0_is_mine(self, msg: DiagnosticStatus) -> bool:
        issued = msg_value(msg, INSTANCES_KEY)
        return issued is None or f"{self.name}:{self._instance}" in issued.split(",")

    def _on_rebase_msg(self, tick: Tick) -> None:
        me = f"{self.name}:{self._instance}"
        if not self._admitted:
            if me not in (tick.rebase or ()):
                return  # not this process's rejoin (an old one replayed from the history)
            # the transient-local history replay waiting on the polled subscriptions is
            # discarded with the rest of the inbox, not counted after the reset
            self.drain_inputs()
            changes = self._inbox.rebase(tick.expected_counts, reset=True)
            self._admitted = True
            if self._clock_dropped != self._dropped_nodes:
                self._handle_dropped(self._clock_dropped)  # e.g. a producer still lost
            self._last_index = tick.index - 1
            self.first_tick_index = tick.index
            self._last_clock_wall = time.monotonic()
            start = "its safe state" if self._ticks_seen else "the initial state"
            self._node.get_logger().warning(
                f"rejoined the lockstep at tick {tick.index}: stepping again from {start} "
                f"({len(changes)} input topics rebased)"
            )
            self._send_ack(self._last_index, rebased=tick.index)
            return
        if tick.index <= self._last_index:
            return
        self._pending_rebase = tick
        self._rebase_since = time.monotonic()
        self._apply_rebase(tick)

    def _apply_rebase(self, tick: Tick, force: bool = False) -> None:
        """Rebase the inbox on the counts through ``tick.index - 1`` once every message they
        count arrived (``force``: after ``REBASE_WAIT_S``, without the missing ones)."""
        self.drain_inputs()
        if not force and not self._inbox.ready(tick.expected_counts):
            self._not_ready(dict(tick.expected_counts))
            return
        self._pending_rebase = None
        changes = self._inbox.rebase(tick.expected_counts)
        if changes:
            self._node.get_logger().warning(
                f"rebase before tick {tick.index} (participants {list(tick.rebase or ())} "
                f"rejoin): inbox adjusted {changes} (+ skipped, - dropped)"
            )
        self._send_ack(self._last_index, rebased=tick.index)

    def _resolve_undecided(self) -> None:
        """External messages whose publisher was unknown when they came: a participant's are
        dropped (the counted subscription has them), a user's delivered; one still unknown
        after :data:`UNDECIDED_TICKS` ticks is a user's."""
        keep = []
        for name, msg, info, age in self._undecided:
            source = self._from_participant(name, info)
            if source is None and age < UNDECIDED_TICKS:
                keep.append((name, msg, info, age + 1))
            elif source is not True:
                self._inbox.push(name + EXTERNAL_SUFFIX, msg)
        self._undecided = keep

    def destroy(self) -> None:
        """Destroy the side node of the polled inputs (the owner destroys its own node)."""
        if self._poll_node is not None:
            self._poll_node.destroy_node()
            self._poll_node = None
            self._polled = []

    def drain_inputs(self) -> None:
        """Take every message waiting on the polled input subscriptions into the inbox (at a
        tick, a rebase, the waiting report and the recorder's flush at shutdown)."""
        push = self._inbox.push
        for name, sub in self._polled:
            while (got := take_direct(sub)) is not None:
                push(name, got[0])

    def _on_retry(self) -> None:
        self._retry_timer.cancel()
        self._try_run()

    def _not_ready(self, expected: dict[str, int]) -> None:
        """Inputs missing: look at the polled subscriptions again soon if one of them is
        behind (the others wake the executor when they come)."""
        if self._polled and any(
            self._inbox.received(name) < expected.get(name, 0) for name, _ in self._polled
        ):
            self._retry_timer.reset()

    def _try_run(self) -> None:
        if self._pending_rebase is not None:
            self._apply_rebase(self._pending_rebase)
            return
        tick = self._pending
        if tick is None:
            return
        self.drain_inputs()
        if self._undecided:
            self._resolve_undecided()
        if self._last_index < self.first_tick_index < tick.index:
            # admitted at a tick it does not step (a rebase between its steps), whose tick
            # topic skipped the ticks up to this one: this is the admission's first step (dt 0)
            self.first_tick_index = tick.index
        expected = self._expected(tick)
        if not self._inbox.ready(expected):
            self._not_ready(expected)
            return
        self._pending = None
        delivered = self._inbox.take(expected)
        if not self.keep_external_suffix:
            delivered = [
                (t[: -len(EXTERNAL_SUFFIX)] if t.endswith(EXTERNAL_SUFFIX) else t, m)
                for t, m in delivered
            ]
        self._admitted = True
        self._on_tick(tick, delivered)
        self._last_index = tick.index
        self._ticks_seen += 1
        self._last_clock_wall = time.monotonic()
        if tick.final:
            self._finished = True
        self._send_ack(tick.index)

    def _report_waiting(self) -> None:
        self.drain_inputs()
        tick = self._pending
        if tick is None:
            if self._last_index == READY_TICK and not self._inputs_matched():
                missing = [t for t in self._required if self._node.count_publishers(t) == 0]
                self._node.get_logger().warn(
                    f"not ready: no publisher yet on {missing} (start the node that publishes "
                    "them, e.g. `ros2 run soft_gripper_ros <executable>`; same ROS_DOMAIN_ID?)"
                )
            return
        waited = time.monotonic() - self._pending_since
        if waited < WAIT_REPORT_AFTER_S:
            return  # an input in flight, as at every tick: nothing to report
        self._node.get_logger().warn(
            f"tick {tick.index} waiting for inputs {self._inbox.waiting_for(self._expected(tick))}"
            f" (received, expected) for {waited:.1f} s"
        )
