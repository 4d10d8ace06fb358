"""CPU of every process of the multi-process E-Gripper bench, per 10 ms tick (prints figures).

    .venv/bin/python bench/bench_per_process.py [--rtf 0] [--sim-s 25.75]

Runs the demo's sequences (or ``--sequence NAME ...``) with every node its own process, the run ``soft-gripper benchmark``
makes for ``loop_rtf_multiprocess`` (``--rtf 1``: for ``wallclock_*``;
:func:`soft_gripper_ros.perf.loop.loop_run`), and prints the RTF and each process's CPU
(``/proc/<pid>/stat``, every thread) from "all participants ready" to the clock's exit, per
tick. Compare two trees in the same minutes (the machine is noisy) by running this script
alternately with ``PYTHONPATH`` pointing at each (``git worktree add /tmp/old REV``): the
executables import the tree first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--rtf", type=float, default=0.0, help="real_time_factor (0: as fast)")
    ap.add_argument("--sim-s", type=float, default=25.75, help="simulated seconds at most")
    ap.add_argument(
        "--sequence", action="append", default=None, help="a sequence (repeatable; default both)"
    )
    a = ap.parse_args(argv)
    from soft_gripper_ros.perf.loop import DEMO_SEQUENCES, loop_run

    res = loop_run(False, a.sequence or DEMO_SEQUENCES, a.sim_s, a.rtf)
    per = res["cpu_ms_per_tick"]
    print(
        f"RTF x{res['rtf']:.3f} ({a.rtf:g} asked), {res['sim_time_s']:.2f} s simulated in "
        f"{res['wall_s']:.2f} s, {res['cpu_cores']:.3f} cores, {res['lost']} messages lost"
    )
    for name, ms in per.items():
        print(f"  {name:20s} {ms:6.3f} ms CPU per tick")
    print(f"  total                {sum(per.values()):6.3f} ms CPU per tick")
    return 0


if __name__ == "__main__":
    sys.exit(main())
