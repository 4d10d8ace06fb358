"""The package installs the way colcon does and ``ros2 run`` would find every executable."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _executables() -> dict[str, str]:
    """EXECUTABLES from setup.py, read without running setup()."""
    import ast

    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "EXECUTABLES":
            return ast.literal_eval(node.value)
    raise AssertionError("EXECUTABLES not found in setup.py")


EXECUTABLES = _executables()


def test_package_xml_is_format_3_ament_python() -> None:
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "soft_gripper_ros"
    assert root.find("export/build_type").text == "ament_python"
    deps = {e.text for e in root.findall("exec_depend")}
    for needed in (
        "rclpy",
        "sensor_msgs",
        "geometry_msgs",
        "diagnostic_msgs",
        "rosgraph_msgs",
        "std_msgs",
        "std_srvs",
        "rmw_fastrtps_cpp",
        "launch",
        "launch_ros",
        "mcap-ros2-support",
    ):
        assert needed in deps, needed
    # declared but unused before issue 7; visualization_msgs is used since the 3-D view
    # (test_rosdep_keys.py checks declared == imported)
    assert "trajectory_msgs" not in deps
    assert (ROOT / "resource" / "soft_gripper_ros").is_file()


def test_ros_packages_stay_out_of_install_requires() -> None:
    text = (ROOT / "setup.py").read_text()
    assert 'install_requires=["setuptools"]' in text
    req = (ROOT / "requirements-ros.txt").read_text().split()
    assert all("==" in line for line in req if line.startswith("ros-")), "ROS wheels are pinned"


@pytest.fixture(scope="module")
def colcon_like_install(tmp_path_factory) -> Path:
    """``setup.py install --prefix`` as colcon's ament_python build runs it."""
    prefix = tmp_path_factory.mktemp("install")
    build = tmp_path_factory.mktemp("build")
    cmd = [
        sys.executable,
        "setup.py",
        "-q",
        "build",
        "--build-base",
        str(build),
        "install",
        "--prefix",
        str(prefix),
        "--single-version-externally-managed",
        "--record",
        str(build / "record.txt"),
    ]
    env = dict(os.environ, SETUPTOOLS_USE_DISTUTILS="local")
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return prefix


def test_ament_index_and_executables(colcon_like_install: Path) -> None:
    prefix = colcon_like_install
    code = (
        "import os, sys\n"
        "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
        "print(get_package_prefix('soft_gripper_ros'))\n"
        "print(get_package_share_directory('soft_gripper_ros'))\n"
    )
    env = dict(os.environ, AMENT_PREFIX_PATH=str(prefix))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60
    )
    assert out.returncode == 0, out.stderr
    pkg_prefix, share = out.stdout.split()
    assert Path(pkg_prefix) == prefix
    assert (Path(share) / "package.xml").is_file()
    assert (Path(share) / "config" / "bench.yaml").is_file()
    # where `ros2 launch soft_gripper_ros bench.launch.py` looks
    assert (Path(share) / "launch" / "bench.launch.py").is_file()
    # where `ros2 run soft_gripper_ros <exe>` looks: <prefix>/lib/<package>/<exe>
    libexec = prefix / "lib" / "soft_gripper_ros"
    for exe in EXECUTABLES:
        path = libexec / exe
        assert path.is_file(), f"{exe} missing from {libexec}"
        assert os.access(path, os.X_OK), f"{exe} not executable"


def test_installed_executable_starts(colcon_like_install: Path) -> None:
    prefix = colcon_like_install
    site = next(prefix.glob("lib/python3*/site-packages"))
    env = dict(
        os.environ, AMENT_PREFIX_PATH=f"{prefix}{os.pathsep}{sys.prefix}", PYTHONPATH=str(site)
    )
    exe = prefix / "lib" / "soft_gripper_ros" / "soft-gripper"
    out = subprocess.run(
        [sys.executable, str(exe), "--help"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
        cwd="/",
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "demo" in out.stdout


def test_every_participant_node_is_an_executable_whose_entry_point_resolves() -> None:
    """Each gripper participant (nodes/roles.py EXECUTABLES, from grippers.GRIPPERS) has a
    console script in setup.py, and its ``module:function`` imports (gripper_nodes resolves
    node names through a module ``__getattr__``)."""
    import importlib

    from soft_gripper_ros.nodes.roles import EXECUTABLES as PARTICIPANTS

    missing = sorted(set(PARTICIPANTS) - set(EXECUTABLES))
    assert not missing, f"participant nodes without a console script in setup.py: {missing}"
    for name, target in EXECUTABLES.items():
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), name
