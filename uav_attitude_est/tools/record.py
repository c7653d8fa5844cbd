"""`uav_attitude_est record OUT_BAG TOPIC...`: record topics, serialized as received, into a bag.

Topics are subscribed as soon as they appear in the ROS graph (their type is taken from there).
Every message is handed to the bag writer in its callback, stamped with the node clock's receive
time (sim time under `--use-sim-time`); on SIGINT/SIGTERM or after `--duration` the writer is
closed, so nothing received is lost. Each topic keeps the QoS profiles its publishers offered
(metadata.yaml), so `ros2 bag play` offers them again (best effort for a sensor driver's topic).

The bag is written under `.OUT_BAG.partial-PID/` and renamed when closed. A recorder killed outright
(SIGKILL, power loss) leaves that folder: its complete mcap chunks are readable by every command of
this package (with a warning saying how much); the next `record` names it and leaves it alone.
"""

from __future__ import annotations

import argparse
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from uav_attitude_est.data.bags import STORAGES, BagError, BagWriter
from uav_attitude_est.tools.ros_types import bag_qos, message_class

NODE_NAME = "uav_attitude_est_record"


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("out_bag", help="bag directory to create (must not exist, unless --force)")
    parser.add_argument("topics", nargs="+", help="absolute topic names to record")
    parser.add_argument("--duration", type=float, help="stop after this many seconds (wall clock)")
    parser.add_argument(
        "--reliability",
        choices=("auto", "reliable", "best_effort"),
        default="auto",
        help="subscription QoS; auto: best effort if a publisher of the topic is, else reliable",
    )
    parser.add_argument("--depth", type=int, default=1000, help="subscription QoS history depth")
    parser.add_argument("--storage", choices=sorted(STORAGES), default="mcap")
    parser.add_argument("--use-sim-time", action="store_true", help="stamp receive times from /clock")
    parser.add_argument("--force", action="store_true", help="replace the bag if it exists")


class QueuedWriter:
    """The bag writer behind a queue, written by a thread of its own (as `ros2 bag record` does): the
    subscription callbacks only enqueue, so a chunk being compressed (zstd, ~20 ms a MiB) never holds them
    up long enough for a fast publisher's history (keep last 10) to overwrite what was not yet taken."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self._queue: queue.SimpleQueue[tuple[Callable[..., None], tuple] | None] = queue.SimpleQueue()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="bag writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            if self._error is None:
                try:
                    item[0](*item[1])
                except BaseException as exc:  # noqa: BLE001 - raised in the main thread by close()
                    self._error = exc

    def add_topic(self, *args: object) -> None:
        self._queue.put((self.writer.add_topic, args))

    def write_raw(self, *args: object) -> None:
        self._queue.put((self.writer.write_raw, args))

    def close(self) -> None:
        """Write what is queued, stop the thread; the first write error, if any, is raised here."""
        self._queue.put(None)
        self._thread.join()
        if self._error is not None:
            raise self._error


class Recorder(Node):
    """Subscribes (raw) to each wanted topic once its type is known; writes every message it receives."""

    def __init__(
        self, writer: QueuedWriter, topics: list[str], reliability: str, depth: int, use_sim_time: bool
    ) -> None:
        super().__init__(NODE_NAME, parameter_overrides=[Parameter("use_sim_time", value=use_sim_time)])
        self.writer = writer
        self.reliability = reliability
        self.depth = depth
        self.pending = list(topics)
        self.counts: dict[str, int] = {}
        self.subscribe_new()

    def subscribe_new(self) -> None:
        """Subscribe to the wanted topics that have appeared in the graph."""
        if not self.pending:
            return
        graph = dict(self.get_topic_names_and_types())
        for topic in [t for t in self.pending if t in graph]:
            msgtype = graph[topic][0]
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
            qos = self._qos(offered)
            self.create_subscription(message_class(msgtype), topic, self._writer_for(topic, msgtype), qos, raw=True)
            self.writer.add_topic(topic, msgtype, [bag_qos(p) for p in offered] or None)  # `ros2 bag play` offers them
            self.counts[topic] = 0
            self.pending.remove(topic)
            print(f"record: recording {topic} ({msgtype}, {qos.reliability.name.lower()})", flush=True)

    def _qos(self, offered: list[QoSProfile]) -> QoSProfile:
        """Reliable unless asked otherwise or (auto) a publisher offers only best effort: a reliable
        subscription would not match it."""
        reliability = self.reliability
        if reliability == "auto":
            best_effort = any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered)
            reliability = "best_effort" if best_effort else "reliable"
        policy = ReliabilityPolicy.BEST_EFFORT if reliability == "best_effort" else ReliabilityPolicy.RELIABLE
        return QoSProfile(depth=self.depth, reliability=policy)

    def _writer_for(self, topic: str, msgtype: str) -> Callable[[bytes], None]:
        def write(data: bytes) -> None:
            self.writer.write_raw(topic, msgtype, self.get_clock().now().nanoseconds, data)
            self.counts[topic] += 1

        return write


def run(args: argparse.Namespace) -> int:
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: stop.append(signum))
    try:
        writer = BagWriter(args.out_bag, args.storage, force=args.force, keep_stale=True)
    except BagError as exc:
        print(f"record: {exc}", file=sys.stderr)
        return 2
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    queued = QueuedWriter(writer)
    try:
        recorder = Recorder(queued, args.topics, args.reliability, args.depth, args.use_sim_time)
        deadline = None if args.duration is None else time.monotonic() + args.duration
        executor = SingleThreadedExecutor()
        executor.add_node(recorder)
        while not stop and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.05)
            recorder.subscribe_new()  # here, not in a timer: under sim time a timer waits for /clock
        recorder.destroy_node()
    except ValueError as exc:
        print(f"record: {exc}", file=sys.stderr)
        return 2
    finally:
        try:
            queued.close()
        finally:
            writer.close()
            rclpy.try_shutdown()
    summary = ", ".join(f"{t}: {n}" for t, n in recorder.counts.items()) or "no topic appeared"
    print(f"record: wrote {args.out_bag} ({summary})", flush=True)
    if recorder.pending:
        print(f"record: never appeared: {', '.join(recorder.pending)}", file=sys.stderr)
    return 0
