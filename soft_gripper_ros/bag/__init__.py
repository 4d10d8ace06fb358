"""rosbag2-compatible MCAP recording and replay (pure library, no rclpy node code).

A bag is a rosbag2 directory: ``metadata.yaml`` plus one ``<name>_0.mcap`` file written with the
``mcap`` library (profile ``ros2``, message encoding ``cdr``, schema encoding ``ros2msg`` with the
full definition and all its dependencies). ``ros2 bag info/play``, ``rosbags`` and ``mcap_ros2``
read it.

All stamps are integer nanoseconds (``*_ns``), in the clock the caller recorded with (simulated
time when the bench runs on ``/clock``, otherwise wall time since the Unix epoch).

Modules:

- :mod:`.schema` -- ``message_definition(type_name)``: ros2msg text with dependencies.
- :mod:`.qos` -- QoS profile dicts <-> rosbag2 ``offered_qos_profiles`` YAML.
- :mod:`.writer` -- :class:`BagWriter`.
- :mod:`.reader` -- :class:`BagReader`.
- :mod:`.recorder` -- :class:`RecorderCore` (topic registry, counts, signal-safe finish).
- :mod:`.player` -- :class:`PlayerCore` (bag time <-> playback time, rate, ``/clock``).
- :mod:`.repair` -- ``repair(dir)``: summary, index, footer and metadata.yaml for the bag of a
  killed recorder (``soft-gripper bag repair DIR``; :func:`.writer.loss_bound` says what is lost).

The submodules are imported lazily so that ``from soft_gripper_ros.bag import BagError`` stays
cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any


class BagError(ValueError):
    """Root error of the bag subsystem (bad input, unreadable or inconsistent bag)."""


if TYPE_CHECKING:  # pragma: no cover - for type checkers only
    from .player import PlayerCore
    from .reader import BagMetadata, BagReader, DecodedMessage, RawMessage, TopicInfo
    from .recorder import RecorderCore, RecorderStats
    from .writer import BagWriter

_LAZY = {
    "BagWriter": ".writer",
    "BagReader": ".reader",
    "BagMetadata": ".reader",
    "TopicInfo": ".reader",
    "RawMessage": ".reader",
    "DecodedMessage": ".reader",
    "RecorderCore": ".recorder",
    "RecorderStats": ".recorder",
    "PlayerCore": ".player",
}

__all__ = [
    "BagError",
    "BagMetadata",
    "BagReader",
    "BagWriter",
    "DecodedMessage",
    "PlayerCore",
    "RawMessage",
    "RecorderCore",
    "RecorderStats",
    "TopicInfo",
]


def __getattr__(name: str) -> Any:
    """Import the public classes on first use (PEP 562)."""
    module_name = _LAZY.get(name)
    if module_name is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    module = importlib.import_module(module_name, __name__)
    return getattr(module, name)
