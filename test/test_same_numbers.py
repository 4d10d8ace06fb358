"""The cross-CPU comparison of replays (``same_numbers.py``) still catches real differences."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from same_numbers import assert_same_numbers


@dataclass
class _Point:
    name: str
    value: float


def test_last_bit_differences_pass() -> None:
    assert_same_numbers(
        {"a": [0.1 + 0.2, np.array([1.0, 2.0 + 4e-16])], "p": _Point("x", 3.7e-15)},
        {"a": [0.3, np.array([1.0, 2.0])], "p": _Point("x", 0.0)},
    )


@pytest.mark.parametrize(
    ("actual", "desired"),
    [
        (1.0 + 1e-6, 1.0),  # a real difference
        (2e-12, 0.0),  # beyond the absolute tolerance
        ([1.0, 2.0], [1.0]),  # a message missing
        ({"a": 1.0}, {"b": 1.0}),
        (_Point("x", 1.0), _Point("y", 1.0)),
        (np.array([0.0, 1e-3]), np.array([0.0, 0.0])),
        ("close", "open"),
    ],
)
def test_real_differences_fail(actual, desired) -> None:
    with pytest.raises(AssertionError):
        assert_same_numbers(actual, desired)
