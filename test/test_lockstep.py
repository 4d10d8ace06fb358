"""The lockstep barrier logic (pure) — ordering, counts, external topics."""

from __future__ import annotations

import pytest

from soft_gripper_ros.sim.lockstep import (
    READY_TICK,
    LockstepError,
    LockstepInbox,
    PublishCounter,
    TickCoordinator,
)


def test_coordinator_waits_for_every_participant() -> None:
    c = TickCoordinator(["a", "b"], 1000)
    assert not c.ready_for_next()
    c.on_ack("a", READY_TICK, {"/x": 0})
    assert c.missing() == ["b"]
    c.on_ack("b", READY_TICK, {"/y": 0})
    t0 = c.next_tick()
    assert (t0.index, t0.stamp_ns, dict(t0.expected_counts)) == (0, 0, {"/x": 0, "/y": 0})
    c.on_ack("a", 0, {"/x": 2})
    assert not c.ready_for_next()
    c.on_ack("b", 0, {"/y": 1, "/x": 1})
    t1 = c.next_tick()
    assert t1.stamp_ns == 1000 and dict(t1.expected_counts) == {"/x": 3, "/y": 1}


def test_coordinator_rejects_bad_traffic() -> None:
    c = TickCoordinator(["a"], 10)
    with pytest.raises(LockstepError, match="only tick -1 was sent"):
        c.on_ack("a", 0, {})
    c.on_ack("a", READY_TICK, {"/x": 3})
    with pytest.raises(LockstepError, match="went down"):
        c.on_ack("a", READY_TICK, {"/x": 2})
    with pytest.raises(LockstepError, match="not acknowledged"):
        c.next_tick()
        c.next_tick()
    c.on_ack("stranger", 0, {})  # ignored
    with pytest.raises(LockstepError, match="tick_period_ns"):
        TickCoordinator(["a"], 0)
    with pytest.raises(LockstepError, match="duplicates"):
        TickCoordinator(["a", "a"], 1)


def test_inbox_delivers_exactly_the_expected_messages_in_order() -> None:
    box = LockstepInbox(["/b", "/a"])
    box.push("/a", 1)
    box.push("/b", "x")
    box.push("/a", 2)
    assert not box.ready({"/a": 3})
    assert box.waiting_for({"/a": 3}) == {"/a": (2, 3)}
    # a faster peer's message of the *next* tick is held back
    assert box.take({"/a": 1, "/b": 1}) == [("/a", 1), ("/b", "x")]
    box.push("/a", 3)
    assert box.take({"/a": 3, "/b": 1}) == [("/a", 2), ("/a", 3)]
    with pytest.raises(LockstepError, match="not ready"):
        box.take({"/a": 4})


def test_inbox_external_topic_delivers_everything() -> None:
    box = LockstepInbox(["/cmd"])
    box.push("/cmd", "open")
    box.push("/cmd", "close")
    assert box.take({}) == [("/cmd", "open"), ("/cmd", "close")]
    with pytest.raises(LockstepError, match="not one of"):
        box.push("/other", 1)


def test_publish_counter_declares_and_counts() -> None:
    pc = PublishCounter()
    pc.declare("/x")
    assert pc.snapshot() == {"/x": 0}
    pc.add("/x")
    pc.add("/y", 2)
    assert pc.snapshot() == {"/x": 1, "/y": 2}
