"""The compiled RODAS3 of the plant (models/egripper_rosenbrock.py): its structured linear solve
against a dense one, closed-form linear systems, and the grasp against the kernel's RK4 at a
tenth of its step. (The design's speed is measured by ``bench/plant_limits.py --rodas3``: it does
not beat RK4 at the 1e-3 rad bound, docs/PERFORMANCE.md.)"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from soft_gripper_ros.models import egripper_jacobian as JM
from soft_gripper_ros.models import egripper_kernel as K
from soft_gripper_ros.models import egripper_rosenbrock as R
from soft_gripper_ros.models.egripper import EGripperPlant
from soft_gripper_ros.perf.plant import _cut, _replay, capture_schedule
from soft_gripper_ros.sim.config import load_bench_config, plant_params


@pytest.fixture(scope="module")
def replay():  # noqa: ANN201
    sch = capture_schedule(max_sim_time_s=4.0)
    t = np.concatenate([[0.0], np.cumsum(sch["dts"])])
    return sch, t, EGripperPlant(sch["params"]).kernel_model()


def _state_at(sch, t, km, t_s):  # noqa: ANN001, ANN202
    k = int(np.searchsorted(t, t_s))
    schedule = _cut((sch["dts"], sch["drives"], sch["mounted"]), slice(0, k))
    x = _replay(sch["params"], sch["x0"].copy(), schedule, 1.0)[3]
    km.fp[K.F_MOUNTED] = sch["mounted"][k]
    K.apply_drive(sch["drives"][k], km.chamber)
    return x, sch["drives"][k]


@pytest.mark.parametrize("g", [1e-4, 2.5e-3, 1e-2])
def test_structured_solve_equals_the_dense_solve(replay, g: float) -> None:  # noqa: ANN001
    sch, t, km = replay
    x, drive = _state_at(sch, t, km, 3.0)
    n, n_pt = x.size, km.pt_link.shape[0]
    st = R.Rodas3State(n, n_pt, 1e-3, R.error_scale(n, n_pt))
    JM.jacobian(x, st.jac, st.off, km.fp, drive, *km.args())
    dense = JM.dense(st.jac, st.off, n, n_pt, km.joint_chamber)
    assert (np.abs(dense[103:196, 10:100]).sum(axis=1) > 0).sum() > 20  # fingers in contact
    *fac, tmp = R.factor_buffers(n_pt)
    R.factor(st.jac, st.off, g, n, n_pt, km.joint_chamber, *fac, tmp)
    b = np.random.default_rng(0).standard_normal(n)
    u = np.empty(n)
    R.solve(st.jac, st.off, g, n, n_pt, *fac, b, u, tmp)
    want = np.linalg.solve(np.eye(n) - g * dense, b)
    assert np.abs(u - want).max() <= 1e-9 * np.abs(want).max()


def test_rig_servo_closed_form() -> None:
    """The rig servo near the seat is the linear oscillator s'' = (-v s / tol - s') / tau_rig
    (sphere removed): RODAS3 against expm(A t) within 1e-3 of the amplitude."""
    params = plant_params(load_bench_config())
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    km = plant.kernel_model()
    mp = params.mechanics
    a = np.array([[0.0, 1.0], [-mp.reseat_speed_m_s / (mp.seat_tolerance_m
                   * mp.rig_time_constant_s), -1.0 / mp.rig_time_constant_s]])  # fmt: skip
    x = plant.state()
    s0 = np.array([0.5 * mp.seat_tolerance_m, 0.0])
    x[100:102] = s0
    n, n_pt = x.size, km.pt_link.shape[0]
    st = R.Rodas3State(n, n_pt, 1e-4, 1e-4 * R.error_scale(n, n_pt))
    for _ in range(10):
        R.integrate_rodas3(x, 0.01, km.fp, plant.drive_matrix, *km.args(), *st.args())
    exact = expm(a * 0.1) @ s0
    assert abs(x[100] - exact[0]) <= 1e-3 * s0[0]
    assert st.counts[0] > 10  # it took steps (not one exact jump)


def test_grasp_follows_the_fine_reference_and_repeats(replay) -> None:  # noqa: ANN001
    """0-4 s of the sphere grasp (contact from ~1.2 s): within 1e-3 rad of RK4 at 0.1 ms, and
    two runs are bit-identical."""
    sch, t, km = replay
    schedule = (sch["dts"], sch["drives"], sch["mounted"])
    ref = _replay(sch["params"], sch["x0"].copy(), schedule, 10)[0]
    n, n_pt = sch["x0"].size, km.pt_link.shape[0]
    runs = []
    for _ in range(2):
        st = R.Rodas3State(n, n_pt, 5e-4, 5e-4 * R.error_scale(n, n_pt))
        x = sch["x0"].copy()
        theta = np.empty((sch["dts"].size, 45))
        R.integrate_schedule_rodas3(x, *_cut(schedule, slice(None))[:1], km.fp, sch["drives"],
                                    sch["mounted"], *km.args(), *st.args(), theta)  # fmt: skip
        runs.append(theta)
    assert np.abs(runs[0] - ref).max() <= 1e-3
    assert np.array_equal(runs[0], runs[1])
    assert math.isfinite(float(runs[0].sum()))
