"""``bench_sensors``: chamber pressure transducers, laser displacement sensors, tension sensor.

Subscribes (counted): ``/egripper/line_pressure`` (Float64MultiArray, Pa abs per channel),
``/egripper/fingertips`` (PoseArray, m), ``/egripper/object_pose`` (PoseStamped, m),
``/egripper/load_line`` (WrenchStamped, N). Publishes each device when it samples:
``/sensors/pressure/<ch>`` (FluidPressure, Pa abs, with variance), ``/sensors/laser/<name>``
(Range, m; +inf/-inf out of range per REP 117), ``/sensors/tension`` (WrenchStamped, force.z in
N), and ``/diagnostics`` (DiagnosticArray, every ``diagnostics_period_s``).

Device parameters are read from the ``sensors`` section of ``bench_config`` (a YAML file in
config/), validated by the device config classes (field, value and range in the error).
"""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, PoseStamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Range
from std_msgs.msg import Float64MultiArray

from soft_gripper_ros.control.types import CHANNELS
from soft_gripper_ros.nodes.convert import labels, stamp_msg
from soft_gripper_ros.nodes.diagnostics import diagnostic_array
from soft_gripper_ros.nodes.lockstep_ros import LockstepParticipant
from soft_gripper_ros.nodes.params import (
    BENCH_CONFIG_PARAM,
    DIAGNOSTICS_PERIOD_PARAM,
    ParamSpec,
    declare_and_read,
    participant_param,
)
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.sensors import LASER_TARGETS, SensorsParticipant

PARAMS = [
    participant_param("bench_sensors"),
    BENCH_CONFIG_PARAM,
    ParamSpec("seed", 1, "Seed of every sensor's noise generator.", low=0, high=2**62),
    DIAGNOSTICS_PERIOD_PARAM,
]


class BenchSensorsNode(Node):
    """Thin adapter around :class:`SensorsParticipant`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("bench_sensors", **kwargs)
        p = declare_and_read(self, PARAMS)
        cfg = dict(load_bench_config(p["bench_config"])["sensors"])
        cfg["seed"] = p["seed"]
        self.core = SensorsParticipant(cfg)
        self._diag_period_ns = int(p["diagnostics_period_s"] * 1e9)
        self._next_diag_ns = 0
        self._prev_ns = 0
        self.lock = LockstepParticipant(
            self, p["participant_name"], self._on_tick, required_inputs=["/egripper/line_pressure"]
        )
        self._h = {
            self.lock.subscribe(Float64MultiArray, "/egripper/line_pressure"): self._on_line,
            self.lock.subscribe(PoseArray, "/egripper/fingertips"): self._on_tips,
            self.lock.subscribe(PoseStamped, "/egripper/object_pose"): self._on_object,
            self.lock.subscribe(WrenchStamped, "/egripper/load_line"): self._on_load,
        }
        self._pub_p = {
            ch: self.lock.publisher(FluidPressure, f"/sensors/pressure/{ch}") for ch in CHANNELS
        }
        self._pub_l = {n: self.lock.publisher(Range, f"/sensors/laser/{n}") for n in LASER_TARGETS}
        self._pub_t = self.lock.publisher(WrenchStamped, "/sensors/tension")
        self._pub_diag = self.lock.publisher(DiagnosticArray, "/diagnostics")

    def _on_line(self, msg: Float64MultiArray) -> None:
        self.core.truth.line_pressure_pa = dict(zip(labels(msg), msg.data, strict=False))

    def _on_tips(self, msg: PoseArray) -> None:
        if msg.poses:
            q = msg.poses[0].position
            self.core.truth.fingertip_m = np.array([q.x, q.y, q.z])

    def _on_object(self, msg: PoseStamped) -> None:
        q = msg.pose.position
        self.core.truth.object_top_m = np.array([q.x, q.y, q.z])

    def _on_load(self, msg: WrenchStamped) -> None:
        self.core.truth.pull_force_n = msg.wrench.force.z

    def _on_tick(self, tick, delivered) -> None:
        for topic, msg in delivered:
            self._h[topic](msg)
        samples = self.core.step((tick.stamp_ns - self._prev_ns) * 1e-9) if tick.index > 0 else {}
        self._prev_ns = tick.stamp_ns
        for key, s in samples.items():
            kind, _, name = key.partition("/")
            stamp = stamp_msg(int(round(s.stamp_s * 1e9)))
            if kind == "pressure":
                m = FluidPressure(
                    fluid_pressure=float(s.value),
                    variance=float(self.core.transducers[name].variance_pa2),
                )
                m.header.stamp, m.header.frame_id = stamp, f"{name}_line"
                self._pub_p[name].publish(m)
            elif kind == "laser":
                dev = self.core.lasers[name]
                m = Range(
                    radiation_type=Range.INFRARED,
                    field_of_view=float(dev.field_of_view_rad),
                    min_range=float(dev.min_range_m),
                    max_range=float(dev.max_range_m),
                    range=float(s.value),
                )
                m.header.stamp, m.header.frame_id = stamp, f"laser_{name}"
                self._pub_l[name].publish(m)
            else:
                m = WrenchStamped()
                m.header.stamp, m.header.frame_id = stamp, "tension_sensor"
                m.wrench.force.z = float(s.value)
                self._pub_t.publish(m)
        if tick.stamp_ns >= self._next_diag_ns:
            self._next_diag_ns = tick.stamp_ns + self._diag_period_ns
            self._pub_diag.publish(
                diagnostic_array(self.core.statuses(), "bench_sensors", stamp_msg(tick.stamp_ns))
            )


def main(args: list[str] | None = None) -> int:
    """Console script ``bench_sensors``."""
    return run_node(BenchSensorsNode, args)


if __name__ == "__main__":
    sys.exit(main())
