"""Record the cavity bench's reference bag ``bags/cavity/pressure_sweep/``.

The 003 pressure sweep (config/cavity_sequences.yaml ``pressure_sweep``: the three designs, loads
4 -> 16 kPa in 2 kPa steps, each held until settled) run by ``bench_all`` in graph mode (every
participant a ROS node in this process, the bag written in process in the recorder's order),
with the params file written beside the bag::

    .venv/bin/python scripts/record_cavity_bag.py [--out bags/cavity/pressure_sweep] [--seed 1]

(Makefile: ``$(PY) scripts/record_cavity_bag.py``). It removes the old ``*.mcap`` and
``metadata.yaml`` first, and writes ``summary.json`` (the sweep's report rows) beside them.
``test/test_cavity_bench_bag.py`` replays the run in process and compares.

Until ``grippers.GRIPPERS`` holds ``cavity`` (and ``sim/config.py`` validates a cavity bench
file), :func:`register_cavity` adds both for this process: the spec from
:func:`soft_gripper_ros.sim.participants.cavity_bench.cavity_spec`, the executables of its
roles, and the bench-file check :func:`validate_cavity_bench`. Once they are wired it does
nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "bags" / "cavity" / "pressure_sweep"
SEQUENCE = "pressure_sweep"
SEED = 1


def register_cavity() -> None:
    """Make gripper ``cavity`` known to this process (module doc); idempotent."""
    from soft_gripper_ros.sim import config
    from soft_gripper_ros.sim.participants import grippers
    from soft_gripper_ros.sim.participants.cavity_bench import (
        BENCH_FILE,
        cavity_spec,
        validate_cavity_bench,
    )

    spec = grippers.GRIPPERS.setdefault("cavity", cavity_spec())
    from soft_gripper_ros.nodes import roles

    for role, node in spec.roles:
        roles.EXECUTABLES.setdefault(node, (role, spec.bench_config))
    try:
        config.validate_bench(config.read_yaml(BENCH_FILE), BENCH_FILE)
    except config.BaseConfigError:
        original = config.validate_bench

        def validate_bench(data: Mapping[str, Any], file: str) -> None:
            if isinstance(data, Mapping) and data.get("gripper") == "cavity":
                validate_cavity_bench(data, file)
                return
            original(data, file)

        config.validate_bench = validate_bench
        config._load_cached.cache_clear()  # noqa: SLF001 - a failed parse is not cached, a stale one may be


def recorded_topics() -> list[str]:
    """Every user-facing topic of the cavity bench: the outputs (not ``/_bench/...``) and the
    external inputs (a user's applied commands are republished, ARCHITECTURE.md)."""
    from soft_gripper_ros.sim.participants.cavity_bench import (
        CAVITY_ROLES,
        build_cavity,
        load_cavity_bench,
    )
    from soft_gripper_ros.sim.participants.grippers import BuildOptions

    cfg = load_cavity_bench()
    topics: set[str] = set()
    for role, _ in CAVITY_ROLES:
        part = build_cavity(role, cfg, BuildOptions())
        topics.update(s.topic for s in part.outputs() if not s.internal)
        topics.update(s.topic for s in part.inputs() if s.external)  # republished when applied
    return sorted(topics)


def params(out: Path, seed: int) -> dict[str, Any]:
    """The params file of the recording run (as ``bags/dea/cube_grasp/params.yaml``)."""
    from soft_gripper_ros.sim.participants.cavity_bench import CAVITY_ROLES

    try:
        output = str(out.resolve().relative_to(ROOT))
    except ValueError:
        output = str(out)
    return {
        "/bench_all": {
            "ros__parameters": {
                "roles": [node for _, node in CAVITY_ROLES],
                "mode": "graph",
                "with_recorder": True,
            }
        },
        "/sim_clock": {
            "ros__parameters": {
                "tick_period_s": 0.01,
                "real_time_factor": 0.0,
                "max_sim_time_s": 0.0,
            }
        },
        "/cavity_controller": {
            "ros__parameters": {"autostart": [SEQUENCE], "stop_when_done": True}
        },
        "/cavity_sensors": {"ros__parameters": {"seed": seed}},
        "/recorder": {"ros__parameters": {"output": output, "topics": recorded_topics()}},
    }


def record(out: Path = DEFAULT_OUT, seed: int = SEED) -> Path:
    """Record the bag into ``out`` (its old files removed first: the recorder creates the
    directory) and write ``params.yaml`` and ``summary.json`` beside it; returns the params
    file."""
    import os
    import tempfile

    register_cavity()
    from soft_gripper_ros.nodes.bench_all_node import main as bench_all
    from soft_gripper_ros.sim.domain import DISCOVERY_VARIABLES, ros_env

    for path in [*out.glob("*.mcap"), *(out / n for n in ("metadata.yaml", "summary.json"))]:
        path.unlink(missing_ok=True)
    (out / "params.yaml").unlink(missing_ok=True)
    if out.is_dir():
        out.rmdir()  # fails if anything else is left in it
    out.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(params(out, seed), sort_keys=False)
    # localhost and a private domain id unless the user set them, put in this process's
    # environment where bench_all's init_context keeps them (no other run on this machine can
    # reach the bench's external inputs)
    ros = ros_env()
    saved = {k: os.environ.get(k) for k in DISCOVERY_VARIABLES}
    os.environ.update({k: ros.env[k] for k in DISCOVERY_VARIABLES if k in ros.env})
    cwd = os.getcwd()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            run_params = Path(tmp) / "params.yaml"
            run_params.write_text(text, encoding="utf-8")
            os.chdir(ROOT)  # the params file names the output relative to the repository
            code = bench_all(["--ros-args", "--params-file", str(run_params)])
    finally:
        os.chdir(cwd)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        ros.release()
    if code != 0:
        raise RuntimeError(f"bench_all exited {code}")
    params_file = out / "params.yaml"
    params_file.write_text(text, encoding="utf-8")
    from soft_gripper_ros.cavity_report import designs_of, points_from_bag, summary_rows
    from soft_gripper_ros.report import write_json
    from soft_gripper_ros.sim.participants.cavity_bench import load_cavity_bench

    cfg = load_cavity_bench()
    channel_of = {str(a["name"]): str(a["channel"]) for a in cfg["actuators"]}
    write_json(
        summary_rows(points_from_bag(channel_of, out), designs_of(cfg)), out / "summary.json"
    )
    return params_file


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/record_cavity_bag.py", description=__doc__)
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--seed", type=int, default=SEED)
    a = ap.parse_args(argv)
    params_file = record(a.out, a.seed)
    summary = json.loads((a.out / "summary.json").read_text(encoding="utf-8"))
    print(f"recorded {a.out} ({params_file.name}, {len(summary)} summary rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
