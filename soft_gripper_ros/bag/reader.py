"""Read rosbag2 MCAP bags: metadata, topics, raw CDR records and decoded messages.

:class:`BagReader` opens

- a rosbag2 directory with ``metadata.yaml`` (format versions 4..9: QoS as YAML string with
  integer policies up to v8, as a list with string policies in v9; storage ``mcap`` only),
- a directory without ``metadata.yaml``: the metadata is rebuilt from the ``.mcap`` files,
- the bag of a killed writer (``.mcap`` without summary/footer, ``metadata.yaml`` from the start
  of the recording or none): ``mcap``'s indexed reader cannot open such a file, so it is read
  with ``mcap``'s stream reader up to its last complete record (:class:`CompleteRecords`: every
  closed chunk, CRC-checked); counts and times come from those records, topic QoS and
  ``custom_data`` from ``metadata.yaml``. ``soft_gripper_ros.bag.repair`` makes such a bag whole,
- a single ``.mcap`` file.

Messages come in log-time order (``log_time_ns`` = rosbag2 receive time), merged across files,
optionally filtered by topic and a half-open time window ``[start_ns, end_ns)``. All stamps are
integer nanoseconds. Decoding uses ``mcap_ros2``'s dynamic CDR decoder built from the schema
stored in the bag (no message packages needed) or, on request, ``rclpy.serialization`` with the
installed Python message classes (imported only then).
"""

from __future__ import annotations

import heapq
import importlib
import os
import struct
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import TracebackType
from typing import IO, Any, NamedTuple

import yaml
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, Footer, McapRecord, Message, Schema
from mcap.stream_reader import MAGIC_SIZE, StreamReader, breakup_chunk

from . import BagError
from .qos import QosError, QosProfileDict, normalize_qos_profiles
from .schema import split_type_name

METADATA_FILENAME = "metadata.yaml"
SUPPORTED_VERSIONS = range(4, 10)
DECODERS = ("mcap_ros2", "rclpy")
_MCAP_MAGIC = b"\x89MCAP0\r\n"


class RawMessage(NamedTuple):
    """One recorded message, still CDR-serialized.

    :param topic: topic name.
    :param type_name: ``pkg/msg/Type``.
    :param log_time_ns: receive time [ns].
    :param publish_time_ns: send time [ns].
    :param data: CDR bytes.
    """

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


class DecodedMessage(NamedTuple):
    """One recorded message, decoded (mcap_ros2 dynamic object or rclpy message)."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    message: Any


@dataclass(frozen=True)
class TopicInfo:
    """A recorded topic.

    :param name: topic name.
    :param type_name: ``pkg/msg/Type``.
    :param serialization_format: ``cdr``.
    :param offered_qos_profiles: publishers' offered QoS (v9 dicts, see :mod:`.qos`).
    :param type_description_hash: REP-2011 hash (``""`` if the bag has none).
    :param message_count: messages on the topic.
    """

    name: str
    type_name: str
    serialization_format: str
    offered_qos_profiles: tuple[QosProfileDict, ...]
    type_description_hash: str
    message_count: int


@dataclass(frozen=True)
class FileInfo:
    """One storage file of the bag (times in ns)."""

    path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int


@dataclass(frozen=True)
class BagMetadata:
    """Contents of ``rosbag2_bagfile_information`` (times in integer ns)."""

    version: int
    storage_identifier: str
    ros_distro: str
    starting_time_ns: int
    duration_ns: int
    message_count: int
    topics: tuple[TopicInfo, ...]
    relative_file_paths: tuple[str, ...]
    files: tuple[FileInfo, ...]
    compression_format: str = ""
    compression_mode: str = ""
    custom_data: Mapping[str, str] = field(default_factory=dict)

    @property
    def end_time_ns(self) -> int:
        """Log time of the last message [ns] (= start + duration)."""
        return self.starting_time_ns + self.duration_ns


def _ns(node: Any, key: str, where: str) -> int:
    """Read ``{key: int}`` (rosbag2 duration / time point)."""
    try:
        value = node[key]
    except (KeyError, TypeError):
        raise BagError(f"metadata {where} must be a mapping with {key!r}") from None
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise BagError(f"metadata {where}.{key}={value!r} must be an integer >= 0")
    return value


def parse_metadata(document: Mapping[str, Any]) -> BagMetadata:
    """Parse a loaded ``metadata.yaml`` document (any version in 4..9).

    :param document: the YAML mapping with key ``rosbag2_bagfile_information``.
    :returns: the metadata.
    :raises BagError: unsupported version or malformed content.
    """
    if not isinstance(document, Mapping) or "rosbag2_bagfile_information" not in document:
        raise BagError("metadata.yaml must have a top-level 'rosbag2_bagfile_information'")
    info = document["rosbag2_bagfile_information"]
    try:
        version = info["version"]
        if version not in SUPPORTED_VERSIONS:
            raise BagError(
                f"metadata version={version!r} must be in "
                f"[{SUPPORTED_VERSIONS.start}, {SUPPORTED_VERSIONS.stop - 1}]"
            )
        topics = []
        for entry in info.get("topics_with_message_count") or []:
            meta = entry["topic_metadata"]
            try:
                qos = normalize_qos_profiles(meta.get("offered_qos_profiles") or None)
            except QosError as exc:
                raise BagError(f"topic {meta.get('name')!r}: {exc}") from None
            topics.append(
                TopicInfo(
                    name=str(meta["name"]),
                    type_name=str(meta["type"]),
                    serialization_format=str(meta["serialization_format"]),
                    offered_qos_profiles=tuple(qos),
                    type_description_hash=str(meta.get("type_description_hash") or ""),
                    message_count=int(entry["message_count"]),
                )
            )
        files = tuple(
            FileInfo(
                path=str(f["path"]),
                starting_time_ns=_ns(f["starting_time"], "nanoseconds_since_epoch", "file"),
                duration_ns=_ns(f["duration"], "nanoseconds", "file"),
                message_count=int(f["message_count"]),
            )
            for f in info.get("files") or []
        )
        return BagMetadata(
            version=version,
            storage_identifier=str(info["storage_identifier"]),
            ros_distro=str(info.get("ros_distro") or ""),
            starting_time_ns=_ns(info["starting_time"], "nanoseconds_since_epoch", "starting_time"),
            duration_ns=_ns(info["duration"], "nanoseconds", "duration"),
            message_count=int(info["message_count"]),
            topics=tuple(topics),
            relative_file_paths=tuple(str(p) for p in info["relative_file_paths"]),
            files=files,
            compression_format=str(info.get("compression_format") or ""),
            compression_mode=str(info.get("compression_mode") or ""),
            custom_data={str(k): str(v) for k, v in (info.get("custom_data") or {}).items()},
        )
    except (KeyError, TypeError, AttributeError) as exc:
        raise BagError(f"metadata.yaml is malformed: missing or bad field {exc}") from None


class CompleteRecords:
    """The records of an MCAP file up to its last complete one, read with ``mcap``'s stream reader.

    Iterating yields the records in file order; a Chunk record is yielded (after its CRC and
    decompression checked out) followed by the Schema/Channel/Message records inside it. The
    first incomplete or damaged record (the tail a killed writer left) ends the iteration
    quietly; then :attr:`end_offset` is the file offset after the last complete record and
    :attr:`error` says what stopped the read.

    :param stream: the file, opened ``rb`` and seekable (read from offset 0).
    """

    def __init__(self, stream: IO[bytes]) -> None:
        self._stream = stream
        self.end_offset = 0
        self.file_size = 0
        self.error: str | None = None
        self.footer_found = False

    @property
    def truncated_bytes(self) -> int:
        """Bytes after the last complete record (0 for a complete file)."""
        return self.file_size - self.end_offset

    def __iter__(self) -> Iterator[McapRecord]:
        """Complete records in file order (see the class)."""
        stream = self._stream
        self.file_size = stream.seek(0, os.SEEK_END)
        stream.seek(0)
        self.end_offset = 0
        self.error = None
        self.footer_found = False
        reader = StreamReader(
            stream, emit_chunks=True, validate_crcs=True, record_size_limit=self.file_size
        )
        try:
            for record in reader.records:
                if isinstance(record, Chunk):
                    if record.compression == "" and len(record.data) != record.uncompressed_size:
                        raise McapError("chunk shorter than its uncompressed_size")
                    inner = breakup_chunk(record, validate_crc=True)
                    self.end_offset = stream.tell()
                    yield record
                    yield from inner
                    continue
                if isinstance(record, Footer):
                    self.footer_found = True
                    self.end_offset = stream.tell() + MAGIC_SIZE
                else:
                    self.end_offset = stream.tell()
                yield record
        except Exception as exc:  # noqa: BLE001 - any damage (truncation, CRC, codec) ends it
            self.error = f"{type(exc).__name__}: {exc}".rstrip(": ")


@dataclass
class _FileSummary:
    """Schemas, channels and statistics of one MCAP file (from its summary or a scan).

    ``complete``: the file has a valid footer (it was finished); ``indexed``: it has chunk
    indexes (the seeking reader can be used).
    """

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int
    end_ns: int
    message_count: int
    indexed: bool
    complete: bool


def _scan(stream: IO[bytes], complete: bool) -> _FileSummary:
    """Linear scan of an MCAP file without summary; stops quietly at a truncated tail."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    start, end, total = -1, -1, 0
    for record in CompleteRecords(stream):
        if isinstance(record, Message):
            counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
            start = record.log_time if total == 0 else min(start, record.log_time)
            end = max(end, record.log_time)
            total += 1
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
    return _FileSummary(
        schemas, channels, counts, max(start, 0), max(end, 0), total, False, complete
    )


def has_footer(stream: IO[bytes]) -> bool:
    """Whether an MCAP file ends with the magic (it was finished; a killed writer's file not)."""
    try:
        size = stream.seek(0, os.SEEK_END)
        if size < 2 * MAGIC_SIZE:
            return False
        stream.seek(size - MAGIC_SIZE)
        return stream.read(MAGIC_SIZE) == _MCAP_MAGIC
    finally:
        stream.seek(0)


def _summarize(stream: IO[bytes]) -> _FileSummary:
    """Summary of one MCAP file; falls back to :func:`_scan` if it has none or it is damaged."""
    summary = None
    complete = has_footer(stream)
    if complete:
        try:
            summary = SeekingReader(stream).get_summary()
        except (McapError, EOFError, ValueError, OSError, struct.error):
            complete = False
    if summary is None or summary.statistics is None:
        return _scan(stream, complete)
    stats = summary.statistics
    return _FileSummary(
        dict(summary.schemas),
        dict(summary.channels),
        dict(stats.channel_message_counts),
        stats.message_start_time,
        stats.message_end_time,
        stats.message_count,
        bool(summary.chunk_indexes),
        True,
    )


def _merge_unfinished(from_yaml: BagMetadata, from_files: BagMetadata) -> BagMetadata:
    """Metadata of an unfinished bag: counts and times from the files, the rest from the YAML.

    A killed writer's ``metadata.yaml`` lists the topics added (with their QoS) but counts 0.
    """
    counted = {t.name: t for t in from_files.topics}
    topics = [
        replace(t, message_count=counted[t.name].message_count if t.name in counted else 0)
        for t in from_yaml.topics
    ]
    known = {t.name for t in topics}
    topics.extend(t for t in from_files.topics if t.name not in known)
    return replace(
        from_files,
        version=from_yaml.version,
        ros_distro=from_yaml.ros_distro,
        topics=tuple(topics),
        custom_data=from_yaml.custom_data,
    )


class BagReader:
    """Read a rosbag2 MCAP bag (directory or single ``.mcap`` file).

    :param path: bag directory, or an ``.mcap`` file.
    :raises BagError: missing path, unsupported storage/compression/version, malformed metadata.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self._path = Path(path)
        self._streams: list[IO[bytes]] = []
        self._summaries: list[_FileSummary] = []
        self._message_classes: dict[str, Any] = {}
        self._seeking_readers: dict[int, SeekingReader] = {}
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    def _open(self) -> None:
        """Locate the files, parse the metadata and read every file's summary."""
        path = self._path
        metadata: BagMetadata | None = None
        if path.is_file():
            if path.suffix != ".mcap":
                raise BagError(f"path={str(path)!r} must be a bag directory or an .mcap file")
            files = [path]
        elif path.is_dir():
            meta_file = path / METADATA_FILENAME
            if meta_file.is_file():
                try:
                    document = yaml.safe_load(meta_file.read_text(encoding="utf-8"))
                except yaml.YAMLError as exc:
                    raise BagError(f"{meta_file} is not valid YAML: {exc}") from None
                metadata = parse_metadata(document)
                if metadata.storage_identifier != "mcap":
                    raise BagError(
                        f"storage_identifier={metadata.storage_identifier!r} is not supported "
                        "(only 'mcap'); convert with 'ros2 bag convert'"
                    )
                if metadata.compression_format:
                    raise BagError(
                        f"compression_format={metadata.compression_format!r} (rosbag2 file/"
                        "message compression) is not supported; only MCAP chunk compression"
                    )
                files = [path / p for p in metadata.relative_file_paths]
                missing = [str(f) for f in files if not f.is_file()]
                if missing:
                    raise BagError(f"bag {str(path)!r} lists missing storage files {missing}")
            else:
                files = sorted(path.glob("*.mcap"))
                if not files:
                    raise BagError(f"path={str(path)!r} has neither metadata.yaml nor .mcap files")
        else:
            raise BagError(f"path={str(path)!r} does not exist")
        for file in files:
            stream = open(file, "rb")  # noqa: SIM115 - closed in close()
            self._streams.append(stream)
            self._summaries.append(_summarize(stream))
        self._files = files
        from_files = self._metadata_from_files()
        if metadata is None:
            metadata = from_files
        elif not all(s.complete for s in self._summaries):
            metadata = _merge_unfinished(metadata, from_files)
        self._metadata = metadata
        self._topics = {t.name: t for t in self._metadata.topics}
        # Topics present in the MCAP channels but absent from metadata.yaml (should not happen).
        for topic in from_files.topics:
            self._topics.setdefault(topic.name, topic)

    def _metadata_from_files(self) -> BagMetadata:
        """Rebuild metadata from the MCAP channels and statistics (no metadata.yaml)."""
        counts: dict[str, int] = {}
        infos: dict[str, TopicInfo] = {}
        for summary in self._summaries:
            for channel_id, channel in summary.channels.items():
                schema = summary.schemas.get(channel.schema_id)
                counts[channel.topic] = counts.get(channel.topic, 0) + summary.counts.get(
                    channel_id, 0
                )
                if channel.topic in infos:
                    continue
                try:
                    qos = normalize_qos_profiles(channel.metadata.get("offered_qos_profiles"))
                except QosError:
                    qos = []
                infos[channel.topic] = TopicInfo(
                    name=channel.topic,
                    type_name=schema.name if schema is not None else "",
                    serialization_format=channel.message_encoding,
                    offered_qos_profiles=tuple(qos),
                    type_description_hash=channel.metadata.get("topic_type_hash", ""),
                    message_count=0,
                )
        topics = tuple(
            TopicInfo(**{**t.__dict__, "message_count": counts[t.name]}) for t in infos.values()
        )
        files = []
        for file, summary in zip(self._files, self._summaries, strict=True):
            files.append(
                FileInfo(
                    path=file.name,
                    starting_time_ns=summary.start_ns,
                    duration_ns=summary.end_ns - summary.start_ns,
                    message_count=summary.message_count,
                )
            )
        nonempty = [f for f in files if f.message_count]
        start = min((f.starting_time_ns for f in nonempty), default=0)
        end = max((f.starting_time_ns + f.duration_ns for f in nonempty), default=0)
        return BagMetadata(
            version=9,
            storage_identifier="mcap",
            ros_distro="",
            starting_time_ns=start,
            duration_ns=end - start,
            message_count=sum(f.message_count for f in files),
            topics=topics,
            relative_file_paths=tuple(f.path for f in files),
            files=tuple(files),
        )

    @property
    def complete(self) -> bool:
        """False if a storage file has no footer (its writer was killed; see ``repair``)."""
        return all(s.complete for s in self._summaries)

    # -- context manager ---------------------------------------------------------------------
    def __enter__(self) -> BagReader:
        """Return the reader itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the files."""
        self.close()

    def close(self) -> None:
        """Close the storage files (idempotent)."""
        for stream in self._streams:
            stream.close()
        self._streams = []

    # -- metadata ----------------------------------------------------------------------------
    @property
    def path(self) -> Path:
        """The path given to the constructor."""
        return self._path

    @property
    def metadata(self) -> BagMetadata:
        """Bag metadata (from metadata.yaml, else rebuilt from the MCAP files)."""
        return self._metadata

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topics by name."""
        return dict(self._topics)

    @property
    def start_time_ns(self) -> int:
        """Log time of the first message [ns] (0 for an empty bag)."""
        return self._metadata.starting_time_ns

    @property
    def end_time_ns(self) -> int:
        """Log time of the last message [ns]."""
        return self._metadata.end_time_ns

    @property
    def message_count(self) -> int:
        """Total number of messages."""
        return self._metadata.message_count

    def message_definitions(self) -> dict[str, str]:
        """ros2msg schema text per type name, as stored in the MCAP Schema records."""
        out: dict[str, str] = {}
        for summary in self._summaries:
            for schema in summary.schemas.values():
                out.setdefault(schema.name, schema.data.decode("utf-8"))
        return out

    def channel_metadata(self, topic: str) -> dict[str, str]:
        """The MCAP channel metadata of a topic (``offered_qos_profiles``, ``topic_type_hash``).

        :raises BagError: unknown topic.
        """
        for summary in self._summaries:
            for channel in summary.channels.values():
                if channel.topic == topic:
                    return dict(channel.metadata)
        raise BagError(f"topic={topic!r} is not in the bag; topics: {sorted(self._topics)}")

    # -- messages ----------------------------------------------------------------------------
    def _records(
        self,
        topics: Iterable[str] | str | None,
        start_ns: int | None,
        end_ns: int | None,
    ) -> Iterator[tuple[int, Schema | None, Channel, Message]]:
        """Yield ``(file index, schema, channel, message)`` in log-time order."""
        if not self._streams and self._files:
            raise BagError(f"the reader of {str(self._path)!r} is closed")
        for name, value in (("start_ns", start_ns), ("end_ns", end_ns)):
            if value is not None and (
                isinstance(value, bool) or not isinstance(value, int) or value < 0
            ):
                raise BagError(f"{name}={value!r} must be integer nanoseconds >= 0 or None")
        if start_ns is not None and end_ns is not None and start_ns > end_ns:
            raise BagError(f"start_ns={start_ns} must be <= end_ns={end_ns}")
        selected = (
            [topics] if isinstance(topics, str) else (None if topics is None else list(topics))
        )
        iterators = [
            self._file_records(index, selected, start_ns, end_ns)
            for index in range(len(self._streams))
        ]
        if len(iterators) == 1:
            yield from iterators[0]
        else:
            yield from heapq.merge(*iterators, key=lambda item: item[3].log_time)

    def _file_records(
        self,
        index: int,
        topics: list[str] | None,
        start_ns: int | None,
        end_ns: int | None,
    ) -> Iterator[tuple[int, Schema | None, Channel, Message]]:
        """Records of one file; indexed files via the chunk index, others by a tolerant scan."""
        stream = self._streams[index]
        summary = self._summaries[index]
        if summary.indexed:
            reader = self._seeking_readers.get(index)
            if reader is None:
                # One SeekingReader per file: it caches the summary, and it reads each chunk with
                # one seek + read, so several message iterators may interleave on one stream.
                stream.seek(0)
                reader = self._seeking_readers[index] = SeekingReader(stream)
            for schema, channel, message in reader.iter_messages(
                topics, log_time_order=True, starting_at=start_ns, ending_before=end_ns
            ):
                yield index, schema, channel, message
            return
        # Unindexed or unfinished file: stream read of the complete records in file order, then
        # sort (fits in memory for the bags this project writes; a finished bag is indexed).
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        wanted = None if topics is None else set(topics)
        records: list[tuple[int, Schema | None, Channel, Message]] = []
        for record in CompleteRecords(stream):
            if isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is None or (wanted is not None and channel.topic not in wanted):
                    continue
                if start_ns is not None and record.log_time < start_ns:
                    continue
                if end_ns is not None and record.log_time >= end_ns:
                    continue
                records.append((index, schemas.get(channel.schema_id), channel, record))
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
        records.sort(key=lambda item: item[3].log_time)
        yield from records

    def messages(
        self,
        topics: Iterable[str] | str | None = None,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[RawMessage]:
        """Raw records in log-time order.

        :param topics: topic names to keep (``None`` = all; names not in the bag match nothing).
        :param start_ns: keep ``log_time_ns >= start_ns`` [ns].
        :param end_ns: keep ``log_time_ns < end_ns`` [ns].
        :returns: iterator of :class:`RawMessage`.
        :raises BagError: bad window or closed reader.
        """
        for _, schema, channel, message in self._records(topics, start_ns, end_ns):
            type_name = schema.name if schema is not None else self._type_of(channel.topic)
            yield RawMessage(
                channel.topic, type_name, message.log_time, message.publish_time, message.data
            )

    def decoded_messages(
        self,
        topics: Iterable[str] | str | None = None,
        start_ns: int | None = None,
        end_ns: int | None = None,
        *,
        decoder: str = "mcap_ros2",
    ) -> Iterator[DecodedMessage]:
        """Decoded messages in log-time order.

        :param topics: see :meth:`messages`.
        :param start_ns: see :meth:`messages`.
        :param end_ns: see :meth:`messages`.
        :param decoder: ``mcap_ros2`` (schema from the bag, no packages needed) or ``rclpy``
            (``rclpy.serialization.deserialize_message`` into the installed message class).
        :returns: iterator of :class:`DecodedMessage`.
        :raises BagError: unknown decoder, undecodable schema or missing message class.
        """
        if decoder not in DECODERS:
            raise BagError(f"decoder={decoder!r} must be one of {DECODERS}")
        if decoder == "rclpy":
            from rclpy.serialization import deserialize_message

            for raw in self.messages(topics, start_ns, end_ns):
                cls = self.message_class(raw.type_name)
                yield DecodedMessage(
                    raw.topic,
                    raw.type_name,
                    raw.log_time_ns,
                    raw.publish_time_ns,
                    deserialize_message(raw.data, cls),
                )
            return
        from mcap_ros2.decoder import DecoderFactory

        factories = [DecoderFactory() for _ in self._streams]
        cache: dict[tuple[int, int], Callable[[bytes], Any]] = {}
        for index, schema, channel, message in self._records(topics, start_ns, end_ns):
            key = (index, channel.id)
            decode = cache.get(key)
            if decode is None:
                try:
                    found = factories[index].decoder_for(channel.message_encoding, schema)
                except McapError as exc:
                    raise BagError(
                        f"topic={channel.topic!r}: schema not decodable: {exc}"
                    ) from None
                if found is None:
                    raise BagError(
                        f"topic={channel.topic!r}: encoding {channel.message_encoding!r} with "
                        f"schema {getattr(schema, 'encoding', None)!r} cannot be decoded"
                    )
                decode = cache[key] = found
            yield DecodedMessage(
                channel.topic,
                schema.name if schema is not None else self._type_of(channel.topic),
                message.log_time,
                message.publish_time,
                decode(message.data),
            )

    def message_class(self, type_name: str) -> Any:
        """The installed Python message class of ``pkg/msg/Type`` (imported on demand, cached).

        :raises BagError: if the package is not importable or has no such type.
        """
        cls = self._message_classes.get(type_name)
        if cls is None:
            package, kind, name = split_type_name(type_name)
            try:
                cls = getattr(importlib.import_module(f"{package}.{kind}"), name)
            except (ImportError, AttributeError) as exc:
                raise BagError(
                    f"type_name={type_name!r}: no Python message class ({exc}); "
                    "use decoder='mcap_ros2'"
                ) from None
            self._message_classes[type_name] = cls
        return cls

    def _type_of(self, topic: str) -> str:
        """Type of a topic from the metadata (channels without schema)."""
        info = self._topics.get(topic)
        return info.type_name if info is not None else ""
