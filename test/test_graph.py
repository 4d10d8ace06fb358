"""The in-process lockstep graph: wiring from port declarations, same-tick order, timing."""

from __future__ import annotations

import pytest

from soft_gripper_ros.sim.lockstep.graph import Graph, GraphError
from soft_gripper_ros.sim.participants.base import Participant, ServiceReply, TickInfo
from soft_gripper_ros.sim.participants.ports import (
    PortKind,
    PortSpec,
    Published,
    RangeSample,
    TickInputs,
    Timing,
)


class Source(Participant):
    """Publishes the tick index on /a (same tick) and /b (next tick)."""

    default_name = "source"

    def inputs(self):
        return [PortSpec("/cmd", PortKind.SCALAR, every_ticks=0, external=True)]

    def outputs(self):
        return [
            PortSpec("/a", PortKind.SCALAR, timing=Timing.SAME_TICK),
            PortSpec("/b", PortKind.SCALAR),
        ]

    def __init__(self) -> None:
        self.cmds: list[tuple[int, float]] = []

    def step(self, tick: TickInfo, inputs: TickInputs):
        self.cmds += [(tick.index, v) for v in inputs.all("/cmd")]
        return [Published("/a", float(tick.index)), Published("/b", float(tick.index))]

    def call_service(self, name, request):
        return ServiceReply(True, "queued", (("/cmd", 7.0),))


class Sink(Participant):
    """Records what it got on /a and /b."""

    default_name = "sink"

    def __init__(self, same: bool = True) -> None:
        self.seen: list[tuple[int, str, float]] = []
        self._same = same

    def inputs(self):
        t = Timing.SAME_TICK if self._same else Timing.NEXT_TICK
        return [PortSpec("/a", PortKind.SCALAR, timing=t), PortSpec("/b", PortKind.SCALAR)]

    def outputs(self):
        return [PortSpec("/r", PortKind.RANGE)]

    def step(self, tick, inputs):
        self.seen += [(tick.index, t, v) for t, v in inputs.values]
        return [Published("/r", RangeSample(tick.stamp_ns, "f", 0.1, 0.0, 1.0, 0.1))]


def test_same_tick_edges_run_the_producer_first_whatever_the_list_order() -> None:
    src, sink = Source(), Sink()
    g = Graph([sink, src], 10_000_000)
    for _ in range(3):
        g.step()
    # /a arrives in its own tick, /b one tick later
    assert (0, "/a", 0.0) in sink.seen and (2, "/a", 2.0) in sink.seen
    assert (1, "/b", 0.0) in sink.seen and (2, "/b", 1.0) in sink.seen
    assert not any(k == 0 and t == "/b" for k, t, _ in sink.seen)


def test_values_cross_at_message_precision() -> None:
    src, sink = Source(), Sink()
    g = Graph([src, sink], 10_000_000)
    out = g.step()
    r = out["sink"][0].value
    assert r.range_m == float.fromhex("0x1.99999ap-4")  # 0.1 as float32
    assert r.range_m != 0.1


def test_external_values_are_republished_then_applied_at_the_tick_after() -> None:
    src, sink = Source(), Sink()
    g = Graph([src, sink], 10_000_000)
    g.step()
    g.inject("/cmd", 3.0)
    reply = g.call_service("source", "/srv", None)
    assert reply.success
    g.step()  # tick 1 republishes what arrived (what the bag records, stamped tick 1)
    assert src.cmds == []
    g.step()  # tick 2 applies it (a setpoint port: the latest of the tick wins)
    assert src.cmds == [(2, 7.0)]
    assert g.dropped_external["/cmd"] == 1


def test_external_setpoints_latest_wins_per_tick() -> None:
    src, sink = Source(), Sink()
    g = Graph([src, sink], 10_000_000)
    for v in (1.0, 2.0, 3.0):
        g.inject("/cmd", v)
    g.step()
    g.step()
    assert src.cmds == [(1, 3.0)]
    assert g.dropped_external["/cmd"] == 2


def test_inject_needs_an_external_input() -> None:
    g = Graph([Source(), Sink()], 10_000_000)
    with pytest.raises(GraphError, match="/a"):
        g.inject("/a", 1.0)


def test_a_cycle_of_same_tick_edges_is_refused_with_the_cycle_named() -> None:
    class Echo(Participant):
        default_name = "echo"

        def inputs(self):
            return [PortSpec("/r2", PortKind.SCALAR, timing=Timing.SAME_TICK)]

        def outputs(self):
            return [PortSpec("/cmd", PortKind.SCALAR, timing=Timing.SAME_TICK)]

        def step(self, tick, inputs):
            return [Published("/cmd", 0.0)]

    class Loop(Source):
        default_name = "loop"

        def inputs(self):
            return [PortSpec("/cmd", PortKind.SCALAR, timing=Timing.SAME_TICK)]

        def outputs(self):
            return [PortSpec("/r2", PortKind.SCALAR, timing=Timing.SAME_TICK)]

    with pytest.raises(GraphError, match="cycle"):
        Graph([Echo(), Loop()], 1_000_000)


def test_a_same_tick_input_without_producer_is_refused() -> None:
    with pytest.raises(GraphError, match="no producer"):
        Graph([Sink()], 1_000_000)


def test_same_tick_input_from_a_next_tick_output_is_refused() -> None:
    class Late(Source):
        def outputs(self):
            return [PortSpec("/a", PortKind.SCALAR), PortSpec("/b", PortKind.SCALAR)]

    with pytest.raises(GraphError, match="next tick"):
        Graph([Late(), Sink()], 1_000_000)


def test_port_spec_validation() -> None:
    with pytest.raises(ValueError, match="absolute"):
        PortSpec("a", PortKind.SCALAR)
    with pytest.raises(ValueError, match="every_ticks"):
        PortSpec("/a", PortKind.SCALAR, timing=Timing.SAME_TICK, every_ticks=2)
    assert PortSpec("/_bench/x", PortKind.ARRAY).internal
    assert not PortSpec("/x", PortKind.ARRAY).internal


class SlowSink(Sink):
    """A sink that steps every third tick (a view at a lower rate)."""

    default_name = "slow"

    def __init__(self, every: int = 3, same: bool = True, out_every: int = 3) -> None:
        super().__init__(same)
        self._every = every
        self._out_every = out_every
        self.dts: list[tuple[int, int]] = []

    @property
    def step_every_ticks(self) -> int:
        return self._every

    def outputs(self):
        return [PortSpec("/r", PortKind.RANGE, every_ticks=self._out_every)]

    def step(self, tick, inputs):
        self.dts.append((tick.index, tick.dt_ns))
        return super().step(tick, inputs)


def test_a_participant_with_a_step_period_gets_every_value_of_the_ticks_it_passed() -> None:
    src, fast, slow = Source(), Sink(), SlowSink(every=3)
    g = Graph([src, fast, slow], 10_000_000, names=["source", "fast", "slow"])
    outs = [g.step() for _ in range(7)]
    assert [k for k, _ in slow.dts] == [0, 3, 6]  # steps at its own rate only
    assert slow.dts[1][1] == 30_000_000  # dt over the ticks it passed
    assert [bool(o["slow"]) for o in outs] == [True, False, False, True, False, False, True]
    # at tick 6: /a (same tick) of ticks 4, 5, 6 and /b (next tick) of ticks 3, 4, 5, in order,
    # exactly what the every-tick sink received over ticks 4-6
    at6 = [(t, v) for k, t, v in slow.seen if k == 6]
    assert at6 == [("/a", 4.0), ("/a", 5.0), ("/a", 6.0), ("/b", 3.0), ("/b", 4.0), ("/b", 5.0)]
    every_tick = sorted((t, v) for k, t, v in fast.seen if 4 <= k <= 6)
    assert sorted(at6) == every_tick


@pytest.mark.parametrize(
    ("every", "out_every", "match"),
    [
        (0, 3, "step_every_ticks=0 must be an integer >= 1"),
        (3, 2, "/r every_ticks=2 is not a multiple of step_every_ticks=3"),
    ],
)
def test_a_step_period_is_checked_against_the_outputs(every, out_every, match) -> None:
    with pytest.raises(GraphError, match=match):
        Graph([Source(), SlowSink(every=every, out_every=out_every)], 10_000_000)


def test_a_same_tick_output_needs_every_tick() -> None:
    class SlowSource(Source):
        step_every_ticks = 2

    with pytest.raises(GraphError, match="/a is a same-tick output"):
        Graph([SlowSource(), Sink()], 10_000_000)
