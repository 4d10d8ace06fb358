"""The inclined-cavity actuator bench (003_d32e3da1edaa47ab.txt) on the participant design: the
stand's physics, its config errors, the pressure sweep on the in-process graph and its report
(soft_gripper_ros/sim/participants/cavity_*.py, soft_gripper_ros/cavity_report.py). No ROS."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from soft_gripper_ros import cavity_report as rep
from soft_gripper_ros.control.sequences import SequenceError, parse_sequences
from soft_gripper_ros.models.cavity import CavityActuator
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.regulator import ValveDrive
from soft_gripper_ros.sim.participants import grippers
from soft_gripper_ros.sim.participants.cavity_bench import (
    CAVITY_ROLES,
    CavityBenchError,
    build_cavity,
    cavity_actuators,
    cavity_spec,
    load_cavity_bench,
    validate_cavity_bench,
)
from soft_gripper_ros.sim.participants.cavity_plant import JOINT_STATES_TOPIC, CavityStand
from soft_gripper_ros.sim.participants.grippers import BuildOptions

CFG = load_cavity_bench()
CHANNEL_OF = {a["name"]: a["channel"] for a in CFG["actuators"]}


@pytest.fixture(scope="module")
def sweep():
    """One pressure sweep of the three designs on the in-process graph (~2 s wall)."""
    return rep.run_sweep(CFG)


def _charging_drive(set_gauge_pa: float) -> ValveDrive:
    valve = build_cavity("valve_bank", CFG, BuildOptions())
    dev = valve.core.channels["p1"]
    dev.write_setpoint(set_gauge_pa)
    dev.write_directional(True)
    dev.step(0.1, P_ATM_PA)
    return dev.drive()


def test_scalar_derivatives_equal_the_numpy_reference() -> None:
    stand = CavityStand(cavity_actuators(CFG))
    rng = np.random.default_rng(3)
    drive = _charging_drive(12e3)
    vent = replace(drive, charge=False)
    for drives in ({"p1": drive, "p2": vent, "p3": drive}, {"p1": vent, "p2": drive}):
        stand.set_drives(drives)
        for _ in range(20):
            x = stand.initial_state()
            x[:3] += rng.uniform(0.0, 30e3, 3)  # hoses
            x[3:6] += rng.uniform(0.0, 30e3, 3)  # chambers
            x[6:9] = rng.uniform(-0.1, 1.5, 3)
            x[9:12] = rng.uniform(-3.0, 3.0, 3)
            np.testing.assert_allclose(
                stand.fast_derivatives(0.0, x), stand.derivatives(0.0, x), rtol=1e-11, atol=1e-9
            )


def test_compiled_step_equals_the_python_step() -> None:
    """models/cavity_kernel.py against rk4_step on fast_derivatives: the same arithmetic, so the
    same numbers (to round-off of libm), over charging, venting and a split tick."""
    compiled = CavityStand(cavity_actuators(CFG))
    python = CavityStand(cavity_actuators(CFG))
    drive = _charging_drive(12e3)
    vent = replace(drive, charge=False)
    for drives, dt in (({"p1": drive, "p2": drive, "p3": drive}, 0.3),
                       ({"p1": vent, "p2": drive}, 0.0037), ({"p3": vent}, 0.2)):  # fmt: skip
        for stand in (compiled, python):
            stand.set_drives(drives)
        compiled.step(dt)
        python.step_python(dt)
        np.testing.assert_allclose(compiled.x, python.x, rtol=1e-12, atol=1e-12)
        assert compiled.time_s == python.time_s
    with pytest.raises(Exception, match="dt_s"):
        compiled.step(-1.0)


def test_a_held_load_settles_on_the_static_model() -> None:
    stand = CavityStand(cavity_actuators(CFG))
    stand.set_drives({ch: _charging_drive(8e3) for ch in ("p1", "p2", "p3")})
    stand.step(2.0)
    hose, p, theta, omega = stand.split(stand.x)
    np.testing.assert_allclose(p - P_ATM_PA, 8e3, atol=15.0)  # 10 Pa setpoint resolution
    np.testing.assert_allclose(hose - P_ATM_PA, 8e3, atol=15.0)
    for k, m in enumerate(stand.models):
        assert theta[k] == pytest.approx(m.bend_angle_rad(float(p[k] - P_ATM_PA)), abs=2e-4)
        assert abs(omega[k]) < 1e-3
        # tip displacement: the static shape at that pressure (003 Fig. 9 quantities)
        units = m.unit_angles_rad(float(p[k] - P_ATM_PA))
        np.testing.assert_allclose(
            stand.tip_displacement_m(k), m.tip_displacement_m(units), atol=2e-4
        )
        assert stand.units_in_contact(k) == int(m.in_contact(float(p[k] - P_ATM_PA)).sum())
    assert stand.units_in_contact(0) == 12  # the 0 deg design saturating (003 Sec. 4)


def test_venting_returns_the_actuators_to_rest() -> None:
    stand = CavityStand(cavity_actuators(CFG))
    drive = _charging_drive(10e3)
    stand.set_drives({"p1": drive, "p2": drive, "p3": drive})
    stand.step(1.0)
    assert stand.split(stand.x)[2].min() > 0.8
    stand.set_drives({ch: replace(drive, charge=False) for ch in ("p1", "p2", "p3")})
    stand.step(2.0)
    _, p, theta, _ = stand.split(stand.x)
    np.testing.assert_allclose(p, P_ATM_PA, atol=20.0)
    assert np.abs(theta).max() < 2e-3


def test_sweep_settles_every_load_and_meets_the_paper(sweep) -> None:
    points, info = sweep
    assert info["outcome"] == "success", info["message"]
    loads = {(pt.actuator, round(pt.setpoint_pa)) for pt in points}
    assert loads == {(a, 1000 * k) for a in CHANNEL_OF for k in range(4, 17, 2)}
    rows = {r["quantity"]: r for r in rep.summary_rows(points, rep.designs_of(CFG))}
    checked = [r for r in rows.values() if r["tolerance"] is not None]
    assert len(checked) == 7  # 3 designs x (4, 16 kPa) + the 0 deg 8 kPa prediction
    for r in checked:
        assert abs(r["error"]) <= r["tolerance"], r
    # settled = the static model at the pressure reached (held until the bend stopped)
    models = {a.name: CavityActuator(a.params) for a in cavity_actuators(CFG)}
    for pt in points:
        assert pt.chamber_gauge_pa == pytest.approx(pt.setpoint_pa, abs=100.0)
        static = models[pt.actuator].bend_angle_rad(pt.chamber_gauge_pa)
        assert pt.angle_rad == pytest.approx(static, abs=math.radians(0.1))
    # 0 deg saturates (003 Sec. 4: "reaches its limit at 14 kPa"), more than 5 deg
    ratio = {
        a: rows[f"cavity bench {a} step gain ratio 14-16 / 4-6 kPa (saturation < 1)"]
        for a in models
    }
    assert ratio["deg0"]["value"] < 0.3 < ratio["deg5"]["value"]
    knee = rows[
        "cavity bench deg0 first 2 kPa step gaining < 0.25 x the 4-6 kPa step (end pressure)"
    ]
    assert 12e3 <= knee["value"] <= 16e3
    # Fig. 9: lateral and longitudinal displacement grow with the load, deg5 bends furthest at 16
    for a in models:
        lat = [pt.lateral_m for pt in points if pt.actuator == a]
        lon = [pt.longitudinal_m for pt in points if pt.actuator == a]
        assert np.all(np.diff(lon) > 0) and lat[0] > 0
    last = {pt.actuator: pt for pt in points if round(pt.setpoint_pa) == 16000}
    assert last["deg5"].angle_rad > last["deg0"].angle_rad > last["hybrid"].angle_rad


def test_gripper_bench_runs_the_registered_spec(monkeypatch) -> None:
    from soft_gripper_ros.sim.gripper_bench import GripperBench

    monkeypatch.setitem(grippers.GRIPPERS, "cavity", cavity_spec())
    bench = GripperBench(
        "cavity",
        config=copy.deepcopy(CFG),
        options=BuildOptions(autostart=("pressure_sweep",)),
        record_topics=(JOINT_STATES_TOPIC, "/sensors/laser/fingertip"),
    )
    assert list(bench.parts) == [n for _, n in CAVITY_ROLES]
    for _ in range(60):
        bench.step()
    joints = bench.recorded[JOINT_STATES_TOPIC][-1][1]
    assert joints.names == ("deg0", "deg5", "hybrid") and min(joints.position) > 0.2
    # the fingertip laser follows the 0 deg tip sideways: its reading fell
    laser = [v.range_m for _, v in bench.recorded["/sensors/laser/fingertip"]]
    assert laser[-1] < laser[0] - 0.02
    # the controller sees the actuators in its segment slots
    assert bench.controller.core.segment_angle_rad[:3] == pytest.approx(
        list(joints.position), abs=0.05
    )


def _broken(path: str, value) -> dict:
    data = copy.deepcopy(CFG)
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    if isinstance(node, list):
        node[int(keys[-1])] = value
    else:
        node[keys[-1]] = value
    return data


@pytest.mark.parametrize(
    ("path", "value", "needle"),
    [
        ("actuators.1.channel", "p7", "actuators[1].channel='p7' must be one of"),
        ("actuators.0.design", "deg3", "actuators[0].design='deg3' must be one of"),
        ("plant.laser_actuator", "deg9", "plant.laser_actuator='deg9' must be one of"),
        ("tick_period_s", 0.5, "tick_period_s=0.5 must be in [1e-05, 0.1] (s)"),
        (
            "valves.default.proportional.max_setpoint_gauge_pa",
            -1.0,
            "valves.p1.proportional.max_setpoint_gauge_pa=-1.0 must be in (0, 300000]",
        ),
    ],
)
def test_invalid_bench_config_names_the_field(path: str, value, needle: str) -> None:
    with pytest.raises(CavityBenchError) as err:
        validate_cavity_bench(_broken(path, value), "cavity_bench.yaml")
    assert needle in str(err.value)


def test_loads_beyond_the_static_table_are_refused() -> None:
    # by the sequence schema (the valves' range, 30 kPa) ...
    doc = {
        "sequences": {
            "s": {"steps": [{"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": 40}]}
        }
    }
    with pytest.raises(SequenceError, match="pressure_kpa=40"):
        parse_sequences(doc, {"p1": 30.0, "p2": 30.0, "p3": 30.0})
    # ... and by the valve, naming its range
    valve = build_cavity("valve_bank", CFG, BuildOptions())
    why = valve.core.write_setpoint("p1", 40e3)
    assert why is not None and "set_pressure_gauge_pa=40000.0 must be in [0, 30000]" in why
