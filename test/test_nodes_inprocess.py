"""The bench nodes on one in-process graph: lockstep over real DDS equals the pure graph."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from soft_gripper_ros.devices.status import WARN
from soft_gripper_ros.nodes.roles import NODE_NAMES, make_node
from soft_gripper_ros.nodes.sim_clock_node import SimClockNode
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.inprocess import Bench

pytestmark = pytest.mark.ros

ROLES = ["valve_bank", "plant", "sensors", "controller"]
PARTICIPANTS = [NODE_NAMES[r] for r in ROLES]
N_TICKS = 60
TICK_S = float(load_bench_config()["tick_period_s"])


def _graph(ctx, autostart, max_ticks=0):
    sim = [Parameter("use_sim_time", value=True)]
    clock = SimClockNode(
        context=ctx,
        parameter_overrides=[
            Parameter("participants", value=PARTICIPANTS),
            Parameter("tick_period_s", value=TICK_S),
            Parameter("startup_grace_s", value=0.3),
            Parameter("max_sim_time_s", value=max_ticks * TICK_S),
            Parameter("exit_when_finished", value=False),
        ],
    )
    nodes = [clock]
    for role in ROLES:
        extra = []
        if role == "controller" and autostart:
            extra = [Parameter("autostart", value=autostart)]
        nodes.append(make_node(role, context=ctx, parameter_overrides=sim + extra))
    return nodes


def _spin_until(ctx, nodes, predicate, timeout_s=120.0):
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
        for side in getattr(n, "message_info_nodes", ()):  # users' command subscriptions
            ex.add_node(side)
    deadline = time.monotonic() + timeout_s
    try:
        while not predicate() and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
    finally:
        ex.shutdown()
    return predicate()


def test_ros_graph_reproduces_the_pure_graph_exactly(rclpy_context) -> None:
    nodes = _graph(rclpy_context, ["close"], max_ticks=N_TICKS)
    plant, ctl = nodes[2], nodes[4]
    try:
        # max_sim_time_s: tick N is the last stepped one, N + 1 the final (flush) tick
        assert _spin_until(rclpy_context, nodes, lambda: all(n.lock.finished for n in nodes[1:])), (
            "the lockstep did not finish"
        )
        assert plant.lock.last_tick_index == N_TICKS + 1
        ros_state = plant.participant.core.plant.state().copy()
    finally:
        for n in nodes:
            n.destroy_node()
    bench = Bench(autostart=["close"])
    for _ in range(N_TICKS + 1):
        bench.step()
    bench_state = bench.plant.core.plant.state()
    np.testing.assert_array_equal(ros_state, bench_state)
    assert ctl.participant.core.sequencer.running or ctl.participant.core.autostart_done
    # the controller closed the fingers: pressure in the p1 chambers rose above atmosphere
    assert bench.plant.core.outputs().chamber_pressure_pa[0] > 101325.0 + 1000.0


def test_bad_valve_command_is_rejected_and_the_node_keeps_running(rclpy_context) -> None:
    ctx = rclpy_context
    nodes = _graph(ctx, [])
    valve = nodes[1]
    helper = nodes[0]
    pub = helper.create_publisher(Float64, "/valves/p1/set_pressure", 10)
    core = valve.participant.core
    try:
        assert _spin_until(ctx, nodes, lambda: valve.lock.last_tick_index >= 5)
        assert _spin_until(ctx, nodes, lambda: pub.get_subscription_count() > 0, 30.0)
        pub.publish(Float64(data=math.nan))
        start = valve.lock.last_tick_index
        assert _spin_until(ctx, nodes, lambda: valve.lock.last_tick_index >= start + 10)
        status = core.statuses()["p1"]
        assert status.level == WARN
        assert "nan" in status.message.lower() and "[" in status.message
        # a good command afterwards is accepted, the node is alive and ticking
        pub.publish(Float64(data=50e3))
        start = valve.lock.last_tick_index
        assert _spin_until(ctx, nodes, lambda: valve.lock.last_tick_index >= start + 10)
        assert core.channels["p1"].read().setpoint_gauge_pa == pytest.approx(50e3, abs=200)
    finally:
        for n in nodes:
            n.destroy_node()
