"""The cavity stand's 3-D view: the plant's ``/cavity/centerline`` (003's unit-by-unit chain of
constant-curvature cavity units, models/cavity.py) and the ``cavity_shape_view`` participant."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from soft_gripper_ros.models.constants import ModelError
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.cavity_bench import (
    CavityBenchError,
    build_cavity,
    cavity_actuators,
    load_cavity_bench,
    validate_cavity_bench,
)
from soft_gripper_ros.sim.participants.cavity_plant import (
    CENTERLINE_TOPIC,
    TIPS_TOPIC,
    CavityPlantParticipant,
    CavityStand,
)
from soft_gripper_ros.sim.participants.grippers import CAVITY_ROLES, BuildOptions
from soft_gripper_ros.sim.participants.shape_view import ShapeView

CFG = load_cavity_bench()
SHAPE = "/cavity/shape"
TICKS = 33
"""Ticks of the bench run: the first 4 kPa load charges the chambers, the actuators bend."""


@pytest.fixture(scope="module")
def stand() -> CavityStand:
    return CavityStand(cavity_actuators(CFG))


def test_the_centerline_is_the_chain_of_unit_arcs_ending_at_the_tip(stand) -> None:
    x0 = stand.x.copy()
    try:
        for k, a in enumerate(stand.actuators):  # at rest: straight down from the mount
            g = a.params.geometry
            pts = stand.centerline_points_m(k)
            assert pts.shape == (g.n_units + 3, 3)
            np.testing.assert_allclose(pts[0], a.mount_m, atol=1e-15)
            np.testing.assert_allclose(pts[-1], np.add(a.mount_m, (0, 0, -g.length_m)), atol=1e-15)
        _, p, theta, _ = stand.split(stand.x)
        p[:] = 101_325.0 + np.array([4e3, 10e3, 16e3])  # chambers charged, bent to theta_eq
        theta[:] = stand.equilibrium_rad(p - 101_325.0)
        for k, a in enumerate(stand.actuators):
            g = a.params.geometry
            pts = stand.centerline_points_m(k)
            units = stand.unit_angles_rad(k)
            assert float(units.sum()) == pytest.approx(float(theta[k]), rel=1e-12)
            # the tip is the model's tip point A (/cavity/tips, /cavity/tip_displacement)
            np.testing.assert_allclose(
                pts[-1], stand.tip_point_m(k, *stand.tip_displacement_m(k)), atol=1e-15
            )
            # the chain: end blocks straight, unit k a constant-curvature arc of theta_k
            # (chord 2 (l / theta_k) sin(theta_k / 2)) whose heading adds up along the line
            assert np.all(pts[:, 1] == a.mount_m[1])  # one plane
            seg = np.diff(pts[:, [0, 2]], axis=0)
            chord = np.linalg.norm(seg, axis=1)
            assert chord[0] == pytest.approx(g.end_block_m) and chord[-1] == pytest.approx(
                g.end_block_m
            )
            lengths = [g.pitch_m] * (g.n_units - 1) + [g.unit_thickness_m]
            want = [2 * (ln / th) * math.sin(th / 2) for ln, th in zip(lengths, units, strict=True)]
            np.testing.assert_allclose(chord[1:-1], want, rtol=1e-12)
            heading = np.arctan2(seg[:, 0], -seg[:, 1])  # from -z towards +x
            assert heading[-1] == pytest.approx(float(theta[k]), abs=1e-12)  # tip block
            assert pts[-1, 0] - a.mount_m[0] > 0.02  # and it bent towards +x
    finally:
        stand.x[:] = x0


def test_plant_refuses_a_zero_period_and_unequal_point_counts(stand) -> None:
    with pytest.raises(ModelError, match="centerline_every_ticks=0"):
        CavityPlantParticipant(stand, centerline_every_ticks=0)
    (short,) = cavity_actuators(
        {**CFG, "actuators": CFG["actuators"][:1]}, {"geometry": {"n_units": 10}}
    )
    mixed = CavityStand([stand.actuators[1], replace(short, name="short")])
    with pytest.raises(ModelError, match="n_units"):
        CavityPlantParticipant(mixed)


def test_the_shape_view_section_is_validated() -> None:
    raw = copy.deepcopy(dict(CFG))
    raw["shape_view"]["centerlines"][0]["fingers"] = ["deg0", "deg5"]
    with pytest.raises(CavityBenchError, match=r"shape_view.centerlines\[0\].fingers"):
        validate_cavity_bench(raw, "cavity_bench.yaml")
    raw["shape_view"]["period_s"] = -1.0
    with pytest.raises(CavityBenchError, match="shape_view.period_s=-1.0"):
        validate_cavity_bench(raw, "cavity_bench.yaml")
    # a section without centerlines overrides the default view (one line per actuator)
    raw["shape_view"] = {"period_s": 0.08}
    validate_cavity_bench(raw, "cavity_bench.yaml")
    raw["plant"] = {**raw["plant"], "centerline_period_s": None}
    view = build_cavity("shape_view", raw, BuildOptions())
    assert view.every == 8 and view.frame_id == "stand"
    assert view.centerlines[0].fingers == ("deg0", "deg5", "hybrid")
    plant_specs = {s.topic: s for s in build_cavity("plant", raw, BuildOptions()).outputs()}
    assert plant_specs[CENTERLINE_TOPIC].every_ticks == 8  # the plant follows the view's period
    raw["shape_view"] = {"period_s": 0.08, "frame_id": ""}
    with pytest.raises(CavityBenchError, match="shape_view.frame_id"):
        validate_cavity_bench(raw, "cavity_bench.yaml")


def test_the_view_draws_every_actuator_at_its_period() -> None:
    assert [r for r, _ in CAVITY_ROLES].index("shape_view") == 3  # after plant and sensors
    opt = BuildOptions(autostart=("pressure_sweep",), seed=1)
    parts = [build_cavity(r, CFG, opt) for r, _ in CAVITY_ROLES]
    plant, view = parts[1], parts[3]
    assert isinstance(view, ShapeView) and view.topic == SHAPE and view.frame_id == "stand"
    assert view.every == 4
    out = {s.topic: s for s in plant.outputs()}
    assert out[CENTERLINE_TOPIC].every_ticks == 4
    graph = Graph(parts, 10_000_000, names=[n for _, n in CAVITY_ROLES])
    rec: dict[str, list] = {CENTERLINE_TOPIC: [], TIPS_TOPIC: [], SHAPE: []}
    for k in range(TICKS):
        for pubs in graph.step().values():
            for pub in pubs:
                if pub.topic in rec:
                    rec[pub.topic].append((k, pub.value))
    _check_view(rec, len(plant.stand.names))


def _check_view(rec: dict[str, list], n: int) -> None:
    assert [k for k, _ in rec[CENTERLINE_TOPIC]] == list(range(0, TICKS, 4))
    assert [k for k, _ in rec[SHAPE]] == list(range(0, TICKS, 4))
    tips = {v.stamp_ns: v for _, v in rec[TIPS_TOPIC]}
    lines = {v.stamp_ns: v for _, v in rec[CENTERLINE_TOPIC]}
    for stamp, line in lines.items():  # each actuator's last point is its tip point A
        pts = np.array(line.xyz_m).reshape(n, -1, 3)
        np.testing.assert_array_equal(pts[:, -1], np.array(tips[stamp].xyz_m))
    last = np.array(rec[CENTERLINE_TOPIC][-1][1].xyz_m).reshape(n, -1, 3)
    assert np.all(last[:, -1, 0] - last[:, 0, 0] > 0.005)  # the actuators bent
    for k, shapes in rec[SHAPE][1:]:
        assert shapes.stamp_ns == (k - 4) * 10_000_000 and shapes.frame_id == "stand"
        pts = np.array(lines[shapes.stamp_ns].xyz_m).reshape(n, -1, 3)
        strips = [s for s in shapes.shapes if s.type == "line_strip"]
        assert [s.ns for s in strips] == ["finger/deg0", "finger/deg5", "finger/hybrid"]
        for i, s in enumerate(strips):
            np.testing.assert_allclose(np.array(s.points_m), pts[i])
