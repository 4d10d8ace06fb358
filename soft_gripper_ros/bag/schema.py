"""ros2msg schema text and type hashes from the installed ``.msg`` / ``.json`` interface files.

The MCAP ``ros2`` profile stores, per message type, a Schema record with encoding ``ros2msg``
whose data is the ``.msg`` text of the type followed by every (transitive) dependency, each
preceded by a separator line of 80 ``=`` and ``MSG: <package>/<Type>``::

    std_msgs/Header header
    float64 fluid_pressure
    float64 variance

    ================================================================================
    MSG: std_msgs/Header
    builtin_interfaces/Time stamp
    string frame_id

    ================================================================================
    MSG: builtin_interfaces/Time
    int32 sec
    uint32 nanosec

This is what rosbag2's ``LocalMessageDefinitionSource`` (rosbag2_cpp; earlier in
rosbag2_storage_mcap ``message_definition_cache.cpp``) writes: the files' text verbatim,
dependencies depth-first, each package's dependencies in sorted order, each type once.
Unlike rosbag2's regular expression, bounded strings (``string<=8 name``) and bounded arrays are
parsed correctly here.

Files are found through the ament resource index: for each prefix in ``AMENT_PREFIX_PATH`` (and
then ``sys.prefix``, where the pip-installed ROS packages of the venv live) the package is
installed if ``<prefix>/share/ament_index/resource_index/packages/<pkg>`` exists, and its
interfaces are in ``<prefix>/share/<pkg>/msg/``.
"""

from __future__ import annotations

import json
import os
import re
import sys
from functools import cache
from pathlib import Path

from . import BagError

SEPARATOR = "=" * 80
"""Line between the definitions of a ros2msg schema."""

PRIMITIVE_TYPES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)
"""Field types of the .msg language that need no definition."""

_MAX_DEPTH = 50  # same recursion limit as rosbag2
_NAME = r"[A-Za-z][A-Za-z0-9_]*"
_TYPE_NAME_RE = re.compile(rf"^({_NAME})/(?:(msg|srv|action)/)?({_NAME})$")
_FIELD_TYPE_RE = re.compile(r"^([A-Za-z0-9_/]+)")


class SchemaError(BagError):
    """A message type name is malformed or its interface file cannot be found."""


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into ``(pkg, "msg", Type)``.

    :param type_name: ROS 2 interface name.
    :returns: package, interface kind (``msg`` if omitted), type.
    :raises SchemaError: if the name is not of that form.
    """
    match = _TYPE_NAME_RE.match(type_name) if isinstance(type_name, str) else None
    if match is None:
        raise SchemaError(
            f"type_name={type_name!r} must look like 'package/msg/Type' (or 'package/Type')"
        )
    package, kind, name = match.groups()
    return package, kind or "msg", name


def normalize_type_name(type_name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type`` (the form rosbag2 stores).

    :param type_name: ROS 2 interface name.
    :returns: the three-part name.
    """
    package, kind, name = split_type_name(type_name)
    return f"{package}/{kind}/{name}"


def search_prefixes() -> list[Path]:
    """Install prefixes searched for interface files, in order (``AMENT_PREFIX_PATH``, then
    ``sys.prefix``), without duplicates.

    :returns: existing prefix directories.
    """
    candidates = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    candidates.append(sys.prefix)
    seen: set[Path] = set()
    out: list[Path] = []
    for candidate in candidates:
        path = Path(candidate)
        if path not in seen and path.is_dir():
            seen.add(path)
            out.append(path)
    return out


def package_share_directory(package: str) -> Path:
    """Share directory of an installed package, via the ament resource index.

    :param package: package name, e.g. ``std_msgs``.
    :returns: ``<prefix>/share/<package>``.
    :raises SchemaError: if no prefix has the package.
    """
    prefixes = search_prefixes()
    for prefix in prefixes:
        marker = prefix / "share" / "ament_index" / "resource_index" / "packages" / package
        if marker.is_file():
            return prefix / "share" / package
    for prefix in prefixes:  # installs without an ament index (plain share/ trees)
        share = prefix / "share" / package
        if share.is_dir():
            return share
    raise SchemaError(
        f"package={package!r} not found in the ament index of {[str(p) for p in prefixes]}; "
        "source the ROS 2 setup file or install the message package"
    )


def interface_file(type_name: str, extension: str = ".msg") -> Path:
    """Path of the installed interface file of a type.

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``.
    :param extension: ``.msg``, ``.json`` (type description with hashes) or ``.idl``.
    :returns: the file path.
    :raises SchemaError: if the package or the file is missing.
    """
    package, kind, name = split_type_name(type_name)
    path = package_share_directory(package) / kind / f"{name}{extension}"
    if not path.is_file():
        raise SchemaError(f"interface file for type_name={type_name!r} not found: {path}")
    return path


def field_type_dependencies(msg_text: str, package: str) -> set[str]:
    """Non-primitive field types of a ``.msg`` text, as ``pkg/Type``.

    Comments, blank lines and constants of primitive type are skipped. A bare type name refers
    to the message's own package (the .msg convention).

    :param msg_text: contents of a ``.msg`` file.
    :param package: package of that file (context for bare names).
    :returns: dependency names.
    """
    dependencies: set[str] = set()
    for raw_line in msg_text.splitlines():
        line = raw_line.strip()
        if not line or line.startswith("#"):
            continue
        match = _FIELD_TYPE_RE.match(line)
        if match is None:
            continue
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        parts = field_type.split("/")
        if len(parts) == 1:
            dependencies.add(f"{package}/{parts[0]}")
        elif len(parts) == 2:
            dependencies.add(field_type)
        elif len(parts) == 3:
            dependencies.add(f"{parts[0]}/{parts[2]}")
        else:
            raise SchemaError(f"field type {field_type!r} in package {package!r} is malformed")
    return dependencies


@cache
def _msg_text(type_name: str) -> str:
    """Cached contents of a ``.msg`` file (``type_name`` normalized)."""
    return interface_file(type_name, ".msg").read_text(encoding="utf-8")


@cache
def message_definition(type_name: str) -> str:
    """Full ros2msg schema text of a message type, with all dependencies (cached).

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``.
    :returns: the definition text (UTF-8 text; the MCAP schema data is its encoding).
    :raises SchemaError: unknown type, missing dependency or recursion deeper than 50.
    """
    root = normalize_type_name(type_name)
    seen: set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth <= 0:
            raise SchemaError(
                f"type_name={type_name!r}: dependency depth exceeds {_MAX_DEPTH} (cycle?)"
            )
        package, _, _ = split_type_name(name)
        text = _msg_text(normalize_type_name(name))
        result = text
        for dependency in sorted(field_type_dependencies(text, package)):
            if dependency not in seen:
                seen.add(dependency)
                result += f"\n{SEPARATOR}\nMSG: {dependency}\n"
                result += append(dependency, depth - 1)
        return result

    return append(root, _MAX_DEPTH)


@cache
def type_description_hash(type_name: str) -> str:
    """REP-2011 type hash (``RIHS01_<sha256 hex>``) of a type, from its installed ``.json``.

    rosidl_generator_type_description installs ``share/<pkg>/msg/<Type>.json`` with
    ``type_hashes``; rosbag2 (Jazzy+) stores this string as ``type_description_hash`` in
    metadata.yaml and as ``topic_type_hash`` in the MCAP channel metadata.

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``.
    :returns: the hash string.
    :raises SchemaError: if the ``.json`` file is missing or has no hash for the type.
    """
    full_name = normalize_type_name(type_name)
    path = interface_file(full_name, ".json")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        for entry in data["type_hashes"]:
            if entry["type_name"] == full_name:
                return str(entry["hash_string"])
    except (ValueError, KeyError, TypeError) as exc:
        raise SchemaError(f"type description {path} is malformed: {exc}") from None
    raise SchemaError(f"type description {path} has no hash for {full_name!r}")
