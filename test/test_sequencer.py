"""The grasp sequencer as a pure state machine, driven by a tiny fake bench (no ROS graph)."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from soft_gripper_ros.control.detectors import ContactConfig, ContactDetector, DetectorError
from soft_gripper_ros.control.metrics import linear_fit_r2
from soft_gripper_ros.control.outcomes import Outcome, Phase, ResultRow, Status
from soft_gripper_ros.control.sequencer import GraspSequencer, SequencerError
from soft_gripper_ros.control.sequences import Sequence, load_sequences, parse_sequences
from soft_gripper_ros.control.types import CHANNELS, Measurements, ValveCommands
from soft_gripper_ros.models.constants import P_ATM_PA

CONFIG = Path(__file__).resolve().parents[1] / "config" / "sequences.yaml"
DT_S = 0.002


class FakeBench:
    """First-order lines, first-order fingers, a sphere that slips above a pressure-linear force.

    * line pressure: exact first-order lag (``tau_line_s``) to the setpoint when charged, to 0
      when vented;
    * segment angle: free state lags ``k_rad_per_pa * p`` (``tau_angle_s``); with the sphere it
      is blocked at ``contact_angle_rad`` and the excess gives a moment ``k_contact * excess``;
    * sphere: grip capacity ``capacity_n_per_pa * mean finger pressure``; pull = cylinder area x
      load line pressure; the rig holds the sphere at the seat while the pull is < 2 N, the
      sphere slips at 50 mm/s while the pull exceeds the capacity (tension = capacity), is
      separated (tension 0) beyond 20 mm, and is reseated at 50 mm/s once the pull is < 2 N.
    """

    tau_line_s = 0.02
    tau_load_s = 0.03
    tau_angle_s = 0.03
    k_rad_per_pa = 8e-6
    contact_pressure_pa = 40e3
    k_contact_nm_rad = 10.0
    capacity_n_per_pa = 35.0 / 150e3
    cylinder_area_m2 = math.pi * 0.016**2  # 32 mm bore, as config/egripper.yaml
    rig_release_n = 2.0

    def __init__(self, sphere: bool = True, velocity_noise_rad_s: float = 0.0, seed: int = 1):
        self.sphere = sphere
        self.noise = velocity_noise_rad_s
        self.rng = np.random.default_rng(seed)
        self.time_s = 0.0
        self.setpoint = {ch: 0.0 for ch in CHANNELS}
        self.charge = {ch: False for ch in CHANNELS}
        self.p = {ch: 0.0 for ch in CHANNELS}
        self.theta_free = [0.0] * 9
        self.theta = [0.0] * 9
        self.velocity = [0.0] * 9
        self.slip_m = 0.0
        self.separated = False
        self.tension_n = 0.0
        self.drop_channel: str | None = None

    @property
    def contact_angle_rad(self) -> float:
        return self.k_rad_per_pa * self.contact_pressure_pa

    def apply(self, cmd: ValveCommands) -> None:
        self.setpoint.update(cmd.set_pressure_gauge_pa)
        self.charge.update(cmd.directional_charge)

    def capacity_n(self) -> float:
        mean_p = sum(self.p[c] for c in ("p1", "p2", "p3")) / 3.0
        return self.capacity_n_per_pa * max(0.0, mean_p) if self.sphere else 0.0

    def advance(self, dt_s: float) -> None:
        for ch in CHANNELS:
            target = self.setpoint[ch] if self.charge[ch] else 0.0
            tau = self.tau_load_s if ch == "load" else self.tau_line_s
            self.p[ch] = target + (self.p[ch] - target) * math.exp(-dt_s / tau)
        a = math.exp(-dt_s / self.tau_angle_s)
        for i in range(9):
            p = self.p[f"p{i % 3 + 1}"]
            eq = self.k_rad_per_pa * p
            self.theta_free[i] = eq + (self.theta_free[i] - eq) * a
            new = self.theta_free[i]
            if self.sphere and not self.separated:
                new = min(new, self.contact_angle_rad)
            self.velocity[i] = (new - self.theta[i]) / dt_s
            self.theta[i] = new
        pull = self.cylinder_area_m2 * self.p["load"]
        capacity = self.capacity_n()
        if pull < self.rig_release_n:
            self.slip_m = max(0.0, self.slip_m - 0.05 * dt_s)  # rig reseats / holds
            if self.slip_m == 0.0:
                self.separated = False
            self.tension_n = pull
        elif self.separated:
            self.tension_n = 0.0
        elif pull <= capacity:
            self.tension_n = pull
        else:
            self.slip_m += 0.05 * dt_s
            self.tension_n = capacity
            if self.slip_m > 0.02:
                self.separated = True
        self.time_s += dt_s

    def moments(self) -> list[float]:
        if not self.sphere or self.separated:
            return [0.0] * 9
        return [
            self.k_contact_nm_rad * max(0.0, t - self.contact_angle_rad) for t in self.theta_free
        ]

    def measure(self) -> Measurements:
        velocity = list(self.velocity)
        if self.noise > 0.0:
            velocity = [v + float(self.rng.normal(0.0, self.noise)) for v in velocity]
        pressures = {ch: self.p[ch] + P_ATM_PA for ch in CHANNELS}
        if self.drop_channel is not None:
            del pressures[self.drop_channel]
        return Measurements(
            time_s=self.time_s,
            channel_pressure_pa=pressures,
            laser_distance_m={
                "fingertip": 0.1 - 0.01 * sum(self.theta[0:3]),
                "object": 0.08 + self.slip_m,
            },
            tension_n=self.tension_n,
            segment_angle_rad=tuple(self.theta),
            segment_velocity_rad_s=tuple(velocity),
            segment_moment_nm=tuple(self.moments()),
        )


def run(
    seq: GraspSequencer,
    bench: FakeBench,
    max_s: float,
    until: Callable[[Status], bool] = lambda s: s.phase.terminal,
    on_tick: Callable[[Status, ValveCommands], None] | None = None,
) -> Status:
    """Lockstep loop: measure, controller step, apply commands, advance the bench."""
    status = seq.status
    for _ in range(int(round(max_s / DT_S))):
        commands, status = seq.step(bench.measure())
        bench.apply(commands)
        if on_tick is not None:
            on_tick(status, commands)
        if until(status):
            return status
        bench.advance(DT_S)
    return status


def rows(seq: GraspSequencer, quantity: str) -> list[ResultRow]:
    return [r for r in seq.results if r.quantity == quantity]


def _seqs(steps_yaml: dict) -> dict[str, Sequence]:
    return parse_sequences({"sequences": steps_yaml})


@pytest.fixture(scope="module")
def shipped() -> dict[str, Sequence]:
    return load_sequences(CONFIG)


@pytest.fixture(scope="module")
def response_run(shipped):
    seq = GraspSequencer(shipped)
    bench = FakeBench(sphere=False)
    seq.command("response_time_test", 0.0)
    status = run(seq, bench, 20.0)
    return seq, bench, status


@pytest.fixture(scope="module")
def load_run(shipped):
    seq = GraspSequencer(shipped)
    bench = FakeBench(sphere=True)
    seq.command("sphere_grasp_load_test", 0.0)
    progress: list[float] = []
    status = run(seq, bench, 60.0, on_tick=lambda s, c: progress.append(s.progress))
    return seq, bench, status, progress


# ----------------------------------------------------------------------------- protocols


def _cascade_rise_time_s(tau1: float, tau2: float, fraction: float = 0.9) -> float:
    """90 % rise time of two first-order lags in series (closed form step response)."""

    def y(t: float) -> float:
        return 1.0 - (tau1 * math.exp(-t / tau1) - tau2 * math.exp(-t / tau2)) / (tau1 - tau2)

    return brentq(lambda t: y(t) - fraction, 1e-6, 10.0)


def test_response_time_test_gives_table2_rows(response_run):
    seq, bench, status = response_run
    assert status.phase is Phase.SUCCEEDED and status.outcome is Outcome.SUCCESS
    assert status.progress == 1.0 and status.step_index == status.step_count - 1 == 8
    expected = _cascade_rise_time_s(bench.tau_line_s, bench.tau_angle_s)
    for quantity in ("response_time", "vent_response_time"):
        got = rows(seq, quantity)
        assert [r.condition for r in got] == [{"pressure_kpa": p} for p in (30, 60, 90, 120, 150)]
        for r in got:
            assert r.unit == "s" and r.sequence == "response_time_test"
            # linear fake plant: every pressure has the same rise time; 1.5 ticks of sampling
            assert r.value == pytest.approx(expected, abs=1.5 * DT_S)
    # 5 x (0.15 + 0.6 + 1.2) s + 0.2 s preparation
    assert status.elapsed_s == pytest.approx(5 * 1.95 + 0.2, abs=0.02)


def test_sphere_grasp_load_test_gives_fig14_rows(load_run):
    seq, bench, status, progress = load_run
    assert status.phase is Phase.SUCCEEDED and status.outcome is Outcome.SUCCESS, status.message
    contact = rows(seq, "first_contact_pressure")
    assert len(contact) == 1 and contact[0].unit == "Pa"
    assert contact[0].condition == {"rate_kpa_s": 50.0}
    # the finger lags the 50 kPa/s ramp by ~tau_angle (1.5 kPa) plus the moment threshold
    assert bench.contact_pressure_pa < contact[0].value < bench.contact_pressure_pa + 4e3
    forces = rows(seq, "gripping_force")
    assert not rows(seq, "gripping_force_lower_bound")
    assert [r.condition["pressure_kpa"] for r in forces] == [float(p) for p in range(0, 151, 10)]
    for r in forces:
        capacity = bench.capacity_n_per_pa * r.condition["pressure_kpa"] * 1e3
        # below the rig release force the rig holds the sphere: the pull reaches ~2 N first
        assert r.unit == "N"
        assert r.value == pytest.approx(max(capacity, bench.rig_release_n), abs=0.3)
    high = [r for r in forces if r.condition["pressure_kpa"] >= 50]
    _, _, r2 = linear_fit_r2([r.condition["pressure_kpa"] for r in high], [r.value for r in high])
    assert r2 > 0.999
    assert forces[-1].value == pytest.approx(35.0, abs=0.5)
    assert all(b >= a - 1e-12 for a, b in zip(progress, progress[1:], strict=False))
    assert status.elapsed_s < 40.0 - 9.95  # both sequences together < 40 s simulated


def test_load_test_without_slip_reports_a_lower_bound():
    seqs = _seqs(
        {
            "strong": {
                "steps": [
                    {
                        "kind": "load_test",
                        "pressures_kpa": [150],
                        "pull_target_kpa": 25,  # 20 N on the fake cylinder < 35 N capacity
                        "pull_timeout_s": 0.5,
                        "on_reseat_timeout": "continue",
                    }
                ]
            }
        }
    )
    seq = GraspSequencer(seqs)
    seq.command("strong", 0.0)
    status = run(seq, FakeBench(sphere=True), 5.0)
    assert status.phase is Phase.SUCCEEDED
    (row,) = seq.results
    assert row.quantity == "gripping_force_lower_bound" and row.condition == {"pressure_kpa": 150}
    assert 15.0 < row.value < 20.0 and "no slip" in row.note
    assert "warning" in status.message


def test_close_is_grasped_with_the_sphere_and_success_without(shipped):
    with_sphere = GraspSequencer(shipped)
    with_sphere.command("close", 0.0)
    assert run(with_sphere, FakeBench(sphere=True), 5.0).outcome is Outcome.GRASPED
    without = GraspSequencer(shipped)
    without.command("close", 0.0)
    status = run(without, FakeBench(sphere=False), 5.0)
    assert status.phase is Phase.SUCCEEDED and status.outcome is Outcome.SUCCESS
    assert "no contact" in status.message
    # open releases: the outcome is SUCCESS again and every finger setpoint is 0, vented
    with_sphere.command("open", 10.0)
    assert run(with_sphere, FakeBench(sphere=True), 5.0).outcome is Outcome.SUCCESS
    assert with_sphere.setpoints_pa()["p1"] == 0.0 and with_sphere.charges()["p3"] is False


# ----------------------------------------------------------------------------- commands


def test_unknown_name_is_rejected_without_disturbing_the_running_sequence(shipped):
    seq = GraspSequencer(shipped)
    bench = FakeBench()
    seq.command("sphere_grasp_load_test", 0.0)
    run(seq, bench, 1.0, until=lambda s: False)
    before = seq.status
    reply = seq.command("squeeze_harder", bench.time_s)
    assert reply.outcome is Outcome.REJECTED and reply.phase is Phase.IDLE
    assert reply.message == (
        "unknown command 'squeeze_harder': known sequences are [open, close, vent_all, "
        "response_time_test, sphere_grasp_load_test, load_test_150], or 'cancel'"
    )
    assert seq.status == before and seq.running
    assert seq.command("  ", 0.0).outcome is Outcome.REJECTED


def test_cancel_when_idle_is_rejected(shipped):
    seq = GraspSequencer(shipped, cancel_action="vent")
    reply = seq.command("cancel", 0.0)
    assert reply.outcome is Outcome.REJECTED and "nothing to cancel" in reply.message
    commands, status = seq.step(FakeBench().measure())
    assert commands.empty and status.phase is Phase.IDLE


def test_preempt_ends_the_old_sequence_preempted(shipped):
    seq = GraspSequencer(shipped)
    bench = FakeBench()
    seq.command("close", 0.0)
    run(seq, bench, 0.1, until=lambda s: False)
    reply = seq.command("open", bench.time_s)
    assert reply.sequence == "open" and reply.phase is Phase.RUNNING
    assert reply.message == "started (preempted 'close')"
    old = seq.finished[-1]
    assert (old.sequence, old.phase, old.outcome) == ("close", Phase.PREEMPTED, Outcome.PREEMPTED)
    assert old.message == "preempted by 'open' at step 1/2"
    commands, _ = seq.step(bench.measure())
    assert commands.set_pressure_gauge_pa == {"p1": 0.0, "p2": 0.0, "p3": 0.0}
    assert commands.directional_charge == {"p1": False, "p2": False, "p3": False}


@pytest.mark.parametrize("action", ["hold", "vent"])
def test_cancel_hold_keeps_setpoints_and_vent_vents_everything(shipped, action):
    seq = GraspSequencer(shipped, cancel_action=action)
    bench = FakeBench()
    seq.command("close", 0.0)
    run(seq, bench, 0.1, until=lambda s: False)
    held = seq.setpoints_pa()
    assert 0.0 < held["p1"] < 100e3  # mid-ramp
    status = seq.command("cancel", bench.time_s)
    assert (status.phase, status.outcome) == (Phase.CANCELED, Outcome.CANCELED)
    commands, after = seq.step(bench.measure())
    assert after == status  # nothing runs any more
    if action == "hold":
        assert commands.empty and seq.setpoints_pa() == held
        assert status.message == "canceled (hold: setpoints kept)"
    else:
        assert commands.set_pressure_gauge_pa == {ch: 0.0 for ch in CHANNELS}
        assert commands.directional_charge == {ch: False for ch in CHANNELS}
    commands, _ = seq.step(bench.measure())
    assert commands.empty  # edge-triggered: sent once


def test_invalid_cancel_action():
    with pytest.raises(SequencerError, match=r"cancel_action='drop' must be one of \['hold', "):
        GraspSequencer({}, cancel_action="drop")


# ----------------------------------------------------------------------------- waits, errors


@pytest.mark.parametrize("on_timeout", ["fail", "continue"])
def test_wait_timeout_outcome(on_timeout):
    seqs = _seqs(
        {
            "bend": {
                "steps": [
                    {
                        "kind": "set_pressure",
                        "channels": ["p1"],
                        "pressure_kpa": 30,
                        "charge": True,
                    },
                    {
                        "kind": "wait",
                        "condition": "angle",
                        "angle_deg": 90,
                        "segments": ["f0_s1"],
                        "timeout_s": 0.2,
                        "on_timeout": on_timeout,
                    },
                ]
            }
        }
    )
    seq = GraspSequencer(seqs)
    seq.command("bend", 0.0)
    status = run(seq, FakeBench(sphere=False), 2.0)
    assert status.elapsed_s == pytest.approx(0.2, abs=1e-9)
    if on_timeout == "fail":
        assert (status.phase, status.outcome) == (Phase.FAILED, Outcome.TIMEOUT)
        assert status.message == "wait: no angle within timeout_s=0.2"
    else:
        assert (status.phase, status.outcome) == (Phase.SUCCEEDED, Outcome.SUCCESS)
        assert "no angle within timeout_s=0.2" in status.message


def test_wait_angle_and_time_conditions_are_met():
    seqs = _seqs(
        {
            "bend": {
                "steps": [
                    {
                        "kind": "set_pressure",
                        "channels": ["p1"],
                        "pressure_kpa": 100,
                        "charge": True,
                    },
                    {"kind": "wait", "condition": "angle", "angle_deg": 20, "segments": ["f2_s1"]},
                    {"kind": "wait", "condition": "time", "elapsed_s": 0.5},
                ]
            }
        }
    )
    seq = GraspSequencer(seqs)
    bench = FakeBench(sphere=False)
    seq.command("bend", 0.0)
    status = run(seq, bench, 2.0)
    assert status.outcome is Outcome.SUCCESS
    assert status.elapsed_s == pytest.approx(0.5, abs=1e-9)
    assert bench.theta[0] >= math.radians(20) and bench.theta[6] >= math.radians(20)
    assert bench.theta[2] == 0.0 and bench.theta[8] == 0.0  # s3 segments are driven by p3


def test_missing_measurement_fails_with_error(shipped):
    seq = GraspSequencer(shipped, cancel_action="vent")
    bench = FakeBench()
    bench.drop_channel = "p2"
    seq.command("close", 0.0)
    status = run(seq, bench, 1.0)
    assert (status.phase, status.outcome) == (Phase.FAILED, Outcome.ERROR)
    assert "channel_pressure_pa has no channel 'p2'" in status.message
    # failure -> the cancel action (vent): every channel vented, setpoints 0
    assert seq.charges() == {ch: False for ch in CHANNELS}
    assert seq.setpoints_pa() == {ch: 0.0 for ch in CHANNELS}


# ----------------------------------------------------------------------------- stall / contact


def test_stall_detector_is_robust_to_velocity_jitter():
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 0.05, size=(2000, 9))  # raw |v| exceeds the 0.05 rad/s threshold 32 %
    moment = [0.0] * 9

    def first_detection(config: ContactConfig, base_speed: float) -> float | None:
        det = ContactDetector(config)
        for k in range(2000):
            hit = det.update(k * DT_S, 50e3, list(base_speed + noise[k]), moment)
            if hit is not None:
                assert hit.kind == "stall"
                assert hit.time_s - hit.onset_time_s >= config.stall_time_s - 1e-9
                return hit.time_s
        return None

    filtered = ContactConfig(moment_threshold_nm=None, velocity_threshold_rad_s=0.05)
    raw = ContactConfig(
        moment_threshold_nm=None, velocity_threshold_rad_s=0.05, filter_time_constant_s=0.0
    )
    t = first_detection(filtered, 0.0)
    assert t is not None and t < 0.2  # the filtered speed settles in a few tau, then 0.1 s window
    assert first_detection(raw, 0.0) is None  # the raw speed never stays below for 50 samples
    assert first_detection(filtered, 0.3) is None  # a moving finger under the same jitter


def test_stall_needs_pressure_and_moment_contact_wins():
    det = ContactDetector(ContactConfig(min_pressure_pa=5e3))
    for k in range(200):  # still, but unpressurized: no stall
        assert det.update(k * DT_S, 1e3, [0.0] * 9, [0.0] * 9) is None
    det.reset()
    hits = [det.update(k * DT_S, 30e3, [1.0] * 9, [0.0] * 8 + [0.05]) for k in range(10)]
    first = next(h for h in hits if h is not None)
    assert first.kind == "contact" and first.onset_time_s == 0.0
    assert first.time_s == pytest.approx(0.01)  # contact_time_s debounce
    with pytest.raises(DetectorError, match="enable at least one"):
        ContactConfig(moment_threshold_nm=None, velocity_threshold_rad_s=None)
    with pytest.raises(DetectorError, match=r"stall_time_s=0.0 must be in \(0, inf\)"):
        ContactConfig(stall_time_s=0.0)


def test_sequence_stall_wait_under_noise_detects_the_blocked_finger():
    seqs = _seqs(
        {
            "grip_wait": {
                "steps": [
                    {
                        "kind": "set_pressure",
                        "channels": ["p1", "p2", "p3"],
                        "pressure_kpa": 0,
                        "charge": True,
                    },
                    {
                        "kind": "ramp",
                        "channels": ["p1", "p2", "p3"],
                        "to_kpa": 120,
                        "duration_s": 2.0,
                        "detect_contact": {
                            "moment_threshold_nm": 1000.0,  # moments ignored
                            "velocity_threshold_rad_s": 0.05,
                            "stall_time_s": 0.1,
                        },
                        "stop_on_contact": True,
                    },
                ]
            },
        }
    )
    for sphere in (True, False):
        seq = GraspSequencer(seqs)
        bench = FakeBench(sphere=sphere, velocity_noise_rad_s=0.05, seed=3)
        seq.command("grip_wait", 0.0)
        status = run(seq, bench, 4.0)
        contact = rows(seq, "first_contact_pressure")
        if sphere:
            assert status.outcome is Outcome.GRASPED and contact[0].note == "stall"
            # blocked at 40 kPa (+ finger lag 1.8 kPa, + filter lag): onset within 10 kPa
            assert 40e3 < contact[0].value < 50e3
            assert status.elapsed_s < 1.2  # stopped on contact, long before the 2 s ramp end
        else:
            assert status.outcome is Outcome.SUCCESS and not contact
            assert status.elapsed_s == pytest.approx(2.0, abs=1e-6)


# ----------------------------------------------------------------------------- events, output


def test_commands_are_edge_triggered_and_resend_all(shipped):
    seq = GraspSequencer(shipped)
    bench = FakeBench()
    seq.command("vent_all", 0.0)
    commands, status = seq.step(bench.measure())
    assert status.outcome is Outcome.SUCCESS
    assert commands.set_pressure_gauge_pa == {ch: 0.0 for ch in CHANNELS}
    assert seq.step(bench.measure())[0].empty
    seq.resend_all()
    assert seq.step(bench.measure())[0].directional_charge == {ch: False for ch in CHANNELS}


def test_revision_changes_on_events_only_and_runs_are_deterministic(shipped):
    def one_run() -> tuple[list[ResultRow], list[tuple], int]:
        seq = GraspSequencer(shipped)
        events: list[tuple] = []
        revisions: list[int] = []

        def record(s: Status, c: ValveCommands) -> None:
            if not events or events[-1] != s.event_key:
                events.append(s.event_key)
            revisions.append(seq.revision)

        seq.command("response_time_test", 0.0)
        run(seq, FakeBench(sphere=False), 20.0, on_tick=record)
        # every event bumps the revision once; ticks between events leave it alone
        assert len(set(revisions)) == len(events)
        assert len(revisions) > 10 * len(events)
        return seq.results, events, seq.revision

    first, second = one_run(), one_run()
    assert first == second


def test_step_count_and_names_of_the_running_status(shipped):
    seq = GraspSequencer(shipped)
    status = seq.command("response_time_test", 0.0)
    assert (status.step_index, status.step_count, status.step_name) == (0, 9, "release")
    _, status = seq.step(FakeBench().measure())
    assert status.step_name == "hold" and status.message == "step 3/9 hold: hold"
    assert seq.sequence_names[:3] == ("open", "close", "vent_all")
