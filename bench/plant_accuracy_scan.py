"""How robust is ``plant_angle_error_rad``, and where does the E-Gripper plant's error come from?

The benchmark's figure (``perf/plant.py``) is one number: the largest joint-angle deviation of
the replay of ``sphere_grasp_load_test`` from the same model at step / 10, at the calibrated
parameters. Near a breakaway of the sphere (the load test pulls it out of the grip) a small
error in the state can start the slip a little earlier, so one number may be luck. This script
measures (issue 6, session 13; figures in docs/PERFORMANCE.md):

1. **The scan** (``--scan``): the same figure at friction coefficients x(1 - span .. 1 + span)
   of the calibrated ones (``--points``), for the configured integration and, with
   ``--compare``, for the settings before session 13 (``integration.start_substeps`` 1 and
   ``mechanics.bristle_relax_time_s`` 1 ms). The model's own sensitivity to the coefficient
   (the reference at x1 against the reference at x(1 + 1e-3)) is printed beside it.
2. **The first substep** (``--first``): from the replay's own state at the start of every tick
   over a window of the load test, one substep of the plant against the same substep taken in
   40 parts: the hose (regulator outlet) and loading-cylinder pressure errors, for
   ``start_substeps`` 1, 2 and 3. A set-point change at the tick's start moves the regulator's
   opening inside that substep.

A measurement, not a test. ``.venv/bin/python bench/plant_accuracy_scan.py [--scan]
[--compare] [--first] [--points 21] [--span 0.005]`` (no option: all; ~6 min on this
machine).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.models import egripper_kernel as K  # noqa: E402
from soft_gripper_ros.models.egripper import EGripperPlant  # noqa: E402
from soft_gripper_ros.perf.plant import _replay, capture_schedule  # noqa: E402

OLD = {"start_substeps": 1.0, "relax_s": 1.0e-3}
"""The integration settings before session 13."""


def replay(cap: dict, mu_scale: float, refine: int, old: bool) -> tuple[np.ndarray, int]:
    """The benchmark's open-loop replay (``perf.plant._replay``) with the friction coefficients
    scaled (and ``old``: the settings before session 13). :returns: (joint angles (n, 45),
    RK4 steps)."""
    mp = cap["params"].mechanics
    fp = {K.F_MU_S: mp.mu_static * mu_scale, K.F_MU_K: mp.mu_kinetic * mu_scale}
    if old:
        fp[K.F_START_SPLIT] = OLD["start_substeps"]
        fp[K.F_RELAX] = OLD["relax_s"]
    schedule = (cap["dts"], cap["drives"], cap["mounted"])
    theta, _, steps, _ = _replay(cap["params"], cap["x0"], schedule, refine=refine, fp=fp)
    return theta, steps


def scan(cap: dict, points: int, span: float, compare: bool) -> None:
    t = np.cumsum(cap["dts"])
    ref0, _ = replay(cap, 1.0, 10, False)
    ref1, _ = replay(cap, 1.0 + 1e-3, 10, False)
    print(f"model sensitivity: reference at mu x1.001 vs x1: {np.abs(ref1 - ref0).max():.2e} rad")
    variants = [("configured", False)] + ([("before session 13", True)] if compare else [])
    worst = {name: [] for name, _ in variants}
    for scale in np.linspace(1.0 - span, 1.0 + span, points):
        row = [f"mu x{scale:.4f}"]
        for name, old in variants:
            theta, steps = replay(cap, scale, 1, old)
            ref, _ = replay(cap, scale, 10, old)
            err = np.abs(theta - ref).max(axis=1)
            worst[name].append(float(err.max()))
            row.append(f"{name}: {err.max():.2e} rad at {t[err.argmax()]:.2f} s ({steps} steps)")
        print(" | ".join(row), flush=True)
    for name, errs in worst.items():
        over = sum(e > 1e-3 for e in errs)
        print(f"{name}: max {max(errs):.2e} rad, {over} of {len(errs)} above 1e-3")


def first_substep(cap: dict, t0: float = 14.0, t1: float = 16.4) -> None:
    """One substep from the replay's own tick-start states, against 40 parts of it."""
    plant = EGripperPlant(cap["params"])
    km = plant.kernel_model()
    h = km.fp[K.F_H_CONTACT]
    x = cap["x0"].copy()
    t = np.cumsum(cap["dts"])
    starts = []
    for k in range(cap["dts"].size):
        if t0 <= t[k] - cap["dts"][k] < t1:
            starts.append((k, x.copy()))
        km.fp[K.F_MOUNTED] = cap["mounted"][k]
        K.integrate(x, cap["dts"][k], km.fp, cap["drives"][k], *km.args())
    i_hose = x.size - K.N_HOSE
    for split in (1, 2, 3):
        run = EGripperPlant(cap["params"]).kernel_model()
        ref = EGripperPlant(cap["params"]).kernel_model()
        run.fp[K.F_START_SPLIT] = float(split)
        ref.fp[K.F_START_SPLIT] = 1.0
        ref.fp[K.F_H_FREE] = ref.fp[K.F_H_CONTACT] = h / 40
        hose = cyl = 0.0
        for k, x0 in starts:
            run.fp[K.F_MOUNTED] = ref.fp[K.F_MOUNTED] = cap["mounted"][k]
            xa, xb = x0.copy(), x0.copy()
            K.integrate(xa, h, run.fp, cap["drives"][k], *run.args())
            K.integrate(xb, h, ref.fp, cap["drives"][k], *ref.args())
            hose = max(hose, float(np.abs(xa[i_hose:] - xb[i_hose:]).max()))
            cyl = max(cyl, abs(float(xa[9] - xb[9])))
        print(
            f"start_substeps {split}: first substep of the {len(starts)} ticks in "
            f"{t0:g}-{t1:g} s: hose error <= {hose:.1f} Pa, loading cylinder <= {cyl:.2f} Pa"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan", action="store_true", help="the friction-coefficient scan")
    ap.add_argument("--compare", action="store_true", help="the scan with the old settings too")
    ap.add_argument("--first", action="store_true", help="the first substep's error")
    ap.add_argument("--points", type=int, default=21)
    ap.add_argument("--span", type=float, default=0.005)
    args = ap.parse_args()
    everything = not (args.scan or args.first)
    cap = capture_schedule()
    if args.scan or everything:
        scan(cap, args.points, args.span, args.compare or everything)
    if args.first or everything:
        first_substep(cap)


if __name__ == "__main__":
    main()
