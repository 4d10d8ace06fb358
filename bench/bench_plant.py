"""Cost of one plant tick: ``EGripperPlant.step(0.002)`` with and without finger contact.

Builds the plant from the bench's model + calibration files (config/bench.yaml) and times N
ticks in two states:

* ``free``: the finger channels' regulators set to 10 kPa (gauge), directional valves charging;
  the fingers bend a little but stay well clear of the seated 180 mm sphere;
* ``contact``: the finger channels charged at 150 kPa and held for 0.5 s first, so the three
  fingers grip the seated sphere (the load-test state of 001_48d883bd2c40a80c.txt Sec. 4.3.1).

Both with the compiled kernel (``EGripperPlant.step``, one numba call) and, with ``--numpy``,
the numpy reference (``compiled=False``).

Prints mean and median wall time per tick [ms], the mean process CPU time per tick [ms] and
ticks/s (wall), with the machine's load average (other processes inflate the wall figures). A figure for comparison, not a test (the
demo target is <= 0.6 ms per tick on the 2-core CI machine)::

    .venv/bin/python bench/bench_plant.py [--ticks 2000]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.devices.valves import ValveChannel, ValveDrive, load_valve_channels  # noqa: E402
from soft_gripper_ros.models.constants import P_ATM_PA  # noqa: E402
from soft_gripper_ros.models.egripper import CHANNEL_NAMES, EGripperPlant  # noqa: E402
from soft_gripper_ros.sim.config import load_bench_config, model_config, plant_params  # noqa: E402

TICK_S: float = 0.002
"""Lockstep tick of config/bench.yaml [s]."""


def charged_drives(gauge_pa: float) -> list[ValveDrive]:
    """The configured finger channels set to ``gauge_pa`` and charging; load channel vented."""
    specs = load_valve_channels(model_config(load_bench_config())["valves"], CHANNEL_NAMES)
    out = []
    for ch in CHANNEL_NAMES:
        dev = ValveChannel(specs[ch], ch)
        if ch != "load":
            dev.write_setpoint(gauge_pa)
            dev.write_directional(True)
        for _ in range(100):
            dev.step(TICK_S, P_ATM_PA)
        out.append(dev.drive())
    return out


def time_ticks(plant: EGripperPlant, ticks: int) -> tuple[list[float], float]:
    """Time ``ticks`` calls of ``plant.step(TICK_S)`` + ``outputs()`` (what a tick costs).

    :returns: wall time of each tick [s] and the mean process CPU time per tick [s] (less
        sensitive to other processes on a loaded machine).
    """
    durations = []
    clock = time.perf_counter
    cpu_start = time.process_time()
    for _ in range(ticks):
        start = clock()
        plant.step(TICK_S)
        plant.outputs()
        durations.append(clock() - start)
    return durations, (time.process_time() - cpu_start) / ticks


def scenario(
    name: str, gauge_pa: float, ticks: int, warmup_s: float, compiled: bool = True
) -> tuple[str, list[float], float]:
    """Build a fresh plant, charge it at ``gauge_pa``, warm up, then time ``ticks`` ticks."""
    plant = EGripperPlant(plant_params(load_bench_config()), compiled=compiled)
    plant.set_drives(charged_drives(gauge_pa))
    for _ in range(int(round(warmup_s / TICK_S))):
        plant.step(TICK_S)
    out = plant.outputs()
    kind = "compiled" if compiled else "numpy"
    label = f"{name}, {kind} ({int(out.in_contact.sum())}/9 segments in contact)"
    return (label, *time_ticks(plant, ticks))


def main() -> None:
    """Time the two scenarios and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000, help="timed ticks per scenario")
    parser.add_argument("--numpy", action="store_true", help="also time the numpy reference")
    args = parser.parse_args()
    params = plant_params(load_bench_config())
    print(f"substep_s = {params.substep_s:g}, tick = {TICK_S * 1e3:g} ms, {args.ticks} ticks")
    if hasattr(os, "getloadavg"):
        print(f"load average (1 min) {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"{'scenario':40s} {'mean ms':>8s} {'median ms':>10s} {'cpu ms':>7s} {'ticks/s':>9s}")
    runs = [(n, g, w, True) for n, g, w in (("free", 10.0e3, 0.3), ("contact", 150.0e3, 0.5))]
    if args.numpy:
        runs += [(n, g, w, False) for n, g, w, _ in runs]
    for name, gauge_pa, warmup_s, compiled in runs:
        label, durations, cpu_s = scenario(name, gauge_pa, args.ticks, warmup_s, compiled)
        mean = statistics.fmean(durations)
        print(
            f"{label:40s} {mean * 1e3:8.3f} {statistics.median(durations) * 1e3:10.3f} "
            f"{cpu_s * 1e3:7.3f} {1.0 / mean:9.0f}"
        )


if __name__ == "__main__":
    main()
