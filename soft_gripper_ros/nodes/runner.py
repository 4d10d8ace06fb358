"""``main()`` plumbing shared by every node: init, executor, clean shutdown, exit codes.

Exit codes: 0 after SIGINT/SIGTERM or a normal end, 2 for invalid parameters or configuration
(the message names the parameter, value and allowed range), 1 for anything else.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node


def make_executor(kind: str | None = None) -> Any:
    """The executor for a node process.

    ``EventsExecutor`` (rclpy.experimental) measured 2-3x the throughput and half the latency of
    ``SingleThreadedExecutor`` across processes on this 2-core machine; set
    ``SOFT_GRIPPER_EXECUTOR=single`` to fall back.
    """
    kind = kind or os.environ.get("SOFT_GRIPPER_EXECUTOR", "events")
    if kind == "single":
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _install_stop_handlers() -> list[int]:
    """Replace rclpy's SIGINT/SIGTERM handlers by ones that only record the signal.

    :returns: a list that is non-empty once a stop was requested (truthy: stop).
    """
    import signal

    from rclpy.signals import uninstall_signal_handlers

    uninstall_signal_handlers()
    requested: list[int] = []

    def handler(signum: int, frame: Any) -> None:
        requested.append(signum)

    handler.records_stop = True  # type: ignore[attr-defined]
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)
    return requested


def _keep_recording_stops(requested: list[int]) -> None:
    """A node that installed its own SIGINT/SIGTERM handler (the recorder: it never interrupts
    a write) keeps it, chained after recording the signal, so an exception its handler causes
    in a running callback is still known as the requested stop (exit 0, not 1)."""
    import signal

    for sig in (signal.SIGINT, signal.SIGTERM):
        inner = signal.getsignal(sig)
        if getattr(inner, "records_stop", False) or not callable(inner):
            continue

        def chained(signum: int, frame: Any, inner: Any = inner) -> None:
            requested.append(signum)
            inner(signum, frame)

        chained.records_stop = True  # type: ignore[attr-defined]
        signal.signal(sig, chained)


def with_sim_time(args: Sequence[str] | None) -> list[str]:
    """Command-line args with ``use_sim_time:=true`` first, so a later user ``-p`` overrides it."""
    argv = list(sys.argv if args is None else args)
    return [argv[0] if argv else "node", "--ros-args", "-p", "use_sim_time:=true", *argv[1:]]


SIDE_BATCH = 200
"""At most this many users' messages taken per turn of the side executor (every 10 ms)."""


IDLE_TURNS = 3
"""Side-executor turns without a subscription callback after which a drain stops."""


def _drain(side: Any, lock: Any) -> None:
    """Run the side executor's ready callbacks (users' messages) until none is left, at most
    :data:`SIDE_BATCH`: a flood is taken as it arrives, so the per-tick policy (latest wins)
    sees the newest messages, not a backlog (one callback per turn took 100 messages/s)."""
    idle = 0
    for _ in range(SIDE_BATCH):
        before = getattr(lock, "external_callbacks", None)
        side.spin_once(timeout_sec=0.0)
        if before is None:
            return
        # a turn that ran no subscription callback (a guard condition, a service) does not mean
        # the queue is empty: stop after IDLE_TURNS such turns in a row
        idle = idle + 1 if lock.external_callbacks == before else 0
        if idle >= IDLE_TURNS:
            return


def run_node(
    factory: Callable[..., Node],
    args: Sequence[str] | None = None,
    use_sim_time: bool = True,
    executor: str | None = None,
    fast_exit: bool = False,
) -> int:
    """Create the node, spin it until shutdown, close it cleanly.

    :param factory: the node class (or a callable returning the node).
    :param args: command-line arguments (``sys.argv`` when None).
    :param use_sim_time: default ``use_sim_time`` to true (overridable with ``-p``).
    :param executor: ``events`` or ``single`` (default: $SOFT_GRIPPER_EXECUTOR or events).
    :param fast_exit: end the process here (``os._exit``) once the node is closed and the
        context shut down, with the exit code: a console script's interpreter teardown took
        0.3-0.8 s per node (numba/llvmlite finalizers in the plant), so a SIGTERM of the whole
        graph on 2 cores took over 2 s. Only for a node process's ``main``.
    :returns: the process exit code.
    """
    from rclpy.utilities import get_default_context

    from soft_gripper_ros.nodes.params import ParameterError
    from soft_gripper_ros.sim.domain import init_context

    argv = with_sim_time(args) if use_sim_time else list(sys.argv if args is None else args)
    # localhost-only discovery unless the user set it (a bare `ros2 run` stays on the machine);
    # the domain is the user's ROS_DOMAIN_ID (or ROS's default): peers must share it
    init_context(args=argv, context=get_default_context(), private_domain=False)
    # SIGINT/SIGTERM only ask the loop to stop: rclpy's own handlers would shut the context
    # down under a running callback ("publisher's context is invalid") and before close()
    stop = _install_stop_handlers()
    node: Node | None = None
    code = 0
    try:
        try:
            node = factory()
        except (ParameterError, ValueError) as exc:
            if stop or not rclpy.ok():
                return 0  # SIGINT/SIGTERM while the node was being built: a clean stop
            name = getattr(factory, "__name__", "node")
            print(f"[{name}] invalid configuration: {exc}", file=sys.stderr, flush=True)
            return 2
        except Exception:
            if stop or not rclpy.ok():
                return 0  # SIGINT/SIGTERM while the node was being built: a clean stop
            raise
        _keep_recording_stops(stop)
        if executor is None and getattr(node, "needs_message_info", False):
            # rclpy 9.1's EventsExecutor raises SystemError on callbacks taking MessageInfo,
            # which the external-input subscriptions need
            executor = "single"
        ex = make_executor(executor)
        ex.add_node(node)
        extra = list(getattr(node, "message_info_nodes", ()))
        side = None
        lock = getattr(node, "lock", None)
        if extra:
            # the node's MessageInfo callbacks (users' messages on command topics) on a
            # SingleThreadedExecutor beside the main one (rclpy 9.1's EventsExecutor raises
            # SystemError on them); a cheap executor: only those few subscriptions
            side = SingleThreadedExecutor()
            for n in extra:
                side.add_node(n)
        try:
            # spin_once in a loop: rclpy 9.1's EventsExecutor.spin() did not deliver
            # subscriptions across processes here (measured), spin_once does.
            next_side = 0.0
            while rclpy.ok() and not stop:
                if side is None:
                    ex.spin_once(timeout_sec=0.1)
                    continue
                ex.spin_once(timeout_sec=0.01)
                now = time.monotonic()
                if now >= next_side:  # users' messages: looked at every 10 ms of wall time
                    _drain(side, lock)
                    next_side = now + 0.01
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            ex.shutdown()
            if side is not None:
                side.shutdown()
    except Exception as exc:  # noqa: BLE001 - last-resort report with context, then exit 1
        if rclpy.ok() and not stop:
            print(f"[{getattr(factory, '__name__', 'node')}] fatal: {exc!r}", file=sys.stderr)
            code = 1
        # else: a signal shut the context down while a callback ran ("context is invalid"):
        # that is the requested clean stop, exit 0
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if callable(close):
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    if fast_exit:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code
