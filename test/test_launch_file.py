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
NODES = "nodes.yaml"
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


@pytest.mark.parametrize(
    ("nodes", "expected"),
    [
        ("all", None),
        ("hardware", {"sim_clock", "valve_bank", "egripper_plant", "bench_sensors"}),
        ("control", {"grasp_controller", "recorder"}),
    ],
)
def test_launch_description_builds_where_launch_ros_is_installed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, nodes: str, expected: set[str] | None
) -> None:
    pytest.importorskip("launch_ros", reason="launch_ros is not installed (no PyPI wheel)")
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch_ros.actions import Node

    from launch import LaunchContext, LaunchDescription

    monkeypatch.setenv("SOFT_GRIPPER_CONFIG_DIR", str(config_path(NODES).parent))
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
    context.launch_configurations["nodes"] = nodes
    actions = [a for o in opaque for a in o.execute(context)]
    started = {a.node_executable for a in actions if isinstance(a, Node)}
    assert started == (expected or _launch_executables())
    params = yaml.safe_load((tmp_path / "params.yaml").read_text())
    assert params["/recorder"]["ros__parameters"]["output"] == str(tmp_path / "bag")


RUN_LAUNCH = """
import sys
from launch import LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource

service = LaunchService(argv=[])
service.include_launch_description(IncludeLaunchDescription(
    PythonLaunchDescriptionSource(sys.argv[1]),
    launch_arguments={"autostart": "close", "real_time_factor": "0.0",
                      "stop_when_done": "true", "output": sys.argv[2]}.items()))
sys.exit(service.run())
"""


def test_launch_file_runs_a_grasp_where_launch_ros_is_installed(
    tmp_path: Path, ros_domain: int
) -> None:
    """What ``ros2 launch soft_gripper_ros bench.launch.py autostart:=close ...`` does, from a
    colcon-style install: the grasp completes, the clock ends the launch, the bag is closed."""
    pytest.importorskip("launch_ros", reason="launch_ros is not installed (no PyPI wheel)")
    import os
    import subprocess
    import sys

    prefix, build = tmp_path / "install", tmp_path / "build"
    cmd = [sys.executable, "setup.py", "-q", "build", "--build-base", str(build), "install"]
    cmd += ["--prefix", str(prefix), "--single-version-externally-managed"]
    cmd += ["--record", str(tmp_path / "record.txt")]
    env = dict(os.environ, SETUPTOOLS_USE_DISTUTILS="local")
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    site = next(prefix.glob("lib/python3*/site-packages"))
    env = dict(os.environ)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([str(prefix), env.get("AMENT_PREFIX_PATH", "")])
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    env.pop("SOFT_GRIPPER_CONFIG_DIR", None)
    launch_file = prefix / "share" / "soft_gripper_ros" / "launch" / "bench.launch.py"
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-c", RUN_LAUNCH, str(launch_file), str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        cwd=tmp_path,
    )
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-6000:]
    assert f"ROS_DOMAIN_ID={ros_domain} (yours)" in log, log[:3000]
    from soft_gripper_ros.bag.reader import BagReader

    with BagReader(out / "bag") as reader:
        statuses = list(reader.decoded_messages(["/grasp/status"]))
    last = {kv.key: kv.value for kv in statuses[-1].message.values}
    assert last["sequence"] == "close" and last["outcome"] == "grasped", last
