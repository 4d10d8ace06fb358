"""ros2msg schema text with dependencies and REP-2011 type hashes (soft_gripper_ros.bag.schema)."""

from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from soft_gripper_ros.bag import BagError
from soft_gripper_ros.bag.schema import (
    SEPARATOR,
    SchemaError,
    field_type_dependencies,
    message_definition,
    normalize_type_name,
    split_type_name,
    type_description_hash,
)

BENCH_TYPES = [
    "sensor_msgs/msg/FluidPressure",
    "sensor_msgs/msg/JointState",
    "std_msgs/msg/String",
    "geometry_msgs/msg/WrenchStamped",
    "diagnostic_msgs/msg/DiagnosticArray",
    "rosgraph_msgs/msg/Clock",
]


def blocks(definition: str) -> list[str]:
    """Names after each ``MSG:`` separator, in order."""
    lines = definition.splitlines()
    return [
        lines[i + 1].removeprefix("MSG: ")
        for i, line in enumerate(lines[:-1])
        if line == SEPARATOR and lines[i + 1].startswith("MSG: ")
    ]


def test_fluid_pressure_has_header_and_time_in_depth_first_order() -> None:
    text = message_definition("sensor_msgs/msg/FluidPressure")
    assert text.startswith("# Single pressure reading.")
    assert "float64 fluid_pressure" in text.split(SEPARATOR)[0]
    assert blocks(text) == ["std_msgs/Header", "builtin_interfaces/Time"]
    header_block = text.split(f"{SEPARATOR}\nMSG: std_msgs/Header\n")[1]
    assert "string frame_id" in header_block
    assert text.count(SEPARATOR) == 2


@pytest.mark.parametrize(
    ("type_name", "expected"),
    [
        ("std_msgs/msg/String", []),
        ("rosgraph_msgs/msg/Clock", ["builtin_interfaces/Time"]),
        ("sensor_msgs/msg/JointState", ["std_msgs/Header", "builtin_interfaces/Time"]),
        (
            "geometry_msgs/msg/WrenchStamped",
            [
                "geometry_msgs/Wrench",
                "geometry_msgs/Vector3",
                "std_msgs/Header",
                "builtin_interfaces/Time",
            ],
        ),
        (
            "diagnostic_msgs/msg/DiagnosticArray",
            [
                "diagnostic_msgs/DiagnosticStatus",
                "diagnostic_msgs/KeyValue",
                "std_msgs/Header",
                "builtin_interfaces/Time",
            ],
        ),
    ],
)
def test_dependencies_each_once_sorted_depth_first(type_name: str, expected: list[str]) -> None:
    names = blocks(message_definition(type_name))
    assert names == expected
    assert len(set(names)) == len(names)


def test_short_and_long_names_give_the_same_text() -> None:
    assert message_definition("std_msgs/Header") == message_definition("std_msgs/msg/Header")


@pytest.mark.parametrize("type_name", BENCH_TYPES)
def test_definition_parses_in_rosbags_with_all_dependencies(type_name: str) -> None:
    """An independent parser turns the text into the same field layout as rosbags' own store."""
    text = message_definition(type_name)
    reference = get_typestore(Stores.ROS2_KILTED)
    store = get_typestore(Stores.EMPTY)
    parts = text.split(f"\n{SEPARATOR}\n")
    types = get_types_from_msg(parts[0], type_name)
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        name = header.removeprefix("MSG: ")
        package, _, short = name.partition("/")
        types.update(get_types_from_msg(body, f"{package}/msg/{short}"))
    store.register(types)
    assert store.hash_rihs01(type_name) == reference.hash_rihs01(type_name)


@pytest.mark.parametrize("type_name", BENCH_TYPES)
def test_type_hash_matches_rosbags_computation(type_name: str) -> None:
    """RIHS01 from the installed .json equals rosbags' own REP-2011 hash of the type."""
    reference = get_typestore(Stores.ROS2_KILTED)
    digest = type_description_hash(type_name)
    assert digest.startswith("RIHS01_") and len(digest) == 7 + 64
    assert digest == reference.hash_rihs01(type_name)


def test_field_type_parser_handles_bounds_arrays_constants_and_comments() -> None:
    text = "\n".join(
        [
            "# comment Header h",
            "string<=8 name  # bounded string",
            "int32[<=5] small",
            "uint8 MODE_A=1",
            "Point[3] corners",
            "geometry_msgs/Vector3[] forces",
            "geometry_msgs/msg/Pose pose",
            "wstring w",
            "",
        ]
    )
    deps = field_type_dependencies(text, "my_pkg")
    assert deps == {"my_pkg/Point", "geometry_msgs/Vector3", "geometry_msgs/Pose"}


@pytest.mark.parametrize("bad", ["", "Header", "a/b/c/d", "1pkg/Type", "pkg/ty pe", "pkg/foo/Type"])
def test_malformed_type_name_is_a_bag_error(bad: str) -> None:
    with pytest.raises(BagError, match="type_name="):
        split_type_name(bad)


def test_normalize_type_name() -> None:
    assert normalize_type_name("std_msgs/String") == "std_msgs/msg/String"
    assert normalize_type_name("std_msgs/msg/String") == "std_msgs/msg/String"


def test_unknown_package_and_type_say_what_is_missing() -> None:
    with pytest.raises(SchemaError, match="no_such_pkg"):
        message_definition("no_such_pkg/msg/Thing")
    with pytest.raises(SchemaError, match="NoSuchType"):
        message_definition("std_msgs/msg/NoSuchType")
    with pytest.raises(SchemaError):
        type_description_hash("std_msgs/msg/NoSuchType")
