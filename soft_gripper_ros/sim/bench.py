"""``soft-gripper bench``: the whole bench in one process, no ROS graph (fast; calibration).

The bench itself is :class:`soft_gripper_ros.sim.inprocess.Bench` (the participants of the
gripper on the in-process lockstep graph, the same timing as across processes); this module is
the command that runs it and prints the comparison table.
"""

from __future__ import annotations

import argparse
import sys
import time

from soft_gripper_ros.control.outcomes import Status
from soft_gripper_ros.sim.inprocess import Bench, BenchResult, BenchTrace, result_dicts
from soft_gripper_ros.sim.participants.ports import f32

__all__ = ["Bench", "BenchResult", "BenchTrace", "f32", "main", "result_dicts"]


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper bench``: run sequences in process and print the comparison table."""
    from os.path import isdir

    from soft_gripper_ros.cli import add_sequence_argument, positive_float
    from soft_gripper_ros.report import format_table, summary_rows, write_json

    default_sequences = ["response_time_test", "sphere_grasp_load_test"]
    ap = argparse.ArgumentParser(
        prog="soft-gripper bench",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_sequence_argument(ap, default_sequences)
    ap.add_argument("--json", help="write the summary rows to this JSON file")
    ap.add_argument("--seed", type=int, default=None, help="sensor noise seed")
    ap.add_argument(
        "--max-sim-time", type=positive_float, default=600.0, help="simulated time limit [s]"
    )
    a = ap.parse_args(argv)
    if a.json and isdir(a.json):
        ap.error(f"--json {a.json}: is a directory")
    seqs = a.sequence or default_sequences
    bench = Bench(autostart=seqs, seed=a.seed)
    t0 = time.monotonic()

    def show(t: float, st: Status) -> None:
        if st.phase.terminal:
            print(f"[{t:8.3f} s] {st.sequence}: {st.phase.value} {st.message}", flush=True)

    res = bench.run(max_sim_time_s=a.max_sim_time, on_status=show)
    wall = time.monotonic() - t0
    print(f"{res.ticks} ticks, {res.sim_time_s:.2f} s simulated in {wall:.1f} s wall")
    rows = summary_rows(result_dicts(res.results))
    print(format_table(rows))
    if a.json:
        write_json(rows, a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
