"""The cavity reference bag (bags/cavity/pressure_sweep: the 003 pressure sweep recorded by
``bench_all`` in graph mode in its own process, scripts/record_cavity_bag.py, params.yaml beside
it): an independent reader opens it, an in-process replay reproduces it bit for bit (the same
settled sweep from both), and the bench's nodes over DDS (lockstep over ``/sim/tick``) reproduce
its first ticks exactly."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
import yaml
from same_numbers import assert_same_numbers

from soft_gripper_ros import cavity_report as rep
from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.sim.participants.cavity_bench import (
    CAVITY_ROLES,
    cavity_spec,
    load_cavity_bench,
    validate_cavity_bench,
)
from soft_gripper_ros.sim.participants.cavity_plant import JOINT_STATES_TOPIC

BAG = Path(__file__).resolve().parents[1] / "bags" / "cavity" / "pressure_sweep"
PARAMS = (
    yaml.safe_load((BAG / "params.yaml").read_text()) if (BAG / "params.yaml").is_file() else {}
)
SEED = PARAMS.get("/cavity_sensors", {}).get("ros__parameters", {}).get("seed", 1)
CFG = load_cavity_bench()
CHANNEL_OF = {a["name"]: a["channel"] for a in CFG["actuators"]}
LASER = "/sensors/laser/fingertip"
PRESSURE = "/sensors/pressure/p2"
CENTERLINE = "/cavity/centerline"

pytestmark = pytest.mark.skipif(not (BAG / "metadata.yaml").is_file(), reason="no cavity bag")


def _messages(topic: str) -> list:
    with BagReader(BAG) as reader:
        return list(reader.decoded_messages([topic]))


def test_rosbags_reads_every_message_of_the_cavity_bag() -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    n = 0
    names = set()
    with AnyReader([BAG], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic for c in reader.connections}
        assert {
            JOINT_STATES_TOPIC,
            "/cavity/tip_displacement",
            "/cavity/chamber_pressure",
            "/valves/p1/set_pressure",
            "/sensors/pressure/p1",
            LASER,
            "/grasp/status",
            "/cavity/shape",
            "/cavity/centerline",
        } <= topics
        assert not any(t.startswith("/_bench/") for t in topics)
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            n += 1
            if conn.topic == JOINT_STATES_TOPIC:
                names.add(tuple(msg.name))
    assert names == {("deg0", "deg5", "hybrid")}
    assert n == BagReader(BAG).message_count


@pytest.fixture(scope="module")
def replay():
    return rep.run_sweep(CFG, seed=SEED, record=(LASER, PRESSURE, "/grasp/status", CENTERLINE))


def test_replay_reproduces_the_cavity_bag(replay) -> None:
    points, info = replay
    recorded = info["recorded"]
    joints = _messages(JOINT_STATES_TOPIC)
    assert len(joints) == len(recorded[JOINT_STATES_TOPIC]) == info["ticks"]  # ticks 0..end
    stamps = [k * 10_000_000 for k, _ in recorded[JOINT_STATES_TOPIC]]
    assert [m.log_time_ns for m in joints] == stamps
    # bit for bit on the recording machine, within same_numbers.RTOL on another CPU
    for field in ("position", "velocity", "effort"):
        assert_same_numbers(
            np.array([getattr(m.message, field) for m in joints]),
            np.array([getattr(v, field) for _, v in recorded[JOINT_STATES_TOPIC]]),
        )
    pressures = [m.message.fluid_pressure for m in _messages(PRESSURE)]
    assert_same_numbers(pressures, [v.pressure_pa for _, v in recorded[PRESSURE]])
    assert_same_numbers(
        [m.message.range for m in _messages(LASER)], [v.range_m for _, v in recorded[LASER]]
    )
    lines = [
        [(q.position.x, q.position.y, q.position.z) for q in m.message.poses]
        for m in _messages(CENTERLINE)
    ]
    assert len(lines) > 100
    assert_same_numbers(lines, [list(v.xyz_m) for _, v in recorded[CENTERLINE]])
    # the recorded 3-D view draws the recorded centerlines of 0.04 s before, per actuator
    by_stamp = {
        m.log_time_ns: np.array(line) for m, line in zip(_messages(CENTERLINE), lines, strict=True)
    }
    for m in _messages("/cavity/shape")[1:]:
        stamp = m.message.markers[0].header.stamp
        want = by_stamp[stamp.sec * 1_000_000_000 + stamp.nanosec].reshape(3, -1, 3)
        strips = [k for k in m.message.markers if k.ns.startswith("finger/")]
        assert [k.ns for k in strips] == ["finger/deg0", "finger/deg5", "finger/hybrid"]
        for i, k in enumerate(strips):
            np.testing.assert_allclose(np.array([(q.x, q.y, q.z) for q in k.points]), want[i])
    # the report of the bag is the report of the run, and what the recording wrote beside it
    assert_same_numbers(rep.points_from_bag(CHANNEL_OF, BAG), points)
    rows = rep.summary_rows(points, rep.designs_of(CFG))
    assert_same_numbers(
        json.loads((BAG / "summary.json").read_text()), json.loads(json.dumps(rows))
    )
    assert len(points) == 21


@pytest.fixture
def cavity_registered(monkeypatch):
    """Gripper ``cavity`` known to grippers, the node executables and the bench-file check
    (what scripts/record_cavity_bag.py register_cavity does, undone after the test)."""
    from soft_gripper_ros.nodes import roles
    from soft_gripper_ros.sim import config
    from soft_gripper_ros.sim.participants import grippers

    spec = cavity_spec()
    monkeypatch.setitem(grippers.GRIPPERS, "cavity", spec)
    for role, node in spec.roles:
        monkeypatch.setitem(roles.EXECUTABLES, node, (role, spec.bench_config))
    original = config.validate_bench

    def validate_bench(data: Mapping, file: str) -> None:
        if isinstance(data, Mapping) and data.get("gripper") == "cavity":
            validate_cavity_bench(data, file)
            return
        original(data, file)

    monkeypatch.setattr(config, "validate_bench", validate_bench)
    config._load_cached.cache_clear()
    yield spec
    config._load_cached.cache_clear()


N_TICKS = 40  # the first load (4 kPa) charging, the actuators bending


@pytest.mark.ros
def test_ros_nodes_reproduce_the_bag_exactly(rclpy_context, cavity_registered) -> None:
    from rclpy.parameter import Parameter
    from test_nodes_inprocess import _spin_until

    from soft_gripper_ros.nodes.roles import make_node
    from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

    names = [n for _, n in CAVITY_ROLES]
    clock = SimClockNode(
        context=rclpy_context,
        parameter_overrides=[
            Parameter("participants", value=names),
            Parameter("tick_period_s", value=0.01),
            Parameter("startup_grace_s", value=0.3),
            Parameter("max_sim_time_s", value=N_TICKS * 0.01),
            Parameter("exit_when_finished", value=False),
        ],
    )
    sim = [Parameter("use_sim_time", value=True)]
    extra = {
        "cavity_controller": [Parameter("autostart", value=["pressure_sweep"])],
        "cavity_sensors": [Parameter("seed", value=SEED)],
    }
    nodes = [clock] + [
        make_node(n, context=rclpy_context, parameter_overrides=sim + extra.get(n, []))
        for n in names
    ]
    plant = nodes[2].participant
    try:
        assert _spin_until(rclpy_context, nodes, lambda: all(n.lock.finished for n in nodes[1:])), (
            "the lockstep did not finish"
        )
        state = plant.stand.x.copy()
        ticks = nodes[2].lock.last_tick_index
    finally:
        for n in nodes:
            n.destroy_node()
    assert ticks == N_TICKS + 1  # + the final tick
    # the bag's joint state of tick N_TICKS is the nodes' last state
    joints = [m for m in _messages(JOINT_STATES_TOPIC) if m.log_time_ns == N_TICKS * 10_000_000]
    _, _, theta, omega = plant.stand.split(state)
    assert_same_numbers(np.array(joints[0].message.position), theta)  # (see same_numbers)
    assert_same_numbers(np.array(joints[0].message.velocity), omega)
    assert theta.min() > 0.2  # and it did something: 4 kPa reached, the actuators bent
