"""``bench_all``: several bench participants in one process on one executor (ROS 2 composition).

``bench_all --ros-args -p roles:="[valve_bank, plant, sensors, controller]" --params-file F``
hosts each role as its own node (same node names, parameters and topics as the separate
executables, so a params file written for those works unchanged) on one
``SingleThreadedExecutor``; a user chooses between this and one process per node. Parameters of
this process node (``bench_all``): ``roles``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from soft_gripper_ros.nodes.params import ParameterError, ParamSpec, declare_and_read
from soft_gripper_ros.nodes.roles import NODE_NAMES, make_node
from soft_gripper_ros.nodes.runner import with_sim_time

PARAMS = [
    ParamSpec(
        "roles",
        ["valve_bank", "plant", "sensors", "controller"],
        f"Participant roles hosted in this process, any of {sorted(NODE_NAMES)}.",
    ),
    ParamSpec(
        "with_clock", False, "Also host sim_clock (and the recorder with with_recorder) here."
    ),
    ParamSpec("with_recorder", False, "Also host the recorder in this process."),
]


def main(args: Sequence[str] | None = None) -> int:
    """Console script ``bench_all``."""
    argv = with_sim_time(args)
    rclpy.init(args=argv)
    nodes = []
    code = 0
    try:
        host = rclpy.create_node("bench_all")
        nodes.append(host)
        try:
            p = declare_and_read(host, PARAMS)
            unknown = [r for r in p["roles"] if r not in NODE_NAMES]
            if unknown:
                raise ParameterError(
                    f"roles={p['roles']} has unknown roles {unknown}; allowed {sorted(NODE_NAMES)}"
                )
            if p["with_clock"]:
                from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

                nodes.append(SimClockNode())
            for role in p["roles"]:
                nodes.append(make_node(role))
            if p["with_recorder"]:
                from soft_gripper_ros.nodes.recorder_node import RecorderNode

                nodes.append(RecorderNode())
        except (ParameterError, ValueError) as exc:
            print(f"[bench_all] invalid configuration: {exc}", file=sys.stderr, flush=True)
            return 2
        ex = SingleThreadedExecutor()
        for n in nodes:
            ex.add_node(n)
        try:
            while rclpy.ok():
                ex.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            ex.shutdown()
    except Exception as exc:  # noqa: BLE001 - last-resort report, then exit 1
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
