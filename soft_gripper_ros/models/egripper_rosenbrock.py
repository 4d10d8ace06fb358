"""An adaptive Rosenbrock integrator (RODAS3) for the compiled E-Gripper plant, on the analytic
Jacobian of :mod:`egripper_jacobian` and a linear solver that uses its block structure.

Why: docs/PERFORMANCE.md ("The plant"): classical RK4 (the kernel's integrator) is bound by the
contact modes' stability to 1 ms steps, four evaluations each; ``bench/plant_limits.py
--rosenbrock`` measured that RODAS3 with the Jacobian of each step's state meets the 1e-3 rad
bound at ~150 accepted steps per simulated second. This module is that method, compiled, so the
design can be measured on the model (``bench/plant_limits.py --rodas3``). The outcome: 2x RK4
with the fingers free and ~1.7x in the grasp, but no faster at the bound through the load test,
where the bristles' stick-slip switching needs 250-470 steps per second; RK4 stays the plant's
integrator and nothing in the plant imports this module.

The method (Sandu, Verwer, Blom, Spee, Carmichael and Potra 1997, "Benchmarking stiff ODE
solvers for atmospheric chemistry problems II: Rosenbrock solvers", RODAS3: four stages, order
3, stiffly accurate, embedded order 2), in the transformed form of Hairer and Wanner (1996,
IV.7) with the step's Jacobian J and g = h gamma::

    (I - g J) U_i = g f(y + sum_j a_ij U_j) + gamma sum_j c_ij U_j,  y_new = y + 2 U_1 + U_3 + U_4

and the error estimate U_4. a_21 = 0, so the second stage's evaluation is the first's: three
evaluations per step, and a rejected step reuses f(y) and J.

The linear solver (:func:`factor`, :func:`solve`): with the state layout of
:mod:`egripper_kernel`, M = I - g J has the angle rows u_theta - g u_omega = b_theta and a
diagonal bristle block, and each finger touches the others only through the 14 pressures and
the rig. Per finger, the angles and bristles are eliminated (exactly) into a 15 x 15 system in
the joint rates S = I - g^2 A - g B - g^2 C G (g D + E), G = (I - g F)^-1, which is LU-factored;
the pressures and the rig (17 unknowns) then form a dense border system whose matrix is built
from S^-1 of the couplings. ``test_plant_rosenbrock.py`` checks the solve against a dense one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from soft_gripper_ros.models.egripper_jacobian import jacobian
from soft_gripper_ros.models.egripper_kernel import (
    F_MODE_PORTS,
    F_MOUNTED,
    I_MECH,
    I_OMEGA,
    I_THETA,
    J_F,
    N_CH,
    N_F,
    N_HOSE,
    N_J,
    apply_drive,
    rhs,
)

N_B = N_CH + N_HOSE + 3
"""Border unknowns: 10 chambers, 4 hoses, the rig (slip, slip rate, latch)."""

GAMMA = 0.5
A31 = 2.0
A43 = 1.0
C21 = 4.0
C31 = 1.0
C32 = -1.0
C41 = 1.0
C42 = -1.0
C43 = -8.0 / 3.0
SAFETY = 0.9
GROW = 4.0


@njit(cache=True, error_model="numpy")
def _lu(a: NDArray[np.float64], piv: NDArray[np.int64]) -> None:
    """In-place LU with partial pivoting of the square ``a`` (rows swapped, ``piv`` the order)."""
    n = a.shape[0]
    for i in range(n):
        piv[i] = i
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            v = abs(a[i, k])
            if v > big:
                big = v
                p = i
        if p != k:
            for j in range(n):
                t = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = t
            t2 = piv[k]
            piv[k] = piv[p]
            piv[p] = t2
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            lik = a[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]


@njit(cache=True, error_model="numpy")
def _lu_solve(a: NDArray[np.float64], piv: NDArray[np.int64], b: NDArray[np.float64],
              out: NDArray[np.float64]) -> None:  # fmt: skip
    n = a.shape[0]
    for i in range(n):
        acc = b[piv[i]]
        for j in range(i):
            acc -= a[i, j] * out[j]
        out[i] = acc
    for i in range(n - 1, -1, -1):
        acc = out[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * out[j]
        out[i] = acc / a[i, i]


@njit(cache=True, error_model="numpy")
def factor(
    jac: NDArray[np.float64],
    off: NDArray[np.int64],
    g: float,
    n: int,
    n_pt: int,
    joint_chamber: NDArray[np.int64],
    gd: NDArray[np.float64],
    s: NDArray[np.float64],
    spiv: NDArray[np.int64],
    x_f: NDArray[np.float64],
    q_f: NDArray[np.float64],
    bm: NDArray[np.float64],
    bpiv: NDArray[np.int64],
    pcoef: NDArray[np.float64],
    active: NDArray[np.int64],
    rig_rows: NDArray[np.int64],
    tmp: NDArray[np.float64],
) -> None:
    """Factor M = I - g J (module doc) into ``gd`` (bristle G), ``s`` (3, 15, 15) and ``spiv``,
    ``x_f`` (3, 15, 17) = S^-1 of the couplings, ``q_f`` (3, 3, 15) the rig rows' weights on the
    rates, ``bm`` (17, 17) and ``bpiv`` the border system, ``pcoef`` (9,), ``active`` (3, n_pt)
    1 where a bristle couples to its finger (contact)."""
    oA, oB, oC, oD, oE, oF = off[0], off[1], off[2], off[3], off[4], off[5]
    oWR, oZR, oWP, oP, oPTH, oPW, oR = off[6], off[7], off[8], off[9], off[10], off[11], off[12]
    npr = N_CH + N_HOSE
    g2 = g * g
    b0 = I_MECH + 3
    for i in range(N_F * n_pt):
        gd[i] = 1.0 / (1.0 - g * jac[oF + i])
    for r in range(N_B):
        for c in range(N_B):
            bm[r, c] = 0.0
    for r in range(npr):
        for c in range(npr):
            bm[r, c] = (1.0 if r == c else 0.0) - g * jac[oP + r * npr + c]
    for r in range(3):
        for c in range(3):
            bm[npr + r, npr + c] = (1.0 if r == c else 0.0) - g * jac[oR + r * n + I_MECH + c]
        for c in range(N_CH):
            bm[npr + r, c] -= g * jac[oR + r * n + c]
        for c in range(N_HOSE):
            bm[npr + r, N_CH + c] -= g * jac[oR + r * n + I_MECH + 3 + N_F * n_pt + c]
    for c in range(9):
        pcoef[c] = g2 * jac[oPTH + c] + g * jac[oPW + c]
    for f in range(N_F):
        # which bristles couple (a nonzero column of C or row of D / E)
        for i in range(n_pt):
            on = 0
            for j in range(J_F):
                if (
                    jac[oC + (f * J_F + j) * n_pt + i] != 0.0
                    or jac[oD + (f * n_pt + i) * J_F + j] != 0.0
                    or jac[oE + (f * n_pt + i) * J_F + j] != 0.0
                ):
                    on = 1
                    break
            active[f, i] = on
        sf = s[f]
        for j in range(J_F):
            for k in range(J_F):
                sf[j, k] = (
                    (1.0 if j == k else 0.0)
                    - g2 * jac[oA + (f * J_F + j) * J_F + k]
                    - g * jac[oB + (f * J_F + j) * J_F + k]
                )
        # - g^2 C G (g D + E), and the coupled rig columns W' = W + g C G Z
        for j in range(J_F):
            for c in range(N_B):
                x_f[f, j, c] = 0.0
            x_f[f, j, npr] = g * jac[oWR + (f * J_F + j) * 2]
            x_f[f, j, npr + 1] = g * jac[oWR + (f * J_F + j) * 2 + 1]
            x_f[f, j, joint_chamber[f * J_F + j]] = g * jac[oWP + f * J_F + j]
        dvec = tmp[N_B + 2 * J_F : N_B + 3 * J_F]
        for i in range(n_pt):
            if active[f, i] == 0:
                continue
            zi = f * n_pt + i
            gi = gd[zi]
            for k in range(J_F):
                dvec[k] = g * jac[oD + zi * J_F + k] + jac[oE + zi * J_F + k]
            zr0 = jac[oZR + zi * 2]
            zr1 = jac[oZR + zi * 2 + 1]
            for j in range(J_F):
                cg = g2 * jac[oC + (f * J_F + j) * n_pt + i] * gi
                if cg == 0.0:
                    continue
                for k in range(J_F):
                    sf[j, k] -= cg * dvec[k]
                x_f[f, j, npr] += cg * zr0
                x_f[f, j, npr + 1] += cg * zr1
        _lu(sf, spiv[f])
        # X = S^-1 [g WP | g W'] column by column
        col_in = tmp[N_B : N_B + J_F]
        col_out = tmp[N_B + J_F : N_B + 2 * J_F]
        for c in range(N_B):
            nz = False
            for j in range(J_F):
                col_in[j] = x_f[f, j, c]
                if col_in[j] != 0.0:
                    nz = True
            if not nz:
                continue
            _lu_solve(sf, spiv[f], col_in, col_out)
            for j in range(J_F):
                x_f[f, j, c] = col_out[j]
        # rig rows' weights on this finger's rates:
        # Q = g^2 R_theta + g R_omega + g^3 R_z G D + g^2 R_z G E
        for r in range(3):
            any_r = False
            for k in range(J_F):
                v = (
                    g2 * jac[oR + r * n + I_THETA + f * J_F + k]
                    + g * jac[oR + r * n + I_OMEGA + f * J_F + k]
                )
                q_f[f, r, k] = v
                if v != 0.0:
                    any_r = True
            for i in range(n_pt):
                if jac[oR + r * n + b0 + f * n_pt + i] != 0.0:
                    any_r = True
                    break
            rig_rows[f, r] = 1 if any_r else 0
            if not any_r:
                continue
            for i in range(n_pt):
                rz = jac[oR + r * n + b0 + f * n_pt + i]
                if rz == 0.0:
                    continue
                zi = f * n_pt + i
                w = rz * gd[zi]
                for k in range(J_F):
                    q_f[f, r, k] += g2 * w * (g * jac[oD + zi * J_F + k] + jac[oE + zi * J_F + k])
                # - g^2 R_z G Z u_s
                bm[npr + r, npr] -= g2 * w * jac[oZR + zi * 2]
                bm[npr + r, npr + 1] -= g2 * w * jac[oZR + zi * 2 + 1]
        # the border rows through u_omega = y0 + X v
        for seg in range(3):
            ch = 3 * f + seg
            j0 = (2 - seg) * 5  # the five joints of segment seg (rhs: seg = 2 - j // 5)
            for c in range(N_B):
                acc = 0.0
                for j in range(j0, j0 + 5):
                    acc += x_f[f, j, c]
                bm[ch, c] -= pcoef[ch] * acc
        for r in range(3):
            if rig_rows[f, r] == 0:
                continue
            for c in range(N_B):
                acc = 0.0
                for k in range(J_F):
                    acc += q_f[f, r, k] * x_f[f, k, c]
                bm[npr + r, c] -= acc
    _lu(bm, bpiv)


@njit(cache=True, error_model="numpy")
def solve(
    jac: NDArray[np.float64],
    off: NDArray[np.int64],
    g: float,
    n: int,
    n_pt: int,
    gd: NDArray[np.float64],
    s: NDArray[np.float64],
    spiv: NDArray[np.int64],
    x_f: NDArray[np.float64],
    q_f: NDArray[np.float64],
    bm: NDArray[np.float64],
    bpiv: NDArray[np.int64],
    pcoef: NDArray[np.float64],
    active: NDArray[np.int64],
    rig_rows: NDArray[np.int64],
    b: NDArray[np.float64],
    u: NDArray[np.float64],
    tmp: NDArray[np.float64],
) -> None:
    """u = (I - g J)^-1 b with :func:`factor`'s factors (``tmp`` scratch >= 200)."""
    oA, oC, oD, oE = off[0], off[2], off[3], off[4]
    oZR, oPTH, oR = off[7], off[10], off[12]
    npr = N_CH + N_HOSE
    b0 = I_MECH + 3
    i_hose = b0 + N_F * n_pt
    rb = tmp[0:N_B]
    vb = tmp[N_B : 2 * N_B]
    rw = tmp[2 * N_B : 2 * N_B + J_F]
    y0 = tmp[50 : 50 + N_F * J_F]
    tz = tmp[100 : 100 + N_F * n_pt]
    for c in range(N_CH):
        rb[c] = b[c]
    for c in range(N_HOSE):
        rb[N_CH + c] = b[i_hose + c]
    for r in range(3):
        acc = b[I_MECH + r]
        if rig_rows[0, r] + rig_rows[1, r] + rig_rows[2, r] > 0:
            for k in range(N_F * J_F):  # g R_theta b_theta (the rates' columns: through y0)
                acc += g * jac[oR + r * n + I_THETA + k] * b[I_THETA + k]
        rb[npr + r] = acc
    for f in range(N_F):
        # tz = G (b_z + g D b_theta)
        for i in range(n_pt):
            zi = f * n_pt + i
            acc = b[b0 + zi]
            if active[f, i] != 0:
                for k in range(J_F):
                    acc += g * jac[oD + zi * J_F + k] * b[I_THETA + f * J_F + k]
            tz[zi] = gd[zi] * acc
        for r in range(3):
            if rig_rows[f, r] != 0:
                acc = 0.0
                for i in range(n_pt):
                    acc += jac[oR + r * n + b0 + f * n_pt + i] * tz[f * n_pt + i]
                rb[npr + r] += g * acc
        # rhs_omega = b_omega + g A b_theta + g C tz
        for j in range(J_F):
            row = f * J_F + j
            acc = b[I_OMEGA + row]
            for k in range(J_F):
                acc += g * jac[oA + row * J_F + k] * b[I_THETA + f * J_F + k]
            for i in range(n_pt):
                if active[f, i] != 0:
                    acc += g * jac[oC + row * n_pt + i] * tz[f * n_pt + i]
            rw[j] = acc
        _lu_solve(s[f], spiv[f], rw, y0[f * J_F : (f + 1) * J_F])
        for seg in range(3):
            ch = 3 * f + seg
            sb = 0.0
            sy = 0.0
            j0 = (2 - seg) * 5
            for j in range(j0, j0 + 5):
                sb += b[I_THETA + f * J_F + j]
                sy += y0[f * J_F + j]
            rb[ch] += g * jac[oPTH + ch] * sb + pcoef[ch] * sy
        for r in range(3):
            if rig_rows[f, r] == 0:
                continue
            acc = 0.0
            for k in range(J_F):
                acc += q_f[f, r, k] * y0[f * J_F + k]
            rb[npr + r] += acc
    _lu_solve(bm, bpiv, rb, vb)
    for c in range(N_CH):
        u[c] = vb[c]
    for c in range(N_HOSE):
        u[i_hose + c] = vb[N_CH + c]
    for r in range(3):
        u[I_MECH + r] = vb[npr + r]
    us0 = vb[npr]
    us1 = vb[npr + 1]
    for f in range(N_F):
        for j in range(J_F):
            row = f * J_F + j
            acc = y0[row] + x_f[f, j, npr] * vb[npr] + x_f[f, j, npr + 1] * vb[npr + 1]
            for c in range(3 * f, 3 * f + 3):
                acc += x_f[f, j, c] * vb[c]
            u[I_OMEGA + row] = acc
            u[I_THETA + row] = b[I_THETA + row] + g * acc
        for i in range(n_pt):
            zi = f * n_pt + i
            acc = b[b0 + zi]
            if active[f, i] != 0:
                for k in range(J_F):
                    acc += g * (
                        jac[oD + zi * J_F + k] * u[I_THETA + f * J_F + k]
                        + jac[oE + zi * J_F + k] * u[I_OMEGA + f * J_F + k]
                    )
                acc += g * (jac[oZR + zi * 2] * us0 + jac[oZR + zi * 2 + 1] * us1)
            u[b0 + zi] = gd[zi] * acc


@njit(cache=True, error_model="numpy")
def integrate_rodas3(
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
    off: NDArray[np.int64],
    jac: NDArray[np.float64],
    atol: NDArray[np.float64],
    rtol: float,
    hstate: NDArray[np.float64],
    counts: NDArray[np.int64],
    rw: NDArray[np.float64],
    ri: NDArray[np.int64],
) -> None:
    """Advance ``x`` in place by ``dt`` with the drives held (as :func:`egripper_kernel.
    integrate`), adaptive RODAS3 (module doc). ``hstate`` (1,) carries the proposed step
    across calls (0: start at dt / 4). ``counts`` += (accepted, rejected,
    Jacobians, evaluations). ``rw``, ``ri``: scratch of :func:`work_sizes`. Error per step: RMS
    of U_4 / (atol + rtol max(|y|, |y_new|)) <= 1."""
    n = x.shape[0]
    n_pt = pt_link.shape[0]
    if fp[F_MODE_PORTS] < 0.5:
        apply_drive(drive, chamber)
    o = 0
    gd = rw[o : o + N_F * n_pt]
    o += N_F * n_pt
    s = rw[o : o + N_F * J_F * J_F].reshape((N_F, J_F, J_F))
    o += N_F * J_F * J_F
    x_f = rw[o : o + N_F * J_F * N_B].reshape((N_F, J_F, N_B))
    o += N_F * J_F * N_B
    q_f = rw[o : o + N_F * 3 * J_F].reshape((N_F, 3, J_F))
    o += N_F * 3 * J_F
    bm = rw[o : o + N_B * N_B].reshape((N_B, N_B))
    o += N_B * N_B
    pcoef = rw[o : o + 9]
    o += 9
    tmp = rw[o : o + 400]
    o += 400
    f0 = rw[o : o + n]
    fy = rw[o + n : o + 2 * n]
    rhs_b = rw[o + 2 * n : o + 3 * n]
    u1 = rw[o + 3 * n : o + 4 * n]
    u2 = rw[o + 4 * n : o + 5 * n]
    u3 = rw[o + 5 * n : o + 6 * n]
    u4 = rw[o + 6 * n : o + 7 * n]
    y = rw[o + 7 * n : o + 8 * n]
    spiv = ri[0 : N_F * J_F].reshape((N_F, J_F))
    bpiv = ri[N_F * J_F : N_F * J_F + N_B]
    active = ri[N_F * J_F + N_B : N_F * J_F + N_B + N_F * n_pt].reshape((N_F, n_pt))
    rig_rows = ri[N_F * J_F + N_B + N_F * n_pt : N_F * J_F + N_B + N_F * n_pt + 3 * N_F].reshape(
        (N_F, 3)
    )
    jwork = work[2000:4000]
    t = 0.0
    h = hstate[0] if hstate[0] > 0.0 else 0.25 * dt
    fresh = False  # J and f(x) at the current x
    while t < dt * (1.0 - 1e-12):
        last = False
        hs = h
        if t + hs >= dt * (1.0 - 1e-9):
            hs = dt - t
            last = True
        if not fresh:
            rhs(x, f0, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
                link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
            jacobian(x, jac, off, fp, drive, ports, chamber, joint, joint_chamber, quad_yl,
                     quad_wy, link_len, pt_link, pt_local, jwork, tab, joint_type)  # fmt: skip
            counts[2] += 1
            counts[3] += 1
            fresh = True
        g = hs * GAMMA
        factor(jac, off, g, n, n_pt, joint_chamber, gd, s, spiv, x_f, q_f, bm, bpiv, pcoef,
               active, rig_rows, tmp)  # fmt: skip
        # stage 1 and 2 (Y2 = x: the same evaluation)
        for i in range(n):
            rhs_b[i] = g * f0[i]
        solve(jac, off, g, n, n_pt, gd, s, spiv, x_f, q_f, bm, bpiv, pcoef, active, rig_rows, rhs_b, u1,
              tmp)  # fmt: skip
        for i in range(n):
            rhs_b[i] = g * f0[i] + GAMMA * C21 * u1[i]
        solve(jac, off, g, n, n_pt, gd, s, spiv, x_f, q_f, bm, bpiv, pcoef, active, rig_rows, rhs_b, u2,
              tmp)  # fmt: skip
        for i in range(n):
            y[i] = x[i] + A31 * u1[i]
        rhs(y, fy, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        for i in range(n):
            rhs_b[i] = g * fy[i] + GAMMA * (C31 * u1[i] + C32 * u2[i])
        solve(jac, off, g, n, n_pt, gd, s, spiv, x_f, q_f, bm, bpiv, pcoef, active, rig_rows, rhs_b, u3,
              tmp)  # fmt: skip
        for i in range(n):
            y[i] = x[i] + A31 * u1[i] + A43 * u3[i]
        rhs(y, fy, fp, drive, ports, chamber, joint, joint_chamber, quad_yl, quad_wy,
            link_len, pt_link, pt_local, work, tab, joint_type)  # fmt: skip
        counts[3] += 2
        for i in range(n):
            rhs_b[i] = g * fy[i] + GAMMA * (C41 * u1[i] + C42 * u2[i] + C43 * u3[i])
        solve(jac, off, g, n, n_pt, gd, s, spiv, x_f, q_f, bm, bpiv, pcoef, active, rig_rows, rhs_b, u4,
              tmp)  # fmt: skip
        acc = 0.0
        finite = True
        for i in range(n):
            yn = y[i] + u4[i]  # y = x + 2 U1 + U3 here; y_new = y + U4
            if not math.isfinite(yn):
                finite = False
            sc = atol[i] + rtol * max(abs(x[i]), abs(yn))
            e = u4[i] / sc
            acc += e * e
        err = math.sqrt(acc / n) if finite else 1e9
        if err <= 1.0:
            for i in range(n):
                x[i] = y[i] + u4[i]
            t += hs
            fresh = False
            counts[0] += 1
            # the standard controller: err^(-1/3) (a PI controller, Gustafsson 1991, took twice
            # the steps here: the error is far below 1 between the events)
            fac = SAFETY * max(err, 1e-10) ** (-1.0 / 3.0)
            h_new = hs * min(GROW, max(0.2, fac))
            if not last or h_new < h:
                h = h_new
        else:
            counts[1] += 1
            h = hs * max(0.1, SAFETY * err ** (-1.0 / 3.0))
    hstate[0] = h


def factor_buffers(n_pt: int) -> tuple[NDArray, ...]:
    """Fresh arrays for :func:`factor` and :func:`solve` called directly (tests, measurements):
    (gd, s, spiv, x_f, q_f, bm, bpiv, pcoef, active, rig_rows) in their argument order, and
    the scratch ``tmp`` last."""
    return (
        np.empty(N_F * n_pt),
        np.empty((N_F, J_F, J_F)),
        np.empty((N_F, J_F), dtype=np.int64),
        np.empty((N_F, J_F, N_B)),
        np.empty((N_F, 3, J_F)),
        np.empty((N_B, N_B)),
        np.empty(N_B, dtype=np.int64),
        np.empty(9),
        np.empty((N_F, n_pt), dtype=np.int64),
        np.empty((N_F, 3), dtype=np.int64),
        np.empty(400),
    )


def work_sizes(n: int, n_pt: int) -> tuple[int, int]:
    """Lengths of :func:`integrate_rodas3`'s float and int scratch arrays."""
    floats = N_F * n_pt + N_F * J_F * J_F + N_F * J_F * N_B + N_F * 3 * J_F + N_B * N_B + 9
    return floats + 400 + 8 * n, N_F * J_F + N_B + N_F * n_pt + 3 * N_F


class Rodas3State:
    """Everything :func:`integrate_rodas3` needs besides the kernel model, for one gripper:
    the Jacobian blocks, the step proposal, the tolerances and the scratch."""

    def __init__(self, n: int, n_pt: int, rtol: float, atol: NDArray[np.float64]) -> None:
        from soft_gripper_ros.models.egripper_jacobian import layout

        self.off = layout(n_pt, n)
        self.jac = np.zeros(int(self.off[-1]))
        self.rtol = float(rtol)
        self.atol = np.ascontiguousarray(atol, dtype=np.float64)
        self.hstate = np.zeros(1)
        self.counts = np.zeros(4, dtype=np.int64)
        nf, ni = work_sizes(n, n_pt)
        self.rw = np.zeros(nf)
        self.ri = np.zeros(ni, dtype=np.int64)

    def reset(self) -> None:
        """Forget the step proposal (a new run starts as the first)."""
        self.hstate[:] = 0.0
        self.counts[:] = 0

    def args(self) -> tuple:
        """The arguments after the kernel model's of :func:`integrate_rodas3`."""
        return (self.off, self.jac, self.atol, self.rtol, self.hstate, self.counts, self.rw,
                self.ri)  # fmt: skip


@njit(cache=True, error_model="numpy")
def integrate_schedule_rodas3(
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
    off: NDArray[np.int64],
    jac: NDArray[np.float64],
    atol: NDArray[np.float64],
    rtol: float,
    hstate: NDArray[np.float64],
    counts: NDArray[np.int64],
    rw: NDArray[np.float64],
    ri: NDArray[np.int64],
    theta_out: NDArray[np.float64],
) -> int:
    """:func:`egripper_kernel.integrate_schedule` with RODAS3: the benchmark's replay. Returns
    the accepted steps."""
    start = counts[0]
    for k in range(drives.shape[0]):
        fp[F_MOUNTED] = mounted[k]
        integrate_rodas3(x, dts[k], fp, drives[k], ports, chamber, joint, joint_chamber,
                         quad_yl, quad_wy, link_len, pt_link, pt_local, work, tab, joint_type,
                         off, jac, atol, rtol, hstate, counts, rw, ri)  # fmt: skip
        for i in range(N_J):
            theta_out[k, i] = x[I_THETA + i]
    return counts[0] - start


def error_scale(n: int, n_pt: int, bristle_m: float = 1e-2) -> NDArray[np.float64]:
    """Per-state scale of the absolute tolerance (atol = rtol x scale): pressures 1e5 Pa,
    joint rates 10 rad/s, slip 1 mm, the rest (angles [rad], slip rate [m/s], latch) 1, the
    bristles ``bristle_m``. The bristles' stick-slip switching dominates the error estimate at
    their physical size (1e-4 m: 40 % of the steps rejected in the load test), while the joint
    angles, the accuracy that counts, barely notice (``bench/plant_limits.py --rodas3``)."""
    scale = np.ones(n)
    i_hose = I_MECH + 3 + N_F * n_pt
    scale[0:N_CH] = 1e5
    scale[i_hose : i_hose + N_HOSE] = 1e5
    scale[I_OMEGA : I_OMEGA + N_J] = 10.0
    scale[I_MECH] = 1e-3
    scale[I_MECH + 3 : i_hose] = bristle_m
    return scale
