"""Playback core: which recorded messages are due at a given playback time.

Two time lines, both integer nanoseconds:

- *bag time* ``b``: the recorded ``log_time_ns`` of the messages;
- *playback time* ``e``: time elapsed since playback started, on whatever clock the node paces
  with (wall clock, or simulated time when the node is itself driven by a lockstep clock).

They are tied by the rate factor ``r`` through an anchor ``(e0, b0)``::

    b(e) = b0 + floor((e - e0) * r)          # start: e0 = 0, b0 = bag start + start_offset_ns
    e(b) = e0 + ceil((b - b0) / r)           # first playback time at which bag time b is due

with ``r`` held as an exact fraction, so ``due_at(e(b))`` always includes the message at ``b``
and ``due_at(e(b) - 1)`` never does. :meth:`PlayerCore.set_rate` re-anchors at the current
playback time, so a rate change never jumps bag time.

Driving modes:

- simulated time: every tick the node calls :meth:`PlayerCore.due` with the bag time it has
  reached (or :meth:`PlayerCore.due_at` with the elapsed sim time) and publishes the result;
- wall clock: the node sleeps until :meth:`PlayerCore.next_due_elapsed_ns`, then calls
  :meth:`PlayerCore.due_at` with the measured elapsed time (late wake-ups publish a batch).

``/clock``: with ``publish_clock`` the node publishes :meth:`PlayerCore.clock_time_ns` (the bag
time reached) as ``rosgraph_msgs/Clock``, like ``ros2 bag play --clock``; a recorded ``/clock``
topic is then excluded from replay so two clocks never race (:data:`CLOCK_TOPIC`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from fractions import Fraction

from . import BagError
from .reader import BagReader, RawMessage

CLOCK_TOPIC = "/clock"
MAX_RATE = 1000.0
"""Largest accepted rate factor (replay 1000x faster than recorded)."""


def _check_rate(rate: float) -> Fraction:
    """Validate a rate factor in (0, MAX_RATE] and return it as an exact fraction."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not math.isfinite(rate):
        raise BagError(f"rate={rate!r} must be a finite number in (0, {MAX_RATE}]")
    if not 0 < rate <= MAX_RATE:
        raise BagError(f"rate={rate!r} must be in (0, {MAX_RATE}]")
    return Fraction(rate)


class PlayerCore:
    """Yield the recorded messages due up to a playback time.

    :param reader: an open :class:`BagReader` (not closed by the player).
    :param topics: topics to replay (``None`` = all). Unknown names raise.
    :param rate: rate factor, bag seconds per playback second, in (0, 1000].
    :param start_offset_ns: skip this much bag time after the bag start [ns], >= 0.
    :param publish_clock: the node publishes ``/clock`` from :meth:`clock_time_ns`; a recorded
        ``/clock`` topic is then not replayed.
    :raises BagError: bad rate, offset or topic selection.
    """

    def __init__(
        self,
        reader: BagReader,
        topics: Iterable[str] | None = None,
        rate: float = 1.0,
        start_offset_ns: int = 0,
        *,
        publish_clock: bool = False,
    ) -> None:
        self._reader = reader
        self._rate = _check_rate(rate)
        if (
            isinstance(start_offset_ns, bool)
            or not isinstance(start_offset_ns, int)
            or start_offset_ns < 0
        ):
            raise BagError(f"start_offset_ns={start_offset_ns!r} must be an integer >= 0 [ns]")
        available = reader.topics
        if topics is None:
            selected = set(available)
        else:
            selected = set([topics] if isinstance(topics, str) else topics)
            unknown = sorted(selected - set(available))
            if unknown:
                raise BagError(
                    f"topics {unknown} are not in the bag; available: {sorted(available)}"
                )
        if publish_clock:
            selected.discard(CLOCK_TOPIC)
        self._topics = frozenset(selected)
        self._publish_clock = publish_clock
        self._bag_start_ns = reader.start_time_ns
        self._bag_end_ns = reader.end_time_ns
        self._start_ns = self._bag_start_ns + start_offset_ns
        self._start_offset_ns = start_offset_ns
        self.reset()

    # -- state -------------------------------------------------------------------------------
    def reset(self) -> None:
        """Restart playback from the start offset (playback time 0)."""
        self._anchor_elapsed_ns = 0
        self._anchor_bag_ns = self._start_ns
        self._reached_bag_ns = self._start_ns - 1
        self._iterator: Iterator[RawMessage] = self._reader.messages(
            sorted(self._topics), start_ns=self._start_ns
        )
        self._next: RawMessage | None = next(self._iterator, None)
        self._published = 0

    @property
    def topics(self) -> frozenset[str]:
        """Topics being replayed."""
        return self._topics

    @property
    def rate(self) -> float:
        """Current rate factor."""
        return float(self._rate)

    @property
    def publish_clock(self) -> bool:
        """Whether the node should publish ``/clock``."""
        return self._publish_clock

    @property
    def start_bag_time_ns(self) -> int:
        """Bag time at playback time 0 [ns] (bag start + start offset)."""
        return self._start_ns

    @property
    def end_bag_time_ns(self) -> int:
        """Log time of the bag's last message [ns]."""
        return self._bag_end_ns

    @property
    def finished(self) -> bool:
        """True when every selected message has been returned."""
        return self._next is None

    @property
    def published_count(self) -> int:
        """Messages returned so far by :meth:`due` / :meth:`due_at`."""
        return self._published

    def peek_next(self) -> RawMessage | None:
        """The next message to be due, without consuming it."""
        return self._next

    # -- time mapping ------------------------------------------------------------------------
    def bag_time_at(self, elapsed_ns: int) -> int:
        """Bag time [ns] reached at playback time ``elapsed_ns`` [ns]."""
        delta = elapsed_ns - self._anchor_elapsed_ns
        rate = self._rate
        return self._anchor_bag_ns + (delta * rate.numerator) // rate.denominator

    def elapsed_for(self, bag_time_ns: int) -> int:
        """First playback time [ns] at which bag time ``bag_time_ns`` [ns] is reached."""
        delta = bag_time_ns - self._anchor_bag_ns
        rate = self._rate
        return self._anchor_elapsed_ns - ((-delta * rate.denominator) // rate.numerator)

    def next_due_elapsed_ns(self) -> int | None:
        """Playback time [ns] at which the next message becomes due (``None`` when finished)."""
        if self._next is None:
            return None
        return self.elapsed_for(self._next.log_time_ns)

    def set_rate(self, rate: float, elapsed_ns: int) -> None:
        """Change the rate factor at playback time ``elapsed_ns`` [ns] without a bag-time jump.

        :raises BagError: rate outside (0, 1000].
        """
        new_rate = _check_rate(rate)
        self._anchor_bag_ns = self.bag_time_at(elapsed_ns)
        self._anchor_elapsed_ns = elapsed_ns
        self._rate = new_rate

    def clock_time_ns(self, elapsed_ns: int | None = None) -> int:
        """Bag time [ns] for a ``/clock`` message.

        :param elapsed_ns: playback time [ns]; ``None`` = the bag time last passed to
            :meth:`due` (or the start bag time before the first call).
        :returns: bag time, clamped to [start bag time, bag end].
        """
        if elapsed_ns is None:
            value = max(self._reached_bag_ns, self._start_ns)
        else:
            value = self.bag_time_at(elapsed_ns)
        return min(max(value, self._start_ns), max(self._bag_end_ns, self._start_ns))

    # -- messages ----------------------------------------------------------------------------
    def due(self, until_bag_time_ns: int) -> list[RawMessage]:
        """Messages with ``log_time_ns <= until_bag_time_ns`` not yet returned, in order.

        A bag time lower than a previous call's returns nothing (time never runs back).

        :param until_bag_time_ns: bag time reached [ns].
        :returns: the due messages (possibly empty).
        """
        if isinstance(until_bag_time_ns, bool) or not isinstance(until_bag_time_ns, int):
            raise BagError(f"until_bag_time_ns={until_bag_time_ns!r} must be integer nanoseconds")
        if until_bag_time_ns > self._reached_bag_ns:
            self._reached_bag_ns = until_bag_time_ns
        out: list[RawMessage] = []
        nxt = self._next
        while nxt is not None and nxt.log_time_ns <= until_bag_time_ns:
            out.append(nxt)
            nxt = next(self._iterator, None)
        self._next = nxt
        self._published += len(out)
        return out

    def due_at(self, elapsed_ns: int) -> list[RawMessage]:
        """Messages due at playback time ``elapsed_ns`` [ns] (see :meth:`due`)."""
        return self.due(self.bag_time_at(elapsed_ns))

    def __iter__(self) -> Iterator[RawMessage]:
        """Remaining messages in order, ignoring timing (for offline processing)."""
        while self._next is not None:
            yield from self.due(self._next.log_time_ns)
