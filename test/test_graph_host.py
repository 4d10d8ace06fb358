"""``bench_all``'s graph mode (:class:`soft_gripper_ros.nodes.graph_host.GraphHost`) on real DDS
in one process: the nodes' clocks follow the ticks without ``/clock`` subscriptions, users'
commands are taken from side nodes, and a recorder with no topic list records every topic."""

from __future__ import annotations

import time

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.bag.recorder import RecorderCore
from soft_gripper_ros.nodes.graph_host import GraphHost
from soft_gripper_ros.nodes.roles import EXECUTABLES, NODE_NAMES, role_factory
from soft_gripper_ros.sim.config import load_bench_config

pytestmark = pytest.mark.ros

ROLES = ["valve_bank", "plant", "sensors", "controller"]
TICK_NS = int(round(float(load_bench_config()["tick_period_s"]) * 1e9))


def _host(ctx, bag_dir):
    sim = [Parameter("use_sim_time", value=True)]
    clock = Node("sim_clock", context=ctx, parameter_overrides=sim)
    parts, nodes = [], []
    for role in ROLES:
        name = NODE_NAMES[role]
        node = Node(name, context=ctx, parameter_overrides=sim)
        r, bench = EXECUTABLES[name]
        parts.append(role_factory(r, name, bench)(node))
        nodes.append(node)
    recorder = RecorderCore.create(str(bag_dir), compression=None, overwrite=True)
    return GraphHost(parts, nodes, TICK_NS, clock, None, recorder), recorder


def test_graph_mode_clocks_users_and_recorder(rclpy_context, tmp_path) -> None:
    from rclpy.executors import SingleThreadedExecutor

    host, recorder = _host(rclpy_context, tmp_path / "bag")
    user = Node("a_user", context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    for n in host.nodes:
        ex.add_node(n)
    try:
        # no hosted node keeps a /clock subscription; their users' subscriptions are on side
        # nodes that no executor spins
        assert not [s for n in host.nodes for s in n.subscriptions if s.topic_name == "/clock"]
        valve_side = host.side_nodes["valve_bank"]
        assert valve_side.get_name() == "valve_bank_users"
        assert "/valves/p1/set_pressure" in {s.topic_name for s in valve_side.subscriptions}
        pub = user.create_publisher(Float64, "/valves/p1/set_pressure", 10)
        deadline = time.monotonic() + 20.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.02)
        for _ in range(3):
            ex.spin_once(timeout_sec=0.0)
            host.drain_users()
            host.step()
        assert host.graph.tick_index == 2  # ticks 0, 1, 2
        for n in host.nodes:  # every node's clock is at the last tick
            assert n.get_clock().now().nanoseconds == 2 * TICK_NS
        pub.publish(Float64(data=50e3))
        taken = 0
        deadline = time.monotonic() + 20.0
        while taken == 0 and time.monotonic() < deadline:
            taken = host.drain_users()
            time.sleep(0.01)
        assert taken == 1
        host.step()  # tick 3 applies it (and republishes it, recorded)
        for _ in range(5):
            host.step()
    finally:
        recorder.finish()
        ex.shutdown()
        user.destroy_node()
        host.destroy()
    with BagReader(tmp_path / "bag") as reader:
        topics = {}
        for m in reader.messages():
            topics.setdefault(m.topic, []).append(m)
    # no topic list: every topic the graph publishes, none of the internal couplings
    assert {"/egripper/joint_states", "/sensors/pressure/p1", "/grasp/status"} <= set(topics)
    assert not [t for t in topics if t.startswith("/_")]
    (applied,) = topics["/valves/p1/set_pressure"]
    assert applied.log_time_ns == 3 * TICK_NS  # stamped with the tick that applied it
