"""CPU of every process of the multi-process E-Gripper bench, per 10 ms tick (prints figures).

    .venv/bin/python bench/bench_per_process.py [--rtf 0] [--sim-s 25.75]

Runs the demo's sequences (``response_time_test``, ``sphere_grasp_load_test``) with every node
its own process (:func:`soft_gripper_ros.demo.bench_processes`, as ``soft-gripper benchmark``'s
``loop_rtf_multiprocess`` and, with ``--rtf 1``, ``wallclock_*``), and prints the RTF and each
process's CPU (``/proc/<pid>/stat``, every thread) from "all participants ready" to the clock's
exit, per tick. Compare two trees in the same minutes (the machine is noisy) by running this
script alternately with ``PYTHONPATH`` pointing at each (``git worktree add /tmp/old REV``):
the executables import the tree first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--rtf", type=float, default=0.0, help="real_time_factor (0: as fast)")
    ap.add_argument("--sim-s", type=float, default=25.75, help="simulated seconds at most")
    a = ap.parse_args(argv)
    from soft_gripper_ros.demo import bench_processes, clock_process
    from soft_gripper_ros.perf.loop import DEMO_SEQUENCES, _proc_cpu_s
    from soft_gripper_ros.sim.launcher import Launcher

    with tempfile.TemporaryDirectory(prefix="sg_per_process_") as tmp:
        out = Path(tmp)
        summary = out / "clock_summary.json"
        specs = bench_processes(
            out,
            DEMO_SEQUENCES,
            a.rtf,
            1,
            record=True,
            max_sim_time_s=a.sim_s,
            overrides={"sim_clock": {"summary_file": str(summary)}},
        )
        clock = clock_process(specs)
        cpu0: dict[str, float] = {}
        last: dict[str, float] = {}
        ready: float | None = None
        with Launcher(out / "logs") as launcher:
            for spec in specs:
                launcher.start(spec)
            log = out / "logs" / f"{clock}.log"
            deadline = time.monotonic() + 900.0
            while clock not in launcher.poll_failures():
                if time.monotonic() > deadline:
                    raise SystemExit(f"no end in 900 s:\n{launcher.log_tail(clock)}")
                if ready is None and log.exists() and b"all participants ready" in log.read_bytes():
                    ready = time.monotonic()
                    cpu0 = {n: _proc_cpu_s(p.pid) for n, p in launcher.procs.items()}
                last = {n: _proc_cpu_s(p.pid) for n, p in launcher.procs.items()}
                time.sleep(0.05)
            end = time.monotonic()
            launcher.stop_all()
        data = json.loads(summary.read_text())
    ticks = data["sim_time_s"] / 0.01
    window = end - (ready or end)
    print(
        f"RTF x{data['sim_time_s'] / data['wall_s_from_tick0']:.3f} ({a.rtf:g} asked), "
        f"{ticks:.0f} ticks, {window:.2f} s from ready to the end"
    )
    total = 0.0
    for name, c0 in cpu0.items():
        c = last.get(name, c0) - c0
        total += c
        print(f"  {name:20s} {c:6.2f} s CPU  {1e3 * c / ticks:6.3f} ms per tick")
    print(
        f"  total {total:.2f} s, {1e3 * total / ticks:.3f} ms per tick, {total / window:.3f} cores"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
