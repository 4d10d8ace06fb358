"""``soft-gripper benchmark``: the keys, the verdicts against the targets, a tiny in-process run."""

from __future__ import annotations

import json
import math

from soft_gripper_ros import benchmark


def test_every_issue_key_has_a_target_and_a_verdict() -> None:
    assert set(benchmark.TARGETS) == {
        "plant_rtf_9ch",
        "plant_angle_error_rad",
        "plant_speedup_vs_lsoda",
        "plant_rtf_90ch",
        "bench_rtf",
        "loop_rtf_one_process",
        "loop_rtf_multiprocess",
        "wallclock_rtf",
        "wallclock_cpu_cores",
        "wallclock_rtf_one_process",
        "wallclock_cpu_cores_one_process",
        "demo_wall_s",
        "recorder_offline_msgs_per_s",
        "recorder_lost_messages",
        "dea_bench_rtf",
        "dea_loop_rtf_multiprocess",
        "varstiff_bench_rtf",
        "varstiff_loop_rtf_multiprocess",
        "cavity_bench_rtf",
        "cavity_loop_rtf_multiprocess",
    }
    assert benchmark.verdict("bench_rtf", 50.0) == "meets"
    assert benchmark.verdict("bench_rtf", 49.9) == "misses"
    assert benchmark.verdict("demo_wall_s", 31.0) == "misses"
    assert benchmark.verdict("wallclock_rtf", 0.985) == "meets"
    assert benchmark.verdict("wallclock_rtf", 0.97) == "misses"
    assert benchmark.verdict("bench_rtf", math.nan) == "-"
    assert benchmark.verdict("bench_rtf", None) == "-"


def test_tiny_in_process_figures_and_json(tmp_path) -> None:
    out = tmp_path / "b.json"
    code = benchmark.main(
        [
            "--tiny",
            "--only",
            "bench_rtf",
            "--only",
            "recorder_offline_msgs_per_s",
            "--json",
            str(out),
        ]
    )
    assert code == 0
    data = json.loads(out.read_text())
    assert data["bench_rtf"] > 0 and data["recorder_offline_msgs_per_s"] > 0
    assert data["tiny"] is True and "errors" not in data
    assert data["machine"]["cores"] >= 1 and "numpy" in data["machine"]["versions"]
    table = benchmark.format_table(data)
    assert "bench_rtf" in table and ("meets" in table or "misses" in table)


def test_the_ros_floor_is_printed_beside_the_key_it_bounds() -> None:
    figures = {
        "loop_rtf_multiprocess": 1.2,
        "wallclock_cpu_cores": 1.4,
        "ros_floor_minimal_rtf": 2.5,
        "ros_floor_barrier_rtf": 5.6,
        "ros_floor_minimal_paced_cores": 0.9,
    }
    lines = benchmark.format_table(figures).splitlines()
    row = {line.split()[0]: line for line in lines if line.startswith("ros_floor")}
    assert set(row) == {
        "ros_floor_minimal_rtf",
        "ros_floor_barrier_rtf",
        "ros_floor_minimal_paced_cores",
    }
    assert "loop_rtf_multiprocess 1.2" in row["ros_floor_minimal_rtf"]
    assert "the floor misses" in row["ros_floor_minimal_rtf"]
    assert "the floor meets" in row["ros_floor_barrier_rtf"]
    assert "wallclock_cpu_cores 1.4" in row["ros_floor_minimal_paced_cores"]
    assert "the floor meets" in row["ros_floor_minimal_paced_cores"]
    assert set(benchmark.FLOORS) >= set(row)
    assert all(bench in benchmark.TARGETS for bench, _ in benchmark.FLOORS.values())


def test_a_short_figure_is_the_median_of_its_runs() -> None:
    from soft_gripper_ros.benchmark import median_run

    values = iter([5.0, 9.0, 7.0])

    def fn(tag: str) -> dict:
        v = next(values)
        return {"rtf": v, "tag": f"{tag}{v:g}"}

    res = median_run(3, "rtf", fn, "run")
    assert res == {"rtf": 7.0, "tag": "run7", "rtf_runs": [5.0, 7.0, 9.0]}
    assert median_run(1, "rtf", lambda: {"rtf": 2.0}) == {"rtf": 2.0, "rtf_runs": [2.0]}
