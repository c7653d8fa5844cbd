"""Where the time of writing `replay`'s bag goes: rosbags' mcap writer, record by record, beside the
`mcap` package's writer on the same records (issue 9, goal 5).

    python benchmarks/bag_writing.py [--samples 20000] [--repeats 5]

The records are `replay`'s: for each simulated 1 kHz Imu message, the input copied and the node's
four outputs (`KfHandler.handle_cdr_many`), five records on five channels. Each repeat writes them
to a new mcap file by every writer in turn, timed as this process's CPU time (`time.process_time`);
the ratios to rosbags' `Writer.write` (zstd chunks, what `replay` writes through `BagWriter`) are
taken per repeat, their median printed. (The `mcap` package writes the mcap file alone: a rosbag2
bag needs its metadata.yaml as well, not counted here.) Then rosbags' writer once under cProfile:
its functions' own time per record (cProfile slows many small Python calls: the shares matter).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import shlex
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType
from mcap.writer import Writer as McapPackageWriter
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.bags import IMU, TYPESTORE, BagWriter, iter_raw, write_bag
from uav_attitude_est.data.topics import absolute
from uav_attitude_est.nodes.kf_handler import OUTPUT_TOPICS, KfHandler, kf_config
from uav_attitude_est.sim.rotating_body import rotating_body
from uav_attitude_est.tools.ros_types import type_name

RATE = 1000.0
IMU_TOPIC = "/imu/data_raw"


def records(folder: Path, samples: int) -> tuple[dict[str, str], list[tuple[str, int, bytes]]]:
    """The topics (name -> type) and the (topic, timestamp ns, bytes) records `replay` writes."""
    rec = rotating_body(RATE, (samples - 1) / RATE)
    bag = write_bag(folder / "input", imu={IMU_TOPIC: ImuSeries(1000.0 + rec.t, rec.gyro, rec.accel, "imu_link")})
    inputs = list(iter_raw(bag))
    names = {absolute(topic): type_name(msg_type) for topic, msg_type in OUTPUT_TOPICS.items()}
    handler = KfHandler(kf_config({}))
    out: list[tuple[str, int, bytes]] = []
    for raw, outputs in zip(inputs, handler.handle_cdr_many([raw.data for raw in inputs]), strict=True):
        out.append((IMU_TOPIC, raw.timestamp, raw.data))
        out.extend((topic, raw.timestamp, data) for topic, data in zip(names, outputs, strict=True))
    return {**names, IMU_TOPIC: IMU}, out


def rosbags_writer(folder: Path, topics: dict[str, str], rows: list, compress: bool) -> None:
    writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if compress:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    connections = {t: writer.add_connection(t, m, typestore=TYPESTORE) for t, m in topics.items()}
    for topic, stamp, data in rows:
        writer.write(connections[topic], stamp, data)
    writer.close()


def bag_writer(folder: Path, topics: dict[str, str], rows: list) -> None:
    with BagWriter(folder) as writer:
        writers = {topic: writer.raw_writer(topic, msgtype) for topic, msgtype in topics.items()}
        for topic, stamp, data in rows:
            writers[topic](stamp, data)


def mcap_package_writer(path: Path, topics: dict[str, str], rows: list, compression: CompressionType) -> None:
    with path.open("wb") as stream:
        writer = McapPackageWriter(stream, compression=compression)
        writer.start("ros2", "bag_writing.py")
        channels = {}
        for topic, msgtype in topics.items():
            msgdef, _ = TYPESTORE.generate_msgdef(msgtype, ros_version=2)
            schema = writer.register_schema(msgtype, "ros2msg", msgdef.encode())
            channels[topic] = writer.register_channel(topic, "cdr", schema)
        for topic, stamp, data in rows:
            writer.add_message(channels[topic], stamp, data, stamp)
        writer.finish()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20_000, help="Imu messages (five records each)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print("command: python " + shlex.join(sys.argv))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        topics, rows = records(folder, args.samples)
        count = iter(range(10**9))

        def new(suffix: str = "") -> Path:
            return folder / f"{next(count)}{suffix}"

        writers: dict[str, Callable[[], None]] = {
            "rosbags Writer.write, zstd (replay's)": lambda: rosbags_writer(new(), topics, rows, True),
            "rosbags Writer.write, uncompressed": lambda: rosbags_writer(new(), topics, rows, False),
            "BagWriter.raw_writer (ours, replay's)": lambda: bag_writer(new(), topics, rows),
            "mcap package Writer, zstd": lambda: mcap_package_writer(new(".mcap"), topics, rows, CompressionType.ZSTD),
            "mcap package Writer, uncompressed": lambda: mcap_package_writer(
                new(".mcap"), topics, rows, CompressionType.NONE
            ),
        }
        seconds = {name: np.empty(args.repeats) for name in writers}
        for r in range(args.repeats):
            for name, write in writers.items():
                start = time.process_time()
                write()
                seconds[name][r] = time.process_time() - start
        reference = seconds["rosbags Writer.write, zstd (replay's)"]
        print(f"{len(rows)} records ({args.samples} Imu messages, five records each), CPU time")
        print(f"{'writer':42s}{'us/record':>10s}{'x rosbags zstd':>16s}")
        for name, times in seconds.items():
            ratio = np.median(times / reference)
            print(f"{name:42s}{1e6 * np.median(times) / len(rows):10.2f}{ratio:16.2f}")
        profiler = cProfile.Profile()
        profiler.enable()
        rosbags_writer(folder / "profiled", topics, rows, True)
        profiler.disable()
    stats = pstats.Stats(profiler)
    print(f"rosbags Writer.write under cProfile ({1e6 * stats.total_tt / len(rows):.2f} us/record), own time:")
    print(f"  {'function':50s}{'calls/record':>13s}{'us/record':>10s}{'share':>8s}")
    own = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:10]
    for (file, line, name), (_, calls, tottime, _, _) in own:
        where = (f"{Path(file).name}:{line}({name})" if line else name)[:50]
        share = 100 * tottime / stats.total_tt
        print(f"  {where:50s}{calls / len(rows):13.3f}{1e6 * tottime / len(rows):10.2f}{share:7.1f}%")


if __name__ == "__main__":
    main()
