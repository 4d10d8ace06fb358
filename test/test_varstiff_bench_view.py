"""The variable-stiffness bench's 3-D view: the plant's finger centerlines (002 Sec. 4 constant
curvature) and container centre, and the ``varstiff_shape_view`` participant drawing them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.models.varstiff import VarStiffPlant
from soft_gripper_ros.sim.gripper_bench import GripperBench
from soft_gripper_ros.sim.participants.base import TickInfo
from soft_gripper_ros.sim.participants.grippers import (
    VARSTIFF_ROLES,
    BuildOptions,
    build_participant,
    load_varstiff_bench,
    varstiff_params,
)
from soft_gripper_ros.sim.participants.ports import TickInputs
from soft_gripper_ros.sim.participants.shape_view import ShapeView
from soft_gripper_ros.sim.participants.varstiff_plant import (
    CENTERLINE_TOPIC,
    CONTAINER_POSE_TOPIC,
    CONTAINER_TOPIC,
    JOINT_STATES_TOPIC,
    MOUNT_RADIUS_M,
    VarStiffPlantParticipant,
    container_centre_m,
    container_diameter_m,
    finger_centerlines_m,
)

CFG = load_varstiff_bench()
PARAMS = varstiff_params(CFG)
L0 = PARAMS.geometry.length_m
SHAPE = "/varstiff/shape"
VIEW_S = 0.6
"""Simulated seconds of the bench run (the 60 kPa fill bends the finger past 0.5 rad)."""


@pytest.mark.parametrize("theta", [0.0, 1e-12, 0.3, 1.2, -0.2])
def test_centerlines_are_the_constant_curvature_arcs(theta: float) -> None:
    n, per = 4, 201
    pts = finger_centerlines_m(theta, L0, n, MOUNT_RADIUS_M, per).reshape(n, per, 3)
    # closed form of the arc's end: axial L0 sin(th)/th, inwards L0 (1 - cos th)/th
    axial = L0 if abs(theta) < 1e-9 else L0 * math.sin(theta) / theta
    inward = 0.0 if abs(theta) < 1e-9 else L0 * (1.0 - math.cos(theta)) / theta
    for i, finger in enumerate(pts):
        phi = 2.0 * math.pi * i / n
        radial = np.array([math.cos(phi), math.sin(phi), 0.0])
        np.testing.assert_allclose(finger[0], MOUNT_RADIUS_M * radial, atol=1e-15)
        tip = MOUNT_RADIUS_M * radial - axial * np.array([0.0, 0.0, 1.0]) - inward * radial
        np.testing.assert_allclose(finger[-1], tip, atol=1e-12)
        # inextensible neutral axis: the arc keeps its length L0 (chords of 200 pieces)
        length = float(np.sum(np.linalg.norm(np.diff(finger, axis=0), axis=1)))
        assert length == pytest.approx(L0, rel=2e-5)
        # one plane per finger (the axis and the root), constant curvature: every point at
        # the same distance from the centre of curvature
        normal = np.cross(radial, [0.0, 0.0, 1.0])
        np.testing.assert_allclose(finger @ normal, 0.0, atol=1e-15)
        if abs(theta) > 1e-6:
            centre = MOUNT_RADIUS_M * radial - (L0 / theta) * radial
            r = np.linalg.norm(finger - centre, axis=1)
            np.testing.assert_allclose(r, abs(L0 / theta), rtol=1e-12)


def test_container_sits_where_the_fingertips_touch_it() -> None:
    general = VarStiffPlant(PARAMS.with_mode("general"))
    theta_c = general.contact_angle_rad
    tips = finger_centerlines_m(theta_c, L0, 4, MOUNT_RADIUS_M, 21).reshape(4, 21, 3)[:, -1]
    centre = np.array(container_centre_m(theta_c, L0))
    d = container_diameter_m(theta_c, L0, MOUNT_RADIUS_M)
    for tip in tips:
        assert tip[2] == pytest.approx(centre[2], abs=1e-15)  # at the fingertips' depth
        assert math.hypot(tip[0], tip[1]) == pytest.approx(d / 2.0, abs=1e-12)  # touching


def _tick(k: int) -> TickInfo:
    return TickInfo(k, k * 10_000_000, 10_000_000 if k else 0)


def test_the_plant_publishes_the_view_at_its_period_and_the_container_until_lost() -> None:
    plant = VarStiffPlantParticipant(PARAMS, centerline_every_ticks=4)
    specs = {s.topic: s for s in plant.outputs()}
    assert specs[CENTERLINE_TOPIC].every_ticks == specs[CONTAINER_POSE_TOPIC].every_ticks == 4
    seen = {}
    for k in range(9):
        inputs = TickInputs([(CONTAINER_TOPIC, True)] if k == 5 else [])
        for p in plant.step(_tick(k), inputs):
            seen.setdefault(p.topic, []).append((k, p.value))
    assert [k for k, _ in seen[CENTERLINE_TOPIC]] == [0, 4, 8]
    assert [k for k, _ in seen[CONTAINER_POSE_TOPIC]] == [0, 4, 8]
    (_, straight) = seen[CENTERLINE_TOPIC][0]
    assert len(straight.xyz_m) == 4 * 21 and straight.frame_id == "palm"
    assert all(math.isnan(v) for v in seen[CONTAINER_POSE_TOPIC][1][1].xyz_m[0])  # none yet
    theta_c = plant.rig.plant.contact_angle_rad
    assert seen[CONTAINER_POSE_TOPIC][2][1].xyz_m[0] == pytest.approx(
        container_centre_m(theta_c, L0)
    )
    plant.rig.dropped = True  # a lost container is no longer drawn
    (pose,) = [p.value for p in plant.step(_tick(12), TickInputs()) if p.topic.endswith("pose")]
    assert all(math.isnan(v) for v in pose.xyz_m[0])
    with pytest.raises(ModelError, match="centerline_every_ticks=0"):
        VarStiffPlantParticipant(PARAMS, centerline_every_ticks=0)


@pytest.fixture(scope="module")
def run():
    bench = GripperBench(
        "varstiff",
        config=CFG,
        options=BuildOptions(autostart=("stiffen_and_hold",), seed=1),
        record_topics=(SHAPE, CENTERLINE_TOPIC, JOINT_STATES_TOPIC),
    )
    bench.run(max_sim_time_s=VIEW_S)
    return bench


def test_the_shape_view_is_a_role_of_the_bench_and_draws_the_plant(run) -> None:
    assert ("shape_view", "varstiff_shape_view") in VARSTIFF_ROLES
    view = build_participant("shape_view", CFG, BuildOptions())
    assert isinstance(view, ShapeView) and view.every == 4 and view.topic == SHAPE
    rec = run.recorded  # (tick, value)
    angle = {v.stamp_ns: v.position[0] for _, v in rec[JOINT_STATES_TOPIC]}
    lines = {v.stamp_ns: v for _, v in rec[CENTERLINE_TOPIC]}
    # every 4 ticks (0.04 s), from tick 0 to the end
    assert [k for k, _ in rec[SHAPE]] == [k for k, _ in rec[CENTERLINE_TOPIC]]
    assert [k for k, _ in rec[SHAPE]] == list(range(0, round(VIEW_S / 0.01) + 1, 4))
    assert max(angle.values()) > 0.5  # the finger bent during the run
    for stamp, points in lines.items():  # the centerline is the model's at that tick's angle
        want = finger_centerlines_m(angle[stamp], L0, PARAMS.load.n_fingers)
        np.testing.assert_allclose(np.array(points.xyz_m), want, atol=1e-15)
    assert not rec[SHAPE][0][1].shapes  # tick 0: no centerline received yet
    drawn = 0
    for k, shapes in rec[SHAPE][1:]:
        assert shapes.frame_id == "palm"
        # the newest complete centerline: the one of 4 ticks before (next tick)
        assert shapes.stamp_ns == (k - 4) * 10_000_000
        src = lines[shapes.stamp_ns]
        strips = {s.ns: s for s in shapes.shapes if s.type == "line_strip"}
        assert sorted(strips) == [f"finger/f{i}" for i in range(PARAMS.load.n_fingers)]
        pts = np.array(src.xyz_m).reshape(PARAMS.load.n_fingers, -1, 3)
        for i in range(PARAMS.load.n_fingers):
            np.testing.assert_allclose(np.array(strips[f"finger/f{i}"].points_m), pts[i])
        assert not [s for s in shapes.shapes if s.ns == "object"]  # no container in this test
        drawn += 1
    assert drawn == len(rec[SHAPE]) - 1


def test_a_shape_view_section_overrides_the_derived_view_and_the_plant_follows() -> None:
    cfg = {**CFG, "shape_view": {"period_s": 0.08}}
    view = build_participant("shape_view", cfg, BuildOptions())
    assert view.every == 8 and view.frame_id == "palm"
    assert view.object is not None and view.object.topic == CONTAINER_POSE_TOPIC
    assert view.object.shape == "cylinder"
    general = VarStiffPlant(PARAMS.with_mode("general"))
    assert view.object.size_m[0] == pytest.approx(
        container_diameter_m(general.contact_angle_rad, L0, MOUNT_RADIUS_M)
    )
    plant = build_participant("plant", cfg, BuildOptions())
    specs = {s.topic: s for s in plant.outputs()}
    assert specs[CENTERLINE_TOPIC].every_ticks == specs[CONTAINER_POSE_TOPIC].every_ticks == 8
