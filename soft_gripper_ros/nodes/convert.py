"""Small ROS message conversions shared by the nodes."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from std_msgs.msg import Float64MultiArray


def stamp_msg(stamp_ns: int) -> Time:
    """builtin_interfaces/Time of a stamp [ns]."""
    return Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)


def labels(msg: Float64MultiArray) -> list[str]:
    """Names from the first layout dimension's label (comma-separated)."""
    return msg.layout.dim[0].label.split(",") if msg.layout.dim else []
