"""``soft-gripper``: the user-facing command (demo, in-process bench, calibration, benchmark).

* ``soft-gripper demo`` -- every node in its own process (localhost-only, private ROS domain),
  the test sequences, a bag, the comparison with the paper, a plot.
* ``soft-gripper bench`` -- the same bench in one process with no ROS graph (what calibration
  runs; identical numbers).
* ``soft-gripper calibrate`` -- refit the calibrated parameters, write
  ``config/egripper_calibration.yaml``.
* ``soft-gripper validate`` -- every quantitative claim of the four seed papers beside the model.
* ``soft-gripper sweep`` -- grids and optimizers over config parameters (local pool or Dask).
* ``soft-gripper benchmark`` -- speed figures of the plant, the bench and the ROS loop.

Each subcommand parses its own options (``soft-gripper <command> --help``). Bad input ends with a
usage message and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

USAGE_ERROR = 2


def _demo(argv: list[str]) -> int:
    from soft_gripper_ros.demo import main as demo_main

    return demo_main(argv)


def _bench(argv: list[str]) -> int:
    from soft_gripper_ros.sim.bench import main as bench_main

    return bench_main(argv)


CALIBRATIONS = {
    "egripper": "soft_gripper_ros.calibration.egripper",
    "dea": "soft_gripper_ros.calibration.dea",
    "varstiff": "soft_gripper_ros.calibration.varstiff",
    "cavity": "soft_gripper_ros.calibration.cavity",
}
"""Calibration command of each model (``soft-gripper calibrate --gripper NAME``)."""


def _calibrate(argv: list[str]) -> int:
    import importlib

    ap = argparse.ArgumentParser(
        prog="soft-gripper calibrate",
        description="Refit a model's calibrated parameters on its calibration points only and "
        "write config/<model>_calibration.yaml (with a fit: section saying what each parameter "
        "was fitted to). --gripper all refits every model. The remaining options go to the "
        "model's own calibration (e.g. --check: compare with the committed file, write nothing).",
        add_help=False,
    )
    ap.add_argument(
        "--gripper", choices=[*CALIBRATIONS, "all"], default="egripper", help="which model"
    )
    ap.add_argument("-h", "--help", action="store_true")
    a, rest = ap.parse_known_args(argv)
    if a.help and a.gripper == "egripper" and "--gripper" not in argv:
        ap.print_help()
        print("\noptions of the E-Gripper calibration:")
        rest = ["--help"]
    elif a.help:
        rest = ["--help", *rest]
    names = list(CALIBRATIONS) if a.gripper == "all" else [a.gripper]
    code = 0
    for name in names:
        module = importlib.import_module(CALIBRATIONS[name])
        if len(names) > 1:
            print(f"== {name}", flush=True)
        code = max(code, int(module.main(list(rest)) or 0))
    return code


def _validate(argv: list[str]) -> int:
    from soft_gripper_ros.validate import main as validate_main

    return validate_main(argv)


def _sweep(argv: list[str]) -> int:
    from soft_gripper_ros.sweep import main as sweep_main

    return sweep_main(argv)


def _bag(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(
        prog="soft-gripper bag", description="Bag tools: repair DIR restores a killed recording."
    )
    ap.add_argument("tool", choices=["repair"], help="repair: rewrite index and metadata.yaml")
    a, rest = ap.parse_known_args(argv[:1])
    from soft_gripper_ros.bag.repair import main as repair_main

    return repair_main(argv[1:] + rest)


def _benchmark(argv: list[str]) -> int:
    try:
        from soft_gripper_ros.benchmark import main as benchmark_main
    except ModuleNotFoundError as exc:
        if exc.name != "soft_gripper_ros.benchmark":
            raise
        print("soft-gripper benchmark: not available in this version", file=sys.stderr)
        return 1
    return benchmark_main(argv)


COMMANDS: dict[str, tuple[Callable[[list[str]], int], str]] = {
    "demo": (
        _demo,
        "full grasp demo: every node in its own process (localhost only), bag + summary + plot",
    ),
    "bench": (_bench, "the same bench in one process without ROS (fast; identical numbers)"),
    "calibrate": (_calibrate, "refit the calibrated parameters (config/*_calibration.yaml)"),
    "validate": (
        _validate,
        "every claim of the four papers beside the model: table, JSON, Markdown, plots",
    ),
    "sweep": (
        _sweep,
        "design sweeps (grid / GA) over config parameters: local process pool or Dask",
    ),
    "benchmark": (_benchmark, "speed figures: plant, in-process bench, ROS loop, recorder"),
    "bag": (_bag, "bag tools: `bag repair DIR` restores index and metadata of a killed bag"),
}


# ----------------------------------------------------------------------- shared argument helpers


def known_sequences(file: str = "sequences.yaml") -> list[str]:
    """Names of the sequences in ``config/<file>`` (file order); [] if unreadable."""
    import yaml

    from soft_gripper_ros.paths import config_path

    try:
        with open(config_path(file), encoding="utf-8") as f:
            data = yaml.safe_load(f)
        return [str(name) for name in data["sequences"]]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return []


def add_sequence_argument(
    parser: argparse.ArgumentParser, default: list[str], file: str = "sequences.yaml"
) -> None:
    """``--sequence NAME`` (repeatable), checked against ``config/<file>``.

    An unknown name is a usage error (exit 2) that lists the valid ones; ``--help`` lists them.
    """
    names = known_sequences(file)
    parser.add_argument(
        "--sequence",
        action="append",
        default=None,
        metavar="NAME",
        choices=names or None,
        help=(
            f"sequence to run (repeatable; default: {', '.join(default)}); one of: "
            f"{', '.join(names) if names else f'(config/{file} not readable)'}"
        ),
    )


def non_negative_float(text: str) -> float:
    """argparse type: a float >= 0 (a bad value is a usage error, not a traceback)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value >= 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    value = non_negative_float(text)
    if value == 0.0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


# ----------------------------------------------------------------------------------- entry point


def _parser() -> argparse.ArgumentParser:
    width = max(len(n) for n in COMMANDS)
    commands = "\n".join(f"  {n:<{width}}  {d}" for n, (_, d) in COMMANDS.items())
    parser = argparse.ArgumentParser(
        prog="soft-gripper",
        description="soft_gripper_ros: a digital twin of a soft-gripper test bench (ROS 2).",
        epilog=(
            f"commands:\n{commands}\n\n"
            "`soft-gripper <command> --help` lists the options of a command and the sequence\n"
            "names it accepts. ROS discovery is localhost-only on a private ROS_DOMAIN_ID unless\n"
            "you set ROS_AUTOMATIC_DISCOVERY_RANGE, ROS_STATIC_PEERS or ROS_DOMAIN_ID (then\n"
            "yours are kept; every run prints which it used)."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "command", choices=list(COMMANDS), metavar="command", help=", ".join(COMMANDS)
    )
    parser.add_argument("args", nargs=argparse.REMAINDER, help="the command's options")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``soft-gripper`` console script.

    :param argv: arguments without the program name (default ``sys.argv[1:]``).
    :returns: the command's exit code; usage errors raise ``SystemExit(2)`` (argparse).
    """
    from soft_gripper_ros.sim.domain import RosEnvError

    args = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    if args and args[0] in ("-h", "--help"):
        parser.print_help()
        return 0
    if not args:
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: a command is required\n", file=sys.stderr)
        parser.print_help(sys.stderr)
        return USAGE_ERROR
    if args[0] not in COMMANDS:
        parser.error(f"unknown command {args[0]!r}; choose from {', '.join(COMMANDS)}")
    command, _ = COMMANDS[args[0]]
    try:
        return command(args[1:])
    except RosEnvError as exc:  # the user's ROS_* environment, i.e. input, not a bug
        print(f"soft-gripper {args[0]}: error: {exc}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt:
        print(f"soft-gripper {args[0]}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
