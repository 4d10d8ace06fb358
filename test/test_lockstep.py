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


def _run_to(c: TickCoordinator, counts: dict[str, dict[str, int]]) -> None:
    """Every participant in ``counts`` acks the current tick with those counts."""
    for name, per_topic in counts.items():
        c.on_ack(name, c.current_index, per_topic)


def test_only_the_stalled_root_is_dropped_not_its_same_tick_consumer() -> None:
    """The plant stops; the sensors wait for its same-tick truth: only the plant is the cause."""
    c = TickCoordinator(["valves", "plant", "sensors"], 10)
    c.on_ack("valves", READY_TICK, {"/drive": 0}, same_tick=[])
    c.on_ack("plant", READY_TICK, {"/truth": 0}, same_tick=["/drive"])
    c.on_ack("sensors", READY_TICK, {"/p": 0}, same_tick=["/truth"])
    c.next_tick()
    c.on_ack("valves", 0, {"/drive": 1})
    assert sorted(c.missing()) == ["plant", "sensors"]
    assert c.stalled_roots() == ["plant"]
    c.drop("plant")
    assert c.missing() == ["sensors"] and c.dropped == {"plant": 0}
    c.on_ack("sensors", 0, {"/p": 1})  # released: stepped without the truth
    assert c.ready_for_next()
    # the valves stall too: both roots (neither waits for the other's same-tick output)
    c.next_tick()
    assert sorted(c.stalled_roots()) == ["sensors", "valves"]


def test_restarted_participant_is_dropped_then_rejoins_with_its_counts_rebased() -> None:
    c = TickCoordinator(["ctrl", "valves"], 10)
    c.on_ack("ctrl", READY_TICK, {"/cmd": 0})
    c.on_ack("valves", READY_TICK, {"/state": 0})
    for k in range(3):
        c.next_tick()
        _run_to(c, {"ctrl": {"/cmd": k + 1}, "valves": {"/state": 2 * (k + 1)}})
    assert c.expected_counts() == {"/cmd": 3, "/state": 6}
    # the controller process is restarted: 'ready' again with counts from 0
    assert c.on_ack("ctrl", READY_TICK, {"/cmd": 0}) == "restarted"
    assert "ctrl" in c.dropped and c.rejoin_candidates == ["ctrl"]
    assert c.on_ack("ctrl", READY_TICK, {"/cmd": 0}) is None  # repeated ready: nothing new
    c.next_tick()  # tick 3 goes on without it
    c.on_ack("valves", 3, {"/state": 8})
    reb = c.begin_rebase(["ctrl"])
    assert (reb.index, reb.rebase) == (4, ("ctrl",))
    assert dict(reb.expected_counts) == {"/cmd": 3, "/state": 8}
    assert not c.ready_for_next() and sorted(c.rebase_missing()) == ["ctrl", "valves"]
    with pytest.raises(LockstepError, match="rebase not acknowledged"):
        c.next_tick()
    c.on_ack("valves", 3, {"/state": 8}, rebased=4)
    c.on_ack("ctrl", READY_TICK, {"/cmd": 0}, rebased=4)
    assert c.ready_for_next() and c.dropped == {} and c.rebase_pending is None
    t4 = c.next_tick()
    assert dict(t4.expected_counts) == {"/cmd": 3, "/state": 8}
    assert sorted(c.missing()) == ["ctrl", "valves"]
    c.on_ack("ctrl", 4, {"/cmd": 1})  # its new life counts from 0, on top of the old 3
    c.on_ack("valves", 4, {"/state": 10})
    assert c.next_tick().expected_counts == {"/cmd": 4, "/state": 10}


def test_rebase_needs_a_candidate_and_an_acknowledged_tick() -> None:
    c = TickCoordinator(["a", "b"], 10)
    c.on_ack("a", READY_TICK, {})
    c.on_ack("b", READY_TICK, {})
    c.next_tick()
    with pytest.raises(LockstepError, match="not acknowledged"):
        c.begin_rebase(["a"])
    c.on_ack("a", 0, {})
    c.on_ack("b", 0, {})
    with pytest.raises(LockstepError, match="rejoin candidates"):
        c.begin_rebase(["a"])
    c.drop("b")
    assert c.on_ack("b", 0, {}) is None  # a dropped participant's late ack is ignored
    assert c.on_ack("b", READY_TICK, {}) == "rejoin"
    c.begin_rebase(["b"])
    c.on_ack("a", 0, {}, rebased=1)
    assert c.rebase_missing() == ["b"]
    c.abandon_rebase("b")  # it never answered: stays dropped, no longer a candidate
    assert c.rebase_pending is None and "b" in c.dropped and c.rejoin_candidates == []


def test_coordinator_counts_its_own_messages() -> None:
    c = TickCoordinator(["a"], 10)
    c.on_ack("a", READY_TICK, {"/diagnostics": 0})
    c.add_own("/diagnostics")
    assert c.next_tick().expected_counts == {"/diagnostics": 1}


def test_inbox_rebase_drops_a_dead_writers_extra_and_skips_what_never_comes() -> None:
    box = LockstepInbox(["/a", "/b", "/ext"])
    for m in ("a0", "a1", "a2"):
        box.push("/a", m)
    box.push("/b", "b0")
    assert box.take({"/a": 1, "/b": 1}) == [("/a", "a0"), ("/b", "b0")]
    # the counts through the boundary: /a 2 (a2 was published unacknowledged), /b 3
    box.push("/ext", "user")
    assert box.rebase({"/a": 2, "/b": 3}) == {"/a": -1, "/b": 2}
    assert box.received("/a") == 2 and box.received("/b") == 3
    box.push("/b", "b3")
    assert box.take({"/a": 2, "/b": 4}) == [("/a", "a1"), ("/b", "b3"), ("/ext", "user")]


def test_inbox_rebase_reset_discards_the_history_of_a_rejoiner() -> None:
    box = LockstepInbox(["/a"])
    for m in range(5):
        box.push("/a", m)  # transient-local history: some subset of what was published
    assert box.rebase({"/a": 40}, reset=True) == {"/a": 35}
    box.push("/a", "new")
    assert box.take({"/a": 41}) == [("/a", "new")]


def test_coordinator_waits_for_a_participant_with_a_step_period_at_its_ticks_only() -> None:
    c = TickCoordinator(["fast", "view"], 1000)
    c.on_ack("fast", READY_TICK, {})
    c.on_ack("view", READY_TICK, {"/shape": 0}, every=4)
    c.next_tick()  # tick 0: everyone
    assert c.missing() == ["fast", "view"]
    c.on_ack("fast", 0, {})
    c.on_ack("view", 0, {"/shape": 1})
    for k in (1, 2, 3):
        c.next_tick()
        assert c.missing() == ["fast"] and not c.due("view")
        c.on_ack("fast", k, {})
    t4 = c.next_tick()
    assert t4.index == 4 and c.missing() == ["fast", "view"]  # its next step
    assert dict(t4.expected_counts) == {"/shape": 1}
    c.on_ack("fast", 4, {"stop": 0}, stop=True)
    c.on_ack("view", 4, {"/shape": 2})
    final = c.next_tick()
    assert final.final and final.index == 5 and c.missing() == ["fast", "view"]  # final: all
    with pytest.raises(LockstepError, match="every=0 must be >= 1"):
        c.on_ack("view", 5, {}, every=0)
