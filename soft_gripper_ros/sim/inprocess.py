"""The whole bench in one process on the lockstep graph (no ROS): what calibration, sweeps and
the fast tests run.

:class:`Bench` builds a gripper's participants from its bench config
(:func:`soft_gripper_ros.sim.participants.grippers.build_bench`) and steps them on a
:class:`soft_gripper_ros.sim.lockstep.graph.Graph`, the same timing the ROS lockstep has across
processes: a bench run and a multi-process run give the same commands and results.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from soft_gripper_ros.control.outcomes import ResultRow, Status
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.base import Participant
from soft_gripper_ros.sim.participants.grippers import BuildOptions, build_bench, gripper_of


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
    """A gripper bench, in process.

    :param config: the bench config (``config/bench.yaml`` as a dict); see
        :func:`soft_gripper_ros.sim.config.load_bench_config`.
    :param model_overrides: key-path overrides merged on top of model + calibration (what the
        calibration varies), e.g. ``{"segments": {"s1": {"inertia_kg_m2": 1e-5}}}``.
    :param autostart: sequences to run from tick 0.
    :param seed: sensor noise seed (default: the config's).
    :param views: also build the camera and the 3-D view (they do not act on the physics:
        calibration and sweeps leave them out).
    """

    def __init__(
        self,
        config: dict[str, Any] | None = None,
        model_overrides: dict[str, Any] | None = None,
        autostart: Sequence[str] = (),
        seed: int | None = None,
        views: bool = False,
    ) -> None:
        from soft_gripper_ros.sim.config import load_bench_config

        self.config = config if config is not None else load_bench_config()
        cfg = self.config
        self.tick_ns = int(round(float(cfg["tick_period_s"]) * 1e9))
        roles = [
            r
            for r, _ in gripper_of(cfg).active_roles(cfg)
            if views or r not in ("camera", "shape_view")
        ]
        parts = build_bench(
            cfg,
            BuildOptions(seed=seed, autostart=tuple(autostart), model_overrides=model_overrides),
            roles,
        )
        self.parts: dict[str, Participant] = dict(zip(roles, parts, strict=True))
        self.faults = self.parts.get("faults")
        self.valves = self.parts["valve_bank"]
        self.plant = self.parts["plant"]
        self.sensors = self.parts["sensors"]
        self.controller = self.parts["controller"]
        self.graph = Graph(parts, self.tick_ns)

    @property
    def tick_index(self) -> int:
        """Index of the last tick run (-1 before the first)."""
        return self.graph.tick_index

    def step(self) -> None:
        """One lockstep tick of every participant."""
        self.graph.step()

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
        ctl = self.controller
        stop = until or (lambda b: b.controller.core.autostart_done)
        trace = BenchTrace() if record else None
        statuses: list[tuple[float, Status]] = []
        results: list[ResultRow] = []
        max_ticks = int(max_sim_time_s * 1e9 / self.tick_ns)
        while self.tick_index < max_ticks:
            self.graph.step()
            t = self.tick_index * self.tick_ns * 1e-9
            out = ctl.last_output
            results.extend(out.new_results)
            statuses.extend((t, r) for r in out.replies)
            if out.status is not None:
                statuses.append((t, out.status))
                if on_status is not None:
                    on_status(t, out.status)
            if trace is not None:
                o = self.plant.last_outputs
                trace.time_s.append(t)
                trace.chamber_pressure_pa.append(o.chamber_pressure_pa.copy())
                trace.segment_angle_rad.append(o.segment_angle_rad.reshape(-1).copy())
                trace.fingertip_laser_m.append(ctl.core.laser_distance_m["fingertip"])
                trace.tension_n.append(ctl.core.tension_n)
                trace.object_slip_m.append(o.object_slip_m)
                trace.pull_force_n.append(o.pull_force_n)
            if stop(self):
                break
        return BenchResult(
            results, statuses, self.tick_index + 1, self.tick_index * self.tick_ns * 1e-9, trace
        )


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
