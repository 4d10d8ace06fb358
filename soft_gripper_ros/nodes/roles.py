"""The bench executables: one generic node per participant role, parameters per role.

``valve_bank``, ``<gripper>_plant`` (``egripper_plant``), ``bench_sensors``,
``grasp_controller`` are each a :class:`~soft_gripper_ros.nodes.host.ParticipantNode` around the
participant :func:`~soft_gripper_ros.sim.participants.grippers.build_participant` makes for the
role from the node's ``bench_config``; ``bench_all`` hosts several roles in one process.
Parameters (read-only, validated at start-up: name, value and range in the error):

* every role: ``participant_name``, ``bench_config``, ``diagnostics_period_s`` (default: the
  bench file's), ``clock_timeout_s`` (the clock watchdog, :mod:`.lockstep_ros`);
* ``bench_sensors``: ``seed``;
* ``grasp_controller``: ``sequences_file``, ``cancel_action``, ``autostart``,
  ``status_period_s``, ``stop_when_done``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node

from soft_gripper_ros.nodes.host import ParticipantNode
from soft_gripper_ros.nodes.params import (
    BENCH_CONFIG_PARAM,
    DIAGNOSTICS_PERIOD_PARAM,
    ParamSpec,
    declare_and_read,
    participant_param,
)
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.sim.participants.grippers import (
    GRIPPERS,
    BuildOptions,
    build_participant,
    gripper,
)

NODE_NAMES: dict[str, str] = dict(gripper("egripper").roles)
"""ROS node name (and executable) of each role of the default gripper."""

EXECUTABLES: dict[str, tuple[str, str]] = {
    node: (role, spec.bench_config) for spec in GRIPPERS.values() for role, node in spec.roles
}
"""Executable (= node name) -> (role, default bench config), for every gripper."""

CONTROLLER_PARAMS = [
    ParamSpec(
        "sequences_file", "", "Sequence definitions (file in config/ or a path); '' = the bench's."
    ),
    ParamSpec(
        "cancel_action",
        "hold",
        "What `cancel` does: hold the setpoints or vent all.",
        choices=("hold", "vent"),
    ),
    ParamSpec(
        "autostart", [], "Sequences to run one after the other from tick 0.", kind="string_array"
    ),
    ParamSpec(
        "status_period_s",
        0.5,
        "Status heartbeat period in simulated time [s].",
        low=0.001,
        high=3600.0,
    ),
    ParamSpec(
        "stop_when_done",
        False,
        "Ask sim_clock to end the run (one final tick, then stop) when autostart is done.",
    ),
]

SENSOR_PARAMS = [
    ParamSpec("seed", 1, "Seed of every sensor's noise generator.", low=0, high=2**62),
]


def role_factory(role: str, node_name: str, bench_config: str = "bench.yaml"):
    """A factory for :class:`ParticipantNode`: declares the role's parameters, builds it."""

    def factory(node: Node) -> Any:
        from dataclasses import replace

        from soft_gripper_ros.sim.config import load_bench_config

        specs = [participant_param(node_name), replace(BENCH_CONFIG_PARAM, default=bench_config)]
        if role in ("sensors", "camera"):
            specs += SENSOR_PARAMS
        if role == "controller":
            specs += CONTROLLER_PARAMS
        p = declare_and_read(node, specs)
        bench = load_bench_config(p["bench_config"])
        # the node's diagnostics_period_s (config/nodes.yaml) overrides the bench file's value
        period = replace(
            DIAGNOSTICS_PERIOD_PARAM, default=float(bench.get("diagnostics_period_s", 1.0))
        )
        bench = {**bench, "diagnostics_period_s": declare_and_read(node, [period])[period.name]}
        options = BuildOptions(
            seed=p.get("seed"),
            autostart=tuple(p.get("autostart", ())),
            stop_when_done=bool(p.get("stop_when_done", False)),
            sequences_file=p.get("sequences_file") or None,
            cancel_action=p.get("cancel_action"),
            status_period_s=p.get("status_period_s"),
        )
        return build_participant(role, bench, options)

    return factory


def make_node(role: str, node_name: str | None = None, **kwargs: Any) -> ParticipantNode:
    """The node of ``role`` (parameters from the command line / params file).

    :param role: a role of the default gripper, or the node name of any gripper's participant
        (an executable name, e.g. ``hv_amplifier``).
    """
    if role in EXECUTABLES:
        name = node_name or role
        role, bench = EXECUTABLES[role]
    else:
        name = node_name or NODE_NAMES[role]
        bench = EXECUTABLES.get(name, (role, "bench.yaml"))[1]
    return ParticipantNode(role_factory(role, name, bench), name, **kwargs)


def executable_main(executable: str, args: Sequence[str] | None = None) -> int:
    """``main`` of the executable ``executable`` (a participant's node name)."""
    if executable not in EXECUTABLES:
        raise ValueError(f"executable={executable!r} must be one of {sorted(EXECUTABLES)}")

    def factory() -> ParticipantNode:
        return make_node(executable)

    factory.__name__ = executable
    # run_node picks the SingleThreadedExecutor for nodes with external inputs (MessageInfo)
    return run_node(factory, args, fast_exit=True)


def _main(role: str, args: Sequence[str] | None) -> int:
    return executable_main(NODE_NAMES[role], args)


def valve_bank_main(args: list[str] | None = None) -> int:
    """Console script ``valve_bank``."""
    return _main("valve_bank", args)


def plant_main(args: list[str] | None = None) -> int:
    """Console script ``egripper_plant``."""
    return _main("plant", args)


def sensors_main(args: list[str] | None = None) -> int:
    """Console script ``bench_sensors``."""
    return _main("sensors", args)


def controller_main(args: list[str] | None = None) -> int:
    """Console script ``grasp_controller``."""
    return _main("controller", args)


if __name__ == "__main__":
    # python -m soft_gripper_ros.nodes.roles <executable> [--ros-args ...] (the launcher's
    # fallback for a role whose console script is not installed)
    if len(sys.argv) > 1 and sys.argv[1] in EXECUTABLES:
        sys.exit(executable_main(sys.argv[1], [sys.argv[1], *sys.argv[2:]]))
    sys.exit(controller_main())
