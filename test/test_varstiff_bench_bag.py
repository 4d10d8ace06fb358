"""The variable-stiffness reference bag (bags/varstiff/stiffen_and_hold: 002 Sec. 7.2's bend at
60 kPa, jam at -30 kPa and hold, recorded by ``soft-gripper demo --gripper varstiff`` with every
node its own process, ``make reference-bags``; params.yaml beside it): an independent reader
opens it, an in-process replay of the same run reproduces it bit for bit, and the controller's
recorded commands played into the bench's processes reproduce its joint states."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
from same_numbers import assert_same_numbers

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.models.varstiff import VarStiffStatics
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.inprocess import result_dicts
from soft_gripper_ros.sim.participants.grippers import (
    BuildOptions,
    gripper,
    load_varstiff_bench,
    varstiff_params,
)
from soft_gripper_ros.sim.participants.varstiff_plant import MOUNT_RADIUS_M

BAG = Path(__file__).resolve().parents[1] / "bags" / "varstiff" / "stiffen_and_hold"
SEED = 1  # varstiff_sensors seed of bags/varstiff/stiffen_and_hold/params.yaml
REPLAY_S = 1.5
"""Simulated seconds replayed across processes (the 60 kPa fill and the bend)."""

pytestmark = pytest.mark.skipif(not (BAG / "metadata.yaml").is_file(), reason="no varstiff bag")


def _messages(topic: str) -> list:
    with BagReader(BAG) as reader:
        return list(reader.decoded_messages([topic]))


@pytest.fixture(scope="module")
def replay():
    bench = GripperBench(
        "varstiff",
        config=load_varstiff_bench(),
        options=BuildOptions(autostart=("stiffen_and_hold",), seed=SEED),
        record_topics=(
            "/varstiff/joint_states",
            "/sensors/pressure/vac",
            "/valves/vac/set_pressure",
            "/varstiff/centerline",
        ),
    )
    return bench, bench.run(max_sim_time_s=30.0)


def test_rosbags_reads_every_message_of_the_varstiff_bag() -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    n = 0
    with AnyReader([BAG], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic for c in reader.connections}
        assert {
            "/varstiff/joint_states",
            "/varstiff/state",
            "/sensors/pressure/pa",
            "/sensors/pressure/vac",
            "/valves/vac/set_pressure",
            "/rig/module_attached",
            "/grasp/result",
            "/varstiff/shape",
            "/varstiff/centerline",
            "/varstiff/container_pose",
        } <= topics
        per_topic: dict[str, int] = {}
        for conn, _t, raw in reader.messages():
            n += 1
            per_topic[conn.topic] = per_topic.get(conn.topic, 0) + 1
            if per_topic[conn.topic] > 20:  # every message counted, the first 20 decoded
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/varstiff/state":
                assert msg.layout.dim[0].label.split(",")[0] == "actuator_pressure_pa"
    assert n == BagReader(BAG).message_count


def test_replay_reproduces_the_varstiff_bag(replay) -> None:
    """The replay gives the bag's numbers (bit for bit on the recording machine, within
    same_numbers.RTOL on another CPU: numpy's SIMD kernels differ)."""
    bench, result = replay
    rows = [json.loads(m.message.data) for m in _messages("/grasp/result")]
    assert_same_numbers(rows, json.loads(json.dumps(result_dicts(result.results))))
    joints = [np.array(m.message.position) for m in _messages("/varstiff/joint_states")]
    again = [np.array(v.position) for _, v in bench.recorded["/varstiff/joint_states"]]
    assert_same_numbers(np.array(joints), np.array(again[: len(joints)]))
    vac = [m.message.fluid_pressure for m in _messages("/sensors/pressure/vac")]
    assert_same_numbers(
        vac, [v.pressure_pa for _, v in bench.recorded["/sensors/pressure/vac"]][: len(vac)]
    )
    setpoints = [m.message.data for m in _messages("/valves/vac/set_pressure")]
    assert setpoints == [v for _, v in bench.recorded["/valves/vac/set_pressure"]] == [-30e3, 0.0]
    lines = [
        [(q.position.x, q.position.y, q.position.z) for q in m.message.poses]
        for m in _messages("/varstiff/centerline")
    ]
    again_lines = [list(v.xyz_m) for _, v in bench.recorded["/varstiff/centerline"]]
    assert len(lines) > 100
    assert_same_numbers(lines, again_lines[: len(lines)])


def test_the_bag_holds_the_3d_view_of_the_run() -> None:
    """Each recorded MarkerArray draws the recorded centerline of 0.04 s before, 4 fingers."""
    lines = {
        m.log_time_ns: np.array(
            [(q.position.x, q.position.y, q.position.z) for q in m.message.poses]
        )
        for m in _messages("/varstiff/centerline")
    }
    arrays = _messages("/varstiff/shape")
    assert len(arrays) == len(lines) > 100
    bent = 0.0
    for m in arrays[1:]:
        stamp = m.message.markers[0].header.stamp
        t_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        assert t_ns == m.log_time_ns - 40_000_000
        strips = [k for k in m.message.markers if k.ns.startswith("finger/")]
        assert [k.ns for k in strips] == ["finger/f0", "finger/f1", "finger/f2", "finger/f3"]
        want = lines[t_ns].reshape(4, -1, 3)
        for i, k in enumerate(strips):
            got = np.array([(q.x, q.y, q.z) for q in k.points])
            np.testing.assert_allclose(got, want[i], atol=1e-12)
        inward = MOUNT_RADIUS_M - np.hypot(want[:, -1, 0], want[:, -1, 1])
        bent = max(bent, float(inward.min()))
    assert bent > 0.05  # the tips moved > 50 mm towards the axis: the view shows the bend


def test_stiffen_and_hold_stiffens_and_holds_the_shape(replay) -> None:
    _, result = replay
    bends = [r for r in result.results if r.quantity == "bending_angle"]  # in time order
    assert [(r.condition["pa_kpa"], r.condition["pv_kpa"]) for r in bends] == [
        (60.0, 0.0),
        (60.0, -30.0),
        (60.0, -30.0),
        (0.0, 0.0),
    ]
    free, jammed, held, released = (r.value for r in bends)
    statics = VarStiffStatics(
        varstiff_params(load_varstiff_bench()).with_mode("variable_stiffness")
    )
    assert free == pytest.approx(statics.equilibrium_angle_rad(60e3), abs=1e-3)
    assert abs(jammed - free) < 1e-3 and abs(held - jammed) < 1e-3  # jamming keeps the shape
    assert abs(released) < 0.01
    probe = {r.condition["pv_kpa"]: r.value for r in result.results if r.quantity == "stiffness"}
    model = {
        r.condition["pv_kpa"]: r.value for r in result.results if r.quantity == "model_stiffness"
    }
    assert probe[-30.0] > 5.0 * probe[0.0]  # the jammed module stiffens the finger
    # the probe (tangent at 0.05 N m) and 002 Eq. (29) (secant over 5 deg) agree within 15 %
    assert probe[-30.0] == pytest.approx(model[-30.0], rel=0.15)


@pytest.mark.multiprocess
def test_replaying_the_commands_across_processes_reproduces_the_states(tmp_path: Path) -> None:
    """The controller's recorded commands, played by ``player`` into the bench's own processes
    (valve bank, vacuum valve, plant, sensors), give the recorded joint states."""
    from soft_gripper_ros.demo import bench_processes, bench_topics, gripper_bench_config
    from soft_gripper_ros.sim.config import ConfigError, load_bench_config
    from soft_gripper_ros.sim.launcher import Launcher, LaunchError, ProcessSpec, resolve_executable

    spec = gripper("varstiff")
    try:  # the ROS nodes load their bench with sim.config.load_bench_config
        load_bench_config(spec.bench_config)
        for node in spec.node_names:
            resolve_executable(node)
    except (ConfigError, LaunchError) as exc:
        pytest.skip(f"varstiff nodes not installed/loadable yet: {exc}")
    bench_nodes = [n for n in spec.node_names if n != spec.node_name("controller")]
    specs = bench_processes(
        tmp_path,
        [],
        0.0,
        seed=SEED,
        record=True,
        max_sim_time_s=REPLAY_S,
        overrides={
            "sim_clock": {"participants": [*bench_nodes, "player", "recorder"]},
            "recorder": {
                "topics": [
                    t
                    for t in bench_topics(gripper_bench_config(spec))
                    if not t.startswith("/grasp/")
                ]
            },
            "player": {
                "bag": str(BAG),
                "topics": [
                    t
                    for t in BagReader(BAG).topics
                    if t.startswith("/valves/") or t.startswith("/rig/")
                ],
            },
        },
        gripper_name="varstiff",
    )
    specs = [s for s in specs if s.name != spec.node_name("controller")]
    params = next(a for a in specs[0].args if a.endswith("params.yaml"))
    specs.append(ProcessSpec("player", "player", ["--ros-args", "--params-file", params]))
    with Launcher(tmp_path / "logs") as launcher:
        for s in specs:
            launcher.start(s)
        deadline = time.monotonic() + 300
        try:
            while launcher.poll_failures().get("sim_clock") != 0:
                failed = {n: c for n, c in launcher.poll_failures().items() if n != "sim_clock"}
                assert not failed, {n: launcher.log_tail(n) for n in failed}
                assert time.monotonic() < deadline, "replay did not finish in 300 s"
                time.sleep(0.2)
        finally:
            launcher.stop("recorder")
            launcher.stop_all()

    def joint_states(bag: Path) -> dict[int, np.ndarray]:
        with BagReader(bag) as reader:
            return {
                m.log_time_ns: np.array(m.message.position)
                for m in reader.decoded_messages(["/varstiff/joint_states"])
                if m.log_time_ns <= int(REPLAY_S * 1e9)
            }

    want, got = joint_states(BAG), joint_states(tmp_path / "bag")
    assert len(got) == len(want) == round(REPLAY_S / 0.01) + 1
    worst = max(float(np.max(np.abs(got[t] - want[t]))) for t in want)
    assert worst <= 1e-9, f"max |angle difference| {worst:.3g} rad"  # deterministic: round-off
    assert max(float(np.max(np.abs(v))) for v in want.values()) > 0.5  # the finger bent
