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
    # the rig's floor (nothing holds the sphere) up to 40 kPa, then a line with its zero at 43
    rows += [
        {
            "quantity": "gripping_force",
            "condition": {"pressure_kpa": p},
            "value": 1.5 if p < 50 else 0.35 * (p - 43),
            "unit": "N",
        }
        for p in range(0, 151, 10)
    ]
    rows.append(
        {"quantity": "first_contact_pressure", "condition": {}, "value": 41e3, "unit": "Pa"}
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
    assert roles["first contact (any segment)"] == "reported"
    assert roles["all segments in contact"] == "reported"
    assert roles["grip onset"] == "calibration"
    assert roles["gripping force linearity R^2 from grip onset (need >= 0.98)"] == "prediction"
    path = tmp_path / "s.json"
    write_json(rows, path)
    assert json.loads(path.read_text()) == rows


def test_checks_pass_and_fail_on_the_tolerances() -> None:
    ok = checks(summary_rows(_results()))
    assert ok["response time at 90 kPa"] is True
    assert ok["grip onset"] is True  # 43 kPa within 43 +- 10 %
    assert ok.get("first contact (any segment)") is None  # reported: no claim
    assert next(v for k, v in ok.items() if k.startswith("gripping force linearity")) is True
    shifted = _results()
    for r in shifted:
        if r["quantity"] == "gripping_force" and r["condition"]["pressure_kpa"] >= 50:
            r["value"] = 0.35 * (r["condition"]["pressure_kpa"] - 30)  # onset 30 kPa
    assert checks(summary_rows(shifted))["grip onset"] is False
    bad = checks(summary_rows(_results(scale=1.2)))
    assert bad["response time at 90 kPa"] is False
    text = format_table(summary_rows(_results(scale=1.2)))
    assert "NO" in text and "66.0 ms" in text


def test_missing_values_are_failures_for_claims() -> None:
    ok = checks(summary_rows([]))
    assert ok["response time at 30 kPa"] is False


def test_grip_onset_is_the_zero_of_the_line_through_the_held_points() -> None:
    from soft_gripper_ros.report import HELD_FACTOR, HELD_MIN_N, grip_onset_kpa

    # unheld reading 1.5 N below the first contact (30 kPa); 30..60 kPa read 1.5-2.9 N (below
    # HELD_FACTOR x 1.5 = 3 N: not held); the held line F = 0.3 (p - 55) from 70 kPa (4.5 N)
    assert HELD_FACTOR * 1.5 == 3.0 and HELD_MIN_N < 3.0
    force = {0.0: 1.5, 10.0: 1.4, 20.0: 1.5, 30.0: 1.6, 40.0: 1.5, 50.0: 2.0, 60.0: 2.9}
    force.update({float(p): 0.3 * (p - 55.0) for p in range(70, 160, 10)})
    onset, r2 = grip_onset_kpa(force, 30.0)
    assert onset == pytest.approx(55.0, abs=1e-9) and r2 == pytest.approx(1.0)
    # one held point off the line by 4 N (10 % of full scale) lowers R^2 below the criterion;
    # the onset moves by ~ offset / (n slope) = 4 / (9 x 0.3) ~ 1.5 kPa (least squares), < 5 kPa
    noisy = dict(force)
    noisy[110.0] += 4.0
    onset2, r2_noisy = grip_onset_kpa(noisy, 30.0)
    assert r2_noisy < 0.98 and abs(onset2 - 55.0) < 5.0
    # nothing below the first contact (a grip touching at 0 kPa), no first contact, fewer than
    # 3 held points, a falling line: no onset
    assert grip_onset_kpa(force, 0.0) == (None, None)
    assert grip_onset_kpa(force, None) == (None, None)
    assert grip_onset_kpa({0.0: 1.0, 10.0: 1.0, 50.0: 5.0, 60.0: 6.0}, 20.0) == (None, None)
    falling = {0.0: 1.0, 10.0: 1.0, 50.0: 9.0, 60.0: 8.0, 70.0: 7.0}
    assert grip_onset_kpa(falling, 20.0) == (None, None)
    # a floor at or below 0 N: the absolute minimum keeps sensor noise from counting as a grip
    floor0 = {0.0: -5.0, 10.0: -5.1, 20.0: 0.3, 30.0: -0.2, 40.0: 0.4}
    floor0.update({float(p): 0.3 * (p - 55.0) for p in range(70, 160, 10)})
    onset3, _ = grip_onset_kpa(floor0, 15.0)
    assert onset3 == pytest.approx(55.0, abs=1e-9)
    # a line whose zero lies beyond its first held point (held points not from a grip onset)
    odd = {0.0: 1.0, 10.0: 1.0, 50.0: 3.0, 60.0: 3.05, 70.0: 3.1}
    assert grip_onset_kpa(odd, 20.0) == (None, None)
    # non-finite readings are ignored
    with_nan = dict(force)
    with_nan[100.0] = float("nan")
    assert grip_onset_kpa(with_nan, 30.0)[0] == pytest.approx(55.0, abs=1e-9)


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


def test_segment_response_rows_and_the_tip_to_root_ordering() -> None:
    rows = _results()
    for p, times in ((30, (0.04, 0.05, 0.07)), (150, (0.2, 0.19, 0.4))):
        for seg, t in enumerate(times, start=1):
            rows.append(
                {
                    "quantity": "segment_response_time",
                    "condition": {"pressure_kpa": p, "segment": seg},
                    "value": t,
                    "unit": "s",
                }
            )
    out = {r["quantity"]: r for r in summary_rows(rows)}
    assert out["segment response time tip at 30 kPa"]["value"] == 0.04
    assert out["segment response time root at 150 kPa"]["role"] == "reported"
    assert out["tip < middle < root at 30 kPa (1 = holds)"]["value"] == 1.0
    assert out["tip < middle < root at 150 kPa (1 = holds)"]["value"] == 0.0
