"""Fault injection (issue 8): validated specs, the /bench/fault grammar, the injector's schedule
and diagnostics, what each device/plant shows, the controllers' detection, seeds, and a bench
without the injector unchanged. In-process graph, simulated time only."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.control.sequences import load_sequences
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.egripper import CHAMBER_NAMES, EGripperPlant
from soft_gripper_ros.paths import config_path
from soft_gripper_ros.sim.config import load_bench_config, model_config, plant_params
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.base import TickInfo
from soft_gripper_ros.sim.participants.bench_sensors import BenchSensors, pressure_topic
from soft_gripper_ros.sim.participants.egripper_plant import (
    TRUTH_TOPIC,
    EGripperPlantParticipant,
    PlantTruth,
)
from soft_gripper_ros.sim.participants.faults import (
    FAULT_COMMAND_TOPIC,
    FAULTS_TOPIC,
    Clear,
    Fault,
    FaultInjector,
    FaultSet,
    FaultSpecError,
    build_fault_injector,
    fault_targets,
    parse_command,
)
from soft_gripper_ros.sim.participants.grasp_controller import STATUS_TOPIC, GraspController
from soft_gripper_ros.sim.participants.hv_amplifier import STATE_TOPIC, HVAmplifier
from soft_gripper_ros.sim.participants.ports import PortKind, TickInputs
from soft_gripper_ros.sim.participants.valve_bank import ValveBank

TICK_NS = 10_000_000
"""The tick of these tests (written in ticks of 10 ms; the fault mechanics do not depend on it)."""


def _at_test_tick(cfg: dict) -> dict:
    """The bench config with its tick, state period and instrument rates at the tests' tick."""
    sensors = {
        k: ({**v, "rate_hz": 1e9 / TICK_NS} if isinstance(v, dict) and "rate_hz" in v else v)
        for k, v in cfg["sensors"].items()
    }
    plant = {**cfg["plant"], "state_period_s": TICK_NS * 1e-9}
    controller = {**cfg["controller"], "supervision": {}}  # the defaults: 5 samples of 100 Hz
    return {
        **cfg,
        "tick_period_s": TICK_NS * 1e-9,
        "sensors": sensors,
        "plant": plant,
        "controller": controller,
    }


CFG = _at_test_tick(load_bench_config())
CHANNELS = tuple(CFG["channels"])
TARGETS = fault_targets(CFG)


def _tick(k: int) -> TickInfo:
    return TickInfo(k, k * TICK_NS, TICK_NS if k else 0)


def _hardware(faults=(), injector: bool = True, seed: int = 0, fault_period_s=None):
    """Injector (optional) + valve bank + plant + sensors of the E-Gripper bench."""
    cfg = {**CFG, "faults": list(faults), "fault_seed": seed}
    if fault_period_s is not None:
        cfg["fault_period_s"] = fault_period_s
    parts = []
    if injector:
        parts.append(build_fault_injector(cfg))
    parts += [
        ValveBank(model_config(cfg)["valves"], CHANNELS, 100, fault_input=injector),
        EGripperPlantParticipant(plant_params(cfg), cfg["chamber_channels"], fault_input=injector),
        BenchSensors(dict(cfg["sensors"]), CHANNELS, 100, fault_input=injector),
    ]
    return parts


def _recording_graph(parts, names=None):
    graph = Graph(parts, TICK_NS, names)
    rec: dict[str, list] = {}

    def observe(tick, name, outs):
        for o in outs:
            rec.setdefault(o.topic, []).append((tick.index, o.value))

    graph.observers.append(observe)
    return graph, rec


def _charge(graph, channels=("p1",), kpa=100.0):
    for ch in channels:
        graph.inject(f"/valves/{ch}/set_pressure", kpa * 1e3)
        graph.inject(f"/valves/{ch}/directional", True)


def _gauge_kpa(plant, chamber: str) -> float:
    p = plant.last_outputs.chamber_pressure_pa[CHAMBER_NAMES.index(chamber)]
    return (p - P_ATM_PA) / 1e3


# --------------------------------------------------------------------------- specs, grammar


@pytest.mark.parametrize(
    ("spec", "path", "allowed"),
    [
        ({"kind": "valve_jammed", "target": "p1"}, "faults[0].kind", "valve_stuck"),
        ({"kind": "valve_stuck", "target": "p9", "params": {"state": "open"}}, "faults[0].target",
         "p1, p2, p3, load"),
        ({"kind": "valve_stuck", "target": "p1", "params": {"state": "half"}},
         "faults[0].params.state", "'open', 'closed'"),
        ({"kind": "valve_stuck", "target": "p1"}, "faults[0].params.state", "'open', 'closed'"),
        ({"kind": "chamber_leak", "target": "f0_s1", "params": {"area_mm2": 0.0}},
         "faults[0].params.area_mm2", "(0, 10]"),
        ({"kind": "chamber_leak", "target": "f0_s1", "params": {"area_mm2": math.nan}},
         "faults[0].params.area_mm2", "(0, 10]"),
        ({"kind": "pressure_bias", "target": "p1", "params": {"bias_kpa": 1e3}},
         "faults[0].params.bias_kpa", "[-100, 100]"),
        ({"kind": "pressure_bias", "target": "p1", "params": {"bias_kpa": 1, "gain": 2}},
         "faults[0].params.gain", "bias_kpa"),
        ({"kind": "laser_out_of_range", "target": "fingertip", "start_s": -1.0},
         "faults[0].start_s", "[0, inf)"),
        ({"kind": "laser_out_of_range", "target": "fingertip", "duration_s": 0.0},
         "faults[0].duration_s", "(0, inf)"),
        ({"kind": "laser_out_of_range", "target": "fingertip", "start_s": [2.0, 1.0]},
         "faults[0].start_s", "[lo, hi]"),
        ({"kind": "laser_out_of_range", "target": "fingertip", "when": 1}, "faults[0].when",
         "kind, target"),
    ],
)  # fmt: skip
def test_invalid_fault_specs_are_rejected_naming_field_value_range(spec, path, allowed) -> None:
    with pytest.raises(FaultSpecError) as info:
        FaultInjector([spec], targets=TARGETS)
    err = info.value
    assert err.path == path
    assert allowed in err.allowed or allowed in str(err)
    assert path in str(err)


def test_command_grammar_round_trips_and_rejects_with_allowed() -> None:
    f = parse_command("valve_stuck target=p1 state=open for=2.0", 1.5, TARGETS)
    assert f == Fault("valve_stuck", "p1", 1.5, 2.0, (("state", "open"),))
    assert f.end_s == 3.5
    assert parse_command(f.command(), 0.0, TARGETS) == f  # the command re-creates the fault
    assert parse_command("clear all", 0.0) == Clear()
    assert parse_command("clear chamber_leak target=f0_s1", 0.0) == Clear("chamber_leak", "f0_s1")
    assert parse_command("pressure_dropout target=p2 at=0.5", 1.0).start_s == 1.0  # past: now
    bad = {
        "": ("command", "clear"),
        "valve_stuck target=p1 state=ajar": ("command.state", "'open', 'closed'"),
        "valve_stuck target=p7 state=open": ("command.target", "p1, p2, p3, load"),
        "chamber_leak target=f0_s1 area_mm2=inf": ("command.area_mm2", "(0, 10]"),
        "chamber_leak target=f0_s1": ("command.area_mm2", "(0, 10]"),
        "supply_drop target=all pressure_kpa=-3": ("command.pressure_kpa", "[0, 1000]"),
        "x" * 300: ("command", "at most 256"),
        "clear\x00 all": ("command", "printable"),
        "valve_stuck p1": ("command", "key=value"),
    }
    for text, (path, allowed) in bad.items():
        with pytest.raises(FaultSpecError) as info:
            parse_command(text, 0.0, TARGETS)
        assert info.value.path == path, text
        assert allowed in info.value.allowed, (text, info.value.allowed)


def test_fault_set_crosses_a_process_as_a_labelled_array() -> None:
    fs = FaultSet(
        (
            Fault("chamber_leak", "f0_s1", 0.25, None, (("area_mm2", 0.5),), 7),
            Fault("pressure_dropout", "p2", 1.0, 0.5, (("mode", "nan"), ("probability", 0.3)), 9),
            Fault("valve_stuck", "p1", 0.0, 2.0, (("state", "closed"),), 11),
        )
    )
    array = fs.to_array()
    assert all("," not in n for n in array.names)  # labels are comma-joined on the wire
    assert FaultSet.from_array(array) == fs
    assert FaultSet.from_array(FaultSet().to_array()) == FaultSet()
    # through the ROS codec and CDR (what a device in another process decodes)
    from rclpy.serialization import deserialize_message, serialize_message

    from soft_gripper_ros.nodes.codecs import CODECS

    codec = CODECS[PortKind.ARRAY]
    msg = deserialize_message(serialize_message(codec.encode(fs)), codec.msg_type)
    assert FaultSet.from_array(codec.decode(msg)) == fs


# --------------------------------------------------------------------------- injector


def _run_injector(inj: FaultInjector, ticks: int, commands=None):
    diags = []
    sets = []
    for k in range(ticks):
        vals = [(FAULT_COMMAND_TOPIC, c) for c in (commands or {}).get(k, [])]
        for p in inj.step(_tick(k), TickInputs(vals)):
            (sets if p.topic == FAULTS_TOPIC else diags).append((k, p.value))
    return sets, diags


def test_injector_schedules_by_simulated_time_and_names_every_fault_on_diagnostics() -> None:
    inj = FaultInjector(
        [
            {"kind": "valve_stuck", "target": "p1", "start_s": 0.2, "duration_s": 0.3,
             "params": {"state": "closed"}},
            {"kind": "pressure_bias", "target": "p2", "start_s": 0.1, "params": {"bias_kpa": 5}},
        ],
        targets=TARGETS,
    )  # fmt: skip
    sets, diags = _run_injector(inj, 80, {40: ["clear pressure_bias target=p2"]})
    # one tick ahead, on change: the set published at tick k is what the devices show from k+1
    assert [k for k, _ in sets] == [0, 9, 19, 40, 49]
    published = dict(sets)
    active = {}
    for k in range(1, 80):
        last = max(j for j in published if j < k)
        active[k] = {f.key for f in published[last].faults}
    assert active[9] == set() and active[10] == {("pressure_bias", "p2")}  # start_s 0.1
    assert active[20] == {("pressure_bias", "p2"), ("valve_stuck", "p1")}  # start_s 0.2
    assert active[41] == {("valve_stuck", "p1")}  # the command came at tick 40
    assert active[49] == {("valve_stuck", "p1")} and active[50] == set()  # ends at 0.5 s
    assert len(_run_injector(FaultInjector([], targets=TARGETS), 250)[0]) == 3  # once a period
    by_tick = dict(diags)
    start = {s.name: s for s in by_tick[19].status}  # named with the set it announces
    st = start["fault_injector/valve_stuck/p1"]
    values = dict(st.values)
    assert st.level == 1 and "valve_stuck" in st.message
    assert values["kind"] == "valve_stuck" and values["target"] == "p1"
    assert values["params"] == "state=closed" and values["since_s"] == "0.2"
    assert values["until_s"] == "0.5" and values["device"] == "valve_bank"
    ended = {s.name: s for s in by_tick[49].status}
    assert ended["fault_injector/valve_stuck/p1"].level == 0
    assert "ended" in ended["fault_injector/valve_stuck/p1"].message
    cleared = {s.name: s for s in by_tick[40].status}
    assert "cleared" in cleared["fault_injector/pressure_bias/p2"].message
    # no fault, no change: no diagnostics
    assert all(k in (9, 19, 40, 49) for k, _ in diags)


def test_same_seed_same_faults_other_seed_other_draws() -> None:
    spec = [{"kind": "pressure_dropout", "target": "p1", "start_s": [0.1, 0.9],
             "params": {"probability": 0.5}}]  # fmt: skip
    a = FaultInjector(spec, seed=4, targets=TARGETS)
    b = FaultInjector(spec, seed=4, targets=TARGETS)
    c = FaultInjector(spec, seed=5, targets=TARGETS)
    assert _run_injector(a, 100) == _run_injector(b, 100)
    _run_injector(c, 100)
    assert a.history == b.history and a.history != c.history
    (fa,) = a.current.faults
    (fc,) = c.current.faults
    assert 0.1 <= fa.start_s <= 0.9 and fa.start_s != fc.start_s and fa.seed != fc.seed


def test_fault_injection_switch_and_builder() -> None:
    from soft_gripper_ros.sim.participants.faults import fault_injection_enabled

    assert fault_injection_enabled({}) and not fault_injection_enabled({"fault_injection": False})
    with pytest.raises(FaultSpecError, match="fault_injection='yes' must be true or false"):
        fault_injection_enabled({"fault_injection": "yes"})
    inj = build_fault_injector({**CFG, "fault_seed": 3, "faults": [
        {"kind": "pressure_bias", "target": "p1", "params": {"bias_kpa": 1}}]})  # fmt: skip
    assert inj.targets["valve"] == CHANNELS and inj.targets["chamber"] == CHAMBER_NAMES
    with pytest.raises(FaultSpecError, match=r"faults\[0\]\.target='p7'"):
        build_fault_injector({**CFG, "faults": [{"kind": "pressure_bias", "target": "p7"}]})


def test_clear_service_queues_clear_all() -> None:
    inj = FaultInjector(targets=TARGETS)
    reply = inj.call_service("/bench/clear_faults", None)
    assert reply.success and reply.inject == ((FAULT_COMMAND_TOPIC, "clear all"),)


# --------------------------------------------------------------------------- devices and plant


def test_stuck_valve_ignores_commands() -> None:
    parts = _hardware([{"kind": "valve_stuck", "target": "p1", "start_s": 0.0,
                        "params": {"state": "closed"}}])  # fmt: skip
    graph, _ = _recording_graph(parts)
    plant = parts[2]
    graph.step()
    _charge(graph, ("p1", "p2"))
    for _ in range(40):
        graph.step()
    assert abs(_gauge_kpa(plant, "f0_s1")) < 0.5  # blocked: commanded 100 kPa, nothing flows
    assert _gauge_kpa(plant, "f0_s2") > 95.0  # the healthy channel filled
    st = parts[1].core.channels["p1"].status()
    assert st.values["stuck"] == "closed" and st.values["setpoint_gauge_pa"] == "100000.0"

    parts = _hardware([{"kind": "valve_stuck", "target": "p1", "start_s": 0.2,
                        "params": {"state": "open"}}])  # fmt: skip
    graph, _ = _recording_graph(parts)
    plant = parts[2]
    for _ in range(60):  # commanded: nothing (vented, 0 Pa); stuck open from 0.2 s
        graph.step()
    supply_kpa = parts[1].core.channels["p1"].params.proportional.supply_pressure_gauge_pa / 1e3
    assert _gauge_kpa(plant, "f0_s1") > 0.25 * supply_kpa  # rising towards the supply
    assert abs(_gauge_kpa(plant, "f0_s2")) < 0.5


def test_supply_drop_caps_the_pressure() -> None:
    parts = _hardware([{"kind": "supply_drop", "target": "all", "start_s": 0.0,
                        "params": {"pressure_kpa": 30}}])  # fmt: skip
    graph, _ = _recording_graph(parts)
    graph.step()
    _charge(graph, ("p1",), 100.0)
    for _ in range(60):
        graph.step()
    assert _gauge_kpa(parts[2], "f0_s1") == pytest.approx(30.0, abs=1.5)


def test_chamber_leak_pressure_decays() -> None:
    # charge the tips to 100 kPa, then block their valve (stuck closed) and open a leak on
    # f0's tip at 0.5 s: f0_s3 decays to atmosphere, f1_s3 on the same blocked line holds
    parts = _hardware(
        [
            {"kind": "valve_stuck", "target": "p3", "start_s": 0.5, "params": {"state": "closed"}},
            {"kind": "chamber_leak", "target": "f0_s3", "start_s": 0.5,
             "params": {"area_mm2": 0.2}},
        ]
    )  # fmt: skip
    graph, _ = _recording_graph(parts)
    plant = parts[2]
    graph.step()
    _charge(graph, ("p3",), 100.0)
    for _ in range(50):
        graph.step()
    before = _gauge_kpa(plant, "f0_s3")
    assert before > 95.0
    trace = []
    for _ in range(30):
        graph.step()
        trace.append(_gauge_kpa(plant, "f0_s3"))
    assert np.all(np.diff(trace) < 0.0)  # monotone decay
    assert trace[-1] < 0.5 * before
    assert _gauge_kpa(plant, "f1_s3") > 95.0
    area = plant.core.plant.leak_area_m2
    assert area[CHAMBER_NAMES.index("f0_s3")] == pytest.approx(0.2e-6) and area.sum() == area.max()


def test_leak_compiled_kernel_equals_numpy_reference() -> None:
    params = plant_params(CFG)
    compiled = EGripperPlant(params)
    reference = EGripperPlant(params, compiled=False)
    leak = np.zeros(len(CHAMBER_NAMES))
    leak[CHAMBER_NAMES.index("f1_s2")] = 0.8e-6
    leak[CHAMBER_NAMES.index("load_cylinder")] = 0.3e-6
    x0 = compiled.state()
    x0[:10] = P_ATM_PA + 80e3
    for plant in (compiled, reference):
        plant.set_state(x0)
        plant.set_leak_area_m2(leak)
    for _ in range(5):
        compiled.step(0.01)
        reference.step(0.01)
    a, b = compiled.state(), reference.state()
    assert np.allclose(a, b, rtol=1e-10, atol=1e-6)
    assert np.all(a[:10][leak > 0] < x0[:10][leak > 0] - 1e3)  # both leaked
    with pytest.raises(ValueError, match="inlet area"):
        compiled.set_leak_area_m2(np.full(len(CHAMBER_NAMES), 1.0))


def _truth(p_gauge_pa: float = 50e3) -> PlantTruth:
    return PlantTruth(
        {ch: P_ATM_PA + p_gauge_pa for ch in CHANNELS},
        (0.1, 0.0, 0.15),
        (0.0, 0.0, 0.08),
        0.0,
    )


def _sensors_run(faults: FaultSet | None, ticks: int = 30, seed: int = 1):
    cfg = dict(CFG["sensors"], seed=seed)
    sensors = BenchSensors(cfg, CHANNELS, 10, fault_input=faults is not None)
    out = []
    for k in range(ticks):
        vals = [(TRUTH_TOPIC, _truth())]
        if faults is not None:
            vals.insert(0, (FAULTS_TOPIC, faults if k >= 5 else FaultSet()))
        out.append(sensors.step(_tick(k), TickInputs(sorted(vals, key=lambda v: v[0]))))
    return out


def _of(outs, topic):
    return [(k, p.value) for k, ps in enumerate(outs) for p in ps if p.topic == topic]


def test_pressure_dropout_bias_and_laser_out_of_range() -> None:
    clean = _sensors_run(None)
    faults = FaultSet(
        (
            Fault("laser_out_of_range", "fingertip", 0.05, None, (("side", "far"),)),
            Fault("laser_out_of_range", "object", 0.05, None, (("side", "near"),)),
            Fault("pressure_bias", "p2", 0.05, None, (("bias_kpa", 7.5),)),
            Fault("pressure_dropout", "p1", 0.05, None, (("mode", "silent"), ("probability", 1.0))),
            Fault("pressure_dropout", "p3", 0.05, None, (("mode", "nan"), ("probability", 1.0))),
        )
    )
    faulty = _sensors_run(faults)
    topic = pressure_topic("p1")
    assert [k for k, _ in _of(faulty, topic)] == [k for k, _ in _of(clean, topic) if k < 5]
    p3 = dict(_of(faulty, pressure_topic("p3")))
    assert all(math.isnan(v.pressure_pa) and math.isnan(v.variance_pa2) for k, v in p3.items()
               if k >= 5)  # fmt: skip
    p2c, p2f = dict(_of(clean, pressure_topic("p2"))), dict(_of(faulty, pressure_topic("p2")))
    for k in range(5, 30):  # the noise stream is untouched: exactly the bias apart
        assert p2f[k].pressure_pa - p2c[k].pressure_pa == pytest.approx(7500.0, abs=1e-6)
    assert p2f[2] == p2c[2]
    tip = dict(_of(faulty, "/sensors/laser/fingertip"))
    obj = dict(_of(faulty, "/sensors/laser/object"))
    assert tip[10].range_m == math.inf and obj[10].range_m == -math.inf
    assert math.isfinite(tip[3].range_m)
    diag = dict(_of(faulty, "/diagnostics"))
    names = {s.name: s for s in diag[5].status}
    assert names["bench_sensors/pressure/p1"].level == 1
    assert "no signal" in names["bench_sensors/pressure/p1"].message
    assert names["bench_sensors/laser/fingertip"].level == 1


def test_probabilistic_dropout_is_reproducible_by_seed() -> None:
    def dropped(seed: int) -> list[int]:
        f = Fault("pressure_dropout", "p1", 0.0, None, (("mode", "silent"), ("probability", 0.5)),
                  seed)  # fmt: skip
        outs = _sensors_run(FaultSet((f,)), ticks=60)
        got = {k for k, _ in _of(outs, pressure_topic("p1"))}
        return [k for k in range(5, 60) if k not in got]

    a, b, c = dropped(3), dropped(3), dropped(4)
    assert a == b and a != c and 10 < len(a) < 45


def _amplifier(faults_at: dict[int, FaultSet], ticks: int, arm_at=(1,)):
    amp = HVAmplifier({"channels": ["hv"], "overcurrent_trip_s": 0.2}, fault_input=True)
    outs = []
    current = FaultSet()
    for k in range(ticks):
        current = faults_at.get(k, current)
        vals = [(FAULTS_TOPIC, current)]
        if k in arm_at:
            vals.append(("/hv/arm_command", True))
        if k == 2:
            vals.append(("/hv/hv/set_voltage", 3000.0))
        outs.append(amp.step(_tick(k), TickInputs(vals)))
    return amp, outs


def test_hv_breakdown_and_overcurrent_trip_the_amplifier() -> None:
    arc = FaultSet((Fault("hv_breakdown", "hv", 0.3, None),))
    amp, outs = _amplifier({30: arc}, 40)
    volts = dict(_of(outs, "/hv/hv/voltage"))
    assert volts[29] > 2000.0 and volts[31] == 0.0
    assert amp.channels["hv"].tripped and "breakdown" in amp.channels["hv"].trip_reason
    state = dict(_of(outs, STATE_TOPIC))
    assert state[30].as_dict()["tripped.hv"] == 1.0
    diag = dict(_of(outs, "/diagnostics"))
    st = next(s for s in diag[30].status if s.name == "hv_amplifier/hv")
    assert st.level == 2 and "breakdown" in st.message
    # while the arc lasts, re-arming trips again
    amp2, outs2 = _amplifier({30: arc}, 40, arm_at=(1, 35))
    assert amp2.channels["hv"].tripped

    short = FaultSet((Fault("hv_overcurrent", "hv", 0.3, None, (("conductance_us", 10.0),)),))
    amp, outs = _amplifier({30: short}, 70)
    trip = [k for k, v in _of(outs, STATE_TOPIC) if v.as_dict()["tripped.hv"] == 1.0]
    assert trip and 30 + 19 <= trip[0] <= 30 + 22  # overcurrent_trip_s = 0.2 s of current limit
    assert "over-current" in amp.channels["hv"].trip_reason


# --------------------------------------------------------------------------- controllers


def _controlled(faults, autostart=("close",), supervision=None):
    parts = _hardware(faults)
    ctl = GraspController(
        load_sequences(config_path(CFG["controller"]["sequences"])),
        "hold",
        autostart,
        0.5,
        True,
        CHANNELS,
        supervision={"rise_time_s": 0.3} if supervision is None else supervision,
    )
    graph, rec = _recording_graph([*parts, ctl])
    return graph, rec, ctl


def _run_until_fault(graph, ctl, max_ticks: int) -> int:
    for _ in range(max_ticks):
        graph.step()
        if ctl.fault_cause:
            graph.step()  # the vent commands reach the valves
            return graph.tick_index
    raise AssertionError("the controller did not detect the fault")


def test_controller_aborts_on_no_pressure_rise_and_vents() -> None:
    graph, rec, ctl = _controlled(
        [{"kind": "valve_stuck", "target": "p2", "start_s": 0.0, "params": {"state": "closed"}}]
    )
    k = _run_until_fault(graph, ctl, 120)
    assert k < 80  # ramp 0.33 s + rise_time_s 0.3 s + one period
    assert ctl.fault_cause.startswith("no pressure rise on p2")
    failed = [v for _, v in rec[STATUS_TOPIC] if v.level == 2]
    assert failed and "bench fault: no pressure rise on p2" in failed[0].message
    assert dict(failed[0].values)["outcome"] == "error"
    # safe state: every channel's last command is 0 Pa, vent
    for ch in CHANNELS:
        assert rec[f"/valves/{ch}/set_pressure"][-1][1] == 0.0
        assert rec[f"/valves/{ch}/directional"][-1][1] is False
    # latched: a new sequence is refused until 'reset'
    graph.inject("/grasp/command", "close")
    graph.step()
    graph.step()
    refused = rec[STATUS_TOPIC][-1][1]
    assert dict(refused.values)["outcome"] == "rejected" and "latched" in refused.message
    graph.inject("/grasp/command", "reset")
    graph.step()
    graph.step()
    assert ctl.fault_cause == ""
    # the reset starts the checks afresh: the vented channels raise nothing, and the status
    # heartbeat no longer repeats the cleared fault
    for _ in range(60):
        graph.step()
    assert ctl.fault_cause == ""
    last = rec[STATUS_TOPIC][-1][1]
    assert last.level == 0 and last.message.startswith("reset: bench fault cleared"), last


def test_controller_aborts_on_a_lost_sensor_and_a_supply_drop() -> None:
    graph, rec, ctl = _controlled(
        [{"kind": "pressure_dropout", "target": "p1", "start_s": 0.2, "params": {"mode": "nan"}}]
    )
    k = _run_until_fault(graph, ctl, 60)
    assert ctl.fault_cause.startswith("lost sensor /sensors/pressure/p1")
    assert 20 + 5 <= k <= 20 + 9  # sensor_timeout_s = 0.05 s = 5 periods, one tick of latency
    graph, rec, ctl = _controlled(
        [{"kind": "supply_drop", "target": "all", "start_s": 0.0,
          "params": {"pressure_kpa": 30}}]
    )  # fmt: skip
    _run_until_fault(graph, ctl, 120)
    assert ctl.fault_cause.startswith("no pressure rise on p")
    measured_kpa = float(ctl.fault_cause.split(": ")[1].split(" kPa")[0])
    assert measured_kpa <= 30.5  # capped by the dropped supply


def test_supervision_follows_a_users_valve_commands() -> None:
    """A user charging valves by hand (the controller idle) is what the valves were told, not a
    bench fault; a setpoint the valve rejects changes nothing; and a stuck valve under a user's
    command is still found, against that command."""
    from soft_gripper_ros.devices.valves import load_valve_channels

    limits = {
        ch: p.proportional.max_setpoint_gauge_pa
        for ch, p in load_valve_channels(model_config(CFG)["valves"], CHANNELS).items()
    }

    def idle(faults=()):
        parts = _hardware(faults)
        ctl = GraspController(
            load_sequences(config_path(CFG["controller"]["sequences"])), "hold", (), 0.5,
            False, CHANNELS, supervision={"rise_time_s": 0.3}, valve_max_setpoint_pa=limits,
        )  # fmt: skip
        graph, rec = _recording_graph([*parts, ctl])
        return graph, ctl, parts[2]

    graph, ctl, plant = idle()
    graph.step()
    _charge(graph, ("p1", "p3"), 80.0)
    graph.inject("/valves/p2/set_pressure", 10 * limits["p2"])  # rejected by the valve
    graph.inject("/valves/p2/directional", True)
    for _ in range(100):  # 2 s: the supervision's 0.3 s several times over
        graph.step()
    assert ctl.fault_cause == ""
    assert _gauge_kpa(plant, "f0_s1") > 70.0  # charged, as the user asked
    assert _gauge_kpa(plant, "f0_s2") < 1.0  # the valve refused 10x its range: nothing charged
    graph.inject("/valves/p1/set_pressure", 0.0)  # and back
    for _ in range(50):
        graph.step()
    assert ctl.fault_cause == ""

    graph, ctl, _ = idle(
        [{"kind": "valve_stuck", "target": "p3", "start_s": 0.0, "params": {"state": "closed"}}]
    )
    graph.step()
    _charge(graph, ("p3",), 80.0)
    _run_until_fault(graph, ctl, 60)
    assert ctl.fault_cause.startswith("no pressure rise on p3"), ctl.fault_cause
    assert "80.0 kPa commanded" in ctl.fault_cause


def test_dea_controller_aborts_on_a_tripped_amplifier() -> None:
    from soft_gripper_ros.sim.participants.grippers import BuildOptions, build_bench, gripper

    cfg = load_bench_config("dea_bench.yaml")
    cfg["gripper"] = "dea"
    cfg["faults"] = [{"kind": "hv_breakdown", "target": "hv", "start_s": 0.8}]
    spec = gripper("dea")
    parts = build_bench(cfg, BuildOptions(autostart=("close",)))
    parts[0] = HVAmplifier(cfg["amplifier"], ("f0", "f1", "f2"), 100, fault_input=True)
    graph, rec = _recording_graph(
        [build_fault_injector(cfg), *parts], ["fault_injector", *spec.node_names]
    )
    ctl = parts[-1]
    for _ in range(95):  # close: arm, ramp to 5.4 kV (0.5 s), hold 1 s; the arc at 0.8 s
        graph.step()
    assert "HV amplifier tripped" in ctl.fault_cause
    failed = [v for _, v in rec[STATUS_TOPIC] if v.level == 2]
    assert failed and "tripped on channel(s) ['hv']" in failed[0].message
    st = ctl.core.sequencer.status
    assert (st.sequence, st.phase.value, st.outcome.value) == ("close", "failed", "error")
    assert rec["/hv/hv/set_voltage"][-1][1] == 0.0  # every drive to 0 (the safe state)
    assert rec["/hv/hv/voltage"][-1][1] == 0.0


# --------------------------------------------------------------------------- unchanged without


def test_a_bench_without_faults_is_unchanged_bit_for_bit() -> None:
    """Without an injector the devices declare no fault input; with an idle one (no faults)
    every published value of the hardware is identical to a bench without it."""
    plain = _hardware(injector=False)
    assert all(FAULTS_TOPIC not in {s.topic for s in p.inputs()} for p in plain)
    idle = _hardware(injector=True)
    runs = []
    for parts in (plain, idle):
        graph, rec = _recording_graph(parts)
        graph.step()
        _charge(graph, ("p1", "p3"), 80.0)
        for k in range(40):
            if k == 20:
                graph.inject("/valves/p1/directional", False)
            graph.step()
        runs.append({t: v for t, v in rec.items() if t != FAULTS_TOPIC})
    assert runs[0].keys() == runs[1].keys()
    for topic in runs[0]:
        assert runs[0][topic] == runs[1][topic], topic


def test_applied_fault_commands_are_republished_and_a_replay_reproduces_them() -> None:
    """A user's /bench/fault command is republished at the tick it is applied from (what the
    bag records); replaying those records into a fresh bench gives the same pressures."""
    from soft_gripper_ros.sim.participants.ports import PortSpec
    from soft_gripper_ros.sim.participants.replay import Replay

    def run(replay_records=None):
        parts = _hardware()
        if replay_records is not None:
            port = PortSpec(FAULT_COMMAND_TOPIC, PortKind.TEXT, every_ticks=0)
            parts.append(Replay(replay_records, [port]))
        graph, rec = _recording_graph(parts)
        graph.step()
        _charge(graph, ("p1", "p2"))
        applied = []
        for k in range(1, 60):
            if replay_records is None and k in (1, 25):
                graph.inject(
                    FAULT_COMMAND_TOPIC,
                    "valve_stuck target=p1 state=closed" if k == 1 else "clear all",
                )
                graph.inject(FAULT_COMMAND_TOPIC, "valve_stuck target=p1 state=sideways")
            graph.step()
            for v in graph.last_external.get(FAULT_COMMAND_TOPIC, []):
                applied.append((graph.tick_index * TICK_NS, FAULT_COMMAND_TOPIC, v))
        pressures = [v.values for _, v in rec["/egripper/chamber_pressure"]]
        return applied, pressures, parts[0]

    applied, original, inj = run()
    assert [(t // TICK_NS, v) for t, _, v in applied] == [
        (1, "valve_stuck target=p1 state=closed"),  # republished at the next tick
        (1, "valve_stuck target=p1 state=sideways"),  # invalid: recorded, rejected when applied
        (25, "clear all"),
        (25, "valve_stuck target=p1 state=sideways"),
    ]
    # taken by the injector at its first step after the republication (every tick with
    # fault_period_s = one tick; config/bench.yaml's 0.1 s: every 10th), shown from the tick
    # after that
    n = inj.step_every_ticks

    def shown_s(k: int) -> float:
        return round((-(-(k + 1) // n) * n + 1) * TICK_NS * 1e-9, 6)

    assert [(round(t, 6), what) for t, what, _ in inj.history] == [
        (shown_s(1), "start"),
        (shown_s(25), "clear"),
    ]
    assert inj.reporter.total == {"command.state": 2}
    i = CHAMBER_NAMES.index("f0_s1")
    k_start, k_clear = (round(shown_s(k) / (TICK_NS * 1e-9)) for k in (1, 25))
    blocked = abs(original[k_clear - 2][i] - original[k_start + 1][i])
    assert blocked < 300.0  # blocked from k_start to k_clear
    assert (
        original[k_clear + 18][i] > original[k_clear - 1][i] + 5e3
    )  # filling again after 'clear all'
    _, replayed, inj2 = run(applied)
    assert inj2.history == inj.history
    assert replayed == original


def test_controller_names_a_silent_clock_at_once() -> None:
    """Loss of /clock (the hosts' clock watchdog calls ``on_participants_lost(["sim_clock"])``):
    with no tick coming there is no next step, so the controller's FAILED/error status is
    returned for publication at once, naming the silent clock."""
    graph, rec, ctl = _controlled([])
    for _ in range(20):
        graph.step()
    (pub,) = ctl.on_participants_lost(["sim_clock"])
    assert pub.topic == STATUS_TOPIC and pub.value.level == 2
    assert "sim_clock silent" in pub.value.message
    assert dict(pub.value.values)["outcome"] == "error"


def test_an_injector_stepping_every_n_ticks_shows_scheduled_faults_at_the_same_ticks() -> None:
    """The injector's step period (``fault_period_s``) changes when it runs, not what the
    devices show: each fault goes out with its own start and end, the devices read them by
    time (``FaultSet.at``), so starts and ends between the injector's steps, a fault replaced by
    a later one on the same target, and random per-sample decisions (a dropout with a
    probability) come out tick for tick as with an injector stepping every tick."""
    faults = [
        {"kind": "valve_stuck", "target": "p1", "start_s": 0.137, "duration_s": 0.3,
         "params": {"state": "closed"}},
        {"kind": "valve_stuck", "target": "p1", "start_s": 0.254, "params": {"state": "open"}},
        {"kind": "chamber_leak", "target": "f0_s2", "start_s": 0.043, "duration_s": 0.111,
         "params": {"area_mm2": 0.5}},
        {"kind": "pressure_dropout", "target": "p2", "start_s": 0.071, "duration_s": 0.2,
         "params": {"mode": "nan", "probability": 0.5}},
    ]  # fmt: skip

    def run(period_s):
        parts = _hardware(faults, fault_period_s=period_s)
        graph, rec = _recording_graph(parts)
        graph.step()
        _charge(graph, ("p1", "p2"))
        for _ in range(60):
            graph.step()
        return parts[0], rec

    inj1, rec1 = run(TICK_NS * 1e-9)
    inj10, rec10 = run(0.1)
    assert (inj1.step_every_ticks, inj10.step_every_ticks) == (1, round(0.1e9 / TICK_NS))
    assert inj10.history == inj1.history
    assert len(inj10.history) >= 5  # the starts, the replacement, the ends
    keep = ("/egripper/chamber_pressure", "/sensors/pressure/p1", "/sensors/pressure/p2")
    for topic in keep:
        a = [(k, repr(v)) for k, v in rec1[topic]]
        b = [(k, repr(v)) for k, v in rec10[topic]]
        assert a == b, topic
    # the injector published far fewer sets when stepping every 10th tick
    assert len(rec10[FAULTS_TOPIC]) < len(rec1[FAULTS_TOPIC])


def test_fault_set_at_reads_a_window_by_time() -> None:
    """``FaultSet.at``: per target the fault with the latest start at or before t, if not ended."""
    a = Fault("valve_stuck", "p1", 0.1, 0.5, (("state", "closed"),), 1)
    b = Fault("valve_stuck", "p1", 0.2, None, (("state", "open"),), 2)
    c = Fault("chamber_leak", "f0_s1", 0.15, 0.01, (("area_mm2", 0.5),), 3)
    window = FaultSet((c, a, b))
    assert window.at(0.05).faults == ()
    assert window.at(0.1).faults == (a,)
    assert window.at(0.155).faults == (c, a)
    assert window.at(0.16).faults == (a,)  # c ended at 0.16
    assert window.at(0.2).faults == (b,)  # b replaces a from its start
    assert window.at(1.0).faults == (b,)  # and a does not come back after its end
