"""The lockstep barrier over real DDS (in-process graph): each hop costs exactly one tick."""

from __future__ import annotations

import time

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Int64

from soft_gripper_ros.nodes.lockstep_ros import LockstepParticipant
from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

pytestmark = pytest.mark.ros


class Producer(Node):
    def __init__(self, **kw) -> None:
        super().__init__("producer", **kw)
        self.lock = LockstepParticipant(self, "producer", self.on_tick)
        self.pub = self.lock.publisher(Int64, "/toy/value")

    def on_tick(self, tick, delivered) -> None:
        # publish twice on even ticks: the consumer must get both, never early
        for _ in range(1 + (tick.index % 2 == 0)):
            self.pub.publish(Int64(data=tick.index))


class Consumer(Node):
    def __init__(self, **kw) -> None:
        super().__init__("consumer", **kw)
        self.lock = LockstepParticipant(self, "consumer", self.on_tick, ["/toy/value"])
        self.lock.subscribe(Int64, "/toy/value")
        self.log: list[tuple[int, list[int]]] = []

    def on_tick(self, tick, delivered) -> None:
        self.log.append((tick.index, [m.data for _, m in delivered]))


def test_messages_arrive_exactly_one_tick_later(rclpy_context) -> None:
    from rclpy.executors import SingleThreadedExecutor

    ctx = rclpy_context
    clock = SimClockNode(
        context=ctx,
        parameter_overrides=[
            Parameter("participants", value=["producer", "consumer"]),
            Parameter("startup_grace_s", value=0.2),
        ],
    )
    prod, cons = Producer(context=ctx), Consumer(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    for n in (clock, prod, cons):
        ex.add_node(n)
    deadline = time.monotonic() + 60.0
    try:
        while len(cons.log) < 40 and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
    finally:
        ex.shutdown()
        for n in (clock, prod, cons):
            n.destroy_node()
    assert len(cons.log) >= 40, f"only {len(cons.log)} ticks in 60 s"
    for index, values in cons.log[:40]:
        expected = [] if index == 0 else [index - 1] * (1 + ((index - 1) % 2 == 0))
        assert values == expected, (index, values)


def test_a_participant_takes_its_time_from_the_tick_not_from_clock(rclpy_context) -> None:
    """adopt_clock: a use_sim_time participant has no /clock subscription; the tick that runs
    sets its ROS time to t_k (a heartbeat or an old tick does not); without use_sim_time the
    node keeps its own time and nothing is removed."""
    from soft_gripper_ros.nodes.lockstep_ros import notice_msg, tick_to_msg
    from soft_gripper_ros.sim.lockstep.barrier import Tick

    sim = Node(
        "time_probe",
        context=rclpy_context,
        parameter_overrides=[Parameter("use_sim_time", value=True)],
    )
    wall = Node("wall_probe", context=rclpy_context)
    seen: list[int] = []
    try:
        assert any(s.topic_name == "/clock" for s in sim.subscriptions)  # its time source's
        lock = LockstepParticipant(
            sim, "probe", lambda tick, d: seen.append(sim.get_clock().now().nanoseconds)
        )
        assert not any(s.topic_name == "/clock" for s in sim.subscriptions)
        assert sim.get_clock().now().nanoseconds == 0
        lock._on_tick_msg(tick_to_msg(Tick(0, 0, {}), ["time_probe"]))
        lock._on_tick_msg(tick_to_msg(Tick(1, 10_000_000, {}), ["time_probe"]))
        lock._on_tick_msg(tick_to_msg(Tick(2, 20_000_000, {}), ["time_probe"]))
        assert seen == [0, 10_000_000, 20_000_000]  # each step sees its own tick's time
        lock._on_tick_msg(notice_msg("heartbeat", 2, (), "waiting"))
        lock._on_tick_msg(tick_to_msg(Tick(1, 10_000_000, {}), ["time_probe"]))  # history
        assert sim.get_clock().now().nanoseconds == 20_000_000

        clock_subs = [s for s in wall.subscriptions if s.topic_name == "/clock"]
        before = wall.get_clock().now().nanoseconds
        LockstepParticipant(wall, "wall", lambda tick, d: None)
        assert [s for s in wall.subscriptions if s.topic_name == "/clock"] == clock_subs
        assert wall.get_clock().now().nanoseconds >= before > 0  # still system time
    finally:
        sim.destroy_node()
        wall.destroy_node()


def test_counts_travel_as_one_entry_and_round_trip() -> None:
    """The tick's and the acks' cumulative counts are one '@counts' key-value (topic=count;...),
    sorted, and decode back exactly; other '@' entries are not counts."""
    from diagnostic_msgs.msg import KeyValue

    from soft_gripper_ros.nodes.lockstep_ros import (
        COUNTS_KEY,
        decode_counts,
        encode_counts,
        msg_to_tick,
        tick_to_msg,
    )
    from soft_gripper_ros.sim.lockstep.barrier import Tick

    counts = {"/b/x": 3, "/a/y_z": 12345678901, "/diagnostics": 0}
    values = encode_counts(counts)
    assert [kv.key for kv in values] == [COUNTS_KEY]
    assert values[0].value == "/a/y_z=12345678901;/b/x=3;/diagnostics=0"
    assert decode_counts([KeyValue(key="@nodes", value="a=1"), *values]) == counts
    assert decode_counts(encode_counts({})) == {} and decode_counts([]) == {}
    tick = msg_to_tick(tick_to_msg(Tick(7, 70_000_000, counts, final=True), ["n1", "n2"]))
    assert (tick.index, tick.stamp_ns, dict(tick.expected_counts), tick.final) == (
        7,
        70_000_000,
        counts,
        True,
    )


class _PolledProbe:
    """A participant ``probe`` with one polled Int64 input, the executor of its node, and a
    second node publishing that input as a participant does (LOCKSTEP_QOS)."""

    def __init__(self, ctx, name: str, topic: str, history: tuple[int, ...] = ()) -> None:
        from rclpy.executors import SingleThreadedExecutor

        from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS

        self.name = name
        self.node = Node(name, context=ctx)
        self.source = Node(f"{name}_source", context=ctx)
        self.steps: list[tuple[int, list[int]]] = []
        self.lock = LockstepParticipant(
            self.node,
            "probe",
            lambda tick, d: self.steps.append((tick.index, [m.data for _, m in d])),
        )
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.topic = self.lock.subscribe(Int64, topic)
        self.pub = self.source.create_publisher(Int64, self.topic, LOCKSTEP_QOS)
        for value in history:  # published before the probe matched (transient local)
            self.pub.publish(Int64(data=value))
        self.deadline = time.monotonic() + 20.0
        self.spin_until(lambda: self.pub.get_subscription_count() >= 1)

    def spin_until(self, done) -> None:  # noqa: ANN001
        while not done() and time.monotonic() < self.deadline:
            self.ex.spin_once(timeout_sec=0.05)

    def tick(self, tick, **kw) -> None:  # noqa: ANN001
        from soft_gripper_ros.nodes.lockstep_ros import tick_to_msg

        self.lock._on_tick_msg(tick_to_msg(tick, [self.name], **kw))  # noqa: SLF001

    def close(self) -> None:
        self.ex.shutdown()
        self.lock.destroy()
        self.node.destroy_node()
        self.source.destroy_node()


def test_a_polled_input_late_for_its_tick_is_taken_when_it_comes(rclpy_context) -> None:
    """poll_inputs (the default): a next-tick input lives on the side node no executor spins;
    the tick takes what is there, and an input its counts say is still missing is looked for
    again (every POLL_RETRY_S of wall time) until it arrives: the step waits for it, never
    goes without it."""
    from soft_gripper_ros.sim.lockstep.barrier import Tick

    probe = _PolledProbe(rclpy_context, "poll_probe", "/toy/polled")
    try:
        topic = probe.topic
        assert not any(s.topic_name == topic for s in probe.node.subscriptions)  # side node
        assert probe.pub.get_subscription_count() == 1
        probe.tick(Tick(0, 0, {}))
        assert probe.steps == [(0, [])]
        probe.tick(Tick(1, 10_000_000, {topic: 1}))
        for _ in range(5):
            probe.ex.spin_once(timeout_sec=0.01)
        assert probe.steps == [(0, [])]  # the message the counts name has not been published
        probe.pub.publish(Int64(data=7))
        probe.spin_until(lambda: len(probe.steps) >= 2)
        assert probe.steps == [(0, []), (1, [7])]
    finally:
        probe.close()


def test_a_rejoining_participant_discards_the_polled_history(rclpy_context) -> None:
    """A restarted participant's transient-local history replay (the messages before its rejoin)
    is discarded at the rebase also when it still waits on the polled subscriptions: the first
    tick after the rejoin delivers only what was published after it."""
    from soft_gripper_ros.sim.lockstep.barrier import Tick

    probe = _PolledProbe(rclpy_context, "rejoin_probe", "/toy/history", history=(1, 2, 3))
    try:
        topic = probe.topic
        for _ in range(10):  # the history reaches the reader's queue (nobody takes it)
            probe.ex.spin_once(timeout_sec=0.02)
        instance = {"probe": probe.lock._instance}  # noqa: SLF001 - the rejoin names it
        probe.tick(Tick(5, 50_000_000, {topic: 3}, rebase=("probe",)), instances=instance)
        probe.pub.publish(Int64(data=4))
        probe.tick(Tick(5, 50_000_000, {topic: 4}))
        probe.spin_until(lambda: bool(probe.steps))
        assert probe.steps == [(5, [4])]
    finally:
        probe.close()
