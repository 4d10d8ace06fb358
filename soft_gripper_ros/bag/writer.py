"""Write a rosbag2 directory (``metadata.yaml`` + one MCAP file) from serialized CDR messages.

Layout, as ``ros2 bag record -s mcap`` writes it (rosbag2_storage_mcap ``mcap_storage.cpp``)::

    <dir>/metadata.yaml        rosbag2_bagfile_information, format version 9 (Jazzy/Kilted)
    <dir>/<dir name>_0.mcap    profile "ros2"

In the MCAP file every message type has one Schema (name ``pkg/msg/Type``, encoding
``ros2msg``, data = :func:`~soft_gripper_ros.bag.schema.message_definition`), every topic one
Channel (message encoding ``cdr``, metadata ``offered_qos_profiles`` = YAML string and
``topic_type_hash`` = REP-2011 hash), and a Metadata record ``rosbag2`` holds the serialized bag
metadata (``serialized_metadata``), so the ``.mcap`` file alone is also a complete bag.

All stamps are integer nanoseconds: ``log_time_ns`` is the receive time (rosbag2
``recv_timestamp``, the time the bag is ordered and played by), ``publish_time_ns`` the send time
(defaults to ``log_time_ns``).

Choices:

- Messages may arrive with decreasing ``log_time_ns`` (several publishers, sim-time jumps).
  MCAP allows this and the chunk indexes let readers return log-time order, so it is accepted
  and counted in :attr:`BagWriter.out_of_order_count`; negative stamps are rejected.
- MCAP chunk compression (``zstd`` / ``lz4``) is internal to the file, so ``compression_format``
  and ``compression_mode`` in metadata.yaml stay empty, exactly as rosbag2 does for
  ``--storage-preset-profile zstd_fast``; writing ``zstd`` there would make ``ros2 bag play``
  try to decompress the whole file.
- An existing ``dir_path`` is an error unless ``overwrite=True``, and even then only a directory
  holding nothing but bag files (``metadata.yaml``, ``*.mcap``, ``*.db3``) is cleared.
- :meth:`BagWriter.finish` is idempotent and is called by ``__exit__`` also when the ``with``
  body raised, so an interrupted recording still leaves a readable bag. Nothing relies on
  ``__del__``. The writer is not thread-safe nor re-entrant: use
  :class:`~soft_gripper_ros.bag.recorder.RecorderCore` from callbacks and signal handlers.
"""

from __future__ import annotations

import operator
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any, NoReturn

import yaml
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from . import BagError
from .qos import QosError, QosProfileDict, normalize_qos_profiles, qos_profiles_to_yaml
from .schema import SchemaError, message_definition, normalize_type_name, type_description_hash

METADATA_FILENAME = "metadata.yaml"
METADATA_VERSION = 9
"""rosbag2 metadata format written (Jazzy and Kilted; offered_qos_profiles as a YAML list)."""
STORAGE_IDENTIFIER = "mcap"
DEFAULT_ROS_DISTRO = "kilted"
"""Distribution the venv's rclpy 9.x belongs to; ``$ROS_DISTRO`` wins when set."""

MAX_STAMP_NS = 2**64 - 1
"""MCAP timestamps are uint64 nanoseconds."""

_COMPRESSIONS = {
    None: CompressionType.NONE,
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
}
_BAG_FILE_SUFFIXES = (".mcap", ".db3")
_BAG_FILE_NAMES = frozenset({METADATA_FILENAME, METADATA_FILENAME + ".tmp"})
_MIN_CHUNK_BYTES = 1024
_MAX_CHUNK_BYTES = 1 << 30


class _Topic:
    """Book-keeping of one topic (mutable, private)."""

    __slots__ = (
        "name",
        "type_name",
        "serialization_format",
        "offered_qos_profiles",
        "type_hash",
        "channel_id",
        "message_count",
    )

    def __init__(
        self,
        name: str,
        type_name: str,
        serialization_format: str,
        offered_qos_profiles: list[QosProfileDict],
        type_hash: str,
        channel_id: int,
    ) -> None:
        self.name = name
        self.type_name = type_name
        self.serialization_format = serialization_format
        self.offered_qos_profiles = offered_qos_profiles
        self.type_hash = type_hash
        self.channel_id = channel_id
        self.message_count = 0


def validate_topic_name(name: str) -> str:
    """Check a fully qualified topic name (``/a/b``), as stored in bags.

    :param name: topic name.
    :returns: the name.
    :raises BagError: if it is not a non-empty string starting with ``/`` without whitespace.
    """
    if (
        not isinstance(name, str)
        or not name.startswith("/")
        or len(name) < 2
        or any(c.isspace() for c in name)
        or name.endswith("/")
    ):
        raise BagError(
            f"topic name={name!r} must be fully qualified ('/name', no whitespace, no trailing /)"
        )
    return name


def _as_stamp(field: str, value: Any) -> int:
    """Validate an integer nanosecond stamp in [0, 2**64 - 1] (numpy ints accepted)."""
    if isinstance(value, bool):
        raise BagError(f"{field}={value!r} must be integer nanoseconds in [0, {MAX_STAMP_NS}]")
    try:
        stamp = operator.index(value)
    except TypeError:
        raise BagError(
            f"{field}={value!r} must be integer nanoseconds in [0, {MAX_STAMP_NS}]"
        ) from None
    if not 0 <= stamp <= MAX_STAMP_NS:
        raise BagError(f"{field}={stamp} must be integer nanoseconds in [0, {MAX_STAMP_NS}]")
    return stamp


def _prepare_directory(path: Path, overwrite: bool) -> None:
    """Create the bag directory; clear a previous bag there only with ``overwrite``."""
    if path.exists():
        if not overwrite:
            raise BagError(
                f"dir_path={str(path)!r} already exists; choose a new directory or pass "
                "overwrite=True"
            )
        if not path.is_dir():
            raise BagError(f"dir_path={str(path)!r} exists and is not a directory")
        entries = list(path.iterdir())
        foreign = [
            e.name
            for e in entries
            if e.is_dir() or not (e.name in _BAG_FILE_NAMES or e.name.endswith(_BAG_FILE_SUFFIXES))
        ]
        if foreign:
            raise BagError(
                f"dir_path={str(path)!r} holds non-bag entries {sorted(foreign)[:5]}; "
                "refusing to overwrite"
            )
        for entry in entries:
            entry.unlink()
        return
    try:
        path.mkdir(parents=True)
    except OSError as exc:
        raise BagError(f"dir_path={str(path)!r} cannot be created: {exc}") from None


class BagWriter:
    """Context manager writing a rosbag2 MCAP bag from already-serialized CDR messages.

    Example::

        with BagWriter("bags/run1", compression="zstd") as bag:
            bag.add_topic("/pressure", "sensor_msgs/msg/FluidPressure", [make_qos_profile()])
            bag.write("/pressure", serialize_message(msg), log_time_ns=1_000_000_000)

    :param dir_path: bag directory to create (parents are created).
    :param compression: MCAP chunk compression: ``None``, ``"zstd"`` or ``"lz4"``.
    :param chunk_size: target uncompressed chunk size [bytes], in [1024, 2**30]; messages are
        buffered in memory up to this size (rosbag2's default is 768 KiB, mcap's 1 MiB).
    :param overwrite: replace a previous bag in ``dir_path`` instead of failing.
    :param ros_distro: ``ros_distro`` written to metadata (default ``$ROS_DISTRO`` or kilted).
    :param custom_data: string key/value pairs for metadata ``custom_data``.
    :param enable_crcs: write chunk and summary CRCs.
    :raises BagError: invalid argument or directory problem.
    """

    def __init__(
        self,
        dir_path: str | os.PathLike[str],
        *,
        compression: str | None = None,
        chunk_size: int = 1024 * 1024,
        overwrite: bool = False,
        ros_distro: str | None = None,
        custom_data: Mapping[str, str] | None = None,
        enable_crcs: bool = True,
    ) -> None:
        if compression not in _COMPRESSIONS:
            raise BagError(f"compression={compression!r} must be one of None, 'zstd', 'lz4'")
        if (
            isinstance(chunk_size, bool)
            or not isinstance(chunk_size, int)
            or not _MIN_CHUNK_BYTES <= chunk_size <= _MAX_CHUNK_BYTES
        ):
            raise BagError(
                f"chunk_size={chunk_size!r} must be an integer in "
                f"[{_MIN_CHUNK_BYTES}, {_MAX_CHUNK_BYTES}] bytes"
            )
        self._custom_data: dict[str, str] = {}
        for key, value in (custom_data or {}).items():
            self.set_custom_data(key, value)
        distro = ros_distro if ros_distro is not None else os.environ.get("ROS_DISTRO", "")
        self._ros_distro = distro or DEFAULT_ROS_DISTRO
        self._compression = compression

        self._path = Path(dir_path)
        if not self._path.name:
            raise BagError(f"dir_path={str(dir_path)!r} must name a directory")
        _prepare_directory(self._path, overwrite)
        self._mcap_name = f"{self._path.name}_0.mcap"
        self._file: IO[bytes] = open(self._path / self._mcap_name, "wb")  # noqa: SIM115
        try:
            self._mcap = McapWriter(
                self._file,
                chunk_size=chunk_size,
                compression=_COMPRESSIONS[compression],
                enable_crcs=enable_crcs,
            )
            self._mcap.start(profile="ros2", library="soft_gripper_ros.bag (python mcap)")
        except Exception:
            self._file.close()
            raise
        self._topics: dict[str, _Topic] = {}
        self._schema_ids: dict[str, int] = {}
        self._channel_of: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._message_count = 0
        self._start_ns = -1
        self._end_ns = -1
        self._last_ns = -1
        self._out_of_order = 0
        self._byte_count = 0
        self._finished = False
        self._metadata: dict[str, Any] | None = None

    # -- context manager ---------------------------------------------------------------------
    def __enter__(self) -> BagWriter:
        """Return the writer itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Finish the bag, also when the ``with`` body raised (the exception propagates)."""
        self.finish()

    # -- properties --------------------------------------------------------------------------
    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._path

    @property
    def mcap_path(self) -> Path:
        """The MCAP storage file."""
        return self._path / self._mcap_name

    @property
    def finished(self) -> bool:
        """True once :meth:`finish` ran (further writes raise)."""
        return self._finished

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._message_count

    @property
    def byte_count(self) -> int:
        """Serialized payload bytes written so far."""
        return self._byte_count

    @property
    def out_of_order_count(self) -> int:
        """Messages whose ``log_time_ns`` was below the previous message's."""
        return self._out_of_order

    @property
    def start_time_ns(self) -> int | None:
        """Smallest ``log_time_ns`` written [ns], ``None`` before the first message."""
        return None if self._message_count == 0 else self._start_ns

    @property
    def end_time_ns(self) -> int | None:
        """Largest ``log_time_ns`` written [ns], ``None`` before the first message."""
        return None if self._message_count == 0 else self._end_ns

    def has_topic(self, name: str) -> bool:
        """Whether ``name`` was added."""
        return name in self._topics

    def message_counts(self) -> dict[str, int]:
        """Messages written per topic, in the order the topics were added."""
        return dict(self._counts)

    def topic_type(self, name: str) -> str:
        """Type (``pkg/msg/Type``) of an added topic.

        :raises BagError: unknown topic.
        """
        topic = self._topics.get(name)
        if topic is None:
            raise BagError(f"topic={name!r} was not added; known topics: {sorted(self._topics)}")
        return topic.type_name

    # -- writing -----------------------------------------------------------------------------
    def set_custom_data(self, key: str, value: str) -> None:
        """Set a metadata ``custom_data`` entry (written by :meth:`finish`).

        :raises BagError: non-string key or value.
        """
        if not isinstance(key, str) or not key or not isinstance(value, str):
            raise BagError(f"custom_data {key!r}: {value!r} must map a non-empty str to a str")
        self._custom_data[key] = value

    def add_topic(
        self,
        name: str,
        type_name: str,
        offered_qos_profiles: Iterable[Mapping[str, Any]] | str | None = None,
        *,
        serialization_format: str = "cdr",
        definition: str | None = None,
        type_hash: str | None = None,
    ) -> bool:
        """Register a topic; allowed at any time before :meth:`finish`.

        Adding an existing topic again with the same type is a no-op (as rosbag2), so a recorder
        can call this on every discovery.

        :param name: fully qualified topic name, e.g. ``/bench/p1/pressure``.
        :param type_name: ``pkg/msg/Type`` (``pkg/Type`` accepted, stored as ``pkg/msg/Type``).
        :param offered_qos_profiles: the publishers' QoS profiles (list of dicts or rosbag2 YAML
            string); ``None`` = unknown (the player then offers the rclcpp default).
        :param serialization_format: message encoding, only ``cdr`` is supported.
        :param definition: ros2msg schema text; default: built from the installed ``.msg`` files.
        :param type_hash: REP-2011 hash; default: from the installed ``.json`` ("" if absent).
        :returns: True if the topic was new.
        :raises BagError: after finish, bad name/type/QoS, a type conflict or an unknown type.
        """
        if self._finished:
            raise BagError(f"add_topic({name!r}): the bag {str(self._path)!r} is finished")
        validate_topic_name(name)
        full_type = normalize_type_name(type_name)
        existing = self._topics.get(name)
        if existing is not None:
            if existing.type_name != full_type:
                raise BagError(
                    f"topic={name!r} already has type {existing.type_name!r}, not {full_type!r}"
                )
            return False
        if serialization_format != "cdr":
            raise BagError(f"serialization_format={serialization_format!r} must be 'cdr'")
        try:
            profiles = normalize_qos_profiles(offered_qos_profiles)
        except QosError as exc:
            raise QosError(f"topic={name!r}: {exc}") from None
        if type_hash is None:
            try:
                type_hash = type_description_hash(full_type)
            except SchemaError:
                type_hash = ""
        schema_id = self._schema_ids.get(full_type)
        if schema_id is None:
            text = definition if definition is not None else message_definition(full_type)
            schema_id = self._mcap.register_schema(
                name=full_type, encoding="ros2msg", data=text.encode("utf-8")
            )
            self._schema_ids[full_type] = schema_id
        channel_id = self._mcap.register_channel(
            topic=name,
            message_encoding=serialization_format,
            schema_id=schema_id,
            metadata={
                "offered_qos_profiles": qos_profiles_to_yaml(profiles),
                "topic_type_hash": type_hash,
            },
        )
        self._topics[name] = _Topic(
            name, full_type, serialization_format, profiles, type_hash, channel_id
        )
        self._channel_of[name] = channel_id
        self._counts[name] = 0
        return True

    def write(
        self,
        topic: str,
        serialized: bytes,
        log_time_ns: int,
        publish_time_ns: int | None = None,
        *,
        sequence: int = 0,
    ) -> None:
        """Append one serialized (CDR) message.

        :param topic: a topic added with :meth:`add_topic`.
        :param serialized: CDR bytes, e.g. ``rclpy.serialization.serialize_message(msg)``.
        :param log_time_ns: receive time [ns] (integer, uint64); may go backwards (counted).
        :param publish_time_ns: send time [ns]; default ``log_time_ns``.
        :param sequence: publisher sequence number (uint32), 0 if unknown.
        :raises BagError: finished bag, unknown topic, non-bytes payload or bad stamp.
        """
        channel_id = self._channel_of.get(topic)
        if channel_id is None or self._finished:
            self._raise_write_error(topic)
        if log_time_ns.__class__ is not int or not 0 <= log_time_ns <= MAX_STAMP_NS:
            log_time_ns = _as_stamp("log_time_ns", log_time_ns)
        if publish_time_ns is None:
            publish_time_ns = log_time_ns
        elif publish_time_ns.__class__ is not int or not 0 <= publish_time_ns <= MAX_STAMP_NS:
            publish_time_ns = _as_stamp("publish_time_ns", publish_time_ns)
        if serialized.__class__ is not bytes:
            serialized = self._as_payload(topic, serialized)
        if sequence.__class__ is not int or not 0 <= sequence <= 0xFFFFFFFF:
            raise BagError(f"sequence={sequence!r} must be an integer in [0, 4294967295]")
        self._mcap.add_message(channel_id, log_time_ns, serialized, publish_time_ns, sequence)
        self._counts[topic] += 1
        self._byte_count += len(serialized)
        if self._message_count == 0:
            self._start_ns = self._end_ns = log_time_ns
        elif log_time_ns < self._last_ns:
            self._out_of_order += 1
            if log_time_ns < self._start_ns:
                self._start_ns = log_time_ns
        elif log_time_ns > self._end_ns:
            self._end_ns = log_time_ns
        self._last_ns = log_time_ns
        self._message_count += 1

    def _raise_write_error(self, topic: str) -> NoReturn:
        """Raise the BagError for a write that cannot happen (finished or unknown topic)."""
        if self._finished:
            raise BagError(f"write({topic!r}): the bag {str(self._path)!r} is finished")
        raise BagError(
            f"write: topic={topic!r} was not added (add_topic first); known: {sorted(self._topics)}"
        )

    @staticmethod
    def _as_payload(topic: str, serialized: Any) -> bytes:
        """Accept bytes-like payloads (bytearray, memoryview); reject anything else."""
        if isinstance(serialized, (bytearray, memoryview)):
            return bytes(serialized)
        raise BagError(
            f"write({topic!r}): serialized={type(serialized).__name__} must be bytes (CDR); "
            "serialize with rclpy.serialization.serialize_message"
        )

    # -- closing -----------------------------------------------------------------------------
    def metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping for the messages written so far."""
        count = self._message_count
        start = self._start_ns if count else 0
        duration = (self._end_ns - self._start_ns) if count else 0
        topics = [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type_name,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": [dict(p) for p in t.offered_qos_profiles],
                    "type_description_hash": t.type_hash,
                },
                "message_count": self._counts[t.name],
            }
            for t in self._topics.values()
        ]
        return {
            "version": METADATA_VERSION,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": topics,
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self._mcap_name],
            "files": [
                {
                    "path": self._mcap_name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": count,
                }
            ],
            "custom_data": dict(self._custom_data) or None,
            "ros_distro": self._ros_distro,
        }

    def finish(self) -> dict[str, Any]:
        """Close the MCAP file and write ``metadata.yaml``; idempotent.

        :returns: the ``rosbag2_bagfile_information`` mapping written (same object on repeats).
        """
        if self._metadata is not None:
            return self._metadata
        self._finished = True
        info = self.metadata()
        self._metadata = info
        inner_yaml = yaml.safe_dump(info, sort_keys=False, default_flow_style=False)
        try:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": inner_yaml})
            self._mcap.finish()
        finally:
            self._file.close()
            text = yaml.safe_dump(
                {"rosbag2_bagfile_information": info}, sort_keys=False, default_flow_style=False
            )
            tmp = self._path / (METADATA_FILENAME + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            os.replace(tmp, self._path / METADATA_FILENAME)
        return info
