"""Executable behaviour of each step kind (used by :mod:`sequencer`; pure, deterministic).

A runner is created when its step starts. ``start(ctx, m)`` and then ``tick(ctx, m)`` run on
the same measurements; ``tick`` runs once per controller tick afterwards and returns a
:class:`StepResult`. Runners write the valve state they want into the :class:`Context`; the
sequencer turns changes into :class:`~soft_gripper_ros.control.types.ValveCommands`.
A command decided on the measurements of ``m.time_s`` is issued at ``m.time_s`` (the valves apply
it over the next tick); timing metrics take each laser reading at its own sample instant
(``m.laser_time_s``), one control period before it reached the controller.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

from soft_gripper_ros.control.detectors import ContactDetector, Detection
from soft_gripper_ros.control.metrics import (
    MetricError,
    response_time_s,
    segment_response_times_s,
)
from soft_gripper_ros.control.outcomes import Outcome, ResultRow
from soft_gripper_ros.control.sequences import (
    KPA,
    DirectionalStep,
    HoldStep,
    LoadTestPointStep,
    RampStep,
    ReleaseStep,
    ResponseTimeStep,
    RigStep,
    SetPressureStep,
    Step,
    VentStep,
    WaitStep,
)
from soft_gripper_ros.control.types import FINGER_CHANNELS, Measurements
from soft_gripper_ros.models.constants import P_ATM_PA

_EPS_S = 1e-9  # tolerance on elapsed-time comparisons (float sums of 2 ms ticks)


class MeasurementError(ValueError):
    """A measurement the running step needs is missing or malformed."""


@dataclass
class Context:
    """Mutable state a sequence shares between its steps.

    :param sequence: name of the running sequence (for result rows).
    :param start_time_s: sequence start [s].
    :param setpoint_pa: wanted setpoint per channel [Pa gauge] (None = never set).
    :param charge: wanted directional state per channel (None = never set).
    """

    sequence: str
    start_time_s: float
    setpoint_pa: dict[str, float | None]
    charge: dict[str, bool | None]
    rig: dict[str, bool | None] = field(default_factory=lambda: {"object_mounted": None})
    aux: dict[str, object] = field(default_factory=dict)
    """Wanted state of other benches' outputs by key (see ``ValveCommands.aux``); the sequencer
    sends a key when its value changes."""
    results: list[ResultRow] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    grasped: bool = False

    def set_pressure(self, channels: Iterable[str], pressure_pa: float) -> None:
        """Want setpoint ``pressure_pa`` [Pa gauge] on ``channels``."""
        for ch in channels:
            self.setpoint_pa[ch] = pressure_pa

    def set_charge(self, channels: Iterable[str], charge: bool) -> None:
        """Want the directional valves of ``channels`` charging (True) or venting (False)."""
        for ch in channels:
            self.charge[ch] = charge

    def target_pa(self, channel: str) -> float:
        """Line pressure the channel heads for [Pa gauge]: setpoint when charged, else 0."""
        sp = self.setpoint_pa.get(channel)
        return (sp or 0.0) if self.charge.get(channel) else 0.0

    def add_row(
        self,
        m: Measurements,
        quantity: str,
        value: float,
        unit: str,
        condition: dict[str, float] | None = None,
        note: str = "",
    ) -> None:
        """Record a result row stamped ``m.time_s``."""
        self.results.append(
            ResultRow(self.sequence, quantity, dict(condition or {}), value, unit, m.time_s, note)
        )

    def warn(self, message: str) -> None:
        """Remember a non-fatal problem (reported in the final status message)."""
        self.warnings.append(message)


def gauge_pa(m: Measurements, channels: Iterable[str]) -> float:
    """Mean gauge line pressure of ``channels`` [Pa] (absolute transducer reading - P_ATM_PA).

    :raises MeasurementError: when a channel is missing from the measurements.
    """
    values = []
    for ch in channels:
        if ch not in m.channel_pressure_pa:
            raise MeasurementError(
                f"channel_pressure_pa has no channel '{ch}' (has {sorted(m.channel_pressure_pa)})"
            )
        values.append(float(m.channel_pressure_pa[ch]) - P_ATM_PA)
    return sum(values) / len(values)


def laser_m(m: Measurements, laser: str) -> float:
    """Reading of one laser [m]; nan when out of range.

    :raises MeasurementError: when the laser is missing from the measurements.
    """
    if laser not in m.laser_distance_m:
        raise MeasurementError(
            f"laser_distance_m has no laser '{laser}' (has {sorted(m.laser_distance_m)})"
        )
    value = float(m.laser_distance_m[laser])
    return value if math.isfinite(value) else math.nan


def _update_detector(
    detector: ContactDetector, m: Measurements, channels: Iterable[str], moments: list[float]
) -> Detection | None:
    """One sample of the contact/stall detector from the measurements."""
    return detector.update(
        m.time_s,
        gauge_pa(m, channels),
        _segments(m.segment_velocity_rad_s, "segment_velocity_rad_s"),
        moments,
    )


def _segments(values: object, name: str) -> list[float]:
    try:
        out = [float(v) for v in values]  # type: ignore[attr-defined]
    except TypeError:
        raise MeasurementError(f"{name} must be a sequence of 9 numbers") from None
    if len(out) != 9:
        raise MeasurementError(f"{name} has {len(out)} values, needs 9 (chamber order)")
    return out


@dataclass(frozen=True)
class StepResult:
    """What a tick did: still running, done, or failed with an outcome."""

    done: bool = False
    outcome: Outcome | None = None
    message: str = ""


RUNNING = StepResult()
DONE = StepResult(done=True)


def _expired(ctx: Context, policy: str, text: str) -> StepResult:
    """A step's time ran out: end the sequence with TIMEOUT (``policy == "fail"``) or warn and
    go on to the next step (``"continue"``)."""
    if policy == "fail":
        return StepResult(True, Outcome.TIMEOUT, text)
    ctx.warn(text)
    return DONE


class Runner:
    """Base runner: instantaneous step."""

    detail = ""
    """Stable one-line description of what the step is doing (changes only on sub-phases)."""

    def __init__(self, step: Step) -> None:
        self.step = step
        self.t0_s = 0.0

    def start(self, ctx: Context, m: Measurements) -> None:
        """Called once, on the tick the step begins."""
        self.t0_s = m.time_s

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        """Called every tick from the first one on."""
        return DONE

    def fraction(self, now_s: float) -> float:
        """Part of the step done, in [0, 1]."""
        return 0.0


class SetPressureRunner(Runner):
    step: SetPressureStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.set_pressure(self.step.channels, self.step.pressure_pa)
        if self.step.charge is not None:
            ctx.set_charge(self.step.channels, self.step.charge)


class DirectionalRunner(Runner):
    step: DirectionalStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.set_charge(self.step.channels, self.step.charge)
        if not self.step.charge and set(self.step.channels) & set(FINGER_CHANNELS):
            ctx.grasped = False


class RigRunner(Runner):
    step: RigStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.rig["object_mounted"] = self.step.object_mounted


class VentRunner(Runner):
    step: VentStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.set_charge(self.step.channels, False)
        if set(self.step.channels) & set(FINGER_CHANNELS):
            ctx.grasped = False


class ReleaseRunner(VentRunner):
    """Vent, and set the setpoints to 0."""

    step: ReleaseStep  # type: ignore[assignment]

    def start(self, ctx: Context, m: Measurements) -> None:
        ctx.set_pressure(self.step.channels, 0.0)
        super().start(ctx, m)


class HoldRunner(Runner):
    step: HoldStep

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        return DONE if m.time_s - self.t0_s >= self.step.duration_s - _EPS_S else RUNNING

    def fraction(self, now_s: float) -> float:
        d = self.step.duration_s
        return 1.0 if d <= 0.0 else min(1.0, max(0.0, (now_s - self.t0_s) / d))


class RampRunner(Runner):
    step: RampStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        s = self.step
        self.from_pa = {
            ch: s.from_pa if s.from_pa is not None else (ctx.setpoint_pa.get(ch) or 0.0)
            for ch in s.channels
        }
        span_pa = max(abs(s.to_pa - p) for p in self.from_pa.values())
        if s.duration_s is not None:
            self.duration_s = s.duration_s
        else:
            self.duration_s = span_pa / s.rate_pa_s if s.rate_pa_s else 0.0
        self.rate_kpa_s = span_pa / KPA / self.duration_s if self.duration_s > 0 else math.inf
        self.condition = {"rate_kpa_s": self.rate_kpa_s} if math.isfinite(self.rate_kpa_s) else {}
        if s.charge is not None:
            ctx.set_charge(s.channels, s.charge)
        self.detector = ContactDetector(s.detect_contact) if s.detect_contact else None
        self.detected = False
        self.enveloped = False
        self._envelope_onset: tuple[float, float] | None = None
        self.detail = "ramping" + (" (detecting contact)" if self.detector else "")

    def _track_envelopment(self, ctx: Context, m: Measurements, moments: list[float]) -> None:
        """Record when *every* segment presses on the object (the enveloping grip of 001
        Sec. 4.3.1, "accomplished at approximately 43 kPa"), held for ``contact_time_s``."""
        cfg = self.step.detect_contact
        if cfg is None or cfg.moment_threshold_nm is None or self.enveloped:
            return
        if all(math.isfinite(x) and x > cfg.moment_threshold_nm for x in moments):
            if self._envelope_onset is None:
                self._envelope_onset = (m.time_s, gauge_pa(m, self.step.channels))
            t0, p0 = self._envelope_onset
            if m.time_s - t0 >= cfg.contact_time_s - 1e-12:
                self.enveloped = True
                ctx.add_row(m, "enveloping_grip_pressure", p0, "Pa", self.condition, "all segments")
        else:
            self._envelope_onset = None

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        f = self.fraction(m.time_s)
        for ch in s.channels:
            ctx.setpoint_pa[ch] = self.from_pa[ch] + (s.to_pa - self.from_pa[ch]) * f
        if self.detector is not None:
            moments = _segments(m.segment_moment_nm, "segment_moment_nm")
            self._track_envelopment(ctx, m, moments)
        if self.detector is not None and not self.detected:
            hit = _update_detector(self.detector, m, s.channels, moments)
            if hit is not None:
                self.detected = True
                ctx.grasped = True
                ctx.add_row(
                    m,
                    "first_contact_pressure",
                    hit.onset_pressure_pa,
                    "Pa",
                    self.condition,
                    hit.kind,
                )
                self.detail = f"ramping ({hit.kind} detected)"
                if s.stop_on_contact:
                    return DONE
        if f >= 1.0:
            if self.detector is not None and not self.detected:
                if s.on_no_contact == "fail":
                    return StepResult(True, Outcome.TIMEOUT, "ramp ended with no contact")
                ctx.warn(f"{s.name}: no contact detected")
            return DONE
        return RUNNING

    def fraction(self, now_s: float) -> float:
        if self.duration_s <= 0.0:
            return 1.0
        return min(1.0, max(0.0, (now_s - self.t0_s + _EPS_S) / self.duration_s))


class WaitRunner(Runner):
    step: WaitStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        s = self.step
        self.detector = ContactDetector(s.contact) if s.contact is not None else None
        self.window: deque[tuple[float, float]] = deque()
        self.detail = f"waiting for {s.condition}"

    def _met(self, ctx: Context, m: Measurements) -> bool:
        s = self.step
        if s.condition in ("contact", "stall"):
            if self.detector is None:  # built in start() for these conditions
                return False
            moments = _segments(m.segment_moment_nm, "segment_moment_nm")
            hit = _update_detector(self.detector, m, s.channels, moments)
            if hit is not None:
                ctx.grasped = True
                return True
            return False
        if s.condition == "angle":
            angles = _segments(m.segment_angle_rad, "segment_angle_rad")
            sel = [angles[i] for i in s.segments]
            if s.compare == "above":
                ok = [a >= s.angle_rad for a in sel]
            else:
                ok = [a <= s.angle_rad for a in sel]
            return all(ok) if s.mode == "all" else any(ok)
        if s.condition == "pressure_reached":
            return all(
                abs(gauge_pa(m, (ch,)) - ctx.target_pa(ch)) <= s.tolerance_pa for ch in s.channels
            )
        if s.condition == "time":
            return m.time_s - ctx.start_time_s >= s.elapsed_s - _EPS_S
        # settled: spread of the laser over a full window below tolerance
        d = laser_m(m, s.laser)
        if math.isnan(d):
            self.window.clear()
            return False
        self.window.append((m.time_s, d))
        while self.window and self.window[0][0] < m.time_s - s.window_s - _EPS_S:
            self.window.popleft()
        values = [v for _, v in self.window]
        full = m.time_s - self.window[0][0] >= s.window_s - 2 * _EPS_S
        return full and max(values) - min(values) <= s.tolerance_m

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        if self._met(ctx, m):
            return DONE
        if s.timeout_s is not None and m.time_s - self.t0_s >= s.timeout_s - _EPS_S:
            return _expired(
                ctx, s.on_timeout, f"{s.name}: no {s.condition} within timeout_s={s.timeout_s:g}"
            )
        return RUNNING

    def fraction(self, now_s: float) -> float:
        t = self.step.timeout_s
        return 0.0 if t is None else min(1.0, max(0.0, (now_s - self.t0_s) / t))


class ResponseTimeRunner(Runner):
    """001_48d883bd2c40a80c.txt Sec. 4.2: directional-valve step, laser follows the fingertip."""

    step: ResponseTimeStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        s = self.step
        ctx.set_pressure(s.channels, s.pressure_pa)
        ctx.set_charge(s.channels, False)
        self.stage = "settle"
        self.t_stage_s = m.time_s
        self.times: list[float] = []
        self.values: list[float] = []
        self.joint_times: list[float] = []
        self.segment_angles: list[tuple[float, float, float]] = []
        self.detail = "regulator settling, lines vented"

    def _measure(self, ctx: Context, m: Measurements, quantity: str) -> None:
        """Rows of one charge (``response_time``) or vent (``vent_response_time``) stage.

        The charge: 001 Sec. 4.2 follows each finger segment with the laser, and the three
        segments are charged in parallel, so the finger has responded when its slowest segment
        has: ``response_time`` (Table 2) is the largest of the ``segment_response_time`` rows
        (the root's, 001 Fig. 12). The fingertip laser's own rise is the
        ``fingertip_response_time`` row (reported): it saturates as the finger curls (the
        displacement along the beam stops growing), so it is not the gripper's response. A
        gripper without three segment angles gets the laser's rise as ``response_time``.
        """
        s = self.step
        condition = {"pressure_kpa": s.pressure_pa / KPA}
        per_segment: list[float] = []
        if quantity == "response_time" and len(self.joint_times) >= 3:
            try:
                per_segment = segment_response_times_s(
                    self.joint_times, self.segment_angles, self.t_stage_s, s.fraction
                )
            except MetricError as exc:
                ctx.warn(f"{s.name}: segment_response_time: {exc}")
        laser_quantity = "fingertip_response_time" if per_segment else quantity
        try:
            value = response_time_s(self.times, self.values, self.t_stage_s, s.fraction)
            ctx.add_row(m, laser_quantity, value, "s", condition)
        except MetricError as exc:
            ctx.add_row(m, laser_quantity, math.nan, "s", condition, str(exc))
            ctx.warn(f"{s.name}: {laser_quantity}: {exc}")
        if not per_segment:
            return
        for segment, value in enumerate(per_segment, start=1):
            ctx.add_row(
                m, "segment_response_time", value, "s", {**condition, "segment": float(segment)}
            )
        if all(math.isfinite(v) for v in per_segment):
            ctx.add_row(m, quantity, max(per_segment), "s", condition, "slowest segment")
        else:
            note = "a segment gave no response time"
            ctx.add_row(m, quantity, math.nan, "s", condition, note)
            ctx.warn(f"{s.name}: {quantity}: {note}")

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        self.times.append(m.laser_time_s.get(s.laser, m.time_s))
        self.values.append(laser_m(m, s.laser))
        if len(m.segment_angle_rad) >= 3:
            self.joint_times.append(m.joint_time_s if m.joint_time_s is not None else m.time_s)
            self.segment_angles.append(tuple(m.segment_angle_rad[:3]))
        dt = m.time_s - self.t_stage_s
        if self.stage == "settle" and dt >= s.settle_s - _EPS_S:
            ctx.set_charge(s.channels, True)
            self.stage, self.t_stage_s = "charged", m.time_s
            self.detail = "lines charged, measuring"
        elif self.stage == "charged" and dt >= s.hold_s - _EPS_S:
            self._measure(ctx, m, "response_time")
            ctx.set_charge(s.channels, False)
            keep = max(0, len(self.times) - 10)  # the last charged samples are the vent baseline
            self.times, self.values = self.times[keep:], self.values[keep:]
            self.joint_times, self.segment_angles = [], []
            self.stage, self.t_stage_s = "vented", m.time_s
            self.detail = "lines vented, measuring"
        elif self.stage == "vented" and dt >= s.vent_s - _EPS_S:
            self._measure(ctx, m, "vent_response_time")
            return DONE
        return RUNNING

    def fraction(self, now_s: float) -> float:
        s = self.step
        total = s.settle_s + s.hold_s + s.vent_s
        return min(1.0, max(0.0, (now_s - self.t0_s) / total))


class LoadTestRunner(Runner):
    """001_48d883bd2c40a80c.txt Sec. 4.3.1: first-order pull until the sphere separates."""

    step: LoadTestPointStep
    DROPOUT_SAMPLES = 3
    """Consecutive out-of-range object-laser readings during a pull that count as separation."""

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        s = self.step
        ctx.set_pressure(s.grip_channels, s.pressure_pa)
        ctx.set_charge(s.grip_channels, True)
        ctx.set_pressure((s.pull_channel,), 0.0)
        ctx.set_charge((s.pull_channel,), False)
        self.stage = "settle"
        self.t_stage_s = m.time_s
        self.samples: deque[float] = deque(maxlen=10)
        self.reference_m = math.nan
        self.max_tension_n = -math.inf
        self.dropouts = 0
        self.seated_since_s: float | None = None
        self.detail = "grip settling"

    def _release_pull(self, ctx: Context, m: Measurements) -> None:
        ctx.set_pressure((self.step.pull_channel,), 0.0)
        ctx.set_charge((self.step.pull_channel,), False)
        self.stage, self.t_stage_s = "reseat", m.time_s
        self.detail = "pull released, waiting for reseat"

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        d = laser_m(m, s.laser)
        dt = m.time_s - self.t_stage_s
        condition = {"pressure_kpa": s.pressure_pa / KPA}
        if self.stage == "settle":
            if not math.isnan(d):
                self.samples.append(d)
            if dt >= s.settle_s - _EPS_S:
                if not self.samples:
                    return StepResult(
                        True, Outcome.ERROR, f"{s.name}: laser '{s.laser}' out of range at settle"
                    )
                self.reference_m = statistics.median(self.samples)
                ctx.set_charge((s.pull_channel,), True)
                self.stage, self.t_stage_s = "pull", m.time_s
                self.detail = "pulling"
            return RUNNING
        if self.stage == "pull":
            # first-order pull setpoint, 001 Sec. 4.3.1 ("a first-order signal ... slowly")
            ctx.setpoint_pa[s.pull_channel] = s.pull_target_pa * (
                1.0 - math.exp(-dt / s.pull_time_constant_s)
            )
            if math.isfinite(m.tension_n):
                self.max_tension_n = max(self.max_tension_n, float(m.tension_n))
            self.dropouts = self.dropouts + 1 if math.isnan(d) else 0
            slipped = (
                not math.isnan(d) and abs(d - self.reference_m) > s.slip_threshold_m
            ) or self.dropouts >= self.DROPOUT_SAMPLES
            force = self.max_tension_n if math.isfinite(self.max_tension_n) else math.nan
            if slipped:
                ctx.add_row(m, "gripping_force", force, "N", condition)
                self._release_pull(ctx, m)
            elif dt >= s.pull_timeout_s - _EPS_S:
                note = f"no slip within pull_timeout_s={s.pull_timeout_s:g}"
                ctx.add_row(m, "gripping_force_lower_bound", force, "N", condition, note)
                ctx.warn(f"{s.name}: {note}")
                self._release_pull(ctx, m)
            return RUNNING
        # reseat
        if not math.isnan(d) and abs(d - self.reference_m) <= s.reseat_tolerance_m:
            if self.seated_since_s is None:
                self.seated_since_s = m.time_s
            if m.time_s - self.seated_since_s >= s.reseat_hold_s - _EPS_S:
                return DONE
        else:
            self.seated_since_s = None
        if dt >= s.reseat_timeout_s - _EPS_S:
            text = f"{s.name}: no reseat within reseat_timeout_s={s.reseat_timeout_s:g}"
            return _expired(ctx, s.on_reseat_timeout, text)
        return RUNNING

    def fraction(self, now_s: float) -> float:
        s = self.step
        base = {"settle": 0.0, "pull": 0.3, "reseat": 0.8}[self.stage]
        span = {"settle": s.settle_s, "pull": s.pull_timeout_s, "reseat": s.reseat_timeout_s}
        width = {"settle": 0.3, "pull": 0.5, "reseat": 0.2}[self.stage]
        frac = min(1.0, max(0.0, (now_s - self.t_stage_s) / span[self.stage]))
        return base + width * frac


_RUNNERS: dict[type, type[Runner]] = {
    SetPressureStep: SetPressureRunner,
    DirectionalStep: DirectionalRunner,
    RigStep: RigRunner,
    VentStep: VentRunner,
    ReleaseStep: ReleaseRunner,
    HoldStep: HoldRunner,
    RampStep: RampRunner,
    WaitStep: WaitRunner,
    ResponseTimeStep: ResponseTimeRunner,
    LoadTestPointStep: LoadTestRunner,
}


def register_runner(step_type: type, runner_type: type[Runner]) -> None:
    """Add the runner of a step kind defined outside this module (a :class:`StepExtension`
    of :mod:`sequences`, e.g. :mod:`voltage_steps`)."""
    _RUNNERS[step_type] = runner_type


def make_runner(step: Step) -> Runner:
    """The runner for one step record."""
    return _RUNNERS[type(step)](step)
