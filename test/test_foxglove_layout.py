"""The Foxglove layouts (config/foxglove/*.json) show only what the benches publish.

Every topic a layout references (3-D panel topics, image topics, plot message paths, raw
message and diagnostics panels) must be an output port of the bench's participants (the
gripper's roles, its shape view and its camera), of the message type the panel needs, and
every plot path must name a field of that message.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from soft_gripper_ros.nodes.codecs import CODECS
from soft_gripper_ros.sim.config import load_bench_config
from soft_gripper_ros.sim.participants.grippers import build_bench, gripper
from soft_gripper_ros.sim.participants.ports import PortKind, PortSpec
from soft_gripper_ros.sim.participants.shape_view import build_shape_view

LAYOUTS = Path(__file__).resolve().parents[1] / "config" / "foxglove"
FOR: dict[str, tuple[str, ...]] = {
    "egripper.json": ("egripper",),
    "dea.json": ("dea",),
    "varstiff.json": ("varstiff",),
    "cavity.json": ("cavity",),
    "generic.json": ("egripper", "dea"),
}
"""The grippers each layout is for (the generic one: every gripper)."""


def bench_outputs(name: str) -> dict[str, PortSpec]:
    """Every user-facing output of a gripper's bench: every role, the optional ones a bench file
    may disable included (the E-Gripper camera is off by default: its panels show once it is on)."""
    spec = gripper(name)
    cfg = load_bench_config(spec.bench_config)
    participants = build_bench({**cfg, "disabled_roles": []})
    roles = {r for r, _ in spec.roles}
    if "shape_view" not in roles:
        participants.append(build_shape_view(name, cfg))
    if "camera" not in roles and name == "egripper":
        from soft_gripper_ros.sim.participants.camera import build_egripper_camera

        participants.append(build_egripper_camera(cfg))
    out: dict[str, PortSpec] = {}
    for p in participants:
        for s in p.outputs():
            if not s.internal:
                out.setdefault(s.topic, s)
    return out


@pytest.fixture(scope="module")
def outputs() -> dict[str, dict[str, PortSpec]]:
    return {name: bench_outputs(name) for name in {g for gs in FOR.values() for g in gs}}


def panels_in(tree) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    return panels_in(tree["first"]) + panels_in(tree["second"])


def references(layout: dict) -> list[tuple[str, str, str | None]]:
    """(panel id, topic, message path after the topic or None) of every reference."""
    refs = []
    for pid, cfg in layout["configById"].items():
        kind = pid.split("!")[0]
        if kind in ("3D", "Image"):
            refs += [(pid, t, None) for t in cfg.get("topics", {})]
            image = cfg.get("imageMode", {}).get("imageTopic")
            if image:
                refs.append((pid, image, None))
        elif kind == "Plot":
            for path in cfg["paths"]:
                topic, _, field = path["value"].partition(".")
                refs.append((pid, topic, field))
        elif kind == "RawMessages":
            refs.append((pid, cfg["topicPath"], None))
        elif kind == "DiagnosticSummary":
            refs.append((pid, cfg["topicToRender"], None))
        else:
            raise AssertionError(f"{pid}: a panel type this test does not check")
    return refs


def resolve(msg, field: str) -> object:
    """The value at a Foxglove message path (``a.b[2].c``) of a message instance."""
    value = msg
    for part in field.split("."):
        m = re.fullmatch(r"([a-z_][a-z0-9_]*)(?:\[(\d+)\])?", part)
        assert m, f"path part {part!r} is not a field[index]"
        value = getattr(value, m.group(1))  # AttributeError: no such field
        if m.group(2) is not None:
            assert hasattr(value, "__len__"), f"{part}: {m.group(1)} is not an array"
    return value


NEEDS = {"3D": {PortKind.SHAPES, PortKind.POINTS, PortKind.POINT}, "Image": {PortKind.IMAGE}}


@pytest.mark.parametrize("file", sorted(FOR))
def test_layout_topics_are_published_by_the_bench(file: str, outputs) -> None:
    layout = json.loads((LAYOUTS / file).read_text(encoding="utf-8"))
    assert sorted(panels_in(layout["layout"])) == sorted(layout["configById"])
    refs = references(layout)
    assert refs, f"{file} references no topic"
    for name in FOR[file]:
        published = outputs[name]
        for pid, topic, field in refs:
            assert topic in published, f"{file} {pid}: {topic} is not published by the {name} bench"
            kind = published[topic].kind
            need = NEEDS.get(pid.split("!")[0])
            if need:
                assert kind in need, f"{file} {pid}: {topic} is {kind.value}"
            if field:
                resolve(CODECS[kind].msg_type(), field)


def test_the_3d_panels_show_the_shape_topic_in_the_palm_frame(outputs) -> None:
    for file, topic in (("egripper.json", "/egripper/shape"), ("dea.json", "/dea/shape")):
        layout = json.loads((LAYOUTS / file).read_text(encoding="utf-8"))
        (three_d,) = [c for pid, c in layout["configById"].items() if pid.startswith("3D!")]
        assert three_d["topics"][topic]["visible"] is True
        assert three_d["followTf"] == "palm"
        (image,) = [c for pid, c in layout["configById"].items() if pid.startswith("Image!")]
        assert image["imageMode"]["imageTopic"] == "/camera/image"


@pytest.mark.parametrize(
    ("file", "name", "frame"),
    [("varstiff.json", "varstiff", "palm"), ("cavity.json", "cavity", "stand")],
)
def test_the_3d_panel_follows_the_frame_the_view_draws_in(file: str, name: str, frame: str) -> None:
    """The varstiff and cavity layouts (no camera on these benches): the 3-D panel shows the
    bench's shape topic in the frame its view publishes."""
    from soft_gripper_ros.sim.participants.grippers import build_participant

    cfg = load_bench_config(gripper(name).bench_config)
    view = build_participant("shape_view", cfg)
    layout = json.loads((LAYOUTS / file).read_text(encoding="utf-8"))
    (three_d,) = [c for pid, c in layout["configById"].items() if pid.startswith("3D!")]
    assert list(three_d["topics"]) == [view.topic] and three_d["topics"][view.topic]["visible"]
    assert three_d["followTf"] == view.frame_id == frame


def test_labelled_plot_paths_pick_the_labelled_entry() -> None:
    """A plot of a labelled array's ``data[i]`` plots the entry its legend names."""
    from soft_gripper_ros.sim.participants.varstiff_plant import LOAD_LABELS, STATE_LABELS

    cavity = load_bench_config(gripper("cavity").bench_config)
    names = [a["name"] for a in cavity["actuators"]]
    labels = {
        "/varstiff/state": STATE_LABELS,
        "/varstiff/load": LOAD_LABELS,
        "/cavity/chamber_pressure": names,
        "/cavity/tip_displacement": [f"{n}.{q}" for n in names for q in ("lateral", "longit")],
    }
    legend_words = {"actuator": "actuator_pressure", "cavity": "cavity_pressure", "K": "stiffness"}
    checked = 0
    for file in ("varstiff.json", "cavity.json"):
        layout = json.loads((LAYOUTS / file).read_text(encoding="utf-8"))
        for pid, cfg in layout["configById"].items():
            for path in cfg.get("paths", []):
                m = re.fullmatch(r"(/[\w/]+)\.data\[(\d+)\]", path["value"])
                if not m or m.group(1) not in labels:
                    continue
                label = labels[m.group(1)][int(m.group(2))]
                word = path["label"].split(" ")[0]
                assert legend_words.get(word, word.replace(" ", "_")) in label, (file, pid, path)
                if "lateral" in pid or "longitudinal" in pid:
                    assert pid.split("!")[1][:6] in label, (file, pid, path)
                checked += 1
    assert checked >= 12


def test_the_check_catches_a_wrong_path(outputs) -> None:
    """The checks above can fail: an unpublished topic and a missing field are caught."""
    assert "/egripper/nothing" not in outputs["egripper"]
    msg = CODECS[outputs["egripper"]["/sensors/tension"].kind].msg_type()
    resolve(msg, "wrench.force.z")
    with pytest.raises(AttributeError):
        resolve(msg, "wrench.force.w")
