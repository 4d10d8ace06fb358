"""``soft-gripper``: help texts say what each command does; bad input is a usage error (exit 2).

Run as a user would (the console script in a subprocess): a traceback in stderr fails the test.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from soft_gripper_ros.cli import COMMANDS, known_sequences
from soft_gripper_ros.sim.domain import DISCOVERY_VARIABLES
from soft_gripper_ros.sim.launcher import resolve_executable

SOFT_GRIPPER = resolve_executable("soft-gripper")


def _run(*args: str, env: dict[str, str] | None = None, cwd: Path | None = None):
    return subprocess.run(
        SOFT_GRIPPER + list(args),
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=cwd,
    )


def test_sequences_file_is_read() -> None:
    names = known_sequences()
    assert {"close", "open", "response_time_test", "sphere_grasp_load_test"} <= set(names)


def test_top_level_help_says_what_each_command_does() -> None:
    out = _run("--help")
    assert out.returncode == 0, out.stderr
    for name, (_, description) in COMMANDS.items():
        assert f"{name}  " in out.stdout and description in out.stdout, name
    assert "benchmark" in COMMANDS


@pytest.mark.parametrize("command", ["demo", "bench"])
def test_command_help_lists_every_sequence_name(command: str) -> None:
    out = _run(command, "--help")
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())  # argparse wraps lines
    for name in known_sequences():
        assert name in text, (command, name)


def test_every_command_has_help() -> None:
    for command in COMMANDS:
        if (
            command == "benchmark"
            and not Path(__file__).parents[1].joinpath("soft_gripper_ros", "benchmark.py").is_file()
        ):
            continue
        out = _run(command, "--help")
        assert out.returncode == 0, (command, out.stderr[-2000:])
        assert f"soft-gripper {command}" in out.stdout, command


BAD_INPUT = [
    (["bench", "--sequence", "foo"], "invalid choice: 'foo'"),
    (["demo", "--sequence", "foo"], "invalid choice: 'foo'"),
    (["demo", "--real-time-factor", "-1"], "must be a finite number >= 0"),
    (["demo", "--timeout", "0"], "must be > 0"),
    (["demo", "--seed", "x"], "invalid int value"),
    (["bench", "--max-sim-time", "abc"], "is not a number"),
    (["bench", "--bogus"], "unrecognized arguments"),
    (["calibrate", "--bogus"], "unrecognized arguments"),
    (["frobnicate"], "unknown command 'frobnicate'"),
    ([], "a command is required"),
]


@pytest.mark.parametrize(("args", "message"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_a_usage_error(args: list[str], message: str) -> None:
    out = _run(*args)
    assert out.returncode == 2, (out.returncode, out.stderr[-2000:])
    assert "Traceback" not in out.stderr, out.stderr
    assert "usage:" in out.stderr and message in out.stderr, out.stderr


def test_unknown_sequence_error_lists_the_valid_names() -> None:
    out = _run("bench", "--sequence", "foo")
    for name in known_sequences():
        assert repr(name) in out.stderr, name


def test_bad_ros_environment_is_an_error_not_a_traceback(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in DISCOVERY_VARIABLES}
    env["ROS_DOMAIN_ID"] = "abc"
    out = _run("demo", "--sequence", "close", "--out", str(tmp_path / "run"), env=env)
    assert out.returncode == 2, out.stdout[-2000:] + out.stderr[-2000:]
    assert "Traceback" not in out.stderr, out.stderr
    assert "ROS_DOMAIN_ID='abc'" in out.stderr, out.stderr


def test_output_path_of_the_wrong_kind_is_a_usage_error(tmp_path: Path) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("")
    out = _run("demo", "--out", str(a_file))
    assert out.returncode == 2 and "not a directory" in out.stderr, out.stderr
    out = _run("bench", "--json", str(tmp_path))
    assert out.returncode == 2 and "is a directory" in out.stderr, out.stderr
