"""The names of the E-Gripper bench, defined once: fingers, segments, chambers, channels, lasers.

Pure data (no numpy, no rclpy). 001_48d883bd2c40a80c.txt: three fingers of three segments each
(segment 1 = tip, 3 = root), one chamber per segment; the valve channel ``p<s>`` feeds segment
``s`` of every finger (docs/CONTRACTS.md); the loading cylinder of the force test (Fig. 13,
items 10-12) has its own channel ``load``. Every other module imports these names from here.
"""

from __future__ import annotations

N_FINGERS: int = 3
"""Fingers of the E-Gripper (001 Fig. 1)."""

SEGMENTS_PER_FINGER: int = 3
"""Segments (= chambers) per finger; segment 1 is the tip, 3 the root."""

FINGERS: tuple[int, ...] = tuple(range(N_FINGERS))
"""Finger indices 0, 1, 2 (finger 0 lies in the palm x-z plane)."""

SEGMENTS: tuple[int, ...] = tuple(range(1, SEGMENTS_PER_FINGER + 1))
"""Segment numbers 1 (tip), 2 (middle), 3 (root)."""


def segment_name(finger: int, segment: int) -> str:
    """``f<finger>_s<segment>``: the name of a segment and of its chamber (finger from 0,
    segment from 1)."""
    return f"f{finger}_s{segment}"


def finger_channel(segment: int) -> str:
    """``p<segment>``: the valve channel feeding segment ``segment`` of every finger."""
    return f"p{segment}"


FINGER_CHANNELS: tuple[str, ...] = tuple(finger_channel(s) for s in SEGMENTS)
"""Finger valve channels ``p1, p2, p3``: segment 1 (tip), 2, 3 (root) of all three fingers."""

LOAD_CHANNEL: str = "load"
"""Valve channel of the loading cylinder (001 Fig. 13, items 10-12)."""

VALVE_CHANNELS: tuple[str, ...] = (*FINGER_CHANNELS, LOAD_CHANNEL)
"""Every valve channel of the bench, in configuration order (``channels:`` of bench.yaml)."""

SEGMENT_NAMES: tuple[str, ...] = tuple(segment_name(f, s) for f in FINGERS for s in SEGMENTS)
"""The 9 finger segments/chambers in joint-state order f0_s1, f0_s2, f0_s3, f1_s1, ... f2_s3."""

LOAD_CYLINDER: str = "load_cylinder"
"""Name of the loading cylinder's chamber (the 10th chamber of the plant)."""

CHAMBER_NAMES: tuple[str, ...] = (*SEGMENT_NAMES, LOAD_CYLINDER)
"""The 10 chambers of the plant, in state order: the 9 finger chambers, then the cylinder."""

CHAMBER_CHANNELS: tuple[str, ...] = (
    *(finger_channel(s) for _ in FINGERS for s in SEGMENTS),
    LOAD_CHANNEL,
)
"""Valve channel feeding each chamber, in :data:`CHAMBER_NAMES` order (f*_s1 -> p1, ...)."""

LASERS: tuple[str, ...] = ("fingertip", "object")
"""Laser displacement sensors: ``fingertip`` measures finger 0's fingertip; ``object`` looks
down the palm axis at the sphere's rod target, which moves with the sphere centre (its reading
grows when the sphere slips away from the palm). See ``sensors:`` in config/bench.yaml."""

TENSION_SENSOR: str = "tension"
"""The load cell in the sphere's pull line (001 Fig. 13, item 11)."""
