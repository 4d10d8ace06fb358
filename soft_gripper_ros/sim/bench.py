"""The whole bench in one process, with the lockstep's exact timing (no ROS graph).

Runs the same participant classes as the nodes (valve bank, plant, sensors, controller) in the
order the lockstep guarantees: at tick k each participant receives what the others published at
tick k-1, steps from t_{k-1} to t_k and publishes. Values cross the same precision as the ROS
messages (``sensor_msgs/Range.range`` is float32), so a bench run and a multi-process run give
the same commands and results. Calibration and the fast tests use it.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from soft_gripper_ros.control.outcomes import ResultRow, Status
from soft_gripper_ros.control.sequences import load_sequences
from soft_gripper_ros.sim.config import load_bench_config, model_config, plant_params
from soft_gripper_ros.sim.controller import ControllerParticipant
from soft_gripper_ros.sim.plant import PlantParticipant
from soft_gripper_ros.sim.sensors import SensorsParticipant
from soft_gripper_ros.sim.valve_bank import ValveBankParticipant


def f32(x: float) -> float:
    """A float as it survives a float32 message field."""
    return float(np.float32(x))


@dataclass
class BenchTrace:
    """Per-tick record of a bench run (only when ``record=True``).

    Arrays after :meth:`arrays`: ``time_s`` (n,), ``chamber_pressure_pa`` (n, 10),
    ``segment_angle_rad`` (n, 9), ``fingertip_laser_m`` (n,), ``tension_n`` (n,),
    ``object_slip_m`` (n,), ``pull_force_n`` (n,).
    """

    time_s: list[float] = field(default_factory=list)
    chamber_pressure_pa: list[np.ndarray] = field(default_factory=list)
    segment_angle_rad: list[np.ndarray] = field(default_factory=list)
    fingertip_laser_m: list[float] = field(default_factory=list)
    tension_n: list[float] = field(default_factory=list)
    object_slip_m: list[float] = field(default_factory=list)
    pull_force_n: list[float] = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray]:
        """The trace as numpy arrays."""
        return {k: np.asarray(v) for k, v in self.__dict__.items()}


@dataclass
class BenchResult:
    """What a bench run produced."""

    results: list[ResultRow]
    statuses: list[tuple[float, Status]]
    ticks: int
    sim_time_s: float
    trace: BenchTrace | None


class Bench:
    """The E-Gripper bench, in process.

    :param config: the bench config (``config/bench.yaml`` as a dict); see :func:`load_bench_config`.
    :param model_overrides: key-path overrides merged on top of model + calibration (what the
        calibration varies), e.g. ``{"segments": {"s1": {"inertia_kg_m2": 1e-5}}}``.
    :param autostart: sequences to run from tick 0.
    :param seed: sensor noise seed (default: the config's).
    """

    def __init__(
        self,
        config: dict[str, Any] | None = None,
        model_overrides: dict[str, Any] | None = None,
        autostart: Sequence[str] = (),
        seed: int | None = None,
    ) -> None:
        from soft_gripper_ros.models.egripper import EGripperParams, deep_merge

        self.config = config if config is not None else load_bench_config()
        cfg = self.config
        model = model_config(cfg)
        if model_overrides:
            model = deep_merge(model, model_overrides)
        self.tick_ns = int(round(float(cfg["tick_period_s"]) * 1e9))
        channels = tuple(cfg["channels"])
        self.valves = ValveBankParticipant(model["valves"], channels)
        params = (
            EGripperParams.from_dict({k: v for k, v in model.items() if k != "valves"})
            if model_overrides
            else plant_params(cfg)
        )
        self.plant = PlantParticipant(params, cfg["chamber_channels"])
        sensors_cfg = dict(cfg["sensors"])
        if seed is not None:
            sensors_cfg["seed"] = seed
        self.sensors = SensorsParticipant(sensors_cfg, channels)
        sequences = load_sequences(_config_file(cfg["controller"]["sequences"]))
        self.controller = ControllerParticipant(
            sequences, cfg["controller"].get("cancel_action", "hold"), autostart
        )
        self.tick_index = -1
        # what each participant published at the previous tick
        self._cmd = None
        self._ports = None
        self._plant_out = None
        self._samples: dict = {}

    def step(self) -> None:
        """One lockstep tick of every participant."""
        k = self.tick_index + 1
        dt = self.tick_ns * 1e-9 if k > 0 else 0.0
        t_s = k * self.tick_ns * 1e-9
        cmd, ports, out, samples = self._cmd, self._ports, self._plant_out, self._samples
        # valve bank: commands and line pressures of tick k-1
        if cmd is not None:
            for ch, v in cmd.set_pressure_gauge_pa.items():
                self.valves.write_setpoint(ch, float(v))
            for ch, v in cmd.directional_charge.items():
                self.valves.write_directional(ch, bool(v))
        line = self.plant.line_pressure_pa(out) if out is not None else None
        if line is not None:
            self.valves.line_pressure_pa = line
        if k > 0:
            self.valves.step(dt)
        new_ports = self.valves.ports()
        # plant: ports and rig command of tick k-1
        if cmd is not None and cmd.object_mounted is not None:
            self.plant.plant.set_object_mounted(bool(cmd.object_mounted))
        if ports is not None:
            self.plant.apply_ports(ports)
        if k > 0:
            self.plant.step(dt)
        new_out = self.plant.outputs()
        # sensors: plant truth of tick k-1
        if out is not None:
            tr = self.sensors.truth
            tr.line_pressure_pa = dict(line)
            tr.fingertip_m = np.array(out.fingertip_position_m[0])
            tr.object_top_m = np.array(out.object_position_m)
            tr.pull_force_n = float(out.pull_force_n)
        new_samples = self.sensors.step(dt) if k > 0 else {}
        # controller: samples and joint state of tick k-1
        c = self.controller
        for key, s in samples.items():
            kind, _, name = key.partition("/")
            if kind == "pressure":
                c.on_pressure(name, float(s.value))
            elif kind == "laser":
                c.on_laser(name, f32(s.value))
            else:
                c.on_tension(float(s.value))
        if out is not None:
            c.on_joint_state(
                out.segment_angle_rad.reshape(-1).tolist(),
                out.segment_velocity_rad_s.reshape(-1).tolist(),
                out.segment_moment_nm.reshape(-1).tolist(),
            )
        ctl = c.tick(t_s)
        self._cmd, self._ports, self._plant_out, self._samples = (
            ctl.commands,
            new_ports,
            new_out,
            new_samples,
        )
        self._last_ctl = ctl
        self.tick_index = k

    def run(
        self,
        until: Callable[[Bench], bool] | None = None,
        max_sim_time_s: float = 600.0,
        record: bool = False,
        on_status: Callable[[float, Status], None] | None = None,
    ) -> BenchResult:
        """Tick until ``until(bench)`` (default: the autostart sequences are done).

        :param until: stop condition, checked after every tick.
        :param max_sim_time_s: hard limit of simulated time [s].
        :param record: keep a per-tick :class:`BenchTrace`.
        :param on_status: called with (time, status) whenever the controller publishes one.
        """
        stop = until or (lambda b: b.controller.autostart_done)
        trace = BenchTrace() if record else None
        statuses: list[tuple[float, Status]] = []
        results: list[ResultRow] = []
        max_ticks = int(max_sim_time_s * 1e9 / self.tick_ns)
        while self.tick_index < max_ticks:
            self.step()
            t = self.tick_index * self.tick_ns * 1e-9
            ctl = self._last_ctl
            results.extend(ctl.new_results)
            statuses.extend((t, r) for r in ctl.replies)
            if ctl.status is not None:
                statuses.append((t, ctl.status))
                if on_status is not None:
                    on_status(t, ctl.status)
            if trace is not None:
                o = self._plant_out
                trace.time_s.append(t)
                trace.chamber_pressure_pa.append(o.chamber_pressure_pa.copy())
                trace.segment_angle_rad.append(o.segment_angle_rad.reshape(-1).copy())
                trace.fingertip_laser_m.append(self.controller.laser_distance_m["fingertip"])
                trace.tension_n.append(self.controller.tension_n)
                trace.object_slip_m.append(o.object_slip_m)
                trace.pull_force_n.append(o.pull_force_n)
            if stop(self):
                break
        return BenchResult(
            results, statuses, self.tick_index + 1, self.tick_index * self.tick_ns * 1e-9, trace
        )


def _config_file(name: str):
    from soft_gripper_ros.paths import config_path

    return config_path(name)


def result_dicts(rows: Sequence[ResultRow]) -> list[dict[str, Any]]:
    """Result rows as the dicts ``/grasp/result`` carries."""
    return [
        {
            "sequence": r.sequence,
            "quantity": r.quantity,
            "condition": dict(r.condition),
            "value": r.value,
            "unit": r.unit,
            "time_s": r.time_s,
            "note": r.note,
        }
        for r in rows
    ]


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper bench``: run sequences in process and print the comparison table."""
    from soft_gripper_ros.report import format_table, summary_rows, write_json

    ap = argparse.ArgumentParser(prog="soft-gripper bench", description=__doc__)
    ap.add_argument(
        "--sequence",
        action="append",
        help="sequence to run (repeatable; default: response_time_test, sphere_grasp_load_test)",
    )
    ap.add_argument("--json", help="write the summary rows to this JSON file")
    ap.add_argument("--seed", type=int, default=None, help="sensor noise seed")
    ap.add_argument("--max-sim-time", type=float, default=600.0, help="limit [s]")
    a = ap.parse_args(argv)
    seqs = a.sequence or ["response_time_test", "sphere_grasp_load_test"]
    bench = Bench(autostart=seqs, seed=a.seed)
    t0 = time.monotonic()

    def show(t: float, st: Status) -> None:
        if st.phase.terminal:
            print(f"[{t:8.3f} s] {st.sequence}: {st.phase.value} {st.message}", flush=True)

    res = bench.run(max_sim_time_s=a.max_sim_time, on_status=show)
    wall = time.monotonic() - t0
    print(f"{res.ticks} ticks, {res.sim_time_s:.2f} s simulated in {wall:.1f} s wall")
    rows = summary_rows(result_dicts(res.results))
    print(format_table(rows))
    if a.json:
        write_json(rows, a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
