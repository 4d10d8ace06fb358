"""A replay against a committed reference bag: the same numbers, up to the last bits.

numpy chooses its SIMD kernels (``sin``, ``exp``, reductions) by CPU. The variable-stiffness and
inclined-cavity models are numpy, and their replays on an AMD EPYC differ from the bags recorded
on an Intel Xeon by a few units in the last place (up to 3.7e-15 absolute; 1.3e-10 relative
where a velocity crosses zero; measured on the cavity bag), while
the E-Gripper and DEA replays, whose hot paths are compiled scalar code, are bit for bit on
both. On one machine every replay is bit for bit (the determinism tests compare runs exactly);
against a bag from another machine the comparison allows :data:`RTOL` or :data:`ATOL`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

RTOL = 1e-9
"""Relative tolerance against a bag recorded on another CPU."""

ATOL = 1e-12
"""Absolute tolerance, in the quantity's SI unit (rad, rad/s, m, Pa, N m/rad): ~300 x the
measured differences, and far below any physical resolution (sensor quantisation, 1e-6 m)."""


def assert_same_numbers(actual: Any, desired: Any, path: str = "") -> None:
    """``actual == desired`` for nested dicts, sequences, arrays and scalars, floats within
    :data:`ATOL` + :data:`RTOL` x ``|desired|``; the message names the first differing path."""
    if dataclasses.is_dataclass(desired) and not isinstance(desired, type):
        assert type(actual) is type(desired), f"{path}: {type(actual)} != {type(desired)}"
        for f in dataclasses.fields(desired):
            assert_same_numbers(
                getattr(actual, f.name), getattr(desired, f.name), f"{path}.{f.name}"
            )
    elif isinstance(desired, np.ndarray) or isinstance(actual, np.ndarray):
        np.testing.assert_allclose(actual, desired, rtol=RTOL, atol=ATOL, err_msg=path)
    elif isinstance(desired, dict):
        assert isinstance(actual, dict) and actual.keys() == desired.keys(), path
        for k in desired:
            assert_same_numbers(actual[k], desired[k], f"{path}[{k!r}]")
    elif isinstance(desired, list | tuple):
        assert isinstance(actual, list | tuple) and len(actual) == len(desired), (
            f"{path}: length {len(actual)} != {len(desired)}"
        )
        for i, (a, d) in enumerate(zip(actual, desired, strict=True)):
            assert_same_numbers(a, d, f"{path}[{i}]")
    elif isinstance(desired, float) and not isinstance(actual, bool):
        assert math.isclose(actual, desired, rel_tol=RTOL, abs_tol=ATOL) or (
            math.isnan(actual) and math.isnan(desired)
        ), f"{path}: {actual!r} != {desired!r}"
    else:
        assert actual == desired, f"{path}: {actual!r} != {desired!r}"
