"""The real console scripts, each in its own process: determinism, clean stops, bad config."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest

from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.demo import bench_processes, bench_topics, clock_process
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.launcher import Launcher, resolve_executable

pytestmark = pytest.mark.multiprocess

TICKS = 60
TICK_S = float(load_bench_config()["tick_period_s"])
ROOT = Path(__file__).resolve().parents[1]


def _run_bench(
    out: Path, seed: int = 1, sequences=("close",), one_process: bool = False
) -> dict[str, int | None]:
    """Run the bench until the clock's max_sim_time_s (the clock then exits 0), stop the rest."""
    specs = bench_processes(
        out,
        list(sequences),
        0.0,
        seed,
        record=True,
        max_sim_time_s=TICKS * TICK_S,
        one_process=one_process,
    )
    clock = clock_process(specs)
    with Launcher(out / "logs") as launcher:
        for spec in specs:
            launcher.start(spec)
        deadline = time.monotonic() + 240.0
        try:
            while time.monotonic() < deadline:
                exited = launcher.poll_failures()
                if exited.get(clock) == 0:
                    break
                assert not exited, {n: launcher.log_tail(n) for n in exited}
                time.sleep(0.2)
            else:
                pytest.fail("bench did not reach max_sim_time_s in 240 s")
        finally:
            codes = {clock: launcher.stop(clock)}
            if "recorder" in launcher.procs:
                codes["recorder"] = launcher.stop("recorder")
            codes.update(launcher.stop_all())
    return codes


def _messages(bag: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    with BagReader(bag) as reader:
        for m in reader.decoded_messages(decoder="rclpy"):
            out.setdefault(m.topic, []).append((m.log_time_ns, m.message))
    return out


def test_same_seed_same_bag_message_for_message_in_every_mode(tmp_path: Path) -> None:
    """One process per node twice, and all nodes in one process: the same bag, ending at the
    same simulated time (the clock's final tick, not a wall-clock stop)."""
    codes_a = _run_bench(tmp_path / "a")
    codes_b = _run_bench(tmp_path / "b")
    codes_c = _run_bench(tmp_path / "c", one_process=True)
    assert all(c == 0 for c in codes_a.values()), codes_a
    assert all(c == 0 for c in codes_b.values()), codes_b
    assert all(c == 0 for c in codes_c.values()), codes_c
    a, b = _messages(tmp_path / "a" / "bag"), _messages(tmp_path / "b" / "bag")
    c = _messages(tmp_path / "c" / "bag")
    assert set(a) == set(b) == set(c)
    per_tick = {t for t in bench_topics() if t.startswith(("/egripper/", "/sensors/"))}
    assert per_tick <= set(a), sorted(per_tick - set(a))
    assert "/valves/p1/set_pressure" in a and "/grasp/status" in a
    for other in (b, c):
        for topic in a:
            assert len(a[topic]) == len(other[topic]), topic
            for (ta, ma), (tb, mb) in zip(a[topic], other[topic], strict=True):
                assert ta == tb, topic
                assert ma == mb, (topic, ta)
    # the run ends where the controller asked (the 'close' sequence done, before TICKS): one
    # joint state per tick up to that tick, in every run (compared above)
    last = max(t for msgs in a.values() for t, _ in msgs)
    assert 0 < last <= round(TICKS * TICK_S * 1e9)
    assert len(a["/egripper/joint_states"]) == round(last / (TICK_S * 1e9)) + 1


def test_invalid_parameter_exits_2_with_name_value_range(tmp_path: Path) -> None:
    bad = ROOT / "test" / "resources" / "invalid_nodes.yaml"
    cmd = resolve_executable("sim_clock") + ["--ros-args", "--params-file", str(bad)]
    env = Launcher(tmp_path).env
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "tick_period_s" in proc.stderr and "-0.5" in proc.stderr
    assert "1e-05" in proc.stderr or "[1e-05, 0.1]" in proc.stderr


def test_invalid_bench_config_names_the_field(tmp_path: Path) -> None:
    bad = ROOT / "test" / "resources" / "invalid_bench.yaml"
    cmd = resolve_executable("valve_bank") + ["--ros-args", "-p", f"bench_config:={bad}"]
    env = Launcher(tmp_path).env
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "supply_pressure_gauge_pa" in proc.stderr, proc.stderr
    assert "-200000" in proc.stderr or "-2e+05" in proc.stderr, proc.stderr


def test_user_grasp_command_runs_a_sequence_at_wall_clock_pace(tmp_path: Path) -> None:
    """A user's ``/grasp/command`` (not a lockstep participant) starts a sequence; an unknown
    name is rejected with the known names; real_time_factor 1.0 paces the clock."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import String

    specs = bench_processes(tmp_path, [], 1.0, 1, record=False)
    with Launcher(tmp_path / "logs") as launcher:
        for spec in specs:
            launcher.start(spec)
        from soft_gripper_ros.sim.domain import init_context

        ctx, _ = init_context(launcher.domain_id, context=Context())
        node = rclpy.create_node("user", context=ctx)
        statuses: list[dict[str, str]] = []
        messages: list[str] = []

        def on_status(msg: DiagnosticStatus) -> None:
            statuses.append({kv.key: kv.value for kv in msg.values})
            messages.append(msg.message)

        node.create_subscription(DiagnosticStatus, "/grasp/status", on_status, 100)
        pub = node.create_publisher(String, "/grasp/command", 10)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)

        def spin_until(pred, timeout_s: float) -> bool:
            end = time.monotonic() + timeout_s
            while time.monotonic() < end and not pred():
                ex.spin_once(timeout_sec=0.05)
                assert not launcher.poll_failures(), launcher.poll_failures()
            return pred()

        try:
            assert spin_until(lambda: bool(statuses) and pub.get_subscription_count() > 0, 120)
            wall0, sim0 = time.monotonic(), float(statuses[-1]["time_s"])
            pub.publish(String(data="squeeze_harder"))
            assert spin_until(lambda: any("unknown command" in m for m in messages), 60)
            assert any("known sequences are" in m for m in messages)
            pub.publish(String(data="close"))
            assert spin_until(
                lambda: (
                    statuses[-1].get("sequence") == "close"
                    and statuses[-1].get("phase") in ("running", "succeeded")
                ),
                60,
            )
            assert spin_until(lambda: float(statuses[-1]["time_s"]) >= sim0 + 1.0, 60)
            wall = time.monotonic() - wall0
            sim = float(statuses[-1]["time_s"]) - sim0
            # paced: never faster than the wall clock (it may be slower on a loaded machine)
            assert sim <= wall * 1.05 + 0.5, (sim, wall)
        finally:
            ex.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=ctx)
