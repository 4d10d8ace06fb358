"""The E-Gripper bench as ``soft-gripper demo`` runs it: every node its own process.

    ros2 launch soft_gripper_ros bench.launch.py                      # idle bench, wall-clock pace
    ros2 launch soft_gripper_ros bench.launch.py \\
        autostart:=response_time_test,sphere_grasp_load_test real_time_factor:=0.0

Arguments: ``autostart`` (comma-separated sequence names run from tick 0, default none: send
``/grasp/command`` yourself), ``real_time_factor`` (1.0 = wall-clock pace, 0 = as fast as
possible), ``seed`` (sensor noise), ``record`` (true: the recorder is a lockstep participant and
writes ``<output>/bag``), ``output`` (run directory, default ``bench_<time>``),
``max_sim_time_s`` (0 = none), ``stop_when_done`` (the clock ends the run after the autostart
sequences, as the demo does), ``nodes`` (``all``; ``hardware``: sim_clock and the bench nodes
only, ``control``: grasp_controller and recorder only -- the two halves on two machines).

Same executables and parameter files as the Python launcher (``soft_gripper_ros/demo.py``
``bench_processes``): ``config/nodes.yaml`` with this run's values written to
``<output>/params.yaml`` (a params file wins over ``-p`` in rcl, so the run's values go into the
file), ``tick_period_s`` from ``config/bench.yaml``. ``test/test_launch_file.py`` checks both.

Discovery is localhost-only unless you set ``ROS_AUTOMATIC_DISCOVERY_RANGE`` /
``ROS_STATIC_PEERS`` (``soft_gripper_ros.sim.domain.ros_env``, printed at start);
``ROS_DOMAIN_ID`` is yours (default 0) so ``ros2 topic`` in another shell joins the graph.
"""

from __future__ import annotations

import os
from datetime import datetime

import yaml
from launch.actions import (
    DeclareLaunchArgument,
    LogInfo,
    OpaqueFunction,
    SetEnvironmentVariable,
    Shutdown,
)
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = "soft_gripper_ros"
NODES_FILE = "nodes.yaml"
BENCH_FILE = "bench.yaml"
HARDWARE_EXECUTABLES = (
    "fault_injector",
    "valve_bank",
    "egripper_plant",
    "bench_sensors",
    "egripper_shape_view",
)
"""The E-Gripper bench's participants besides the controller (grippers.GRIPPERS['egripper'],
the camera left out as in config/bench.yaml disabled_roles)."""
NODE_SETS = ("all", "hardware", "control")

ARGUMENTS = {
    "autostart": ("", "comma-separated sequences run from tick 0 (config/sequences.yaml)"),
    "real_time_factor": ("1.0", "1.0 = wall-clock pace, 0 = as fast as possible"),
    "seed": ("1", "sensor noise seed"),
    "record": ("true", "record every bench topic to <output>/bag"),
    "output": ("", "run directory (default bench_<time>)"),
    "max_sim_time_s": ("0.0", "stop ticking at this simulated time [s]; 0 = never"),
    "stop_when_done": ("false", "end the run when the autostart sequences are done"),
    "nodes": ("all", "all | hardware (sim_clock + bench nodes) | control (controller + recorder)"),
}


def _config_dir() -> str:
    """config/ of the installed package (SOFT_GRIPPER_CONFIG_DIR overrides, as paths.py does)."""
    override = os.environ.get("SOFT_GRIPPER_CONFIG_DIR")
    if override:
        return override
    from ament_index_python.packages import get_package_share_directory

    return os.path.join(get_package_share_directory(PACKAGE), "config")


def _flag(text: str) -> bool:
    return text.strip().lower() in ("true", "1", "yes", "on")


def _run_parameters(
    autostart: list[str],
    real_time_factor: float,
    seed: int,
    record: bool,
    output: str,
    max_sim_time_s: float,
    stop_when_done: bool,
    tick_period_s: float,
    topics: list[str],
) -> dict[str, dict[str, object]]:
    """This run's values per node, over config/nodes.yaml (the demo's bench_processes values)."""
    participants = [*HARDWARE_EXECUTABLES, "grasp_controller"] + (["recorder"] if record else [])
    return {
        "sim_clock": {
            "participants": participants,
            "tick_period_s": tick_period_s,
            "real_time_factor": real_time_factor,
            "max_sim_time_s": max_sim_time_s,
        },
        "bench_sensors": {"seed": seed},
        "grasp_controller": (
            {"autostart": autostart, "stop_when_done": stop_when_done} if autostart else {}
        ),
        "recorder": {"output": os.path.join(output, "bag"), "topics": topics},
    }


def _launch_setup(context, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003 (launch API)
    from soft_gripper_ros.demo import bench_topics
    from soft_gripper_ros.sim.domain import ros_env

    def arg(name: str) -> str:
        return LaunchConfiguration(name).perform(context)

    config = _config_dir()
    with open(os.path.join(config, BENCH_FILE), encoding="utf-8") as f:
        tick_period_s = float(yaml.safe_load(f)["tick_period_s"])
    with open(os.path.join(config, NODES_FILE), encoding="utf-8") as f:
        params = yaml.safe_load(f)
    nodes = arg("nodes")
    if nodes not in NODE_SETS:
        raise ValueError(f"nodes:={nodes!r} must be one of {list(NODE_SETS)}")
    hardware, control = nodes in ("all", "hardware"), nodes in ("all", "control")
    output = os.path.abspath(arg("output") or datetime.now().strftime("bench_%Y%m%d_%H%M%S"))
    record = _flag(arg("record"))
    run = _run_parameters(
        autostart=[s.strip() for s in arg("autostart").split(",") if s.strip()],
        real_time_factor=float(arg("real_time_factor")),
        seed=int(arg("seed")),
        record=record,
        output=output,
        max_sim_time_s=float(arg("max_sim_time_s")),
        stop_when_done=_flag(arg("stop_when_done")),
        tick_period_s=tick_period_s,
        topics=bench_topics(),
    )
    for node, values in run.items():
        params.setdefault(f"/{node}", {}).setdefault("ros__parameters", {}).update(values)
    os.makedirs(output, exist_ok=True)
    params_path = os.path.join(output, "params.yaml")
    with open(params_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(params, f, sort_keys=False)

    ros = ros_env(private_domain=False)
    actions: list = [SetEnvironmentVariable(k, v) for k, v in ros.ros_variables().items()]
    actions.append(LogInfo(msg=f"{ros.description}; parameters {params_path}"))

    stop_when_done = _flag(arg("stop_when_done"))

    def node(executable: str) -> Node:
        # the clock exits once the run is finished (stop_when_done): end the launch with it,
        # so every node gets SIGINT and the recorder closes the bag, as the demo does
        on_exit = (
            [Shutdown(reason="sim_clock finished the run")]
            if executable == "sim_clock" and stop_when_done
            else None
        )
        return Node(
            package=PACKAGE,
            executable=executable,
            parameters=[params_path],
            output="screen",
            emulate_tty=True,
            on_exit=on_exit,
        )

    if hardware:
        actions += [
            node("sim_clock"),
            node("fault_injector"),
            node("valve_bank"),
            node("egripper_plant"),
            node("bench_sensors"),
            node("egripper_shape_view"),
        ]
    if control:
        actions.append(node("grasp_controller"))
        if record:
            actions.append(node("recorder"))
    return actions


def generate_launch_description() -> LaunchDescription:
    """``ros2 launch soft_gripper_ros bench.launch.py``."""
    declared = [
        DeclareLaunchArgument(name, default_value=default, description=description)
        for name, (default, description) in ARGUMENTS.items()
    ]
    return LaunchDescription([*declared, OpaqueFunction(function=_launch_setup)])
