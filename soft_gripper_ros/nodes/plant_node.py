"""``egripper_plant``: the E-Gripper dynamics (001_48d883bd2c40a80c.txt) in the loop.

Subscribes ``/valve_bank/ports`` (counted) and ``/rig/object_mounted`` (Bool: the loading rig
mounts the sphere in the workspace or takes it away). ``/rig/object_mounted`` is the
controller's topic (a sequence's ``rig`` step): it is a counted lockstep input without
``external=True``, so every message on it is taken as the controller's. With
``grasp_controller`` in the loop, users mount / unmount the sphere through a sequence
(``/grasp/command``), not by publishing the topic: a user's message would fill the slot of the
controller's next one and shift every later message by one. Without a controller in the loop
(no participant publishes the topic) a published message is applied at the next tick.
Publishes every tick, stamped with the tick's simulated time, frame ``palm``:

* ``/egripper/joint_states`` (JointState): the 9 segments ``f<finger>_s<segment>``, position =
  bending angle [rad], velocity [rad/s], effort = moment the segment exerts on the object [N m].
* ``/egripper/line_pressure`` (Float64MultiArray): per valve channel, mean absolute chamber
  pressure [Pa]; ``layout.dim[0].label`` = channel names.
* ``/egripper/chamber_pressure`` (Float64MultiArray): the 10 chambers [Pa abs], label = names.
* ``/egripper/fingertips`` (PoseArray, m), ``/egripper/object_pose`` (PoseStamped: the sphere
  centre, m), ``/egripper/load_line`` (WrenchStamped: force.z = pull in the tension line, N),
  ``/egripper/contact`` (Float64MultiArray: normal force per segment [N] (9), in contact (9, 0/1),
  grip capacity [N], slip [m]).
* ``/egripper/markers`` (PoseArray: the 15 joint markers per finger, finger-major), every
  ``markers_period_ticks`` ticks.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import Pose, PoseArray, PoseStamped, WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, MultiArrayDimension

from soft_gripper_ros.devices.valves import PortState
from soft_gripper_ros.models.egripper import CHAMBER_NAMES
from soft_gripper_ros.nodes.convert import labels, stamp_msg
from soft_gripper_ros.nodes.lockstep_ros import COMMAND_QOS, LockstepParticipant
from soft_gripper_ros.nodes.params import (
    BENCH_CONFIG_PARAM,
    ParamSpec,
    declare_and_read,
    participant_param,
)
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.sim.config import load_bench_config, plant_params
from soft_gripper_ros.sim.plant import PlantParticipant

SEGMENT_NAMES = CHAMBER_NAMES[:9]
CONTACT_LABELS = (
    [f"normal_force_n.{n}" for n in SEGMENT_NAMES]
    + [f"in_contact.{n}" for n in SEGMENT_NAMES]
    + ["grip_capacity_n", "object_slip_m"]
)

PARAMS = [
    participant_param("egripper_plant"),
    BENCH_CONFIG_PARAM,
    ParamSpec("frame_id", "palm", "Frame of positions and wrenches."),
]


def array_msg(names, values) -> Float64MultiArray:
    """A labelled 1-D Float64MultiArray."""
    msg = Float64MultiArray()
    names = list(names)
    msg.layout.dim = [
        MultiArrayDimension(label=",".join(names), size=len(names), stride=len(names))
    ]
    msg.data = [float(v) for v in values]
    return msg


def _pose(xyz) -> Pose:
    p = Pose()
    p.position.x, p.position.y, p.position.z = (float(v) for v in xyz)
    p.orientation.w = 1.0
    return p


class EGripperPlantNode(Node):
    """Thin adapter around :class:`PlantParticipant`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("egripper_plant", **kwargs)
        p = declare_and_read(self, PARAMS)
        bench = load_bench_config(p["bench_config"])
        self.core = PlantParticipant(plant_params(bench), bench["chamber_channels"])
        self._frame = p["frame_id"]
        self._markers_every = int(bench["plant"].get("markers_period_ticks", 10))
        self._state_every = int(bench["plant"].get("state_period_ticks", 5))
        self._prev_ns = 0
        self.lock = LockstepParticipant(
            self, p["participant_name"], self._on_tick, required_inputs=["/valve_bank/ports"]
        )
        self._ports_topic = self.lock.subscribe(Float64MultiArray, "/valve_bank/ports")
        self._rig_topic = self.lock.subscribe(Bool, "/rig/object_mounted", COMMAND_QOS)
        self._pub = {
            name: self.lock.publisher(t, f"/egripper/{name}")
            for name, t in (
                ("joint_states", JointState),
                ("line_pressure", Float64MultiArray),
                ("chamber_pressure", Float64MultiArray),
                ("fingertips", PoseArray),
                ("object_pose", PoseStamped),
                ("load_line", WrenchStamped),
                ("contact", Float64MultiArray),
                ("markers", PoseArray),
            )
        }

    def _apply_ports(self, msg: Float64MultiArray) -> None:
        d = msg.data
        ports = {
            ch: PortState(d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3])
            for i, ch in enumerate(labels(msg))
        }
        self.core.apply_ports(ports)

    def _on_tick(self, tick, delivered) -> None:
        for topic, msg in delivered:
            if topic == self._rig_topic:
                self.core.plant.set_object_mounted(bool(msg.data))
            else:
                self._apply_ports(msg)
        if tick.index > 0:
            self.core.step((tick.stamp_ns - self._prev_ns) * 1e-9)
        self._prev_ns = tick.stamp_ns
        out = self.core.outputs()
        stamp = stamp_msg(tick.stamp_ns)
        js = JointState(
            name=list(SEGMENT_NAMES),
            position=out.segment_angle_rad.reshape(-1).tolist(),
            velocity=out.segment_velocity_rad_s.reshape(-1).tolist(),
            effort=out.segment_moment_nm.reshape(-1).tolist(),
        )
        js.header.stamp, js.header.frame_id = stamp, self._frame
        pub = self._pub
        pub["joint_states"].publish(js)
        line = self.core.line_pressure_pa(out)
        pub["line_pressure"].publish(array_msg(line.keys(), line.values()))
        every_state = tick.index % self._state_every == 0
        if every_state:
            pub["chamber_pressure"].publish(array_msg(CHAMBER_NAMES, out.chamber_pressure_pa))
        tips = PoseArray(poses=[_pose(x) for x in out.fingertip_position_m])
        tips.header.stamp, tips.header.frame_id = stamp, self._frame
        pub["fingertips"].publish(tips)
        obj = PoseStamped(pose=_pose(out.object_position_m))
        obj.header.stamp, obj.header.frame_id = stamp, self._frame
        pub["object_pose"].publish(obj)
        w = WrenchStamped()
        w.header.stamp, w.header.frame_id = stamp, self._frame
        w.wrench.force.z = float(out.pull_force_n)
        pub["load_line"].publish(w)
        if every_state:
            pub["contact"].publish(
                array_msg(
                    CONTACT_LABELS,
                    [
                        *out.normal_force_n.reshape(-1),
                        *out.in_contact.reshape(-1).astype(float),
                        out.grip_capacity_n,
                        out.object_slip_m,
                    ],
                )
            )
        if tick.index % self._markers_every == 0:
            m = PoseArray(poses=[_pose(x) for x in out.marker_position_m.reshape(-1, 3)])
            m.header.stamp, m.header.frame_id = stamp, self._frame
            pub["markers"].publish(m)


def main(args: list[str] | None = None) -> int:
    """Console script ``egripper_plant``."""
    return run_node(EGripperPlantNode, args)


if __name__ == "__main__":
    sys.exit(main())
