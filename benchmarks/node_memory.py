"""kf_estimator's resident memory over 10 minutes of 1 kHz input (issue 9, goal 4).

    python benchmarks/node_memory.py [--minutes 10] [--mode batista] [--domain-id 108]

On loopback, in a ROS domain of its own: the installed kf_estimator (reliable input, deep queue),
a feeder (`node_peers.py feeder`) publishing sensor_msgs/Imu at 1 kHz, and this process
subscribed to all four outputs (so the node's publishers have a reader, as in flight). The node's
VmRSS (/proc/PID/status) is sampled every 10 s; the result is RSS at the end minus RSS after the
first minute (target: within 5 MB), and every message must have come out (no loss).
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import tempfile
import time
from pathlib import Path

from node_throughput import HERE, Proc

RATE = 1000.0
SAMPLE_PERIOD = 10.0  # s


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


class Counter:
    """Raw subscriptions to the node's outputs, counting messages per topic."""

    def __init__(self, topics: dict[str, type]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        rclpy.init()
        self.node = rclpy.create_node("bench_counter")
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50_000, reliability=ReliabilityPolicy.RELIABLE)
        self.counts = dict.fromkeys(topics, 0)
        self.subscriptions = {
            topic: self.node.create_subscription(msg_type, topic, self._counter(topic), qos, raw=True)
            for topic, msg_type in topics.items()
        }
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def _counter(self, topic: str):
        def on_message(_: bytes) -> None:
            self.counts[topic] += 1
            sub = self.subscriptions[topic]
            with sub.handle:  # drain: one executor wake-up for what is queued
                while sub.handle.take_message(sub.msg_type, True) is not None:
                    self.counts[topic] += 1

        return on_message

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--domain-id", default="108")
    parser.add_argument("--feeder", default="feeder", help="node_peers.py command that feeds (soak: faulty-feeder)")
    args = parser.parse_args()
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=args.domain_id)
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="node_memory_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    print("command: python " + shlex.join(sys.argv), flush=True)

    from uav_attitude_est.nodes.kf_handler import OUTPUT_TOPICS

    kf = str(Path(sys.executable).parent / "kf_estimator")
    node = Proc([kf, "--ros-args", "-p", f"mode:={args.mode}", "-p", "reliability:=reliable", "-p", "qos_depth:=50000"])
    feeder = None
    try:
        node.wait_for("filter ready")
        counter = Counter({"/" + topic: msg_type for topic, msg_type in OUTPUT_TOPICS.items()})
        count = int(args.minutes * 60 * RATE)
        feeder = Proc(
            [sys.executable, str(HERE / "node_peers.py"), args.feeder, "/imu/data_raw", str(RATE), str(count)]
        )
        start = time.monotonic()
        samples: list[tuple[float, float]] = []
        while feeder.popen.poll() is None:
            counter.spin(SAMPLE_PERIOD - (time.monotonic() - start) % SAMPLE_PERIOD)
            elapsed = time.monotonic() - start
            samples.append((elapsed, rss_mb(node.popen.pid)))
            print(
                f"{elapsed:7.1f} s  RSS {samples[-1][1]:8.2f} MB  outputs {counter.counts['/attitude_est']}", flush=True
            )
        counter.spin(3.0)
        print(" ".join(feeder.lines))
        first_minute = next(rss for t, rss in samples if t >= 60.0)
        end = samples[-1][1]
        print(f"sent {count}, received per output topic: {counter.counts}")
        print(
            f"kf_estimator ({args.mode}) RSS after the first minute {first_minute:.2f} MB, at the end "
            f"({samples[-1][0] / 60:.1f} min) {end:.2f} MB: growth {end - first_minute:+.2f} MB (target within 5 MB)"
        )
    finally:
        if feeder is not None:
            feeder.stop()
        node.stop()
        print("\n".join(line for line in node.lines if "WARN" in line or "ERROR" in line)[-3000:])


if __name__ == "__main__":
    main()
