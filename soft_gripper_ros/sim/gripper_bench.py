"""Any gripper's bench in one process on the lockstep graph (no ROS), by gripper name.

:class:`GripperBench` is :class:`soft_gripper_ros.sim.inprocess.Bench` without the E-Gripper's
shape: it builds every role of the gripper (:class:`GripperSpec.roles`, named by their node
names, as the ROS graph names them), steps them on a
:class:`~soft_gripper_ros.sim.lockstep.graph.Graph` and collects the controller's results and
statuses; ``record_topics`` keeps every published value of the chosen topics per tick (what a
bag of the same run holds, used to compare with the ROS graph bit for bit).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.control.outcomes import ResultRow, Status
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.grippers import BuildOptions, build_bench, gripper
from soft_gripper_ros.sim.participants.ports import Published


@dataclass
class GripperBenchResult:
    """What a run produced."""

    results: list[ResultRow]
    statuses: list[tuple[float, Status]]
    ticks: int
    sim_time_s: float


class GripperBench:
    """A gripper's bench, in process.

    :param gripper_name: a gripper of :data:`GRIPPERS` (``egripper``, ``dea``).
    :param config: its bench config (default: the gripper's ``bench_config`` file).
    :param options: build options (autostart, seed, model overrides, ...).
    :param record_topics: topics whose published values are kept per tick (``recorded``).
    """

    def __init__(
        self,
        gripper_name: str = "dea",
        config: dict[str, Any] | None = None,
        options: BuildOptions | None = None,
        record_topics: Sequence[str] = (),
    ) -> None:
        from soft_gripper_ros.sim.config import load_bench_config

        self.spec = gripper(gripper_name)
        self.config = config if config is not None else load_bench_config(self.spec.bench_config)
        self.config.setdefault("gripper", gripper_name)
        self.tick_ns = int(round(float(self.config["tick_period_s"]) * 1e9))
        parts = build_bench(self.config, options or BuildOptions())
        names = self.spec.active_node_names(self.config)
        self.parts: dict[str, Participant] = dict(zip(names, parts, strict=True))
        self.graph = Graph(parts, self.tick_ns, names=names)
        self.recorded: dict[str, list[tuple[int, Any]]] = defaultdict(list)
        self._record = set(record_topics)
        if self._record:
            self.graph.observers.append(self._observe)

    def _observe(self, tick: TickInfo, name: str, outs: list[Published]) -> None:
        for o in outs:
            if o.topic in self._record:
                self.recorded[o.topic].append((tick.index, o.value))

    def role(self, role: str) -> Participant:
        """The participant of ``role``."""
        return self.parts[self.spec.node_name(role)]

    @property
    def controller(self) -> Any:
        return self.role("controller")

    @property
    def tick_index(self) -> int:
        return self.graph.tick_index

    def step(self) -> None:
        self.graph.step()

    def run(
        self,
        until: Callable[[GripperBench], bool] | None = None,
        max_sim_time_s: float = 600.0,
        after_tick: Callable[[GripperBench], None] | None = None,
    ) -> GripperBenchResult:
        """Tick until ``until(bench)`` (default: the controller's autostart list is done)."""
        ctl = self.controller
        stop = until or (lambda b: b.controller.core.autostart_done)
        results: list[ResultRow] = []
        statuses: list[tuple[float, Status]] = []
        max_ticks = int(max_sim_time_s * 1e9 / self.tick_ns)
        while self.tick_index < max_ticks:
            self.graph.step()
            t = self.tick_index * self.tick_ns * 1e-9
            out = ctl.last_output
            results.extend(out.new_results)
            statuses.extend((t, r) for r in out.replies)
            if out.status is not None:
                statuses.append((t, out.status))
            if after_tick is not None:
                after_tick(self)
            if stop(self):
                break
        return GripperBenchResult(
            results, statuses, self.tick_index + 1, self.tick_index * self.tick_ns * 1e-9
        )


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m soft_gripper_ros.sim.gripper_bench --gripper dea [--json FILE]``: run a
    gripper's default sequences in process and print the summary beside the paper's."""
    import argparse
    import json
    import math
    from pathlib import Path

    from soft_gripper_ros.sim.participants.grippers import GRIPPERS

    ap = argparse.ArgumentParser(prog="gripper_bench", description=main.__doc__)
    ap.add_argument("--gripper", default="dea", choices=sorted(GRIPPERS))
    ap.add_argument("--sequences", nargs="*", default=None, help="default: the gripper's")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--max-sim-time", type=float, default=600.0)
    ap.add_argument("--json", type=Path, default=None, help="write the summary rows as JSON")
    a = ap.parse_args(argv)
    spec = gripper(a.gripper)
    seqs = tuple(a.sequences) if a.sequences else spec.default_sequences
    bench = GripperBench(a.gripper, options=BuildOptions(autostart=seqs, seed=a.seed))
    result = bench.run(max_sim_time_s=a.max_sim_time)
    from soft_gripper_ros.sim.inprocess import result_dicts

    rows = result_dicts(result.results)
    if a.gripper == "dea":
        from soft_gripper_ros.dea_report import summary_rows
    else:
        from soft_gripper_ros.report import summary_rows
    from soft_gripper_ros.report import format_table

    summary = summary_rows(rows)
    print(format_table(summary))
    print(f"\n{len(rows)} result rows, {result.sim_time_s:.2f} s simulated")
    if a.json is not None:

        def finite(v: Any) -> Any:
            if isinstance(v, float):
                return v if math.isfinite(v) else None
            if isinstance(v, dict):
                return {k: finite(x) for k, x in v.items()}
            if isinstance(v, list):
                return [finite(x) for x in v]
            return v

        a.json.write_text(json.dumps(finite(summary), indent=1, allow_nan=False) + "\n")
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
