"""``/grasp/result`` carries strict JSON: a failed measurement's nan value is ``null``."""

from __future__ import annotations

import json
import math

import pytest

from soft_gripper_ros.control.outcomes import ResultRow
from soft_gripper_ros.sim.participants.grasp_controller import result_to_json


def _strict(text: str):
    return json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))


def test_failed_measurement_is_null_not_nan() -> None:
    row = ResultRow(
        "response_time_test",
        "response_time",
        {"pressure_kpa": 30.0, "rate_kpa_s": math.inf},
        math.nan,
        "s",
        1.25,
        "no step seen",
    )
    text = result_to_json(row)
    assert "NaN" not in text and "Infinity" not in text
    assert _strict(text) == {
        "sequence": "response_time_test",
        "quantity": "response_time",
        "condition": {"pressure_kpa": 30.0, "rate_kpa_s": None},
        "value": None,
        "unit": "s",
        "time_s": 1.25,
        "note": "no step seen",
    }


def test_finite_row_is_unchanged() -> None:
    row = ResultRow("s", "gripping_force", {"pressure_kpa": 90.0}, 12.5, "N", 3.0, "")
    assert _strict(result_to_json(row)) == {
        "sequence": "s",
        "quantity": "gripping_force",
        "condition": {"pressure_kpa": 90.0},
        "value": 12.5,
        "unit": "N",
        "time_s": 3.0,
        "note": "",
    }
