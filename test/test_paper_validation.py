"""The calibrated bench against 001_48d883bd2c40a80c.txt (in process, the demo's code path).

Calibration targets (Table 2's E-Gripper row; 35 N at 150 kPa; the 43 kPa grip onset) must hold
within the 10 % the issue states, the force-linearity prediction its R^2 >= 0.98; the rows that
miss are strict xfails here and the ``KNOWN_MISSES`` of ``soft-gripper validate``
(soft_gripper_ros/validate.py), which this module checks against each other: every claimed row
holds or is a documented miss. The rows are the ones ``soft-gripper validate`` prints
(:func:`soft_gripper_ros.validate.egripper_rows`). The other papers' predictions fail the suite
from their own modules: test_dea_calibration.py (000: 1-layer 325 %; 350 % strict xfail),
test_varstiff.py (002: GA vs Table 1, ±0.05 mm), test_cavity.py (003: 0 deg at 8 kPa, ±10 %).
"""

from __future__ import annotations

import pytest

from soft_gripper_ros.report import checks
from soft_gripper_ros.validate import KNOWN_MISSES, egripper_rows, verdict


@pytest.fixture(scope="module")
def rows() -> list[dict]:
    out = egripper_rows()
    assert not any(r["quantity"].startswith("bench sequences finished") for r in out), (
        "sequences did not finish"
    )
    return out


@pytest.mark.parametrize(
    "pressure_kpa",
    [30, 60, 90, 120, 150],
)
def test_response_time_within_10_percent_of_table_2(rows, pressure_kpa) -> None:
    row = next(r for r in rows if r["quantity"] == f"response time at {pressure_kpa} kPa")
    assert row["role"] == "calibration"
    assert abs(row["error"]) <= 0.10, row


def test_gripping_force_at_150_kpa_within_10_percent_of_35_n(rows) -> None:
    row = next(r for r in rows if r["quantity"] == "gripping force at 150 kPa")
    assert abs(row["error"]) <= 0.10, row


def test_force_grows_with_pressure_once_enveloped(rows) -> None:
    envelope = next(r for r in rows if r["quantity"] == "all segments in contact")["value"]
    touch = next(r for r in rows if r["quantity"] == "first contact (any segment)")["value"]
    assert 0.0 < touch <= envelope < 150e3
    forces = sorted(
        (float(r["quantity"].split()[3]), r["value"])
        for r in rows
        if r["quantity"].startswith("gripping force at")
    )
    above = [f for p, f in forces if p * 1e3 >= envelope]
    assert len(above) >= 3
    assert all(b >= a - 0.5 for a, b in zip(above, above[1:], strict=False)), above
    assert set(checks(rows)) >= {r["quantity"] for r in rows if r["role"] != "reported"}


@pytest.mark.xfail(
    strict=True,
    reason="known miss (docs/ARCHITECTURE.md, 'Why the grip onset misses'): no seat height in its "
    "physical range (-2.9 to ~85 mm, friction refitted) gives 43 kPa +-10 % with R^2 >= 0.98; "
    "the nominal seat gives 74 kPa (77 at 100 Hz); strict: passes again -> this marker and "
    "validate.KNOWN_MISSES['grip onset'] must go",
)
def test_grip_onset_within_10_percent_of_43_kpa(rows) -> None:
    row = next(r for r in rows if r["quantity"] == "grip onset")
    assert row["role"] == "calibration"
    assert row["error"] is not None and abs(row["error"]) <= row["tolerance"], row


def test_force_linearity_prediction(rows) -> None:
    row = next(r for r in rows if r["quantity"].startswith("gripping force linearity"))
    assert row["role"] == "prediction"
    assert verdict(row) == "PASS", row


def test_every_claimed_row_holds_or_is_a_documented_miss(rows) -> None:
    claimed = [r for r in rows if r["role"] != "reported"]
    assert len(claimed) >= 8
    unexplained = [r for r in claimed if verdict(r) != "PASS" and r["quantity"] not in KNOWN_MISSES]
    assert not unexplained, unexplained
    # and a documented miss that passes again must leave KNOWN_MISSES
    fixed = [
        r["quantity"] for r in claimed if r["quantity"] in KNOWN_MISSES and verdict(r) == "PASS"
    ]
    assert not fixed, f"no longer misses, remove them from validate.KNOWN_MISSES: {fixed}"


@pytest.mark.parametrize("pressure_kpa", [30, 60, 90, 120, 150])
def test_response_time_is_the_slowest_segment(rows, pressure_kpa) -> None:
    """Table 2's row is the finger's response: its slowest segment's (001 Sec. 4.2, the three
    charged in parallel); the root's, the largest chamber (001 Fig. 12)."""
    by_name = {r["quantity"]: r["value"] for r in rows}
    per = [
        by_name[f"segment response time {n} at {pressure_kpa} kPa"]
        for n in ("tip", "middle", "root")
    ]
    assert by_name[f"response time at {pressure_kpa} kPa"] == max(per) == per[2]
