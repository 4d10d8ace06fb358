"""``soft-gripper validate``: rows, verdicts, exit codes, the output files (fast papers only).

The E-Gripper rows (an 8 s bench run) are checked in test_paper_validation.py, which builds them
with the same :func:`soft_gripper_ros.validate.egripper_rows`.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from soft_gripper_ros import validate

ROW_KEYS = {"paper", "quantity", "paper_value", "value", "unit", "error", "tolerance", "role"}


def row(quantity: str, error: float | None, tolerance: float | None, role: str) -> dict:
    return {
        "paper": validate.PAPERS["003"],
        "quantity": quantity,
        "paper_value": 1.0,
        "value": None if error is None else 1.0 + error,
        "unit": "-",
        "error": error,
        "tolerance": tolerance,
        "role": role,
    }


def test_verdicts() -> None:
    assert validate.verdict(row("a", 0.04, 0.05, "calibration")) == "PASS"
    assert validate.verdict(row("a", -0.06, 0.05, "prediction")) == "FAIL"
    assert validate.verdict(row("a", None, 0.05, "prediction")) == "FAIL"  # no value
    assert validate.verdict(row("a", 0.5, None, "reported")) == "-"
    known = next(iter(validate.KNOWN_MISSES))
    assert validate.shown_verdict(row(known, 0.5, 0.1, "calibration")) == "FAIL (known)"
    assert "remove it" in validate.shown_verdict(row(known, 0.0, 0.1, "calibration"))


def test_failures_skip_known_misses_unless_strict() -> None:
    known = next(iter(validate.KNOWN_MISSES))
    rows = [row(known, 0.5, 0.1, "calibration"), row("other", 0.0, 0.1, "prediction")]
    assert validate.failures(rows) == []
    assert [r["quantity"] for r in validate.failures(rows, strict=True)] == [known]
    rows.append(row("new miss", 0.2, 0.1, "prediction"))
    assert [r["quantity"] for r in validate.failures(rows)] == ["new miss"]


def test_saturation_of_a_known_curve() -> None:
    # theta = p up to 10 kPa, then flat: the central difference over +-0.25 kPa is 1/2 of the
    # initial slope at 10 kPa (straddles the kink) and 0 from 10.25 kPa on
    def curve(p_pa: float) -> float:
        return min(p_pa, 10.0e3) / 1e3

    assert validate.saturation_kpa(curve) == pytest.approx(10.25)
    assert validate.saturation_kpa(lambda p: p / 1e3) is None


def test_parse_papers() -> None:
    assert validate.parse_papers(["egripper", "000", "002_355e6b7c7f7f9547.txt"]) == [
        "001",
        "000",
        "002",
    ]
    with pytest.raises(Exception, match="unknown paper"):
        validate.parse_papers(["004"])


def test_cli_outputs_and_exit_code(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out_json, out_md, plots = tmp_path / "v.json", tmp_path / "V.md", tmp_path / "plots"
    code = validate.main(
        [
            "--only",
            "cavity",
            "--json",
            str(out_json),
            "--markdown",
            str(out_md),
            "--plots",
            str(plots),
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "deg0 bend angle at 8 kPa (FEM, 4 mm quadratic)" in text and "PASS" in text
    data = json.loads(out_json.read_text())
    assert all(ROW_KEYS | {"verdict"} == set(r) for r in data)
    assert all(r["paper"] == validate.PAPERS["003"] for r in data)
    claimed = [r for r in data if r["role"] != "reported"]
    assert {r["role"] for r in claimed} == {"calibration", "prediction"}
    assert all(r["verdict"] == "PASS" for r in claimed), claimed
    sat = next(r for r in data if r["quantity"].startswith("deg0 saturation pressure"))
    assert sat["role"] == "reported" and sat["paper_value"] == 14.0e3
    # the knee lies inside the paper's sweep, past the 4-6 kPa reference slope
    assert 6.0e3 < sat["value"] <= 16.0e3
    md = out_md.read_text()
    assert md.startswith("# Validation against the seed papers")
    assert "| deg0 bend angle at 8 kPa (FEM, 4 mm quadratic) |" in md
    assert sorted(p.name for p in plots.iterdir()) == ["angle_vs_pressure.png"]
    with pytest.raises(SystemExit) as exc:
        validate.main(["--only", "nope"])
    assert exc.value.code == 2


def test_exit_code_names_a_new_miss(monkeypatch, capsys: pytest.CaptureFixture) -> None:
    def broken(curves=None) -> list[dict]:
        return [row("deg0 bend angle at 8 kPa (FEM, 4 mm quadratic)", 0.2, 0.1, "prediction")]

    monkeypatch.setitem(validate.SECTIONS, "003", broken)
    assert validate.main(["--only", "003"]) == 1
    assert "deg0 bend angle at 8 kPa" in capsys.readouterr().err
