"""``rosdep install`` resolves every package.xml dependency, and the list matches the code.

``../shared/ros/`` holds what rosdep knows (no internet here): ``rosdep-keys.txt`` (the top-level
keys of rosdistro's ``rosdep/base.yaml`` and ``rosdep/python.yaml``) and ``kilted-packages.txt``
(every package released in ROS 2 Kilted). A dependency in neither makes ``rosdep install`` exit 1
(issue 7: ``python3-mcap-pip`` and ``python3-mcap-ros2-support-pip`` did).
"""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ROS_FACTS = ROOT.parent / "shared" / "ros"
DEPEND_TAGS = (
    "depend",
    "build_depend",
    "build_export_depend",
    "buildtool_depend",
    "exec_depend",
    "test_depend",
    "doc_depend",
)

PYTHON_MODULE_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "numba": "python3-numba",
    "mcap": "mcap-ros2-support",  # the pip key pulls mcap in as its dependency
    "mcap_ros2": "mcap-ros2-support",
}
"""Non-ROS modules the package imports -> the rosdep key that installs them."""

PIP_ONLY_MODULES = {
    "distributed": "soft-gripper sweep --scheduler only (requirements.txt): rosdep has no key "
    "for dask/distributed; imported lazily, the nodes never need it",
}
"""Imported by an optional command only, installed from PyPI (requirements.txt), no rosdep key."""

RUNTIME_ONLY = {"rmw_fastrtps_cpp"}
"""Declared though never imported: the middleware the nodes run on (domain.DEFAULT_RMW)."""


def _lines(name: str) -> set[str]:
    path = ROS_FACTS / name
    if not path.is_file():
        pytest.skip(f"{path} not found (the rosdistro extract lives in shared/ros beside the repo)")
    return {ln.strip() for ln in path.read_text().splitlines() if ln.strip()}


def _dependencies() -> dict[str, set[str]]:
    root = ET.parse(ROOT / "package.xml").getroot()
    out: dict[str, set[str]] = {}
    for tag in DEPEND_TAGS:
        for element in root.findall(tag):
            out.setdefault((element.text or "").strip(), set()).add(tag)
    return out


def _imported_top_level_modules() -> set[str]:
    """Top-level modules imported anywhere in the package and the launch files."""
    files = list((ROOT / "soft_gripper_ros").rglob("*.py")) + list((ROOT / "launch").glob("*.py"))
    mods: set[str] = set()
    for path in files:
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                mods.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return mods - {"soft_gripper_ros"} - set(sys.stdlib_module_names)


def test_every_dependency_is_a_rosdep_key_or_a_kilted_package() -> None:
    keys, packages = _lines("rosdep-keys.txt"), _lines("kilted-packages.txt")
    deps = _dependencies()
    assert deps, "package.xml declares no dependency"
    unknown = sorted(d for d in deps if d not in keys and d not in packages)
    assert not unknown, (
        f"package.xml dependencies rosdep cannot resolve: {unknown} "
        "(neither a key in shared/ros/rosdep-keys.txt nor a Kilted package)"
    )


def test_every_imported_module_is_declared_and_every_ros_dependency_is_used() -> None:
    packages = _lines("kilted-packages.txt")
    deps = _dependencies()
    imported = _imported_top_level_modules()
    undeclared = []
    for mod in sorted(imported - set(PIP_ONLY_MODULES)):
        key = mod if mod in packages else PYTHON_MODULE_KEYS.get(mod)
        if key is None:
            undeclared.append(f"{mod} (no rosdep key known: add it to PYTHON_MODULE_KEYS)")
        elif key not in deps:
            undeclared.append(f"{mod} -> {key}")
    assert not undeclared, f"imported but not in package.xml: {undeclared}"
    ros_runtime = {d for d, tags in deps.items() if d in packages and tags != {"test_depend"}}
    unused = sorted(ros_runtime - imported - RUNTIME_ONLY)
    assert not unused, f"ROS packages declared but never imported: {unused}"


def test_no_pip_key_for_mcap_itself() -> None:
    """The keys issue 7 found broken stay out."""
    deps = _dependencies()
    for bad in ("python3-mcap-pip", "python3-mcap-ros2-support-pip"):
        assert bad not in deps, bad
