"""Step kinds of the variable-stiffness bench (002_355e6b7c7f7f9547.txt): its sequences as data.

The same :class:`~soft_gripper_ros.control.sequencer.GraspSequencer` runs them. The pneumatic
steps of :mod:`soft_gripper_ros.control.sequences` (``set_pressure``, ``ramp``, ``vent``,
``release``, ``wait`` ... on the bench's channels, ``load_sequences(..., channels=("pa",
"vac"))``) drive the actuator; these kinds are a
:class:`~soft_gripper_ros.control.sequences.StepExtension` (units in the keys: ``vacuum_kpa``,
``probe_nm``, ``step_g``, converted to SI on load) whose runners are registered with
:func:`runners.register_runner`. They talk to the bench through the sequencer's channel state
and two key maps:

* commands: the vacuum channel's setpoint [Pa gauge, <= 0] and valve state go through the
  sequencer's per-channel setpoints/charges like any channel's; :attr:`Context.aux` ->
  ``ValveCommands.aux``: ``rig/module_attached`` (bool), ``rig/container`` (bool),
  ``rig/mass_kg`` [kg], ``rig/probe_moment_nm`` [N m];
* measurements: ``Measurements.channel_pressure_pa`` (the transducers, absolute Pa) and
  ``Measurements.aux``: ``varstiff/angle_rad`` [rad], ``varstiff/state`` and ``varstiff/load``
  (mappings of the plant's ``/varstiff/state`` and ``/varstiff/load`` labels).

Kinds (besides the common ``kind`` / ``name``):

* ``set_vacuum``: ``channels`` (default ``[vac]``), ``vacuum_kpa`` in [-100, 0] (gauge; the
  vacuum channel rejects what its regulator cannot do and says so), ``connect`` (optional:
  true connects the cavity to the regulator, false vents it);
* ``rig_module``: ``attached`` (the jamming module on the finger: the variable-stiffness
  gripper; off: the general gripper, 002 Fig. 12);
* ``rig_container``: ``present`` (the load test's container between the fingers; the mass in
  it and the probe moment are reset to 0);
* ``measure_bend``: after ``settle_s``, rows ``bending_angle`` [rad] (joint state),
  ``actuator_pressure`` and ``cavity_pressure`` [Pa gauge] (transducers), ``model_stiffness``
  [N m/rad] (the plant's K of 002 Eq. (29)/(31) at its chamber pressures);
* ``measure_stiffness``: an opening test moment ``probe_nm`` on the finger (002 Eq. (16): the
  stiffness test); after ``settle_s`` the row ``stiffness`` [N m/rad] = probe / rotation, then
  the probe is removed and the step waits ``recover_s``;
* ``add_mass``: the load test of 002 Sec. 7.3 (Fig. 20): ``step_g`` into the container every
  ``interval_s`` until the container slips out (the plant's ``detached``): row ``max_load``
  [kg] (the last mass held); ``max_g`` reached without slip gives ``max_load_lower_bound``.

Every row's condition is ``{"pa_kpa", "pv_kpa", "module_attached"}``: the actuator and vacuum
setpoints (0 when vented) and the module state (1/0), so the general (710.9 g at 60 kPa) and
variable-stiffness (1313 g at 60/-30 kPa) results of 002 Fig. 20 are told apart.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.control.runners import (
    DONE,
    RUNNING,
    Context,
    MeasurementError,
    Runner,
    StepResult,
    gauge_pa,
    register_runner,
)
from soft_gripper_ros.control.sequences import KPA, SetPressureStep, StepExtension, StepFields
from soft_gripper_ros.control.types import Measurements
from soft_gripper_ros.fields import REQUIRED, Field

G_KG = 1e-3
"""kg per g."""

MAX_VACUUM_KPA = 100.0
"""Deepest vacuum a sequence may command [kPa below atmosphere]."""

ACTUATOR_CHANNEL = "pa"
VACUUM_CHANNEL = "vac"
CHANNELS: tuple[str, ...] = (ACTUATOR_CHANNEL, VACUUM_CHANNEL)
"""The bench's valve channels: the actuator (positive Pa) and the particle cavity (Pv <= 0)."""

_EPS_S = 1e-9


def _field(name: str, default: Any = REQUIRED, unit: str = "", description: str = "", **kw: Any):
    return Field(name, default, description, unit=unit, **kw)


_DURATION: dict[str, Any] = {"type": float, "unit": "s", "low": 0.0, "high": 3600.0}
_PRESSURE_CHANNEL = _field(
    "pressure_channel", ACTUATOR_CHANNEL, description="valve channel of the actuator", type=str
)
_VACUUM_CHANNEL = _field(
    "vacuum_channel", VACUUM_CHANNEL, description="vacuum channel of the cavity", type=str
)

VARSTIFF_STEP_SPECS: dict[str, tuple[Field, ...]] = {
    "set_vacuum": (
        _field(
            "channels",
            [VACUUM_CHANNEL],
            description="vacuum channels",
            type=list,
            item=str,
            min_length=1,
            unique=True,
        ),
        _field(
            "vacuum_kpa",
            description="vacuum regulator setpoint, gauge (<= 0)",
            type=float,
            unit="kPa",
            low=-MAX_VACUUM_KPA,
            high=0.0,
        ),
        _field(
            "connect",
            None,
            description="also switch the valve: true connects the cavity, false vents it",
            type=bool,
            optional=True,
        ),
    ),
    "rig_module": (_field("attached", description="the jamming module on the finger", type=bool),),
    "rig_container": (
        _field("present", description="the load-test container between the fingers", type=bool),
    ),
    "measure_bend": (
        _field("settle_s", 0.0, description="hold before measuring", **_DURATION),
        _PRESSURE_CHANNEL,
        _VACUUM_CHANNEL,
    ),
    "measure_stiffness": (
        _field(
            "probe_nm",
            0.05,
            "N m",
            "opening test moment on the finger",
            type=float,
            low=0.0,
            high=10.0,
            low_open=True,
        ),
        _field("settle_s", 0.3, description="probe held before measuring", **_DURATION),
        _field("recover_s", 0.3, description="hold after removing the probe", **_DURATION),
        _PRESSURE_CHANNEL,
        _VACUUM_CHANNEL,
    ),
    "add_mass": (
        _field(
            "step_g",
            10.0,
            "g",
            "mass added per increment",
            type=float,
            low=0.0,
            high=1.0e4,
            low_open=True,
        ),
        _field("interval_s", 0.05, description="time between increments", **_DURATION),
        _field(
            "max_g",
            5000.0,
            "g",
            "largest mass tried",
            type=float,
            low=0.0,
            high=1.0e5,
            low_open=True,
        ),
        _field("settle_s", 0.3, description="hold before the first increment", **_DURATION),
        _PRESSURE_CHANNEL,
        _VACUUM_CHANNEL,
    ),
}
"""Fields of every variable-stiffness step kind (default, unit, range, description)."""


# --------------------------------------------------------------------------- step records


@dataclass(frozen=True)
class RigModuleStep:
    """Attach (True) or detach (False) the jamming module."""

    name: str
    attached: bool


@dataclass(frozen=True)
class RigContainerStep:
    """Put the container between the fingers (True) or take it away (False)."""

    name: str
    present: bool


@dataclass(frozen=True)
class MeasureBendStep:
    """Bending rows after ``settle_s`` (module doc)."""

    name: str
    settle_s: float = 0.0
    pressure_channel: str = ACTUATOR_CHANNEL
    vacuum_channel: str = VACUUM_CHANNEL


@dataclass(frozen=True)
class MeasureStiffnessStep:
    """Stiffness test with an opening moment ``probe_nm`` [N m] (module doc)."""

    name: str
    probe_nm: float = 0.05
    settle_s: float = 0.3
    recover_s: float = 0.3
    pressure_channel: str = ACTUATOR_CHANNEL
    vacuum_channel: str = VACUUM_CHANNEL


@dataclass(frozen=True)
class AddMassStep:
    """The load test: mass added until slip (module doc); SI units."""

    name: str
    step_kg: float = 10e-3
    interval_s: float = 0.05
    max_kg: float = 5.0
    settle_s: float = 0.3
    pressure_channel: str = ACTUATOR_CHANNEL
    vacuum_channel: str = VACUUM_CHANNEL


# --------------------------------------------------------------------------- parsing


def _channels(f: StepFields) -> dict[str, str]:
    return {
        "pressure_channel": f.get("pressure_channel"),
        "vacuum_channel": f.get("vacuum_channel"),
    }


def _parse(kind: str, f: StepFields, name: str) -> list[Any]:
    if kind == "set_vacuum":
        # the pneumatic step record and runner: a vacuum is a negative gauge setpoint
        return [
            SetPressureStep(
                name, tuple(f.get("channels")), f.get("vacuum_kpa") * KPA, f.get("connect")
            )
        ]
    if kind == "rig_module":
        return [RigModuleStep(name, f.get("attached"))]
    if kind == "rig_container":
        return [RigContainerStep(name, f.get("present"))]
    if kind == "measure_bend":
        return [MeasureBendStep(name, f.get("settle_s"), **_channels(f))]
    if kind == "measure_stiffness":
        return [
            MeasureStiffnessStep(
                name, f.get("probe_nm"), f.get("settle_s"), f.get("recover_s"), **_channels(f)
            )
        ]
    return [
        AddMassStep(
            name,
            f.get("step_g") * G_KG,
            f.get("interval_s"),
            f.get("max_g") * G_KG,
            f.get("settle_s"),
            **_channels(f),
        )
    ]


VARSTIFF_STEPS = StepExtension("varstiff", VARSTIFF_STEP_SPECS, _parse)
"""The extension to pass to :func:`sequences.load_sequences` for the variable-stiffness bench."""


def step_channels(steps: Iterable[Any]) -> set[str]:
    """Every valve channel the steps name (to check them against a bench's channels)."""
    out: set[str] = set()
    for s in steps:
        out.update(getattr(s, "channels", ()))
        out.update(getattr(s, "grip_channels", ()))
        for key in ("pressure_channel", "vacuum_channel", "pull_channel"):
            if hasattr(s, key):
                out.add(getattr(s, key))
    return out


# --------------------------------------------------------------------------- runners


def _aux(m: Measurements, key: str) -> Any:
    if key not in m.aux:
        raise MeasurementError(f"measurement {key!r} missing (has {sorted(m.aux)})")
    return m.aux[key]


def _table(m: Measurements, key: str) -> Mapping[str, float]:
    value = _aux(m, key)
    if not isinstance(value, Mapping):
        raise MeasurementError(f"measurement {key!r} must be a mapping")
    return value


def _angle(m: Measurements) -> float:
    angles = _aux(m, "varstiff/angle_rad")
    try:
        return float(angles[0])
    except (TypeError, IndexError, ValueError):
        raise MeasurementError(
            "measurement 'varstiff/angle_rad' must hold the finger's angle"
        ) from None


def condition(ctx: Context, pressure_channel: str, vacuum_channel: str) -> dict[str, float]:
    """The row condition of the bench state: setpoints (0 when vented) [kPa] and the module."""
    return {
        "pa_kpa": round(ctx.target_pa(pressure_channel) / KPA, 6),
        "pv_kpa": round(ctx.target_pa(vacuum_channel) / KPA, 6),
        "module_attached": 1.0 if ctx.aux.get("rig/module_attached") else 0.0,
    }


class RigModuleRunner(Runner):
    step: RigModuleStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.aux["rig/module_attached"] = self.step.attached


class RigContainerRunner(Runner):
    step: RigContainerStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.aux["rig/container"] = self.step.present
        ctx.aux["rig/mass_kg"] = 0.0
        ctx.aux["rig/probe_moment_nm"] = 0.0
        ctx.grasped = False


class MeasureBendRunner(Runner):
    step: MeasureBendStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        self.detail = "settling"

    def fraction(self, now_s: float) -> float:
        d = self.step.settle_s
        return 1.0 if d <= 0.0 else min(1.0, max(0.0, (now_s - self.t0_s) / d))

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        if m.time_s - self.t0_s < s.settle_s - _EPS_S:
            return RUNNING
        cond = condition(ctx, s.pressure_channel, s.vacuum_channel)
        ctx.add_row(m, "bending_angle", _angle(m), "rad", cond)
        ctx.add_row(m, "actuator_pressure", gauge_pa(m, (s.pressure_channel,)), "Pa", cond)
        ctx.add_row(m, "cavity_pressure", gauge_pa(m, (s.vacuum_channel,)), "Pa", cond)
        state = _table(m, "varstiff/state")
        ctx.add_row(
            m, "model_stiffness", float(state.get("stiffness_nm_rad", math.nan)), "N m/rad", cond
        )
        return DONE


class MeasureStiffnessRunner(Runner):
    step: MeasureStiffnessStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        self.theta0 = _angle(m)
        self.stage = "probe"
        self.t_stage_s = m.time_s
        ctx.aux["rig/probe_moment_nm"] = self.step.probe_nm
        self.detail = f"probe {self.step.probe_nm:g} N m"

    def fraction(self, now_s: float) -> float:
        total = self.step.settle_s + self.step.recover_s
        return 1.0 if total <= 0.0 else min(1.0, max(0.0, (now_s - self.t0_s) / total))

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        dt = m.time_s - self.t_stage_s
        if self.stage == "probe":
            if dt < s.settle_s - _EPS_S:
                return RUNNING
            rotation = self.theta0 - _angle(m)
            cond = condition(ctx, s.pressure_channel, s.vacuum_channel)
            cond["probe_nm"] = s.probe_nm
            value = s.probe_nm / rotation if rotation > 0.0 else math.nan
            note = "" if rotation > 0.0 else f"no opening rotation ({rotation:.3g} rad)"
            ctx.add_row(m, "stiffness", value, "N m/rad", cond, note)
            ctx.aux["rig/probe_moment_nm"] = 0.0
            self.stage, self.t_stage_s = "recover", m.time_s
            self.detail = "probe removed"
            return RUNNING
        return DONE if dt >= s.recover_s - _EPS_S else RUNNING


class AddMassRunner(Runner):
    step: AddMassStep

    def start(self, ctx: Context, m: Measurements) -> None:
        super().start(ctx, m)
        ctx.aux["rig/mass_kg"] = 0.0
        self.increments = 0
        self.mass_kg = 0.0
        self.stage = "settle"
        self.t_stage_s = m.time_s
        self.detail = "settling"

    def fraction(self, now_s: float) -> float:
        return 0.0 if self.stage == "settle" else min(1.0, self.mass_kg / self.step.max_kg)

    def tick(self, ctx: Context, m: Measurements) -> StepResult:
        s = self.step
        load = _table(m, "varstiff/load")
        dt = m.time_s - self.t_stage_s
        cond = condition(ctx, s.pressure_channel, s.vacuum_channel)
        if self.stage == "settle":
            if dt < s.settle_s - _EPS_S:
                return RUNNING
            if float(load.get("held", 0.0)) < 0.5:
                ctx.add_row(m, "max_load", 0.0, "kg", cond, "no container held")
                return DONE
            self.stage, self.t_stage_s = "load", m.time_s
            self.detail = "adding mass"
            return RUNNING
        if float(load.get("detached", 0.0)) >= 0.5:
            held = max(0.0, self.mass_kg - s.step_kg)
            note = f"slipped at {self.mass_kg / G_KG:g} g"
            ctx.add_row(m, "max_load", held, "kg", cond, note)
            ctx.aux["rig/mass_kg"] = 0.0
            ctx.grasped = False
            return DONE
        if dt >= s.interval_s - _EPS_S:
            if self.mass_kg + s.step_kg > s.max_kg + 1e-12:
                note = f"no slip up to max_g={s.max_kg / G_KG:g}"
                ctx.add_row(m, "max_load_lower_bound", self.mass_kg, "kg", cond, note)
                ctx.warn(f"{s.name}: {note}")
                ctx.aux["rig/mass_kg"] = 0.0
                return DONE
            self.increments += 1
            self.mass_kg = self.increments * s.step_kg
            ctx.aux["rig/mass_kg"] = self.mass_kg
            self.t_stage_s = m.time_s
        return RUNNING


for _step, _runner in (
    (RigModuleStep, RigModuleRunner),
    (RigContainerStep, RigContainerRunner),
    (MeasureBendStep, MeasureBendRunner),
    (MeasureStiffnessStep, MeasureStiffnessRunner),
    (AddMassStep, AddMassRunner),
):
    register_runner(_step, _runner)

__all__ = [
    "CHANNELS",
    "VARSTIFF_STEPS",
    "VARSTIFF_STEP_SPECS",
    "AddMassStep",
    "MeasureBendStep",
    "MeasureStiffnessStep",
    "RigContainerStep",
    "RigModuleStep",
    "condition",
    "step_channels",
]
