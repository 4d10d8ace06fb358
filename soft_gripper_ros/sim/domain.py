"""A ROS_DOMAIN_ID of its own for every demo/test run, and a localhost-only DDS environment.

Runs in parallel (pytest-xdist workers, a demo beside the tests) must not hear each other.
:func:`allocate_domain_id` takes a lock file ``<lock_dir>/<id>.lock`` with ``O_EXCL`` holding the
owner's PID; a lock whose PID is gone is stale and reclaimed. IDs 1..100 (Fast DDS maps a domain
to UDP ports 7400 + 250 * id, which stays below the ephemeral range up to ~101; 0 is the ROS
default that other software on the machine may use).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

DOMAIN_MIN = 1
DOMAIN_MAX = 100


def _lock_dir() -> Path:
    d = Path(os.environ.get("SOFT_GRIPPER_DOMAIN_LOCK_DIR", tempfile.gettempdir()))
    d = d / "soft_gripper_ros_domains"
    d.mkdir(parents=True, exist_ok=True)
    return d


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def allocate_domain_id(owner_pid: int | None = None) -> int:
    """Reserve a free ROS domain id for ``owner_pid`` (default: this process).

    :returns: the id, in [DOMAIN_MIN, DOMAIN_MAX].
    :raises RuntimeError: when all ids are taken by live processes.
    """
    pid = os.getpid() if owner_pid is None else owner_pid
    lock_dir = _lock_dir()
    start = DOMAIN_MIN + (pid % (DOMAIN_MAX - DOMAIN_MIN + 1))
    for k in range(DOMAIN_MAX - DOMAIN_MIN + 1):
        domain = DOMAIN_MIN + (start - DOMAIN_MIN + k) % (DOMAIN_MAX - DOMAIN_MIN + 1)
        path = lock_dir / f"{domain}.lock"
        for _attempt in range(2):
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    holder = int(path.read_text().strip() or "0")
                except (OSError, ValueError):
                    holder = 0
                if holder and _pid_alive(holder):
                    break
                try:
                    path.unlink()
                except FileNotFoundError:
                    pass
                continue
            with os.fdopen(fd, "w") as f:
                f.write(str(pid))
            return domain
    raise RuntimeError(
        f"all ROS domain ids {DOMAIN_MIN}..{DOMAIN_MAX} are held by live processes "
        f"(locks in {lock_dir})"
    )


def release_domain_id(domain: int) -> None:
    """Drop the lock of ``domain`` if this process holds it."""
    path = _lock_dir() / f"{domain}.lock"
    try:
        if int(path.read_text().strip() or "0") == os.getpid():
            path.unlink()
    except (OSError, ValueError):
        pass


def local_ros_env(domain: int, base: dict[str, str] | None = None) -> dict[str, str]:
    """An environment for child processes: localhost-only discovery on ``domain``."""
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env
