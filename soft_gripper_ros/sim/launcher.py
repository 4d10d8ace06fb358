"""Start the bench's executables as separate processes and stop them by PID, always.

There is no ``ros2 launch`` in the PyPI wheels; this small launcher does what the demo and the
multi-process tests need: each node in its own process on a private ``ROS_DOMAIN_ID`` with
localhost-only discovery, stdout/stderr to a log file per node, and a stop that sends SIGINT,
then SIGTERM, then SIGKILL, only to the processes it started (all of them at once). Use it as a
context manager so the processes are stopped even when the caller fails.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType

from soft_gripper_ros.sim.domain import ros_env


class LaunchError(RuntimeError):
    """A process could not be started or ended badly."""


@dataclass
class ProcessSpec:
    """One process: an executable of this package and its arguments.

    :param name: label (log file name).
    :param executable: console-script name (``valve_bank``) or an absolute path.
    :param args: arguments (``--ros-args -p x:=1 --params-file f.yaml``).
    """

    name: str
    executable: str
    args: list[str] = field(default_factory=list)


def resolve_executable(name: str) -> list[str]:
    """Command line prefix for a console script: the venv's script, else ``python -c`` entry."""
    if os.path.isabs(name):
        return [name]
    bindir = Path(sys.executable).parent
    candidate = bindir / name
    if candidate.exists():
        return [str(candidate)]
    found = shutil.which(name)
    if found:
        return [found]
    from soft_gripper_ros.nodes.roles import EXECUTABLES

    if name in EXECUTABLES:
        # a participant role without its console script (added to a gripper since the last
        # `pip install -e .`): the same main through the roles module
        return [sys.executable, "-m", "soft_gripper_ros.nodes.roles", name]
    raise LaunchError(
        f"executable {name!r} not found next to {sys.executable} or on PATH: run `make venv` "
        "(pip install -e .) or source your ROS 2 workspace"
    )


class Launcher:
    """A set of processes sharing one private ROS domain.

    :param log_dir: directory for ``<name>.log`` files.
    :param domain_id: ROS_DOMAIN_ID; allocated (and released on exit) when None.
    """

    def __init__(self, log_dir: Path, domain_id: int | None = None) -> None:
        from soft_gripper_ros.sim.shm import remove_zombie_segments

        # the shared-memory segments of dead processes (a SIGKILL leaves its own): sim/shm.py
        remove_zombie_segments()
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self._own_domain = False
        self.ros = ros_env(domain_id)
        """The ROS environment of the children (``sim/domain.py``: localhost-only on a
        private domain unless the user set discovery; ``.description`` says which)."""
        self.domain_id = self.ros.domain_id
        self.env = self.ros.env
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self._logs: dict[str, object] = {}

    def start(self, spec: ProcessSpec) -> subprocess.Popen[bytes]:
        """Start one process."""
        if spec.name in self.procs:
            raise LaunchError(f"process name {spec.name!r} already started")
        cmd = resolve_executable(spec.executable) + list(spec.args)
        log = open(self.log_dir / f"{spec.name}.log", "wb")  # noqa: SIM115 - closed in stop()
        self._logs[spec.name] = log
        proc = subprocess.Popen(
            cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env, stdin=subprocess.DEVNULL
        )
        self.procs[spec.name] = proc
        return proc

    def poll_failures(self) -> dict[str, int]:
        """Processes that already exited, with their return codes."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def log_tail(self, name: str, n_bytes: int = 3000) -> str:
        """The end of a process's log (for error messages)."""
        path = self.log_dir / f"{name}.log"
        try:
            data = path.read_bytes()[-n_bytes:]
        except OSError:
            return ""
        return data.decode(errors="replace")

    def stop(self, name: str, timeout_s: float = 10.0) -> int | None:
        """Stop one process: SIGINT, then SIGTERM, then SIGKILL. Returns its exit code."""
        return self.stop_together([name], timeout_s).get(name)

    def stop_together(self, names: list[str], timeout_s: float = 10.0) -> dict[str, int | None]:
        """Stop these processes at once: SIGINT to each, then SIGTERM and SIGKILL to those still
        running after ``timeout_s`` and 5 s. Returns their exit codes.

        Each node process ends within ~0.1-0.2 s of its signal; one after another, the eight of a
        bench took ~1.5 s of the demo's wall time, together they take the slowest one's.
        """
        procs = {n: self.procs[n] for n in names if n in self.procs}
        for sig, wait_s in (
            (signal.SIGINT, timeout_s),
            (signal.SIGTERM, 5.0),
            (signal.SIGKILL, 5.0),
        ):
            alive = [p for p in procs.values() if p.poll() is None]
            if not alive:
                break
            for proc in alive:
                try:
                    proc.send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            for proc in alive:
                try:
                    proc.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for name in procs:
            log = self._logs.pop(name, None)
            if log is not None:
                log.close()  # type: ignore[attr-defined]
        return {n: p.returncode for n, p in procs.items()}

    def stop_all(self, order: list[str] | None = None) -> dict[str, int | None]:
        """Stop every process: ``order`` first, one after another, then the rest together."""
        codes = {n: self.stop(n) for n in order or [] if n in self.procs}
        codes.update(self.stop_together([n for n in reversed(list(self.procs)) if n not in codes]))
        return codes

    def __enter__(self) -> Launcher:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        try:
            self.stop_all()
        finally:
            self.ros.release()


def wait_for(predicate, timeout_s: float, poll_s: float = 0.05, what: str = "condition") -> None:
    """Wait until ``predicate()`` is true, at most ``timeout_s`` wall seconds.

    :raises TimeoutError: naming ``what``.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(poll_s)
    raise TimeoutError(f"timed out after {timeout_s:g} s waiting for {what}")
