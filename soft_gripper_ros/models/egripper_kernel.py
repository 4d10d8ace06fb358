"""Compiled (numba) right-hand side and RK4 loop of the E-Gripper plant.

The same model as :meth:`soft_gripper_ros.models.egripper.EGripperPlant.derivatives` (the plain
numpy reference, "what a scientist would write") and
:meth:`soft_gripper_ros.models.contact.GraspMechanics.torques_and_rates`, written as scalar loops
and compiled with ``numba.njit(cache=True)``: 001_48d883bd2c40a80c.txt Eq. (10)-(12) (wall
quadrature of the Yeoh stress), Eq. (17)-(19) (joint dynamics, chamber pressure), Eq. (21)-(22)
(orifice flow), Eq. (23)-(25) (contact torques J^T F), and the regulator main stage, hose and
directional valve of :mod:`soft_gripper_ros.models.regulator`. ``test_plant_kernel.py`` checks
the compiled right-hand side equals the numpy one to 1e-12 (relative to each block's scale) on
free and contact states.

Differences in form only (not in the model): sums run in loop order (round-off ~1e-16), and the
contact torques use suffix sums over the links (tau_j = sum_{link(i) >= j} (q_i - o_j) x F_i
computed in O(P + J) instead of the masked (P, 15) product).

Integration: :func:`integrate` advances one ``plant.step(dt)`` in one compiled call: it chooses
the substep from the state (contact margin, as ``EGripperPlant.substep_now_s``), splits ``dt``
exactly as :func:`soft_gripper_ros.models.integrators.substeps` (its first substep split in
``integration.start_substeps`` parts) and runs classical RK4 with the drives held. No Python
runs per substep; the same inputs give bit-identical outputs (no parallel reductions, no
fastmath). Compiled with ``error_model="numpy"``: no Python division-by-zero checks
in the loops (a division by zero gives inf/nan as in numpy, which ``EGripperPlant.step`` reports
as a non-finite state); the arithmetic, and so every number, is unchanged. :func:`integrate_batch` does the same for N independent grippers
(cost linear in N).

Parameter layout: :class:`KernelModel` packs the plant's constants into a handful of arrays (a
float vector ``fp`` of scalars by the ``F_*`` indices below, and the per-joint / per-point
arrays), built once from an :class:`~soft_gripper_ros.models.egripper.EGripperPlant`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.compiled_steps import kernel_fn, split_plan
from soft_gripper_ros.models.constants import KAPPA_AIR, KAPPA_CRITICAL_PRESSURE_RATIO, P_ATM_PA
from soft_gripper_ros.models.integrators import etdrk4_weights
from soft_gripper_ros.models.pneumatics import _EXP_A, _EXP_B, _MASS_FLOW_COEFF
from soft_gripper_ros.models.regulator import ISO6358_SCALE

# ---- indices into the scalar vector fp
F_KRT = 0
F_LAM_RATIO = 1
F_PHI_LAM = 2
F_PISTON = 3
F_C10 = 4
F_C20 = 5
F_C30 = 6
F_PAPER = 7
F_LAM_FLOOR = 8
F_MOUNTED = 9
F_R = 10  # sphere radius
F_SEAT = 11
F_EZ_RE = 12
F_EZ_IM = 13
F_AX0_RE = 14
F_AX0_IM = 15
F_K = 16  # contact stiffness
F_CHC = 17
F_CAP = 18
F_PALM_K = 19
F_PALM_C = 20
F_MU_S = 21
F_MU_K = 22
F_VS = 23
F_STICK = 24
F_BA = 25
F_FD = 26
F_RELAX = 27
F_RIG_RELEASE = 28
F_RIG_DAMP = 29
F_RELEASE_SLIP = 30
F_RESEAT_V = 31
F_SEAT_TOL = 32
F_RIG_TAU = 33
F_LATCH_TAU = 34
F_WEIGHT = 35
F_MASS = 36
F_H_FREE = 37
F_H_CONTACT = 38
F_MARGIN = 39
F_MODE_PORTS = 40
F_TAB_LO = 41  # resistance-moment table: first joint angle [rad]
F_TAB_W = 42  # piece width [rad]
F_TAB_N = 43  # number of pieces
F_HOSE_ETD = 44  # 1: the hoses' pressures take ETDRK4 in the RK4 step (integrate)
F_START_SPLIT = 45  # integration.start_substeps: the first substep of a step in this many parts
N_FP = 46

TABLE_DEGREE: int = 8
"""Chebyshev degree of each piece of the resistance-moment table (session 10: 14 on 0.05 rad
pieces before; degree 8 on 0.01 rad is as accurate, 1.6e-15 against the quadrature, and its
recurrences ~10 % of an evaluation cheaper; the table 3 x 180 x 9 doubles, 39 kB)."""
TABLE_PIECE_RAD: float = 0.01
"""Width of a piece [rad of joint angle]."""
TABLE_HIGH_RAD: float = 1.6
"""Upper end of the table [rad of joint angle] (92 deg per joint, 460 deg per segment)."""
TABLE_MIN_STRETCH: float = 0.5
"""The table starts where the most compressed fibre reaches this stretch (beyond: quadrature)."""

# drive matrix columns (models.regulator.drive_vector order)
D_SET, D_CHARGE, D_SUPPLY, D_CMAIN, D_CREL, D_B, D_BAND, D_OFFSET, D_VOL, D_ACH, D_AEX = range(11)

N_CH = 10
N_J = 45
N_F = 3
J_F = 15
N_HOSE = 4
I_THETA = 10
I_OMEGA = 55
I_MECH = 100

_CRIT = KAPPA_CRITICAL_PRESSURE_RATIO
_KAPPA = KAPPA_AIR
_PATM = P_ATM_PA
_COEFF = _MASS_FLOW_COEFF
_EA = _EXP_A
_EB = _EXP_B
_ISO = ISO6358_SCALE


etd_weights = kernel_fn()(etdrk4_weights)
""":func:`integrators.etdrk4_weights` compiled (one source for both integration paths)."""

# ---- scratch layout of ``work`` (rhs, _joint_torques, _mechanics; contact_outputs' state
# derivative goes to work[2000:], so n_pt <= MAX_POINTS keeps the point arrays below it)
W_SEG_THETA = 0
W_SEG_OMEGA = 9
W_FLOW = 18
W_TO_HOSE = 28
W_TORQUE = 32
W_U_RE = 100
W_U_IM = 115
W_CH_RE = 130
W_CH_IM = 146
W_DU_RE = 162
W_DU_IM = 177
W_DC_RE = 192
W_DC_IM = 208
W_FL_RE = 224
W_FL_IM = 239
W_ML = 254
W_TAB_B1 = 270
W_TAB_B2 = 315
W_TAB_U = 360
W_TAB_PIECE = 405
W_ANGLE = 1760  # the 45 links' angles, their sines, their cosines (135)
W_Q_RE = 450
W_RK = 2200  # integrate's four RK4 stages and its stage state (5 n)
W_ETD = 1900  # integrate's ETD scratch, 4 per quantity (one per hose):
E_RATE = W_ETD  # the hose's rate L [1/s] (hose_stiffness)
E_HALF = W_ETD + 4  # the weights of etdrk4_weights(L h): e^(z/2), e^z, q, f1, f2, f3
E_FULL = W_ETD + 8
E_Q = W_ETD + 12
E_F1 = W_ETD + 16
E_F2 = W_ETD + 20
E_F3 = W_ETD + 24
E_NU = W_ETD + 28  # N = f - L x at the step's start, at stages a and b
E_NA = W_ETD + 32
E_NB = W_ETD + 36
E_A = W_ETD + 40  # stage a's hose value (stage c starts from it)
MAX_POINTS = 160
"""Contact points per finger the scratch layout holds (W_Q_RE + 8 P <= W_ANGLE)."""


# ---- sin and cos as branch-free polynomials (fdlibm's kernels k_sin.c, k_cos.c with a two-part
# reduction by pi/2: within 1-2 units in the last place of libm's; the 45 chain angles' libm
# calls were ~12 % of an evaluation, the polynomials in one loop ~2 %)
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11
_INVPIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_1T = 6.07710050650619224932e-11  # pi/2 - _PIO2_1


@kernel_fn(inline="always")
def sin_cos(a: float) -> tuple[float, float]:
    """(sin a, cos a) for |a| < 1e5: reduction by pi/2 in two parts, fdlibm's kernels on
    [-pi/4, pi/4], the quadrant by arithmetic (no branch)."""
    kf = math.floor(a * _INVPIO2 + 0.5)
    y = (a - kf * _PIO2_1) - kf * _PIO2_1T
    z = y * y
    sp = y + (z * y) * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    r = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    cp = w + (((1.0 - w) - hz) + z * r)
    q = int(kf) & 3
    swap = q & 1
    s_sign = 1.0 - 2.0 * ((q >> 1) & 1)
    c_sign = 1.0 - 2.0 * (((q + 1) >> 1) & 1)
    return s_sign * (cp if swap else sp), c_sign * (sp if swap else cp)


@kernel_fn(inline="always")
def sin_cos_into(work: NDArray[np.float64], i_angle: int, i_sin: int, i_cos: int, n: int) -> None:
    """:func:`sin_cos` of ``work[i_angle:i_angle + n]`` into ``work[i_sin:]``, ``work[i_cos:]``
    (one loop, :func:`sin_cos` inlined: no calls or branches, the processor runs the n
    polynomials side by side)."""
    for i in range(n):
        s, c = sin_cos(work[i_angle + i])
        work[i_sin + i] = s
        work[i_cos + i] = c


# sin on [-pi/2, pi/2] by its Taylor series to a^21 (remainder < 1.4e-18; the bristle's phase)
_SIN_T0 = 1.0
_SIN_T1 = -0.16666666666666666
_SIN_T2 = 0.008333333333333333
_SIN_T3 = -0.0001984126984126984
_SIN_T4 = 2.7557319223985893e-06
_SIN_T5 = -2.505210838544172e-08
_SIN_T6 = 1.6059043836821613e-10
_SIN_T7 = -7.647163731819816e-13
_SIN_T8 = 2.8114572543455206e-15
_SIN_T9 = -8.22063524662433e-18
_SIN_T10 = 1.9572941063391263e-20


@kernel_fn(inline="always")
def sin_half_pi(a: float) -> float:
    """sin a for |a| <= pi/2 (no reduction; within 1-2 units in the last place of libm's)."""
    z = a * a
    p = _SIN_T10
    p = _SIN_T9 + z * p
    p = _SIN_T8 + z * p
    p = _SIN_T7 + z * p
    p = _SIN_T6 + z * p
    p = _SIN_T5 + z * p
    p = _SIN_T4 + z * p
    p = _SIN_T3 + z * p
    p = _SIN_T2 + z * p
    p = _SIN_T1 + z * p
    p = _SIN_T0 + z * p
    return a * p


@kernel_fn()
def _orifice(p_a: float, p_b: float, area: float, lam: float, phi_lam: float) -> float:
    """001 Eq. (21)-(22) with the corrections of models/pneumatics.py, signed a -> b [kg/s]."""
    p_up = max(max(p_a, p_b), 1.0e-9)
    sigma = min(p_a, p_b) / p_up
    if sigma > lam:
        phi = (phi_lam / (1.0 - lam)) * (1.0 - sigma)
    else:
        log_s = math.log(min(max(sigma, _CRIT), lam))
        phi = math.sqrt(max(math.exp(_EA * log_s) - math.exp(_EB * log_s), 0.0))
    d = p_a - p_b
    sgn = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else 0.0)
    return sgn * (area * _COEFF) * p_up * phi


@kernel_fn()
def _iso6358(p_a: float, p_b: float, c: float, b: float, lam: float) -> float:
    """ISO 6358 flow with the laminar continuation of models/regulator.py, signed a -> b."""
    hi = max(max(p_a, p_b), 1.0e-9)
    sigma = min(p_a, p_b) / hi
    if sigma > lam:
        x_l = min(max((lam - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x_l * x_l) * (1.0 - sigma) / (1.0 - lam)
    else:
        x = min(max((sigma - b) / (1.0 - b), 0.0), 1.0)
        f = math.sqrt(1.0 - x * x)
    d = p_a - p_b
    sgn = 1.0 if d > 0.0 else (-1.0 if d < 0.0 else 0.0)
    return sgn * c * _ISO * hi * f


@kernel_fn()
def _orifice_d(p_a: float, p_b: float, area: float, lam: float, phi_lam: float) -> tuple:
    """d/dp_a, d/dp_b of :func:`egripper_kernel._orifice` (signed a -> b)."""
    p_up = max(max(p_a, p_b), 1.0e-9)
    sigma = min(p_a, p_b) / p_up
    ac = area * _COEFF
    if sigma > lam:  # laminar: ac k (p_a - p_b)
        k = phi_lam / (1.0 - lam)
        return ac * k, -ac * k
    dphi = 0.0
    if _CRIT <= sigma <= lam:
        log_s = math.log(sigma)
        sa = math.exp(_EA * log_s)
        sb = math.exp(_EB * log_s)
        phi = math.sqrt(max(sa - sb, 0.0))
        if phi > 0.0:
            dphi = (_EA * sa - _EB * sb) / (sigma * 2.0 * phi)
    else:
        log_s = math.log(min(max(sigma, _CRIT), lam))
        phi = math.sqrt(max(math.exp(_EA * log_s) - math.exp(_EB * log_s), 0.0))
    d_up = ac * (phi - sigma * dphi)
    d_lo = ac * dphi
    if p_a >= p_b:
        return d_up, d_lo  # q = ac p_up phi(p_lo / p_up), p_up = p_a
    return -d_lo, -d_up  # q = -ac p_up phi, p_up = p_b, p_lo = p_a


@kernel_fn()
def _iso6358_d(p_a: float, p_b: float, c: float, b: float, lam: float) -> tuple:
    """d/dp_a, d/dp_b of :func:`egripper_kernel._iso6358` (signed a -> b)."""
    hi = max(max(p_a, p_b), 1.0e-9)
    sigma = min(p_a, p_b) / hi
    cs = c * _ISO
    if sigma > lam:
        x_l = min(max((lam - b) / (1.0 - b), 0.0), 1.0)
        k = math.sqrt(1.0 - x_l * x_l) / (1.0 - lam)
        return cs * k, -cs * k
    xr = (sigma - b) / (1.0 - b)
    x = min(max(xr, 0.0), 1.0)
    f = math.sqrt(1.0 - x * x)
    df = 0.0
    if 0.0 < xr < 1.0 and f > 0.0:
        df = -x / f / (1.0 - b)
    d_hi = cs * (f - sigma * df)
    d_lo = cs * df
    if p_a >= p_b:
        return d_hi, d_lo
    return -d_lo, -d_hi


@kernel_fn(inline="always")
def _chamber_inflow(
    c: int,
    pc: float,
    p_hose: float,
    ports_mode: bool,
    ports: NDArray[np.float64],
    chamber: NDArray[np.float64],
    lam: float,
    phi_lam: float,
) -> tuple[float, float]:
    """Chamber c's net mass inflow [kg/s] at pressure ``pc`` (001 Eq. (21)-(22)): from its hose
    at ``p_hose`` (charge) or to atmosphere (vent) through its path, or through the legacy
    ports, plus a leak to atmosphere; and the part of it drawn from the hose."""
    if ports_mode:
        q = _orifice(ports[c, 0], pc, ports[c, 1], lam, phi_lam) + _orifice(
            ports[c, 2], pc, ports[c, 3], lam, phi_lam
        )
        from_hose = 0.0
    elif chamber[c, 3] > 0.5:
        q = _orifice(p_hose, pc, chamber[c, 2], lam, phi_lam)
        from_hose = q
    else:
        q = _orifice(_PATM, pc, chamber[c, 2], lam, phi_lam)
        from_hose = 0.0
    if chamber[c, 7] > 0.0:  # leak to atmosphere (EGripperPlant.set_leak_area_m2)
        q += _orifice(_PATM, pc, chamber[c, 7], lam, phi_lam)
    return q, from_hose


@kernel_fn(inline="always")
def _hose_rate(
    k: int, ph: float, to_chambers: float, drive: NDArray[np.float64], krt: float, lam: float
) -> float:
    """dp/dt of channel k's regulator outlet and hose (models/regulator.py): the main stage from
    the supply and the relief to atmosphere, minus what its chambers draw [Pa/s]."""
    err = drive[k, D_SET] - ph
    band = drive[k, D_BAND]
    u_s = min(max(err / band, 0.0), 1.0)
    u_r = min(max((-err - drive[k, D_OFFSET]) / band, 0.0), 1.0)
    # a closed stage's flow is not evaluated (0 x its flow: the same number, session 13)
    main = 0.0
    if u_s > 0.0:
        main = u_s * _iso6358(drive[k, D_SUPPLY], ph, drive[k, D_CMAIN], drive[k, D_B], lam)
    relief = 0.0
    if u_r > 0.0:
        relief = u_r * _iso6358(ph, _PATM, drive[k, D_CREL], drive[k, D_B], lam)
    return krt * (main - relief - to_chambers) / drive[k, D_VOL]


@kernel_fn()
def _hose_regulator_d(k: int, ph: float, drive: NDArray[np.float64], lam: float) -> float:
    """d/d(ph) of channel k's regulator flow into its hose, main stage minus relief [kg/(s Pa)]
    (the derivative of :func:`_hose_rate`'s first two terms)."""
    err = drive[k, D_SET] - ph
    band = drive[k, D_BAND]
    us_raw = err / band
    u_s = min(max(us_raw, 0.0), 1.0)
    du_s = -1.0 / band if 0.0 <= us_raw < 1.0 else 0.0  # at the set point: the open side
    ur_raw = (-err - drive[k, D_OFFSET]) / band
    u_r = min(max(ur_raw, 0.0), 1.0)
    du_r = 1.0 / band if 0.0 < ur_raw < 1.0 else 0.0
    main_part = 0.0  # (a closed stage with a zero slope: not evaluated, the same number)
    if du_s != 0.0 or u_s != 0.0:
        main = _iso6358(drive[k, D_SUPPLY], ph, drive[k, D_CMAIN], drive[k, D_B], lam)
        dmain = _iso6358_d(drive[k, D_SUPPLY], ph, drive[k, D_CMAIN], drive[k, D_B], lam)[1]
        main_part = du_s * main + u_s * dmain
    rel_part = 0.0
    if du_r != 0.0 or u_r != 0.0:
        rel = _iso6358(ph, _PATM, drive[k, D_CREL], drive[k, D_B], lam)
        drel = _iso6358_d(ph, _PATM, drive[k, D_CREL], drive[k, D_B], lam)[0]
        rel_part = du_r * rel + u_r * drel
    return main_part - rel_part


@kernel_fn()
def hose_stiffness(
    x: NDArray[np.float64],
    fp: NDArray[np.float64],
    drive: NDArray[np.float64],
    chamber: NDArray[np.float64],
    out: NDArray[np.float64],
    o: int,
) -> None:
    """Each hose's own rate d(dp_hose/dt)/dp_hose [1/s] at ``x`` into ``out[o:o + 4]`` (drive
    mode, ``chamber`` paths from :func:`apply_drive`): the regulator's main stage and relief and
    the chambers it feeds. Clipped at 0 (a hose is never unstable by itself); the rate
    :func:`integrate`'s ETDRK4 takes for the hoses, -1.3e3 to -3.0e3 1/s over the benchmark's
    replay (the stiffest modes of the plant: RK4 alone is stable below 0.93-1.0 ms for them)."""
    lam = fp[F_LAM_RATIO]
    phi_lam = fp[F_PHI_LAM]
    i_hose = x.shape[0] - N_HOSE
    for k in range(N_HOSE):
        out[o + k] = 0.0
    for c in range(N_CH):
        if chamber[c, 3] > 0.5:
            k = int(chamber[c, 4])
            out[o + k] -= _orifice_d(x[i_hose + k], x[c], chamber[c, 2], lam, phi_lam)[0]
    for k in range(N_HOSE):
        d = _hose_regulator_d(k, x[i_hose + k], drive, lam) + out[o + k]
        out[o + k] = min(fp[F_KRT] * d / drive[k, D_VOL], 0.0)


@kernel_fn()
def rhs(
    x: NDArray[np.float64],
    out: NDArray[np.float64],
    fp: NDArray[np.float64],
    drive: NDArray[np.float64],
    ports: NDArray[np.float64],
    chamber: NDArray[np.float64],
    joint: NDArray[np.float64],
    joint_chamber: NDArray[np.int64],
    quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    tab: NDArray[np.float64],
    joint_type: NDArray[np.int64],
) -> None:
    """dx/dt into ``out`` (layout of models/egripper.py; hoses at x[100 + n_mech:]).

    :param drive: (4, 11) valve drives (``regulator.drive_vector`` rows, channel order).
    :param ports: (10, 4) legacy ports [src_p, src_area, snk_p, snk_area] (series areas
        already formed), used when ``fp[F_MODE_PORTS]`` is 1.
    :param chamber: (10, 8) per chamber: fixed volume, dV/dtheta, path area (drive mode),
        from-hose flag, channel index, effective inlet area, chambers on its channel
        (:func:`apply_drive` fills the path columns from ``drive``), leak area to atmosphere
        (an injected fault; 0 = tight, the flow term is then skipped).
    :param joint: (45, 3) per joint: inertia, damping, dV/dtheta of its chamber.
    :param work: scratch array (>= 4000).
    """
    n_pt = pt_link.shape[0]
    n_mech = 3 + N_F * n_pt
    i_hose = I_MECH + n_mech
    krt = fp[F_KRT]
    lam = fp[F_LAM_RATIO]
    phi_lam = fp[F_PHI_LAM]
    # ---- segment angles and rates (001 Eq. (14)) at work[W_SEG_THETA:], work[W_SEG_OMEGA:]
    for c in range(9):
        work[W_SEG_THETA + c] = 0.0
        work[W_SEG_OMEGA + c] = 0.0
    for f in range(N_F):
        for j in range(J_F):
            seg = 2 - j // 5
            work[W_SEG_THETA + 3 * f + seg] += x[I_THETA + f * J_F + j]
            work[W_SEG_OMEGA + 3 * f + seg] += x[I_OMEGA + f * J_F + j]
    # ---- pneumatics: net mass inflow per chamber (work[W_FLOW:]), to the hoses (W_TO_HOSE)
    ports_mode = fp[F_MODE_PORTS] > 0.5
    for k in range(N_HOSE):
        work[W_TO_HOSE + k] = 0.0
    for c in range(N_CH):
        k = int(chamber[c, 4])
        q, from_hose = _chamber_inflow(
            c, x[c], x[i_hose + k], ports_mode, ports, chamber, lam, phi_lam
        )
        work[W_TO_HOSE + k] += from_hose
        work[W_FLOW + c] = q
    for k in range(N_HOSE):
        if ports_mode:
            out[i_hose + k] = 0.0
        else:
            out[i_hose + k] = _hose_rate(k, x[i_hose + k], work[W_TO_HOSE + k], drive, krt, lam)
    # 001 Eq. (19)
    for c in range(N_CH):
        vol = chamber[c, 0]
        dp = krt * work[W_FLOW + c]
        if c < 9:
            vol += chamber[c, 1] * work[W_SEG_THETA + c]
            dp -= _KAPPA * x[c] * (chamber[c, 1] * work[W_SEG_OMEGA + c])
        out[c] = dp / vol
    # ---- joint torques M_p - M_theta (Eq. (9), (10)-(12) at 5 theta_i) into work[W_TORQUE:]
    _joint_torques(x, fp, joint, joint_chamber, quad_yl, quad_wy, tab, joint_type, work)
    pull = max(x[9] - _PATM, 0.0) * fp[F_PISTON]
    _mechanics(x, out, fp, link_len, pt_link, pt_local, pull, work, W_TORQUE, work, n_pt, work[:0])
    for i in range(N_J):
        om = x[I_OMEGA + i]
        out[I_THETA + i] = om
        out[I_OMEGA + i] = (work[W_TORQUE + i] - joint[i, 1] * om) / joint[i, 0]


@kernel_fn(inline="always")
def _joint_torques(
    x: NDArray[np.float64],
    fp: NDArray[np.float64],
    joint: NDArray[np.float64],
    joint_chamber: NDArray[np.int64],
    quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
    tab: NDArray[np.float64],
    joint_type: NDArray[np.int64],
    work: NDArray[np.float64],
) -> None:
    """The pressure moment minus the resistance moment of each joint into ``work[W_TORQUE:]``.

    M_theta(theta) from the Chebyshev (Clenshaw) pieces of the table, accurate to ~1e-15
    (:meth:`KernelModel._build_table`); joints outside the table take the wall quadrature. The
    45 recurrences run as nine groups of five independent chains held in registers (the
    processor overlaps them; one chain alone waits on each step's multiply and adds), each
    chain the same operations in the same order as one scalar recurrence."""
    lo = fp[F_TAB_LO]
    width = fp[F_TAB_W]
    n_tab = int(fp[F_TAB_N])
    deg = tab.shape[2] - 1
    for i in range(N_J):
        th = x[I_THETA + i]
        piece = int(math.floor((th - lo) / width))
        if 0 <= piece < n_tab:
            work[W_TAB_PIECE + i] = piece
            work[W_TAB_U + i] = 2.0 * (th - (lo + piece * width)) / width - 1.0
        else:
            work[W_TAB_PIECE + i] = -1.0
            work[W_TAB_U + i] = 0.0
    for g in range(N_J // 5):
        i0 = 5 * g
        t0 = joint_type[i0]
        t1 = joint_type[i0 + 1]
        t2 = joint_type[i0 + 2]
        t3 = joint_type[i0 + 3]
        t4 = joint_type[i0 + 4]
        p0 = max(int(work[W_TAB_PIECE + i0]), 0)  # (a joint outside: piece 0, result unused)
        p1 = max(int(work[W_TAB_PIECE + i0 + 1]), 0)
        p2 = max(int(work[W_TAB_PIECE + i0 + 2]), 0)
        p3 = max(int(work[W_TAB_PIECE + i0 + 3]), 0)
        p4 = max(int(work[W_TAB_PIECE + i0 + 4]), 0)
        v0 = 2.0 * work[W_TAB_U + i0]
        v1 = 2.0 * work[W_TAB_U + i0 + 1]
        v2 = 2.0 * work[W_TAB_U + i0 + 2]
        v3 = 2.0 * work[W_TAB_U + i0 + 3]
        v4 = 2.0 * work[W_TAB_U + i0 + 4]
        a0 = a1 = a2 = a3 = a4 = 0.0  # b_{k+1}
        c0 = c1 = c2 = c3 = c4 = 0.0  # b_{k+2}
        for k in range(deg, 0, -1):
            n0 = tab[t0, p0, k] + v0 * a0 - c0
            n1 = tab[t1, p1, k] + v1 * a1 - c1
            n2 = tab[t2, p2, k] + v2 * a2 - c2
            n3 = tab[t3, p3, k] + v3 * a3 - c3
            n4 = tab[t4, p4, k] + v4 * a4 - c4
            c0 = a0
            c1 = a1
            c2 = a2
            c3 = a3
            c4 = a4
            a0 = n0
            a1 = n1
            a2 = n2
            a3 = n3
            a4 = n4
        work[W_TAB_B1 + i0] = a0
        work[W_TAB_B1 + i0 + 1] = a1
        work[W_TAB_B1 + i0 + 2] = a2
        work[W_TAB_B1 + i0 + 3] = a3
        work[W_TAB_B1 + i0 + 4] = a4
        work[W_TAB_B2 + i0] = c0
        work[W_TAB_B2 + i0 + 1] = c1
        work[W_TAB_B2 + i0 + 2] = c2
        work[W_TAB_B2 + i0 + 3] = c3
        work[W_TAB_B2 + i0 + 4] = c4
    c10 = fp[F_C10]
    c20 = fp[F_C20]
    c30 = fp[F_C30]
    paper = fp[F_PAPER] > 0.5
    floor = fp[F_LAM_FLOOR]
    n_q = quad_yl.shape[1]
    for i in range(N_J):
        pc = int(work[W_TAB_PIECE + i])
        if pc >= 0:
            u = work[W_TAB_U + i]
            m = tab[joint_type[i], pc, 0] + u * work[W_TAB_B1 + i] - work[W_TAB_B2 + i]
            work[W_TORQUE + i] = (x[joint_chamber[i]] - _PATM) * joint[i, 2] - m
            continue
        th = x[I_THETA + i]
        m = 0.0
        for q in range(n_q):
            s = max(1.0 + quad_yl[i, q] * th, floor)
            lam2 = s * s
            inv2 = 1.0 / lam2
            xx = lam2 + inv2 - 2.0
            if paper:
                sig = (
                    2.0 * (lam2 - 1.0) * (c10 + 3.0 * c30 * xx * xx) + 4.0 * c20 * (1.0 - inv2) * xx
                )
                stress = sig / s
            else:
                w1 = c10 + xx * (2.0 * c20 + 3.0 * c30 * xx)
                stress = 2.0 * (s - inv2 / s) * w1
            m += stress * quad_wy[i, q]
        work[W_TORQUE + i] = (x[joint_chamber[i]] - _PATM) * joint[i, 2] - m


@kernel_fn(inline="always")
def _mechanics(
    x: NDArray[np.float64],
    out: NDArray[np.float64],
    fp: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    pull: float,
    torque: NDArray[np.float64],
    t0: int,
    work: NDArray[np.float64],
    n_pt: int,
    rec: NDArray[np.float64],
) -> None:
    """contact.GraspMechanics._core: adds the contact torques to ``torque[t0:t0 + 45]`` and
    writes the mechanics state derivative into ``out[100:100 + n_mech]``.

    Scratch in ``work`` at the ``W_*`` offsets (plain indices: a numba array slice costs ~10 ns
    in reference counting, and there were 27 per evaluation).

    :param rec: empty, or (:func:`rec_size`) the outputs' contact quantities, per finger f at
        ``f * (3 P + 32)``: each point's normal force [N] (0 where it does not touch), its unit
        normal (real, imaginary: sphere centre -> point) and the chain positions X, Y (16 each).
    """
    m0 = I_MECH
    slip = x[m0]
    slip_v = x[m0 + 1]
    latch = x[m0 + 2]
    b0 = m0 + 3
    ez_re = fp[F_EZ_RE]
    ez_im = fp[F_EZ_IM]
    cz = fp[F_SEAT] + slip
    cen_re = fp[F_AX0_RE] + cz * ez_re
    cen_im = fp[F_AX0_IM] + cz * ez_im
    radius = fp[F_R]
    r2 = radius * radius
    mounted = fp[F_MOUNTED] > 0.5
    # scratch: unit vectors (15), chain (16), their rates, per-link force sums (15), per point q
    w_qim = W_Q_RE + n_pt
    # per point in contact: unit normal, normal force, bristle rate; the lists of the points in
    # contact and of the slipping bristles (indices, as floats)
    w_nre = W_Q_RE + 2 * n_pt
    w_nim = W_Q_RE + 3 * n_pt
    w_normal = W_Q_RE + 4 * n_pt
    w_zdot = W_Q_RE + 5 * n_pt
    w_touch = W_Q_RE + 6 * n_pt
    w_slip = W_Q_RE + 7 * n_pt
    finger_axial = 0.0
    inv_relax = 1.0 / fp[F_RELAX]
    inv_stick = 1.0 / fp[F_STICK]
    mu_s = fp[F_MU_S]
    mu_k = fp[F_MU_K]
    z_ba = fp[F_BA] * mu_k * fp[F_STICK]
    recording = rec.shape[0] > 0
    # the links' absolute angles of all three fingers, then their sin and cos in one loop
    for f in range(N_F):
        ang = 0.0
        for j in range(J_F):
            ang += x[I_THETA + f * J_F + j]
            work[W_ANGLE + f * J_F + j] = ang
    sin_cos_into(work, W_ANGLE, W_ANGLE + N_J, W_ANGLE + 2 * N_J, N_J)
    for f in range(N_F):
        # positions (001 Eq. (15)-(16)) as complex numbers X + iY
        work[W_CH_RE] = 0.0
        work[W_CH_IM] = 0.0
        for j in range(J_F):
            ui = work[W_ANGLE + N_J + f * J_F + j]
            ur = work[W_ANGLE + 2 * N_J + f * J_F + j]
            work[W_U_RE + j] = ur
            work[W_U_IM + j] = ui
            work[W_CH_RE + j + 1] = work[W_CH_RE + j] + link_len[j] * ur
            work[W_CH_IM + j + 1] = work[W_CH_IM + j] + link_len[j] * ui
        any_touch = False
        r0 = f * (3 * n_pt + 32)
        if recording:
            for j in range(J_F + 1):
                rec[r0 + 3 * n_pt + j] = work[W_CH_RE + j]
                rec[r0 + 3 * n_pt + 16 + j] = work[W_CH_IM + j]
            for i in range(3 * n_pt):
                rec[r0 + i] = 0.0
        for i in range(n_pt):
            lk = pt_link[i]
            a = pt_local[i]
            bb = pt_local[n_pt + i]
            ur = work[W_U_RE + lk]
            ui = work[W_U_IM + lk]
            qr = work[W_CH_RE + lk] + (ur * a - ui * bb)
            qi = work[W_CH_IM + lk] + (ur * bb + ui * a)
            work[W_Q_RE + i] = qr
            work[w_qim + i] = qi
            dx = qr - cen_re
            dy = qi - cen_im
            if dx * dx + dy * dy < r2:
                any_touch = True
        brow = b0 + f * n_pt
        if not (mounted and any_touch):
            for i in range(n_pt):
                out[brow + i] = x[brow + i] * -inv_relax
            continue
        rate = 0.0
        work[W_DC_RE] = 0.0
        work[W_DC_IM] = 0.0
        for j in range(J_F):
            rate += x[I_OMEGA + f * J_F + j]
            dur = -rate * work[W_U_IM + j]
            dui = rate * work[W_U_RE + j]
            work[W_DU_RE + j] = dur
            work[W_DU_IM + j] = dui
            work[W_DC_RE + j + 1] = work[W_DC_RE + j] + link_len[j] * dur
            work[W_DC_IM + j + 1] = work[W_DC_IM + j] + link_len[j] * dui
            work[W_FL_RE + j] = 0.0
            work[W_FL_IM + j] = 0.0
            work[W_ML + j] = 0.0
        # three passes: (1) the points in contact, their normal force and sliding speed, the
        # sticking bristles' rates; (2) the slipping bristles' rates in a loop of their own (a
        # long exp-divide-sin chain per bristle: independent iterations overlap); (3) the
        # friction forces and their sums, in point order
        n_touch = 0
        n_slip = 0
        for i in range(n_pt):
            lk = pt_link[i]
            a = pt_local[i]
            bb = pt_local[n_pt + i]
            ox = work[W_Q_RE + i] - cen_re
            oy = work[w_qim + i] - cen_im
            d2 = ox * ox + oy * oy
            z = x[brow + i]
            if not d2 < r2:  # (outside: no square root; ~3.5 % of the replay, session 13)
                out[brow + i] = -z * inv_relax
                continue
            dist = math.sqrt(d2)
            pen = radius - dist
            if not pen > 0.0:
                out[brow + i] = -z * inv_relax
                continue
            dur = work[W_DU_RE + lk]
            dui = work[W_DU_IM + lk]
            vq_re = work[W_DC_RE + lk] + (dur * a - dui * bb)
            vq_im = work[W_DC_IM + lk] + (dur * bb + dui * a)
            dd = max(dist, 1e-9)
            n_re = ox / dd
            n_im = oy / dd
            # rel = (slip_v ez - v_q) conj(n)
            w_re = slip_v * ez_re - vq_re
            w_im = slip_v * ez_im - vq_im
            pen_rate = w_re * n_re + w_im * n_im
            v_rel = w_im * n_re - w_re * n_im
            spring = fp[F_K] * pen
            damping = min(fp[F_CHC] * spring, fp[F_CAP])
            normal = max(spring + damping * pen_rate, 0.0)
            if recording:
                rec[r0 + i] = normal
                rec[r0 + n_pt + i] = n_re
                rec[r0 + 2 * n_pt + i] = n_im
            work[w_nre + i] = n_re
            work[w_nim + i] = n_im
            work[w_normal + i] = normal
            work[w_zdot + i] = v_rel  # the rate below z_ba; pass 2 replaces it beyond
            work[w_touch + n_touch] = i
            n_touch += 1
            # bristle (Dupont et al. 2002), contact.GraspMechanics._bristle_rate; below the
            # breakaway deflection z_ba (< mu_k d_stick <= z_ss) alpha = 0 and nothing exceeds
            # z_ss, so the rate is v_rel exactly (the same number without exp and sin)
            if abs(z) > z_ba:
                work[w_slip + n_slip] = i
                n_slip += 1
        for k in range(n_slip):
            i = int(work[w_slip + k])
            z = x[brow + i]
            v_rel = work[w_zdot + i]
            mag = abs(z)
            ratio = v_rel / fp[F_VS]
            z_ss = fp[F_STICK] * (mu_k + (mu_s - mu_k) * math.exp(-ratio * ratio))
            ph = min(max((mag - 0.5 * (z_ss + z_ba)) / (z_ss - z_ba), -0.5), 0.5)
            alpha = 0.5 + 0.5 * sin_half_pi(math.pi * ph)
            if not z * v_rel > 0.0:
                alpha = 0.0
            zdot = v_rel * (1.0 - alpha * z / z_ss)
            sgn = 1.0 if z > 0.0 else (-1.0 if z < 0.0 else 0.0)
            work[w_zdot + i] = zdot - max(mag - z_ss, 0.0) * sgn / fp[F_RELAX]
        fsum_re = 0.0
        fsum_im = 0.0
        for k in range(n_touch):
            i = int(work[w_touch + k])
            lk = pt_link[i]
            z = x[brow + i]
            zdot = work[w_zdot + i]
            normal = work[w_normal + i]
            n_re = work[w_nre + i]
            n_im = work[w_nim + i]
            out[brow + i] = zdot
            elastic = min(max(z * inv_stick, -mu_s), mu_s)
            friction = normal * elastic + min(fp[F_FD] * normal, fp[F_CAP]) * zdot
            # force = n (normal + i friction)
            f_re = n_re * normal - n_im * friction
            f_im = n_re * friction + n_im * normal
            work[W_FL_RE + lk] += f_re
            work[W_FL_IM + lk] += f_im
            work[W_ML + lk] += work[W_Q_RE + i] * f_im - work[w_qim + i] * f_re
            fsum_re += f_re
            fsum_im += f_im
        # tau_j = sum_{link >= j} Im(conj(q) F) - Im(conj(o_j) sum_{link >= j} F)
        acc_m = 0.0
        acc_re = 0.0
        acc_im = 0.0
        for j in range(J_F - 1, -1, -1):
            acc_m += work[W_ML + j]
            acc_re += work[W_FL_RE + j]
            acc_im += work[W_FL_IM + j]
            torque[t0 + f * J_F + j] += acc_m - (
                work[W_CH_RE + j] * acc_im - work[W_CH_IM + j] * acc_re
            )
        finger_axial -= fsum_re * ez_re + fsum_im * ez_im
    # sphere + rig (contact.GraspMechanics._core, _phase)
    if pull < fp[F_RIG_RELEASE]:
        phase = 0 if (latch < 0.5 and slip < fp[F_SEAT_TOL]) else 3
    elif latch >= 0.5:
        phase = 2
    else:
        phase = 1
    line_force = max(pull, 0.0)
    if phase == 1:
        palm = 0.0
        if slip < 0.0:
            palm = max(-fp[F_PALM_K] * slip - fp[F_PALM_C] * slip_v, 0.0)
        line_force -= fp[F_RIG_DAMP] * slip_v
        accel = (fp[F_WEIGHT] + line_force + finger_axial + palm) / fp[F_MASS]
    else:
        if phase == 2:
            v_cmd = 0.0
        else:
            v_cmd = -fp[F_RESEAT_V] * min(max(slip / fp[F_SEAT_TOL], -1.0), 1.0)
        accel = (v_cmd - slip_v) / fp[F_RIG_TAU]
    if slip > fp[F_RELEASE_SLIP]:
        latch_dot = (1.0 - latch) / fp[F_LATCH_TAU]
    elif pull < fp[F_RIG_RELEASE] and slip < fp[F_SEAT_TOL]:
        latch_dot = -latch / fp[F_LATCH_TAU]
    else:
        latch_dot = 0.0
    out[m0] = slip_v
    out[m0 + 1] = accel
    out[m0 + 2] = latch_dot


def work_size(n_points: int) -> int:
    """Length of the scratch array for ``n_points`` contact points in all (the stages of
    :func:`integrate` after the fixed layout; the Jacobian's 4000)."""
    return max(4096, W_RK + 5 * (I_MECH + 3 + n_points + N_HOSE))


def rec_size(n_pt: int) -> int:
    """Length of :func:`contact_outputs`' ``rec`` for ``n_pt`` contact points per finger."""
    return N_F * (3 * n_pt + 32)


@kernel_fn()
def contact_outputs(
    x: NDArray[np.float64],
    fp: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    torque: NDArray[np.float64],
    rec: NDArray[np.float64],
) -> None:
    """The contact part of the plant's outputs at ``x`` (contact.GraspMechanics.output_quantities
    without numpy): the contact torques J^T F (001 Eq. (23)-(25)) into ``torque`` (45,), and the
    points' normal forces, normals and the chain positions into ``rec`` (see :func:`_mechanics`).
    The same loop as the right-hand side's, so the same numbers as the integration sees."""
    n_pt = pt_link.shape[0]
    for i in range(N_J):
        torque[i] = 0.0
    pull = max(x[9] - _PATM, 0.0) * fp[F_PISTON]
    scratch = work[2000 : 2000 + x.shape[0]]
    _mechanics(x, scratch, fp, link_len, pt_link, pt_local, pull, torque, 0, work, n_pt, rec)


@kernel_fn()
def assemble_contact(
    rec: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    fp: NDArray[np.float64],
    frame: NDArray[np.float64],
    base: NDArray[np.float64],
    normal_seg: NDArray[np.float64],
    markers: NDArray[np.float64],
) -> float:
    """contact.GraspMechanics.assemble_outputs on :func:`contact_outputs`' record: the normal
    force per segment into ``normal_seg`` (3, 3), the chain points in the palm frame into
    ``markers`` (3, 16, 3) (``base + Re((X + iY) (axis - i inner))``, ``frame`` (3, 2, 3) its
    real and imaginary parts, ``base`` (3, 3)). Returns the grip capacity [N] (>= 0)."""
    n_pt = pt_link.shape[0]
    ez_re = fp[F_EZ_RE]
    ez_im = fp[F_EZ_IM]
    mu_s = fp[F_MU_S]
    capacity = 0.0
    for f in range(N_F):
        r0 = f * (3 * n_pt + 32)
        for k in range(3):
            normal_seg[f, k] = 0.0
        for i in range(n_pt):
            normal = rec[r0 + i]
            if normal == 0.0:
                continue
            normal_seg[f, 2 - pt_link[i] // 5] += normal
            n_re = rec[r0 + n_pt + i]
            n_im = rec[r0 + 2 * n_pt + i]
            # n conj(ez): axial = real, tangential = -imag
            ax = n_re * ez_re + n_im * ez_im
            tg = n_im * ez_re - n_re * ez_im
            capacity += normal * (mu_s * abs(tg) + ax)
        for j in range(J_F + 1):
            cx = rec[r0 + 3 * n_pt + j]
            cy = rec[r0 + 3 * n_pt + 16 + j]
            for d in range(3):
                markers[f, j, d] = base[f, d] + (cx * frame[f, 0, d] - cy * frame[f, 1, d])
    return max(capacity, 0.0)


@kernel_fn()
def plant_output_arrays(
    x: NDArray[np.float64],
    fp: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    rec: NDArray[np.float64],
    frame: NDArray[np.float64],
    base: NDArray[np.float64],
    joint_to_segment: NDArray[np.float64],
    segment_to_joint: NDArray[np.float64],
    torque: NDArray[np.float64],
    normal_seg: NDArray[np.float64],
    markers: NDArray[np.float64],
    segment_angle: NDArray[np.float64],
    segment_velocity: NDArray[np.float64],
    segment_moment: NDArray[np.float64],
) -> float:
    """The array outputs of ``EGripperPlant.outputs`` in one call: :func:`contact_outputs`
    (the joint torques, ``torque`` (45,)), :func:`assemble_contact` (the normal force per segment
    ``normal_seg`` (3, 3), the chain points ``markers`` (3, 16, 3)) and the segment angles,
    rates (``theta @ joint_to_segment``, 001 Eq. (14)) and generalised moments
    (``-(torque @ segment_to_joint)``) per finger (3, 3) as the same sums, joint order. Returns
    the grip capacity [N]. (~20 small numpy calls of ~1 us each before.)"""
    contact_outputs(x, fp, link_len, pt_link, pt_local, work, torque, rec)
    capacity = assemble_contact(rec, pt_link, fp, frame, base, normal_seg, markers)
    n_seg = joint_to_segment.shape[1]
    for f in range(N_F):
        for s in range(n_seg):
            a = 0.0
            v = 0.0
            m = 0.0
            for j in range(J_F):
                a += x[I_THETA + f * J_F + j] * joint_to_segment[j, s]
                v += x[I_OMEGA + f * J_F + j] * joint_to_segment[j, s]
                m += torque[f * J_F + j] * segment_to_joint[j, s]
            segment_angle[f, s] = a
            segment_velocity[f, s] = v
            segment_moment[f, s] = -m
    return capacity


@kernel_fn()
def near_contact(
    x: NDArray[np.float64],
    fp: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
) -> bool:
    """contact.GraspMechanics.near_contact: a contact point within the margin of the sphere
    (``work``: scratch at the mechanics' unit-vector and chain offsets)."""
    if fp[F_MOUNTED] < 0.5:
        return False
    n_pt = pt_link.shape[0]
    cz = fp[F_SEAT] + x[I_MECH]
    cen_re = fp[F_AX0_RE] + cz * fp[F_EZ_RE]
    cen_im = fp[F_AX0_IM] + cz * fp[F_EZ_IM]
    limit = fp[F_R] + fp[F_MARGIN]
    limit2 = limit * limit
    work[W_CH_RE] = 0.0
    work[W_CH_IM] = 0.0
    for f in range(N_F):
        ang = 0.0
        for j in range(J_F):
            ang += x[I_THETA + f * J_F + j]
            ui, ur = sin_cos(ang)
            work[W_U_RE + j] = ur
            work[W_U_IM + j] = ui
            work[W_CH_RE + j + 1] = work[W_CH_RE + j] + link_len[j] * ur
            work[W_CH_IM + j + 1] = work[W_CH_IM + j] + link_len[j] * ui
        for i in range(n_pt):
            lk = pt_link[i]
            a = pt_local[i]
            bb = pt_local[n_pt + i]
            ur = work[W_U_RE + lk]
            ui = work[W_U_IM + lk]
            qx = work[W_CH_RE + lk] + (ur * a - ui * bb) - cen_re
            qy = work[W_CH_IM + lk] + (ur * bb + ui * a) - cen_im
            if qx * qx + qy * qy < limit2:
                return True
    return False


@kernel_fn()
def apply_drive(drive: NDArray[np.float64], chamber: NDArray[np.float64]) -> None:
    """Per-chamber path of the drives (EGripperPlant.set_drives): the directional valve's area
    shared by the channel's chambers in series with the chamber inlet, from the hose (charge)
    or to atmosphere (vent). Writes ``chamber[:, 2]`` (area) and ``chamber[:, 3]`` (from hose)."""
    for c in range(N_CH):
        k = int(chamber[c, 4])
        charge = drive[k, D_CHARGE] > 0.5
        valve = (drive[k, D_ACH] if charge else drive[k, D_AEX]) / chamber[c, 6]
        inlet = chamber[c, 5]
        if valve > 1e-150:  # (1 / valve**2 overflows below; numpy's model: the same value)
            chamber[c, 2] = 1.0 / math.sqrt(1.0 / valve**2 + 1.0 / inlet**2)
        else:
            chamber[c, 2] = 0.0
        chamber[c, 3] = 1.0 if charge else 0.0


@kernel_fn()
def integrate(
    x: NDArray[np.float64],
    dt: float,
    fp: NDArray[np.float64],
    drive: NDArray[np.float64],
    ports: NDArray[np.float64],
    chamber: NDArray[np.float64],
    joint: NDArray[np.float64],
    joint_chamber: NDArray[np.int64],
    quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    tab: NDArray[np.float64],
    joint_type: NDArray[np.int64],
) -> int:
    """Advance ``x`` in place by ``dt`` with fixed RK4 substeps, cut as
    ``integrators.substeps(dt, h, start_substeps)`` (the first substep in ``fp[F_START_SPLIT]``
    equal parts, the last one shortened), substep ``h`` chosen from the state at the start.
    Returns the number of RK4 steps taken."""
    n = x.shape[0]
    if fp[F_MODE_PORTS] < 0.5:
        apply_drive(drive, chamber)
    h = fp[F_H_FREE]
    if fp[F_H_CONTACT] < h and near_contact(x, fp, link_len, pt_link, pt_local, work):
        h = fp[F_H_CONTACT]
    # integrators.substeps(dt, h, start_substeps): the first substep in equal parts, the rest
    n_head, h_head, n_rest, last = split_plan(dt, h, int(fp[F_START_SPLIT]))
    steps = n_head + n_rest
    k1 = work[W_RK : W_RK + n]  # the stages in the scratch array (no allocation)
    k2 = work[W_RK + n : W_RK + 2 * n]
    k3 = work[W_RK + 2 * n : W_RK + 3 * n]
    k4 = work[W_RK + 3 * n : W_RK + 4 * n]
    y = work[W_RK + 4 * n : W_RK + 5 * n]
    etd = fp[F_HOSE_ETD] > 0.5 and fp[F_MODE_PORTS] < 0.5
    ih = n - N_HOSE  # the hoses are the last states: RK4 updates the rest, ETDRK4 them
    n_rk4 = ih if etd else n
    for s in range(steps):
        if s < n_head:
            hs = h_head
        else:
            hs = last if s == steps - 1 else h
        rhs(x, k1, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        half = 0.5 * hs
        for i in range(n):
            y[i] = x[i] + half * k1[i]
        if etd:
            hose_stiffness(x, fp, drive, chamber, work, E_RATE)
            for k in range(N_HOSE):
                e_half, e_full, q, f1, f2, f3 = etd_weights(work[E_RATE + k] * hs)
                work[E_HALF + k] = e_half
                work[E_FULL + k] = e_full
                work[E_Q + k] = q
                work[E_F1 + k] = f1
                work[E_F2 + k] = f2
                work[E_F3 + k] = f3
                work[E_NU + k] = k1[ih + k] - work[E_RATE + k] * x[ih + k]
                y[ih + k] = e_half * x[ih + k] + hs * q * work[E_NU + k]  # stage a
                work[E_A + k] = y[ih + k]
        rhs(y, k2, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        for i in range(n):
            y[i] = x[i] + half * k2[i]
        if etd:
            for k in range(N_HOSE):
                work[E_NA + k] = k2[ih + k] - work[E_RATE + k] * work[E_A + k]
                # stage b
                y[ih + k] = work[E_HALF + k] * x[ih + k] + hs * work[E_Q + k] * work[E_NA + k]
        rhs(y, k3, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        if etd:
            for k in range(N_HOSE):
                work[E_NB + k] = k3[ih + k] - work[E_RATE + k] * y[ih + k]  # (y: stage b)
        for i in range(n):
            y[i] = x[i] + hs * k3[i]
        if etd:
            for k in range(N_HOSE):
                y[ih + k] = work[E_HALF + k] * work[E_A + k] + hs * work[E_Q + k] * (
                    2.0 * work[E_NB + k] - work[E_NU + k]
                )  # stage c
        rhs(y, k4, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        if etd:
            for k in range(N_HOSE):
                n_c = k4[ih + k] - work[E_RATE + k] * y[ih + k]
                x[ih + k] = work[E_FULL + k] * x[ih + k] + hs * (
                    work[E_F1 + k] * work[E_NU + k]
                    + work[E_F2 + k] * (work[E_NA + k] + work[E_NB + k])
                    + work[E_F3 + k] * n_c
                )
        sixth = hs / 6.0
        for i in range(n_rk4):
            x[i] = x[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return steps


@kernel_fn()
def all_finite(x: NDArray[np.float64]) -> bool:
    """Whether every entry of ``x`` is finite (``np.all(np.isfinite(x))`` without its two
    temporary arrays: ~0.4 us instead of ~5 us per plant step)."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    return True


@kernel_fn()
def integrate_schedule(
    x: NDArray[np.float64],
    dts: NDArray[np.float64],
    fp: NDArray[np.float64],
    drives: NDArray[np.float64],
    mounted: NDArray[np.float64],
    ports: NDArray[np.float64],
    chamber: NDArray[np.float64],
    joint: NDArray[np.float64],
    joint_chamber: NDArray[np.int64],
    quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    tab: NDArray[np.float64],
    joint_type: NDArray[np.int64],
    theta_out: NDArray[np.float64],
) -> int:
    """Open loop: step k uses ``drives[k]`` (4, 11) and ``mounted[k]`` over ``dts[k]`` [s] and
    stores the joint angles in ``theta_out[k]`` (45,). The benchmark's replay (perf/plant.py)."""
    total = 0
    for k in range(drives.shape[0]):
        fp[F_MOUNTED] = mounted[k]
        total += integrate(x, dts[k], fp, drives[k], ports, chamber, joint, joint_chamber, quad_yl,
                           quad_wy, link_len, pt_link, pt_local, work, tab,
                           joint_type)  # fmt: skip
        for i in range(N_J):
            theta_out[k, i] = x[I_THETA + i]
    return total


@kernel_fn()
def integrate_batch(
    xs: NDArray[np.float64],
    dt: float,
    fp: NDArray[np.float64],
    drives: NDArray[np.float64],
    ports: NDArray[np.float64],
    chamber: NDArray[np.float64],
    joint: NDArray[np.float64],
    joint_chamber: NDArray[np.int64],
    quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
    link_len: NDArray[np.float64],
    pt_link: NDArray[np.int64],
    pt_local: NDArray[np.float64],
    work: NDArray[np.float64],
    tab: NDArray[np.float64],
    joint_type: NDArray[np.int64],
) -> int:
    """:func:`integrate` for N grippers: ``xs`` (N, n) states, ``drives`` (N, 4, 11). Each
    gripper chooses its own substep. Returns the total number of RK4 steps."""
    total = 0
    for g in range(xs.shape[0]):
        total += integrate(xs[g], dt, fp, drives[g], ports, chamber, joint, joint_chamber,
                           quad_yl, quad_wy, link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
    return total


def chamber_array(plant) -> NDArray[np.float64]:  # noqa: ANN001 (EGripperPlant)
    """The kernel's (10, 8) per-chamber array of a plant (see :func:`rhs`), its path columns
    and leak not filled (:func:`apply_drive`, :meth:`KernelModel.refresh`)."""
    from soft_gripper_ros.models.egripper import CHAMBER_CHANNEL_INDEX, CHANNEL_MEMBERS

    chamber = np.zeros((N_CH, 8))
    chamber[:, 0] = plant._volume_fixed_m3
    chamber[:, 1] = plant._dvdtheta_m3
    chamber[:, 4] = CHAMBER_CHANNEL_INDEX
    chamber[:, 5] = plant._inlet_area_m2
    chamber[:, 6] = CHANNEL_MEMBERS[CHAMBER_CHANNEL_INDEX]
    return chamber


def hose_rates_of(plant, x: NDArray[np.float64]) -> NDArray[np.float64]:  # noqa: ANN001
    """:func:`hose_stiffness` of a plant in drive mode at ``x`` (any mechanics model: the numpy
    reference path's ETDRK4 rates), shape (4,)."""
    fp = np.zeros(N_FP)
    fp[F_KRT] = plant._krt
    fp[F_LAM_RATIO] = plant._laminar_ratio
    fp[F_PHI_LAM] = plant._phi_laminar
    chamber = chamber_array(plant)
    apply_drive(plant._drive_matrix, chamber)
    rate = np.empty(N_HOSE)
    hose_stiffness(x, fp, plant._drive_matrix, chamber, rate, 0)
    return rate


@dataclass
class KernelModel:
    """The plant's constants in the kernel's layout (see the module doc).

    Build with :meth:`from_plant`; ``chamber`` and ``ports`` are refreshed by the plant when its
    drives or ports change (:meth:`EGripperPlant.set_drives`).
    """

    fp: NDArray[np.float64]
    chamber: NDArray[np.float64]
    joint: NDArray[np.float64]
    joint_chamber: NDArray[np.int64]
    quad_yl: NDArray[np.float64]
    quad_wy: NDArray[np.float64]
    link_len: NDArray[np.float64]
    pt_link: NDArray[np.int64]
    pt_local: NDArray[np.float64]
    ports: NDArray[np.float64]
    work: NDArray[np.float64]
    tab: NDArray[np.float64]
    joint_type: NDArray[np.int64]

    @classmethod
    def from_plant(cls, plant) -> KernelModel:  # noqa: ANN001 (EGripperPlant, import cycle)
        """Pack an :class:`~soft_gripper_ros.models.egripper.EGripperPlant` (with the default
        ``contact.GraspMechanics``)."""
        from soft_gripper_ros.models.egripper import JOINT_CHAMBER

        mech = plant._mechanics
        mp = mech.params
        params = plant.params
        quad = plant._quadrature
        fp = np.zeros(N_FP)
        fp[F_KRT] = plant._krt
        fp[F_LAM_RATIO] = plant._laminar_ratio
        fp[F_PHI_LAM] = plant._phi_laminar
        fp[F_PISTON] = plant._piston_area_m2
        fp[F_C10] = quad.material.c10_pa
        fp[F_C20] = quad.material.c20_pa
        fp[F_C30] = quad.material.c30_pa
        fp[F_PAPER] = 1.0 if quad._paper else 0.0
        fp[F_LAM_FLOOR] = quad._lam_floor
        fp[F_MOUNTED] = 1.0 if mech.object_mounted else 0.0
        fp[F_R] = mp.sphere_radius_m
        fp[F_SEAT] = mech.seat_height_m
        fp[F_EZ_RE] = mech._ez.real
        fp[F_EZ_IM] = mech._ez.imag
        fp[F_AX0_RE] = mech._axis0.real
        fp[F_AX0_IM] = mech._axis0.imag
        fp[F_K] = mp.contact_stiffness_n_m
        fp[F_CHC] = mp.contact_damping_s_m
        fp[F_CAP] = mp.damping_cap_n_s_m
        fp[F_PALM_K] = mp.palm_stiffness_n_m
        fp[F_PALM_C] = mp.palm_damping_n_s_m
        fp[F_MU_S] = mp.mu_static
        fp[F_MU_K] = mp.mu_kinetic
        fp[F_VS] = mp.stribeck_velocity_m_s
        fp[F_STICK] = mp.stick_displacement_m
        fp[F_BA] = mp.breakaway_ratio
        fp[F_FD] = mp.friction_damping_s_m
        fp[F_RELAX] = mp.bristle_relax_time_s
        fp[F_RIG_RELEASE] = mp.rig_release_force_n
        fp[F_RIG_DAMP] = mp.rig_damping_n_s_m
        fp[F_RELEASE_SLIP] = mp.release_slip_m
        fp[F_RESEAT_V] = mp.reseat_speed_m_s
        fp[F_SEAT_TOL] = mp.seat_tolerance_m
        fp[F_RIG_TAU] = mp.rig_time_constant_s
        fp[F_LATCH_TAU] = mp.latch_time_constant_s
        fp[F_WEIGHT] = mech._weight_n
        fp[F_MASS] = mech.sphere_mass_kg
        fp[F_H_FREE] = params.substep_s
        fine = params.contact_substep_s
        fp[F_H_CONTACT] = params.substep_s if fine is None else fine
        fp[F_MARGIN] = params.contact_margin_m
        fp[F_HOSE_ETD] = 1.0 if params.hose_exponential else 0.0
        fp[F_START_SPLIT] = float(params.start_substeps)
        chamber = chamber_array(plant)
        joint = np.stack([plant._inertia, plant._damping, plant._joint_first_moment_m3], axis=1)
        local = mech._local_pt
        if local.shape[0] > MAX_POINTS:
            raise ValueError(
                f"{local.shape[0]} contact points per finger: the compiled plant holds at most "
                f"{MAX_POINTS} (egripper_kernel.MAX_POINTS)"
            )
        model = cls(
            fp=fp,
            chamber=chamber,
            joint=np.ascontiguousarray(joint),
            joint_chamber=np.asarray(JOINT_CHAMBER, dtype=np.int64),
            quad_yl=np.ascontiguousarray(quad._y_over_l),
            quad_wy=np.ascontiguousarray(quad._wy),
            link_len=np.ascontiguousarray(mech._len, dtype=np.float64),
            pt_link=np.asarray(mech._pt_link, dtype=np.int64),
            pt_local=np.concatenate([local.real, local.imag]),
            ports=np.zeros((N_CH, 4)),
            work=np.zeros(work_size(N_F * local.shape[0])),
            tab=np.zeros((1, 1, 1)),
            joint_type=np.zeros(N_J, dtype=np.int64),
        )
        model._build_table(plant)
        model.refresh(plant)
        return model

    def _build_table(self, plant) -> None:  # noqa: ANN001
        """Piecewise Chebyshev table of the resistance moment M_theta(theta) per segment type,
        from the plant's own wall quadrature (001 Eq. (10)-(12)); degree TABLE_DEGREE on pieces
        of TABLE_PIECE_RAD from where the most compressed fibre has TABLE_MIN_STRETCH to
        TABLE_HIGH_RAD. M_theta is analytic there (its nearest singularity, lambda = 0, lies
        at twice the distance of the table's start from 0), so the pieces converge
        geometrically: |table - quadrature| <= ~1e-15 of the moment's scale (tested)."""
        from soft_gripper_ros.models.egripper import JOINT_CHAMBER, N_SEGMENTS

        quad = plant._quadrature
        types = (JOINT_CHAMBER % N_SEGMENTS).astype(np.int64)  # segment column of each joint
        first = [int(np.argmax(types == s)) for s in range(N_SEGMENTS)]
        yl_max = float(quad._y_over_l.max())
        lo = -(1.0 - TABLE_MIN_STRETCH) / yl_max
        width = TABLE_PIECE_RAD
        n_pieces = int(math.ceil((TABLE_HIGH_RAD - lo) / width))
        deg = TABLE_DEGREE
        nodes = np.cos(np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1))  # Chebyshev points
        tab = np.zeros((N_SEGMENTS, n_pieces, deg + 1))
        k = np.arange(deg + 1)
        basis = np.cos(np.outer(k, np.pi * (np.arange(deg + 1) + 0.5) / (deg + 1)))
        for s in range(N_SEGMENTS):
            i = first[s]
            for piece in range(n_pieces):
                a = lo + piece * width
                theta = a + 0.5 * width * (nodes + 1.0)
                m = _quadrature_moment(quad._y_over_l[i], quad._wy[i], theta, quad)
                coef = (2.0 / (deg + 1)) * basis @ m
                coef[0] *= 0.5
                tab[s, piece] = coef
        self.tab = tab
        self.joint_type = types
        self.fp[F_TAB_LO] = lo
        self.fp[F_TAB_W] = width
        self.fp[F_TAB_N] = n_pieces

    def refresh(self, plant) -> None:  # noqa: ANN001
        """Copy the plant's current valve state (drives or ports), leaks and rig set-up."""
        self.fp[F_MOUNTED] = 1.0 if plant._mechanics.object_mounted else 0.0
        self.chamber[:, 7] = plant._leak_area_m2
        if plant._mode == "ports":
            self.fp[F_MODE_PORTS] = 1.0
            self.ports[:, 0] = plant._port_high[:N_CH]
            self.ports[:, 1] = plant._port_area[:N_CH]
            self.ports[:, 2] = plant._port_high[N_CH:]
            self.ports[:, 3] = plant._port_area[N_CH:]
        else:
            self.fp[F_MODE_PORTS] = 0.0
            # the chamber paths from the held drives, as integrate() derives them
            apply_drive(plant._drive_matrix, self.chamber)

    def args(self) -> tuple:
        """Arguments after ``(x, dt|out, fp, drive)`` of the kernels."""
        return (
            self.ports,
            self.chamber,
            self.joint,
            self.joint_chamber,
            self.quad_yl,
            self.quad_wy,
            self.link_len,
            self.pt_link,
            self.pt_local,
            self.work,
            self.tab,
            self.joint_type,
        )


def _quadrature_moment(yl, wy, theta, quad) -> NDArray[np.float64]:  # noqa: ANN001
    """M_theta at several angles of one joint with its quadrature row (numpy, long double free)."""
    from soft_gripper_ros.models.yeoh import nominal_stress_from_coefficients

    m = quad.material
    lam = np.maximum(1.0 + yl[None, :] * theta[:, None], quad._lam_floor)
    stress = nominal_stress_from_coefficients(lam, m.c10_pa, m.c20_pa, m.c30_pa, quad._paper)
    return stress @ wy


__all__ = [
    "KernelModel",
    "apply_drive",
    "integrate",
    "integrate_batch",
    "integrate_schedule",
    "near_contact",
    "rhs",
]
