"""The floor of ``bench_rtf`` (issue 6: the in-process bench, demo sequences, >= x50): what the
participant design itself costs per tick, with no device, controller or model logic.

x50 is 200 us of wall time per 10 ms tick. This script runs the in-process bench
(:class:`soft_gripper_ros.sim.inprocess.Bench`, the demo's two sequences) once and records
every participant's outputs at every tick. It then runs the same graph (the same participant
names, port declarations and lockstep order) with *echo* participants: each returns, at each
tick, fresh copies of what its original published then (every message value constructed anew
from its fields, as a participant builds it), and reads its inputs as the real ones do (the
same :class:`TickInputs` the graph builds). What that costs per tick is the floor of any
participant implementation behind these ports: the graph, the port values, the message objects.

Printed: the real bench per tick (and its compiled plant kernel per tick), the echo graph per
tick, and what x50 leaves for all the participants' own logic and the plant. Best of
``--repeat`` runs each (default 3). A measurement, not a test::

    .venv/bin/python bench/bench_rtf_floor.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.models import egripper_kernel  # noqa: E402
from soft_gripper_ros.sim.inprocess import Bench  # noqa: E402
from soft_gripper_ros.sim.lockstep.graph import Graph  # noqa: E402
from soft_gripper_ros.sim.participants.base import Participant, TickInfo  # noqa: E402
from soft_gripper_ros.sim.participants.ports import Published, TickInputs  # noqa: E402

SEQUENCES = ["response_time_test", "sphere_grasp_load_test"]


def _recipe(value: Any) -> tuple[type, tuple] | Any:
    """How to build ``value`` anew: (its class, its fields' recipes) for a dataclass value."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            type(value),
            tuple(_recipe(getattr(value, f.name)) for f in dataclasses.fields(value)),
        )
    if isinstance(value, tuple) and value and dataclasses.is_dataclass(value[0]):
        return (tuple, tuple(_recipe(v) for v in value))
    return value


def _build(recipe: Any) -> Any:
    if isinstance(recipe, tuple) and len(recipe) == 2 and isinstance(recipe[0], type):
        cls, fields = recipe
        if cls is tuple:
            return tuple(_build(f) for f in fields)
        return cls(*(_build(f) for f in fields))
    return recipe


class Echo(Participant):
    """Publishes, at tick k, new copies of what ``original`` published at tick k."""

    def __init__(self, original: Participant, recorded: list[list[tuple[str, Any]]]) -> None:
        self._inputs = original.inputs()
        self._outputs = original.outputs()
        self._recorded = recorded
        self._topics = [s.topic for s in self._inputs]

    def inputs(self) -> list:
        return self._inputs

    def outputs(self) -> list:
        return self._outputs

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        for topic in self._topics:  # read every input once, as a participant does
            inputs.latest(topic)
        rec = self._recorded[tick.index] if tick.index < len(self._recorded) else []
        return [Published(topic, _build(recipe)) for topic, recipe in rec]


def _real(repeat: int) -> tuple[float, float, int, dict[str, list]]:
    """The in-process bench: (best wall s, kernel s in that run, ticks, recorded outputs). The
    first run records the outputs (an observer, not timed); the best of the others counts."""
    best = float("inf")
    kernel_s = 0.0
    recorded: dict[str, list] = {}
    ticks = 0
    original = egripper_kernel.integrate
    for r in range(repeat + 1):
        bench = Bench(autostart=SEQUENCES)
        spent = [0.0]

        def timed(*a: Any, spent: list = spent) -> int:
            t0 = time.perf_counter()
            try:
                return original(*a)
            finally:
                spent[0] += time.perf_counter() - t0

        if r == 0:
            rec: dict[str, list] = {n: [] for n in bench.graph.names}

            def observe(tick: TickInfo, name: str, outs: list, rec: dict = rec) -> None:
                rec[name].append([(o.topic, _recipe(o.value)) for o in outs])

            bench.graph.observers.append(observe)
        egripper_kernel.integrate = timed  # EGripperPlant.step imports it at each call
        try:
            start = time.perf_counter()
            bench.run(max_sim_time_s=600.0)
            wall = time.perf_counter() - start
        finally:
            egripper_kernel.integrate = original
        if r == 0:
            recorded = rec
            ticks = bench.tick_index + 1
        elif wall < best:
            best, kernel_s = wall, spent[0]
    return best, kernel_s, ticks, recorded


def _echo(bench_names: list[str], originals: list[Participant], recorded: dict, ticks: int,
          tick_ns: int, repeat: int) -> float:  # fmt: skip
    best = float("inf")
    for _ in range(repeat):
        parts = [Echo(p, recorded[n]) for n, p in zip(bench_names, originals, strict=True)]
        graph = Graph(parts, tick_ns, names=bench_names)
        start = time.perf_counter()
        for _ in range(ticks):
            graph.step()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()}")
    wall, kernel_s, ticks, recorded = _real(a.repeat)
    bench = Bench(autostart=SEQUENCES)
    names = list(bench.graph.names)
    echo = _echo(names, list(bench.graph.participants), recorded, ticks, bench.tick_ns, a.repeat)
    per = 1e6 / ticks
    budget = bench.tick_ns * 1e-9 / 50 * 1e6
    msgs = sum(len(t) for r in recorded.values() for t in r) / ticks
    print(
        f"ticks {ticks} ({ticks * bench.tick_ns * 1e-9:.2f} s simulated), {msgs:.1f} outputs per tick"
    )
    print(
        f"  the in-process bench:   {wall * per:6.1f} us per tick (x{ticks * bench.tick_ns * 1e-9 / wall:.1f}), of which the plant kernel {kernel_s * per:.1f}"
    )
    print(
        f"  echo participants:      {echo * per:6.1f} us per tick (the graph, port values, messages; no logic)"
    )
    rest = budget - echo * per
    print(
        f"  x50 = {budget:.0f} us per tick: leaves {rest:.1f} us for the plant kernel and every participant's logic"
    )
    print(
        f"  today's logic and the plant's Python: {(wall - echo - kernel_s) * per:.1f} us; the kernel {kernel_s * per:.1f} us"
    )
    print(f"load average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
