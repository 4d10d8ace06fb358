"""BagReader: foreign bags (rosbags writer v8/v9), filters, windows, recovery, errors."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from soft_gripper_ros.bag import BagError, BagReader, BagWriter

TYPESTORE = get_typestore(Stores.ROS2_KILTED)
INF = QosTime(9223372036, 854775807)
BEST_EFFORT = Qos(
    QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT, QosDurability.VOLATILE,
    INF, INF, QosLiveliness.AUTOMATIC, INF, False,
)  # fmt: skip


def string_payload(text: str) -> bytes:
    return serialize_message(String(data=text))


def write_foreign_bag(path: Path, version: int) -> None:
    """A bag written by rosbags (independent implementation), MCAP storage."""
    with RosbagsWriter(path, version=version, storage_plugin=StoragePlugin.MCAP) as writer:
        log = writer.add_connection(
            "/log", "std_msgs/msg/String", typestore=TYPESTORE, offered_qos_profiles=[BEST_EFFORT]
        )
        clock = writer.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TYPESTORE)
        for k in range(4):
            writer.write(log, 100 + 10 * k, string_payload(f"m{k}"))
            clock_msg = Clock()
            clock_msg.clock.nanosec = 105 + 10 * k
            writer.write(clock, 105 + 10 * k, serialize_message(clock_msg))


def write_own_bag(path: Path, n: int = 10, chunk_size: int = 1024 * 1024) -> BagWriter:
    bag = BagWriter(path, chunk_size=chunk_size)
    bag.add_topic("/a", "std_msgs/msg/String")
    bag.add_topic("/b", "std_msgs/msg/String")
    for k in range(n):
        bag.write("/a" if k % 2 == 0 else "/b", string_payload(str(k)), 1_000 * k)
    return bag


@pytest.mark.parametrize("version", [8, 9])
def test_reads_bags_written_by_rosbags(tmp_path: Path, version: int) -> None:
    path = tmp_path / f"foreign_v{version}"
    write_foreign_bag(path, version)
    reader = BagReader(path)
    assert reader.metadata.version == version
    assert reader.message_count == 8
    assert reader.start_time_ns == 100 and reader.end_time_ns == 135
    log = reader.topics["/log"]
    assert log.type_name == "std_msgs/msg/String" and log.message_count == 4
    (qos,) = log.offered_qos_profiles
    assert qos["reliability"] == "best_effort" and qos["depth"] == 5
    assert log.type_description_hash == TYPESTORE.hash_rihs01("std_msgs/msg/String")
    texts = [deserialize_message(m.data, String).data for m in reader.messages("/log")]
    assert texts == ["m0", "m1", "m2", "m3"]
    decoded = [d.message.clock.nanosec for d in reader.decoded_messages(topics=["/clock"])]
    assert decoded == [105, 115, 125, 135]
    assert [m.log_time_ns for m in reader.messages()] == [100, 105, 110, 115, 120, 125, 130, 135]


def test_topic_filter_and_half_open_time_window(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w").finish()
    reader = BagReader(tmp_path / "w")
    assert [m.log_time_ns for m in reader.messages("/b")] == [1000, 3000, 5000, 7000, 9000]
    window = [m.log_time_ns for m in reader.messages(start_ns=2000, end_ns=5000)]
    assert window == [2000, 3000, 4000]  # start inclusive, end exclusive
    both = reader.messages(topics=["/a"], start_ns=4000)
    assert [m.log_time_ns for m in both] == [4000, 6000, 8000]
    assert list(reader.messages(start_ns=3000, end_ns=3000)) == []
    assert list(reader.messages(topics=["/not_there"])) == []


def test_bad_windows_and_decoder_are_rejected(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w").finish()
    reader = BagReader(tmp_path / "w")
    with pytest.raises(BagError, match="start_ns=5 must be <= end_ns=4"):
        list(reader.messages(start_ns=5, end_ns=4))
    with pytest.raises(BagError, match="start_ns=-1"):
        list(reader.messages(start_ns=-1))
    with pytest.raises(BagError, match="decoder='json'"):
        list(reader.decoded_messages(decoder="json"))


def test_two_iterators_may_interleave_on_one_reader(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w", n=400, chunk_size=1024).finish()
    reader = BagReader(tmp_path / "w")
    first, second = reader.messages("/a"), reader.messages("/b")
    pairs = [(next(first).log_time_ns, next(second).log_time_ns) for _ in range(200)]
    assert pairs == [(2000 * k, 2000 * k + 1000) for k in range(200)]


def test_single_mcap_file_is_a_bag(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w").finish()
    reader = BagReader(tmp_path / "w" / "w_0.mcap")
    assert reader.message_count == 10
    assert [t.name for t in reader.metadata.topics] == ["/a", "/b"]
    assert [t.message_count for t in reader.metadata.topics] == [5, 5]


def test_missing_metadata_yaml_is_rebuilt_from_the_mcap_file(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w").finish()
    (tmp_path / "w" / "metadata.yaml").unlink()
    reader = BagReader(tmp_path / "w")
    meta = reader.metadata
    assert meta.message_count == 10 and meta.starting_time_ns == 0 and meta.duration_ns == 9000
    assert meta.relative_file_paths == ("w_0.mcap",)
    assert reader.topics["/a"].type_description_hash.startswith("RIHS01_")
    assert len(list(reader.messages())) == 10


def test_unfinished_bag_of_a_killed_recorder_is_still_readable(tmp_path: Path) -> None:
    """Copy the MCAP file while the writer is open (no summary, no footer, half a chunk)."""
    bag = write_own_bag(tmp_path / "live", n=300, chunk_size=1024)
    bag._file.flush()  # what the OS would hold after a SIGKILL
    crashed = tmp_path / "crashed"
    crashed.mkdir()
    shutil.copy(bag.mcap_path, crashed / "crashed_0.mcap")
    bag.finish()
    reader = BagReader(crashed)
    stamps = [m.log_time_ns for m in reader.messages()]
    assert 0 < len(stamps) < 300
    assert stamps == [1_000 * k for k in range(len(stamps))]
    assert reader.message_count == len(stamps)


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        ({"version": 99}, "version=99"),
        ({"storage_identifier": "sqlite3"}, "storage_identifier='sqlite3'"),
        ({"compression_format": "zstd", "compression_mode": "file"}, "compression_format='zstd'"),
        ({"relative_file_paths": ["gone.mcap"]}, "missing storage files"),
        ({"starting_time": {"nanoseconds_since_epoch": -5}}, "nanoseconds_since_epoch=-5"),
    ],
)
def test_unsupported_or_broken_metadata_is_a_bag_error(
    tmp_path: Path, edit: dict, pattern: str
) -> None:
    write_own_bag(tmp_path / "w").finish()
    meta_path = tmp_path / "w" / "metadata.yaml"
    document = yaml.safe_load(meta_path.read_text())
    document["rosbag2_bagfile_information"].update(edit)
    meta_path.write_text(yaml.safe_dump(document))
    with pytest.raises(BagError, match=pattern):
        BagReader(tmp_path / "w")


def test_missing_paths_and_garbage_are_bag_errors(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="does not exist"):
        BagReader(tmp_path / "nothing")
    (tmp_path / "empty_dir").mkdir()
    with pytest.raises(BagError, match="neither metadata.yaml nor .mcap"):
        BagReader(tmp_path / "empty_dir")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(BagError, match="bag directory or an .mcap file"):
        BagReader(tmp_path / "notes.txt")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "metadata.yaml").write_text("rosbag2_bagfile_information: [1, 2")
    with pytest.raises(BagError, match="not valid YAML"):
        BagReader(tmp_path / "broken")


def test_rclpy_decoder_needs_the_message_package(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "own") as bag:
        bag.add_topic("/own", "my_pkg/msg/Level", definition="float64 level_m\n", type_hash="")
        bag.write("/own", bytes([0, 1, 0, 0]) + bytes(8), 1)
    reader = BagReader(tmp_path / "own")
    with pytest.raises(BagError, match="my_pkg/msg/Level.*decoder='mcap_ros2'"):
        list(reader.decoded_messages(decoder="rclpy"))
    assert [d.message.level_m for d in reader.decoded_messages()] == [0.0]


def test_closed_reader_refuses_to_iterate(tmp_path: Path) -> None:
    write_own_bag(tmp_path / "w").finish()
    with BagReader(tmp_path / "w") as reader:
        pass
    with pytest.raises(BagError, match="closed"):
        list(reader.messages())
