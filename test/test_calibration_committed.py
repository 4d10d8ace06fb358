"""The committed config/*_calibration.yaml are what ``soft-gripper calibrate`` produces.

Full refits where they are cheap (variable stiffness: closed form; cavity: two least-squares
fits per design, milliseconds), every fitted key path compared. Where a refit is too slow for the
suite, the committed point is checked to be where the optimizer stops:

* **E-Gripper** (a refit is ~130 s of bench runs): the response-time fit's residuals at the
  committed conductance are the ones its ``fit:`` record holds, and one Gauss-Newton step with
  the fit's own forward-difference Jacobian (step ``JACOBIAN_STEP`` in log) predicts a cost
  reduction below ``ftol`` x cost (the criterion ``least_squares`` stopped on) -- the committed
  point is a stationary point of the Table 2 objective; the friction fit's ``F(mu) = 35 N`` root
  lies within 2 ``xtol`` of the committed mu (F on the other side of 35 N there); the seat height,
  not reachable, is the nominal one.
* **DEA**: the committed B reproduces 12.51 mm and the residual of the Brent fit changes sign
  within the file's precision either side of it (the full refit is in test_dea_calibration.py).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def leaves(data: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(key path, value) of every leaf, ``fit:`` excluded."""
    for key, value in data.items():
        if not prefix and key == "fit":
            continue
        path = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from leaves(value, f"{path}.")
        else:
            yield path, value


def committed(name: str) -> dict[str, Any]:
    return yaml.safe_load((ROOT / "config" / name).read_text(encoding="utf-8"))


def assert_same_leaves(fresh: Mapping[str, Any], file: Mapping[str, Any], rel: float) -> None:
    a, b = dict(leaves(fresh)), dict(leaves(file))
    assert set(a) == set(b), (sorted(a), sorted(b))
    for path in a:
        assert float(a[path]) == pytest.approx(float(b[path]), rel=rel), path


def test_varstiff_committed_equals_refit() -> None:
    from soft_gripper_ros.calibration import varstiff as cal

    fresh = cal.calibrate(cal.load_params(use_calibration=False))
    # closed form, written with 9 significant digits
    assert_same_leaves(fresh, committed(cal.CALIBRATION_FILE), rel=1e-8)


def test_cavity_committed_equals_refit() -> None:
    from soft_gripper_ros.calibration import cavity as cal

    fresh = cal.calibrate()
    # least_squares with xtol = ftol = 1e-12 on log-parameters, written with 9 digits; 1e-6
    # leaves room for the last bits of a different BLAS
    assert_same_leaves(fresh, committed(cal.CALIBRATION_FILE), rel=1e-6)


def test_dea_committed_point_is_the_brent_root() -> None:
    from soft_gripper_ros.calibration import dea as cal
    from soft_gripper_ros.models.dea import angle_from_displacement_rad, equilibrium

    finger = cal.load_params(calibration=True).finger
    b = finger.spring.bending_stiffness_n_m2
    point = next(p for p in cal.PAPER_POINTS if p.role == "calibration")
    target = angle_from_displacement_rad(point.displacement_mm * 1e-3, finger.lever_length_m)

    def residual(factor: float) -> float:
        varied = cal.with_bending_stiffness(finger, b * factor)
        state = equilibrium(
            varied.variant(layers=point.layers, prestretch=point.prestretch),
            cal.VOLTAGE_V,
            check_breakdown=False,
        )
        return state.bending_angle_rad - target

    # the file keeps 6 significant digits: the root lies within 1e-5 relative of the value
    assert residual(1.0 - 1e-5) * residual(1.0 + 1e-5) < 0.0
    state = cal.point_state(finger, point)
    assert state.tip_displacement_m * 1e3 == pytest.approx(point.displacement_mm, abs=1e-3)
    assert set(dict(leaves(committed(cal.DEFAULT_OUTPUT)))) == {cal.B_PATH}


@pytest.fixture(scope="module")
def egripper() -> dict[str, Any]:
    from soft_gripper_ros.calibration import egripper as cal

    nominal = cal.nominal_model()
    data = cal.load_calibration(ROOT / "config" / cal.DEFAULT_OUTPUT)
    values = cal.values_from_file(data, nominal)
    runner = cal.BenchRunner(nominal, cal.Targets.from_reference(), log=lambda _: None)
    return {"cal": cal, "data": data, "values": values, "runner": runner}


def test_egripper_response_fit_is_stationary_at_the_committed_conductance(egripper) -> None:
    cal, data, values, runner = (egripper[k] for k in ("cal", "data", "values", "runner"))
    fit = data["fit"]["response_time"]
    assert values.conductance_scale == pytest.approx(fit["conductance_scale"], rel=1e-6)
    assert values.damping_scale == pytest.approx(cal.DAMPING_RATIO, rel=1e-9)  # held
    targets = np.array(runner.targets.response_time_s)
    r0 = runner.response_times_s(values) / targets - 1.0
    assert r0 == pytest.approx(fit["relative_residuals"], abs=1e-3)
    stepped = dataclasses.replace(
        values, conductance_scale=values.conductance_scale * math.exp(cal.JACOBIAN_STEP)
    )
    jac = (runner.response_times_s(stepped) / targets - 1.0 - r0) / cal.JACOBIAN_STEP
    assert np.all(jac < 0.0)  # more conductance, faster fill: the objective is identifiable
    step = -float(jac @ r0) / float(jac @ jac)
    predicted_reduction = float(jac @ r0) ** 2 / float(jac @ jac) / 2.0
    cost = float(r0 @ r0) / 2.0
    ftol = 1e-3  # fit_response's tolerance (xtol = ftol)
    # the fit stops on ftol (the cost no longer falls) or xtol (the step no longer moves)
    assert "ftol" in fit["status"] or "xtol" in fit["status"], fit["status"]
    assert predicted_reduction <= ftol * cost, (step, predicted_reduction, cost)
    assert abs(step) < 0.01, (step, predicted_reduction, cost)  # < 1 % of the conductance


def test_egripper_friction_root_brackets_the_committed_mu(egripper) -> None:
    cal, data, values, runner = (egripper[k] for k in ("cal", "data", "values", "runner"))
    fit = data["fit"]["gripping_force"]
    target = runner.targets.force_n
    force = runner.gripping_force_n(values)
    assert force == pytest.approx(fit["model_n"], abs=0.01)
    assert abs(force - target) <= fit["tolerance"] * target
    assert data["mechanics"]["mu_kinetic"] == pytest.approx(
        cal.MU_KINETIC_RATIO * values.mu_static, rel=1e-8
    )
    # the fit keeps the better of root -/+ xtol: the root is within 2 xtol on the other side
    xtol = 2.5e-3
    side = 1.0 if force > target else -1.0
    other = runner.gripping_force_n(
        dataclasses.replace(values, mu_static=values.mu_static - side * 2.0 * xtol)
    )
    assert (other - target) * (force - target) < 0.0, (force, other)


def test_egripper_unreachable_seat_keeps_the_nominal_height(egripper) -> None:
    data = egripper["data"]
    status = data["fit"]["workspace_height"]["status"]
    from dataclasses import fields

    from soft_gripper_ros.models.contact import MechanicsParams

    nominal = {f.name: f.default for f in fields(MechanicsParams)}["palm_pad_offset_m"]
    if "not reached" in status:
        assert data["mechanics"].get("palm_pad_offset_m", nominal) == pytest.approx(nominal)
    else:
        assert "brentq root" in status
