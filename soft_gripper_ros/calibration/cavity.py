"""Calibration and validation rows of the inclined-cavity actuator (003_d32e3da1edaa47ab.txt).

Per design (0 deg, 5 deg, hybrid) two coefficients of :mod:`soft_gripper_ros.models.cavity` are
fitted on that design's 4 kPa and 16 kPa angles ONLY (003 Sec. 4, Fig. 8: 0 deg 35.35 / 75.18,
5 deg 26.92 / 78.97, hybrid 28.06 / 69.59 deg): the strain-length factor kappa and the contact
stiffness k_c (``scipy.optimize.least_squares``, log-parameters, relative residuals). The 0 deg
angle at 8 kPa (58.8 deg FEM, 56 deg experiment, 003 Sec. 3.3), the saturation and the tip
displacements are predictions / reported.

``python -m soft_gripper_ros.calibration.cavity [--output FILE] [--check]`` rewrites
config/cavity_calibration.yaml (``designs.<d>.*`` plus a ``fit:`` section).
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.optimize import least_squares

from soft_gripper_ros.models.cavity import (
    DESIGNS,
    PAPER_003,
    SWEEP_PRESSURES_PA,
    CavityActuator,
    CavityParams,
    params_from_config,
    with_coefficients,
)
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.report import summary_row

TARGETS_DEG: dict[str, tuple[float, float]] = {
    "deg0": (35.35, 75.18),
    "deg5": (26.92, 78.97),
    "hybrid": (28.06, 69.59),
}
"""003 Sec. 4 (Fig. 8, FEM): bending angle at 4 kPa and 16 kPa [deg]."""
TARGET_PRESSURES_PA: tuple[float, float] = (4.0e3, 16.0e3)
PREDICTION_8KPA_FEM_DEG: float = 58.8
"""003 Sec. 3.3: 0 deg design at 8 kPa, 4 mm quadratic mesh (the mesh the paper keeps)."""
PREDICTION_8KPA_EXP_DEG: float = 56.0
"""003 Sec. 3.3: experiment at 8 kPa (reported)."""
CALIBRATION_TOLERANCE: float = 0.05
PREDICTION_TOLERANCE: float = 0.10
KAPPA_BOUNDS: tuple[float, float] = (0.05, 50.0)
CONTACT_BOUNDS_NM_RAD: tuple[float, float] = (1.0e-4, 100.0)
CALIBRATION_FILE: str = "cavity_calibration.yaml"
MODEL_FILE: str = "cavity.yaml"


def read_yaml(path: Path) -> dict[str, Any]:
    """A YAML mapping from ``path`` ({} for an empty file)."""
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f) or {}


def load_design(
    design: str,
    model: Path | None = None,
    calibration: Path | None = None,
    use_calibration: bool = True,
) -> CavityParams:
    """config/cavity.yaml with config/cavity_calibration.yaml merged, for one design."""
    data = read_yaml(model or config_path(MODEL_FILE))
    cal_path = Path(calibration or config_path(CALIBRATION_FILE))
    cal = read_yaml(cal_path) if use_calibration and cal_path.is_file() else None
    return params_from_config(data, design, cal)


def fit_design(params: CavityParams, design: str) -> dict[str, Any]:
    """Fit (kappa, k_c) of one design on its 4 and 16 kPa angles; returns the fit record."""
    target = np.radians(TARGETS_DEG[design])

    def residual(z: np.ndarray) -> np.ndarray:
        act = CavityActuator(with_coefficients(params, math.exp(z[0]), math.exp(z[1])))
        model = np.array([act.bend_angle_rad(p) for p in TARGET_PRESSURES_PA])
        return model / target - 1.0

    low = [math.log(KAPPA_BOUNDS[0]), math.log(CONTACT_BOUNDS_NM_RAD[0])]
    high = [math.log(KAPPA_BOUNDS[1]), math.log(CONTACT_BOUNDS_NM_RAD[1])]
    result = least_squares(
        residual, [math.log(10.0), math.log(1.0)], bounds=(low, high), xtol=1e-12, ftol=1e-12
    )
    kappa, k_c = (float(v) for v in np.exp(result.x))
    act = CavityActuator(with_coefficients(params, kappa, k_c))
    model = [math.degrees(act.bend_angle_rad(p)) for p in TARGET_PRESSURES_PA]
    return {
        "strain_length_factor": kappa,
        "contact_stiffness_nm_rad": k_c,
        "pressures_kpa": [p / 1e3 for p in TARGET_PRESSURES_PA],
        "paper_deg": list(TARGETS_DEG[design]),
        "model_deg": [round(m, 4) for m in model],
        "relative_residuals": [float(f"{r:.3g}") for r in result.fun],
        "nfev": int(result.nfev),
        "status": str(result.message),
    }


def calibrate(model: Path | None = None) -> dict[str, Any]:
    """The calibration mapping for all designs (fitted key paths + ``fit:`` record)."""
    designs: dict[str, Any] = {}
    fits: dict[str, Any] = {}
    for design in DESIGNS:
        record = fit_design(load_design(design, model, use_calibration=False), design)
        designs[design] = {
            "strain_length_factor": float(f"{record['strain_length_factor']:.9g}"),
            "contact_stiffness_nm_rad": float(f"{record['contact_stiffness_nm_rad']:.9g}"),
        }
        fits[design] = record
    return {
        "designs": designs,
        "fit": {
            "paper": PAPER_003,
            "command": "python -m soft_gripper_ros.calibration.cavity",
            "date": datetime.date.today().isoformat(),
            "fitted": [
                "designs.<d>.strain_length_factor (kappa: l = kappa d_top)",
                "designs.<d>.contact_stiffness_nm_rad (k_c)",
            ],
            "target": "003 Sec. 4 / Fig. 8 (FEM): each design's 4 kPa and 16 kPa angles only",
            "optimizer": "scipy.optimize.least_squares (trf, log-parameters, relative residuals)",
            "tolerance": CALIBRATION_TOLERANCE,
            "designs": fits,
        },
    }


def dump(data: Mapping[str, Any], path: Path) -> None:
    """Write the calibration file with its header."""
    header = (
        "# Fitted coefficients of the inclined-cavity actuator, written by\n"
        "# `python -m soft_gripper_ros.calibration.cavity` (003_d32e3da1edaa47ab.txt).\n"
        "# Same key paths as config/cavity.yaml (merged on top); `fit:` records what each\n"
        "# value was fitted to and is ignored by the model. Do not edit by hand.\n"
    )
    Path(path).write_text(header + yaml.safe_dump(dict(data), sort_keys=False), encoding="utf-8")


_row = partial(summary_row, paper=PAPER_003)
"""A summary row of this paper (:func:`soft_gripper_ros.report.summary_row`)."""


def saturation_ratio(actuator: CavityActuator) -> float:
    """(d theta/dp over 14..16 kPa) / (d theta/dp over 4..6 kPa) [-]: < 1 = saturating."""
    a = [actuator.bend_angle_rad(p * 1e3) for p in (4.0, 6.0, 14.0, 16.0)]
    return (a[3] - a[2]) / (a[1] - a[0])


def validation_rows(model: Path | None = None, calibration: Path | None = None) -> list[dict]:
    """Rows in the format of ``soft_gripper_ros.report`` summary rows (SI units: rad, m)."""
    rows: list[dict[str, Any]] = []
    for design in DESIGNS:
        act = CavityActuator(load_design(design, model, calibration))
        for p, ref in zip(TARGET_PRESSURES_PA, TARGETS_DEG[design], strict=True):
            rows.append(
                _row(
                    f"{design} bend angle at {p / 1e3:g} kPa (FEM)",
                    math.radians(ref),
                    act.bend_angle_rad(p),
                    "rad",
                    CALIBRATION_TOLERANCE,
                    "calibration",
                )
            )
        if design == "deg0":
            theta8 = act.bend_angle_rad(8.0e3)
            rows.append(
                _row(
                    "deg0 bend angle at 8 kPa (FEM, 4 mm quadratic)",
                    math.radians(PREDICTION_8KPA_FEM_DEG),
                    theta8,
                    "rad",
                    PREDICTION_TOLERANCE,
                    "prediction",
                )
            )
            rows.append(
                _row(
                    "deg0 bend angle at 8 kPa (experiment)",
                    math.radians(PREDICTION_8KPA_EXP_DEG),
                    theta8,
                    "rad",
                    None,
                    "reported",
                )
            )
        rows.append(
            _row(
                f"{design} slope ratio 14-16 / 4-6 kPa (saturation < 1)",
                None,
                saturation_ratio(act),
                "-",
                None,
                "reported",
            )
        )
        onset = next((p for p in np.arange(0.0, 30.01e3, 250.0) if act.in_contact(p).any()), None)
        rows.append(
            _row(
                f"{design} first self-contact pressure",
                None,
                None if onset is None else float(onset),
                "Pa",
                None,
                "reported",
            )
        )
        for r in act.sweep(SWEEP_PRESSURES_PA):
            kpa = r["pressure_pa"] / 1e3
            rows.append(
                _row(
                    f"{design} bend angle at {kpa:g} kPa",
                    None,
                    r["angle_rad"],
                    "rad",
                    None,
                    "reported",
                )
            )
            rows.append(
                _row(
                    f"{design} lateral tip displacement at {kpa:g} kPa",
                    None,
                    r["lateral_m"],
                    "m",
                    None,
                    "reported",
                )
            )
            rows.append(
                _row(
                    f"{design} longitudinal tip displacement at {kpa:g} kPa",
                    None,
                    r["longitudinal_m"],
                    "m",
                    None,
                    "reported",
                )
            )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite config/cavity_calibration.yaml; ``--check``: compare only (exit 1 if off)."""
    parser = argparse.ArgumentParser(prog="python -m soft_gripper_ros.calibration.cavity")
    parser.add_argument("--output", type=Path, default=None, help="calibration file to write")
    parser.add_argument("--model", type=Path, default=None, help="config/cavity.yaml")
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    args = parser.parse_args(argv)
    data = calibrate(args.model)
    out = args.output or config_path(CALIBRATION_FILE)
    if args.check:
        current = (read_yaml(out) if Path(out).is_file() else {}).get("designs", {})
        ok = all(
            math.isclose(float(current.get(d, {}).get(k, math.nan)), v, rel_tol=1e-4)
            for d, values in data["designs"].items()
            for k, v in values.items()
        )
        print(f"{out}: {'matches' if ok else 'differs from'} the calibration")
        return 0 if ok else 1
    dump(data, out)
    for design, record in data["fit"]["designs"].items():
        print(
            f"{design}: kappa={record['strain_length_factor']:.4g} "
            f"k_c={record['contact_stiffness_nm_rad']:.4g} N m/rad, model "
            f"{record['model_deg']} deg vs paper {record['paper_deg']}"
        )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
