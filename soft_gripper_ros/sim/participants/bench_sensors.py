"""The bench instruments as a participant: plant truth in, sensor samples out.

Input: ``/_bench/plant_truth`` (same tick: the instruments sample the state the plant reached at
the end of the tick). Outputs, when a device samples: ``/sensors/pressure/<ch>``
(FluidPressure, Pa abs, with variance), ``/sensors/laser/<name>`` (Range, m; +-inf out of range
per REP 117), ``/sensors/tension`` (WrenchStamped, force.z [N]); ``/diagnostics`` periodically.
Each device samples on its own grid (``rate_hz`` in config/bench.yaml ``sensors:``).

Injected faults (``/_bench/faults``, when the bench has an injector), applied to the samples
the devices produced (the devices' noise streams are untouched, so clearing a fault resumes
the very samples a run without it has):

* ``pressure_dropout``: ``mode: silent`` publishes no message for a lost sample (what a
  disconnected transducer shows on a DAQ that publishes what it reads); ``mode: nan`` publishes
  ``sensor_msgs/FluidPressure`` with ``fluid_pressure`` NaN and ``variance`` NaN (no REP
  defines an invalid FluidPressure; NaN = "no valid reading" as REP 117 uses it for ranges
  that are not measurements). Each sample is lost with ``probability`` (drawn from the fault's
  own seeded generator). The transducer's status turns WARN ("no signal").
* ``pressure_bias``: ``bias_kpa`` is added to the reading (the device cannot see it).
* ``laser_out_of_range``: REP 117: ``range`` = +inf (``side: far``, no return) or -inf
  (``side: near``); the laser's status turns WARN.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from soft_gripper_ros.devices.status import WARN, DeviceStatus
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, diagnostics
from soft_gripper_ros.sim.participants.egripper_plant import TRUTH_TOPIC, PlantTruth
from soft_gripper_ros.sim.participants.faults import (
    NO_FAULTS,
    Fault,
    FaultFeed,
    FaultSet,
    fault_input,
)
from soft_gripper_ros.sim.participants.ports import (
    ForceSample,
    PortKind,
    PortSpec,
    PressureSample,
    Published,
    RangeSample,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.sensors import LASER_TARGETS, SensorsParticipant


def pressure_topic(channel: str) -> str:
    return f"/sensors/pressure/{channel}"


def laser_topic(name: str) -> str:
    return f"/sensors/laser/{name}"


TENSION_TOPIC = "/sensors/tension"


class BenchSensors(Participant):
    """Chamber transducers, two lasers, the tension sensor.

    :param config: the ``sensors:`` section of the bench config (with ``seed``).
    :param channels: channels with a transducer.
    :param diagnostics_every_ticks: period of ``/diagnostics`` in ticks.
    :param fault_input: read the injected faults (module doc). False: the port is not declared
        and nothing changes.
    """

    default_name = "bench_sensors"

    def __init__(
        self,
        config: Mapping[str, Any],
        channels: Sequence[str],
        diagnostics_every_ticks: int = 100,
        fault_input: bool = False,
    ) -> None:
        self.core = SensorsParticipant(config, channels)
        self.channels = tuple(channels)
        self._diag_every = int(diagnostics_every_ticks)
        self._fault_input = bool(fault_input)
        self._faults: FaultSet = NO_FAULTS
        self._fault_feed = FaultFeed()
        self._fault_rng: dict[Fault, np.random.Generator] = {}
        self._fault_status: dict[str, DeviceStatus] = {}
        # per sample key, what its message needs and never changes (the devices' configs are
        # frozen): (kind, name, topic, frame_id, variance or (min, max, field of view))
        self._publish_info: dict[str, tuple[str, str, str, str, Any]] = {}
        for name, dev in self.core.transducers.items():
            self._publish_info[f"pressure/{name}"] = (
                "pressure",
                name,
                pressure_topic(name),
                f"{name}_line",
                float(dev.variance_pa2),
            )
        for name, dev in self.core.lasers.items():
            self._publish_info[f"laser/{name}"] = (
                "laser",
                name,
                laser_topic(name),
                f"laser_{name}",
                (float(dev.min_range_m), float(dev.max_range_m), float(dev.field_of_view_rad)),
            )

    def inputs(self) -> list[PortSpec]:
        return [
            PortSpec(
                TRUTH_TOPIC,
                PortKind.ARRAY,
                description="what the instruments measure",
                timing=Timing.SAME_TICK,
                required=True,
                value_type=PlantTruth,
            )
        ] + ([fault_input()] if self._fault_input else [])

    def _lost(self, fault: Fault) -> bool:
        """Whether this sample is lost (``probability`` drawn from the fault's generator)."""
        p = float(fault.param("probability"))
        if p >= 1.0:
            return True
        rng = self._fault_rng.get(fault)
        if rng is None:
            rng = self._fault_rng[fault] = np.random.default_rng(fault.seed)
        return bool(rng.random() < p)

    def _faulty(self, kind: str, name: str, value: float) -> float | None:
        """The sample as the faults leave it (None: no message)."""
        faults = self._faults
        if kind == "pressure":
            bias = faults.get("pressure_bias", name)
            if bias is not None:
                value += 1e3 * float(bias.param("bias_kpa"))
            drop = faults.get("pressure_dropout", name)
            if drop is not None and self._lost(drop):
                self._fault_status[f"pressure/{name}"] = DeviceStatus(
                    WARN,
                    f"pressure/{name}: no signal (sample lost)",
                    {"sensor": f"pressure/{name}", "signal": "lost"},
                )
                return None if drop.param("mode") == "silent" else math.nan
        elif kind == "laser":
            out = faults.get("laser_out_of_range", name)
            if out is not None:
                far = out.param("side") == "far"
                self._fault_status[f"laser/{name}"] = DeviceStatus(
                    WARN,
                    f"laser/{name}: out of range ({'no return' if far else 'too close'})",
                    {"sensor": f"laser/{name}", "range_m": "inf" if far else "-inf"},
                )
                return math.inf if far else -math.inf
        return value

    def outputs(self) -> list[PortSpec]:
        out = [
            PortSpec(pressure_topic(ch), PortKind.PRESSURE, "Pa abs", every_ticks=0)
            for ch in self.channels
        ]
        out += [PortSpec(laser_topic(n), PortKind.RANGE, "m", every_ticks=0) for n in LASER_TARGETS]
        out.append(PortSpec(TENSION_TOPIC, PortKind.FORCE, "N", every_ticks=0))
        out.append(PortSpec(DIAGNOSTICS_TOPIC, PortKind.DIAGNOSTICS, every_ticks=0))
        return out

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        force_diag = False
        truth = inputs.latest(TRUTH_TOPIC)
        if self._fault_input:
            faults = self._fault_feed.at_tick(tick, inputs)
            if faults != self._faults:
                self._faults = faults
                self._fault_rng = {f: r for f, r in self._fault_rng.items() if f in faults.faults}
                force_diag = True
        if truth is not None:
            tr = self.core.truth
            tr.line_pressure_pa = dict(truth.line_pressure_pa)
            tr.fingertip_m = np.array(truth.fingertip_m)
            tr.object_top_m = np.array(truth.object_m)
            tr.pull_force_n = float(truth.pull_force_n)
        samples = self.core.step(tick.dt_s) if tick.index > 0 else {}
        out: list[Published] = []
        faulty = bool(self._faults)
        info = self._publish_info
        for key, s in samples.items():
            stamp = int(round(s.stamp_s * 1e9))
            entry = info.get(key)
            if entry is None:  # the tension sensor
                out.append(Published(TENSION_TOPIC, ForceSample(stamp, "tension_sensor", s.value)))
                continue
            kind, name, topic, frame, extra = entry
            value = float(s.value)
            lost_variance = False
            if faulty:
                faulted = self._faulty(kind, name, value)
                if faulted is None:
                    continue
                value = faulted
                lost_variance = math.isnan(value)
            if kind == "pressure":
                sample = PressureSample(stamp, frame, value, math.nan if lost_variance else extra)
                out.append(Published(topic, sample))
            else:
                out.append(Published(topic, RangeSample(stamp, frame, value, *extra)))
        if force_diag or tick.index % self._diag_every == 0:
            statuses = dict(self.core.statuses())
            statuses.update(self._fault_status)
            self._fault_status = {}
            out.append(
                Published(
                    DIAGNOSTICS_TOPIC, diagnostics(tick.stamp_ns, self.default_name, statuses)
                )
            )
        return out
