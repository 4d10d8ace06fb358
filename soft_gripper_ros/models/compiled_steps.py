"""The substep split every compiled kernel uses (egripper, DEA, cavity, variable stiffness):
:func:`soft_gripper_ros.models.integrators.substeps` without a list, so a step of ``dt`` is cut
into the same substeps compiled and in Python."""

from __future__ import annotations

import math

from numba import njit

SUBSTEP_TOLERANCE: float = 1.0e-9
"""integrators._SUBSTEP_TOLERANCE: dt within this fraction of a substep is a whole number."""


@njit(cache=True, error_model="numpy")
def substep_plan(dt: float, h: float) -> tuple[int, float]:
    """(number of substeps, the last one's size) of ``dt`` in steps of ``h``: every substep but
    the last is ``h``; the last is shortened to the rest, or absorbs a rest below the
    tolerance (as ``integrators.substeps``). ``dt`` = 0: no substep."""
    n_full = int(math.floor(dt / h + SUBSTEP_TOLERANCE))
    rest = dt - n_full * h
    if rest > SUBSTEP_TOLERANCE * h:
        return n_full + 1, rest
    if n_full > 0:
        return n_full, h + rest
    return n_full, h
