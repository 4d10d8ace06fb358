"""Compiled (numba) RK4 of the inclined-cavity stand: the chambers, their hoses and regulators,
and each actuator's second-order bending response, in one call per ``step``.

The same model and the same arithmetic, operation for operation, as the stand's scalar
right-hand side (:meth:`soft_gripper_ros.sim.participants.cavity_plant.CavityStand.
fast_derivatives`: 003_*.txt's actuator with 001_48d883bd2c40a80c.txt Eq. (19)-(22) for the
chamber filling, the regulator main stage and relief of :mod:`soft_gripper_ros.models.
regulator`) and of :func:`soft_gripper_ros.models.integrators.rk4_step` /
:func:`~soft_gripper_ros.models.integrators.substeps`: only the Python interpreter is gone
(~33 us per evaluation in Python floats, the stand's in-process bench spent ~85 % of its time
there). ``test_cavity_kernel.py`` checks the compiled step against the Python one.

Layout of ``x``: hoses (``nc`` channels, Pa abs), chambers (``n``, Pa abs), bend angles (``n``,
rad), their rates (``n``, rad/s). Per actuator ``act`` (n, 7): channel, charge (1/0), path area
[m^2], S_c [m^3/rad], V0 [m^3], omega_n [rad/s], zeta; ``table`` (n, points): theta_eq on the
gauge-pressure grid of spacing ``dp`` [Pa]; per channel ``chan`` (nc, 8): set pressure, band,
relief offset, critical ratio b, supply pressure [Pa], main and relief conductance, hose volume.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from soft_gripper_ros.models.compiled_steps import kernel_fn, substep_plan
from soft_gripper_ros.models.constants import KAPPA_AIR, P_ATM_PA
from soft_gripper_ros.models.egripper_kernel import _iso6358, _orifice

# per-actuator and per-channel columns
A_CHANNEL, A_CHARGE, A_PATH, A_SC, A_V0, A_WN, A_ZETA = range(7)
C_SET, C_BAND, C_OFFSET, C_B, C_SUPPLY, C_MAIN, C_RELIEF, C_VHOSE = range(8)


@kernel_fn()
def rhs(
    x: NDArray[np.float64],
    out: NDArray[np.float64],
    nc: int,
    act: NDArray[np.float64],
    table: NDArray[np.float64],
    dp: float,
    chan: NDArray[np.float64],
    consts: NDArray[np.float64],
    to_chambers: NDArray[np.float64],
) -> None:
    """dx/dt into ``out`` (``CavityStand.fast_derivatives``). ``consts``: (R T, kappa R T,
    laminar ratio, phi at the laminar ratio)."""
    n = act.shape[0]
    rt = consts[0]
    krt = consts[1]
    lam = consts[2]
    phi_lam = consts[3]
    points = table.shape[1]
    for c in range(nc):
        to_chambers[c] = 0.0
    for k in range(n):
        c = int(act[k, A_CHANNEL])
        charge = act[k, A_CHARGE] > 0.5
        pk = x[nc + k]
        theta = x[nc + n + k]
        omega = x[nc + 2 * n + k]
        q = _orifice(x[c] if charge else P_ATM_PA, pk, act[k, A_PATH], lam, phi_lam)
        if charge:
            to_chambers[c] += q
        s_c = act[k, A_SC]
        volume = act[k, A_V0] + s_c * max(theta, 0.0)
        out[nc + k] = KAPPA_AIR * (rt * q - pk * s_c * omega) / volume
        u = min(max((pk - P_ATM_PA) / dp, 0.0), points - 1.0)
        i = min(int(u), points - 2)
        f = u - i
        target = table[k, i] * (1.0 - f) + table[k, i + 1] * f
        wn = act[k, A_WN]
        out[nc + n + k] = omega
        out[nc + 2 * n + k] = wn * wn * (target - theta) - 2.0 * act[k, A_ZETA] * wn * omega
    for c in range(nc):
        hose = x[c]
        err = chan[c, C_SET] - hose
        band = chan[c, C_BAND]
        supply_open = min(max(err / band, 0.0), 1.0)
        relief_open = min(max((-err - chan[c, C_OFFSET]) / band, 0.0), 1.0)
        b = chan[c, C_B]
        main = supply_open * _iso6358(chan[c, C_SUPPLY], hose, chan[c, C_MAIN], b, lam)
        relief = relief_open * _iso6358(hose, P_ATM_PA, chan[c, C_RELIEF], b, lam)
        out[c] = krt * (main - relief - to_chambers[c]) / chan[c, C_VHOSE]


@njit(cache=True, error_model="numpy")
def integrate(
    x: NDArray[np.float64],
    dt: float,
    h: float,
    nc: int,
    act: NDArray[np.float64],
    table: NDArray[np.float64],
    dp: float,
    chan: NDArray[np.float64],
    consts: NDArray[np.float64],
) -> int:
    """Advance ``x`` in place by ``dt`` >= 0 with RK4 substeps of ``h`` (the last one shortened,
    as ``integrators.substeps``); returns the number of substeps."""
    if dt == 0.0:
        return 0
    steps, last = substep_plan(dt, h)
    m = x.shape[0]
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    y = np.empty(m)
    scratch = np.empty(nc)
    for s in range(steps):
        hs = last if s == steps - 1 else h
        half = 0.5 * hs
        rhs(x, k1, nc, act, table, dp, chan, consts, scratch)
        for i in range(m):
            y[i] = x[i] + half * k1[i]
        rhs(y, k2, nc, act, table, dp, chan, consts, scratch)
        for i in range(m):
            y[i] = x[i] + half * k2[i]
        rhs(y, k3, nc, act, table, dp, chan, consts, scratch)
        for i in range(m):
            y[i] = x[i] + hs * k3[i]
        rhs(y, k4, nc, act, table, dp, chan, consts, scratch)
        sixth = hs / 6.0
        for i in range(m):
            x[i] = x[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return steps
