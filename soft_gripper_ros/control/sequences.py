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
enclosing repeat variable. Step kinds and their fields are listed in :data:`STEP_FIELDS`.
Every error is a :class:`SequenceError` naming the sequence, the step index (``2.1`` = second
step inside the repeat at step 2), the field, the value and the allowed values or range.

Protocols: ``measure_response_time`` is the response-time test of 001_48d883bd2c40a80c.txt
Sec. 4.2 (Table 2); ``load_test`` is the gripping-force test of Sec. 4.3.1 (Fig. 13, Fig. 14).
"""

from __future__ import annotations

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

KPA = 1000.0
"""Pa per kPa."""

DEFAULT_MAX_PRESSURE_KPA: dict[str, float] = {"p1": 150.0, "p2": 150.0, "p3": 150.0, "load": 600.0}
"""Largest setpoint per channel [kPa gauge]: the fingers' rated working pressure 150 kPa
(001_48d883bd2c40a80c.txt Sec. 4.3.1 and Conclusion 3); the loading cylinder's line is a
plain 6 bar pneumatic line (typical proportional valve range 0-600 kPa)."""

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

_CONTACT_KEYS = {
    "moment_threshold_nm",
    "velocity_threshold_rad_s",
    "stall_time_s",
    "min_pressure_kpa",
    "filter_time_constant_s",
    "contact_time_s",
}

STEP_FIELDS: dict[str, frozenset[str]] = {
    "set_pressure": frozenset({"channels", "pressure_kpa", "charge"}),
    "ramp": frozenset(
        {
            "channels",
            "to_kpa",
            "from_kpa",
            "rate_kpa_s",
            "duration_s",
            "charge",
            "detect_contact",
            "stop_on_contact",
            "on_no_contact",
        }
    ),
    "directional": frozenset({"channels", "charge"}),
    "rig": frozenset({"object"}),
    "vent": frozenset({"channels"}),
    "hold": frozenset({"duration_s"}),
    "wait": frozenset(
        {
            "condition",
            "timeout_s",
            "on_timeout",
            "channels",
            "tolerance_kpa",
            "angle_deg",
            "segments",
            "mode",
            "compare",
            "elapsed_s",
            "laser",
            "tolerance_m",
            "window_s",
            *_CONTACT_KEYS,
        }
    ),
    "repeat": frozenset({"for", "values", "steps"}),
    "measure_response_time": frozenset(
        {"channels", "pressure_kpa", "settle_s", "hold_s", "vent_s", "laser", "fraction"}
    ),
    "load_test": frozenset(
        {
            "grip_channels",
            "pull_channel",
            "pressures_kpa",
            "settle_s",
            "pull_target_kpa",
            "pull_time_constant_s",
            "pull_timeout_s",
            "slip_threshold_m",
            "laser",
            "reseat_tolerance_m",
            "reseat_hold_s",
            "reseat_timeout_s",
            "on_reseat_timeout",
        }
    ),
    "release": frozenset({"channels"}),
}
"""Allowed fields per step kind (besides ``kind`` and the optional ``name``)."""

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


class SequenceError(ValueError):
    """A sequence file or definition does not follow the schema."""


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
    ``hold_s`` and vent for ``vent_s``. ``metrics.response_time_s`` on the ``laser`` samples
    gives a ``response_time`` row (charge) and a ``vent_response_time`` row (discharge).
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

_MISSING: Any = object()
_VAR = re.compile(r"^\$\{?([A-Za-z_][A-Za-z0-9_]*)\}?$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _fmt(x: float) -> str:
    return f"{x:g}"


class _Where:
    """Position of a step in the file, for error messages."""

    def __init__(self, sequence: str, label: str, kind: str | None, variables: Mapping[str, float]):
        self.sequence = sequence
        self.label = label
        self.kind = kind
        self.variables = variables

    def error(self, message: str) -> SequenceError:
        where = f"sequence '{self.sequence}' step {self.label}"
        if self.kind:
            where += f" ({self.kind})"
        if self.variables:
            where += " with " + ", ".join(f"{k}={_fmt(v)}" for k, v in self.variables.items())
        return SequenceError(f"{where}: {message}")


class _Fields:
    """Typed, range-checked access to one step mapping, with variable substitution."""

    def __init__(
        self,
        where: _Where,
        raw: Mapping[str, Any],
        allowed: frozenset[str],
        prefix: str = "",
        always: tuple[str, ...] = ("kind", "name"),
    ):
        self.where = where
        self.raw = raw
        unknown = sorted(str(k) for k in raw if k not in allowed and k not in always)
        if unknown:
            raise where.error(
                f"unknown field '{prefix}{unknown[0]}' (allowed: {', '.join(sorted(allowed))})"
            )

    def has(self, key: str) -> bool:
        return key in self.raw and self.raw[key] is not None

    def _subst(self, key: str, value: Any) -> Any:
        if isinstance(value, str):
            match = _VAR.match(value.strip())
            if match:
                var = match.group(1)
                if var not in self.where.variables:
                    known = sorted(self.where.variables) or "none"
                    raise self.where.error(
                        f"{key}={value!r} refers to unknown variable '{var}' (known: {known})"
                    )
                return self.where.variables[var]
        return value

    def get(self, key: str, default: Any = _MISSING) -> Any:
        if not self.has(key):
            if default is _MISSING:
                raise self.where.error(f"missing field '{key}'")
            return default
        value = self.raw[key]
        if isinstance(value, list):
            return [self._subst(key, v) for v in value]
        return self._subst(key, value)

    def number(
        self,
        key: str,
        lo: float,
        hi: float,
        default: Any = _MISSING,
        lo_open: bool = False,
        value: Any = _MISSING,
    ) -> float:
        """A finite number in [lo, hi] (or (lo, hi] with ``lo_open``)."""
        raw = self.get(key, default) if value is _MISSING else value
        interval = f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}]"
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            raise self.where.error(f"{key}={raw!r} must be a number in {interval}")
        x = float(raw)
        below = x <= lo if lo_open else x < lo
        if not math.isfinite(x) or below or x > hi:
            raise self.where.error(f"{key}={raw!r} must be in {interval}")
        return x

    def opt_number(self, key: str, lo: float, hi: float, lo_open: bool = False) -> float | None:
        """Like :meth:`number`, None when the field is absent."""
        return self.number(key, lo, hi, lo_open=lo_open) if self.has(key) else None

    def boolean(self, key: str, default: Any = _MISSING) -> bool | None:
        raw = self.get(key, default)
        if raw is None:
            return None
        if not isinstance(raw, bool):
            raise self.where.error(f"{key}={raw!r} must be true or false")
        return raw

    def choice(self, key: str, options: tuple[str, ...], default: Any = _MISSING) -> str:
        raw = self.get(key, default)
        if raw not in options:
            raise self.where.error(f"{key}={raw!r} must be one of {list(options)}")
        return str(raw)

    def string(self, key: str, default: Any = _MISSING) -> str:
        raw = self.get(key, default)
        if not isinstance(raw, str) or not raw.strip():
            raise self.where.error(f"{key}={raw!r} must be a non-empty string")
        return raw.strip()

    def channels(
        self, key: str, default: Any = _MISSING, allowed: tuple[str, ...] = CHANNELS
    ) -> tuple[str, ...]:
        raw = self.get(key, default)
        if isinstance(raw, str):
            raw = [raw]
        ok = (
            isinstance(raw, (list, tuple))
            and len(raw) > 0
            and all(isinstance(c, str) and c in allowed for c in raw)
            and len(set(raw)) == len(raw)
        )
        if not ok:
            raise self.where.error(
                f"{key}={raw!r} must be a non-empty list of distinct channels from {list(allowed)}"
            )
        return tuple(raw)


# --------------------------------------------------------------------------- step parsers


class _Parser:
    def __init__(self, max_pressure_kpa: Mapping[str, float]):
        self.max_kpa = dict(max_pressure_kpa)

    def pressure(
        self,
        f: _Fields,
        key: str,
        channels: tuple[str, ...],
        default: Any = _MISSING,
        value: Any = _MISSING,
        lo_open: bool = False,
    ) -> float:
        """A gauge setpoint in kPa valid for every channel, returned in Pa."""
        hi = min(self.max_kpa[c] for c in channels)
        return f.number(key, 0.0, hi, default, lo_open=lo_open, value=value) * KPA

    def contact(self, f: _Fields, stall_only: bool = False) -> ContactConfig:
        d = ContactConfig()
        moment = (
            None
            if stall_only
            else f.number("moment_threshold_nm", 0.0, 1e3, d.moment_threshold_nm, lo_open=True)
        )
        try:
            return ContactConfig(
                moment_threshold_nm=moment,
                velocity_threshold_rad_s=f.number(
                    "velocity_threshold_rad_s", 0.0, 1e3, d.velocity_threshold_rad_s, lo_open=True
                ),
                stall_time_s=f.number("stall_time_s", 0.0, MAX_DURATION_S, d.stall_time_s, True),
                min_pressure_pa=f.number("min_pressure_kpa", 0.0, 1e3, d.min_pressure_pa / KPA)
                * KPA,
                filter_time_constant_s=f.number(
                    "filter_time_constant_s", 0.0, 10.0, d.filter_time_constant_s
                ),
                contact_time_s=f.number("contact_time_s", 0.0, 10.0, d.contact_time_s),
            )
        except DetectorError as exc:
            raise f.where.error(str(exc)) from None

    def duration(self, f: _Fields, key: str, default: Any = _MISSING, zero: bool = False) -> float:
        return f.number(key, 0.0, MAX_DURATION_S, default, lo_open=not zero)

    def step(self, where: _Where, raw: Any) -> list[Step]:
        if not isinstance(raw, Mapping):
            raise where.error(f"step={raw!r} must be a mapping with a 'kind' field")
        kind = raw.get("kind")
        if kind not in STEP_FIELDS:
            raise where.error(f"kind={kind!r} must be one of {sorted(STEP_FIELDS)}")
        where.kind = kind
        f = _Fields(where, raw, STEP_FIELDS[kind])
        base = f.string("name", kind)
        if where.variables:
            base += "[" + ",".join(f"{k}={_fmt(v)}" for k, v in where.variables.items()) + "]"
        return getattr(self, f"_{kind}")(f, base)

    def steps(
        self,
        sequence: str,
        raw: Any,
        prefix: str,
        variables: Mapping[str, float],
        owner: _Where | None = None,
    ) -> list[Step]:
        if not isinstance(raw, list) or not raw:
            message = f"steps={raw!r} must be a non-empty list of steps"
            if owner is None:
                raise SequenceError(f"sequence '{sequence}': {message}")
            raise owner.error(message)
        out: list[Step] = []
        for i, item in enumerate(raw):
            out.extend(self.step(_Where(sequence, f"{prefix}{i}", None, variables), item))
            if len(out) > MAX_STEPS:
                raise _Where(sequence, f"{prefix}{i}", None, variables).error(
                    f"sequence expands to more than {MAX_STEPS} steps"
                )
        return out

    # one method per kind --------------------------------------------------------------
    def _set_pressure(self, f: _Fields, name: str) -> list[Step]:
        ch = f.channels("channels")
        return [
            SetPressureStep(
                name, ch, self.pressure(f, "pressure_kpa", ch), f.boolean("charge", None)
            )
        ]

    def _ramp(self, f: _Fields, name: str) -> list[Step]:
        ch = f.channels("channels")
        has_rate, has_dur = f.has("rate_kpa_s"), f.has("duration_s")
        if has_rate == has_dur:
            raise f.where.error("exactly one of 'rate_kpa_s' and 'duration_s' must be given")
        rate = f.opt_number("rate_kpa_s", 0.0, 1e4, lo_open=True)
        detect = f.get("detect_contact", False)
        contact: ContactConfig | None
        if detect is True:
            contact = ContactConfig()
        elif detect is False:
            contact = None
        elif isinstance(detect, Mapping):
            sub = _Fields(
                f.where, detect, frozenset(_CONTACT_KEYS), prefix="detect_contact.", always=()
            )
            contact = self.contact(sub)
        else:
            raise f.where.error(
                f"detect_contact={detect!r} must be true, false or a mapping of {sorted(_CONTACT_KEYS)}"
            )
        return [
            RampStep(
                name,
                ch,
                to_pa=self.pressure(f, "to_kpa", ch),
                from_pa=self.pressure(f, "from_kpa", ch) if f.has("from_kpa") else None,
                rate_pa_s=None if rate is None else rate * KPA,
                duration_s=f.opt_number("duration_s", 0.0, MAX_DURATION_S),
                charge=f.boolean("charge", None),
                detect_contact=contact,
                stop_on_contact=bool(f.boolean("stop_on_contact", False)),
                on_no_contact=f.choice("on_no_contact", ON_TIMEOUT, "continue"),
            )
        ]

    def _rig(self, f: _Fields, name: str) -> list[Step]:
        return [RigStep(name, f.choice("object", ("mounted", "unmounted")) == "mounted")]

    def _directional(self, f: _Fields, name: str) -> list[Step]:
        return [DirectionalStep(name, f.channels("channels"), bool(f.boolean("charge")))]

    def _vent(self, f: _Fields, name: str) -> list[Step]:
        return [VentStep(name, f.channels("channels"))]

    def _release(self, f: _Fields, name: str) -> list[Step]:
        return [ReleaseStep(name, f.channels("channels", list(FINGER_CHANNELS)))]

    def _hold(self, f: _Fields, name: str) -> list[Step]:
        return [HoldStep(name, self.duration(f, "duration_s", zero=True))]

    def _wait(self, f: _Fields, name: str) -> list[Step]:
        cond = f.choice("condition", WAIT_CONDITIONS)
        extra = sorted(
            k
            for k in f.raw
            if k in STEP_FIELDS["wait"]
            and k not in _WAIT_KEYS[cond]
            and k not in ("condition", "timeout_s", "on_timeout")
        )
        if extra:
            allowed = sorted(_WAIT_KEYS[cond] | {"timeout_s", "on_timeout"})
            raise f.where.error(
                f"field '{extra[0]}' does not apply to condition '{cond}' (allowed: {', '.join(allowed)})"
            )
        kw: dict[str, Any] = {}
        if cond in ("contact", "stall"):
            kw["contact"] = self.contact(f, stall_only=cond == "stall")
            kw["channels"] = f.channels("channels", list(FINGER_CHANNELS))
        elif cond == "angle":
            kw["angle_rad"] = math.radians(f.number("angle_deg", -360.0, 360.0))
            segs = f.get("segments", list(SEGMENT_NAMES))
            if isinstance(segs, str):
                segs = [segs]
            if not isinstance(segs, list) or not segs or any(s not in SEGMENT_NAMES for s in segs):
                raise f.where.error(
                    f"segments={segs!r} must be a non-empty list from {list(SEGMENT_NAMES)}"
                )
            kw["segments"] = tuple(SEGMENT_NAMES.index(s) for s in segs)
            kw["mode"] = f.choice("mode", ("all", "any"), "all")
            kw["compare"] = f.choice("compare", ("above", "below"), "above")
        elif cond == "pressure_reached":
            kw["channels"] = f.channels("channels", list(FINGER_CHANNELS))
            kw["tolerance_pa"] = f.number("tolerance_kpa", 0.0, 1e3, 2.0, lo_open=True) * KPA
        elif cond == "time":
            kw["elapsed_s"] = self.duration(f, "elapsed_s", zero=True)
        else:  # settled
            kw["laser"] = f.choice("laser", LASERS, "object")
            kw["tolerance_m"] = f.number("tolerance_m", 0.0, 1.0, 0.0005, lo_open=True)
            kw["window_s"] = self.duration(f, "window_s", 0.1)
        timeout = f.opt_number("timeout_s", 0.0, MAX_DURATION_S, lo_open=True)
        on_timeout = f.choice("on_timeout", ON_TIMEOUT, "fail")
        return [WaitStep(name, cond, timeout_s=timeout, on_timeout=on_timeout, **kw)]

    def _repeat(self, f: _Fields, name: str) -> list[Step]:
        spec = f.raw.get("for")
        values: Any
        if isinstance(spec, str) and " in " in spec:
            var, _, rest = spec.partition(" in ")
            var = var.strip()
            if f.has("values"):
                raise f.where.error(
                    "give the values either in 'for: <var> in [...]' or in 'values'"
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
                f"for={spec!r} must be '<variable> in [v1, v2, ...]' or a variable name"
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
                f"values={values!r} of variable '{var}' must be a non-empty list of numbers"
            )
        if var in f.where.variables:
            raise f.where.error(f"for={spec!r} shadows the enclosing variable '{var}'")
        out: list[Step] = []
        for v in values:
            variables = {**f.where.variables, var: v}
            owner = _Where(f.where.sequence, f.where.label, "repeat", variables)
            out.extend(
                self.steps(
                    f.where.sequence, f.raw.get("steps"), f"{f.where.label}.", variables, owner
                )
            )
        return out

    def _measure_response_time(self, f: _Fields, name: str) -> list[Step]:
        ch = f.channels("channels", list(FINGER_CHANNELS))
        return [
            ResponseTimeStep(
                name,
                ch,
                pressure_pa=self.pressure(f, "pressure_kpa", ch),
                settle_s=self.duration(f, "settle_s", 0.15),
                hold_s=self.duration(f, "hold_s", 0.6),
                vent_s=self.duration(f, "vent_s", 0.6),
                laser=f.choice("laser", LASERS, "fingertip"),
                fraction=f.number("fraction", 0.0, 1.0, 0.9, lo_open=True),
            )
        ]

    def _load_test(self, f: _Fields, name: str) -> list[Step]:
        grip = f.channels("grip_channels", list(FINGER_CHANNELS), allowed=FINGER_CHANNELS)
        pull = f.choice("pull_channel", (LOAD_CHANNEL,), LOAD_CHANNEL)
        spec = f.get("pressures_kpa")
        if isinstance(spec, Mapping):
            sub = _Fields(
                f.where,
                spec,
                frozenset({"from_kpa", "to_kpa", "step_kpa"}),
                prefix="pressures_kpa.",
                always=(),
            )
            lo = sub.number("from_kpa", 0.0, 1e3)
            hi = sub.number("to_kpa", lo, 1e3)
            step = sub.number("step_kpa", 0.0, 1e3, lo_open=True)
            n = int(math.floor((hi - lo) / step + 1e-9)) + 1
            pressures = [lo + i * step for i in range(n)]
        elif isinstance(spec, list) and spec:
            pressures = spec
        else:
            raise f.where.error(
                f"pressures_kpa={spec!r} must be a non-empty list or {{from_kpa, to_kpa, step_kpa}}"
            )
        common = dict(
            settle_s=self.duration(f, "settle_s", 0.3),
            pull_target_pa=self.pressure(f, "pull_target_kpa", (pull,), 300.0, lo_open=True),
            pull_time_constant_s=self.duration(f, "pull_time_constant_s", 0.3),
            pull_timeout_s=self.duration(f, "pull_timeout_s", 1.5),
            slip_threshold_m=f.number("slip_threshold_m", 0.0, 1.0, 0.005, lo_open=True),
            laser=f.choice("laser", LASERS, "object"),
            reseat_tolerance_m=f.number("reseat_tolerance_m", 0.0, 1.0, 0.002, lo_open=True),
            reseat_hold_s=self.duration(f, "reseat_hold_s", 0.05, zero=True),
            reseat_timeout_s=self.duration(f, "reseat_timeout_s", 1.0),
            on_reseat_timeout=f.choice("on_reseat_timeout", ON_TIMEOUT, "fail"),
        )
        out: list[Step] = []
        for i, p in enumerate(pressures):
            p_pa = self.pressure(f, f"pressures_kpa[{i}]", grip, value=p)
            point = f"{name}[pressure_kpa={_fmt(p_pa / KPA)}]"
            out.append(LoadTestPointStep(point, grip, pull, p_pa, **common))
        return out


# --------------------------------------------------------------------------- public API


def parse_sequences(
    data: Any, max_pressure_kpa: Mapping[str, float] | None = None
) -> dict[str, Sequence]:
    """Validate a parsed YAML document and build the sequences.

    :param data: the document: ``{"sequences": {name: {"description": str, "steps": [...]}}}``.
    :param max_pressure_kpa: largest setpoint per channel [kPa gauge]; default
        :data:`DEFAULT_MAX_PRESSURE_KPA`.
    :returns: the sequences by name, in file order.
    :raises SequenceError: on any schema violation (message names sequence, step, field, value
        and the allowed values or range).
    """
    limits = dict(DEFAULT_MAX_PRESSURE_KPA)
    if max_pressure_kpa is not None:
        for ch, v in max_pressure_kpa.items():
            if ch not in CHANNELS or not (isinstance(v, (int, float)) and 0.0 < v <= 1e4):
                raise SequenceError(
                    f"max_pressure_kpa[{ch!r}]={v!r}: channel must be one of {list(CHANNELS)} "
                    "and the limit in (0, 10000]"
                )
            limits[ch] = float(v)
    if not isinstance(data, Mapping) or set(data) != {"sequences"}:
        keys = sorted(data) if isinstance(data, Mapping) else type(data).__name__
        raise SequenceError(f"document keys={keys} must be exactly ['sequences']")
    seqs = data["sequences"]
    if not isinstance(seqs, Mapping) or not seqs:
        raise SequenceError(f"sequences={seqs!r} must be a non-empty mapping name -> sequence")
    parser = _Parser(limits)
    out: dict[str, Sequence] = {}
    for name, body in seqs.items():
        if not isinstance(name, str) or not _NAME.match(name) or name in RESERVED_NAMES:
            raise SequenceError(
                f"sequence name={name!r} must match [A-Za-z_][A-Za-z0-9_]* and not be one of "
                f"{sorted(RESERVED_NAMES)}"
            )
        if not isinstance(body, Mapping):
            raise SequenceError(f"sequence '{name}': body={body!r} must be a mapping")
        unknown = sorted(set(body) - {"description", "steps"})
        if unknown:
            raise SequenceError(
                f"sequence '{name}': unknown field '{unknown[0]}' (allowed: description, steps)"
            )
        description = body.get("description", "")
        if not isinstance(description, str):
            raise SequenceError(f"sequence '{name}': description={description!r} must be a string")
        steps = parser.steps(name, body.get("steps"), "", {})
        out[name] = Sequence(name, description.strip(), tuple(steps))
    return out


def load_sequences(
    path: str | Path, max_pressure_kpa: Mapping[str, float] | None = None
) -> dict[str, Sequence]:
    """Read and validate a sequences YAML file (see the module docstring for the layout).

    :param path: the YAML file.
    :param max_pressure_kpa: largest setpoint per channel [kPa gauge], see :func:`parse_sequences`.
    :returns: the sequences by name.
    :raises SequenceError: when the file cannot be read or parsed, or violates the schema.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise SequenceError(f"path='{path}' cannot be read: {exc.strerror or exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SequenceError(f"path='{path}' is not valid YAML: {exc}") from None
    return parse_sequences(data, max_pressure_kpa)
