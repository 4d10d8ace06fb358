"""What every compiled kernel shares (egripper, DEA, cavity, variable stiffness): the substep
split (:func:`soft_gripper_ros.models.integrators.substeps` without a list, so a step of ``dt``
is cut into the same substeps compiled and in Python) and the compile options
(:func:`kernel_fn`)."""

from __future__ import annotations

import math

from numba import njit


def kernel_fn(**options: object):  # noqa: ANN201
    """``numba.njit`` as the kernels' functions are compiled: cached, numpy's error model (no
    Python division checks), and without numba's reference counting (``_nrt=False``, an option
    of numba's CPU target, numba pinned in requirements.txt) for functions that allocate
    nothing: every array is the caller's or a view of one. The counting's atomic increments and
    decrements around each array passed or viewed were ~20 % of an E-Gripper evaluation (perf,
    session 10). ``inline="always"`` for the helpers called in loops."""
    return njit(cache=True, error_model="numpy", _nrt=False, **options)


SUBSTEP_TOLERANCE: float = 1.0e-9
"""integrators._SUBSTEP_TOLERANCE: dt within this fraction of a substep is a whole number."""


@kernel_fn()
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


@kernel_fn()
def split_plan(dt: float, h: float, n_split: int) -> tuple[int, float, int, float]:
    """:func:`substep_plan` with the first substep split (``integrators.substeps(dt, h,
    n_split)``): ``(n_head, h_head, n_rest, last)``: n_head substeps of h_head (the first
    substep, or all of a ``dt`` not longer than one, in ``n_split`` equal parts; none for
    ``n_split`` <= 1 or ``dt`` = 0), then :func:`substep_plan` of the rest."""
    if n_split <= 1 or dt <= 0.0:
        n_rest, last = substep_plan(dt, h)
        return 0, h, n_rest, last
    first = h if dt > h * (1.0 + SUBSTEP_TOLERANCE) else dt
    n_rest, last = substep_plan(dt - first, h)
    return n_split, first / n_split, n_rest, last
