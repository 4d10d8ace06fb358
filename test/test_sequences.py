"""The sequences schema: shipped config, unit conversion, flattening and exact error messages."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from soft_gripper_ros.control.sequences import (
    HoldStep,
    LoadTestPointStep,
    RampStep,
    ReleaseStep,
    ResponseTimeStep,
    SequenceError,
    SetPressureStep,
    WaitStep,
    load_sequences,
    parse_sequences,
)

CONFIG = Path(__file__).resolve().parents[1] / "config" / "sequences.yaml"


def one(steps: list[Any], name: str = "a", **kw: Any):
    return parse_sequences({"sequences": {name: {"steps": steps}}}, **kw)[name]


def nominal_duration_s(steps) -> float:
    """Lower bound of the simulated time: the fixed durations of every step."""
    total = 0.0
    for s in steps:
        if isinstance(s, HoldStep):
            total += s.duration_s
        elif isinstance(s, ResponseTimeStep):
            total += s.settle_s + s.hold_s + s.vent_s
        elif isinstance(s, RampStep):
            total += s.duration_s if s.duration_s is not None else 0.0
        elif isinstance(s, LoadTestPointStep):
            total += s.settle_s
    return total


def worst_duration_s(steps) -> float:
    """Upper bound: every wait, pull and reseat runs into its timeout."""
    total = nominal_duration_s(steps)
    for s in steps:
        if isinstance(s, WaitStep) and s.timeout_s is not None:
            total += s.timeout_s
        elif isinstance(s, LoadTestPointStep):
            total += s.pull_timeout_s + s.reseat_timeout_s
    return total


# ----------------------------------------------------------------------------- shipped config


def test_shipped_config_has_the_required_sequences():
    seqs = load_sequences(CONFIG)
    assert {"open", "close", "vent_all", "response_time_test", "sphere_grasp_load_test"} <= set(
        seqs
    )
    for name, seq in seqs.items():
        assert seq.name == name and seq.description and seq.steps


def test_response_time_test_follows_table2():
    steps = load_sequences(CONFIG)["response_time_test"].steps
    points = [s for s in steps if isinstance(s, ResponseTimeStep)]
    assert [p.pressure_pa for p in points] == [30e3, 60e3, 90e3, 120e3, 150e3]
    for p in points:
        assert p.channels == ("p1", "p2", "p3") and p.laser == "fingertip"
        assert (p.settle_s, p.hold_s, p.vent_s) == (0.15, 0.6, 1.2)
        assert p.hold_s > 1.5 * 0.321  # the slowest Table 2 response must settle in the record
    assert points[0].name == "measure_response_time[pressure_kpa=30]"


def test_sphere_grasp_load_test_follows_section_431():
    steps = load_sequences(CONFIG)["sphere_grasp_load_test"].steps
    ramp = next(s for s in steps if isinstance(s, RampStep))
    assert ramp.to_pa == 150e3 and ramp.rate_pa_s == 50e3 and ramp.detect_contact is not None
    assert ramp.detect_contact.moment_threshold_nm == 0.02
    assert ramp.detect_contact.min_pressure_pa == 5e3
    points = [s for s in steps if isinstance(s, LoadTestPointStep)]
    assert [p.pressure_pa for p in points] == [k * 10e3 for k in range(16)]
    assert all(p.pull_channel == "load" and p.laser == "object" for p in points)
    assert steps.index(ramp) < steps.index(points[0])
    assert isinstance(steps[-2], ReleaseStep) and "load" in steps[-2].channels


def test_shipped_sequences_are_short_but_physical():
    seqs = load_sequences(CONFIG)
    response = seqs["response_time_test"].steps
    load = seqs["sphere_grasp_load_test"].steps
    nominal = nominal_duration_s(response) + nominal_duration_s(load)
    assert 10.0 < nominal < 40.0
    # even if every pull runs to its timeout the demo stays around a minute of simulated time
    assert worst_duration_s(response) + worst_duration_s(load) < 70.0


# ----------------------------------------------------------------------------- conversion


def test_human_units_are_converted_to_si():
    seq = one(
        [
            {"kind": "set_pressure", "channels": "p2", "pressure_kpa": 42.5, "charge": True},
            {"kind": "ramp", "channels": ["p1"], "to_kpa": 100, "rate_kpa_s": 25},
            {"kind": "ramp", "channels": ["load"], "from_kpa": 10, "to_kpa": 400, "duration_s": 2},
            {"kind": "wait", "condition": "angle", "angle_deg": 45, "segments": ["f1_s2"]},
            {"kind": "wait", "condition": "pressure_reached", "tolerance_kpa": 1.5},
            {"kind": "wait", "condition": "stall", "min_pressure_kpa": 8, "timeout_s": 1},
        ]
    )
    sp, ramp, ramp_load, angle, reached, stall = seq.steps
    assert sp == SetPressureStep("set_pressure", ("p2",), 42500.0, True)
    assert (ramp.to_pa, ramp.rate_pa_s, ramp.duration_s, ramp.from_pa) == (1e5, 25e3, None, None)
    assert (ramp_load.from_pa, ramp_load.to_pa, ramp_load.duration_s) == (1e4, 4e5, 2.0)
    assert angle.angle_rad == pytest.approx(math.pi / 4) and angle.segments == (4,)
    assert reached.tolerance_pa == 1500.0 and reached.channels == ("p1", "p2", "p3")
    assert stall.contact is not None and stall.contact.moment_threshold_nm is None
    assert stall.contact.min_pressure_pa == 8000.0 and stall.timeout_s == 1.0


def test_repeat_forms_are_equivalent_and_substitute_variables():
    body = [{"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": "$p"}]
    inline = one([{"kind": "repeat", "for": "p in [10, 20.5]", "steps": body}])
    listed = one([{"kind": "repeat", "for": "p", "values": [10, 20.5], "steps": body}])
    braces = one(
        [
            {
                "kind": "repeat",
                "for": "p",
                "values": [10, 20.5],
                "steps": [{"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": "${p}"}],
            }
        ]
    )
    assert inline == listed == braces
    assert [s.pressure_pa for s in inline.steps] == [10e3, 20.5e3]
    assert [s.name for s in inline.steps] == ["set_pressure[p=10]", "set_pressure[p=20.5]"]


def test_nested_repeat_flattens_in_order():
    seq = one(
        [
            {
                "kind": "repeat",
                "for": "a in [1, 2]",
                "steps": [
                    {
                        "kind": "repeat",
                        "for": "b in [3, 4, 5]",
                        "steps": [{"kind": "hold", "name": "h", "duration_s": "$b"}],
                    },
                    {"kind": "hold", "duration_s": "$a"},
                ],
            }
        ]
    )
    assert [s.duration_s for s in seq.steps] == [3, 4, 5, 1, 3, 4, 5, 2]
    assert seq.steps[0].name == "h[a=1,b=3]" and seq.steps[3].name == "hold[a=1]"


def test_load_test_pressure_range_and_defaults():
    seq = one(
        [{"kind": "load_test", "pressures_kpa": {"from_kpa": 0, "to_kpa": 30, "step_kpa": 10}}]
    )
    assert [s.pressure_pa for s in seq.steps] == [0.0, 10e3, 20e3, 30e3]
    first = seq.steps[0]
    assert first.name == "load_test[pressure_kpa=0]" and first.pull_channel == "load"
    assert first.grip_channels == ("p1", "p2", "p3") and first.on_reseat_timeout == "fail"


def test_detect_contact_true_uses_the_defaults_and_pressure_limit_override():
    seq = one(
        [
            {
                "kind": "ramp",
                "channels": ["p1"],
                "to_kpa": 180,
                "rate_kpa_s": 50,
                "detect_contact": True,
            }
        ],
        max_pressure_kpa={"p1": 200},
    )
    assert seq.steps[0].detect_contact is not None and seq.steps[0].to_pa == 180e3
    with pytest.raises(SequenceError, match=r"to_kpa=180 must be in \[0, 150\]"):
        one([{"kind": "ramp", "channels": ["p1"], "to_kpa": 180, "rate_kpa_s": 50}])


# ----------------------------------------------------------------------------- errors

ERROR_CASES: list[tuple[Any, str]] = [
    (
        {"a": {"steps": [{"kind": "squeeze"}]}},
        "sequences: sequences.a.steps[0].kind='squeeze' must be one of {'directional', "
        "'hold', 'load_test', 'measure_response_time', 'ramp', 'release', 'repeat', 'rig', "
        "'set_pressure', 'vent', 'wait'}: step kind",
    ),
    (
        {"a": {"steps": [{"kind": "set_pressure", "channels": ["p1"]}]}},
        "sequences: sequences.a.steps[0].pressure_kpa must be given (kPa): "
        "proportional-valve setpoint, gauge",
    ),
    (
        {
            "a": {
                "steps": [
                    {"kind": "hold", "duration_s": 1},
                    {"kind": "set_pressure", "channels": ["p1", "load"], "pressure_kpa": 200},
                ]
            }
        },
        "sequences: sequences.a.steps[1].pressure_kpa=200 must be in [0, 150] (kPa): "
        "proportional-valve setpoint, gauge",
    ),
    (
        {"a": {"steps": [{"kind": "set_pressure", "channels": ["load"], "pressure_kpa": 700}]}},
        "sequences: sequences.a.steps[0].pressure_kpa=700 must be in [0, 600] (kPa): "
        "proportional-valve setpoint, gauge",
    ),
    (
        {"a": {"steps": [{"kind": "vent", "channels": ["p4"]}]}},
        "sequences: sequences.a.steps[0].channels=['p4'] must be a non-empty list of "
        "distinct strings from {'p1', 'p2', 'p3', 'load'}: valve channels to vent",
    ),
    (
        {"a": {"steps": [{"kind": "set_pressure", "channels": ["p1"], "pressure": 20}]}},
        "sequences: sequences.a.steps[0].pressure=20 is an unknown key; allowed: channels, "
        "charge, pressure_kpa",
    ),
    (
        {"a": {"steps": [{"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": "high"}]}},
        "sequences: sequences.a.steps[0].pressure_kpa='high' must be a number in [0, 150] "
        "(kPa): proportional-valve setpoint, gauge",
    ),
    (
        {"a": {"steps": [{"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": True}]}},
        "sequences: sequences.a.steps[0].pressure_kpa=True must be a number in [0, 150] "
        "(kPa): proportional-valve setpoint, gauge",
    ),
    (
        {
            "a": {
                "steps": [
                    {
                        "kind": "ramp",
                        "channels": ["p1"],
                        "to_kpa": 20,
                        "rate_kpa_s": 5,
                        "duration_s": 2,
                    }
                ]
            }
        },
        "sequences: sequences.a.steps[0] must have exactly one of rate_kpa_s and duration_s",
    ),
    (
        {"a": {"steps": [{"kind": "ramp", "channels": ["p1"], "to_kpa": 20, "rate_kpa_s": 0}]}},
        "sequences: sequences.a.steps[0].rate_kpa_s=0 must be in (0, 10000] (kPa/s): ramp "
        "rate (or duration_s)",
    ),
    (
        {
            "a": {
                "steps": [
                    {
                        "kind": "ramp",
                        "channels": ["p1"],
                        "to_kpa": 20,
                        "rate_kpa_s": 5,
                        "detect_contact": {"stall_s": 1},
                    }
                ]
            }
        },
        "sequences: sequences.a.steps[0].detect_contact.stall_s=1 is an unknown key; "
        "allowed: contact_time_s, filter_time_constant_s, min_pressure_kpa, "
        "moment_threshold_nm, stall_time_s, velocity_threshold_rad_s",
    ),
    (
        {"a": {"steps": [{"kind": "wait", "condition": "time", "elapsed_s": 1, "angle_deg": 3}]}},
        "sequences: sequences.a.steps[0].angle_deg=3 does not apply to condition 'time'; "
        "allowed: elapsed_s, on_timeout, timeout_s",
    ),
    (
        {"a": {"steps": [{"kind": "wait", "condition": "hunger"}]}},
        "sequences: sequences.a.steps[0].condition='hunger' must be one of {'contact', "
        "'stall', 'angle', 'pressure_reached', 'time', 'settled'}: what to wait for",
    ),
    (
        {"a": {"steps": [{"kind": "wait", "condition": "time", "elapsed_s": 1, "timeout_s": -1}]}},
        "sequences: sequences.a.steps[0].timeout_s=-1 must be in (0, 3600] (s): give up "
        "after this long (none = never)",
    ),
    (
        {"a": {"steps": [{"kind": "wait", "condition": "contact", "on_timeout": "panic"}]}},
        "sequences: sequences.a.steps[0].on_timeout='panic' must be one of {'fail', "
        "'continue'}: what a timeout does",
    ),
    (
        {
            "a": {
                "steps": [
                    {"kind": "wait", "condition": "angle", "angle_deg": 10, "segments": ["f3_s1"]}
                ]
            }
        },
        "sequences: sequences.a.steps[0].segments=['f3_s1'] must be a non-empty list of "
        "strings from {'f0_s1', 'f0_s2', 'f0_s3', 'f1_s1', 'f1_s2', 'f1_s3', 'f2_s1', "
        "'f2_s2', 'f2_s3'}: segments compared",
    ),
    (
        {
            "a": {
                "steps": [
                    {"kind": "hold", "duration_s": 1},
                    {
                        "kind": "repeat",
                        "for": "p in [10, 20]",
                        "steps": [
                            {"kind": "set_pressure", "channels": ["p1"], "pressure_kpa": "$q"}
                        ],
                    },
                ]
            }
        },
        "sequences: sequences.a.steps[1](p=10).steps[0].pressure_kpa='$q' must name a "
        "repeat variable in scope (known: p)",
    ),
    (
        {
            "a": {
                "steps": [
                    {
                        "kind": "repeat",
                        "for": "pressure_kpa in [10, 200]",
                        "steps": [
                            {"kind": "hold", "duration_s": 1},
                            {"kind": "measure_response_time", "pressure_kpa": "$pressure_kpa"},
                        ],
                    }
                ]
            }
        },
        "sequences: sequences.a.steps[0](pressure_kpa=200).steps[1].pressure_kpa=200 must "
        "be in [0, 150] (kPa): proportional-valve setpoint, gauge",
    ),
    (
        {
            "a": {
                "steps": [
                    {
                        "kind": "repeat",
                        "for": "x in [1]",
                        "steps": [
                            {
                                "kind": "repeat",
                                "for": "x in [2]",
                                "steps": [{"kind": "hold", "duration_s": 1}],
                            }
                        ],
                    }
                ]
            }
        },
        "sequences: sequences.a.steps[0](x=1).steps[0].for='x in [2]' must not shadow the "
        "enclosing variable 'x'",
    ),
    (
        {"a": {"steps": [{"kind": "repeat", "for": "x in oops", "steps": []}]}},
        "sequences: sequences.a.steps[0].for='x in oops' must give a non-empty list of "
        "numbers to variable 'x'",
    ),
    (
        {"a": {"steps": [{"kind": "repeat", "for": "x in [1]", "steps": []}]}},
        "sequences: sequences.a.steps[0](x=1).steps=[] must be a non-empty list of steps",
    ),
    (
        {"a": {"steps": [{"kind": "load_test", "pressures_kpa": [0, 160]}]}},
        "sequences: sequences.a.steps[0].pressures_kpa[1]=160 must be in [0, 150] (kPa): "
        "grip pressure, gauge",
    ),
    (
        {"a": {"steps": [{"kind": "load_test", "pressures_kpa": [10], "pull_target_kpa": 0}]}},
        "sequences: sequences.a.steps[0].pull_target_kpa=0 must be in (0, 600] (kPa): final "
        "pull setpoint, gauge",
    ),
    (
        {"a": {"steps": [{"kind": "load_test", "pressures_kpa": [10], "pull_channel": "p1"}]}},
        "sequences: sequences.a.steps[0].pull_channel='p1' must be one of {'load'}: channel "
        "of the loading cylinder",
    ),
    (
        {"a": {"steps": ["hold"]}},
        "sequences: sequences.a.steps[0]='hold' must be a mapping with a 'kind' key",
    ),
    (
        {"a": {"steps": [{"kind": "directional", "channels": ["p1"], "charge": "yes"}]}},
        "sequences: sequences.a.steps[0].charge='yes' must be true or false: true charges "
        "the line, false vents it",
    ),
    (
        {"cancel": {"steps": [{"kind": "hold", "duration_s": 1}]}},
        "sequences: sequences.cancel must be renamed: sequence names match "
        "[A-Za-z_][A-Za-z0-9_]* and are not one of {'cancel'}",
    ),
    ({"a": {"steps": []}}, "sequences: sequences.a.steps=[] must be a non-empty list of steps"),
    (
        {"a": {"stepz": []}},
        "sequences: sequences.a.stepz=[] is an unknown key; allowed: description, steps",
    ),
]


@pytest.mark.parametrize(("sequences", "message"), ERROR_CASES)
def test_schema_errors_name_sequence_step_field_value_and_range(sequences, message):
    with pytest.raises(SequenceError) as info:
        parse_sequences({"sequences": sequences})
    assert str(info.value) == message


def test_document_level_errors(tmp_path):
    with pytest.raises(
        SequenceError, match=r"^sequences: extra=1 is an unknown key; allowed: sequences$"
    ):
        parse_sequences(
            {"sequences": {"a": {"steps": [{"kind": "hold", "duration_s": 1}]}}, "extra": 1}
        )
    with pytest.raises(SequenceError, match=r"^sequences: sequences=\{\} must be a non-empty"):
        parse_sequences({"sequences": {}})
    missing = tmp_path / "nope.yaml"
    with pytest.raises(SequenceError, match=r"cannot be read"):
        load_sequences(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("sequences: {a: [\n", encoding="utf-8")
    with pytest.raises(SequenceError, match=r"is not valid YAML"):
        load_sequences(broken)
    bad = tmp_path / "bad.yaml"  # a deliberately invalid config, as a file
    bad.write_text(
        "sequences:\n  close:\n    steps:\n      - {kind: ramp, channels: [p1], to_kpa: 90,"
        " rate_kpa_s: -3}\n",
        encoding="utf-8",
    )
    with pytest.raises(SequenceError) as info:
        load_sequences(bad)
    assert str(info.value) == (
        f"{bad}: sequences.close.steps[0].rate_kpa_s=-3 must be in (0, 10000] (kPa/s): "
        "ramp rate (or duration_s)"
    )
    assert info.value.file == str(bad) and info.value.path == "sequences.close.steps[0].rate_kpa_s"
    with pytest.raises(SequenceError, match=r"max_pressure_kpa\['p9'\]=100"):
        parse_sequences({"sequences": {}}, max_pressure_kpa={"p9": 100})


def test_rig_step_parses_and_rejects_bad_values() -> None:
    from soft_gripper_ros.control.sequences import RigStep, SequenceError, parse_sequences

    seqs = parse_sequences(
        {"sequences": {"s": {"steps": [{"kind": "rig", "object": "unmounted"}]}}}
    )
    assert seqs["s"].steps == (RigStep("rig", False),)
    with pytest.raises(SequenceError, match="object"):
        parse_sequences({"sequences": {"s": {"steps": [{"kind": "rig", "object": "maybe"}]}}})


def test_rig_command_is_sent_once_on_change() -> None:
    from soft_gripper_ros.control.sequencer import GraspSequencer
    from soft_gripper_ros.control.sequences import parse_sequences
    from soft_gripper_ros.control.types import Measurements

    seqs = parse_sequences(
        {
            "sequences": {
                "s": {
                    "steps": [
                        {"kind": "rig", "object": "unmounted"},
                        {"kind": "hold", "duration_s": 0.01},
                        {"kind": "rig", "object": "unmounted"},
                        {"kind": "rig", "object": "mounted"},
                    ]
                }
            }
        }
    )
    seq = GraspSequencer(seqs)
    seq.command("s", 0.0)
    sent = []
    for k in range(20):
        m = Measurements(
            k * 0.002,
            {c: 101325.0 for c in ("p1", "p2", "p3", "load")},
            {"fingertip": 0.1, "object": 0.1},
            0.0,
            [0.0] * 9,
            [0.0] * 9,
            [0.0] * 9,
        )
        cmd, _ = seq.step(m)
        if cmd.object_mounted is not None:
            sent.append(cmd.object_mounted)
    assert sent == [False, True]
