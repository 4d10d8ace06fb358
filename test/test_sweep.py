"""``soft-gripper sweep``: the same results on one process, a local pool and a Dask cluster.

The Dask test starts its own ``distributed.LocalCluster`` (2 worker processes, localhost, no
dashboard) and closes it in ``finally``; the cluster's processes are children of this test.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from soft_gripper_ros import sweep

CAVITY_AXES = [("design", ["deg0", "hybrid"]), ("pressure_kpa", [4.0, 10.0, 16.0])]
GA = {"seed": 3, "popsize": 5, "maxiter": 6}


@pytest.fixture(scope="module")
def serial_grid() -> sweep.SweepResult:
    return sweep.run_grid("cavity", CAVITY_AXES, ["angle_deg", "lateral_mm"], sweep.serial_map)


@pytest.fixture(scope="module")
def serial_ga() -> sweep.SweepResult:
    return sweep.run_varstiff_ga(sweep.serial_map, **GA)


def test_grid_order_and_values(serial_grid: sweep.SweepResult) -> None:
    params = [tuple(r["params"].values()) for r in serial_grid.rows]
    assert params == [(d, p) for d in ("deg0", "hybrid") for p in (4.0, 10.0, 16.0)]
    # the 4 kPa point of each design is its calibration point (003 Fig. 8): 35.35 / 28.06 deg
    assert serial_grid.rows[0]["metrics"]["angle_deg"] == pytest.approx(35.35, rel=0.05)
    assert serial_grid.rows[3]["metrics"]["angle_deg"] == pytest.approx(28.06, rel=0.05)
    for design_rows in (serial_grid.rows[:3], serial_grid.rows[3:]):
        angles = [r["metrics"]["angle_deg"] for r in design_rows]
        assert angles == sorted(angles)


def test_local_pool_equals_serial(serial_grid: sweep.SweepResult) -> None:
    with sweep.executor(workers=2) as mapper:
        pooled = sweep.run_grid("cavity", CAVITY_AXES, ["angle_deg", "lateral_mm"], mapper)
    assert pooled.rows == serial_grid.rows


def test_dask_cluster_equals_serial(
    serial_grid: sweep.SweepResult, serial_ga: sweep.SweepResult
) -> None:
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, processes=True, dashboard_address=None, host="127.0.0.1"
    )
    try:
        with sweep.executor(scheduler=cluster.scheduler_address) as mapper:
            grid = sweep.run_grid("cavity", CAVITY_AXES, ["angle_deg", "lateral_mm"], mapper)
            ga = sweep.run_varstiff_ga(mapper, **GA)
    finally:
        cluster.close()
    assert grid.rows == serial_grid.rows
    assert ga.rows == serial_ga.rows  # the same DE generations, bit for bit


def test_ga_moves_towards_table_1(serial_ga: sweep.SweepResult) -> None:
    m = serial_ga.rows[0]["metrics"]
    # a 6-generation budget: near the Table 1 corner (t0 = 2.5, r0 = 15, b0 = 3 mm), polished
    assert m["t0_mm"] == pytest.approx(2.5, abs=0.05)
    assert m["r0_mm"] == pytest.approx(15.0, abs=0.05)
    assert m["b0_mm"] == pytest.approx(3.0, abs=0.05)


def test_bad_key_path_names_the_path() -> None:
    with pytest.raises(sweep.SweepError, match="finger.membrane.nope"):
        sweep.check_task(sweep.Task("dea", (("finger.membrane.nope", 1.0),), ("angle_deg",)))
    with pytest.raises(sweep.SweepError, match="--metric bogus"):
        sweep.check_task(sweep.Task("cavity", (("pressure_kpa", 4.0),), ("bogus",)))


def test_cli_json_and_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "s.json"
    code = sweep.main(
        [
            "--gripper",
            "varstiff",
            "--param",
            "mode=variable_stiffness",
            "--param",
            "vacuum_kpa=0,-30",
            "--metric",
            "max_load_g",
            "--serial",
            "--json",
            str(out),
        ]
    )
    assert code == 0
    data = json.loads(out.read_text())
    loads = [r["metrics"]["max_load_g"] for r in data["rows"]]
    assert [r["params"]["vacuum_kpa"] for r in data["rows"]] == [0, -30]
    assert loads[1] > loads[0] > 0.0  # vacuum stiffens the module: more load (002 Fig. 20)
    with pytest.raises(SystemExit) as exc:
        sweep.main(["--gripper", "dea", "--param", "finger.nope=1", "--serial"])
    assert exc.value.code == 2
    assert "finger.nope" in capsys.readouterr().err
