"""The 3-D view (sim/participants/shape_view.py) and its /tf math (nodes/tf_publisher.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from soft_gripper_ros.fields import ConfigError
from soft_gripper_ros.nodes.tf_publisher import (
    TfPublisher,
    quaternion_x_to,
    shape_transforms,
)
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.lockstep.graph import Graph
from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.grippers import build_participant
from soft_gripper_ros.sim.participants.ports import (
    Points,
    PortKind,
    PortSpec,
    Published,
    Shape,
    Shapes,
    TickInputs,
    Timing,
)
from soft_gripper_ros.sim.participants.shape_view import (
    ShapeView,
    arc_points,
    build_shape_view,
    parse_shape_view,
)

MS = 1_000_000


def tick(k: int) -> TickInfo:
    return TickInfo(k, k * 10 * MS, 0 if k == 0 else 10 * MS)


def two_finger_view(**extra) -> ShapeView:
    section = {
        "period_s": 0.02,
        "centerlines": [
            {"topic": "/g/line", "fingers": ["a", "b"], "tips_topic": "/g/tips"},
        ],
        "object": {
            "topic": "/g/object",
            "shape": "sphere",
            "size_m": [0.1, 0.1, 0.1],
            "mounted_topic": "/g/mounted",
        },
        **extra,
    }
    return ShapeView(section, "/g/shape", 0.01)


def line(stamp: int, offset: float) -> Points:
    """Two fingers of 3 points each, finger-major; ``offset`` marks the state."""
    pts = [[0.0, 0.0, 0.01 * i + offset] for i in range(3)]
    pts += [[0.1, 0.0, 0.01 * i + offset] for i in range(3)]
    return Points.of(stamp, "palm", pts)


def tips(stamp: int, offset: float) -> Points:
    return Points.of(stamp, "palm", [[0.0, 0.0, 0.05 + offset], [0.1, 0.0, 0.05 + offset]])


def test_ports_follow_the_sources() -> None:
    view = two_finger_view()
    ins = {s.topic: s for s in view.inputs()}
    assert set(ins) == {"/g/line", "/g/tips", "/g/object", "/g/mounted"}
    assert ins["/g/line"].kind is PortKind.POINTS and ins["/g/object"].kind is PortKind.POINT
    assert ins["/g/mounted"].kind is PortKind.FLAG
    assert all(s.timing is Timing.NEXT_TICK for s in ins.values())
    (out,) = view.outputs()
    assert (out.topic, out.kind, out.every_ticks) == ("/g/shape", PortKind.SHAPES, 2)


def test_sources_at_different_rates_are_matched_by_stamp() -> None:
    """Lines every 4 ticks, tips and object every tick: each array is one instant's state."""
    view = two_finger_view()
    arrays = []
    for k in range(12):
        values = []
        if k >= 1:  # next tick: the values of tick k-1
            s = (k - 1) * 10 * MS
            if (k - 1) % 4 == 0:
                values.append(("/g/line", line(s, offset=k - 1)))
            values.append(("/g/tips", tips(s, offset=k - 1)))
            values.append(("/g/object", Points.of(s, "palm", [0.0, 0.0, 0.2 + (k - 1)])))
        out = view.step(tick(k), TickInputs(values))
        if k % 2 == 0:
            (pub,) = out
            arrays.append(pub.value)
        else:
            assert out == []
    assert arrays[0].shapes == () and arrays[0].stamp_ns == 0  # nothing delivered yet
    for shapes in arrays[1:]:
        state = shapes.stamp_ns // (10 * MS)
        assert state % 4 == 0  # the lines' instants only
        by_ns = {s.ns: s for s in shapes.shapes}
        a = by_ns["finger/a"].points_m
        assert len(a) == 4 and a[-1][2] == pytest.approx(0.05 + state)  # tip of the same instant
        assert a[0][2] == pytest.approx(state)
        assert by_ns["object"].position_m[2] == pytest.approx(0.2 + state)
    # ticks 2..10: a line published at tick 4m arrives at tick 4m + 1
    assert [a.stamp_ns // (10 * MS) for a in arrays[1:]] == [0, 0, 4, 4, 8]


def test_object_unmounted_or_nan_is_not_drawn() -> None:
    view = two_finger_view()
    s = 0
    base = [("/g/line", line(s, 0)), ("/g/tips", tips(s, 0))]
    view.step(tick(0), TickInputs([]))
    view.step(tick(1), TickInputs([*base, ("/g/object", Points.of(s, "palm", [0, 0, 0.2]))]))
    assert "object" in {x.ns for x in view.assemble(0).shapes}
    view.step(tick(2), TickInputs([("/g/mounted", False)]))
    assert "object" not in {x.ns for x in view.assemble(0).shapes}
    view.step(tick(3), TickInputs([("/g/mounted", True)]))
    nan = Points.of(s, "palm", [math.nan] * 3)
    view._object_pose.clear()
    view.step(tick(4), TickInputs([("/g/object", nan)]))
    assert "object" not in {x.ns for x in view.assemble(0).shapes}


@pytest.mark.parametrize(("root_len_m", "theta_rad"), [(0.035, 0.0), (0.035, 0.4), (0.03, 1.9)])
def test_arc_reproduces_the_constant_curvature_section(root_len_m: float, theta_rad: float) -> None:
    """The arc through root and section end, tangent to the root direction, is the DEA
    section's arc (000 Eq. (1)-(2): inward s (1 - cos th)/th, down s sin th / th)."""
    s, th = root_len_m, theta_rad
    root = np.array([0.02, 0.0, 0.0])
    inward = -np.array([1.0, 0.0, 0.0])

    def at(u: float) -> np.ndarray:
        a = th * u
        i = 0.5 * s * u * a if abs(th) < 1e-12 else s * (1 - math.cos(a)) / th
        d = s * u if abs(th) < 1e-12 else s * math.sin(a) / th
        return root + i * inward + np.array([0.0, 0.0, -d])

    pts = arc_points(root, at(1.0), (0.0, 0.0, -1.0), 9)
    expected = np.array([at(u) for u in np.linspace(0.0, 1.0, 9)])
    np.testing.assert_allclose(pts, expected, atol=1e-12)


def test_config_errors_name_the_key() -> None:
    with pytest.raises(ConfigError, match=r"shape_view.centerlines must be given"):
        parse_shape_view({})
    with pytest.raises(ConfigError, match=r"centerlines\[0\].timing='soon' must be one of"):
        parse_shape_view({"centerlines": [{"topic": "/a", "fingers": ["f"], "timing": "soon"}]})
    with pytest.raises(ConfigError, match=r"object.shape='cone' must be one of"):
        parse_shape_view(
            {
                "centerlines": [{"topic": "/a", "fingers": ["f"]}],
                "object": {"topic": "/o", "shape": "cone"},
            }
        )
    with pytest.raises(ConfigError, match=r"centerlines\[0\].topic='a' must be an absolute"):
        parse_shape_view({"centerlines": [{"topic": "a", "fingers": ["f"]}]})
    with pytest.raises(ValueError, match="has no shape view"):
        build_shape_view("varstiff", {"tick_period_s": 0.01})


def test_a_new_gripper_plugs_in_by_config() -> None:
    """A varstiff / cavity bench: one centerline Points topic per finger, no code."""
    cfg = {
        "tick_period_s": 0.01,
        "shape_view": {
            "period_s": 0.01,
            "centerlines": [
                {"topic": "/varstiff/centerline/f0", "fingers": ["f0"]},
                {"topic": "/varstiff/centerline/f1", "fingers": ["f1"]},
            ],
        },
    }
    view = build_shape_view("varstiff", cfg)
    assert view.topic == "/varstiff/shape"
    pts = [[0, 0, 0], [0, 0, 0.01], [0, 0, 0.02]]
    values = [(f"/varstiff/centerline/f{i}", Points.of(0, "palm", pts)) for i in range(2)]
    (pub,) = view.step(tick(0), TickInputs(values))
    assert [s.ns for s in pub.value.shapes if s.type == "line_strip"] == ["finger/f0", "finger/f1"]


# ------------------------------------------------------------------ the real benches


@pytest.fixture(scope="module")
def egripper_run():
    """Valve bank + plant + shape view, 40 ticks of a 100 kPa charge of every chamber."""
    cfg = load_bench_config("bench.yaml")
    view = build_shape_view("egripper", cfg)
    graph = Graph(
        [build_participant("valve_bank", cfg), build_participant("plant", cfg), view],
        round(float(cfg["tick_period_s"]) * 1e9),
        names=["valve_bank", "egripper_plant", "shape_view"],
    )
    for ch in ("p1", "p2", "p3"):
        graph.inject(f"/valves/{ch}/set_pressure", 100e3)
        graph.inject(f"/valves/{ch}/directional", True)
    got: dict[str, list] = {}
    for _ in range(40):
        for pubs in graph.step().values():
            for p in pubs:
                got.setdefault(p.topic, []).append(p.value)
    return view, got


def test_egripper_shape_is_the_plants_chain_and_sphere(egripper_run) -> None:
    view, got = egripper_run
    assert [s.topic for s in view.inputs()] == [
        "/egripper/markers",
        "/egripper/fingertips",
        "/egripper/object_pose",
        "/rig/object_mounted",
    ]
    markers = {m.stamp_ns: m for m in got["/egripper/markers"]}
    tips = {t.stamp_ns: t for t in got["/egripper/fingertips"]}
    spheres = {o.stamp_ns: o for o in got["/egripper/object_pose"]}
    arrays = got["/egripper/shape"]
    every = view.step_every_ticks  # plant.markers_period_s = 0.04 s in ticks
    assert every == round(0.04 / float(load_bench_config("bench.yaml")["tick_period_s"]))
    assert len(arrays) == 40 // every  # 40 ticks
    drawn = [a for a in arrays if a.shapes]
    assert len(drawn) == 40 // every - 1  # tick 0: nothing delivered yet
    bent = drawn[-1]
    m = np.asarray(markers[bent.stamp_ns].xyz_m).reshape(3, 15, 3)
    by_ns = {s.ns: s for s in bent.shapes}
    for f in range(3):
        chain = np.vstack((m[f], np.asarray(tips[bent.stamp_ns].xyz_m)[f]))
        np.testing.assert_array_equal(by_ns[f"finger/f{f}"].points_m, chain)
    assert by_ns["object"].position_m == spheres[bent.stamp_ns].xyz_m[0]
    assert by_ns["object"].scale_m == pytest.approx((0.18, 0.18, 0.18))
    assert by_ns["palm"].scale_m[0] == pytest.approx(0.11)
    # the fingers moved: the last array's tips differ from the first's by > 1 cm
    first = {s.ns: s for s in drawn[0].shapes}["finger/f0"].points_m[-1]
    assert np.linalg.norm(np.subtract(by_ns["finger/f0"].points_m[-1], first)) > 0.01


def test_dea_view_reads_the_same_tick_markers_and_the_object_table() -> None:
    cfg = load_bench_config("dea_bench.yaml")
    view = build_shape_view("dea", cfg)
    ins = {s.topic: s for s in view.inputs()}
    assert ins["/_bench/markers"].timing is Timing.SAME_TICK
    assert ins["/rig/object"].kind is PortKind.TEXT
    roots = [[0.0115 * math.cos(a), 0.0115 * math.sin(a), 0.0] for a in (0, 2.1, 4.2)]
    pts = []
    for r in roots:
        pts += [r, [r[0] * 0.8, r[1] * 0.8, -0.035], [r[0] * 0.5, r[1] * 0.5, -0.06]]
    values = [
        ("/_bench/markers", Points.of(0, "palm", pts)),
        ("/rig/object", "cube_20mm"),
        ("/dea/object_pose", Points.of(0, "palm", [0.0, 0.0, -0.06])),
    ]
    (pub,) = view.step(tick(0), TickInputs(values))
    by_ns = {s.ns: s for s in pub.value.shapes}
    assert by_ns["object"].type == "cube" and by_ns["object"].scale_m == (0.02, 0.02, 0.02)
    f0 = by_ns["finger/f0"].points_m
    assert len(f0) == 8 + 1  # the arc's samples, then the tip
    assert f0[0] == tuple(roots[0]) and f0[-1] == pytest.approx((0.00575, 0.0, -0.06))


# ------------------------------------------------------------------ /tf


def test_quaternion_takes_x_to_the_direction() -> None:
    for d in ([1, 0, 0], [0, 1, 0], [0, 0, -1], [-1, 0, 0], [0.3, -0.4, 0.5]):
        x, y, z, w = quaternion_x_to(d)
        # rotate (1, 0, 0): first column of the rotation matrix
        col = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
        np.testing.assert_allclose(col, np.asarray(d) / np.linalg.norm(d), atol=1e-15)
        assert math.isclose(x * x + y * y + z * z + w * w, 1.0, rel_tol=1e-15)


def test_transforms_of_a_view() -> None:
    shapes = Shapes(
        5,
        "palm",
        (
            Shape("finger/f0", 0, "line_strip", points_m=((0, 0, 0), (0, 0, 0.1), (0.1, 0, 0.1))),
            Shape("points/f0", 0, "sphere_list", points_m=((0, 0, 0),)),
            Shape("object", 0, "sphere", (0.0, 0.0, 0.2)),
        ),
    )
    tfs = shape_transforms(shapes)
    assert [(t.parent, t.child) for t in tfs] == [
        ("world", "palm"),
        ("palm", "f0/0"),
        ("palm", "f0/1"),
        ("palm", "f0/2"),
        ("palm", "object"),
    ]
    assert all(t.stamp_ns == 5 for t in tfs)
    np.testing.assert_allclose(tfs[1].rotation, quaternion_x_to([0, 0, 1]))
    np.testing.assert_allclose(tfs[2].rotation, quaternion_x_to([1, 0, 0]))
    assert tfs[3].rotation == tfs[2].rotation  # the last vertex keeps the last link's direction
    assert tfs[3].translation_m == (0.1, 0.0, 0.1) and tfs[4].translation_m == (0.0, 0.0, 0.2)


class _Log:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def info(self, line: str) -> None:
        self.lines.append(line)


def test_tf_is_skipped_with_one_info_line_without_tf2_msgs(monkeypatch) -> None:
    import soft_gripper_ros.nodes.tf_publisher as tf

    monkeypatch.setattr(tf, "_LOGGED", set())

    def missing():
        raise ImportError("No module named 'tf2_msgs'")

    log = _Log()
    assert TfPublisher.create(object(), import_tf=missing, logger=log) is None
    assert TfPublisher.create(object(), import_tf=missing, logger=log) is None
    assert len(log.lines) == 1 and "tf2_msgs is not importable" in log.lines[0]
    try:
        import tf2_msgs  # noqa: F401
    except ImportError:  # this environment (PyPI wheels): the default import takes the skip path
        assert TfPublisher.create(object(), logger=log) is None
        assert len(log.lines) == 1


# ------------------------------------------------------------------ through the ROS host


class _Source(Participant):
    """A plant stand-in: a bending 2-finger line every 4 ticks, tips and object every tick."""

    default_name = "source"

    def inputs(self) -> list[PortSpec]:
        return []

    def outputs(self) -> list[PortSpec]:
        return [
            PortSpec("/g/line", PortKind.POINTS, "m", every_ticks=4),
            PortSpec("/g/tips", PortKind.POINTS, "m"),
            PortSpec("/g/object", PortKind.POINT, "m"),
        ]

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        s, k = tick.stamp_ns, tick.index
        out = [
            Published("/g/tips", tips(s, 0.001 * k)),
            Published("/g/object", Points.of(s, "palm", [0.0, 0.0, 0.2 + 1e-4 * k])),
        ]
        if k % 4 == 0:
            out.append(Published("/g/line", line(s, 0.001 * k)))
        return out


class _FakeTf:
    """Stands in for TfPublisher where tf2_msgs is missing: what the host hands it."""

    def __init__(self) -> None:
        self.values: list = []

    def publish(self, shapes) -> None:  # noqa: ANN001
        self.values.append(shapes)


@pytest.mark.ros
def test_ros_host_publishes_what_the_graph_computes(rclpy_context, monkeypatch) -> None:
    """The view hosted by the generic node: its MarkerArrays, decoded, equal the in-process
    graph's values (counted lockstep, the SHAPES codec over DDS); and every Shapes value goes
    to the /tf publisher too (a stand-in here: tf2_msgs has no PyPI wheel), the source's
    POINTS outputs do not."""
    from soft_gripper_ros.nodes.tf_publisher import TfPublisher

    fakes: list[_FakeTf] = []

    def create(node, import_tf=None, logger=None):  # noqa: ANN001, ARG001
        fakes.append(_FakeTf())
        return fakes[-1]

    monkeypatch.setattr(TfPublisher, "create", staticmethod(create))
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from test_nodes_inprocess import _spin_until
    from visualization_msgs.msg import MarkerArray

    from soft_gripper_ros.nodes.codecs import CODECS
    from soft_gripper_ros.nodes.host import ParticipantNode
    from soft_gripper_ros.nodes.lockstep_ros import LOCKSTEP_QOS
    from soft_gripper_ros.nodes.sim_clock_node import SimClockNode

    n_ticks = 20
    expected = []
    graph = Graph([_Source(), two_finger_view()], 10 * MS, names=["source", "shape_view"])
    for _ in range(n_ticks + 1):
        expected += [p.value for p in graph.step()["shape_view"]]
    clock = SimClockNode(
        context=rclpy_context,
        parameter_overrides=[
            Parameter("participants", value=["source", "shape_view"]),
            Parameter("tick_period_s", value=0.01),
            Parameter("startup_grace_s", value=0.3),
            Parameter("max_sim_time_s", value=n_ticks * 0.01),
            Parameter("exit_when_finished", value=False),
        ],
    )
    hosts = [
        ParticipantNode(_Source(), "source", context=rclpy_context),
        ParticipantNode(two_finger_view(), "shape_view", context=rclpy_context),
    ]
    listener = Node("shape_listener", context=rclpy_context)
    got: list = []
    listener.create_subscription(MarkerArray, "/g/shape", got.append, LOCKSTEP_QOS)
    nodes = [clock, *hosts, listener]
    try:
        done = _spin_until(
            rclpy_context,
            nodes,
            lambda: all(n.lock.finished for n in hosts) and len(got) >= len(expected),
            timeout_s=60.0,
        )
        assert done, f"lockstep finished: {[n.lock.finished for n in hosts]}, {len(got)} arrays"
    finally:
        for n in nodes:
            n.destroy_node()
    decoded = [CODECS[PortKind.SHAPES].decode(m) for m in got]
    assert len(expected) == n_ticks // 2 + 1
    assert decoded == [s.wire() for s in expected]
    assert any(s.shapes for s in decoded)
    assert len(fakes) == 1  # only the view (a SHAPES output) asked for a /tf publisher
    assert [v.wire() for v in fakes[0].values] == [s.wire() for s in expected]
    assert shape_transforms(fakes[0].values[-1])  # what the real one sends for it
