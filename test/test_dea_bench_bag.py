"""The DEA reference bag (bags/dea/cube_grasp: the Fig. 14 cube grasp recorded by
``bench_all`` in graph mode, params.yaml beside it): independent readers open it, camera frames
are in it, and an in-process replay of the same run reproduces it bit for bit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.inprocess import result_dicts
from soft_gripper_ros.sim.participants.grippers import BuildOptions

BAG = Path(__file__).resolve().parents[1] / "bags" / "dea" / "cube_grasp"
SEED = 5  # bench_camera seed of bags/dea/cube_grasp/params.yaml

pytestmark = pytest.mark.skipif(not (BAG / "metadata.yaml").is_file(), reason="no DEA bag")


def _messages(topic: str) -> list:
    with BagReader(BAG) as reader:
        return list(reader.decoded_messages([topic]))


def test_rosbags_reads_every_message_of_the_dea_bag() -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    n = 0
    with AnyReader([BAG], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/dea/joint_states", "/hv/hv/voltage", "/camera/image", "/grasp/result"} <= topics
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            n += 1
            if conn.topic == "/camera/image":
                assert (msg.height, msg.width, msg.encoding) == (120, 160, "mono8")
                assert len(msg.data) == msg.step * msg.height
    assert n == BagReader(BAG).message_count


def test_replay_reproduces_the_dea_bag() -> None:
    bench = GripperBench(
        "dea",
        options=BuildOptions(autostart=("cube_grasp",), seed=SEED),
        record_topics=("/hv/hv/voltage", "/dea/joint_states", "/camera/image"),
    )
    result = bench.run(max_sim_time_s=30.0)
    rows = [json.loads(m.message.data) for m in _messages("/grasp/result")]
    assert rows == json.loads(json.dumps(result_dicts(result.results)))
    volts = [m.message.data for m in _messages("/hv/hv/voltage")]
    assert volts == [v for _, v in bench.recorded["/hv/hv/voltage"]][: len(volts)]
    joints = [np.array(m.message.position) for m in _messages("/dea/joint_states")]
    replay = [np.array(v.position) for _, v in bench.recorded["/dea/joint_states"]]
    np.testing.assert_array_equal(np.array(joints), np.array(replay[: len(joints)]))
    frames = _messages("/camera/image")
    replayed = [f for _, f in bench.recorded["/camera/image"]]
    assert len(frames) >= 150
    assert [bytes(f.message.data) for f in frames] == [f.data for f in replayed[: len(frames)]]
