"""Repair the bag of a killed recorder: rebuild MCAP summary, indexes, footer and metadata.yaml.

A writer killed with SIGKILL leaves ``<dir>/<dir>_0.mcap`` without summary and footer (``mcap``'s
indexed reader and rosbags refuse it) and the ``metadata.yaml`` written when the bag opened (the
topics, but message counts 0). :func:`repair`

1. reads every storage file with ``mcap``'s stream reader up to its last complete record
   (:class:`~soft_gripper_ros.bag.reader.CompleteRecords`: every closed chunk, CRC-checked);
2. writes a fresh file with ``mcap.writer.Writer`` holding the same schemas, channels (with
   their metadata: offered QoS, type hash), messages (log/publish times, sequence numbers, file
   order) and attachments, with the original chunk compression, plus summary, chunk and message
   indexes, statistics and footer, and a ``rosbag2`` metadata record; it replaces the damaged
   file atomically (``os.replace``) and the incomplete tail is dropped;
3. rewrites ``metadata.yaml`` with the true counts, start, duration and topics (the recorded
   channels, in the order of the old ``metadata.yaml``; ``ros_distro`` and ``custom_data`` kept).

A complete bag is left untouched, byte for byte (a file with a footer and statistics is not
rewritten; ``metadata.yaml`` only if its counts, times or topics disagree with the files), so
repairing twice is harmless. Do not repair a bag that is still being recorded.

Command line (``soft-gripper bag repair DIR``): :func:`main`.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import yaml
from mcap.reader import SeekingReader
from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from . import BagError
from .qos import QosError, dump_yaml, normalize_qos_profiles
from .reader import METADATA_FILENAME, CompleteRecords, has_footer, parse_metadata
from .writer import (
    DEFAULT_CHUNK_SIZE,
    DEFAULT_ROS_DISTRO,
    build_metadata,
    write_metadata_file,
)

_COMPRESSION_OF = {
    "": CompressionType.NONE,
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
}
ROSBAG2_METADATA = "rosbag2"
"""Name of the MCAP metadata record holding the serialized bag metadata (rosbag2_storage_mcap)."""


@dataclass(frozen=True)
class FileRepair:
    """What :func:`repair` did to one storage file.

    :param path: file name relative to the bag directory.
    :param rewritten: the file lacked a footer/summary and was rewritten.
    :param message_count: messages in the (repaired) file.
    :param dropped_bytes: bytes of the incomplete tail that were discarded (the open chunk).
    :param stop_reason: why the stream read stopped before the end (``None``: it did not).
    """

    path: str
    rewritten: bool
    message_count: int
    dropped_bytes: int
    stop_reason: str | None


@dataclass(frozen=True)
class RepairResult:
    """Outcome of :func:`repair` (or of a check with ``dry_run=True``).

    :param path: the bag directory.
    :param files: one entry per storage file.
    :param metadata_rewritten: ``metadata.yaml`` was (or, dry run, would be) rewritten.
    :param message_count: messages in the bag after the repair.
    :param dry_run: nothing was changed.
    """

    path: Path
    files: tuple[FileRepair, ...]
    metadata_rewritten: bool
    message_count: int
    dry_run: bool = False

    @property
    def changed(self) -> bool:
        """Whether the bag needed (dry run) or got a repair."""
        return self.metadata_rewritten or any(f.rewritten for f in self.files)

    def __str__(self) -> str:
        """A short human-readable report."""
        verb = "needs" if self.dry_run else "got"
        lines = []
        for f in self.files:
            if f.rewritten:
                tail = (
                    f"dropped {f.dropped_bytes} bytes of incomplete tail ({f.stop_reason})"
                    if f.dropped_bytes
                    else "no incomplete tail, only summary and footer were missing"
                )
                lines.append(
                    f"{f.path}: {'to rewrite' if self.dry_run else 'rewritten'} with "
                    f"{f.message_count} messages; {tail}"
                )
            else:
                lines.append(f"{f.path}: complete, {f.message_count} messages")
        if self.metadata_rewritten:
            lines.append(f"{METADATA_FILENAME}: {'to rewrite' if self.dry_run else 'rewritten'}")
        head = (
            f"{self.path}: {verb} a repair" if self.changed else f"{self.path}: complete, unchanged"
        )
        return "\n".join([head, *lines])


@dataclass
class _FileContents:
    """Channels, schemas and statistics of one (complete or repaired) file."""

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int
    end_ns: int
    message_count: int


def _topics_of(contents: Sequence[_FileContents]) -> dict[str, dict[str, Any]]:
    """Per topic the build_metadata entry, in channel order, counts summed over files."""
    topics: dict[str, dict[str, Any]] = {}
    for file in contents:
        for channel_id, channel in file.channels.items():
            entry = topics.get(channel.topic)
            if entry is None:
                schema = file.schemas.get(channel.schema_id)
                try:
                    qos = normalize_qos_profiles(channel.metadata.get("offered_qos_profiles"))
                except QosError:
                    qos = []
                entry = topics[channel.topic] = {
                    "name": channel.topic,
                    "type": schema.name if schema is not None else "",
                    "serialization_format": channel.message_encoding,
                    "offered_qos_profiles": qos,
                    "type_description_hash": channel.metadata.get("topic_type_hash", ""),
                    "message_count": 0,
                }
            entry["message_count"] += file.counts.get(channel_id, 0)
    return topics


def _bag_info(
    names: Sequence[str],
    contents: Sequence[_FileContents],
    old: Mapping[str, Any] | None,
    ros_distro: str,
    custom_data: Mapping[str, str] | None,
) -> dict[str, Any]:
    """The true rosbag2_bagfile_information of the files (topic order of the old metadata)."""
    topics = _topics_of(contents)
    order = [
        t["topic_metadata"]["name"] for t in (old or {}).get("topics_with_message_count") or []
    ]
    ordered = [topics[name] for name in order if name in topics]
    ordered += [t for name, t in topics.items() if name not in set(order)]
    return build_metadata(
        topics=ordered,
        files=[
            (name, c.start_ns, c.end_ns, c.message_count)
            for name, c in zip(names, contents, strict=True)
        ],
        ros_distro=ros_distro,
        custom_data=custom_data,
    )


def _complete_contents(stream: IO[bytes]) -> _FileContents | None:
    """Contents from the summary of a finished file; ``None`` if it has no usable summary."""
    if not has_footer(stream):
        return None
    try:
        summary = SeekingReader(stream).get_summary()
    except Exception:  # noqa: BLE001 - any failure means "not complete": rewrite it
        return None
    if summary is None or summary.statistics is None:
        return None
    stats = summary.statistics
    return _FileContents(
        dict(summary.schemas),
        dict(summary.channels),
        dict(stats.channel_message_counts),
        stats.message_start_time,
        stats.message_end_time,
        stats.message_count,
    )


def _rewrite(
    source: IO[bytes], target: IO[bytes], serialized_metadata: Callable[[_FileContents], str]
) -> tuple[_FileContents, CompleteRecords]:
    """Copy the complete records of ``source`` into a fresh, finished MCAP file ``target``.

    :param serialized_metadata: callable(contents) -> YAML text of the ``rosbag2`` record.
    """
    records = CompleteRecords(source)
    writer: McapWriter | None = None
    header = Header(profile="ros2", library="")
    schema_ids: dict[int, int] = {}
    channel_ids: dict[int, int] = {}
    contents = _FileContents({}, {}, {}, 0, 0, 0)
    extra: list[Attachment | Metadata] = []

    def open_writer(compression: str) -> McapWriter:
        out = McapWriter(
            target,
            chunk_size=DEFAULT_CHUNK_SIZE,
            compression=_COMPRESSION_OF.get(compression, CompressionType.ZSTD),
        )
        out.start(profile=header.profile, library=header.library or "soft_gripper_ros.bag.repair")
        return out

    for record in records:
        if isinstance(record, Message):
            new_channel = channel_ids.get(record.channel_id)
            if new_channel is None or writer is None:  # no channel record: unreadable anyway
                continue
            writer.add_message(
                new_channel, record.log_time, record.data, record.publish_time, record.sequence
            )
            n = contents.message_count
            contents.start_ns = (
                record.log_time if n == 0 else min(contents.start_ns, record.log_time)
            )
            contents.end_ns = record.log_time if n == 0 else max(contents.end_ns, record.log_time)
            contents.message_count = n + 1
            contents.counts[record.channel_id] = contents.counts.get(record.channel_id, 0) + 1
        elif isinstance(record, Chunk):
            if writer is None:
                writer = open_writer(record.compression)
        elif isinstance(record, Schema):
            if record.id in schema_ids:
                continue
            writer = writer or open_writer("")
            schema_ids[record.id] = writer.register_schema(
                record.name, record.encoding, record.data
            )
            contents.schemas[record.id] = record
        elif isinstance(record, Channel):
            if record.id in channel_ids:
                continue
            writer = writer or open_writer("")
            channel_ids[record.id] = writer.register_channel(
                record.topic,
                record.message_encoding,
                schema_ids.get(record.schema_id, 0),
                dict(record.metadata),
            )
            contents.channels[record.id] = record
        elif isinstance(record, Header):
            header = record
        elif isinstance(record, (Attachment, Metadata)):
            if not (isinstance(record, Metadata) and record.name == ROSBAG2_METADATA):
                extra.append(record)
    writer = writer or open_writer("")
    for item in extra:
        if isinstance(item, Attachment):
            writer.add_attachment(
                item.create_time, item.log_time, item.name, item.media_type, item.data
            )
        else:
            writer.add_metadata(item.name, dict(item.metadata))
    writer.add_metadata(ROSBAG2_METADATA, {"serialized_metadata": serialized_metadata(contents)})
    writer.finish()
    return contents, records


def _load_old_metadata(path: Path) -> dict[str, Any] | None:
    """The old rosbag2_bagfile_information mapping, ``None`` if missing or unparsable."""
    try:
        document = yaml.safe_load((path / METADATA_FILENAME).read_text(encoding="utf-8"))
        parse_metadata(document)
    except (OSError, yaml.YAMLError, BagError):
        return None
    return dict(document["rosbag2_bagfile_information"])


def _storage_files(path: Path, old: Mapping[str, Any] | None) -> list[str]:
    """Storage file names: from the old metadata if they all exist, else every ``*.mcap``."""
    listed = [str(p) for p in (old or {}).get("relative_file_paths") or []]
    if listed and all((path / name).is_file() for name in listed):
        return listed
    found = sorted(p.name for p in path.glob("*.mcap"))
    if not found:
        raise BagError(f"bag directory {str(path)!r} has no .mcap file to repair")
    return found


def _same_metadata(old: Mapping[str, Any] | None, new: Mapping[str, Any]) -> bool:
    """Whether the old metadata states the true counts, times, files and topics."""
    if old is None:
        return False
    keys = ("storage_identifier", "duration", "starting_time", "message_count", "files")
    if any(old.get(k) != new.get(k) for k in keys):
        return False
    if list(old.get("relative_file_paths") or []) != list(new["relative_file_paths"]):
        return False

    def topics(info: Mapping[str, Any]) -> dict[str, tuple[str, int]]:
        return {
            t["topic_metadata"]["name"]: (t["topic_metadata"]["type"], t["message_count"])
            for t in info.get("topics_with_message_count") or []
        }

    return topics(old) == topics(new)


def repair(dir_path: str | os.PathLike[str], *, dry_run: bool = False) -> RepairResult:
    """Make a killed recorder's bag readable by ``mcap``'s indexed reader, rosbags and ros2 bag.

    :param dir_path: the bag directory (``metadata.yaml`` optional, ``*.mcap`` files).
    :param dry_run: only report what would be done (the files stay untouched).
    :returns: what was (or would be) done.
    :raises BagError: not a bag directory, or a file cannot be read or written.
    """
    path = Path(dir_path)
    if not path.is_dir():
        raise BagError(f"path={str(path)!r} must be a bag directory")
    old = _load_old_metadata(path)
    names = _storage_files(path, old)
    ros_distro = str((old or {}).get("ros_distro") or DEFAULT_ROS_DISTRO)
    custom_data = (old or {}).get("custom_data")

    contents: list[_FileContents] = []
    reports: list[FileRepair] = []
    try:
        for index, name in enumerate(names):
            file_path = path / name
            with open(file_path, "rb") as source:
                complete = _complete_contents(source)
            if complete is not None:
                contents.append(complete)
                reports.append(FileRepair(name, False, complete.message_count, 0, None))
                continue

            def serialized(
                file_contents: _FileContents, done: int = index, file_name: str = name
            ) -> str:
                info = _bag_info(
                    [*names[:done], file_name],
                    [*contents[:done], file_contents],
                    old,
                    ros_distro,
                    custom_data,
                )
                return dump_yaml(info)

            result, records = _rewrite_file(file_path, serialized, dry_run)
            contents.append(result)
            reports.append(
                FileRepair(name, True, result.message_count, records.truncated_bytes, records.error)
            )
    except OSError as exc:
        raise BagError(f"cannot repair {str(path)!r}: {exc}") from None
    info = _bag_info(names, contents, old, ros_distro, custom_data)
    metadata_rewritten = not _same_metadata(old, info)
    if metadata_rewritten and not dry_run:
        write_metadata_file(path, info, fsync=True)
    return RepairResult(
        path, tuple(reports), metadata_rewritten, info["message_count"], dry_run=dry_run
    )


def _rewrite_file(
    file_path: Path, serialized: Callable[[_FileContents], str], dry_run: bool
) -> tuple[_FileContents, CompleteRecords]:
    """Rewrite one file through a temporary file and an atomic rename (or just read it)."""
    tmp = file_path.with_name(file_path.name + ".repair.tmp")
    try:
        with open(file_path, "rb") as source, open(tmp, "wb") as target:
            result, records = _rewrite(source, target, serialized)
            target.flush()
            os.fsync(target.fileno())
        if not dry_run:
            os.replace(tmp, file_path)
    finally:
        tmp.unlink(missing_ok=True)
    return result, records


def main(argv: Sequence[str] | None = None) -> int:
    """``soft-gripper bag repair DIR``: exit 0 repaired or complete, 1 error, 2 usage error.

    With ``--check`` nothing is changed and the exit code is 1 if the bag needs a repair.
    """
    parser = argparse.ArgumentParser(
        prog="soft-gripper bag repair",
        description=(
            "Restore MCAP summary/index/footer and metadata.yaml of a bag whose recorder was "
            "killed; a complete bag is left unchanged."
        ),
    )
    parser.add_argument("dir", metavar="DIR", help="bag directory (metadata.yaml + .mcap)")
    parser.add_argument(
        "--check", action="store_true", help="only report; exit 1 if the bag needs a repair"
    )
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage error (2) or --help (0)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    try:
        result = repair(args.dir, dry_run=args.check)
    except BagError as exc:
        print(f"soft-gripper bag repair: error: {exc}", file=sys.stderr)
        return 1
    print(result)
    return 1 if args.check and result.changed else 0
