"""BagWriter: rosbag2 MCAP bags of real ROS messages, checked with independent readers."""

from __future__ import annotations

import array
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import String

from soft_gripper_ros.bag import BagError, BagReader, BagWriter
from soft_gripper_ros.bag.qos import make_qos_profile, qos_profiles_from_yaml
from soft_gripper_ros.bag.schema import SEPARATOR

T0_NS = 1_700_000_000_123_456_789  # a realistic epoch stamp: needs all 64 bits of handling
TICK_NS = 2_000_000


def stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def sample_messages() -> list[tuple[str, str, Any, int]]:
    """(topic, type, rclpy message, log_time_ns) for the six message types of the bench."""
    out: list[tuple[str, str, Any, int]] = []
    for k in range(5):
        t = T0_NS + k * TICK_NS
        pressure = FluidPressure(fluid_pressure=101325.0 + 5000.0 * k, variance=4.0)
        pressure.header.stamp = stamp(t)
        pressure.header.frame_id = "p1"
        out.append(("/bench/p1/pressure", "sensor_msgs/msg/FluidPressure", pressure, t))
        joints = JointState(
            name=["f0_s1", "f0_s2", "f0_s3"],
            position=[0.1 * k, -0.25, 1e-9],
            velocity=[0.0, 1.5, -2.5],
            effort=[0.01, 0.02, 0.03],  # see test_empty_trailing_sequence_quirk
        )
        joints.header.stamp = stamp(t)
        out.append(("/bench/joint_states", "sensor_msgs/msg/JointState", joints, t + 1))
        out.append(("/clock", "rosgraph_msgs/msg/Clock", Clock(clock=stamp(t)), t))
    wrench = WrenchStamped()
    wrench.header.frame_id = "tension_sensor"
    wrench.wrench.force.z = -12.5
    wrench.wrench.torque.x = 0.003
    out.append(("/bench/tension", "geometry_msgs/msg/WrenchStamped", wrench, T0_NS + 3))
    status = DiagnosticStatus(
        level=DiagnosticStatus.WARN,
        name="valve_bank/p1",
        message="set_pressure_gauge_pa=700000 rejected, must be in [0, 600000]",
        hardware_id="proportional_valve_1",
        values=[KeyValue(key="supply_pressure_pa", value="600000")],
    )
    diag = DiagnosticArray(status=[status])
    out.append(("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", diag, T0_NS + 4))
    out.append(("/log", "std_msgs/msg/String", String(data="grasp: HOLD ✓"), T0_NS + 5))
    return out


def assert_same(ref: Any, other: Any, path: str = "msg") -> None:
    """Compare an rclpy message field by field with a message decoded by another library."""
    if hasattr(ref, "get_fields_and_field_types"):
        for name in ref.get_fields_and_field_types():
            assert_same(getattr(ref, name), getattr(other, name), f"{path}.{name}")
    elif isinstance(ref, (list, tuple, array.array, np.ndarray)):
        assert len(ref) == len(other), path
        for i, (a, b) in enumerate(zip(ref, other, strict=True)):
            assert_same(a, b, f"{path}[{i}]")
    elif isinstance(ref, bytes):
        assert ref == (bytes([other]) if isinstance(other, (int, np.integer)) else other), path
    elif isinstance(ref, float):
        assert float(other) == ref, path
    else:
        assert ref == other, path


def write_sample_bag(path: Path, **options: Any) -> list[tuple[str, str, Any, int]]:
    samples = sample_messages()
    with BagWriter(path, **options) as bag:
        for topic, type_name, msg, t in samples:
            qos = [make_qos_profile(durability="transient_local")] if topic == "/log" else None
            if not bag.has_topic(topic):
                bag.add_topic(topic, type_name, qos or [make_qos_profile()])
            bag.write(topic, serialize_message(msg), t, publish_time_ns=t - 1000)
    return samples


@pytest.fixture(scope="module")
def sample_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    path = tmp_path_factory.mktemp("bags") / "sample"
    return path, write_sample_bag(path)


def sorted_samples(samples: list) -> list:
    return sorted(samples, key=lambda s: s[3])


# -- independent readers ---------------------------------------------------------------------
def test_rosbags_anyreader_decodes_equal_field_values(sample_bag: tuple[Path, list]) -> None:
    path, samples = sample_bag
    by_key = {(topic, t): msg for topic, _, msg, t in samples}
    seen = 0
    with AnyReader([path]) as reader:  # typestore built from the bag's own schemas
        assert {c.msgtype for c in reader.connections} == {s[1] for s in samples}
        for connection, t, raw in reader.messages():
            decoded = reader.deserialize(raw, connection.msgtype)
            assert_same(by_key[(connection.topic, t)], decoded)
            seen += 1
    assert seen == len(samples)


def test_rosbags_typestore_hash_of_stored_schemas_equals_topic_hashes(
    sample_bag: tuple[Path, list],
) -> None:
    path, _ = sample_bag
    reference = get_typestore(Stores.ROS2_KILTED)
    with AnyReader([path]) as reader:
        for connection in reader.connections:
            stored = BagReader(path).topics[connection.topic].type_description_hash
            assert stored == reference.hash_rihs01(connection.msgtype)
            assert stored == reader.typestore.hash_rihs01(connection.msgtype)


def test_metadata_yaml_is_parsed_by_rosbags(sample_bag: tuple[Path, list]) -> None:
    path, samples = sample_bag
    times = [s[3] for s in samples]
    with RosbagsReader(path) as reader:
        assert reader.message_count == len(samples)
        assert reader.start_time == min(times)
        assert reader.duration == max(times) - min(times) + 1  # rosbags adds 1 ns
        assert reader.ros_distro == "kilted"
        counts = {name: info.msgcount for name, info in reader.topics.items()}
        assert counts["/bench/p1/pressure"] == 5 and counts["/diagnostics"] == 1
        log = next(c for c in reader.connections if c.topic == "/log")
        assert log.ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"
        assert log.digest.startswith("RIHS01_")


def test_metadata_yaml_fields(sample_bag: tuple[Path, list]) -> None:
    path, samples = sample_bag
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["sample_0.mcap"]
    assert info["files"][0]["path"] == "sample_0.mcap"
    assert info["files"][0]["message_count"] == len(samples)
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["starting_time"]["nanoseconds_since_epoch"] == T0_NS
    assert info["duration"]["nanoseconds"] == 4 * TICK_NS + 1
    names = [t["topic_metadata"]["name"] for t in info["topics_with_message_count"]]
    assert names == ["/bench/p1/pressure", "/bench/joint_states", "/clock", "/bench/tension",
                     "/diagnostics", "/log"]  # fmt: skip
    total = sum(t["message_count"] for t in info["topics_with_message_count"])
    assert total == info["message_count"] == len(samples)
    qos = info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"]
    assert isinstance(qos, list) and qos[0]["reliability"] == "reliable"


def test_mcap_ros2_reader_decodes_equal_field_values(sample_bag: tuple[Path, list]) -> None:
    path, samples = sample_bag
    mcap_file = path / "sample_0.mcap"
    decoded = list(read_ros2_messages(mcap_file))
    assert len(decoded) == len(samples)
    assert [m.log_time_ns for m in decoded] == sorted(s[3] for s in samples)
    by_key = {(topic, t): msg for topic, _, msg, t in samples}
    for item in decoded:
        assert item.publish_time_ns == item.log_time_ns - 1000
        assert_same(by_key[(item.channel.topic, item.log_time_ns)], item.ros_msg)


def test_mcap_records_follow_the_ros2_profile(sample_bag: tuple[Path, list]) -> None:
    path, _ = sample_bag
    with open(path / "sample_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            assert schema.name.count("/msg/") == 1
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
            assert qos_profiles_from_yaml(channel.metadata["offered_qos_profiles"])
            assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
        # one Schema per type even though several topics could share one
        assert len(summary.schemas) == len({c.schema_id for c in summary.channels.values()})
        (record,) = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    serialized = yaml.safe_load(record.metadata["serialized_metadata"])
    on_disk = yaml.safe_load((path / "metadata.yaml").read_text())
    assert serialized == on_disk["rosbag2_bagfile_information"]


def test_schemas_contain_nested_dependencies(sample_bag: tuple[Path, list]) -> None:
    path, _ = sample_bag
    definitions = BagReader(path).message_definitions()
    wrench = definitions["geometry_msgs/msg/WrenchStamped"]
    for dep in ("geometry_msgs/Wrench", "geometry_msgs/Vector3", "std_msgs/Header",
                "builtin_interfaces/Time"):  # fmt: skip
        assert f"{SEPARATOR}\nMSG: {dep}\n" in wrench
    assert "MSG: builtin_interfaces/Time\n" in definitions["rosgraph_msgs/msg/Clock"]
    assert SEPARATOR not in definitions["std_msgs/msg/String"]


def test_our_reader_round_trip_raw_and_both_decoders(sample_bag: tuple[Path, list]) -> None:
    path, samples = sample_bag
    expected = sorted_samples(samples)
    with BagReader(path) as reader:
        raw = list(reader.messages())
        assert [(m.topic, m.log_time_ns) for m in raw] == [(s[0], s[3]) for s in expected]
        # rclpy leaves padding bytes uninitialized, so compare with a decode, not a re-serialize
        for m, sample in zip(raw, expected, strict=True):
            assert deserialize_message(m.data, type(sample[2])) == sample[2]
        assert all(m.type_name == s[1] for m, s in zip(raw, expected, strict=True))
        for decoder in ("mcap_ros2", "rclpy"):
            decoded = list(reader.decoded_messages(decoder=decoder))
            for item, sample in zip(decoded, expected, strict=True):
                assert_same(sample[2], item.message)
        assert reader.topics["/log"].offered_qos_profiles[0]["durability"] == "transient_local"


# -- writer behaviour ------------------------------------------------------------------------
@pytest.mark.parametrize("compression", [None, "zstd", "lz4"])
def test_compressions_are_readable_and_metadata_says_no_file_compression(
    tmp_path: Path, compression: str | None
) -> None:
    samples = write_sample_bag(tmp_path / "c", compression=compression, chunk_size=1024)
    with RosbagsReader(tmp_path / "c") as reader:
        assert reader.message_count == len(samples)
        assert reader.compression_format is None
        assert len(list(reader.messages())) == len(samples)
    assert sum(1 for _ in read_ros2_messages(tmp_path / "c" / "c_0.mcap")) == len(samples)


def test_finish_twice_is_harmless_and_later_writes_raise(tmp_path: Path) -> None:
    bag = BagWriter(tmp_path / "b")
    bag.add_topic("/log", "std_msgs/msg/String")
    bag.write("/log", serialize_message(String(data="x")), 5)
    first = bag.finish()
    assert bag.finish() is first
    with bag:  # entering and leaving a finished writer changes nothing
        pass
    assert bag.finished and first["message_count"] == 1
    with pytest.raises(BagError, match="finished"):
        bag.write("/log", b"\x00\x01\x00\x00", 6)
    with pytest.raises(BagError, match="finished"):
        bag.add_topic("/other", "std_msgs/msg/String")
    assert len(list(BagReader(tmp_path / "b").messages())) == 1


def test_exception_inside_with_leaves_a_readable_bag(tmp_path: Path) -> None:
    payload = serialize_message(String(data="before the crash"))
    with pytest.raises(RuntimeError, match="controller exploded"):
        with BagWriter(tmp_path / "crash") as bag:
            bag.add_topic("/log", "std_msgs/msg/String")
            for k in range(3):
                bag.write("/log", payload, 1000 + k)
            raise RuntimeError("controller exploded")
    with RosbagsReader(tmp_path / "crash") as reader:
        assert reader.message_count == 3
    assert [m.log_time_ns for m in BagReader(tmp_path / "crash").messages()] == [1000, 1001, 1002]


def test_existing_directory_is_an_error_unless_overwrite(tmp_path: Path) -> None:
    target = tmp_path / "again"
    write_sample_bag(target)
    with pytest.raises(BagError, match="already exists.*overwrite=True"):
        BagWriter(target)
    with BagWriter(target, overwrite=True) as bag:
        bag.add_topic("/log", "std_msgs/msg/String")
    assert BagReader(target).message_count == 0
    assert sorted(p.name for p in target.iterdir()) == ["again_0.mcap", "metadata.yaml"]


def test_overwrite_refuses_a_directory_with_foreign_files(tmp_path: Path) -> None:
    target = tmp_path / "precious"
    target.mkdir()
    (target / "notes.txt").write_text("keep me")
    with pytest.raises(BagError, match="non-bag entries"):
        BagWriter(target, overwrite=True)
    assert (target / "notes.txt").read_text() == "keep me"


def test_bad_input_raises_bag_errors_naming_the_problem(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "bad") as bag:
        bag.add_topic("/log", "std_msgs/msg/String")
        payload = serialize_message(String(data="x"))
        with pytest.raises(BagError, match="topic='/nope' was not added"):
            bag.write("/nope", payload, 1)
        with pytest.raises(BagError, match="log_time_ns=-1"):
            bag.write("/log", payload, -1)
        with pytest.raises(BagError, match="log_time_ns=1.5"):
            bag.write("/log", payload, 1.5)  # type: ignore[arg-type]
        with pytest.raises(BagError, match="log_time_ns=18446744073709551616"):
            bag.write("/log", payload, 2**64)
        with pytest.raises(BagError, match="publish_time_ns=-3"):
            bag.write("/log", payload, 1, publish_time_ns=-3)
        with pytest.raises(BagError, match="must be bytes"):
            bag.write("/log", String(data="x"), 1)  # type: ignore[arg-type]
        with pytest.raises(BagError, match="topic name="):
            bag.add_topic("no_slash", "std_msgs/msg/String")
        with pytest.raises(BagError, match="type_name="):
            bag.add_topic("/x", "String")
        with pytest.raises(BagError, match="already has type"):
            bag.add_topic("/log", "sensor_msgs/msg/FluidPressure")
        with pytest.raises(BagError, match="reliability="):
            bag.add_topic("/q", "std_msgs/msg/String", [{**make_qos_profile(), "reliability": "?"}])
        bag.write("/log", bytearray(payload), np.int64(7))  # bytes-like and numpy ints are fine
    assert [m.log_time_ns for m in BagReader(tmp_path / "bad").messages()] == [7]


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [({"compression": "gzip"}, "compression='gzip'"), ({"chunk_size": 10}, "chunk_size=10")],
)
def test_bad_constructor_arguments(tmp_path: Path, kwargs: dict, pattern: str) -> None:
    with pytest.raises(BagError, match=pattern):
        BagWriter(tmp_path / "x", **kwargs)
    assert not (tmp_path / "x").exists()


def test_decreasing_log_times_are_accepted_counted_and_read_in_order(tmp_path: Path) -> None:
    stamps = [50, 10, 40, 10, 30, 60, 20]
    payload = serialize_message(String(data="x"))
    with BagWriter(tmp_path / "ooo", chunk_size=1024) as bag:
        bag.add_topic("/a", "std_msgs/msg/String")
        for t in stamps:
            bag.write("/a", payload, t)
        assert bag.out_of_order_count == 3  # 50->10, 40->10, 60->20
        assert (bag.start_time_ns, bag.end_time_ns) == (10, 60)
    assert [m.log_time_ns for m in BagReader(tmp_path / "ooo").messages()] == sorted(stamps)
    with RosbagsReader(tmp_path / "ooo") as reader:
        assert reader.start_time == 10 and reader.duration == 51


def test_topics_can_be_added_while_recording(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "late") as bag:
        bag.add_topic("/early", "std_msgs/msg/String")
        bag.write("/early", serialize_message(String(data="a")), 1)
        assert bag.add_topic("/late", "rosgraph_msgs/msg/Clock") is True
        assert bag.add_topic("/late", "rosgraph_msgs/Clock") is False  # same type: no-op
        bag.write("/late", serialize_message(Clock(clock=stamp(2))), 2)
        bag.write("/early", serialize_message(String(data="b")), 3)
        assert bag.message_counts() == {"/early": 2, "/late": 1}
    with AnyReader([tmp_path / "late"]) as reader:
        topics = [(c.topic, t) for c, t, _ in reader.messages()]
    assert topics == [("/early", 1), ("/late", 2), ("/early", 3)]


def test_empty_bag_is_valid(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "empty") as bag:
        bag.add_topic("/log", "std_msgs/msg/String")
    with RosbagsReader(tmp_path / "empty") as reader:
        assert reader.message_count == 0
        assert list(reader.topics) == ["/log"]
    reader2 = BagReader(tmp_path / "empty")
    assert reader2.message_count == 0 and list(reader2.messages()) == []


def test_custom_data_and_distro_are_written(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "cd", ros_distro="jazzy", custom_data={"run": "7"}) as bag:
        bag.set_custom_data("tick_period_s", "0.002")
        with pytest.raises(BagError, match="custom_data"):
            bag.set_custom_data("n", 3)  # type: ignore[arg-type]
    meta = BagReader(tmp_path / "cd").metadata
    assert meta.custom_data == {"run": "7", "tick_period_s": "0.002"}
    assert meta.ros_distro == "jazzy"
    with RosbagsReader(tmp_path / "cd") as reader:
        assert reader.ros_distro == "jazzy"


def test_explicit_definition_for_a_type_without_installed_files(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "own") as bag:
        bag.add_topic("/own", "my_pkg/msg/Level", definition="float64 level_m\n", type_hash="")
        bag.write("/own", serialize_message(FluidPressure())[:4] + bytes(8), 1)
    (item,) = BagReader(tmp_path / "own").decoded_messages()
    assert item.type_name == "my_pkg/msg/Level" and item.message.level_m == 0.0


def test_many_messages_span_several_chunks_and_stay_ordered(tmp_path: Path) -> None:
    payload = serialize_message(FluidPressure(fluid_pressure=2.0))
    with BagWriter(tmp_path / "many", chunk_size=4096) as bag:
        bag.add_topic("/p", "sensor_msgs/msg/FluidPressure")
        bag.add_topic("/q", "sensor_msgs/msg/FluidPressure")
        for k in range(2000):
            bag.write("/p" if k % 2 else "/q", payload, 10 * k)
    with open(tmp_path / "many" / "many_0.mcap", "rb") as stream:
        summary = make_reader(stream).get_summary()
        assert summary is not None and len(summary.chunk_indexes) > 5
    reader = BagReader(tmp_path / "many")
    assert [t.message_count for t in reader.metadata.topics] == [1000, 1000]
    assert [m.log_time_ns for m in reader.messages("/p")] == [10 * k for k in range(1, 2000, 2)]


def test_empty_trailing_sequence_quirk(tmp_path: Path) -> None:
    """rclpy pads a JointState whose last sequence is empty with 4 extra bytes; the bag keeps
    the bytes as given, and mcap_ros2 and rclpy decode them (rosbags rejects the padding)."""
    msg = JointState(name=["a"], position=[1.0], velocity=[2.0], effort=[])
    payload = serialize_message(msg)
    with BagWriter(tmp_path / "quirk") as bag:
        bag.add_topic("/joints", "sensor_msgs/msg/JointState")
        bag.write("/joints", payload, 1)
    reader = BagReader(tmp_path / "quirk")
    (raw,) = reader.messages()
    assert raw.data == payload
    for decoder in ("mcap_ros2", "rclpy"):
        (item,) = reader.decoded_messages(decoder=decoder)
        assert list(item.message.position) == [1.0] and len(item.message.effort) == 0


GOLDEN = Path(__file__).parent / "resources" / "bags" / "golden_metadata.yaml"


def test_metadata_yaml_matches_the_reviewed_golden_file(tmp_path: Path) -> None:
    """Byte-exact metadata.yaml of a small bag (layout checked against rosbag2's yaml.hpp, v9).

    Regenerate after an intended format change with ``GOLDEN_UPDATE=1`` and review the diff.
    """
    path = tmp_path / "golden"
    with BagWriter(path, ros_distro="kilted") as bag:
        bag.add_topic("/log", "std_msgs/msg/String", [make_qos_profile()])
        bag.add_topic("/clock", "rosgraph_msgs/msg/Clock", [])
        bag.write("/log", serialize_message(String(data="a")), 1_000)
        bag.write("/clock", serialize_message(Clock()), 3_000)
    text = (path / "metadata.yaml").read_text()
    if os.environ.get("GOLDEN_UPDATE"):
        GOLDEN.write_text(text)
    assert text == GOLDEN.read_text()


def test_reader_topic_filter_empty_list_selects_nothing(sample_bag: tuple[Path, list]) -> None:
    path, _ = sample_bag
    assert list(BagReader(path).messages(topics=[])) == []
