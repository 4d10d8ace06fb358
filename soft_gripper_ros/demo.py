"""``soft-gripper demo``: a gripper's full bench, every node in its own process.

Starts ``sim_clock``, ``valve_bank``, ``egripper_plant``, ``bench_sensors``, ``grasp_controller``
and ``recorder`` on a private ROS domain (localhost-only discovery), runs the response-time test
and the sphere grasp with load test (001_48d883bd2c40a80c.txt Table 2, Sec. 4.3), shows progress,
records a bag, then prints the comparison with the paper, writes the summary rows as JSON and a
plot (PNG) of pressures, angles and force over time. As fast as possible (lockstep) by default.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any

from soft_gripper_ros.paths import config_path
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.launcher import Launcher, ProcessSpec


def gripper_bench_config(spec: Any) -> dict[str, Any]:
    """A gripper's bench config, validated (the variable-stiffness bench by its own loader,
    :func:`~soft_gripper_ros.sim.participants.grippers.load_varstiff_bench`)."""
    if spec.name == "varstiff":
        from soft_gripper_ros.sim.participants.grippers import load_varstiff_bench

        return load_varstiff_bench(spec.bench_config)
    if spec.name == "cavity":
        from soft_gripper_ros.sim.participants.cavity_bench import load_cavity_bench

        return load_cavity_bench(spec.bench_config)
    return load_bench_config(spec.bench_config)


def bench_topics(bench: dict[str, Any] | None = None) -> list[str]:
    # (bench: a bench config; default config/bench.yaml, the E-Gripper)
    """Every user-facing topic the bench publishes (what the demo records), from the
    participants' port declarations: their outputs, and their external inputs (the participant
    republishes the users' commands it applies); internal couplings (``/_bench/...``) excluded."""
    from soft_gripper_ros.sim.participants.grippers import build_bench

    parts = build_bench(bench if bench is not None else load_bench_config())
    out: set[str] = set()
    for p in parts:
        out.update(s.topic for s in p.outputs() if not s.internal)
        out.update(s.topic for s in p.inputs() if s.external)
    return sorted(out)


def bench_processes(
    out_dir: Path,
    sequences: list[str],
    real_time_factor: float,
    seed: int,
    record: bool = True,
    max_sim_time_s: float = 0.0,
    overrides: dict[str, dict[str, Any]] | None = None,
    one_process: bool = False,
    gripper_name: str = "egripper",
) -> list[ProcessSpec]:
    """The process list of a bench run (used by the demo, the benchmark and the tests).

    Writes ``<out_dir>/params.yaml``: config/nodes.yaml with this run's values (a params file
    takes precedence over ``-p`` overrides in rcl, so the run's values go into the file), and
    keeps it beside the bag as the record of how the run was configured. With sequences the
    controller asks the clock to end the run when they are done (``stop_when_done``): the clock
    sends one final tick (the recorder writes the last tick's messages) and exits, so where a
    bag ends is a function of simulated time only.

    :param one_process: every node in one ``bench_all`` process on one executor (composition)
        instead of one process per node.
    :param gripper_name: which gripper's bench (:data:`GRIPPERS`).
    """
    import yaml

    from soft_gripper_ros.sim.participants.grippers import gripper

    spec = gripper(gripper_name)
    bench = gripper_bench_config(spec)
    with open(config_path("nodes.yaml"), encoding="utf-8") as f:
        params = yaml.safe_load(f)
    nodes = list(spec.active_node_names(bench))
    roles = dict(spec.active_roles(bench))
    participants = nodes + (["recorder"] if record else [])
    run = {
        "sim_clock": {
            "participants": participants,
            "tick_period_s": float(bench["tick_period_s"]),
            "real_time_factor": float(real_time_factor),
            "max_sim_time_s": float(max_sim_time_s),
        },
        spec.node_name("controller"): (
            {"autostart": list(sequences), "stop_when_done": True} if sequences else {}
        ),
        "recorder": {"output": str(out_dir / "bag"), "topics": bench_topics(bench)},
    }
    for role in ("sensors", "camera"):
        if role in roles:
            run[roles[role]] = {"seed": int(seed)}
    if spec.bench_config != "bench.yaml":
        for node in nodes:
            run.setdefault(node, {})["bench_config"] = spec.bench_config
    cancel = bench.get("controller", {}).get("cancel_action")
    if cancel:  # the node parameter's default (hold) would override the bench file's
        run.setdefault(spec.node_name("controller"), {})["cancel_action"] = str(cancel)
    if one_process:
        run["bench_all"] = {
            "roles": nodes,
            "mode": "graph",
            "with_clock": True,
            "with_recorder": bool(record),
        }
    for node, values in list(run.items()) + list((overrides or {}).items()):
        params.setdefault(f"/{node}", {}).setdefault("ros__parameters", {}).update(values)
    out_dir.mkdir(parents=True, exist_ok=True)
    params_path = out_dir / "params.yaml"
    with open(params_path, "w", encoding="utf-8") as f:
        yaml.safe_dump(params, f, sort_keys=False)
    args = ["--ros-args", "--params-file", str(params_path)]
    if one_process:
        return [ProcessSpec("bench_all", "bench_all", args)]
    names = ["sim_clock", *nodes]
    if record:
        names.append("recorder")
    return [ProcessSpec(n, n, args) for n in names]


def __getattr__(name: str) -> Any:
    # BENCH_TOPICS: computed on first use (it builds the participants to read their ports)
    if name == "BENCH_TOPICS":
        return bench_topics()
    raise AttributeError(name)


def clock_process(specs: list[ProcessSpec]) -> str:
    """Name of the process that hosts sim_clock (it exits when the run is finished)."""
    return "bench_all" if any(s.name == "bench_all" for s in specs) else "sim_clock"


class Monitor:
    """An observer node in the demo process: status, results and sim time."""

    def __init__(self, domain_id: int) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticStatus
        from rclpy.experimental import EventsExecutor
        from std_msgs.msg import String

        from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS
        from soft_gripper_ros.sim.domain import init_context

        # the same environment as the launcher's children (localhost-only unless the user set
        # discovery): a bare rclpy.init here sent SPDP multicast out of the machine (issue 7)
        self.context, self.ros = init_context(domain_id)
        self.node = rclpy.create_node("demo_monitor", context=self.context)
        self.status: dict[str, str] = {}
        self.message = ""
        self.results: list[dict[str, Any]] = []
        self.node.create_subscription(
            DiagnosticStatus, "/grasp/status", self._on_status, COMMAND_QOS
        )
        self.node.create_subscription(String, "/grasp/result", self._on_result, COMMAND_QOS)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on_status(self, msg) -> None:
        self.status = {kv.key: kv.value for kv in msg.values}
        self.message = msg.message

    def _on_result(self, msg) -> None:
        self.results.append(json.loads(msg.data))

    def spin(self, seconds: float) -> None:
        """Process callbacks for about ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, end - time.monotonic())))

    @property
    def done(self) -> bool:
        """The controller reports every autostart sequence ended."""
        return self.status.get("autostart_done") == "true"

    def close(self) -> None:
        """Shut the monitor's context down."""
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        if self.context.ok():
            rclpy.shutdown(context=self.context)


def progress_line(status: dict[str, str], message: str, wall_s: float) -> str:
    """One progress line."""
    sim = float(status.get("time_s", "0") or 0)
    rate = sim / wall_s if wall_s > 0 else 0.0
    return (
        f"[wall {wall_s:6.1f} s | sim {sim:7.3f} s | x{rate:4.2f}] "
        f"{status.get('sequence', '-')}: {status.get('phase', '-')} step "
        f"{int(status.get('step_index', '0')) + 1}/{status.get('step_count', '-')} "
        f"({float(status.get('progress', '0')) * 100:5.1f} %) {message}"
    )


def read_results(bag_dir: Path) -> list[dict[str, Any]]:
    """The ``/grasp/result`` rows recorded in a bag."""
    from soft_gripper_ros.bag.reader import BagReader

    with BagReader(bag_dir) as reader:
        return [json.loads(m.message.data) for m in reader.decoded_messages(["/grasp/result"])]


VARSTIFF_GENERAL_LOAD_G = 710.9
"""002 Sec. 7.3, Fig. 20a: the general gripper holds 710.9 g at 60 kPa (calibration target)."""
VARSTIFF_VS_LOAD_G = 1313.0
"""002 Sec. 7.3, Fig. 20b: the variable-stiffness gripper at Pa = 60, Pv = -30 kPa (reported)."""


def varstiff_summary_rows(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The variable-stiffness bench's rows beside 002's, in the format of
    :mod:`soft_gripper_ros.report` (masses in g, angles in deg, stiffness in N m/rad): the load
    capacities of both grippers (710.9 g: the calibration of ``load.lever_m``, +-10 %; 1313 g:
    reported), the bending angle and stiffness of ``stiffen_and_hold`` (reported: 002 gives no
    number for them at 60/-30 kPa); only the rows of the sequences that ran."""
    import math
    from functools import partial

    from soft_gripper_ros.models.varstiff import PAPER_002
    from soft_gripper_ros.report import summary_row

    row = partial(summary_row, paper=PAPER_002, nonfinite_as_none=True)

    def find(quantity, **cond):
        for r in results:
            c = r.get("condition") or {}
            if r.get("quantity") == quantity and all(c.get(k) == v for k, v in cond.items()):
                v = r.get("value")
                return None if v is None else float(v)
        return None

    def scaled(v, k):
        return None if v is None else v * k

    out = [
        row(
            "load capacity, general gripper, 60 kPa (Fig. 20a)",
            VARSTIFF_GENERAL_LOAD_G,
            scaled(find("max_load", module_attached=0.0, pa_kpa=60.0, pv_kpa=0.0), 1e3),
            "g",
            0.10,
            "calibration",
        ),
        row(
            "load capacity, variable-stiffness gripper, 60 / -30 kPa (Fig. 20b)",
            VARSTIFF_VS_LOAD_G,
            scaled(find("max_load", module_attached=1.0, pa_kpa=60.0, pv_kpa=-30.0), 1e3),
            "g",
            None,
            "reported",
        ),
    ]
    deg = 180.0 / math.pi
    for quantity, unit, k, cond, label in (
        ("bending_angle", "deg", deg, {"pv_kpa": 0.0, "pa_kpa": 60.0}, "bending angle at 60 kPa"),
        ("bending_angle", "deg", deg, {"pv_kpa": -30.0}, "bending angle, jammed at -30 kPa"),
        ("stiffness", "N m/rad", 1.0, {"pv_kpa": 0.0, "pa_kpa": 60.0}, "stiffness (probe), 60 kPa"),
        ("stiffness", "N m/rad", 1.0, {"pv_kpa": -30.0}, "stiffness (probe), 60 / -30 kPa"),
        (
            "model_stiffness",
            "N m/rad",
            1.0,
            {"pv_kpa": -30.0},
            "stiffness (002 Eq. (29)), 60 / -30 kPa",
        ),
    ):
        value = find(quantity, module_attached=1.0, **cond)
        out.append(row(label, None, scaled(value, k), unit, None, "reported"))
    return [r for r in out if r["value"] is not None]  # the rows of the sequences that ran


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper demo``."""
    from soft_gripper_ros.cli import add_sequence_argument, non_negative_float, positive_float
    from soft_gripper_ros.plot import plot_bag
    from soft_gripper_ros.report import format_table, summary_rows, write_json
    from soft_gripper_ros.sim.participants.grippers import GRIPPERS, gripper

    pre = argparse.ArgumentParser(prog="soft-gripper demo", add_help=False)
    pre.add_argument("--gripper", choices=sorted(GRIPPERS), default="egripper")
    known, _ = pre.parse_known_args(argv)
    spec = gripper(known.gripper)
    seq_file = str(gripper_bench_config(spec)["controller"]["sequences"])
    seq_file = Path(seq_file).name
    ap = argparse.ArgumentParser(
        prog="soft-gripper demo",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--out", type=Path, default=None, help="run directory (default out/demo_<time>)"
    )
    ap.add_argument("--json", type=Path, default=None, help="write the summary rows as JSON")
    ap.add_argument("--plot", type=Path, default=None, help="PNG path (default <out>/demo.png)")
    ap.add_argument(
        "--real-time-factor",
        type=non_negative_float,
        default=0.0,
        help="1.0 = wall-clock pace, 0 = as fast as possible (default)",
    )
    ap.add_argument(
        "--gripper",
        choices=sorted(GRIPPERS),
        default="egripper",
        help="which bench: " + "; ".join(f"{n}: {g.description}" for n, g in GRIPPERS.items()),
    )
    add_sequence_argument(ap, list(spec.default_sequences), seq_file)
    ap.add_argument("--seed", type=int, default=1, help="sensor noise seed")
    ap.add_argument("--timeout", type=positive_float, default=900.0, help="wall-clock limit [s]")
    ap.add_argument(
        "--one-process",
        action="store_true",
        help="every node in one process on one executor (bench_all) instead of one each",
    )
    a = ap.parse_args(argv)
    for opt, path in (("--out", a.out), ("--json", a.json), ("--plot", a.plot)):
        if path is not None and path.exists() and path.is_dir() != (opt == "--out"):
            ap.error(f"{opt} {path}: {'not a directory' if opt == '--out' else 'is a directory'}")
    out = a.out or Path("out") / datetime.now().strftime("demo_%Y%m%d_%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    sequences = a.sequence or list(spec.default_sequences)
    t0 = time.monotonic()
    with Launcher(out / "logs") as launcher:
        print(
            f"soft_gripper_ros demo: {launcher.ros.description}, logs in {out / 'logs'}",
            flush=True,
        )
        specs = bench_processes(
            out,
            sequences,
            a.real_time_factor,
            a.seed,
            one_process=a.one_process,
            gripper_name=a.gripper,
        )
        clock = clock_process(specs)
        for spec in specs:
            launcher.start(spec)
        monitor = Monitor(launcher.domain_id)
        try:
            last_print = 0.0
            # the controller asks the clock to stop once the sequences are done; the clock sends
            # the final tick and exits 0: the run ends at a simulated time, not a wall time
            while True:
                monitor.spin(0.25)
                exited = launcher.poll_failures()
                if exited.get(clock) == 0 and len(specs) > 1:
                    break
                failed = {n: c for n, c in exited.items() if c != 0 or n != clock}
                if exited.get(clock) == 0 and len(specs) == 1:
                    break
                if failed:
                    name, code = next(iter(failed.items()))
                    print(f"\nprocess {name} exited with {code}:\n{launcher.log_tail(name)}")
                    return 1
                wall = time.monotonic() - t0
                if wall > a.timeout:
                    print(f"\ntimeout after {a.timeout:g} s wall; logs in {out / 'logs'}")
                    return 1
                if wall - last_print >= 2.0 and monitor.status:
                    last_print = wall
                    print(progress_line(monitor.status, monitor.message, wall), flush=True)
            print(progress_line(monitor.status, monitor.message, time.monotonic() - t0))
        finally:
            monitor.close()
            launcher.stop("recorder")
            launcher.stop_all()
    wall = time.monotonic() - t0
    bag = out / "bag"
    results = read_results(bag)
    json_path = a.json or out / "summary.json"
    if a.gripper == "dea":
        from soft_gripper_ros.dea_report import summary_rows as dea_rows

        rows = dea_rows(results)
        title = "DEA bench (000_8ebb97c6a9db4847.txt)"
    elif a.gripper == "varstiff":
        rows = varstiff_summary_rows(results)
        title = "variable-stiffness bench (002_355e6b7c7f7f9547.txt)"
    elif a.gripper == "cavity":
        from soft_gripper_ros.cavity_report import designs_of, points_from_bag
        from soft_gripper_ros.cavity_report import summary_rows as cavity_rows
        from soft_gripper_ros.sim.participants.cavity_bench import load_cavity_bench

        cfg = load_cavity_bench()
        channel_of = {str(x["name"]): str(x["channel"]) for x in cfg["actuators"]}
        rows = cavity_rows(points_from_bag(channel_of, bag), designs_of(cfg))
        title = "inclined-cavity bench (003_d32e3da1edaa47ab.txt)"
    else:
        rows = summary_rows(results)
        title = "E-Gripper bench (001_48d883bd2c40a80c.txt)"
    print(f"\n{title}, {wall:.1f} s wall, bag {bag}\n")
    print(format_table(rows))
    write_json(rows, json_path)
    print(f"\nsummary rows: {json_path}")
    if a.gripper == "egripper":
        plot_path = a.plot or out / "demo.png"
        plot_bag(bag, plot_path)
        print(f"plot: {plot_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
