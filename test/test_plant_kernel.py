"""The compiled plant kernel (models/egripper_kernel.py) against the numpy reference and
closed-form systems; the regulator main stage + hose (models/regulator.py) inside the plant."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from soft_gripper_ros.devices.valves import ValveChannel, load_valve_channels
from soft_gripper_ros.models.constants import P_ATM_PA
from soft_gripper_ros.models.egripper import CHANNEL_NAMES, EGripperPlant
from soft_gripper_ros.models.egripper_kernel import (
    F_MOUNTED,
    _quadrature_moment,
    integrate,
    integrate_batch,
    rhs,
)
from soft_gripper_ros.models.integrators import substeps
from soft_gripper_ros.models.regulator import ValveDrive, iso6358_flow_kg_s
from soft_gripper_ros.sim.config import load_bench_config, model_config, plant_params

TICK_S = 0.002


@pytest.fixture(scope="module")
def params():  # noqa: ANN201
    return plant_params(load_bench_config())


def drives(set_kpa: float, charge: bool = True) -> list[ValveDrive]:
    """The configured valve channels after settling at a set pressure (fingers; load vented)."""
    section = model_config(load_bench_config())["valves"]
    specs = load_valve_channels(section, CHANNEL_NAMES)
    out = []
    for ch in CHANNEL_NAMES:
        dev = ValveChannel(specs[ch], ch)
        if ch != "load":
            dev.write_setpoint(set_kpa * 1e3)
            dev.write_directional(charge)
        for _ in range(200):
            dev.step(TICK_S, P_ATM_PA)
        out.append(dev.drive())
    return out


def run(plant: EGripperPlant, seconds: float) -> None:
    for _ in range(int(round(seconds / TICK_S))):
        plant.step(TICK_S)


def compare_rhs(plant: EGripperPlant) -> None:
    """Compiled RHS == numpy RHS, to 1e-12 of each block's scale (for the joint accelerations:
    the driving moment M_p / J of the joint, as round-off of the sums scales with it)."""
    x = plant.state()
    km = plant.kernel_model()
    ref = plant.derivatives(0.0, x)
    out = np.empty_like(x)
    rhs(x, out, km.fp, plant.drive_matrix, *km.args())
    drive_scale = np.max(np.abs(x[:9] - P_ATM_PA).max() * km.joint[:, 2] / km.joint[:, 0])
    blocks = {
        "pressure": (slice(0, 10), np.abs(ref[:10]).max()),
        "theta": (slice(10, 55), np.abs(ref[10:55]).max()),
        "omega": (slice(55, 100), max(np.abs(ref[55:100]).max(), drive_scale)),
        "mechanics": (slice(100, 196), np.abs(ref[100:196]).max()),
        "hose": (slice(196, 200), np.abs(ref[196:200]).max()),
    }
    for name, (sl, scale) in blocks.items():
        err = np.abs(out[sl] - ref[sl]).max()
        assert err <= 1e-12 * max(scale, 1e-300), (name, err, scale)


def test_compiled_rhs_equals_numpy_free_fingers(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    plant.set_drives(drives(120.0))
    run(plant, 0.1)  # filling, fingers moving
    compare_rhs(plant)


def test_compiled_rhs_equals_numpy_in_contact(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_drives(drives(150.0))
    run(plant, 0.6)
    assert plant.outputs().in_contact.sum() >= 3
    compare_rhs(plant)


def test_compiled_rhs_equals_numpy_with_legacy_ports(params) -> None:  # noqa: ANN001
    from soft_gripper_ros.devices.valves import PortState

    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    plant.set_ports([PortState(P_ATM_PA + 8e4, 1e-6, P_ATM_PA, 0.0)] * 10)
    run(plant, 0.05)
    compare_rhs(plant)


def test_moment_table_matches_the_quadrature(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)  # no contact torque: the joint acceleration is -M_theta / J
    km = plant.kernel_model()
    quad = plant._quadrature
    lo, width, n = km.fp[41], km.fp[42], int(km.fp[43])
    rng = np.random.default_rng(3)
    for joint in (0, 5, 10):  # root, middle, tip segments
        theta = rng.uniform(lo, lo + n * width, 400)
        exact = _quadrature_moment(quad._y_over_l[joint], quad._wy[joint], theta, quad)
        x = np.zeros(plant.n_states)
        x[:10] = P_ATM_PA
        x[196:] = P_ATM_PA
        worst = 0.0
        for th, m in zip(theta, exact, strict=True):
            x[10 + joint] = th
            out = np.empty_like(x)
            rhs(x, out, km.fp, plant.drive_matrix, *km.args())
            worst = max(worst, abs(-out[55 + joint] * km.joint[joint, 0] - m))
        assert worst <= 1e-13 * np.abs(exact).max()


def test_compiled_step_equals_the_numpy_step(params) -> None:  # noqa: ANN001
    a = EGripperPlant(params, compiled=False)
    b = EGripperPlant(params)
    assert b.compiled and not a.compiled
    for p in (a, b):
        p.set_object_mounted(False)
        p.set_drives(drives(90.0))
        run(p, 0.2)
        p.step(0.0013)  # not a multiple of the substep
    assert a.time_s == pytest.approx(b.time_s, abs=1e-12)
    np.testing.assert_allclose(b.state()[10:55], a.state()[10:55], rtol=0, atol=1e-11)
    np.testing.assert_allclose(b.state()[:10], a.state()[:10], rtol=1e-12)


def test_compiled_runs_are_bit_identical(params) -> None:  # noqa: ANN001
    states = []
    for _ in range(2):
        p = EGripperPlant(params)
        p.set_drives(drives(150.0))
        run(p, 0.3)
        states.append(p.state())
    assert np.array_equal(states[0], states[1])


def test_batch_equals_single_grippers(params) -> None:  # noqa: ANN001
    p = EGripperPlant(params)
    p.set_drives(drives(100.0))
    km = p.kernel_model()
    x0 = p.state()
    single = x0.copy()
    for _ in range(50):
        integrate(single, TICK_S, km.fp, p.drive_matrix, *km.args())
    xs = np.ascontiguousarray(np.tile(x0, (3, 1)))
    per = np.ascontiguousarray(np.tile(p.drive_matrix, (3, 1, 1)))
    for _ in range(50):
        integrate_batch(xs, TICK_S, km.fp, per, *km.args())
    for g in range(3):
        assert np.array_equal(xs[g], single)


# ---- closed-form systems through the compiled RK4 loop ---------------------------------------


def rk4_factor(z: complex | np.ndarray) -> complex | np.ndarray:
    """RK4's amplification R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (exact for linear systems)."""
    eye = np.eye(z.shape[0]) if isinstance(z, np.ndarray) else 1.0
    z2 = z @ z if isinstance(z, np.ndarray) else z * z
    z3 = z2 @ z if isinstance(z, np.ndarray) else z2 * z
    z4 = z3 @ z if isinstance(z, np.ndarray) else z3 * z
    return eye + z + z2 / 2 + z3 / 6 + z4 / 24


def test_kernel_rk4_first_order_lag_closed_form(params) -> None:  # noqa: ANN001
    """Out of contact every bristle relaxes as a first-order lag z' = -z / tau: the compiled
    loop reproduces RK4's recurrence R(-h/tau)^k exactly and the closed form exp(-t/tau) within
    RK4's error bound |R(z)^k - e^(kz)| (h = substep_s)."""
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    km = plant.kernel_model()
    tau = params.mechanics.bristle_relax_time_s
    x = plant.state()
    x[103:196] = 1e-4
    # the tick's substeps: its first split in start_substeps parts (config: 2), its last shortened
    assert params.start_substeps > 1
    hs = substeps(TICK_S, params.substep_s, params.start_substeps) * 5
    steps = 0
    for _ in range(5):
        steps += integrate(x, TICK_S, km.fp, plant.drive_matrix, *km.args())
    assert steps == len(hs)
    factor = math.prod(rk4_factor(-h / tau) for h in hs)
    np.testing.assert_allclose(x[103:196], 1e-4 * factor, rtol=1e-12)
    exact = 1e-4 * math.exp(-5 * TICK_S / tau)
    bound = 1e-4 * abs(factor - math.exp(-5 * TICK_S / tau))
    assert abs(x[103] - exact) <= bound * (1 + 1e-9)
    assert bound <= 0.01 * 1e-4  # the stated bound: < 1 % of the initial value


@pytest.mark.parametrize("split", [1, 2, 3])
@pytest.mark.parametrize("dt", [0.02, 0.017, 0.003, 0.01 / 7, 2e-4])
def test_kernel_cuts_a_step_as_integrators_substeps(params, split: int, dt: float) -> None:  # noqa: ANN001
    """The compiled loop takes exactly the substeps integrators.substeps(dt, h, start_substeps)
    lists (the first split, the rest, the last shortened): the bristle lag's RK4 recurrence
    over those sizes to 1e-12, and their number."""
    from soft_gripper_ros.models.egripper_kernel import F_START_SPLIT

    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    km = plant.kernel_model()
    km.fp[F_START_SPLIT] = float(split)
    tau = params.mechanics.bristle_relax_time_s
    x = plant.state()
    x[103:196] = 1e-4
    hs = substeps(dt, params.substep_s, split)
    assert integrate(x, dt, km.fp, plant.drive_matrix, *km.args()) == len(hs)
    factor = math.prod(rk4_factor(-h / tau) for h in hs)
    np.testing.assert_allclose(x[103:196], 1e-4 * factor, rtol=1e-12)


def test_kernel_rk4_damped_oscillator_closed_form(params) -> None:  # noqa: ANN001
    """The rig servo near the seat is a damped oscillator: s'' = (-v s / tol - s') / tau_rig.
    Compiled loop == RK4's matrix recurrence; against expm(A t) within 1e-3 of the amplitude."""
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    km = plant.kernel_model()
    km.fp[F_MOUNTED] = 0.0
    mp = params.mechanics
    a = np.array(
        [
            [0.0, 1.0],
            [
                -mp.reseat_speed_m_s / (mp.seat_tolerance_m * mp.rig_time_constant_s),
                -1.0 / mp.rig_time_constant_s,
            ],
        ]
    )
    x = plant.state()
    s0 = np.array([0.5 * mp.seat_tolerance_m, 0.0])
    x[100:102] = s0
    hs = substeps(TICK_S, params.substep_s, params.start_substeps) * 10
    steps = 0
    for _ in range(10):
        steps += integrate(x, TICK_S, km.fp, plant.drive_matrix, *km.args())
    assert steps == len(hs)
    expected = s0
    for h in hs:
        expected = rk4_factor(h * a) @ expected
    np.testing.assert_allclose(x[100:102], expected, rtol=1e-10, atol=1e-18)
    exact = expm(a * 10 * TICK_S) @ s0
    assert abs(x[100] - exact[0]) <= 1e-3 * s0[0]


# ---- the regulator main stage, hose and directional valve ------------------------------------


def test_regulator_holds_its_outlet_at_the_set_pressure(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    plant.set_drives(drives(100.0, charge=False))  # directional vented: hose dead-ended
    run(plant, 0.3)
    hose = plant.state()[plant.hose_slice]
    offset = plant.drives()[0].relief_offset_pa
    assert np.all(hose[:3] >= P_ATM_PA + 100e3 - 1.0)
    assert np.all(hose[:3] <= P_ATM_PA + 100e3 + offset + 1.0)
    np.testing.assert_allclose(plant.state()[:9], P_ATM_PA, atol=1.0)  # chambers vented


def test_charged_chambers_settle_without_ripple(params) -> None:  # noqa: ANN001
    """001 Table 2 protocol at 150 kPa: after the fill, the last 100 ms of a 0.6 s hold hold
    still (<= 0.5 kPa and 0.3 deg peak to peak, issue 6)."""
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    plant.set_drives(drives(150.0, charge=False))
    run(plant, 0.15)  # the regulator settles on the dead-ended hose (the test's settle_s)
    plant.set_drives(drives(150.0))
    p, a = [], []
    for _ in range(300):
        plant.step(TICK_S)
        out = plant.outputs()
        p.append(out.chamber_pressure_pa[:9].copy())
        a.append(out.segment_angle_rad.reshape(-1).copy())
    p, a = np.array(p[-50:]), np.array(a[-50:])
    assert (p.max(0) - p.min(0)).max() <= 500.0
    assert np.degrees((a.max(0) - a.min(0)).max()) <= 0.3
    np.testing.assert_allclose(p[-1], P_ATM_PA + 150e3, atol=600.0)


def test_relief_vents_an_outlet_above_the_set_pressure(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    x = plant.state()
    x[plant.hose_slice] = P_ATM_PA + 200e3
    plant.set_state(x)
    plant.set_drives(drives(50.0, charge=False))
    run(plant, 0.5)
    hose = plant.state()[plant.hose_slice][:3]
    assert np.all(hose <= P_ATM_PA + 50e3 + plant.drives()[0].relief_offset_pa + 50.0)


def test_iso6358_law_choked_subsonic_and_laminar() -> None:
    c, b, lam = 1e-9, 0.3, 0.99
    choked = iso6358_flow_kg_s(5e5, 1e5, c, b, lam)
    assert float(choked) == pytest.approx(c * 5e5 * 1.185 * math.sqrt(293.15 / 298.5), rel=1e-12)
    assert float(iso6358_flow_kg_s(1e5, 5e5, c, b, lam)) == pytest.approx(-float(choked))
    # continuous at the laminar ratio, zero at equal pressures
    below = float(iso6358_flow_kg_s(1e5, 1e5 * (lam - 1e-9), c, b, lam))
    above = float(iso6358_flow_kg_s(1e5, 1e5 * (lam + 1e-9), c, b, lam))
    assert below == pytest.approx(above, rel=1e-6)
    assert float(iso6358_flow_kg_s(1e5, 1e5, c, b, lam)) == 0.0


def test_valve_drive_is_validated() -> None:
    from soft_gripper_ros.models.constants import ModelError

    good = ValveDrive.closed()
    with pytest.raises(ModelError, match="hose_volume_m3=0"):
        ValveDrive(**{**good.__dict__, "hose_volume_m3": 0.0})
    with pytest.raises(ModelError, match="set_pressure_pa=nan"):
        ValveDrive(**{**good.__dict__, "set_pressure_pa": float("nan")})


def compare_outputs(plant: EGripperPlant) -> None:
    """The compiled outputs (egripper_kernel.plant_output_arrays: the contact loop, the segment
    sums) == the numpy ones (a compiled=False plant at the same state:
    GraspMechanics.output_quantities and the numpy products), field by field, to 1e-12 of each
    quantity's scale."""
    import dataclasses

    ref_plant = EGripperPlant(plant.params, compiled=False)
    ref_plant.set_object_mounted(plant._mechanics.object_mounted)  # noqa: SLF001
    ref_plant.set_state(plant.state())
    got, ref = plant.outputs(), ref_plant.outputs()
    for field in dataclasses.fields(ref):
        if field.name == "time_s":  # (set_state does not carry the clock)
            continue
        a = np.asarray(getattr(got, field.name), dtype=np.float64)
        b = np.asarray(getattr(ref, field.name), dtype=np.float64)
        assert a.shape == b.shape, field.name
        scale = max(np.abs(b).max(initial=0.0), 1e-300)
        assert np.abs(a - b).max(initial=0.0) <= 1e-12 * scale, (field.name, a, b)


def test_compiled_outputs_equal_numpy_free_and_in_contact(params) -> None:  # noqa: ANN001
    plant = EGripperPlant(params)
    plant.set_object_mounted(False)
    plant.set_drives(drives(120.0))
    run(plant, 0.1)
    compare_outputs(plant)
    plant = EGripperPlant(params)
    plant.set_drives(drives(150.0))
    contact_seen = 0
    for _ in range(8):  # approach, first touch, squeezing
        run(plant, 0.1)
        compare_outputs(plant)
        contact_seen += int(plant.outputs().in_contact.sum())
    assert contact_seen >= 3 and plant.outputs().grip_capacity_n > 0.0


def test_compiled_substep_plan_equals_integrators_substeps() -> None:
    """compiled_steps.substep_plan (every kernel's split) cuts dt as integrators.substeps."""
    from soft_gripper_ros.models.compiled_steps import substep_plan
    from soft_gripper_ros.models.integrators import substeps

    cases = [(0.0, 1e-3), (0.01, 1e-3), (0.0037, 1e-3), (0.01 + 1e-13, 1e-3), (0.01 - 1e-13, 1e-3),
             (5e-4, 1e-3), (1.0, 2e-3), (0.3, 7e-4)]  # fmt: skip
    for dt, h in cases:
        want = substeps(dt, h)
        steps, last = substep_plan(dt, h)
        assert steps == len(want), (dt, h)
        if want:
            assert want[:-1] == [h] * (steps - 1)
            assert last == want[-1], (dt, h, last, want[-1])


def test_compiled_split_plan_equals_integrators_substeps() -> None:
    """compiled_steps.split_plan (the E-Gripper kernel's cut with its first substep split)
    cuts dt as integrators.substeps(dt, h, n): the same sizes, in the same order."""
    from soft_gripper_ros.models.compiled_steps import split_plan
    from soft_gripper_ros.models.integrators import substeps

    h = 0.01 / 7
    for dt in (0.0, 0.02, 0.017, 0.003, h, h * (1 + 1e-12), 2e-4, 0.02 + 1e-13):
        for n in (1, 2, 3):
            n_head, h_head, n_rest, last = split_plan(dt, h, n)
            got = [h_head] * n_head + [h] * max(n_rest - 1, 0) + ([last] if n_rest else [])
            assert got == substeps(dt, h, n), (dt, n, got)
