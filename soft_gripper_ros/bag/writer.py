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

Durability (what a SIGKILL of the writing process loses). The MCAP header and
``metadata.yaml`` are on disk as soon as the writer is constructed, and ``metadata.yaml`` is
rewritten whenever a topic is added (message counts 0 until :meth:`BagWriter.finish` writes the
true ones). Messages are buffered in the open MCAP chunk, which is closed and handed to the
operating system (``write`` + ``flush``; also ``fsync`` with ``fsync=True``) as soon as

- a message's ``log_time_ns`` is ``chunk_interval_ns`` or more after the chunk's first message
  (default 1 s of recorded time: simulated time on the bench), or
- ``chunk_max_age_s`` of wall time have passed since the chunk's first message (default 1 s;
  checked by :meth:`BagWriter.flush_if_due`, which the recorder node calls from a 0.25 s wall
  timer so a silent bench cannot keep a chunk open, and on every 256th message of a topic), or
- the chunk holds ``chunk_size`` bytes of records (default 1 MiB).

So a killed writer loses only the open chunk: less than ``chunk_interval_ns`` of log time, less
than ``chunk_max_age_s`` (+ the caller's timer period) of wall time and at most ``chunk_size``
bytes, whichever is smallest (:func:`loss_bound` returns the sentence). Every closed chunk is
recovered: :class:`~soft_gripper_ros.bag.reader.BagReader` reads such a bag directly (stream read
of the complete chunks), and :func:`soft_gripper_ros.bag.repair.repair` (``soft-gripper bag
repair DIR``) rewrites it with summary, indexes, footer and a true ``metadata.yaml`` so ``mcap``'s
indexed reader, rosbags and ``ros2 bag`` open it. Without ``fsync`` a crash of the whole machine
may lose more (what the page cache held); a SIGKILL never does.
"""

from __future__ import annotations

import operator
import os
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any, NoReturn

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from . import BagError
from .qos import (
    QosError,
    QosProfileDict,
    dump_yaml,
    normalize_qos_profiles,
    qos_profiles_to_yaml,
)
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
_BAG_FILE_SUFFIXES = (".mcap", ".db3", ".mcap.repair.tmp")
_BAG_FILE_NAMES = frozenset({METADATA_FILENAME, METADATA_FILENAME + ".tmp"})
_MIN_CHUNK_BYTES = 1024
_MAX_CHUNK_BYTES = 1 << 30
DEFAULT_CHUNK_SIZE = 1024 * 1024
"""Default chunk size bound [bytes of uncompressed records] (mcap's default)."""
DEFAULT_CHUNK_INTERVAL_NS = 1_000_000_000
"""Default chunk length in log time [ns]: a chunk is closed after 1 s of recorded time."""
DEFAULT_CHUNK_MAX_AGE_S = 1.0
"""Default chunk age bound in wall time [s]."""
_NO_CHUNK = -1
_AGE_CHECK_MASK = 0xFF
"""write() reads the wall clock on every 256th message of a topic (flush_if_due always)."""
_monotonic_ns = time.monotonic_ns


@dataclass(frozen=True)
class LossBound:
    """What a SIGKILL of a writing process can lose: the open chunk, bounded three ways.

    :param chunk_interval_ns: log-time span of the open chunk is below this [ns] (None: no bound).
    :param chunk_max_age_s: wall time since the open chunk's first message is below this, plus
        the period of the caller's :meth:`BagWriter.flush_if_due` timer [s] (None: no bound).
    :param chunk_size_bytes: uncompressed records in the open chunk, at most about this [bytes].
    :param fsync: closed chunks are also fsync'ed (then an OS crash loses no closed chunk).
    """

    chunk_interval_ns: int | None
    chunk_max_age_s: float | None
    chunk_size_bytes: int
    fsync: bool

    def __str__(self) -> str:
        """The bound as one sentence (quoted by the README)."""
        parts = []
        if self.chunk_interval_ns is not None:
            parts.append(f"less than {self.chunk_interval_ns / 1e9:g} s of recorded (log) time")
        if self.chunk_max_age_s is not None:
            parts.append(
                f"less than {self.chunk_max_age_s:g} s of wall time (+ the flush timer period)"
            )
        parts.append(f"at most {self.chunk_size_bytes} bytes of records")
        disk = (
            "closed chunks are fsync'ed, so an OS crash loses no more"
            if self.fsync
            else "closed chunks are flushed to the OS (not fsync'ed: a machine crash may lose "
            "what the page cache held)"
        )
        return (
            "A killed recorder loses only the open MCAP chunk: "
            + ", ".join(parts)
            + ", whichever is smallest; every closed chunk is kept and metadata.yaml exists from "
            "the start; "
            + disk
            + ". 'soft-gripper bag repair DIR' restores index, footer and metadata."
        )


def loss_bound(
    chunk_interval_ns: int | None = DEFAULT_CHUNK_INTERVAL_NS,
    chunk_max_age_s: float | None = DEFAULT_CHUNK_MAX_AGE_S,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    fsync: bool = False,
) -> LossBound:
    """The documented SIGKILL loss bound of a :class:`BagWriter` with these options.

    ``str(loss_bound())`` is the sentence for the default options. All arguments as in
    :class:`BagWriter`.
    """
    return LossBound(chunk_interval_ns, chunk_max_age_s, chunk_size, fsync)


def build_metadata(
    *,
    topics: Iterable[Mapping[str, Any]],
    files: Iterable[tuple[str, int, int, int]],
    ros_distro: str,
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """A ``rosbag2_bagfile_information`` mapping (format version 9), times in integer ns.

    :param topics: per topic ``name``, ``type``, ``serialization_format``,
        ``offered_qos_profiles`` (list of v9 dicts), ``type_description_hash``,
        ``message_count``, in bag order.
    :param files: per storage file ``(relative path, start_ns, end_ns, message_count)``; start
        and end are ignored for a file without messages.
    :param ros_distro: ``ros_distro`` field.
    :param custom_data: ``custom_data`` (``None`` or empty: written as null, as rosbag2).
    """
    file_entries = []
    total, start_all, end_all = 0, -1, -1
    for path, start_ns, end_ns, count in files:
        start = start_ns if count else 0
        duration = end_ns - start_ns if count else 0
        file_entries.append(
            {
                "path": path,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration},
                "message_count": count,
            }
        )
        if count:
            start_all = start_ns if start_all < 0 else min(start_all, start_ns)
            end_all = max(end_all, end_ns)
        total += count
    topic_entries = [
        {
            "topic_metadata": {
                "name": t["name"],
                "type": t["type"],
                "serialization_format": t["serialization_format"],
                "offered_qos_profiles": [dict(p) for p in t["offered_qos_profiles"]],
                "type_description_hash": t["type_description_hash"],
            },
            "message_count": t["message_count"],
        }
        for t in topics
    ]
    return {
        "version": METADATA_VERSION,
        "storage_identifier": STORAGE_IDENTIFIER,
        "duration": {"nanoseconds": end_all - start_all if total else 0},
        "starting_time": {"nanoseconds_since_epoch": start_all if total else 0},
        "message_count": total,
        "topics_with_message_count": topic_entries,
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f["path"] for f in file_entries],
        "files": file_entries,
        "custom_data": dict(custom_data or {}) or None,
        "ros_distro": ros_distro,
    }


def metadata_yaml(info: Mapping[str, Any]) -> str:
    """The ``metadata.yaml`` text of a ``rosbag2_bagfile_information`` mapping."""
    return dump_yaml({"rosbag2_bagfile_information": dict(info)})


def write_metadata_file(dir_path: Path, info: Mapping[str, Any], *, fsync: bool = False) -> None:
    """Write ``dir_path/metadata.yaml`` atomically (temporary file + rename)."""
    tmp = dir_path / (METADATA_FILENAME + ".tmp")
    with open(tmp, "w", encoding="utf-8") as stream:
        stream.write(metadata_yaml(info))
        if fsync:
            stream.flush()
            os.fsync(stream.fileno())
    os.replace(tmp, dir_path / METADATA_FILENAME)


class _Topic:
    """Book-keeping of one topic (mutable, private)."""

    __slots__ = (
        "name",
        "type_name",
        "serialization_format",
        "offered_qos_profiles",
        "type_hash",
        "channel_id",
        "count",
        "bytes",
        "first",
        "last",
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
        self.count = 0
        self.bytes = 0
        self.first = 0
        self.last = 0


@dataclass(frozen=True)
class TopicStats:
    """Statistics of one recorded topic (times are log times in ns, ``None`` if no message)."""

    type_name: str
    message_count: int
    byte_count: int
    first_log_time_ns: int | None
    last_log_time_ns: int | None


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
    :param chunk_interval_ns: close the open chunk once a message's ``log_time_ns`` is this
        much [ns] after the chunk's first message (integer > 0; ``None``: no log-time bound).
    :param chunk_max_age_s: close the open chunk once this much wall time [s] has passed since
        its first message (checked by :meth:`flush_if_due` and on every 256th message of a
        topic; > 0 or ``None``).
    :param fsync: ``os.fsync`` the file after each closed chunk and ``metadata.yaml`` after
        each rewrite (survives an OS crash; costs a disk sync per chunk).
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
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        overwrite: bool = False,
        ros_distro: str | None = None,
        custom_data: Mapping[str, str] | None = None,
        enable_crcs: bool = True,
        chunk_interval_ns: int | None = DEFAULT_CHUNK_INTERVAL_NS,
        chunk_max_age_s: float | None = DEFAULT_CHUNK_MAX_AGE_S,
        fsync: bool = False,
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
        if chunk_interval_ns is not None and (
            isinstance(chunk_interval_ns, bool)
            or not isinstance(chunk_interval_ns, int)
            or not 0 < chunk_interval_ns <= MAX_STAMP_NS
        ):
            raise BagError(
                f"chunk_interval_ns={chunk_interval_ns!r} must be an integer > 0 [ns] or None"
            )
        if chunk_max_age_s is not None and (
            isinstance(chunk_max_age_s, bool)
            or not isinstance(chunk_max_age_s, (int, float))
            or not 0 < chunk_max_age_s < 1e9
        ):
            raise BagError(f"chunk_max_age_s={chunk_max_age_s!r} must be in (0, 1e9) [s] or None")
        self._chunk_size = chunk_size
        self._chunk_interval_ns = chunk_interval_ns
        self._chunk_max_age_s = chunk_max_age_s
        # "never" deadlines are past any uint64 stamp / monotonic clock reading
        self._interval_ns = MAX_STAMP_NS + 1 if chunk_interval_ns is None else chunk_interval_ns
        self._max_age_ns = (
            MAX_STAMP_NS + 1 if chunk_max_age_s is None else round(chunk_max_age_s * 1e9)
        )
        self._fsync = bool(fsync)
        self._chunk_log_deadline_ns = _NO_CHUNK
        self._chunk_wall_deadline_ns = _NO_CHUNK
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
            self._file.flush()
        except Exception:
            self._file.close()
            raise
        self._add_message = self._mcap.add_message  # bound once: write() is the hot path
        self._topics: dict[str, _Topic] = {}
        self._schema_ids: dict[str, int] = {}
        self._last_ns = -1
        self._out_of_order = 0
        self._finished = False
        self._metadata: dict[str, Any] | None = None
        self._write_metadata()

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
        return sum(t.count for t in self._topics.values())

    @property
    def byte_count(self) -> int:
        """Serialized payload bytes written so far."""
        return sum(t.bytes for t in self._topics.values())

    @property
    def out_of_order_count(self) -> int:
        """Messages whose ``log_time_ns`` was below the previous message's."""
        return self._out_of_order

    @property
    def start_time_ns(self) -> int | None:
        """Smallest ``log_time_ns`` written [ns], ``None`` before the first message."""
        return min((t.first for t in self._topics.values() if t.count), default=None)

    @property
    def end_time_ns(self) -> int | None:
        """Largest ``log_time_ns`` written [ns], ``None`` before the first message."""
        return max((t.last for t in self._topics.values() if t.count), default=None)

    def has_topic(self, name: str) -> bool:
        """Whether ``name`` was added."""
        return name in self._topics

    def message_counts(self) -> dict[str, int]:
        """Messages written per topic, in the order the topics were added."""
        return {name: t.count for name, t in self._topics.items()}

    def topic_stats(self) -> dict[str, TopicStats]:
        """Per-topic statistics, in the order the topics were added."""
        return {
            name: TopicStats(
                t.type_name,
                t.count,
                t.bytes,
                t.first if t.count else None,
                t.last if t.count else None,
            )
            for name, t in self._topics.items()
        }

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
        self._write_metadata()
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
        entry = self._topics.get(topic)
        if entry is None or self._finished:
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
        self._add_message(entry.channel_id, log_time_ns, serialized, publish_time_ns, sequence)
        # statistics: per topic only (the totals are sums), plus the order check
        if entry.count == 0:
            entry.first = entry.last = log_time_ns
        elif log_time_ns > entry.last:
            entry.last = log_time_ns
        elif log_time_ns < entry.first:
            entry.first = log_time_ns
        entry.count += 1
        entry.bytes += len(serialized)
        if log_time_ns < self._last_ns:
            self._out_of_order += 1
        self._last_ns = log_time_ns
        # durability: close the chunk after chunk_interval_ns of log time or chunk_max_age_s
        if self._chunk_log_deadline_ns < 0:  # first message of a new chunk
            self._chunk_log_deadline_ns = log_time_ns + self._interval_ns
            self._chunk_wall_deadline_ns = _monotonic_ns() + self._max_age_ns
        elif log_time_ns >= self._chunk_log_deadline_ns or (
            not entry.count & _AGE_CHECK_MASK and _monotonic_ns() >= self._chunk_wall_deadline_ns
        ):
            self._close_chunk()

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

    # -- durability --------------------------------------------------------------------------
    def _close_chunk(self) -> None:
        """Write the open chunk (if any) to the file and flush it to the OS (+ fsync)."""
        self._chunk_log_deadline_ns = _NO_CHUNK
        self._mcap.flush()  # finalizes the chunk with its message indexes, flushes the stream
        if self._fsync:
            os.fsync(self._file.fileno())

    def flush(self) -> None:
        """Close the open chunk now and hand it to the OS (``fsync`` too with ``fsync=True``).

        :raises BagError: the bag is finished.
        """
        if self._finished:
            raise BagError(f"flush: the bag {str(self._path)!r} is finished")
        self._close_chunk()

    def flush_if_due(self) -> bool:
        """Close the open chunk if it is ``chunk_max_age_s`` old (wall time); call from a timer.

        :returns: True if a chunk was closed.
        """
        if (
            self._finished
            or self._chunk_log_deadline_ns == _NO_CHUNK
            or _monotonic_ns() < self._chunk_wall_deadline_ns
        ):
            return False
        self._close_chunk()
        return True

    def loss_bound(self) -> LossBound:
        """What a SIGKILL of this process would lose (see the module docstring)."""
        return loss_bound(
            self._chunk_interval_ns, self._chunk_max_age_s, self._chunk_size, self._fsync
        )

    def _write_metadata(self) -> None:
        """(Re)write metadata.yaml for what is known now (counts as of this call)."""
        write_metadata_file(self._path, self.metadata(), fsync=self._fsync)

    # -- closing -----------------------------------------------------------------------------
    def metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping for the messages written so far."""
        topics = [
            {
                "name": t.name,
                "type": t.type_name,
                "serialization_format": t.serialization_format,
                "offered_qos_profiles": t.offered_qos_profiles,
                "type_description_hash": t.type_hash,
                "message_count": t.count,
            }
            for t in self._topics.values()
        ]
        return build_metadata(
            topics=topics,
            files=[
                (
                    self._mcap_name,
                    self.start_time_ns or 0,
                    self.end_time_ns or 0,
                    self.message_count,
                )
            ],
            ros_distro=self._ros_distro,
            custom_data=self._custom_data,
        )

    def finish(self) -> dict[str, Any]:
        """Close the MCAP file and write ``metadata.yaml``; idempotent.

        :returns: the ``rosbag2_bagfile_information`` mapping written (same object on repeats).
        """
        if self._metadata is not None:
            return self._metadata
        self._finished = True
        info = self.metadata()
        self._metadata = info
        inner_yaml = dump_yaml(info)
        try:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": inner_yaml})
            self._mcap.finish()
            if self._fsync:
                self._file.flush()
                os.fsync(self._file.fileno())
        finally:
            self._file.close()
            write_metadata_file(self._path, info, fsync=self._fsync)
        return info
