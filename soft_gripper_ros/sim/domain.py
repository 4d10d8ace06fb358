"""The ROS environment of everything the package starts: local by default, the user's if set.

:func:`ros_env` computes it (one function for the launcher's child processes and, through
:func:`init_context`, for every in-process rclpy context: the demo's monitor, tests, benchmarks):
localhost-only discovery and a private ``ROS_DOMAIN_ID`` unless the user set
``ROS_AUTOMATIC_DISCOVERY_RANGE``, ``ROS_STATIC_PEERS``, ``ROS_DOMAIN_ID`` or
``RMW_IMPLEMENTATION``, whose values are then kept; :attr:`RosEnv.description` is the line a run
prints to say which it used.

Private domains: runs in parallel (pytest-xdist workers, a demo beside the tests) must not hear
each other. :func:`allocate_domain_id` takes a lock file ``<lock_dir>/<id>.lock`` with
``O_EXCL`` holding the owner's PID; a lock whose PID is gone is stale and reclaimed; successive
allocations rotate through the ids (``<lock_dir>/last``), so a run does not land on the domain
where the participants of the run before still linger for their DDS lease. IDs 1..100
(Fast DDS maps a domain to UDP ports 7400 + 250 * id, which stays below the ephemeral range up
to ~101; 0 is the ROS default that other software on the machine may use).
"""

from __future__ import annotations

import os
import tempfile
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
    # the search starts after the id handed out last (any process, a best-effort counter), not
    # at a fixed id per process: a run's node processes end without their DDS teardown (or
    # are killed), so their participants linger on the domain for the DDS lease; the next run
    # of the same process (the next test of a pytest worker) must not land on that domain
    span = DOMAIN_MAX - DOMAIN_MIN + 1
    counter = lock_dir / "last"
    try:
        start = DOMAIN_MIN + (int(counter.read_text().strip()) - DOMAIN_MIN + 1) % span
    except (OSError, ValueError):
        start = DOMAIN_MIN + (pid % span)
    for k in range(span):
        domain = DOMAIN_MIN + (start - DOMAIN_MIN + k) % span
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
            try:
                counter.write_text(str(domain))
            except OSError:
                pass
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


# --------------------------------------------------------------------------- the ROS environment

DISCOVERY_VARIABLES = (
    "ROS_AUTOMATIC_DISCOVERY_RANGE",
    "ROS_STATIC_PEERS",
    "ROS_DOMAIN_ID",
    "RMW_IMPLEMENTATION",
)
"""The variables that decide who a participant talks to; a user's value of each is kept."""

DISCOVERY_RANGES = ("OFF", "LOCALHOST", "SUBNET", "SYSTEM_DEFAULT")
DEFAULT_RMW = "rmw_fastrtps_cpp"
ROS_DEFAULT_DOMAIN_ID = 0
ROS_DOMAIN_ID_MAX = 232
"""Largest id Fast DDS accepts (its port formula 7400 + 250 * id must fit in 16 bits)."""

_ENV_LOCK = threading.Lock()


class RosEnvError(ValueError):
    """A discovery variable of the user's environment has a value ROS would reject."""


@dataclass(frozen=True)
class RosEnv:
    """The ROS environment of a run: what :func:`ros_env` chose and why.

    :param env: the complete environment for a child process.
    :param domain_id: the ROS_DOMAIN_ID in ``env``.
    :param discovery_range: ROS_AUTOMATIC_DISCOVERY_RANGE in ``env``.
    :param static_peers: ROS_STATIC_PEERS in ``env`` (split at ``;``), empty when unset.
    :param rmw_implementation: RMW_IMPLEMENTATION in ``env``.
    :param from_user: which of :data:`DISCOVERY_VARIABLES` came from the user's environment.
    :param owns_domain: ``domain_id`` was allocated by :func:`ros_env`; :meth:`release` frees it.
    :param domain_source: where ``domain_id`` came from: ``yours``, ``private`` or ``ROS default``.
    """

    env: dict[str, str]
    domain_id: int
    discovery_range: str
    static_peers: tuple[str, ...]
    rmw_implementation: str
    from_user: frozenset[str]
    owns_domain: bool = False
    domain_source: str = "private"

    @property
    def local(self) -> bool:
        """True when discovery cannot reach beyond this machine (LOCALHOST or OFF, no peers)."""
        return self.discovery_range in ("LOCALHOST", "OFF") and not self.static_peers

    @property
    def description(self) -> str:
        """One line saying which discovery settings a run uses and where they came from."""

        def tag(name: str) -> str:
            return "yours" if name in self.from_user else "default"

        if (
            self.local
            and self.domain_source == "private"
            and not self.from_user - {"ROS_AUTOMATIC_DISCOVERY_RANGE"}
        ):
            return (
                f"ROS: localhost only (ROS_AUTOMATIC_DISCOVERY_RANGE={self.discovery_range}), "
                f"private ROS_DOMAIN_ID={self.domain_id}, {self.rmw_implementation}; "
                "nothing leaves this machine (set ROS_AUTOMATIC_DISCOVERY_RANGE, "
                "ROS_STATIC_PEERS or ROS_DOMAIN_ID to choose your own)"
            )
        parts = [
            f"ROS_AUTOMATIC_DISCOVERY_RANGE={self.discovery_range} ({tag(DISCOVERY_VARIABLES[0])})"
        ]
        if self.static_peers:
            parts.append(f"ROS_STATIC_PEERS={';'.join(self.static_peers)} (yours)")
        parts.append(f"ROS_DOMAIN_ID={self.domain_id} ({self.domain_source})")
        parts.append(f"RMW_IMPLEMENTATION={self.rmw_implementation} ({tag('RMW_IMPLEMENTATION')})")
        where = "localhost only" if self.local else "DDS traffic may leave this machine"
        head = "your discovery settings" if self.from_user else "discovery"
        return f"ROS: {head}: {', '.join(parts)}; {where}"

    def ros_variables(self) -> dict[str, str]:
        """The :data:`DISCOVERY_VARIABLES` that ``env`` sets (to export in a shell or apply)."""
        return {k: self.env[k] for k in DISCOVERY_VARIABLES if k in self.env}

    def release(self) -> None:
        """Free the allocated domain id (no-op when the id was given or is the user's)."""
        if self.owns_domain:
            release_domain_id(self.domain_id)


def _user_values(base: Mapping[str, str]) -> dict[str, str]:
    """The discovery variables the user set (non-blank), validated as rcl/Fast DDS would."""
    user = {k: base[k].strip() for k in DISCOVERY_VARIABLES if base.get(k, "").strip()}
    rng = user.get("ROS_AUTOMATIC_DISCOVERY_RANGE")
    if rng is not None:
        if rng.upper() not in DISCOVERY_RANGES:
            raise RosEnvError(
                f"ROS_AUTOMATIC_DISCOVERY_RANGE={rng!r} must be one of {list(DISCOVERY_RANGES)} "
                "(unset it for localhost-only)"
            )
        user["ROS_AUTOMATIC_DISCOVERY_RANGE"] = rng.upper()
    dom = user.get("ROS_DOMAIN_ID")
    if dom is not None:
        if not dom.isdigit() or not 0 <= int(dom) <= ROS_DOMAIN_ID_MAX:
            raise RosEnvError(
                f"ROS_DOMAIN_ID={dom!r} must be an integer in [0, {ROS_DOMAIN_ID_MAX}] "
                "(unset it for a private one)"
            )
    return user


def ros_env(
    domain: int | None = None,
    base: Mapping[str, str] | None = None,
    *,
    private_domain: bool = True,
) -> RosEnv:
    """The ROS environment for anything this package starts: local unless the user asked.

    Each of :data:`DISCOVERY_VARIABLES` the user set (in ``base``) is kept as it is. Unset:

    * ``ROS_AUTOMATIC_DISCOVERY_RANGE`` = ``LOCALHOST`` (no multicast beyond the machine; the
      static peers, if the user gave some, are still contacted, as ROS documents);
    * ``ROS_DOMAIN_ID`` = a private id (``domain``, or one allocated here) while discovery stays
      on the machine; 0 (the ROS default) when the user's range or static peers reach beyond
      it, since the other machine cannot know a private id; 0 with ``private_domain=False``
      (nodes started by ``ros2 run``/``ros2 launch``, which must share one domain);
    * ``RMW_IMPLEMENTATION`` = ``rmw_fastrtps_cpp`` (the Kilted default, named explicitly).

    :param domain: the private domain id to use when one applies (allocate when None).
    :param base: the user's environment (default ``os.environ``); copied, not changed.
    :param private_domain: False: never a private id (user's value or the ROS default 0).
    :returns: the environment and the one-line :attr:`RosEnv.description` of it.
    :raises RosEnvError: when the user's range or domain id is not valid.
    """
    base = os.environ if base is None else base
    user = _user_values(base)
    env = dict(base)
    env.setdefault("PYTHONUNBUFFERED", "1")
    env.update(user)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = user.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    peers = tuple(p.strip() for p in user.get("ROS_STATIC_PEERS", "").split(";") if p.strip())
    if "ROS_STATIC_PEERS" not in user:
        env.pop("ROS_STATIC_PEERS", None)
    rng = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    local = rng in ("LOCALHOST", "OFF") and not peers
    owns = False
    if "ROS_DOMAIN_ID" in user:
        domain_id, source = int(user["ROS_DOMAIN_ID"]), "yours"
    elif local and private_domain:
        source = "private"
        if domain is None:
            domain_id, owns = allocate_domain_id(), True
        else:
            domain_id = int(domain)
    else:
        domain_id, source = ROS_DEFAULT_DOMAIN_ID, "ROS default"
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["RMW_IMPLEMENTATION"] = user.get("RMW_IMPLEMENTATION", DEFAULT_RMW)
    return RosEnv(
        env=env,
        domain_id=domain_id,
        discovery_range=rng,
        static_peers=peers,
        rmw_implementation=env["RMW_IMPLEMENTATION"],
        from_user=frozenset(user),
        owns_domain=owns,
        domain_source=source,
    )


def local_ros_env(domain: int, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``ros_env(domain, base).env``: the environment for child processes (see :func:`ros_env`).

    Kept for the launcher; unlike its first version it keeps the user's discovery variables.
    """
    return ros_env(domain, base).env


@contextmanager
def applied(ros: RosEnv) -> Iterator[None]:
    """Set the discovery variables of ``ros`` in ``os.environ``, restore them on exit.

    rcl reads them when a context is initialised (and the rmw library is chosen at the first
    one), so wrapping ``rclpy.init`` in this is enough; the process environment is left as it was.
    """
    with _ENV_LOCK:
        saved = {k: os.environ.get(k) for k in DISCOVERY_VARIABLES}
        try:
            for k in DISCOVERY_VARIABLES:
                if k in ros.env:
                    os.environ[k] = ros.env[k]
                else:
                    os.environ.pop(k, None)
            yield
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def init_context(
    domain: int | None = None,
    *,
    args: list[str] | None = None,
    context: Any = None,
    base: Mapping[str, str] | None = None,
    private_domain: bool = True,
) -> tuple[Any, RosEnv]:
    """Initialise an rclpy context with the environment of :func:`ros_env`.

    Every in-process context of the package (the demo's monitor, tests, benchmarks, nodes)
    goes through this, so it is localhost-only unless the user set discovery.

    :param domain: private domain id (see :func:`ros_env`; allocated when None and needed).
    :param args: command-line arguments for ``rclpy.init`` (``--ros-args ...``).
    :param context: an uninitialised ``rclpy.context.Context`` (a new one when None).
    :param base: the user's environment (default ``os.environ``).
    :param private_domain: see :func:`ros_env`.
    :returns: ``(context, ros_env)``; end it with :func:`shutdown_context`.
    """
    import rclpy
    from rclpy.context import Context

    ros = ros_env(domain, base, private_domain=private_domain)
    ctx = Context() if context is None else context
    try:
        with applied(ros):
            rclpy.init(args=args, context=ctx, domain_id=ros.domain_id)
    except BaseException:
        ros.release()
        raise
    return ctx, ros


def shutdown_context(context: Any, ros: RosEnv | None = None) -> None:
    """Shut down a context from :func:`init_context` (if still up) and free its domain id."""
    import rclpy

    try:
        if context.ok():
            rclpy.shutdown(context=context)
    finally:
        if ros is not None:
            ros.release()
