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

TICK_S: float = 0.002
"""Bench tick of config/bench.yaml [s]: the drives are held over one tick."""

SEQUENCE: str = "sphere_grasp_load_test"
"""The sequence whose valve-drive schedule is replayed (001 Sec. 4.3.1, contact resolved)."""


def capture_schedule(max_sim_time_s: float = 600.0) -> dict[str, Any]:
    """Run the in-process bench once and record what the plant was driven with.

    :param max_sim_time_s: stop the sequence early [s] (tiny runs).
    :returns: ``{"drives": (n, 4, 11), "mounted": (n,), "params": EGripperParams, "x0": (n_x,)}``
        where tick k of the replay uses ``drives[k]`` and ``mounted[k]``.
    """
    from soft_gripper_ros.sim.bench import Bench

    bench = Bench(autostart=[SEQUENCE])
    plant = bench.plant.plant
    drives: list[np.ndarray] = []
    mounted: list[float] = []
    x0 = None
    limit = int(round(max_sim_time_s / TICK_S))
    while not bench.controller.autostart_done and bench.tick_index < limit:
        before = plant.state()
        bench.step()
        if bench.tick_index == 0:
            continue  # tick 0 does not step the plant
        if x0 is None:
            x0 = before
        drives.append(plant.drive_matrix.copy())
        mounted.append(1.0 if plant._mechanics.object_mounted else 0.0)
    return {
        "drives": np.ascontiguousarray(np.array(drives)),
        "mounted": np.array(mounted),
        "params": plant.params,
        "x0": x0,
    }


def _replay(
    params: Any, x0: np.ndarray, drives: np.ndarray, mounted: np.ndarray, refine: int = 1
) -> tuple[np.ndarray, float, int]:
    """Compiled open-loop replay. :returns: (joint angles (n, 45), wall s, RK4 steps)."""
    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.egripper_kernel import F_H_CONTACT, F_H_FREE, integrate_schedule

    plant = EGripperPlant(params)
    km = plant.kernel_model()
    km.fp[F_H_FREE] /= refine
    km.fp[F_H_CONTACT] /= refine
    x = x0.copy()
    theta = np.empty((drives.shape[0], 45))
    start = time.perf_counter()
    steps = integrate_schedule(x, TICK_S, km.fp, drives, mounted, *km.args(), theta)
    return theta, time.perf_counter() - start, int(steps)


def _replay_api(params: Any, x0: np.ndarray, drives: np.ndarray, mounted: np.ndarray) -> float:
    """The replay through ``EGripperPlant.step`` per tick. :returns: wall s."""
    from soft_gripper_ros.models.egripper import EGripperPlant

    plant = EGripperPlant(params)
    plant.set_state(x0)
    matrix = plant.drive_matrix
    mech = plant._mechanics
    start = time.perf_counter()
    for k in range(drives.shape[0]):
        matrix[:] = drives[k]  # the compiled step reads the matrix (apply_drive)
        flag = bool(mounted[k])
        if flag != mech.object_mounted:
            plant.set_object_mounted(flag)
        plant.step(TICK_S)
    return time.perf_counter() - start


def _lsoda(params: Any, x0: np.ndarray, drives: np.ndarray, mounted: np.ndarray) -> float:
    """solve_ivp LSODA (rtol 1e-6) on the numpy right-hand side, one solve per tick. :returns:
    wall s."""
    from scipy.integrate import solve_ivp

    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.regulator import ValveDrive

    plant = EGripperPlant(params, compiled=False)
    mech = plant._mechanics
    x = x0.copy()
    start = time.perf_counter()
    for k in range(drives.shape[0]):
        plant.set_drives([_drive_from_row(row, ValveDrive) for row in drives[k]])
        flag = bool(mounted[k])
        if flag != mech.object_mounted:
            mech.set_object_mounted(flag)
        sol = solve_ivp(plant.derivatives, (0.0, TICK_S), x, method="LSODA", rtol=1e-6)
        x = sol.y[:, -1]
    return time.perf_counter() - start


def _drive_from_row(row: np.ndarray, cls: type) -> Any:
    return cls(
        float(row[0]),
        bool(row[1] > 0.5),
        *(float(v) for v in row[2:]),
    )


def _batch(
    params: Any, x0: np.ndarray, drives: np.ndarray, mounted: np.ndarray, n: int
) -> tuple[float, int]:
    """n grippers replaying the schedule in one batched kernel. :returns: (wall s, steps)."""
    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.egripper_kernel import F_MOUNTED, integrate_batch

    plant = EGripperPlant(params)
    km = plant.kernel_model()
    xs = np.ascontiguousarray(np.tile(x0, (n, 1)))
    per = np.empty((n, drives.shape[1], drives.shape[2]))
    steps = 0
    start = time.perf_counter()
    for k in range(drives.shape[0]):
        per[:] = drives[k]
        km.fp[F_MOUNTED] = mounted[k]
        steps += integrate_batch(xs, TICK_S, km.fp, per, *km.args())
    return time.perf_counter() - start, steps


def measure_plant(tiny: bool = False) -> dict[str, Any]:
    """Measure the plant (module doc). ``tiny``: short spans, a few seconds in all.

    :returns: the four benchmark keys plus context (spans, steps, wall times, machine).
    """
    t_capture = time.perf_counter()
    schedule = capture_schedule(max_sim_time_s=1.5 if tiny else 600.0)
    capture_wall = time.perf_counter() - t_capture
    params, x0 = schedule["params"], schedule["x0"]
    drives, mounted = schedule["drives"], schedule["mounted"]
    n = drives.shape[0]
    span_s = n * TICK_S
    # warm the compiled kernels (numba cache) before timing
    _replay(params, x0, drives[:2], mounted[:2])
    theta, wall, steps = _replay(params, x0, drives, mounted)
    theta_ref, wall_ref, _ = _replay(params, x0, drives, mounted, refine=10)
    api_wall = _replay_api(params, x0, drives, mounted)
    # LSODA on a span of the schedule with contact (the grip and first pulls), same span compiled
    lsoda_ticks = min(n, 50 if tiny else 500)
    first = max(0, min(n - lsoda_ticks, int(np.argmax(mounted > 0.5)) + (0 if tiny else 1000)))
    seg = slice(first, first + lsoda_ticks)
    # the state at the start of that span, from the compiled run's replay up to it
    x_seg = _state_at(params, x0, drives, mounted, first)
    lsoda_wall = _lsoda(params, x_seg, drives[seg], mounted[seg])
    _, seg_wall, _ = _replay(params, x_seg, drives[seg], mounted[seg])
    batch_ticks = min(n, 250 if tiny else 2500)
    b1, _ = _batch(params, x0, drives[:batch_ticks], mounted[:batch_ticks], 1)
    b10, _ = _batch(params, x0, drives[:batch_ticks], mounted[:batch_ticks], 10)
    batch_span = batch_ticks * TICK_S
    import numba
    import scipy

    return {
        "plant_rtf_9ch": span_s / wall,
        "plant_angle_error_rad": float(np.max(np.abs(theta - theta_ref))),
        "plant_speedup_vs_lsoda": lsoda_wall / seg_wall,
        "plant_rtf_90ch": batch_span / b10,
        "plant_step_rtf_9ch": span_s / api_wall,
        "plant_batch_cost_ratio": b10 / (10.0 * b1),
        "plant_span_s": span_s,
        "plant_ticks": n,
        "plant_rk4_steps": steps,
        "plant_wall_s": wall,
        "plant_reference_wall_s": wall_ref,
        "plant_step_api_wall_s": api_wall,
        "plant_lsoda_span_s": lsoda_ticks * TICK_S,
        "plant_lsoda_wall_s": lsoda_wall,
        "plant_lsoda_compiled_wall_s": seg_wall,
        "plant_batch_span_s": batch_span,
        "plant_batch_wall_1_s": b1,
        "plant_batch_wall_10_s": b10,
        "plant_capture_wall_s": capture_wall,
        "plant_integrator": "fixed-step RK4, substep 1 ms free / 0.5 ms within 5 mm of contact",
        "machine": platform.platform(),
        "cpus": os.cpu_count(),
        "load_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "numpy": np.__version__,
    }


def _state_at(
    params: Any, x0: np.ndarray, drives: np.ndarray, mounted: np.ndarray, ticks: int
) -> np.ndarray:
    from soft_gripper_ros.models.egripper import EGripperPlant
    from soft_gripper_ros.models.egripper_kernel import integrate_schedule

    plant = EGripperPlant(params)
    km = plant.kernel_model()
    x = x0.copy()
    if ticks > 0:
        theta = np.empty((ticks, 45))
        integrate_schedule(x, TICK_S, km.fp, drives[:ticks], mounted[:ticks], *km.args(), theta)
    return x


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
