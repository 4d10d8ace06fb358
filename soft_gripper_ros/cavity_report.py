"""The inclined-cavity bench's sweep beside the paper's numbers (003_d32e3da1edaa47ab.txt), rows
in the format of :mod:`soft_gripper_ros.report` / ``soft-gripper validate`` (``paper`` = the
seed file name; SI units as :func:`soft_gripper_ros.calibration.cavity.validation_rows`: rad,
m, Pa).

The bench's ``pressure_sweep`` (config/cavity_sequences.yaml) holds every load until the
actuators have settled; the controller moves to the next load only then. A load's settled state
is therefore the plant's output at the tick the controller publishes the *next* setpoint on the
actuator's channel (that tick's plant output is the last one integrated under the old load: the
command reaches the valves one tick later). :func:`settled_points` reads exactly that, from the
in-process bench's recorded topics (:func:`points_from_recorded`) or from a bag
(:func:`points_from_bag`), so the report of a run and of its bag are the same numbers.

``python -m soft_gripper_ros.cavity_report [--json FILE] [--bag DIR]`` runs the sweep in
process (about 5 s simulated, ~2 s wall) or reads a bag, and prints the table.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from soft_gripper_ros.calibration.cavity import (
    CALIBRATION_TOLERANCE,
    PREDICTION_8KPA_EXP_DEG,
    PREDICTION_8KPA_FEM_DEG,
    PREDICTION_TOLERANCE,
    TARGETS_DEG,
)
from soft_gripper_ros.models.cavity import PAPER_003
from soft_gripper_ros.report import summary_row

SETPOINT_TOPIC = "/valves/{channel}/set_pressure"
FEM_8KPA_DEG = PREDICTION_8KPA_FEM_DEG
"""003 Sec. 3.3: the 0 deg design at 8 kPa, 4 mm quadratic mesh (calibration/cavity.py)."""
EXPERIMENT_8KPA_DEG = PREDICTION_8KPA_EXP_DEG
"""003 Sec. 3.3: the experiment at 8 kPa."""
PAPER_SATURATION_KPA = 14.0
"""003 Sec. 4: the 0 deg actuator's angle 'reaches its limit' at 14 kPa."""
SATURATION_STEP_FRACTION = 0.25
"""A 2 kPa load step whose angle gain is below this fraction of the 4 -> 6 kPa gain counts as
saturated (the knee criterion of ``soft-gripper validate``, here on the bench's steps)."""
DEG5_INCREASE = 1.9331
"""003 abstract / Sec. 4: the 5 deg design's angle grows by 193.31 % from 4 to 16 kPa."""


@dataclass(frozen=True)
class SweepPoint:
    """One settled load of one actuator.

    :param actuator: its name (the joint name, e.g. ``deg0``).
    :param setpoint_pa: the load's setpoint [Pa gauge].
    :param chamber_gauge_pa: the chamber pressure reached [Pa gauge].
    :param angle_rad: the settled bending angle [rad].
    :param lateral_m: lateral tip displacement [m] (003 Fig. 9).
    :param longitudinal_m: longitudinal tip displacement [m] (003 Fig. 9).
    :param time_s: when it was read [s simulated].
    """

    actuator: str
    setpoint_pa: float
    chamber_gauge_pa: float
    angle_rad: float
    lateral_m: float
    longitudinal_m: float
    time_s: float


def settled_points(
    channel_of: Mapping[str, str],
    setpoints: Mapping[str, Sequence[tuple[int, float]]],
    angles: Sequence[tuple[int, Mapping[str, float]]],
    displacements: Sequence[tuple[int, Mapping[str, float]]],
    chamber_pa: Sequence[tuple[int, Mapping[str, float]]],
) -> list[SweepPoint]:
    """The settled loads (module doc) of every actuator.

    :param channel_of: actuator name -> its valve channel.
    :param setpoints: per channel, ``(stamp_ns, setpoint [Pa gauge])`` in publication order.
    :param angles: ``(stamp_ns, {actuator: angle [rad]})`` (``/cavity/joint_states``).
    :param displacements: ``(stamp_ns, {"<actuator>.lateral_m": ..., ...})``.
    :param chamber_pa: ``(stamp_ns, {actuator: pressure [Pa abs]})``.
    :returns: per actuator (``channel_of`` order), every load > 0 followed by another
        setpoint, in order.
    """
    from soft_gripper_ros.models.constants import P_ATM_PA

    by_stamp = [dict(angles), dict(displacements), dict(chamber_pa)]
    out: list[SweepPoint] = []
    for name, channel in channel_of.items():
        events = list(setpoints.get(channel, ()))
        for (_, value), (stamp, _) in zip(events, events[1:], strict=False):
            if value <= 0.0:
                continue
            a, d, c = (table.get(stamp) for table in by_stamp)
            if a is None or d is None or c is None:
                continue
            out.append(
                SweepPoint(
                    name,
                    float(value),
                    float(c[name]) - P_ATM_PA,
                    float(a[name]),
                    float(d[f"{name}.lateral_m"]),
                    float(d[f"{name}.longitudinal_m"]),
                    stamp * 1e-9,
                )
            )
    return out


def points_from_recorded(
    channel_of: Mapping[str, str], recorded: Mapping[str, Sequence[tuple[int, Any]]], tick_ns: int
) -> list[SweepPoint]:
    """:func:`settled_points` from :class:`~soft_gripper_ros.sim.gripper_bench.GripperBench`
    ``recorded`` (``(tick, port value)`` per topic; :data:`RECORD_TOPICS` of the channels)."""
    from soft_gripper_ros.sim.participants.cavity_plant import (
        CHAMBER_PRESSURE_TOPIC,
        JOINT_STATES_TOPIC,
        TIP_DISPLACEMENT_TOPIC,
    )

    setpoints = {
        ch: [
            (k * tick_ns, float(v)) for k, v in recorded.get(SETPOINT_TOPIC.format(channel=ch), ())
        ]
        for ch in set(channel_of.values())
    }
    angles = [
        (k * tick_ns, dict(zip(v.names, v.position, strict=True)))
        for k, v in recorded.get(JOINT_STATES_TOPIC, ())
    ]
    disp = [(k * tick_ns, v.as_dict()) for k, v in recorded.get(TIP_DISPLACEMENT_TOPIC, ())]
    chamber = [(k * tick_ns, v.as_dict()) for k, v in recorded.get(CHAMBER_PRESSURE_TOPIC, ())]
    return settled_points(channel_of, setpoints, angles, disp, chamber)


def record_topics(channels: Iterable[str]) -> tuple[str, ...]:
    """The topics :func:`points_from_recorded` needs."""
    from soft_gripper_ros.sim.participants.cavity_plant import (
        CHAMBER_PRESSURE_TOPIC,
        JOINT_STATES_TOPIC,
        TIP_DISPLACEMENT_TOPIC,
    )

    return (
        *(SETPOINT_TOPIC.format(channel=ch) for ch in channels),
        JOINT_STATES_TOPIC,
        TIP_DISPLACEMENT_TOPIC,
        CHAMBER_PRESSURE_TOPIC,
    )


def points_from_bag(channel_of: Mapping[str, str], bag: str | Path) -> list[SweepPoint]:
    """:func:`settled_points` from a recorded bag (log time = the tick's stamp)."""
    from soft_gripper_ros.bag.reader import BagReader

    def labelled(msg: Any) -> dict[str, float]:
        names = msg.layout.dim[0].label.split(",") if msg.layout.dim and len(msg.data) else []
        return dict(zip(names, (float(v) for v in msg.data), strict=True))

    channels = sorted(set(channel_of.values()))
    topics = record_topics(channels)
    setpoints: dict[str, list[tuple[int, float]]] = {ch: [] for ch in channels}
    angles, disp, chamber = [], [], []
    with BagReader(bag) as reader:
        for m in reader.decoded_messages(list(topics)):
            t = int(m.log_time_ns)
            if m.topic.startswith("/valves/"):
                setpoints[m.topic.split("/")[2]].append((t, float(m.message.data)))
            elif m.topic.endswith("joint_states"):
                angles.append((t, dict(zip(m.message.name, m.message.position, strict=True))))
            elif m.topic.endswith("tip_displacement"):
                disp.append((t, labelled(m.message)))
            else:
                chamber.append((t, labelled(m.message)))
    return settled_points(channel_of, setpoints, angles, disp, chamber)


_row = partial(summary_row, paper=PAPER_003, nonfinite_as_none=True)
"""A summary row of this paper (:func:`soft_gripper_ros.report.summary_row`)."""


def _design_of(actuator: str, designs: Mapping[str, str] | None) -> str:
    return (designs or {}).get(actuator, actuator)


def summary_rows(
    points: Sequence[SweepPoint], designs: Mapping[str, str] | None = None
) -> list[dict[str, Any]]:
    """Rows of the bench sweep: per design the calibration points (4 / 16 kPa, ±5 %), the
    0 deg 8 kPa prediction (±10 % of 58.8 deg FEM) and the experiment's 56 deg (reported), the
    saturation of the 2 kPa steps, the 5 deg design's 4 -> 16 kPa increase, and every settled
    load's angle, lateral and longitudinal tip displacement (reported).

    :param points: :func:`settled_points`.
    :param designs: actuator name -> its 003 design (default: the name is the design).
    """
    out: list[dict[str, Any]] = []
    by_actuator: dict[str, dict[float, SweepPoint]] = {}
    for pt in points:
        by_actuator.setdefault(pt.actuator, {})[round(pt.setpoint_pa / 1e3, 6)] = pt
    for name, loads in by_actuator.items():
        design = _design_of(name, designs)
        label = f"cavity bench {name}" + (f" ({design})" if design != name else "")
        targets = TARGETS_DEG.get(design)
        if targets is not None:
            for kpa, ref in zip((4.0, 16.0), targets, strict=True):
                if kpa in loads:
                    out.append(
                        _row(
                            f"{label} settled angle at {kpa:g} kPa (FEM, calibration point)",
                            math.radians(ref),
                            loads[kpa].angle_rad,
                            "rad",
                            CALIBRATION_TOLERANCE,
                            "calibration",
                        )
                    )
        if design == "deg0" and 8.0 in loads:
            theta8 = loads[8.0].angle_rad
            out.append(
                _row(
                    f"{label} settled angle at 8 kPa (FEM, 4 mm quadratic)",
                    math.radians(FEM_8KPA_DEG),
                    theta8,
                    "rad",
                    PREDICTION_TOLERANCE,
                    "prediction",
                )
            )
            out.append(
                _row(
                    f"{label} settled angle at 8 kPa (experiment)",
                    math.radians(EXPERIMENT_8KPA_DEG),
                    theta8,
                    "rad",
                    None,
                    "reported",
                )
            )
        kpas = sorted(loads)
        gains = [
            (b, loads[b].angle_rad - loads[a].angle_rad)
            for a, b in zip(kpas, kpas[1:], strict=False)
        ]
        if gains and 4.0 in loads and 6.0 in loads and 14.0 in loads and 16.0 in loads:
            first = gains[0][1]
            ratio = (loads[16.0].angle_rad - loads[14.0].angle_rad) / first
            out.append(
                _row(
                    f"{label} step gain ratio 14-16 / 4-6 kPa (saturation < 1)",
                    None,
                    ratio,
                    "-",
                    None,
                    "reported",
                )
            )
            knee = next((b for b, g in gains if g < SATURATION_STEP_FRACTION * first), None)
            out.append(
                _row(
                    f"{label} first 2 kPa step gaining < {SATURATION_STEP_FRACTION:g} x the "
                    "4-6 kPa step (end pressure)",
                    PAPER_SATURATION_KPA * 1e3 if design == "deg0" else None,
                    None if knee is None else knee * 1e3,
                    "Pa",
                    None,
                    "reported",
                )
            )
        if design == "deg5" and 4.0 in loads and 16.0 in loads:
            out.append(
                _row(
                    f"{label} angle increase 4 -> 16 kPa",
                    DEG5_INCREASE,
                    loads[16.0].angle_rad / loads[4.0].angle_rad - 1.0,
                    "-",
                    None,
                    "reported",
                )
            )
        for kpa in kpas:
            pt = loads[kpa]
            for what, value, unit in (
                ("settled angle", pt.angle_rad, "rad"),
                ("lateral tip displacement", pt.lateral_m, "m"),
                ("longitudinal tip displacement", pt.longitudinal_m, "m"),
                ("chamber pressure reached", pt.chamber_gauge_pa, "Pa"),
            ):
                out.append(
                    _row(f"{label} {what} at {kpa:g} kPa", None, value, unit, None, "reported")
                )
    return out


def run_sweep(
    config: Mapping[str, Any] | None = None,
    sequences: Sequence[str] = ("pressure_sweep",),
    seed: int | None = None,
    max_sim_time_s: float = 120.0,
    record: Sequence[str] = (),
) -> tuple[list[SweepPoint], dict[str, Any]]:
    """Run ``sequences`` on the in-process bench (the lockstep graph, no ROS).

    :param record: further topics whose ``(tick, value)`` are kept in ``info["recorded"]``.
    :returns: the settled points and ``{"sim_time_s", "ticks", "outcome", "message",
        "config", "recorded"}``.
    :raises RuntimeError: when the sequences do not end within ``max_sim_time_s``.
    """
    from soft_gripper_ros.sim.lockstep.graph import Graph
    from soft_gripper_ros.sim.participants.cavity_bench import (
        CAVITY_ROLES,
        build_cavity,
        load_cavity_bench,
    )
    from soft_gripper_ros.sim.participants.grippers import BuildOptions

    cfg = dict(config) if config is not None else load_cavity_bench()
    tick_ns = int(round(float(cfg["tick_period_s"]) * 1e9))
    options = BuildOptions(seed=seed, autostart=tuple(sequences), stop_when_done=True)
    parts = [build_cavity(role, cfg, options) for role, _ in CAVITY_ROLES]
    graph = Graph(parts, tick_ns, names=[n for _, n in CAVITY_ROLES])
    channel_of = {str(a["name"]): str(a["channel"]) for a in cfg["actuators"]}
    wanted = set(record_topics(cfg["channels"])) | set(record)
    recorded: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}

    def observe(tick: Any, _name: str, outs: Any) -> None:
        for o in outs:
            if o.topic in wanted:
                recorded[o.topic].append((tick.index, o.value))

    graph.observers.append(observe)
    controller = parts[-1]
    max_ticks = int(max_sim_time_s * 1e9 / tick_ns)
    while not graph.wants_stop:
        if graph.tick_index >= max_ticks:
            raise RuntimeError(f"{list(sequences)} did not end within {max_sim_time_s} s")
        graph.step()
    status = controller.core.sequencer.status
    info = {
        "sim_time_s": graph.tick_index * tick_ns * 1e-9,
        "ticks": graph.tick_index + 1,
        "outcome": status.outcome.value,
        "message": status.message,
        "config": cfg,
        "recorded": recorded,
    }
    return points_from_recorded(channel_of, recorded, tick_ns), info


def designs_of(config: Mapping[str, Any]) -> dict[str, str]:
    """Actuator name -> design, from a bench config."""
    return {str(a["name"]): str(a["design"]) for a in config["actuators"]}


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m soft_gripper_ros.cavity_report``: the sweep's table (and ``--json``)."""
    from soft_gripper_ros.report import format_table, write_json
    from soft_gripper_ros.sim.participants.cavity_bench import load_cavity_bench

    ap = argparse.ArgumentParser(prog="python -m soft_gripper_ros.cavity_report")
    ap.add_argument("--config", default="cavity_bench.yaml", help="bench config")
    ap.add_argument("--bag", type=Path, default=None, help="read the sweep from this bag")
    ap.add_argument("--json", type=Path, default=None, help="write the rows as JSON")
    a = ap.parse_args(argv)
    cfg = load_cavity_bench(a.config)
    if a.bag is not None:
        points = points_from_bag(
            {str(x["name"]): str(x["channel"]) for x in cfg["actuators"]}, a.bag
        )
        note = f"from {a.bag}"
    else:
        points, info = run_sweep(cfg)
        note = f"{info['sim_time_s']:.2f} s simulated, sweep {info['outcome']}"
    rows = summary_rows(points, designs_of(cfg))
    print(format_table(rows))
    print(f"\n{len(points)} settled loads, {note}")
    if a.json is not None:
        write_json(rows, a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
