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

    .venv/bin/python bench/plant_limits.py [--eig] [--rk4] [--stiff] [--floor] [--rosw]
        [--span 2.0 4.0]

(no option: all five). 5. **A linearly implicit W-method** (``--rosw``): ROS2 with the central-difference
Jacobian per drive segment, at 1 to 20 steps per segment, and with J = 0 (Heun's explicit
method) for comparison: the joint-angle error against the same reference. Figures of 2026-12-15 are in docs/PERFORMANCE.md.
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


def rosw(rep: Replay, k0: int, k1: int, ref: np.ndarray) -> None:
    """ROS2 (Verwer, Spee, Blom and Hundsdorfer 1999: a linearly implicit Rosenbrock-W method of
    order 2 for any matrix W = I - gamma h J, gamma = 1 + 1/sqrt(2)): two evaluations and two
    solves per step, no Newton iterations. J is the central-difference Jacobian at the start of
    each drive segment (or 0: then the method is Heun's, explicit)."""
    import warnings

    from scipy.linalg import lu_factor, lu_solve

    gamma = 1.0 + 1.0 / math.sqrt(2.0)
    span = rep.t[k1] - rep.t[k0]
    x = rep.x0.copy()
    rep.advance(x, 0, k0)
    print(f"\n== 5. a linearly implicit W-method (ROS2) over {rep.t[k0]:.2f}-{rep.t[k1]:.2f} s")
    for sub, use_jac in ((1, True), (4, True), (20, True), (20, False), (40, False)):
        y = x.copy()
        theta = np.empty((k1 - k0, 45))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for k in range(k0, k1):
                    rep.prepare(k)
                    jac = rep.jacobian(y, k) if use_jac else np.zeros((y.size, y.size))
                    h = rep.dts[k] / sub
                    lu = lu_factor(np.eye(y.size) - gamma * h * jac)
                    for _ in range(sub):
                        k1v = lu_solve(lu, rep.rhs(y, k))
                        k2v = lu_solve(lu, rep.rhs(y + h * k1v, k) - 2.0 * k1v)
                        y = y + 1.5 * h * k1v + 0.5 * h * k2v
                    theta[k - k0] = y[10:55]
            err = f"{np.abs(theta - ref).max():.2e} rad"
        except ValueError:  # lu_solve refuses a non-finite right-hand side
            err = "diverged"
        steps = sub * (k1 - k0) / span
        print(
            f"  {sub:2d} steps per segment ({steps:5.0f}/s, {2 * steps:5.0f} evaluations/s), "
            f"J = {'central differences' if use_jac else '0 (Heun)':19s}: error {err}"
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
    ap.add_argument("--rosw", action="store_true", help="the W-method prototype (slow: ~3 min)")
    ap.add_argument("--span", nargs=2, type=float, default=(2.0, 4.0), metavar=("T0", "T1"))
    ap.add_argument("--points", type=int, default=12, help="states of the eigenvalue scan")
    a = ap.parse_args()
    every = not (a.eig or a.rk4 or a.stiff or a.floor or a.rosw)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()}")
    rep = Replay(until_s=max(a.span[1] + 0.1, 16.0 if (every or a.eig) else 0.0))
    k0, k1 = rep.segment(a.span[0]), rep.segment(a.span[1])
    t_rhs = rhs_cost(rep, k0, k1)
    if every or a.eig:
        eig(rep, a.points)
    ref = rk4(rep, k0, k1) if (every or a.rk4 or a.stiff or a.rosw) else None
    if every or a.stiff:
        stiff(rep, k0, k1, ref, t_rhs)
    if every or a.floor:
        floor(t_rhs)
    if every or a.rosw:
        rosw(rep, k0, k1, ref)
    print(f"\nload average at the end {os.getloadavg()}")


if __name__ == "__main__":
    main()
