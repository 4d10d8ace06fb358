"""The DEA bench's summary rows beside the paper's (000_8ebb97c6a9db4847.txt), in the format of
:mod:`soft_gripper_ros.report` (``paper`` = the seed file name, displacements in mm, angles in
deg, masses in g, forces in N, voltages in V).

:func:`summary_rows` turns the controller's ``/grasp/result`` rows (SI units, one dict per row as
:func:`soft_gripper_ros.sim.inprocess.result_dicts` or a bag gives them) of the DEA sequences
(config/dea_sequences.yaml) into summary rows, and appends the static model's rows of
:func:`soft_gripper_ros.calibration.dea.paper_rows` (the 1-layer predictions and the 2-layer
350 % point, which the bench does not run).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from functools import partial
from typing import Any

from soft_gripper_ros.models.ogden import PAPER_000
from soft_gripper_ros.report import summary_row

PAPER_DISPLACEMENT_MM = 12.51
"""000 Sec. 3.2.2 / Fig. 11: 2-layer 325 % finger at 5.4 kV."""

PAPER_ANGLE_DEG = 19.66
"""000 Sec. 3.2.3 / abstract: the maximum bending angle."""

PAPER_MAX_MASS_G = 11.21
"""000 Sec. 3.3: the maximum grasped mass."""

DISPLACEMENT_TOLERANCE = 0.05
"""The issue's ±5 % on the calibration point."""


_row = partial(summary_row, paper=PAPER_000, nonfinite_as_none=True)
"""A summary row of this paper (:func:`soft_gripper_ros.report.summary_row`)."""


def _value(row: Mapping[str, Any]) -> float:
    v = row.get("value")
    return math.nan if v is None else float(v)


def _last(
    rows: list[Mapping[str, Any]], sequence: str, quantity: str, voltage_kv: float | None = None
) -> float | None:
    out = None
    for r in rows:
        if r["sequence"] != sequence or r["quantity"] != quantity:
            continue
        if voltage_kv is not None:
            v = r.get("condition", {}).get("voltage_kv")
            if v is None or abs(float(v) - voltage_kv) > 1e-6:
                continue
        out = _value(r)
    return out


def bench_rows(results: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Summary rows of the bench measurements (only those the results contain)."""
    rows = list(results)
    out: list[dict[str, Any]] = []
    seq = "voltage_sweep"
    disp = _last(rows, seq, "tip_displacement", 5.4)
    if disp is not None:
        out.append(
            _row(
                "DEA bench 2-layer 325 % tip displacement at 5.4 kV (settled)",
                PAPER_DISPLACEMENT_MM,
                disp * 1e3,
                "mm",
                DISPLACEMENT_TOLERANCE,
                "calibration",
            )
        )
        angle = _last(rows, seq, "bending_angle", 5.4)
        out.append(
            _row(
                "DEA bench bending angle at 5.4 kV (joint state)",
                PAPER_ANGLE_DEG,
                None if angle is None else math.degrees(angle),
                "deg",
                None,
                "reported",
            )
        )
        cam_d = _last(rows, seq, "camera_tip_displacement", 5.4)
        out.append(
            _row(
                "DEA bench camera tip displacement at 5.4 kV (35 mm tan theta)",
                PAPER_DISPLACEMENT_MM,
                None if cam_d is None else cam_d * 1e3,
                "mm",
                None,
                "reported",
            )
        )
        cam_a = _last(rows, seq, "camera_bending_angle", 5.4)
        out.append(
            _row(
                "DEA bench camera bending angle at 5.4 kV",
                PAPER_ANGLE_DEG,
                None if cam_a is None else math.degrees(cam_a),
                "deg",
                None,
                "reported",
            )
        )
        seen: dict[float, float] = {}
        for r in rows:
            if r["sequence"] == seq and r["quantity"] == "bending_angle":
                seen.setdefault(float(r["condition"]["voltage_kv"]), _value(r))
        for kv, a in sorted(seen.items()):
            out.append(
                _row(
                    f"DEA bench Fig. 13 bending angle at {kv:g} kV (after 2 s)",
                    None,
                    math.degrees(a),
                    "deg",
                    None,
                    "reported",
                )
            )
    forces = [
        (_value(r))
        for r in rows
        if r["sequence"] == "cube_grasp" and r["quantity"] == "normal_force"
    ]
    for kv, f in zip((0.0, 3.6, 5.4), forces, strict=False):
        out.append(
            _row(
                f"DEA bench cube grasp normal force per finger at {kv:g} kV (Fig. 14)",
                None,
                f,
                "N",
                None,
                "reported",
            )
        )
    mass = _last(rows, "payload_test", "max_object_mass")
    if mass is not None:
        out.append(
            _row(
                "DEA bench largest mass held (20 mm cube + payload, 5.4 kV)",
                PAPER_MAX_MASS_G,
                mass * 1e3,
                "g",
                None,
                "reported",
            )
        )
    return out


def summary_rows(results: Iterable[Mapping[str, Any]], statics: bool = True) -> list[dict]:
    """Bench rows, then (``statics``) the static model's paper rows."""
    out = bench_rows(results)
    if statics:
        from soft_gripper_ros.calibration.dea import paper_rows

        out += paper_rows()
    return out
