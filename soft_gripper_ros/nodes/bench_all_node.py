"""``bench_all``: several bench participants in one process (ROS 2 composition).

``bench_all --ros-args --params-file F`` hosts the bench roles as their own nodes (same node
names, parameters and topics as the separate executables, so the params file written for those
works unchanged). Parameters of the process node ``bench_all``:

* ``roles`` — the roles hosted here (default every role of the E-Gripper bench);
* ``mode`` — ``graph`` (default): the process is the whole bench: the in-process lockstep graph
  steps the participants (:mod:`soft_gripper_ros.nodes.graph_host`), publishes ``/clock`` and
  every output, and records the bag itself (``with_recorder``); the ``/sim_clock`` and
  ``/recorder`` sections of the params file configure it. ``nodes``: each role is a lockstep
  node on one executor, next to a ``sim_clock`` (``with_clock``) and ``recorder``
  (``with_recorder``) in the same process, talking over ``/sim/tick`` like separate processes;
* ``with_clock``, ``with_recorder`` (see ``mode``).
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from soft_gripper_ros.nodes.params import ParameterError, ParamSpec, declare_and_read
from soft_gripper_ros.nodes.roles import EXECUTABLES, NODE_NAMES, make_node, role_factory
from soft_gripper_ros.nodes.runner import with_sim_time

PARAMS = [
    ParamSpec(
        "roles",
        ["valve_bank", "plant", "sensors", "controller"],
        f"Participant roles hosted in this process, any of {sorted(NODE_NAMES)}.",
    ),
    ParamSpec(
        "mode",
        "graph",
        "graph: in-process lockstep graph (fast); nodes: lockstep nodes over /sim/tick.",
        choices=("graph", "nodes"),
    ),
    ParamSpec("with_clock", True, "Host sim_clock here (mode nodes; graph mode is its own clock)."),
    ParamSpec("with_recorder", False, "Record the bag in this process (/recorder parameters)."),
]


def _graph_mode(p: dict, nodes: list) -> int:
    from soft_gripper_ros.nodes.graph_host import GraphHost
    from soft_gripper_ros.nodes.recorder_node import PARAMS as RECORDER_PARAMS
    from soft_gripper_ros.nodes.sim_clock_node import PARAMS as CLOCK_PARAMS

    clock = rclpy.create_node("sim_clock")
    nodes.append(clock)
    c = declare_and_read(clock, [s for s in CLOCK_PARAMS if s.name != "participants"])
    parts, part_nodes = [], []
    for role in p["roles"]:
        name = role if role in EXECUTABLES else NODE_NAMES[role]
        node = rclpy.create_node(name)
        nodes.append(node)
        r, bench = EXECUTABLES[name]
        parts.append(role_factory(r, name, bench)(node))
        part_nodes.append(node)
    recorder = None
    topics: list[str] = []
    if p["with_recorder"]:
        from soft_gripper_ros.bag.recorder import RecorderCore

        rec = rclpy.create_node("recorder")
        nodes.append(rec)
        r = declare_and_read(rec, RECORDER_PARAMS)
        topics = list(r["topics"])
        recorder = RecorderCore.create(
            r["output"],
            compression=None if r["compression"] == "none" else r["compression"],
            overwrite=r["overwrite"],
        )
    host = GraphHost(
        parts,
        part_nodes,
        int(round(c["tick_period_s"] * 1e9)),
        clock,
        topics or None,
        recorder,
    )
    host.adopt_clocks([n for n in nodes if n not in host.nodes])  # bench_all, recorder
    ex = SingleThreadedExecutor()
    for n in nodes:
        ex.add_node(n)
    nodes.extend(host.side_nodes.values())  # destroyed with the others; no executor spins them
    log = clock.get_logger()
    log.info(
        f"graph mode: {[n.get_name() for n in part_nodes]} in one process, tick "
        f"{c['tick_period_s'] * 1e3:g} ms, real_time_factor {c['real_time_factor']:g}"
    )
    log.info("all participants ready")  # the same line as sim_clock's (perf.loop reads it)
    published: dict[str, int] = {}
    t0 = time.monotonic()
    try:

        def count(tick, name, outs) -> None:
            for o in outs:
                if not o.topic.startswith("/_"):
                    published[o.topic] = published.get(o.topic, 0) + 1

        host.graph.observers.append(count)
        host.run(
            lambda t: ex.spin_once(timeout_sec=t),
            c["real_time_factor"],
            c["max_sim_time_s"],
            lambda: not rclpy.ok(),
        )
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        wall = time.monotonic() - t0
        if recorder is not None:
            recorder.finish()
        ex.shutdown()
    sim = host.sim_time_s
    log.info(f"run finished: {sim:.3f} s simulated, {wall:.3f} s wall (x{sim / wall:.2f})")
    if c["summary_file"]:
        with open(c["summary_file"], "w", encoding="utf-8") as f:
            json.dump(
                {
                    "last_tick": host.graph.tick_index,
                    "sim_time_s": sim,
                    "wall_s_from_tick0": wall,
                    "published": published,
                },
                f,
                indent=1,
                sort_keys=True,
            )
    return 0


def _nodes_mode(p: dict, nodes: list) -> int:
    if p["with_clock"]:
        from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

        nodes.append(SimClockNode())
    for role in p["roles"]:
        nodes.append(make_node(role))
    if p["with_recorder"]:
        from soft_gripper_ros.nodes.recorder_node import RecorderNode

        nodes.append(RecorderNode())
    ex = SingleThreadedExecutor()
    for n in nodes:
        ex.add_node(n)
        for side in getattr(n, "message_info_nodes", ()):  # users' command subscriptions
            ex.add_node(side)
    try:
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        ex.shutdown()
    return 0


def main(args: Sequence[str] | None = None) -> int:
    """Console script ``bench_all``."""
    from rclpy.utilities import get_default_context

    from soft_gripper_ros.sim.domain import init_context

    init_context(args=with_sim_time(args), context=get_default_context(), private_domain=False)
    nodes: list = []
    code = 0
    try:
        host = rclpy.create_node("bench_all")
        nodes.append(host)
        try:
            p = declare_and_read(host, PARAMS)
            unknown = [r for r in p["roles"] if r not in NODE_NAMES and r not in EXECUTABLES]
            if unknown:
                raise ParameterError(
                    f"roles={p['roles']} has unknown roles {unknown}; allowed "
                    f"{sorted(NODE_NAMES)} or executables {sorted(EXECUTABLES)}"
                )
            run = _graph_mode if p["mode"] == "graph" else _nodes_mode
        except (ParameterError, ValueError) as exc:
            print(f"[bench_all] invalid configuration: {exc}", file=sys.stderr, flush=True)
            return 2
        try:
            code = run(p, nodes)
        except (ParameterError, ValueError) as exc:
            if not rclpy.ok():
                return 0
            print(f"[bench_all] invalid configuration: {exc}", file=sys.stderr, flush=True)
            return 2
    except Exception as exc:  # noqa: BLE001 - last-resort report, then exit 1
        if rclpy.ok():
            print(f"[bench_all] fatal: {exc!r}", file=sys.stderr)
            code = 1
    finally:
        for n in reversed(nodes):
            close = getattr(n, "close", None)
            if callable(close):
                close()
            n.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code


if __name__ == "__main__":
    sys.exit(main())
