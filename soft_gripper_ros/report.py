"""The comparison with the papers: summary rows, the printed table, JSON, and checks.

Row format (the same for every report of the project): ``paper`` (seed file name),
``quantity``, ``paper_value``, ``value``, ``unit`` (the same for both values), ``error``
(relative, ``(value - paper_value) / paper_value``), ``tolerance`` (the relative tolerance
claimed, or None) and ``role`` (``calibration``: fitted to it; ``prediction``: a claim nothing was
fitted to; ``reported``: shown with no claim).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from soft_gripper_ros.control.metrics import MetricError, linear_fit_r2
from soft_gripper_ros.paths import config_path

PAPER_001 = "001_48d883bd2c40a80c.txt"


def load_reference(path: Path | None = None) -> dict[str, Any]:
    """The papers' reported values (config/paper_reference.yaml)."""
    with open(path or config_path("paper_reference.yaml"), encoding="utf-8") as f:
        return yaml.safe_load(f)


def summary_row(
    quantity: str,
    paper_value: float | None,
    value: float | None,
    unit: str,
    tolerance: float | None,
    role: str,
    paper: str = PAPER_001,
    nonfinite_as_none: bool = False,
) -> dict[str, Any]:
    """One summary row (the format of ``--json`` of every gripper's demo and of ``validate``):
    ``error`` relative to ``paper_value`` when both are usable (None otherwise);
    ``nonfinite_as_none``: a NaN / inf ``value`` is reported as missing (None)."""
    if nonfinite_as_none and value is not None and not math.isfinite(value):
        value = None
    error = None
    if paper_value not in (None, 0) and value is not None and math.isfinite(value):
        error = (value - paper_value) / paper_value
    return {
        "paper": paper,
        "quantity": quantity,
        "paper_value": paper_value,
        "value": value,
        "unit": unit,
        "error": error,
        "tolerance": tolerance,
        "role": role,
    }


_row = summary_row


def _number(value: Any) -> float:
    """A result value as float: JSON ``null`` (a failed measurement, see ``write_json``) -> nan."""
    return math.nan if value is None else float(value)


def _by_pressure(results: Iterable[Mapping[str, Any]], quantity: str) -> dict[float, float]:
    out: dict[float, float] = {}
    for r in results:
        if r.get("quantity") == quantity and "pressure_kpa" in (r.get("condition") or {}):
            out[float(r["condition"]["pressure_kpa"])] = _number(r["value"])
    return out


def summary_rows(
    results: Sequence[Mapping[str, Any]], reference: Mapping[str, Any] | None = None
) -> list[dict[str, Any]]:
    """Build the comparison rows from the controller's result rows.

    :param results: result rows as published on ``/grasp/result`` (dicts with ``quantity``,
        ``condition``, ``value``, ``unit``).
    :param reference: the papers' values (default: config/paper_reference.yaml).
    """
    ref = (reference or load_reference())[PAPER_001]
    rows: list[dict[str, Any]] = []

    rt = _by_pressure(results, "response_time")
    rt_ref = ref["response_time"]
    for point in rt_ref["points"]:
        p = float(point["pressure_kpa"])
        rows.append(
            _row(
                f"response time at {p:g} kPa",
                float(point["value"]),
                rt.get(p),
                "s",
                float(rt_ref["tolerance"]),
                rt_ref["role"],
            )
        )

    force = _by_pressure(results, "gripping_force")
    f_ref = ref["gripping_force"]
    calibrated = {float(pt["pressure_kpa"]): float(pt["value"]) for pt in f_ref["points"]}
    for p in sorted(force):
        if p in calibrated:
            rows.append(
                _row(
                    f"gripping force at {p:g} kPa",
                    calibrated[p],
                    force[p],
                    "N",
                    float(f_ref["tolerance"]),
                    f_ref["role"],
                )
            )
        else:
            rows.append(_row(f"gripping force at {p:g} kPa", None, force[p], "N", None, "reported"))

    # 001 Sec. 4.3.1: "the enveloping grip of the sphere is accomplished at approximately
    # 43 kPa, where there is a minimum gripping force" = the grip onset of the load test (the
    # zero of the straight line through the held points, 001 Fig. 14; issue 6 decision): the
    # calibration target of the rig's workspace height. The linearity R^2 of the held points from
    # the onset to 150 kPa is the prediction; first touch and all-segments contact are reported.
    onset_ref = ref.get("grip_onset", {"value": 43000.0, "tolerance": 0.10, "role": "calibration"})
    c_ref = ref["first_contact_pressure"]
    lin_ref = ref["gripping_force_linearity"]

    def last_value(quantity: str) -> float | None:
        """The latest finite value of a result quantity (None: absent, nan or JSON null)."""
        values = [_number(r["value"]) for r in results if r.get("quantity") == quantity]
        return values[-1] if values and not math.isnan(values[-1]) else None

    touch_value = last_value("first_contact_pressure")
    onset, onset_r2 = grip_onset_kpa(force, touch_value / 1e3 if touch_value is not None else None)
    rows.append(
        _row(
            "grip onset",
            float(onset_ref["value"]),
            None if onset is None else onset * 1e3,
            "Pa",
            float(onset_ref["tolerance"]),
            onset_ref["role"],
        )
    )
    rows.append(
        _row(
            f"gripping force linearity R^2 from grip onset (need >= {lin_ref['min_r2']})",
            None,
            onset_r2,
            "-",
            None,
            lin_ref["role"],
        )
    )
    rows.append(
        _row(
            "first contact (any segment)",
            float(c_ref["value"]),
            touch_value,
            "Pa",
            None,
            "reported",
        )  # fmt: skip
    )
    rows.append(
        _row(
            "all segments in contact",
            float(c_ref["value"]),
            last_value("enveloping_grip_pressure"),
            "Pa",
            None,
            "reported",
        )
    )
    rows.extend(segment_response_rows(results))
    return rows


SEGMENT_NAMES: dict[int, str] = {1: "tip", 2: "middle", 3: "root"}
"""Segment index (1 = tip, 001 Fig. 2) -> name in the row."""


def segment_response_rows(results: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per-segment response time rows (``reported``) and the tip < middle < root ordering.

    Reads result rows ``segment_response_time`` with ``condition`` ``{pressure_kpa, segment}``
    (segment 1 = tip .. 3 = root; :func:`soft_gripper_ros.control.metrics.segment_response_times_s`).
    001 Sec. 4.2: the tip (smallest chamber) responds fastest, the root slowest; one row per
    pressure says whether that holds (value 1 = holds, 0 = not).
    """
    times: dict[float, dict[int, float]] = {}
    for r in results:
        cond = r.get("condition") or {}
        if r.get("quantity") == "segment_response_time" and "pressure_kpa" in cond:
            times.setdefault(float(cond["pressure_kpa"]), {})[int(cond["segment"])] = _number(
                r["value"]
            )
    rows: list[dict[str, Any]] = []
    for p in sorted(times):
        per = times[p]
        for seg in sorted(per):
            name = SEGMENT_NAMES.get(seg, f"s{seg}")
            value = per[seg] if math.isfinite(per[seg]) else None
            rows.append(
                _row(
                    f"segment response time {name} at {p:g} kPa", None, value, "s", None, "reported"
                )  # fmt: skip
            )
        if all(k in per and math.isfinite(per[k]) for k in (1, 2, 3)):
            holds = per[1] < per[2] < per[3]
            rows.append(
                _row(
                    f"tip < middle < root at {p:g} kPa (1 = holds)",
                    None,
                    float(holds),
                    "-",
                    None,
                    "reported",
                )  # fmt: skip
            )
    return rows


HELD_FACTOR: float = 2.0
"""A load-test point counts as held when its reading is at least this many times the unheld one."""

HELD_MIN_N: float = 1.0
"""... and at least this [N] (well above the tension cell's noise, so a floor at or below 0 N
cannot make noise count as a grip)."""


def grip_onset_kpa(
    force_by_kpa: Mapping[float, float], first_contact_kpa: float | None
) -> tuple[float | None, float | None]:
    """Grip onset pressure and the linearity of the held part of a load-test curve.

    The unheld reading is the largest gripping force below the first contact (no finger touches
    the sphere there: what the sensor reads is the rig, not a grip). The held points are those
    at or above the first contact reading at least :data:`HELD_FACTOR` times that and at least
    :data:`HELD_MIN_N`. The onset is the pressure where the least-squares line through the held
    points is at zero force, ``-intercept / slope`` (001 Fig. 14, force line from the enveloping
    grip).

    :param force_by_kpa: gripping force [N] per gauge pressure [kPa].
    :param first_contact_kpa: first contact of any segment [kPa], or None.
    :returns: ``(onset_kpa, r2)`` (R^2 of the held points only); ``(None, None)`` with fewer than
        3 held points, no point below the first contact (a grip touching at 0 kPa), a
        non-increasing line, or an onset outside [lowest tested pressure, first held pressure].

    With the force at 150 kPa calibrated, the onset is ~ 150 kPa - F(150) / slope: what it
    predicts is the slope of the line (and that it is a line).
    """
    if first_contact_kpa is None:
        return None, None
    below = [f for p, f in force_by_kpa.items() if p < first_contact_kpa and math.isfinite(f)]
    if not below:
        return None, None
    threshold = max(HELD_FACTOR * max(below), HELD_MIN_N)
    held = sorted(
        p
        for p, f in force_by_kpa.items()
        if p >= first_contact_kpa and math.isfinite(f) and f >= threshold
    )
    try:
        slope, intercept, r2 = linear_fit_r2(held, [force_by_kpa[p] for p in held])
    except MetricError:
        return None, None
    onset = -intercept / slope if slope > 0.0 else math.nan
    # the line must start between the lowest tested pressure and the first held point
    if not min(force_by_kpa) <= onset <= held[0]:
        return None, None
    return onset, r2


def checks(rows: Sequence[Mapping[str, Any]], reference: Mapping[str, Any] | None = None) -> dict:
    """Pass/fail of every claimed row: ``{quantity: bool | None}`` (None: no value)."""
    ref = (reference or load_reference())[PAPER_001]
    out: dict[str, bool | None] = {}
    for r in rows:
        if r["value"] is None:
            out[r["quantity"]] = None if r["role"] == "reported" else False
        elif r["quantity"].startswith("gripping force linearity"):
            out[r["quantity"]] = r["value"] >= ref["gripping_force_linearity"]["min_r2"]
        elif r["tolerance"] is not None and r["error"] is not None:
            out[r["quantity"]] = abs(r["error"]) <= r["tolerance"] + 1e-12
    return out


def format_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """The summary as a fixed-width text table (kPa/ms shown where they read better)."""
    verdict = checks(rows)

    def show(v: Any, unit: str) -> str:
        if v is None:
            return "-"
        if unit == "s":
            return f"{v * 1e3:8.1f} ms"
        if unit == "Pa":
            return f"{v / 1e3:7.1f} kPa"
        if unit == "N":
            return f"{v:8.2f} N"
        return f"{v:10.4f}"

    width = max([58, *(len(r["quantity"]) for r in rows)])
    head = (
        f"{'quantity':<{width}} {'paper':>12} {'model':>12} {'error':>8} {'tol':>6} {'role':<11} ok"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        err = "-" if r["error"] is None else f"{r['error'] * 100:+6.1f}%"
        tol = "-" if r["tolerance"] is None else f"{r['tolerance'] * 100:4.1f}%"
        ok = verdict.get(r["quantity"])
        mark = "" if ok is None and r["role"] == "reported" else ("yes" if ok else "NO")
        lines.append(
            f"{r['quantity']:<{width}} {show(r['paper_value'], r['unit']):>12} "
            f"{show(r['value'], r['unit']):>12} {err:>8} {tol:>6} {r['role']:<11} {mark}"
        )
    return "\n".join(lines)


def write_json(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Write the rows as a strict JSON list of objects.

    Non-finite floats (nan of a failed measurement, inf), at any depth of the rows, are written
    as ``null``; never ``NaN``/``Infinity``, which strict JSON parsers reject.
    """

    def finite_or_none(value: Any) -> Any:
        if isinstance(value, float):
            return value if math.isfinite(value) else None
        if isinstance(value, Mapping):
            return {k: finite_or_none(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [finite_or_none(v) for v in value]
        return value

    text = json.dumps([finite_or_none(r) for r in rows], indent=2, allow_nan=False)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(text + "\n", encoding="utf-8")
