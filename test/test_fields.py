"""The one field spec and its one error format (soft_gripper_ros.fields)."""

from __future__ import annotations

import math
from dataclasses import FrozenInstanceError, dataclass

import numpy as np
import pytest

from soft_gripper_ros.fields import (
    NO_VALUE,
    REQUIRED,
    ConfigError,
    Field,
    Section,
    format_error,
    section_fields,
    spec,
    validate_section,
)

RATE = Field("rate_hz", 1000.0, "sample rate", unit="Hz", low=0.0, high=1e6, low_open=True)


class GadgetError(ConfigError):
    """A subsystem's own error class."""


@dataclass(frozen=True)
class Gadget(Section):
    """A config section declared with spec()."""

    ERROR = GadgetError

    rate_hz: float = spec(100.0, "Hz", "sample rate", low=0.0, high=1e6, low_open=True)
    near_m: float = spec(0.03, "m", "nearest distance", low=0.0, high=1.0)
    far_m: float = spec(0.13, "m", "farthest distance", low="near_m", high=1.0, low_open=True)
    bandwidth_hz: float | None = spec(
        None, "Hz", "bandwidth, inf = ideal", type=float, optional=True, inf_is_none=True, low=0.0
    )
    axis: tuple[float, ...] = spec(
        (0.0, 0.0, 2.0), "", "beam axis", length=3, unit_vector=True, as_array=True
    )
    mode: str = spec("fast", "", "speed mode", choices=("fast", "slow"))
    count: int = spec(3, "", "repetitions", low=1, high=10)
    names: tuple[str, ...] = spec(("a",), "", "channels", min_length=1, unique=True)


def test_format_is_file_path_value_requirement_unit_description() -> None:
    assert format_error("bench.yaml", "a.b", 5, "must be in [0, 1]", unit="s", description="x") == (
        "bench.yaml: a.b=5 must be in [0, 1] (s): x"
    )
    assert format_error("bench.yaml", "a.b", NO_VALUE, "must be given") == (
        "bench.yaml: a.b must be given"
    )
    assert format_error("", "dt_s", -1.0, "must be in [0, inf)") == "dt_s=-1.0 must be in [0, inf)"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (0.0, "f.yaml: s.rate_hz=0.0 must be in (0, 1e+06] (Hz): sample rate"),
        (2e6, "f.yaml: s.rate_hz=2000000.0 must be in (0, 1e+06] (Hz): sample rate"),
        (math.nan, "f.yaml: s.rate_hz=nan must be a finite number in (0, 1e+06] (Hz): sample rate"),
        (math.inf, "f.yaml: s.rate_hz=inf must be a finite number in (0, 1e+06] (Hz): sample rate"),
        ("fast", "f.yaml: s.rate_hz='fast' must be a number in (0, 1e+06] (Hz): sample rate"),
        (True, "f.yaml: s.rate_hz=True must be a number in (0, 1e+06] (Hz): sample rate"),
    ],
)
def test_number_errors(value: object, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        RATE.check(value, file="f.yaml", path="s.rate_hz")
    assert str(info.value) == message
    assert (info.value.file, info.value.path) == ("f.yaml", "s.rate_hz")


def test_numbers_are_coerced_and_closed_ends_included() -> None:
    assert RATE.check(1e6, file="f") == 1e6 and isinstance(RATE.check(5, file="f"), float)
    assert RATE.check(np.float32(2.0), file="f") == 2.0
    half_open = Field("x", 0.0, low=0.0, high=1.0, high_open=True)
    assert half_open.check(0.0, file="f") == 0.0
    with pytest.raises(ConfigError, match=r"x=1\.0 must be in \[0, 1\)$"):
        half_open.check(1.0, file="f")
    assert Field("x", 0.0, low=0.0).range_text() == "[0, inf)"
    assert Field("x", 0.0).range_text() == ""


def test_section_fills_defaults_and_rejects_unknown_keys_naming_the_allowed() -> None:
    fields = (RATE, Field("gain", REQUIRED, "loop gain", low=0.0, type=float))
    assert validate_section(fields, {"gain": 2}, file="f") == {"rate_hz": 1000.0, "gain": 2.0}
    with pytest.raises(ConfigError) as info:
        validate_section(fields, {"gain": 1.0, "rate": 5}, file="f", path="p")
    assert str(info.value) == "f: p.rate=5 is an unknown key; allowed: gain, rate_hz"
    with pytest.raises(ConfigError) as info:
        validate_section(fields, {}, file="f", path="p")
    assert str(info.value) == "f: p.gain must be given: loop gain"
    with pytest.raises(ConfigError, match=r"^f: p=\[1\] must be a mapping of key -> value$"):
        validate_section(fields, [1], file="f", path="p")
    assert validate_section(fields, {"gain": 1.0, "x": 1}, file="f", allow_unknown=True)["x"] == 1


def test_choices_lists_and_types() -> None:
    mode = Field("mode", "hold", "cancel action", choices=("hold", "vent"))
    with pytest.raises(ConfigError, match=r"^f: mode='drop' must be one of \{'hold', 'vent'\}"):
        mode.check("drop", file="f")
    vec = Field("origin_m", (0.0, 0.0, 0.0), "origin", unit="m", length=3)
    assert vec.check([1, 2, 3], file="f") == (1.0, 2.0, 3.0)
    for bad in ([1, 2], "abc", [1, 2, math.nan], [1, "2", 3]):
        with pytest.raises(ConfigError, match=r"must be a list of 3 numbers \(m\): origin$"):
            vec.check(bad, file="f")
    count = Field("n", 1, low=1, high=5)
    with pytest.raises(ConfigError, match=r"^f: n=2\.5 must be an integer in \[1, 5\]$"):
        count.check(2.5, file="f")
    flag = Field("on", False)
    with pytest.raises(ConfigError, match=r"^f: on='yes' must be true or false$"):
        flag.check("yes", file="f")
    assert Field("x", None, type=float, optional=True).check(None, file="f") is None


def test_dataclass_section_validates_on_construction_and_from_dict() -> None:
    g = Gadget()
    np.testing.assert_array_equal(g.axis, [0.0, 0.0, 1.0])  # normalised, read-only array
    assert not g.axis.flags.writeable and g.count == 3 and g.names == ("a",)
    assert Gadget(bandwidth_hz=math.inf).bandwidth_hz is None
    with pytest.raises(FrozenInstanceError):
        g.rate_hz = 1.0  # type: ignore[misc]
    with pytest.raises(GadgetError) as info:
        Gadget(rate_hz=-1.0)
    assert str(info.value) == "Gadget: rate_hz=-1.0 must be in (0, 1e+06] (Hz): sample rate"
    with pytest.raises(GadgetError) as info:
        Gadget.from_dict({"near_m": 0.5, "far_m": 0.2}, file="bench.yaml", path="sensors.g")
    assert str(info.value) == (
        "bench.yaml: sensors.g.far_m=0.2 must be in (0.5, 1] (m): farthest distance"
    )
    with pytest.raises(GadgetError, match=r"^bench.yaml: g.axis=\[0, 0, 0\] must be a list of 3"):
        Gadget.from_dict({"axis": [0, 0, 0]}, file="bench.yaml", path="g")
    with pytest.raises(GadgetError, match=r"names=\['a', 'a'\] must be a non-empty list of dist"):
        Gadget.from_dict({"names": ["a", "a"]})
    assert isinstance(Gadget.from_dict({"count": 4}), Gadget)


def test_field_specs_are_the_dataclass_fields() -> None:
    specs = section_fields(Gadget)
    assert [f.name for f in specs] == [
        "rate_hz",
        "near_m",
        "far_m",
        "bandwidth_hz",
        "axis",
        "mode",
        "count",
        "names",
    ]
    assert specs[0].unit == "Hz" and specs[0].default == Gadget().rate_hz
    assert Gadget.field_specs() is specs


def test_describe_for_parameter_descriptors() -> None:
    assert RATE.describe() == "sample rate [Hz]. Range (0, 1e+06]."
    assert Field("mode", "a", "What.", choices=("a", "b")).describe() == "What. One of: a, b."
