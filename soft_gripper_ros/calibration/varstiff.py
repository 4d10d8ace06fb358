"""Calibration and validation rows of the variable-stiffness gripper (002_355e6b7c7f7f9547.txt).

One parameter is fitted: ``load.lever_m`` (the effective lever / grip friction of the load
model, :class:`soft_gripper_ros.models.varstiff.LoadParams`) on the general gripper's 710.9 g at
60 kPa (002 Sec. 7.3, Fig. 20a). Closed form: lever = n_f M_hold(60 kPa) / (g m). Nothing else:
the 1313 g of the variable-stiffness gripper at Pa = 60, Pv = -30 kPa (Fig. 20b) is reported
beside the paper; the fit section also records the friction mobilisation eta that *would*
reproduce it (information, not used).

``python -m soft_gripper_ros.calibration.varstiff [--output FILE] [--check]`` rewrites
config/varstiff_calibration.yaml (key paths of config/varstiff.yaml plus a ``fit:`` section).
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.optimize import brentq

from soft_gripper_ros.models.constants import GRAVITY_M_S2
from soft_gripper_ros.models.varstiff import (
    PAPER_002,
    TABLE1_MM,
    DesignResult,
    VarStiffParams,
    VarStiffStatics,
    limit_point,
    optimise_design,
    series_angle_rad,
)
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.report import summary_row

GENERAL_LOAD_KG: float = 0.7109
"""002 Sec. 7.3, Fig. 20a: general gripper, 60 kPa [kg] (calibration target)."""
VS_LOAD_KG: float = 1.313
"""002 Sec. 7.3, Fig. 20b: variable-stiffness gripper, Pa = 60, Pv = -30 kPa [kg] (reported)."""
LOAD_PRESSURE_PA: float = 60.0e3
LOAD_VACUUM_PA: float = -30.0e3
LOAD_TOLERANCE: float = 0.10
GA_TOLERANCE_MM: float = 0.05
CALIBRATION_FILE: str = "varstiff_calibration.yaml"
MODEL_FILE: str = "varstiff.yaml"


def read_yaml(path: Path) -> dict[str, Any]:
    """A YAML mapping from ``path`` ({} for an empty file)."""
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f) or {}


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def load_params(
    model: Path | None = None, calibration: Path | None = None, use_calibration: bool = True
) -> VarStiffParams:
    """config/varstiff.yaml with config/varstiff_calibration.yaml merged (``fit:`` ignored)."""
    data = read_yaml(model or config_path(MODEL_FILE))
    if len(data) == 1 and isinstance(next(iter(data.values())), Mapping):
        data = next(iter(data.values())).get("ros__parameters", data)
    cal_path = calibration or config_path(CALIBRATION_FILE)
    if use_calibration and Path(cal_path).is_file():
        cal = {k: v for k, v in read_yaml(Path(cal_path)).items() if k != "fit"}
        data = _merge(data, cal)
    return VarStiffParams.from_dict(data)


def fit_lever_m(params: VarStiffParams) -> float:
    """lever = n_f M_hold(general, 60 kPa) / (g 0.7109 kg) [m]."""
    statics = VarStiffStatics(params.with_mode("general"))
    hold = statics.holding_moment_nm(LOAD_PRESSURE_PA, 0.0)
    return params.load.n_fingers * hold / (GRAVITY_M_S2 * GENERAL_LOAD_KG)


def implied_mobilisation(params: VarStiffParams) -> float | None:
    """eta that would make the VS gripper hold 1313 g at (60, -30) kPa (None: not in [0, 1])."""

    def gap(eta: float) -> float:
        p = replace(params, module=replace(params.module, friction_mobilisation=eta))
        vs = VarStiffStatics(p.with_mode("variable_stiffness"))
        return vs.max_load_kg(LOAD_PRESSURE_PA, LOAD_VACUUM_PA) - VS_LOAD_KG

    if gap(0.0) * gap(1.0) > 0.0:
        return None
    return float(brentq(gap, 0.0, 1.0, xtol=1e-9))


def calibrate(params: VarStiffParams) -> dict[str, Any]:
    """The calibration mapping (fitted key paths + ``fit:`` record)."""
    lever = fit_lever_m(params)
    fitted = replace(params, load=replace(params.load, lever_m=lever))
    general = VarStiffStatics(fitted.with_mode("general"))
    vs = VarStiffStatics(fitted.with_mode("variable_stiffness"))
    model_general = general.max_load_kg(LOAD_PRESSURE_PA)
    model_vs = vs.max_load_kg(LOAD_PRESSURE_PA, LOAD_VACUUM_PA)
    eta = implied_mobilisation(fitted)
    return {
        "load": {"lever_m": float(f"{lever:.9g}")},
        "fit": {
            "paper": PAPER_002,
            "command": "python -m soft_gripper_ros.calibration.varstiff",
            "date": datetime.date.today().isoformat(),
            "load_lever": {
                "fitted": ["load.lever_m"],
                "target": "002 Sec. 7.3, Fig. 20a: general gripper holds 710.9 g at 60 kPa",
                "method": "closed form: lever = n_f M_hold(60 kPa) / (g m)",
                "paper_kg": GENERAL_LOAD_KG,
                "model_kg": round(model_general, 6),
                "tolerance": LOAD_TOLERANCE,
            },
            "reported_not_fitted": {
                "quantity": "VS gripper at Pa = 60 kPa, Pv = -30 kPa (002 Fig. 20b)",
                "paper_kg": VS_LOAD_KG,
                "model_kg": round(model_vs, 6),
                "friction_mobilisation_used": fitted.module.friction_mobilisation,
                "friction_mobilisation_for_1313_g": None if eta is None else round(eta, 6),
            },
        },
    }


def dump(data: Mapping[str, Any], path: Path) -> None:
    """Write the calibration file with its header."""
    header = (
        "# Calibrated parameters of the variable-stiffness gripper, written by\n"
        "# `python -m soft_gripper_ros.calibration.varstiff` (002_355e6b7c7f7f9547.txt).\n"
        "# Same key paths as config/varstiff.yaml (merged on top); `fit:` records what each\n"
        "# value was fitted to and is ignored by the model. Do not edit by hand.\n"
    )
    Path(path).write_text(header + yaml.safe_dump(dict(data), sort_keys=False), encoding="utf-8")


_row = partial(summary_row, paper=PAPER_002)
"""A summary row of this paper (:func:`soft_gripper_ros.report.summary_row`)."""


def series_divergence_rad(params: VarStiffParams, relative: float = 0.05) -> float:
    """Smallest bend angle at which the series pressure P(theta) = k1 theta + k2 theta^2 differs
    from the exact neo-Hookean P_exact(theta) = M_e(theta)/S by more than ``relative`` [rad]."""
    general = params.with_mode("general")
    exact = VarStiffStatics(replace(general, statics_form="exact"))
    series = VarStiffStatics(replace(general, statics_form="series"))
    thetas = np.linspace(1e-3, 4.0, 800)
    m_exact = exact.elastic_moment_nm(thetas)
    m_series = series.elastic_moment_nm(thetas)
    bad = np.abs(m_series / m_exact - 1.0) > relative
    return float(thetas[np.argmax(bad)]) if bad.any() else math.inf


def validation_rows(
    params: VarStiffParams | None = None,
    ga_kwargs: Mapping[str, Any] | None = None,
    design: DesignResult | None = None,
) -> list[dict[str, Any]]:
    """Rows in the format of ``soft_gripper_ros.report`` summary rows (SI units).

    :param params: the calibrated finger (default: config files).
    :param ga_kwargs: arguments of :func:`optimise_design` (default: a seeded small population,
        ~3 s; pass ``{}`` for the full run, ~17 s).
    :param design: a GA result already computed (then ``ga_kwargs`` is ignored).
    """
    p = params if params is not None else load_params()
    ga = design or optimise_design(**(dict(ga_kwargs) if ga_kwargs is not None else QUICK_GA))
    rows = []
    for key, value in (("t0", ga.t0_mm), ("r0", ga.r0_mm), ("b0", ga.b0_mm)):
        ref = TABLE1_MM[key]
        rows.append(
            _row(
                f"GA optimum {key} (Table 1)",
                ref * 1e-3,
                value * 1e-3,
                "m",
                GA_TOLERANCE_MM / ref,
                "prediction",
            )
        )
    general = VarStiffStatics(p.with_mode("general"))
    vs = VarStiffStatics(p.with_mode("variable_stiffness"))
    m_general = general.max_load_kg(LOAD_PRESSURE_PA)
    m_vs = vs.max_load_kg(LOAD_PRESSURE_PA, LOAD_VACUUM_PA)
    rows.append(
        _row(
            "max load, general gripper, 60 kPa",
            GENERAL_LOAD_KG,
            m_general,
            "kg",
            LOAD_TOLERANCE,
            "calibration",
        )
    )
    rows.append(
        _row("max load, VS gripper, Pa 60 / Pv -30 kPa", VS_LOAD_KG, m_vs, "kg", None, "reported")
    )
    rows.append(
        _row(
            "load ratio VS / general",
            VS_LOAD_KG / GENERAL_LOAD_KG,
            m_vs / m_general,
            "-",
            None,
            "reported",
        )
    )
    # the same finger with 002 Eq. (28)'s neutral axis (module face), lever refitted: shown
    face = replace(p, neutral_axis="module_face")
    face = replace(face, load=replace(face.load, lever_m=fit_lever_m(face)))
    m_face = VarStiffStatics(face.with_mode("variable_stiffness")).max_load_kg(
        LOAD_PRESSURE_PA, LOAD_VACUUM_PA
    )
    rows.append(
        _row(
            "max load, VS gripper, Pa 60 / Pv -30 kPa (neutral axis at module face, Eq. 28)",
            VS_LOAD_KG,
            m_face,
            "kg",
            None,
            "reported",
        )
    )
    theta_star, p_star = limit_point(p.geometry, p.shear_modulus_pa)
    rows.append(_row("series limit point P* (k2 < 0)", None, p_star, "Pa", None, "reported"))
    rows.append(_row("series limit angle theta*", None, theta_star, "rad", None, "reported"))
    rows.append(
        _row(
            "series vs exact: 5 % divergence angle",
            None,
            series_divergence_rad(p),
            "rad",
            None,
            "reported",
        )
    )
    for pa in (20e3, 60e3, 90e3):
        theta = series_angle_rad(pa, p.geometry, p.shear_modulus_pa)
        rows.append(
            _row(f"free bend (series) at {pa / 1e3:g} kPa", None, theta, "rad", None, "reported")
        )
        rows.append(
            _row(
                f"free bend (exact) at {pa / 1e3:g} kPa",
                None,
                general.equilibrium_angle_rad(pa),
                "rad",
                None,
                "reported",
            )
        )
    for pa in (30e3, 60e3, 90e3):
        rows.append(
            _row(
                f"stiffness K_x general at Pa {pa / 1e3:g} kPa",
                None,
                general.stiffness_nm_rad(pa),
                "N m/rad",
                None,
                "reported",
            )
        )
        for pv in (0.0, -30e3, -60e3):
            rows.append(
                _row(
                    f"stiffness K_b VS at Pa {pa / 1e3:g} / Pv {pv / 1e3:g} kPa",
                    None,
                    vs.stiffness_nm_rad(pa, pv),
                    "N m/rad",
                    None,
                    "reported",
                )
            )
    return rows


QUICK_GA: dict[str, Any] = {"seed": 0, "popsize": 8, "maxiter": 30}
"""Seeded small GA budget of :func:`validation_rows` (recovers Table 1 to < 1e-3 mm)."""


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite config/varstiff_calibration.yaml; ``--check``: compare only (exit 1 if off)."""
    parser = argparse.ArgumentParser(prog="python -m soft_gripper_ros.calibration.varstiff")
    parser.add_argument("--output", type=Path, default=None, help="calibration file to write")
    parser.add_argument("--model", type=Path, default=None, help="config/varstiff.yaml")
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    args = parser.parse_args(argv)
    params = load_params(args.model, use_calibration=False)
    data = calibrate(params)
    out = args.output or config_path(CALIBRATION_FILE)
    if args.check:
        current = read_yaml(out) if Path(out).is_file() else {}
        ok = math.isclose(
            float(current.get("load", {}).get("lever_m", math.nan)),
            data["load"]["lever_m"],
            rel_tol=1e-6,
        )
        print(f"{out}: load.lever_m {'matches' if ok else 'differs from'} the calibration")
        return 0 if ok else 1
    dump(data, out)
    fit = data["fit"]
    print(
        f"wrote {out}: load.lever_m = {data['load']['lever_m']:.6g} m; general "
        f"{fit['load_lever']['model_kg']:.4f} kg (paper {GENERAL_LOAD_KG}); VS "
        f"{fit['reported_not_fitted']['model_kg']:.4f} kg (paper {VS_LOAD_KG}, reported)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
