"""The bench-sensors participant: chamber transducers, two lasers, the tension sensor.

Pure (no rclpy). Inputs each tick are the plant's true values of the previous tick (line
pressure per channel, finger 0's fingertip, the sphere centre, the pull force); outputs are
the samples the devices took during the step (each device samples on its own grid).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.devices.noise import make_generator
from soft_gripper_ros.devices.sensors import (
    LaserDisplacementConfig,
    LaserDisplacementSensor,
    PressureTransducer,
    PressureTransducerConfig,
    Sample,
    TensionSensor,
    TensionSensorConfig,
)
from soft_gripper_ros.devices.status import DeviceStatus
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.names import LASERS, TENSION_SENSOR
from soft_gripper_ros.names import VALVE_CHANNELS as CHANNELS

LASER_TARGETS: tuple[str, ...] = LASERS
"""Laser names (:data:`soft_gripper_ros.names.LASERS`) and what they look at: finger 0's
fingertip; the sphere centre (the ``object`` laser looks down the palm axis at the sphere's rod
target, so with config/bench.yaml's mount it reads the centre's axial position, growing when the
sphere slips away from the palm)."""


@dataclass
class SensorTruth:
    """True values the sensors measure (from the plant's last outputs).

    :param line_pressure_pa: absolute line pressure per channel [Pa].
    :param fingertip_m: finger 0's fingertip in the palm frame [m], (3,).
    :param object_top_m: the ``object`` laser's target: the sphere centre in the palm frame
        [m], (3,) (the plant's ``object_position_m`` / ``/egripper/object_pose``; not the top
        point, despite the name).
    :param pull_force_n: force in the tension line [N].
    """

    line_pressure_pa: dict[str, float]
    fingertip_m: np.ndarray
    object_top_m: np.ndarray
    pull_force_n: float = 0.0

    @classmethod
    def at_rest(cls) -> SensorTruth:
        """Before the plant's first output: atmosphere, targets unknown (nan)."""
        nan3 = np.full(3, np.nan)
        return cls({ch: P_ATM_PA for ch in CHANNELS}, nan3.copy(), nan3.copy(), 0.0)


class SensorsParticipant:
    """All bench sensors.

    :param config: ``{"seed": int, "pressure": {...}, "laser_fingertip": {...},
        "laser_object": {...}, "tension": {...}}``; each device section is its config's
        ``from_dict`` input, ``pressure`` applies to every channel's transducer.
    :param channels: valve channels with a transducer.
    """

    def __init__(self, config: Mapping[str, Any], channels: Sequence[str] = CHANNELS) -> None:
        seed = int(config.get("seed", 0))
        p_cfg = PressureTransducerConfig.from_dict(
            config.get("pressure", {}), path="sensors.pressure"
        )
        self.transducers = {
            ch: PressureTransducer(p_cfg, make_generator(seed, f"pressure/{ch}")) for ch in channels
        }
        self.lasers = {
            name: LaserDisplacementSensor(
                LaserDisplacementConfig.from_dict(
                    config.get(f"laser_{name}", {}), path=f"sensors.laser_{name}"
                ),
                make_generator(seed, f"laser/{name}"),
            )
            for name in LASER_TARGETS
        }
        self.tension = TensionSensor(
            TensionSensorConfig.from_dict(config.get(TENSION_SENSOR, {}), path="sensors.tension"),
            make_generator(seed, TENSION_SENSOR),
        )
        self.truth = SensorTruth.at_rest()
        # (channel or laser, sample key, device), built once for the per-tick loop
        self._pressure_keys = tuple((ch, f"pressure/{ch}", d) for ch, d in self.transducers.items())
        self._laser_keys = tuple((n, f"laser/{n}", d) for n, d in self.lasers.items())

    def step(self, dt_s: float) -> dict[str, Sample]:
        """Advance every device by ``dt_s`` on the current truth.

        :returns: the new samples: keys ``pressure/<ch>``, ``laser/<name>``, ``tension``.
        """
        out: dict[str, Sample] = {}
        truth = self.truth
        line = truth.line_pressure_pa
        for ch, key, dev in self._pressure_keys:
            dev.step(dt_s, line.get(ch, P_ATM_PA))
            s = dev.read()
            if s.new:
                out[key] = s
        targets = {"fingertip": truth.fingertip_m, "object": truth.object_top_m}
        for name, key, dev in self._laser_keys:
            dev.step(dt_s, targets[name])
            s = dev.read()
            if s.new:
                out[key] = s
        self.tension.step(dt_s, truth.pull_force_n)
        s = self.tension.read()
        if s.new:
            out[TENSION_SENSOR] = s
        return out

    def statuses(self) -> dict[str, DeviceStatus]:
        """Health of every device."""
        st = {f"pressure/{ch}": d.status() for ch, d in self.transducers.items()}
        st.update({f"laser/{n}": d.status() for n, d in self.lasers.items()})
        st[TENSION_SENSOR] = self.tension.status()
        return st
