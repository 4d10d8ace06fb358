"""``valve_bank``: proportional pressure valves + solenoid directional valves, one per channel.

Subscribes ``/valves/<ch>/set_pressure`` (std_msgs/Float64, Pa gauge) and
``/valves/<ch>/directional`` (std_msgs/Bool, true = charge) — reliable volatile, so the
controller, a player or ``ros2 topic pub`` can command it — and ``/egripper/line_pressure``
(counted; the regulators' feedback). Publishes ``/valve_bank/ports`` (Float64MultiArray:
per channel source pressure [Pa abs], source area [m^2], sink pressure [Pa abs], sink area
[m^2]; ``layout.dim[0].label`` = the channel names) and ``/diagnostics`` (every channel; a
rejected command shows as WARN with the field, value and range, and the node keeps running).
"""

from __future__ import annotations

import math
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_msgs.msg import Bool, Float64, Float64MultiArray, MultiArrayDimension

from soft_gripper_ros.nodes.convert import labels, stamp_msg
from soft_gripper_ros.nodes.diagnostics import diagnostic_array
from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS, LockstepParticipant
from soft_gripper_ros.nodes.params import (
    BENCH_CONFIG_PARAM,
    DIAGNOSTICS_PERIOD_PARAM,
    declare_and_read,
    participant_param,
)
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.sim.config import load_bench_config, model_config
from soft_gripper_ros.sim.valve_bank import ValveBankParticipant

PORT_FIELDS = "source_pressure_pa,source_area_m2,sink_pressure_pa,sink_area_m2"

PARAMS = [
    participant_param("valve_bank"),
    BENCH_CONFIG_PARAM,
    DIAGNOSTICS_PERIOD_PARAM,
]


def ports_msg(ports: dict) -> Float64MultiArray:
    """The ``/valve_bank/ports`` message."""
    msg = Float64MultiArray()
    names = list(ports)
    msg.layout.dim = [
        MultiArrayDimension(label=",".join(names), size=len(names), stride=4 * len(names)),
        MultiArrayDimension(label=PORT_FIELDS, size=4, stride=4),
    ]
    data: list[float] = []
    for p in ports.values():
        data += [p.source_pressure_pa, p.source_area_m2, p.sink_pressure_pa, p.sink_area_m2]
    msg.data = data
    return msg


class ValveBankNode(Node):
    """Thin adapter around :class:`ValveBankParticipant`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("valve_bank", **kwargs)
        p = declare_and_read(self, PARAMS)
        bench = load_bench_config(p["bench_config"])
        self.core = ValveBankParticipant(model_config(bench)["valves"], tuple(bench["channels"]))
        self._diag_period_ns = int(p["diagnostics_period_s"] * 1e9)
        self._next_diag_ns = 0
        self._prev_ns = 0
        self._force_diag = False
        self.lock = LockstepParticipant(
            self, p["participant_name"], self._on_tick, required_inputs=["/egripper/line_pressure"]
        )
        self._h = {self.lock.subscribe(Float64MultiArray, "/egripper/line_pressure"): self._on_line}
        for ch in self.core.channels:
            t = self.lock.subscribe(
                Float64, f"/valves/{ch}/set_pressure", COMMAND_QOS, external=True
            )
            self._h[t] = lambda m, ch=ch: self._command(ch, "set_pressure", m.data)
            t = self.lock.subscribe(Bool, f"/valves/{ch}/directional", COMMAND_QOS, external=True)
            self._h[t] = lambda m, ch=ch: self._command(ch, "directional", m.data)
        self._pub_ports = self.lock.publisher(Float64MultiArray, "/valve_bank/ports")
        self._pub_diag = self.lock.publisher(DiagnosticArray, "/diagnostics")

    def _on_line(self, msg: Float64MultiArray) -> None:
        self.core.line_pressure_pa = dict(zip(labels(msg), msg.data, strict=False))

    def _command(self, channel: str, kind: str, value) -> None:
        if kind == "set_pressure":
            err = self.core.write_setpoint(channel, float(value))
        else:
            err = self.core.write_directional(channel, bool(value))
        if err is not None:
            self.get_logger().warn(f"/valves/{channel}/{kind}: {err}")
            self._force_diag = True

    def _on_tick(self, tick, delivered) -> None:
        for topic, msg in delivered:
            self._h[topic](msg)
        dt = (tick.stamp_ns - self._prev_ns) * 1e-9
        self._prev_ns = tick.stamp_ns
        if tick.index > 0 and math.isfinite(dt):
            self.core.step(dt)
        self._pub_ports.publish(ports_msg(self.core.ports()))
        if self._force_diag or tick.stamp_ns >= self._next_diag_ns:
            self._force_diag = False
            self._next_diag_ns = tick.stamp_ns + self._diag_period_ns
            self._pub_diag.publish(
                diagnostic_array(self.core.statuses(), "valve_bank", stamp_msg(tick.stamp_ns))
            )


def main(args: list[str] | None = None) -> int:
    """Console script ``valve_bank``."""
    # SingleThreadedExecutor: the command subscriptions need MessageInfo (see LockstepParticipant)
    return run_node(ValveBankNode, args, executor="single")


if __name__ == "__main__":
    sys.exit(main())
