"""DeviceStatus -> diagnostic_msgs/DiagnosticArray."""

from __future__ import annotations

from collections.abc import Mapping

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from soft_gripper_ros.devices.status import DeviceStatus


def diagnostic_array(
    statuses: Mapping[str, DeviceStatus], node_name: str, stamp: Time
) -> DiagnosticArray:
    """One DiagnosticStatus per device, named ``<node>/<device>``."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    for name, st in statuses.items():
        msg.status.append(
            DiagnosticStatus(
                level=bytes([int(st.level)]),
                name=f"{node_name}/{name}",
                message=st.message,
                hardware_id=name,
                values=[KeyValue(key=k, value=str(v)) for k, v in st.values.items()],
            )
        )
    return msg
