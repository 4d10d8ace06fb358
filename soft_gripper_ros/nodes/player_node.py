"""``player``: publishes a bag's messages with the recorded timing.

In lockstep mode (default) the player is a participant: at tick k it publishes every selected
message whose recorded log time is <= t_k (bag time is simulated time when the bag was recorded
on the bench), so a consumer sees it at tick k+1, exactly as in the recorded run. With
``lockstep:=false`` it paces on the wall clock by ``rate`` and can publish ``/clock`` from the
bag time (``publish_clock:=true``), like ``ros2 bag play --clock``.

Every topic is offered RELIABLE + TRANSIENT_LOCAL, which every subscriber QoS matches.
"""

from __future__ import annotations

import sys
import time

from builtin_interfaces.msg import Time
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from soft_gripper_ros.bag.player import PlayerCore
from soft_gripper_ros.bag.reader import BagReader
from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS, LockstepParticipant
from soft_gripper_ros.nodes.params import ParamSpec, declare_and_read, participant_param
from soft_gripper_ros.nodes.recorder_node import message_class
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.paths import bags_dir

PARAMS = [
    participant_param("player"),
    ParamSpec("bag", "", "Bag directory (a path, or a name in the package's bags/)."),
    ParamSpec(
        "topics", [], "Topics to replay; empty = every topic in the bag.", kind="string_array"
    ),
    ParamSpec(
        "rate", 1.0, "Bag seconds per playback second (wall-clock mode).", low=1e-3, high=1000.0
    ),
    ParamSpec("lockstep", True, "Replay on the simulated clock as a lockstep participant."),
    ParamSpec("publish_clock", False, "Publish /clock from the bag time (wall-clock mode)."),
    ParamSpec("start_offset_s", 0.0, "Skip this much bag time [s].", low=0.0, high=1e7),
]


def resolve_bag(path: str) -> str:
    """A bag path as given, or the named reference bag of the package."""
    from pathlib import Path

    p = Path(path)
    if p.exists():
        return str(p)
    candidate = bags_dir() / path
    if candidate.exists():
        return str(candidate)
    raise FileNotFoundError(f"bag={path!r} not found (nor in {bags_dir()})")


class PlayerNode(Node):
    """Thin adapter around :class:`PlayerCore`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("player", **kwargs)
        p = declare_and_read(self, PARAMS)
        if not p["bag"]:
            raise ValueError("bag='' must name a bag directory")
        self.reader = BagReader(resolve_bag(p["bag"]))
        self.core = PlayerCore(
            self.reader,
            p["topics"] or None,
            rate=p["rate"],
            start_offset_ns=int(p["start_offset_s"] * 1e9),
            publish_clock=p["publish_clock"] and not p["lockstep"],
        )
        self.lock: LockstepParticipant | None = None
        self._pubs = {}
        if p["lockstep"]:
            self.lock = LockstepParticipant(self, p["participant_name"], self._on_tick)
        for name in sorted(self.core.topics):
            cls = message_class(self.reader.topics[name].type_name)
            if self.lock is not None:
                self._pubs[name] = self.lock.publisher(cls, name, LOCKSTEP_QOS)
            else:
                self._pubs[name] = self.create_publisher(cls, name, LOCKSTEP_QOS)
        if self.lock is None:
            self._clock_pub = self.create_publisher(ClockMsg, "/clock", 10)
            self._t0 = time.monotonic()
            self.create_timer(0.001, self._on_wall, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"playing {p['bag']}: {sorted(self.core.topics)}")

    def _publish(self, messages) -> None:
        for m in messages:
            self._pubs[m.topic].publish(m.data)

    def _on_tick(self, tick, delivered) -> None:
        self._publish(self.core.due(tick.stamp_ns))

    def _on_wall(self) -> None:
        elapsed_ns = int((time.monotonic() - self._t0) * 1e9)
        self._publish(self.core.due_at(elapsed_ns))
        if self.core.publish_clock:
            ns = self.core.clock_time_ns(elapsed_ns)
            self._clock_pub.publish(ClockMsg(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))

    def close(self) -> None:
        """Close the bag."""
        self.reader.close()


def main(args: list[str] | None = None) -> int:
    """Console script ``player``."""
    return run_node(PlayerNode, args)


if __name__ == "__main__":
    sys.exit(main())
