"""Summary rows, checks and the printed table (the row format every report uses)."""

from __future__ import annotations

import json

import pytest

from soft_gripper_ros.report import checks, format_table, summary_rows, write_json

KEYS = {"paper", "quantity", "paper_value", "value", "unit", "error", "tolerance", "role"}


def _results(scale: float = 1.0) -> list[dict]:
    rows = [
        {
            "quantity": "response_time",
            "condition": {"pressure_kpa": p},
            "value": v * scale,
            "unit": "s",
        }
        for p, v in ((30, 0.066), (60, 0.138), (90, 0.192), (120, 0.277), (150, 0.321))
    ]
    rows += [
        {
            "quantity": "gripping_force",
            "condition": {"pressure_kpa": p},
            "value": 0.3 * p - 10,
            "unit": "N",
        }
        for p in range(50, 151, 10)
    ]
    rows.append(
        {"quantity": "first_contact_pressure", "condition": {}, "value": 45e3, "unit": "Pa"}
    )
    rows.append(
        {"quantity": "enveloping_grip_pressure", "condition": {}, "value": 60e3, "unit": "Pa"}
    )
    return rows


def test_rows_have_the_common_format_and_roles(tmp_path) -> None:
    rows = summary_rows(_results())
    assert all(set(r) == KEYS for r in rows)
    roles = {r["quantity"]: r["role"] for r in rows}
    assert roles["response time at 30 kPa"] == "calibration"
    assert roles["gripping force at 150 kPa"] == "calibration"
    assert roles["gripping force at 100 kPa"] == "reported"
    assert roles["first contact (any segment)"] == "prediction"
    path = tmp_path / "s.json"
    write_json(rows, path)
    assert json.loads(path.read_text()) == rows


def test_checks_pass_and_fail_on_the_tolerances() -> None:
    ok = checks(summary_rows(_results()))
    assert ok["response time at 90 kPa"] is True
    assert ok["first contact (any segment)"] is True  # 45 kPa within 43 +- 5
    assert ok["enveloping grip accomplished (all segments in contact)"] is False  # 60 kPa
    assert next(v for k, v in ok.items() if k.startswith("gripping force linearity")) is True
    bad = checks(summary_rows(_results(scale=1.2)))
    assert bad["response time at 90 kPa"] is False
    text = format_table(summary_rows(_results(scale=1.2)))
    assert "NO" in text and "66.0 ms" in text


def test_missing_values_are_failures_for_claims() -> None:
    ok = checks(summary_rows([]))
    assert ok["response time at 30 kPa"] is False


def test_grip_onset_is_the_zero_of_the_line_through_the_held_points() -> None:
    from soft_gripper_ros.report import HELD_FACTOR, grip_onset_kpa

    # unheld reading 1.5 N below the first contact (30 kPa); held line F = 0.3 (p - 60) from 70
    force = {float(p): 1.5 for p in range(0, 70, 10)}
    force.update({float(p): 0.3 * (p - 60.0) for p in range(70, 160, 10)})
    onset, r2 = grip_onset_kpa(force, 30.0)
    # 70 kPa reads 3.0 N = HELD_FACTOR x 1.5 N: held; the line is exact
    assert force[70.0] == pytest.approx(HELD_FACTOR * 1.5)
    assert onset == pytest.approx(60.0) and r2 == pytest.approx(1.0)
    # a noisy held part lowers R^2, the onset stays near the line's zero
    noisy = dict(force)
    noisy[110.0] += 4.0
    onset2, r2_noisy = grip_onset_kpa(noisy, 30.0)
    assert r2_noisy < 0.99 and abs(onset2 - 60.0) < 5.0
    # nothing below the first contact, or fewer than 3 held points: no onset
    assert grip_onset_kpa(force, 0.0) == (None, None)
    assert grip_onset_kpa({0.0: 1.0, 10.0: 1.0, 50.0: 5.0, 60.0: 6.0}, 20.0) == (None, None)
    assert grip_onset_kpa(force, None) == (None, None)


def test_write_json_writes_null_for_non_finite_floats(tmp_path) -> None:
    nan, inf = float("nan"), float("inf")
    rows = [
        {"quantity": "a", "value": nan, "error": inf, "tolerance": 0.1},
        {"quantity": "b", "value": -inf, "nested": {"x": [1.0, nan, {"y": inf}]}, "t": (nan,)},
    ]
    path = tmp_path / "s.json"
    write_json(rows, path)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    # a strict parser (no NaN/Infinity constants) reads it back
    strict = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict {c}"))
    assert strict == [
        {"quantity": "a", "value": None, "error": None, "tolerance": 0.1},
        {"quantity": "b", "value": None, "nested": {"x": [1.0, None, {"y": None}]}, "t": [None]},
    ]
    assert rows[0]["value"] != rows[0]["value"]  # the caller's rows are left as they were


def test_summary_rows_take_json_null_as_a_missing_value() -> None:
    """Rows read back from /grasp/result JSON carry null for a failed measurement."""
    rows = summary_rows(
        [
            {"quantity": "gripping_force", "condition": {"pressure_kpa": 150.0}, "value": None},
            {"quantity": "first_contact_pressure", "condition": {}, "value": None},
        ]
    )
    by_name = {r["quantity"]: r for r in rows}
    assert by_name["first contact (any segment)"]["value"] is None
    value = by_name["gripping force at 150 kPa"]["value"]
    assert value is None or value != value  # missing or nan, never a crash
