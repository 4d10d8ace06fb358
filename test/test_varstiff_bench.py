"""The variable-stiffness bench (issue 10, 002_355e6b7c7f7f9547.txt) on the in-process lockstep
graph: valve bank + vacuum valve -> plant -> sensors (same tick), controller one tick away."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from soft_gripper_ros.control.sequences import SequenceError, load_sequences, parse_sequences
from soft_gripper_ros.control.varstiff_steps import VARSTIFF_STEPS, AddMassStep
from soft_gripper_ros.devices.vacuum import VacuumChannel, VacuumChannelConfig, VacuumConfigError
from soft_gripper_ros.fields import ConfigError
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.pneumatics import _orifice_kernel
from soft_gripper_ros.models.regulator import ValveDrive, iso6358_flow_kg_s, regulator_openings
from soft_gripper_ros.models.varstiff import VarStiffPlant, VarStiffStatics
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.participants.base import TickInfo
from soft_gripper_ros.sim.participants.grippers import (
    GRIPPERS,
    BuildOptions,
    gripper,
    load_varstiff_bench,
    varstiff_params,
)
from soft_gripper_ros.sim.participants.ports import TickInputs
from soft_gripper_ros.sim.participants.vacuum_valve import (
    VACUUM_DRIVE_TOPIC,
    VacuumSchedule,
    VacuumValve,
)
from soft_gripper_ros.sim.participants.valve_bank import directional_topic, setpoint_topic
from soft_gripper_ros.sim.participants.varstiff_plant import (
    VarStiffRig,
    VarStiffTruth,
    iso6358_flow_scalar_kg_s,
    openings,
    orifice_flow_kg_s,
)

ROOT = Path(__file__).resolve().parents[1]
TICK_NS = 10_000_000
CFG = load_varstiff_bench()
PARAMS = varstiff_params(CFG)


def _tick(k: int) -> TickInfo:
    return TickInfo(k, k * TICK_NS, TICK_NS if k else 0)


# ----------------------------------------------------------------------------- spec, config


def test_varstiff_gripper_spec_and_config() -> None:
    spec = gripper("varstiff")
    assert [r for r, _ in spec.roles] == [
        "valve_bank",
        "vacuum",
        "plant",
        "sensors",
        "shape_view",
        "controller",
    ]
    # the valve bank keeps the E-Gripper's executable name for the E-Gripper
    assert "valve_bank" not in spec.node_names
    assert spec.default_sequences == ("stiffen_and_hold", "load_test_general", "load_test_vs")
    assert CFG["gripper"] == "varstiff" and Path(CFG["model"]).is_file()


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda d: d["controller"].update(cancel_action="drop"), "controller.cancel_action='drop'"),
        (lambda d: d.update(tick_period_s=0), "tick_period_s=0 must be in (0, 1] (s)"),
        (
            lambda d: d["vacuum"]["default"].update(min_setpoint_gauge_pa=-95000.0),
            "vacuum.vac.min_setpoint_gauge_pa=-95000",
        ),
        (lambda d: d.update(colour="red"), "colour='red' is an unknown key"),
    ],
)
def test_invalid_bench_config_names_field_value_range(tmp_path, edit, expected) -> None:
    data = yaml.safe_load((ROOT / "config" / "varstiff_bench.yaml").read_text())
    edit(data)
    path = tmp_path / "varstiff_bench.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as err:
        load_varstiff_bench(str(path))
    assert expected in str(err.value)


# ----------------------------------------------------------------------------- sequences


def test_channels_argument_replaces_the_egripper_channels() -> None:
    seqs = load_sequences(
        ROOT / "config" / "varstiff_sequences.yaml",
        {"pa": 100.0},
        extensions=(VARSTIFF_STEPS,),
        channels=("pa", "vac"),
    )
    assert set(seqs) >= set(GRIPPERS["varstiff"].default_sequences)
    vs = seqs["load_test_vs"].steps
    vacuum = [s for s in vs if type(s).__name__ == "SetPressureStep" and s.channels == ("vac",)]
    assert vacuum[0].pressure_pa == -30e3 and vacuum[0].charge is True
    assert isinstance(seqs["load_test_general"].steps[5], AddMassStep)
    doc = {
        "sequences": {
            "s": {"steps": [{"kind": "set_pressure", "channels": ["pa"], "pressure_kpa": 1}]}
        }
    }
    with pytest.raises(SequenceError, match=r"channels=\['pa'\] must"):
        parse_sequences(doc)  # the E-Gripper's channels by default: unchanged
    assert parse_sequences(doc, channels=("pa",))["s"].steps[0].channels == ("pa",)
    with pytest.raises(SequenceError, match="max_pressure_kpa\\['p1'\\]"):
        parse_sequences(doc, {"p1": 10.0}, channels=("pa",))
    too_high = {
        "sequences": {
            "s": {"steps": [{"kind": "set_pressure", "channels": ["pa"], "pressure_kpa": 101}]}
        }
    }
    with pytest.raises(SequenceError, match=r"pressure_kpa=101 must be in \[0, 100\]"):
        parse_sequences(too_high, {"pa": 100.0}, channels=("pa",))
    with pytest.raises(SequenceError, match="channels"):
        parse_sequences(doc, channels=("pa", "pa"))
    deep = {
        "sequences": {
            "s": {"steps": [{"kind": "set_vacuum", "channels": ["vac"], "vacuum_kpa": -120}]}
        }
    }
    with pytest.raises(SequenceError, match=r"vacuum_kpa=-120 must be in \[-100, 0\] \(kPa\)"):
        parse_sequences(deep, extensions=(VARSTIFF_STEPS,), channels=("vac",))


# ----------------------------------------------------------------------------- devices


def test_vacuum_channel_rejects_keeps_and_vents() -> None:
    dev = VacuumChannel(VacuumChannelConfig.from_dict(CFG["vacuum"]["default"]), "vac")
    assert dev.write_setpoint(-30e3) and dev.setpoint_gauge_pa == -30e3
    for bad in (5e3, -85e3, math.nan, "x", True):
        assert not dev.write_setpoint(bad)
        st = dev.status()
        assert st.level == 1 and "[-80000, 0] Pa gauge" in st.message and repr(bad) in st.message
        assert dev.setpoint_gauge_pa == -30e3  # kept
    assert dev.write_connect(True) and not dev.connected
    assert dev.next_switch_s(0.01) == pytest.approx(3e-3)
    dev.step(3e-3)
    assert dev.connected and dev.status().level == 0
    assert dev.drive().set_pressure_pa < P_ATM_PA
    dev.vent()
    dev.step(0.01)
    assert not dev.connected and dev.setpoint_gauge_pa == 0.0
    with pytest.raises(VacuumConfigError, match="time_constant_s=-1"):
        VacuumChannelConfig.from_dict({"time_constant_s": -1})


def test_vacuum_valve_participant_rejection_switch_segments_and_safe_state() -> None:
    vv = VacuumValve(CFG["vacuum"], ("vac",), 100)
    vv.step(_tick(0), TickInputs())
    out = vv.step(
        _tick(1), TickInputs([(setpoint_topic("vac"), 10e3), (directional_topic("vac"), True)])
    )
    sched = next(p.value for p in out if p.topic == VACUUM_DRIVE_TOPIC)
    assert [round(d, 6) for d, _ in sched.segments] == [0.003, 0.007]  # the solenoid's delay
    assert [seg["vac"].connected for _, seg in sched.segments] == [False, True]
    assert VacuumSchedule.from_array(sched.to_array()) == sched
    diag = next(p.value for p in out if p.topic == "/diagnostics")
    st = diag.status[0]
    assert st.level == 1 and "must be in [-80000, 0]" in st.message
    assert dict(st.values)["field"] == "/valves/vac/set_pressure"
    assert dict(st.values)["value"] == "10000.0"
    assert dict(st.values)["range"] == "[-80000, 0] Pa gauge"
    assert vv.rejections and vv.rejections[0][1] == "/valves/vac/set_pressure"
    vv.on_participants_lost(["varstiff_controller"])
    out = vv.step(_tick(2), TickInputs())
    names = [s.name for s in next(p.value for p in out if p.topic == "/diagnostics").status]
    assert "vacuum_valve/safe_state" in names
    vv.step(_tick(3), TickInputs())
    assert not vv.devices["vac"].connected
    truth = VarStiffTruth({"pa": 1.6e5, "vac": 7.0e4})
    assert VarStiffTruth.from_array(truth.to_array()) == truth


# ----------------------------------------------------------------------------- physics


def test_scalar_flow_laws_equal_the_numpy_ones() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        a, b = rng.uniform(1e4, 5e5, 2)
        if rng.random() < 0.3:
            b = a * (1.0 - rng.uniform(0.0, 2e-3))  # the laminar end
        area, c, crit = rng.uniform(1e-7, 1e-5), rng.uniform(1e-10, 1e-8), rng.uniform(0, 0.6)
        assert orifice_flow_kg_s(a, b, area) == pytest.approx(
            float(_orifice_kernel(np.array([a]), np.array([b]), np.array([area]))[0]), rel=1e-12
        )
        assert iso6358_flow_scalar_kg_s(a, b, c, crit) == pytest.approx(
            float(iso6358_flow_kg_s(a, b, c, crit, 0.999)), rel=1e-12
        )
        band, off = rng.uniform(1e3, 1e4), rng.uniform(0, 1e3)
        np.testing.assert_allclose(openings(a, b, band, off), regulator_openings(a, b, band, off))


@pytest.mark.parametrize("mode", ["general", "variable_stiffness"])
def test_rig_finger_derivatives_equal_the_model(mode: str) -> None:
    """The rig's scalar right-hand side is VarStiffPlant.derivatives with the valves' lines."""
    rig = VarStiffRig(PARAMS.with_mode(mode))
    rig.set_container(True)
    rig.mass_kg, rig.gripped = 0.3, True
    model = VarStiffPlant(PARAMS.with_mode(mode))
    model.set_container(True)
    rig.valve = ValveDrive(
        P_ATM_PA + 6e4, True, P_ATM_PA + 4e5, 1e-9, 1e-9, 0.3, 2e3, 0, 5e-5, 2e-5, 2e-5
    )
    rig.vacuum = VacuumChannel(VacuumChannelConfig(), "vac").drive()
    object.__setattr__(rig.vacuum, "connected", True)
    for y in (
        [P_ATM_PA + 5e4, P_ATM_PA - 3e4, 0.9, 0.3, 0.05, P_ATM_PA + 5.5e4, P_ATM_PA - 3.2e4],
        [P_ATM_PA + 2e4, P_ATM_PA - 1e4, 1.2, -0.4, -0.2, P_ATM_PA + 6e4, P_ATM_PA - 2e4],
    ):
        y = np.array(y)
        line = [y[5] - P_ATM_PA, y[6] - P_ATM_PA, rig.load_moment_nm()]
        np.testing.assert_allclose(
            rig.derivatives(0.0, y)[:5], model.derivatives(0.0, y[:5], line), rtol=1e-9, atol=1e-9
        )


@pytest.mark.parametrize("mode", ["general", "variable_stiffness"])
def test_compiled_rig_step_equals_the_python_step(mode: str) -> None:
    """models/varstiff_kernel.py against rk4_step on VarStiffRig.derivatives (with the lock
    clip and the container's grip and loss): the same arithmetic to round-off (the kernel sums
    the elastic quadrature in index order and takes lambda^-3 as 1 / lambda^3)."""
    rigs = [VarStiffRig(PARAMS.with_mode(mode)) for _ in range(2)]
    channel = VacuumChannel(VacuumChannelConfig(), "vac")
    channel.write_setpoint(-6e4)  # jams the bed (below -jam_onset): the lock carries load
    channel.write_connect(True)
    channel.step(0.1)
    vacuum = channel.drive()
    for rig in rigs:
        rig.set_container(True)
        rig.mass_kg = 0.3
        rig.valve = ValveDrive(
            P_ATM_PA + 6e4, True, P_ATM_PA + 4e5, 1e-9, 1e-9, 0.3, 2e3, 0, 5e-5, 2e-5, 2e-5
        )
        rig.vacuum = vacuum
    compiled, python = rigs
    for dt in (0.5, 0.0037, 0.3):
        compiled.step(dt)
        python.step_python(dt)
        np.testing.assert_allclose(compiled.y, python.y, rtol=1e-10, atol=1e-9)
        assert compiled.t_s == pytest.approx(python.t_s, abs=1e-15)
        assert (compiled.gripped, compiled.dropped) == (python.gripped, python.dropped)
    assert compiled.gripped  # the container was squeezed: the held mass loads the finger
    if mode == "variable_stiffness":
        assert compiled.y[1] - P_ATM_PA < -2e4  # the cavity evacuated: the lock is active
    # opening the valve to atmosphere: the finger opens past the container and loses it
    for rig in rigs:
        rig.valve = ValveDrive(
            P_ATM_PA, False, P_ATM_PA + 4e5, 1e-9, 1e-9, 0.3, 2e3, 0, 5e-5, 2e-5, 2e-5
        )
        rig.vacuum = None
        rig.probe_nm = 0.5
    compiled.step(1.0)
    python.step_python(1.0)
    np.testing.assert_allclose(compiled.y, python.y, rtol=1e-10, atol=1e-9)
    assert (compiled.gripped, compiled.dropped) == (python.gripped, python.dropped)


# ----------------------------------------------------------------------------- bench runs


def _sequences(tmp_path: Path) -> str:
    """The load tests with 20 g every 40 ms and 0.2 s holds (cheap; the committed ones: 10 g
    every 50 ms, 0.3-0.5 s holds)."""
    data = yaml.safe_load((ROOT / "config" / "varstiff_sequences.yaml").read_text())
    for name in ("load_test_general", "load_test_vs"):
        for step in data["sequences"][name]["steps"]:
            if step["kind"] == "add_mass":
                step.update(step_g=20, interval_s=0.04, settle_s=0.1)
            elif step["kind"] == "hold":
                step.update(duration_s=0.2)
    path = tmp_path / "varstiff_sequences.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.fixture(scope="module")
def load_run(tmp_path_factory):
    seq = _sequences(tmp_path_factory.mktemp("vs"))
    bench = GripperBench(
        "varstiff",
        config=load_varstiff_bench(),
        options=BuildOptions(autostart=("load_test_general", "load_test_vs"), sequences_file=seq),
        record_topics=("/valves/vac/set_pressure", "/rig/mass_kg", "/varstiff/load"),
    )
    return bench, bench.run(max_sim_time_s=30.0)


def test_load_test_general_and_variable_stiffness(load_run) -> None:
    bench, result = load_run
    rows = {(r.quantity, r.condition["module_attached"]): r for r in result.results}
    general, vs = rows[("max_load", 0.0)], rows[("max_load", 1.0)]
    assert general.condition == {"pa_kpa": 60.0, "pv_kpa": 0.0, "module_attached": 0.0}
    assert vs.condition == {"pa_kpa": 60.0, "pv_kpa": -30.0, "module_attached": 1.0}
    # in time it slips where the statics say: one 20 g increment of resolution, and at this
    # 0.5 kg/s the finger's lag holds it up to ~5 % longer (the committed 0.2 kg/s: +1.3 %)
    for row, mode, pv in ((general, "general", 0.0), (vs, "variable_stiffness", -30e3)):
        static = VarStiffStatics(PARAMS.with_mode(mode)).max_load_kg(60e3, pv)
        assert static - 0.02 - 1e-9 <= row.value <= 1.05 * static + 0.02
    # ... the general gripper on the calibration point (002 Fig. 20a: 710.9 g, +-10 %) ...
    assert general.value == pytest.approx(0.7109, rel=0.10)
    # ... and the jammed module holds more (002 Fig. 20b; its 1313 g is reported, not fitted)
    assert vs.value > general.value + 0.1
    assert [v for _, v in bench.recorded["/valves/vac/set_pressure"]] == [-30e3, 0.0]
    assert max(v for _, v in bench.recorded["/rig/mass_kg"]) == pytest.approx(vs.value + 0.02)
    last = bench.recorded["/varstiff/load"][-1][1].as_dict()
    assert last["container"] == 0.0 and last["held"] == 0.0
    final = [s for _, s in result.statuses if s.phase.terminal]
    assert [s.outcome.value for s in final] == ["success", "success"]


def test_cancel_vents_both_channels_and_takes_the_mass_off() -> None:
    bench = GripperBench(
        "varstiff", config=load_varstiff_bench(), options=BuildOptions(autostart=("load_test_vs",))
    )
    bench.run(until=lambda b: b.tick_index * 0.01 >= 1.8)  # jammed, mass being added
    plant = bench.role("plant")
    assert plant.rig.mass_kg > 0.0 and plant.last_outputs["cavity_pressure_pa"] < -25e3
    bench.controller.core.on_command("cancel")
    for _ in range(60):
        bench.step()
    out = plant.last_outputs
    assert abs(out["actuator_pressure_pa"]) < 2e3 and abs(out["cavity_pressure_pa"]) < 2e3
    assert plant.rig.mass_kg == 0.0 and plant.rig.probe_nm == 0.0
    assert bench.controller.core.sequencer.status.outcome.value == "canceled"
