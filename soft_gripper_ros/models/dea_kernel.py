"""Compiled (numba) RK4 step of the 3-finger DEA gripper plant.

The same model, in the same floating-point operation order, as the plain-Python reference
:meth:`soft_gripper_ros.models.dea_plant.DEAGripperPlant.derivatives` (with
:meth:`soft_gripper_ros.models.dea.SectionModel.generalized_forces_scalar`) and
:meth:`~soft_gripper_ros.models.dea_plant.DEAGripperPlant.step_reference`:
000_8ebb97c6a9db4847.txt ("000") Eq. (5) (axial and bending inertia), Eq. (4) (Ogden stress,
Table 1), Eq. (7) (viscous branch), Eq. (8)-(9) (two-fibre kinematics), the section balance and
the breakdown criterion of :mod:`soft_gripper_ros.models.dea` (``BreakdownParams``). Layout of
the 18 states: the :mod:`~soft_gripper_ros.models.dea_plant` module doc (finger-major,
[s, theta, ds/dt, dtheta/dt, zeta_a, zeta_b]).

:func:`advance` does one ``plant.step(dt)`` in one compiled call: ``dt`` split exactly as
:func:`soft_gripper_ros.models.integrators.substeps` (full substeps, the last one shortened or
absorbing the round-off), classical RK4 per substep with the held voltages (0 V on a broken
finger), then the breakdown check of every finger (field U / t of the electroded half against
E_b(t)), latched with its time; a non-finite state stops it with a flag (the plant raises).

Bit-identical to the Python path (tested, ``test/test_dea_kernel.py``): the expressions keep the
reference's association, no fastmath, no FMA contraction (numba's default), ``a ** b`` of Python
floats is libm ``pow`` here too (``math.pow``). Two details matter:

* Python computes ``v ** 2`` as ``pow(v, 2.0)``, which differs from ``v * v`` in ~1e-3 of the
  cases (glibc pow is not correctly rounded); LLVM rewrites ``pow(v, 2.0)`` with a constant 2.0
  into ``v * v``, so the kernel reads the exponent 2.0 from ``fp[F_TWO]`` (not a compile-time
  constant) and keeps the ``pow`` call.
* The reference's breakdown strength uses numpy's ``array ** exponent``: numpy computes it as a
  copy / square / sqrt / reciprocal / ones for the exponents 1, 2, 0.5, -1, 0 and with its own
  SIMD ``pow`` otherwise. :func:`_numpy_scalar_power` follows the first five exactly (the
  configured exponent is 1); for another exponent libm ``pow`` can differ from numpy's by 1 ulp,
  which changes a breakdown only if field and strength are within 1 ulp of each other.

Compiled with ``error_model="numpy"``: a division by zero or an overflow gives inf/nan, which
:func:`advance` reports as a non-finite state (the plant raises ModelError). The Python-float
reference raises ZeroDivisionError / OverflowError in such diverged states instead; wherever it
returns finite numbers the two paths agree bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from soft_gripper_ros.models.compiled_steps import kernel_fn, substep_plan

if TYPE_CHECKING:  # pragma: no cover
    from soft_gripper_ros.models.dea_plant import DEAGripperPlant

N_FINGERS = 3
STATES_PER_FINGER = 6
N_STATES = N_FINGERS * STATES_PER_FINGER

# ---- indices into the scalar vector fp
F_L1S = 0  # L1s, section reference length [m]
F_YC = 1  # y_c, fibre offset [m]
F_AREA = 2  # n t0 L2 / 2 [m^2]
F_EPS = 3  # eps_r eps_0 [F/m]
F_T0 = 4  # t0 [m]
F_LAM2 = 5  # lambda_2 = lambda_p [-]
F_MU_B = 6  # mu_B of the Eq. (7) branch [Pa]
F_KS = 7  # K_s [N/m]
F_S0 = 8  # s0 [m]
F_KT = 9  # B / L_e [N m/rad]
F_WRINKLE = 10  # 1: tension-field (no compression), 0: solid
F_M_AX = 11  # m_ax [kg] (000 Eq. (5))
F_J = 12  # J [kg m^2]
F_C_S = 13  # c_s [N s/m]
F_C_T = 14  # c_theta [N m s/rad]
F_RATE = 15  # mu_B / (3 eta) [1/s] (000 Eq. (7))
F_E_REF = 16  # E_ref [V/m]
F_T_REF = 17  # t_ref [m]
F_BETA = 18  # breakdown exponent [-]
F_LAYER_FACTOR = 19  # multilayer_factor ** (layers - 1) [-]
F_SUBSTEP = 20  # nominal RK4 substep [s]
F_TWO = 21  # 2.0, the exponent of (l / zeta) ** 2 (read at run time: see the module doc)
N_FP = 22

# ---- columns of the Ogden table (one row per term)
O_MU = 0  # mu_i [Pa]
O_A_M1 = 1  # alpha_i - 1
O_MA_M1 = 2  # -alpha_i - 1
O_C = 3  # lambda_2 ** -alpha_i
N_O = 4

STATUS_OK = 0
STATUS_NON_FINITE = 1


@kernel_fn()
def section_forces(
    s: float,
    th: float,
    u: float,
    za: float,
    zb: float,
    fp: NDArray[np.float64],
    ogden: NDArray[np.float64],
) -> tuple[float, float, float, float]:
    """(Q_s [N], Q_theta [N m], (lambda_1a / zeta_a)^2, (lambda_1b / zeta_b)^2) of one finger,
    viscous branch included: ``SectionModel.generalized_forces_scalar`` (000 Eq. (4), (7)-(9),
    Maxwell stress, section balance), same operation order. The squared elastic stretches are
    the values ``DEAGripperPlant.derivatives`` recomputes from the returned lambda_1a, lambda_1b
    (the same expression, so the same bits): returned so :func:`rhs` need not call pow again."""
    yc = fp[F_YC]
    l1s = fp[F_L1S]
    la = (s - yc * th) / l1s
    lb = (s + yc * th) / l1s
    la_c = la if la > 1e-3 else 1e-3
    lb_c = lb if lb > 1e-3 else 1e-3
    sa = 0.0
    sb = 0.0
    for i in range(ogden.shape[0]):
        mu = ogden[i, O_MU]
        a_m1 = ogden[i, O_A_M1]
        ma_m1 = ogden[i, O_MA_M1]
        c = ogden[i, O_C]
        sa += mu * (math.pow(la_c, a_m1) - c * math.pow(la_c, ma_m1))
        sb += mu * (math.pow(lb_c, a_m1) - c * math.pow(lb_c, ma_m1))
    two = fp[F_TWO]
    ea = math.pow(la / za, two)  # also the (lambda / zeta)^2 of the Eq. (7) rate (rhs)
    eb = math.pow(lb / zb, two)
    mu_b = fp[F_MU_B]
    if mu_b > 0.0:
        sa += mu_b * (ea - 1.0 / ea) / la
        sb += mu_b * (eb - 1.0 / eb) / lb
    e0 = u / fp[F_T0]
    lam2 = fp[F_LAM2]
    sb -= fp[F_EPS] * e0 * e0 * lb * lam2 * lam2
    area = fp[F_AREA]
    fa = area * sa
    fb = area * sb
    if fp[F_WRINKLE] > 0.5:
        fa = fa if fa > 0.0 else 0.0
        fb = fb if fb > 0.0 else 0.0
    q_s = fp[F_KS] * (fp[F_S0] - s) - fa - fb
    q_t = -fp[F_KT] * th - yc * (fb - fa)
    return q_s, q_t, ea, eb


@kernel_fn()
def rhs(
    x: NDArray[np.float64],
    u: NDArray[np.float64],
    out: NDArray[np.float64],
    fp: NDArray[np.float64],
    ogden: NDArray[np.float64],
) -> None:
    """dx/dt of the 18 states into ``out`` at finger voltages ``u`` (3,) [V]:
    ``DEAGripperPlant.derivatives`` (000 Eq. (5), (7)), same operation order."""
    m_ax = fp[F_M_AX]
    inertia = fp[F_J]
    c_s = fp[F_C_S]
    c_t = fp[F_C_T]
    rate = fp[F_RATE]
    for i in range(N_FINGERS):
        k = i * STATES_PER_FINGER
        s = x[k]
        th = x[k + 1]
        vs = x[k + 2]
        vt = x[k + 3]
        za = x[k + 4]
        zb = x[k + 5]
        q_s, q_t, ea, eb = section_forces(s, th, u[i], za, zb, fp, ogden)
        out[k] = vs
        out[k + 1] = vt
        out[k + 2] = (q_s - c_s * vs) / m_ax
        out[k + 3] = (q_t - c_t * vt) / inertia
        out[k + 4] = za * rate * (2.0 * ea - 1.0 - 1.0 / ea)  # Eq. (7)
        out[k + 5] = zb * rate * (2.0 * eb - 1.0 - 1.0 / eb)


@kernel_fn()
def _numpy_scalar_power(base: float, exponent: float) -> float:
    """``numpy.asarray(base) ** exponent`` as numpy computes it for an array and a Python float
    (its fast paths for 1, 2, 0.5, -1, 0; libm pow otherwise, see the module doc)."""
    if exponent == 1.0:
        return base
    if exponent == 2.0:
        return base * base
    if exponent == 0.5:
        return math.sqrt(base)
    if exponent == -1.0:
        return 1.0 / base
    if exponent == 0.0:
        return 1.0
    return math.pow(base, exponent)


@kernel_fn()
def breakdown_margin_ok(s: float, th: float, u: float, fp: NDArray[np.float64]) -> bool:
    """True if the field U / t of the electroded half is below E_b(t)
    (``SectionModel.field_v_m`` / ``breakdown_strength_v_m``, ``BreakdownParams.strength_v_m``:
    E_b = E_ref (t / t_ref)^beta f_n^(n - 1), t = t0 / (lambda_1b lambda_2))."""
    lb = (s + fp[F_YC] * th) / fp[F_L1S]
    t = fp[F_T0] / (lb * fp[F_LAM2])
    field = abs(u) / t
    strength = fp[F_E_REF] * _numpy_scalar_power(t / fp[F_T_REF], fp[F_BETA]) * fp[F_LAYER_FACTOR]
    return not (field >= strength)


@kernel_fn()
def advance(
    x: NDArray[np.float64],
    t: float,
    dt: float,
    u_held: NDArray[np.float64],
    broken: NDArray[np.bool_],
    breakdown_time: NDArray[np.float64],
    fp: NDArray[np.float64],
    ogden: NDArray[np.float64],
    work: NDArray[np.float64],
) -> tuple[int, float]:
    """Advance ``x`` (18,) in place from plant time ``t`` by ``dt`` >= 0 [s] (module doc).

    :param u_held: held finger voltages [V] (3,); a broken finger gets 0 V.
    :param broken: latched breakdown flags (3,), updated in place after every substep.
    :param breakdown_time: breakdown times [s] (3,), set where a finger breaks down.
    :param work: scratch, shape (6, 18).
    :returns: (STATUS_OK, new time) or (STATUS_NON_FINITE, time of the failed substep); on
        failure ``x`` holds the non-finite state (the caller keeps its own copy).
    """
    h = fp[F_SUBSTEP]
    if dt == 0.0:
        return STATUS_OK, t
    steps, last = substep_plan(dt, h)
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    y = work[4]
    u = work[5, :N_FINGERS]
    for step in range(steps):
        hs = last if step == steps - 1 else h
        for i in range(N_FINGERS):
            u[i] = 0.0 if broken[i] else u_held[i]
        rhs(x, u, k1, fp, ogden)
        half = 0.5 * hs
        for j in range(N_STATES):
            y[j] = x[j] + half * k1[j]
        rhs(y, u, k2, fp, ogden)
        for j in range(N_STATES):
            y[j] = x[j] + half * k2[j]
        rhs(y, u, k3, fp, ogden)
        for j in range(N_STATES):
            y[j] = x[j] + hs * k3[j]
        rhs(y, u, k4, fp, ogden)
        sixth = hs / 6.0
        finite = True
        for j in range(N_STATES):
            x[j] = x[j] + sixth * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
            if not math.isfinite(x[j]):
                finite = False
        t += hs
        if not finite:
            return STATUS_NON_FINITE, t
        for i in range(N_FINGERS):
            k = i * STATES_PER_FINGER
            if not broken[i] and u[i] > 0.0 and not breakdown_margin_ok(x[k], x[k + 1], u[i], fp):
                broken[i] = True
                breakdown_time[i] = t
    return STATUS_OK, t


@dataclass
class DEAKernelModel:
    """A plant's constants in the kernel's layout: ``fp`` (scalars by the ``F_*`` indices),
    ``ogden`` (terms x ``O_*`` columns), ``work`` (scratch). Build with :meth:`from_plant`."""

    fp: NDArray[np.float64]
    ogden: NDArray[np.float64]
    work: NDArray[np.float64]

    @classmethod
    def from_plant(cls, plant: DEAGripperPlant) -> DEAKernelModel:
        """Pack the constants the reference path uses (the same float values, not re-derived)."""
        sec = plant.section
        fpar = plant.params.finger
        bd = fpar.breakdown
        fp = np.zeros(N_FP)
        fp[F_L1S] = sec._l1s
        fp[F_YC] = sec._yc
        fp[F_AREA] = sec._area
        fp[F_EPS] = sec._eps
        fp[F_T0] = sec._t0
        fp[F_LAM2] = sec._lam2
        fp[F_MU_B] = sec._mu_b
        fp[F_KS] = sec._ks
        fp[F_S0] = sec._s0
        fp[F_KT] = sec._kt
        fp[F_WRINKLE] = 1.0 if sec._wrinkle else 0.0
        fp[F_M_AX] = plant.inertia.axial_mass_kg
        fp[F_J] = plant.inertia.bending_inertia_kg_m2
        fp[F_C_S] = plant.axial_damping_n_s_m
        fp[F_C_T] = plant.bending_damping_nm_s
        fp[F_RATE] = plant._visc_rate
        fp[F_E_REF] = bd.strength_ref_v_m
        fp[F_T_REF] = bd.thickness_ref_m
        fp[F_BETA] = bd.exponent
        fp[F_LAYER_FACTOR] = bd.multilayer_factor ** (fpar.membrane.layers - 1)
        fp[F_SUBSTEP] = plant.params.substep_s
        fp[F_TWO] = 2.0
        ogden = np.array(
            [[mu, a - 1.0, -a - 1.0, c] for mu, a, c in sec._terms], dtype=np.float64
        ).reshape(-1, N_O)
        return cls(fp=fp, ogden=ogden, work=np.zeros((6, N_STATES)))


__all__ = [
    "DEAKernelModel",
    "STATUS_NON_FINITE",
    "STATUS_OK",
    "advance",
    "breakdown_margin_ok",
    "rhs",
    "section_forces",
]
