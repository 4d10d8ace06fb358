"""``repair``: unfinished bags become whole; complete bags stay byte-for-byte the same."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from std_msgs.msg import String

from soft_gripper_ros.bag import BagError, BagReader, BagWriter
from soft_gripper_ros.bag.qos import make_qos_profile
from soft_gripper_ros.bag.reader import CompleteRecords
from soft_gripper_ros.bag.repair import main, repair

QOS = [make_qos_profile(durability="transient_local", depth=1)]


def write_bag(path: Path, n: int = 300, **options) -> BagWriter:
    """An open bag: /a (QoS given) and /b, message k at log time 1000 k, chunks of ~10 ms."""
    options.setdefault("chunk_interval_ns", 10_000)
    bag = BagWriter(path, ros_distro="kilted", custom_data={"run": "r1"}, **options)
    bag.add_topic("/a", "std_msgs/msg/String", QOS)
    bag.add_topic("/b", "std_msgs/msg/String")
    for k in range(n):
        data = serialize_message(String(data=f"m{k}"))
        bag.write("/a" if k % 3 else "/b", data, 1_000 * k, 1_000 * k + 7, sequence=k)
    return bag


def snapshot(bag: BagWriter, dest: Path, cut: int | None = None) -> Path:
    """What a SIGKILL would leave now: the flushed bytes (optionally cut) and metadata.yaml."""
    bag._file.flush()  # noqa: SLF001 - the bytes the OS holds
    dest.mkdir()
    data = bag.mcap_path.read_bytes()
    (dest / f"{dest.name}_0.mcap").write_bytes(data if cut is None else data[:cut])
    shutil.copy(bag.path / "metadata.yaml", dest / "metadata.yaml")
    return dest


def files_of(path: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


@pytest.mark.parametrize("compression", [None, "zstd", "lz4"])
def test_a_finished_bag_is_left_unchanged(tmp_path: Path, compression: str | None) -> None:
    write_bag(tmp_path / "done", compression=compression).finish()
    before = files_of(tmp_path / "done")
    result = repair(tmp_path / "done")
    assert not result.changed and result.message_count == 300
    assert files_of(tmp_path / "done") == before
    assert main([str(tmp_path / "done"), "--check"]) == 0


def test_repair_is_idempotent_and_keeps_what_the_bag_knew(tmp_path: Path) -> None:
    live = write_bag(tmp_path / "live")
    bag = snapshot(live, tmp_path / "cut")
    live.finish()
    first = repair(bag)
    assert first.changed and first.files[0].rewritten
    recovered = first.message_count
    assert 0 < recovered < 300
    after_first = files_of(bag)
    second = repair(bag)
    assert not second.changed and files_of(bag) == after_first

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["ros_distro"] == "kilted" and meta["custom_data"] == {"run": "r1"}
    topics = meta["topics_with_message_count"]
    assert [t["topic_metadata"]["name"] for t in topics] == ["/a", "/b"]
    assert topics[0]["topic_metadata"]["offered_qos_profiles"] == QOS
    assert sum(t["message_count"] for t in topics) == recovered
    with open(bag / "cut_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        channels = reader.get_summary().channels
        messages = [m for _, _, m in reader.iter_messages(log_time_order=False)]
        (rosbag2,) = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    assert yaml.safe_load(rosbag2.metadata["serialized_metadata"])["message_count"] == recovered
    assert [(m.log_time, m.publish_time, m.sequence) for m in messages] == [
        (1_000 * k, 1_000 * k + 7, k) for k in range(recovered)
    ]
    original = BagReader(tmp_path / "live")
    assert {c.topic: dict(c.metadata) for c in channels.values()} == {
        t: original.channel_metadata(t) for t in ("/a", "/b")
    }
    with RosbagsReader(bag) as rosbags:
        assert rosbags.message_count == recovered
        assert rosbags.topics["/a"].msgcount + rosbags.topics["/b"].msgcount == recovered


def test_cut_anywhere_recovers_exactly_the_whole_chunks(tmp_path: Path) -> None:
    """A chunk counts once its Chunk record is complete (its message indexes may be cut)."""
    live = write_bag(tmp_path / "live", n=200)
    live.finish()
    with open(live.mcap_path, "rb") as stream:
        chunks = sorted(
            make_reader(stream).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    assert len(chunks) >= 5
    record_ends = [c.chunk_start_offset + c.chunk_length for c in chunks]
    last_stamp = [c.message_end_time for c in chunks]
    data = live.mcap_path.read_bytes()
    cuts = [record_ends[1] - 1, record_ends[1], record_ends[3] + 5, record_ends[0] - 100]
    for number, cut in enumerate(cuts):
        bag = tmp_path / f"cut{number}"
        bag.mkdir()
        (bag / f"cut{number}_0.mcap").write_bytes(data[:cut])
        whole = [k for k, end in enumerate(record_ends) if end <= cut]
        expected = last_stamp[whole[-1]] // 1_000 + 1 if whole else 0
        assert BagReader(bag).message_count == expected, cut
        result = repair(bag)
        assert result.message_count == expected
        dropped = result.files[0].dropped_bytes
        assert dropped <= cut - (record_ends[whole[-1]] if whole else 0)
        assert (dropped == 0) == (cut in record_ends)
        stamps = [m.log_time_ns for m in BagReader(bag).messages()]
        assert stamps == [1_000 * k for k in range(expected)]


def test_a_damaged_chunk_ends_the_readable_part(tmp_path: Path) -> None:
    live = write_bag(tmp_path / "live", n=200)
    live.finish()
    with open(live.mcap_path, "rb") as stream:
        chunks = sorted(
            make_reader(stream).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    data = bytearray(live.mcap_path.read_bytes())
    data[chunks[2].chunk_start_offset + chunks[2].chunk_length - 3] ^= 0xFF  # inside chunk 3
    bag = tmp_path / "bad"
    bag.mkdir()
    (bag / "bad_0.mcap").write_bytes(bytes(data[: chunks[-1].chunk_start_offset]))
    with open(bag / "bad_0.mcap", "rb") as stream:
        records = CompleteRecords(stream)
        count = sum(1 for r in records if type(r).__name__ == "Message")
    assert "CRC" in (records.error or "") or "crc" in (records.error or "")
    assert count == chunks[1].message_end_time // 1_000 + 1
    assert repair(bag).message_count == count


def test_only_a_stale_metadata_yaml_is_rewritten(tmp_path: Path) -> None:
    write_bag(tmp_path / "m").finish()
    mcap_before = (tmp_path / "m" / "m_0.mcap").read_bytes()
    good = (tmp_path / "m" / "metadata.yaml").read_text()
    (tmp_path / "m" / "metadata.yaml").write_text(
        good.replace("message_count: 300", "message_count: 3")
    )
    result = repair(tmp_path / "m")
    assert result.metadata_rewritten and not result.files[0].rewritten
    assert (tmp_path / "m" / "m_0.mcap").read_bytes() == mcap_before
    assert yaml.safe_load((tmp_path / "m" / "metadata.yaml").read_text()) == yaml.safe_load(good)
    (tmp_path / "m" / "metadata.yaml").unlink()
    assert repair(tmp_path / "m").metadata_rewritten
    with RosbagsReader(tmp_path / "m") as rosbags:
        assert rosbags.message_count == 300


def test_check_reports_without_changing_anything(tmp_path: Path, capsys) -> None:
    live = write_bag(tmp_path / "live")
    bag = snapshot(live, tmp_path / "k")
    live.finish()
    before = files_of(bag)
    assert main([str(bag), "--check"]) == 1
    assert files_of(bag) == before
    assert "needs a repair" in capsys.readouterr().out
    assert main([str(bag)]) == 0
    assert "rewritten" in capsys.readouterr().out
    assert main([str(bag), "--check"]) == 0


def test_main_usage_and_errors(tmp_path: Path, capsys) -> None:
    assert main([]) == 2
    assert "usage: soft-gripper bag repair" in capsys.readouterr().err
    assert main(["--nope", str(tmp_path)]) == 2
    assert main(["--help"]) == 0
    assert main([str(tmp_path / "missing")]) == 1
    assert "must be a bag directory" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main([str(tmp_path / "empty")]) == 1
    assert "no .mcap file" in capsys.readouterr().err
    with pytest.raises(BagError, match="must be a bag directory"):
        repair(tmp_path / "missing")


def test_an_empty_file_without_metadata_becomes_an_empty_bag(tmp_path: Path) -> None:
    """The issue's 5 s SIGKILL of the old recorder: a 0-byte .mcap and no metadata.yaml."""
    bag = tmp_path / "zero"
    bag.mkdir()
    (bag / "zero_0.mcap").write_bytes(b"")
    assert BagReader(bag).message_count == 0
    result = repair(bag)
    assert result.files[0].rewritten and result.metadata_rewritten
    with RosbagsReader(bag) as rosbags:
        assert rosbags.message_count == 0
    assert not repair(bag).changed
