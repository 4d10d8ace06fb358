"""``recorder``: records topics to a rosbag2 MCAP bag (metadata.yaml + .mcap).

Serialized (``raw=True``) subscriptions write the CDR bytes straight into MCAP. As a lockstep
participant (default) the recorder acknowledges a tick only after it holds every message the
bench published before it, so nothing is lost and every message's log time is the simulated
time of the tick it was published in (the run's bag is the same, message for message, every
time). Topics that appear after tick 0 are recorded as they arrive, stamped with the current tick.
SIGINT/SIGTERM finish the bag (metadata.yaml written, exit code 0); messages still buffered are
written first. SIGKILL loses at most the open MCAP chunk (``chunk_interval_s`` of simulated
time, ``chunk_max_age_s`` of wall time; see :func:`soft_gripper_ros.bag.writer.loss_bound`):
``metadata.yaml`` exists from the start and ``soft-gripper bag repair DIR`` restores the index.

Parameters: ``output`` (bag directory), ``topics`` (empty = every topic discovered, minus
``exclude`` and the hidden ones), ``exclude``, ``include_hidden_topics``, ``compression`` (none|zstd|lz4), ``overwrite``, ``lockstep``,
``participant_name``, ``discovery_period_s``, ``chunk_interval_s``, ``chunk_max_age_s``,
``fsync``.
"""

from __future__ import annotations

import importlib
import signal
import sys
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from soft_gripper_ros.bag.qos import make_qos_profile
from soft_gripper_ros.bag.recorder import RecorderCore
from soft_gripper_ros.nodes.lockstep_ros import (
    EXTERNAL_SUFFIX,
    LOCKSTEP_QOS,
    TICK_TOPIC,
    LockstepParticipant,
)
from soft_gripper_ros.nodes.params import ParamSpec, declare_and_read, participant_param
from soft_gripper_ros.nodes.runner import run_node

DEFAULT_EXCLUDE = ["/sim/tick", "/sim/ack", "/rosout", "/parameter_events", "/clock"]

PARAMS = [
    participant_param("recorder"),
    ParamSpec("output", "bag", "Bag directory to create."),
    ParamSpec(
        "topics", [], "Topics to record; empty = every topic discovered.", kind="string_array"
    ),
    ParamSpec("exclude", DEFAULT_EXCLUDE, "Topics never recorded."),
    ParamSpec(
        "include_hidden_topics",
        False,
        "With topics empty, record hidden topics too (a name token starting with '_', e.g. the "
        "bench's internal /_bench/... couplings), as ros2 bag record --include-hidden-topics.",
    ),
    ParamSpec("compression", "zstd", "MCAP chunk compression.", choices=("none", "zstd", "lz4")),
    ParamSpec("overwrite", False, "Replace an existing bag directory."),
    ParamSpec("lockstep", True, "Take part in the lockstep barrier (lossless, deterministic)."),
    ParamSpec("discovery_period_s", 0.2, "Topic discovery period (wall) [s].", low=0.01, high=60.0),
    ParamSpec(
        "chunk_interval_s",
        1.0,
        "Close an MCAP chunk after this much recorded (sim) time [s]: a SIGKILL loses less.",
        low=0.001,
        high=3600.0,
    ),
    ParamSpec(
        "chunk_max_age_s",
        1.0,
        "Close an MCAP chunk this long (wall time) after its first message [s].",
        low=0.01,
        high=3600.0,
    ),
    ParamSpec("fsync", False, "fsync the bag after every chunk (survives an OS crash)."),
]
FLUSH_PERIOD_S = 0.25
"""Wall period [s] of the timer that closes chunks older than ``chunk_max_age_s``."""


def message_class(type_name: str) -> Any:
    """The Python class of ``pkg/msg/Type``."""
    pkg, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def _policy_name(value: Any) -> str:
    return str(getattr(value, "name", value)).lower()


def offered_profiles(infos: list[Any]) -> list[dict]:
    """rosbag2-style offered QoS profiles of the publishers of a topic."""
    out = []
    for info in infos:
        q = info.qos_profile
        out.append(
            make_qos_profile(
                history=_policy_name(q.history),
                depth=int(q.depth),
                reliability=_policy_name(q.reliability),
                durability=_policy_name(q.durability),
                deadline_ns=int(q.deadline.nanoseconds) or 2**63 - 1,
                lifespan_ns=int(q.lifespan.nanoseconds) or 2**63 - 1,
                liveliness=_policy_name(q.liveliness),
                liveliness_lease_duration_ns=int(q.liveliness_lease_duration.nanoseconds)
                or 2**63 - 1,
            )
        )
    return out


def subscription_qos(infos: list[Any]) -> QoSProfile:
    """The strongest QoS every publisher of a topic is compatible with (like rosbag2)."""
    reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    latched = bool(infos) and all(
        i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos
    )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class RecorderNode(Node):
    """Thin adapter around :class:`RecorderCore`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("recorder", **kwargs)
        p = declare_and_read(self, PARAMS)
        self._explicit = list(p["topics"])
        self.core = RecorderCore.create(
            p["output"],
            include_topics=self._explicit or None,
            exclude_topics=p["exclude"],
            include_hidden_topics=p["include_hidden_topics"],
            compression=None if p["compression"] == "none" else p["compression"],
            overwrite=p["overwrite"],
            chunk_interval_ns=round(p["chunk_interval_s"] * 1e9),
            chunk_max_age_s=p["chunk_max_age_s"],
            fsync=p["fsync"],
        )
        self._subs: dict[str, Any] = {}
        self._in_write = False
        self._stop_requested = False
        self._classes: dict[str, Any] = {}
        self._last_stamp_ns = 0
        self._prev_stamp_ns = 0
        self.lock: LockstepParticipant | None = None
        if p["lockstep"]:
            self.lock = LockstepParticipant(
                self,
                p["participant_name"],
                self._on_tick,
                required_inputs=self._explicit,
                ready_check=lambda: all(t in self._subs for t in self._explicit),
            )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discover()
        self.create_timer(p["discovery_period_s"], self._discover, clock=steady)
        self.create_timer(FLUSH_PERIOD_S, self._flush_due, clock=steady)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)
        bound = self.core.loss_bound()
        self.get_logger().info(
            f"recording to {p['output']} (a SIGKILL loses at most the open chunk: < "
            f"{p['chunk_interval_s']:g} s sim, < {bound.chunk_max_age_s:g} s + "
            f"{FLUSH_PERIOD_S:g} s wall)"
        )

    def _started(self) -> bool:
        return self.lock is not None and self.lock.last_tick_index >= 0

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or not self.core.wants(name) or not types:
                continue
            if (
                name.startswith(TICK_TOPIC + "/")
                and name not in self._explicit
                and not self.core.wants(TICK_TOPIC)
            ):
                continue  # /sim/tick/every_<n> (the clock's per-period ticks) as /sim/tick
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue
            type_name = types[0]
            try:
                cls = message_class(type_name)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warn(f"cannot record {name}: type {type_name} not installed")
                self._subs[name] = None
                continue
            self.core.add_topic(name, type_name, offered_profiles(infos))
            self._classes[name] = cls
            qos = subscription_qos(infos)
            if self.lock is not None and not self._started():
                # lockstep: LOCKSTEP_QOS (manual-by-topic liveliness) matches only the
                # participants' writers: a user's command publisher does not reach it; the
                # command reaches the bag as the applying participant republishes it (stamped
                # with the tick it takes effect from), once. So a topic that only others write
                # (a user's /tf_static, the 3-D view's /tf) is not in a lockstep bag: record it
                # with a second recorder, lockstep:=false (README, node parameters)
                self.lock.subscribe(cls, name, LOCKSTEP_QOS, raw=True)
                self._subs[name] = True
            else:
                self._subs[name] = self.create_subscription(
                    cls,
                    name,
                    lambda data, n=name: self._write(n, data, self._last_stamp_ns),
                    qos,
                    raw=True,
                )

    def _write(self, topic: str, data: bytes, stamp_ns: int) -> None:
        self._in_write = True
        try:
            self.core.record(topic, bytes(data), stamp_ns)
        finally:
            self._in_write = False
        if self._stop_requested:
            raise KeyboardInterrupt

    def _write_many(self, delivered: list, stamp_ns: int) -> None:
        """The messages of one tick, in one RecorderCore call (one lock for the batch)."""
        self._in_write = True
        try:
            self.core.record_many(((t, bytes(d)) for t, d in delivered), stamp_ns)
        finally:
            self._in_write = False
        if self._stop_requested:
            raise KeyboardInterrupt

    def _flush_due(self) -> None:
        self._in_write = True
        try:
            self.core.flush_if_due()
        finally:
            self._in_write = False
        if self._stop_requested:
            raise KeyboardInterrupt

    def _on_tick(self, tick, delivered) -> None:
        # messages delivered at tick k were published at tick k-1. One writer's messages arrive
        # in order; several writers on one topic (/diagnostics) interleave in any order within
        # the tick, so those are put in a canonical order (by their decoded content).
        per_topic: dict[str, int] = {}
        for t, _ in delivered:
            per_topic[t] = per_topic.get(t, 0) + 1
        multi = {t for t, n in per_topic.items() if n > 1 and self.count_publishers(t) > 1}
        if multi:
            delivered = self._canonical_order(delivered, multi)
        self._write_many(delivered, self._prev_stamp_ns)
        self._prev_stamp_ns = tick.stamp_ns
        self._last_stamp_ns = tick.stamp_ns

    def _canonical_order(self, delivered, multi: set[str]):
        from rclpy.serialization import deserialize_message

        out, groups = [], {}
        for topic, data in delivered:
            if topic in multi:
                groups.setdefault(topic, []).append(data)
            else:
                out.append((topic, data))
        for topic, items in groups.items():
            cls = self._classes[topic]
            items.sort(key=lambda d, c=cls: repr(deserialize_message(bytes(d), c)))
            out.extend((topic, d) for d in items)
        return out

    def _on_signal(self, signum: int, frame: Any) -> None:
        # never interrupt an MCAP write half-way: stop right after it instead
        self._stop_requested = True
        if not self._in_write:
            raise KeyboardInterrupt

    def destroy_node(self) -> None:
        if self.lock is not None:
            self.lock.destroy()
        super().destroy_node()

    def close(self) -> None:
        """Write what is buffered (published in the last tick) and finish the bag.

        The bag is finished even if writing the buffered messages fails (logged), so SIGINT /
        SIGTERM always leave a complete bag.
        """
        if self.core.finished:
            return
        try:
            if self.lock is not None:
                self.lock.drain_inputs()
                inbox = self.lock._inbox  # noqa: SLF001 - flush of the last tick at shutdown
                self._stop_requested = False
                known = self.core.topics
                pending = [
                    (t[: -len(EXTERNAL_SUFFIX)] if t.endswith(EXTERNAL_SUFFIX) else t, bytes(d))
                    for t, d in inbox.take({})
                ]
                self.core.record_many([m for m in pending if m[0] in known], self._prev_stamp_ns)
        except Exception as exc:  # noqa: BLE001 - never leave the bag unfinished
            self.get_logger().error(f"could not write the last tick's messages: {exc!r}")
        finally:
            self.core.finish()
        st = self.core.stats()
        self.get_logger().info(
            f"bag finished: {st.message_count} messages, {len(st.topics)} topics"
        )


def main(args: list[str] | None = None) -> int:
    """Console script ``recorder``."""
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    sys.exit(main())
