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
