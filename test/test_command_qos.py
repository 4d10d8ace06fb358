"""Which writers reach a counted subscription: only the participants' (issue 8, "the record is
true"). A counted input of an external topic has two subscriptions on the participant's node:
the counted one (LOCKSTEP_QOS) and the users' one (volatile). A user's publisher, volatile *or*
transient-local, must meet only the users' one; else a transient-local user's messages are
taken twice, once as if a participant had sent them (the counted inbox then delivers a user's
message in a participant's place and the participant's a tick late)."""

from __future__ import annotations

import time

import pytest

from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.ports import PortKind, PortSpec, Published, TickInputs

TOPIC = "/q/set_pressure"


class _Sink(Participant):
    """One external command input (as a valve channel's setpoint)."""

    default_name = "sink"

    def inputs(self) -> list[PortSpec]:
        return [PortSpec(TOPIC, PortKind.SCALAR, "Pa", external=True)]

    def outputs(self) -> list[PortSpec]:
        return []

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        return []


@pytest.mark.ros
def test_a_users_publisher_of_any_durability_meets_only_the_users_subscription(
    rclpy_context,
) -> None:
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from std_msgs.msg import Float64

    from soft_gripper_ros.nodes.host import ParticipantNode
    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS

    host = ParticipantNode(_Sink(), "sink", context=rclpy_context)
    user = Node("user", context=rclpy_context)
    other = Node("other_participant", context=rclpy_context)
    volatile = user.create_publisher(Float64, TOPIC, 10)  # `ros2 topic pub`'s default
    latched = user.create_publisher(
        Float64, TOPIC, QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    )
    ours = other.create_publisher(Float64, TOPIC, LOCKSTEP_QOS)  # a participant's writer
    ex = SingleThreadedExecutor(context=rclpy_context)
    for n in (host, user, other):
        ex.add_node(n)
    try:
        # discovery in one process: wait until the participant's writer met both subscriptions
        # and each user's writer met at least one (a safety net, not a deadline)
        end = time.monotonic() + 30.0
        while time.monotonic() < end and not (
            ours.get_subscription_count() == 2
            and volatile.get_subscription_count() >= 1
            and latched.get_subscription_count() >= 1
        ):
            ex.spin_once(timeout_sec=0.05)
        for _ in range(20):  # a few more turns: a late match would show here
            ex.spin_once(timeout_sec=0.01)
        assert ours.get_subscription_count() == 2  # counted + users'
        assert volatile.get_subscription_count() == 1  # users' only
        assert latched.get_subscription_count() == 1  # users' only (was 2: counted too)
    finally:
        ex.shutdown()
        for n in (host, user, other):
            n.destroy_node()
