"""Grasp and test sequences as data: the validated schema of ``config/sequences.yaml``.

The YAML is the human edge: keys carry their unit (``pressure_kpa``, ``duration_s``,
``rate_kpa_s``, ``angle_deg``) and are converted to SI (Pa gauge, s, rad) on load. The loader
flattens ``repeat`` blocks and the pressure list of ``load_test`` into a plain tuple of frozen
step records, so the sequencer executes a straight list and reports ``step_index/step_count``.

File layout::

    sequences:
      <name>:
        description: <text>
        steps:
          - {kind: set_pressure, channels: [p1, p2, p3], pressure_kpa: 30, charge: true}
          - kind: repeat
            for: pressure_kpa in [30, 60, 90]     # or  for: pressure_kpa  +  values: [...]
            steps:
              - {kind: measure_response_time, channels: [p1, p2, p3], pressure_kpa: $pressure_kpa}

A string ``$var`` (or ``${var}``) anywhere a field value is expected takes the value of an
enclosing repeat variable. Step kinds and their fields (default, unit, range, description) are
declared in :data:`STEP_SPECS` with :class:`soft_gripper_ros.fields.Field`. Every error is a
:class:`SequenceError` in the one format of :mod:`soft_gripper_ros.fields`, with the key path
of the offending value: ``sequences.yaml: sequences.close.steps[2](pressure_kpa=30).steps[1]
.to_kpa=180 must be in [0, 150] (kPa): final setpoint, gauge`` is step 1 of the repeat at step
2, in its iteration with ``pressure_kpa = 30``.

Protocols: ``measure_response_time`` is the response-time test of 001_48d883bd2c40a80c.txt
Sec. 4.2 (Table 2); ``load_test`` is the gripping-force test of Sec. 4.3.1 (Fig. 13, Fig. 14).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from soft_gripper_ros.control.detectors import ContactConfig, DetectorError
from soft_gripper_ros.control.types import CHANNELS, FINGER_CHANNELS, LASERS, LOAD_CHANNEL
from soft_gripper_ros.control.types import SEGMENT_NAMES as SEGMENT_NAMES
from soft_gripper_ros.fields import (
    NO_VALUE,
    REQUIRED,
    ConfigError,
    Field,
    join_path,
    validate_section,
)

KPA = 1000.0
"""Pa per kPa."""

DEFAULT_MAX_PRESSURE_KPA: dict[str, float] = {
    **{channel: 150.0 for channel in FINGER_CHANNELS},
    LOAD_CHANNEL: 600.0,
}
"""Largest setpoint per channel [kPa gauge]: the fingers' rated working pressure 150 kPa
(001_48d883bd2c40a80c.txt Sec. 4.3.1 and Conclusion 3); the loading cylinder's line is a
plain 6 bar pneumatic line (typical proportional valve range 0-600 kPa)."""

GENERIC_MAX_PRESSURE_KPA = 600.0
"""Largest setpoint [kPa gauge] of another bench's channel (``channels=``) that has neither an
entry in :data:`DEFAULT_MAX_PRESSURE_KPA` nor in ``max_pressure_kpa``: the 0-600 kPa range of
the bench's proportional valves (the loading line's)."""

MAX_DURATION_S = 3600.0
"""Largest duration/timeout accepted anywhere [s]."""

MAX_STEPS = 10000
"""Largest flattened step count of one sequence."""

RESERVED_NAMES = frozenset({"cancel"})
"""Command words that cannot name a sequence."""

WAIT_CONDITIONS = ("contact", "stall", "angle", "pressure_reached", "time", "settled")
"""Conditions of the ``wait`` step."""

ON_TIMEOUT = ("fail", "continue")
"""What a timed-out wait (or reseat / missing contact) does to the sequence."""

_CONTACT_DEFAULTS = ContactConfig()
_DURATION: dict[str, Any] = {
    "type": float,
    "unit": "s",
    "low": 0.0,
    "high": MAX_DURATION_S,
    "low_open": True,
}
_DURATION_OR_ZERO: dict[str, Any] = {**_DURATION, "low_open": False}
_CHANNEL_LIST: dict[str, Any] = {
    "type": list,
    "item": str,
    "choices": CHANNELS,
    "min_length": 1,
    "unique": True,
}
_PRESSURE: dict[str, Any] = {"type": float, "unit": "kPa", "low": 0.0}
"""A gauge setpoint; its upper bound is the smallest limit of the step's channels."""


def _field(name: str, default: Any = REQUIRED, unit: str = "", description: str = "", **kw: Any):
    return Field(name, default, description, unit=unit, **kw)


CONTACT_FIELDS: tuple[Field, ...] = (
    _field(
        "moment_threshold_nm",
        _CONTACT_DEFAULTS.moment_threshold_nm,
        "N m",
        "segment moment on the object that means contact",
        type=float,
        low=0.0,
        high=1e3,
        low_open=True,
    ),
    _field(
        "velocity_threshold_rad_s",
        _CONTACT_DEFAULTS.velocity_threshold_rad_s,
        "rad/s",
        "filtered segment speed below which a segment counts as still",
        type=float,
        low=0.0,
        high=1e3,
        low_open=True,
    ),
    _field(
        "stall_time_s",
        _CONTACT_DEFAULTS.stall_time_s,
        description="how long every segment must stay still",
        **_DURATION,
    ),
    _field(
        "min_pressure_kpa",
        _CONTACT_DEFAULTS.min_pressure_pa / KPA,
        "kPa",
        "gauge line pressure above which a stall counts",
        type=float,
        low=0.0,
        high=1e3,
    ),
    _field(
        "filter_time_constant_s",
        _CONTACT_DEFAULTS.filter_time_constant_s,
        "s",
        "time constant of the speed low-pass filter, 0 = raw",
        type=float,
        low=0.0,
        high=10.0,
    ),
    _field(
        "contact_time_s",
        _CONTACT_DEFAULTS.contact_time_s,
        "s",
        "how long a moment must stay above threshold",
        type=float,
        low=0.0,
        high=10.0,
    ),
)
"""Contact / stall detector keys (``detect_contact:`` of a ramp, ``wait`` on contact)."""

_CONTACT_KEYS = frozenset(f.name for f in CONTACT_FIELDS)

_CHARGE = _field(
    "charge",
    None,
    description="also switch the directional valves: true charges, false vents",
    type=bool,
    optional=True,
)
_LASER = _field("laser", "object", description="laser giving the reading", choices=LASERS)

STEP_SPECS: dict[str, tuple[Field, ...]] = {
    "set_pressure": (
        _field("channels", description="valve channels to set", **_CHANNEL_LIST),
        _field("pressure_kpa", description="proportional-valve setpoint, gauge", **_PRESSURE),
        _CHARGE,
    ),
    "ramp": (
        _field("channels", description="valve channels to ramp", **_CHANNEL_LIST),
        _field("to_kpa", description="final setpoint, gauge", **_PRESSURE),
        _field(
            "from_kpa",
            None,
            description="start setpoint, gauge (none = current)",
            optional=True,
            **_PRESSURE,
        ),
        _field(
            "rate_kpa_s",
            None,
            "kPa/s",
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
            description="ramp duration (or rate_kpa_s)",
            optional=True,
            **_DURATION_OR_ZERO,
        ),
        _CHARGE,
        _field(
            "detect_contact",
            False,
            description=f"true, false or a mapping of {', '.join(sorted(_CONTACT_KEYS))}",
            type=object,
        ),
        _field("stop_on_contact", False, description="end the ramp at the detection"),
        _field(
            "on_no_contact",
            "continue",
            description="what a ramp ending with no detection does",
            choices=ON_TIMEOUT,
        ),
    ),
    "directional": (
        _field("channels", description="valve channels to switch", **_CHANNEL_LIST),
        _field("charge", description="true charges the line, false vents it", type=bool),
    ),
    "rig": (
        _field(
            "object",
            description="the test object in the workspace or taken away",
            choices=("mounted", "unmounted"),
        ),
    ),
    "vent": (_field("channels", description="valve channels to vent", **_CHANNEL_LIST),),
    "hold": (
        _field("duration_s", description="how long to keep every command", **_DURATION_OR_ZERO),
    ),
    "wait": (
        _field("condition", description="what to wait for", choices=WAIT_CONDITIONS),
        _field(
            "timeout_s",
            None,
            description="give up after this long (none = never)",
            optional=True,
            **_DURATION,
        ),
        _field("on_timeout", "fail", description="what a timeout does", choices=ON_TIMEOUT),
        _field(
            "channels", list(FINGER_CHANNELS), description="valve channels watched", **_CHANNEL_LIST
        ),
        _field(
            "tolerance_kpa",
            2.0,
            "kPa",
            "line pressure within this of its target",
            type=float,
            low=0.0,
            high=1e3,
            low_open=True,
        ),
        _field(
            "angle_deg",
            unit="deg",
            description="segment angle threshold",
            type=float,
            low=-360.0,
            high=360.0,
        ),
        _field(
            "segments",
            list(SEGMENT_NAMES),
            description="segments compared",
            type=list,
            item=str,
            choices=SEGMENT_NAMES,
            min_length=1,
        ),
        _field("mode", "all", description="all or any segment", choices=("all", "any")),
        _field("compare", "above", description="angle above or below", choices=("above", "below")),
        _field("elapsed_s", description="sequence elapsed time to reach", **_DURATION_OR_ZERO),
        _LASER,
        _field(
            "tolerance_m",
            0.0005,
            "m",
            "laser reading spread that counts as settled",
            type=float,
            low=0.0,
            high=1.0,
            low_open=True,
        ),
        _field("window_s", 0.1, description="window of the spread", **_DURATION),
        *CONTACT_FIELDS,
    ),
    "repeat": (
        _field("for", description="'<variable> in [v1, v2, ...]' or a variable name", type=str),
        _field("values", None, description="values of the variable", type=object),
        _field("steps", description="the repeated steps", type=object),
    ),
    "measure_response_time": (
        _field(
            "channels", list(FINGER_CHANNELS), description="valve channels charged", **_CHANNEL_LIST
        ),
        _field("pressure_kpa", description="proportional-valve setpoint, gauge", **_PRESSURE),
        _field("settle_s", 0.15, description="setpoint settling before the charge", **_DURATION),
        _field("hold_s", 0.6, description="charge duration", **_DURATION),
        _field("vent_s", 0.6, description="vent duration", **_DURATION),
        dataclasses.replace(_LASER, default="fingertip"),
        _field(
            "fraction",
            0.9,
            description="fraction of the final displacement that ends the response",
            type=float,
            low=0.0,
            high=1.0,
            low_open=True,
        ),
    ),
    "load_test": (
        _field(
            "grip_channels",
            list(FINGER_CHANNELS),
            description="finger channels gripping the sphere",
            **{**_CHANNEL_LIST, "choices": FINGER_CHANNELS},
        ),
        _field(
            "pull_channel",
            LOAD_CHANNEL,
            description="channel of the loading cylinder",
            choices=(LOAD_CHANNEL,),
        ),
        _field(
            "pressures_kpa",
            description="grip pressures: a list or {from_kpa, to_kpa, step_kpa}",
            type=object,
        ),
        _field("settle_s", 0.3, description="grip settling before the pull", **_DURATION),
        _field(
            "pull_target_kpa",
            300.0,
            description="final pull setpoint, gauge",
            **{**_PRESSURE, "low_open": True},
        ),
        _field("pull_time_constant_s", 0.3, description="first-order pull setpoint", **_DURATION),
        _field("pull_timeout_s", 1.5, description="longest pull without slip", **_DURATION),
        _field(
            "slip_threshold_m",
            0.005,
            "m",
            "object-laser displacement that means slip",
            type=float,
            low=0.0,
            high=1.0,
            low_open=True,
        ),
        _LASER,
        _field(
            "reseat_tolerance_m",
            0.002,
            "m",
            "laser back within this of the reference",
            type=float,
            low=0.0,
            high=1.0,
            low_open=True,
        ),
        _field(
            "reseat_hold_s",
            0.05,
            description="how long the sphere stays reseated",
            **_DURATION_OR_ZERO,
        ),
        _field("reseat_timeout_s", 1.0, description="longest reseat wait", **_DURATION),
        _field(
            "on_reseat_timeout",
            "fail",
            description="what a reseat timeout does",
            choices=ON_TIMEOUT,
        ),
    ),
    "release": (
        _field(
            "channels",
            list(FINGER_CHANNELS),
            description="valve channels released",
            **_CHANNEL_LIST,
        ),
    ),
}
"""Every key of every step kind (besides ``kind`` and the optional ``name``): default, unit,
range, description."""

STEP_FIELDS: dict[str, frozenset[str]] = {
    kind: frozenset(f.name for f in specs) for kind, specs in STEP_SPECS.items()
}
"""Allowed fields per step kind (besides ``kind`` and the optional ``name``)."""

PRESSURE_RANGE_FIELDS: tuple[Field, ...] = (
    _field(
        "from_kpa",
        description="first grip pressure, gauge",
        type=float,
        unit="kPa",
        low=0.0,
        high=1e3,
    ),
    _field(
        "to_kpa",
        description="last grip pressure, gauge",
        type=float,
        unit="kPa",
        low="from_kpa",
        high=1e3,
    ),
    _field(
        "step_kpa",
        description="grip pressure step",
        type=float,
        unit="kPa",
        low=0.0,
        high=1e3,
        low_open=True,
    ),
)
"""Keys of a ``load_test`` ``pressures_kpa: {from_kpa, to_kpa, step_kpa}`` mapping."""

SEQUENCE_FIELDS: tuple[Field, ...] = (
    _field("description", "", description="one line for humans", type=str),
    _field("steps", description="the steps, in order", type=object),
)
"""Keys of one sequence."""

_WAIT_KEYS: dict[str, frozenset[str]] = {
    "contact": frozenset({"channels", *_CONTACT_KEYS}),
    "stall": frozenset(
        {
            "channels",
            "velocity_threshold_rad_s",
            "stall_time_s",
            "min_pressure_kpa",
            "filter_time_constant_s",
        }
    ),
    "angle": frozenset({"angle_deg", "segments", "mode", "compare"}),
    "pressure_reached": frozenset({"channels", "tolerance_kpa"}),
    "time": frozenset({"elapsed_s"}),
    "settled": frozenset({"laser", "tolerance_m", "window_s"}),
}


class SequenceError(ConfigError):
    """A sequence file or definition does not follow the schema."""


def _channel_names(channels: Any) -> tuple[str, ...]:
    """``channels=`` of :func:`parse_sequences` checked: a non-empty sequence of distinct
    names."""
    names = tuple(channels) if isinstance(channels, list | tuple) else ()
    if not names or not all(isinstance(c, str) and _NAME.match(c) for c in names):
        raise SequenceError.at(
            "", "channels", channels, "must be a non-empty list of channel names ([A-Za-z_]\\w*)"
        )
    if len(set(names)) != len(names):
        raise SequenceError.at("", "channels", channels, "must not repeat a channel")
    return names


# --------------------------------------------------------------------------- step records


@dataclass(frozen=True)
class SetPressureStep:
    """Set proportional-valve setpoints (instantaneous).

    :param channels: channels to set.
    :param pressure_pa: setpoint [Pa gauge].
    :param charge: also command the directional valves (True charge / False vent), or None.
    """

    name: str
    channels: tuple[str, ...]
    pressure_pa: float
    charge: bool | None = None


@dataclass(frozen=True)
class RampStep:
    """Ramp setpoints linearly from their current (or ``from_pa``) value to ``to_pa``.

    Exactly one of ``rate_pa_s`` / ``duration_s`` is set. With ``detect_contact`` the first
    contact or stall is recorded as a ``first_contact_pressure`` row (gauge line pressure at the
    onset of the detection window, mean over the ramped channels).

    :param to_pa: final setpoint [Pa gauge].
    :param from_pa: start setpoint [Pa gauge]; None = the current setpoint (0 if never set).
    :param rate_pa_s: ramp rate [Pa/s].
    :param duration_s: ramp duration [s].
    :param charge: also command the directional valves at the start, or None.
    :param detect_contact: detector thresholds, or None for no detection.
    :param stop_on_contact: end the ramp at the detection, holding the reached setpoints.
    :param on_no_contact: ``fail`` (outcome TIMEOUT) or ``continue`` when the ramp ends with no
        detection.
    """

    name: str
    channels: tuple[str, ...]
    to_pa: float
    from_pa: float | None = None
    rate_pa_s: float | None = None
    duration_s: float | None = None
    charge: bool | None = None
    detect_contact: ContactConfig | None = None
    stop_on_contact: bool = False
    on_no_contact: str = "continue"


@dataclass(frozen=True)
class DirectionalStep:
    """Switch directional valves: True connects the proportional valve, False vents the line."""

    name: str
    channels: tuple[str, ...]
    charge: bool


@dataclass(frozen=True)
class RigStep:
    """Loading rig: mount the test object in the workspace (True) or take it away (False)."""

    name: str
    object_mounted: bool


@dataclass(frozen=True)
class VentStep:
    """Vent the lines to atmosphere (directional valves off); setpoints are kept."""

    name: str
    channels: tuple[str, ...]


@dataclass(frozen=True)
class ReleaseStep:
    """Setpoints to 0 and directional valves to vent; the object counts as released."""

    name: str
    channels: tuple[str, ...]


@dataclass(frozen=True)
class HoldStep:
    """Keep every command for ``duration_s`` [s]."""

    name: str
    duration_s: float


@dataclass(frozen=True)
class WaitStep:
    """Wait until a condition holds, or time out.

    Conditions: ``contact`` (moment or stall, :mod:`detectors`), ``stall`` (stall only),
    ``angle`` (segment angles vs ``angle_rad``), ``pressure_reached`` (every channel's gauge line
    pressure within ``tolerance_pa`` of its target: the setpoint when charged, 0 when vented),
    ``time`` (sequence elapsed time >= ``elapsed_s``), ``settled`` (laser reading spread below
    ``tolerance_m`` over ``window_s``).

    :param timeout_s: give up after this long [s]; None waits for ever.
    :param on_timeout: ``fail`` ends the sequence FAILED/TIMEOUT, ``continue`` goes on.
    """

    name: str
    condition: str
    timeout_s: float | None = None
    on_timeout: str = "fail"
    contact: ContactConfig | None = None
    channels: tuple[str, ...] = FINGER_CHANNELS
    tolerance_pa: float = 2000.0
    angle_rad: float = 0.0
    segments: tuple[int, ...] = tuple(range(9))
    mode: str = "all"
    compare: str = "above"
    elapsed_s: float = 0.0
    laser: str = "object"
    tolerance_m: float = 0.0005
    window_s: float = 0.1


@dataclass(frozen=True)
class ResponseTimeStep:
    """One point of the response-time test, 001_48d883bd2c40a80c.txt Sec. 4.2 / Table 2.

    The proportional valves are set to ``pressure_pa`` with the directional valves venting and
    left ``settle_s`` to settle; then the directional valves charge the lines (t_cmd) for
    ``hold_s`` and vent for ``vent_s``. The charge gives one ``segment_response_time`` row
    per segment (``metrics.segment_response_times_s`` on the joint states' segment angles; the
    paper's laser follows each segment), ``response_time`` = the slowest of them (the finger has
    responded when its last segment has; Table 2) and ``fingertip_response_time`` from the
    ``laser`` samples (reported); the discharge a ``vent_response_time`` row from the laser.
    """

    name: str
    channels: tuple[str, ...]
    pressure_pa: float
    settle_s: float = 0.15
    hold_s: float = 0.6
    vent_s: float = 0.6
    laser: str = "fingertip"
    fraction: float = 0.9


@dataclass(frozen=True)
class LoadTestPointStep:
    """One pressure of the gripping-force test, 001_48d883bd2c40a80c.txt Sec. 4.3.1 / Fig. 14.

    Grip channels charged to ``pressure_pa`` for ``settle_s`` (the object-laser reference is the
    median of the last settle samples); then the pull channel charges with the first-order
    setpoint ``pull_target_pa (1 - exp(-t / pull_time_constant_s))`` (the paper's "first-order
    signal" to the cylinder's proportional valve) until the sphere slips (object laser moved by
    more than ``slip_threshold_m`` from the reference) -> ``gripping_force`` = the largest tension
    during the pull; no slip within ``pull_timeout_s`` -> ``gripping_force_lower_bound``. The pull
    is then vented and the step waits for the rig to reseat the sphere (laser back within
    ``reseat_tolerance_m`` of the reference for ``reseat_hold_s``, at most ``reseat_timeout_s``).
    """

    name: str
    grip_channels: tuple[str, ...]
    pull_channel: str
    pressure_pa: float
    settle_s: float = 0.3
    pull_target_pa: float = 300000.0
    pull_time_constant_s: float = 0.3
    pull_timeout_s: float = 1.5
    slip_threshold_m: float = 0.005
    laser: str = "object"
    reseat_tolerance_m: float = 0.002
    reseat_hold_s: float = 0.05
    reseat_timeout_s: float = 1.0
    on_reseat_timeout: str = "fail"


Step = (
    SetPressureStep
    | RampStep
    | DirectionalStep
    | RigStep
    | VentStep
    | ReleaseStep
    | HoldStep
    | WaitStep
    | ResponseTimeStep
    | LoadTestPointStep
)
"""Any executable (flattened) step."""


@dataclass(frozen=True)
class Sequence:
    """A named, validated, flattened sequence.

    :param name: the command word that starts it.
    :param description: one line for humans.
    :param steps: the executable steps, in order (>= 1).
    """

    name: str
    description: str
    steps: tuple[Step, ...] = field(default_factory=tuple)


# --------------------------------------------------------------------------- parsing helpers

_VAR = re.compile(r"^\$\{?([A-Za-z_][A-Za-z0-9_]*)\}?$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_KIND = Field("kind", REQUIRED, "step kind", choices=tuple(sorted(STEP_SPECS)))


def _fmt(x: float) -> str:
    return f"{x:g}"


class _Where:
    """Position of a step (or of a mapping inside it) in the file, for error messages.

    :param file: the sequences file (or ``sequences`` for a parsed document).
    :param path: key path, e.g. ``sequences.close.steps[2](pressure_kpa=30).steps[0]``: step 0
        of the repeat at step 2, in its iteration with ``pressure_kpa = 30``.
    :param variables: repeat variables in scope.
    """

    def __init__(self, file: str, path: str, variables: Mapping[str, float]):
        self.file = file
        self.path = path
        self.variables = variables

    def inside(self, key: str) -> _Where:
        return _Where(self.file, join_path(self.path, key), self.variables)

    def error(
        self, key: str, value: Any, requirement: str, spec: Field | None = None
    ) -> SequenceError:
        return SequenceError.at(
            self.file,
            join_path(self.path, key) if key else self.path,
            value,
            requirement,
            unit=spec.unit if spec else "",
            description=spec.description if spec else "",
        )


class _Fields:
    """Validated access to one step mapping (its :data:`STEP_SPECS`), with variable
    substitution."""

    def __init__(
        self,
        where: _Where,
        raw: Mapping[str, Any],
        specs: tuple[Field, ...],
        always: tuple[str, ...] = ("kind", "name"),
    ):
        self.where = where
        self.raw = raw
        self.specs = {f.name: f for f in specs}
        self.values: dict[str, Any] = {}
        unknown = sorted(str(k) for k in raw if k not in self.specs and k not in always)
        if unknown:
            key = unknown[0]
            raise where.error(
                key, raw[key], f"is an unknown key; allowed: {', '.join(sorted(self.specs))}"
            )

    def has(self, key: str) -> bool:
        return key in self.raw and self.raw[key] is not None

    def _subst(self, key: str, value: Any) -> Any:
        if isinstance(value, str):
            match = _VAR.match(value.strip())
            if match:
                var = match.group(1)
                if var not in self.where.variables:
                    known = ", ".join(sorted(self.where.variables)) or "none"
                    raise self.where.error(
                        key, value, f"must name a repeat variable in scope (known: {known})"
                    )
                return self.where.variables[var]
        return value

    def raw_value(self, key: str) -> Any:
        """The value as written, repeat variables substituted (None when absent)."""
        if not self.has(key):
            return None
        value = self.raw[key]
        if isinstance(value, list):
            return [self._subst(key, v) for v in value]
        return self._subst(key, value)

    def get(self, key: str, **changes: Any) -> Any:
        """The validated value of ``key`` (its spec's default when absent).

        :param changes: spec changes for this step (``high`` of a pressure, ``default``, ...).
        """
        spec = self.specs[key]
        if changes:
            spec = dataclasses.replace(spec, **changes)
        if not self.has(key):
            if spec.default is REQUIRED:
                raise self.where.error(key, NO_VALUE, "must be given", spec)
            value = spec.default
        else:
            value = self.raw_value(key)
        return self.check(key, value, spec)

    def check(self, key: str, value: Any, spec: Field) -> Any:
        """Validate ``value`` (of ``key``, or of an item label like ``pressures_kpa[1]``)."""
        if spec.value_type() is list and isinstance(value, str):
            value = [value]
        checked = spec.check(
            value,
            file=self.where.file,
            path=join_path(self.where.path, key),
            values=self.values,
            error=SequenceError,
        )
        self.values[key] = checked
        return checked


StepFields = _Fields
"""Validated access to one step mapping (what a :class:`StepExtension` parser receives)."""

# --------------------------------------------------------------------------- step parsers


@dataclass(frozen=True)
class StepExtension:
    """Step kinds defined outside this module (another bench's steps, e.g. the DEA bench's
    voltage steps in :mod:`soft_gripper_ros.control.voltage_steps`).

    :param name: what the kinds are for (error messages).
    :param specs: fields of each extra kind, like :data:`STEP_SPECS`.
    :param parse: ``parse(kind, fields, name) -> [step records]``; ``fields`` is the validated
        access to the step mapping (:class:`StepFields`).
    """

    name: str
    specs: Mapping[str, tuple[Field, ...]]
    parse: Any


class _Parser:
    def __init__(
        self,
        max_pressure_kpa: Mapping[str, float],
        extensions: tuple[StepExtension, ...] = (),
        channels: tuple[str, ...] | None = None,
    ):
        self.max_kpa = dict(max_pressure_kpa)
        self.specs: dict[str, tuple[Field, ...]] = dict(STEP_SPECS)
        if channels is not None:  # another bench's valve channels replace the E-Gripper's
            self.specs = {
                kind: tuple(
                    dataclasses.replace(f, choices=channels) if f.choices == CHANNELS else f
                    for f in fields_
                )
                for kind, fields_ in self.specs.items()
            }
        self.extra: dict[str, StepExtension] = {}
        for ext in extensions:
            for kind, fields_ in ext.specs.items():
                if kind in self.specs:
                    raise SequenceError.at(
                        "", f"extensions[{ext.name!r}].{kind}", NO_VALUE, "must not redefine a kind"
                    )
                self.specs[kind] = tuple(fields_)
                self.extra[kind] = ext
        self.kind_field = (
            dataclasses.replace(_KIND, choices=tuple(sorted(self.specs))) if self.extra else _KIND
        )

    def pressure(
        self,
        f: _Fields,
        key: str,
        channels: tuple[str, ...],
        value: Any = NO_VALUE,
        spec_key: str | None = None,
    ) -> float:
        """A gauge setpoint in kPa valid for every channel, returned in Pa."""
        hi = min(self.max_kpa[c] for c in channels)
        if value is NO_VALUE:
            return f.get(key, high=hi) * KPA
        spec = dataclasses.replace(f.specs[spec_key or key], high=hi)
        return f.check(key, value, spec) * KPA

    def contact(self, f: _Fields, stall_only: bool = False) -> ContactConfig:
        try:
            return ContactConfig(
                moment_threshold_nm=None if stall_only else f.get("moment_threshold_nm"),
                velocity_threshold_rad_s=f.get("velocity_threshold_rad_s"),
                stall_time_s=f.get("stall_time_s"),
                min_pressure_pa=f.get("min_pressure_kpa") * KPA,
                filter_time_constant_s=f.get("filter_time_constant_s"),
                contact_time_s=f.get("contact_time_s"),
            )
        except DetectorError as exc:
            raise f.where.error("", NO_VALUE, f"must be a valid contact detector ({exc})") from None

    def step(self, where: _Where, raw: Any) -> list[Step]:
        if not isinstance(raw, Mapping):
            raise where.error("", raw, "must be a mapping with a 'kind' key")
        kind = self.kind_field.check(
            raw.get("kind"),
            file=where.file,
            path=join_path(where.path, "kind"),
            error=SequenceError,
        )
        f = _Fields(where, raw, self.specs[kind])
        name_spec = Field("name", kind, "step name in the results", type=str, min_length=1)
        base = f.check("name", raw.get("name", kind), name_spec).strip()
        if where.variables:
            base += "[" + ",".join(f"{k}={_fmt(v)}" for k, v in where.variables.items()) + "]"
        if kind in self.extra:
            return list(self.extra[kind].parse(kind, f, base))
        return getattr(self, f"_{kind}")(f, base)

    def steps(self, where: _Where, raw: Any) -> list[Step]:
        """The steps of the list at ``where`` (path of the ``steps`` key)."""
        if not isinstance(raw, list) or not raw:
            raise where.error("", raw, "must be a non-empty list of steps")
        out: list[Step] = []
        for i, item in enumerate(raw):
            out.extend(self.step(_Where(where.file, f"{where.path}[{i}]", where.variables), item))
            if len(out) > MAX_STEPS:
                raise where.error("", NO_VALUE, f"must expand to at most {MAX_STEPS} steps")
        return out

    # one method per kind --------------------------------------------------------------
    def _set_pressure(self, f: _Fields, name: str) -> list[Step]:
        ch = f.get("channels")
        return [SetPressureStep(name, ch, self.pressure(f, "pressure_kpa", ch), f.get("charge"))]

    def _ramp(self, f: _Fields, name: str) -> list[Step]:
        ch = f.get("channels")
        if f.has("rate_kpa_s") == f.has("duration_s"):
            raise f.where.error("", NO_VALUE, "must have exactly one of rate_kpa_s and duration_s")
        rate = f.get("rate_kpa_s")
        detect = f.raw_value("detect_contact")
        contact: ContactConfig | None
        if detect is True:
            contact = ContactConfig()
        elif detect is False or detect is None:
            contact = None
        elif isinstance(detect, Mapping):
            sub = _Fields(f.where.inside("detect_contact"), detect, CONTACT_FIELDS, always=())
            contact = self.contact(sub)
        else:
            raise f.where.error(
                "detect_contact",
                detect,
                f"must be true, false or a mapping of {', '.join(sorted(_CONTACT_KEYS))}",
            )
        return [
            RampStep(
                name,
                ch,
                to_pa=self.pressure(f, "to_kpa", ch),
                from_pa=self.pressure(f, "from_kpa", ch) if f.has("from_kpa") else None,
                rate_pa_s=None if rate is None else rate * KPA,
                duration_s=f.get("duration_s"),
                charge=f.get("charge"),
                detect_contact=contact,
                stop_on_contact=f.get("stop_on_contact"),
                on_no_contact=f.get("on_no_contact"),
            )
        ]

    def _rig(self, f: _Fields, name: str) -> list[Step]:
        return [RigStep(name, f.get("object") == "mounted")]

    def _directional(self, f: _Fields, name: str) -> list[Step]:
        return [DirectionalStep(name, f.get("channels"), f.get("charge"))]

    def _vent(self, f: _Fields, name: str) -> list[Step]:
        return [VentStep(name, f.get("channels"))]

    def _release(self, f: _Fields, name: str) -> list[Step]:
        return [ReleaseStep(name, f.get("channels"))]

    def _hold(self, f: _Fields, name: str) -> list[Step]:
        return [HoldStep(name, f.get("duration_s"))]

    def _wait(self, f: _Fields, name: str) -> list[Step]:
        cond = f.get("condition")
        common = ("condition", "timeout_s", "on_timeout")
        extra = sorted(
            str(k)
            for k in f.raw
            if k in STEP_FIELDS["wait"] and k not in _WAIT_KEYS[cond] and k not in common
        )
        if extra:
            allowed = ", ".join(sorted(_WAIT_KEYS[cond] | {"timeout_s", "on_timeout"}))
            raise f.where.error(
                extra[0],
                f.raw[extra[0]],
                f"does not apply to condition {cond!r}; allowed: {allowed}",
            )
        kw: dict[str, Any] = {}
        if cond in ("contact", "stall"):
            kw["contact"] = self.contact(f, stall_only=cond == "stall")
            kw["channels"] = f.get("channels")
        elif cond == "angle":
            kw["angle_rad"] = math.radians(f.get("angle_deg"))
            kw["segments"] = tuple(SEGMENT_NAMES.index(s) for s in f.get("segments"))
            kw["mode"] = f.get("mode")
            kw["compare"] = f.get("compare")
        elif cond == "pressure_reached":
            kw["channels"] = f.get("channels")
            kw["tolerance_pa"] = f.get("tolerance_kpa") * KPA
        elif cond == "time":
            kw["elapsed_s"] = f.get("elapsed_s")
        else:  # settled
            kw["laser"] = f.get("laser")
            kw["tolerance_m"] = f.get("tolerance_m")
            kw["window_s"] = f.get("window_s")
        timeout = f.get("timeout_s")
        on_timeout = f.get("on_timeout")
        return [WaitStep(name, cond, timeout_s=timeout, on_timeout=on_timeout, **kw)]

    def _repeat(self, f: _Fields, name: str) -> list[Step]:
        spec = f.raw.get("for")
        values: Any
        inline = isinstance(spec, str) and " in " in spec
        if inline:
            var, _, rest = spec.partition(" in ")
            var = var.strip()
            if f.has("values"):
                raise f.where.error(
                    "values", f.raw["values"], "must not be given with 'for: <variable> in [...]'"
                )
            try:
                values = yaml.safe_load(rest)
            except yaml.YAMLError:
                values = rest.strip()
        else:
            var = spec
            values = f.raw.get("values")
        if not isinstance(var, str) or not _NAME.match(var):
            raise f.where.error(
                "for", spec, "must be '<variable> in [v1, v2, ...]' or a variable name"
            )
        ok = (
            isinstance(values, list)
            and len(values) > 0
            and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in values
            )
        )
        if not ok:
            raise f.where.error(
                "for" if inline else "values",
                spec if inline else values,
                f"must give a non-empty list of numbers to variable {var!r}",
            )
        if var in f.where.variables:
            raise f.where.error("for", spec, f"must not shadow the enclosing variable {var!r}")
        out: list[Step] = []
        for v in values:
            variables = {**f.where.variables, var: v}
            iteration = _Where(f.where.file, f"{f.where.path}({var}={_fmt(v)})", variables)
            out.extend(self.steps(iteration.inside("steps"), f.raw.get("steps")))
        return out

    def _measure_response_time(self, f: _Fields, name: str) -> list[Step]:
        ch = f.get("channels")
        return [
            ResponseTimeStep(
                name,
                ch,
                pressure_pa=self.pressure(f, "pressure_kpa", ch),
                settle_s=f.get("settle_s"),
                hold_s=f.get("hold_s"),
                vent_s=f.get("vent_s"),
                laser=f.get("laser"),
                fraction=f.get("fraction"),
            )
        ]

    def _load_test(self, f: _Fields, name: str) -> list[Step]:
        grip = f.get("grip_channels")
        pull = f.get("pull_channel")
        spec = f.raw_value("pressures_kpa")
        if isinstance(spec, Mapping):
            sub = _Fields(f.where.inside("pressures_kpa"), spec, PRESSURE_RANGE_FIELDS, always=())
            lo, hi, step = sub.get("from_kpa"), sub.get("to_kpa"), sub.get("step_kpa")
            n = int(math.floor((hi - lo) / step + 1e-9)) + 1
            pressures = [lo + i * step for i in range(n)]
        elif isinstance(spec, list) and spec:
            pressures = spec
        elif spec is None:
            raise f.where.error(
                "pressures_kpa", NO_VALUE, "must be given", f.specs["pressures_kpa"]
            )
        else:
            raise f.where.error(
                "pressures_kpa",
                spec,
                "must be a non-empty list or a mapping of from_kpa, to_kpa, step_kpa",
            )
        common = dict(
            settle_s=f.get("settle_s"),
            pull_target_pa=self.pressure(f, "pull_target_kpa", (pull,)),
            pull_time_constant_s=f.get("pull_time_constant_s"),
            pull_timeout_s=f.get("pull_timeout_s"),
            slip_threshold_m=f.get("slip_threshold_m"),
            laser=f.get("laser"),
            reseat_tolerance_m=f.get("reseat_tolerance_m"),
            reseat_hold_s=f.get("reseat_hold_s"),
            reseat_timeout_s=f.get("reseat_timeout_s"),
            on_reseat_timeout=f.get("on_reseat_timeout"),
        )
        point_spec = dataclasses.replace(
            f.specs["pressures_kpa"],
            type=float,
            unit="kPa",
            low=0.0,
            description="grip pressure, gauge",
        )
        out: list[Step] = []
        for i, p in enumerate(pressures):
            hi_kpa = min(self.max_kpa[c] for c in grip)
            p_kpa = f.check(f"pressures_kpa[{i}]", p, dataclasses.replace(point_spec, high=hi_kpa))
            p_pa = p_kpa * KPA
            point = f"{name}[pressure_kpa={_fmt(p_pa / KPA)}]"
            out.append(LoadTestPointStep(point, grip, pull, p_pa, **common))
        return out


# --------------------------------------------------------------------------- public API

_DOCUMENT_FIELDS: tuple[Field, ...] = (
    Field("sequences", REQUIRED, "sequences by name", type=dict),
)
_LIMIT = Field(
    "max_pressure_kpa",
    REQUIRED,
    "largest setpoint",
    type=float,
    unit="kPa",
    low=0.0,
    high=1e4,
    low_open=True,
)


def parse_sequences(
    data: Any,
    max_pressure_kpa: Mapping[str, float] | None = None,
    *,
    file: str = "sequences",
    extensions: tuple[StepExtension, ...] = (),
    channels: tuple[str, ...] | None = None,
) -> dict[str, Sequence]:
    """Validate a parsed YAML document and build the sequences.

    :param data: the document: ``{"sequences": {name: {"description": str, "steps": [...]}}}``.
    :param max_pressure_kpa: largest setpoint per channel [kPa gauge]; default
        :data:`DEFAULT_MAX_PRESSURE_KPA` (with ``channels``: that table's value for its
        channels, :data:`GENERIC_MAX_PRESSURE_KPA` for the others).
    :param file: where the document came from, for error messages.
    :param extensions: extra step kinds (another bench's, :class:`StepExtension`).
    :param channels: the bench's valve channel names (another bench's); every ``channels``
        field of the step kinds then takes these instead of the E-Gripper's
        :data:`~soft_gripper_ros.control.types.CHANNELS`. None (default) = the E-Gripper's.
    :returns: the sequences by name, in file order.
    :raises SequenceError: on any schema violation, in the one format of
        :mod:`soft_gripper_ros.fields`: ``<file>: sequences.<name>.steps[<i>].<key>=<value>
        must be ... (<unit>): <description>`` (a step inside a repeat:
        ``steps[<i>](<variable>=<value>).steps[<j>]``).
    """
    if channels is not None:
        channels = _channel_names(channels)
        known = channels
        limits = {ch: DEFAULT_MAX_PRESSURE_KPA.get(ch, GENERIC_MAX_PRESSURE_KPA) for ch in channels}
    else:
        known = CHANNELS
        limits = dict(DEFAULT_MAX_PRESSURE_KPA)
    if max_pressure_kpa is not None:
        for ch, v in max_pressure_kpa.items():
            where = f"max_pressure_kpa[{ch!r}]"
            if ch not in known:
                raise SequenceError.at("", where, v, f"must be keyed by a channel of {list(known)}")
            limits[ch] = _LIMIT.check(v, file="", path=where, error=SequenceError)
    document = validate_section(_DOCUMENT_FIELDS, data, file=file, error=SequenceError)
    seqs = document["sequences"]
    if not seqs:
        raise SequenceError.at(
            file, "sequences", seqs, "must be a non-empty mapping of name -> sequence"
        )
    parser = _Parser(limits, tuple(extensions), channels)
    out: dict[str, Sequence] = {}
    for name, body in seqs.items():
        path = join_path("sequences", str(name))
        if not isinstance(name, str) or not _NAME.match(name) or name in RESERVED_NAMES:
            raise SequenceError.at(
                file,
                path,
                NO_VALUE,
                "must be renamed: sequence names match [A-Za-z_][A-Za-z0-9_]* and are not "
                "one of {" + ", ".join(repr(n) for n in sorted(RESERVED_NAMES)) + "}",
            )
        fields_ = validate_section(SEQUENCE_FIELDS, body, file=file, path=path, error=SequenceError)
        steps = parser.steps(_Where(file, join_path(path, "steps"), {}), fields_["steps"])
        out[name] = Sequence(name, fields_["description"].strip(), tuple(steps))
    return out


def load_sequences(
    path: str | Path,
    max_pressure_kpa: Mapping[str, float] | None = None,
    extensions: tuple[StepExtension, ...] = (),
    channels: tuple[str, ...] | None = None,
) -> dict[str, Sequence]:
    """Read and validate a sequences YAML file (see the module docstring for the layout).

    :param path: the YAML file.
    :param max_pressure_kpa: largest setpoint per channel [kPa gauge], see :func:`parse_sequences`.
    :param extensions: extra step kinds, see :func:`parse_sequences`.
    :param channels: the bench's valve channels, see :func:`parse_sequences`.
    :returns: the sequences by name.
    :raises SequenceError: when the file cannot be read or parsed, or violates the schema.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise SequenceError.at(
            str(path), "", NO_VALUE, f"cannot be read: {exc.strerror or exc}"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SequenceError.at(str(path), "", NO_VALUE, f"is not valid YAML: {exc}") from None
    return parse_sequences(
        data, max_pressure_kpa, file=str(path), extensions=tuple(extensions), channels=channels
    )
