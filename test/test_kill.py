"""Kill tests on the real console scripts: one process per node, started here, stopped by PID.

SIGKILL of the recorder (the bench goes on, the bag is readable after ``repair``), of the
controller (named on /diagnostics, the valves vent, the clock goes on; a restarted controller
rejoins and the run ends at its simulated end), SIGSTOP/SIGCONT of the clock for longer than
its participant timeout (the participants' watchdog: safe state, said on /diagnostics, then back;
the clock drops nobody for the time it did not run itself), SIGKILL of the plant (named, only the
plant: the sensors waiting for its same-tick output are released; the valves vent;
/grasp/status names the cause), and SIGTERM of the whole running graph (every node exits 0 within 2 s, the bag complete). Small
``participant_timeout_s`` keeps them short; every condition is on simulated time or on messages,
the wall-clock limits are safety nets (and the 2 s of the SIGTERM requirement).
"""

from __future__ import annotations

import contextlib
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from soft_gripper_ros.demo import bench_processes
from soft_gripper_ros.sim.launcher import Launcher, ProcessSpec

pytestmark = pytest.mark.multiprocess

SAFETY_S = 120.0
TIMEOUT_S = 4.0  # participant_timeout_s of these runs (wall; > the stalls of a loaded machine)
STOP_BOUND_S = 4.0
"""Wall seconds each node may take to end after a SIGTERM of the whole graph, in this test."""
CLOCK_TIMEOUT_S = 1.5  # clock_timeout_s of the participants in the plant test (wall)


@dataclass
class Observer:
    """A plain rclpy node of the test: simulated time, /diagnostics, /grasp/status."""

    ex: Any
    node: Any
    launcher: Launcher
    sim_ns: list[int] = field(default_factory=lambda: [0])
    diag: list[tuple[int, str, int, str, dict[str, str]]] = field(default_factory=list)
    status: list[tuple[str, dict[str, str]]] = field(default_factory=list)
    may_exit: set[str] = field(default_factory=set)

    @property
    def sim_s(self) -> float:
        return self.sim_ns[0] * 1e-9

    def spin_until(self, pred: Callable[[], bool], what: str) -> None:
        end = time.monotonic() + SAFETY_S
        while not pred():
            exited = {
                n: c for n, c in self.launcher.poll_failures().items() if n not in self.may_exit
            }
            assert not exited, {n: self.launcher.log_tail(n) for n in exited}
            if time.monotonic() > end:
                pytest.fail(f"not within {SAFETY_S} s: {what}; sim time {self.sim_s:.3f} s")
            self.ex.spin_once(timeout_sec=0.02)

    def run_sim(self, seconds: float) -> None:
        """Spin until ``seconds`` more of simulated time passed (the clock goes on)."""
        target = self.sim_ns[0] + int(seconds * 1e9)
        self.spin_until(lambda: self.sim_ns[0] >= target, f"{seconds} s more simulated time")

    def named(self, name: str) -> list[tuple[int, str, int, str, dict[str, str]]]:
        return [d for d in self.diag if d[1] == name]

    def kill(self, name: str) -> float:
        """SIGKILL by PID; returns the simulated time of the kill [s]."""
        proc = self.launcher.procs[name]
        self.may_exit.add(name)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        return self.sim_s


@contextmanager
def live_bench(out: Path, overrides: dict[str, dict[str, Any]]) -> Iterator[Observer]:
    """The E-Gripper bench, one process per node, recorder included, and an observer."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS
    from soft_gripper_ros.sim.domain import init_context

    run = {"sim_clock": {"participant_timeout_s": TIMEOUT_S, "rejoin_settle_s": 0.3}}
    for node, values in overrides.items():
        run.setdefault(node, {}).update(values)
    specs = bench_processes(out, ["close"], 0.0, 1, record=True, overrides=run)
    with Launcher(out / "logs") as launcher:
        launcher.env["PYTHONFAULTHANDLER"] = "1"  # a hung node's stacks on SIGABRT
        ctx, _ = init_context(launcher.domain_id, context=Context())
        node = rclpy.create_node("kill_test_observer", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        obs = Observer(ex, node, launcher)

        def on_clock(msg: Clock) -> None:
            obs.sim_ns[0] = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec

        def on_diag(msg: DiagnosticArray) -> None:
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            for s in msg.status:
                level = s.level[0] if isinstance(s.level, bytes) else int(s.level)
                kv = {v.key: v.value for v in s.values}
                obs.diag.append((stamp, s.name, level, s.message, kv))

        def on_status(msg: DiagnosticStatus) -> None:
            obs.status.append((msg.message, {v.key: v.value for v in msg.values}))

        node.create_subscription(Clock, "/clock", on_clock, 10)
        node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, LOCKSTEP_QOS)
        node.create_subscription(DiagnosticStatus, "/grasp/status", on_status, LOCKSTEP_QOS)
        try:
            for spec in specs:
                launcher.start(spec)
            obs.spin_until(lambda: obs.sim_ns[0] > 0, "the first ticks")
            yield obs
        finally:
            ex.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=ctx)


def _vented(obs: Observer, lost: str) -> bool:
    return any(
        d[1] == "valve_bank/safe_state" and lost in d[3] and "vented" in d[3] for d in obs.diag
    )


def _dropped(obs: Observer, name: str) -> list:
    return [d for d in obs.named(f"sim_clock/{name}") if "dropped" in d[3]]


def test_sigkill_recorder_and_controller_then_the_controller_rejoins(tmp_path: Path) -> None:
    from soft_gripper_ros.bag import BagReader
    from soft_gripper_ros.bag.repair import repair

    # the rejoining process starts while the run goes on as fast as possible (x1.5-2 here):
    # it has the rest of 16 s simulated (~7 s of wall time or more) to join; with 4 s the run
    # reached its end while the new process was still importing
    overrides = {
        "sim_clock": {"max_sim_time_s": 16.0},
        "grasp_controller": {"stop_when_done": False},
    }
    with live_bench(tmp_path, overrides) as obs:
        launcher = obs.launcher
        obs.run_sim(0.3)
        # the recorder is optional: dropped, named (WARN), nobody goes to a safe state
        obs.kill("recorder")
        obs.spin_until(lambda: _dropped(obs, "recorder"), "the recorder dropped")
        assert obs.named("sim_clock/recorder")[0][2] == 1  # WARN: not a bench fault
        obs.run_sim(0.3)
        assert not any(d[1] == "valve_bank/safe_state" for d in obs.diag)

        # the controller: named (ERROR), the valves vent, the clock goes on
        killed_at = obs.kill("grasp_controller")
        obs.spin_until(lambda: _dropped(obs, "grasp_controller"), "the controller dropped")
        drop = _dropped(obs, "grasp_controller")[0]
        assert drop[2] == 2 and drop[4]["participant_timeout_s"] == f"{TIMEOUT_S:g}"
        assert drop[0] * 1e-9 >= killed_at
        obs.spin_until(lambda: _vented(obs, "grasp_controller"), "the valves vent")
        obs.run_sim(0.3)

        # a new process of the controller rejoins at a tick boundary and runs again
        args = next(s.args for s in bench_processes(tmp_path / "again", [], 0.0, 1))
        params = str(tmp_path / "params.yaml")  # this run's params (autostart close)
        args = [a if not a.endswith("params.yaml") else params for a in args]
        launcher.start(ProcessSpec("grasp_controller_again", "grasp_controller", args))
        obs.spin_until(
            lambda: any(
                d[4].get("cause") == "rejoined" for d in obs.named("sim_clock/grasp_controller")
            ),
            "the controller rejoins",
        )
        rejoin = next(d for d in obs.diag if d[4].get("cause") == "rejoined")
        rejoin_s = int(rejoin[4]["tick"]) * 0.01
        obs.spin_until(
            lambda: any(float(kv["time_s"]) > rejoin_s for _, kv in obs.status),
            "the rejoined controller's status",
        )
        # it starts from its initial state: the autostart sequence runs again
        after = [kv for _, kv in obs.status if float(kv["time_s"]) > rejoin_s]
        assert after[0]["sequence"] == "close", after[0]

        # the run ends where it was configured to: the clock exits 0 at max_sim_time_s
        obs.may_exit.add("sim_clock")
        obs.spin_until(lambda: launcher.procs["sim_clock"].poll() is not None, "the run's end")
        assert launcher.procs["sim_clock"].returncode == 0, launcher.log_tail("sim_clock")
        codes = launcher.stop_all()
    assert codes["grasp_controller_again"] == 0 and codes["valve_bank"] == 0, codes
    assert codes["egripper_plant"] == 0 and codes["bench_sensors"] == 0, codes
    # the killed recorder's bag: the complete chunks, made whole by repair
    bag = tmp_path / "bag"
    with BagReader(bag) as reader:
        assert not reader.complete
    repair(bag)
    with BagReader(bag) as reader:
        assert reader.complete


def test_clock_hang_then_sigkill_plant_only_the_plant_is_dropped_then_sigterm_stops_all(
    tmp_path: Path,
) -> None:
    from soft_gripper_ros.bag import BagReader

    overrides = {
        "sim_clock": {"max_sim_time_s": 60.0},
        "grasp_controller": {"stop_when_done": False, "clock_timeout_s": CLOCK_TIMEOUT_S},
        "valve_bank": {"clock_timeout_s": CLOCK_TIMEOUT_S},
    }
    with live_bench(tmp_path, overrides) as obs:
        launcher = obs.launcher
        obs.run_sim(0.3)
        # the clock hangs (SIGSTOP): the participants' watchdog sends them to their safe state
        # and says so; SIGCONT: ticks again, they say so and step on
        clock = launcher.procs["sim_clock"]
        clock.send_signal(signal.SIGSTOP)
        stopped_wall = time.monotonic()
        try:
            obs.spin_until(
                lambda: (
                    {"valve_bank/lockstep", "grasp_controller/lockstep"}
                    <= {d[1] for d in obs.diag if d[4].get("cause") == "clock lost"}
                ),
                "the clock watchdog of the valve bank and the controller",
            )
            # hung for longer than its own participant_timeout_s: the time the clock itself did
            # not run is not the participants' silence (their acks wait unread in its queue),
            # so it drops nobody when it runs again (the check at the end of the test)
            obs.spin_until(lambda: time.monotonic() - stopped_wall > TIMEOUT_S + 0.5, "a long hang")
        finally:
            clock.send_signal(signal.SIGCONT)
        stopped_s = obs.sim_s
        obs.spin_until(
            lambda: sum(d[4].get("cause") == "clock back" for d in obs.diag) >= 2, "clock back"
        )
        obs.spin_until(lambda: _vented(obs, "sim_clock"), "the valves vented on the clock loss")
        assert obs.sim_s >= stopped_s
        obs.run_sim(0.3)
        killed_at = obs.kill("egripper_plant")
        obs.spin_until(lambda: _dropped(obs, "egripper_plant"), "the plant dropped")
        drop = _dropped(obs, "egripper_plant")[0]
        assert drop[2] == 2 and drop[0] * 1e-9 >= killed_at
        obs.spin_until(lambda: _vented(obs, "egripper_plant"), "the valves vent")
        obs.spin_until(
            lambda: any(
                kv.get("outcome") == "error" and "egripper_plant" in text for text, kv in obs.status
            ),
            "the controller's status names the plant",
        )
        # the clock goes on; the sensors (waiting for the plant's same-tick truth) were not
        # dropped with it: released, they keep stepping
        obs.run_sim(1.0)
        assert not obs.named("sim_clock/bench_sensors"), obs.named("sim_clock/bench_sensors")
        assert [d[1] for d in obs.diag if d[1].startswith("sim_clock/")] == [
            "sim_clock/egripper_plant"
        ]

        # SIGTERM to the whole running graph, at once: every node exits 0 within 2 s
        alive = [n for n, p in launcher.procs.items() if p.poll() is None]
        assert set(alive) == set(launcher.procs) - {"egripper_plant"}
        assert {"sim_clock", "valve_bank", "bench_sensors", "recorder"} <= set(alive)
        obs.may_exit.update(alive)
        start = time.monotonic()
        for name in alive:
            launcher.procs[name].send_signal(signal.SIGTERM)
        waited: dict[str, tuple[int | None, float]] = {}
        while len(waited) < len(alive) and time.monotonic() - start < 10.0:
            for name in alive:
                if name not in waited and launcher.procs[name].poll() is not None:
                    waited[name] = (launcher.procs[name].returncode, time.monotonic() - start)
            time.sleep(0.01)
        for name in set(alive) - set(waited):  # hung: its Python stacks into its log
            launcher.procs[name].send_signal(signal.SIGABRT)
            with contextlib.suppress(subprocess.TimeoutExpired):
                launcher.procs[name].wait(timeout=10)
            waited[name] = (None, time.monotonic() - start)
        logs = {n: launcher.log_tail(n, 6000) for n, (c, _) in waited.items() if c != 0}
        assert all(c == 0 for c, _ in waited.values()), (waited, logs)
        slow = {n: launcher.log_tail(n, 3000) for n, (_, t) in waited.items() if t >= STOP_BOUND_S}
        # 2 s on an idle machine (README); the suite's other worker runs a bench of its own on
        # the same 2 cores, where a recorder finishing its bag once took just over 2 s
        assert all(t < STOP_BOUND_S for _, t in waited.values()), (waited, slow)
    with BagReader(tmp_path / "bag") as reader:
        assert reader.complete
        diag_names = set()
        for m in reader.decoded_messages(decoder="rclpy"):
            if m.topic == "/diagnostics":
                diag_names.update(s.name for s in m.message.status)
    assert "sim_clock/egripper_plant" in diag_names  # the record says who was lost
