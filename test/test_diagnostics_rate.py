"""Rejected commands on /diagnostics (issue 8): key-values field, value (bounded), allowed and
count, once per burst (at most one status per field per diagnostics period), for every
participant that takes commands: valve bank, HV amplifier, grasp and DEA controllers, fault
injector. Participants stepped directly, simulated time only."""

from __future__ import annotations

import math

import pytest

from soft_gripper_ros.control.sequences import load_sequences
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.sim.config import load_bench_config, model_config
from soft_gripper_ros.sim.participants.base import TickInfo
from soft_gripper_ros.sim.participants.common import (
    DIAGNOSTICS_TOPIC,
    RejectionReporter,
    bounded_echo,
)
from soft_gripper_ros.sim.participants.faults import (
    FAULT_COMMAND_TOPIC,
    FaultInjector,
    fault_targets,
)
from soft_gripper_ros.sim.participants.grasp_controller import COMMAND_TOPIC, GraspController
from soft_gripper_ros.sim.participants.hv_amplifier import HVAmplifier
from soft_gripper_ros.sim.participants.ports import TickInputs
from soft_gripper_ros.sim.participants.valve_bank import ValveBank

TICK_NS = 10_000_000
PERIOD = 20
CFG = load_bench_config()


def _tick(k: int) -> TickInfo:
    return TickInfo(k, k * TICK_NS, TICK_NS if k else 0)


def _rejections(participant, commands: dict[int, list[tuple[str, object]]], ticks: int):
    """(tick, status) of every ``<owner>/rejected`` status the participant published."""
    out = []
    for k in range(ticks):
        for p in participant.step(_tick(k), TickInputs(commands.get(k, []))):
            if p.topic == DIAGNOSTICS_TOPIC:
                out += [(k, s) for s in p.value.status if s.name.endswith("/rejected")]
    return out


def test_reporter_once_per_burst_with_counts() -> None:
    r = RejectionReporter("x", 10)
    assert r.due(0) == []
    for k in range(25):
        r.reject("/a", math.nan, "[0, 1]", "bad")
        if k == 3:
            r.reject("/b", -1.0, "[0, 1]", "bad")
        got = r.due(k)
        if k in (0, 10, 20):
            assert [dict(s.values)["field"] for s in got] == ["/a"]
        elif k == 3:
            assert [dict(s.values)["field"] for s in got] == ["/b"]
        else:
            assert got == []
    # counts: 1 at once, then the 10 of each period
    assert r.pending and r.total == {"/a": 25, "/b": 1}
    last = dict(r.due(30)[0].values)
    assert last == {"field": "/a", "value": "nan", "allowed": "[0, 1]", "count": "4", "total": "25"}
    assert not r.pending


def test_bounded_echo() -> None:
    assert bounded_echo(math.inf) == "inf"
    echo = bounded_echo("x" * 1_000_000)
    assert len(echo) < 100 and echo.endswith("(1000002 characters)")
    assert bounded_echo("a\x00b") == "'a\\x00b'"


def _valves() -> ValveBank:
    return ValveBank(model_config(CFG)["valves"], tuple(CFG["channels"]), PERIOD)


def test_valve_bank_flood_of_bad_setpoints_is_rate_limited() -> None:
    valves = _valves()
    topic = "/valves/p1/set_pressure"
    bad = [math.nan, math.inf, -math.inf, -1.0, 1e9]
    cmds = {k: [(topic, bad[k % len(bad)])] for k in range(1, 51)}
    cmds[7].append(("/valves/p2/set_pressure", math.nan))
    reports = _rejections(valves, cmds, 70)
    p1 = [(k, dict(s.values)) for k, s in reports if dict(s.values)["field"] == topic]
    # first at once, then one per period; the burst's tail (ticks 42-50) at the next period
    assert [k for k, _ in p1] == [1, 21, 41, 61]
    assert [int(v["count"]) for _, v in p1] == [1, 20, 20, 9]
    assert p1[0][1]["value"] == "inf" and p1[0][1]["allowed"] == "[0, 300000] Pa gauge"
    p2 = [k for k, s in reports if dict(s.values)["field"] == "/valves/p2/set_pressure"]
    assert p2 == [7]
    assert len(valves.rejections) == 51  # every rejection still reaches the node's log


def test_hv_amplifier_rejections_carry_allowed_and_count() -> None:
    amp = HVAmplifier({"channels": ["hv"]}, diagnostics_every_ticks=PERIOD)
    cmds = {k: [("/hv/hv/set_voltage", math.nan)] for k in range(1, 31)}
    cmds[1] = [("/hv/hv/control_v", -2.0)]
    reports = _rejections(amp, cmds, 45)
    fields = [(k, dict(s.values)["field"], dict(s.values)["count"]) for k, s in reports]
    assert fields == [
        (1, "/hv/hv/control_v", "1"),
        (2, "/hv/hv/set_voltage", "1"),
        (22, "/hv/hv/set_voltage", "20"),
        (42, "/hv/hv/set_voltage", "8"),  # ticks 2-30: 1 + 20 + 8
    ]
    assert dict(reports[1][1].values)["allowed"] == "[0, 5400] V"
    assert dict(reports[0][1].values)["allowed"] == "[0, 5] V"
    # a state change (the key switch) starts a new burst: the next rejection is reported at once
    amp = HVAmplifier({"channels": ["hv"]}, diagnostics_every_ticks=PERIOD)
    cmds = {1: [("/hv/hv/set_voltage", 3000.0)], 3: [("/hv/arm_command", True)]}
    cmds[4] = [("/hv/hv/set_voltage", math.nan)]
    reports = _rejections(amp, cmds, 8)
    assert [(k, dict(s.values)["value"]) for k, s in reports] == [(1, "3000.0"), (4, "nan")]
    assert "disarmed" in reports[0][1].message and "must be in" in reports[1][1].message


def test_grasp_controller_reports_unknown_oversized_and_nul_commands() -> None:
    ctl = GraspController(
        load_sequences(config_path(CFG["controller"]["sequences"])), channels=CFG["channels"]
    )
    ctl.reporter.period_ticks = PERIOD
    cmds = {
        2: [(COMMAND_TOPIC, "x" * 1_000_000)],
        3: [(COMMAND_TOPIC, "clo\x00se")],
        4: [(COMMAND_TOPIC, "no_such_sequence")],
        5: [(COMMAND_TOPIC, "")],
    }
    reports = _rejections(ctl, cmds, 30)
    assert [k for k, _ in reports] == [2, 22]  # one field: the burst is one more status
    first = dict(reports[0][1].values)
    assert first["field"] == COMMAND_TOPIC and len(first["value"]) < 100
    assert "close" in first["allowed"] and "reset" in first["allowed"]
    assert "256" in first["allowed"]
    assert dict(reports[1][1].values)["count"] == "3"
    assert all(len(s.message) <= 203 for _, s in reports)


def test_dea_controller_reports_rejected_commands() -> None:
    from soft_gripper_ros.control.voltage_steps import VOLTAGE_STEPS
    from soft_gripper_ros.sim.participants.dea_controller import DEAController

    dea_cfg = load_bench_config("dea_bench.yaml")
    ctl = DEAController(
        load_sequences(
            config_path(dea_cfg["controller"]["sequences"]), extensions=(VOLTAGE_STEPS,)
        ),
        diagnostics_every_ticks=PERIOD,
    )
    reports = _rejections(ctl, {1: [(COMMAND_TOPIC, "fly")]}, 5)
    (k, st), *_ = reports
    values = dict(st.values)
    assert (values["field"], values["value"], values["count"]) == (COMMAND_TOPIC, "'fly'", "1")
    assert "voltage_sweep" in values["allowed"]


def test_fault_injector_rejects_bad_commands_on_diagnostics() -> None:
    inj = FaultInjector(targets=fault_targets(CFG), diagnostics_every_ticks=PERIOD)
    cmds = {k: [(FAULT_COMMAND_TOPIC, "valve_stuck target=p9 state=open")] for k in range(1, 12)}
    cmds[1].append((FAULT_COMMAND_TOPIC, "chamber_leak target=f0_s1 area_mm2=nan"))
    reports = _rejections(inj, cmds, 30)
    by_field = {}
    for k, s in reports:
        by_field.setdefault(dict(s.values)["field"], []).append((k, dict(s.values)))
    (k, target), (k2, target2) = by_field["command.target"]
    assert (k, k2) == (1, 21) and target2["count"] == "10"
    assert target["value"] == "'p9'" and target["allowed"] == "{p1, p2, p3, load}"
    ((_, leak),) = by_field["command.area_mm2"]
    assert leak["value"] == "nan" and leak["allowed"] == "(0, 10]"
    assert inj.current.faults == ()


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, -5.0, 1e12])
def test_every_bad_setpoint_kind_is_reported_with_its_range(value) -> None:
    valves = _valves()
    ((k, st),) = _rejections(valves, {1: [("/valves/p3/set_pressure", value)]}, 3)
    values = dict(st.values)
    assert values["value"] == repr(value) and values["allowed"] == "[0, 300000] Pa gauge"
    assert values["count"] == "1" and st.level == 1
