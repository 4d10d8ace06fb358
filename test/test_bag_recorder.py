"""RecorderCore: registry, filters, statistics and a finish that is safe from signal handlers."""

from __future__ import annotations

import signal
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from std_msgs.msg import String

from soft_gripper_ros.bag import BagError, BagReader, BagWriter, RecorderCore
from soft_gripper_ros.bag.qos import make_qos_profile

PAYLOAD = serialize_message(String(data="tick"))


def test_counts_and_stats_per_topic(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "r")
    assert core.add_topic("/a", "std_msgs/String", [make_qos_profile()]) is True
    assert core.add_topic("/a", "std_msgs/msg/String") is False
    core.add_topic("/b", "std_msgs/msg/String")
    for k in range(6):
        assert core.record("/a" if k < 4 else "/b", PAYLOAD, 100 + k) is True
    core.record("/a", PAYLOAD, 50)  # out of order: still written
    stats = core.stats()
    assert stats.message_count == 7 and stats.byte_count == 7 * len(PAYLOAD)
    assert stats.out_of_order_count == 1
    assert (stats.start_time_ns, stats.end_time_ns, stats.duration_ns) == (50, 105, 55)
    a = stats.topics["/a"]
    assert (a.type_name, a.message_count, a.first_log_time_ns, a.last_log_time_ns) == (
        "std_msgs/msg/String", 5, 50, 103,
    )  # fmt: skip
    assert stats.topics["/b"].message_count == 2
    assert core.topics == {"/a": "std_msgs/msg/String", "/b": "std_msgs/msg/String"}
    assert core.finish() is True and core.stats().finished
    assert BagReader(tmp_path / "r").topics["/a"].message_count == 5


def test_include_and_exclude_filters(tmp_path: Path) -> None:
    core = RecorderCore.create(
        tmp_path / "f", include_topics={"/a", "/c", "/secret"}, exclude_topics={"/secret"}
    )
    assert core.wants("/a") and not core.wants("/secret") and not core.wants("/other")
    assert core.add_topic("/secret", "std_msgs/msg/String") is False
    assert core.add_topic("/other", "std_msgs/msg/String") is False
    core.add_topic("/a", "std_msgs/msg/String")
    assert core.record("/other", PAYLOAD, 1) is False
    assert core.record("/a", PAYLOAD, 1) is True
    with pytest.raises(BagError, match="topic='/c' was not registered"):
        core.record("/c", PAYLOAD, 1)  # wanted but never added: a node bug, raised
    core.finish()
    assert core.stats().skipped_count == 1
    assert list(BagReader(tmp_path / "f").topics) == ["/a"]


def test_every_topic_leaves_hidden_topics_out_unless_asked(tmp_path: Path) -> None:
    every = RecorderCore.create(tmp_path / "all")
    assert not every.wants("/ns/_private") and every.wants("/a_b")
    assert every.wants("/egripper/contact") and not every.wants("/_bench/valve_drive")
    assert every.add_topic("/_bench/valve_drive", "std_msgs/msg/Float64MultiArray") is False
    every.finish()
    hidden = RecorderCore.create(tmp_path / "hidden", include_hidden_topics=True)
    assert hidden.wants("/_bench/valve_drive") and hidden.wants("/egripper/contact")
    hidden.finish()
    named = RecorderCore.create(tmp_path / "named", include_topics={"/_bench/faults"})
    assert named.wants("/_bench/faults") and not named.wants("/egripper/contact")
    named.finish()


def test_unregistered_topic_without_filter_raises(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "u")
    with pytest.raises(BagError, match="topic='/ghost' was not registered"):
        core.record("/ghost", PAYLOAD, 1)
    core.finish()


def test_messages_after_finish_are_dropped_not_raised(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "d")
    core.add_topic("/a", "std_msgs/msg/String")
    core.record("/a", PAYLOAD, 1)
    assert core.finish() is True
    assert core.finish() is True  # idempotent
    assert core.record("/a", PAYLOAD, 2) is False
    assert core.add_topic("/late", "std_msgs/msg/String") is False
    stats = core.stats()
    assert stats.dropped_count == 1 and stats.message_count == 1 and stats.finished
    with RosbagsReader(tmp_path / "d") as reader:
        assert reader.message_count == 1


def test_finish_from_a_handler_that_interrupts_a_write_is_deferred(tmp_path: Path) -> None:
    """Simulate the signal arriving inside the MCAP write (same thread, lock held)."""
    writer = BagWriter(tmp_path / "sig")
    core = RecorderCore(writer)
    core.add_topic("/a", "std_msgs/msg/String")
    results: list[bool] = []
    original = writer.write

    def write_then_signal(*args: Any, **kwargs: Any) -> None:
        original(*args, **kwargs)
        results.append(core.finish())  # what the SIGINT handler does
        assert not writer.finished  # the file must not be closed under the write

    writer.write = write_then_signal  # type: ignore[method-assign]
    assert core.record("/a", PAYLOAD, 10) is True
    assert results == [False]  # deferred ...
    assert core.finished and writer.finished  # ... and done when the write returned
    assert core.record("/a", PAYLOAD, 11) is False
    assert [m.log_time_ns for m in BagReader(tmp_path / "sig").messages()] == [10]


def test_real_signal_handler_finishes_a_recording_loop(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "loop", chunk_size=1024)
    core.add_topic("/a", "std_msgs/msg/String")
    previous = signal.signal(signal.SIGUSR1, lambda signum, frame: core.finish())
    try:
        written = 0
        for k in range(100_000):
            if k == 500:
                signal.raise_signal(signal.SIGUSR1)
            if not core.record("/a", PAYLOAD, k):
                break
            written += 1
    finally:
        signal.signal(signal.SIGUSR1, previous)
    assert core.finished and 500 <= written < 100_000
    stats = core.stats()
    assert stats.message_count == written and stats.dropped_count == 1
    with RosbagsReader(tmp_path / "loop") as reader:
        assert reader.message_count == written


def test_finish_from_another_thread_waits_for_the_write(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "thr", chunk_size=1024)
    core.add_topic("/a", "std_msgs/msg/String")
    stop = threading.Event()
    count = [0]

    def callback_thread() -> None:
        k = 0
        while core.record("/a", PAYLOAD, k):
            k += 1
            count[0] = k
            if k == 200:
                stop.set()

    worker = threading.Thread(target=callback_thread)
    worker.start()
    assert stop.wait(timeout=30.0)
    assert core.finish() is True
    worker.join(timeout=30.0)
    assert not worker.is_alive()
    reader = BagReader(tmp_path / "thr")
    stamps = [m.log_time_ns for m in reader.messages()]
    assert stamps == list(range(len(stamps))) and len(stamps) >= 200


def test_core_refuses_a_finished_writer(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / "done")
    writer.finish()
    with pytest.raises(BagError, match="already finished"):
        RecorderCore(writer)


def test_record_many_writes_a_tick_under_one_stamp(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "many", include_topics={"/a", "/b", "/c"})
    core.add_topic("/a", "std_msgs/msg/String")
    core.add_topic("/b", "std_msgs/msg/String")
    batch = [("/a", PAYLOAD), ("/b", PAYLOAD), ("/other", PAYLOAD), ("/a", PAYLOAD)]
    assert core.record_many(batch, 500) == 3
    with pytest.raises(BagError, match="topic='/c' was not registered"):
        core.record_many([("/c", PAYLOAD)], 600)
    core.finish()
    assert core.record_many(batch, 700) == 0
    stats = core.stats()
    assert (stats.message_count, stats.skipped_count, stats.dropped_count) == (3, 1, 4)
    assert stats.topics["/a"].message_count == 2
    got = [(m.topic, m.log_time_ns) for m in BagReader(tmp_path / "many").messages()]
    assert sorted(got) == [("/a", 500), ("/a", 500), ("/b", 500)]


def test_a_finish_during_record_many_lands_after_the_current_message(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / "mid")
    core = RecorderCore(writer)
    core.add_topic("/a", "std_msgs/msg/String")
    original = writer.write
    calls = [0]

    def write_then_signal(*args: Any, **kwargs: Any) -> None:
        original(*args, **kwargs)
        calls[0] += 1
        if calls[0] == 2:
            assert core.finish() is False  # what the SIGINT handler does: deferred
            assert not writer.finished

    writer.write = write_then_signal  # type: ignore[method-assign]
    assert core.record_many([("/a", PAYLOAD)] * 5, 10) == 2
    assert core.finished and writer.finished
    assert core.stats().dropped_count == 3
    with RosbagsReader(tmp_path / "mid") as reader:
        assert reader.message_count == 2


def test_flush_if_due_passes_through_and_is_a_no_op_after_finish(tmp_path: Path) -> None:
    core = RecorderCore.create(tmp_path / "fl", chunk_max_age_s=1e-6)
    core.add_topic("/a", "std_msgs/msg/String")
    assert core.flush_if_due() is False  # nothing buffered
    core.record("/a", PAYLOAD, 1)
    time.sleep(0.001)  # 1 ms: a thousand times the 1 us age bound
    assert core.flush_if_due() is True
    assert core.loss_bound().chunk_max_age_s == 1e-6
    core.finish()
    assert core.flush_if_due() is False
