"""The HV amplifier rack as a participant (EMCO Q101-5 like, 000_8ebb97c6a9db4847.txt Sec. 3.2.3:
0-5.4 kV, 50 uA): voltage commands in, a same-tick voltage schedule for the DEA plant out.

Inputs (users may publish the commands too):

* ``/hv/<ch>/set_voltage`` (Float64, V): output setpoint of channel ``ch``;
* ``/hv/<ch>/control_v`` (Float64, V): the amplifier's 0-5 V analogue control input
  (``control_full_scale_v`` = the maximum output), the same setpoint in the device's own units;
* ``/hv/arm_command`` (Bool): the key switch (the ``/hv/arm`` SetBool service sends the same
  value); a controller's ``arm`` / ``disarm`` step publishes it;
* ``/_bench/dea_load`` (next tick, from the plant): capacitance, leakage and breakdown per finger.

Outputs: ``/_bench/hv_drive`` (same tick: the voltage across each finger over the tick, a
:class:`VoltageSchedule`), ``/hv/<ch>/voltage`` (Float64, V, measured output, ripple included),
``/hv/<ch>/current`` (Float64, A, measured output current), ``/hv/state`` (Float64MultiArray:
``armed``, ``tripped.<ch>``, ``setpoint_v.<ch>``, ``current_limited.<ch>``,
``peak_current_a.<ch>`` = the largest current of the tick's substeps), ``/diagnostics``
(periodic, and at once on every event: arm change, rejection, clamp, trip).

Behaviour (the device model is :class:`~soft_gripper_ros.devices.hv_amplifier.HighVoltageAmplifier`:
first-order rise, current limit into ``C || G``; this participant adds the rack around it):

* Interlock: no voltage before the key switch is armed; while disarmed every setpoint command is
  rejected (the setpoint stays 0); disarming disables the output (it discharges through the
  bleeder at the sink limit) and resets every setpoint to 0.
* Commands never raise: NaN / inf / negative values are rejected naming the field (topic), the
  value and the range; values above the maximum are clamped to it and reported (WARN).
* Load: the channel's capacitance and leakage are the sums over the fingers it feeds
  (``finger_channels``), as the plant reported them at the previous tick (one control period of
  delay on a quantity that changes with the finger's slow stretch; the charging current the
  changing capacitance draws at constant voltage, dC/dt U, is neglected).
* Trip (latched until the key switch is armed again): a breakdown the plant reports on a finger
  of the channel, or the current limit active without a break for ``overcurrent_trip_s`` (a
  shorted load; charging the fingers takes C U / I = 3 nF x 5.4 kV / 50 uA = 0.33 s). A trip
  crowbars the output: 0 V from the start of the next tick, i.e. at most one control period after
  the breakdown instant (reported in the diagnostics as ``trip_delay_s``).
* Ripple: the converter's switching ripple (kHz, far above the control rate) as a seeded uniform
  draw in +-``ripple_fraction_pp`` / 2 of the output per schedule segment (its aliased sample),
  on the voltage the fingers see and on the monitor.

The wire format of ``/_bench/hv_drive`` is encoded and decoded here only (:class:`VoltageSchedule`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from soft_gripper_ros.devices.hv_amplifier import HighVoltageAmplifier, HighVoltageAmplifierConfig
from soft_gripper_ros.sim.participants.base import Participant, ServiceReply, TickInfo
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, RejectionReporter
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
    ServiceSpec,
    StatusEntry,
    TickInputs,
    Timing,
)

DRIVE_TOPIC = "/_bench/hv_drive"
LOAD_TOPIC = "/_bench/dea_load"
ARM_TOPIC = "/hv/arm_command"
ARM_SERVICE = "/hv/arm"
STATE_TOPIC = "/hv/state"


def set_voltage_topic(channel: str) -> str:
    return f"/hv/{channel}/set_voltage"


def control_topic(channel: str) -> str:
    return f"/hv/{channel}/control_v"


def voltage_topic(channel: str) -> str:
    return f"/hv/{channel}/voltage"


def current_topic(channel: str) -> str:
    return f"/hv/{channel}/current"


class VoltageSchedule:
    """The voltage across each finger over one tick: ``[(duration_s, (U_f0, U_f1, ...)), ...]``.

    Crosses a process as a labelled array (``<i>.duration_s``, ``<i>.<finger>``):
    :meth:`to_array` / :meth:`from_array` are the only encoder and decoder of that format.
    """

    __slots__ = ("fingers", "segments")

    def __init__(
        self, fingers: Sequence[str], segments: list[tuple[float, tuple[float, ...]]]
    ) -> None:
        self.fingers = tuple(fingers)
        self.segments = segments

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, VoltageSchedule)
            and self.fingers == other.fingers
            and self.segments == other.segments
        )

    def __repr__(self) -> str:
        return f"VoltageSchedule({self.fingers!r}, {self.segments!r})"

    def wire(self) -> VoltageSchedule:
        return self  # float64: exact on the wire

    def to_array(self) -> LabelledArray:
        names: list[str] = []
        values: list[float] = []
        for i, (duration_s, volts) in enumerate(self.segments):
            names.append(f"{i}.duration_s")
            values.append(float(duration_s))
            for f, v in zip(self.fingers, volts, strict=True):
                names.append(f"{i}.{f}")
                values.append(float(v))
        return LabelledArray(tuple(names), tuple(values))

    @staticmethod
    def from_array(array: LabelledArray) -> VoltageSchedule:
        fingers: list[str] = []
        rows: dict[int, dict[str, float]] = {}
        for name, value in zip(array.names, array.values, strict=True):
            index, _, key = name.partition(".")
            rows.setdefault(int(index), {})[key] = value
            if key != "duration_s" and key not in fingers:
                fingers.append(key)
        segments = [
            (rows[i]["duration_s"], tuple(rows[i][f] for f in fingers)) for i in sorted(rows)
        ]
        return VoltageSchedule(fingers, segments)


def _fmt(v: Any) -> str:
    try:
        return f"{float(v):.6g}"
    except (TypeError, ValueError):
        return repr(v)


class _Channel:
    """One output channel: the device, its trip and its last event."""

    def __init__(self, name: str, config: HighVoltageAmplifierConfig) -> None:
        self.name = name
        self.dev = HighVoltageAmplifier(config)
        self.dev.set_interlock(True)
        self.tripped = False
        self.trip_reason = ""
        self.trip_delay_s = math.nan
        self.limited_s = 0.0
        self.peak_current_a = 0.0
        self.monitor_v = 0.0
        self.event: tuple[int, str, tuple[tuple[str, str], ...]] | None = None
        """(level, message, (field, value, range) key-values) of the last command event."""


class HVAmplifier(Participant):
    """The HV amplifier rack of the DEA bench (module doc).

    :param config: the ``amplifier:`` section of the DEA bench config (``channels``,
        ``finger_channels``, ``device`` (HighVoltageAmplifierConfig fields),
        ``control_full_scale_v``, ``ripple_fraction_pp``, ``segments_per_tick``,
        ``overcurrent_trip_s``, ``seed``).
    :param fingers: the plant's finger names (order of the voltage schedule).
    :param diagnostics_every_ticks: period of ``/diagnostics`` in ticks (and of the rejection
        rate limit: a command topic's first rejection is reported at once, repeats within the
        period once at its end with their ``count``).
    :param fault_input: read the injected faults (``/_bench/faults``, the last set holds):
        ``hv_breakdown`` trips the channel (an arc across the output; while the fault lasts,
        every re-arm trips again), ``hv_overcurrent`` adds a short of ``conductance_us`` to the
        channel's load (the current limit holds; the over-current trip follows after
        ``overcurrent_trip_s``). False: the port is not declared and nothing changes.
    """

    default_name = "hv_amplifier"

    def __init__(
        self,
        config: Mapping[str, Any],
        fingers: Sequence[str] = ("f0", "f1", "f2"),
        diagnostics_every_ticks: int = 100,
        fault_input: bool = False,
    ) -> None:
        self.device_config = HighVoltageAmplifierConfig.from_dict(
            dict(config.get("device", {})), path="amplifier.device"
        )
        self.max_v = float(self.device_config.max_voltage_v)
        self.limit_a = float(self.device_config.current_limit_a)
        self.channel_names = tuple(config.get("channels", ("hv",)))
        self.fingers = tuple(fingers)
        finger_channels = tuple(config.get("finger_channels", (self.channel_names[0],) * 3))
        if len(finger_channels) != len(self.fingers) or not set(finger_channels) <= set(
            self.channel_names
        ):
            raise ValueError(
                f"amplifier.finger_channels={list(finger_channels)} must name one of "
                f"{list(self.channel_names)} for each finger {list(self.fingers)}"
            )
        self.finger_channels = finger_channels
        self.full_scale_v = float(config.get("control_full_scale_v", 5.0))
        self.ripple = float(config.get("ripple_fraction_pp", 0.0))
        self.segments = int(config.get("segments_per_tick", 10))
        self.trip_s = float(config.get("overcurrent_trip_s", 1.0))
        if not (self.full_scale_v > 0 and 0 <= self.ripple < 0.5 and self.segments >= 1):
            raise ValueError(
                f"amplifier: control_full_scale_v={self.full_scale_v} must be > 0, "
                f"ripple_fraction_pp={self.ripple} in [0, 0.5), segments_per_tick="
                f"{self.segments} >= 1"
            )
        self._rng = np.random.default_rng(int(config.get("seed", 0)))
        self.channels = {ch: _Channel(ch, self.device_config) for ch in self.channel_names}
        self.armed = False
        self._last_tick = TickInfo(0, 0, 0)
        self._diag_every = int(diagnostics_every_ticks)
        self._force_diag = False
        self._capacitance = dict.fromkeys(self.fingers, 0.0)
        self._leakage = dict.fromkeys(self.fingers, 0.0)
        self._broken = dict.fromkeys(self.fingers, False)
        self._breakdown_time = dict.fromkeys(self.fingers, math.nan)
        self._fault_input = bool(fault_input)
        self._faults: FaultSet = NO_FAULTS
        self._fault_feed = FaultFeed()
        self._short_s = dict.fromkeys(self.channel_names, 0.0)
        self.reporter = RejectionReporter(self.default_name, self._diag_every)
        self.rejections: list[tuple[int, str, str]] = []
        """(tick, topic, reason) of every rejected or clamped command (the node logs them)."""
        self.events: list[tuple[float, str, str]] = []
        """(time_s, channel, text) of every arm change and trip (kept for tests and reports)."""

    # -- ports ------------------------------------------------------------------------------
    def inputs(self) -> list[PortSpec]:
        out = []
        for ch in self.channel_names:
            out.append(
                PortSpec(
                    set_voltage_topic(ch),
                    PortKind.SCALAR,
                    "V",
                    f"output setpoint of channel {ch}, [0, {self.max_v:g}] V",
                    every_ticks=0,
                    external=True,
                )
            )
            out.append(
                PortSpec(
                    control_topic(ch),
                    PortKind.SCALAR,
                    "V",
                    f"0-{self.full_scale_v:g} V analogue control input of channel {ch}",
                    every_ticks=0,
                    external=True,
                )
            )
        out.append(
            PortSpec(
                ARM_TOPIC,
                PortKind.FLAG,
                description="key switch: true arms the interlock, false disarms",
                every_ticks=0,
                external=True,
            )
        )
        out.append(
            PortSpec(
                LOAD_TOPIC,
                PortKind.ARRAY,
                "F, S, 0/1",
                "capacitance, leakage, breakdown per finger (from the plant)",
            )
        )
        if self._fault_input:
            out.append(fault_input())
        return out

    def outputs(self) -> list[PortSpec]:
        out = [
            PortSpec(
                DRIVE_TOPIC,
                PortKind.ARRAY,
                "V",
                "voltage across each finger over the tick (internal coupling)",
                timing=Timing.SAME_TICK,
                value_type=VoltageSchedule,
            )
        ]
        for ch in self.channel_names:
            out.append(PortSpec(voltage_topic(ch), PortKind.SCALAR, "V", "measured output"))
            out.append(PortSpec(current_topic(ch), PortKind.SCALAR, "A", "measured current"))
        out.append(PortSpec(STATE_TOPIC, PortKind.ARRAY, "", "armed, trips, setpoints"))
        out.append(PortSpec(DIAGNOSTICS_TOPIC, PortKind.DIAGNOSTICS, "", "rack", every_ticks=0))
        return out

    def services(self) -> list[ServiceSpec]:
        return [ServiceSpec(ARM_SERVICE, "set_bool", "key switch: true arms, false disarms")]

    def call_service(self, name: str, request: Any) -> ServiceReply:
        if name == ARM_SERVICE:
            word = "arm" if request else "disarm"
            return ServiceReply(
                True,
                f"queued {word}; applied at the next tick (state on {STATE_TOPIC})",
                ((ARM_TOPIC, bool(request)),),
            )
        return super().call_service(name, request)

    def on_participants_lost(self, nodes: Sequence[str]) -> list[Published]:
        """Safe state, as an HV rack whose controller stopped: disarmed, every output dumped
        (0 V at once), reported on /diagnostics (ERROR, until re-armed)."""
        tick = self._last_tick
        for ch in self.channels.values():
            self._trip(tick, ch, f"participants {list(nodes)} lost: output dumped", math.nan)
        self.armed = False
        self.rejections.append((-1, "safe state", f"participants {list(nodes)} lost: disarmed"))
        return []

    # -- commands ---------------------------------------------------------------------------
    def _event(
        self, tick: TickInfo, ch: _Channel, level: int, topic: str, value: Any, message: str
    ) -> None:
        rng = f"[0, {self.max_v:g}] V"
        if topic.endswith("/control_v"):
            rng = f"[0, {self.full_scale_v:g}] V"
        ch.event = (
            level,
            message,
            (("field", topic), ("value", _fmt(value)), ("range", rng), ("allowed", rng)),
        )
        self.rejections.append((tick.index, topic, message))
        self.reporter.reject(topic, value, rng, message)

    def _command(
        self, tick: TickInfo, ch: _Channel, topic: str, value: Any, scale: float, top: float
    ) -> None:
        v = float(value) if isinstance(value, int | float) else math.nan
        if not math.isfinite(v) or v < 0.0:
            self._event(
                tick,
                ch,
                1,
                topic,
                value,
                f"rejected: {topic}={_fmt(value)} must be in [0, {top:g}] V",
            )
            return
        if not self.armed:
            self._event(
                tick,
                ch,
                1,
                topic,
                value,
                f"rejected: {topic}={_fmt(value)} while disarmed (arm the interlock "
                f"with {ARM_SERVICE} first)",
            )
            return
        if ch.tripped:
            self._event(
                tick,
                ch,
                1,
                topic,
                value,
                f"rejected: {topic}={_fmt(value)} while tripped ({ch.trip_reason}); "
                "re-arm to reset",
            )
            return
        if v > top:
            ch.dev.write(self.max_v)
            self._event(
                tick,
                ch,
                1,
                topic,
                value,
                f"clamped: {topic}={_fmt(value)} above the maximum {top:g} V; output "
                f"set to {self.max_v:g} V",
            )
            return
        ch.dev.write(v * scale)
        ch.event = None

    def _arm(self, tick: TickInfo, armed: bool) -> None:
        if armed == self.armed and not (armed and any(c.tripped for c in self.channels.values())):
            return
        self.armed = armed
        for ch in self.channels.values():
            if armed:
                ch.tripped, ch.trip_reason, ch.trip_delay_s = False, "", math.nan
                ch.dev.set_enabled(True)
            else:
                ch.dev.write(0.0)
                ch.dev.set_enabled(False)
            ch.limited_s = 0.0
            ch.event = None
            self.events.append((tick.time_s, ch.name, "armed" if armed else "disarmed"))
        self._force_diag = True
        self.reporter.new_burst()  # the reason of a rejection changes with the key switch

    def _trip(self, tick: TickInfo, ch: _Channel, reason: str, delay_s: float) -> None:
        if ch.tripped:
            return
        ch.tripped, ch.trip_reason, ch.trip_delay_s = True, reason, delay_s
        ch.dev.reset()  # crowbar: the output is dumped, setpoint 0, output disabled
        ch.dev.set_interlock(True)
        ch.limited_s = 0.0
        self.events.append((tick.time_s, ch.name, f"tripped: {reason}"))
        self._force_diag = True
        self.reporter.new_burst()

    def _apply_load(self, tick: TickInfo, load: LabelledArray) -> None:
        d = load.as_dict()
        for f in self.fingers:
            self._capacitance[f] = max(0.0, float(d.get(f"capacitance_f.{f}", 0.0)))
            self._leakage[f] = max(0.0, float(d.get(f"leakage_s.{f}", 0.0)))
            broken = float(d.get(f"broken.{f}", 0.0)) >= 0.5
            if broken and not self._broken[f]:
                t_b = float(d.get(f"breakdown_time_s.{f}", math.nan))
                ch = self.channels[self.finger_channels[self.fingers.index(f)]]
                delay = tick.time_s - tick.dt_s - t_b if math.isfinite(t_b) else math.nan
                self._trip(tick, ch, f"breakdown of finger {f} at t={t_b:.4f} s", delay)
            self._broken[f] = broken

    # -- tick -------------------------------------------------------------------------------
    def _apply_faults(self, tick: TickInfo, faults: FaultSet) -> None:
        """Shorts per channel from ``hv_overcurrent``; ``hv_breakdown`` is checked each tick."""
        self._faults = faults
        for c in self.channel_names:
            short = faults.get("hv_overcurrent", c)
            self._short_s[c] = 0.0 if short is None else 1e-6 * float(short.param("conductance_us"))
        self._force_diag = True

    def _breakdowns(self, tick: TickInfo) -> None:
        """An active ``hv_breakdown`` trips its channel whenever it is armed and not tripped."""
        for f in self._faults.of("hv_breakdown"):
            ch = self.channels.get(f.target)
            if ch is not None and self.armed and not ch.tripped:
                self._trip(tick, ch, f"breakdown on the output of {ch.name} (arc)", 0.0)

    def _load_of(self, ch: str) -> tuple[float, float]:
        c = sum(
            self._capacitance[f]
            for f, c_ in zip(self.fingers, self.finger_channels, strict=True)
            if c_ == ch
        )
        g = sum(
            self._leakage[f]
            for f, c_ in zip(self.fingers, self.finger_channels, strict=True)
            if c_ == ch
        )
        return min(c, 1.0), min(g + self._short_s[ch], 1.0)

    def _ripple(self, v: float) -> float:
        if self.ripple <= 0.0:
            return v
        return max(0.0, v * (1.0 + self.ripple * (float(self._rng.random()) - 0.5)))

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        self._last_tick = tick
        for topic, value in inputs.values:
            if topic == LOAD_TOPIC:
                self._apply_load(tick, value)
        if self._fault_input:
            faults = self._fault_feed.at_tick(tick, inputs)
            if faults != self._faults:
                self._apply_faults(tick, faults)
        for topic, value in inputs.values:
            if topic == ARM_TOPIC:
                self._arm(tick, bool(value))
        if self._faults:
            self._breakdowns(tick)
        for topic, value in inputs.values:
            if topic in (LOAD_TOPIC, ARM_TOPIC, FAULTS_TOPIC):
                continue
            ch_name = topic.split("/")[2]
            ch = self.channels[ch_name]
            if topic.endswith("/control_v"):
                self._command(
                    tick, ch, topic, value, self.max_v / self.full_scale_v, self.full_scale_v
                )
            else:
                self._command(tick, ch, topic, value, 1.0, self.max_v)
        segments: list[tuple[float, tuple[float, ...]]] = []
        if tick.dt_s <= 0.0:
            seen = {c: self._ripple(ch.dev.output_voltage_v) for c, ch in self.channels.items()}
            segments.append((0.0, tuple(seen[c] for c in self.finger_channels)))
            for c, ch in self.channels.items():
                ch.monitor_v = seen[c]
                ch.peak_current_a = abs(ch.dev.output_current_a)
        else:
            h = tick.dt_s / self.segments
            for ch in self.channels.values():
                ch.peak_current_a = 0.0
            for _ in range(self.segments):
                seen = {}
                for c, ch in self.channels.items():
                    cap, g = self._load_of(c)
                    ch.dev.step(h, cap, g)
                    ch.peak_current_a = max(ch.peak_current_a, abs(ch.dev.output_current_a))
                    limited = ch.dev.read().current_limited
                    ch.limited_s = ch.limited_s + h if limited else 0.0
                    seen[c] = self._ripple(ch.dev.output_voltage_v)
                    ch.monitor_v = seen[c]
                segments.append((h, tuple(seen[c] for c in self.finger_channels)))
            for ch in self.channels.values():
                if ch.limited_s >= self.trip_s - 1e-12:
                    self._trip(
                        tick,
                        ch,
                        f"over-current: current-limited for {ch.limited_s:.3f} s "
                        f"at {ch.dev.output_voltage_v:.1f} V",
                        math.nan,
                    )
        out = [Published(DRIVE_TOPIC, VoltageSchedule(self.fingers, segments))]
        names: list[str] = ["armed"]
        values: list[float] = [float(self.armed)]
        for c, ch in self.channels.items():
            out.append(Published(voltage_topic(c), float(ch.monitor_v)))
            out.append(Published(current_topic(c), float(ch.dev.output_current_a)))
            reading = ch.dev.read()
            names += [
                f"tripped.{c}",
                f"setpoint_v.{c}",
                f"current_limited.{c}",
                f"peak_current_a.{c}",
            ]
            values += [
                float(ch.tripped),
                float(reading.setpoint_v),
                float(reading.current_limited),
                float(ch.peak_current_a),
            ]
        out.append(Published(STATE_TOPIC, LabelledArray(tuple(names), tuple(values))))
        rejected = self.reporter.due(tick.index)
        if self._force_diag or rejected or tick.index % self._diag_every == 0:
            self._force_diag = False
            diag = self.diagnostics(tick.stamp_ns)
            if rejected:
                diag = Diagnostics(diag.stamp_ns, (*diag.status, *rejected))
            out.append(Published(DIAGNOSTICS_TOPIC, diag))
        return out

    def statuses(self) -> dict[str, StatusEntry]:
        """One status per channel (level 0 OK, 1 WARN after a rejected/clamped command, 2 ERROR
        while tripped)."""
        out = {}
        for c, ch in self.channels.items():
            r = ch.dev.read()
            values = [
                ("armed", str(self.armed).lower()),
                ("tripped", str(ch.tripped).lower()),
                ("trip_reason", ch.trip_reason),
                ("trip_delay_s", _fmt(ch.trip_delay_s)),
                ("setpoint_v", _fmt(r.setpoint_v)),
                ("output_voltage_v", _fmt(ch.monitor_v)),
                ("output_current_a", _fmt(r.output_current_a)),
                ("peak_current_a", _fmt(ch.peak_current_a)),
                ("current_limited", str(r.current_limited).lower()),
                ("max_voltage_v", _fmt(self.max_v)),
                ("current_limit_a", _fmt(self.limit_a)),
            ]
            if ch.tripped:
                level, message = 2, f"tripped: {ch.trip_reason} (output dumped; re-arm to reset)"
            elif ch.event is not None:
                level, message = ch.event[0], ch.event[1]
                values += list(ch.event[2])
            elif not self.armed:
                level, message = 0, "disarmed: output off (arm with /hv/arm)"
            else:
                level, message = 0, "armed"
            out[c] = StatusEntry(level, f"{self.default_name}/{c}", message, c, tuple(values))
        return out

    def diagnostics(self, stamp_ns: int) -> Diagnostics:
        """The ``/diagnostics`` message of the rack."""
        return Diagnostics(stamp_ns, tuple(self.statuses().values()))
