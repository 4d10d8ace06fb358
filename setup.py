"""ament_python package soft_gripper_ros.

Scripts go to ``lib/soft_gripper_ros`` (setup.cfg) so ``ros2 run soft_gripper_ros <name>``
finds them after ``colcon build``; ``pip install`` puts the same console scripts on the venv's PATH.
ROS packages are deliberately absent from ``install_requires``: on a ROS 2 install they come from
the distro (package.xml), in the venv from requirements-ros.txt; setuptools' script wrappers
would refuse to start if a listed requirement were missing.
"""

import os
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "soft_gripper_ros"

EXECUTABLES = {
    "soft-gripper": "soft_gripper_ros.cli:main",
    "sim_clock": "soft_gripper_ros.nodes.sim_clock_node:main",
    "valve_bank": "soft_gripper_ros.nodes.valve_bank_node:main",
    "egripper_plant": "soft_gripper_ros.nodes.plant_node:main",
    "bench_sensors": "soft_gripper_ros.nodes.sensors_node:main",
    "grasp_controller": "soft_gripper_ros.nodes.controller_node:main",
    "recorder": "soft_gripper_ros.nodes.recorder_node:main",
    "player": "soft_gripper_ros.nodes.player_node:main",
    "bench_all": "soft_gripper_ros.nodes.bench_all_node:main",
    "hv_amplifier": "soft_gripper_ros.nodes.dea_nodes:hv_amplifier_main",
    "dea_plant": "soft_gripper_ros.nodes.dea_nodes:dea_plant_main",
    "bench_camera": "soft_gripper_ros.nodes.dea_nodes:bench_camera_main",
    "dea_controller": "soft_gripper_ros.nodes.dea_nodes:dea_controller_main",
    # every other gripper participant: the generic host by node name (nodes/gripper_nodes.py)
    "fault_injector": "soft_gripper_ros.nodes.gripper_nodes:fault_injector_main",
    "egripper_camera": "soft_gripper_ros.nodes.gripper_nodes:egripper_camera_main",
    "egripper_shape_view": "soft_gripper_ros.nodes.gripper_nodes:egripper_shape_view_main",
    "dea_fault_injector": "soft_gripper_ros.nodes.gripper_nodes:dea_fault_injector_main",
    "dea_shape_view": "soft_gripper_ros.nodes.gripper_nodes:dea_shape_view_main",
    "varstiff_valve_bank": "soft_gripper_ros.nodes.gripper_nodes:varstiff_valve_bank_main",
    "vacuum_valve": "soft_gripper_ros.nodes.gripper_nodes:vacuum_valve_main",
    "varstiff_plant": "soft_gripper_ros.nodes.gripper_nodes:varstiff_plant_main",
    "varstiff_sensors": "soft_gripper_ros.nodes.gripper_nodes:varstiff_sensors_main",
    "varstiff_shape_view": "soft_gripper_ros.nodes.gripper_nodes:varstiff_shape_view_main",
    "varstiff_controller": "soft_gripper_ros.nodes.gripper_nodes:varstiff_controller_main",
    "cavity_valves": "soft_gripper_ros.nodes.gripper_nodes:cavity_valves_main",
    "cavity_plant": "soft_gripper_ros.nodes.gripper_nodes:cavity_plant_main",
    "cavity_sensors": "soft_gripper_ros.nodes.gripper_nodes:cavity_sensors_main",
    "cavity_shape_view": "soft_gripper_ros.nodes.gripper_nodes:cavity_shape_view_main",
    "cavity_controller": "soft_gripper_ros.nodes.gripper_nodes:cavity_controller_main",
}


def _bag_data_files() -> list[tuple[str, list[str]]]:
    """Install every reference bag directory under share/<pkg>/bags/<name>/."""
    out = []
    for bag_dir in sorted(glob("bags/**/", recursive=True)):
        files = [f for f in glob(os.path.join(bag_dir, "*")) if os.path.isfile(f)]
        if files:
            out.append((os.path.join("share", PACKAGE, bag_dir.rstrip("/")), files))
    return out


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", sorted(glob("config/*.yaml"))),
        ("share/" + PACKAGE + "/config/foxglove", sorted(glob("config/foxglove/*.json"))),
        # ros2 launch soft_gripper_ros bench.launch.py
        ("share/" + PACKAGE + "/launch", sorted(glob("launch/*.launch.py"))),
        *_bag_data_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="soft_gripper_ros developers",
    maintainer_email="dev@soft-gripper-ros.invalid",
    description="Digital twin of a soft-gripper test bench for ROS 2",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={"console_scripts": [f"{k} = {v}" for k, v in EXECUTABLES.items()]},
)
