"""The floor rclpy + Fast DDS put under the bench's per-tick message traffic (prints figures).

    .venv/bin/python bench/bench_ros_floor.py [--ticks 2000] [--warmup 100] [--paced-s 20]
        [--modes one,multi,paced] [--bag bags/sphere_grasp_load_test] [--json FILE] [--tiny]
        [--py-spy ROLE --py-spy-out FILE.txt --py-spy-s 5]

No physics and no participant logic: only the messages the E-Gripper bench publishes, takes
and records per 10 ms tick, and the lockstep that orders them (docs/ARCHITECTURE.md, "Lockstep
by message counts"). What is measured is therefore a lower bound of what the bench itself can
reach with rclpy on this machine.

1. **The message set** comes from a reference bag (rosbag2 MCAP, read with
   :class:`soft_gripper_ros.bag.reader.BagReader`): per recorded topic its messages per
   simulated second (the bench ticks at 10 ms) and one representative CDR payload, taken at the
   middle of the fingers' contact (``/egripper/contact``). Who publishes and who takes each topic
   comes from the participants' own port declarations (``sim/participants/grippers.py``,
   ``outputs()``/``inputs()``), not from a hand-written table. Added to it: the same-tick
   couplings that are not in the bag (``/_bench/faults``, ``/_bench/valve_drive``,
   ``/_bench/plant_truth``), encoded by the project's own encoders (``nodes/codecs.py``), and
   the lockstep: ``/clock`` and ``/sim/tick`` per tick, one ``/sim/ack`` per participant and tick
   (the wire format of ``nodes/lockstep_ros.py``: cumulative counts as key-values).
   Sparse topics are spread over the ticks at their bag rate (message i of a topic with c
   messages in T ticks is published at tick floor(i T / c)), repeating the bag's span.
2. **One process** (what ``bench_all`` graph mode could at best reach): one node per participant
   on one ``EventsExecutor``, a recorder node with ``raw=True`` subscriptions on every recorded
   topic writing with :class:`~soft_gripper_ros.bag.recorder.RecorderCore` (MCAP). Per tick every
   node sets the stamp of its messages (deserialized once at start) and publishes them, the clock
   publishes ``/clock``, and the tick ends when the recorder has taken them all. Variants:
   ``objects`` (Python messages), ``bytes`` (the pre-serialized CDR: ``Publisher.publish``
   accepts bytes, so the difference is Python message conversion) and ``graph`` (what the graph
   host does with the recorded topics when nobody else subscribes: ``serialize_message`` and
   ``RecorderCore.record_many`` in process, no DDS but ``/clock``).
3. **Multi-process**: every participant its own process (this script with ``--role``),
   lockstep over DDS as the bench does it: the clock sends ``/clock`` + ``/sim/tick`` (the
   expected cumulative counts, the sum of the acks; a participant with a step period n takes
   ``/sim/tick/every_<n>``, which carries only its ticks); each participant waits for its
   next-tick inputs of the previous tick (subscribed on a side node no executor spins and taken
   when the tick comes, as the bench's ``poll_inputs``) and its same-tick inputs of this one
   (valve bank -> plant -> sensors), publishes, acknowledges; the recorder acknowledges once it
   holds every message through the previous tick; the clock issues the next tick when every
   ack is in. QoS as the bench: ``LOCKSTEP_QOS`` for data, ``SYNC_QOS`` for tick/ack,
   ``CLOCK_QOS`` for ``/clock`` (no subscriber, as in the bench: every node takes its time from
   the tick; ``--clock-subscribers``: every node takes it too). Run as
   fast as possible and paced at real time (``--paced-s``): CPU of every process over the
   measured ticks (``time.process_time`` in each child: every thread, Fast DDS' included).

Everything runs with localhost-only discovery on a private ``ROS_DOMAIN_ID``
(:func:`soft_gripper_ros.sim.domain.ros_env`). The machine is shared and noisy: the load
average is printed beside every figure. Figures, not assertions.
"""

from __future__ import annotations

import argparse
import base64
import importlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _tick_ns() -> int:
    from soft_gripper_ros.sim.config import load_bench_config

    return round(float(load_bench_config()["tick_period_s"]) * 1e9)


TICK_NS = _tick_ns()
"""The bench's control period [ns] (``config/bench.yaml`` ``tick_period_s``)."""
DEFAULT_BAG = ROOT / "bags" / "sphere_grasp_load_test"
CLOCK_NODE = "sim_clock"
RECORDER_NODE = "recorder"
CLOCK_TOPIC = "/clock"
FINAL_KIND = "final"
MODES = (
    "one",
    "multi",
    "paced",
    "lean",
    "lean_paced",
    "barrier",
    "barrier_paced",
    "minimal",
    "minimal_paced",
)
MINIMAL_PREFIXES = (
    "/sensors/",
    "/egripper/joint_states",
    "/valves/",
    "/grasp/",
    "/_bench/valve_drive",
    "/_bench/plant_truth",
)
"""The ``minimal`` mode's topics: what any bench with a 100 Hz controller on the README's
instruments must carry (every instrument sample, the joint states the controller reads, its
commands and outcome, the valve -> plant -> instrument couplings); the participants are the
ones that publish or take them (no fault injector, no 3-D view)."""


def minimal_set(
    topics: list[TopicTraffic], participants: list[str]
) -> tuple[list[TopicTraffic], list[str]]:
    """The ``minimal`` mode's message set and participants (:data:`MINIMAL_PREFIXES`)."""
    kept = [t for t in topics if t.topic.startswith(MINIMAL_PREFIXES)]
    users = {n for t in kept for n in (*t.publishers, *t.subscribers)}
    return kept, [p for p in participants if p in users]


STALL_S = 20.0
"""Wall seconds without an acknowledgement before a multi-process run gives up."""


# --------------------------------------------------------------------------- the message set


@dataclass
class TopicTraffic:
    """One topic of the per-tick message set.

    :param topic: topic name.
    :param type_name: ``pkg/msg/Type``.
    :param payload_b64: the representative CDR payload (base64).
    :param count: messages in ``span_ticks`` ticks.
    :param span_ticks: the span the count is over (the bag's ticks).
    :param publishers: node names of the participants that publish it (round robin).
    :param subscribers: node names of the participants that take it (the recorder apart).
    :param recorded: whether the recorder records it.
    :param same_tick: a same-tick coupling (one message per tick, taken in that tick).
    :param origin: ``bag``, ``coupling`` (internal, built with the project's encoders).
    """

    topic: str
    type_name: str
    payload_b64: str
    count: int
    span_ticks: int
    publishers: list[str]
    subscribers: list[str] = field(default_factory=list)
    recorded: bool = True
    same_tick: bool = False
    origin: str = "bag"

    @property
    def payload(self) -> bytes:
        return base64.b64decode(self.payload_b64)

    @property
    def per_tick(self) -> float:
        return self.count / self.span_ticks

    def index_range(self, tick: int) -> tuple[int, int]:
        """Global indices ``[a, b)`` of this topic's messages published at ``tick``."""

        def cumulative(k: int) -> int:
            return (k // self.span_ticks) * self.count + (k % self.span_ticks) * self.count // (
                self.span_ticks
            )

        return cumulative(tick), cumulative(tick + 1)

    def messages_at(self, tick: int, node: str) -> int:
        """How many of this topic's messages ``node`` publishes at ``tick`` (round robin over
        the publishers, as several participants share ``/diagnostics``)."""
        if node not in self.publishers:
            return 0
        a, b = self.index_range(tick)
        n, i = len(self.publishers), self.publishers.index(node)
        return sum(1 for j in range(a, b) if j % n == i)


def _b64(data: bytes) -> str:
    return base64.b64encode(bytes(data)).decode("ascii")


def message_class(type_name: str) -> Any:
    """The installed Python class of ``pkg/msg/Type``."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)


def port_topology() -> tuple[list[str], dict[str, dict[str, Any]], dict[str, int]]:
    """The E-Gripper bench's participants (node names, same-tick order), per topic who
    publishes it, who takes it and whether it is a same-tick coupling, and each participant's
    step period in ticks (``step_every_ticks``), from the participants its default bench
    config runs.

    An input that nobody declares as an output (a command users publish: ``/grasp/command``,
    ``/bench/fault``) is republished by the participant that applies it (its node's counted
    publisher, docs/ARCHITECTURE.md), so that participant is its publisher.
    """
    from soft_gripper_ros.demo import gripper_bench_config
    from soft_gripper_ros.sim.participants.grippers import build_participant, gripper
    from soft_gripper_ros.sim.participants.ports import Timing

    spec = gripper("egripper")
    cfg = gripper_bench_config(spec)
    nodes: list[str] = []
    topo: dict[str, dict[str, Any]] = {}
    every: dict[str, int] = {}
    for role, name in spec.active_roles(cfg):
        part = build_participant(role, cfg)
        nodes.append(name)
        every[name] = int(part.step_every_ticks)
        for port in part.outputs():
            t = topo.setdefault(port.topic, {"publishers": [], "subscribers": [], "same": False})
            t["publishers"].append(name)
            t["same"] = t["same"] or port.timing is Timing.SAME_TICK
        for port in part.inputs():
            t = topo.setdefault(port.topic, {"publishers": [], "subscribers": [], "same": False})
            t["subscribers"].append(name)
            t["same"] = t["same"] or port.timing is Timing.SAME_TICK
    for t in topo.values():
        if not t["publishers"]:
            t["publishers"] = list(t["subscribers"])
    return nodes, topo, every


def _contact_time_ns(reader: Any) -> tuple[int, int]:
    """The middle of the fingers' contact in the bag (median stamp of the ``/egripper/contact``
    messages with any ``in_contact.*`` set) and how many such messages there are; the middle
    of the bag when none."""
    stamps = []
    for m in reader.decoded_messages("/egripper/contact", decoder="rclpy"):
        msg = m.message
        labels = msg.layout.dim[0].label.split(",") if msg.layout.dim else []
        if any(
            n.startswith("in_contact.") and v > 0.5 for n, v in zip(labels, msg.data, strict=False)
        ):
            stamps.append(m.log_time_ns)
    if not stamps:
        return (reader.start_time_ns + reader.end_time_ns) // 2, 0
    return stamps[len(stamps) // 2], len(stamps)


FAULTS_COUPLING = "/_bench/faults"


def _couplings(channels: list[str]) -> dict[str, bytes]:
    """The couplings inside the bench hardware as the bench encodes them (not in any bag): the
    fault injector's active set (none; next tick, on change), the valve bank's drive schedule
    (one segment, every channel) and the plant's instrument truth (same tick, every tick),
    through ``nodes/codecs.py``'s ARRAY codec."""
    from rclpy.serialization import serialize_message

    from soft_gripper_ros.models.regulator import ValveDrive
    from soft_gripper_ros.nodes.codecs import CODECS
    from soft_gripper_ros.sim.participants.egripper_plant import TRUTH_TOPIC, PlantTruth
    from soft_gripper_ros.sim.participants.faults import FAULTS_TOPIC, NO_FAULTS
    from soft_gripper_ros.sim.participants.ports import PortKind
    from soft_gripper_ros.sim.participants.valve_bank import DRIVE_TOPIC, DriveSchedule

    enc = CODECS[PortKind.ARRAY].encode
    drive = DriveSchedule([(TICK_NS * 1e-9, {ch: ValveDrive.closed() for ch in channels})])
    truth = PlantTruth({ch: 2.0e5 for ch in channels}, (0.01, 0.02, 0.1), (0.0, 0.0, 0.12), 1.5)
    return {
        FAULTS_TOPIC: serialize_message(enc(NO_FAULTS)),
        DRIVE_TOPIC: serialize_message(enc(drive)),
        TRUTH_TOPIC: serialize_message(enc(truth)),
    }


def message_set(bag_dir: Path) -> dict[str, Any]:
    """The per-tick message set of the bench from the bag at ``bag_dir`` (see the module).

    :returns: ``{"participants", "topics": [TopicTraffic], "span_ticks", "contact_time_s",
        "contact_messages", "bag"}``.
    """
    from rclpy.serialization import serialize_message

    from soft_gripper_ros.bag.reader import BagReader

    nodes, topo, every = port_topology()
    with BagReader(bag_dir) as reader:
        span = (reader.end_time_ns - reader.start_time_ns) // TICK_NS + 1
        contact_ns, n_contact = _contact_time_ns(reader)
        best: dict[str, tuple[int, bytes]] = {}
        for raw in reader.messages():
            d = abs(raw.log_time_ns - contact_ns)
            if raw.topic not in best or d < best[raw.topic][0]:
                best[raw.topic] = (d, raw.data)
        topics = []
        for info in sorted(reader.topics.values(), key=lambda i: i.name):
            t = topo.get(info.name)
            if t is None:
                raise SystemExit(
                    f"topic {info.name!r} of {bag_dir} is published by no participant of the "
                    f"E-Gripper bench (ports: {sorted(topo)})"
                )
            payload = (
                best[info.name][1]
                if info.name in best
                else serialize_message(message_class(info.type_name)())
            )
            topics.append(
                TopicTraffic(
                    info.name,
                    info.type_name,
                    _b64(payload),
                    info.message_count,
                    span,
                    list(t["publishers"]),
                    [n for n in t["subscribers"] if n not in t["publishers"]],
                )
            )
    channels = sorted(
        {t.topic.split("/")[2] for t in topics if t.topic.startswith("/valves/")},
        key=lambda c: (c == "load", c),
    )
    for name, payload in _couplings(channels).items():
        t = topo[name]
        # the fault injector's set goes out on change and once per diagnostics period (1 s),
        # for the next tick; the drive and the truth every tick, in the same tick
        faults = name == FAULTS_COUPLING
        topics.append(
            TopicTraffic(
                name,
                "std_msgs/msg/Float64MultiArray",
                _b64(payload),
                span // round(1e9 / TICK_NS) if faults else span,
                span,
                list(t["publishers"]),
                list(t["subscribers"]),
                recorded=False,
                same_tick=not faults,
                origin="coupling",
            )
        )
    return {
        "bag": str(bag_dir),
        "participants": nodes,
        "every": every,
        "topics": topics,
        "span_ticks": span,
        "contact_time_s": contact_ns * 1e-9,
        "contact_messages": n_contact,
    }


def lockstep_sizes(topics: list[TopicTraffic], participants: list[str]) -> dict[str, Any]:
    """Sizes of the lockstep's messages (``nodes/lockstep_ros.py`` wire format) at a tick of
    the middle of a long run (counts of 6 digits): ``/clock``, ``/sim/tick`` and each ack."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    from soft_gripper_ros.nodes.lockstep_ros import NODES_KEY, encode_counts

    counts = {t.topic: 123456 for t in topics}
    tick = DiagnosticStatus(
        name="tick",
        hardware_id="123456",
        message=str(1234 * TICK_NS),
        values=[
            *encode_counts(counts),
            KeyValue(key=NODES_KEY, value=",".join(sorted(participants))),
        ],
    )
    acks = {}
    for p in participants:
        own = {t.topic: 123456 for t in topics if p in t.publishers}
        acks[p] = len(serialize_message(_ack_msg(p, 123456, own)))
    return {
        CLOCK_TOPIC: len(serialize_message(Clock())),
        "/sim/tick": len(serialize_message(tick)),
        "/sim/ack": acks,
    }


def _ack_msg(name: str, index: int, counts: dict[str, int]) -> Any:
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    from soft_gripper_ros.nodes.lockstep_ros import INSTANCE_KEY, encode_counts

    return DiagnosticStatus(
        name=name,
        message=name,
        hardware_id=str(index),
        values=[*encode_counts(counts), KeyValue(key=INSTANCE_KEY, value=str(os.getpid()))],
    )


def print_message_set(ms: dict[str, Any], sizes: dict[str, Any]) -> dict[str, Any]:
    """Print the table of the message set; returns its JSON form with totals."""
    topics: list[TopicTraffic] = ms["topics"]
    print(
        f"message set: {ms['bag']} ({ms['span_ticks']} ticks of {TICK_NS / 1e6:g} ms; payloads "
        f"at t = {ms['contact_time_s']:.2f} s, middle of {ms['contact_messages']} in-contact "
        "ticks)"
    )
    print(f"  {'topic':30s} {'type':34s} {'bytes':>6s} {'msg/tick':>8s}  publisher(s) -> takers")
    rows = []
    for t in topics:
        takers = t.subscribers + ([RECORDER_NODE] if t.recorded else [])
        print(
            f"  {t.topic:30s} {t.type_name:34s} {len(t.payload):6d} {t.per_tick:8.3f}  "
            f"{','.join(t.publishers)} -> {','.join(takers) or '-'}"
        )
        rows.append(
            {
                "topic": t.topic,
                "type": t.type_name,
                "bytes": len(t.payload),
                "msgs_per_tick": t.per_tick,
                "publishers": t.publishers,
                "takers": takers,
                "recorded": t.recorded,
                "origin": t.origin,
            }
        )
    n_p = len(ms["participants"]) + 1  # and the recorder
    print(
        f"  {CLOCK_TOPIC:30s} {'rosgraph_msgs/msg/Clock':34s} {sizes[CLOCK_TOPIC]:6d} "
        f"{1:8.3f}  {CLOCK_NODE} -> every node (use_sim_time), multi-process only"
    )
    print(
        f"  {'/sim/tick':30s} {'diagnostic_msgs/msg/DiagnosticStatus':34s} "
        f"{sizes['/sim/tick']:6d} {1:8.3f}  {CLOCK_NODE} -> every participant, multi-process"
    )
    ack_bytes = ", ".join(f"{k} {v}" for k, v in sizes["/sim/ack"].items())
    print(
        f"  {'/sim/ack':30s} {'diagnostic_msgs/msg/DiagnosticStatus':34s} {'':6s} "
        f"{n_p:8.3f}  each participant -> {CLOCK_NODE} ({ack_bytes} bytes)"
    )
    rec = [t for t in topics if t.recorded]
    totals = {
        "recorded_msgs_per_tick": sum(t.per_tick for t in rec),
        "recorded_bytes_per_tick": sum(t.per_tick * len(t.payload) for t in rec),
        "coupling_msgs_per_tick": sum(t.per_tick for t in topics if not t.recorded),
        "participant_deliveries_per_tick": sum(t.per_tick * len(t.subscribers) for t in topics),
        "lockstep_msgs_per_tick": 2 + n_p,
    }
    published = totals["recorded_msgs_per_tick"] + totals["coupling_msgs_per_tick"]
    totals["published_msgs_per_tick_multiprocess"] = published + totals["lockstep_msgs_per_tick"]
    totals["taken_msgs_per_tick_multiprocess"] = (
        totals["recorded_msgs_per_tick"]
        + totals["participant_deliveries_per_tick"]
        + n_p  # the tick, in every participant
        + n_p  # /clock, in every participant
        + n_p  # the acks, in the clock
    )
    print(
        "  per tick: {recorded_msgs_per_tick:.2f} recorded messages ({recorded_bytes_per_tick:.0f}"
        " B), {coupling_msgs_per_tick:.0f} couplings, {participant_deliveries_per_tick:.2f} "
        "deliveries to participants, {lockstep_msgs_per_tick} lockstep messages published; "
        "multi-process: {published_msgs_per_tick_multiprocess:.2f} published, "
        "{taken_msgs_per_tick_multiprocess:.2f} taken".format(**totals)
    )
    return {
        "bag": ms["bag"],
        "span_ticks": ms["span_ticks"],
        "contact_time_s": ms["contact_time_s"],
        "topics": rows,
        "lockstep_bytes": sizes,
        "totals": totals,
    }


# --------------------------------------------------------------------------- message templates


class Template:
    """A topic's message, deserialized once; :meth:`touch` sets its stamp(s) as a node does
    before publishing (messages without a header are published as they are)."""

    __slots__ = ("msg", "stamps")

    def __init__(self, type_name: str, payload: bytes) -> None:
        from rclpy.serialization import deserialize_message

        self.msg = deserialize_message(payload, message_class(type_name))
        headers = []
        if hasattr(self.msg, "header"):
            headers.append(self.msg.header)
        for m in getattr(self.msg, "markers", ()):
            headers.append(m.header)
        self.stamps = [h.stamp for h in headers]

    def touch(self, stamp_ns: int) -> Any:
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        for s in self.stamps:
            s.sec = sec
            s.nanosec = nsec
        return self.msg


def _recorder_core(out_dir: Path, topics: list[TopicTraffic]) -> Any:
    from soft_gripper_ros.bag.recorder import RecorderCore

    core = RecorderCore.create(out_dir, include_topics=[t.topic for t in topics if t.recorded])
    for t in topics:
        if t.recorded:
            core.add_topic(t.topic, t.type_name)
    return core


def _spin_until(executor: Any, done: Any, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not done():
        executor.spin_once(timeout_sec=0.05)
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out after {timeout_s:g} s waiting for {what}")


# --------------------------------------------------------------------------- one process


def run_one_process(
    topics: list[TopicTraffic], participants: list[str], ticks: int, warmup: int, variant: str
) -> dict[str, Any]:
    """One process, one EventsExecutor, a node per participant + clock + recorder.

    :param variant: ``objects`` (publish Python messages), ``bytes`` (publish CDR bytes),
        ``graph`` (serialize + record in process, no DDS for the recorded topics).
    :returns: wall and CPU per tick [us], the implied real-time factor and the time split.
    """
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS, no_pub_events, no_sub_events
    from soft_gripper_ros.nodes.sim_clock_node import CLOCK_QOS
    from soft_gripper_ros.sim.domain import init_context, shutdown_context

    if variant not in ("objects", "bytes", "graph"):
        raise ValueError(f"variant={variant!r} must be one of objects, bytes, graph")
    ctx, ros = init_context()
    tmp = Path(tempfile.mkdtemp(prefix="ros_floor_one_"))
    executor = None
    nodes: dict[str, Any] = {}
    core = None
    try:
        for name in [CLOCK_NODE, *participants, RECORDER_NODE]:
            nodes[name] = Node(name, context=ctx)
        clock_pub = nodes[CLOCK_NODE].create_publisher(
            Clock, CLOCK_TOPIC, CLOCK_QOS, event_callbacks=no_pub_events()
        )
        recorded = [t for t in topics if t.recorded]
        core = _recorder_core(tmp / "bag", topics)
        inbox: list[tuple[str, bytes]] = []
        # per (node, topic): publisher, template, payload
        plan = []
        for t in recorded:
            cls = message_class(t.type_name)
            tmpl, payload = Template(t.type_name, t.payload), t.payload
            for node in t.publishers:
                pub = None
                if variant != "graph":
                    pub = nodes[node].create_publisher(
                        cls, t.topic, LOCKSTEP_QOS, event_callbacks=no_pub_events()
                    )
                plan.append((node, t, pub, tmpl, payload))
            if variant != "graph":
                nodes[RECORDER_NODE].create_subscription(
                    cls,
                    t.topic,
                    lambda data, topic=t.topic: inbox.append((topic, data)),
                    LOCKSTEP_QOS,
                    raw=True,
                    event_callbacks=no_sub_events(),
                )
        executor = EventsExecutor(context=ctx)
        for n in nodes.values():
            executor.add_node(n)
        pubs = [p for _, _, p, _, _ in plan if p is not None]
        _spin_until(
            executor,
            lambda: all(p.get_subscription_count() >= 1 for p in pubs),
            30.0,
            "the recorder to match every publisher",
        )
        # per tick: which (pub, tmpl, payload, topic) to publish how often
        schedule = []
        for k in range(ticks + warmup):
            row = []
            for node, t, pub, tmpl, payload in plan:
                n = t.messages_at(k, node)
                if n:
                    row.append((n, t.topic, pub, tmpl, payload))
            schedule.append(row)
        publish_s = take_s = record_s = 0.0
        t0 = c0 = 0.0
        msgs = 0
        perf, cpu = time.perf_counter, time.process_time
        for k in range(ticks + warmup):
            if k == warmup:
                t0, c0 = perf(), cpu()
                publish_s = take_s = record_s = 0.0
                msgs = 0
            stamp = k * TICK_NS
            ta = perf()
            sec, nsec = divmod(stamp, 1_000_000_000)
            clock_pub.publish(Clock(clock=_time(sec, nsec)))
            expected = 0
            if variant == "graph":
                batch = []
                for n, topic, _, tmpl, _ in schedule[k]:
                    for _ in range(n):
                        batch.append((topic, serialize_message(tmpl.touch(stamp))))
                expected = len(batch)
                tb = perf()
                core.record_many(batch, stamp)
                tc = perf()
                publish_s += tb - ta
                record_s += tc - tb
            else:
                for n, _, pub, tmpl, payload in schedule[k]:
                    for _ in range(n):
                        pub.publish(tmpl.touch(stamp) if variant == "objects" else payload)
                    expected += n
                tb = perf()
                deadline = time.monotonic() + 10.0
                while len(inbox) < expected:
                    executor.spin_once(timeout_sec=0.5)
                    if time.monotonic() > deadline:
                        raise RuntimeError(
                            f"tick {k}: the recorder took {len(inbox)} of {expected} messages"
                        )
                tc = perf()
                core.record_many([(tp, bytes(d)) for tp, d in inbox], stamp)
                inbox.clear()
                td = perf()
                publish_s += tb - ta
                take_s += tc - tb
                record_s += td - tc
            msgs += expected
        wall, cpu_s = perf() - t0, cpu() - c0
        stats = core.stats()
        written = stats.message_count
    finally:
        if core is not None:
            core.finish()
        if executor is not None:
            executor.shutdown()
        for n in nodes.values():
            n.destroy_node()
        shutdown_context(ctx, ros)
        shutil.rmtree(tmp, ignore_errors=True)
    wall_us = wall / ticks * 1e6
    return {
        "variant": variant,
        "ticks": ticks,
        "warmup_ticks": warmup,
        "recorded_msgs_per_tick": msgs / ticks,
        "messages_written_total": written,
        "wall_us_per_tick": wall_us,
        "cpu_us_per_tick": cpu_s / ticks * 1e6,
        "rtf": TICK_NS * 1e-3 / wall_us,
        "publish_us_per_tick": publish_s / ticks * 1e6,
        "take_us_per_tick": take_s / ticks * 1e6,
        "record_us_per_tick": record_s / ticks * 1e6,
        "wall_us_per_recorded_msg": wall_us / max(msgs / ticks, 1e-9),
    }


def serialize_costs(topics: list[TopicTraffic], repeat: int = 200) -> list[dict[str, Any]]:
    """Per recorded topic, in process and without DDS: microseconds per message to set the
    stamp and ``serialize_message`` it (the graph host's cost) and to ``deserialize_message``
    its payload (a participant's take), best of 3 runs of ``repeat``; and that times its rate."""
    from rclpy.serialization import deserialize_message, serialize_message

    rows = []
    for t in topics:
        if not t.recorded or t.count == 0:
            continue
        tmpl, payload, cls = Template(t.type_name, t.payload), t.payload, message_class(t.type_name)
        ser = des = float("inf")
        for _ in range(3):
            a = time.perf_counter()
            for k in range(repeat):
                serialize_message(tmpl.touch(k * TICK_NS))
            b = time.perf_counter()
            for _ in range(repeat):
                deserialize_message(payload, cls)
            c = time.perf_counter()
            ser, des = min(ser, (b - a) / repeat * 1e6), min(des, (c - b) / repeat * 1e6)
        rows.append(
            {
                "topic": t.topic,
                "serialize_us": ser,
                "deserialize_us": des,
                "serialize_us_per_tick": ser * t.per_tick,
            }
        )
    return sorted(rows, key=lambda r: -r["serialize_us_per_tick"])


def _time(sec: int, nsec: int) -> Any:
    from builtin_interfaces.msg import Time

    return Time(sec=sec, nanosec=nsec)


# --------------------------------------------------------------------------- multi-process child


class Child:
    """One participant (or the recorder, or the clock) of a multi-process run: the lockstep of
    ``nodes/lockstep_ros.py`` reduced to message counts, no participant logic."""

    def __init__(self, plan: dict[str, Any], role: str, result: Path) -> None:
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node

        from soft_gripper_ros.sim.domain import init_context

        self.plan = plan
        self.role = role
        self.result = result
        self.topics = [TopicTraffic(**t) for t in plan["topics"]]
        self.ticks, self.warmup = int(plan["ticks"]), int(plan["warmup"])
        self.everyone = [*plan["participants"], RECORDER_NODE]
        self.lean = bool(plan.get("lean", False))
        # step periods (a participant acks only the ticks it steps at); the lean variant
        # derives its counts from the schedule, every participant every tick
        self.periods: dict[str, int] = {} if self.lean else dict(plan.get("every") or {})
        self.every = int(self.periods.get(role, 1))
        self.ctx, self.ros = init_context()
        self.node = Node(role, context=self.ctx)
        self.executor = EventsExecutor(context=self.ctx)
        self.done = False
        self.exit_code = 0
        self.publish_s = 0.0
        self.cpu0 = self.wall0 = 0.0
        self.cpu_s = self.wall_s = 0.0

    def close(self) -> None:
        from soft_gripper_ros.sim.domain import shutdown_context

        self.executor.shutdown()
        self.node.destroy_node()
        shutdown_context(self.ctx, self.ros)

    def spin(self) -> None:
        self.executor.add_node(self.node)
        while not self.done:
            self.executor.spin_once(timeout_sec=0.1)

    def write_result(self, **extra: Any) -> None:
        out = {
            "threads_cpu_s": _threads_cpu_s(),
            "role": self.role,
            "pid": os.getpid(),
            "cpu_s": self.cpu_s,
            "wall_s": self.wall_s,
            "cpu_total_s": time.process_time(),
            "publish_s": self.publish_s,
            **extra,
        }
        self.result.write_text(json.dumps(out))


class ParticipantChild(Child):
    """A participant (``recorder``: records every recorded topic, publishes nothing)."""

    def __init__(self, plan: dict[str, Any], role: str, result: Path) -> None:
        super().__init__(plan, role, result)
        from diagnostic_msgs.msg import DiagnosticStatus
        from rosgraph_msgs.msg import Clock

        from soft_gripper_ros.nodes.lockstep_ros import (
            ACK_TOPIC,
            LOCKSTEP_QOS,
            SYNC_QOS,
            inputs_node,
            no_pub_events,
            no_sub_events,
            tick_topic,
        )
        from soft_gripper_ros.nodes.sim_clock_node import CLOCK_QOS

        node = self.node
        # as the bench's participants (LockstepParticipant, poll_inputs): the next-tick inputs on
        # a side node no executor spins, taken when the tick comes; the same-tick ones wake it
        self.side = inputs_node(node)
        self.polled: list[tuple[str, Any]] = []
        self.is_recorder = role == RECORDER_NODE
        self.core = None
        self.tmp = None
        self.inbox: dict[str, int] = {}
        self._takers: dict[str, Any] = {}
        self.by_topic = {t.topic: t for t in self.topics}
        self.batch: list[tuple[str, bytes]] = []
        self.recorded_total = 0
        self.counts: dict[str, int] = {}
        self.pending: tuple[int, dict[str, int], bool] | None = None
        self.same: list[str] = []
        self.inputs: list[str] = []
        self.subs: list[Any] = []
        self.pubs: dict[str, tuple[Any, Template, TopicTraffic, int]] = {}
        for t in self.topics:
            cls = message_class(t.type_name)
            takes = (self.is_recorder and t.recorded) or role in t.subscribers
            if takes:
                self.inbox[t.topic] = 0
                (self.same if t.same_tick else self.inputs).append(t.topic)
                sub = (node if t.same_tick else self.side).create_subscription(
                    cls,
                    t.topic,
                    self._taker(t.topic),
                    LOCKSTEP_QOS,
                    raw=self.is_recorder or self.lean,
                    event_callbacks=no_sub_events(),
                )
                self.subs.append(sub)
                if not t.same_tick:
                    self.polled.append((t.topic, sub))
            if role in t.publishers:
                pub = node.create_publisher(
                    cls, t.topic, LOCKSTEP_QOS, event_callbacks=no_pub_events()
                )
                takers = len(t.subscribers) + (1 if t.recorded else 0)
                t.payload_bytes = t.payload
                self.pubs[t.topic] = (pub, Template(t.type_name, t.payload), t, takers)
                self.counts[t.topic] = 0
        if self.is_recorder:
            self.tmp = Path(tempfile.mkdtemp(prefix="ros_floor_rec_"))
            self.core = _recorder_core(self.tmp / "bag", self.topics)
        self._ack_type = DiagnosticStatus
        self.ack_pub = node.create_publisher(
            DiagnosticStatus, ACK_TOPIC, SYNC_QOS, event_callbacks=no_pub_events()
        )
        # the clock's topic of its step period (/sim/tick/every_<n>): no wake-up at the others
        self.tick_sub = node.create_subscription(
            DiagnosticStatus,
            tick_topic(self.every),
            self._on_tick,
            SYNC_QOS,
            event_callbacks=no_sub_events(),
        )
        self.retry = node.create_timer(0.001, self._retry)
        self.retry.cancel()
        self.clock_sub = None
        if plan["clock_subscribers"]:
            self.clock_sub = node.create_subscription(
                Clock, CLOCK_TOPIC, lambda msg: None, CLOCK_QOS, event_callbacks=no_sub_events()
            )
        self.ready_sent = False
        self.ready_timer = node.create_timer(0.05, self._check_ready)

    def _taker(self, topic: str) -> Any:
        fn = self._make_taker(topic)
        self._takers[topic] = fn
        return fn

    def _make_taker(self, topic: str) -> Any:
        inbox = self.inbox
        if self.is_recorder:
            batch = self.batch

            def take_raw(data: bytes) -> None:
                inbox[topic] += 1
                batch.append((topic, data))
                if self.pending is not None:
                    self._try_run()

            return take_raw

        def take(msg: Any) -> None:
            inbox[topic] += 1
            if self.pending is not None:
                self._try_run()

        return take

    def _check_ready(self) -> None:
        if self.ready_sent:
            self.ready_timer.cancel()
            return
        matched = (
            all(s.get_publisher_count() >= 1 for s in self.subs)
            and all(p.get_subscription_count() >= n for p, _, _, n in self.pubs.values())
            and self.tick_sub.get_publisher_count() >= 1
            and self.ack_pub.get_subscription_count() >= 1
        )
        if matched:
            self.ready_sent = True
            self._ack(-1)

    def _ack(self, index: int) -> None:
        if self.lean:
            self.ack_pub.publish(self._ack_type(name=self.role, hardware_id=str(index)))
        else:
            self.ack_pub.publish(_ack_msg(self.role, index, self.counts))

    def _on_tick(self, msg: Any) -> None:
        from soft_gripper_ros.nodes.lockstep_ros import decode_counts

        index = int(msg.hardware_id)
        final = msg.name == FINAL_KIND
        if index == self.warmup and not final:
            self.cpu0, self.wall0 = time.process_time(), time.perf_counter()
        self.pending = (index, None if self.lean else decode_counts(msg.values), final)
        self._try_run()

    def _drain(self) -> None:
        from soft_gripper_ros.nodes.lockstep_ros import take_direct

        for topic, sub in self.polled:
            taker = self._takers[topic]
            while (got := take_direct(sub)) is not None:
                taker(got[0])

    def _retry(self) -> None:
        self.retry.cancel()
        if self.pending is not None:
            self._try_run()

    def _try_run(self) -> None:
        index, expected, final = self.pending
        if not final and index % self.every:
            self.pending = None  # not a tick it steps at (the bench's step_every_ticks)
            return
        if self.polled:
            pending, self.pending = self.pending, None  # the takers do not re-enter
            self._drain()
            self.pending = pending
        inbox = self.inbox
        if expected is None:  # lean: the counts through the previous tick from the schedule
            by_topic = self.by_topic
            for t in self.inputs:
                if inbox[t] < by_topic[t].index_range(index)[0]:
                    self.retry.reset()
                    return
        else:
            for t in self.inputs:
                if inbox[t] < expected.get(t, 0):
                    self.retry.reset()
                    return
        if not final:
            for t in self.same:
                if inbox[t] < index + 1:
                    return
        self.pending = None
        if final:
            self.cpu_s = time.process_time() - self.cpu0
            self.wall_s = time.perf_counter() - self.wall0
        ta = time.perf_counter()
        if self.is_recorder:
            self.core.record_many([(t, bytes(d)) for t, d in self.batch], index * TICK_NS)
            self.recorded_total += len(self.batch)
            self.batch.clear()
        elif not final:
            stamp = index * TICK_NS
            # same-tick couplings first: the next participant of the chain can start
            for pub, tmpl, t, _ in sorted(self.pubs.values(), key=lambda p: not p[2].same_tick):
                first = max(0, index - self.every + 1)  # the ticks since its last step
                n = sum(t.messages_at(j, self.role) for j in range(first, index + 1))
                for _ in range(n):
                    pub.publish(t.payload_bytes if self.lean else tmpl.touch(stamp))
                self.counts[t.topic] += n
        self._ack(index)
        if index >= self.warmup:
            self.publish_s += time.perf_counter() - ta
        if final:
            self.done = True

    def close(self) -> None:
        if self.core is not None:
            stats = self.core.stats()
            self.core.finish()
            written = stats.message_count
            self.write_result(recorded=self.recorded_total, written=written)
            shutil.rmtree(self.tmp, ignore_errors=True)
        else:
            self.write_result(published=self.counts)
        super().close()


class ClockChild(Child):
    """The clock: ``/clock`` + ``/sim/tick`` with the expected counts (the sum of the acks),
    the next tick once every ack is in, no earlier than its simulated time / ``rtf``."""

    def __init__(self, plan: dict[str, Any], role: str, result: Path) -> None:
        super().__init__(plan, role, result)
        from diagnostic_msgs.msg import DiagnosticStatus
        from rosgraph_msgs.msg import Clock

        from soft_gripper_ros.nodes.lockstep_ros import (
            ACK_TOPIC,
            SYNC_QOS,
            TICK_TOPIC,
            no_pub_events,
            no_sub_events,
        )
        from soft_gripper_ros.nodes.sim_clock_node import CLOCK_QOS

        self.rtf = float(plan["rtf"])
        self.clock_pub = self.node.create_publisher(
            Clock, CLOCK_TOPIC, CLOCK_QOS, event_callbacks=no_pub_events()
        )
        self.tick_pub = self.node.create_publisher(
            DiagnosticStatus, TICK_TOPIC, SYNC_QOS, event_callbacks=no_pub_events()
        )
        from soft_gripper_ros.nodes.lockstep_ros import tick_topic

        # one topic per step period n > 1 with only the ticks those participants step at
        self.period_pubs = {
            n: self.node.create_publisher(
                DiagnosticStatus, tick_topic(n), SYNC_QOS, event_callbacks=no_pub_events()
            )
            for n in sorted(set(self.periods.values()))
            if n > 1
        }
        self.node.create_subscription(
            DiagnosticStatus, ACK_TOPIC, self._on_ack, SYNC_QOS, event_callbacks=no_sub_events()
        )
        self.counted = sorted({t.topic for t in self.topics})
        self.acked: dict[str, dict[str, int]] = {}
        self.last_counts: dict[str, dict[str, int]] = {}
        self.n_due = len(self.everyone)
        self.ready: set[str] = set()
        self.index = -1
        self.origin = 0.0
        self.last_progress = time.monotonic()
        self.late_ticks = 0

    def _on_ack(self, msg: Any) -> None:
        from soft_gripper_ros.nodes.lockstep_ros import decode_counts

        index = int(msg.hardware_id)
        self.last_progress = time.monotonic()
        if index < 0:
            self.ready.add(msg.name)
        elif index == self.index:
            self.acked[msg.name] = {} if self.lean else decode_counts(msg.values)
            self.last_counts[msg.name] = self.acked[msg.name]

    def _issue(self, index: int, final: bool = False) -> None:
        from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
        from rosgraph_msgs.msg import Clock

        from soft_gripper_ros.nodes.lockstep_ros import NODES_KEY, encode_counts

        expected = dict.fromkeys(self.counted, 0)
        for counts in self.last_counts.values():
            for t, n in counts.items():
                expected[t] = expected.get(t, 0) + n
        stamp = index * TICK_NS
        sec, nsec = divmod(stamp, 1_000_000_000)
        self.acked = {}
        self.index = index
        self.n_due = sum(1 for p in self.everyone if final or index % self.periods.get(p, 1) == 0)
        self.clock_pub.publish(Clock(clock=_time(sec, nsec)))
        msg = DiagnosticStatus(
            name=FINAL_KIND if final else "tick",
            hardware_id=str(index),
            message=str(stamp),
            values=[]
            if self.lean
            else [
                *encode_counts(expected),
                KeyValue(key=NODES_KEY, value=",".join(sorted(self.everyone))),
            ],
        )
        self.tick_pub.publish(msg)
        for n, pub in self.period_pubs.items():
            if final or index % n == 0:
                pub.publish(msg)

    def spin(self) -> None:
        self.executor.add_node(self.node)
        ex = self.executor
        deadline = time.monotonic() + 60.0
        while len(self.ready) < len(self.everyone):
            ex.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline:
                missing = sorted(set(self.everyone) - self.ready)
                raise RuntimeError(f"no ready acknowledgement from {missing} in 60 s")
        period = TICK_NS * 1e-9 / self.rtf if self.rtf > 0 else 0.0
        last = self.warmup + self.ticks
        self.origin = time.perf_counter()
        self._issue(0)
        while True:
            if len(self.acked) < self.n_due:
                ex.spin_once(timeout_sec=0.1)
                if time.monotonic() - self.last_progress > STALL_S:
                    missing = sorted(set(self.everyone) - set(self.acked))
                    print(f"tick {self.index}: no ack from {missing} in {STALL_S:g} s", flush=True)
                    self.exit_code = 3
                    break
                continue
            nxt = self.index + 1
            if nxt == last:
                self.wall_s = time.perf_counter() - self.wall0
                self.cpu_s = time.process_time() - self.cpu0
                break
            if period:
                due = self.origin + nxt * period
                wait = due - time.perf_counter()
                if wait > 0:
                    ex.spin_once(timeout_sec=wait)
                    continue
                if nxt > self.warmup and wait < -period:
                    self.late_ticks += 1
            if nxt == self.warmup:
                self.wall0, self.cpu0 = time.perf_counter(), time.process_time()
                print(f"measuring from tick {nxt}", flush=True)
            self._issue(nxt)
        self._issue(last, final=True)
        end = time.monotonic() + 10.0
        while len(self.acked) < self.n_due and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.1)
        self.done = True

    def close(self) -> None:
        self.write_result(ticks=self.ticks, late_ticks=self.late_ticks, rtf_cap=self.rtf)
        super().close()


def _threads_cpu_s() -> dict[str, float]:
    """CPU seconds of this process's threads over their life, summed by thread name
    (``/proc/self/task/*/stat`` utime + stime; Fast DDS names its threads ``dds.*``)."""
    hz = os.sysconf("SC_CLK_TCK")
    out: dict[str, float] = {}
    for task in Path("/proc/self/task").iterdir():
        try:
            stat = (task / "stat").read_text()
        except OSError:
            continue
        name = stat[stat.index("(") + 1 : stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2 :].split()
        cpu = (int(fields[11]) + int(fields[12])) / hz
        name = "main" if task.name == str(os.getpid()) else name.rstrip("0123456789.")
        out[name] = out.get(name, 0.0) + cpu
    return out


def child_main(plan_path: Path, role: str, result: Path) -> int:
    """Entry point of a ``--role`` child process."""
    plan = json.loads(plan_path.read_text())
    cls = ClockChild if role == CLOCK_NODE else ParticipantChild
    child = cls(plan, role, result)
    try:
        child.spin()
    finally:
        child.close()
    return child.exit_code


# --------------------------------------------------------------------------- multi-process parent


def _py_spy() -> str | None:
    cand = Path(sys.executable).parent / "py-spy"
    return str(cand) if cand.exists() else shutil.which("py-spy")


def run_multi_process(
    topics: list[TopicTraffic],
    participants: list[str],
    ticks: int,
    warmup: int,
    rtf: float,
    clock_subscribers: bool = False,
    py_spy: tuple[str, Path, float] | None = None,
    lean: bool = False,
    every: dict[str, int] | None = None,
) -> dict[str, Any]:
    """Every participant, the recorder and the clock in their own processes, lockstep over DDS.

    :param rtf: real-time factor cap (0: as fast as possible).
    :param py_spy: ``(role, output file, seconds)``: record that process with py-spy (raw
        collapsed stacks) once the measured ticks start.
    :param lean: the cheapest lockstep any rclpy design of this message set can have: data
        published as pre-serialized bytes and taken raw (no Python message conversion), tick
        and ack without counts (each process derives the expected counts from the schedule).
    :returns: ticks/s, RTF, CPU ms per tick of every process, cores in total.
    """
    from soft_gripper_ros.sim.domain import ros_env

    ros = ros_env()
    tmp = Path(tempfile.mkdtemp(prefix="ros_floor_multi_"))
    plan = {
        "topics": [asdict(t) for t in topics],
        "participants": participants,
        "ticks": ticks,
        "warmup": warmup,
        "rtf": rtf,
        "clock_subscribers": clock_subscribers,
        "lean": lean,
        "every": every or {},
    }
    plan_path = tmp / "plan.json"
    plan_path.write_text(json.dumps(plan))
    roles = [*participants, RECORDER_NODE, CLOCK_NODE]
    procs: dict[str, subprocess.Popen] = {}
    logs = {}
    spy = None
    try:
        for role in roles:
            logs[role] = open(tmp / f"{role}.log", "wb")  # noqa: SIM115
            procs[role] = subprocess.Popen(
                [
                    sys.executable,
                    str(Path(__file__).resolve()),
                    "--role",
                    role,
                    "--plan",
                    str(plan_path),
                    "--result",
                    str(tmp / f"{role}.json"),
                ],
                env=ros.env,
                stdout=logs[role],
                stderr=subprocess.STDOUT,
                cwd=str(ROOT),
            )
        expected_wall = (ticks + warmup) * (TICK_NS * 1e-9 / rtf if rtf > 0 else 0.01)
        deadline = time.monotonic() + 120.0 + 10.0 * expected_wall
        clock = procs[CLOCK_NODE]
        while clock.poll() is None:
            if py_spy is not None and spy is None:
                if b"measuring from tick" in (tmp / f"{CLOCK_NODE}.log").read_bytes():
                    role, out, seconds = py_spy
                    exe = _py_spy()
                    logs[CLOCK_NODE + ".py-spy"] = open(tmp / "py-spy.log", "wb")  # noqa: SIM115
                    if exe is None:
                        raise RuntimeError("--py-spy: no py-spy in the venv or on PATH")
                    spy = subprocess.Popen(
                        [
                            exe,
                            "record",
                            "--pid",
                            str(procs[role].pid),
                            "--duration",
                            str(max(1, round(seconds))),
                            "--format",
                            "raw",
                            "--native",
                            "--threads",
                            "--output",
                            str(out),
                        ],
                        stdout=logs[CLOCK_NODE + ".py-spy"],
                        stderr=subprocess.STDOUT,
                    )
            for role, p in procs.items():
                if p.poll() not in (None, 0):
                    raise RuntimeError(f"{role} exited {p.returncode}: {_tail(tmp / role)}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"multi-process run did not end: {_tail(tmp / CLOCK_NODE)}")
            time.sleep(0.05)
        if clock.returncode != 0:
            raise RuntimeError(f"{CLOCK_NODE} exited {clock.returncode}: {_tail(tmp / CLOCK_NODE)}")
        for role, p in procs.items():
            try:
                rc = p.wait(timeout=20.0)
            except subprocess.TimeoutExpired:
                raise RuntimeError(f"{role} did not exit after the final tick") from None
            if rc != 0:
                raise RuntimeError(f"{role} exited {rc}: {_tail(tmp / role)}")
        if spy is not None:
            spy.wait(timeout=60.0)
            print(f"py-spy: {_tail(tmp / 'py-spy', 400).strip()}")
        results = {r: json.loads((tmp / f"{r}.json").read_text()) for r in roles}
    finally:
        if spy is not None and spy.poll() is None:
            spy.kill()
            spy.wait()
        for p in procs.values():
            if p.poll() is None:
                p.terminate()
        for p in procs.values():
            try:
                p.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for f in logs.values():
            f.close()
        ros.release()
        shutil.rmtree(tmp, ignore_errors=True)
    wall = results[CLOCK_NODE]["wall_s"]
    per = {
        r: {
            "cpu_ms_per_tick": res["cpu_s"] / ticks * 1e3,
            "lockstep_work_ms_per_tick": res["publish_s"] / ticks * 1e3,
            "cpu_total_s": res["cpu_total_s"],
            "pid": res["pid"],
            "threads_cpu_s": res["threads_cpu_s"],
        }
        for r, res in results.items()
    }
    cpu_total = sum(res["cpu_s"] for res in results.values())
    recorded_expected = 0
    for t in topics:
        if t.recorded:
            for node in t.publishers:
                recorded_expected += sum(t.messages_at(k, node) for k in range(warmup + ticks))
    rec = results[RECORDER_NODE]
    return {
        "ticks": ticks,
        "warmup_ticks": warmup,
        "rtf_cap": rtf,
        "wall_s": wall,
        "ticks_per_s": ticks / wall,
        "rtf": ticks / wall * TICK_NS * 1e-9,
        "wall_us_per_tick": wall / ticks * 1e6,
        "cpu_ms_per_tick_total": cpu_total / ticks * 1e3,
        "cores": cpu_total / wall,
        "late_ticks": results[CLOCK_NODE].get("late_ticks", 0),
        "recorded": rec["recorded"],
        "recorded_expected": recorded_expected,
        "processes": per,
        "clock_subscribers": clock_subscribers,
        "lean": lean,
    }


def _tail(stem: Path, n: int = 1500) -> str:
    try:
        return stem.with_suffix(".log").read_text(errors="replace")[-n:]
    except OSError:
        return "(no log)"


# --------------------------------------------------------------------------- printing, main


def print_one(res: dict[str, Any]) -> None:
    print(
        f"  {res['variant']:8s} {res['wall_us_per_tick']:8.0f} us wall/tick  "
        f"{res['cpu_us_per_tick']:8.0f} us CPU/tick  RTF x{res['rtf']:6.2f}  "
        f"(publish {res['publish_us_per_tick']:.0f}, take {res['take_us_per_tick']:.0f}, "
        f"record {res['record_us_per_tick']:.0f} us; {res['recorded_msgs_per_tick']:.2f} "
        f"msg/tick, {res['wall_us_per_recorded_msg']:.0f} us/msg)"
    )


def print_multi(name: str, res: dict[str, Any]) -> None:
    cap = f"paced x{res['rtf_cap']:g}" if res["rtf_cap"] > 0 else "as fast as possible"
    print(
        f"  {name} ({cap}): {res['ticks']} ticks in {res['wall_s']:.2f} s = "
        f"{res['ticks_per_s']:.0f} ticks/s, RTF x{res['rtf']:.3f}, "
        f"{res['wall_us_per_tick']:.0f} us/tick; CPU {res['cpu_ms_per_tick_total']:.2f} ms/tick "
        f"= {res['cores']:.2f} cores; recorded {res['recorded']}/{res['recorded_expected']}"
        + (f"; {res['late_ticks']} ticks > 1 period late" if res["rtf_cap"] > 0 else "")
    )
    if "data_published_per_tick" in res:
        print(
            f"    {len(res['participants'])} participants; data per tick: "
            f"{res['data_published_per_tick']:.2f} published, {res['data_taken_per_tick']:.2f} "
            "taken (lockstep and /clock apart)"
        )
    for role, p in res["processes"].items():
        threads = sorted(p["threads_cpu_s"].items(), key=lambda kv: -kv[1])
        life = sum(v for _, v in threads) or 1.0
        split = ", ".join(f"{k} {v / life * 100:.0f}%" for k, v in threads[:3] if v > 0)
        print(
            f"    {role:22s} {p['cpu_ms_per_tick']:6.3f} ms CPU/tick  "
            f"(step: publish/record+ack {p['lockstep_work_ms_per_tick']:.3f} ms wall; whole "
            f"life {p['cpu_total_s']:.1f} s CPU: {split})"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--bag", type=Path, default=DEFAULT_BAG)
    ap.add_argument("--ticks", type=int, default=2000, help="measured ticks per run")
    ap.add_argument("--warmup", type=int, default=100, help="ticks before the measured ones")
    ap.add_argument("--paced-s", type=float, default=20.0, help="measured wall s at real time")
    ap.add_argument(
        "--modes",
        default=",".join(MODES),
        help=f"comma list of {','.join(MODES)} (lean: bytes, raw takes, count-free lockstep; "
        "barrier: the lockstep alone, no data; minimal: the instruments, joint states, "
        "commands and couplings only)",
    )
    ap.add_argument("--variants", default="objects,bytes,graph", help="one-process variants")
    ap.add_argument(
        "--clock-subscribers",
        action="store_true",
        help="every node takes /clock (a use_sim_time time source); the bench's do not",
    )
    ap.add_argument("--no-clock-subscribers", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--tiny", action="store_true", help="a few ticks: a smoke test")
    ap.add_argument("--py-spy", default=None, help="role to profile in the multi-process run")
    ap.add_argument("--py-spy-out", type=Path, default=Path("py-spy.txt"))
    ap.add_argument("--py-spy-s", type=float, default=5.0)
    ap.add_argument("--role", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--plan", type=Path, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--result", type=Path, default=None, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.role:
        return child_main(a.plan, a.role, a.result)
    if a.tiny:
        a.ticks, a.warmup, a.paced_s = 20, 5, 0.2
    for name, value, low in (("--ticks", a.ticks, 1), ("--warmup", a.warmup, 1)):
        if value < low:
            ap.error(f"{name}={value} must be >= {low}")
    modes = [m for m in a.modes.split(",") if m]
    for m in modes:
        if m not in MODES:
            ap.error(f"--modes entry {m!r} must be one of {', '.join(MODES)}")
    variants = [v for v in a.variants.split(",") if v]

    from soft_gripper_ros.benchmark import machine

    out: dict[str, Any] = {"machine": machine(), "load_average_start": list(os.getloadavg())}
    m = out["machine"]
    print(
        f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, rclpy "
        f"{m['versions'].get('ros-rclpy')}, {m['rmw']}; load average {out['load_average_start']}"
    )
    ms = message_set(a.bag)
    topics, participants = ms["topics"], ms["participants"]
    out["message_set"] = print_message_set(ms, lockstep_sizes(topics, participants))
    if "one" in modes:
        print(f"one process ({a.ticks} ticks after {a.warmup}; one EventsExecutor, 1 node each):")
        out["one_process"] = {}
        costs = serialize_costs(topics, 20 if a.tiny else 200)
        total = sum(r["serialize_us_per_tick"] for r in costs)
        print(
            f"  set stamp + serialize_message, in process: {total:.0f} us per tick; the largest: "
            + ", ".join(
                f"{r['topic']} {r['serialize_us']:.0f} us x {r['serialize_us_per_tick'] / r['serialize_us']:.2f}"
                for r in costs[:4]
            )
        )
        out["one_process"]["serialize_costs"] = costs
        for v in variants:
            res = run_one_process(topics, participants, a.ticks, a.warmup, v)
            res["load_average_end"] = list(os.getloadavg())
            out["one_process"][v] = res
            print_one(res)
    spy = (a.py_spy, a.py_spy_out, a.py_spy_s) if a.py_spy else None
    paced_ticks = max(1, round(a.paced_s / (TICK_NS * 1e-9)))
    runs = {
        "multi": ("multi_process", a.ticks, 0.0, False),
        "paced": ("multi_process_paced", paced_ticks, 1.0, False),
        "lean": ("multi_process_lean", a.ticks, 0.0, True),
        "lean_paced": ("multi_process_lean_paced", paced_ticks, 1.0, True),
        # the lockstep alone: every process takes the tick and acks, no data at all (the floor
        # of any design with one process per participant at this control period)
        "barrier": ("multi_process_barrier", a.ticks, 0.0, False),
        "barrier_paced": ("multi_process_barrier_paced", paced_ticks, 1.0, False),
        # the leanest bench that keeps the README's instruments and a 100 Hz controller
        "minimal": ("multi_process_minimal", a.ticks, 0.0, False),
        "minimal_paced": ("multi_process_minimal_paced", paced_ticks, 1.0, False),
    }
    header = False
    for mode, (key, n, rtf, lean) in runs.items():
        if mode not in modes:
            continue
        if not header:
            print("multi-process (every participant, the recorder and the clock a process each):")
            header = True
        run_topics, run_participants = topics, participants
        if mode.startswith("barrier"):
            run_topics = []
        elif mode.startswith("minimal"):
            run_topics, run_participants = minimal_set(topics, participants)
        res = run_multi_process(
            run_topics,
            run_participants,
            n,
            a.warmup,
            rtf,
            a.clock_subscribers and not a.no_clock_subscribers,
            spy,
            lean,
            ms.get("every"),
        )
        spy = None
        res["load_average_end"] = list(os.getloadavg())
        res["participants"] = run_participants
        res["data_published_per_tick"] = sum(t.per_tick for t in run_topics)
        res["data_taken_per_tick"] = sum(
            t.per_tick * (len(t.subscribers) + (1 if t.recorded else 0)) for t in run_topics
        )
        out[key] = res
        print_multi(mode, res)
    out["load_average_end"] = list(os.getloadavg())
    print(f"load average at the end: {out['load_average_end']}")
    if a.json is not None:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
        print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
