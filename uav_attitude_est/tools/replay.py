"""`uav_attitude_est replay IN_BAG OUT_BAG`: kf_estimator offline over a bag.

Every message of the input bag is copied to the output bag; the Imu messages of the IMU topic
go through `KfHandler.handle_cdr_many`, the live node's `handle_cdr` with the filter run in batch
over blocks of messages (the same compiled step, the same outputs bit for bit, serialized bytes in
and out), and the node's outputs are written under its topic names, with the input's stamps. Parameters: the
node's, from `--params-file` (entries `/**` and `kf_estimator`), `--mode` overriding. Bad samples
are handled as by the node (core/status.py): refused or flagged, never fatal; the counts per
cause are reported at the end, on one line.

`--smooth`: offline, the output estimates are smoothed instead: every IMU message of the topic is read
first, the whole stream goes through `estimate(..., smooth=True)` (the two-filter smoother,
core/smoother.py: each estimate from the past and the future samples), and then the bag is copied
with each accepted sample's smoothed estimate in the node's output messages. The stream is one
recording: samples the filter refuses get no outputs, and `time_jump_reset` restarts do not apply.
"""

from __future__ import annotations

import argparse
import gc
import itertools
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager

import numpy as np
from sensor_msgs.msg import Imu

from uav_attitude_est.core import modes, smoother
from uav_attitude_est.core.status import BY_CODE, SampleStatus
from uav_attitude_est.data.bags import (
    RELIABLE_QOS,
    STORAGES,
    BagError,
    BagWriter,
    RawMessage,
    iter_raw,
    topic_listing,
    topics,
)
from uav_attitude_est.data.params_files import load_params_file
from uav_attitude_est.data.storage import sidecar_files
from uav_attitude_est.data.topics import IMU_TOPIC, absolute
from uav_attitude_est.nodes.kf_handler import OUTPUT_TOPICS, SPECS, KfHandler, imu_sample, kf_config
from uav_attitude_est.tools.progress import progress
from uav_attitude_est.tools.ros_types import type_name

NODE_NAME = "kf_estimator"
BLOCK = 8192  # messages read, estimated in one batch and written at a time: memory bounded on long bags
IMU_TYPE = type_name(Imu)


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("in_bag", help="input bag (rosbag2 directory, .mcap or .db3)")
    parser.add_argument("out_bag", help="output bag directory (must not exist, unless --force)")
    parser.add_argument("--mode", choices=modes.names(), help="filter (default: the params file's, else batista)")
    parser.add_argument("--imu-topic", default=IMU_TOPIC, help=f"sensor_msgs/Imu input topic (default {IMU_TOPIC})")
    parser.add_argument("--params-file", help="ROS params file, as for `--ros-args --params-file`")
    parser.add_argument("--storage", choices=sorted(STORAGES), default="mcap", help="output storage")
    parser.add_argument("--force", action="store_true", help="replace the output bag if it exists (never the input)")
    parser.add_argument(
        "--smooth", action="store_true", help="offline: smoothed estimates (past and future samples), not the node's"
    )


def run(args: argparse.Namespace) -> int:
    try:
        known = [s.name for s in SPECS]
        values = load_params_file(args.params_file, NODE_NAME, known) if args.params_file else {}
        if args.mode:
            values["mode"] = args.mode
        handler = KfHandler(kf_config(values))
        inputs = topics(args.in_bag)
        imu = inputs.get(args.imu_topic)
        if imu is None or imu.msgtype != IMU_TYPE:
            problem = "no topic" if imu is None else f"{imu.msgtype}, not {IMU_TYPE}, on"
            raise BagError(f"bag {args.in_bag!r}: {problem} {args.imu_topic!r}; the bag has: {topic_listing(inputs)}")
        clash = sorted(set(inputs) & {absolute(t) for t in OUTPUT_TOPICS})
        if clash:
            raise BagError(f"bag {args.in_bag!r} already has output topic(s) {clash}: replay a bag of raw data")
        names = {absolute(topic): type_name(msg_type) for topic, msg_type in OUTPUT_TOPICS.items()}
        smoothed = _smoothed(handler, args.in_bag, args.imu_topic) if args.smooth else None
        copied = sidecar_files(args.in_bag)  # derived data keeps ground truth, licence
        total = sum(t.count for t in inputs.values())
        with BagWriter(args.out_bag, args.storage, force=args.force, inputs=[args.in_bag]) as writer:
            for topic, name in names.items():  # reliable, as the node publishes them
                writer.add_topic(topic, name, [RELIABLE_QOS])
            for topic in inputs.values():  # as their publishers offered them (if the bag says; else defaults)
                writer.add_topic(topic.name, topic.msgtype, topic.qos or None)
            for file in copied:
                writer.add_file(file.name, file)
            with _imports_frozen():
                estimates = _estimates(writer, handler, smoothed, iter_raw(args.in_bag), args.imu_topic, names, total)
    except (ValueError, BagError) as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    kind = "smoothed estimates" if args.smooth else "estimates"
    print(f"replay: mode {handler.config.mode!r}, {estimates} {kind} written to {args.out_bag}")
    if copied:
        print(f"replay: copied {', '.join(f.name for f in copied)} from {args.in_bag}")
    report = status_report(handler)
    if report:
        print(f"replay: {report}", file=sys.stderr)
    return 0


def _estimates(
    writer: BagWriter,
    handler: KfHandler,
    smoothed: Callable[[int, bytes], tuple[bytes, ...] | None] | None,
    messages: Iterable[RawMessage],
    imu_topic: str,
    names: dict[str, str],
    total: int,
) -> int:
    """Copy the messages to `writer`, each IMU message followed by its outputs (`names`: topic -> type);
    the number of IMU messages that got outputs."""
    estimates, index = 0, -1
    copies: dict[str, Callable[[int, bytes], None]] = {}
    outputs_to = [writer.raw_writer(topic, name) for topic, name in names.items()]
    for block in _blocks(progress(messages, total, "replay", "msg"), BLOCK):
        imu = [raw.data for raw in block if raw.topic == imu_topic]
        if smoothed is None:
            outputs = iter(handler.handle_cdr_many(imu))
        else:
            outputs = iter([smoothed(index + 1 + k, data) for k, data in enumerate(imu)])
            index += len(imu)
        for raw in block:
            copy = copies.get(raw.topic)
            if copy is None:
                copy = copies[raw.topic] = writer.raw_writer(raw.topic, raw.msgtype)
            copy(raw.timestamp, raw.data)
            if raw.topic != imu_topic:
                continue
            estimate = next(outputs)
            if estimate is None:
                continue
            for write, data in zip(outputs_to, estimate, strict=True):
                write(raw.timestamp, data)
            estimates += 1
    return estimates


@contextmanager
def _imports_frozen() -> Iterator[None]:
    """The garbage collector on the objects made from here on only (`gc.freeze`). replay holds blocks
    of messages alive, so the collector runs full collections, and each would scan every object of the
    imports (about 140 000: numba, numpy, rclpy): 0.3 of 1.2 s CPU time on a 30 s 1 kHz bag, 0.05 frozen."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def _blocks(messages: Iterable[RawMessage], size: int) -> Iterator[list[RawMessage]]:
    """The messages in lists of `size` (the last one shorter)."""
    iterator = iter(messages)
    while block := list(itertools.islice(iterator, size)):
        yield block


def _smoothed(handler: KfHandler, bag: str, imu_topic: str):
    """f(i, data): the serialized outputs of the i-th IMU message with the smoothed estimate, or None
    for a sample the filter refuses (refused and flagged samples counted in the handler, by cause)."""
    samples = [imu_sample(raw.data) for raw in iter_raw(bag, [imu_topic])]
    n = len(samples)
    t = np.array([s[0] for s in samples], dtype=float).reshape(n)
    gyro = np.array([s[1] for s in samples], dtype=float).reshape(n, 3)
    accel = np.array([s[2] for s in samples], dtype=float).reshape(n, 3)
    mode = handler.config.mode
    status, out = smoother.smooth(t, gyro, accel, mode, handler.config.params[mode])
    for k in np.flatnonzero(status != SampleStatus.UPDATED):
        handler.count(BY_CODE[int(status[k])], float(t[k]))

    def outputs(i: int, data: bytes):
        if status[i] < 0:
            return None
        return handler.outputs_cdr(
            data,
            out["quaternion"][i].tolist(),
            out["tilt_covariance"][i].ravel().tolist(),
            out["gyro_bias"][i].tolist(),
            float(out["roll_pitch"][i, 0]),
            float(out["roll_pitch"][i, 1]),
        )

    return outputs


def status_report(handler: KfHandler) -> str:
    """One line: the samples refused and flagged, per cause, and the filter restarts; "" if none."""
    parts = [
        f"{what} {sum(counts.values())} ({'; '.join(f'{n} {c}' for c, n in sorted(counts.items()))})"
        for what, counts in (("refused", handler.refused_by_cause), ("flagged", handler.flagged_by_cause))
        if counts
    ]
    if handler.restarts:
        parts.append(f"filter restarted {handler.restarts} time(s) (stamps went back)")
    return "IMU samples " + ", ".join(parts) if parts else ""
