"""Compiled (numba) RK4 of the variable-stiffness rig: the finger, its two lines and the load
rig, in one call per ``step``.

The same model and arithmetic, operation for operation, as
:meth:`soft_gripper_ros.sim.participants.varstiff_plant.VarStiffRig.derivatives` and its
``step`` (002_*.txt's finger: Eq. (7)-(10) / (27)-(28) elastic moment, Eq. (20)-(23) friction
lock, the container's contact and the held mass; 001_48d883bd2c40a80c.txt Eq. (19)-(22) for the
chambers; the regulator and vacuum regulator stages), including the lock clipped to its
capacity after each substep and a container gripped or lost on the way. Round-off only
differs: the elastic moment's quadrature (~270 nodes) sums in index order (numpy's dot may add
in another order) and takes lambda^-3 as 1 / lambda^3 (pow dominated the step).
``test_varstiff_bench.py::test_compiled_rig_step_equals_the_python_step`` checks the compiled
step against :meth:`VarStiffRig.step_python` in both modes, the lock jammed, the container
gripped and lost; the varstiff reference-bag replay holds (test/same_numbers.py tolerance).

Layout: ``y`` (7,) as ``VarStiffRig.y``. ``mp`` (the current mode's finger, M_* indices),
``hl`` / ``hw`` its section (fibre height / L0 and height x area per node), ``rig`` (R_*:
lines, valve and vacuum drives, dynamics), ``flags`` (int, F_*: container, gripped, dropped,
container present; updated in place).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from soft_gripper_ros.models.compiled_steps import kernel_fn, substep_plan
from soft_gripper_ros.models.constants import KAPPA_AIR, KAPPA_CRITICAL_PRESSURE_RATIO, P_ATM_PA

(M_SA, M_L, M_MU, M_SERIES, M_FRICTION, M_ETA, M_B1, M_B2, M_OFFSET, M_R0, M_FC, M_JAM,
 M_K_CONT, M_ANGLE, M_C_CONT, M_DETACH, N_M) = range(17)  # fmt: skip
(R_INLET_A, R_INLET_V, R_V0_A, R_V_CAV, R_DAMP, R_INERTIA, R_LOCK_ROT, R_DYN_SUBSTEP,
 R_CHARGE, R_SET, R_BAND, R_OFFSET, R_SUPPLY, R_C_MAIN, R_C_RELIEF, R_B, R_HOSE,
 R_VAC, R_CONNECTED, R_V_SET, R_V_BAND, R_V_BLEED_OFFSET, R_V_PUMP, R_V_PUMP_C, R_V_BLEED_C,
 R_V_B, R_V_HOSE, R_MASS_MOMENT, R_PROBE, R_RT, R_KRT, R_LAM, R_PHI_LAM, R_EA, R_EB, R_COEFF,
 R_ISO, R_MIN_STRETCH, N_R) = range(39)  # fmt: skip
F_CONTAINER, F_GRIPPED, F_DROPPED, F_PRESENT = range(4)


@kernel_fn()
def _orifice(p_a: float, p_b: float, area: float, rig: NDArray[np.float64]) -> float:
    """varstiff_plant.orifice_flow_kg_s."""
    lam = rig[R_LAM]
    hi = max(p_a, p_b, 1.0e-9)
    sigma = min(p_a, p_b) / hi
    if sigma > lam:
        phi = (rig[R_PHI_LAM] / (1.0 - lam)) * (1.0 - sigma)
    else:
        log_s = math.log(max(sigma, KAPPA_CRITICAL_PRESSURE_RATIO))
        phi = math.sqrt(max(math.exp(rig[R_EA] * log_s) - math.exp(rig[R_EB] * log_s), 0.0))
    sign = 1.0 if p_a > p_b else (-1.0 if p_a < p_b else 0.0)
    return sign * area * rig[R_COEFF] * hi * phi


@kernel_fn()
def _iso(p_a: float, p_b: float, c: float, b: float, rig: NDArray[np.float64]) -> float:
    """varstiff_plant.iso6358_flow_scalar_kg_s."""
    lam = rig[R_LAM]
    hi = max(p_a, p_b, 1.0e-9)
    sigma = min(p_a, p_b) / hi
    if sigma > lam:
        x_l = min(max((lam - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x_l * x_l) * (1.0 - sigma) / (1.0 - lam)
    else:
        x = min(max((sigma - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x * x)
    sign = 1.0 if p_a > p_b else (-1.0 if p_a < p_b else 0.0)
    return sign * c * rig[R_ISO] * hi * f


@kernel_fn()
def elastic_moment(theta: float, hl: NDArray[np.float64], hw: NDArray[np.float64], mu: float,
                   series: bool, min_stretch: float) -> float:  # fmt: skip
    """varstiff.elastic_moment_nm at one angle [N m] (``hl`` fibre height / L0, ``hw`` height x
    area per node; the sum in index order, lambda^-3 as 1 / lambda^3: round-off only, ~280 nodes
    per call)."""
    acc = 0.0
    for i in range(hl.shape[0]):
        q = theta * hl[i]
        if series:
            s = 4.0 * q - 6.0 * q * q
        else:
            lam = max(1.0 + q, min_stretch)
            s = lam - 1.0 / (lam * lam * lam)  # lam**-3 to an ulp, without pow's cost
        acc += s * hw[i]
    return mu * acc


@kernel_fn()
def _elastic(theta: float, mp: NDArray[np.float64], hl: NDArray[np.float64],
             hw: NDArray[np.float64], min_stretch: float) -> float:  # fmt: skip
    return elastic_moment(theta, hl, hw, mp[M_MU], mp[M_SERIES] > 0.5, min_stretch)


@kernel_fn()
def _arc(length: float, t_minus_s: float, two_minus: float, offset: float, th: float) -> float:
    return length * length * t_minus_s + offset * length * two_minus + offset * offset * th


@kernel_fn()
def _lock_capacity(x: NDArray[np.float64], mp: NDArray[np.float64]) -> float:
    """VarStiffPlant.lock_capacity_nm (friction_capacity_nm, literal_friction_moment_nm)."""
    pv = x[1] - P_ATM_PA
    if pv > -mp[M_JAM]:
        return 0.0
    if mp[M_FRICTION] < 0.5:
        return 0.0
    pa = x[0] - P_ATM_PA
    ps = max(pa, 0.0) + abs(min(pv, 0.0))
    th = abs(x[2])
    length = mp[M_L]
    if th < 1.0e-4:
        t_minus_s = th / 6.0 - math.pow(th, 3.0) / 120.0
        two_minus = 1.0 + th * th / 6.0
    else:
        t_minus_s = (th - math.sin(th)) / (th * th)
        two_minus = (2.0 * th - math.sin(th)) / th
    b1, b2, c = mp[M_B1], mp[M_B2], mp[M_OFFSET]
    r0 = mp[M_R0]
    mu_ps = mp[M_FC] * ps
    cap = mu_ps * (
        2.0 * r0 * abs(_arc(length, t_minus_s, two_minus, c + b1, th))
        + 2.0 * b2 * abs(_arc(length, t_minus_s, two_minus, c + b1 + 0.5 * b2, th))
        + 2.0 * r0 * abs(_arc(length, t_minus_s, two_minus, c + b1 + b2, th))
    )
    return mp[M_ETA] * cap


@kernel_fn()
def _contact(x: NDArray[np.float64], mp: NDArray[np.float64], present: bool) -> float:
    """VarStiffPlant.contact_moment_nm."""
    if not present or x[2] <= mp[M_ANGLE]:
        return 0.0
    push = mp[M_K_CONT] * (x[2] - mp[M_ANGLE])
    return -max(push + mp[M_C_CONT] * x[3], 0.0)


@kernel_fn()
def rhs(y: NDArray[np.float64], out: NDArray[np.float64], mp: NDArray[np.float64],
        hl: NDArray[np.float64], hw: NDArray[np.float64], rig: NDArray[np.float64],
        flags: NDArray[np.int64]) -> None:  # fmt: skip
    """dy/dt into ``out`` (VarStiffRig.derivatives)."""
    p_a, p_v, theta, omega, lock_raw = y[0], y[1], y[2], y[3], y[4]
    hose_a, hose_v = y[5], y[6]
    charge = rig[R_CHARGE] > 0.5
    vac = rig[R_VAC] > 0.5
    connected = vac and rig[R_CONNECTED] > 0.5
    line_a = hose_a if charge else P_ATM_PA
    line_v = hose_v if connected else P_ATM_PA
    cap = _lock_capacity(y, mp)
    lock = min(max(lock_raw, -cap), cap)
    moment = (p_a - P_ATM_PA) * mp[M_SA] - _elastic(theta, mp, hl, hw, rig[R_MIN_STRETCH])
    held = (
        flags[F_CONTAINER] != 0
        and flags[F_GRIPPED] != 0
        and flags[F_DROPPED] == 0
        and rig[R_MASS_MOMENT] != 0.0
    )
    load = (rig[R_MASS_MOMENT] if held else 0.0) + rig[R_PROBE]
    moment += lock + _contact(y, mp, flags[F_PRESENT] != 0) - load
    alpha = (moment - rig[R_DAMP] * omega) / rig[R_INERTIA]
    if cap > 0.0:
        dlock = -cap / rig[R_LOCK_ROT] * omega
    else:
        dlock = -lock_raw / rig[R_DYN_SUBSTEP]
    if cap > 0.0 and abs(lock) >= cap and dlock * lock > 0.0:
        dlock = 0.0
    flow_a = _orifice(line_a, p_a, rig[R_INLET_A], rig)
    flow_v = _orifice(line_v, p_v, rig[R_INLET_V], rig)
    volume_a = rig[R_V0_A] + mp[M_SA] * theta
    dp_a = KAPPA_AIR * (rig[R_RT] * flow_a - p_a * mp[M_SA] * omega)
    dp_a /= volume_a
    dp_v = rig[R_KRT] * flow_v / rig[R_V_CAV]
    err = rig[R_SET] - hose_a
    supply_open = min(max(err / rig[R_BAND], 0.0), 1.0)
    relief_open = min(max((-err - rig[R_OFFSET]) / rig[R_BAND], 0.0), 1.0)
    main = supply_open * _iso(rig[R_SUPPLY], hose_a, rig[R_C_MAIN], rig[R_B], rig)
    relief = relief_open * _iso(hose_a, P_ATM_PA, rig[R_C_RELIEF], rig[R_B], rig)
    dhose_a = rig[R_KRT] * (main - relief - (flow_a if charge else 0.0)) / rig[R_HOSE]
    if not vac:
        dhose_v = 0.0
    else:
        err_v = rig[R_V_SET] - hose_v
        bleed_open = min(max(err_v / rig[R_V_BAND], 0.0), 1.0)
        pump_open = min(max((-err_v - rig[R_V_BLEED_OFFSET]) / rig[R_V_BAND], 0.0), 1.0)
        to_pump = pump_open * _iso(hose_v, rig[R_V_PUMP], rig[R_V_PUMP_C], rig[R_V_B], rig)
        from_atm = bleed_open * _iso(P_ATM_PA, hose_v, rig[R_V_BLEED_C], rig[R_V_B], rig)
        dhose_v = rig[R_KRT] * (from_atm - to_pump - (flow_v if connected else 0.0))
        dhose_v /= rig[R_V_HOSE]
    out[0] = dp_a
    out[1] = dp_v
    out[2] = omega
    out[3] = alpha
    out[4] = dlock
    out[5] = dhose_a
    out[6] = dhose_v


@njit(cache=True, error_model="numpy")
def integrate(y: NDArray[np.float64], dt: float, h: float, mp: NDArray[np.float64],
              hl: NDArray[np.float64], hw: NDArray[np.float64], rig: NDArray[np.float64],
              flags: NDArray[np.int64], times: NDArray[np.float64]) -> int:  # fmt: skip
    """Advance ``y`` in place by ``dt`` (VarStiffRig.step: RK4 substeps of ``h``, the last one
    shortened as ``integrators.substeps``; the lock clipped to its capacity after each; the
    container gripped or lost). ``times[0]`` is the rig's time, advanced by each substep.
    Returns the number of substeps."""
    if dt == 0.0:
        return 0
    steps, last = substep_plan(dt, h)
    k1 = np.empty(7)
    k2 = np.empty(7)
    k3 = np.empty(7)
    k4 = np.empty(7)
    w = np.empty(7)
    for s in range(steps):
        hs = last if s == steps - 1 else h
        half = 0.5 * hs
        rhs(y, k1, mp, hl, hw, rig, flags)
        for i in range(7):
            w[i] = y[i] + half * k1[i]
        rhs(w, k2, mp, hl, hw, rig, flags)
        for i in range(7):
            w[i] = y[i] + half * k2[i]
        rhs(w, k3, mp, hl, hw, rig, flags)
        for i in range(7):
            w[i] = y[i] + hs * k3[i]
        rhs(w, k4, mp, hl, hw, rig, flags)
        sixth = hs / 6.0
        for i in range(7):
            y[i] = y[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        cap = _lock_capacity(y, mp)
        y[4] = min(max(y[4], -cap), cap)
        times[0] += hs
        if flags[F_CONTAINER] != 0 and flags[F_DROPPED] == 0:
            if flags[F_GRIPPED] == 0:
                if _contact(y, mp, flags[F_PRESENT] != 0) < 0.0:
                    flags[F_GRIPPED] = 1
            elif flags[F_PRESENT] != 0 and y[2] < mp[M_ANGLE] - mp[M_DETACH]:
                flags[F_DROPPED] = 1
                flags[F_PRESENT] = 0
    return steps
