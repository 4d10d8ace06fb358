"""Reproducible, independent random streams for the emulated devices.

Every device gets its own :class:`numpy.random.Generator`, derived from one bench-wide integer
seed and the device's name (its *stream*). The name is hashed with BLAKE2b (stable across
processes, platforms and Python versions, unlike the salted built-in ``hash()``) and the digest
becomes the ``spawn_key`` of a :class:`numpy.random.SeedSequence`. So:

* same ``seed`` + same ``stream`` -> bit-identical numbers in any process (a ROS node per device
  gives the same samples as the single-process bench);
* different ``stream`` names -> statistically independent streams (SeedSequence's guarantee for
  distinct spawn keys);
* adding or removing a device never shifts the numbers of the others.
"""

from __future__ import annotations

import hashlib

import numpy as np

__all__ = ["SEED_MAX", "make_generator", "stream_key"]

SEED_MAX: int = 2**63 - 1
"""Largest accepted bench seed (non-negative 63-bit, fits a ROS int64 parameter)."""

_KEY_WORDS: int = 4
"""Number of 32-bit words taken from the BLAKE2b digest of the stream name (128 bits)."""


def stream_key(stream: str) -> tuple[int, ...]:
    """Stable numeric key of a stream name.

    :param stream: device/stream name, e.g. ``"pressure/p1"``; non-empty.
    :returns: ``_KEY_WORDS`` unsigned 32-bit integers (little-endian words of the BLAKE2b-128
        digest of the UTF-8 name).
    :raises ValueError: if ``stream`` is not a non-empty string.
    """
    if not isinstance(stream, str) or not stream:
        raise ValueError(f"stream={stream!r} must be a non-empty str")
    digest = hashlib.blake2b(stream.encode("utf-8"), digest_size=4 * _KEY_WORDS).digest()
    return tuple(int.from_bytes(digest[4 * i : 4 * (i + 1)], "little") for i in range(_KEY_WORDS))


def make_generator(seed: int, stream: str) -> np.random.Generator:
    """Independent, reproducible generator for one device.

    :param seed: bench-wide seed, integer in [0, 2**63 - 1] (``bool`` is rejected).
    :param stream: device/stream name (non-empty), e.g. ``"laser/fingertip"``.
    :returns: a PCG64-backed :class:`numpy.random.Generator` seeded with
        ``SeedSequence(entropy=seed, spawn_key=stream_key(stream))``.
    :raises ValueError: if ``seed`` is not an integer in range or ``stream`` is empty.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed={seed!r} must be an int in [0, {SEED_MAX}]")
    if not 0 <= int(seed) <= SEED_MAX:
        raise ValueError(f"seed={seed!r} must be in [0, {SEED_MAX}]")
    sequence = np.random.SeedSequence(entropy=int(seed), spawn_key=stream_key(stream))
    return np.random.Generator(np.random.PCG64(sequence))
