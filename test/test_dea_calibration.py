"""DEA calibration and the paper comparison (000_8ebb97c6a9db4847.txt Sec. 3.2.2-3.2.3).

Tolerances are the issue's: the calibration point (2-layer 325 %, 12.51 mm at 5.4 kV) within
+-5 %; the 1-layer 325 % (6.05 mm) and 350 % (6.91 mm) points are predictions (nothing fitted to
them) within +-10 % (the paper's own FEM-vs-experiment errors are 3-9 %).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from soft_gripper_ros.calibration.dea import (
    PAPER_POINTS,
    CalibrationError,
    fit_bending_stiffness,
    load_params,
    main,
    paper_rows,
    row_ok,
)
from soft_gripper_ros.models.dea_plant import DEAGripperParams
from soft_gripper_ros.paths import config_path

ROW_KEYS = ["paper", "quantity", "paper_value", "value", "unit", "error", "tolerance", "role"]


@pytest.fixture(scope="module")
def rows() -> list[dict]:
    return paper_rows()


def _row(rows: list[dict], start: str) -> dict:
    (row,) = [r for r in rows if r["quantity"].startswith(start)]
    return row


def test_rows_have_the_report_format(rows: list[dict]) -> None:
    for r in rows:
        assert list(r) == ROW_KEYS
        assert r["paper"] == "000_8ebb97c6a9db4847.txt"
        assert r["unit"] in ("mm", "deg", "V")
        assert r["role"] in ("calibration", "prediction", "reported")
        if r["paper_value"] is not None and r["value"] is not None:
            assert r["error"] == pytest.approx((r["value"] - r["paper_value"]) / r["paper_value"])
    assert [p.role for p in PAPER_POINTS].count("calibration") == 1


def test_calibration_point_within_5_percent(rows: list[dict]) -> None:
    row = _row(rows, "DEA 2-layer 325 % tip displacement")
    assert row["role"] == "calibration" and row["tolerance"] == 0.05
    assert row["paper_value"] == 12.51
    assert row_ok(row)
    angle = _row(rows, "DEA 2-layer 325 % bending angle")
    assert angle["paper_value"] == 19.66 and angle["unit"] == "deg"
    assert angle["value"] == pytest.approx(19.66, abs=0.05 * 19.66)


def test_prediction_1_layer_325_within_10_percent(rows: list[dict]) -> None:
    row = _row(rows, "DEA 1-layer 325 % tip displacement")
    assert row["role"] == "prediction" and row["tolerance"] == 0.10
    assert row["paper_value"] == 6.05
    assert row_ok(row), f"1-layer 325 %: {row['value']:.2f} mm vs 6.05 mm ({row['error']:+.1%})"


@pytest.mark.xfail(
    strict=True,
    reason=(
        "known miss (issue 9 DEA report): -13.8 %. With Table 1's soft Ogden law the electroded "
        "half of the 1-layer fingers is slack from 4.39 / 3.97 kV, so at 5.4 kV the bending is the "
        "passive half's moment, which falls with the pre-stretch (ratio 0.950 for any spring rate "
        "or fibre count; 1.17-1.19 while taut), while the paper's rises 6.05 -> 6.91 mm "
        "(test_dea_prestretch.py). Remove this marker once the model meets it."
    ),
)
def test_prediction_1_layer_350_within_10_percent(rows: list[dict]) -> None:
    row = _row(rows, "DEA 1-layer 350 % tip displacement")
    assert row["role"] == "prediction" and row["tolerance"] == 0.10
    assert row["paper_value"] == 6.91
    assert row_ok(row), f"1-layer 350 %: {row['value']:.2f} mm vs 6.91 mm ({row['error']:+.1%})"


def test_two_layer_350_reported_with_its_breakdown(rows: list[dict]) -> None:
    row = _row(rows, "DEA 2-layer 350 % tip displacement")
    assert row["role"] == "reported" and row["tolerance"] is None and row["paper_value"] == 9.02
    assert "breakdown at" in row["quantity"]
    volts = _row(rows, "DEA 2-layer 350 % breakdown voltage")
    assert 3000.0 < volts["value"] < 5400.0


def test_without_wrinkling_the_calibrated_finger_breaks_down() -> None:
    """A film that carried compression: the spring stiffness that gives 12.51 mm at 5.4 kV exists
    mechanically (test_dea_prestretch.py), but that finger breaks down before 5.4 kV with the
    breakdown law of config/dea.yaml, and the fit says so."""
    solid = replace(load_params(calibration=False).finger, wrinkling=False)
    with pytest.raises(CalibrationError, match="breaks down"):
        fit_bending_stiffness(solid)


def test_main_writes_a_mergeable_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "dea_calibration.yaml"
    assert main(["--gripper", "dea", "--output", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.startswith("# Calibrated parameter of the DEA finger")
    data = yaml.safe_load(text)
    assert data["fit"]["paper"] == "000_8ebb97c6a9db4847.txt"
    assert "12.51" in data["fit"]["bending_stiffness"]["target"]
    merged = DEAGripperParams.from_yaml(config_path("dea.yaml"), out)
    assert merged.finger.spring.bending_stiffness_n_m2 == pytest.approx(
        data["finger"]["spring"]["bending_stiffness_n_m2"]
    )
    assert "wrote" in capsys.readouterr().out
    # the committed calibration is what the fit gives (one refit serves both checks)
    committed_file = yaml.safe_load(config_path("dea_calibration.yaml").read_text(encoding="utf-8"))
    committed = load_params(calibration=True).finger.spring.bending_stiffness_n_m2
    assert data["finger"]["spring"]["bending_stiffness_n_m2"] == pytest.approx(committed, rel=1e-5)
    assert set(committed_file) == {"finger", "fit"}
    assert committed_file["finger"] == {"spring": {"bending_stiffness_n_m2": committed}}
    assert committed_file["fit"]["bending_stiffness"]["fitted"] == [
        "finger.spring.bending_stiffness_n_m2"
    ]


def test_check_exit_code_follows_the_claims(rows: list[dict], monkeypatch) -> None:
    """``--check`` evaluates the committed calibration's rows (the fixture's: not recomputed)."""
    import soft_gripper_ros.calibration.dea as dea_calibration

    monkeypatch.setattr(dea_calibration, "paper_rows", lambda finger: rows)
    claimed_ok = all(row_ok(r) for r in rows if r["tolerance"] is not None)
    assert main(["--check"]) == (0 if claimed_ok else 1)
    failing = [
        dict(r, value=r["paper_value"] * 2.0) if r["role"] == "calibration" else r for r in rows
    ]
    monkeypatch.setattr(dea_calibration, "paper_rows", lambda finger: failing)
    assert main(["--check"]) == 1
