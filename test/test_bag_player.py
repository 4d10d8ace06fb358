"""PlayerCore: bag time <-> playback time, rate, offsets, topic selection, /clock."""

from __future__ import annotations

import pytest
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from soft_gripper_ros.bag import BagError, BagReader, BagWriter, PlayerCore

T0_NS = 1_000_000_000_000  # bag start (sim time 1000 s)
MS = 1_000_000


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> BagReader:
    """/p every 10 ms (0..90 ms), /q at 5 and 55 ms, /clock every 10 ms, all after T0."""
    path = tmp_path_factory.mktemp("player") / "bag"
    payload = serialize_message(String(data="x"))
    with BagWriter(path) as writer:
        writer.add_topic("/p", "std_msgs/msg/String")
        writer.add_topic("/q", "std_msgs/msg/String")
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for k in range(10):
            writer.write("/p", payload, T0_NS + 10 * k * MS)
            writer.write("/clock", serialize_message(Clock()), T0_NS + 10 * k * MS)
        writer.write("/q", payload, T0_NS + 5 * MS)
        writer.write("/q", payload, T0_NS + 55 * MS)
    return BagReader(path)


def stamps(messages: list) -> list[int]:
    return [(m.log_time_ns - T0_NS) // MS for m in messages]


def test_rate_one_follows_bag_time(bag: BagReader) -> None:
    player = PlayerCore(bag, topics=["/p", "/q"])
    assert player.start_bag_time_ns == T0_NS
    assert stamps(player.due_at(0)) == [0]
    assert stamps(player.due_at(5 * MS - 1)) == []
    assert stamps(player.due_at(5 * MS)) == [5]
    assert stamps(player.due_at(30 * MS)) == [10, 20, 30]
    assert stamps(player.due_at(30 * MS)) == []  # nothing twice
    rest = player.due_at(10**12)
    assert stamps(rest) == [40, 50, 55, 60, 70, 80, 90]
    assert player.finished and player.published_count == 12
    assert player.next_due_elapsed_ns() is None


@pytest.mark.parametrize(("rate", "elapsed_for_50ms"), [(2.0, 25 * MS), (0.5, 100 * MS)])
def test_rate_factor_scales_playback_time(
    bag: BagReader, rate: float, elapsed_for_50ms: int
) -> None:
    player = PlayerCore(bag, topics=["/p"], rate=rate)
    player.due_at(0)
    assert stamps(player.due_at(elapsed_for_50ms - 1)) == [10, 20, 30, 40]
    assert stamps(player.due_at(elapsed_for_50ms)) == [50]
    assert player.bag_time_at(elapsed_for_50ms) == T0_NS + 50 * MS
    assert player.elapsed_for(T0_NS + 50 * MS) == elapsed_for_50ms


@pytest.mark.parametrize("rate", [1.0, 3.0, 0.3, 1 / 7, 999.0])
def test_next_due_time_is_exactly_when_the_message_becomes_due(bag: BagReader, rate: float) -> None:
    """Wall-clock pacing: waking at next_due_elapsed_ns() gets the message, 1 ns earlier not."""
    player = PlayerCore(bag, rate=rate)
    order = []
    while (wake := player.next_due_elapsed_ns()) is not None:
        assert player.due_at(wake - 1) == [] or wake == 0
        batch = player.due_at(wake)
        assert batch and batch[0].log_time_ns <= player.bag_time_at(wake)
        order.extend(batch)
    assert [m.log_time_ns for m in order] == sorted(m.log_time_ns for m in bag.messages())


def test_start_offset_skips_the_beginning(bag: BagReader) -> None:
    player = PlayerCore(bag, topics=["/p", "/q"], start_offset_ns=50 * MS)
    assert player.start_bag_time_ns == T0_NS + 50 * MS
    assert stamps(player.due_at(0)) == [50]
    assert stamps(player.due_at(5 * MS)) == [55]


def test_topic_selection_and_unknown_topics(bag: BagReader) -> None:
    player = PlayerCore(bag, topics=["/q"])
    assert stamps(list(player)) == [5, 55]
    with pytest.raises(BagError, match=r"topics \['/nope'\] are not in the bag"):
        PlayerCore(bag, topics=["/nope", "/p"])


def test_publish_clock_drops_the_recorded_clock_and_reports_bag_time(bag: BagReader) -> None:
    player = PlayerCore(bag, publish_clock=True)
    assert player.topics == frozenset({"/p", "/q"})
    assert player.clock_time_ns() == T0_NS
    player.due_at(42 * MS)
    assert player.clock_time_ns() == T0_NS + 42 * MS
    assert player.clock_time_ns(elapsed_ns=70 * MS) == T0_NS + 70 * MS
    assert player.clock_time_ns(elapsed_ns=10**15) == bag.end_time_ns  # clamped at the end
    assert "/clock" in PlayerCore(bag).topics


def test_simulated_time_driving_with_due(bag: BagReader) -> None:
    """The node passes the bag time it reached every tick (2 ms ticks here)."""
    player = PlayerCore(bag, topics=["/p"])
    per_tick = [len(player.due(T0_NS + tick * 2 * MS)) for tick in range(50)]
    assert sum(per_tick) == 10 and per_tick[0] == 1 and per_tick[5] == 1 and per_tick[1] == 0
    assert player.due(T0_NS) == []  # time never runs back


def test_set_rate_changes_speed_without_jumping(bag: BagReader) -> None:
    player = PlayerCore(bag, topics=["/p"])
    player.due_at(20 * MS)
    before = player.bag_time_at(20 * MS)
    player.set_rate(2.0, elapsed_ns=20 * MS)
    assert player.bag_time_at(20 * MS) == before
    assert player.bag_time_at(30 * MS) == T0_NS + 40 * MS
    assert stamps(player.due_at(30 * MS)) == [30, 40]
    with pytest.raises(BagError, match="rate=0"):
        player.set_rate(0, elapsed_ns=30 * MS)


def test_reset_restarts_from_the_offset(bag: BagReader) -> None:
    player = PlayerCore(bag, topics=["/q"])
    assert len(list(player)) == 2 and player.finished
    player.reset()
    assert not player.finished and stamps(player.due_at(10 * MS)) == [5]


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"rate": 0.0}, "rate=0.0"),
        ({"rate": -1.0}, "rate=-1.0"),
        ({"rate": float("nan")}, "rate=nan"),
        ({"rate": 1e4}, "rate=10000.0"),
        ({"start_offset_ns": -1}, "start_offset_ns=-1"),
        ({"start_offset_ns": 0.5}, "start_offset_ns=0.5"),
    ],
)
def test_bad_arguments(bag: BagReader, kwargs: dict, pattern: str) -> None:
    with pytest.raises(BagError, match=pattern):
        PlayerCore(bag, **kwargs)


def test_due_rejects_float_time(bag: BagReader) -> None:
    with pytest.raises(BagError, match="until_bag_time_ns=1.5"):
        PlayerCore(bag).due(1.5)  # type: ignore[arg-type]
