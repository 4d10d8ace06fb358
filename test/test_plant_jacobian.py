"""The analytic Jacobian of the compiled plant (models/egripper_jacobian.py) against central
differences of the compiled right-hand side, on the states of the benchmark's replay of the
sphere grasp and load test: fingers free, closing on the sphere, in contact with slip, and the
load test (relief venting the hoses, the rig pulling)."""

from __future__ import annotations

import numpy as np
import pytest

from soft_gripper_ros.models import egripper_jacobian as JM
from soft_gripper_ros.models import egripper_kernel as K
from soft_gripper_ros.models.egripper import EGripperPlant
from soft_gripper_ros.perf.plant import _cut, _replay, capture_schedule

PRESSURES = np.r_[0:10, 196:200]
BLOCKS = {
    "pressures": PRESSURES,
    "angles": np.r_[10:55],
    "rates": np.r_[55:100],
    "rig": np.r_[100:103],
    "bristles": np.r_[103:196],
}


@pytest.fixture(scope="module")
def replay():  # noqa: ANN201
    sch = capture_schedule(max_sim_time_s=16.0)
    t = np.concatenate([[0.0], np.cumsum(sch["dts"])])
    return sch, t, EGripperPlant(sch["params"]).kernel_model()


BRISTLES = frozenset(BLOCKS["bristles"].tolist())


def _rhs(x, km, drive):  # noqa: ANN001, ANN202
    out = np.empty(x.size)
    K.rhs(x, out, km.fp, drive, *km.args())
    return out


def _differences(x, km, drive):  # noqa: ANN001, ANN202
    jac = np.empty((x.size, x.size))
    for i in range(x.size):
        # the bristles (~10 um) by a step to their scale: 1e-7 m crossed a bristle's slip
        # limit in the load test (a kink, where central differences average the two sides)
        e = max(abs(x[i]), 1e-3 if i in BRISTLES else 1.0) * 1e-7
        up, down = x.copy(), x.copy()
        up[i] += e
        down[i] -= e
        jac[:, i] = (_rhs(up, km, drive) - _rhs(down, km, drive)) / (2 * e)
    return jac


@pytest.mark.parametrize("t_s", [0.5, 2.5, 3.5, 11.0, 15.3, 15.4, 15.5, 15.6, 15.7, 15.8])
def test_jacobian_equals_central_differences(replay, t_s: float) -> None:  # noqa: ANN001
    sch, t, km = replay
    k = int(np.searchsorted(t, t_s))
    x = sch["x0"].copy()
    _, _, _, x = _replay(sch["params"], x, _cut((sch["dts"], sch["drives"], sch["mounted"]),
                                                 slice(0, k)), 1.0)  # fmt: skip
    drive = sch["drives"][k]
    km.fp[K.F_MOUNTED] = sch["mounted"][k]
    K.apply_drive(drive, km.chamber)
    # off the regulators' exact set points (a kink: the Jacobian takes the open side there,
    # central differences average the two)
    x = x.copy()
    x[PRESSURES] += np.random.default_rng(int(t_s * 10)).uniform(50.0, 200.0, PRESSURES.size)
    # and inside the bristles' slip limit: a slipping bristle is held exactly at it (a kink of
    # the same kind; the load test's 50 Hz run has slipping bristles at 15.5 and 15.6 s)
    x[BLOCKS["bristles"]] *= 1.0 - 1e-6
    off = JM.layout(km.pt_link.shape[0], x.size)
    flat = np.empty(off[-1])
    JM.jacobian(x, flat, off, km.fp, drive, *km.args())
    got = JM.dense(flat, off, x.size, km.pt_link.shape[0], km.joint_chamber)
    want = _differences(x, km, drive)
    touching = int((np.abs(want[103:196, 10:100]).sum(axis=1) > 0).sum())
    if t_s in (3.5, 11.0):
        assert touching > 20, touching  # the contact blocks are exercised
    for rows_name, rows in BLOCKS.items():
        for cols_name, cols in BLOCKS.items():
            a = got[np.ix_(rows, cols)]
            b = want[np.ix_(rows, cols)]
            scale = max(np.abs(a).max(), np.abs(b).max())
            if scale == 0.0:
                continue
            err = np.abs(a - b).max() / scale
            assert err < 1e-6, (t_s, rows_name, cols_name, err, scale)


def test_jacobian_sees_a_wrong_model(replay) -> None:  # noqa: ANN001
    """The comparison above fails when the model differs (a contact stiffness 1 % off)."""
    sch, t, km = replay
    k = int(np.searchsorted(t, 11.0))
    _, _, _, x = _replay(sch["params"], sch["x0"].copy(), _cut(
        (sch["dts"], sch["drives"], sch["mounted"]), slice(0, k)), 1.0)  # fmt: skip
    drive = sch["drives"][k]
    km.fp[K.F_MOUNTED] = sch["mounted"][k]
    K.apply_drive(drive, km.chamber)
    off = JM.layout(km.pt_link.shape[0], x.size)
    flat = np.empty(off[-1])
    fp = km.fp.copy()
    fp[K.F_K] *= 1.01
    args = km.args()
    JM.jacobian(x, flat, off, fp, drive, *args)
    got = JM.dense(flat, off, x.size, km.pt_link.shape[0], km.joint_chamber)
    want = _differences(x, km, drive)
    rates, angles = BLOCKS["rates"], BLOCKS["angles"]
    a, b = got[np.ix_(rates, angles)], want[np.ix_(rates, angles)]
    assert np.abs(a - b).max() / np.abs(b).max() > 1e-4


@pytest.mark.parametrize("t_s", [0.5, 2.5, 5.2, 11.0])
def test_hose_stiffness_is_the_jacobians_hose_diagonal(replay, t_s: float) -> None:  # noqa: ANN001
    """The rates the hoses' ETDRK4 takes (egripper_kernel.hose_stiffness) are the diagonal of
    the hose block, clipped at 0, and equal central differences of the right-hand side."""
    sch, t, km = replay
    k = int(np.searchsorted(t, t_s))
    _, _, _, x = _replay(sch["params"], sch["x0"].copy(), _cut(
        (sch["dts"], sch["drives"], sch["mounted"]), slice(0, k)), 1.0)  # fmt: skip
    drive = sch["drives"][k]
    km.fp[K.F_MOUNTED] = sch["mounted"][k]
    K.apply_drive(drive, km.chamber)
    x = x.copy()
    x[PRESSURES] += np.random.default_rng(int(t_s * 10)).uniform(50.0, 200.0, PRESSURES.size)
    # and inside the bristles' slip limit: a slipping bristle is held exactly at it (a kink of
    # the same kind; the load test's 50 Hz run has slipping bristles at 15.5 and 15.6 s)
    x[BLOCKS["bristles"]] *= 1.0 - 1e-6
    rate = np.empty(4)
    K.hose_stiffness(x, km.fp, drive, km.chamber, rate, 0)
    off = JM.layout(km.pt_link.shape[0], x.size)
    flat = np.empty(off[-1])
    JM.jacobian(x, flat, off, km.fp, drive, *km.args())
    hoses = np.arange(x.size - 4, x.size)
    diag = JM.dense(flat, off, x.size, km.pt_link.shape[0], km.joint_chamber)[hoses, hoses]
    np.testing.assert_allclose(rate, np.minimum(diag, 0.0), rtol=1e-12)
    for i, h in enumerate(hoses):
        e = max(abs(x[h]), 1.0) * 1e-7
        up, down = x.copy(), x.copy()
        up[h] += e
        down[h] -= e
        fd = (_rhs(up, km, drive)[h] - _rhs(down, km, drive)[h]) / (2 * e)
        assert rate[i] == pytest.approx(min(fd, 0.0), rel=1e-6, abs=1e-6)
    if t_s > 1.0:  # (at 0.5 s the hoses are closed volumes: rate 0)
        assert rate.min() < -1e3  # the stiff modes ETDRK4 is there for
