"""Issue 8, "Where it stands": one regression test per numbered defect, driven from outside.

The product is used as the issue's author used it: the console scripts started as processes
(``bench_processes`` + ``Launcher``, stopped by PID), a plain rclpy node of the test publishing
with plain VOLATILE publishers, plain service clients, and the bag read with ``rosbags``. One
bench (module fixture) serves defects 6, 2, 5, 3 and 1, in that order (the plant killed, then the
whole graph stopped by SIGTERM, then the finished bag read); defect 4 is covered by the recorder
tests referenced below.
Every wait is on simulated time or on messages; the wall-clock limits are safety nets.

Defects, their tests, and what the old code did (d5684ff, 2026-12-12, before the issue-8 fixes;
this file copied into a worktree of it and run there with PYTHONPATH on the old tree, its nodes
started from the old modules, 2026-12-15; every test below failed there and passes on main):

1. User commands missing from the bag or stamped wrong, floods recorded whole:
   :func:`test_defect_1_user_commands_in_the_bag_as_applied_and_replayable`. d5684ff: all 100
   setpoints of the burst in the bag, every one stamped 4.012 s (the tick at which the recorder
   was stopped) instead of the ~0.02 s ticks that applied them.
2. Services drop calls: :func:`test_defect_2_every_service_call_of_a_burst_is_answered`.
   d5684ff: 40 and 30 of 400 calls answered within 2 s of simulated time in two runs (the
   issue saw 32).
3. SIGTERM not clean: :func:`test_defect_3_sigterm_of_the_running_graph_every_node_exits_0_
   within_2_s` (the whole running graph at once, recorder included; the bag complete).
   d5684ff (run alone, ``-k defect_3``, so the graph is ticking when the SIGTERM comes): the
   valve bank and the plant exit 1 in both of 2 runs, ``RCLError("Failed to publish:
   publisher's context is invalid")`` and ``failed to initialize wait set``.
4. A killed recorder's bag unreadable: ``test_bag_durability.py::test_recorder_sigkill_leaves_a_
   bag_that_repair_makes_whole`` (the recorder node SIGKILLed; mcap's indexed reader and rosbags
   after ``repair``) and ``test_sigkill_before_the_first_chunk_leaves_a_bag_tools_open``; the
   recorder SIGKILLed in a running bench: ``test_kill.py::test_sigkill_recorder_and_controller_
   then_the_controller_rejoins``. d5684ff (the recorder test with its imports of the new
   ``repair`` and writer constants stubbed): no ``metadata.yaml`` while recording, the test
   times out after 60 s waiting for the recorded topic in it.
5. A dead participant freezes everything, silently:
   :func:`test_defect_5_a_dead_plant_is_named_the_valves_vent_the_clock_goes_on` (and both tests
   of ``test_kill.py``: recorder, controller, plant, a hung clock). d5684ff: nothing names the
   plant in 120 s, simulated time frozen at 4.012 s.
6. A 1 MB /grasp/command echoed whole into /grasp/status:
   :func:`test_defect_6_oversized_command_gives_a_bounded_status`. d5684ff: a /grasp/status
   message of 2,000,457 bytes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from soft_gripper_ros.demo import bench_processes
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.launcher import Launcher

pytestmark = pytest.mark.multiprocess

SAFETY_S = 120.0
"""Wall-clock safety net of every wait (the conditions themselves are on simulated time)."""
REAL_TIME_FACTOR = 1.0
"""The bench at wall-clock pace (the launch file's default): the run's length in simulated time
is then known in advance without depending on how fast this machine steps it."""
MAX_SIM_S = 600.0
"""The clock's final tick, far beyond the run: defect 3's SIGTERM ends it."""
WATCHDOG_S = 60.0
"""clock_timeout_s of the participants (wall) in this run."""
ACK_TIMEOUT_S = 8.0
"""ack_timeout_s of the clock (wall): defect 5's dead plant is dropped after this; well above
the stalls of a loaded CI machine (the clock does not count its own)."""
TERM_WITHIN_S = 2.0
"""SIGTERM of the whole running graph: every node exits 0 within this (issue 8)."""
TICK_NS = round(float(load_bench_config()["tick_period_s"]) * 1e9)
"""The bench's tick (config/bench.yaml)."""
BURST = 100
"""Setpoints per burst (defect 1)."""
SETPOINT0_PA = 20_000.0
"""First setpoint of the burst [Pa gauge]; setpoint k is SETPOINT0_PA + k (distinct values)."""
CALLS = 200
"""Calls per service in the burst (defect 2, as in the issue)."""
ANSWER_WITHIN_SIM_S = 2.0
"""Every call must be answered within this much simulated time of the burst."""
STATUS_LIMIT_BYTES = 1000
"""A /grasp/status message (serialized) must stay below this (defect 6)."""


class Bench:
    """The running bench, the test's plain node and what it saw."""

    def __init__(self, out: Path, launcher: Launcher, obs: Any, ctx: Any) -> None:
        self.out = out
        self.launcher = launcher
        self.obs = obs
        self.ctx = ctx
        self.status_sizes: list[tuple[int, int]] = []  # (sim ns, serialized bytes)
        self.burst: dict[str, Any] = {}
        self.stopped: dict[str, tuple[int | None, float]] | None = None
        """name -> (exit code, wall seconds from the SIGTERM) once defect 3 stopped the graph."""

    def stop_graph(self) -> dict[str, tuple[int | None, float]]:
        """SIGTERM to every running node at once (by PID), then wait: exit code and seconds to
        exit of each; once (defect 3 and defect 1 both need the stopped graph)."""
        if self.stopped is None:
            import signal
            import time

            self.obs.may_exit.update(self.launcher.procs)
            alive = {n: p for n, p in self.launcher.procs.items() if p.poll() is None}
            start = time.monotonic()
            for p in alive.values():
                p.send_signal(signal.SIGTERM)
            self.stopped = {}
            # poll them together: each one's own time to exit (a wait in turn gave every node
            # after a slow one that one's time)
            while len(self.stopped) < len(alive) and time.monotonic() - start < 30.0:
                for n, p in alive.items():
                    if n not in self.stopped and p.poll() is not None:
                        self.stopped[n] = (p.returncode, time.monotonic() - start)
                time.sleep(0.005)
            for n in alive:
                self.stopped.setdefault(n, (None, time.monotonic() - start))  # teardown kills
        return self.stopped


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory):
    """The E-Gripper bench, one process per node with the recorder, no autostart; the test's
    node sends defect 1's bursts right after tick 0 (so the replay window is short)."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Bool, Float64
    from test_kill import Observer

    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS

    out = tmp_path_factory.mktemp("issue8")
    names = [s.name for s in bench_processes(out, [], REAL_TIME_FACTOR, 1, record=True)]
    # the watchdogs at wall-clock pace (1 s ack, 3 s clock) would drop a node of a loaded CI
    # machine; this test is not about them (test_kill.py, test_watchdog.py are)
    overrides = {n: {"clock_timeout_s": WATCHDOG_S} for n in names if n != "sim_clock"}
    overrides["sim_clock"] = {"ack_timeout_s": ACK_TIMEOUT_S}
    specs = bench_processes(
        out,
        [],
        REAL_TIME_FACTOR,
        1,
        record=True,
        max_sim_time_s=MAX_SIM_S,
        overrides=overrides,
    )
    with Launcher(out / "logs") as launcher:
        ctx = Context()
        rclpy.init(context=ctx, domain_id=launcher.domain_id)
        node = rclpy.create_node("issue8_user", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        obs = Observer(ex, node, launcher)
        b = Bench(out, launcher, obs, ctx)

        def on_clock(msg: Clock) -> None:
            obs.sim_ns[0] = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec

        def on_diag(msg: DiagnosticArray) -> None:
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            for s in msg.status:
                level = s.level[0] if isinstance(s.level, bytes) else int(s.level)
                obs.diag.append(
                    (stamp, s.name, level, s.message, {v.key: v.value for v in s.values})
                )

        def on_status(msg: DiagnosticStatus) -> None:
            obs.status.append((msg.message, {v.key: v.value for v in msg.values}))

        def on_status_raw(data: bytes) -> None:
            b.status_sizes.append((obs.sim_ns[0], len(data)))

        node.create_subscription(Clock, "/clock", on_clock, 10)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, LOCKSTEP_QOS)
        node.create_subscription(DiagnosticStatus, "/grasp/status", on_status, LOCKSTEP_QOS)
        node.create_subscription(
            DiagnosticStatus, "/grasp/status", on_status_raw, LOCKSTEP_QOS, raw=True
        )
        # plain volatile publishers (reliable, volatile, the default QoS), deep enough that
        # DDS delivers the burst as a burst: with depth 10 the writer drops unacknowledged
        # samples and the repair spreads the rest over many ticks (52 of 100 applied, one a
        # tick, measured), which is no test of the per-tick policy
        setpoint = node.create_publisher(Float64, "/valves/p1/set_pressure", BURST)
        directional = node.create_publisher(Bool, "/valves/p1/directional", BURST + 1)
        try:
            for spec in specs:
                launcher.start(spec)
            obs.spin_until(
                lambda: (
                    setpoint.get_subscription_count() > 0
                    and directional.get_subscription_count() > 0
                ),
                "the valve bank subscribes to the command topics",
            )
            obs.spin_until(lambda: obs.sim_ns[0] > 0, "the first ticks")
            # defect 1: a burst of setpoints, then a burst of toggles ending in 'charge'
            b.burst["t0_ns"] = obs.sim_ns[0]
            for k in range(BURST):
                setpoint.publish(Float64(data=SETPOINT0_PA + k))
            for k in range(BURST + 1):
                directional.publish(Bool(data=k % 2 == 0))
            b.burst["sent_ns"] = obs.sim_ns[0]
            obs.run_sim(1.0)
            b.burst["t1_ns"] = obs.sim_ns[0]
            yield b
        finally:
            ex.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=ctx)
            launcher.stop_all()


def test_defect_6_oversized_command_gives_a_bounded_status(bench: Bench) -> None:
    """Defect 6: a 1 MB /grasp/command is rejected with a bounded echo: every /grasp/status
    message stays below 1 kB and the rejection is visible."""
    from std_msgs.msg import String

    obs = bench.obs
    pub = obs.node.create_publisher(String, "/grasp/command", 10)
    obs.spin_until(lambda: pub.get_subscription_count() > 0, "the controller subscribes")
    n_status = len(obs.status)
    sent_ns = obs.sim_ns[0]
    pub.publish(String(data="x" * 1_000_000))
    obs.run_sim(1.0)  # the status goes out on change and every 0.5 s
    after = [s for t, s in bench.status_sizes if t >= sent_ns]
    assert after, "no /grasp/status after the command"
    assert max(s for _, s in bench.status_sizes) < STATUS_LIMIT_BYTES, max(bench.status_sizes)
    texts = [m for m, _ in obs.status[n_status:]] + [d[3] for d in obs.diag if d[0] >= sent_ns]
    assert any("1000000" in t for t in texts), texts[-5:]  # the rejection names the length
    obs.node.destroy_publisher(pub)


def test_defect_2_every_service_call_of_a_burst_is_answered(bench: Bench) -> None:
    """Defect 2: 200 /gripper/set_closed + 200 /grasp/cancel calls sent at once (plain clients,
    a response queue deeper than the calls in flight): every call answered, a refusal with its
    reason."""
    from rclpy.qos import QoSProfile
    from std_srvs.srv import SetBool, Trigger

    obs = bench.obs
    deep = QoSProfile(depth=2 * CALLS)
    close = obs.node.create_client(SetBool, "/gripper/set_closed", qos_profile=deep)
    cancel = obs.node.create_client(Trigger, "/grasp/cancel", qos_profile=deep)
    obs.spin_until(lambda: close.service_is_ready() and cancel.service_is_ready(), "the services")
    futures = []
    for _ in range(CALLS):
        futures.append(close.call_async(SetBool.Request(data=True)))
        futures.append(cancel.call_async(Trigger.Request()))
    sent_ns = obs.sim_ns[0]
    deadline_ns = sent_ns + int(ANSWER_WITHIN_SIM_S * 1e9)
    obs.spin_until(
        lambda: all(f.done() for f in futures) or obs.sim_ns[0] >= deadline_ns,
        "the answers or the simulated deadline",
    )
    answered = sum(f.done() for f in futures)
    assert answered == len(futures), (
        f"{answered} of {len(futures)} calls answered within {ANSWER_WITHIN_SIM_S} s simulated"
    )
    for f in futures:
        r = f.result()
        assert r.success or r.message, r  # refused with its reason
    assert any(f.result().success for f in futures)
    obs.node.destroy_client(close)
    obs.node.destroy_client(cancel)


def test_defect_5_a_dead_plant_is_named_the_valves_vent_the_clock_goes_on(bench: Bench) -> None:
    """Defect 5: SIGKILL of the plant (a root of the same-tick chain) on the running bench. The
    clock names it on /diagnostics (ERROR, dropped) within ack_timeout_s of wall time and goes
    on; the valve bank vents every channel and says so; /grasp/status names the lost plant."""
    obs = bench.obs
    killed_at = obs.kill("egripper_plant")
    obs.spin_until(
        lambda: any("dropped" in d[3] for d in obs.named("sim_clock/egripper_plant")),
        "the plant named by sim_clock on /diagnostics",
    )
    drop = next(d for d in obs.named("sim_clock/egripper_plant") if "dropped" in d[3])
    assert drop[2] == 2, drop  # ERROR: a bench fault
    assert drop[4]["ack_timeout_s"] == f"{ACK_TIMEOUT_S:g}", drop
    assert drop[0] * 1e-9 >= killed_at
    obs.spin_until(
        lambda: any(
            d[1] == "valve_bank/safe_state" and "egripper_plant" in d[3] and "vented" in d[3]
            for d in obs.diag
        ),
        "the valve bank vents and says why",
    )
    obs.spin_until(
        lambda: any(kv.get("outcome") == "error" and "egripper_plant" in t for t, kv in obs.status),
        "/grasp/status names the plant",
    )
    obs.run_sim(0.3)  # the clock goes on without it


def test_defect_3_sigterm_of_the_running_graph_every_node_exits_0_within_2_s(
    bench: Bench,
) -> None:
    """Defect 3: SIGTERM to every node of the running bench at once (recorder included): each
    exits 0 within 2 s, and the recorder's bag is complete (mcap's indexed reader, rosbags)."""
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader as RosbagsReader

    stopped = bench.stop_graph()
    assert "recorder" in stopped and "sim_clock" in stopped, stopped
    bad = {n: c for n, c in stopped.items() if c[0] != 0 or c[1] > TERM_WITHIN_S}
    assert not bad, {n: (c, bench.launcher.log_tail(n, 1500)) for n, c in bad.items()}
    with open(bench.out / "bag" / "bag_0.mcap", "rb") as stream:
        indexed = sum(1 for _ in make_reader(stream).iter_messages())
    with RosbagsReader(bench.out / "bag") as reader:
        assert reader.message_count == indexed > 0


def _bag_rows(bag: Path) -> dict[str, list[tuple[int, Any]]]:
    """Every message of the bag by topic, read with rosbags: (log time ns, message)."""
    from rosbags.highlevel import AnyReader

    rows: dict[str, list[tuple[int, Any]]] = {}
    with AnyReader([bag]) as reader:
        for conn, t, raw in reader.messages():
            rows.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return rows


def test_defect_1_user_commands_in_the_bag_as_applied_and_replayable(bench: Bench) -> None:
    """Defect 1 (last: it ends the run and reads the bag). The bursts the fixture sent from
    plain volatile publishers are in the bag, only as applied: per tick at most one of them
    (latest wins), fewer than were sent, the burst's last value among them; stamped with the
    tick that applied them (the p1 chambers start filling there); and a replay of the bag's
    valve commands into a fresh (in-process) bench reproduces the joint states."""
    # the graph stopped by SIGTERM (defect 3) finishes the bag; the checks need the ticks to t1:
    # t1 is the /clock of the tick sent last, whose outputs may still be on their way when the
    # test runs alone (the recorder acknowledges a tick once it has its messages: two ticks on)
    if bench.stopped is None:
        bench.obs.spin_until(
            lambda: bench.obs.sim_ns[0] >= bench.burst["t1_ns"] + 2 * TICK_NS, "tick t1 recorded"
        )
    assert bench.stop_graph()["recorder"][0] == 0, bench.launcher.log_tail("recorder")
    rows = _bag_rows(bench.out / "bag")

    t0, t1 = bench.burst["t0_ns"], bench.burst["t1_ns"]
    applied = {}
    for topic, first_pa in (("/valves/p1/set_pressure", SETPOINT0_PA),):
        sent = {first_pa + k for k in range(BURST)}
        ours = [(t, m.data) for t, m in rows.get(topic, []) if m.data in sent]
        assert ours, f"none of the user's setpoints on {topic} is in the bag"
        stamps = [t for t, _ in ours]
        assert len(set(stamps)) == len(stamps), f"{topic}: more than one of the burst per tick"
        assert len(ours) < BURST, f"{topic}: all {len(ours)} of the burst recorded, not the applied"
        assert ours[-1][1] == first_pa + BURST - 1, f"{topic}: latest wins, the last is applied"
        assert [v for _, v in ours] == sorted(v for _, v in ours), f"{topic}: order sent"
        late = [t for t in stamps if not (t0 <= t <= t1 and t % TICK_NS == 0)]
        assert not late, (
            f"{topic}: {len(late)} of the {len(ours)} applied setpoints of a burst sent at "
            f"{t0 * 1e-9:.2f}-{bench.burst['sent_ns'] * 1e-9:.2f} s stamped outside "
            f"{t0 * 1e-9:.2f}-{t1 * 1e-9:.2f} s (up to {stamps[-1] * 1e-9:.2f} s): a backlog"
        )
        applied[topic] = stamps
    stamps = applied["/valves/p1/set_pressure"]
    toggles = [
        (t, m.data)
        for t, m in rows.get("/valves/p1/directional", [])
        if t0 <= t <= t1 and m.data is True
    ]
    assert toggles, "the user's 'charge' is not in the bag"

    # the stamp is the tick it takes effect from: the p1 chambers are at rest before
    first = min(min(stamps), min(t for t, _ in toggles))
    chamber = {t: np.array(m.data) for t, m in rows["/egripper/chamber_pressure"]}
    rest = chamber[0][0]  # chamber 0 is on channel p1 (config/bench.yaml chamber_channels)
    assert all(chamber[t][0] == rest for t in chamber if t < first - TICK_NS)
    last = max(t for t in chamber if t <= t1)  # the ground truth is sampled at 25 Hz
    assert chamber[last][0] > rest + 5_000.0, (
        "the user's setpoint did not fill the p1 chambers: directional in the bag "
        f"{[(t, m.data) for t, m in rows.get('/valves/p1/directional', [])][-6:]}, setpoints "
        f"{[(t, m.data) for t, m in rows.get('/valves/p1/set_pressure', [])][-4:]}, t1={t1}"
    )

    # the replay: the bag's valve and rig commands (the controller's and the applied users')
    from soft_gripper_ros.nodes.codecs import CODECS
    from soft_gripper_ros.sim.inprocess import Bench as PureBench
    from soft_gripper_ros.sim.lockstep.graph import Graph
    from soft_gripper_ros.sim.participants.replay import Replay

    pure = PureBench(seed=1)
    ports = {p.topic: p for p in pure.controller.outputs()}
    commands = [
        (t, topic, CODECS[ports[topic].kind].decode(m))
        for topic, msgs in rows.items()
        if topic in ports and topic.startswith(("/valves/", "/rig/"))
        for t, m in msgs
    ]
    joints = {t: m for t, m in rows["/egripper/joint_states"]}
    replay = Replay(commands, [ports[t] for t in sorted({c[1] for c in commands})])
    graph = Graph([pure.valves, pure.plant, pure.sensors, replay], TICK_NS)
    worst = 0.0
    moved = 0.0
    for k in range(t1 // TICK_NS + 1):
        graph.step()
        got = pure.plant.last_outputs.segment_angle_rad.reshape(-1)
        want = np.array(joints[k * TICK_NS].position)
        worst = max(worst, float(np.max(np.abs(got - want))))
        moved = max(moved, float(np.max(np.abs(got))))
    assert worst <= 1e-9, f"replay differs by {worst:.3g} rad"
    assert moved > 0.01, "the replayed commands did not move the fingers"
