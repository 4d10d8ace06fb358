"""Speed of the bench: in-process ticks/s and multi-process real-time factor (prints figures).

    .venv/bin/python bench/bench_lockstep.py [--sim-time 2.0] [--sequence close]

Measures (1) the pure in-process bench (``soft_gripper_ros.sim.bench``), (2) the six console
scripts in their own processes in lockstep, as fast as possible, from the clock's "all
participants ready" to its "max_sim_time_s reached" log lines (wall stamps of rcutils logging).
The machine is shared and noisy: these are figures to compare, not assertions.
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path

from soft_gripper_ros.demo import bench_processes
from soft_gripper_ros.sim.bench import Bench
from soft_gripper_ros.sim.launcher import Launcher

STAMP = re.compile(r"\[(\d+\.\d+)\] \[sim_clock\]: (.*)")


def in_process(sim_time_s: float, sequence: str) -> None:
    bench = Bench(autostart=[sequence])
    t0 = time.perf_counter()
    res = bench.run(until=lambda b: False, max_sim_time_s=sim_time_s)
    wall = time.perf_counter() - t0
    print(
        f"in-process bench : {res.ticks} ticks in {wall:6.2f} s wall = {res.ticks / wall:7.0f} "
        f"ticks/s, real-time factor {res.sim_time_s / wall:5.2f}"
    )


def multi_process(sim_time_s: float, sequence: str, record: bool) -> None:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        specs = bench_processes(out, [sequence], 0.0, 1, record=record, max_sim_time_s=sim_time_s)
        with Launcher(out / "logs") as launcher:
            for s in specs:
                launcher.start(s)
            deadline = time.monotonic() + 600
            while "max_sim_time_s reached" not in launcher.log_tail("sim_clock", 50000):
                if launcher.poll_failures() or time.monotonic() > deadline:
                    print("run failed:", launcher.poll_failures())
                    return
                time.sleep(0.2)
            log = launcher.log_tail("sim_clock", 50000)
        stamps = {m.group(2)[:20]: float(m.group(1)) for m in STAMP.finditer(log)}
        start = next(v for k, v in stamps.items() if k.startswith("all participants"))
        end = next(v for k, v in stamps.items() if k.startswith("max_sim_time_s"))
        ticks = int(round(sim_time_s / 0.002))
        wall = end - start
        print(
            f"multi-process {'+ recorder' if record else '          '}: {ticks} ticks in "
            f"{wall:6.2f} s wall = {ticks / wall:7.0f} ticks/s, real-time factor "
            f"{sim_time_s / wall:5.2f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sim-time", type=float, default=2.0)
    ap.add_argument("--sequence", default="close")
    a = ap.parse_args()
    in_process(a.sim_time, a.sequence)
    multi_process(a.sim_time, a.sequence, record=False)
    multi_process(a.sim_time, a.sequence, record=True)


if __name__ == "__main__":
    main()
