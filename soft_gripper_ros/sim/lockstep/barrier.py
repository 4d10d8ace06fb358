"""Lockstep simulated time across processes: the barrier logic, free of rclpy.

The bench is a set of *participants* (valve bank, plant, sensors, controller, recorder, player).
One coordinator (the ``sim_clock`` node) advances simulated time in ticks of ``tick_period_ns``.
At tick k every participant

1. receives every *counted* message the participants published at ticks <= k-1, and none of
   tick k,
2. applies them, advances its state from t_{k-1} to t_k, publishes its outputs stamped t_k,
3. acknowledges tick k with its *cumulative* number of messages published per topic.

The coordinator starts tick k+1 only when every participant acknowledged tick k, and sends with
it the expected cumulative count of every counted topic (the sum over participants). A
participant delivers, per topic, exactly the messages up to that count and keeps any later ones
(already published in tick k+1 by a faster peer) for the next tick. Reliable DDS delivers one
writer's messages in order, so the delivered set, and its order per topic, is the same in every
run: with the same seed and inputs the whole bench is deterministic across processes.

A topic that no participant publishes (a user's ``ros2 topic pub``) has no expected count; its
messages are delivered at the next tick as they arrive (external input is not deterministic by
nature; pause the clock to inject it at a known tick).

Dead, hung and restarted participants (``docs/RELIABILITY_NODES.md``):

* :meth:`TickCoordinator.stalled_roots` names the participants that keep a tick waiting by
  themselves: a participant blocked on the same-tick input of another missing participant (the
  sensors on a dead plant's truth) is not a cause; the clock drops only the roots and tells the
  others at once, so the blocked consumers are released (the input is marked missing) and ack.
* A participant that acks 'ready' again after it stepped (a restarted process: its counts
  start at 0) is dropped as restarted and becomes a rejoin candidate, as is a dropped
  participant that acks 'ready'. The clock re-admits candidates at a tick boundary with a
  **rebase** (:meth:`TickCoordinator.begin_rebase`): every participant sets its inbox so that
  what it received equals the expected counts of the boundary (:meth:`LockstepInbox.rebase`;
  the rejoiner discards its transient-local history), the clock keeps the rejoiner's old
  counts as an offset so the expected counts stay cumulative, and the next tick goes to all.

A participant may step at a lower rate, every n-th tick (``every`` in its ready ack; e.g. the
3-D view at the 25 Hz of its output): it steps and acknowledges only the ticks k with
k % n == 0 (and the final tick), and receives at those every counted message since its last
step (the counts are cumulative). The coordinator waits for it at those ticks only.

All stamps are integer nanoseconds of simulated time.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

READY_TICK = -1
"""Tick index a participant acknowledges before tick 0: 'I am up and my inputs are matched'."""


class LockstepError(ValueError):
    """Inconsistent lockstep traffic (an ack for a tick that was not sent, a count that shrank)."""


@dataclass(frozen=True)
class Tick:
    """One step of simulated time.

    :param index: tick number k >= 0.
    :param stamp_ns: simulated time t_k [ns].
    :param expected_counts: cumulative messages per counted topic published through tick k-1.
    """

    index: int
    stamp_ns: int
    expected_counts: Mapping[str, int] = field(default_factory=dict)
    final: bool = False
    """The run's last tick: participants take the messages through tick k-1 (the recorder writes
    them) but do not step or publish. The clock sends it after a participant asked to stop."""
    rebase: tuple[str, ...] | None = None
    """Not a tick but a rebase before tick ``index`` (:meth:`TickCoordinator.begin_rebase`): the
    participants named here rejoin; every participant rebases its inbox on ``expected_counts``
    (the counts through tick ``index - 1``) and acks with ``rebased=index``."""


class TickCoordinator:
    """The coordinator's barrier: which participants acknowledged, and what comes next.

    :param participants: names of every participant that must acknowledge each tick.
    :param tick_period_ns: simulated time between ticks [ns], > 0.
    """

    def __init__(self, participants: Sequence[str], tick_period_ns: int) -> None:
        if not participants:
            raise LockstepError("participants=[] must name at least one participant")
        if len(set(participants)) != len(participants):
            raise LockstepError(f"participants={list(participants)} has duplicates")
        if int(tick_period_ns) <= 0:
            raise LockstepError(f"tick_period_ns={tick_period_ns} must be > 0")
        self._participants = tuple(participants)
        self._period_ns = int(tick_period_ns)
        self._counts: dict[str, dict[str, int]] = {p: {} for p in participants}
        self._acked: dict[str, int] = {p: READY_TICK - 1 for p in participants}
        self._current = READY_TICK  # the tick the participants are working on
        self._stop_requested_at: int | None = None
        self._final = False
        self._dropped: dict[str, int] = {}  # participant -> tick at which it was dropped
        self._offsets: dict[str, dict[str, int]] = {p: {} for p in participants}
        """Counts of earlier lives of a participant (before it rejoined)."""
        self._same_tick: dict[str, frozenset[str]] = {p: frozenset() for p in participants}
        self._every: dict[str, int] = dict.fromkeys(participants, 1)
        """Step period of each participant in ticks (from its ready ack; 1 = every tick)."""
        self._own: dict[str, int] = {}  # the coordinator's own counted messages (diagnostics)
        self._candidates: list[str] = []  # dropped participants that acked 'ready' again
        self._rebase: Tick | None = None
        self._rebased: set[str] = set()

    @property
    def participants(self) -> tuple[str, ...]:
        """Names of the participants, in configuration order."""
        return self._participants

    @property
    def dropped(self) -> dict[str, int]:
        """Participants dropped from the lockstep, with the tick they were dropped at."""
        return dict(self._dropped)

    def drop(self, participant: str) -> None:
        """Stop waiting for ``participant`` (it stopped acknowledging). Its published counts so
        far stay in the expected counts (its messages were delivered); the run goes on without
        it until it rejoins (:meth:`begin_rebase`)."""
        if participant in self._counts and participant not in self._dropped:
            self._dropped[participant] = self._current
            self._rebased.discard(participant)

    def stalled_roots(self) -> list[str]:
        """The missing participants that keep the current tick waiting by themselves.

        A missing participant whose same-tick input (declared in its ready ack) is published by
        another missing participant is blocked by that one and is not a root: it steps once the
        producer is dropped and its input is released. When every missing participant is
        blocked (impossible for an acyclic same-tick graph) all of them are returned.
        """
        missing = self.missing()
        producers: dict[str, set[str]] = {}
        for p in missing:
            for topic in (*self._counts[p], *self._offsets[p]):
                producers.setdefault(topic, set()).add(p)
        roots = [
            p for p in missing if not any(producers.get(t, set()) - {p} for t in self._same_tick[p])
        ]
        return roots or missing

    def add_own(self, topic: str, n: int = 1) -> None:
        """Count ``n`` messages the coordinator itself published on a counted topic (its
        ``/diagnostics``): participants that subscribe the topic expect them like any other."""
        self._own[topic] = self._own.get(topic, 0) + n

    @property
    def rejoin_candidates(self) -> list[str]:
        """Dropped participants that acknowledged 'ready' again (a restarted node)."""
        return [p for p in self._candidates if p in self._dropped]

    @property
    def rebase_pending(self) -> Tick | None:
        """The rebase in progress (sent, not yet acknowledged by all), else None."""
        return self._rebase

    def begin_rebase(self, rejoining: Sequence[str]) -> Tick:
        """Start re-admitting ``rejoining`` at the boundary before the next tick.

        Call when :meth:`ready_for_next` holds. Every live participant and every rejoiner must
        ack the returned rebase (``rebased=index``); then :meth:`ready_for_next` holds again and
        :meth:`next_tick` goes to all of them, the rejoiners counted from 0 again on top of
        their earlier counts (an offset).

        :raises LockstepError: when the current tick is not acknowledged, a rebase is already
            in progress, the run is at its final tick, or a name is not a rejoin candidate.
        """
        if self._rebase is not None:
            raise LockstepError(f"a rebase before tick {self._rebase.index} is in progress")
        missing = self.missing()
        if missing or self._final:
            raise LockstepError(
                f"cannot rebase at tick {self._current}: "
                + (f"not acknowledged by {missing}" if missing else "final tick sent")
            )
        bad = [p for p in rejoining if p not in self.rejoin_candidates]
        if bad or not rejoining:
            raise LockstepError(
                f"rejoining={list(rejoining)}: must be rejoin candidates {self.rejoin_candidates}"
            )
        index = self._current + 1
        self._rebased = set()
        self._rebase = Tick(
            index, index * self._period_ns, self.expected_counts(), rebase=tuple(rejoining)
        )
        return self._rebase

    def rebase_missing(self) -> list[str]:
        """Participants (live ones and rejoiners) that have not acked the rebase yet."""
        if self._rebase is None:
            return []
        want = [p for p in self._participants if p not in self._dropped]
        want += list(self._rebase.rebase or ())
        return [p for p in want if p not in self._rebased]

    def abandon_rebase(self, participant: str) -> None:
        """``participant`` did not ack the rebase in time: a rejoiner stays dropped (no longer
        a candidate), a live participant is dropped; the rebase finishes without it."""
        reb = self._rebase
        if reb is None:
            return
        if participant in (reb.rebase or ()):
            self._candidates = [c for c in self._candidates if c != participant]
            self._rebase = replace(reb, rebase=tuple(p for p in reb.rebase if p != participant))
        else:
            self.drop(participant)
        if not self.rebase_missing():
            self._finish_rebase()

    def _finish_rebase(self) -> None:
        assert self._rebase is not None
        for p in self._rebase.rebase or ():
            offset = self._offsets[p]
            for topic, n in self._counts[p].items():
                offset[topic] = offset.get(topic, 0) + n
            self._counts[p] = {}
            self._acked[p] = self._current
            self._dropped.pop(p, None)
            self._candidates = [c for c in self._candidates if c != p]
        self._rebase = None
        self._rebased = set()

    @property
    def current_index(self) -> int:
        """Index of the last tick sent (``READY_TICK`` before tick 0)."""
        return self._current

    @property
    def tick_period_ns(self) -> int:
        """Simulated time between ticks [ns]."""
        return self._period_ns

    def on_ack(
        self,
        participant: str,
        tick_index: int,
        counts: Mapping[str, int],
        stop: bool = False,
        same_tick: Iterable[str] | None = None,
        rebased: int | None = None,
        every: int | None = None,
    ) -> str | None:
        """Record an acknowledgement.

        Acks from unknown participants or for stale ticks are ignored (a participant repeats its
        ready ack until tick 0 arrives). An ack for a tick that was never sent is an error.

        :param participant: the sender's name.
        :param tick_index: the tick it finished (``READY_TICK`` for 'ready').
        :param counts: its cumulative published-message count per counted topic.
        :param stop: the participant asks to end the run after this tick (the next tick is then
            the final one, see :attr:`Tick.final`).
        :param same_tick: the participant's same-tick input topics (sent with its ready ack;
            :meth:`stalled_roots` uses them).
        :param rebased: the index of the rebase the participant applied (its rebase ack).
        :param every: the participant's step period in ticks (sent with its ready ack).
        :returns: ``"restarted"`` when a participant that had stepped acks 'ready' again (it
            is dropped now and becomes a rejoin candidate), ``"rejoin"`` when a dropped
            participant acks 'ready' (a rejoin candidate), else None.
        """
        if participant not in self._counts:
            return None
        if same_tick is not None:
            self._same_tick[participant] = frozenset(same_tick)
        if every is not None:
            if int(every) < 1:
                raise LockstepError(f"{participant}: every={every} must be >= 1")
            self._every[participant] = int(every)
        if rebased is not None:
            reb = self._rebase
            if reb is not None and rebased == reb.index:
                if participant not in self._dropped or participant in (reb.rebase or ()):
                    self._rebased.add(participant)
                    if not self.rebase_missing():
                        self._finish_rebase()
            return None
        if participant in self._dropped:
            if tick_index == READY_TICK and participant not in self._candidates:
                self._candidates.append(participant)
                return "rejoin"
            return None  # a dropped participant is ignored until it rejoins
        if tick_index == READY_TICK and self._acked[participant] >= 0:
            # it stepped before and is 'ready' again: a restarted process (counts from 0)
            self.drop(participant)
            self._candidates.append(participant)
            return "restarted"
        if tick_index > self._current:
            raise LockstepError(
                f"ack from {participant} for tick {tick_index} but only tick {self._current} "
                "was sent: is a second sim_clock running on this ROS_DOMAIN_ID?"
            )
        if tick_index < self._acked[participant]:
            return None
        previous = self._counts[participant]
        for topic, n in counts.items():
            if n < previous.get(topic, 0):
                raise LockstepError(
                    f"{participant} count for {topic} went down from {previous[topic]} to {n}"
                )
        self._counts[participant] = dict(counts)
        self._acked[participant] = tick_index
        if stop and tick_index >= 0 and self._stop_requested_at is None:
            self._stop_requested_at = tick_index
        return None

    def request_stop(self) -> None:
        """End the run after the current tick (the next tick is the final one)."""
        if self._stop_requested_at is None:
            self._stop_requested_at = max(self._current, READY_TICK + 1)

    @property
    def stop_requested_at(self) -> int | None:
        """The tick after which a participant asked to stop (None: nobody asked)."""
        return self._stop_requested_at

    @property
    def finished(self) -> bool:
        """True once the final tick was sent and every participant acknowledged it."""
        return self._final and self.ready_for_next()

    def step_periods(self) -> list[int]:
        """The participants' step periods in ticks (as their ready acks named them), sorted."""
        return sorted(set(self._every.values()))

    def due(self, participant: str) -> bool:
        """Whether ``participant`` steps (and acks) the current tick: every ``every``-th tick,
        the ready round and the final tick."""
        k = self._current
        return k < 0 or self._final or k % self._every[participant] == 0

    def missing(self) -> list[str]:
        """Participants that have not acknowledged the current tick yet (dropped ones aside;
        a participant with a step period waits for the ticks it steps at)."""
        return [
            p
            for p in self._participants
            if self._acked[p] < self._current and p not in self._dropped and self.due(p)
        ]

    def ready_for_next(self) -> bool:
        """True when every participant acknowledged the current tick (or is ready, before 0)
        and no rebase is in progress."""
        return self._rebase is None and not self.missing()

    def expected_counts(self) -> dict[str, int]:
        """Sum over participants (every life of each) and the coordinator of their cumulative
        counts per topic."""
        total: dict[str, int] = dict(self._own)
        for group in (self._offsets, self._counts):
            for per_topic in group.values():
                for topic, n in per_topic.items():
                    total[topic] = total.get(topic, 0) + n
        return total

    def next_tick(self) -> Tick:
        """Advance to the next tick. Call only when :meth:`ready_for_next` is true.

        :returns: the new tick with the counts through the previous one.
        :raises LockstepError: when some participant has not acknowledged.
        """
        missing = self.missing()
        if missing:
            raise LockstepError(f"tick {self._current} not acknowledged by {missing}")
        if self._rebase is not None:
            raise LockstepError(f"rebase not acknowledged by {self.rebase_missing()}")
        if self._final:
            raise LockstepError(f"tick {self._current} was the final tick of the run")
        self._current += 1
        self._final = (
            self._stop_requested_at is not None and self._current > self._stop_requested_at
        )
        return Tick(
            self._current, self._current * self._period_ns, self.expected_counts(), self._final
        )


class LockstepInbox:
    """A participant's buffer of counted (and external) input messages.

    :param counted_topics: the topics this participant subscribes to.
    """

    def __init__(self, counted_topics: Iterable[str] = ()) -> None:
        self._queues: dict[str, deque[Any]] = {}
        self._delivered: dict[str, int] = {}
        for topic in counted_topics:
            self.add_topic(topic)

    def add_topic(self, topic: str) -> None:
        """Start buffering ``topic`` (idempotent)."""
        self._queues.setdefault(topic, deque())
        self._delivered.setdefault(topic, 0)

    @property
    def topics(self) -> tuple[str, ...]:
        """Buffered topics, sorted (the delivery order across topics)."""
        return tuple(sorted(self._queues))

    def push(self, topic: str, message: Any) -> None:
        """Buffer a received message (in arrival order per topic)."""
        if topic not in self._queues:
            raise LockstepError(f"topic={topic!r} is not one of the inbox topics {self.topics}")
        self._queues[topic].append(message)

    def received(self, topic: str) -> int:
        """Messages received on ``topic`` so far (delivered + buffered)."""
        return self._delivered[topic] + len(self._queues[topic])

    def waiting_for(self, expected: Mapping[str, int]) -> dict[str, tuple[int, int]]:
        """Topics still short of their expected count: ``{topic: (received, expected)}``."""
        out = {}
        for topic in self._queues:
            want = expected.get(topic)
            if want is not None and self.received(topic) < want:
                out[topic] = (self.received(topic), want)
        return out

    def ready(self, expected: Mapping[str, int]) -> bool:
        """True when every counted topic has at least its expected cumulative count."""
        return not self.waiting_for(expected)

    def take(self, expected: Mapping[str, int]) -> list[tuple[str, Any]]:
        """Deliver the messages for a tick.

        Per topic, in sorted topic order: up to the expected cumulative count for a counted topic,
        everything buffered for a topic with no expected count (external publishers).

        :returns: ``[(topic, message), ...]``.
        :raises LockstepError: when called before :meth:`ready`.
        """
        short = self.waiting_for(expected)
        if short:
            raise LockstepError(f"inbox not ready: {short}")
        out: list[tuple[str, Any]] = []
        for topic in self.topics:
            queue = self._queues[topic]
            want = expected.get(topic)
            n = len(queue) if want is None else want - self._delivered[topic]
            for _ in range(max(0, n)):
                out.append((topic, queue.popleft()))
            self._delivered[topic] += max(0, n)
        return out

    def rebase(self, expected: Mapping[str, int], reset: bool = False) -> dict[str, int]:
        """Make what was received equal ``expected`` (a rebase at a tick boundary).

        ``reset`` (a rejoining participant): every buffered message of a counted topic is
        discarded (its transient-local history replay) and the counts start at ``expected``.
        Otherwise, per counted topic: messages beyond ``expected`` (published by a participant
        after its last acknowledgement, before it died) are dropped from the end of the
        buffer; a shortfall (messages that will never arrive) is skipped. Topics without an
        expected count (external) are left alone.

        :returns: ``{topic: adjustment}`` for the topics that changed (+ skipped, - dropped).
        """
        changes: dict[str, int] = {}
        for topic, queue in self._queues.items():
            want = expected.get(topic)
            if want is None:
                continue
            if reset:
                if queue or self._delivered[topic] != want:
                    changes[topic] = want - self.received(topic)
                queue.clear()
                self._delivered[topic] = want
                continue
            diff = want - self.received(topic)
            if diff == 0:
                continue
            changes[topic] = diff
            while diff < 0 and queue:
                queue.pop()
                diff += 1
            self._delivered[topic] += diff
        return changes


class PublishCounter:
    """Cumulative published-message counts per topic, for a participant's acknowledgement."""

    def __init__(self) -> None:
        self._counts: dict[str, int] = {}

    def add(self, topic: str, n: int = 1) -> None:
        """Count ``n`` messages published on ``topic``."""
        self._counts[topic] = self._counts.get(topic, 0) + n

    def declare(self, topic: str) -> None:
        """Make ``topic`` appear in the counts (with 0) before anything was published on it."""
        self._counts.setdefault(topic, 0)

    def snapshot(self) -> dict[str, int]:
        """A copy of the counts."""
        return dict(self._counts)

    def reset(self) -> None:
        """Every count back to 0 (the topics stay declared)."""
        self._counts = dict.fromkeys(self._counts, 0)
