"""Sensitivity of the sphere-grasp contact pressures to the geometry the paper does not give.

001_48d883bd2c40a80c.txt Sec. 4.3.1: "the enveloping grip of the sphere is accomplished at
approximately 43 kPa". The model's contact pressures depend on design values that 001 omits
(palm radius, the height of the sphere seat below the palm face) or gives only loosely (finger
tilt, segment wall thickness); this script varies them one at a time around the shipped config
(config/egripper.yaml + config/egripper_calibration.yaml) and prints, per variant:

* ``qs any`` / ``qs all``: quasi-static free-finger predictions of
  :func:`soft_gripper_ros.models.contact.predict_first_contact_pressure` (first touch of any
  segment; every segment of the *free* finger at the sphere surface, an envelope indicator);
* ``sim first`` / ``sim env``: the ``first_contact_pressure`` and ``enveloping_grip_pressure``
  rows of the ``contact_ramp`` step (50 kPa/s) of ``sphere_grasp_load_test``, simulated with the
  in-process bench (:class:`soft_gripper_ros.sim.bench.Bench`); the run stops once both rows exist
  (or the ramp ends): the load test itself is not run;
* the free bending angle of segments s1 (tip), s2, s3 (root) at 43 kPa, ``plant.equilibrium``.

Figures to compare, not a test::

    .venv/bin/python bench/contact_sensitivity.py [--only palm_radius|pad_offset|tilt|wall]
        [--jobs N] [--load-test]

``--load-test`` also runs the pull-off load test per variant (~12 s each) and adds the grip
onset (``report.grip_onset_kpa``), its R^2 and the force at 150 kPa.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.models.contact import predict_first_contact_pressure  # noqa: E402
from soft_gripper_ros.models.egripper import EGripperParams, EGripperPlant, deep_merge  # noqa: E402
from soft_gripper_ros.report import grip_onset_kpa  # noqa: E402
from soft_gripper_ros.sim.bench import Bench  # noqa: E402
from soft_gripper_ros.sim.config import load_bench_config, model_config  # noqa: E402

PAPER_PA: float = 43.0e3
"""001 Sec. 4.3.1: enveloping grip of the 180 mm sphere at about 43 kPa [Pa]."""

SEQUENCE: str = "sphere_grasp_load_test"
RAMP_STEP: str = "contact_ramp"
ROWS: tuple[str, str] = ("first_contact_pressure", "enveloping_grip_pressure")
MAX_SIM_TIME_S: float = 6.0
"""Cap of simulated time per variant [s]: reseat + seat wait + the 3 s ramp to 150 kPa."""

SEGMENTS: tuple[str, ...] = ("s1", "s2", "s3")
FAMILIES: tuple[str, ...] = ("palm_radius", "pad_offset", "tilt", "wall")
WALL_SCALES: tuple[float, ...] = (0.7, 0.85)
"""Scale factors of the three wall thicknesses (1.0 = the baseline row)."""


def wall_thickness_m() -> dict[str, float]:
    """Shipped wall thickness of every segment [m] (model + calibration)."""
    segments = model_config(load_bench_config())["segments"]
    return {s: float(segments[s]["wall_thickness_m"]) for s in SEGMENTS}


def variants(families: list[str]) -> list[tuple[str, dict[str, Any] | None]]:
    """(label, model overrides) of the baseline (None: the shipped config) and every variant."""
    out: list[tuple[str, dict[str, Any] | None]] = [("baseline (shipped config)", None)]
    if "palm_radius" in families:
        for v in (0.050, 0.060, 0.065):
            out.append((f"palm_radius_m = {v:.3f}", {"mechanics": {"palm_radius_m": v}}))
    if "pad_offset" in families:
        for v in (0.02, 0.04):
            out.append((f"palm_pad_offset_m = {v:.3f}", {"mechanics": {"palm_pad_offset_m": v}}))
    if "tilt" in families:
        for v in (30.0, 40.0):
            out.append((f"finger_tilt_deg = {v:.0f}", {"mechanics": {"finger_tilt_deg": v}}))
    if "wall" in families:
        base = wall_thickness_m()
        for k in WALL_SCALES:
            seg = {s: {"wall_thickness_m": k * base[s]} for s in SEGMENTS}
            out.append((f"wall_thickness_m = x{k:g}", {"segments": seg}))
    return out


def free_plant(overrides: dict[str, Any] | None) -> EGripperPlant:
    """The plant Bench builds for ``overrides`` (model + calibration + overrides, no valves)."""
    model = deep_merge(model_config(load_bench_config()), overrides or {})
    return EGripperPlant(
        EGripperParams.from_dict({k: v for k, v in model.items() if k != "valves"})
    )


def simulate(overrides: dict[str, Any] | None) -> tuple[dict[str, float], float]:
    """Contact-ramp rows of the simulated sphere grasp: ({quantity: value [Pa]}, sim time [s]).

    Stops when both rows exist, when the sequence has left the contact ramp, or at
    :data:`MAX_SIM_TIME_S`; a missing row is nan.
    """
    bench = Bench(autostart=[SEQUENCE], model_overrides=overrides)
    found: dict[str, float] = {}
    seen_ramp = [False]

    def until(b: Bench) -> bool:
        ctl = b._last_ctl
        for row in ctl.new_results:
            if row.quantity in ROWS and row.quantity not in found:
                found[row.quantity] = float(row.value)
        if all(q in found for q in ROWS):
            return True
        if ctl.status is not None:
            if ctl.status.step_name == RAMP_STEP:
                seen_ramp[0] = True
            elif seen_ramp[0]:
                return True  # the ramp ended without one of the rows
        return False

    res = bench.run(until=until, max_sim_time_s=MAX_SIM_TIME_S)
    return {q: found.get(q, math.nan) for q in ROWS}, res.sim_time_s


def load_test(overrides: dict[str, Any] | None) -> dict[str, float]:
    """The whole sequence (contact ramp + pull-off load test): grip onset [Pa] (zero of the force
    line, ``report.grip_onset_kpa``), its R^2 and the gripping force at 150 kPa [N]."""
    res = Bench(autostart=[SEQUENCE], model_overrides=overrides).run()
    force = {
        float(r.condition["pressure_kpa"]): float(r.value)
        for r in res.results
        if r.quantity == "gripping_force"
    }
    touch = [float(r.value) for r in res.results if r.quantity == ROWS[0]]
    onset, r2 = grip_onset_kpa(force, touch[-1] / 1e3 if touch else None)
    return {
        "onset": math.nan if onset is None else onset * 1e3,
        "r2": math.nan if r2 is None else r2,
        "f150": force.get(150.0, math.nan),
    }


def run_variant(
    label: str, overrides: dict[str, Any] | None, with_load_test: bool = False
) -> dict[str, Any]:
    """Every figure of one table row."""
    t0 = time.perf_counter()
    plant = free_plant(overrides)
    mech = plant._mechanics

    def equilibrium(p: float):
        return plant.equilibrium([p, p, p])

    rows, sim_time_s = simulate(overrides)
    p = mech.params
    return {
        "label": label,
        "geometry": (p.palm_radius_m, p.palm_pad_offset_m, p.finger_tilt_deg),
        "wall_m": tuple(float(s.geometry.wall_thickness_m) for s in plant.params.segments),
        "qs_any": predict_first_contact_pressure(mech, equilibrium, segments="any"),
        "qs_all": predict_first_contact_pressure(mech, equilibrium, segments="all"),
        "sim_first": rows[ROWS[0]],
        "sim_env": rows[ROWS[1]],
        "sim_time_s": sim_time_s,
        "angle_deg": [math.degrees(a) for a in equilibrium(PAPER_PA)],
        "load": load_test(overrides) if with_load_test else None,
        "wall_s": time.perf_counter() - t0,
    }


def kpa(x: float) -> str:
    return f"{'nan' if math.isnan(x) else f'{x / 1e3:.1f}':>7s}"


def main() -> None:
    """Run the variants (optionally in parallel) and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--only",
        action="append",
        choices=FAMILIES,
        help="parameter family to vary (repeatable; default: all)",
    )
    parser.add_argument("--jobs", type=int, default=1, help="parallel processes (default 1)")
    parser.add_argument(
        "--load-test",
        action="store_true",
        help="also run the pull-off load test per variant (~12 s each): grip onset, R^2, F(150)",
    )
    args = parser.parse_args()
    t0 = time.perf_counter()
    todo = variants(args.only or list(FAMILIES))
    if args.jobs > 1:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_variant, label, ov, args.load_test) for label, ov in todo]
            results = [f.result() for f in futures]
    else:
        results = [run_variant(label, ov, args.load_test) for label, ov in todo]

    base = results[0]
    r, pad, tilt = base["geometry"]
    walls = "/".join(f"{w * 1e3:g}" for w in base["wall_m"])
    print(
        f"baseline: palm_radius_m = {r:.3f}, palm_pad_offset_m = {pad:.3f}, "
        f"finger_tilt_deg = {tilt:g}, wall_thickness_m s1/s2/s3 = {walls} mm"
    )
    print(f"paper (001 Sec. 4.3.1): enveloping grip at ~{PAPER_PA / 1e3:.0f} kPa")
    print(
        "pressures in kPa gauge; qs = quasi-static free finger (predict_first_contact_pressure), "
        "sim = contact_ramp rows (50 kPa/s)"
    )
    if args.load_test:
        print(
            "onset = zero of the straight line through the held load-test points "
            "(report.grip_onset_kpa), r2 = its R^2, F150 = gripping force at 150 kPa [N]"
        )
    load_head = f" {'onset':>7s} {'r2':>6s} {'F150':>6s}" if args.load_test else ""
    head = (
        f"{'variant':28s} {'qs any':>7s} {'qs all':>7s} {'sim 1st':>7s} {'sim env':>7s}"
        f"{load_head}  {'angle@43kPa s1/s2/s3 deg':>24s} {'sim s':>6s} {'run s':>6s}"
    )
    print(head)
    print("-" * len(head))
    for res in results:
        angles = "/".join(f"{a:5.1f}" for a in res["angle_deg"])
        load = res["load"]
        extra = f" {kpa(load['onset'])} {load['r2']:6.3f} {load['f150']:6.1f}" if load else ""
        print(
            f"{res['label']:28s} {kpa(res['qs_any'])} {kpa(res['qs_all'])} "
            f"{kpa(res['sim_first'])} {kpa(res['sim_env'])}{extra}  {angles:>24s} "
            f"{res['sim_time_s']:6.2f} {res['wall_s']:6.1f}"
        )
    if any(res["label"].startswith("wall_thickness") for res in results):
        print(
            "note: a wall-thickness change also changes the chamber volumes and stiffness, hence "
            "the response times that\n      config/egripper_calibration.yaml was fitted to "
            "(001 Table 2): such a variant would need\n      `soft-gripper calibrate` again; "
            "this sweep does not recalibrate."
        )
    print(f"wall time {time.perf_counter() - t0:.1f} s ({len(results)} variants, jobs={args.jobs})")


if __name__ == "__main__":
    main()
