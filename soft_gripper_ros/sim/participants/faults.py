"""Fault injection on the emulated benches, reproducible by seed (pure, no rclpy).

A fault is a validated spec: ``kind``, ``target`` (the faulty part), ``start_s`` (simulated
time), an optional ``duration_s`` and the kind's ``params``. The :class:`FaultInjector`
participant takes faults from

* the bench config, a ``faults:`` list (scheduled by simulated time; ``start_s`` may be a window
  ``[lo, hi]`` drawn uniformly from the injector's generator seeded by ``fault_seed``), and
* the command topic ``/bench/fault`` (``std_msgs/String``, users publish it; grammar below) and
  the ``/bench/clear_faults`` service (``std_srvs/Trigger``: ``clear all``).

At tick k it works one tick ahead: it applies the commands delivered at tick k and the
scheduled starts and ends up to t_{k+1}, and publishes the set active from tick k+1 on the
internal topic ``/_bench/faults`` (:class:`FaultSet`, a labelled ``Float64MultiArray`` across
processes) for the next tick, only when it changed (and once per diagnostics period, so a
restarted device has it again within that period). The devices read it as an optional
next-tick input and keep the last set they received (declared only when the bench has an
injector, so a bench without one runs exactly as before): the valve bank, the E-Gripper plant,
the bench sensors, the HV amplifier and the cameras (see :data:`FAULT_KINDS`). A scheduled fault
therefore shows from the first tick at or after its ``start_s``, as a same-tick coupling would
show it, at the cost of one message per change instead of one per tick (across processes one
message and three deliveries per tick, ~6 % of a tick's). While a fault is active, and when one
starts or ends, the injector names each on ``/diagnostics``
(key-values ``kind``, ``target``, ``params``, ``since_s``, ``until_s``, ``device``), in the
tick before the devices show the change. Controllers never read it: a
real controller cannot; they detect what their own sensors show (``control/supervision.py``).

Command grammar (one command per message, at most :data:`MAX_COMMAND_CHARS` characters)::

    <kind> target=<name> [<param>=<value> ...] [at=<t_s>] [for=<duration_s>]
    clear all
    clear <kind> [target=<name>]

e.g. ``valve_stuck target=p1 state=open for=2.0``, ``chamber_leak target=f0_s1 area_mm2=0.5``,
``pressure_dropout target=p2 mode=nan``, ``clear all``. A user's command is applied at the tick
after it arrives and republished on ``/bench/fault`` by the host, stamped with that tick (the
bag holds every applied fault command, and a replay reproduces it); the devices show it from
the tick after that. ``at`` defaults to that tick's time (t_{k+1}); an ``at`` in the past means
then. A new
fault on the same ``(kind, target)`` replaces the active one. A rejected command (unknown kind
or parameter, value out of range, NaN/inf, empty, too long, non-printable) changes nothing and
is reported on ``/diagnostics`` with ``field``, ``value``, ``allowed`` and ``count``
(rate-limited, :class:`~soft_gripper_ros.sim.participants.common.RejectionReporter`).

Random parts: a ``start_s`` window, and per-sample decisions of a fault with a ``probability``
(dropouts, frame drops). Each fault carries a ``seed`` drawn from the injector's generator when
it is created (config faults in list order at construction, commands in the order applied);
the device draws its decisions from ``numpy.random.default_rng(fault.seed)``. Same config, same
seed, same commands: the same faults at the same ticks with the same random decisions.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.fields import REQUIRED, ConfigError, Field, validate_section
from soft_gripper_ros.sim.participants.base import Participant, ServiceReply, TickInfo
from soft_gripper_ros.sim.participants.common import (
    DIAGNOSTICS_TOPIC,
    RejectionReporter,
    bounded_echo,
)
from soft_gripper_ros.sim.participants.ports import (
    Diagnostics,
    LabelledArray,
    PortKind,
    PortSpec,
    Published,
    ServiceSpec,
    StatusEntry,
    TickInputs,
)

FAULT_COMMAND_TOPIC = "/bench/fault"
FAULTS_TOPIC = "/_bench/faults"
CLEAR_SERVICE = "/bench/clear_faults"
MAX_COMMAND_CHARS = 256
"""Longest accepted ``/bench/fault`` command."""
TARGET_ALL = "all"
"""Target of a kind that may hit every part of its group at once (``supply_drop``)."""
_TARGET_RE = re.compile(r"^[A-Za-z0-9_]{1,64}$")
_EPS_S = 1e-9


class FaultSpecError(ConfigError):
    """An invalid fault spec or command (field, value and allowed range in the message).

    :ivar allowed: the allowed range or choices of the offending field ('' if none).
    """

    allowed: str = ""


def _error(file: str, path: str, value: Any, requirement: str, allowed: str) -> FaultSpecError:
    err = FaultSpecError.at(file, path, value, requirement)
    err.allowed = allowed
    return err


@dataclass(frozen=True)
class FaultKind:
    """One kind of fault.

    :param name: the kind (``valve_stuck``, ...).
    :param device: the participant that shows it (node name).
    :param effect: what the device/plant does, as a real bench would show it.
    :param params: the kind's parameters (validated like a config section).
    :param group: the target group (``valve``, ``chamber``, ``pressure_sensor``, ``laser``,
        ``hv``, ``camera``); the injector checks targets against the bench's names per group.
    :param allow_all: the target may be :data:`TARGET_ALL`.
    """

    name: str
    device: str
    effect: str
    params: tuple[Field, ...]
    group: str
    allow_all: bool = False


_PROBABILITY = Field(
    "probability",
    1.0,
    "chance that each sample is affected (seeded per fault)",
    low=0.0,
    high=1.0,
    low_open=True,
    type=float,
)

FAULT_KINDS: dict[str, FaultKind] = {
    k.name: k
    for k in (
        FaultKind(
            "valve_stuck",
            "valve_bank",
            "the channel ignores its commands: open = the chambers are driven at the supply "
            "pressure (pilot at supply, directional valve charging); closed = the outlet is "
            "blocked (no flow in or out, the chambers hold their air)",
            (
                Field(
                    "state",
                    REQUIRED,
                    "stuck position",
                    choices=("open", "closed"),
                    type=str,
                ),
            ),
            "valve",
        ),
        FaultKind(
            "supply_drop",
            "valve_bank",
            "the supply behind the reducing valve falls to pressure_kpa (never above the "
            "configured supply): setpoints above it are not reached",
            (
                Field(
                    "pressure_kpa",
                    REQUIRED,
                    "supply pressure after the drop (gauge)",
                    low=0.0,
                    high=1000.0,
                    unit="kPa",
                    type=float,
                ),
            ),
            "valve",
            allow_all=True,
        ),
        FaultKind(
            "chamber_leak",
            "egripper_plant",
            "an orifice from the chamber to atmosphere (001 Eq. (21)-(22) flow, in parallel "
            "with the inlet): the pressure decays when the valve holds or blocks",
            (
                Field(
                    "area_mm2",
                    REQUIRED,
                    "effective area of the leak orifice (discharge coefficient included)",
                    low=0.0,
                    high=10.0,
                    low_open=True,
                    unit="mm^2",
                    type=float,
                ),
            ),
            "chamber",
        ),
        FaultKind(
            "pressure_dropout",
            "bench_sensors",
            "the transducer's samples are lost: mode silent = no message (the DAQ channel "
            "reads nothing), mode nan = FluidPressure with fluid_pressure NaN and variance NaN",
            (
                Field(
                    "mode", "silent", "what a lost sample is", choices=("silent", "nan"), type=str
                ),
                _PROBABILITY,
            ),
            "pressure_sensor",
        ),
        FaultKind(
            "pressure_bias",
            "bench_sensors",
            "the transducer reads bias_kpa too high (a zero-point drift the device cannot see)",
            (
                Field(
                    "bias_kpa",
                    REQUIRED,
                    "offset added to the reading",
                    low=-100.0,
                    high=100.0,
                    unit="kPa",
                    type=float,
                ),
            ),
            "pressure_sensor",
        ),
        FaultKind(
            "laser_out_of_range",
            "bench_sensors",
            "the laser returns no valid distance (REP 117): side far = +inf (no return), "
            "near = -inf (closer than min_range)",
            (Field("side", "far", "which end of the range", choices=("far", "near"), type=str),),
            "laser",
        ),
        FaultKind(
            "hv_breakdown",
            "hv_amplifier",
            "an arc across the channel's output: the amplifier's protection trips (output "
            "crowbarred to 0 V, latched); while the fault lasts every re-arm trips again",
            (),
            "hv",
        ),
        FaultKind(
            "hv_overcurrent",
            "hv_amplifier",
            "a short of conductance_us across the output: the current limit holds and the "
            "amplifier's over-current trip fires after overcurrent_trip_s",
            (
                Field(
                    "conductance_us",
                    10.0,
                    "conductance of the short",
                    low=0.0,
                    high=1.0e6,
                    low_open=True,
                    unit="uS",
                    type=float,
                ),
            ),
            "hv",
        ),
        FaultKind(
            "camera_frame_drop",
            "bench_camera",
            "frames are lost (no image, no marker/bending message) with the given probability",
            (_PROBABILITY,),
            "camera",
        ),
    )
}


@dataclass(frozen=True)
class Fault:
    """One validated fault.

    :param kind: a key of :data:`FAULT_KINDS`.
    :param target: the faulty part (a valve channel, a chamber, a sensor, ...).
    :param start_s: simulated time it starts [s], >= 0.
    :param duration_s: how long it lasts [s] (None = until cleared).
    :param params: the kind's parameters ``((name, value), ...)`` in the kind's order.
    :param seed: seed of the fault's own random decisions (drawn by the injector).
    """

    kind: str
    target: str
    start_s: float
    duration_s: float | None = None
    params: tuple[tuple[str, Any], ...] = ()
    seed: int = 0

    @property
    def key(self) -> tuple[str, str]:
        """``(kind, target)``: one active fault per key."""
        return (self.kind, self.target)

    @property
    def end_s(self) -> float:
        """When it ends [s] (inf = until cleared)."""
        return math.inf if self.duration_s is None else self.start_s + self.duration_s

    def param(self, name: str) -> Any:
        """A parameter's value. :raises KeyError: naming the kind's parameters."""
        for k, v in self.params:
            if k == name:
                return v
        raise KeyError(f"{self.kind} has no parameter {name!r}; has {[k for k, _ in self.params]}")

    @property
    def params_text(self) -> str:
        """``state=open area_mm2=0.5`` (empty for none)."""
        return " ".join(f"{k}={_fmt(v)}" for k, v in self.params)

    def command(self) -> str:
        """The ``/bench/fault`` command that creates this fault."""
        words = [self.kind, f"target={self.target}"]
        words += [f"{k}={_fmt(v)}" for k, v in self.params]
        words.append(f"at={_fmt(self.start_s)}")
        if self.duration_s is not None:
            words.append(f"for={_fmt(self.duration_s)}")
        return " ".join(words)


def _fmt(v: Any) -> str:
    return f"{v:.10g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True)
class FaultSet:
    """The faults active at a tick (the ``/_bench/faults`` payload), sorted by key.

    Crosses a process as a labelled array (``<i>.<kind>.<target>.<field>``; a choice parameter
    as the index of its value): :meth:`to_array` / :meth:`from_array` are its only encoder and
    decoder.
    """

    faults: tuple[Fault, ...] = ()

    def wire(self) -> FaultSet:
        return self  # float64 fields: exact on the wire

    def __bool__(self) -> bool:
        return bool(self.faults)

    def of(self, kind: str) -> tuple[Fault, ...]:
        """The active faults of one kind."""
        return tuple(f for f in self.faults if f.kind == kind)

    def get(self, kind: str, target: str) -> Fault | None:
        """The active fault of ``kind`` on ``target`` (or None)."""
        for f in self.faults:
            if f.kind == kind and f.target == target:
                return f
        return None

    def at(self, time_s: float) -> FaultSet:
        """The faults of this set active at ``time_s``, by their own times: per ``(kind,
        target)`` the one with the latest start at or before ``time_s`` (a later fault on the
        same key replaces an earlier one, as the injector applies them), if it has not ended.

        The injector's set covers the ticks up to its next step (:class:`FaultInjector`,
        ``step_every_ticks``); for the ticks of one step period it is the set itself.
        """
        latest: dict[tuple[str, str], Fault] = {}
        for f in self.faults:
            if f.start_s <= time_s + _EPS_S:
                cur = latest.get(f.key)
                if cur is None or f.start_s >= cur.start_s:
                    latest[f.key] = f
        active = tuple(latest[k] for k in sorted(latest) if latest[k].end_s > time_s + _EPS_S)
        return self if active == self.faults else FaultSet(active)

    def to_array(self) -> LabelledArray:
        names: list[str] = []
        values: list[float] = []
        for i, f in enumerate(self.faults):
            stem = f"{i}.{f.kind}.{f.target}"
            names += [f"{stem}.start_s", f"{stem}.duration_s", f"{stem}.seed"]
            values += [
                float(f.start_s),
                math.inf if f.duration_s is None else float(f.duration_s),
                float(f.seed),
            ]
            spec = {p.name: p for p in FAULT_KINDS[f.kind].params}
            for k, v in f.params:
                names.append(f"{stem}.p.{k}")
                choices = spec[k].choices
                values.append(float(choices.index(v)) if choices else float(v))
        return LabelledArray(tuple(names), tuple(values))

    @staticmethod
    def from_array(array: LabelledArray) -> FaultSet:
        rows: dict[int, dict[str, Any]] = {}
        for name, value in zip(array.names, array.values, strict=True):
            index, kind, target, rest = name.split(".", 3)
            row = rows.setdefault(int(index), {"kind": kind, "target": target, "p": {}})
            if rest.startswith("p."):
                row["p"][rest[2:]] = value
            else:
                row[rest] = value
        faults = []
        for i in sorted(rows):
            row = rows[i]
            params = []
            for p in FAULT_KINDS[row["kind"]].params:
                if p.name in row["p"]:
                    v = row["p"][p.name]
                    params.append((p.name, p.choices[int(v)] if p.choices else float(v)))
            duration = row["duration_s"]
            faults.append(
                Fault(
                    row["kind"],
                    row["target"],
                    float(row["start_s"]),
                    None if math.isinf(duration) else float(duration),
                    tuple(params),
                    int(row["seed"]),
                )
            )
        return FaultSet(tuple(faults))


NO_FAULTS = FaultSet()


class FaultFeed:
    """What a device keeps of ``/_bench/faults``: the last set received (the injector
    publishes on change), read at each tick by time (:meth:`FaultSet.at`)."""

    def __init__(self) -> None:
        self.window: FaultSet = NO_FAULTS

    def at_tick(self, tick: TickInfo, inputs: TickInputs) -> FaultSet:
        """The faults active at ``tick``, after taking a new set from ``inputs`` if one came."""
        value = inputs.latest(FAULTS_TOPIC)
        if value is not None:
            self.window = value
        if not self.window:
            return NO_FAULTS
        return self.window.at(tick.stamp_ns * 1e-9)


def fault_input() -> PortSpec:
    """The optional input a device declares when its bench has an injector (next tick: the
    injector publishes the set for the next tick, on change; the device keeps the last one)."""
    return PortSpec(
        FAULTS_TOPIC,
        PortKind.ARRAY,
        description="active injected faults (internal coupling from the fault injector)",
        required=False,
        value_type=FaultSet,
        optional=True,
    )


# --------------------------------------------------------------------------- validation

_KIND_FIELD = Field("kind", REQUIRED, "fault kind", choices=tuple(FAULT_KINDS), type=str)
_TARGET_FIELD = Field("target", REQUIRED, "the faulty part", type=str, min_length=1)
_START_FIELD = Field(
    "start_s", 0.0, "simulated time the fault starts", low=0.0, unit="s", type=float
)
_DURATION_FIELD = Field(
    "duration_s",
    None,
    "how long it lasts (none = until cleared)",
    low=0.0,
    low_open=True,
    unit="s",
    type=float,
    optional=True,
)
_TOP_KEYS = ("kind", "target", "start_s", "duration_s", "params")


def _allowed_of(f: Field) -> str:
    return f.range_text() or ("a non-empty name" if f.value_type() is str else "")


def _check(f: Field, value: Any, file: str, path: str) -> Any:
    try:
        return f.check(value, file=file, path=path, error=FaultSpecError)
    except FaultSpecError as err:
        err.allowed = _allowed_of(f)
        raise


def _check_target(
    kind: FaultKind, target: str, targets: Mapping[str, Sequence[str]] | None, file: str, path: str
) -> str:
    known = None if targets is None else targets.get(kind.group)
    choices = None if known is None else (*known, *((TARGET_ALL,) if kind.allow_all else ()))
    allowed = (
        "{" + ", ".join(choices) + "}" if choices is not None else "a name of [A-Za-z0-9_]{1,64}"
    )
    if not _TARGET_RE.match(target) or (choices is not None and target not in choices):
        raise _error(file, path, target, f"must be one of {allowed}", allowed)
    return target


def _check_params(kind: FaultKind, raw: Any, file: str, path: str) -> tuple[tuple[str, Any], ...]:
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise _error(file, path, raw, "must be a mapping of parameter -> value", "a mapping")
    allowed = ", ".join(p.name for p in kind.params) or "none"
    for key in raw:
        if key not in {p.name for p in kind.params}:
            raise _error(
                file,
                f"{path}.{key}",
                raw[key],
                f"is an unknown parameter of {kind.name}; allowed: {allowed}",
                allowed,
            )
    try:
        values = validate_section(kind.params, raw, file=file, path=path, error=FaultSpecError)
    except FaultSpecError as err:
        name = err.path.rsplit(".", 1)[-1]
        spec = next((p for p in kind.params if p.name == name), None)
        err.allowed = _allowed_of(spec) if spec is not None else allowed
        raise
    return tuple((p.name, values[p.name]) for p in kind.params)


def fault_from_dict(
    data: Any,
    *,
    file: str = "bench config",
    path: str = "faults[0]",
    targets: Mapping[str, Sequence[str]] | None = None,
    rng: np.random.Generator | None = None,
    seed: int = 0,
) -> Fault:
    """One fault of a config ``faults:`` list.

    ``{kind, target, start_s (number, or [lo, hi]: drawn from ``rng``), duration_s, params}``.

    :param targets: known names per target group (None: any well-formed name).
    :raises FaultSpecError: naming the field, the value and the allowed range.
    """
    if not isinstance(data, Mapping):
        raise _error(file, path, data, "must be a mapping with keys kind, target, ...", "")
    for key in data:
        if key not in _TOP_KEYS:
            allowed = ", ".join(_TOP_KEYS)
            raise _error(
                file, f"{path}.{key}", data[key], f"is an unknown key; allowed: {allowed}", allowed
            )
    for f in (_KIND_FIELD, _TARGET_FIELD):
        if f.name not in data:
            raise _error(file, f"{path}.{f.name}", None, "must be given", _allowed_of(f))
    kind = FAULT_KINDS[_check(_KIND_FIELD, data["kind"], file, f"{path}.kind")]
    target = _check_target(
        kind, _check(_TARGET_FIELD, data["target"], file, f"{path}.target"), targets, file,
        f"{path}.target",
    )  # fmt: skip
    raw_start = data.get("start_s", 0.0)
    if isinstance(raw_start, list | tuple):
        lo, hi = (
            _check(_START_FIELD, v, file, f"{path}.start_s[{i}]")
            for i, v in enumerate(raw_start)
        ) if len(raw_start) == 2 else (None, None)  # fmt: skip
        if lo is None or hi is None or hi < lo:
            raise _error(
                file,
                f"{path}.start_s",
                raw_start,
                "must be a number >= 0 or a window [lo, hi] with 0 <= lo <= hi",
                "[0, inf) or [lo, hi]",
            )
        start = lo if rng is None else float(lo + (hi - lo) * rng.random())
    else:
        start = _check(_START_FIELD, raw_start, file, f"{path}.start_s")
    duration = _check(_DURATION_FIELD, data.get("duration_s"), file, f"{path}.duration_s")
    params = _check_params(kind, data.get("params"), file, f"{path}.params")
    return Fault(kind.name, target, start, duration, params, int(seed))


@dataclass(frozen=True)
class Clear:
    """A ``clear`` command: every fault (``kind`` None), or one kind, optionally one target."""

    kind: str | None = None
    target: str | None = None

    def matches(self, fault: Fault) -> bool:
        return (self.kind is None or fault.kind == self.kind) and (
            self.target is None or fault.target == self.target
        )


_COMMAND = "/bench/fault"


def _word_value(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def parse_command(
    text: Any,
    now_s: float,
    targets: Mapping[str, Sequence[str]] | None = None,
    seed: int = 0,
) -> Fault | Clear:
    """One ``/bench/fault`` command (module doc grammar) applied at ``now_s``.

    :raises FaultSpecError: naming the field (``command``, ``command.<key>``), the value and
        what is allowed.
    """
    kinds = "{" + ", ".join(["clear", *FAULT_KINDS]) + "}"
    if not isinstance(text, str):
        raise _error(_COMMAND, "command", text, "must be a string", "a command string")
    if len(text) > MAX_COMMAND_CHARS:
        raise _error(
            _COMMAND,
            "command",
            text,
            f"must have at most {MAX_COMMAND_CHARS} characters (has {len(text)})",
            f"at most {MAX_COMMAND_CHARS} characters",
        )
    if not text.isprintable():
        raise _error(
            _COMMAND, "command", text, "must be printable (no NUL or control characters)",
            "printable text",
        )  # fmt: skip
    words = text.split()
    if not words:
        raise _error(_COMMAND, "command", text, f"must start with one of {kinds}", kinds)
    head, rest = words[0], words[1:]
    if head == "clear":
        if rest == ["all"]:
            return Clear()
        if not rest or rest[0] not in FAULT_KINDS:
            allowed = "{" + ", ".join(["all", *FAULT_KINDS]) + "}"
            raise _error(
                _COMMAND, "command.kind", rest[0] if rest else None,
                f"must be one of {allowed} after 'clear'", allowed,
            )  # fmt: skip
        target = None
        for w in rest[1:]:
            key, sep, value = w.partition("=")
            if key != "target" or not sep or target is not None:
                raise _error(_COMMAND, "command", w, "must be one target=<name>", "target=<name>")
            target = value
        return Clear(rest[0], target)
    pairs: dict[str, str] = {}
    for w in rest:
        key, sep, value = w.partition("=")
        if not sep or not key or not value:
            raise _error(_COMMAND, "command", w, "must be key=value", "key=value")
        if key in pairs:
            raise _error(_COMMAND, f"command.{key}", value, "is given twice", "once")
        pairs[key] = value
    if head not in FAULT_KINDS:
        raise _error(_COMMAND, "command.kind", head, f"must be one of {kinds}", kinds)
    kind = FAULT_KINDS[head]
    if "target" not in pairs:
        raise _error(_COMMAND, "command.target", None, "must be given", "target=<name>")
    target = _check_target(kind, pairs.pop("target"), targets, _COMMAND, "command.target")
    at = now_s
    if "at" in pairs:
        at = max(now_s, _check(_START_FIELD, _word_value(pairs.pop("at")), _COMMAND, "command.at"))
    duration = None
    if "for" in pairs:
        duration = _check(_DURATION_FIELD, _word_value(pairs.pop("for")), _COMMAND, "command.for")
    params = _check_params(kind, {k: _word_value(v) for k, v in pairs.items()}, _COMMAND, "command")
    # a choice parameter given as a number word ('state=1') stays a number and is rejected
    return Fault(kind.name, target, float(at), duration, params, int(seed))


# --------------------------------------------------------------------------- participant


class FaultInjector(Participant):
    """Schedules and applies injected faults (module doc).

    :param faults: the config's ``faults:`` list (mappings, :func:`fault_from_dict`).
    :param seed: seed of the injector's generator (start windows, the faults' own seeds).
    :param targets: known target names per group (``valve``, ``chamber``, ``pressure_sensor``,
        ``laser``, ``hv``, ``camera``); a group not given accepts any well-formed name.
    :param diagnostics_every_ticks: period of the active-fault statuses (and of the rejection
        rate limit, and of the repeated ``/_bench/faults``) [ticks].
    :param file: where the config came from (for error messages).
    :param tick_period_s: the bench's tick [s]: the injector works one tick ahead (module doc).
    :param step_every_ticks: the injector's step period n [ticks]: at each step it applies the
        commands delivered since the last one (effective from the next tick) and publishes the
        faults active at any tick up to its next step, each with its own start and end; the
        devices read them by time (:meth:`FaultSet.at`), so a scheduled fault still shows from
        the first tick at or after its start. Across processes it then takes part in one tick
        in n.
    :raises FaultSpecError: an invalid config fault (field, value, allowed range).
    """

    default_name = "fault_injector"

    def __init__(
        self,
        faults: Sequence[Mapping[str, Any]] = (),
        seed: int = 0,
        targets: Mapping[str, Sequence[str]] | None = None,
        diagnostics_every_ticks: int = 100,
        file: str = "bench config",
        tick_period_s: float = 0.01,
        step_every_ticks: int = 1,
    ) -> None:
        if isinstance(faults, Mapping) or not isinstance(faults, Sequence):
            raise _error(file, "faults", faults, "must be a list of faults", "a list")
        self._rng = np.random.default_rng(int(seed))
        self.targets = None if targets is None else {k: tuple(v) for k, v in targets.items()}
        self._diag_every = max(1, int(diagnostics_every_ticks))
        if not tick_period_s > 0:
            raise _error(file, "tick_period_s", tick_period_s, "must be > 0", "(0, inf) s")
        self._tick_period_ns = round(float(tick_period_s) * 1e9)
        if isinstance(step_every_ticks, bool) or not isinstance(step_every_ticks, int):
            raise _error(file, "fault_period_s", step_every_ticks, "must be whole ticks", ">= 1")
        if step_every_ticks < 1 or self._diag_every % step_every_ticks:
            raise _error(
                file, "fault_period_s", step_every_ticks * float(tick_period_s),
                f"must be a whole number of ticks dividing diagnostics_period_s "
                f"({self._diag_every} ticks)",
                f"k * {float(tick_period_s):g} s dividing the diagnostics period",
            )  # fmt: skip
        self._every = int(step_every_ticks)
        self._scheduled: list[Fault] = []
        for i, data in enumerate(faults):
            fault = fault_from_dict(
                data,
                file=file,
                path=f"faults[{i}]",
                targets=self.targets,
                rng=self._rng,
                seed=self._new_seed(),
            )
            self._scheduled.append(fault)
        self._scheduled.sort(key=lambda f: f.start_s)  # stable: list order at equal starts
        self._active: dict[tuple[str, str], Fault] = {}
        self.current: FaultSet = NO_FAULTS
        """The active set published at the last tick."""
        self.reporter = RejectionReporter(self.default_name, self._diag_every)
        self._ended: list[StatusEntry] = []
        self.history: list[tuple[float, str, str]] = []
        """(time_s, 'start'|'end'|'clear', fault command) of every change (tests, reports)."""
        self.rejections: list[tuple[int, str, str]] = []
        """(tick, topic, reason) of every rejected command (the node logs them)."""
        self.log: list[tuple[str, str]] = []
        """(level, line) for the host to log."""

    def _new_seed(self) -> int:
        return int(self._rng.integers(0, 2**31 - 1))

    @property
    def step_every_ticks(self) -> int:
        return self._every

    # -- ports --------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                FAULT_COMMAND_TOPIC,
                PortKind.TEXT,
                description="fault command: '<kind> target=<name> [param=value ...] [at=s] "
                "[for=s]', 'clear all', 'clear <kind> [target=<name>]'",
                every_ticks=0,
                external=True,
            )
        ]

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                FAULTS_TOPIC,
                PortKind.ARRAY,
                description="the faults active from the next tick (internal coupling; on "
                "change and once per diagnostics period)",
                every_ticks=0,
                value_type=FaultSet,
            ),
            PortSpec(
                DIAGNOSTICS_TOPIC,
                PortKind.DIAGNOSTICS,
                description="every active fault, fault starts/ends, rejected commands",
                every_ticks=0,
            ),
        ]

    def services(self) -> list[ServiceSpec]:
        return [ServiceSpec(CLEAR_SERVICE, "trigger", "clear every fault ('clear all')")]

    def call_service(self, name: str, request: Any) -> ServiceReply:
        if name == CLEAR_SERVICE:
            return ServiceReply(
                True,
                f"queued 'clear all'; applied at the next tick (faults on {DIAGNOSTICS_TOPIC})",
                ((FAULT_COMMAND_TOPIC, "clear all"),),
            )
        return super().call_service(name, request)

    # -- tick ---------------------------------------------------------------------------
    def _status(self, fault: Fault) -> StatusEntry:
        kind = FAULT_KINDS[fault.kind]
        until = "none" if fault.duration_s is None else f"{fault.end_s:.6g}"
        params = fault.params_text
        return StatusEntry(
            1,
            f"{self.default_name}/{fault.kind}/{fault.target}",
            f"injected fault {fault.kind} on {fault.target}"
            + (f" ({params})" if params else "")
            + f" since {fault.start_s:.6g} s, shown by {kind.device}",
            fault.target,
            (
                ("kind", fault.kind),
                ("target", fault.target),
                ("params", params),
                ("since_s", f"{fault.start_s:.6g}"),
                ("until_s", until),
                ("device", kind.device),
            ),
        )

    def _end(self, fault: Fault, time_s: float, why: str) -> None:
        del self._active[fault.key]
        self.history.append((time_s, why, fault.command()))
        self._ended.append(
            StatusEntry(
                0,
                f"{self.default_name}/{fault.kind}/{fault.target}",
                f"fault {fault.kind} on {fault.target} {'cleared' if why == 'clear' else 'ended'}"
                f" at {time_s:.6g} s",
                fault.target,
                (
                    ("kind", fault.kind),
                    ("target", fault.target),
                    ("params", fault.params_text),
                    ("since_s", f"{fault.start_s:.6g}"),
                    ("ended_s", f"{time_s:.6g}"),
                ),
            )
        )

    def _command(self, tick: TickInfo, text: Any, now_s: float) -> None:
        """Apply a command delivered at ``tick``; ``now_s``: the time it takes effect (t_{k+1})."""
        try:
            cmd = parse_command(text, now_s, self.targets, seed=0)
        except FaultSpecError as err:
            self.reporter.reject(
                err.path or "command", err.value if err.value is not None else text, err.allowed,
                str(err),
            )  # fmt: skip
            self.rejections.append((tick.index, FAULT_COMMAND_TOPIC, str(err)))
            return
        if isinstance(cmd, Clear):
            for f in sorted(self._active.values(), key=lambda f: f.key):
                if cmd.matches(f):
                    self._end(f, now_s, "clear")
            self._scheduled = [f for f in self._scheduled if not cmd.matches(f)]
            self.log.append(("info", f"tick {tick.index}: {bounded_echo(text)} applied"))
            return
        fault = Fault(
            cmd.kind, cmd.target, cmd.start_s, cmd.duration_s, cmd.params, self._new_seed()
        )
        self._scheduled.append(fault)
        self._scheduled.sort(key=lambda f: f.start_s)
        self.log.append(("info", f"tick {tick.index}: fault {fault.command()} scheduled"))

    def _advance_to(self, tick: TickInfo, t: float) -> None:
        """Apply the scheduled ends and starts up to ``t``."""
        for f in sorted(self._active.values(), key=lambda f: f.key):
            if f.end_s <= t + _EPS_S:
                self._end(f, t, "end")
        while self._scheduled and self._scheduled[0].start_s <= t + _EPS_S:
            f = self._scheduled.pop(0)
            if f.end_s <= t + _EPS_S:
                self.history.append((t, "end", f.command()))  # over before this tick
                continue
            old = self._active.get(f.key)
            if old is not None:
                self._end(old, t, "clear")
            self._active[f.key] = f
            self.history.append((t, "start", f.command()))
            self.log.append(("warn", f"tick {tick.index}: fault active: {f.command()}"))

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        # ahead: what this step publishes is what the devices show from t_{k+1} to t_{k+n}
        period = self._tick_period_ns
        t = (tick.stamp_ns + period) * 1e-9
        n_changes = len(self.history)
        for topic, value in inputs.values:
            if topic == FAULT_COMMAND_TOPIC:
                self._command(tick, value, t)
        window: dict[tuple[str, str, float, int], Fault] = {}
        for j in range(1, self._every + 1):
            self._advance_to(tick, (tick.stamp_ns + j * period) * 1e-9)
            for k in sorted(self._active):
                f = self._active[k]
                window.setdefault((f.kind, f.target, f.start_s, f.seed), f)
        changed = len(self.history) != n_changes
        faults = tuple(window[k] for k in sorted(window))
        if faults != self.current.faults:
            self.current = FaultSet(faults)
            changed = True
        out = []
        if changed or tick.index % self._diag_every == 0:
            out.append(Published(FAULTS_TOPIC, self.current))
        rejected = self.reporter.due(tick.index)
        periodic = bool(self._active) and tick.index % self._diag_every == 0
        if changed or periodic or rejected:
            statuses = [*self._ended, *(self._status(f) for f in self.current.faults), *rejected]
            self._ended = []
            out.append(Published(DIAGNOSTICS_TOPIC, Diagnostics(tick.stamp_ns, tuple(statuses))))
        return out


def fault_targets(bench_config: Mapping[str, Any]) -> dict[str, tuple[str, ...]]:
    """The target names per group of a bench config (E-Gripper or DEA; other grippers: none
    known, every well-formed name accepted)."""
    gripper = str(bench_config.get("gripper", "egripper"))
    if gripper == "dea":
        amp = bench_config.get("amplifier", {}) or {}
        return {"hv": tuple(amp.get("channels", ("hv",))), "camera": ("camera",)}
    if gripper != "egripper":
        return {}  # a bench whose devices do not read faults yet: any well-formed name
    from soft_gripper_ros.models.egripper import CHAMBER_NAMES
    from soft_gripper_ros.sim.sensors import LASER_TARGETS

    channels = tuple(bench_config.get("channels", ("p1", "p2", "p3", "load")))
    return {
        "valve": channels,
        "chamber": tuple(CHAMBER_NAMES),
        "pressure_sensor": channels,
        "laser": tuple(LASER_TARGETS),
        "camera": ("camera",),
    }


def fault_injection_enabled(bench_config: Mapping[str, Any], file: str = "bench config") -> bool:
    """Whether a bench runs a fault injector: ``fault_injection`` (bool, default True). True:
    the builder adds the ``faults`` role (:func:`build_fault_injector`) and builds every device
    that shows faults with ``fault_input=True``; False: the bench exactly as without fault
    injection (no injector, no device declares ``/_bench/faults``).

    :raises FaultSpecError: when the value is not a bool.
    """
    value = bench_config.get("fault_injection", True)
    if not isinstance(value, bool):
        raise _error(file, "fault_injection", value, "must be true or false", "{true, false}")
    return value


def build_fault_injector(bench_config: Mapping[str, Any], options: Any = None) -> FaultInjector:
    """The injector of a bench: ``faults:`` (list, default none), ``fault_seed`` (default 0;
    ``options.seed`` overrides it when set), ``diagnostics_period_s`` and ``tick_period_s``.
    Role ``faults``, node name ``fault_injector`` (its output reaches the devices at the next
    tick; it works one tick ahead, so they show a fault from its start)."""
    from soft_gripper_ros.sim.participants.common import period_ticks

    tick_s = float(bench_config["tick_period_s"])
    diag_every = period_ticks(
        float(bench_config.get("diagnostics_period_s", 1.0)), tick_s, "diagnostics"
    )
    seed = getattr(options, "seed", None)
    if seed is None:
        seed = int(bench_config.get("fault_seed", 0))
    return FaultInjector(
        bench_config.get("faults") or (),
        int(seed),
        fault_targets(bench_config),
        diag_every,
        tick_period_s=tick_s,
        step_every_ticks=period_ticks(
            float(bench_config.get("fault_period_s", tick_s)), tick_s, "fault_period_s"
        ),
    )


__all__ = [
    "CLEAR_SERVICE",
    "FAULTS_TOPIC",
    "FAULT_COMMAND_TOPIC",
    "FAULT_KINDS",
    "NO_FAULTS",
    "Clear",
    "Fault",
    "FaultFeed",
    "FaultInjector",
    "FaultKind",
    "FaultSet",
    "FaultSpecError",
    "build_fault_injector",
    "fault_from_dict",
    "fault_injection_enabled",
    "fault_input",
    "fault_targets",
    "parse_command",
]
