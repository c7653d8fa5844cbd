"""`uav_attitude_est play IN_BAG`: publish a bag's messages on their topics at recorded timing.

Messages are published as stored (serialized bytes), reliable QoS; `--clock` also publishes
`/clock` (rosgraph_msgs/Clock) with each message's bag timestamp, for nodes run with
`use_sim_time:=true`. `--wait-for TOPIC=N` holds the start until TOPIC has N subscribers.
Exits when the bag is done (after the subscribers have acknowledged what was sent).
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from uav_attitude_est.core.stamps import nanoseconds_to_seconds, nanoseconds_to_stamp
from uav_attitude_est.data.bags import BagError, iter_raw, topic_types
from uav_attitude_est.tools.ros_types import message_class

NODE_NAME = "uav_attitude_est_play"


def _wait_spec(text: str) -> tuple[str, int]:
    topic, _, count = text.partition("=")
    try:
        return topic, int(count or 1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--wait-for {text!r}: expected TOPIC or TOPIC=COUNT") from None


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("in_bag", help="bag to play (rosbag2 directory, .mcap or .db3)")
    parser.add_argument("--rate", type=_positive, default=1.0, help="speed factor (2 = twice as fast)")
    parser.add_argument("--clock", action="store_true", help="publish /clock from the bag timestamps")
    parser.add_argument("--topics", nargs="+", help="play only these topics (default: all)")
    parser.add_argument(
        "--wait-for",
        type=_wait_spec,
        action="append",
        default=[],
        metavar="TOPIC[=N]",
        help="wait until TOPIC has N (default 1) subscribers before starting; repeatable",
    )
    parser.add_argument("--wait-timeout", type=float, default=30.0, help="seconds to wait for subscribers")
    parser.add_argument("--depth", type=int, default=1000, help="publisher QoS history depth")


class Player(Node):
    """One publisher per topic of the bag; publishes raw bytes at recorded timing."""

    def __init__(self, types: dict[str, str], clock: bool, depth: int) -> None:
        super().__init__(NODE_NAME)
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        self.outputs = {topic: self.create_publisher(message_class(t), topic, qos) for topic, t in types.items()}
        self.clock_publisher = None
        if clock:
            from rosgraph_msgs.msg import Clock

            self.clock_publisher = self.create_publisher(Clock, "/clock", 10)
            self._clock_class = Clock

    def wait_for(self, wanted: list[tuple[str, int]], timeout: float) -> bool:
        """True once every topic has its count of subscribers; False after `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all(self.count_subscribers(topic) >= n for topic, n in wanted):
                return True
            time.sleep(0.05)
        return False

    def publish_clock(self, timestamp_ns: int) -> None:
        msg = self._clock_class()
        msg.clock.sec, msg.clock.nanosec = nanoseconds_to_stamp(timestamp_ns)
        self.clock_publisher.publish(msg)

    def flush(self, timeout: float = 5.0) -> None:
        """Wait until reliable subscribers have acknowledged everything published."""
        for publisher in self.outputs.values():
            publisher.wait_for_all_acked(rclpy.duration.Duration(seconds=timeout))


def run(args: argparse.Namespace) -> int:
    try:
        types = topic_types(args.in_bag)
        topics = args.topics or sorted(types)
        missing = [t for t in topics if t not in types]
        if missing:
            raise BagError(f"bag {args.in_bag!r}: no topic(s) {missing}; the bag has: {', '.join(sorted(types))}")
        rclpy.init()
        player = Player({t: types[t] for t in topics}, args.clock, args.depth)
    except (BagError, ValueError) as exc:
        print(f"play: {exc}", file=sys.stderr)
        return 2
    try:
        if args.wait_for and not player.wait_for(args.wait_for, args.wait_timeout):
            counts = {t: player.count_subscribers(t) for t, _ in args.wait_for}
            print(f"play: subscribers not there after {args.wait_timeout} s: {counts}", file=sys.stderr)
            return 1
        count = 0
        start_wall, start_bag = None, None
        for raw in iter_raw(args.in_bag, topics):
            if start_wall is None:
                start_wall, start_bag = time.monotonic(), raw.timestamp
            delay = start_wall + nanoseconds_to_seconds(raw.timestamp - start_bag) / args.rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            if player.clock_publisher is not None:
                player.publish_clock(raw.timestamp)
            player.outputs[raw.topic].publish(raw.data)
            count += 1
        player.flush()
        print(f"play: {count} messages on {len(topics)} topic(s) from {args.in_bag}")
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        player.destroy_node()
        rclpy.try_shutdown()
