"""Throughput of the bag write path for small, already-serialized CDR messages.

For each MCAP chunk compression it writes ``--count`` messages (3 topics, 1 ms log-time steps,
the default 1 s chunk interval) through

- ``mcap``: ``mcap.writer.Writer.add_message`` alone (the library's ceiling),
- ``BagWriter.write`` (validation, statistics, time-based chunk closing),
- ``RecorderCore.record`` (the recorder node's path: + lock, filter, signal-safe finish),
- ``RecorderCore.record_many`` (one lock per tick of 10 messages, what the lockstep node does),

and reads the bag back with ``BagReader``. Finally the cost of our own code per message is
measured with ``mcap``'s ``add_message`` stubbed out (robust against load: it isolates what
``BagWriter`` and ``RecorderCore`` add to the library). Prints messages/s per wall second and per CPU second
(process time: less sensitive to other load on a shared machine) and the overhead of each layer
over the raw library, best of ``--repeat`` runs. A figure for comparison, not a test::

    .venv/bin/python bench/bench_bag.py [--count 100000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mcap.writer import CompressionType  # noqa: E402
from mcap.writer import Writer as McapWriter  # noqa: E402

from soft_gripper_ros.bag import BagReader, BagWriter, RecorderCore  # noqa: E402

TOPICS = [f"/bench/p{k}/pressure" for k in range(1, 4)]
TYPE_NAME = "sensor_msgs/msg/FluidPressure"
STEP_NS = 1_000_000
TICK_MESSAGES = 10
TARGET_MSG_PER_S = 100_000


def sample_payload() -> bytes:
    """A serialized sensor_msgs/FluidPressure (rclpy if available, else equivalent CDR bytes)."""
    try:
        from rclpy.serialization import serialize_message
        from sensor_msgs.msg import FluidPressure

        msg = FluidPressure(fluid_pressure=151325.0, variance=4.0)
        msg.header.frame_id = "p1"
        return serialize_message(msg)
    except ImportError:
        return bytes(40)


def _timed(loop: Callable[[], None]) -> tuple[float, float]:
    """(wall s, CPU s) of ``loop()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    loop()
    return time.perf_counter() - wall, time.process_time() - cpu


def run_mcap(
    path: Path, count: int, payload: bytes, compression: str | None
) -> tuple[float, float]:
    kinds = {None: CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}
    with open(path / "raw.mcap", "wb") as stream:
        writer = McapWriter(stream, compression=kinds[compression])
        writer.start(profile="ros2")
        schema = writer.register_schema(TYPE_NAME, "ros2msg", b"")
        channels = [writer.register_channel(t, "cdr", schema) for t in TOPICS]
        add = writer.add_message

        def loop() -> None:
            for k in range(count):
                add(channels[k % 3], STEP_NS * k, payload, STEP_NS * k)

        result = _timed(loop)
        writer.finish()
    return result


def run_writer(
    path: Path, count: int, payload: bytes, compression: str | None
) -> tuple[float, float]:
    with BagWriter(path / "writer", compression=compression) as writer:
        for topic in TOPICS:
            writer.add_topic(topic, TYPE_NAME)
        write = writer.write

        def loop() -> None:
            for k in range(count):
                write(TOPICS[k % 3], payload, STEP_NS * k)

        return _timed(loop)


def run_core(
    path: Path, count: int, payload: bytes, compression: str | None
) -> tuple[float, float]:
    core = RecorderCore.create(path / "core", compression=compression)
    for topic in TOPICS:
        core.add_topic(topic, TYPE_NAME)
    record = core.record

    def loop() -> None:
        for k in range(count):
            record(TOPICS[k % 3], payload, STEP_NS * k)

    result = _timed(loop)
    core.finish()
    return result


def run_core_many(
    path: Path, count: int, payload: bytes, compression: str | None
) -> tuple[float, float]:
    core = RecorderCore.create(path / "many", compression=compression)
    for topic in TOPICS:
        core.add_topic(topic, TYPE_NAME)
    record_many = core.record_many
    ticks = [
        [(TOPICS[(k + j) % 3], payload) for j in range(TICK_MESSAGES)]
        for k in range(0, count, TICK_MESSAGES)
    ]

    def loop() -> None:
        for index, batch in enumerate(ticks):
            record_many(batch, STEP_NS * index)

    result = _timed(loop)
    core.finish()
    return result


def own_overhead_ns(count: int, payload: bytes, repeat: int, root: Path) -> dict[str, float]:
    """CPU ns per message of the loop, BagWriter.write and RecorderCore.record without mcap."""

    def measure(kind: str, rep: int) -> float:
        core = RecorderCore.create(root / f"stub_{kind}_{rep}")
        for topic in TOPICS:
            core.add_topic(topic, TYPE_NAME)
        core.writer._add_message = lambda *args: None  # noqa: SLF001 - stub the library call
        call = {"loop": lambda *args: None, "BagWriter.write": core.writer.write}.get(
            kind, core.record
        )

        def loop() -> None:
            for k in range(count):
                call(TOPICS[k % 3], payload, STEP_NS * k)

        _, cpu = _timed(loop)
        core.finish()
        return cpu / count * 1e9

    kinds = ("loop", "BagWriter.write", "RecorderCore.record")
    return {kind: min(measure(kind, rep) for rep in range(repeat)) for kind in kinds}


PATHS = {
    "mcap": run_mcap,
    "BagWriter.write": run_writer,
    "RecorderCore.record": run_core,
    "RecorderCore.record_many": run_core_many,
}


def main() -> None:
    """Run every path for None, zstd and lz4 and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="messages per run")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (best is shown)")
    args = parser.parse_args()
    payload = sample_payload()
    print(f"{args.count} messages of {len(payload)} B (3 topics), best of {args.repeat}")
    print(
        f"{'compression':>11} {'path':>25} {'msg/s wall':>11} {'msg/s CPU':>10} "
        f"{'CPU us/msg':>10} {'vs mcap':>8}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for compression in (None, "zstd", "lz4"):
            best: dict[str, tuple[float, float]] = {}
            for rep in range(args.repeat):  # round robin: load changes hit every path alike
                for name, run in PATHS.items():
                    root = Path(tmp) / f"{compression}_{name}_{rep}"
                    root.mkdir()
                    wall, cpu = run(root, args.count, payload, compression)
                    old_wall, old_cpu = best.get(name, (float("inf"), float("inf")))
                    best[name] = (min(old_wall, wall), min(old_cpu, cpu))
            base_cpu = best["mcap"][1]
            for name, (wall, cpu) in best.items():
                print(
                    f"{compression or 'none':>11} {name:>25} {args.count / wall:11.0f} "
                    f"{args.count / cpu:10.0f} {cpu / args.count * 1e6:10.2f} "
                    f"{cpu / base_cpu - 1:+8.0%}"
                )
            bag = Path(tmp) / f"{compression}_RecorderCore.record_0" / "core"
            start = time.perf_counter()
            read = sum(1 for _ in BagReader(bag).messages())
            read_s = time.perf_counter() - start
            if read != args.count:
                raise SystemExit(f"read back {read} of {args.count} messages")
            print(f"{compression or 'none':>11} {'BagReader.messages':>25} {read / read_s:11.0f}")
        own = own_overhead_ns(args.count, payload, args.repeat, Path(tmp))
    loop_ns = own["loop"]
    print(
        "own code per message, mcap stubbed (CPU ns): "
        f"BagWriter.write {own['BagWriter.write'] - loop_ns:.0f}, RecorderCore.record "
        f"{own['RecorderCore.record'] - loop_ns:.0f} (loop {loop_ns:.0f} subtracted)"
    )
    print(f"target: >= {TARGET_MSG_PER_S} msg/s through RecorderCore.record")


if __name__ == "__main__":
    main()
