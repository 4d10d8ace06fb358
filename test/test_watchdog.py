"""Dead, hung and restarted participants over real DDS, in one process (toy participants).

A ``source`` publishes a same-tick output that a ``sink`` waits for in the same tick (the
valve bank -> plant -> sensors chain in miniature). The tests take nodes off the executor (a
hung process) or destroy and recreate them (a restarted one) and check, by tick numbers: the
clock drops only the stalled producer and names it on /diagnostics with the timeout that
applied, the consumer is released and keeps stepping, a restarted producer rejoins at a tick
boundary and the consumer waits for it again; a participant whose clock goes silent goes to its
safe state and says so, and comes back when ticks do; the heartbeat keeps that watchdog quiet
while the clock waits for a stalled participant.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Int64

from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS, LockstepParticipant
from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

pytestmark = pytest.mark.ros

SAFETY_S = 60.0  # wall-time safety net of every wait (the conditions are on tick numbers)


class Source(Node):
    """Publishes its step count (from 0 in this process) on /toy/drive, once per tick."""

    def __init__(self, **kw) -> None:
        super().__init__("source", **kw)
        self.lost: list[list[str]] = []
        self.lock = LockstepParticipant(
            self, "source", self.on_tick, on_lost=self.lost.append, clock_timeout_s=0.0
        )
        self.pub = self.lock.publisher(Int64, "/toy/drive")
        self.ticks: list[int] = []

    def on_tick(self, tick, delivered) -> None:
        if not tick.final:
            self.ticks.append(tick.index)
            self.pub.publish(Int64(data=tick.index))


class Sink(Node):
    """Takes /toy/drive in the same tick; records losses and the clock watchdog's calls."""

    def __init__(self, clock_timeout_s: float, **kw) -> None:
        super().__init__("sink", **kw)
        self.lost: list[list[str]] = []
        self.lock = LockstepParticipant(
            self,
            "sink",
            self.on_tick,
            ["/toy/drive"],
            on_lost=self.lost.append,
            on_clock_lost=lambda s: self.events.append(("clock_lost", self.lock.last_tick_index)),
            on_clock_back=lambda: self.events.append(("clock_back", self.lock.last_tick_index)),
            clock_timeout_s=clock_timeout_s,
        )
        self.lock.subscribe(Int64, "/toy/drive", same_tick=True)
        self.log: list[tuple[int, list[int]]] = []
        self.events: list[tuple[str, int]] = []

    def on_tick(self, tick, delivered) -> None:
        if not tick.final:
            self.log.append((tick.index, [m.data for _, m in delivered]))


class Monitor(Node):
    def __init__(self, **kw) -> None:
        super().__init__("monitor", **kw)
        self.diag: list[tuple[str, int, str, dict[str, str]]] = []
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, LOCKSTEP_QOS)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for s in msg.status:
            level = s.level[0] if isinstance(s.level, bytes) else int(s.level)
            self.diag.append((s.name, level, s.message, {kv.key: kv.value for kv in s.values}))

    def named(self, name: str) -> list[tuple[str, int, str, dict[str, str]]]:
        return [d for d in self.diag if d[0] == name]


@pytest.fixture
def toy_bench(rclpy_context):
    """A clock, a source, a sink and a monitor on one executor; every node destroyed after."""
    from rclpy.executors import SingleThreadedExecutor

    ctx = rclpy_context
    ex = SingleThreadedExecutor(context=ctx)
    nodes: list[Node] = []

    def add(node: Node) -> Node:
        nodes.append(node)
        ex.add_node(node)
        return node

    def spin_until(pred: Callable[[], bool], what: str) -> None:
        end = time.monotonic() + SAFETY_S
        while not pred():
            if time.monotonic() > end:
                pytest.fail(f"not within {SAFETY_S} s: {what}")
            ex.spin_once(timeout_sec=0.01)

    try:
        yield ctx, ex, add, spin_until
    finally:
        ex.shutdown()
        for n in nodes:
            n.destroy_node()


def _clock(ctx, rtf: float, **params) -> SimClockNode:
    overrides = [
        Parameter("participants", value=["source", "sink"]),
        Parameter("startup_grace_s", value=0.1),
        Parameter("tick_period_s", value=0.01),
        Parameter("real_time_factor", value=rtf),
        Parameter("rejoin_settle_s", value=0.2),
    ]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return SimClockNode(context=ctx, parameter_overrides=overrides)


def test_hung_producer_dropped_consumer_released_restarted_producer_rejoins(toy_bench) -> None:
    ctx, ex, add, spin_until = toy_bench
    monitor = add(Monitor(context=ctx))
    # wall-clock pace: the watchdog of acknowledgements is ack_timeout_s
    clock = add(_clock(ctx, 1.0, ack_timeout_s=1.5, participant_timeout_s=600.0))
    source, sink = add(Source(context=ctx)), add(Sink(0.8, context=ctx))
    spin_until(lambda: len(sink.log) >= 20, "20 ticks")
    # every tick k: the source's tick-k message, in tick k
    assert all(values == [k] for k, values in sink.log[:20]), sink.log[:20]

    ex.remove_node(source)  # hung: no more acks, no more outputs
    hung_at = source.ticks[-1]
    spin_until(lambda: monitor.named("sim_clock/source"), "the clock names the source")
    name, level, text, kv = monitor.named("sim_clock/source")[0]
    assert level == 2 and "dropped" in text and kv["ack_timeout_s"] == "1.5", (text, kv)
    assert kv["participant"] == "source" and int(kv["tick"]) == hung_at + 1
    # the sink, blocked on the source's same-tick output, is released, not dropped
    spin_until(lambda: len(sink.log) >= hung_at + 30, "the sink steps on")
    assert not monitor.named("sim_clock/sink")
    assert sink.lost == [["source"]]
    after = [values for k, values in sink.log if k > hung_at]
    assert after and all(values == [] for values in after)  # the input is missing
    # the clock waited 1.5 s for the source: its heartbeat kept the sink's 0.8 s watchdog quiet
    assert sink.events == []

    def rejoins(n: int) -> list[int]:
        ticks = [int(d[3]["tick"]) for d in monitor.diag if d[3].get("cause") == "rejoined"]
        return ticks if len(ticks) >= n else []

    # the hung source runs again: it finds itself dropped, goes safe and rejoins from its state
    ex.add_node(source)
    spin_until(lambda: rejoins(1), "the resumed source rejoins")
    rejoin_k = rejoins(1)[0]
    spin_until(lambda: sink.log[-1][0] >= rejoin_k + 20, "20 ticks after the rejoin")
    assert source.lost == [["source"]]  # its own loss: safe state
    assert any(d[3].get("cause") == "dropped" for d in monitor.named("source/lockstep"))
    assert rejoin_k in source.ticks
    # the sink waits for the rejoined source again: its tick-k message in tick k
    rejoined = [(k, v) for k, v in sink.log if k >= rejoin_k]
    assert all(values == [k] for k, values in rejoined[:20]), rejoined[:20]

    # restart: a new process of the source (a fresh node, counts from 0) rejoins
    ex.remove_node(source)
    spin_until(lambda: len(monitor.named("sim_clock/source")) >= 3, "the source dropped again")
    source.destroy_node()
    source2 = add(Source(context=ctx))
    spin_until(lambda: rejoins(2), "the restarted source rejoins")
    rejoin_k = rejoins(2)[1]
    spin_until(lambda: sink.log[-1][0] >= rejoin_k + 20, "20 ticks after the rejoin")
    assert source2.ticks[0] == rejoin_k and source2.lost == []
    rejoined = [(k, v) for k, v in sink.log if k >= rejoin_k]
    assert all(values == [k] for k, values in rejoined[:20]), rejoined[:20]
    assert clock.sim_time_ns >= (rejoin_k + 20) * 10_000_000
    assert sink.events == []  # the clock never went silent


def test_clock_silence_sends_participants_to_safe_state_and_they_resume(toy_bench) -> None:
    ctx, ex, add, spin_until = toy_bench
    monitor = add(Monitor(context=ctx))
    clock = add(_clock(ctx, 0.0, participant_timeout_s=1.0, ack_timeout_s=0.01))
    source, sink = add(Source(context=ctx)), add(Sink(0.8, context=ctx))
    # before the first tick the watchdog is off: the clock waits for startup_grace_s
    spin_until(lambda: len(sink.log) >= 10, "10 ticks")
    assert sink.events == []

    ex.remove_node(clock)  # the clock hangs: no tick, no heartbeat
    spin_until(lambda: sink.events, "the sink's clock watchdog")
    assert sink.events == [("clock_lost", sink.lock.last_tick_index)]
    spin_until(lambda: monitor.named("sink/lockstep"), "the sink says so on /diagnostics")
    _, level, text, kv = monitor.named("sink/lockstep")[0]
    assert level == 2 and kv["cause"] == "clock lost" and "sim_clock" in text
    stopped_at = sink.log[-1][0]

    ex.add_node(clock)  # ticks come back
    spin_until(lambda: sink.log[-1][0] >= stopped_at + 10, "ticks again")
    assert sink.events[-1][0] == "clock_back"
    spin_until(
        lambda: any(d[3].get("cause") == "clock back" for d in monitor.named("sink/lockstep")),
        "the sink says it resumed",
    )
    assert all(values == [k] for k, values in sink.log), "lockstep intact across the silence"

    # as fast as possible the documented policy is participant_timeout_s (ack_timeout_s is
    # the wall-clock watchdog)
    ex.remove_node(source)
    spin_until(lambda: monitor.named("sim_clock/source"), "the source dropped")
    kv = monitor.named("sim_clock/source")[0][3]
    assert kv["participant_timeout_s"] == "1" and "ack_timeout_s" not in kv
