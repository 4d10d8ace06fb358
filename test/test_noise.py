"""Tests of the per-device random streams (soft_gripper_ros.devices.noise)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from soft_gripper_ros.devices.noise import SEED_MAX, make_generator, stream_key


def test_same_seed_and_stream_give_same_numbers() -> None:
    a = make_generator(42, "pressure/p1").standard_normal(100)
    b = make_generator(42, "pressure/p1").standard_normal(100)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("seed_a", "stream_a", "seed_b", "stream_b"),
    [
        (42, "pressure/p1", 42, "pressure/p2"),
        (42, "pressure/p1", 43, "pressure/p1"),
        (0, "a", 0, "b"),
    ],
)
def test_different_seed_or_stream_differ(
    seed_a: int, stream_a: str, seed_b: int, stream_b: str
) -> None:
    a = make_generator(seed_a, stream_a).standard_normal(100)
    b = make_generator(seed_b, stream_b).standard_normal(100)
    assert not np.any(a == b)


def test_streams_are_uncorrelated() -> None:
    # Independent N(0,1) streams: the sample correlation of n pairs has std 1/sqrt(n) = 0.0045;
    # 0.03 is > 6 standard errors.
    n = 50_000
    a = make_generator(7, "laser/fingertip").standard_normal(n)
    b = make_generator(7, "laser/object").standard_normal(n)
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.03


def test_stream_key_is_stable_and_not_pythons_salted_hash() -> None:
    key = stream_key("tension")
    assert key == stream_key("tension")
    assert len(key) == 4 and all(0 <= word < 2**32 for word in key)
    assert stream_key("tension") != stream_key("tension ")


def test_same_numbers_in_another_process_with_another_hash_seed() -> None:
    code = (
        "from soft_gripper_ros.devices.noise import make_generator;"
        "print(repr(make_generator(123, 'camera/finger0').standard_normal(3).tolist()))"
    )
    env = dict(os.environ, PYTHONHASHSEED="12345")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    ).stdout.strip()
    expected = repr(make_generator(123, "camera/finger0").standard_normal(3).tolist())
    assert out == expected


@pytest.mark.parametrize("seed", [-1, SEED_MAX + 1, 1.5, True, "3", None])
def test_bad_seed_rejected_with_field_and_range(seed: object) -> None:
    with pytest.raises(ValueError, match=r"seed=.*\[0, "):
        make_generator(seed, "x")  # type: ignore[arg-type]


@pytest.mark.parametrize("stream", ["", None, 3])
def test_bad_stream_rejected(stream: object) -> None:
    with pytest.raises(ValueError, match="stream="):
        make_generator(1, stream)  # type: ignore[arg-type]


def test_numpy_integer_seed_accepted() -> None:
    a = make_generator(np.int64(5), "x").integers(0, 1000, 10)
    b = make_generator(5, "x").integers(0, 1000, 10)
    np.testing.assert_array_equal(a, b)
