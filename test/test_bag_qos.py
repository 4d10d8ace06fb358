"""QoS profile dicts <-> rosbag2 offered_qos_profiles YAML (soft_gripper_ros.bag.qos)."""

from __future__ import annotations

import pytest
import yaml
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, ReliabilityPolicy
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2.metadata import parse_qos

from soft_gripper_ros.bag import BagError
from soft_gripper_ros.bag.qos import (
    DURATION_INFINITE,
    DURATION_UNSPECIFIED,
    FIELDS,
    POLICY_VALUES,
    QosError,
    duration_from_ns,
    duration_ns,
    make_qos_profile,
    normalize_qos_profile,
    playback_qos,
    policy_value,
    qos_profiles_from_yaml,
    qos_profiles_to_yaml,
)

# A profile block exactly as rosbag2 (Humble, bag version 5..8) wrote it into metadata.yaml.
V8_TEXT = """- history: 3
  depth: 0
  reliability: 1
  durability: 2
  deadline:
    sec: 2147483647
    nsec: 4294967295
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: 1
  liveliness_lease_duration:
    sec: 0
    nsec: 0
  avoid_ros_namespace_conventions: false"""


def test_default_profile_is_reliable_volatile_keep_last_10_infinite() -> None:
    profile = make_qos_profile()
    assert list(profile) == list(FIELDS)
    assert profile["history"] == "keep_last" and profile["depth"] == 10
    assert profile["reliability"] == "reliable" and profile["durability"] == "volatile"
    assert profile["deadline"] == DURATION_INFINITE
    assert duration_ns(profile["lifespan"]) == 2**63 - 1


@pytest.mark.parametrize(
    ("policy", "enum"),
    [
        ("history", HistoryPolicy),
        ("reliability", ReliabilityPolicy),
        ("durability", DurabilityPolicy),
        ("liveliness", LivelinessPolicy),
    ],
)
def test_policy_values_equal_rclpy_enums(policy: str, enum: type) -> None:
    for name, value in POLICY_VALUES[policy].items():
        assert enum[name.upper()].value == value
        assert policy_value(policy, name) == value


def test_yaml_round_trip_preserves_every_field() -> None:
    profiles = [
        make_qos_profile(),
        make_qos_profile(
            history="keep_all",
            depth=0,
            reliability="best_effort",
            durability="transient_local",
            deadline_ns=1_500_000_000,
            lifespan_ns=0,
            liveliness="manual_by_topic",
            liveliness_lease_duration_ns=7,
            avoid_ros_namespace_conventions=True,
        ),
    ]
    text = qos_profiles_to_yaml(profiles)
    assert "history: keep_last" in text and "reliability: best_effort" in text
    assert qos_profiles_from_yaml(text) == profiles
    assert profiles[1]["deadline"] == {"sec": 1, "nsec": 500_000_000}


def test_yaml_string_is_read_by_rosbags_as_the_same_policies() -> None:
    text = qos_profiles_to_yaml([make_qos_profile(reliability="best_effort", depth=5)])
    (qos,) = parse_qos(text)
    assert qos.history == QosHistory.KEEP_LAST and qos.depth == 5
    assert qos.reliability == QosReliability.BEST_EFFORT
    assert qos.durability == QosDurability.VOLATILE
    assert (qos.deadline.sec, qos.deadline.nsec) == (9223372036, 854775807)


def test_empty_profiles_serialize_to_empty_list_and_parse_back() -> None:
    assert qos_profiles_to_yaml([]) == "[]"
    assert qos_profiles_from_yaml("[]") == []
    assert qos_profiles_from_yaml("") == []
    assert qos_profiles_from_yaml("  \n") == []


def test_v8_integer_policies_and_foxy_infinity_are_normalized() -> None:
    (profile,) = qos_profiles_from_yaml(V8_TEXT)
    assert profile["history"] == "unknown"
    assert profile["reliability"] == "reliable"
    assert profile["durability"] == "volatile"
    assert profile["liveliness"] == "automatic"
    assert profile["deadline"] == DURATION_INFINITE  # Fast-DDS Foxy "infinite"
    assert profile["liveliness_lease_duration"] == DURATION_UNSPECIFIED


def test_duration_conversion_round_trip_and_limits() -> None:
    for value in (0, 1, 999_999_999, 1_000_000_000, 2**63 - 1):
        assert duration_ns(duration_from_ns(value)) == value
    with pytest.raises(QosError, match="nanoseconds=-1"):
        duration_from_ns(-1)
    with pytest.raises(QosError):
        duration_from_ns(2**63)


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("reliability", "sometimes", "reliability='sometimes'"),
        ("history", 9, "history=9"),
        ("depth", -1, "depth=-1"),
        ("depth", True, "depth=True"),
        ("deadline", {"sec": -1, "nsec": 0}, "deadline.sec=-1"),
        ("deadline", {"sec": 1}, "deadline="),
        ("avoid_ros_namespace_conventions", "no", "avoid_ros_namespace_conventions"),
    ],
)
def test_invalid_fields_name_field_and_value(field: str, value: object, pattern: str) -> None:
    profile = dict(make_qos_profile())
    profile[field] = value
    with pytest.raises(BagError, match=pattern):
        normalize_qos_profile(profile)


def test_unknown_and_missing_fields_are_rejected() -> None:
    profile = dict(make_qos_profile())
    profile["colour"] = "red"
    with pytest.raises(QosError, match="colour"):
        normalize_qos_profile(profile)
    del profile["colour"], profile["durability"]
    with pytest.raises(QosError, match="durability"):
        normalize_qos_profile(profile)


def test_bad_yaml_text_is_a_qos_error() -> None:
    with pytest.raises(QosError, match="not valid YAML"):
        qos_profiles_from_yaml("- history: [unclosed")
    with pytest.raises(QosError, match="list"):
        qos_profiles_from_yaml("history: keep_last")


def test_playback_qos_keeps_agreeing_offers_and_resets_history() -> None:
    latched = make_qos_profile(durability="transient_local", depth=1, history="keep_all")
    chosen = playback_qos([latched, dict(latched, depth=3)])
    assert chosen["durability"] == "transient_local"
    assert chosen["history"] == "keep_last" and chosen["depth"] == 10


def test_playback_qos_falls_back_to_default_on_mixed_or_no_offers() -> None:
    mixed = [make_qos_profile(), make_qos_profile(reliability="best_effort")]
    for offers in (mixed, []):
        chosen = playback_qos(offers)
        assert chosen["reliability"] == "reliable" and chosen["durability"] == "volatile"
        assert chosen["deadline"] == DURATION_UNSPECIFIED


def test_output_is_yaml_block_sequence_like_yaml_cpp() -> None:
    text = qos_profiles_to_yaml([make_qos_profile()])
    assert text.startswith("- history: keep_last\n  depth: 10\n")
    assert yaml.safe_load(text)[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
