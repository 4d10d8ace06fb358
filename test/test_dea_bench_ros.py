"""The DEA bench's nodes (hv_amplifier, dea_plant, bench_camera, dea_controller) on one executor
with the sim clock: the lockstep over real DDS equals the in-process graph bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.parameter import Parameter

from soft_gripper_ros.nodes.roles import EXECUTABLES, make_node
from soft_gripper_ros.nodes.sim_clock_node import SimClockNode
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.participants.grippers import BuildOptions, gripper

pytestmark = pytest.mark.ros

SPEC = gripper("dea")
N_TICKS = 80  # "close": arm, 0 -> 5.4 kV at 10.8 kV/s (current-limited), camera frames
TICK_S = 0.01
SEED = 7  # the camera's pixel-noise seed, on both sides


def test_dea_executables_are_derived_from_the_spec() -> None:
    for role, node in SPEC.roles:
        assert EXECUTABLES[node] == (role, "dea_bench.yaml")


def _nodes(ctx, names=SPEC.node_names, max_ticks=N_TICKS, autostart=("close",)):
    """The sim clock and the DEA nodes ``names`` (in the spec's order)."""
    clock = SimClockNode(
        context=ctx,
        parameter_overrides=[
            Parameter("participants", value=list(names)),
            Parameter("tick_period_s", value=TICK_S),
            Parameter("startup_grace_s", value=0.3),
            Parameter("max_sim_time_s", value=max_ticks * TICK_S),
            Parameter("exit_when_finished", value=False),
        ],
    )
    sim = [Parameter("use_sim_time", value=True)]
    nodes = [clock]
    for name in names:
        extra = []
        if name == "dea_controller":
            extra = [Parameter("autostart", value=list(autostart))]
        if name == "bench_camera":
            extra = [Parameter("seed", value=SEED)]
        nodes.append(make_node(name, context=ctx, parameter_overrides=sim + extra))
    return nodes


def _spin_until(ctx, nodes, predicate, timeout_s=180.0):
    # the E-Gripper tests' helper (test/ is on sys.path under pytest), a longer default
    from test_nodes_inprocess import _spin_until as spin

    return spin(ctx, nodes, predicate, timeout_s)


def test_ros_graph_reproduces_the_in_process_graph_exactly(rclpy_context) -> None:
    nodes = _nodes(rclpy_context)
    by_name = {n.get_name(): n.participant for n in nodes[1:]}
    amp, plant, cam, ctl = (
        by_name[SPEC.node_name(r)] for r in ("amplifier", "plant", "camera", "controller")
    )
    try:
        assert _spin_until(rclpy_context, nodes, lambda: all(n.lock.finished for n in nodes[1:])), (
            "the lockstep did not finish"
        )
        assert nodes[2].lock.last_tick_index == N_TICKS + 1
        ros = {
            "state": plant.plant.state.copy(),
            "volts": amp.channels["hv"].monitor_v,
            "current": amp.channels["hv"].dev.output_current_a,
            "bending": cam.last_bending,
            "frames": cam.frames,
            "aux": dict(ctl.core.aux),
            "events": list(amp.events),
        }
    finally:
        for n in nodes:
            n.destroy_node()
    bench = GripperBench("dea", options=BuildOptions(autostart=("close",), seed=SEED))
    for _ in range(N_TICKS + 1):
        bench.step()
    np.testing.assert_array_equal(ros["state"], bench.role("plant").plant.state)
    b_amp, b_cam = bench.role("amplifier"), bench.role("camera")
    assert ros["volts"] == b_amp.channels["hv"].monitor_v
    assert ros["current"] == b_amp.channels["hv"].dev.output_current_a
    assert repr(ros["bending"]) == repr(b_cam.last_bending) and ros["frames"] == b_cam.frames > 0
    assert repr(ros["aux"]) == repr(bench.controller.core.aux)  # nan-safe, bit-exact floats
    assert ros["events"] == b_amp.events
    # and it did something: armed, charged towards 5.4 kV, the fingers bent
    assert ros["volts"] > 4000.0
    assert float(ros["state"][1]) > 0.1


def test_arm_service_and_a_users_voltage_command_over_ros(rclpy_context) -> None:
    from std_msgs.msg import Float64
    from std_srvs.srv import SetBool

    ctx = rclpy_context
    # no controller: the user is the only one commanding the amplifier
    names = [SPEC.node_name(r) for r in ("faults", "amplifier", "plant")]
    nodes = _nodes(ctx, names, max_ticks=0)
    amp_node = nodes[2]
    amp = amp_node.participant
    pub = nodes[0].create_publisher(Float64, "/hv/hv/set_voltage", 10)
    client = nodes[0].create_client(SetBool, "/hv/arm")
    try:
        assert _spin_until(ctx, nodes, lambda: amp_node.lock.last_tick_index >= 5, 60.0)
        assert _spin_until(ctx, nodes, lambda: pub.get_subscription_count() > 0, 30.0)
        pub.publish(Float64(data=3000.0))  # refused: disarmed
        start = amp_node.lock.last_tick_index
        assert _spin_until(ctx, nodes, lambda: amp_node.lock.last_tick_index >= start + 10)
        assert amp.channels["hv"].monitor_v == 0.0
        assert "disarmed" in amp.statuses()["hv"].message
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetBool.Request(data=True))
        assert _spin_until(ctx, nodes, future.done, 30.0)
        assert future.result().success
        assert _spin_until(ctx, nodes, lambda: amp.armed, 30.0)
        pub.publish(Float64(data=3000.0))
        assert _spin_until(ctx, nodes, lambda: amp.channels["hv"].monitor_v > 2900.0, 60.0)
    finally:
        for n in nodes:
            n.destroy_node()
