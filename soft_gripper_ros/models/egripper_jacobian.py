"""Analytic Jacobian of the compiled E-Gripper right-hand side (:func:`egripper_kernel.rhs`).

Why it exists: ``bench/plant_limits.py --rosenbrock`` (docs/PERFORMANCE.md, "The plant") shows
that an adaptive Rosenbrock method (RODAS3) with the Jacobian of each step's own state meets the
1e-3 rad bound at ~200 steps/s, and would reach x200 if a Jacobian cost at most ~7 evaluations of
the right-hand side. Central differences cost 400 evaluations (58+ even coloured by finger). This
module is that Jacobian, derived by hand from the same equations (001_48d883bd2c40a80c.txt Eq.
(14)-(25), the regulator's ISO 6358 stage, the bristle friction of models/contact.py), so that
its cost can be measured and a Rosenbrock plant built on it (:mod:`egripper_rosenbrock`;
``plant_limits.py --rodas3`` measures both: ~10 us at a load-test contact state, ~3 us with the
fingers free). ``test_plant_jacobian.py`` checks it against central differences of
:func:`egripper_kernel.rhs` on free, contact, slip and load-test states.

The structure is kept (no dense 200 x 200 matrix): with the state layout of
:mod:`egripper_kernel` (chambers 0-9, angles 10-54, rates 55-99, rig 100-102 = slip, slip rate,
latch, bristles 103-195, hoses 196-199) the nonzero blocks are

* per finger f (joints j, k in 0..14, its P contact points i): ``A`` d(rate_j)'/d(angle_k),
  ``B`` d(rate_j)'/d(rate_k), ``C`` d(rate_j)'/d(z_i), ``D`` d(z_i)'/d(angle_k), ``E``
  d(z_i)'/d(rate_k), ``F`` d(z_i)'/d(z_i) (the bristle block is diagonal);
* the couplings: ``WRIG`` d(rate)'/d(slip, slip rate), ``ZRIG`` d(z)'/d(slip, slip rate),
  ``WP`` d(rate_j)'/d(p of its chamber), ``P`` the 14 x 14 pressure block (chambers, hoses),
  ``PTH`` / ``PW`` d(p_c)'/d(angle or rate of each joint of its segment) (the same for the five
  joints of a segment), ``R`` the three rig rows against the whole state.

The angle rows are d(angle)'/d(rate) = I and are not stored. :func:`dense` assembles the full
matrix (tests, solvers that want it).

Where the right-hand side switches (contact on/off, a bristle's branch, an orifice's regime, the
rig's phase) the Jacobian is the one of the branch the state is in, as differences inside that
branch would give; at a regulator's exact set point (a kink: the main stage opens below it, the
relief only past its offset) it takes the open side, the stiffer one.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from soft_gripper_ros.models.egripper_kernel import (
    _KAPPA,
    _PATM,
    D_VOL,
    F_AX0_IM,
    F_AX0_RE,
    F_BA,
    F_C10,
    F_C20,
    F_C30,
    F_CAP,
    F_CHC,
    F_EZ_IM,
    F_EZ_RE,
    F_FD,
    F_K,
    F_KRT,
    F_LAM_FLOOR,
    F_LAM_RATIO,
    F_LATCH_TAU,
    F_MASS,
    F_MODE_PORTS,
    F_MOUNTED,
    F_MU_K,
    F_MU_S,
    F_PALM_C,
    F_PALM_K,
    F_PAPER,
    F_PHI_LAM,
    F_PISTON,
    F_R,
    F_RELAX,
    F_RELEASE_SLIP,
    F_RESEAT_V,
    F_RIG_DAMP,
    F_RIG_RELEASE,
    F_RIG_TAU,
    F_SEAT,
    F_SEAT_TOL,
    F_STICK,
    F_TAB_LO,
    F_TAB_N,
    F_TAB_W,
    F_VS,
    I_MECH,
    I_OMEGA,
    I_THETA,
    J_F,
    N_CH,
    N_F,
    N_HOSE,
    N_J,
    _hose_regulator_d,
    _orifice,
    _orifice_d,
)

# block names in the order of layout()
BLOCKS = ("A", "B", "C", "D", "E", "F", "WRIG", "ZRIG", "WP", "P", "PTH", "PW", "R")


def layout(n_pt: int, n: int) -> NDArray[np.int64]:
    """Offsets of the blocks (``BLOCKS`` order) in the flat Jacobian array, and its length last.

    :param n_pt: contact points per finger.
    :param n: state size.
    """
    sizes = (
        N_F * J_F * J_F,  # A
        N_F * J_F * J_F,  # B
        N_F * J_F * n_pt,  # C
        N_F * n_pt * J_F,  # D
        N_F * n_pt * J_F,  # E
        N_F * n_pt,  # F
        N_J * 2,  # WRIG
        N_F * n_pt * 2,  # ZRIG
        N_J,  # WP
        (N_CH + N_HOSE) ** 2,  # P
        9,  # PTH
        9,  # PW
        3 * n,  # R
    )
    return np.cumsum((0, *sizes)).astype(np.int64)


@njit(cache=True, error_model="numpy")
def _moment_by_quadrature(
    i: int, th: float, fp: NDArray[np.float64], quad_yl: NDArray[np.float64],
    quad_wy: NDArray[np.float64],
) -> float:  # fmt: skip
    """The wall's resistance moment of joint ``i`` at ``th`` by quadrature (rhs, outside the
    table: Eq. (10)-(12))."""
    c10 = fp[F_C10]
    c20 = fp[F_C20]
    c30 = fp[F_C30]
    paper = fp[F_PAPER] > 0.5
    floor = fp[F_LAM_FLOOR]
    m = 0.0
    for q in range(quad_yl.shape[1]):
        s = max(1.0 + quad_yl[i, q] * th, floor)
        lam2 = s * s
        inv2 = 1.0 / lam2
        xx = lam2 + inv2 - 2.0
        if paper:
            sig = 2.0 * (lam2 - 1.0) * (c10 + 3.0 * c30 * xx * xx) + 4.0 * c20 * (1.0 - inv2) * xx
            stress = sig / s
        else:
            w1 = c10 + xx * (2.0 * c20 + 3.0 * c30 * xx)
            stress = 2.0 * (s - inv2 / s) * w1
        m += stress * quad_wy[i, q]
    return m


@njit(cache=True, error_model="numpy")
def jacobian(
    x: NDArray[np.float64],
    jac: NDArray[np.float64],
    off: NDArray[np.int64],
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
    """The Jacobian of :func:`egripper_kernel.rhs` at ``x`` into ``jac`` (blocks at ``off``,
    :func:`layout`); the same arguments as ``rhs`` after ``out``. ``work`` is scratch (>= 4000,
    the kernel's own scratch array may be passed: nothing in it is kept)."""
    n = x.shape[0]
    n_pt = pt_link.shape[0]
    n_mech = 3 + N_F * n_pt
    i_hose = I_MECH + n_mech
    for i in range(off[off.shape[0] - 1]):
        jac[i] = 0.0
    oA, oB, oC, oD, oE, oF = off[0], off[1], off[2], off[3], off[4], off[5]
    oWR, oZR, oWP, oP, oPTH, oPW, oR = off[6], off[7], off[8], off[9], off[10], off[11], off[12]
    npr = N_CH + N_HOSE
    krt = fp[F_KRT]
    lam = fp[F_LAM_RATIO]
    phi_lam = fp[F_PHI_LAM]
    # ---- segment sums (Eq. (14))
    theta_seg = work[0:9]
    omega_seg = work[9:18]
    for c in range(9):
        theta_seg[c] = 0.0
        omega_seg[c] = 0.0
    for f in range(N_F):
        for j in range(J_F):
            seg = 2 - j // 5
            theta_seg[3 * f + seg] += x[I_THETA + f * J_F + j]
            omega_seg[3 * f + seg] += x[I_OMEGA + f * J_F + j]
    # ---- pneumatics
    flow = work[18:28]
    dq_dpc = work[28:38]
    dq_dph = work[38:48]
    for c in range(N_CH):
        pc = x[c]
        dq_dph[c] = 0.0
        if fp[F_MODE_PORTS] > 0.5:
            flow[c] = _orifice(ports[c, 0], pc, ports[c, 1], lam, phi_lam) + _orifice(
                ports[c, 2], pc, ports[c, 3], lam, phi_lam
            )
            dq_dpc[c] = (
                _orifice_d(ports[c, 0], pc, ports[c, 1], lam, phi_lam)[1]
                + _orifice_d(ports[c, 2], pc, ports[c, 3], lam, phi_lam)[1]
            )
        else:
            k = int(chamber[c, 4])
            if chamber[c, 3] > 0.5:
                ph = x[i_hose + k]
                flow[c] = _orifice(ph, pc, chamber[c, 2], lam, phi_lam)
                da, db = _orifice_d(ph, pc, chamber[c, 2], lam, phi_lam)
                dq_dph[c] = da
                dq_dpc[c] = db
                # the hose loses what the chamber takes: d(to_hose)/dp
                vol_h = drive[k, D_VOL]
                jac[oP + (N_CH + k) * npr + (N_CH + k)] -= krt * da / vol_h
                jac[oP + (N_CH + k) * npr + c] -= krt * db / vol_h
            else:
                flow[c] = _orifice(_PATM, pc, chamber[c, 2], lam, phi_lam)
                dq_dpc[c] = _orifice_d(_PATM, pc, chamber[c, 2], lam, phi_lam)[1]
        if chamber[c, 7] > 0.0:
            flow[c] += _orifice(_PATM, pc, chamber[c, 7], lam, phi_lam)
            dq_dpc[c] += _orifice_d(_PATM, pc, chamber[c, 7], lam, phi_lam)[1]
    if fp[F_MODE_PORTS] < 0.5:
        for k in range(N_HOSE):
            d = _hose_regulator_d(k, x[i_hose + k], drive, lam)
            jac[oP + (N_CH + k) * npr + (N_CH + k)] += krt * d / drive[k, D_VOL]
    for c in range(N_CH):
        vol = chamber[c, 0]
        dp = krt * flow[c]
        dvdt = 0.0
        if c < 9:
            dvdt = chamber[c, 1]
            vol += dvdt * theta_seg[c]
            dp -= _KAPPA * x[c] * (dvdt * omega_seg[c])
        rate = dp / vol
        jac[oP + c * npr + c] = (krt * dq_dpc[c] - _KAPPA * dvdt * omega_seg[c]) / vol
        if fp[F_MODE_PORTS] < 0.5 and chamber[c, 3] > 0.5:
            jac[oP + c * npr + N_CH + int(chamber[c, 4])] = krt * dq_dph[c] / vol
        if c < 9:
            jac[oPTH + c] = -rate * dvdt / vol
            jac[oPW + c] = -_KAPPA * x[c] * dvdt / vol
    # ---- joints: pressure moment, resistance moment, damping (Eq. (9)-(12), (17))
    lo = fp[F_TAB_LO]
    width = fp[F_TAB_W]
    n_tab = int(fp[F_TAB_N])
    deg = tab.shape[2] - 1
    for i in range(N_J):
        inertia = joint[i, 0]
        f = i // J_F
        j = i % J_F
        jac[oWP + i] = joint[i, 2] / inertia
        th = x[I_THETA + i]
        piece = int(math.floor((th - lo) / width))
        if 0 <= piece < n_tab:
            u = 2.0 * (th - (lo + piece * width)) / width - 1.0
            # d/du sum a_k T_k(u) = sum_k k a_k U_{k-1}(u): Clenshaw on the U series
            b1 = 0.0
            b2 = 0.0
            for k in range(deg, 0, -1):
                b0 = k * tab[joint_type[i], piece, k] + 2.0 * u * b1 - b2
                b2 = b1
                b1 = b0
            dm = b1 * 2.0 / width
        else:
            e = 1e-7 * max(abs(th), 1.0)
            dm = (
                _moment_by_quadrature(i, th + e, fp, quad_yl, quad_wy)
                - _moment_by_quadrature(i, th - e, fp, quad_yl, quad_wy)
            ) / (2.0 * e)
        jac[oA + (f * J_F + j) * J_F + j] -= dm / inertia
        jac[oB + (f * J_F + j) * J_F + j] -= joint[i, 1] / inertia
    # ---- contact (contact.GraspMechanics._core; rhs._mechanics) and the rig
    pull_raw = x[9] - _PATM
    pull = max(pull_raw, 0.0) * fp[F_PISTON]
    dpull = fp[F_PISTON] if pull_raw > 0.0 else 0.0
    m0 = I_MECH
    slip = x[m0]
    slip_v = x[m0 + 1]
    latch = x[m0 + 2]
    b0i = m0 + 3
    ez_re = fp[F_EZ_RE]
    ez_im = fp[F_EZ_IM]
    cz = fp[F_SEAT] + slip
    cen_re = fp[F_AX0_RE] + cz * ez_re
    cen_im = fp[F_AX0_IM] + cz * ez_im
    radius = fp[F_R]
    r2 = radius * radius
    mounted = fp[F_MOUNTED] > 0.5
    inv_relax = 1.0 / fp[F_RELAX]
    inv_stick = 1.0 / fp[F_STICK]
    mu_s = fp[F_MU_S]
    mu_k = fp[F_MU_K]
    kc = fp[F_K]
    chc = fp[F_CHC]
    cap = fp[F_CAP]
    fd = fp[F_FD]
    vs = fp[F_VS]
    stick = fp[F_STICK]
    z_ba = fp[F_BA] * mu_k * stick
    # scratch
    base = 100
    u_re = work[base : base + 15]
    u_im = work[base + 15 : base + 30]
    ch_re = work[base + 30 : base + 46]
    ch_im = work[base + 46 : base + 62]
    rcum = work[base + 62 : base + 77]  # cumulative rate up to and including joint j
    # per link l and column k (15 x 15): H (complex) = sum of dF/dtheta_k of the link's points,
    # Q = sum Im(conj(q) dF/dtheta_k); the same for the rate columns (Hw, Qw)
    h_re = work[300:525]
    h_im = work[525:750]
    hq = work[750:975]
    hw_re = work[975:1200]
    hw_im = work[1200:1425]
    hwq = work[1425:1650]
    # per link: P = sum Re(conj(q) F), F sums, and the slip / slip-rate columns' H, Q
    pl = work[1650:1665]
    fl_re = work[1665:1680]
    fl_im = work[1680:1695]
    hs_re = work[1695:1710]
    hs_im = work[1710:1725]
    hsq = work[1725:1740]
    hv_re = work[1740:1755]
    hv_im = work[1755:1770]
    hvq = work[1770:1785]
    # finger-axial derivative (rig row) per state column, accumulated directly into R's row 1
    axial_row = oR + 1 * n
    for f in range(N_F):
        ang = 0.0
        ch_re[0] = 0.0
        ch_im[0] = 0.0
        rate = 0.0
        for j in range(J_F):
            ang += x[I_THETA + f * J_F + j]
            rate += x[I_OMEGA + f * J_F + j]
            rcum[j] = rate
            u_re[j] = math.cos(ang)
            u_im[j] = math.sin(ang)
            ch_re[j + 1] = ch_re[j] + link_len[j] * u_re[j]
            ch_im[j + 1] = ch_im[j] + link_len[j] * u_im[j]
        any_touch = False
        for i in range(n_pt):
            lk = pt_link[i]
            a = pt_local[i]
            bb = pt_local[n_pt + i]
            qr = ch_re[lk] + (u_re[lk] * a - u_im[lk] * bb)
            qi = ch_im[lk] + (u_re[lk] * bb + u_im[lk] * a)
            dx = qr - cen_re
            dy = qi - cen_im
            if dx * dx + dy * dy < r2:
                any_touch = True
        zrow = f * n_pt
        if not (mounted and any_touch):
            for i in range(n_pt):
                jac[oF + zrow + i] = -inv_relax
            continue
        for t in range(J_F * J_F):
            h_re[t] = 0.0
            h_im[t] = 0.0
            hq[t] = 0.0
            hw_re[t] = 0.0
            hw_im[t] = 0.0
            hwq[t] = 0.0
        for j in range(J_F):
            pl[j] = 0.0
            fl_re[j] = 0.0
            fl_im[j] = 0.0
            hs_re[j] = 0.0
            hs_im[j] = 0.0
            hsq[j] = 0.0
            hv_re[j] = 0.0
            hv_im[j] = 0.0
            hvq[j] = 0.0
        for i in range(n_pt):
            lk = pt_link[i]
            a = pt_local[i]
            bb = pt_local[n_pt + i]
            qr = ch_re[lk] + (u_re[lk] * a - u_im[lk] * bb)
            qi = ch_im[lk] + (u_re[lk] * bb + u_im[lk] * a)
            ox = qr - cen_re
            oy = qi - cen_im
            dist = math.sqrt(ox * ox + oy * oy)
            pen = radius - dist
            z = x[b0i + zrow + i]
            if not pen > 0.0:
                jac[oF + zrow + i] = -inv_relax
                continue
            # the point's velocity: sum_{m <= lk} i omega_m (q - c_m); and T_k (suffix sums)
            vq_re = 0.0
            vq_im = 0.0
            for m in range(lk + 1):
                om = x[I_OMEGA + f * J_F + m]
                vq_re -= om * (qi - ch_im[m])
                vq_im += om * (qr - ch_re[m])
            dd = max(dist, 1e-9)
            n_re = ox / dd
            n_im = oy / dd
            w_re = slip_v * ez_re - vq_re
            w_im = slip_v * ez_im - vq_im
            pen_rate = w_re * n_re + w_im * n_im
            v_rel = w_im * n_re - w_re * n_im
            # local gradients over (o_re, o_im, w_re, w_im); z separately
            n00 = (1.0 - n_re * n_re) / dd
            n01 = -n_re * n_im / dd
            n11 = (1.0 - n_im * n_im) / dd
            # dn_re/do = (n00, n01), dn_im/do = (n01, n11)
            dpen0 = -n_re
            dpen1 = -n_im
            dpr0 = w_re * n00 + w_im * n01
            dpr1 = w_re * n01 + w_im * n11
            dpr2 = n_re
            dpr3 = n_im
            dvr0 = w_im * n00 - w_re * n01
            dvr1 = w_im * n01 - w_re * n11
            dvr2 = -n_im
            dvr3 = n_re
            spring = kc * pen
            if chc * spring < cap:
                damping = chc * spring
                ddk = chc * kc
            else:
                damping = cap
                ddk = 0.0
            normal_raw = spring + damping * pen_rate
            if normal_raw > 0.0:
                normal = normal_raw
                g0 = kc * dpen0 + ddk * dpen0 * pen_rate + damping * dpr0
                g1 = kc * dpen1 + ddk * dpen1 * pen_rate + damping * dpr1
                g2 = damping * dpr2
                g3 = damping * dpr3
            else:
                normal = 0.0
                g0 = g1 = g2 = g3 = 0.0
            # bristle rate and its derivatives in z and v_rel
            mag = abs(z)
            if mag <= z_ba:
                zdot = v_rel
                dz_z = 0.0
                dz_v = 1.0
            else:
                ratio = v_rel / vs
                ex = math.exp(-ratio * ratio)
                z_ss = stick * (mu_k + (mu_s - mu_k) * ex)
                dzss_v = stick * (mu_s - mu_k) * ex * (-2.0 * ratio / vs)
                den = z_ss - z_ba
                ph_raw = (mag - 0.5 * (z_ss + z_ba)) / den
                ph = min(max(ph_raw, -0.5), 0.5)
                alpha = 0.5 + 0.5 * math.sin(math.pi * ph)
                dalpha_ph = 0.5 * math.pi * math.cos(math.pi * ph) if -0.5 < ph_raw < 0.5 else 0.0
                if not z * v_rel > 0.0:
                    alpha = 0.0
                    dalpha_ph = 0.0
                sgn = 1.0 if z > 0.0 else (-1.0 if z < 0.0 else 0.0)
                dalpha_z = dalpha_ph * sgn / den
                dalpha_v = dalpha_ph * (z_ba - mag) / (den * den) * dzss_v
                zdot = v_rel * (1.0 - alpha * z / z_ss)
                dz_z = -v_rel * (dalpha_z * z / z_ss + alpha / z_ss)
                dz_v = (1.0 - alpha * z / z_ss) - v_rel * z * (
                    dalpha_v / z_ss - alpha * dzss_v / (z_ss * z_ss)
                )
                if mag > z_ss:
                    zdot -= (mag - z_ss) * sgn * inv_relax
                    dz_z -= inv_relax
                    dz_v += sgn * dzss_v * inv_relax
            zd0 = dz_v * dvr0
            zd1 = dz_v * dvr1
            zd2 = dz_v * dvr2
            zd3 = dz_v * dvr3
            el_raw = z * inv_stick
            elastic = min(max(el_raw, -mu_s), mu_s)
            del_z = inv_stick if -mu_s < el_raw < mu_s else 0.0
            if fd * normal < cap:
                fdn = fd * normal
                dfd = fd
            else:
                fdn = cap
                dfd = 0.0
            friction = normal * elastic + fdn * zdot
            fr0 = g0 * elastic + dfd * g0 * zdot + fdn * zd0
            fr1 = g1 * elastic + dfd * g1 * zdot + fdn * zd1
            fr2 = g2 * elastic + dfd * g2 * zdot + fdn * zd2
            fr3 = g3 * elastic + dfd * g3 * zdot + fdn * zd3
            frz = normal * del_z + fdn * dz_z
            f_re = n_re * normal - n_im * friction
            f_im = n_re * friction + n_im * normal
            # dF/d(o_re, o_im, w_re, w_im, z): complex rows (re, im)
            a0 = n00 * normal + n_re * g0 - n01 * friction - n_im * fr0
            a1 = n01 * normal + n_re * g1 - n11 * friction - n_im * fr1
            a2 = n_re * g2 - n_im * fr2
            a3 = n_re * g3 - n_im * fr3
            az = -n_im * frz
            c0 = n00 * friction + n_re * fr0 + n01 * normal + n_im * g0
            c1 = n01 * friction + n_re * fr1 + n11 * normal + n_im * g1
            c2 = n_re * fr2 + n_im * g2
            c3 = n_re * fr3 + n_im * g3
            cz_ = n_re * frz
            # the bristle's own row
            zi = zrow + i
            jac[oF + zi] = dz_z
            # slip (o moves by -ez) and slip rate (w moves by +ez)
            gs_re = -(a0 * ez_re + a1 * ez_im)
            gs_im = -(c0 * ez_re + c1 * ez_im)
            gv_re = a2 * ez_re + a3 * ez_im
            gv_im = c2 * ez_re + c3 * ez_im
            jac[oZR + zi * 2] = -(zd0 * ez_re + zd1 * ez_im)
            jac[oZR + zi * 2 + 1] = zd2 * ez_re + zd3 * ez_im
            hs_re[lk] += gs_re
            hs_im[lk] += gs_im
            hsq[lk] += qr * gs_im - qi * gs_re
            hv_re[lk] += gv_re
            hv_im[lk] += gv_im
            hvq[lk] += qr * gv_im - qi * gv_re
            # z column: rates of joints j <= lk (tau_j += Im(conj(q - c_j) dF/dz)), the axial sum
            for j in range(lk + 1):
                jac[oC + (f * J_F + j) * n_pt + i] = (
                    (qr - ch_re[j]) * cz_ - (qi - ch_im[j]) * az
                ) / joint[f * J_F + j, 0]
            jac[axial_row + b0i + zi] -= (az * ez_re + cz_ * ez_im) / fp[F_MASS]
            # per link sums for the lever-arm term
            pl[lk] += qr * f_re + qi * f_im
            fl_re[lk] += f_re
            fl_im[lk] += f_im
            # columns theta_k and omega_k, k <= lk
            t_re = 0.0  # T_k = sum_{m = k..lk} omega_m (q - c_m)
            t_im = 0.0
            for k in range(lk, -1, -1):
                om = x[I_OMEGA + f * J_F + k]
                dqr = qr - ch_re[k]
                dqi = qi - ch_im[k]
                t_re += om * dqr
                t_im += om * dqi
                r_prev = rcum[k - 1] if k > 0 else 0.0
                # d o / d theta_k = i (q - c_k); d w / d theta_k = R_{k-1} (q - c_k) + T_k
                do_re = -dqi
                do_im = dqr
                dw_re = r_prev * dqr + t_re
                dw_im = r_prev * dqi + t_im
                gr = a0 * do_re + a1 * do_im + a2 * dw_re + a3 * dw_im
                gi = c0 * do_re + c1 * do_im + c2 * dw_re + c3 * dw_im
                t = lk * J_F + k
                h_re[t] += gr
                h_im[t] += gi
                hq[t] += qr * gi - qi * gr
                jac[oD + zi * J_F + k] = zd0 * do_re + zd1 * do_im + zd2 * dw_re + zd3 * dw_im
                # d w / d omega_k = -i (q - c_k)
                ww_re = dqi
                ww_im = -dqr
                gr = a2 * ww_re + a3 * ww_im
                gi = c2 * ww_re + c3 * ww_im
                hw_re[t] += gr
                hw_im[t] += gi
                hwq[t] += qr * gi - qi * gr
                jac[oE + zi * J_F + k] = zd2 * ww_re + zd3 * ww_im
        # suffix sums over links (from the tip) and the torque rows
        sp = 0.0
        sf_re = 0.0
        sf_im = 0.0
        ss_re = 0.0
        ss_im = 0.0
        ssq = 0.0
        sv_re = 0.0
        sv_im = 0.0
        svq = 0.0
        for m in range(J_F - 1, -1, -1):
            sp += pl[m]
            sf_re += fl_re[m]
            sf_im += fl_im[m]
            ss_re += hs_re[m]
            ss_im += hs_im[m]
            ssq += hsq[m]
            sv_re += hv_re[m]
            sv_im += hv_im[m]
            svq += hvq[m]
            pl[m] = sp  # now suffix sums from link m
            fl_re[m] = sf_re
            fl_im[m] = sf_im
            hs_re[m] = ss_re
            hs_im[m] = ss_im
            hsq[m] = ssq
            hv_re[m] = sv_re
            hv_im[m] = sv_im
            hvq[m] = svq
            if m < J_F - 1:
                for k in range(m + 1):
                    t = m * J_F + k
                    t1 = (m + 1) * J_F + k
                    h_re[t] += h_re[t1]
                    h_im[t] += h_im[t1]
                    hq[t] += hq[t1]
                    hw_re[t] += hw_re[t1]
                    hw_im[t] += hw_im[t1]
                    hwq[t] += hwq[t1]
        for j in range(J_F):
            inertia = joint[f * J_F + j, 0]
            row = f * J_F + j
            cjr = ch_re[j]
            cji = ch_im[j]
            for k in range(J_F):
                mm = j if j > k else k
                # lever arm: -[sum_{l >= M} Re(conj(q) F) - Re(conj(c_M) sum F)]
                lever = -(pl[mm] - (ch_re[mm] * fl_re[mm] + ch_im[mm] * fl_im[mm]))
                t = mm * J_F + k
                force = hq[t] - (cjr * h_im[t] - cji * h_re[t])
                jac[oA + row * J_F + k] += (lever + force) / inertia
                jac[oB + row * J_F + k] += (hwq[t] - (cjr * hw_im[t] - cji * hw_re[t])) / inertia
            jac[oWR + row * 2] = (hsq[j] - (cjr * hs_im[j] - cji * hs_re[j])) / inertia
            jac[oWR + row * 2 + 1] = (hvq[j] - (cjr * hv_im[j] - cji * hv_re[j])) / inertia
        # finger axial (rig accel in phase 1): -Re(conj(ez) sum F) per column
        for k in range(J_F):
            t = k * J_F + k  # suffix from link k of column k = every point that moves with it
            jac[axial_row + I_THETA + f * J_F + k] -= (h_re[t] * ez_re + h_im[t] * ez_im) / fp[
                F_MASS
            ]
            jac[axial_row + I_OMEGA + f * J_F + k] -= (hw_re[t] * ez_re + hw_im[t] * ez_im) / fp[
                F_MASS
            ]
        jac[axial_row + m0] -= (hs_re[0] * ez_re + hs_im[0] * ez_im) / fp[F_MASS]
        jac[axial_row + m0 + 1] -= (hv_re[0] * ez_re + hv_im[0] * ez_im) / fp[F_MASS]
    # ---- rig rows (contact.GraspMechanics._core, _phase)
    if pull < fp[F_RIG_RELEASE]:
        phase = 0 if (latch < 0.5 and slip < fp[F_SEAT_TOL]) else 3
    elif latch >= 0.5:
        phase = 2
    else:
        phase = 1
    jac[oR + 0 * n + m0 + 1] = 1.0
    row1 = oR + 1 * n
    if phase == 1:
        jac[row1 + 9] += dpull / fp[F_MASS]
        jac[row1 + m0 + 1] -= fp[F_RIG_DAMP] / fp[F_MASS]
        if slip < 0.0 and -fp[F_PALM_K] * slip - fp[F_PALM_C] * slip_v > 0.0:
            jac[row1 + m0] -= fp[F_PALM_K] / fp[F_MASS]
            jac[row1 + m0 + 1] -= fp[F_PALM_C] / fp[F_MASS]
    else:
        for c in range(n):
            jac[row1 + c] = 0.0  # the contact forces do not move a seated or latched sphere
        if phase != 2:
            s_raw = slip / fp[F_SEAT_TOL]
            if -1.0 < s_raw < 1.0:
                jac[row1 + m0] = -fp[F_RESEAT_V] / fp[F_SEAT_TOL] / fp[F_RIG_TAU]
        jac[row1 + m0 + 1] = -1.0 / fp[F_RIG_TAU]
    if slip > fp[F_RELEASE_SLIP] or (pull < fp[F_RIG_RELEASE] and slip < fp[F_SEAT_TOL]):
        jac[oR + 2 * n + m0 + 2] = -1.0 / fp[F_LATCH_TAU]


def dense(
    jac: NDArray[np.float64], off: NDArray[np.int64], n: int, n_pt: int,
    joint_chamber: NDArray[np.int64],
) -> NDArray[np.float64]:  # fmt: skip
    """The full (n, n) Jacobian from :func:`jacobian`'s blocks."""
    blk = {name: jac[off[i] : off[i + 1]] for i, name in enumerate(BLOCKS)}
    out = np.zeros((n, n))
    i_hose = I_MECH + 3 + N_F * n_pt
    pidx = np.r_[0:N_CH, i_hose : i_hose + N_HOSE]
    out[np.ix_(pidx, pidx)] = blk["P"].reshape(N_CH + N_HOSE, N_CH + N_HOSE)
    b0 = I_MECH + 3
    for f in range(N_F):
        th = np.arange(I_THETA + f * J_F, I_THETA + (f + 1) * J_F)
        om = th + N_J
        zz = np.arange(b0 + f * n_pt, b0 + (f + 1) * n_pt)
        out[th, om] = 1.0
        out[np.ix_(om, th)] = blk["A"].reshape(N_F, J_F, J_F)[f]
        out[np.ix_(om, om)] = blk["B"].reshape(N_F, J_F, J_F)[f]
        out[np.ix_(om, zz)] = blk["C"].reshape(N_F, J_F, n_pt)[f]
        out[np.ix_(zz, th)] = blk["D"].reshape(N_F, n_pt, J_F)[f]
        out[np.ix_(zz, om)] = blk["E"].reshape(N_F, n_pt, J_F)[f]
        out[zz, zz] = blk["F"].reshape(N_F, n_pt)[f]
    rates = np.arange(I_OMEGA, I_OMEGA + N_J)
    bristles = np.arange(b0, b0 + N_F * n_pt)
    out[np.ix_(rates, [I_MECH, I_MECH + 1])] = blk["WRIG"].reshape(N_J, 2)
    out[np.ix_(bristles, [I_MECH, I_MECH + 1])] = blk["ZRIG"].reshape(N_F * n_pt, 2)
    out[rates, joint_chamber] += blk["WP"]
    for c in range(9):
        f, seg = divmod(c, 3)
        joints = [f * J_F + j for j in range(J_F) if 2 - j // 5 == seg]
        out[c, [I_THETA + j for j in joints]] = blk["PTH"][c]
        out[c, [I_OMEGA + j for j in joints]] = blk["PW"][c]
    out[I_MECH : I_MECH + 3, :] += blk["R"].reshape(3, n)
    return out
