"""Speed of the bench as a whole: in process, one ROS process, one process per node, wall clock.

Each function runs the bench once and returns its figures; ``soft-gripper benchmark`` prints
them. Simulated-time rates come from the run itself (``sim_clock``'s ``summary_file``: ticks and
wall time from tick 0 to the final tick), so process start-up is not counted in a rate, only in
``demo_wall_s``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

DEMO_SEQUENCES = ["response_time_test", "sphere_grasp_load_test"]


def bench_rtf(sequences: list[str] | None = None, max_sim_time_s: float = 600.0) -> dict:
    """In-process bench (no ROS graph) on the demo sequences: simulated s per wall s."""
    from soft_gripper_ros.sim.inprocess import Bench

    bench = Bench(autostart=sequences or DEMO_SEQUENCES)
    t0 = time.perf_counter()
    res = bench.run(max_sim_time_s=max_sim_time_s)
    wall = time.perf_counter() - t0
    return {
        "bench_rtf": res.sim_time_s / wall,
        "bench_sim_time_s": res.sim_time_s,
        "bench_wall_s": wall,
    }


def dea_bench_rtf(max_sim_time_s: float = 600.0) -> dict:
    """In-process DEA bench (no ROS graph) on its demo sequences: simulated s per wall s."""
    from soft_gripper_ros.sim.gripper_bench import GripperBench
    from soft_gripper_ros.sim.participants.grippers import BuildOptions, gripper

    spec = gripper("dea")
    bench = GripperBench("dea", options=BuildOptions(autostart=spec.default_sequences))
    t0 = time.perf_counter()
    res = bench.run(max_sim_time_s=max_sim_time_s)
    wall = time.perf_counter() - t0
    return {"dea_bench_rtf": res.sim_time_s / wall, "dea_bench_sim_time_s": res.sim_time_s}


def _proc_cpu_s(pid: int) -> float:
    """utime + stime of a live process and its waited-for children [s] (Linux /proc)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    ticks = os.sysconf("SC_CLK_TCK")
    return sum(int(fields[i]) for i in (11, 12, 13, 14)) / ticks


def loop_run(
    one_process: bool,
    sequences: list[str] | None,
    max_sim_time_s: float,
    real_time_factor: float = 0.0,
    record: bool = True,
    timeout_s: float = 900.0,
    gripper_name: str = "egripper",
) -> dict[str, Any]:
    """Run the ROS bench (lockstep) and measure it.

    :returns: ``rtf`` (simulated s per wall s from tick 0 to the final tick), ``sim_time_s``,
        ``wall_s``, ``cpu_cores`` (CPU seconds of every bench process over that window / wall),
        ``cpu_ms_per_tick`` (per process name: its CPU over that window per tick),
        ``published`` and ``recorded`` message counts per recorded topic, ``lost`` (published
        minus recorded over the recorded topics).
    """
    from soft_gripper_ros.demo import bench_processes, clock_process
    from soft_gripper_ros.sim.launcher import Launcher

    with tempfile.TemporaryDirectory(prefix="sg_bench_") as tmp:
        out = Path(tmp)
        summary = out / "clock_summary.json"
        specs = bench_processes(
            out,
            sequences or [],
            real_time_factor,
            1,
            record=record,
            max_sim_time_s=max_sim_time_s,
            overrides={"sim_clock": {"summary_file": str(summary)}},
            one_process=one_process,
            gripper_name=gripper_name,
        )
        clock = clock_process(specs)
        cpu0: dict[int, float] = {}
        names: dict[int, str] = {}
        ready_wall: float | None = None
        with Launcher(out / "logs") as launcher:
            for spec in specs:
                launcher.start(spec)
            deadline = time.monotonic() + timeout_s
            log = out / "logs" / f"{clock}.log"
            while True:
                exited = launcher.poll_failures()
                if clock in exited:
                    break
                bad = {n: c for n, c in exited.items() if n != clock}
                if bad or time.monotonic() > deadline:
                    name = next(iter(bad), clock)
                    raise RuntimeError(
                        f"bench run failed ({bad or 'timeout'}):\n{launcher.log_tail(name)}"
                    )
                if (
                    ready_wall is None
                    and log.exists()
                    and b"all participants ready" in (log.read_bytes())
                ):
                    ready_wall = time.monotonic()
                    cpu0 = {p.pid: _proc_cpu_s(p.pid) for p in launcher.procs.values()}
                    names = {p.pid: n for n, p in launcher.procs.items()}
                # CPU of every process just before the clock's exit (sampled while alive)
                cpu_last = {p.pid: _proc_cpu_s(p.pid) for p in launcher.procs.values()}
                time.sleep(0.05)
            end_wall = time.monotonic()
            launcher.stop_all()
        data = json.loads(summary.read_text())
        cpu = sum(cpu_last.get(pid, 0.0) - c for pid, c in cpu0.items())
        ticks = max(1, int(data["last_tick"]))  # ticks 1..last stepped (tick 0: dt = 0)
        window = end_wall - (ready_wall or end_wall)
        result: dict[str, Any] = {
            "rtf": data["sim_time_s"] / data["wall_s_from_tick0"],
            "sim_time_s": data["sim_time_s"],
            "wall_s": data["wall_s_from_tick0"],
            "cpu_cores": cpu / window if window > 0 else float("nan"),
            "cpu_ms_per_tick": {
                names.get(pid, str(pid)): 1e3 * (cpu_last.get(pid, c) - c) / ticks
                for pid, c in cpu0.items()
            },
        }
        if record:
            from soft_gripper_ros.bag.reader import BagReader

            recorded: dict[str, int] = {}
            with BagReader(out / "bag") as reader:
                for m in reader.messages():
                    recorded[m.topic] = recorded.get(m.topic, 0) + 1
            published = {t: n for t, n in data["published"].items() if not t.startswith("/_")}
            result["published"] = published
            result["recorded"] = recorded
            result["lost"] = sum(max(0, n - recorded.get(t, 0)) for t, n in published.items())
        return result


FLOOR_RUNS: dict[str, tuple[str, str]] = {
    "multi": ("multi_process", "ros_floor_rtf"),
    "minimal": ("multi_process_minimal", "ros_floor_minimal_rtf"),
    "barrier": ("multi_process_barrier", "ros_floor_barrier_rtf"),
    "paced": ("multi_process_paced", "ros_floor_paced_cores"),
    "minimal_paced": ("multi_process_minimal_paced", "ros_floor_minimal_paced_cores"),
    "barrier_paced": ("multi_process_barrier_paced", "ros_floor_barrier_paced_cores"),
}
"""The runs of ``bench/bench_ros_floor.py`` the benchmark makes (mode -> its JSON key, the
figure): the bench's own messages with no physics and no logic (``multi``), the leanest message
set of any bench that keeps the README's instruments and a 100 Hz controller (``minimal``: the
instrument samples, the joint states, the controller's commands and outcome, the valve -> plant
-> instrument couplings; no fault injector, no 3-D view), and the lockstep alone (``barrier``:
every process takes the tick and acks, no data); each as fast as possible (an RTF) and paced at
real time (cores)."""


def ros_floor(tiny: bool = False, ticks: int = 1000, paced_s: float = 10.0) -> dict[str, Any]:
    """What rclpy + Fast DDS allow on this machine in the minutes of the bench's own ROS
    figures: ``bench/bench_ros_floor.py`` (a source checkout's script) with :data:`FLOOR_RUNS`.

    Compare ``ros_floor*_rtf`` with ``loop_rtf_multiprocess`` and ``ros_floor*_paced_cores``
    with ``wallclock_cpu_cores``: where even the ``minimal`` floor misses a target, no design
    with one process per node and one standard message per instrument sample reaches it on
    the machine as it runs now.

    :returns: the figures of :data:`FLOOR_RUNS` and ``ros_floor_detail`` (per run: RTF, cores,
        CPU ms per tick, data messages published and taken per tick, participants).
    :raises FileNotFoundError: outside a source checkout (the script is not installed).
    """
    from soft_gripper_ros.paths import _source_root

    root = _source_root()
    script = None if root is None else root / "bench" / "bench_ros_floor.py"
    if script is None or not script.is_file():
        raise FileNotFoundError("bench/bench_ros_floor.py: the ROS floor needs a source checkout")
    with tempfile.TemporaryDirectory(prefix="sg_floor_") as tmp:
        out = Path(tmp) / "floor.json"
        cmd = [
            sys.executable,
            str(script),
            "--modes",
            ",".join(FLOOR_RUNS),
            "--no-clock-subscribers",
            "--ticks",
            str(ticks),
            "--paced-s",
            str(paced_s),
            "--json",
            str(out),
        ]
        if tiny:
            cmd.append("--tiny")
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)
        if proc.returncode != 0:
            raise RuntimeError(
                f"bench/bench_ros_floor.py exited {proc.returncode}: {proc.stdout[-400:]}"
                f"{proc.stderr[-800:]}"
            )
        data = json.loads(out.read_text())
    res: dict[str, Any] = {}
    detail: dict[str, Any] = {}
    for mode, (key, figure) in FLOOR_RUNS.items():
        run = data[key]
        res[figure] = run["cores"] if mode.endswith("paced") else run["rtf"]
        detail[mode] = {
            k: run[k]
            for k in (
                "rtf",
                "cores",
                "cpu_ms_per_tick_total",
                "data_published_per_tick",
                "data_taken_per_tick",
                "participants",
                "late_ticks",
            )
            if k in run
        }
    res["ros_floor_detail"] = detail
    return res


def demo_wall_s(timeout_s: float = 900.0, extra: list[str] | None = None) -> dict:
    """Wall time of the README's demo (both sequences, every node its own process)."""
    with tempfile.TemporaryDirectory(prefix="sg_demo_") as tmp:
        exe = Path(sys.executable).with_name("soft-gripper")
        cmd = [str(exe) if exe.exists() else "soft-gripper", "demo", "--out", tmp, *(extra or [])]
        t0 = time.monotonic()
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        wall = time.monotonic() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"demo failed ({proc.returncode}):\n{proc.stdout[-3000:]}")
        return {"demo_wall_s": wall}


def recorder_offline(count: int = 100_000) -> dict:
    """The recorder core writing already-serialized CDR (zstd chunks, as the demo)."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import FluidPressure

    from soft_gripper_ros.bag.recorder import RecorderCore

    msg = FluidPressure(fluid_pressure=151325.0, variance=4.0)
    msg.header.frame_id = "p1_line"
    payload = serialize_message(msg)
    topics = [f"/sensors/pressure/p{k}" for k in range(1, 4)]
    with tempfile.TemporaryDirectory(prefix="sg_rec_") as tmp:
        core = RecorderCore.create(Path(tmp) / "bag", compression="zstd")
        for t in topics:
            core.add_topic(t, "sensor_msgs/msg/FluidPressure", [])
        t0 = time.perf_counter()
        for k in range(count):
            core.record(topics[k % 3], payload, 1_000_000 * k)
        core.finish()
        wall = time.perf_counter() - t0
    return {"recorder_offline_msgs_per_s": count / wall}
