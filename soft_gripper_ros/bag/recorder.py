"""Recording core: topic registry, per-topic statistics and a signal-safe finish.

The rclpy recorder node subscribes with serialized (``raw=True``) subscriptions and forwards each
message to :meth:`RecorderCore.record`; its SIGINT/SIGTERM handler calls
:meth:`RecorderCore.finish`. All stamps are integer nanoseconds chosen by the node (sim time
from ``/clock`` on the bench).

Signal safety. Python runs a signal handler in the main thread between two bytecodes, so the
handler can interrupt :meth:`RecorderCore.record` (or ``add_topic``) half-way through an MCAP write. Closing the file
then would corrupt it. Every write and the finish therefore take one re-entrant lock, and a
``finish()`` that finds a write in progress *in its own thread* (the handler interrupted it)
only sets a flag; the interrupted write completes and then finishes the bag before returning.
A ``finish()`` from another thread simply waits for the lock. Messages that arrive after the
finish are dropped and counted, never raised (subscription callbacks may still fire while the
node shuts down).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from . import BagError
from .writer import BagWriter, LossBound, TopicStats

__all__ = ["RecorderCore", "RecorderStats", "TopicStats"]


@dataclass(frozen=True)
class RecorderStats:
    """Snapshot of a recording.

    :param message_count: messages written.
    :param byte_count: serialized payload bytes written.
    :param dropped_count: messages offered after :meth:`RecorderCore.finish` (not written).
    :param skipped_count: messages on topics the include/exclude filter rejects.
    :param out_of_order_count: messages whose log time went backwards (written).
    :param start_time_ns: first log time [ns] or ``None``.
    :param end_time_ns: last log time [ns] or ``None``.
    :param topics: per-topic statistics.
    :param finished: whether the bag is closed.
    """

    message_count: int
    byte_count: int
    dropped_count: int
    skipped_count: int
    out_of_order_count: int
    start_time_ns: int | None
    end_time_ns: int | None
    topics: Mapping[str, TopicStats]
    finished: bool

    @property
    def duration_ns(self) -> int:
        """Span of the log times written [ns] (0 with fewer than two messages)."""
        if self.start_time_ns is None or self.end_time_ns is None:
            return 0
        return self.end_time_ns - self.start_time_ns


class RecorderCore:
    """Topic registry + writer front end used by the recorder node.

    :param writer: an open :class:`BagWriter` (the core finishes it).
    :param include_topics: record only these topics (``None`` = every topic offered).
    :param exclude_topics: never record these topics (wins over ``include_topics``).
    :param include_hidden_topics: with ``include_topics`` None, record hidden topics too (a
        name token starting with ``_``, e.g. the bench's internal ``/_bench/...`` couplings);
        by default they are left out, as ``ros2 bag record -a`` leaves them out without
        ``--include-hidden-topics``. A hidden topic named in ``include_topics`` is recorded.
    """

    def __init__(
        self,
        writer: BagWriter,
        *,
        include_topics: Collection[str] | None = None,
        exclude_topics: Collection[str] = (),
        include_hidden_topics: bool = False,
    ) -> None:
        if writer.finished:
            raise BagError(f"writer for {str(writer.path)!r} is already finished")
        self._writer = writer
        self._include = None if include_topics is None else frozenset(include_topics)
        self._exclude = frozenset(exclude_topics)
        self._include_hidden = bool(include_hidden_topics)
        self._lock = threading.RLock()
        self._writing = False
        self._finish_requested = False
        self._closing = False  # finished or finish requested: drop further messages
        self._finished = False
        self._types: dict[str, str] = {}
        self._dropped = 0
        self._skipped = 0
        self._metadata: dict[str, Any] | None = None

    @classmethod
    def create(
        cls,
        dir_path: str | os.PathLike[str],
        *,
        include_topics: Collection[str] | None = None,
        exclude_topics: Collection[str] = (),
        include_hidden_topics: bool = False,
        **writer_options: Any,
    ) -> RecorderCore:
        """Open a :class:`BagWriter` on ``dir_path`` and wrap it.

        :param dir_path: bag directory to create.
        :param include_topics: see the class.
        :param exclude_topics: see the class.
        :param include_hidden_topics: see the class.
        :param writer_options: keyword arguments of :class:`BagWriter`.
        :returns: the recorder.
        """
        return cls(
            BagWriter(dir_path, **writer_options),
            include_topics=include_topics,
            exclude_topics=exclude_topics,
            include_hidden_topics=include_hidden_topics,
        )

    @property
    def writer(self) -> BagWriter:
        """The underlying writer."""
        return self._writer

    @property
    def finished(self) -> bool:
        """True once the bag is closed."""
        return self._finished

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics and their types."""
        return dict(self._types)

    def loss_bound(self) -> LossBound:
        """What a SIGKILL of the recording process would lose (:meth:`BagWriter.loss_bound`)."""
        return self._writer.loss_bound()

    def flush_if_due(self) -> bool:
        """Close the open chunk if it is older than the writer's ``chunk_max_age_s`` (wall).

        Call from a periodic timer so a bench that stops publishing cannot keep a chunk open;
        a no-op while a write is in progress in this thread and after finish.

        :returns: True if a chunk was written.
        """
        with self._lock:
            if self._closing or self._writing:
                return False
            self._writing = True
            try:
                return self._writer.flush_if_due()
            finally:
                self._end_critical()

    def wants(self, topic: str) -> bool:
        """Whether the include/exclude filter accepts ``topic`` (the node subscribes only then)."""
        if topic in self._exclude:
            return False
        if self._include is None:
            if self._include_hidden:
                return True
            # rclpy's rule: a name token starting with '_' (imported here: the core is pure)
            from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden

            return not topic_or_service_is_hidden(topic)
        return topic in self._include

    def add_topic(
        self,
        name: str,
        type_name: str,
        offered_qos_profiles: Iterable[Mapping[str, Any]] | str | None = None,
    ) -> bool:
        """Register a discovered topic (idempotent; filtered topics are ignored).

        :param name: topic name.
        :param type_name: ``pkg/msg/Type``.
        :param offered_qos_profiles: publishers' offered QoS (see :mod:`.qos`).
        :returns: True if the topic is newly recorded; False if known, filtered or finished.
        :raises BagError: bad name/type, or the topic is known with another type.
        """
        if not self.wants(name):
            return False
        with self._lock:
            if self._closing:
                return False
            self._writing = True
            try:
                added = self._writer.add_topic(name, type_name, offered_qos_profiles)
                if added:
                    self._types[name] = self._writer.topic_type(name)
            finally:
                self._end_critical()
            return added

    def record(
        self,
        topic: str,
        serialized: bytes,
        log_time_ns: int,
        publish_time_ns: int | None = None,
    ) -> bool:
        """Write one serialized message.

        :param topic: a topic registered with :meth:`add_topic`.
        :param serialized: CDR bytes.
        :param log_time_ns: receive time [ns].
        :param publish_time_ns: send time [ns] (default: ``log_time_ns``).
        :returns: True if written; False if dropped (finished) or skipped (filtered topic).
        :raises BagError: unknown (unfiltered) topic or bad payload/stamp.
        """
        # The hot path: one lock (acquire/release: half the cost of ``with`` here), two flag
        # checks and the writer call, which validates and keeps the per-topic statistics.
        lock = self._lock
        lock.acquire()
        try:
            self._writing = True
            if self._closing:
                self._dropped += 1
                return False
            if topic not in self._types:
                if not self.wants(topic):
                    self._skipped += 1
                    return False
                raise BagError(f"record: topic={topic!r} was not registered with add_topic")
            self._writer.write(topic, serialized, log_time_ns, publish_time_ns)
            return True
        finally:
            self._writing = False
            if self._finish_requested:  # a signal handler asked for the finish meanwhile
                self._do_finish()
            lock.release()

    def record_many(self, messages: Iterable[tuple[str, bytes]], log_time_ns: int) -> int:
        """Write several serialized messages with one log time (one lock for the batch).

        What the lockstep recorder does with the messages of one tick. Same checks and
        semantics as :meth:`record` per message; a finish requested by a signal handler
        meanwhile takes effect after the message being written (the rest are dropped).

        :param messages: ``(topic, CDR bytes)`` pairs, in the order to write them.
        :param log_time_ns: receive time of all of them [ns].
        :returns: how many were written.
        :raises BagError: unknown (unfiltered) topic or bad payload/stamp.
        """
        written = 0
        lock = self._lock
        lock.acquire()
        try:
            self._writing = True
            write = self._writer.write
            types = self._types
            for topic, serialized in messages:
                if self._closing:
                    self._dropped += 1
                    continue
                if topic not in types:
                    if not self.wants(topic):
                        self._skipped += 1
                        continue
                    raise BagError(f"record: topic={topic!r} was not registered with add_topic")
                write(topic, serialized, log_time_ns)
                written += 1
                if self._finish_requested:
                    self._closing = True
            return written
        finally:
            self._writing = False
            if self._finish_requested:
                self._do_finish()
            lock.release()

    def finish(self) -> bool:
        """Close the bag; safe from a signal handler and from any thread; idempotent.

        :returns: True if the bag is closed on return; False if the call interrupted a write in
            the same thread, in which case that write closes the bag as soon as it completes.
        """
        with self._lock:
            if self._finished:
                return True
            if self._writing:  # we interrupted add_topic/record in this very thread
                self._finish_requested = True
                self._closing = True
                return False
            self._do_finish()
            return True

    def _end_critical(self) -> None:
        """Leave a write section; run a finish that a signal handler deferred meanwhile."""
        self._writing = False
        if self._finish_requested:
            self._do_finish()

    def _do_finish(self) -> None:
        """Finish the writer once (caller holds the lock)."""
        if self._finished:
            return
        self._finished = True
        self._closing = True
        self._finish_requested = False
        self._metadata = self._writer.finish()

    def stats(self) -> RecorderStats:
        """A consistent snapshot of the counters."""
        with self._lock:
            writer = self._writer
            return RecorderStats(
                message_count=writer.message_count,
                byte_count=writer.byte_count,
                dropped_count=self._dropped,
                skipped_count=self._skipped,
                out_of_order_count=writer.out_of_order_count,
                start_time_ns=writer.start_time_ns,
                end_time_ns=writer.end_time_ns,
                topics=self._writer.topic_stats(),
                finished=self._finished,
            )
