"""Fast DDS shared-memory segments in ``/dev/shm``: a process's own at its fast exit, and the
zombies that dead processes left.

Every Fast DDS participant creates a segment ``fastdds_<16 hex>`` (~0.5 MB of RAM-backed
``/dev/shm``) and a lock file ``fastdds_<16 hex>_el`` that it holds with ``flock`` while it
lives. Deleting the participant (``rclpy.shutdown``) removes both. A process that ends without
that teardown leaves them behind: a SIGKILL, and every node process of this package, which ends
right after its node is closed (``nodes/runner.py``: Fast DDS's teardown holds the GIL and took
~2 s with a dead peer). Measured: one session of benches and tests left 840 segments, 460 MB.
Fast DDS does not remove another process's segment, and ``fastdds shm clean`` (which does) is
not in the PyPI wheels.

* :func:`remove_own_segments`: the segments whose lock file this process holds open (its own
  participants'), unlinked just before a fast exit. Peers that read from the segment keep their
  mapping (an unlink removes the name only).
* :func:`remove_zombie_segments`: every segment of this user whose lock nobody holds (its owner
  is dead), what ``fastdds shm clean`` does; the launcher runs it before it starts a bench.

Port files (``fastdds_port<N>``) are left alone: Fast DDS reuses a dead participant's port.
"""

from __future__ import annotations

import fcntl
import os
import re
import time
from pathlib import Path

SHM_DIR = Path("/dev/shm")
_SEGMENT = re.compile(r"fastdds_[0-9a-f]{16}")


def own_segments(fd_dir: Path = Path("/proc/self/fd"), shm_dir: Path = SHM_DIR) -> list[str]:
    """Names of the segments whose lock file (``<name>_el``) this process holds open."""
    names: set[str] = set()
    try:
        fds = os.listdir(fd_dir)
    except OSError:
        return []
    for fd in fds:
        try:
            target = Path(os.readlink(fd_dir / fd))
        except OSError:
            continue
        if target.parent == shm_dir and target.name.endswith("_el"):
            name = target.name[: -len("_el")]
            if _SEGMENT.fullmatch(name):
                names.add(name)
    return sorted(names)


def _unlink(shm_dir: Path, name: str) -> None:
    for path in (shm_dir / name, shm_dir / f"{name}_el"):
        try:
            path.unlink()
        except OSError:
            pass


def remove_own_segments(shm_dir: Path = SHM_DIR) -> int:
    """Unlink this process's own segments (call it just before ``os._exit``). Never raises.

    :returns: how many segments.
    """
    names = own_segments(shm_dir=shm_dir)
    for name in names:
        _unlink(shm_dir, name)
    return len(names)


def remove_zombie_segments(shm_dir: Path = SHM_DIR, min_age_s: float = 10.0) -> int:
    """Unlink every segment of this user whose lock file no process holds. Never raises.

    :param min_age_s: lock files younger than this are left alone (a participant being created
        has made its lock file but may not hold it yet).
    :returns: how many segments.
    """
    removed = 0
    try:
        entries = list(shm_dir.glob("fastdds_*_el"))
    except OSError:
        return 0
    uid = os.getuid()
    for lock in entries:
        name = lock.name[: -len("_el")]
        if not _SEGMENT.fullmatch(name):
            continue  # a port's lock: Fast DDS reuses the port
        try:
            st = lock.stat()
            if st.st_uid != uid or time.time() - st.st_mtime < min_age_s:
                continue
            fd = os.open(lock, os.O_RDWR)
        except OSError:
            continue
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # held: its owner lives
            _unlink(shm_dir, name)
            removed += 1
        finally:
            os.close(fd)
    return removed
