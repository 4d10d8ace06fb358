"""Property test over live DDS: random commands from a plain rclpy node to the real node processes.

One bench (``sim_clock``, ``valve_bank``, ``egripper_plant``, ``bench_sensors``,
``grasp_controller``, one process each, as fast as possible) is started once for the module.
Hypothesis generates over 10,000 commands (NaN, +-inf, out of range, negative, huge setpoints,
switches, sequence names that exist or not, empty, NUL, 2,000-character and 1 MB texts, service
calls) that a plain node publishes on the command topics the README shows (volatile publishers)
or sends to the services. Checked: no node died and the clock still advances; every service call
was answered, with a bounded message; every invalid setpoint the valve bank applied (it
republishes each applied user's command, counted) is counted in its ``/diagnostics`` rejection
report (key-values ``field``/``value``/``allowed``/``total``); every invalid ``/grasp/command``
the controller applied got a rejection on ``/grasp/status``; no chamber pressure above the
supply; no NaN in any published value (the republished users' commands aside: they are the
users' values, reported as rejected).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from soft_gripper_ros.demo import bench_processes
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.launcher import Launcher
from soft_gripper_ros.sim.participants.grippers import build_bench

pytestmark = pytest.mark.multiprocess

SAFETY_S = 120.0
EXAMPLES = 120
MIN_BATCH = 85  # 120 x 85 = 10,200 commands at least
MAX_PENDING = 300  # service calls in flight at most

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-1e6, max_value=1e6),
    st.sampled_from([0.0, 30e3, 150e3, 3e5, 3e5 + 1, -1.0, math.nan, math.inf, -math.inf, 1e300]),
)
texts = st.one_of(
    st.sampled_from(["close", "open", "cancel", "vent_all", "no_such_sequence", "", " "]),
    st.text(max_size=40),
    st.text(min_size=257, max_size=2000),
    st.builds(lambda a, b: a + "\x00" + b, st.text(max_size=8), st.text(max_size=8)),
)


NODES = ("valve_bank", "egripper_plant", "bench_sensors", "grasp_controller")
"""The participants under test (with sim_clock); the bench's other participants (fault
injector, camera, shape view) are not started: their inputs are optional to these."""


def _parts():
    return [p for p in build_bench(load_bench_config()) if p.default_name in NODES]


PARTS = _parts()
VALVES = next(p for p in PARTS if p.default_name == "valve_bank")
CHANNELS = VALVES.channels
topic_command = st.one_of(
    st.tuples(st.just("set_pressure"), st.sampled_from(CHANNELS), floats),
    st.tuples(st.just("directional"), st.sampled_from(CHANNELS), st.booleans()),
    st.tuples(st.just("grasp"), st.just(""), texts),
    st.tuples(st.just("wrong_topic"), st.sampled_from(["p9", "P1", ""]), floats),
)
service_call = st.tuples(
    st.just("service"), st.sampled_from(["set_closed", "cancel"]), st.booleans()
)
# about one command in 30 is a service call (a few hundred calls: a round trip each, the slow
# part; bursts of 2,000 calls are answered too, see nodes/host.py)
command = st.integers(0, 29).flatmap(lambda i: service_call if i == 0 else topic_command)
REPORT_PERIOD_S = 0.2
"""The valve bank's diagnostics period here (its rejection reports: at most one per field per
period, with the count and the total)."""


def _numbers(msg: Any) -> Iterator[float]:
    """Every float of a message, recursively."""
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        if isinstance(value, float):
            yield value
        elif hasattr(value, "get_fields_and_field_types"):
            yield from _numbers(value)
        elif isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
            for v in value.tolist() if hasattr(value, "tolist") else value:
                if isinstance(v, float):
                    yield v
                elif hasattr(v, "get_fields_and_field_types"):
                    yield from _numbers(v)


class Live:
    """The bench processes, a fuzzer node and the observations."""

    def __init__(self, launcher: Launcher, ctx: Any) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile
        from std_msgs.msg import Bool, Float64, String
        from std_srvs.srv import SetBool, Trigger

        from soft_gripper_ros.nodes.codecs import CODECS
        from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS, LOCKSTEP_QOS

        self.launcher = launcher
        self.node = rclpy.create_node("fuzzer", context=ctx)
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.nan: list[tuple[str, float]] = []
        self.sim_ns = 0
        self.chamber_max_pa = 0.0
        self.diag: list[tuple[str, str, dict[str, str]]] = []
        self.status: list[dict[str, str]] = []
        self.status_lengths: list[int] = []
        self.echo: dict[str, list[Any]] = {}
        self.sent = 0
        self.futures: list[Any] = []
        self._done = 0
        echoed = {s.topic for p in PARTS for s in p.inputs() if s.external}
        for p in PARTS:
            for spec in p.outputs():
                if spec.internal or spec.topic in echoed:
                    continue
                msg_type = CODECS[spec.kind].msg_type
                self.node.create_subscription(
                    msg_type,
                    spec.topic,
                    lambda m, t=spec.topic: self._on_output(t, m),
                    LOCKSTEP_QOS,
                )
        # transient local: matches only the participants' (counted) republications
        latched = QoSProfile(depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for topic in echoed:
            owner = next(p for p in PARTS if any(s.topic == topic for s in p.inputs()))
            spec = owner.input_spec(topic)
            self.echo[topic] = []
            self.node.create_subscription(
                CODECS[spec.kind].msg_type,
                topic,
                lambda m, info, t=topic, o=owner.default_name: self._on_command(t, o, m, info),
                latched,
            )
        self._gid_node: dict[bytes, str] = {}
        self.last_echo_ns = 0
        self.pub = {}
        for ch in CHANNELS:
            self.pub[("set_pressure", ch)] = self.node.create_publisher(
                Float64, f"/valves/{ch}/set_pressure", COMMAND_QOS
            )
            self.pub[("directional", ch)] = self.node.create_publisher(
                Bool, f"/valves/{ch}/directional", COMMAND_QOS
            )
        for wrong in ("p9", "P1", ""):
            topic = f"/valves/{wrong}/set_pressure" if wrong else "/valves/set_pressure"
            self.pub[("wrong_topic", wrong)] = self.node.create_publisher(Float64, topic, 10)
        self.pub[("grasp", "")] = self.node.create_publisher(String, "/grasp/command", COMMAND_QOS)
        deep = QoSProfile(history=HistoryPolicy.KEEP_ALL)  # no response dropped
        self.set_closed = self.node.create_client(SetBool, "/gripper/set_closed", qos_profile=deep)
        self.cancel = self.node.create_client(Trigger, "/grasp/cancel", qos_profile=deep)
        self.types = (Float64, Bool, String, SetBool, Trigger)

    def _on_command(self, topic: str, owner: str, msg: Any, info: Any) -> None:
        """A command topic's message: the applying participant's republication of a user's
        command (the user's value, NaN included: reported as rejected), or a participant's own
        command (the controller's setpoints: checked like any output)."""
        gid = bytes((info.get("publisher_gid") or {}).get("data", b""))
        if gid not in self._gid_node:
            for e in self.node.get_publishers_info_by_topic(topic):
                self._gid_node[bytes(bytearray(e.endpoint_gid))[: len(gid)]] = e.node_name
        if self._gid_node.get(gid) == owner:
            self.echo[topic].append(msg)
            self.last_echo_ns = self.sim_ns
        else:
            self._on_output(topic, msg)

    def _on_output(self, topic: str, msg: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

        if topic == "/egripper/joint_states":
            self.sim_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        for x in _numbers(msg):
            if math.isnan(x):
                self.nan.append((topic, x))
        if topic == "/egripper/chamber_pressure":
            self.chamber_max_pa = max(self.chamber_max_pa, *msg.data)
        if isinstance(msg, DiagnosticArray):
            for s in msg.status:
                self.diag.append((s.name, s.message, {kv.key: kv.value for kv in s.values}))
        elif isinstance(msg, DiagnosticStatus) and topic == "/grasp/status":
            self.status.append({kv.key: kv.value for kv in msg.values})
            self.status_lengths.append(len(msg.message) + sum(len(kv.value) for kv in msg.values))

    def spin_until(self, pred, what: str) -> None:
        end = time.monotonic() + SAFETY_S
        while not pred():
            assert not self.launcher.poll_failures(), self.died()
            if time.monotonic() > end:
                pytest.fail(f"not within {SAFETY_S} s: {what}")
            self.ex.spin_once(timeout_sec=0.02)

    def died(self) -> dict[str, str]:
        return {n: self.launcher.log_tail(n) for n in self.launcher.poll_failures()}

    def send(self, kind: str, key: str, value: Any) -> None:
        Float64, Bool, String, SetBool, Trigger = self.types
        if kind in ("set_pressure", "wrong_topic"):
            self.pub[(kind, key)].publish(Float64(data=float(value)))
        elif kind == "directional":
            self.pub[(kind, key)].publish(Bool(data=bool(value)))
        elif kind == "grasp":
            self.pub[(kind, key)].publish(String(data=value))
        elif key == "set_closed":
            self.futures.append(self.set_closed.call_async(SetBool.Request(data=bool(value))))
        else:
            self.futures.append(self.cancel.call_async(Trigger.Request()))
        self.sent += 1

    def pending(self) -> int:
        while self._done < len(self.futures) and self.futures[self._done].done():
            self._done += 1
        return sum(not f.done() for f in self.futures[self._done :])

    def run_sim(self, seconds: float) -> None:
        target = self.sim_ns + int(seconds * 1e9)
        self.spin_until(lambda: self.sim_ns >= target, f"{seconds} s more simulated time")


@pytest.fixture(scope="module")
def live(tmp_path_factory) -> Iterator[Live]:
    """The bench, started once for the module, stopped by PID at the end."""
    import rclpy
    from rclpy.context import Context

    from soft_gripper_ros.sim.domain import init_context

    out: Path = tmp_path_factory.mktemp("live")
    overrides = {
        "valve_bank": {"diagnostics_period_s": REPORT_PERIOD_S},
        "sim_clock": {"participants": list(NODES)},
    }
    specs = bench_processes(out, [], 0.0, 5, record=False, overrides=overrides)
    specs = [s for s in specs if s.name in (*NODES, "sim_clock")]
    assert len(specs) == len(NODES) + 1, [s.name for s in specs]
    with Launcher(out / "logs") as launcher:
        ctx, _ = init_context(launcher.domain_id, context=Context())
        bench = Live(launcher, ctx)
        try:
            for spec in specs:
                launcher.start(spec)
            bench.spin_until(
                lambda: (
                    bench.sim_ns > 0
                    and all(
                        p.get_subscription_count()
                        for k, p in bench.pub.items()
                        if k[0] != "wrong_topic"
                    )
                    and bench.set_closed.service_is_ready()
                    and bench.cancel.service_is_ready()
                ),
                "the bench runs and the command topics and services are matched",
            )
            yield bench
        finally:
            bench.ex.shutdown()
            bench.node.destroy_node()
            rclpy.shutdown(context=ctx)
            codes = launcher.stop_all()
            assert all(c == 0 for c in codes.values()), codes


def _invalid(value: float, high: float) -> bool:
    return not (math.isfinite(value) and 0.0 <= value <= high)


def test_random_commands_to_the_live_nodes(live: Live) -> None:
    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(batch=st.lists(command, min_size=MIN_BATCH, max_size=MIN_BATCH + 15))
    def send_batch(batch) -> None:
        for kind, key, value in batch:
            live.send(kind, key, value)
        for _ in range(3):
            live.ex.spin_once(timeout_sec=0.0)
        # a client that keeps at most MAX_PENDING calls in flight (bursts of that size)
        live.spin_until(lambda: live.pending() <= MAX_PENDING, "the service calls in flight")

    t0 = time.monotonic()
    send_batch()
    live.send("grasp", "", "x" * 1_000_000)  # a 1 MB text: bounded echo
    assert live.sent >= 10_000
    t1 = time.monotonic()
    live.spin_until(lambda: all(f.done() for f in live.futures), "every service call answered")
    # the valve bank's rejection report is due every diagnostics period: wait until 1.5 periods
    # of simulated time passed after the last applied command
    wait_ns = int(1.5 * REPORT_PERIOD_S * 1e9)
    live.spin_until(lambda: live.sim_ns >= live.last_echo_ns + wait_ns, "the last reports")
    print(
        f"{live.sent} commands ({len(live.futures)} service calls) sent in {t1 - t0:.1f} s, "
        f"answered and reported {time.monotonic() - t1:.1f} s later"
    )
    assert not live.launcher.poll_failures(), live.died()

    for f in live.futures:
        reply = f.result()
        assert isinstance(reply.success, bool) and 0 < len(reply.message) < 1000
    # every invalid setpoint the valve bank applied is in its rejection report (with total)
    high = {
        ch: VALVES.core.channels[ch].params.proportional.max_setpoint_gauge_pa for ch in CHANNELS
    }
    for ch in CHANNELS:
        topic = f"/valves/{ch}/set_pressure"
        applied = [m.data for m in live.echo[topic]]
        bad = [v for v in applied if _invalid(v, high[ch])]
        reports = [kv for name, _, kv in live.diag if kv.get("field") == topic]
        if not bad:
            continue
        assert reports, (topic, len(bad), [d for d in live.diag if topic in d[1]][:3])
        assert {"field", "value", "allowed"} <= set(reports[-1]), reports[-1]
        assert int(reports[-1]["total"]) == len(bad), (topic, reports[-1], len(bad))
    # every invalid text the controller applied got a rejection on /grasp/status
    known = set(
        next(p for p in PARTS if p.default_name == "grasp_controller").core.sequencer.sequence_names
    )
    texts_applied = [m.data for m in live.echo["/grasp/command"]]
    invalid_texts = [t for t in texts_applied if t.strip() not in known | {"cancel"}]
    rejected = [s for s in live.status if s.get("outcome") == "rejected"]
    assert len(rejected) >= len(invalid_texts) > 0, (len(rejected), len(invalid_texts))
    assert max(live.status_lengths) < 2000  # the 1 MB command is not echoed whole
    # physical limits, and no NaN anywhere
    supply_abs = P_ATM_PA + max(
        VALVES.core.channels[ch].params.proportional.supply_pressure_gauge_pa for ch in CHANNELS
    )
    assert 0.0 < live.chamber_max_pa <= supply_abs * (1 + 1e-9), live.chamber_max_pa
    assert not live.nan, live.nan[:5]
