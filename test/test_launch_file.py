"""``launch/bench.launch.py`` starts the demo's graph with the demo's parameters.

Where ``launch_ros`` is installed the file is imported and its launch description built. Here (the
PyPI wheels have no launch/launch_ros) it is checked by parsing: the executables its ``Node``
actions name, the parameter files it reads, and -- by running its pure ``_run_parameters``
function alone -- the params file it writes, against the Python launcher
(``soft_gripper_ros/demo.py`` ``bench_processes``).
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
from pathlib import Path
from typing import Any

import pytest
import yaml

from soft_gripper_ros import demo
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.sim.config import load_bench_config

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_FILE = ROOT / "launch" / "bench.launch.py"
TREE = ast.parse(LAUNCH_FILE.read_text(encoding="utf-8"), filename=str(LAUNCH_FILE))


def _launch_executables() -> set[str]:
    """Executables named by ``Node(executable=...)`` or the file's ``node("...")`` helper."""
    names: set[str] = set()
    for call in ast.walk(TREE):
        if not isinstance(call, ast.Call):
            continue
        func = call.func.id if isinstance(call.func, ast.Name) else ""
        for kw in call.keywords:
            if kw.arg == "executable" and isinstance(kw.value, ast.Constant):
                names.add(kw.value.value)
        if func == "node" and call.args and isinstance(call.args[0], ast.Constant):
            names.add(call.args[0].value)
    return names


def _constants() -> dict[str, Any]:
    out = {}
    for stmt in TREE.body:
        if isinstance(stmt, ast.Assign) and isinstance(stmt.targets[0], ast.Name):
            try:
                out[stmt.targets[0].id] = ast.literal_eval(stmt.value)
            except ValueError:
                pass
    return out


def _run_parameters_function():
    """``_run_parameters`` of the launch file, compiled alone (no launch import needed)."""
    keep = [
        s
        for s in TREE.body
        if (isinstance(s, ast.FunctionDef) and s.name == "_run_parameters")
        or (isinstance(s, ast.Import) and s.names[0].name == "os")
        or (isinstance(s, ast.ImportFrom) and s.module == "__future__")
        or (isinstance(s, ast.Assign) and getattr(s.targets[0], "id", "") == "HARDWARE_EXECUTABLES")
    ]
    namespace: dict[str, Any] = {}
    exec(compile(ast.Module(body=keep, type_ignores=[]), str(LAUNCH_FILE), "exec"), namespace)
    return namespace["_run_parameters"]


def _python_launcher_parameter_files() -> set[str]:
    """The config files demo.bench_processes reads: config_path("...") calls + the bench file."""
    tree = ast.parse(inspect.getsource(demo))
    files = {
        call.args[0].value
        for call in ast.walk(tree)
        if isinstance(call, ast.Call)
        and getattr(call.func, "id", "") == "config_path"
        and call.args
        and isinstance(call.args[0], ast.Constant)
    }
    files.add(inspect.signature(load_bench_config).parameters["name"].default)
    return files


def test_launch_file_names_the_python_launchers_executables(tmp_path: Path) -> None:
    specs = demo.bench_processes(tmp_path, ["close"], 0.0, 1)
    assert _launch_executables() == {s.executable for s in specs}


def test_launch_file_reads_the_python_launchers_parameter_files() -> None:
    consts = _constants()
    launch_files = {consts["NODES_FILE"], consts["BENCH_FILE"]}
    assert launch_files == _python_launcher_parameter_files()
    for name in launch_files:
        assert config_path(name).is_file(), name


def test_launch_file_writes_the_demos_params_file(tmp_path: Path) -> None:
    """Same inputs -> the same params.yaml as the demo writes (every node, every value)."""
    sequences = ["response_time_test", "sphere_grasp_load_test"]
    demo.bench_processes(tmp_path, sequences, 0.0, 7)
    expected = yaml.safe_load((tmp_path / "params.yaml").read_text())
    run = _run_parameters_function()(
        autostart=sequences,
        real_time_factor=0.0,
        seed=7,
        record=True,
        output=str(tmp_path),
        max_sim_time_s=0.0,
        stop_when_done=True,
        tick_period_s=float(load_bench_config()["tick_period_s"]),
        topics=demo.bench_topics(),
    )
    params = yaml.safe_load(config_path(_constants()["NODES_FILE"]).read_text())
    for node, values in run.items():
        params.setdefault(f"/{node}", {}).setdefault("ros__parameters", {}).update(values)
    assert params == expected


def test_launch_file_imports_exist() -> None:
    """What the launch file imports from the package is there (it runs on a real install)."""
    for stmt in ast.walk(TREE):
        if isinstance(stmt, ast.ImportFrom) and (stmt.module or "").startswith("soft_gripper_ros"):
            module = importlib.import_module(stmt.module)
            for alias in stmt.names:
                assert hasattr(module, alias.name), f"{stmt.module}.{alias.name}"


def test_launch_description_builds_where_launch_ros_is_installed(tmp_path: Path) -> None:
    pytest.importorskip("launch_ros", reason="launch_ros is not installed (no PyPI wheel)")
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch_ros.actions import Node

    from launch import LaunchContext, LaunchDescription

    spec = importlib.util.spec_from_file_location("bench_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    assert isinstance(description, LaunchDescription)
    context = LaunchContext()
    opaque = []
    for entity in description.entities:
        if isinstance(entity, DeclareLaunchArgument):
            entity.execute(context)
        elif isinstance(entity, OpaqueFunction):
            opaque.append(entity)
    context.launch_configurations["output"] = str(tmp_path)
    actions = [a for o in opaque for a in o.execute(context)]
    nodes = [a for a in actions if isinstance(a, Node)]
    assert {n.node_executable for n in nodes} == _launch_executables()
    assert (tmp_path / "params.yaml").is_file()
