"""The DEA gripper bench (issue 9) on the in-process lockstep graph: HV amplifier -> DEA plant ->
camera (same tick), controller one tick away, sequences of config/dea_sequences.yaml."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.calibration.dea import load_params
from soft_gripper_ros.control.sequences import SequenceError, parse_sequences
from soft_gripper_ros.control.voltage_steps import VOLTAGE_STEPS, SetVoltageStep
from soft_gripper_ros.dea_report import summary_rows
from soft_gripper_ros.models.dea_plant import DEAGripperPlant
from soft_gripper_ros.report import checks
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.inprocess import result_dicts
from soft_gripper_ros.sim.participants.base import TickInfo
from soft_gripper_ros.sim.participants.camera import BenchCamera
from soft_gripper_ros.sim.participants.grippers import GRIPPERS, BuildOptions, gripper
from soft_gripper_ros.sim.participants.ports import Points, TickInputs

LIMIT_A = 50e-6
TICK_NS = 10_000_000


def _bench(autostart=(), overrides=None, record=()):
    return GripperBench(
        "dea",
        options=BuildOptions(autostart=tuple(autostart), model_overrides=overrides),
        record_topics=record,
    )


def _status(diag, channel="hv"):
    for s in diag.status:
        if s.name == f"hv_amplifier/{channel}":
            return s
    raise AssertionError(f"no hv_amplifier/{channel} status in {diag}")


@pytest.fixture(scope="module")
def full_run():
    """The demo's three sequences one after the other (43 s simulated)."""
    b = _bench(
        GRIPPERS["dea"].default_sequences, record=("/hv/state", "/camera/image", "/rig/object")
    )
    result = b.run(max_sim_time_s=120.0)
    return b, result


# ----------------------------------------------------------------------------- spec, config


def test_dea_gripper_spec_roles_and_config() -> None:
    spec = gripper("dea")
    assert spec.roles == (
        ("faults", "dea_fault_injector"),
        ("amplifier", "hv_amplifier"),
        ("plant", "dea_plant"),
        ("camera", "bench_camera"),
        ("shape_view", "dea_shape_view"),
        ("controller", "dea_controller"),
    )
    cfg = load_bench_config(spec.bench_config)
    assert cfg["gripper"] == "dea" and cfg["tick_period_s"] == 0.01
    b = _bench()
    # same-tick order of the graph = the spec's order (amplifier -> plant -> camera)
    assert [b.graph.names[i] for i in b.graph._order] == list(spec.node_names)  # noqa: SLF001
    # the E-Gripper's node names stay their own (EXECUTABLES is keyed by node name)
    assert not set(gripper("egripper").node_names) & set(spec.node_names)


def test_voltage_steps_parse_and_reject_with_field_and_range() -> None:
    doc = {
        "sequences": {
            "s": {
                "steps": [
                    {"kind": "arm"},
                    {"kind": "set_voltage", "channels": ["hv"], "voltage_kv": 3.6},
                    {"kind": "ramp_voltage", "to_kv": 5.4, "rate_kv_s": 10.8},
                    {"kind": "payload_test", "step_g": 1.0},
                ]
            }
        }
    }
    seqs = parse_sequences(doc, extensions=(VOLTAGE_STEPS,))
    step = seqs["s"].steps[1]
    assert isinstance(step, SetVoltageStep) and step.voltage_v == pytest.approx(3600.0)
    assert seqs["s"].steps[3].step_kg == pytest.approx(1e-3)
    bad = {"sequences": {"s": {"steps": [{"kind": "set_voltage", "voltage_kv": -1}]}}}
    with pytest.raises(SequenceError, match=r"voltage_kv=-1 must be in \[0, 100\] \(kV\)"):
        parse_sequences(bad, extensions=(VOLTAGE_STEPS,))
    # without the extension the voltage kinds are unknown (the E-Gripper's schema is unchanged)
    with pytest.raises(SequenceError, match="kind='arm' must be one of"):
        parse_sequences({"sequences": {"s": {"steps": [{"kind": "arm"}]}}})


# ----------------------------------------------------------------------------- sequences


def test_voltage_sweep_settles_on_the_statics_and_the_paper(full_run) -> None:
    bench, result = full_run
    rows = [r for r in result.results if r.sequence == "voltage_sweep"]
    tip = [r for r in rows if r.quantity == "tip_displacement"]
    angle = [r for r in rows if r.quantity == "bending_angle"]
    assert [r.condition["voltage_kv"] for r in tip] == [0.9, 1.8, 2.7, 3.6, 4.5, 5.4, 5.4]
    # Fig. 13: the bending grows with the voltage
    assert all(b.value > a.value for a, b in zip(angle[:5], angle[1:6], strict=True))
    statics = DEAGripperPlant(load_params()).equilibrium(5400.0)
    settled = tip[-1].value
    assert settled == pytest.approx(statics.tip_displacement_m, rel=0.01)
    assert angle[-1].value == pytest.approx(statics.bending_angle_rad, rel=0.01)
    assert settled * 1e3 == pytest.approx(12.51, rel=0.05)  # the calibration target
    cam = [r for r in rows if r.quantity == "camera_tip_displacement"][-1]
    assert cam.value == pytest.approx(settled, rel=0.03)  # 0.3 px noise on 0.06 mm/px
    volts = [r for r in rows if r.quantity == "output_voltage"][-1]
    assert volts.value == pytest.approx(5400.0, rel=0.002)  # ripple 0.1 % p-p
    summary = summary_rows(result_dicts(result.results))
    assert all(r["paper"] == "000_8ebb97c6a9db4847.txt" for r in summary)
    verdict = checks(summary)
    assert verdict["DEA bench 2-layer 325 % tip displacement at 5.4 kV (settled)"] is True
    units = {r["quantity"]: r["unit"] for r in summary}
    assert units["DEA bench bending angle at 5.4 kV (joint state)"] == "deg"
    assert units["DEA bench largest mass held (20 mm cube + payload, 5.4 kV)"] == "g"


def test_cube_grasp_3_6_then_5_4_kv(full_run) -> None:
    _, result = full_run
    rows = [r for r in result.results if r.sequence == "cube_grasp"]
    force = [r.value for r in rows if r.quantity == "normal_force"]
    contact = [r.value for r in rows if r.quantity == "fingers_in_contact"]
    assert contact == [0.0, 3.0, 3.0]  # 0 V open (Fig. 14a), gripped at 3.6 kV (b) and 5.4 kV (c)
    assert force[0] == 0.0 and 0.0 < force[1] < force[2]
    ends = [s for _, s in result.statuses if s.sequence == "cube_grasp" and s.phase.terminal]
    assert ends[-1].outcome.value == "grasped"


def test_payload_added_until_the_cube_slips(full_run) -> None:
    bench, result = full_run
    rows = {r.quantity: r for r in result.results if r.sequence == "payload_test"}
    assert "max_payload" in rows and "slipped at" in rows["max_payload"].note
    held = rows["max_object_mass"].value
    capacity = rows["holding_capacity"].value  # friction limit at 5.4 kV before the payload
    # the held mass is the friction capacity within one 0.5 g increment
    assert capacity / 9.80665 - 0.5e-3 - 1e-9 <= held <= capacity / 9.80665 + 1e-9
    assert 3e-3 < held < 40e-3
    assert bench.recorded["/rig/object"][-1][1] == "none"  # the sequence empties the rig


def test_amplifier_never_exceeds_its_current_limit(full_run) -> None:
    bench, _ = full_run
    peaks = [v.as_dict()["peak_current_a.hv"] for _, v in bench.recorded["/hv/state"]]
    assert max(peaks) <= LIMIT_A * (1 + 1e-9)
    assert max(peaks) > 0.99 * LIMIT_A  # the 0 -> 5.4 kV steps ran into the limit


def test_camera_frames_during_the_run(full_run) -> None:
    bench, result = full_run
    frames = bench.recorded["/camera/image"]
    assert frames, "no camera frame"
    first = frames[0][1]
    assert (first.width, first.height, first.encoding, first.step) == (160, 120, "mono8", 160)
    assert all(len(f.data) == 160 * 120 for _, f in frames)
    # 30 frames/s on the camera's own grid, each taken at the first 10 ms tick reaching a grid
    # instant (and stamped with it): intervals of 30 or 40 ms, 1/30 s on average
    stamps = np.array([f.stamp_ns for _, f in frames[:61]]) * 1e-9
    assert set(np.round(np.diff(stamps), 6)) == {0.03, 0.04}
    assert (stamps[-1] - stamps[0]) / 60 == pytest.approx(1 / 30, abs=1e-3)
    # published 20 ms (latency) after the frame instant, at the first tick at or after it
    for tick, f in frames[:60]:
        assert tick * TICK_NS >= f.stamp_ns + 20_000_000 > (tick - 1) * TICK_NS
    n = len(frames)
    assert n == pytest.approx(result.sim_time_s * 30, abs=2)
    img = np.frombuffer(frames[-1][1].data, dtype=np.uint8).reshape(120, 160)
    assert (img == 255).sum() > 20  # the fingers are drawn


# ----------------------------------------------------------------------------- amplifier


def _run(b, ticks):
    for _ in range(ticks):
        b.step()


def test_no_output_until_armed_and_rejections_name_field_value_range() -> None:
    b = _bench(record=("/hv/hv/voltage", "/diagnostics", "/_bench/hv_drive"))
    _run(b, 2)
    b.graph.inject("/hv/hv/set_voltage", 3000.0)
    _run(b, 30)
    volts = [v for _, v in b.recorded["/hv/hv/voltage"]]
    assert max(volts) == 0.0
    drive = [s for _, s in b.recorded["/_bench/hv_drive"]]
    assert all(v == 0.0 for s in drive for _, seg in s.segments for v in seg)
    st = _status(_last_diag(b))
    values = dict(st.values)
    assert st.level == 1 and "disarmed" in st.message
    assert values["field"] == "/hv/hv/set_voltage" and values["value"] == "3000"
    assert values["range"] == "[0, 5400] V"
    # NaN and negative commands are rejected (never raise), also once armed
    reply = b.graph.call_service("hv_amplifier", "/hv/arm", True)
    assert reply.success
    _run(b, 2)
    for bad in (math.nan, -5.0):
        b.graph.inject("/hv/hv/set_voltage", bad)
        _run(b, 2)  # a user's value: republished at the next tick, applied at the one after
        st = _status(_last_diag(b))
        assert st.level == 1 and "must be in [0, 5400] V" in st.message
    b.graph.inject("/hv/hv/set_voltage", 3000.0)
    _run(b, 50)
    assert b.recorded["/hv/hv/voltage"][-1][1] == pytest.approx(3000.0, rel=0.002)
    # the 0-5 V control input: 2.5 V = half the range
    b.graph.inject("/hv/hv/control_v", 2.5)
    _run(b, 50)
    assert b.recorded["/hv/hv/voltage"][-1][1] == pytest.approx(2700.0, rel=0.002)
    # disarming drops the output (bleeder at the sink limit) and resets the setpoint
    b.graph.call_service("hv_amplifier", "/hv/arm", False)
    _run(b, 60)
    assert b.recorded["/hv/hv/voltage"][-1][1] == pytest.approx(0.0, abs=1.0)


def _last_diag(b):
    for _, d in reversed(b.recorded["/diagnostics"]):
        if any(s.name.startswith("hv_amplifier/") for s in d.status):
            return d
    raise AssertionError("no amplifier diagnostics")


def test_above_maximum_is_clamped_and_reported() -> None:
    b = _bench(record=("/hv/hv/voltage", "/diagnostics", "/hv/state"))
    b.graph.call_service("hv_amplifier", "/hv/arm", True)
    _run(b, 2)
    b.graph.inject("/hv/hv/set_voltage", 6000.0)
    _run(b, 2)
    st = _status(_last_diag(b))
    values = dict(st.values)
    assert st.level == 1 and st.message.startswith("clamped")
    assert (values["value"], values["range"]) == ("6000", "[0, 5400] V")
    _run(b, 80)
    volts = [v for _, v in b.recorded["/hv/hv/voltage"]]
    assert max(volts) <= 5400.0 * (1 + 0.5e-3) + 1e-9  # clamped (+ half the ripple)
    assert volts[-1] == pytest.approx(5400.0, rel=1e-3)
    assert b.recorded["/hv/state"][-1][1].as_dict()["setpoint_v.hv"] == 5400.0


def test_step_into_the_finger_capacitance_is_current_limited() -> None:
    b = _bench(record=("/hv/hv/voltage", "/hv/hv/current", "/hv/state"))
    b.graph.call_service("hv_amplifier", "/hv/arm", True)
    _run(b, 2)
    b.graph.inject("/hv/hv/set_voltage", 5400.0)
    _run(b, 80)
    peaks = [v.as_dict()["peak_current_a.hv"] for _, v in b.recorded["/hv/state"]]
    limited = [v.as_dict()["current_limited.hv"] for _, v in b.recorded["/hv/state"]]
    assert max(peaks) <= LIMIT_A * (1 + 1e-9) and max(peaks) > 0.99 * LIMIT_A
    assert sum(limited) >= 20  # the charge is slew-limited for many ticks
    volts = np.array([v for _, v in b.recorded["/hv/hv/voltage"]])
    # charging 3 x ~1 nF to 5.4 kV at 50 uA takes ~0.3 s, not the 10 ms loop time constant
    t90 = np.argmax(volts > 0.9 * 5400.0) * 0.01
    cap = b.role("plant").plant.total_capacitance_f()
    assert 0.7 * cap * 0.9 * 5400.0 / LIMIT_A < t90 < 1.5 * cap * 5400.0 / LIMIT_A + 0.05
    assert volts[-1] == pytest.approx(5400.0, rel=2e-3)


def test_breakdown_trips_the_output_within_one_control_period() -> None:
    # 2-layer 350 %: the paper's early-breakdown finger (config/dea.yaml breakdown section)
    b = _bench(
        ("close",),
        {"finger": {"membrane": {"prestretch": 3.5}}},
        record=("/hv/hv/voltage", "/diagnostics", "/dea/breakdown", "/_bench/hv_drive"),
    )
    b.run(max_sim_time_s=2.0, until=lambda bb: bool(bb.recorded["/dea/breakdown"]))
    _run(b, 3)
    (k_b, event), *_ = b.recorded["/dea/breakdown"]
    t_b = event.as_dict()["breakdown_time_s.f0"]
    assert (k_b - 1) * 0.01 < t_b <= k_b * 0.01 + 1e-12  # broke down during tick k_b
    volts = dict(b.recorded["/hv/hv/voltage"])
    assert volts[k_b] > 1000.0 and volts[k_b + 1] == 0.0
    # the voltage the fingers see is 0 over the whole next tick: dropped at t_k <= t_b + 10 ms
    drive = dict(b.recorded["/_bench/hv_drive"])
    assert all(v == 0.0 for _, seg in drive[k_b + 1].segments for v in seg)
    trip_diag = [d for k, d in b.recorded["/diagnostics"] if k == k_b + 1]
    st = _status(trip_diag[0])
    values = dict(st.values)
    assert st.level == 2 and "breakdown of finger" in st.message
    assert values["tripped"] == "true" and 0.0 <= float(values["trip_delay_s"]) < 0.01
    assert b.role("amplifier").channels["hv"].tripped
    # the controller sees the trip one period later: the sequence fails, the cancel action
    # (vent) sets the voltage to 0
    status = b.controller.core.sequencer.status
    assert (status.phase.value, status.outcome.value) == ("failed", "error")
    assert "tripped" in status.message


def test_overcurrent_trip_on_a_shorted_load() -> None:
    from soft_gripper_ros.sim.participants.hv_amplifier import LOAD_TOPIC, HVAmplifier
    from soft_gripper_ros.sim.participants.ports import LabelledArray

    cfg = load_bench_config("dea_bench.yaml")["amplifier"]
    amp = HVAmplifier(cfg)
    load = LabelledArray(
        tuple(f"{k}.{f}" for f in ("f0", "f1", "f2") for k in ("capacitance_f", "leakage_s")),
        tuple(v for _ in range(3) for v in (1e-9, 1e-6)),  # three shorted membranes, no flag
    )
    amp.call_service("/hv/arm", True)
    amp.step(TickInfo(0, 0, 0), TickInputs([("/hv/arm_command", True)]))
    tripped_at = None
    for k in range(1, 200):
        ins = [(LOAD_TOPIC, load)] + ([("/hv/hv/set_voltage", 5400.0)] if k == 1 else [])
        amp.step(TickInfo(k, k * TICK_NS, TICK_NS), TickInputs(ins))
        if amp.channels["hv"].tripped:
            tripped_at = k
            break
    assert tripped_at is not None and 100 <= tripped_at <= 102  # 1 s in the current limit
    assert "over-current" in amp.channels["hv"].trip_reason
    assert amp.channels["hv"].dev.output_voltage_v == 0.0


# ----------------------------------------------------------------------------- camera


def _camera(**device):
    cfg = dict(load_bench_config("dea_bench.yaml")["camera"])
    cfg["device"] = {**cfg["device"], **device}
    return BenchCamera(cfg)


def _markers(theta: float, stamp_ns: int = 0) -> Points:
    from soft_gripper_ros.sim.participants.dea_plant import DEAPlantParticipant

    b = _bench()
    plant: DEAPlantParticipant = b.role("plant")
    x = plant.plant.state
    x[1] = theta
    return Points.of(stamp_ns, "palm", plant._points(x).reshape(-1, 3))  # noqa: SLF001


def test_camera_derives_the_angle_like_the_paper() -> None:
    cam = _camera(pixel_noise_sigma_px=0.0)
    m = _markers(0.3431)
    cam.step(TickInfo(0, 0, 0), TickInputs([("/_bench/markers", m)]))
    d = cam.last_bending.as_dict()
    assert d["visible.f0"] == 1.0
    assert d["angle_rad.f0"] == pytest.approx(0.3431, abs=1e-6)
    assert d["tip_displacement_m.f0"] == pytest.approx(0.035 * math.tan(0.3431), abs=1e-8)


def test_camera_markers_out_of_frame_are_nan_and_reported() -> None:
    # camera looking 4 cm lower: the finger roots (z = 0) leave the image, the tips stay in
    cam = _camera(position_m=[0.0, -0.25, -0.07], look_at_m=[0.0, 0.0, -0.07])
    outs = []
    for k in range(0, 8):
        outs += cam.step(
            TickInfo(k, k * TICK_NS, TICK_NS if k else 0),
            TickInputs([("/_bench/markers", _markers(0.2))]),
        )
    by_topic: dict[str, list] = {}
    for p in outs:
        by_topic.setdefault(p.topic, []).append(p.value)
    pts = np.array(by_topic["/camera/markers"][0].xyz_m)
    assert np.isnan(pts[0]).all()  # finger 0's root is out of the frame
    bend = by_topic["/camera/bending"][0].as_dict()
    assert bend["visible.f0"] == 0.0 and math.isnan(bend["angle_rad.f0"])
    img = by_topic["/camera/image"][0]
    assert (img.height, img.width, img.encoding, len(img.data)) == (120, 160, "mono8", 19200)
    diag = by_topic["/diagnostics"][-1].status[0]
    assert diag.level == 1 and "outside the image" in diag.message


def test_the_same_camera_serves_the_egripper_markers() -> None:
    """001 Sec. 4.1: 15 marks along finger 0; the segment angles from the markers."""
    from soft_gripper_ros.sim.inprocess import Bench

    bench = Bench(autostart=["close"])
    for _ in range(40):
        bench.step()
    out = bench.plant.last_outputs
    markers = np.asarray(out.marker_position_m).reshape(-1, 3)
    tilt = math.radians(35.0)  # finger 0's axis and hinge (models/kinematics.py)
    cam = BenchCamera(
        {
            "polyline_markers": 15,
            "device": {"pixel_noise_sigma_px": 0.0},  # the HDTV defaults of MarkerCameraConfig
            "chains": [
                {
                    "name": "f0",
                    "markers": list(range(15)),
                    "method": "segments",
                    "root_direction": [math.sin(tilt), 0.0, math.cos(tilt)],
                    "hinge_axis": [0.0, -1.0, 0.0],
                }
            ],
        }
    )
    cam.step(TickInfo(0, 0, 0), TickInputs([("/_bench/markers", Points.of(0, "palm", markers))]))
    d = cam.last_bending.as_dict()
    truth = out.segment_angle_rad.reshape(3, 3)[0]
    assert d["angle_rad.f0_s2"] == pytest.approx(truth[1], abs=1e-9)
    assert d["angle_rad.f0_s3"] == pytest.approx(truth[2], abs=1e-9)
    assert d["angle_rad.f0_s1"] == pytest.approx(truth[0], rel=0.02)  # joint 15 extrapolated


def test_lost_participants_put_the_bench_in_its_safe_state() -> None:
    b = _bench(("close",), record=("/hv/hv/voltage",))
    _run(b, 40)
    assert b.recorded["/hv/hv/voltage"][-1][1] > 1000.0
    amp, ctl = b.role("amplifier"), b.controller
    amp.on_participants_lost(["dea_plant"])
    ctl.on_participants_lost(["dea_plant"])
    _run(b, 3)
    assert b.recorded["/hv/hv/voltage"][-1][1] == 0.0 and not amp.armed
    st = amp.statuses()["hv"]
    assert st.level == 2 and "lost" in st.message
    status = ctl.core.sequencer.status
    assert status.phase.value == "canceled"


def test_close_then_open_over_the_gripper_service() -> None:
    b = _bench(record=("/hv/hv/voltage", "/grasp/status"))
    ctl = b.controller
    reply = b.graph.call_service("dea_controller", "/gripper/set_closed", True)
    assert reply.success
    b.run(max_sim_time_s=2.5, until=lambda bb: bb.tick_index >= 200)
    assert b.recorded["/hv/hv/voltage"][-1][1] == pytest.approx(5400.0, rel=2e-3)
    assert ctl.core.sequencer.status.sequence == "close"
    b.graph.call_service("dea_controller", "/gripper/set_closed", False)
    b.run(max_sim_time_s=5.0, until=lambda bb: bb.tick_index >= 350)
    status = ctl.core.sequencer.status
    assert (status.sequence, status.phase.value) == ("open", "succeeded")
    assert not b.role("amplifier").armed
    assert b.recorded["/hv/hv/voltage"][-1][1] == pytest.approx(0.0, abs=1.0)
