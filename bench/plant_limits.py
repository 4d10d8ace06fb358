"""Why the E-Gripper plant does not reach x200 (issue 6, ``plant_rtf_9ch``): the measured limits.

x200 is 5 ms of wall time per simulated second. This script measures, on the plant the
benchmark replays (``perf/plant.py``: the valve-drive schedule of ``sphere_grasp_load_test``),
the four facts the argument in docs/PERFORMANCE.md ("The limit of plant_rtf_9ch") rests on:

1. **Stiffness** (``--eig``): the eigenvalues of the right-hand side's Jacobian (central
   differences of the compiled ``egripper_kernel.rhs``) at states along the run, by block:
   pressures (10 chambers + 4 hoses) and mechanics (45 joint angles and rates, rig, 93 bristle
   states), and the largest RK4-stable step of each (|R(h lambda)| <= 1 for every eigenvalue
   with a negative real part).
2. **Explicit step** (``--rk4``): the joint-angle error of classical RK4 (the kernel) at 1, 2
   and 4 ms against the same model at 0.1 ms, over a contact span of the run.
3. **Implicit / adaptive methods** (``--stiff``): ``scipy.integrate.solve_ivp`` with Radau,
   BDF and LSODA on the compiled right-hand side over the same span and drive segments, at
   tolerances around the 1e-3 rad bound: the joint-angle error, the steps, the right-hand-side
   evaluations (Jacobian columns included) and the LU factorisations per simulated second, and
   the wall time those evaluations alone would cost at the compiled right-hand side's price
   (a floor for any implementation of that method: no solver overhead counted).
4. **The arithmetic floor of one evaluation** (``--floor``): the transcendental functions and
   the Chebyshev table one right-hand side must evaluate, alone, compiled (45 joint-chain
   cos/sin, 10 orifice flows' log/exp/sqrt, 93 contact distances' sqrt, 45 degree-14 Clenshaw
   recurrences), against the cost of the whole compiled evaluation.

A measurement, not a test (the machine's load changes the times; the counts and errors do not).
Run on an otherwise idle machine::

    .venv/bin/python bench/plant_limits.py [--eig] [--rk4] [--stiff] [--floor] [--rosenbrock]
        [--span 2.0 4.0]

(no option: all five). 5. **Rosenbrock methods** (``--rosenbrock``): ROS2, ROS3P, RODAS3 and
RODAS4, adaptive, with the Jacobian of each step's own state: the joint-angle error, the steps
and Jacobians per simulated second, the cost of a step at its floor (the compiled evaluation and
the cheapest structured factorisation and solves of this Jacobian, measured) and so what a
Jacobian could cost for x200. 6. **The compiled RODAS3** (``--rodas3``): that design built
(models/egripper_rosenbrock.py on the analytic Jacobian of models/egripper_jacobian.py) over the
whole replay, against the kernel's RK4 in the same run. Figures and the analysis are in
docs/PERFORMANCE.md.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # one LU on one core (2 threads thrash here)
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.models import egripper_kernel as K  # noqa: E402
from soft_gripper_ros.models.egripper import EGripperPlant  # noqa: E402
from soft_gripper_ros.perf.plant import _cut, _replay, capture_schedule  # noqa: E402

PRESSURES = np.r_[0:10, 196:200]
"""State indices of the 10 chamber and 4 hose pressures (egripper_kernel layout, n = 200)."""
MECHANICS = np.r_[10:196]
"""Joint angles (45), rates (45), the rig (slip, slip rate, latch) and the 93 bristle states."""


def _rk4_hmax(lams: np.ndarray) -> float:
    """Largest h [s] with |R(h lambda)| <= 1 for every eigenvalue with Re < 0 (RK4's R)."""
    stable = lams[lams.real < 0.0]
    best = 0.0
    for h in np.logspace(-5, -1, 800):
        z = h * stable
        if np.all(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1.0 + 1e-12):
            best = h
        else:
            break
    return best


class Replay:
    """The benchmark's schedule and the compiled model at a point of it."""

    def __init__(self, until_s: float) -> None:
        sch = capture_schedule(max_sim_time_s=until_s)
        self.dts, self.drives, self.mounted = sch["dts"], sch["drives"], sch["mounted"]
        self.params, self.x0 = sch["params"], sch["x0"]
        self.t = np.concatenate([[0.0], np.cumsum(self.dts)])
        self.km = EGripperPlant(self.params).kernel_model()
        self.args = self.km.args()

    def segment(self, t_s: float) -> int:
        return int(min(np.searchsorted(self.t, t_s), self.dts.size))

    def advance(self, x: np.ndarray, k0: int, k1: int, refine: float = 1.0) -> np.ndarray:
        """RK4 (the kernel) over segments [k0, k1) in place; returns the angles per segment."""
        theta, _, _, final = self.replay(x, k0, k1, refine)
        x[:] = final
        return theta

    def replay(self, x: np.ndarray, k0: int, k1: int, refine: float = 1.0) -> tuple:
        """The benchmark's own compiled replay (``perf.plant._replay``) of segments [k0, k1)
        from ``x``: (angles, wall s, RK4 steps, final state)."""
        schedule = _cut((self.dts, self.drives, self.mounted), slice(k0, k1))
        return _replay(self.params, x, schedule, refine)

    def prepare(self, k: int) -> None:
        """The model's held inputs of segment k (mounted flag, chamber paths)."""
        self.km.fp[K.F_MOUNTED] = self.mounted[k]
        K.apply_drive(self.drives[k], self.km.chamber)

    def rhs(self, x: np.ndarray, k: int, out: np.ndarray | None = None) -> np.ndarray:
        out = np.empty(x.size) if out is None else out
        K.rhs(x, out, self.km.fp, self.drives[k], *self.args)
        return out

    def jacobian(self, x: np.ndarray, k: int) -> np.ndarray:
        n = x.size
        jac = np.empty((n, n))
        for i in range(n):
            e = max(abs(x[i]), 1.0) * 1e-7
            up, down = x.copy(), x.copy()
            up[i] += e
            down[i] -= e
            jac[:, i] = (self.rhs(up, k) - self.rhs(down, k)) / (2 * e)
        return jac


def eig(rep: Replay, points: int) -> None:
    print("\n== 1. stiffness: Jacobian eigenvalues along the run (largest |lambda| per block)")
    print(f"{'t [s]':>7} {'pressures':>24} {'mechanics':>26} {'RK4 h_max p / m [ms]':>22}")
    x = rep.x0.copy()
    marks = sorted(set(np.linspace(0, rep.dts.size - 1, points).astype(int)))
    k_prev = 0
    for k in marks:
        if k > k_prev:
            rep.advance(x, k_prev, k)
            k_prev = k
        rep.prepare(k)
        jac = rep.jacobian(x, k)
        lam_p = np.linalg.eigvals(jac[np.ix_(PRESSURES, PRESSURES)])
        lam_m = np.linalg.eigvals(jac[np.ix_(MECHANICS, MECHANICS)])
        top_p = lam_p[np.argmax(np.abs(lam_p))]
        top_m = lam_m[np.argmax(np.abs(lam_m))]
        print(
            f"{rep.t[k]:7.2f} {top_p.real:12.4g}{top_p.imag:+11.3g}j"
            f" {top_m.real:13.4g}{top_m.imag:+11.3g}j"
            f" {_rk4_hmax(lam_p) * 1e3:10.2f} / {_rk4_hmax(lam_m) * 1e3:.2f}"
        )


def rk4(rep: Replay, k0: int, k1: int) -> np.ndarray:
    print(f"\n== 2. RK4 (the kernel) over {rep.t[k0]:.2f}-{rep.t[k1]:.2f} s, against h / 10")
    x = rep.x0.copy()
    rep.advance(x, 0, k0)
    ref = rep.advance(x.copy(), k0, k1, refine=10.0)
    for h_ms in (1.0, 2.0, 4.0):
        y = x.copy()
        theta = rep.advance(y, k0, k1, refine=1.0 / h_ms)
        err = np.abs(theta - ref).max() if np.isfinite(theta).all() else float("inf")
        print(f"  h = {h_ms:g} ms: max joint-angle error {err:.2e} rad (bound 1e-3)")
    return ref


def stiff(rep: Replay, k0: int, k1: int, ref: np.ndarray, t_rhs_s: float) -> None:
    from scipy.integrate import solve_ivp
    from scipy.linalg import lu_factor

    n = rep.x0.size

    def lu_cost(size: int) -> float:
        a = np.random.default_rng(0).random((size, size)) + size * np.eye(size)
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            for _ in range(50):
                lu_factor(a)
            best = min(best, (time.perf_counter() - start) / 50)
        return best

    t_lu = lu_cost(n)
    t_block = lu_cost(61)  # one finger's joints (15 + 15) and bristles (31)
    span = rep.t[k1] - rep.t[k0]
    print(
        f"\n== 3. implicit / adaptive solvers over the same span (compiled rhs {t_rhs_s * 1e6:.1f}"
        f" us per evaluation inside RK4, dense {n}x{n} LU {t_lu * 1e6:.0f} us, one finger's"
        f" 61x61 block {t_block * 1e6:.0f} us)"
    )
    x = rep.x0.copy()
    rep.advance(x, 0, k0)
    scale = np.ones(n)
    scale[PRESSURES] = 1e5
    scale[55:100] = 10.0
    scale[100] = 1e-3
    scale[103:196] = 1e-4
    for method, rtols in (("Radau", (1e-3, 3e-3)), ("BDF", (1e-3, 1e-4)), ("LSODA", (1e-3,))):
        for rtol in rtols:
            calls = [0]

            def f(t: float, y: np.ndarray, k: int, calls: list[int] = calls) -> np.ndarray:
                calls[0] += 1
                return rep.rhs(y, k)

            y = x.copy()
            theta = np.empty((k1 - k0, 45))
            steps = lus = jacs = 0
            for k in range(k0, k1):
                rep.prepare(k)
                sol = solve_ivp(
                    f, (0.0, float(rep.dts[k])), y, method=method, rtol=rtol, atol=rtol * scale,
                    args=(k,),
                )  # fmt: skip
                y = sol.y[:, -1]
                theta[k - k0] = y[10:55]
                steps += sol.t.size - 1
                lus += sol.nlu or 0
                jacs += sol.njev or 0
            err = np.abs(theta - ref).max()
            floor = calls[0] * t_rhs_s + lus * t_lu
            own = max(calls[0] - jacs * n, 0)  # stage / Newton evaluations (not Jacobian columns)
            print(
                f"  {method:5s} rtol {rtol:.0e}: error {err:.2e} rad, {steps / span:5.0f} steps/s, "
                f"{calls[0] / span:6.0f} evaluations/s ({own / span:.0f} not for Jacobians), "
                f"{jacs / span:4.0f} Jacobians/s, {lus / span:4.0f} LU/s -> "
                f"{floor / span * 1e3:6.1f} ms per simulated s (x{span / floor:.1f}); the stage "
                f"evaluations alone {own * t_rhs_s / span * 1e3:.1f} ms (x{span / max(own * t_rhs_s, 1e-12):.0f})"
            )


# Rosenbrock methods in the transformed form (Hairer and Wanner 1996, IV.7): per step
# (I / (h gamma) - J) U_i = f(y + sum_j a_ij U_j) + sum_j c_ij U_j / h, i = 1..s,
# y_new = y + sum_i m_i U_i, error estimate sum_i e_i U_i; q = the order the step controller uses.
def _ros2() -> tuple:
    """ROS2 (Verwer, Spee, Blom and Hundsdorfer 1999), order 2 for any J; embedded Euler."""
    g = 1.0 + 1.0 / math.sqrt(2.0)
    return ("ROS2", g, {(1, 0): 1 / g}, {(1, 0): -2 / g}, (1.5 / g, 0.5 / g), (0.5 / g, 0.5 / g), 2)


def _ros3p() -> tuple:
    """ROS3P (Lang and Verwer 2001), order 3, embedded order 2."""
    g = 0.5 + math.sqrt(3.0) / 6.0
    ig = 1.0 / g
    t1 = -ig * (2.0 - 0.5 * ig)
    t2 = ig * (2.0 / 3.0 - ig / 6.0)
    m = (ig * (1.0 + t2), t2, ig / 3.0)
    e = (m[0] - 2.113248654051871, m[1] - 1.0, m[2] - 0.4226497308103742)
    a = {(1, 0): ig, (2, 0): ig, (2, 1): 0.0}
    c = {(1, 0): -ig * ig, (2, 0): -ig * (1.0 - t1), (2, 1): t1}
    return ("ROS3P", g, a, c, m, e, 3)


def _rodas3() -> tuple:
    """RODAS3 (Sandu et al. 1997), order 3, stiffly accurate, embedded order 2."""
    a = {(1, 0): 0.0, (2, 0): 2.0, (2, 1): 0.0, (3, 0): 2.0, (3, 1): 0.0, (3, 2): 1.0}
    c = {(1, 0): 4.0, (2, 0): 1.0, (2, 1): -1.0, (3, 0): 1.0, (3, 1): -1.0, (3, 2): -8.0 / 3.0}
    return ("Rodas3", 0.5, a, c, (2.0, 0.0, 1.0, 1.0), (0.0, 0.0, 0.0, 1.0), 3)


def _rodas4() -> tuple:
    """RODAS4 (Hairer and Wanner 1996), order 4, stiffly accurate, embedded order 3."""
    a5 = (1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950)
    a = {(1, 0): 1.544, (2, 0): 0.9466785280815826, (2, 1): 0.2557011698983284,
         (3, 0): 3.314825187068521, (3, 1): 2.896124015972201, (3, 2): 0.9986419139977817}  # fmt: skip
    a.update({(4, j): a5[j] for j in range(4)})
    a.update({(5, j): a5[j] for j in range(4)})
    a[(5, 4)] = 1.0
    c = {(1, 0): -5.6688, (2, 0): -2.430093356833875, (2, 1): -0.2063599157091915,
         (3, 0): -0.1073529058151375, (3, 1): -9.594562251023355, (3, 2): -20.47028614809616,
         (4, 0): 7.496443313967647, (4, 1): -10.24680431464352, (4, 2): -33.99990352819905,
         (4, 3): 11.70890893206160, (5, 0): 8.083246795921522, (5, 1): -7.981132988064893,
         (5, 2): -31.52159432874371, (5, 3): 16.31930543123136, (5, 4): -6.058818238834054}  # fmt: skip
    return ("Rodas4", 0.25, a, c, (*a5, 1.0, 1.0), (0.0, 0.0, 0.0, 0.0, 0.0, 1.0), 4)


def _block_floor(bristles: int) -> tuple[float, float]:
    """The cheapest linear algebra a Rosenbrock step of this model can have (compiled, best of
    5) [s]: (factorisation, one solve). The Jacobian's structure (checked on the model: the
    angle rows are [0 I 0], the bristle block is diagonal, the fingers couple only through the
    pressures and the rig) lets each finger's W = I - h gamma J be reduced to its 15 joint
    rates: angles from rates, the ``bristles`` in contact from angles and rates (the rest are a
    constant diagonal). Per finger: the 15x15 Schur complement (one 15 x b x 15 product), its
    LU; per solve the reduction of the right-hand side, the triangular solves and the back-
    substitution. The pressure and rig couplings are left out, so this is a lower bound."""
    from numba import njit

    @njit(cache=False)
    def factor(a, b, cm, d, e, f, hg, s, g, hh, reps):  # noqa: ANN001, ANN202
        n, m = 15, cm.shape[2]
        for _ in range(reps):
            for fi in range(3):
                for br in range(m):
                    gl = hg * hg / (1.0 - hg * f[fi, br])
                    for i in range(n):
                        g[i, br] = cm[fi, i, br] * gl
                    for j in range(n):
                        hh[br, j] = hg * d[fi, br, j] + e[fi, br, j]
                p = np.dot(g, hh)
                for i in range(n):
                    for j in range(n):
                        s[fi, i, j] = (1.0 if i == j else 0.0) - hg * b[fi, i, j]
                        s[fi, i, j] -= hg * hg * a[fi, i, j] + p[i, j]
                for k in range(n):
                    piv = 1.0 / s[fi, k, k]
                    for i in range(k + 1, n):
                        s[fi, i, k] *= piv
                        lik = s[fi, i, k]
                        for j in range(k + 1, n):
                            s[fi, i, j] -= lik * s[fi, k, j]
        return s[0, 0, 0]

    @njit(cache=False)
    def solve(s, cm, d, e, f, hg, r, out, w, reps):  # noqa: ANN001, ANN202
        n, m = 15, cm.shape[2]
        for _ in range(reps):
            for fi in range(3):
                o = fi * (2 * n + m)
                for i in range(n):
                    w[i] = r[o + n + i]
                for br in range(m):
                    gl = hg / (1.0 - hg * f[fi, br])
                    t = r[o + 2 * n + br]
                    for j in range(n):
                        t += hg * d[fi, br, j] * r[o + j]
                    t *= gl
                    for i in range(n):
                        w[i] += cm[fi, i, br] * t
                for i in range(n):
                    for j in range(i):
                        w[i] -= s[fi, i, j] * w[j]
                for i in range(n - 1, -1, -1):
                    for j in range(i + 1, n):
                        w[i] -= s[fi, i, j] * w[j]
                    w[i] /= s[fi, i, i]
                for i in range(n):
                    out[o + n + i] = w[i]
                    out[o + i] = r[o + i] + hg * w[i]
                for br in range(m):
                    t = r[o + 2 * n + br]
                    for j in range(n):
                        t += hg * (d[fi, br, j] * out[o + j] + e[fi, br, j] * w[j])
                    out[o + 2 * n + br] = t / (1.0 - hg * f[fi, br])
        return out[0]

    rng = np.random.default_rng(0)
    m = max(int(bristles), 1)
    a, b = rng.random((3, 15, 15)), rng.random((3, 15, 15))
    cm, d, e = rng.random((3, 15, m)), rng.random((3, m, 15)), rng.random((3, m, 15))
    f = -rng.random((3, m))
    s, g, hh = np.empty((3, 15, 15)), np.empty((15, m)), np.empty((m, 15))
    r, out, w = rng.random(3 * (30 + m)), np.empty(3 * (30 + m)), np.empty(15)
    best = [float("inf"), float("inf")]
    calls = (
        lambda reps: factor(a, b, cm, d, e, f, 1e-4, s, g, hh, reps),
        lambda reps: solve(s, cm, d, e, f, 1e-4, r, out, w, reps),
    )
    for i, call in enumerate(calls):
        call(1)
        for _ in range(5):
            start = time.perf_counter()
            call(2000)
            best[i] = min(best[i], (time.perf_counter() - start) / 2000)
    return best[0], best[1]


def rosenbrock(rep: Replay, k0: int, k1: int, ref: np.ndarray, t_rhs_s: float) -> None:
    """Adaptive Rosenbrock methods with the Jacobian of the step's own state (central
    differences, once per accepted step, kept on a rejection): the joint-angle error, the
    attempted steps and Jacobians per simulated second, and what one step costs at its floor
    (the evaluations at the compiled price, the structured factorisation and solves of
    ``_block_floor``), so how much a Jacobian could cost for x200."""
    import warnings

    from scipy.linalg import lu_factor, lu_solve

    n = rep.x0.size
    eye = np.eye(n)
    span = rep.t[k1] - rep.t[k0]
    scale = np.ones(n)
    scale[PRESSURES] = 1e5
    scale[55:100] = 10.0
    scale[100] = 1e-3
    scale[103:196] = 1e-4
    x = rep.x0.copy()
    rep.advance(x, 0, k0)
    # the bristles in contact per finger (the rows of the reduced system), over the span
    y, counts, k_prev = x.copy(), [], k0
    for k in range(k0, k1, max((k1 - k0) // 20, 1)):
        rep.advance(y, k_prev, k)
        k_prev = k
        rep.prepare(k)
        jac = rep.jacobian(y, k)
        counts.append(int((np.abs(jac[103:196, 10:100]).sum(axis=1) > 0).sum()))
    per_finger = int(math.ceil(max(counts) / 3))
    t_factor, t_solve = _block_floor(per_finger)
    print(
        f"\n== 5. Rosenbrock methods with the exact Jacobian over {rep.t[k0]:.2f}-{rep.t[k1]:.2f} s"
        f"\n  linear-algebra floor (<= {per_finger} bristles in contact per finger, at most "
        f"{max(counts)} of 93 over the span): factorisation {t_factor * 1e6:.2f} us, one solve "
        f"{t_solve * 1e6:.2f} us; one evaluation {t_rhs_s * 1e6:.2f} us"
    )
    runs = ((_ros2(), (1e-2, 1e-3, 3e-4)), (_ros3p(), (1e-3, 1e-4)),
            (_rodas3(), (1e-2, 3e-3, 1e-3)), (_rodas4(), (3e-2, 1e-2, 3e-3)))  # fmt: skip
    for (name, gam, a, c, m, e, q), rtols in runs:
        stages = len(m)
        for rtol in rtols:
            y = x.copy()
            theta = np.empty((k1 - k0, 45))
            steps = rejected = jacs = 0
            h = 1e-3
            atol = rtol * scale
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for k in range(k0, k1):
                    rep.prepare(k)
                    t, jac = 0.0, None
                    while t < rep.dts[k] - 1e-12:
                        hs = min(h, rep.dts[k] - t)
                        if jac is None:
                            jac = rep.jacobian(y, k)
                            jacs += 1
                        err = 1e9
                        try:
                            lu = lu_factor(eye / (hs * gam) - jac)
                            u: list[np.ndarray] = []
                            for i in range(stages):
                                yi = y + sum(a[(i, j)] * u[j] for j in range(i)) if i else y
                                r = rep.rhs(yi, k)
                                if i:
                                    r = r + sum(c[(i, j)] * u[j] for j in range(i)) / hs
                                u.append(lu_solve(lu, r))
                            y_new = y + sum(m[i] * u[i] for i in range(stages))
                            est = sum(e[i] * u[i] for i in range(stages))
                            if np.isfinite(y_new).all():
                                tol = atol + rtol * np.maximum(np.abs(y), np.abs(y_new))
                                err = math.sqrt(float(np.mean((est / tol) ** 2)))
                        except ValueError:  # lu_solve refuses a non-finite right-hand side
                            pass
                        if err <= 1.0:
                            y, t, jac = y_new, t + hs, None
                            steps += 1
                            h = hs * min(4.0, max(0.2, 0.9 * max(err, 1e-10) ** (-1.0 / q)))
                        else:
                            rejected += 1
                            h = hs * max(0.1, 0.9 * err ** (-1.0 / q))
                    theta[k - k0] = y[10:55]
            error = np.abs(theta - ref).max()
            tries = (steps + rejected) / span
            floor_s = tries * (stages * (t_rhs_s + t_solve) + t_factor)
            budget = (5e-3 - floor_s) / (jacs / span)
            verdict = (
                f"a Jacobian may cost {budget * 1e6:.1f} us ({budget / t_rhs_s:.1f} evaluations)"
                if budget > 0
                else "over 5 ms before any Jacobian"
            )
            print(
                f"  {name:6s} rtol {rtol:.0e}: error {error:.2e} rad, {tries:4.0f} steps/s "
                f"({rejected / span:3.0f} rejected), {jacs / span:4.0f} Jacobians/s; without the "
                f"Jacobians {floor_s * 1e3:4.2f} ms per simulated s (x{1.0 / floor_s:.0f}); "
                f"for x200 {verdict}" + ("" if error <= 1e-3 else "  [misses 1e-3 rad]")
            )


def rodas3(t_rhs_s: float) -> None:
    """The compiled RODAS3 (models/egripper_rosenbrock.py: the analytic Jacobian of
    models/egripper_jacobian.py, the block-structured solve) over the benchmark's whole replay,
    against the kernel's RK4 in the same run; both against RK4 at 0.1 ms."""
    from soft_gripper_ros.models import egripper_jacobian as JM
    from soft_gripper_ros.models import egripper_rosenbrock as R
    from soft_gripper_ros.perf.plant import _cut

    rep = Replay(until_s=600.0)
    k0, k1 = 0, rep.dts.size
    span = rep.t[k1] - rep.t[k0]
    x = rep.x0.copy()
    ref = rep.advance(x.copy(), k0, k1, refine=10.0)
    rk4_theta, rk4_wall, _, _ = rep.replay(x, k0, k1)
    rk4_wall = min(rk4_wall, rep.replay(x, k0, k1)[1])
    n, n_pt = x.size, rep.km.pt_link.shape[0]
    # the parts' costs at a contact state of the load test
    k = rep.segment(11.0)
    y = x.copy()
    rep.advance(y, 0, k)
    rep.prepare(k)
    st = R.Rodas3State(n, n_pt, 1e-3, 1e-3 * R.error_scale(n, n_pt))
    sch = _cut((rep.dts, rep.drives, rep.mounted), slice(0, 2))
    R.integrate_schedule_rodas3(y.copy(), *sch[:1], rep.km.fp, sch[1], sch[2], *rep.args,
                                *st.args(), np.empty((2, 45)))  # compile  # fmt: skip
    st.reset()
    rep.prepare(k)

    def best_of(call: object, reps: int = 2000) -> float:
        b = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            for _ in range(reps):
                call()  # type: ignore[operator]
            b = min(b, (time.perf_counter() - start) / reps)
        return b

    def jac_call() -> None:
        JM.jacobian(y, st.jac, st.off, rep.km.fp, rep.drives[k], *rep.args)

    t_jac = best_of(jac_call)
    *fac, tmp = R.factor_buffers(n_pt)
    b, u = np.ones(n), np.empty(n)
    fac_args = (st.jac, st.off, 2.5e-3, n, n_pt, rep.km.joint_chamber, *fac, tmp)
    R.factor(*fac_args)
    t_factor = best_of(lambda: R.factor(*fac_args))
    sol_args = (st.jac, st.off, 2.5e-3, n, n_pt, *fac, b, u, tmp)
    t_solve = best_of(lambda: R.solve(*sol_args))
    print(
        f"\n== 6. the compiled RODAS3 over the whole replay (0-{span:.1f} s)\n  costs at a load-test"
        f" contact state: Jacobian {t_jac * 1e6:.2f} us, factorisation {t_factor * 1e6:.2f} us,"
        f" one solve {t_solve * 1e6:.2f} us, one evaluation {t_rhs_s * 1e6:.2f} us\n  RK4 at 1 ms "
        f"(the kernel): x{span / rk4_wall:.0f}, error {np.abs(rk4_theta - ref).max():.2e} rad"
    )
    grasp_end = rep.segment(5.0)
    for bristle_m, rtol in ((1e-4, 3e-3), (1e-2, 3e-3), (1e-2, 5e-4), (1.0, 1e-3), (1.0, 5e-4)):
        st = R.Rodas3State(n, n_pt, rtol, rtol * R.error_scale(n, n_pt, bristle_m))
        wall = float("inf")
        for _ in range(2):
            st.reset()
            yy = x.copy()
            theta = np.empty((k1 - k0, 45))
            sch = _cut((rep.dts, rep.drives, rep.mounted), slice(k0, k1))
            start = time.perf_counter()
            R.integrate_schedule_rodas3(yy, sch[0], rep.km.fp, sch[1], sch[2], *rep.args,
                                        *st.args(), theta)  # fmt: skip
            wall = min(wall, time.perf_counter() - start)
        total = st.counts.copy()
        st.reset()
        yy = x.copy()
        sch = _cut((rep.dts, rep.drives, rep.mounted), slice(0, grasp_end))
        R.integrate_schedule_rodas3(yy, sch[0], rep.km.fp, sch[1], sch[2], *rep.args,
                                    *st.args(), np.empty((grasp_end, 45)))  # fmt: skip
        early = st.counts.copy()
        late = total - early
        t_grasp = rep.t[grasp_end]
        error = np.abs(theta - ref).max()
        print(
            f"  bristle scale {bristle_m:g} m, rtol {rtol:.0e}: error {error:.2e} rad, "
            f"x{span / wall:.0f}; steps/s accepted + rejected: grasp (0-{t_grasp:.0f} s) "
            f"{early[0] / t_grasp:.0f} + {early[1] / t_grasp:.0f}, load test "
            f"{late[0] / (span - t_grasp):.0f} + {late[1] / (span - t_grasp):.0f}"
            + ("" if error <= 1e-3 else "  [misses 1e-3 rad]")
        )
    # the free fingers: the response-time test (no sphere), against RK4 in the same run
    sch = capture_schedule(sequence="response_time_test")
    schedule = (sch["dts"], sch["drives"], sch["mounted"])
    span = float(sch["dts"].sum())
    ref = _replay(sch["params"], sch["x0"], schedule, 10)[0]
    theta, wall, _, _ = _replay(sch["params"], sch["x0"], schedule)
    wall = min(wall, _replay(sch["params"], sch["x0"], schedule)[1])
    print(
        f"  the response-time test ({span:.1f} s, fingers free): RK4 x{span / wall:.0f}, "
        f"error {np.abs(theta - ref).max():.2e} rad"
    )
    km = EGripperPlant(sch["params"]).kernel_model()
    for rtol in (1e-3, 3e-4):
        st = R.Rodas3State(n, n_pt, rtol, rtol * R.error_scale(n, n_pt))
        wall = float("inf")
        for _ in range(2):
            st.reset()
            yy = sch["x0"].copy()
            theta = np.empty((sch["dts"].size, 45))
            start = time.perf_counter()
            R.integrate_schedule_rodas3(yy, sch["dts"], km.fp, sch["drives"], sch["mounted"],
                                        *km.args(), *st.args(), theta)  # fmt: skip
            wall = min(wall, time.perf_counter() - start)
        print(
            f"  RODAS3 rtol {rtol:.0e} (bristle scale 1e-2 m): x{span / wall:.0f}, error "
            f"{np.abs(theta - ref).max():.2e} rad, {st.counts[0] / span:.0f} + "
            f"{st.counts[1] / span:.0f} steps/s"
        )


def rhs_cost(rep: Replay, k0: int, k1: int) -> float:
    """Wall time of one right-hand-side evaluation inside the kernel's RK4 loop [s] (the replay
    of segments [k0, k1) divided by its 4 evaluations per step; best of 3)."""
    x = rep.x0.copy()
    rep.advance(x, 0, k0)
    best = float("inf")
    for _ in range(3):
        _, wall, steps, _ = rep.replay(x, k0, k1)
        best = min(best, wall / (4 * steps))
    return best


def floor(t_rhs_s: float) -> None:
    from numba import njit

    @njit(cache=False, error_model="numpy")
    def parts(n, which, th, p, q, u, tab, b1, b2, out):  # noqa: ANN001, ANN202
        for _ in range(n):
            th[0] += 1e-12
            p[0] += 1e-12
            q[0] += 1e-12
            u[0] += 1e-12
            s = 0.0
            if which == 0 or which == 4:  # the joint chains' unit vectors (001 Eq. (15)-(16))
                for f in range(3):
                    ang = 0.0
                    for j in range(15):
                        ang += th[f * 15 + j]
                        s += math.cos(ang) + math.sin(ang)
            if which == 1 or which == 4:  # 10 orifice flows (001 Eq. (21)-(22))
                for c in range(10):
                    ls = math.log(p[c])
                    s += math.sqrt(max(math.exp(1.43 * ls) - math.exp(1.71 * ls), 0.0))
            if which == 2 or which == 4:  # 93 contact distances
                for i in range(93):
                    s += math.sqrt(q[i] * q[i] + q[i + 93] * q[i + 93])
            if which == 3 or which == 4:  # 45 degree-14 Clenshaw recurrences
                for i in range(45):
                    b1[i] = 0.0
                    b2[i] = 0.0
                for k in range(14, 0, -1):
                    for i in range(45):
                        b0 = tab[i, k] + 2.0 * u[i] * b1[i] - b2[i]
                        b2[i] = b1[i]
                        b1[i] = b0
                for i in range(45):
                    s += tab[i, 0] + u[i] * b1[i] - b2[i]
            out[0] += s

    rng = np.random.default_rng(0)
    data = (
        rng.random(45) * 0.1,
        rng.random(10) * 0.5 + 0.3,
        rng.random(186),
        rng.random(45) * 2 - 1,
        rng.random((45, 15)),
        np.zeros(45),
        np.zeros(45),
        np.zeros(1),
    )
    names = ("45 cos+sin", "10 orifices", "93 sqrt", "45 Clenshaw(14)", "all four")
    print("\n== 4. arithmetic floor of one right-hand side (compiled, best of 3)")
    for which, name in enumerate(names):
        parts(10, which, *data)
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            parts(100_000, which, *data)
            best = min(best, (time.perf_counter() - start) / 100_000)
        print(f"  {name:16s} {best * 1e6:5.2f} us")
    print(
        f"  the whole compiled evaluation (RK4 over the span): {t_rhs_s * 1e6:.2f} us; x200 with RK4 at "
        "1 ms (4 evaluations per simulated ms) needs <= 1.25 us"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--eig", action="store_true")
    ap.add_argument("--rk4", action="store_true")
    ap.add_argument("--stiff", action="store_true")
    ap.add_argument("--floor", action="store_true")
    ap.add_argument(
        "--rosenbrock", action="store_true", help="Rosenbrock methods, exact J (slow: ~4 min)"
    )
    ap.add_argument("--rodas3", action="store_true", help="the compiled RODAS3 plant (~1 min)")
    ap.add_argument("--span", nargs=2, type=float, default=(2.0, 4.0), metavar=("T0", "T1"))
    ap.add_argument("--points", type=int, default=12, help="states of the eigenvalue scan")
    a = ap.parse_args()
    every = not (a.eig or a.rk4 or a.stiff or a.floor or a.rosenbrock or a.rodas3)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()}")
    rep = Replay(until_s=max(a.span[1] + 0.1, 16.0 if (every or a.eig) else 0.0))
    k0, k1 = rep.segment(a.span[0]), rep.segment(a.span[1])
    t_rhs = rhs_cost(rep, k0, k1)
    if every or a.eig:
        eig(rep, a.points)
    ref = rk4(rep, k0, k1) if (every or a.rk4 or a.stiff or a.rosenbrock) else None
    if every or a.stiff:
        stiff(rep, k0, k1, ref, t_rhs)
    if every or a.floor:
        floor(t_rhs)
    if every or a.rosenbrock:
        rosenbrock(rep, k0, k1, ref, t_rhs)
    if every or a.rodas3:
        rodas3(t_rhs)
    print(f"\nload average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
