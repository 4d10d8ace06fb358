"""Every participant of a bench in one process, with the lockstep's exact timing (no ROS).

The graph is wired from the participants' port declarations only: an input receives what any
participant published on its topic. At tick k each participant, in the order of the same-tick
edges, receives

* the ``NEXT_TICK`` values published at tick k-1,
* the ``SAME_TICK`` values its producers published at tick k (they ran before it),
* external values (a user's command, a service call) injected before tick k-1: tick k-1
  republished them on their topic (the bag holds what was applied, stamped with the tick it
  takes effect from),

steps, and publishes. A participant with a step period n > 1
(:attr:`~soft_gripper_ros.sim.participants.base.Participant.step_every_ticks`) steps only at
the ticks k % n == 0 and receives there everything the ticks it passed over would have
delivered, in order per topic. This is the order the ROS lockstep (:mod:`soft_gripper_ros.nodes.lockstep_ros`)
guarantees across processes, so a graph run and a multi-process run give the same values;
calibration, sweeps and the fast tests use it.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Sequence
from typing import Any

from soft_gripper_ros.sim.participants.base import (
    Participant,
    ServiceReply,
    TickInfo,
    step_period,
)
from soft_gripper_ros.sim.participants.ports import (
    PortSpec,
    Published,
    TickInputs,
    Timing,
    external_policy,
    wire,
)


class GraphError(ValueError):
    """The participants' ports do not form a valid bench (cycle, missing producer, clash)."""


def _order(participants: Sequence[Participant], names: Sequence[str]) -> list[int]:
    """Indices of ``participants`` sorted so every same-tick producer runs before its consumers.

    :raises GraphError: on a cycle of same-tick edges or a same-tick input without a producer.
    """
    producer: dict[str, list[int]] = defaultdict(list)
    for i, p in enumerate(participants):
        for spec in p.outputs():
            producer[spec.topic].append(i)
    deps: dict[int, set[int]] = {i: set() for i in range(len(participants))}
    for i, p in enumerate(participants):
        for spec in p.inputs():
            if spec.timing is not Timing.SAME_TICK:
                continue
            makers = [j for j in producer.get(spec.topic, []) if j != i]
            if not makers and spec.optional:
                continue  # an optional input without its producer: nothing arrives
            if not makers:
                raise GraphError(
                    f"{names[i]}: same-tick input {spec.topic} has no producer in the graph "
                    f"(participants: {list(names)})"
                )
            for j in makers:
                out = next(s for s in participants[j].outputs() if s.topic == spec.topic)
                if out.timing is not Timing.SAME_TICK:
                    raise GraphError(
                        f"{names[i]} reads {spec.topic} in the same tick but {names[j]} publishes "
                        "it for the next tick"
                    )
            deps[i].update(makers)
    order: list[int] = []
    state: dict[int, int] = {}

    def visit(i: int, path: list[int]) -> None:
        if state.get(i) == 2:
            return
        if state.get(i) == 1:
            cycle = " -> ".join(names[j] for j in [*path, i])
            raise GraphError(f"same-tick edges form a cycle: {cycle}")
        state[i] = 1
        for j in sorted(deps[i]):
            visit(j, [*path, i])
        state[i] = 2
        order.append(i)

    for i in range(len(participants)):
        visit(i, [])
    return order


class Graph:
    """A bench of participants stepped in lockstep, in process.

    :param participants: the participants (names from ``names`` or their ``default_name``).
    :param tick_period_ns: simulated time per tick [ns] > 0.
    :param names: participant names (unique); default the ``default_name`` of each.
    """

    def __init__(
        self,
        participants: Sequence[Participant],
        tick_period_ns: int,
        names: Sequence[str] | None = None,
    ) -> None:
        if int(tick_period_ns) <= 0:
            raise GraphError(f"tick_period_ns={tick_period_ns} must be > 0")
        self.participants = list(participants)
        self.names = list(names or [p.default_name for p in self.participants])
        if len(set(self.names)) != len(self.names):
            raise GraphError(f"participant names {self.names} are not unique")
        self.tick_period_ns = int(tick_period_ns)
        self._order = _order(self.participants, self.names)
        try:
            self._every = [
                step_period(p, n) for p, n in zip(self.participants, self.names, strict=True)
            ]
        except ValueError as exc:
            raise GraphError(str(exc)) from None
        self._backlog: list[dict[str, list[Any]]] = [{} for _ in self.participants]
        """Per participant with a step period: the values of the ticks it passed over."""
        self._inputs: list[set[str]] = [{s.topic for s in p.inputs()} for p in self.participants]
        self._same_tick: list[set[str]] = [
            {s.topic for s in p.inputs() if s.timing is Timing.SAME_TICK} for p in self.participants
        ]
        self._sorted_inputs = [sorted(ins) for ins in self._inputs]
        self._external_specs: dict[str, PortSpec] = {
            spec.topic: spec for p in self.participants for spec in p.inputs() if spec.external
        }
        self.last_external: dict[str, list[Any]] = {}
        """Users' values republished at the last tick, per topic."""
        self.dropped_external: dict[str, int] = defaultdict(int)
        """Users' values dropped by the external policy, per topic."""
        self.tick_index = -1
        self._previous: dict[str, list[Any]] = {}  # the last tick's values per topic, in order
        self._external: dict[str, list[Any]] = defaultdict(list)
        self.observers: list[Callable[[TickInfo, str, list[Published]], None]] = []
        """Called after each participant's step with (tick, name, its outputs)."""

    def by_name(self, name: str) -> Participant:
        """The participant called ``name``."""
        return self.participants[self.names.index(name)]

    def output_specs(self) -> dict[str, PortSpec]:
        """Every output port of the graph by topic."""
        out: dict[str, PortSpec] = {}
        for p in self.participants:
            for spec in p.outputs():
                out.setdefault(spec.topic, spec)
        return out

    def inject(self, topic: str, value: Any) -> None:
        """A value from outside the bench (a user's message, a service call). As on the ROS
        graph, the next tick republishes it on ``topic`` (after the external policy, see
        :func:`~soft_gripper_ros.sim.participants.ports.external_policy`) and the tick after
        delivers it to every participant that reads the topic.

        :raises GraphError: when no participant reads ``topic`` as an external input.
        """
        if topic not in self._external_specs:
            raise GraphError(
                f"no participant reads {topic} as an external input; external inputs: "
                f"{sorted(self._external_specs)}"
            )
        self._external[topic].append(wire(value))

    def call_service(self, participant: str, service: str, request: Any) -> ServiceReply:
        """Call a participant's service between ticks (its injections reach the next tick)."""
        reply = self.by_name(participant).call_service(service, request)
        for topic, value in reply.inject:
            self.inject(topic, value)
        return reply

    def step(self) -> dict[str, list[Published]]:
        """One tick of every participant. :returns: outputs per participant name."""
        k = self.tick_index + 1
        tick = TickInfo(k, k * self.tick_period_ns, self.tick_period_ns if k > 0 else 0)
        external, self._external = self._external, defaultdict(list)
        previous = self._previous
        now: dict[str, list[Any]] = defaultdict(list)  # this tick's values per topic, in order
        self.last_external: dict[str, list[Any]] = {}
        for topic, values in external.items():  # republished at this tick (module docstring)
            kept, dropped = external_policy(self._external_specs[topic], values)
            now[topic].extend(kept)
            self.last_external[topic] = kept
            self.dropped_external[topic] += dropped
        produced: dict[str, list[Published]] = {}
        for i in self._order:
            part, same = self.participants[i], self._same_tick[i]
            every = self._every[i]
            if every > 1 and k % every:
                back = self._backlog[i]  # passed over: keep what this tick would deliver
                for topic in self._sorted_inputs[i]:
                    got = (now if topic in same else previous).get(topic)
                    if got:
                        back.setdefault(topic, []).extend(got)
                produced[self.names[i]] = []
                continue
            back = self._backlog[i] if every > 1 else None
            values: list[tuple[str, Any]] = []
            for topic in self._sorted_inputs[i]:
                if back:
                    for v in back.pop(topic, ()):
                        values.append((topic, v))
                src = now if topic in same else previous
                for v in src.get(topic, ()):
                    values.append((topic, v))
            at = tick
            if every > 1 and k > 0:  # from its last step, as the ROS host computes it
                at = TickInfo(k, tick.stamp_ns, every * self.tick_period_ns)
            outs = []
            for o in part.step(at, TickInputs(values)):
                w = wire(o.value)  # most values are already at wire precision (wire() is self)
                outs.append(o if w is o.value else Published(o.topic, w))
            produced[self.names[i]] = outs
            for o in outs:
                now[o.topic].append(o.value)
            for obs in self.observers:
                obs(tick, self.names[i], outs)
        self._previous = now
        self.tick_index = k
        return produced

    @property
    def wants_stop(self) -> bool:
        """True when a participant asks to end the run."""
        return any(p.wants_stop for p in self.participants)
