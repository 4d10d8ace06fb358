"""``soft-gripper sweep``: grids and optimizers over any gripper's config parameters.

Every evaluation is a pure function of its task (gripper, key-path values, conditions, metrics)
on the in-process bench (E-Gripper: :class:`soft_gripper_ros.sim.bench.Bench`, seeded) or the
static models (DEA, variable stiffness, cavity), so the results do not depend on where it runs:

* ``--serial``: in this process;
* default: a local :class:`concurrent.futures.ProcessPoolExecutor` (``--workers N``);
* ``--scheduler ADDRESS``: an existing Dask distributed scheduler (``tcp://host:8786``); the
  workers need this package importable (same environment).

Results come back in grid order whatever the executor. Studies:

* ``grid`` (default): ``--gripper G --param key.path=v1,v2 [--param ...] --metric M``; a key
  path names a leaf of the gripper's config (``config/<gripper>.yaml`` + its calibration, e.g.
  ``finger.membrane.prestretch``, ``mechanics.palm_pad_offset_m``); the gripper's *conditions*
  (``voltage_kv``, ``pressure_kpa``, ``vacuum_kpa``, ``design``) are grid axes too.
* ``varstiff_ga``: the GA of 002 (scipy ``differential_evolution`` on 002 Eq. (14)-(15), the
  population evaluated with ``workers=`` mapped onto the pool / Dask; ``updating='deferred'``
  always, so the serial and the parallel runs are the same computation).
* ``egripper_contact``: E-Gripper contact-geometry sensitivity (seat height x finger tilt) of the
  grip onset and the force at 150 kPa (``sphere_grasp_load_test``).
* ``dea_design``: DEA pre-stretch x layers x voltage, tip displacement and breakdown.

Output: a table, ``--json FILE`` (one object per grid point: ``params`` and ``metrics``),
``--plot FILE`` (the first metric against the first axis, one line per combination of the
others).
"""

from __future__ import annotations

import argparse
import copy
import itertools
import math
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml


class SweepError(ValueError):
    """A sweep that cannot run (unknown key path, metric, condition, gripper)."""


# ----------------------------------------------------------------------------- tasks


@dataclass(frozen=True)
class Task:
    """One grid point.

    :param gripper: ``egripper``, ``dea``, ``varstiff`` or ``cavity``.
    :param params: ``(name, value)`` pairs: config key paths and conditions, in axis order.
    :param metrics: metric names to compute (:data:`METRICS` of the gripper).
    """

    gripper: str
    params: tuple[tuple[str, Any], ...]
    metrics: tuple[str, ...]


def _set_path(data: dict[str, Any], path: str, value: Any) -> None:
    node = data
    keys = path.split(".")
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value


def _nested(pairs: Iterable[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for path, value in pairs:
        _set_path(out, path, value)
    return out


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _unwrap(data: Mapping[str, Any]) -> dict[str, Any]:
    if len(data) == 1 and isinstance(next(iter(data.values())), Mapping):
        inner = next(iter(data.values()))
        if "ros__parameters" in inner:
            return dict(inner["ros__parameters"])
    return dict(data)


def _read(name: str) -> dict[str, Any]:
    from soft_gripper_ros.paths import config_path

    with open(config_path(name), encoding="utf-8") as f:
        return yaml.safe_load(f) or {}


def base_config(gripper: str) -> dict[str, Any]:
    """The gripper's model config with its calibration merged (``fit:`` dropped): the tree the
    key paths of a sweep address."""
    if gripper == "egripper":
        from dataclasses import fields

        from soft_gripper_ros.models.contact import MechanicsParams
        from soft_gripper_ros.sim.config import load_bench_config, model_config

        data = model_config(load_bench_config())
        mech = {f.name: f.default for f in fields(MechanicsParams)}
        data["mechanics"] = _merge(mech, data.get("mechanics") or {})
        return data
    model, calibration = {
        "dea": ("dea.yaml", "dea_calibration.yaml"),
        "varstiff": ("varstiff.yaml", "varstiff_calibration.yaml"),
        "cavity": ("cavity.yaml", "cavity_calibration.yaml"),
    }[gripper]
    cal = {k: v for k, v in _read(calibration).items() if k != "fit"}
    return _merge(_unwrap(_read(model)), cal)


def _egripper(cond: Mapping[str, Any], over: dict[str, Any], metrics: Sequence[str]) -> dict:
    from soft_gripper_ros.report import grip_onset_kpa
    from soft_gripper_ros.sim.bench import Bench, result_dicts

    out: dict[str, float | None] = {}
    runs: dict[str, list[dict[str, Any]]] = {}

    def results(sequence: str) -> list[dict[str, Any]]:
        if sequence not in runs:
            bench = Bench(model_overrides=over or None, autostart=[sequence])
            runs[sequence] = result_dicts(bench.run(max_sim_time_s=120.0).results)
        return runs[sequence]

    for m in metrics:
        if m in ("grip_onset_kpa", "force_150kpa_n"):
            rows = results("sphere_grasp_load_test")
            force = {
                float(r["condition"]["pressure_kpa"]): float(r["value"])
                for r in rows
                if r["quantity"] == "gripping_force" and r["value"] is not None
            }
            if m == "force_150kpa_n":
                out[m] = force.get(150.0)
                continue
            touch = [r["value"] for r in rows if r["quantity"] == "first_contact_pressure"]
            first = float(touch[-1]) / 1e3 if touch and touch[-1] is not None else None
            out[m] = grip_onset_kpa(force, first)[0]
        elif m == "pull_off_150kpa_n":
            value = None
            for r in results("load_test_150"):
                if r["quantity"] in ("gripping_force", "gripping_force_lower_bound"):
                    value = r["value"]
            out[m] = value
        elif m.startswith("response_time_") and m.endswith("kpa_ms"):
            p = float(m[len("response_time_") : -len("kpa_ms")])
            value = None
            for r in results("response_time_test"):
                if r["quantity"] == "response_time" and float(r["condition"]["pressure_kpa"]) == p:
                    value = None if r["value"] is None else float(r["value"]) * 1e3
            out[m] = value
    return out


def _dea(cond: Mapping[str, Any], over: dict[str, Any], metrics: Sequence[str]) -> dict:
    from soft_gripper_ros.models.dea import equilibrium
    from soft_gripper_ros.models.dea_plant import DEAGripperParams
    from soft_gripper_ros.paths import config_path

    cal = {k: v for k, v in _read("dea_calibration.yaml").items() if k != "fit"}
    params = DEAGripperParams.from_yaml(config_path("dea.yaml"), _merge(cal, over))
    state = equilibrium(params.finger, float(cond.get("voltage_kv", 5.4)) * 1e3)
    values = {
        "tip_displacement_mm": state.tip_displacement_m * 1e3,
        "angle_deg": state.bending_angle_deg,
        "broken_down": float(state.broken_down),
        "voltage_reached_kv": state.voltage_v / 1e3,
    }
    return {m: values[m] for m in metrics}


def _varstiff(cond: Mapping[str, Any], over: dict[str, Any], metrics: Sequence[str]) -> dict:
    from soft_gripper_ros.models.varstiff import VarStiffParams, VarStiffStatics

    params = VarStiffParams.from_dict(_merge(base_config("varstiff"), over))
    pa = float(cond.get("pressure_kpa", 60.0)) * 1e3
    pv = float(cond.get("vacuum_kpa", 0.0)) * 1e3
    statics = VarStiffStatics(params)
    out: dict[str, float] = {}
    for m in metrics:
        if m == "max_load_g":
            out[m] = statics.max_load_kg(pa, pv) * 1e3
        elif m == "stiffness_nm_rad":
            out[m] = statics.stiffness_nm_rad(pa, pv)
        elif m == "angle_deg":
            out[m] = math.degrees(statics.equilibrium_angle_rad(pa, pv))
    return out


def _cavity(cond: Mapping[str, Any], over: dict[str, Any], metrics: Sequence[str]) -> dict:
    from soft_gripper_ros.models.cavity import CavityActuator, params_from_config

    data = _merge(base_config("cavity"), over)
    act = CavityActuator(params_from_config(data, str(cond.get("design", "deg0"))))
    p = float(cond.get("pressure_kpa", 8.0)) * 1e3
    angles = act.unit_angles_rad(p)
    lateral, longitudinal = act.tip_displacement_m(angles)
    values = {
        "angle_deg": math.degrees(act.bend_angle_rad(p)),
        "lateral_mm": lateral * 1e3,
        "longitudinal_mm": longitudinal * 1e3,
    }
    return {m: values[m] for m in metrics}


@dataclass(frozen=True)
class GripperSweep:
    """What a gripper's sweep can vary and measure."""

    evaluate: Callable[[Mapping[str, Any], dict[str, Any], Sequence[str]], dict[str, Any]]
    conditions: dict[str, str]
    metrics: dict[str, str]
    default_metric: str


GRIPPERS: dict[str, GripperSweep] = {
    "egripper": GripperSweep(
        _egripper,
        {},
        {
            "grip_onset_kpa": "grip onset of sphere_grasp_load_test [kPa] (001 Fig. 14)",
            "force_150kpa_n": "gripping force at 150 kPa of sphere_grasp_load_test [N]",
            "pull_off_150kpa_n": "pull-off force of load_test_150 [N]",
            "response_time_<P>kpa_ms": "Table 2 response time at P = 30..150 kPa [ms]",
        },
        "grip_onset_kpa",
    ),
    "dea": GripperSweep(
        _dea,
        {"voltage_kv": "applied voltage [kV] (default 5.4)"},
        {
            "tip_displacement_mm": "tip displacement, 35 mm lever [mm] (000 Fig. 11)",
            "angle_deg": "bending angle [deg]",
            "broken_down": "1 if the ramp broke down before the voltage",
            "voltage_reached_kv": "voltage at the end of the ramp [kV]",
        },
        "tip_displacement_mm",
    ),
    "varstiff": GripperSweep(
        _varstiff,
        {
            "pressure_kpa": "actuator pressure Pa [kPa] (default 60)",
            "vacuum_kpa": "module vacuum Pv [kPa] (<= 0, default 0)",
        },
        {
            "max_load_g": "load capacity [g] (002 Fig. 20)",
            "stiffness_nm_rad": "rotational stiffness [N m/rad]",
            "angle_deg": "free bending angle [deg]",
        },
        "max_load_g",
    ),
    "cavity": GripperSweep(
        _cavity,
        {
            "design": "deg0 | deg5 | hybrid (default deg0)",
            "pressure_kpa": "pressure [kPa] (default 8)",
        },
        {
            "angle_deg": "bending angle [deg] (003 Fig. 8)",
            "lateral_mm": "lateral tip displacement [mm] (003 Fig. 9)",
            "longitudinal_mm": "longitudinal tip displacement [mm] (003 Fig. 9)",
        },
        "angle_deg",
    ),
}
"""The grippers a sweep runs on."""


def evaluate(task: Task) -> dict[str, Any]:
    """Metrics of one grid point (a module-level function: picklable for processes and Dask)."""
    spec = GRIPPERS[task.gripper]
    cond = {k: v for k, v in task.params if k in spec.conditions}
    over = _nested((k, v) for k, v in task.params if k not in spec.conditions)
    return spec.evaluate(cond, over, task.metrics)


def check_task(task: Task) -> None:
    """Raise :class:`SweepError` naming a bad key path, condition or metric."""
    if task.gripper not in GRIPPERS:
        raise SweepError(f"gripper={task.gripper!r} must be one of {', '.join(GRIPPERS)}")
    spec = GRIPPERS[task.gripper]
    base = base_config(task.gripper)
    for name, _ in task.params:
        if name in spec.conditions:
            continue
        node: Any = base
        for key in name.split("."):
            if not isinstance(node, Mapping) or key not in node:
                conds = ", ".join(spec.conditions) or "none"
                raise SweepError(
                    f"--param {name}: not a key path of the {task.gripper} config (its top-level "
                    f"keys: {', '.join(sorted(base))}) nor a condition ({conds})"
                )
            node = node[key]
        if isinstance(node, Mapping):
            raise SweepError(f"--param {name}: a section, not a value (keys: {', '.join(node)})")
    for m in task.metrics:
        ok = m in spec.metrics or (
            task.gripper == "egripper"
            and m.startswith("response_time_")
            and m.endswith("kpa_ms")
            and m[len("response_time_") : -len("kpa_ms")] in ("30", "60", "90", "120", "150")
        )
        if not ok:
            raise SweepError(
                f"--metric {m}: unknown for {task.gripper}; one of {', '.join(spec.metrics)}"
            )


def grid(axes: Sequence[tuple[str, Sequence[Any]]]) -> list[tuple[tuple[str, Any], ...]]:
    """Cartesian product of the axes, first axis slowest (the table order)."""
    names = [n for n, _ in axes]
    return [
        tuple(zip(names, combo, strict=True)) for combo in itertools.product(*(v for _, v in axes))
    ]


# ----------------------------------------------------------------------------- executors


Mapper = Callable[[Callable[[Any], Any], Iterable[Any]], list[Any]]


def serial_map(fn: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
    """In this process."""
    return [fn(x) for x in items]


@contextmanager
def executor(
    scheduler: str | None = None, workers: int | None = None, serial: bool = False
) -> Iterator[Mapper]:
    """A map function over an executor, results in input order.

    :param scheduler: address of an existing Dask distributed scheduler (the client is closed at
        the end, the cluster is left running).
    :param workers: processes of the local pool (default: CPU count).
    :param serial: no pool: evaluate in this process.
    """
    if serial:
        yield serial_map
        return
    if scheduler:
        try:
            from distributed import Client
        except ModuleNotFoundError:
            raise SweepError(
                "--scheduler needs dask distributed: pip install -r requirements.txt "
                "(dask, distributed; pip only, no rosdep key)"
            ) from None
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise SweepError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        try:

            def dask_map(fn: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
                futures = client.map(fn, list(items), pure=False)
                return list(client.gather(futures))

            yield dask_map
        finally:
            client.close()
        return
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=workers) as pool:

        def pool_map(fn: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
            return list(pool.map(fn, list(items)))

        yield pool_map


# ----------------------------------------------------------------------------- studies


@dataclass
class SweepResult:
    """Rows (``params``, ``metrics``) of a sweep, the axes, and the study's extra record."""

    study: str
    gripper: str
    axes: list[tuple[str, list[Any]]]
    metrics: list[str]
    rows: list[dict[str, Any]]
    extra: dict[str, Any] = field(default_factory=dict)


def run_grid(
    gripper: str,
    axes: Sequence[tuple[str, Sequence[Any]]],
    metrics: Sequence[str],
    mapper: Mapper,
    study: str = "grid",
) -> SweepResult:
    """Evaluate the grid of ``axes`` with ``mapper``; rows in grid order."""
    points = grid(axes)
    tasks = [Task(gripper, p, tuple(metrics)) for p in points]
    if tasks:
        check_task(tasks[0])
    values = mapper(evaluate, tasks)
    rows = [{"params": dict(p), "metrics": v} for p, v in zip(points, values, strict=True)]
    return SweepResult(study, gripper, [(n, list(v)) for n, v in axes], list(metrics), rows)


def ga_objective(x_mm: Any) -> float:
    """002 Eq. (14) (:func:`soft_gripper_ros.models.varstiff.design_objective`), module level."""
    from soft_gripper_ros.models.varstiff import design_objective

    return float(design_objective(x_mm))


def run_varstiff_ga(
    mapper: Mapper, seed: int = 0, popsize: int = 8, maxiter: int = 30
) -> SweepResult:
    """The 002 GA (as :func:`soft_gripper_ros.models.varstiff.optimise_design`: the box and the
    linear constraints of Eq. (15)) with the population evaluated by ``mapper``."""
    import numpy as np
    from scipy.optimize import LinearConstraint, differential_evolution

    from soft_gripper_ros.models.varstiff import DESIGN_BOUNDS_MM, TABLE1_MM

    constraints = LinearConstraint(
        np.array([[-1.0, 0.0, 1.0], [-2.5, 0.0, 1.0], [1.0, 1.0, 0.0]]),
        np.array([1.0e-6, -np.inf, 15.0]),
        np.array([np.inf, 0.0, 20.0]),
    )
    result = differential_evolution(
        ga_objective,
        DESIGN_BOUNDS_MM,
        constraints=constraints,
        seed=seed,
        popsize=popsize,
        maxiter=maxiter,
        tol=1e-10,
        polish=True,
        updating="deferred",
        workers=lambda fn, xs: mapper(fn, list(xs)),
    )
    t0, r0, b0 = (float(v) for v in result.x)
    params = {"seed": seed, "popsize": popsize, "maxiter": maxiter}
    metrics = {
        "t0_mm": t0,
        "r0_mm": r0,
        "b0_mm": b0,
        "theta_deg": math.degrees(1.0 / float(result.fun)),
        "nfev": int(result.nfev),
    }
    extra = {"table1_mm": dict(TABLE1_MM), "message": str(result.message)}
    return SweepResult(
        "varstiff_ga",
        "varstiff",
        [],
        list(metrics),
        [{"params": params, "metrics": metrics}],
        extra,
    )


STUDY_AXES: dict[str, tuple[str, list[tuple[str, list[Any]]], list[str]]] = {
    "egripper_contact": (
        "egripper",
        [
            ("mechanics.palm_pad_offset_m", [0.0, 0.005, 0.010]),
            ("mechanics.finger_tilt_deg", [30.0, 35.0, 40.0]),
        ],
        ["grip_onset_kpa", "force_150kpa_n"],
    ),
    "dea_design": (
        "dea",
        [
            ("finger.membrane.prestretch", [3.0, 3.25, 3.5]),
            ("finger.membrane.layers", [1, 2]),
            ("voltage_kv", [3.6, 4.5, 5.4]),
        ],
        ["tip_displacement_mm", "angle_deg", "broken_down"],
    ),
}
"""Built-in grid studies: gripper, default axes, metrics (``--param`` replaces an axis or adds
one, ``--metric`` replaces the metrics)."""

STUDIES: tuple[str, ...] = ("grid", "varstiff_ga", *STUDY_AXES)


# ----------------------------------------------------------------------------- output


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else "-"
    return str(v)


def format_table(result: SweepResult) -> str:
    """The rows as a fixed-width table (params, then metrics)."""
    if not result.rows:
        return "(no grid points)"
    pnames = list(result.rows[0]["params"])
    mnames = list(result.rows[0]["metrics"])
    cells = [pnames + mnames] + [
        [_fmt(r["params"][n]) for n in pnames] + [_fmt(r["metrics"].get(m)) for m in mnames]
        for r in result.rows
    ]
    widths = [max(len(c[i]) for c in cells) for i in range(len(cells[0]))]
    lines = ["  ".join(c[i].rjust(widths[i]) for i in range(len(c))) for c in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def to_json(result: SweepResult) -> dict[str, Any]:
    """The result as a JSON-able mapping (non-finite numbers as null)."""

    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, Mapping):
            return {str(k): clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    return clean(
        {
            "study": result.study,
            "gripper": result.gripper,
            "axes": [{"name": n, "values": v} for n, v in result.axes],
            "metrics": result.metrics,
            "rows": result.rows,
            **result.extra,
        }
    )


def write_plot(result: SweepResult, path: Path) -> Path:
    """The first metric vs the first axis, one line per combination of the other axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    if result.axes and result.rows:
        x_name = result.axes[0][0]
        metric = result.metrics[0]
        lines: dict[tuple, list[tuple[Any, Any]]] = {}
        for r in result.rows:
            key = tuple((n, v) for n, v in r["params"].items() if n != x_name)
            lines.setdefault(key, []).append((r["params"][x_name], r["metrics"].get(metric)))
        for key, pts in lines.items():
            xs = [float(x) for x, y in pts if y is not None]
            ys = [float(y) for x, y in pts if y is not None]
            label = ", ".join(f"{n.split('.')[-1]}={v}" for n, v in key) or metric
            ax.plot(xs, ys, "o-", label=label)
        ax.set_xlabel(x_name)
        ax.set_ylabel(metric)
        ax.legend(fontsize=7)
    else:
        r = result.rows[0]["metrics"] if result.rows else {}
        ax.axis("off")
        ax.text(0.05, 0.5, "\n".join(f"{k} = {_fmt(v)}" for k, v in r.items()), fontsize=11)
    ax.set_title(f"soft-gripper sweep {result.study} ({result.gripper})")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- command


def parse_param(text: str) -> tuple[str, list[Any]]:
    """``key.path=v1,v2,...`` -> (key path, values parsed as YAML scalars)."""
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise argparse.ArgumentTypeError(f"--param {text!r}: expected key.path=v1,v2,...")
    out = []
    for v in values.split(","):
        try:
            value = yaml.safe_load(v.strip())
        except yaml.YAMLError:
            raise argparse.ArgumentTypeError(f"--param {text!r}: bad value {v!r}") from None
        if isinstance(value, str):
            try:  # PyYAML reads "1e-9" (no exponent sign) as a string
                value = float(value)
            except ValueError:
                pass
        out.append(value)
    return name.strip(), out


def main(argv: list[str] | None = None) -> int:
    """``soft-gripper sweep``."""
    import json

    ap = argparse.ArgumentParser(
        prog="soft-gripper sweep",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("study", nargs="?", default="grid", choices=STUDIES, help="what to run")
    ap.add_argument("--gripper", choices=sorted(GRIPPERS), default=None, help="grid: which model")
    ap.add_argument(
        "--param",
        action="append",
        type=parse_param,
        default=[],
        metavar="KEY=V1,V2",
        help="a grid axis: config key path or condition, comma-separated values (repeatable)",
    )
    ap.add_argument("--metric", action="append", default=None, help="metric(s) to compute")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address")
    ap.add_argument("--workers", type=int, default=None, help="local pool size (default: CPUs)")
    ap.add_argument("--serial", action="store_true", help="evaluate in this process")
    ap.add_argument("--json", type=Path, default=None, help="write the result as JSON")
    ap.add_argument("--plot", type=Path, default=None, help="write a PNG of the first metric")
    ap.add_argument("--seed", type=int, default=0, help="varstiff_ga: seed")
    ap.add_argument("--popsize", type=int, default=8, help="varstiff_ga: population factor")
    ap.add_argument("--maxiter", type=int, default=30, help="varstiff_ga: generations")
    ap.add_argument("--list", action="store_true", help="list conditions and metrics, then exit")
    a = ap.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        ap.error(f"--workers {a.workers}: must be >= 1")
    if a.list:
        for name, spec in GRIPPERS.items():
            print(f"{name}:")
            for c, d in spec.conditions.items():
                print(f"  condition {c}: {d}")
            for m, d in spec.metrics.items():
                print(f"  metric {m}: {d}")
        return 0
    start = time.monotonic()
    where = "serial" if a.serial else f"Dask {a.scheduler}" if a.scheduler else "local process pool"
    try:
        if a.study == "varstiff_ga":
            with executor(a.scheduler, a.workers, a.serial) as mapper:
                result = run_varstiff_ga(mapper, a.seed, a.popsize, a.maxiter)
        else:
            if a.study == "grid":
                if a.gripper is None or not a.param:
                    ap.error("grid: --gripper and at least one --param are required")
                gripper, axes = a.gripper, list(a.param)
                metrics = a.metric or [GRIPPERS[gripper].default_metric]
            else:
                gripper, default_axes, default_metrics = STUDY_AXES[a.study]
                if a.gripper not in (None, gripper):
                    ap.error(f"{a.study} runs on --gripper {gripper}")
                given = dict(a.param)
                axes = [(n, given.pop(n, v)) for n, v in default_axes] + list(given.items())
                metrics = a.metric or default_metrics
            check_task(Task(gripper, tuple((n, v[0]) for n, v in axes), tuple(metrics)))
            with executor(a.scheduler, a.workers, a.serial) as mapper:
                result = run_grid(gripper, axes, metrics, mapper, a.study)
    except SweepError as exc:
        ap.error(str(exc))
    print(
        f"soft-gripper sweep {result.study} ({result.gripper}, {where}), "
        f"{len(result.rows)} points, {time.monotonic() - start:.1f} s wall\n"
    )
    print(format_table(result))
    if result.extra:
        for k, v in result.extra.items():
            print(f"{k}: {v}")
    if a.json is not None:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(to_json(result), indent=2) + "\n", encoding="utf-8")
        print(f"json: {a.json}")
    if a.plot is not None:
        print(f"plot: {write_plot(result, a.plot)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
