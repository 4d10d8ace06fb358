"""Voltage step kinds for the sequencer: the DEA bench's sequences as data.

The same :class:`~soft_gripper_ros.control.sequencer.GraspSequencer` runs them: these kinds are
a :class:`~soft_gripper_ros.control.sequences.StepExtension` (parsed from the same YAML schema,
units in the keys: ``voltage_kv``, ``rate_kv_s``, ``step_g``, ``slip_threshold_mm``, converted to
SI on load) and their runners are registered with :func:`runners.register_runner`. They talk to
the bench through two plain key maps, so the pneumatic steps and their tests are untouched:

* commands, :attr:`Context.aux` -> ``ValveCommands.aux`` (sent when a value changes):
  ``voltage_v/<ch>`` [V] (HV amplifier setpoint of channel ``ch``), ``hv/arm`` (bool: arm /
  disarm the amplifier's interlock), ``rig/object`` (object name on the rig, ``none``),
  ``rig/support`` (bool: the object rests on the rig's support), ``rig/payload_kg`` [kg];
* measurements, ``Measurements.aux``: ``hv/voltage_v/<ch>`` [V], ``hv/current_a/<ch>`` [A],
  ``hv/tripped`` (bool), ``dea/angle_rad`` and ``dea/tip_m`` (per finger), ``dea/grasp``
  (mapping of the plant's ``/dea/grasp`` labels), ``camera/angle_rad/<chain>`` and
  ``camera/tip_m/<chain>`` (the camera's measurement; nan when a marker is out of frame).

Kinds (besides the common ``kind`` / ``name``):

* ``arm`` / ``disarm``: the amplifier's key switch (disarm also sets every known channel to 0 V);
* ``set_voltage``: ``channels``, ``voltage_kv``;
* ``ramp_voltage``: ``channels``, ``to_kv``, ``from_kv`` (default the current setpoint) and one
  of ``rate_kv_s`` / ``duration_s`` (linear, one setpoint per tick);
* ``rig_object``: ``object`` (a name of the plant's object table or ``none``), ``support``;
* ``measure_bending``: ``settle_s`` then rows ``tip_displacement`` [m], ``bending_angle`` [rad]
  (plant joint state, mean of the fingers), ``camera_tip_displacement`` [m],
  ``camera_bending_angle`` [rad] (the camera's chain ``camera_chain``), ``output_voltage`` [V],
  condition ``{"voltage_kv": setpoint}``;
* ``measure_grip``: rows ``normal_force`` [N] (mean per finger), ``holding_capacity`` [N]
  (friction limit of the grip), ``fingers_in_contact``; marks the sequence GRASPED when every
  finger touches;
* a running ``ramp_voltage``, ``measure_*`` or ``payload_test`` step ends the sequence FAILED
  (ERROR) when the amplifier reports a trip (``hv/tripped``; the cancel action then applies);
* ``payload_test``: the rig's support is removed, ``settle_s``, then ``step_g`` of payload every
  ``interval_s`` until the object slips (its height drops by more than ``slip_threshold_mm`` or
  the plant reports it not held): rows ``max_payload`` [kg] (the last payload held) and
  ``max_object_mass`` [kg] (object + that payload); ``max_g`` reached without slip gives
  ``max_payload_lower_bound``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.control.outcomes import Outcome
from soft_gripper_ros.control.runners import (
    DONE,
    RUNNING,
    Context,
    MeasurementError,
    Runner,
    StepResult,
    register_runner,
)
from soft_gripper_ros.control.sequences import StepExtension, StepFields
from soft_gripper_ros.control.types import Measurements
from soft_gripper_ros.fields import NO_VALUE, REQUIRED, Field

KV = 1000.0
"""V per kV."""

G_KG = 1e-3
"""kg per g."""

MAX_VOLTAGE_KV = 100.0
"""Largest voltage a sequence may command [kV] (a range check; the amplifier clamps at its own
maximum and reports it)."""

DEFAULT_CHANNELS = ("hv",)
"""The DEA bench's amplifier channel (the three fingers in parallel, 000 Sec. 3.2.3)."""

_EPS_S = 1e-9


def _field(name: str, default: Any = REQUIRED, unit: str = "", description: str = "", **kw: Any):
    return Field(name, default, description, unit=unit, **kw)


_CHANNELS = _field(
    "channels",
    list(DEFAULT_CHANNELS),
    description="HV amplifier channels",
    type=list,
    item=str,
    min_length=1,
    unique=True,
)
_VOLTAGE: dict[str, Any] = {"type": float, "unit": "kV", "low": 0.0, "high": MAX_VOLTAGE_KV}
_DURATION: dict[str, Any] = {"type": float, "unit": "s", "low": 0.0, "high": 3600.0}

VOLTAGE_STEP_SPECS: dict[str, tuple[Field, ...]] = {
    "arm": (),
    "disarm": (),
    "set_voltage": (
        _CHANNELS,
        _field("voltage_kv", description="amplifier output setpoint", **_VOLTAGE),
    ),
    "ramp_voltage": (
        _CHANNELS,
        _field("to_kv", description="final setpoint", **_VOLTAGE),
        _field(
            "from_kv",
            None,
            description="start setpoint (none = current)",
            optional=True,
            **_VOLTAGE,
        ),
        _field(
            "rate_kv_s",
            None,
            "kV/s",
            "ramp rate (or duration_s)",
            type=float,
            low=0.0,
            high=1e4,
            low_open=True,
            optional=True,
        ),
        _field(
            "duration_s",
            None,
            description="ramp duration (or rate_kv_s)",
            optional=True,
            **_DURATION,
        ),
    ),
    "rig_object": (
        _field(
            "object",
            description="object on the rig (plant object table) or 'none'",
            type=str,
            min_length=1,
        ),
        _field("support", True, description="the object rests on the rig's support", type=bool),
    ),
    "measure_bending": (
        _CHANNELS,
        _field("settle_s", 0.0, description="hold before measuring", **_DURATION),
        _field("camera_chain", "f0", description="camera marker chain measured", type=str),
    ),
    "measure_grip": (_field("settle_s", 0.0, description="hold before measuring", **_DURATION),),
    "payload_test": (
        _field(
            "step_g",
            0.5,
            "g",
            "payload added per increment",
            type=float,
            low=0.0,
            high=1000.0,
            low_open=True,
        ),
        _field("interval_s", 0.5, description="time between increments", **_DURATION),
        _field(
            "max_g",
            50.0,
            "g",
            "largest payload tried",
            type=float,
            low=0.0,
            high=1e4,
            low_open=True,
        ),
        _field("settle_s", 0.5, description="hold after removing the support", **_DURATION),
        _field(
            "slip_threshold_mm",
            2.0,
            "mm",
            "drop of the object that means slip",
            type=float,
            low=0.0,
            high=100.0,
            low_open=True,
        ),
    ),
}
"""Fields of every voltage step kind (default, unit, range, description)."""


# --------------------------------------------------------------------------- step records


@dataclass(frozen=True)
class ArmStep:
    """The amplifier's key switch: ``armed`` True arms, False disarms (and zeroes setpoints)."""

    name: str
    armed: bool


@dataclass(frozen=True)
class SetVoltageStep:
    """Amplifier setpoints [V] of ``channels`` (instantaneous)."""

    name: str
    channels: tuple[str, ...]
    voltage_v: float


@dataclass(frozen=True)
class RampVoltageStep:
    """Linear setpoint ramp to ``to_v`` [V] (one of ``rate_v_s`` / ``duration_s``)."""

    name: str
    channels: tuple[str, ...]
    to_v: float
    from_v: float | None = None
    rate_v_s: float | None = None
    duration_s: float | None = None


@dataclass(frozen=True)
class RigObjectStep:
    """Put ``object`` on the rig (``none`` takes it away); ``support`` under it."""

    name: str
    object: str
    support: bool = True


@dataclass(frozen=True)
class MeasureBendingStep:
    """Bending rows after ``settle_s`` (module doc)."""

    name: str
    channels: tuple[str, ...]
    settle_s: float = 0.0
    camera_chain: str = "f0"


@dataclass(frozen=True)
class MeasureGripStep:
    """Grip rows after ``settle_s`` (module doc)."""

    name: str
    settle_s: float = 0.0


@dataclass(frozen=True)
class PayloadTestStep:
    """Add payload until the object slips (module doc); SI units."""

    name: str
    step_kg: float = 0.5e-3
    interval_s: float = 0.5
    max_kg: float = 50e-3
    settle_s: float = 0.5
    slip_threshold_m: float = 2e-3


# --------------------------------------------------------------------------- parsing


def _parse(kind: str, f: StepFields, name: str) -> list[Any]:
    if kind in ("arm", "disarm"):
        return [ArmStep(name, kind == "arm")]
    if kind == "set_voltage":
        return [SetVoltageStep(name, tuple(f.get("channels")), f.get("voltage_kv") * KV)]
    if kind == "ramp_voltage":
        if f.has("rate_kv_s") == f.has("duration_s"):
            raise f.where.error("", NO_VALUE, "must have exactly one of rate_kv_s and duration_s")
        rate = f.get("rate_kv_s")
        return [
            RampVoltageStep(
                name,
                tuple(f.get("channels")),
                f.get("to_kv") * KV,
                f.get("from_kv") * KV if f.has("from_kv") else None,
                None if rate is None else rate * KV,
                f.get("duration_s"),
            )
        ]
    if kind == "rig_object":
        return [RigObjectStep(name, f.get("object").strip(), f.get("support"))]
    if kind == "measure_bending":
        return [
            MeasureBendingStep(
                name, tuple(f.get("channels")), f.get("settle_s"), f.get("camera_chain")
            )
        ]
    if kind == "measure_grip":
        return [MeasureGripStep(name, f.get("settle_s"))]
    return [
        PayloadTestStep(
            name,
            f.get("step_g") * G_KG,
            f.get("interval_s"),
            f.get("max_g") * G_KG,
            f.get("settle_s"),
            f.get("slip_threshold_mm") * 1e-3,
        )
    ]


VOLTAGE_STEPS = StepExtension("voltage", VOLTAGE_STEP_SPECS, _parse)
"""The extension to pass to :func:`sequences.load_sequences` for the DEA bench."""


def step_channels(steps: Iterable[Any]) -> set[str]:
    """Every amplifier channel the steps command (to check them against a bench's channels)."""
    out: set[str] = set()
    for s in steps:
        out.update(getattr(s, "channels", ()) if isinstance(s, _VOLTAGE_RECORDS) else ())
    return out


# --------------------------------------------------------------------------- runners


def voltage_key(channel: str) -> str:
    """The command key of a channel's setpoint."""
    return f"voltage_v/{channel}"


def _aux(m: Measurements, key: str) -> Any:
    if key not in m.aux:
        raise MeasurementError(f"measurement {key!r} missing (has {sorted(m.aux)})")
    return m.aux[key]


def _mean(values: Any, key: str) -> float:
    try:
        xs = [float(v) for v in values]
    except TypeError:
        raise MeasurementError(f"measurement {key!r} must be a sequence of numbers") from None
    if not xs:
        raise MeasurementError(f"measurement {key!r} is empty")
    return sum(xs) / len(xs)


def _tripped(m: Measurements, name: str) -> StepResult | None:
    """FAILED (ERROR) when the amplifier reports a trip: the sequence cannot go on."""
    if m.aux.get("hv/tripped"):
        return StepResult(
            True, Outcome.ERROR, f"{name}: the HV amplifier tripped (see /diagnostics)"
        )
    return None


class ArmRunner(Runner):
    step: ArmStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        if not self.step.armed:
            for key in ctx.aux:
                if key.startswith("voltage_v/"):
                    ctx.aux[key] = 0.0
        ctx.aux["hv/arm"] = self.step.armed


class SetVoltageRunner(Runner):
    step: SetVoltageStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        for ch in self.step.channels:
            ctx.aux[voltage_key(ch)] = self.step.voltage_v


class RampVoltageRunner(Runner):
    step: RampVoltageStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        s = self.step
        self.from_v = {
            ch: s.from_v if s.from_v is not None else float(ctx.aux.get(voltage_key(ch)) or 0.0)
            for ch in s.channels
        }
        span = max(abs(s.to_v - v) for v in self.from_v.values())
        if s.duration_s is not None:
            self.duration_s = s.duration_s
        else:
            self.duration_s = span / s.rate_v_s if s.rate_v_s else 0.0
        self.detail = "ramping the voltage"

    def fraction(self, now_s: float) -> float:
        if self.duration_s <= 0.0:
            return 1.0
        return min(1.0, max(0.0, (now_s - self.t0_s + _EPS_S) / self.duration_s))

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        failed = _tripped(m, self.step.name)
        if failed is not None:
            return failed
        f = self.fraction(m.time_s)
        for ch in self.step.channels:
            v0 = self.from_v[ch]
            ctx.aux[voltage_key(ch)] = v0 + (self.step.to_v - v0) * f
        return DONE if f >= 1.0 else RUNNING


class RigObjectRunner(Runner):
    step: RigObjectStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.aux["rig/object"] = self.step.object
        ctx.aux["rig/support"] = self.step.support
        ctx.aux["rig/payload_kg"] = 0.0
        ctx.grasped = False


class _SettleRunner(Runner):
    """Wait ``settle_s``, then :meth:`measure` once."""

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        self.detail = "settling"

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        failed = _tripped(m, self.step.name)
        if failed is not None:
            return failed
        if m.time_s - self.t0_s < self.step.settle_s - _EPS_S:
            return RUNNING
        self.measure(ctx, m)
        return DONE

    def fraction(self, now_s: float) -> float:
        d = self.step.settle_s
        return 1.0 if d <= 0.0 else min(1.0, max(0.0, (now_s - self.t0_s) / d))

    def measure(self, ctx: Context, m: Measurements) -> None:
        raise NotImplementedError


class MeasureBendingRunner(_SettleRunner):
    step: MeasureBendingStep

    def measure(self, ctx: Context, m: Measurements) -> None:
        s = self.step
        setpoint = float(ctx.aux.get(voltage_key(s.channels[0])) or 0.0)
        cond = {"voltage_kv": round(setpoint / KV, 6)}
        ctx.add_row(m, "tip_displacement", _mean(_aux(m, "dea/tip_m"), "dea/tip_m"), "m", cond)
        angle = _mean(_aux(m, "dea/angle_rad"), "dea/angle_rad")
        ctx.add_row(m, "bending_angle", angle, "rad", cond)
        for quantity, key, unit in (
            ("camera_tip_displacement", f"camera/tip_m/{s.camera_chain}", "m"),
            ("camera_bending_angle", f"camera/angle_rad/{s.camera_chain}", "rad"),
        ):
            value = float(m.aux.get(key, math.nan))
            note = "" if math.isfinite(value) else "no camera measurement (marker out of frame?)"
            ctx.add_row(m, quantity, value, unit, cond, note)
        volts = [float(m.aux.get(f"hv/voltage_v/{ch}", math.nan)) for ch in s.channels]
        ctx.add_row(m, "output_voltage", sum(volts) / len(volts), "V", cond)


def _grasp(m: Measurements) -> Mapping[str, float]:
    g = _aux(m, "dea/grasp")
    if not isinstance(g, Mapping):
        raise MeasurementError("measurement 'dea/grasp' must be a mapping")
    return g


def _fingers(g: Mapping[str, float], prefix: str) -> list[float]:
    return [float(v) for k, v in sorted(g.items()) if k.startswith(prefix)]


class MeasureGripRunner(_SettleRunner):
    step: MeasureGripStep

    def measure(self, ctx: Context, m: Measurements) -> None:
        g = _grasp(m)
        forces = _fingers(g, "normal_force_n.")
        contact = _fingers(g, "in_contact.")
        if not forces:
            raise MeasurementError("dea/grasp has no normal_force_n.<finger> values")
        ctx.add_row(m, "normal_force", sum(forces) / len(forces), "N", {}, "mean per finger")
        ctx.add_row(m, "holding_capacity", float(g.get("capacity_n", math.nan)), "N", {})
        n = sum(1 for c in contact if c >= 0.5)
        ctx.add_row(m, "fingers_in_contact", float(n), "", {})
        if contact and n == len(contact):
            ctx.grasped = True


class PayloadTestRunner(Runner):
    step: PayloadTestStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.aux["rig/support"] = False
        ctx.aux["rig/payload_kg"] = 0.0
        self.payload_kg = 0.0
        self.stage = "settle"
        self.t_stage_s = m.time_s
        self.reference_m = math.nan
        self.detail = "support removed, settling"

    def _slipped(self, g: Mapping[str, float]) -> bool:
        z = float(g.get("object_z_m", math.nan))
        if float(g.get("held", 1.0)) < 0.5:
            return True
        return math.isfinite(z) and self.reference_m - z > self.step.slip_threshold_m

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        failed = _tripped(m, s.name)
        if failed is not None:
            return failed
        g = _grasp(m)
        dt = m.time_s - self.t_stage_s
        if self.stage == "settle":
            if dt < s.settle_s - _EPS_S:
                return RUNNING
            if self._slipped_before_load(g):
                ctx.add_row(m, "max_payload", 0.0, "kg", {}, "object not held without support")
                ctx.grasped = False
                return DONE
            self.reference_m = float(g.get("object_z_m", math.nan))
            self.stage, self.t_stage_s = "load", m.time_s
            self.detail = "adding payload"
            return RUNNING
        mass = float(g.get("object_mass_kg", math.nan))
        if self._slipped(g):
            held = max(0.0, self.payload_kg - s.step_kg)
            note = f"slipped at {self.payload_kg / G_KG:g} g payload"
            ctx.add_row(m, "max_payload", held, "kg", {}, note)
            ctx.add_row(m, "max_object_mass", mass + held, "kg", {}, note)
            ctx.grasped = False
            return DONE
        if dt >= s.interval_s - _EPS_S:
            if self.payload_kg + s.step_kg > s.max_kg + 1e-12:
                note = f"no slip up to max_g={s.max_kg / G_KG:g}"
                ctx.add_row(m, "max_payload_lower_bound", self.payload_kg, "kg", {}, note)
                ctx.warn(f"{s.name}: {note}")
                return DONE
            self.payload_kg += s.step_kg
            ctx.aux["rig/payload_kg"] = self.payload_kg
            self.t_stage_s = m.time_s
        return RUNNING

    def _slipped_before_load(self, g: Mapping[str, float]) -> bool:
        return float(g.get("held", 1.0)) < 0.5

    def fraction(self, now_s: float) -> float:
        s = self.step
        if self.stage == "settle":
            return 0.0
        return min(1.0, self.payload_kg / s.max_kg)


_VOLTAGE_RECORDS = (SetVoltageStep, RampVoltageStep, MeasureBendingStep)

for _step, _runner in (
    (ArmStep, ArmRunner),
    (SetVoltageStep, SetVoltageRunner),
    (RampVoltageStep, RampVoltageRunner),
    (RigObjectStep, RigObjectRunner),
    (MeasureBendingStep, MeasureBendingRunner),
    (MeasureGripStep, MeasureGripRunner),
    (PayloadTestStep, PayloadTestRunner),
):
    register_runner(_step, _runner)

__all__ = [
    "VOLTAGE_STEPS",
    "VOLTAGE_STEP_SPECS",
    "ArmStep",
    "MeasureBendingStep",
    "MeasureGripStep",
    "PayloadTestStep",
    "RampVoltageStep",
    "RigObjectStep",
    "SetVoltageStep",
    "step_channels",
    "voltage_key",
]
