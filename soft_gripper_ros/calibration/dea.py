"""``soft-gripper calibrate --gripper dea``: fit the DEA finger's spring bending stiffness.

One parameter, one target (000_8ebb97c6a9db4847.txt Sec. 3.2.2 / Fig. 11 and Sec. 3.2.3):

* **Fitted:** ``finger.spring.bending_stiffness_n_m2`` (B, the bending stiffness of the 80 mm /
  0.6 mm spring, which the paper does not give), on the tip displacement of the 2-layer, 325 %
  finger at 5.4 kV, 12.51 mm (its angle 19.66 deg is shown beside it). Brent's method on
  log10(B) in [-5, -2] (B in N m^2) of the angle residual theta - atan(12.51 mm / 35 mm) (the
  displacement expressed as the paper's angle: monotone in B, where delta = 35 mm tan(theta) wraps
  past 90 deg for a very soft spring), on the static model (:mod:`soft_gripper_ros.models.dea`: a
  quasi-static ramp 0 -> 5.4 kV, mechanics only; the fitted finger is then checked for
  breakdown).
* **Predictions (nothing fitted to them):** the 1-layer 325 % (6.05 mm) and 1-layer 350 % (6.91
  mm) fingers at 5.4 kV, same parameters, only ``membrane.layers`` / ``membrane.prestretch``
  changed. **Reported:** the 2-layer 350 % finger (9.02 mm, which 000 attributes to an early
  breakdown) and the breakdown voltages.

Every other parameter is chosen in config/dea.yaml with its source. The result is written to
config/dea_calibration.yaml under the key paths of config/dea.yaml (merged on top of it by
:meth:`DEAGripperParams.from_yaml`) plus a ``fit:`` section (ignored by the model) recording the
target, the result, the predictions at the time of the fit, the optimizer, command and date.
``--check`` recomputes the rows from the current files and writes nothing (exit 1 when a claimed
row is outside its tolerance).
"""

from __future__ import annotations

import argparse
import copy
import datetime
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import yaml
from scipy.optimize import brentq

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.dea import (
    DEAFingerParams,
    FingerStatics,
    angle_from_displacement_rad,
    equilibrium,
)
from soft_gripper_ros.models.dea_plant import DEAGripperParams
from soft_gripper_ros.models.ogden import PAPER_000
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.report import summary_row

CONFIG_FILE: str = "dea.yaml"
"""Parameter file in config/."""

DEFAULT_OUTPUT: str = "dea_calibration.yaml"
"""Calibration file in config/."""

VOLTAGE_V: float = 5400.0
"""Voltage of every paper point [V] (000 Sec. 3.2.3: 0-5.4 kV)."""

LEVER_NOTE: str = "theta = atan(delta / 35 mm)"
"""How the paper pairs displacement and angle (12.51 mm <-> 19.66 deg)."""

LOG10_B_BOUNDS: tuple[float, float] = (-5.0, -2.0)
"""Search interval of log10(B [N m^2]): 1e-5 (a few loose coils) .. 1e-2 (a 2 mm steel rod)."""

SNAPPED_RAD: float = 10.0
"""Residual [rad] of a spring so soft that the finger has no stable state up to 5.4 kV."""

B_PATH: str = "finger.spring.bending_stiffness_n_m2"
"""Key path of the fitted parameter."""


class CalibrationError(ValueError):
    """The DEA calibration cannot run (missing file, no root in the interval, breakdown)."""


@dataclass(frozen=True)
class PaperPoint:
    """One bending result of 000 (Sec. 3.2.2, Fig. 11; Sec. 3.2.3).

    :param layers: membrane layers.
    :param prestretch: pre-stretch lambda_p [-].
    :param displacement_mm: measured maximum tip displacement [mm].
    :param role: ``calibration``, ``prediction`` or ``reported``.
    :param tolerance: relative tolerance claimed (None: reported, no claim).
    :param angle_deg: the paper's angle for this point [deg], if it gives one.
    :param note: what the paper says about the point.
    """

    layers: int
    prestretch: float
    displacement_mm: float
    role: str
    tolerance: float | None
    angle_deg: float | None = None
    note: str = ""

    @property
    def label(self) -> str:
        """e.g. ``2-layer 325 %``."""
        return f"{self.layers}-layer {self.prestretch * 100:.0f} %"


PAPER_POINTS: tuple[PaperPoint, ...] = (
    PaperPoint(2, 3.25, 12.51, "calibration", 0.05, 19.66, "000 Sec. 3.2.2-3.2.3"),
    PaperPoint(1, 3.25, 6.05, "prediction", 0.10, None, "000 Sec. 3.2.2"),
    PaperPoint(1, 3.50, 6.91, "prediction", 0.10, None, "000 Sec. 3.2.1-3.2.2"),
    PaperPoint(2, 3.50, 9.02, "reported", None, None, "000 Sec. 3.2.2: limited by early breakdown"),
)
"""The four 5.4 kV points of 000 Fig. 11 (spring compressed by 30 mm)."""


# ----------------------------------------------------------------------------- params


def load_params(calibration: bool = True, config_dir: Path | None = None) -> DEAGripperParams:
    """config/dea.yaml, with config/dea_calibration.yaml merged on top when ``calibration``.

    :param calibration: merge the calibration file (must exist).
    :param config_dir: directory of the two files (default: the package's config/).
    """
    base = (config_dir / CONFIG_FILE) if config_dir else config_path(CONFIG_FILE)
    over = (config_dir / DEFAULT_OUTPUT) if config_dir else config_path(DEFAULT_OUTPUT)
    if calibration and not over.is_file():
        raise CalibrationError(
            f"calibration file {str(over)!r} not found (run: soft-gripper calibrate --gripper dea)"
        )
    try:
        return DEAGripperParams.from_yaml(base, over if calibration else None)
    except ModelError as exc:
        raise CalibrationError(str(exc)) from None


def with_bending_stiffness(finger: DEAFingerParams, value_n_m2: float) -> DEAFingerParams:
    """``finger`` with another spring bending stiffness B [N m^2]."""
    return replace(finger, spring=replace(finger.spring, bending_stiffness_n_m2=value_n_m2))


def point_state(finger: DEAFingerParams, point: PaperPoint) -> FingerStatics:
    """Static state of ``finger`` changed to the point's layers / pre-stretch, at 5.4 kV."""
    return equilibrium(finger.variant(layers=point.layers, prestretch=point.prestretch), VOLTAGE_V)


# ----------------------------------------------------------------------------- fit


@dataclass(frozen=True)
class BendingFit:
    """Result of the bending-stiffness fit.

    :param bending_stiffness_n_m2: fitted B [N m^2].
    :param model_mm: model displacement at the target [mm].
    :param target_mm: the paper's value [mm].
    :param evaluations: static solves.
    :param status: optimizer message.
    """

    bending_stiffness_n_m2: float
    model_mm: float
    target_mm: float
    evaluations: int
    status: str


def fit_bending_stiffness(finger: DEAFingerParams, xtol: float = 1e-7) -> BendingFit:
    """Root of theta(B) - atan(12.51 mm / 35 mm) for the calibration point (Brent on log10 B).

    :param finger: the finger of config/dea.yaml (its B is the start, not used by Brent).
    :param xtol: absolute tolerance on log10(B).
    :raises CalibrationError: when the target is not bracketed or the fitted finger breaks down
        before 5.4 kV at the calibration point.
    """
    (point,) = [p for p in PAPER_POINTS if p.role == "calibration"]
    target_rad = angle_from_displacement_rad(point.displacement_mm * 1e-3, finger.lever_length_m)
    count = 0

    def residual(log_b: float) -> float:
        # mechanics only (a very soft spring bends the finger into breakdown: not a root)
        nonlocal count
        count += 1
        varied = with_bending_stiffness(finger, 10.0**log_b)
        state = equilibrium(
            varied.variant(layers=point.layers, prestretch=point.prestretch),
            VOLTAGE_V,
            check_breakdown=False,
        )
        if state.voltage_v < VOLTAGE_V or not state.stable:
            return SNAPPED_RAD  # no stable state up to 5.4 kV: the finger snaps (too soft)
        # in angle (monotone in B; delta = L tan(theta) wraps past 90 deg for a very soft spring)
        return state.bending_angle_rad - target_rad

    lo, hi = LOG10_B_BOUNDS
    r_lo, r_hi = residual(lo), residual(hi)
    if r_lo * r_hi > 0.0:
        raise CalibrationError(
            f"{B_PATH}: no root in [1e{lo:g}, 1e{hi:g}] N m^2 (angle residuals {r_lo:+.3g}, "
            f"{r_hi:+.3g} rad)"
        )
    log_b = float(brentq(residual, lo, hi, xtol=xtol, rtol=1e-12))
    b = 10.0**log_b
    state = point_state(with_bending_stiffness(finger, b), point)
    if state.broken_down:
        raise CalibrationError(
            f"{point.label} breaks down at {state.voltage_v:.0f} V < {VOLTAGE_V:.0f} V with "
            f"{B_PATH}={b:.4g}: the breakdown parameters of config/dea.yaml contradict the paper"
        )
    if abs(state.tip_displacement_m * 1e3 - point.displacement_mm) > 1e-3 * point.displacement_mm:
        raise CalibrationError(
            f"{B_PATH}={b:.4g}: the fit ended at {state.tip_displacement_m * 1e3:.3f} mm, not "
            f"{point.displacement_mm} mm (the target lies beyond the stable range)"
        )
    return BendingFit(
        bending_stiffness_n_m2=b,
        model_mm=state.tip_displacement_m * 1e3,
        target_mm=point.displacement_mm,
        evaluations=count + 1,
        status=f"brentq converged, xtol {xtol:g} in log10(B)",
    )


# ----------------------------------------------------------------------------- rows


_row = partial(summary_row, paper=PAPER_000)
"""A summary row of this paper (:func:`soft_gripper_ros.report.summary_row`)."""


def paper_rows(finger: DEAFingerParams | None = None) -> list[dict[str, Any]]:
    """The bending results beside the paper's, as :mod:`soft_gripper_ros.report` summary rows.

    Static model at 5.4 kV (ramped, breakdown checked); displacements in mm, angles in deg,
    voltages in V.

    :param finger: finger parameters (default: config/dea.yaml + config/dea_calibration.yaml).
    :returns: per point a displacement row with the point's role and tolerance, plus: the angle
        of the calibration point beside 19.66 deg (reported), the breakdown voltage where the
        finger breaks down before 5.4 kV (reported) and the voltage at which the electroded half
        loses its tension (reported).
    """
    if finger is None:
        finger = load_params().finger
    rows: list[dict[str, Any]] = []
    for point in PAPER_POINTS:
        state = point_state(finger, point)
        disp_mm = state.tip_displacement_m * 1e3
        suffix = f" (breakdown at {state.voltage_v / 1e3:.2f} kV)" if state.broken_down else ""
        rows.append(
            _row(
                f"DEA {point.label} tip displacement at 5.4 kV{suffix}",
                point.displacement_mm,
                disp_mm,
                "mm",
                point.tolerance,
                point.role,
            )
        )
        if point.angle_deg is not None:
            rows.append(
                _row(
                    f"DEA {point.label} bending angle at 5.4 kV ({LEVER_NOTE})",
                    point.angle_deg,
                    state.bending_angle_deg,
                    "deg",
                    None,
                    "reported",
                )
            )
        if state.broken_down:
            rows.append(
                _row(
                    f"DEA {point.label} breakdown voltage",
                    None,
                    state.voltage_v,
                    "V",
                    None,
                    "reported",
                )
            )
        wrinkle_v = wrinkle_voltage_v(
            finger.variant(layers=point.layers, prestretch=point.prestretch)
        )
        rows.append(
            _row(
                f"DEA {point.label} electroded half slack (wrinkling) from",
                None,
                wrinkle_v,
                "V",
                None,
                "reported",
            )
        )
    return rows


def wrinkle_voltage_v(finger: DEAFingerParams, resolution_v: float = 10.0) -> float | None:
    """Lowest voltage <= 5.4 kV at which the electroded half carries no tension [V] (None: it
    keeps its tension up to 5.4 kV). Bisection on the static model without breakdown."""
    if not equilibrium(finger, VOLTAGE_V, check_breakdown=False).wrinkled:
        return None
    lo, hi = 0.0, VOLTAGE_V
    while hi - lo > resolution_v:
        mid = 0.5 * (lo + hi)
        if equilibrium(finger, mid, check_breakdown=False).wrinkled:
            hi = mid
        else:
            lo = mid
    return hi


def row_ok(row: Mapping[str, Any]) -> bool | None:
    """True/False for a claimed row (within its tolerance), None for a reported one."""
    if row["tolerance"] is None:
        return None
    if row["error"] is None:
        return False
    return abs(row["error"]) <= row["tolerance"] + 1e-12


def format_rows(rows: Sequence[Mapping[str, Any]]) -> str:
    """A small fixed-width table of the rows (the lead's report.format_table can replace it)."""
    width = max(len(r["quantity"]) for r in rows)
    lines = [f"{'quantity':<{width}} {'paper':>9} {'model':>9} {'unit':<4} {'error':>8} role"]
    for r in rows:
        paper = "-" if r["paper_value"] is None else f"{r['paper_value']:9.2f}"
        value = "-" if r["value"] is None else f"{r['value']:9.2f}"
        err = "-" if r["error"] is None else f"{r['error'] * 100:+7.1f}%"
        ok = row_ok(r)
        mark = "" if ok is None else (" ok" if ok else " OUTSIDE")
        tol = "" if r["tolerance"] is None else f" (+-{r['tolerance'] * 100:.0f} %)"
        lines.append(
            f"{r['quantity']:<{width}} {paper:>9} {value:>9} {r['unit']:<4} {err:>8} "
            f"{r['role']}{tol}{mark}"
        )
    return "\n".join(lines)


# ----------------------------------------------------------------------------- file


HEADER = """\
# Calibrated parameter of the DEA finger, written by `soft-gripper calibrate --gripper dea`
# (soft_gripper_ros/calibration/dea.py). Same key paths as config/dea.yaml, merged on top of it by
# DEAGripperParams.from_yaml; the `fit:` section records what the value was fitted to
# (000_8ebb97c6a9db4847.txt, the 2-layer 325 % finger at 5.4 kV) and is ignored by the model.
# Do not edit by hand: rerun the command.
"""


def calibration_document(
    fit: BendingFit,
    finger: DEAFingerParams,
    command: str,
    wall_s: float,
    rows: Sequence[Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """The calibration mapping: the fitted key path plus the ``fit:`` provenance section.

    :param rows: :func:`paper_rows` of the fitted finger (computed when None).
    """
    if rows is None:
        rows = paper_rows(with_bending_stiffness(finger, fit.bending_stiffness_n_m2))
    point = next(p for p in PAPER_POINTS if p.role == "calibration")
    return {
        "finger": {
            "spring": {"bending_stiffness_n_m2": float(f"{fit.bending_stiffness_n_m2:.6e}")}
        },
        "fit": {
            "paper": PAPER_000,
            "command": command,
            "date": datetime.date.today().isoformat(),
            "wall_s": round(wall_s, 1),
            "bending_stiffness": {
                "fitted": [B_PATH],
                "target": (
                    f"tip displacement of the {point.label} finger at {VOLTAGE_V / 1e3:g} kV, "
                    f"{point.displacement_mm} mm (000 Sec. 3.2.2, Fig. 11; angle {point.angle_deg} "
                    f"deg, Sec. 3.2.3)"
                ),
                "model": "static, soft_gripper_ros.models.dea.equilibrium (ramp 0 -> 5.4 kV)",
                "paper_mm": point.displacement_mm,
                "model_mm": round(fit.model_mm, 4),
                "tolerance": point.tolerance,
                "value_n_m2": float(f"{fit.bending_stiffness_n_m2:.6e}"),
                "bounds_n_m2": [10.0 ** LOG10_B_BOUNDS[0], 10.0 ** LOG10_B_BOUNDS[1]],
                "optimizer": (
                    "scipy.optimize.brentq on log10(B), residual theta_model - atan(12.51 mm / "
                    "35 mm) (the displacement, in angle)"
                ),
                "evaluations": fit.evaluations,
                "status": fit.status,
            },
            "not_fitted": (
                "the 1-layer 325 % and 350 % points are predictions, the 2-layer 350 % point is "
                "reported; every other parameter is chosen in config/dea.yaml"
            ),
            "rows_at_fit": [
                {
                    "quantity": r["quantity"],
                    "paper": r["paper_value"],
                    "model": None if r["value"] is None else round(float(r["value"]), 3),
                    "unit": r["unit"],
                    "role": r["role"],
                }
                for r in rows
            ],
        },
    }


def dump_calibration(doc: Mapping[str, Any]) -> str:
    """The calibration mapping as YAML text (header + block style, key order kept)."""
    return HEADER + yaml.safe_dump(dict(doc), sort_keys=False, default_flow_style=False, width=99)


def write_calibration(doc: Mapping[str, Any], path: Path) -> None:
    """Write :func:`dump_calibration` to ``path`` (parent directories created)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dump_calibration(doc), encoding="utf-8")


def load_calibration(path: Path) -> dict[str, Any]:
    """Read a calibration file back (a mapping).

    :raises CalibrationError: missing file or not a mapping.
    """
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CalibrationError(
            f"calibration file {str(path)!r} not found (run: soft-gripper calibrate --gripper dea)"
        ) from None
    if not isinstance(data, Mapping):
        raise CalibrationError(f"calibration file {str(path)!r} must hold a mapping")
    return copy.deepcopy(dict(data))


# ----------------------------------------------------------------------------- command


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper calibrate --gripper dea [--check] [--output FILE]``.

    :param argv: arguments after ``calibrate`` (``--gripper dea`` is accepted and ignored).
    :returns: 0 on success; 1 when ``--check`` finds a claimed row outside its tolerance.
    """
    parser = argparse.ArgumentParser(
        prog="soft-gripper calibrate --gripper dea", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--gripper", default="dea", choices=["dea"], help=argparse.SUPPRESS)
    parser.add_argument(
        "--check",
        action="store_true",
        help="compare the current calibration with the paper, write nothing (exit 1 if outside)",
    )
    parser.add_argument(
        "--output",
        type=Path,
        default=None,
        help=f"calibration file to write (default config/{DEFAULT_OUTPUT})",
    )
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    started = time.monotonic()
    if args.check:
        finger = load_params(calibration=True).finger
        rows = paper_rows(finger)
        print(format_rows(rows))
        claimed = [row_ok(r) for r in rows if r["tolerance"] is not None]
        ok = all(bool(c) for c in claimed)
        print(f"{'within' if ok else 'OUTSIDE'} tolerance ({time.monotonic() - started:.1f} s)")
        return 0 if ok else 1
    nominal = load_params(calibration=False).finger
    print(f"bending-stiffness fit ({PAPER_000}, 2-layer 325 % at 5.4 kV -> 12.51 mm)")
    fit = fit_bending_stiffness(nominal)
    print(
        f"  -> {B_PATH} = {fit.bending_stiffness_n_m2:.4e} N m^2: {fit.model_mm:.3f} mm "
        f"({fit.evaluations} static solves)"
    )
    output = args.output if args.output is not None else config_path(DEFAULT_OUTPUT)
    rows = paper_rows(with_bending_stiffness(nominal, fit.bending_stiffness_n_m2))
    doc = calibration_document(
        fit, nominal, "soft-gripper calibrate --gripper dea", time.monotonic() - started, rows
    )
    write_calibration(doc, output)
    print(format_rows(rows))
    print(f"wrote {output} ({time.monotonic() - started:.1f} s wall)")
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = [
    "B_PATH",
    "BendingFit",
    "CalibrationError",
    "PAPER_POINTS",
    "PaperPoint",
    "VOLTAGE_V",
    "calibration_document",
    "fit_bending_stiffness",
    "format_rows",
    "load_params",
    "main",
    "paper_rows",
    "point_state",
    "row_ok",
    "with_bending_stiffness",
    "wrinkle_voltage_v",
]
