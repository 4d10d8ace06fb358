"""The reference bags in bags/: independent readers open them; a replay reproduces the states."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.demo import bench_processes, bench_topics
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.launcher import Launcher, ProcessSpec

ROOT = Path(__file__).resolve().parents[1]
BAGS = sorted(p for p in (ROOT / "bags").glob("*") if (p / "metadata.yaml").is_file())
REPLAY_S = 2.0
"""Simulated seconds of the response-time bag replayed (covers the 30 and 60 kPa steps)."""
TICK_S = float(load_bench_config()["tick_period_s"])

pytestmark = pytest.mark.skipif(not BAGS, reason="no reference bags in bags/")


@pytest.mark.parametrize("bag", BAGS, ids=[b.name for b in BAGS])
def test_rosbags_reads_every_message(bag: Path) -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    typestore = get_typestore(Stores.ROS2_JAZZY)
    n = 0
    with AnyReader([bag], default_typestore=typestore) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/egripper/joint_states", "/sensors/tension", "/grasp/result"} <= topics
        for conn, _t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            n += 1
            if conn.topic == "/egripper/joint_states":
                assert len(msg.position) == 9
    assert n == BagReader(bag).message_count


@pytest.mark.parametrize("bag", BAGS, ids=[b.name for b in BAGS])
def test_mcap_ros2_decodes_every_message(bag: Path) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcap_file = next(bag.glob("*.mcap"))
    n = 0
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, _message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert "offered_qos_profiles" in channel.metadata
            n += 1
            assert decoded is not None
    assert n > 1000


def _joint_states(bag: Path, until_ns: int) -> dict[int, np.ndarray]:
    out = {}
    with BagReader(bag) as reader:
        for m in reader.decoded_messages(["/egripper/joint_states"], decoder="rclpy"):
            if m.log_time_ns <= until_ns:
                out[m.log_time_ns] = np.array(m.message.position)
    return out


@pytest.mark.multiprocess
def test_replaying_the_valve_commands_reproduces_the_states(tmp_path: Path) -> None:
    ref = next((b for b in BAGS if b.name == "response_time_test"), None)
    if ref is None:
        pytest.skip("bags/response_time_test missing")
    specs = bench_processes(
        tmp_path,
        [],
        0.0,
        seed=1,
        record=True,
        max_sim_time_s=REPLAY_S,
        overrides={
            "sim_clock": {
                "participants": [
                    "valve_bank",
                    "egripper_plant",
                    "bench_sensors",
                    "player",
                    "recorder",
                ],
            },
            # no controller in the loop: record everything but its status and results
            "recorder": {
                "topics": [
                    t
                    for t in bench_topics()
                    if t not in ("/grasp/status", "/grasp/result", "/grasp/command")
                ]
            },
            "player": {
                "bag": str(ref),
                # the controller's commands: valves and the loading rig
                "topics": [
                    t
                    for t in BagReader(ref).topics
                    if t.startswith("/valves/") or t == "/rig/object_mounted"
                ],
            },
        },
    )
    specs = [s for s in specs if s.name != "grasp_controller"]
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
    until = int(REPLAY_S * 1e9)
    want = _joint_states(ref, until)
    got = _joint_states(tmp_path / "bag", until)
    assert len(got) == len(want) == round(REPLAY_S / TICK_S) + 1
    # Stated tolerance: the bench is deterministic, so the replayed states equal the recorded
    # ones to round-off; 1e-9 rad leaves room for nothing but float formatting.
    worst = max(float(np.max(np.abs(got[t] - want[t]))) for t in want)
    assert worst <= 1e-9, f"max |angle difference| {worst:.3g} rad"
    # the window moved the fingers (the test would catch a replay that did nothing)
    assert max(float(np.max(np.abs(v))) for v in want.values()) > 0.05


def test_response_bag_holds_are_still() -> None:
    """Issue 6: in the last 100 ms of every hold of the response test, chamber pressure <= 0.5 kPa
    and segment angle <= 0.3 deg peak to peak (the proportional regulator senses its own outlet;
    the sampled-data chatter reached 2.5 kPa / 2.4 deg). Read from the reference bag, i.e. from
    what the multi-process demo recorded."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag = ROOT / "bags" / "response_time_test"
    series: dict[str, list[tuple[float, list[float]]]] = {"p": [], "a": [], "d": []}
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = ["/egripper/chamber_pressure", "/egripper/joint_states", "/valves/p1/directional"]
        for _s, channel, message, msg in reader.iter_decoded_messages(topics=topics):
            t = message.log_time * 1e-9
            if channel.topic == topics[0]:
                series["p"].append((t, list(msg.data)[:9]))
            elif channel.topic == topics[1]:
                series["a"].append((t, list(msg.position)))
            else:
                series["d"].append((t, [float(msg.data)]))
    ends = [
        t
        for (t, (v,)), (_, (before,)) in zip(series["d"][1:], series["d"], strict=False)
        if before and not v
    ]
    assert len(ends) == 5, ends  # the five Table 2 holds
    for key, limit in (("p", 500.0), ("a", np.radians(0.3))):
        t = np.array([s[0] for s in series[key]])
        v = np.array([s[1] for s in series[key]])
        for end in ends:
            window = v[(t > end - 0.1 - 1e-9) & (t <= end + 1e-9)]
            assert len(window) >= round(0.1 / TICK_S)  # every sample of the window
            assert (window.max(0) - window.min(0)).max() <= limit, (key, end)
