"""Plant speed and accuracy: ``measure_plant(tiny=False) -> dict``.

What is measured (keys of issue 6's benchmark table):

* ``plant_rtf_9ch``: the full 3-finger E-Gripper plant (9 finger chambers + loading cylinder,
  the 4 valve channels' regulator/hose states, contact resolved) driven open loop with the
  valve-drive schedule of the ``sphere_grasp_load_test`` sequence, simulated seconds per wall
  second. The schedule (per 2 ms bench tick: the 4 :class:`~soft_gripper_ros.models.regulator.
  ValveDrive` rows and the rig's object_mounted flag) is captured once from an in-process
  :class:`~soft_gripper_ros.sim.bench.Bench` run, so no ROS is needed. The replay is one compiled
  call (``egripper_kernel.integrate_schedule``); ``plant_step_rtf_9ch`` is the same replay through
  the Python API (``EGripperPlant.step`` per tick), which adds the call overhead per tick.
* ``plant_angle_error_rad``: max |joint angle - reference| over every tick of that replay; the
  reference is the same model and schedule with substeps / 10 (RK4's error falls as h^4, so the
  reference is ~1e4 times closer to the exact solution than the run).
* ``plant_speedup_vs_lsoda``: wall time of ``scipy.integrate.solve_ivp(method="LSODA",
  rtol=1e-6)`` on the numpy right-hand side (``EGripperPlant.derivatives``, drives held per
  tick, one solve per tick as the drives change) over a span of the schedule, divided by the
  compiled replay's wall time over the same span.
* ``plant_rtf_90ch``: ten grippers in one plant (``egripper_kernel.integrate_batch`` over a
  (10, n) state), each replaying the schedule; ``plant_batch_cost_ratio`` = wall(10) / (10 x
  wall(1)) shows the cost is linear in N.

``tiny=True`` shortens every span (a smoke test runs it in seconds).
"""

from __future__ import annotations

import os
import platform
import time
from typing import Any

import numpy as np

SEQUENCE: str = "sphere_grasp_load_test"
"""The sequence whose valve-drive schedule is replayed (001 Sec. 4.3.1, contact resolved)."""


def capture_schedule(max_sim_time_s: float = 600.0, sequence: str = SEQUENCE) -> dict[str, Any]:
    """Run the in-process bench once and record what the plant was driven with.

    Every ``EGripperPlant.step`` call of the bench (one per drive segment: a tick, or the parts
    of a tick split at a solenoid's switching instant) is recorded with its drives and the rig's
    object_mounted flag.

    :param max_sim_time_s: stop the sequence early [s] (tiny runs).
    :param sequence: the sequence run (default: the benchmark's).
    :returns: ``{"dts": (n,), "drives": (n, 4, 11), "mounted": (n,), "params", "x0"}``: step k
        of the replay advances ``dts[k]`` with ``drives[k]`` and ``mounted[k]``.
    """
    from soft_gripper_ros.sim.bench import Bench

    bench = Bench(autostart=[sequence])
    plant = bench.plant.core.plant
    x0 = plant.state()
    dts: list[float] = []
    drives: list[np.ndarray] = []
    mounted: list[float] = []
    original = plant.step

    def recording_step(dt_s: float) -> None:
        if dt_s > 0.0:
            dts.append(float(dt_s))
            drives.append(plant.drive_matrix.copy())
            mounted.append(1.0 if plant._mechanics.object_mounted else 0.0)
        original(dt_s)

    plant.step = recording_step  # type: ignore[method-assign]
    bench.run(max_sim_time_s=max_sim_time_s)
    return {
        "dts": np.array(dts),
        "drives": np.ascontiguousarray(np.array(drives)),
        "mounted": np.array(mounted),
        "params": plant.params,
        "x0": x0,
    }


Schedule = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(dts (n,), drives (n, 4, 11), mounted (n,)) of :func:`capture_schedule`."""


def _cut(schedule: Schedule, part: slice) -> Schedule:
    dts, drives, mounted = schedule
    return dts[part].copy(), np.ascontiguousarray(drives[part]), mounted[part].copy()


def _replay(
    params: Any,
    x0: np.ndarray,
    schedule: Schedule,
    refine: int = 1,
    fp: dict[int, float] | None = None,
) -> tuple[np.ndarray, float, int, np.ndarray]:
    """Compiled open-loop replay, one call. ``fp``: kernel constants set first (index of
    ``egripper_kernel.F_*`` -> value; bench/plant_accuracy_scan.py), before ``refine`` divides
    the substeps. :returns: (joint angles (n, 45), wall s, RK4 steps, final state)."""
    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.egripper_kernel import F_H_CONTACT, F_H_FREE, integrate_schedule

    dts, drives, mounted = schedule
    plant = EGripperPlant(params)
    km = plant.kernel_model()
    for index, value in (fp or {}).items():
        km.fp[index] = value
    km.fp[F_H_FREE] /= refine
    km.fp[F_H_CONTACT] /= refine
    x = x0.copy()
    theta = np.empty((dts.size, 45))
    start = time.perf_counter()
    steps = integrate_schedule(x, dts, km.fp, drives, mounted, *km.args(), theta)
    return theta, time.perf_counter() - start, int(steps), x


def _replay_api(params: Any, x0: np.ndarray, schedule: Schedule) -> float:
    """The replay through ``EGripperPlant.step`` per drive segment. :returns: wall s."""
    from soft_gripper_ros.models.egripper import EGripperPlant

    dts, drives, mounted = schedule
    plant = EGripperPlant(params)
    plant.set_state(x0)
    matrix = plant.drive_matrix
    mech = plant._mechanics
    start = time.perf_counter()
    for k in range(dts.size):
        matrix[:] = drives[k]  # the compiled step reads the matrix (egripper_kernel.apply_drive)
        flag = bool(mounted[k])
        if flag != mech.object_mounted:
            plant.set_object_mounted(flag)
        plant.step(float(dts[k]))
    return time.perf_counter() - start


def _lsoda(params: Any, x0: np.ndarray, schedule: Schedule) -> float:
    """solve_ivp LSODA (rtol 1e-6) on the numpy right-hand side, one solve per drive segment.
    :returns: wall s."""
    from scipy.integrate import solve_ivp

    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.regulator import ValveDrive

    dts, drives, mounted = schedule
    plant = EGripperPlant(params, compiled=False)
    mech = plant._mechanics
    x = x0.copy()
    start = time.perf_counter()
    for k in range(dts.size):
        plant.set_drives([_drive_from_row(row, ValveDrive) for row in drives[k]])
        flag = bool(mounted[k])
        if flag != mech.object_mounted:
            mech.set_object_mounted(flag)
        sol = solve_ivp(plant.derivatives, (0.0, float(dts[k])), x, method="LSODA", rtol=1e-6)
        x = sol.y[:, -1]
    return time.perf_counter() - start


def _drive_from_row(row: np.ndarray, cls: type) -> Any:
    return cls(float(row[0]), bool(row[1] > 0.5), *(float(v) for v in row[2:]))


def _batch(params: Any, x0: np.ndarray, schedule: Schedule, n: int) -> tuple[float, int]:
    """n grippers replaying the schedule in one batched kernel. :returns: (wall s, steps)."""
    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.egripper_kernel import F_MOUNTED, integrate_batch

    dts, drives, mounted = schedule
    plant = EGripperPlant(params)
    km = plant.kernel_model()
    xs = np.ascontiguousarray(np.tile(x0, (n, 1)))
    per = np.ascontiguousarray(np.tile(drives[0], (n, 1, 1)))
    steps = 0
    integrate_batch(xs[:1].copy(), 0.0, km.fp, per[:1], *km.args())  # compile outside timing
    start = time.perf_counter()
    for k in range(dts.size):
        per[:] = drives[k]
        km.fp[F_MOUNTED] = mounted[k]
        steps += integrate_batch(xs, float(dts[k]), km.fp, per, *km.args())
    return time.perf_counter() - start, steps


def measure_plant(tiny: bool = False, repeat: int = 3) -> dict[str, Any]:
    """Measure the plant (module doc). ``tiny``: short spans, a few seconds in all.

    :param repeat: timed runs of the replay and of the batch (each ~0.1 s here); their median
        is the figure, every run in ``plant_rtf_9ch_runs`` / ``plant_rtf_90ch_runs`` (a single
        run of this length varied by +-15 % minutes apart on this shared machine).
    :returns: the four benchmark keys plus context (spans, steps, wall times, machine).
    """
    import numba
    import scipy

    t_capture = time.perf_counter()
    cap = capture_schedule(max_sim_time_s=2.0 if tiny else 600.0)
    capture_wall = time.perf_counter() - t_capture
    params, x0 = cap["params"], cap["x0"]
    schedule: Schedule = (cap["dts"], cap["drives"], cap["mounted"])
    n = schedule[0].size
    span_s = float(schedule[0].sum())
    _replay(params, x0, _cut(schedule, slice(0, 2)))  # compile (numba cache) outside timing
    replays = [_replay(params, x0, schedule) for _ in range(max(1, repeat))]
    walls = sorted(r[1] for r in replays)
    theta, _, steps, _ = replays[0]
    assert all(np.array_equal(r[0], theta) for r in replays)  # (deterministic)
    wall = walls[(len(walls) - 1) // 2]
    theta_ref, wall_ref, _, _ = _replay(params, x0, schedule, refine=10)
    api_wall = _replay_api(params, x0, schedule)
    # the batch before LSODA: scipy's LSODA runs numpy's multithreaded BLAS, whose idle threads
    # keep spinning on the other core for a while after it (CPU 25.5 s in 13.4 s of wall, and
    # 0.27 s in the next 0.17 s replay, session 13), so a replay just after it would compete
    # for the core
    batch_n = min(n, 50 if tiny else 500)
    part = _cut(schedule, slice(0, batch_n))
    b1 = sorted(_batch(params, x0, part, 1)[0] for _ in range(max(1, repeat)))
    b10 = sorted(_batch(params, x0, part, 10)[0] for _ in range(max(1, repeat)))
    # LSODA over a span of the schedule in contact (grip and pulls); the compiled replay over it
    lsoda_n = min(n, 20 if tiny else 100)
    mounted_at = int(np.argmax(schedule[2] > 0.5))
    first = max(0, min(n - lsoda_n, mounted_at + (0 if tiny else 400)))
    head = _cut(schedule, slice(0, first))
    x_seg = _replay(params, x0, head)[3] if first > 0 else x0.copy()
    seg = _cut(schedule, slice(first, first + lsoda_n))
    seg_wall = _replay(params, x_seg, seg)[1]  # (before LSODA too, for the same reason)
    lsoda_wall = _lsoda(params, x_seg, seg)
    b10_runs = [float(part[0].sum()) / w for w in b10]
    b1, b10 = b1[(len(b1) - 1) // 2], b10[(len(b10) - 1) // 2]
    batch_span = float(part[0].sum())
    return {
        "plant_rtf_9ch": span_s / wall,
        "plant_rtf_9ch_runs": [span_s / w for w in walls],
        "plant_rtf_90ch_runs": b10_runs,
        "plant_angle_error_rad": float(np.max(np.abs(theta - theta_ref))),
        "plant_speedup_vs_lsoda": lsoda_wall / seg_wall,
        "plant_rtf_90ch": batch_span / b10,
        "plant_step_rtf_9ch": span_s / api_wall,
        "plant_batch_cost_ratio": b10 / (10.0 * b1),
        "plant_span_s": span_s,
        "plant_steps": n,
        "plant_rk4_steps": steps,
        "plant_wall_s": wall,
        "plant_reference_wall_s": wall_ref,
        "plant_step_api_wall_s": api_wall,
        "plant_lsoda_span_s": float(seg[0].sum()),
        "plant_lsoda_wall_s": lsoda_wall,
        "plant_lsoda_compiled_wall_s": seg_wall,
        "plant_batch_span_s": batch_span,
        "plant_batch_wall_1_s": b1,
        "plant_batch_wall_10_s": b10,
        "plant_capture_wall_s": capture_wall,
        "plant_integrator": (
            f"fixed-step RK4, substep {params.substep_s * 1e3:.4g} ms, the hoses by ETDRK4: "
            f"{params.hose_exponential} (config/egripper.yaml integration; reference: / 10)"
        ),
        "machine": platform.platform(),
        "cpus": os.cpu_count(),
        "load_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "numpy": np.__version__,
    }


def main() -> None:
    """``python -m soft_gripper_ros.perf.plant [--tiny]``: print the measurement as JSON."""
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tiny", action="store_true", help="short spans (smoke test)")
    args = ap.parse_args()
    print(json.dumps(measure_plant(tiny=args.tiny), indent=2))


if __name__ == "__main__":
    main()
