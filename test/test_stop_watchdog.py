"""The stop watchdog of a node process (nodes/runner.py): a SIGTERM to a node whose main thread
is stuck (here a callback blocked on a relocked mutex: a C call that released the GIL, where no
Python signal handler runs) still ends the process within ~2 s, exit code 1, every thread's
stack in its stderr; stopped while its constructor is stuck (numba compiling), exit 0 with one line; a
node that is not stuck exits 0 and prints nothing of the kind (each a real process, by PID)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

NODE = textwrap.dedent(
    """
    import ctypes, sys, time
    from rclpy.node import Node
    from soft_gripper_ros.nodes.runner import run_node

    STUCK = sys.argv[1] == "stuck"

    class Node_(Node):
        def __init__(self):
            super().__init__("watchdog_probe")
            if sys.argv[1] == "building":
                print("running", flush=True)
                time.sleep(120)  # a constructor that does not come back (numba compiling)
            self.n = 0
            self.create_timer(0.05, self.tick)

        def destroy_node(self):
            if sys.argv[1] == "slow_teardown":
                # a middleware teardown that takes long (Fast DDS deleting the participant
                # with a dead peer): here a sleep, GIL released
                time.sleep(30)
            return super().destroy_node()

        def close(self):
            if sys.argv[1] == "slow_close":
                # a close that does not come back (GIL released): the stop was handled, the
                # node never closes
                time.sleep(60)

        def tick(self):
            self.n += 1
            if self.n == 3:
                print("running", flush=True)
                if STUCK:
                    # a main thread that does not come back, in a C call that released the GIL
                    # and ignores signals (no Python handler runs): a relocked mutex
                    libc = ctypes.CDLL(None)
                    mutex = ctypes.create_string_buffer(64)  # PTHREAD_MUTEX_INITIALIZER
                    libc.pthread_mutex_lock(mutex)
                    libc.pthread_mutex_lock(mutex)

    sys.exit(run_node(Node_, [sys.argv[0]], use_sim_time=False, fast_exit=True))
    """
)


def _run(tmp_path: Path, mode: str) -> tuple[int, str]:
    script = tmp_path / "probe.py"
    script.write_text(NODE)
    proc = subprocess.Popen(
        [sys.executable, str(script), mode],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()  # blocks until the node runs (or the process ends)
        assert line.strip() == "running", (line, proc.stderr.read() if proc.poll() else "")
        time.sleep(0.3)  # the stuck probe is inside its sleep by now (not a deadline)
        os.kill(proc.pid, signal.SIGTERM)
        code = proc.wait(timeout=60)  # a safety net: the stuck sleep alone is 120 s
        return code, proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)


@pytest.mark.multiprocess
def test_sigterm_to_a_stuck_node_ends_it_with_its_stacks(tmp_path: Path, ros_domain: int) -> None:
    code, err = _run(tmp_path, "stuck")
    assert code == 1, err
    assert "[stop watchdog]" in err and "did not close" in err, err
    assert "in tick" in err, err  # the stuck callback is in the dump


@pytest.mark.multiprocess
def test_sigterm_while_the_node_is_built_ends_it_cleanly(tmp_path: Path, ros_domain: int) -> None:
    code, err = _run(tmp_path, "building")
    assert code == 0, err
    assert "stopped while the node was being built" in err and "Thread" not in err, err


@pytest.mark.multiprocess
def test_sigterm_to_a_running_node_is_a_clean_stop(tmp_path: Path, ros_domain: int) -> None:
    code, err = _run(tmp_path, "fine")
    assert code == 0, err
    assert "[stop watchdog]" not in err, err


@pytest.mark.multiprocess
def test_sigterm_does_not_wait_for_the_middleware_teardown(tmp_path: Path, ros_domain: int) -> None:
    """Once the node is closed the process ends without destroy_node/rclpy.shutdown (Fast DDS'
    teardown holds the GIL, so nothing could bound it): a 30 s destroy_node is never run, the
    process exits 0 at once, nothing of the watchdog in the log."""
    start = time.monotonic()
    code, err = _run(tmp_path, "slow_teardown")
    took = time.monotonic() - start
    assert code == 0, err
    assert "[stop watchdog]" not in err and "Thread" not in err, err
    assert took < 25.0  # a safety net only: with the teardown the process alone takes 30 s


@pytest.mark.multiprocess
def test_sigterm_with_a_close_that_never_returns_is_reported_hung(
    tmp_path: Path, ros_domain: int
) -> None:
    """The Python handler ran (the loop was left) but close() never returns: the stacks go to
    the log at STOP_GRACE_S and the process ends at HUNG_STOP_S with exit 1 and the hung frame
    named, instead of running on until a harness's SIGKILL (seen once: a node still alive 30 s
    after a SIGTERM, with no trace)."""
    from soft_gripper_ros.nodes.runner import HUNG_STOP_S

    start = time.monotonic()
    code, err = _run(tmp_path, "slow_close")
    took = time.monotonic() - start
    assert code == 1, err
    assert "the stop goes on" in err and "the stop hung" in err, err
    assert "in close" in err, err  # the hung frame is in the dump
    assert "loop left +" in err, err  # the phases so far
    assert took < HUNG_STOP_S + 40.0  # a safety net only: the close alone is 60 s
