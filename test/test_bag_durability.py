"""A killed writer's bag: metadata.yaml from the start, every closed chunk kept, loss bounded.

A real process writes with :class:`BagWriter` and gets SIGKILL (by PID, always reaped); before
repair our reader recovers the complete chunks, after ``repair`` mcap's indexed reader and
rosbags read every one of those messages. The recorder node: SIGTERM/SIGINT finish the bag
(exit 0), SIGKILL leaves a bag that ``repair`` makes whole.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader as RosbagsReader

from soft_gripper_ros.bag import BagReader, BagWriter
from soft_gripper_ros.bag.repair import repair
from soft_gripper_ros.bag.writer import (
    DEFAULT_CHUNK_INTERVAL_NS,
    DEFAULT_CHUNK_MAX_AGE_S,
    DEFAULT_CHUNK_SIZE,
    loss_bound,
)

ROOT = Path(__file__).resolve().parents[1]
STEP_NS = 1_000_000  # the child's log time step: 1 ms
TOPICS = ("/a", "/b")

# The child writes message k on TOPICS[k % 2] with log time k * STEP_NS and payload
# serialize_message(String(data=f"m{k}")); with count < 0 it writes until killed.
CHILD = textwrap.dedent(
    """
    import sys, time
    sys.path.insert(0, {root!r})
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    from soft_gripper_ros.bag import BagWriter

    path, count, compression, interval = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    writer = BagWriter(
        path,
        compression=None if compression == "none" else compression,
        chunk_interval_ns=int(interval),
        chunk_max_age_s=None,
    )
    for topic in {topics!r}:
        writer.add_topic(topic, "std_msgs/msg/String")
    print("opened", flush=True)
    k = 0
    while count < 0 or k < count:
        writer.write({topics!r}[k % 2], serialize_message(String(data=f"m{{k}}")), k * {step})
        k += 1
    print("written", flush=True)
    time.sleep(600)
    """
).format(root=str(ROOT), topics=TOPICS, step=STEP_NS)


def payload(k: int) -> bytes:
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    return serialize_message(String(data=f"m{k}"))


def wait_for(predicate: Callable[[], bool], timeout_s: float, what: str) -> None:
    """Poll ``predicate`` until it holds; fail after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(0.02)


class Child:
    """A writer process, its stdout lines collected by a thread."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self.proc = proc
        self.lines: list[str] = []
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.strip())

    def wait_line(self, text: str, timeout_s: float = 60.0) -> None:
        wait_for(lambda: text in self.lines or self.proc.poll() is not None, timeout_s, text)
        if text not in self.lines:
            pytest.fail(f"writer exited with {self.proc.returncode} before printing {text!r}")

    def kill(self) -> None:
        os.kill(self.proc.pid, signal.SIGKILL)
        assert self.proc.wait(timeout=30) == -signal.SIGKILL


@pytest.fixture
def start_writer(tmp_path: Path) -> Iterator[Callable[..., Child]]:
    """Start writer processes; each is killed by PID and reaped in the end whatever happens."""
    script = tmp_path / "writer_child.py"
    script.write_text(CHILD)
    children: list[Child] = []

    def start(
        bag: Path, count: int, compression: str = "none", interval_ns: int = 100 * STEP_NS
    ) -> Child:
        proc = subprocess.Popen(
            [sys.executable, str(script), str(bag), str(count), compression, str(interval_ns)],
            stdout=subprocess.PIPE,
            text=True,
        )
        child = Child(proc)
        children.append(child)
        return child

    try:
        yield start
    finally:
        for child in children:
            if child.proc.poll() is None:
                os.kill(child.proc.pid, signal.SIGKILL)
                child.proc.wait(timeout=30)


def indexed_count(mcap_path: Path) -> int:
    """Messages seen by mcap's indexed (seeking) reader; raises if it cannot open the file."""
    with open(mcap_path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError("no summary")
        stamps = [m.log_time for _, _, m in reader.iter_messages(log_time_order=True)]
        assert len(stamps) == summary.statistics.message_count
        return len(stamps)


def assert_prefix(bag: Path, count: int) -> None:
    """Our reader, mcap's indexed reader and rosbags all see messages 0..count-1 exactly."""
    with BagReader(bag) as reader:
        got = [(m.topic, m.log_time_ns, m.data) for m in reader.messages()]
    assert got == [(TOPICS[k % 2], k * STEP_NS, payload(k)) for k in range(count)]
    assert indexed_count(bag / f"{bag.name}_0.mcap") == count
    with RosbagsReader(bag) as rosbags:
        assert rosbags.message_count == count
        rows = [(c.topic, t, bytes(d)) for c, t, d in rosbags.messages()]
    assert rows == got


@pytest.mark.parametrize("compression", ["none", "zstd"])
def test_sigkill_loses_only_the_open_chunk_and_repair_restores_the_rest(
    tmp_path: Path, start_writer: Callable[..., Child], compression: str
) -> None:
    bag = tmp_path / "killed"
    written = 1050
    interval_ns = 100 * STEP_NS
    child = start_writer(bag, written, compression, interval_ns)
    child.wait_line("written")
    child.kill()

    # before repair: metadata.yaml of the open bag, mcap's indexed reader cannot use the file
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    assert meta["relative_file_paths"] == ["killed_0.mcap"]
    assert [t["topic_metadata"]["name"] for t in meta["topics_with_message_count"]] == list(TOPICS)
    with pytest.raises(Exception):  # noqa: B017,PT011 - any failure: no footer, no summary
        indexed_count(bag / "killed_0.mcap")

    # our reader recovers the complete chunks: an exact prefix, loss below the documented bound
    with BagReader(bag) as reader:
        assert not reader.complete
        stamps = [m.log_time_ns for m in reader.messages()]
        recovered = len(stamps)
        assert reader.message_count == recovered
        assert [t.message_count for t in reader.metadata.topics] == [
            recovered // 2,
            recovered - recovered // 2,
        ]
    assert stamps == [k * STEP_NS for k in range(recovered)]
    assert 0 < recovered < written
    lost_span_ns = (written - 1) * STEP_NS - recovered * STEP_NS
    assert lost_span_ns < interval_ns  # the open chunk held less than chunk_interval_ns
    # a chunk closes with the first message >= interval after its first: 101 messages each
    assert recovered % 101 == 0

    result = repair(bag)
    assert result.changed and result.files[0].rewritten and result.metadata_rewritten
    assert result.message_count == recovered
    assert_prefix(bag, recovered)
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == recovered
    assert meta["duration"]["nanoseconds"] == (recovered - 1) * STEP_NS
    with open(bag / "killed_0.mcap", "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert {c.compression for c in chunks} == {"" if compression == "none" else compression}


def test_sigkill_mid_stream_keeps_whole_chunks(
    tmp_path: Path, start_writer: Callable[..., Child]
) -> None:
    """Killed while writing as fast as it can, with the default 1 s chunk interval."""
    bag = tmp_path / "busy"
    child = start_writer(bag, -1, "zstd", DEFAULT_CHUNK_INTERVAL_NS)
    child.wait_line("opened")

    def chunks_on_disk() -> int:
        with BagReader(bag) as reader:
            return reader.message_count

    wait_for(lambda: chunks_on_disk() >= 2002, 120.0, "two chunks on disk")
    child.kill()
    with BagReader(bag) as reader:
        recovered = reader.message_count
        stamps = [m.log_time_ns for m in reader.messages()]
    per_chunk = DEFAULT_CHUNK_INTERVAL_NS // STEP_NS + 1
    assert recovered >= 2 * per_chunk and recovered % per_chunk == 0
    assert stamps == [k * STEP_NS for k in range(recovered)]
    repair(bag)
    assert_prefix(bag, recovered)


def test_sigkill_before_the_first_chunk_leaves_a_bag_tools_open(
    tmp_path: Path, start_writer: Callable[..., Child]
) -> None:
    bag = tmp_path / "early"
    child = start_writer(bag, 10)
    child.wait_line("written")
    child.kill()
    assert (bag / "early_0.mcap").stat().st_size > 0  # the header is on disk
    with BagReader(bag) as reader:
        assert reader.message_count == 0 and list(reader.topics) == list(TOPICS)
        assert list(reader.messages()) == []
    result = repair(bag)
    assert result.files[0].rewritten and result.message_count == 0
    assert indexed_count(bag / "early_0.mcap") == 0
    with RosbagsReader(bag) as rosbags:
        assert rosbags.message_count == 0


def test_metadata_yaml_exists_from_the_start_and_follows_topic_registration(
    tmp_path: Path,
) -> None:
    with BagWriter(tmp_path / "live") as bag:
        meta_path = tmp_path / "live" / "metadata.yaml"
        first = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
        assert first["topics_with_message_count"] == [] and first["message_count"] == 0
        assert first["relative_file_paths"] == ["live_0.mcap"]
        bag.add_topic("/a", "std_msgs/msg/String")
        names = [
            t["topic_metadata"]["name"]
            for t in yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"][
                "topics_with_message_count"
            ]
        ]
        assert names == ["/a"]
        bag.write("/a", payload(0), 5)
    final = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
    assert final["message_count"] == 1


def test_wall_clock_age_closes_a_chunk_when_no_message_follows(tmp_path: Path) -> None:
    bag = BagWriter(tmp_path / "quiet", chunk_interval_ns=None, chunk_max_age_s=0.05)
    bag.add_topic("/a", "std_msgs/msg/String")
    for k in range(3):
        bag.write("/a", payload(k), k)
    wait_for(lambda: not _open_chunk(bag), 10.0, "the open chunk to be written")
    snapshot = tmp_path / "snapshot"  # what a SIGKILL now would leave
    snapshot.mkdir()
    shutil.copy(bag.mcap_path, snapshot / "snapshot_0.mcap")
    bag.finish()
    with BagReader(snapshot) as reader:
        assert [m.log_time_ns for m in reader.messages()] == [0, 1, 2]


def _open_chunk(bag: BagWriter) -> bool:
    """Whether messages are still buffered: flush_if_due closes the chunk once it is due."""
    bag.flush_if_due()
    return bag._chunk_log_deadline_ns >= 0  # noqa: SLF001 - white-box check of the timer


def test_log_time_interval_closes_chunks(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "t", chunk_interval_ns=10, chunk_max_age_s=None) as bag:
        bag.add_topic("/a", "std_msgs/msg/String")
        for k in range(35):
            bag.write("/a", payload(k), k)
    with open(bag.mcap_path, "rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    # chunks [0..10], [11..21], [22..32], [33, 34]: each spans < 11 ns of log time
    assert [(c.message_start_time, c.message_end_time) for c in chunks] == [
        (0, 10),
        (11, 21),
        (22, 32),
        (33, 34),
    ]


def test_loss_bound_states_the_defaults_and_the_writer_reports_its_own(tmp_path: Path) -> None:
    default = loss_bound()
    assert default.chunk_interval_ns == DEFAULT_CHUNK_INTERVAL_NS == 1_000_000_000
    assert default.chunk_max_age_s == DEFAULT_CHUNK_MAX_AGE_S == 1.0
    assert default.chunk_size_bytes == DEFAULT_CHUNK_SIZE
    text = str(default)
    assert "less than 1 s of recorded (log) time" in text and "repair" in text
    with BagWriter(tmp_path / "b", chunk_interval_ns=250_000_000, fsync=True) as bag:
        bound = bag.loss_bound()
    assert bound == loss_bound(250_000_000, 1.0, DEFAULT_CHUNK_SIZE, True)
    assert "0.25 s" in str(bound) and "fsync" in str(bound)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"chunk_interval_ns": 0}, "chunk_interval_ns=0"),
        ({"chunk_interval_ns": 1.5}, "chunk_interval_ns=1.5"),
        ({"chunk_max_age_s": -1.0}, "chunk_max_age_s=-1.0"),
        ({"chunk_max_age_s": True}, "chunk_max_age_s=True"),
    ],
)
def test_bad_durability_options(tmp_path: Path, kwargs: dict, pattern: str) -> None:
    from soft_gripper_ros.bag import BagError

    with pytest.raises(BagError, match=pattern):
        BagWriter(tmp_path / "bad", **kwargs)


# -- the recorder node ------------------------------------------------------------------------

PUBLISHER = textwrap.dedent(
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String

    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS

    rclpy.init()
    node = rclpy.create_node("chatter_publisher")
    # the QoS every bench participant publishes with (the lockstep recorder takes only those)
    pub = node.create_publisher(String, "/chatter", LOCKSTEP_QOS)
    count = [0]

    def tick():
        pub.publish(String(data=f"m{count[0]}"))
        count[0] += 1

    node.create_timer(0.005, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    """
)


@pytest.fixture
def recorder_run(tmp_path: Path, ros_domain: int) -> Iterator[Callable[..., subprocess.Popen]]:
    """Start a /chatter publisher and the ``recorder`` console script; both reaped by PID."""
    from soft_gripper_ros.sim.launcher import resolve_executable

    script = tmp_path / "publisher.py"
    script.write_text(PUBLISHER)
    procs: list[subprocess.Popen] = []

    def start(bag: Path, lockstep: bool) -> subprocess.Popen:
        procs.append(subprocess.Popen([sys.executable, str(script)], stdin=subprocess.DEVNULL))
        cmd = resolve_executable("recorder") + [
            "--ros-args",
            "-p", f"output:={bag}",
            "-p", f"lockstep:={str(lockstep).lower()}",
            "-p", "topics:=['/chatter']",
        ]  # fmt: skip
        log = open(tmp_path / "recorder.log", "wb")  # noqa: SIM115 - closed with the process
        recorder = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        log.close()
        procs.append(recorder)
        # metadata.yaml lists a topic as soon as the recorder subscribes to it
        wait_for(lambda: _topics_in_metadata(bag) == ["/chatter"], 60.0, "/chatter recorded")
        return recorder

    try:
        yield start
    finally:
        for proc in procs:
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)


def _topics_in_metadata(bag: Path) -> list[str]:
    try:
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    except (OSError, TypeError, KeyError, yaml.YAMLError):
        return []
    return [t["topic_metadata"]["name"] for t in info["topics_with_message_count"]]


def _live_count(bag: Path) -> int:
    with BagReader(bag) as reader:
        return reader.message_count


@pytest.mark.multiprocess
@pytest.mark.parametrize(("signum", "lockstep"), [(signal.SIGTERM, True), (signal.SIGINT, False)])
def test_recorder_sigterm_sigint_finish_the_bag_and_exit_0(
    tmp_path: Path, recorder_run: Callable[..., subprocess.Popen], signum: int, lockstep: bool
) -> None:
    bag = tmp_path / "bag"
    recorder = recorder_run(bag, lockstep)
    if lockstep:  # messages wait in the lockstep inbox (no clock): flushed when the node stops
        time.sleep(1.0)
    else:
        wait_for(lambda: _live_count(bag) > 0, 60.0, "a chunk on disk")
    start = time.monotonic()
    os.kill(recorder.pid, signum)
    code = recorder.wait(timeout=30)
    elapsed = time.monotonic() - start
    log = (tmp_path / "recorder.log").read_text(errors="replace")
    assert code == 0, log
    assert elapsed < 2.0, log
    with BagReader(bag) as reader:
        assert reader.complete
        count = reader.message_count
    assert count > 0
    assert indexed_count(bag / "bag_0.mcap") == count
    with RosbagsReader(bag) as rosbags:
        assert rosbags.message_count == count
    assert not repair(bag).changed


@pytest.mark.multiprocess
def test_recorder_sigkill_leaves_a_bag_that_repair_makes_whole(
    tmp_path: Path, recorder_run: Callable[..., subprocess.Popen]
) -> None:
    bag = tmp_path / "bag"
    recorder = recorder_run(bag, False)
    wait_for(lambda: _live_count(bag) > 0, 60.0, "a chunk on disk")
    os.kill(recorder.pid, signal.SIGKILL)
    recorder.wait(timeout=30)
    with BagReader(bag) as reader:
        assert not reader.complete
        recovered = [m.data for m in reader.messages()]
    assert recovered
    assert repair(bag).files[0].rewritten
    assert indexed_count(bag / "bag_0.mcap") == len(recovered)
    with RosbagsReader(bag) as rosbags:
        assert [bytes(d) for _, _, d in rosbags.messages()] == recovered
