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

from soft_gripper_ros.nodes.lockstep_ros import drain_users
from soft_gripper_ros.sim.shm import remove_own_segments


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


def _exit_now(code: int) -> None:
    """End the process at once (``os._exit``), its Fast DDS shared-memory segments unlinked
    first (``sim/shm.py``: the middleware teardown that would remove them is skipped)."""
    remove_own_segments()
    os._exit(code)


BUILDING_STOP_LINE = b"[stop watchdog] stopped while the node was being built: exit 0\n"
"""What a node process stopped during its construction writes to stderr before exiting 0."""


def _install_stop_handlers(building: Any = None) -> list[int]:
    """Replace rclpy's SIGINT/SIGTERM handlers by ones that only record the signal.

    :param building: an Event set while the node is being constructed: a stop then ends the
        process at once with exit code 0 (:data:`BUILDING_STOP_LINE`), as nothing was published
        and no device is live yet. Before, the stop waited for the watchdog's 1.8 s, and under a
        doubled load (16 processes starting on 2 cores) its thread ran late: 2.95 s.
    :returns: a list that is non-empty once a stop was requested (truthy: stop).
    """
    import signal

    from rclpy.signals import uninstall_signal_handlers

    uninstall_signal_handlers()
    requested: list[int] = []

    def handler(signum: int, frame: Any) -> None:
        requested.append(signum)
        if building is not None and building.is_set():
            os.write(2, BUILDING_STOP_LINE)  # not print: this may interrupt a print
            _exit_now(0)

    handler.records_stop = True  # type: ignore[attr-defined]
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)
    return requested


STOP_GRACE_S = 1.8
"""A node process that has not closed its node this long after SIGINT/SIGTERM prints every
thread's stack and exits 1 (:func:`_start_stop_watchdog`)."""

HUNG_STOP_S = 10.0
"""A node process whose stop was handled (the Python handler ran) but whose node has still not
closed this long after SIGINT/SIGTERM (a ``close()`` or an executor shutdown that does not come
back) prints every thread's stack again and exits 1: a stop is reported as hung, never left to
run on (a test harness or launcher would otherwise wait for its SIGKILL, with no trace). Ten
times any close measured here (the recorder's bag footer included: < 0.5 s under load)."""

_WAKEUP: list[Any] = []  # the socket pair of the stop watchdog (kept open for the process)


def _start_stop_watchdog(
    closed: Any, building: Any, handled: list[int], phases: dict[str, float]
) -> None:
    """Bound the time from a stop signal to the process's end, even with a stuck main thread.

    CPython runs a Python signal handler only when the main thread returns to the interpreter
    loop: a main thread stuck in a C call that releases the GIL (a wait inside DDS that never
    returns) ignores SIGTERM. The C handler still writes the signal number to the wakeup fd
    (``signal.set_wakeup_fd``), which a daemon thread waits on: once a SIGINT/SIGTERM arrived,
    if ``closed`` (an Event the runner sets once the node is closed) is not set within
    :data:`STOP_GRACE_S`, it dumps every thread's stack to stderr (the node's log) and ends the
    process with exit code 1: a stop that hung is reported, and takes at most ~2 s. Once the
    Python handler ran, the stop is left to the runner (a close that is slow under load is not
    a hang), with every thread's stack and the stop's phase times (``phases``: name ->
    monotonic time) in the log at :data:`STOP_GRACE_S`, and bounded: a node that has still not
    closed :data:`HUNG_STOP_S` after the signal (a ``close()`` or an executor shutdown that does
    not come back) ends with exit code 1 and its stacks again. A main thread that holds the GIL
    in C before the handler could run is beyond it (no Python runs at all); the launcher's
    SIGKILL ends it. While ``building`` is set (the node's constructor runs: numba compiles the
    plant's kernels for seconds in C) nothing was published yet: the process ends with exit
    code 0 and one line (from the signal handler itself, or from here if no Python ran since).
    """
    import faulthandler
    import signal
    import socket
    import threading

    r, w = socket.socketpair()
    w.setblocking(False)
    try:
        signal.set_wakeup_fd(w.fileno(), warn_on_full_buffer=False)
    except ValueError:  # not the main thread (a test calling run_node): no watchdog
        r.close()
        w.close()
        return
    _WAKEUP[:] = [r, w]
    stops = {int(signal.SIGINT), int(signal.SIGTERM)}

    def watch() -> None:
        while True:
            try:
                data = r.recv(64)
            except OSError:
                return
            if not data:
                return
            if stops.intersection(data):
                break
        t_signal = time.monotonic()

        def say(text: str) -> None:
            times = ", ".join(f"{k} +{v - t_signal:.2f} s" for k, v in dict(phases).items())
            print(
                f"[stop watchdog] {text} ({times or 'still in its loop'}); every thread's stack "
                "follows",
                file=sys.stderr,
                flush=True,
            )
            faulthandler.dump_traceback(file=sys.stderr, all_threads=True)
            sys.stderr.flush()

        if closed.wait(STOP_GRACE_S):
            return
        if handled and not building.is_set():
            # the Python handler ran, so the main thread is not stuck where no handler runs: a
            # slow close on a loaded machine is left to finish, with where it is in the log, up
            # to HUNG_STOP_S
            say(
                f"the node has not closed {STOP_GRACE_S:g} s after the stop signal; the stop goes on"
            )
            if closed.wait(max(0.0, HUNG_STOP_S - (time.monotonic() - t_signal))):
                return
            say(
                f"the node did not close within {HUNG_STOP_S:g} s of the stop signal: the stop hung, exit 1"
            )
            _exit_now(1)
        if building.is_set():  # the handler's own exit did not run (no Python ran since)
            os.write(2, BUILDING_STOP_LINE)
            _exit_now(0)
        say(
            f"the node did not close within {STOP_GRACE_S:g} s of the stop signal (its main "
            "thread is stuck): exit 1"
        )
        _exit_now(1)

    threading.Thread(target=watch, name="stop-watchdog", daemon=True).start()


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
    :param fast_exit: end the process here (``os._exit``) once the node is closed, with the
        exit code, without the middleware teardown (see the end of this function) nor the
        interpreter's (0.3-0.8 s per node: numba/llvmlite finalizers in the plant; a SIGTERM of
        the whole graph on 2 cores took over 2 s). Only for a node process's ``main``.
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
    import threading

    closed = threading.Event()
    building = threading.Event()
    building.set()
    phases: dict[str, float] = {}

    # a node process's main (fast_exit) ends at once when stopped while being built; a caller
    # in-process (a test) gets the normal path (the factory's return or error)
    stop = _install_stop_handlers(building if fast_exit else None)
    if fast_exit:
        # a node process: a native crash (SIGSEGV, SIGABRT in rclpy, Fast DDS or a compiled
        # kernel) prints every thread's Python stack into the node's log before the process
        # dies, instead of a bare exit code -11
        import faulthandler

        faulthandler.enable(file=sys.stderr, all_threads=True)
        _start_stop_watchdog(closed, building, stop, phases)
    node: Node | None = None
    code = 0
    try:
        try:
            node = factory()
            building.clear()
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
        # the node's MessageInfo callbacks (users' messages on command topics) live on side
        # nodes that no executor spins (rclpy 9.1's EventsExecutor raises SystemError on
        # them): their subscriptions are drained by direct takes, at most every 10 ms, after
        # the executor's events (a running bench's ticks) and at least every 50 ms. The take is
        # cheap; a wake-up only to drain is not: a 10 ms spin timeout woke each such process
        # once per tick at x1 and 100 times a second while paused (session 11: ~3 % of a core
        # each, idle)
        side = [sub for n in getattr(node, "message_info_nodes", ()) for sub in n.subscriptions]
        try:
            # spin_once in a loop: rclpy 9.1's EventsExecutor.spin() did not deliver
            # subscriptions across processes here (measured), spin_once does.
            next_side = 0.0
            while rclpy.ok() and not stop:
                if not side:
                    ex.spin_once(timeout_sec=0.1)
                    continue
                ex.spin_once(timeout_sec=0.05)
                now = time.monotonic()
                if now >= next_side:  # users' messages: looked at every 10 ms of wall time
                    drain_users(side)
                    next_side = now + 0.01
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            ex.shutdown()
    except Exception as exc:  # noqa: BLE001 - last-resort report with context, then exit 1
        if rclpy.ok() and not stop:
            print(f"[{getattr(factory, '__name__', 'node')}] fatal: {exc!r}", file=sys.stderr)
            code = 1
        # else: a signal shut the context down while a callback ran ("context is invalid"):
        # that is the requested clean stop, exit 0
    finally:
        phases["loop left"] = time.monotonic()
        if node is not None:
            close = getattr(node, "close", None)
            if callable(close):
                close()
            phases["node closed"] = time.monotonic()
        if fast_exit:
            # the node is closed (devices safe, the recorder's bag complete): the process ends
            # here, without the middleware teardown (destroy_node, rclpy.shutdown: Fast DDS
            # deleting its entities). That teardown holds the GIL, so nothing in the process can
            # bound it, and with a dead peer it took ~2 s (every node of a graph with a killed
            # plant ended 2.1-2.7 s after a SIGTERM); its peers learn of the end by the DDS
            # lease, as after a kill
            closed.set()
        else:
            if node is not None:
                node.destroy_node()
            if rclpy.ok():
                rclpy.shutdown()
            closed.set()
    if fast_exit:
        sys.stdout.flush()
        sys.stderr.flush()
        _exit_now(code)
    return code
