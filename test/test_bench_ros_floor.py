"""bench/bench_ros_floor.py: the spread of sparse topics over ticks, and a tiny run end to end
in one process (the multi-process mode starts 8 interpreters: the suite's time budget leaves it
to the benchmark's own runs, docs/PERFORMANCE.md "The ROS floor")."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "bench" / "bench_ros_floor.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_ros_floor", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def test_sparse_topic_spread_over_ticks_and_publishers():
    mod = _module()
    # /diagnostics of the reference bag: 32 messages in 1580 ticks, four publishers
    t = mod.TopicTraffic("/diagnostics", "x/msg/Y", "", 32, 1580, ["a", "b", "c", "d"])
    per_node = {n: sum(t.messages_at(k, n) for k in range(1580)) for n in t.publishers}
    assert per_node == {"a": 8, "b": 8, "c": 8, "d": 8}
    assert max(sum(t.messages_at(k, n) for n in t.publishers) for k in range(1580)) == 1
    # past the bag's span the pattern repeats: 2 spans hold twice the messages
    assert sum(t.messages_at(k, "a") for k in range(2 * 1580)) == 16
    assert t.messages_at(0, "nobody") == 0
    every = mod.TopicTraffic("/x", "x/msg/Y", "", 1580, 1580, ["a"])
    assert [every.messages_at(k, "a") for k in range(5)] == [1] * 5
    assert every.index_range(1580) == (1580, 1581)


def test_tiny_run_prints_and_writes_figures(tmp_path):
    out = tmp_path / "floor.json"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.pop("ROS_DOMAIN_ID", None)  # the script takes a private one (sim/domain.py)
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--tiny", "--modes", "one", "--variants", "bytes"]
        + ["--json", str(out)],
        cwd=str(ROOT),
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "one process" in proc.stdout
    assert "RTF x" in proc.stdout
    res = json.loads(out.read_text())
    rows = {r["topic"]: r for r in res["message_set"]["topics"]}
    assert rows["/egripper/joint_states"]["msgs_per_tick"] == 1.0
    assert rows["/egripper/joint_states"]["publishers"] == ["egripper_plant"]
    assert "grasp_controller" in rows["/egripper/joint_states"]["takers"]
    assert rows["/_bench/valve_drive"]["origin"] == "coupling"
    assert not rows["/_bench/valve_drive"]["recorded"]
    one = res["one_process"]["bytes"]
    assert one["ticks"] == 20 and one["wall_us_per_tick"] > 0 and one["rtf"] > 0
    assert one["messages_written_total"] > 0


def test_minimal_set_keeps_the_instruments_joint_states_commands_and_couplings():
    mod = _module()
    ms = mod.message_set(mod.DEFAULT_BAG)
    topics, participants = mod.minimal_set(ms["topics"], ms["participants"])
    names = {t.topic for t in topics}
    sensors = {t.topic for t in ms["topics"] if t.topic.startswith("/sensors/")}
    assert len(sensors) == 7 and sensors <= names
    assert {"/egripper/joint_states", "/_bench/valve_drive", "/_bench/plant_truth"} <= names
    assert {"/valves/p1/set_pressure", "/grasp/status"} <= names
    # the truth the README calls simulation-only, the faults coupling and the 3-D view go
    for gone in ("/egripper/contact", "/egripper/markers", "/egripper/shape", "/_bench/faults"):
        assert gone in {t.topic for t in ms["topics"]} and gone not in names
    assert "fault_injector" in ms["participants"] and "fault_injector" not in participants
    assert "egripper_shape_view" not in participants
    assert set(participants) == {
        "valve_bank",
        "egripper_plant",
        "bench_sensors",
        "grasp_controller",
    }
    per_tick = sum(t.per_tick for t in topics)
    assert 10.0 < per_tick <= sum(t.per_tick for t in ms["topics"]) - 2.5
