"""Fast DDS shared-memory segments (sim/shm.py): a node process that ends by its fast exit
unlinks its own; a SIGKILLed one's are zombies that the cleanup removes, and a live owner's
segment is never touched (each a real process, by PID)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from soft_gripper_ros.sim.shm import SHM_DIR, own_segments, remove_zombie_segments

PROBE = textwrap.dedent(
    """
    import sys
    from rclpy.node import Node
    from soft_gripper_ros.nodes.runner import run_node

    class Probe(Node):
        def __init__(self):
            super().__init__("shm_probe")
            self.create_publisher(__import__("std_msgs.msg").msg.String, "/shm_probe", 10)
            self.create_timer(0.05, self.tick)
            self.said = False

        def tick(self):
            if not self.said:
                self.said = True
                print("running", flush=True)

    sys.exit(run_node(Probe, [sys.argv[0]], use_sim_time=False, fast_exit=True))
    """
)

HOLDER = textwrap.dedent(
    """
    import fcntl, os, sys
    fd = os.open(sys.argv[1], os.O_RDWR)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    print("holding", flush=True)
    sys.stdin.readline()
    """
)


def _segments_of(pid: int) -> list[str]:
    return own_segments(fd_dir=Path(f"/proc/{pid}/fd"))


def _probe(tmp_path: Path) -> subprocess.Popen[str]:
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    proc = subprocess.Popen(
        [sys.executable, str(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()  # blocks until the node runs (or the process ends)
    assert line.strip() == "running", (line, proc.stderr.read() if proc.poll() else "")
    return proc


@pytest.mark.multiprocess
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_stopped_node_process_leaves_no_segment(tmp_path: Path, ros_domain: int, sig) -> None:
    proc = _probe(tmp_path)
    try:
        names = _segments_of(proc.pid)
        assert names and all((SHM_DIR / n).exists() for n in names)
        os.kill(proc.pid, sig)
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    left = [n for n in names if (SHM_DIR / n).exists() or (SHM_DIR / f"{n}_el").exists()]
    assert not left, left


@pytest.mark.multiprocess
def test_a_killed_node_process_leaves_a_zombie_the_cleanup_removes(
    tmp_path: Path, ros_domain: int
) -> None:
    proc = _probe(tmp_path)
    names = _segments_of(proc.pid)
    proc.kill()
    proc.wait(timeout=30)
    assert names and all((SHM_DIR / n).exists() for n in names)  # what Fast DDS leaves
    remove_zombie_segments(min_age_s=0.0)
    assert not [n for n in names if (SHM_DIR / n).exists()]


def test_the_cleanup_removes_only_unlocked_segments(tmp_path: Path) -> None:
    live, dead = "fastdds_00000000000000aa", "fastdds_00000000000000bb"
    port = "fastdds_port7411"
    for name in (live, dead, port):
        (tmp_path / name).write_bytes(b"x")
        (tmp_path / f"{name}_el").write_bytes(b"")
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(tmp_path / f"{live}_el")],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "holding"
        assert remove_zombie_segments(tmp_path, min_age_s=0.0) == 1
        assert (tmp_path / live).exists() and (tmp_path / f"{live}_el").exists()  # its owner lives
        assert not (tmp_path / dead).exists() and not (tmp_path / f"{dead}_el").exists()
        assert (tmp_path / port).exists() and (tmp_path / f"{port}_el").exists()  # ports stay
    finally:
        holder.communicate("\n", timeout=30)
    assert remove_zombie_segments(tmp_path) == 0  # younger than min_age_s: left alone
    assert remove_zombie_segments(tmp_path, min_age_s=0.0) == 1  # its owner gone: a zombie


def test_own_segments_are_the_lock_files_this_process_holds(tmp_path: Path) -> None:
    name = "fastdds_00000000000000cc"
    (tmp_path / name).write_bytes(b"x")
    fd = os.open(tmp_path / f"{name}_el", os.O_RDWR | os.O_CREAT)
    try:
        assert own_segments(shm_dir=tmp_path) == [name]
    finally:
        os.close(fd)
    assert own_segments(shm_dir=tmp_path) == []
