"""Throughput of BagWriter / BagReader for small, already-serialized CDR messages.

Prints messages/s and MB/s (payload bytes, 1 MB = 1e6 B) for writing 1e5 messages with each MCAP
chunk compression and for reading them back raw. A figure for comparison, not a test::

    .venv/bin/python bench/bench_bag.py [--count 100000]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from soft_gripper_ros.bag import BagReader, BagWriter  # noqa: E402


def sample_payload() -> tuple[str, bytes]:
    """A serialized sensor_msgs/FluidPressure (rclpy if available, else equivalent CDR bytes)."""
    try:
        from rclpy.serialization import serialize_message
        from sensor_msgs.msg import FluidPressure

        msg = FluidPressure(fluid_pressure=151325.0, variance=4.0)
        msg.header.frame_id = "p1"
        return "sensor_msgs/msg/FluidPressure", serialize_message(msg)
    except ImportError:
        return "sensor_msgs/msg/FluidPressure", bytes(40)


def bench(count: int, compression: str | None, root: Path) -> tuple[float, float, float]:
    """Write then read ``count`` messages; return (write msg/s, write MB/s, read msg/s)."""
    type_name, payload = sample_payload()
    path = root / f"bench_{compression or 'none'}"
    topics = [f"/bench/p{k}/pressure" for k in range(1, 4)]
    start = time.perf_counter()
    with BagWriter(path, compression=compression) as writer:
        for topic in topics:
            writer.add_topic(topic, type_name)
        write = writer.write
        for k in range(count):
            write(topics[k % 3], payload, 1_000_000 * k)
    write_s = time.perf_counter() - start
    start = time.perf_counter()
    read = sum(1 for _ in BagReader(path).messages())
    read_s = time.perf_counter() - start
    assert read == count
    return count / write_s, count * len(payload) / write_s / 1e6, count / read_s


def main() -> None:
    """Run the benchmark for None, zstd and lz4 and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="messages per run")
    args = parser.parse_args()
    _, payload = sample_payload()
    print(f"{args.count} messages of {len(payload)} B (3 topics)")
    print(f"{'compression':>11} {'write msg/s':>12} {'write MB/s':>11} {'read msg/s':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        for compression in (None, "zstd", "lz4"):
            rate, mbps, read_rate = bench(args.count, compression, Path(tmp))
            print(f"{compression or 'none':>11} {rate:12.0f} {mbps:11.1f} {read_rate:11.0f}")


if __name__ == "__main__":
    main()
