"""The valve bank as a participant: setpoint and directional commands in, valve drive out.

Inputs (users may publish them too): ``/valves/<ch>/set_pressure`` (Float64, Pa gauge),
``/valves/<ch>/directional`` (Bool, true = charge). Outputs: the valve drive for the plant on
``/_bench/valve_drive`` (same tick: the valve and the chambers it feeds are one pneumatic
circuit, integrated together in the plant ODE) and ``/diagnostics`` (periodic, and at once after
a rejected command).

The drive of a tick is a *schedule*: consecutive segments ``(duration, drive per channel)`` that
cover the tick. A solenoid switching inside the tick (its delay, 001 Sec. 4.2) starts a new
segment at the switching instant, so the valve timing does not depend on the control period.
The wire format of ``/_bench/valve_drive`` is encoded and decoded here only
(:class:`DriveSchedule`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any, ClassVar

from soft_gripper_ros.devices.status import ERROR, DeviceStatus
from soft_gripper_ros.models.regulator import ValveDrive
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import (
    DIAGNOSTICS_TOPIC,
    RejectionReporter,
    diagnostics,
)
from soft_gripper_ros.sim.participants.faults import (
    FAULTS_TOPIC,
    NO_FAULTS,
    FaultFeed,
    FaultSet,
    fault_input,
)
from soft_gripper_ros.sim.participants.ports import (
    Diagnostics,
    LabelledArray,
    PortKind,
    PortSpec,
    Published,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.valve_bank import ValveBankParticipant

DRIVE_TOPIC = "/_bench/valve_drive"

Schedule = list[tuple[float, dict[str, ValveDrive]]]
"""``[(duration_s, {channel: drive}), ...]`` covering one tick."""


def setpoint_topic(channel: str) -> str:
    return f"/valves/{channel}/set_pressure"


def directional_topic(channel: str) -> str:
    return f"/valves/{channel}/directional"


class SegmentSchedule:
    """The drive of one tick: segments ``(duration_s, {channel: drive})`` covering it.

    Crosses a process as a labelled array (``<i>.duration_s``, ``<i>.<ch>.<field>``):
    :meth:`to_array` / :meth:`from_array` are the only encoder and decoder of that format.
    A subclass names its drive dataclass (``drive_type``: float and bool fields).
    """

    __slots__ = ("segments",)
    drive_type: ClassVar[type]
    _fields: ClassVar[tuple[tuple[str, bool], ...]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._fields = tuple((f.name, f.type in (bool, "bool")) for f in fields(cls.drive_type))

    def __init__(self, segments: list[tuple[float, dict[str, Any]]]) -> None:
        self.segments = segments

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and self.segments == other.segments

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.segments!r})"

    def wire(self) -> SegmentSchedule:
        return self  # float64 fields and bools: exact on the wire

    def to_array(self) -> LabelledArray:
        names: list[str] = []
        values: list[float] = []
        for i, (duration_s, drives) in enumerate(self.segments):
            names.append(f"{i}.duration_s")
            values.append(float(duration_s))
            for ch, drive in drives.items():
                for name, _ in self._fields:
                    names.append(f"{i}.{ch}.{name}")
                    values.append(float(getattr(drive, name)))
        return LabelledArray(tuple(names), tuple(values))

    @classmethod
    def from_array(cls, array: LabelledArray) -> SegmentSchedule:
        segments: dict[int, tuple[list[float], dict[str, dict[str, float]]]] = {}
        for name, value in zip(array.names, array.values, strict=True):
            index, _, rest = name.partition(".")
            seg = segments.setdefault(int(index), ([0.0], {}))
            if rest == "duration_s":
                seg[0][0] = value
            else:
                ch, _, field = rest.partition(".")
                seg[1].setdefault(ch, {})[field] = value
        out = []
        for i in sorted(segments):
            duration, per = segments[i]
            drives = {
                ch: cls.drive_type(**{n: (v[n] >= 0.5) if b else v[n] for n, b in cls._fields})
                for ch, v in per.items()
            }
            out.append((duration[0], drives))
        return cls(out)


class DriveSchedule(SegmentSchedule):
    """The valve bank's drive of one tick (:class:`ValveDrive` per channel)."""

    __slots__ = ()
    drive_type = ValveDrive


def drive_input() -> PortSpec:
    """The plant's same-tick input of the valve bank's drive schedule (every pneumatic plant)."""
    return PortSpec(
        DRIVE_TOPIC,
        PortKind.ARRAY,
        description="valve state per channel",
        timing=Timing.SAME_TICK,
        required=True,
        value_type=DriveSchedule,
    )


class ValveBank(Participant):
    """Proportional + solenoid directional valve per channel.

    :param valves_section: the ``valves:`` section of the model config.
    :param channels: channel names.
    :param diagnostics_every_ticks: period of ``/diagnostics`` in ticks (and of the rejection
        rate limit: at most one status per command topic per period, with the count).
    :param fault_input: read the injected faults (``/_bench/faults``, the last set holds; the bench has a
        :class:`~soft_gripper_ros.sim.participants.faults.FaultInjector`): ``valve_stuck`` and
        ``supply_drop`` change the drive (:meth:`ValveChannel.set_fault`). False: the port is
        not declared and nothing changes.
    """

    default_name = "valve_bank"

    def __init__(
        self,
        valves_section: Mapping[str, Any],
        channels: Sequence[str],
        diagnostics_every_ticks: int = 100,
        fault_input: bool = False,
    ) -> None:
        self.core = ValveBankParticipant(valves_section, tuple(channels))
        self.channels = tuple(channels)
        self._diag_every = int(diagnostics_every_ticks)
        self._fault_input = bool(fault_input)
        self._faults: FaultSet = NO_FAULTS
        self._fault_feed = FaultFeed()
        self.reporter = RejectionReporter(self.default_name, self._diag_every)
        self._force_diag = False
        self._drive_cache: dict[str, tuple[tuple[float, bool], ValveDrive]] = {}
        self._safe_state_reason = ""
        self._lost: list[str] = []
        """Every participant whose loss sent the bank to its safe state, in order (a second
        loss before the next tick must not hide the first from /diagnostics)."""
        self.rejections: list[tuple[int, str, str]] = []
        """(tick, topic, reason) of every rejected command (the node logs them)."""
        self.log: list[tuple[str, str]] = []
        """(level, line) for the host to log."""
        self._handlers = {}
        for ch in self.channels:
            self._handlers[setpoint_topic(ch)] = lambda v, ch=ch: self.core.write_setpoint(
                ch, float(v)
            )
            self._handlers[directional_topic(ch)] = lambda v, ch=ch: self.core.write_directional(
                ch, bool(v)
            )

    def inputs(self) -> list[PortSpec]:
        out = []
        for ch in self.channels:
            out.append(
                PortSpec(
                    setpoint_topic(ch),
                    PortKind.SCALAR,
                    "Pa gauge",
                    f"proportional valve setpoint of channel {ch}",
                    every_ticks=0,
                    external=True,
                )
            )
            out.append(
                PortSpec(
                    directional_topic(ch),
                    PortKind.FLAG,
                    "",
                    f"directional valve of channel {ch}: true = charge, false = vent",
                    every_ticks=0,
                    external=True,
                )
            )
        if self._fault_input:
            out.append(fault_input())
        return out

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                DRIVE_TOPIC,
                PortKind.ARRAY,
                "",
                "drive schedule of the tick for the plant (internal coupling)",
                timing=Timing.SAME_TICK,
                value_type=DriveSchedule,
            ),
            PortSpec(
                DIAGNOSTICS_TOPIC,
                PortKind.DIAGNOSTICS,
                "",
                "health of every valve channel",
                every_ticks=0,
            ),
        ]

    def on_participants_lost(self, nodes: Sequence[str]) -> list[Published]:
        """Safe state, as a valve terminal on loss of its controller's heartbeat: every
        setpoint to 0 and every line vented; reported on /diagnostics (ERROR)."""
        for ch in self.channels:
            self.core.write_setpoint(ch, 0.0)
            self.core.write_directional(ch, False)
        self._lost.extend(n for n in nodes if n not in self._lost)
        self._safe_state_reason = f"participants {self._lost} lost: every channel vented"
        self.log.append(("warn", f"safe state: {self._safe_state_reason}"))
        self._force_diag = True
        return []

    def _drives(self) -> dict[str, ValveDrive]:
        """The drive of every channel now; unchanged channels return the same object (the
        plant then skips re-validating it)."""
        out = {}
        for ch, dev in self.core.channels.items():
            key = (
                dev.proportional.reference_gauge_pa,
                dev.directional.charge_active,
                dev.fault_key,
            )
            cached = self._drive_cache.get(ch)
            if cached is None or cached[0] != key:
                cached = (key, dev.drive())
                self._drive_cache[ch] = cached
            out[ch] = cached[1]
        return out

    def _next_switch_s(self, horizon_s: float) -> float:
        """Time to the next directional switch within ``horizon_s`` (else ``horizon_s``)."""
        nxt = horizon_s
        for dev in self.core.channels.values():
            d = dev.directional
            if d.charge_active != d.charge_commanded and 0.0 < d._remaining_s < nxt:  # noqa: SLF001
                nxt = d._remaining_s  # noqa: SLF001 - the participant owns its devices
        return nxt

    def _schedule(self, dt_s: float) -> Schedule:
        """Step the valves over the tick; one segment per directional switch inside it."""
        if dt_s <= 0.0:
            return [(0.0, self._drives())]
        out: Schedule = []
        t = 0.0
        while t < dt_s - 1e-12:
            h = self._next_switch_s(dt_s - t)
            out.append((h, self._drives()))
            self.core.step(h)
            t += h
        return out

    def _allowed(self, topic: str) -> str:
        if topic.endswith("/directional"):
            return "{true, false}"
        ch = topic.split("/")[2]
        high = self.core.channels[ch].params.proportional.max_setpoint_gauge_pa
        return f"[0, {high:g}] Pa gauge"

    def _apply_faults(self, faults: FaultSet) -> None:
        """Set every channel's injected faults from the active set."""
        self._faults = faults
        drop_all = faults.get("supply_drop", "all")
        for ch, dev in self.core.channels.items():
            stuck = faults.get("valve_stuck", ch)
            drop = faults.get("supply_drop", ch) or drop_all
            supply = None
            if drop is not None:
                supply = 1e3 * float(drop.param("pressure_kpa"))
                if drop_all is not None and drop is not drop_all:
                    supply = min(supply, 1e3 * float(drop_all.param("pressure_kpa")))
            dev.set_fault(None if stuck is None else str(stuck.param("state")), supply)
        self._force_diag = True

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        if self._fault_input:
            faults = self._fault_feed.at_tick(tick, inputs)
            if faults != self._faults:
                self._apply_faults(faults)
        for topic, value in inputs.values:
            if topic == FAULTS_TOPIC:
                continue
            err = self._handlers[topic](value)
            if err is not None:
                self.rejections.append((tick.index, topic, err))
                self.reporter.reject(topic, value, self._allowed(topic), err)
        out = [Published(DRIVE_TOPIC, DriveSchedule(self._schedule(tick.dt_s)))]
        rejected = self.reporter.due(tick.index)
        if self._force_diag or rejected or tick.index % self._diag_every == 0:
            self._force_diag = False
            statuses = dict(self.core.statuses())
            if self._safe_state_reason:
                statuses["safe_state"] = DeviceStatus(
                    ERROR, self._safe_state_reason, {"cause": "participant lost"}
                )
            diag = diagnostics(tick.stamp_ns, self.default_name, statuses)
            if rejected:
                diag = Diagnostics(diag.stamp_ns, (*diag.status, *rejected))
            out.append(Published(DIAGNOSTICS_TOPIC, diag))
        return out
