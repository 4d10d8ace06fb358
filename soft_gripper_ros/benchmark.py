"""``soft-gripper benchmark [--json FILE] [--tiny] [--only KEY ...]``: how fast the bench is.

Measures in one invocation, prints a table with the target of each figure and the machine
(CPU, cores, load, versions), and with ``--json`` writes one object with every key. Figures, not
pass/fail tests: the machines are shared and noisy (docs/PERFORMANCE.md says how to read them).
``--tiny`` runs every measurement with tiny sizes (a smoke test of the command itself).

Keys: ``plant_rtf_9ch``, ``plant_angle_error_rad``, ``plant_speedup_vs_lsoda``,
``plant_rtf_90ch`` (the plant alone, :mod:`soft_gripper_ros.perf.plant`); ``bench_rtf`` (in
process, no ROS); ``loop_rtf_one_process`` (every node a ROS node in one process, lockstep, as
fast as possible); ``loop_rtf_multiprocess`` (every node its own process, with the recorder);
``wallclock_rtf`` and ``wallclock_cpu_cores`` (every node its own process at real_time_factor
1.0); ``wallclock_rtf_one_process`` and ``wallclock_cpu_cores_one_process`` (the same run
with the bench in one process, ``bench_all``'s graph mode: the real-time path; not an issue-6
key, the same targets); ``demo_wall_s`` (the README's demo); ``recorder_offline_msgs_per_s``;
``recorder_lost_messages`` (published minus recorded, every recorded topic, multi-process run);
``dea_bench_rtf`` and ``dea_loop_rtf_multiprocess``: the same targets for the DEA bench;
``varstiff_bench_rtf`` and ``varstiff_loop_rtf_multiprocess``: for the variable-stiffness bench
(its default sequences in process; ``stiffen_and_hold``, every node its own process);
``cavity_bench_rtf`` and ``cavity_loop_rtf_multiprocess``: for the inclined-cavity bench
(``pressure_sweep``). ``ros_floor*`` (:data:`FLOORS`, no targets): what rclpy + Fast DDS allow
in the same minutes, beside the ROS keys they bound (the machine's speed swings ~2x between
stretches: a ROS figure is read against the floor of its own run).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Any

TARGETS: dict[str, tuple[str, float, str]] = {
    "plant_rtf_9ch": (">=", 200.0, "x real time"),
    "plant_angle_error_rad": ("<=", 1e-3, "rad"),
    "plant_speedup_vs_lsoda": (">=", 100.0, "x"),
    "plant_rtf_90ch": (">=", 20.0, "x real time"),
    "bench_rtf": (">=", 50.0, "x real time"),
    "loop_rtf_one_process": (">=", 10.0, "x real time"),
    "loop_rtf_multiprocess": (">=", 3.0, "x real time"),
    "wallclock_rtf": ("~", 1.0, "+-0.02"),
    "wallclock_cpu_cores": ("<=", 1.0, "cores"),
    "wallclock_rtf_one_process": ("~", 1.0, "+-0.02"),
    "wallclock_cpu_cores_one_process": ("<=", 1.0, "cores"),
    "demo_wall_s": ("<=", 30.0, "s"),
    "recorder_offline_msgs_per_s": (">=", 100_000.0, "msg/s"),
    "recorder_lost_messages": ("<=", 0.0, "messages"),
    "dea_bench_rtf": (">=", 50.0, "x real time"),
    "dea_loop_rtf_multiprocess": (">=", 3.0, "x real time"),
    "varstiff_bench_rtf": (">=", 50.0, "x real time"),
    "varstiff_loop_rtf_multiprocess": (">=", 3.0, "x real time"),
    "cavity_bench_rtf": (">=", 50.0, "x real time"),
    "cavity_loop_rtf_multiprocess": (">=", 3.0, "x real time"),
}
"""Target per key (issue 6): (comparison, value, unit)."""

FLOORS: dict[str, tuple[str, str]] = {
    "ros_floor_rtf": ("loop_rtf_multiprocess", "the bench's messages, no physics, no logic"),
    "ros_floor_minimal_rtf": (
        "loop_rtf_multiprocess",
        "instruments + joint states + commands + couplings only",
    ),
    "ros_floor_barrier_rtf": ("loop_rtf_multiprocess", "the lockstep alone, no data"),
    "ros_floor_paced_cores": ("wallclock_cpu_cores", "the bench's messages at x1"),
    "ros_floor_minimal_paced_cores": ("wallclock_cpu_cores", "the minimal set at x1"),
    "ros_floor_barrier_paced_cores": ("wallclock_cpu_cores", "the lockstep alone at x1"),
}
"""The ROS floor measured in the same invocation (:func:`soft_gripper_ros.perf.loop.ros_floor`):
figure -> (the bench key it bounds, what runs). Where even the minimal floor misses a target,
no design with one process per node and a standard message per instrument sample reaches it
on the machine as it ran."""


def machine() -> dict[str, Any]:
    """CPU, cores, load and versions of this run."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions = {}
    for dist in ("numpy", "scipy", "numba", "ros-rclpy", "ros-rmw-fastrtps-cpp", "mcap"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average_1_5_15": list(os.getloadavg()),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": versions,
        "rmw": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"),
    }


def gripper_bench_rtf(gripper_name: str, max_sim_time_s: float = 600.0) -> dict[str, float]:
    """In-process bench of ``gripper_name`` (no ROS graph) on its demo sequences: simulated s
    per wall s (keys ``<gripper>_bench_rtf``, ``<gripper>_bench_sim_time_s``)."""
    from soft_gripper_ros.sim.gripper_bench import GripperBench
    from soft_gripper_ros.sim.participants.grippers import BuildOptions, gripper

    spec = gripper(gripper_name)
    bench = GripperBench(gripper_name, options=BuildOptions(autostart=spec.default_sequences))
    t0 = time.perf_counter()
    res = bench.run(max_sim_time_s=max_sim_time_s)
    wall = time.perf_counter() - t0
    return {
        f"{gripper_name}_bench_rtf": res.sim_time_s / wall,
        f"{gripper_name}_bench_sim_time_s": res.sim_time_s,
    }


def verdict(key: str, value: Any) -> str:
    """'meets', 'misses' or '-' for a key's value."""
    if key not in TARGETS or not isinstance(value, (int, float)) or math.isnan(value):
        return "-"
    op, target, _ = TARGETS[key]
    if op == ">=":
        ok = value >= target
    elif op == "<=":
        ok = value <= target
    else:
        ok = abs(value - target) <= 0.02
    return "meets" if ok else "misses"


def median_run(repeat: int, key: str, fn, *args, **kwargs) -> dict[str, Any]:
    """``fn`` run ``repeat`` times; its result with ``key`` the median of the runs' ``key``
    (the run whose value that is) and ``<key>_runs`` every run's value.

    For the figures of a run of a few seconds (the in-process benches, the one-process loop):
    on this shared 2-core machine one such run varied by +-30 % minutes apart.
    """
    runs = [fn(*args, **kwargs) for _ in range(max(1, repeat))]
    runs.sort(key=lambda r: r[key])
    res = dict(runs[(len(runs) - 1) // 2])
    res[f"{key}_runs"] = [r[key] for r in runs]
    return res


def measure(tiny: bool, only: set[str] | None, repeat: int = 3) -> dict[str, Any]:
    """Every figure (or those in ``only``); a failing measurement is reported, not raised.

    :param repeat: runs of each short figure (the plant's replays, ``bench_rtf``,
        ``loop_rtf_one_process``, the other benches' ``*_bench_rtf``): the median is the figure
        (:func:`median_run`).
    """
    from soft_gripper_ros.perf import loop

    out: dict[str, Any] = {}
    errors: dict[str, str] = {}

    def want(*keys: str) -> bool:
        return only is None or bool(only.intersection(keys))

    def run(name: str, fn, *args, **kwargs) -> dict | None:
        t0 = time.monotonic()
        print(f"  measuring {name} ...", flush=True, file=sys.stderr)
        try:
            res = fn(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - one failed figure must not hide the others
            errors[name] = f"{type(exc).__name__}: {exc}"
            print(f"  {name} failed: {errors[name][:500]}", file=sys.stderr)
            return None
        print(f"  {name}: {time.monotonic() - t0:.1f} s", file=sys.stderr, flush=True)
        return res

    if want("plant_rtf_9ch", "plant_angle_error_rad", "plant_speedup_vs_lsoda", "plant_rtf_90ch"):
        try:
            from soft_gripper_ros.perf.plant import measure_plant
        except ImportError as exc:
            errors["plant"] = f"ImportError: {exc}"
        else:
            res = run("plant", measure_plant, tiny=tiny, repeat=repeat)
            if res:
                out.update(res)
    sim = 2.0 if tiny else 30.0
    if want("bench_rtf"):
        res = run(
            "bench_rtf",
            median_run,
            repeat,
            "bench_rtf",
            loop.bench_rtf,
            max_sim_time_s=2.0 if tiny else 600.0,
        )
        if res:
            out.update(res)
    if want("loop_rtf_one_process"):
        res = run(
            "loop_rtf_one_process",
            median_run,
            repeat,
            "rtf",
            loop.loop_run,
            True,
            loop.DEMO_SEQUENCES,
            sim,
            0.0,
        )
        if res:
            out["loop_rtf_one_process"] = res["rtf"]
            out["loop_one_process_detail"] = {
                k: res[k] for k in ("sim_time_s", "wall_s", "lost", "rtf_runs")
            }
    if want("loop_rtf_multiprocess", "recorder_lost_messages"):
        res = run("loop_rtf_multiprocess", loop.loop_run, False, loop.DEMO_SEQUENCES, sim, 0.0)
        if res:
            out["loop_rtf_multiprocess"] = res["rtf"]
            out["recorder_lost_messages"] = res["lost"]
            out["loop_multiprocess_detail"] = {
                k: res[k]
                for k in ("sim_time_s", "wall_s", "cpu_cores", "cpu_ms_per_tick", "published")
            }
    for suffix, one_process in (("", False), ("_one_process", True)):
        rtf_key, cpu_key = f"wallclock_rtf{suffix}", f"wallclock_cpu_cores{suffix}"
        if want(rtf_key, cpu_key):
            res = run(
                f"wallclock{suffix}",
                loop.loop_run,
                one_process,
                loop.DEMO_SEQUENCES,
                2.0 if tiny else 60.0,
                1.0,
            )
            if res:
                out[rtf_key] = res["rtf"]
                out[cpu_key] = res["cpu_cores"]
                out[f"wallclock{suffix}_cpu_ms_per_tick"] = res["cpu_ms_per_tick"]
    if want("ros_floor"):
        res = run("ros_floor", loop.ros_floor, tiny=tiny)
        if res:
            out.update(res)
    if want("demo_wall_s") and not tiny:
        res = run("demo_wall_s", loop.demo_wall_s)
        if res:
            out.update(res)
    if want("dea_bench_rtf"):
        res = run(
            "dea_bench_rtf",
            median_run,
            repeat,
            "dea_bench_rtf",
            loop.dea_bench_rtf,
            max_sim_time_s=1.0 if tiny else 600.0,
        )
        if res:
            out.update(res)
    if want("dea_loop_rtf_multiprocess"):
        res = run(
            "dea_loop_rtf_multiprocess",
            loop.loop_run,
            False,
            ["cube_grasp"],
            1.0 if tiny else 10.0,
            0.0,
            gripper_name="dea",
        )
        if res:
            out["dea_loop_rtf_multiprocess"] = res["rtf"]
            out["dea_recorder_lost_messages"] = res["lost"]
    for name, sequence in (("varstiff", "stiffen_and_hold"), ("cavity", "pressure_sweep")):
        if want(f"{name}_bench_rtf"):
            res = run(
                f"{name}_bench_rtf",
                median_run,
                repeat,
                f"{name}_bench_rtf",
                gripper_bench_rtf,
                name,
                max_sim_time_s=1.0 if tiny else 600.0,
            )
            if res:
                out.update(res)
        if want(f"{name}_loop_rtf_multiprocess"):
            res = run(
                f"{name}_loop_rtf_multiprocess",
                loop.loop_run,
                False,
                [sequence],
                1.0 if tiny else 10.0,
                0.0,
                gripper_name=name,
            )
            if res:
                out[f"{name}_loop_rtf_multiprocess"] = res["rtf"]
                out[f"{name}_recorder_lost_messages"] = res["lost"]
    if want("recorder_offline_msgs_per_s"):
        res = run("recorder_offline", loop.recorder_offline, 5_000 if tiny else 200_000)
        if res:
            out.update(res)
    if errors:
        out["errors"] = errors
    return out


def format_table(figures: dict[str, Any]) -> str:
    """The figures beside their targets."""
    lines = [f"{'key':30s} {'value':>14s}  {'target':>16s}  verdict"]
    for key, (op, target, unit) in TARGETS.items():
        value = figures.get(key)
        text = "-" if value is None else f"{value:14.4g}"
        lines.append(f"{key:30s} {text:>14s}  {op} {target:g} {unit:>8s}  {verdict(key, value)}")
    floors = [k for k in FLOORS if isinstance(figures.get(k), (int, float))]
    if floors:
        lines.append("the ROS floor in the same minutes (bench/bench_ros_floor.py; no targets):")
        for key in floors:
            bench_key, what = FLOORS[key]
            op, target, _ = TARGETS[bench_key]
            floor = figures[key]
            text = f"{figures[bench_key]:.4g}" if isinstance(figures.get(bench_key), float) else "-"
            lines.append(
                f"{key:30s} {floor:14.4g}  {what}; {bench_key} {text} ({op} {target:g}: the floor "
                f"{verdict(bench_key, floor)})"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``soft-gripper benchmark``."""
    ap = argparse.ArgumentParser(
        prog="soft-gripper benchmark",
        description="Measure the bench's speed figures (plant, in-process bench, ROS loop in one "
        "and in many processes, wall-clock pace, demo, recorder) against the targets.",
    )
    ap.add_argument("--json", type=Path, default=None, help="write every figure to this file")
    ap.add_argument("--tiny", action="store_true", help="tiny sizes (smoke test)")
    ap.add_argument(
        "--only",
        action="append",
        choices=sorted([*TARGETS, "ros_floor"]),
        default=None,
        help="measure only this key (repeatable)",
    )
    ap.add_argument(
        "--repeat",
        type=int,
        default=3,
        help="runs of each short figure (in-process benches, one-process loop); the median is "
        "reported, every run in <key>_runs (default 3; 1 with --tiny)",
    )
    a = ap.parse_args(argv)
    if a.repeat < 1:
        ap.error(f"--repeat {a.repeat}: must be >= 1")
    info = machine()
    print(
        f"machine: {info['cpu']}, {info['cores']} cores, load {info['load_average_1_5_15']}, "
        f"Python {info['python']}, {info['rmw']}",
        flush=True,
    )
    t0 = time.monotonic()
    repeat = 1 if a.tiny else a.repeat
    figures = measure(a.tiny, set(a.only) if a.only else None, repeat)
    figures["repeat"] = repeat
    figures["machine"] = info
    figures["machine"]["load_average_after"] = list(os.getloadavg())
    figures["benchmark_wall_s"] = time.monotonic() - t0
    figures["tiny"] = bool(a.tiny)
    print(format_table(figures))
    for key, err in figures.get("errors", {}).items():
        print(f"{key}: FAILED {err[:300]}")
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(figures, indent=1, sort_keys=True, default=str))
        print(f"figures written to {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
