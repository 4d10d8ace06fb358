"""The bench instruments as a participant: plant truth in, sensor samples out.

Input: ``/_bench/plant_truth`` (same tick: the instruments sample the state the plant reached at
the end of the tick). Outputs, when a device samples: ``/sensors/pressure/<ch>``
(FluidPressure, Pa abs, with variance), ``/sensors/laser/<name>`` (Range, m; +-inf out of range
per REP 117), ``/sensors/tension`` (WrenchStamped, force.z [N]); ``/diagnostics`` periodically.
Each device samples on its own grid (``rate_hz`` in config/bench.yaml ``sensors:``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.common import DIAGNOSTICS_TOPIC, diagnostics
from soft_gripper_ros.sim.participants.egripper_plant import TRUTH_TOPIC, PlantTruth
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
    """

    default_name = "bench_sensors"

    def __init__(
        self,
        config: Mapping[str, Any],
        channels: Sequence[str],
        diagnostics_every_ticks: int = 100,
    ) -> None:
        self.core = SensorsParticipant(config, channels)
        self.channels = tuple(channels)
        self._diag_every = int(diagnostics_every_ticks)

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
        ]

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
        truth = inputs.latest(TRUTH_TOPIC)
        if truth is not None:
            tr = self.core.truth
            tr.line_pressure_pa = dict(truth.line_pressure_pa)
            tr.fingertip_m = np.array(truth.fingertip_m)
            tr.object_top_m = np.array(truth.object_m)
            tr.pull_force_n = float(truth.pull_force_n)
        samples = self.core.step(tick.dt_s) if tick.index > 0 else {}
        out: list[Published] = []
        for key, s in samples.items():
            kind, _, name = key.partition("/")
            stamp = int(round(s.stamp_s * 1e9))
            if kind == "pressure":
                out.append(
                    Published(
                        pressure_topic(name),
                        PressureSample(
                            stamp,
                            f"{name}_line",
                            float(s.value),
                            float(self.core.transducers[name].variance_pa2),
                        ),
                    )
                )
            elif kind == "laser":
                dev = self.core.lasers[name]
                out.append(
                    Published(
                        laser_topic(name),
                        RangeSample(
                            stamp,
                            f"laser_{name}",
                            float(s.value),
                            float(dev.min_range_m),
                            float(dev.max_range_m),
                            float(dev.field_of_view_rad),
                        ),
                    )
                )
            else:
                out.append(Published(TENSION_TOPIC, ForceSample(stamp, "tension_sensor", s.value)))
        if tick.index % self._diag_every == 0:
            out.append(
                Published(
                    DIAGNOSTICS_TOPIC,
                    diagnostics(tick.stamp_ns, self.default_name, self.core.statuses()),
                )
            )
        return out
