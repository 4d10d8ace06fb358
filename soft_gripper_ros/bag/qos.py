"""QoS profiles in the shape rosbag2 stores them (pure Python, no rclpy).

rosbag2 keeps, for every topic, the list of QoS profiles the publishers *offered* when the topic
was recorded (``offered_qos_profiles``). It appears twice in a bag:

- in ``metadata.yaml`` (bag format version 9, ROS 2 Jazzy and Kilted) as a YAML *list* of
  mappings whose policies are lower-case strings (``keep_last``, ``reliable``, ``volatile``,
  ``automatic``; rosbag2_storage ``qos.cpp``, ``convert<Rosbag2QoS>::encode``);
- in the MCAP channel metadata ``offered_qos_profiles`` as a YAML *string* holding the same list
  (rosbag2_storage ``serialize_rclcpp_qos_vector``).

Bags of format version <= 8 store the string in ``metadata.yaml`` too, with the policies as rmw
integers (``history: 1``); :func:`qos_profiles_from_yaml` reads both.

A profile is a plain :class:`QosProfileDict`::

    {"history": "keep_last", "depth": 10, "reliability": "reliable", "durability": "volatile",
     "deadline": {"sec": 9223372036, "nsec": 854775807}, "lifespan": {...},
     "liveliness": "automatic", "liveliness_lease_duration": {...},
     "avoid_ros_namespace_conventions": False}

Durations are ``{"sec", "nsec"}`` as rmw_time_t; ``{0, 0}`` is "unspecified" (use the rmw default)
and :data:`DURATION_INFINITE` (2**63 - 1 ns) is "infinite". The rclpy node converts a profile with
:func:`policy_value` (the integers are the rmw / rclpy enum values) and
:func:`duration_ns` (``rclpy.duration.Duration(nanoseconds=...)``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, TypedDict

import yaml

from . import BagError

_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump_yaml(data: Any) -> str:
    """``yaml.safe_dump(data, sort_keys=False, default_flow_style=False)``, with libyaml's
    emitter where PyYAML has it: the same data (long quoted strings may fold differently, they
    load back equal; the text is identical on every reference bag's metadata), 5x faster (the recorder writes metadata.yaml at every topic registration and twice when it
    finishes: 40 ms a time in pure Python, on the SIGTERM path of a 2 s budget)."""
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False, default_flow_style=False)


class QosError(BagError):
    """A QoS profile or its YAML text is malformed."""


class QosTimeDict(TypedDict):
    """rmw_time_t: a duration as whole seconds plus nanoseconds (both >= 0)."""

    sec: int
    nsec: int


class QosProfileDict(TypedDict):
    """One offered QoS profile, field names and string values as in rosbag2 metadata v9."""

    history: str
    depth: int
    reliability: str
    durability: str
    deadline: QosTimeDict
    lifespan: QosTimeDict
    liveliness: str
    liveliness_lease_duration: QosTimeDict
    avoid_ros_namespace_conventions: bool


#: rmw enum values (rmw/types.h; equal to rclpy.qos *Policy values) per policy name.
POLICY_VALUES: dict[str, dict[str, int]] = {
    "history": {"system_default": 0, "keep_last": 1, "keep_all": 2, "unknown": 3},
    "reliability": {
        "system_default": 0,
        "reliable": 1,
        "best_effort": 2,
        "unknown": 3,
        "best_available": 4,
    },
    "durability": {
        "system_default": 0,
        "transient_local": 1,
        "volatile": 2,
        "unknown": 3,
        "best_available": 4,
    },
    "liveliness": {
        "system_default": 0,
        "automatic": 1,
        "manual_by_topic": 3,
        "unknown": 4,
        "best_available": 5,
    },
}
_POLICY_NAMES: dict[str, dict[int, str]] = {
    policy: {value: name for name, value in table.items()}
    for policy, table in POLICY_VALUES.items()
}
# rmw 2 was RMW_QOS_POLICY_LIVELINESS_MANUAL_BY_NODE (deprecated, removed); old bags may hold it.
_POLICY_NAMES["liveliness"][2] = "manual_by_topic"

_NS_PER_S = 1_000_000_000
_MAX_NS = 2**63 - 1

DURATION_UNSPECIFIED: QosTimeDict = {"sec": 0, "nsec": 0}
"""rmw RMW_DURATION_UNSPECIFIED: let the middleware pick its default."""

DURATION_INFINITE: QosTimeDict = {"sec": _MAX_NS // _NS_PER_S, "nsec": _MAX_NS % _NS_PER_S}
"""rmw RMW_DURATION_INFINITE = 2**63 - 1 ns = {9223372036, 854775807} (rclpy ``Infinite``)."""

# "Infinite" as reported by Foxy-era rmw implementations; rosbag2 reads them as infinite too
# (rosbag2_storage qos.cpp, RMW_*_FOXY_INFINITE).
_FOXY_INFINITES = {
    (0x7FFFFFFFFFFFFFFF // _NS_PER_S, 0x7FFFFFFFFFFFFFFF % _NS_PER_S),
    (0x7FFFFFFF, 0xFFFFFFFF),
    (0x7FFFFFFF, 0x7FFFFFFF),
}

FIELDS: tuple[str, ...] = tuple(QosProfileDict.__annotations__)
"""The nine profile fields in rosbag2's order."""

_DURATION_FIELDS = ("deadline", "lifespan", "liveliness_lease_duration")


def duration_ns(duration: QosTimeDict | Mapping[str, int]) -> int:
    """Convert ``{"sec", "nsec"}`` to integer nanoseconds (infinite -> 2**63 - 1).

    :param duration: rmw_time_t mapping.
    :returns: nanoseconds, capped at 2**63 - 1.
    """
    total = int(duration["sec"]) * _NS_PER_S + int(duration["nsec"])
    return min(total, _MAX_NS)


def duration_from_ns(nanoseconds: int) -> QosTimeDict:
    """Convert integer nanoseconds to ``{"sec", "nsec"}``.

    :param nanoseconds: duration in ns, in [0, 2**63 - 1]; 0 means "unspecified".
    :returns: rmw_time_t mapping.
    :raises QosError: if out of range.
    """
    if not 0 <= nanoseconds <= _MAX_NS:
        raise QosError(f"duration nanoseconds={nanoseconds} must be in [0, {_MAX_NS}]")
    return {"sec": nanoseconds // _NS_PER_S, "nsec": nanoseconds % _NS_PER_S}


def policy_value(policy: str, name: str) -> int:
    """The rmw integer of a policy name, e.g. ``policy_value("reliability", "best_effort") == 2``.

    :param policy: one of ``history``, ``reliability``, ``durability``, ``liveliness``.
    :param name: lower-case policy name.
    :returns: rmw enum value (equal to ``rclpy.qos.<Policy>Policy[name.upper()].value``).
    :raises QosError: unknown policy or name.
    """
    table = POLICY_VALUES.get(policy)
    if table is None:
        raise QosError(f"policy={policy!r} must be one of {sorted(POLICY_VALUES)}")
    if name not in table:
        raise QosError(f"{policy}={name!r} must be one of {sorted(table)}")
    return table[name]


def make_qos_profile(
    *,
    history: str = "keep_last",
    depth: int = 10,
    reliability: str = "reliable",
    durability: str = "volatile",
    deadline_ns: int = _MAX_NS,
    lifespan_ns: int = _MAX_NS,
    liveliness: str = "automatic",
    liveliness_lease_duration_ns: int = _MAX_NS,
    avoid_ros_namespace_conventions: bool = False,
) -> QosProfileDict:
    """Build a profile; the defaults are what an rclpy publisher with ``QoSProfile(depth=10)``
    reports to a recorder on Jazzy/Kilted (reliable, volatile, infinite durations).

    :param history: ``keep_last`` | ``keep_all`` | ``system_default`` | ``unknown``.
    :param depth: history depth [messages], >= 0.
    :param reliability: ``reliable`` | ``best_effort`` | ``system_default`` | ...
    :param durability: ``volatile`` | ``transient_local`` | ``system_default`` | ...
    :param deadline_ns: deadline [ns]; 0 unspecified, 2**63 - 1 infinite.
    :param lifespan_ns: lifespan [ns].
    :param liveliness: ``automatic`` | ``manual_by_topic`` | ``system_default`` | ...
    :param liveliness_lease_duration_ns: lease duration [ns].
    :param avoid_ros_namespace_conventions: rmw flag.
    :returns: validated profile.
    :raises QosError: on any invalid field.
    """
    return normalize_qos_profile(
        {
            "history": history,
            "depth": depth,
            "reliability": reliability,
            "durability": durability,
            "deadline": duration_from_ns(deadline_ns),
            "lifespan": duration_from_ns(lifespan_ns),
            "liveliness": liveliness,
            "liveliness_lease_duration": duration_from_ns(liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": avoid_ros_namespace_conventions,
        }
    )


def _policy_name(policy: str, raw: Any) -> str:
    """Accept a policy as v9 string (any case) or v<=8 integer; return the v9 string."""
    if isinstance(raw, bool):
        raise QosError(f"{policy}={raw!r} must be a policy name or rmw integer")
    if isinstance(raw, int):
        name = _POLICY_NAMES[policy].get(raw)
        if name is None:
            raise QosError(f"{policy}={raw} must be one of {sorted(_POLICY_NAMES[policy])}")
        return name
    if isinstance(raw, str):
        name = raw.strip().lower()
        if name.isdigit():
            return _policy_name(policy, int(name))
        if name not in POLICY_VALUES[policy]:
            raise QosError(f"{policy}={raw!r} must be one of {sorted(POLICY_VALUES[policy])}")
        return name
    raise QosError(f"{policy}={raw!r} must be a policy name or rmw integer")


def _duration(field: str, raw: Any) -> QosTimeDict:
    """Validate a ``{"sec", "nsec"}`` mapping (or integer ns); map Foxy infinities to infinite."""
    if isinstance(raw, bool):
        raise QosError(f"{field}={raw!r} must be {{sec, nsec}} or integer nanoseconds")
    if isinstance(raw, int):
        return duration_from_ns(raw)
    if not isinstance(raw, Mapping) or "sec" not in raw or "nsec" not in raw:
        raise QosError(f"{field}={raw!r} must be a mapping with 'sec' and 'nsec'")
    sec, nsec = raw["sec"], raw["nsec"]
    for part, value in (("sec", sec), ("nsec", nsec)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise QosError(f"{field}.{part}={value!r} must be an integer >= 0")
    if (sec, nsec) in _FOXY_INFINITES:
        return dict(DURATION_INFINITE)  # type: ignore[return-value]
    if sec * _NS_PER_S + nsec > _MAX_NS:
        raise QosError(f"{field}={{sec: {sec}, nsec: {nsec}}} must be <= {_MAX_NS} ns")
    return {"sec": sec, "nsec": nsec}


def normalize_qos_profile(profile: Mapping[str, Any]) -> QosProfileDict:
    """Validate one profile and return it in the v9 shape (string policies, fields in order).

    Integer policies (bag format <= 8) are converted to names; ``depth`` may be omitted for
    ``keep_all`` (stored as 0). Durations may be ``{"sec", "nsec"}`` or integer nanoseconds.

    :param profile: mapping with the nine fields (see :class:`QosProfileDict`).
    :returns: a new, validated :class:`QosProfileDict`.
    :raises QosError: missing or invalid field (the message names field, value and range).
    """
    if not isinstance(profile, Mapping):
        raise QosError(f"offered QoS profile={profile!r} must be a mapping with fields {FIELDS}")
    unknown = sorted(set(profile) - set(FIELDS))
    if unknown:
        raise QosError(f"QoS profile has unknown fields {unknown}; allowed: {list(FIELDS)}")
    missing = [f for f in FIELDS if f not in profile and f != "depth"]
    if missing:
        raise QosError(f"QoS profile is missing fields {missing}")
    history = _policy_name("history", profile["history"])
    depth = profile.get("depth", 0)
    if isinstance(depth, bool) or not isinstance(depth, int) or not 0 <= depth <= 2**31 - 1:
        raise QosError(f"depth={depth!r} must be an integer in [0, {2**31 - 1}]")
    avoid = profile["avoid_ros_namespace_conventions"]
    if not isinstance(avoid, bool):
        raise QosError(f"avoid_ros_namespace_conventions={avoid!r} must be true or false")
    return {
        "history": history,
        "depth": depth,
        "reliability": _policy_name("reliability", profile["reliability"]),
        "durability": _policy_name("durability", profile["durability"]),
        "deadline": _duration("deadline", profile["deadline"]),
        "lifespan": _duration("lifespan", profile["lifespan"]),
        "liveliness": _policy_name("liveliness", profile["liveliness"]),
        "liveliness_lease_duration": _duration(
            "liveliness_lease_duration", profile["liveliness_lease_duration"]
        ),
        "avoid_ros_namespace_conventions": avoid,
    }


def normalize_qos_profiles(
    profiles: Iterable[Mapping[str, Any]] | str | None,
) -> list[QosProfileDict]:
    """Validate a list of profiles, or parse their YAML text; ``None`` / ``""`` -> ``[]``.

    :param profiles: list of mappings, YAML string (any bag version) or ``None``.
    :returns: list of v9 profiles.
    :raises QosError: on malformed input.
    """
    if profiles is None:
        return []
    if isinstance(profiles, str):
        return qos_profiles_from_yaml(profiles)
    if isinstance(profiles, Mapping):
        raise QosError("offered_qos_profiles must be a list of profiles, not one mapping")
    return [normalize_qos_profile(p) for p in profiles]


def qos_profiles_to_yaml(profiles: Sequence[Mapping[str, Any]]) -> str:
    """Serialize profiles as the YAML string rosbag2 puts in the MCAP channel metadata.

    Block style with v9 string policies, like yaml-cpp's ``YAML::Dump`` of
    ``convert<std::vector<rclcpp::QoS>>::encode`` (rosbag2_storage ``qos.cpp``); an empty list
    is ``"[]"``.

    :param profiles: profiles (validated on the way).
    :returns: YAML text without trailing newline.
    """
    normalized = [normalize_qos_profile(p) for p in profiles]
    if not normalized:
        return "[]"
    return dump_yaml(normalized).rstrip("\n")


def qos_profiles_from_yaml(text: str) -> list[QosProfileDict]:
    """Parse an ``offered_qos_profiles`` YAML string of any bag version (<= 8 ints, 9 strings).

    :param text: YAML text; empty means no profiles.
    :returns: list of v9 profiles.
    :raises QosError: if the text is not YAML or not a list of valid profiles.
    """
    if not text.strip():
        return []
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise QosError(f"offered_qos_profiles is not valid YAML: {exc}") from None
    if data is None:
        return []
    if not isinstance(data, list):
        raise QosError(f"offered_qos_profiles={text[:80]!r} must be a YAML list of profiles")
    return [normalize_qos_profile(p) for p in data]


def _compatibility_key(profile: QosProfileDict) -> tuple[Any, ...]:
    """Policies that affect endpoint compatibility (all but history, depth and lifespan)."""
    return (
        profile["reliability"],
        profile["durability"],
        duration_ns(profile["deadline"]),
        profile["liveliness"],
        duration_ns(profile["liveliness_lease_duration"]),
    )


def playback_qos(offered: Sequence[Mapping[str, Any]], default_depth: int = 10) -> QosProfileDict:
    """The profile a player should offer when republishing a recorded topic.

    Same rule as rosbag2 ``Rosbag2QoS::adapt_offer_to_recorded_offers``: if every recorded offer
    agrees on the compatibility-relevant policies, use that profile with history reset to
    keep_last(``default_depth``); otherwise (or with no offers) fall back to the rclcpp default
    keep_last(10), reliable, volatile, durations unspecified.

    :param offered: recorded offered profiles of one topic.
    :param default_depth: depth of the returned keep_last history [messages].
    :returns: a profile to offer.
    """
    profiles = [normalize_qos_profile(p) for p in offered]
    if profiles and all(_compatibility_key(p) == _compatibility_key(profiles[0]) for p in profiles):
        chosen = dict(profiles[0])
        chosen["history"] = "keep_last"
        chosen["depth"] = default_depth
        return normalize_qos_profile(chosen)
    return make_qos_profile(
        depth=default_depth, deadline_ns=0, lifespan_ns=0, liveliness_lease_duration_ns=0
    )
