"""``/tf`` of the 3-D view where ``tf2_msgs`` is importable (a real ROS 2 install).

``tf2_msgs`` has no PyPI wheel, so a pip-installed bench cannot publish ``/tf``; a colcon build
on a ROS 2 distribution can. :class:`TfPublisher` turns every
:class:`~soft_gripper_ros.sim.participants.ports.Shapes` value a node publishes into a
``tf2_msgs/TFMessage`` with the same stamp: the palm (child of ``world``, identity: the bench
is fixed), a frame per centerline vertex of each finger (``<finger>/<i>``, child of the palm,
its x axis along the link to the next vertex: the segments' frames RViz shows) and the object
(``object``, at its centre). :func:`shape_transforms` is the math, pure (numpy only).

Where ``tf2_msgs`` is missing :meth:`TfPublisher.create` logs once at INFO and returns None:
the host then publishes the MarkerArray only (Foxglove and RViz show it in the palm frame).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from soft_gripper_ros.sim.participants.ports import Shapes

TF_TOPIC = "/tf"
WORLD_FRAME = "world"
_LOGGED: set[str] = set()


@dataclass(frozen=True)
class Transform:
    """One ``geometry_msgs/TransformStamped``: ``child`` in ``parent`` (translation [m],
    rotation quaternion (x, y, z, w))."""

    stamp_ns: int
    parent: str
    child: str
    translation_m: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def quaternion_x_to(direction: Any) -> tuple[float, float, float, float]:
    """The shortest rotation taking +x to ``direction`` (x, y, z, w), unit.

    q = (x cross d, 1 + x . d) normalised; d = -x (no unique shortest arc) turns by pi about +z.
    A zero or non-finite direction gives the identity.
    """
    d = np.asarray(direction, dtype=np.float64)
    norm = float(np.linalg.norm(d))
    if not math.isfinite(norm) or norm < 1e-15:
        return (0.0, 0.0, 0.0, 1.0)
    d = d / norm
    w = 1.0 + float(d[0])
    if w < 1e-12:
        return (0.0, 0.0, 1.0, 0.0)
    x, y, z = 0.0, -float(d[2]), float(d[1])  # (1, 0, 0) x d
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / n, y / n, z / n, w / n)


def shape_transforms(shapes: Shapes, world_frame: str = WORLD_FRAME) -> list[Transform]:
    """The transforms of one 3-D view value (module doc).

    :param shapes: the MarkerArray value (its ``frame_id`` is the palm frame).
    :param world_frame: parent of the palm.
    :returns: palm, then every finger's vertex frames (from its ``line_strip``; the last vertex
        keeps the previous link's direction), then the object (the ``object`` namespace).
    """
    palm = shapes.frame_id
    out = [Transform(shapes.stamp_ns, world_frame, palm, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]
    for s in shapes.shapes:
        if s.type == "line_strip" and s.ns.startswith("finger/") and len(s.points_m) >= 2:
            name = s.ns.split("/", 1)[1]
            pts = np.asarray(s.points_m, dtype=np.float64) + np.asarray(s.position_m)
            for i, p in enumerate(pts):
                j = min(i, len(pts) - 2)
                q = quaternion_x_to(pts[j + 1] - pts[j])
                out.append(
                    Transform(shapes.stamp_ns, palm, f"{name}/{i}", tuple(float(v) for v in p), q)
                )
        elif s.ns == "object":
            out.append(Transform(shapes.stamp_ns, palm, "object", s.position_m, s.orientation))
    return out


class TfPublisher:
    """Publishes :func:`shape_transforms` of every Shapes value on ``/tf``.

    :param node: the rclpy node that publishes.
    :param tf_message: the ``tf2_msgs.msg.TFMessage`` class.
    """

    def __init__(self, node: Any, tf_message: Any) -> None:
        from rclpy.qos import QoSProfile

        self._msg = tf_message
        self._pub = node.create_publisher(tf_message, TF_TOPIC, QoSProfile(depth=100))

    @staticmethod
    def create(
        node: Any, import_tf: Callable[[], Any] | None = None, logger: Any = None
    ) -> TfPublisher | None:
        """A publisher if ``tf2_msgs`` imports, else None after one INFO line per process.

        :param node: the rclpy node (its logger is used unless ``logger`` is given).
        :param import_tf: returns the TFMessage class (default: import ``tf2_msgs``).
        :param logger: where the INFO goes (default ``node.get_logger()``).
        """
        try:
            tf_message = (import_tf or _import_tf_message)()
        except ImportError as exc:
            key = "tf2_msgs"
            if key not in _LOGGED:
                _LOGGED.add(key)
                log = logger if logger is not None else node.get_logger()
                log.info(
                    f"/tf not published: tf2_msgs is not importable ({exc}); the 3-D view is on "
                    "the MarkerArray topic in the palm frame (a ROS 2 install provides tf2_msgs)"
                )
            return None
        return TfPublisher(node, tf_message)

    def publish(self, shapes: Shapes) -> None:
        """One TFMessage of the value's transforms."""
        from geometry_msgs.msg import TransformStamped

        from soft_gripper_ros.nodes.codecs import stamp_msg

        msgs = []
        for t in shape_transforms(shapes):
            m = TransformStamped()
            m.header.stamp = stamp_msg(t.stamp_ns)
            m.header.frame_id = t.parent
            m.child_frame_id = t.child
            tr, q = m.transform.translation, m.transform.rotation
            tr.x, tr.y, tr.z = t.translation_m
            q.x, q.y, q.z, q.w = t.rotation
            msgs.append(m)
        self._pub.publish(self._msg(transforms=msgs))


def _import_tf_message() -> Any:
    from tf2_msgs.msg import TFMessage

    return TFMessage
