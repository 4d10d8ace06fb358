"""``soft-gripper``: the user-facing command (demo, calibration, in-process bench run).

* ``soft-gripper demo [--json FILE] [--out DIR] [--real-time-factor X]`` — every node in its own
  process on a private ROS domain, both test sequences, a bag, a summary table, a plot.
* ``soft-gripper calibrate [--check]`` — refit the calibrated parameters (scipy.optimize) and
  write ``config/egripper_calibration.yaml``.
* ``soft-gripper bench [--sequence NAME ...] [--json FILE]`` — the same bench in one process with
  no ROS graph (fast; what calibration runs).
"""

from __future__ import annotations

import argparse
import sys


def _demo(argv: list[str]) -> int:
    from soft_gripper_ros.demo import main as demo_main

    return demo_main(argv)


def _calibrate(argv: list[str]) -> int:
    from soft_gripper_ros.calibration.egripper import main as calibrate_main

    return calibrate_main(argv)


def _bench(argv: list[str]) -> int:
    from soft_gripper_ros.sim.bench import main as bench_main

    return bench_main(argv)


COMMANDS = {"demo": _demo, "calibrate": _calibrate, "bench": _bench}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``soft-gripper`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="soft-gripper",
        description="soft_gripper_ros: simulation bench for soft robotic grippers",
    )
    parser.add_argument("command", choices=sorted(COMMANDS), help="what to run")
    if not args or args[0] in ("-h", "--help"):
        parser.print_help()
        return 0 if args else 2
    if args[0] not in COMMANDS:
        parser.error(f"unknown command {args[0]!r}; choose from {', '.join(sorted(COMMANDS))}")
    return COMMANDS[args[0]](args[1:])


if __name__ == "__main__":
    sys.exit(main())
