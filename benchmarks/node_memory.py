"""kf_estimator's resident memory over 10 minutes of 1 kHz input (issue 9, goal 4), and the soak
with faults (issue 10).

    python benchmarks/node_memory.py [--minutes 10] [--mode batista] [--domain-id 108]
    python benchmarks/node_memory.py --faults 0.01 --domain-id 109      # the soak

On loopback, in a ROS domain of its own: the installed kf_estimator (reliable input, deep queue),
a feeder (`node_peers.py faulty-feeder`, no faults by default) publishing sensor_msgs/Imu at 1 kHz,
and this process subscribed to attitude_est and /diagnostics. The node's
VmRSS (/proc/PID/status) is sampled every 10 s; the result is RSS at the end minus RSS after the
first minute (target: within 5 MB), and every message must have come out on attitude_est.

Soak (`--faults P`): the feeder makes a sample after a sane one a fault with probability P, every
kind of `node_peers.FAULTS` alike, and reports how many of each it sent; the node's counters, read
from its /diagnostics, must equal them, and every other sample must have been published.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import tempfile
import time
from pathlib import Path

from node_peers import FAULTS
from node_throughput import HERE, Proc, RawProbe

from uav_attitude_est.core.status import SampleStatus

RATE = 1000.0
SAMPLE_PERIOD = 10.0  # s


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


# the node's /diagnostics keys each fault adds one to: refused or flagged by cause (core/status.py),
# a filter restart
REINITIALISED = f"samples flagged: {SampleStatus.REINITIALISED.cause}"
COUNTERS_OF_FAULT = {
    "nan_gyro": [f"samples refused: {SampleStatus.NOT_FINITE.cause}"],
    "inf_accel": [f"samples refused: {SampleStatus.NOT_FINITE.cause}"],
    "repeated_stamp": [f"samples refused: {SampleStatus.TIME_NOT_INCREASING.cause}"],
    "stamp_back": [f"samples refused: {SampleStatus.TIME_NOT_INCREASING.cause}"],
    "stamp_jump_back": ["filter restarts", REINITIALISED],  # the next sane sample is 2 s after it
    "absurd_gyro": [f"samples flagged: {SampleStatus.GYRO_SATURATED.cause}"],
    "zero_accel": [f"samples flagged: {SampleStatus.ACCEL_IMPLAUSIBLE.cause}"],
    "huge_accel": [f"samples flagged: {SampleStatus.ACCEL_IMPLAUSIBLE.cause}"],
    "gap": [REINITIALISED],
}
REFUSING = ("nan_gyro", "inf_accel", "repeated_stamp", "stamp_back")  # not published
assert set(COUNTERS_OF_FAULT) == set(FAULTS)


class Counter(RawProbe):
    """Raw subscriptions to the node's outputs, counting messages per topic; its last /diagnostics."""

    def __init__(self, topics: dict[str, type]) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        super().__init__("bench_counter")
        self.counts = dict.fromkeys(topics, 0)
        for topic, msg_type in topics.items():
            self.subscribe(topic, msg_type, topic, self._counter(topic))
        self.diagnostics: dict[str, str] = {}
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 10)

    def _on_diagnostics(self, msg) -> None:
        for status in msg.status:
            if "kf_estimator" in status.name:
                self.diagnostics = {kv.key: kv.value for kv in status.values}

    def _counter(self, topic: str):
        def on_message(_: bytes) -> None:
            self.counts[topic] += 1 + sum(1 for _ in self.drain(topic))

        return on_message


def soak(injected: dict[str, int], sent: int, counter: Counter) -> None:
    """The faults injected beside the node's counters, and what was published."""
    expected: dict[str, int] = {}
    for fault, n in injected.items():
        for key in COUNTERS_OF_FAULT[fault]:
            expected[key] = expected.get(key, 0) + n
    print(f"faults injected: {injected}")
    print(f"{'node counter (its /diagnostics)':100s}{'injected':>9s}{'node':>9s}")
    for key, n in expected.items():
        node = counter.diagnostics.get(key, "0")
        print(f"{key:100s}{n:9d}{node:>9s}  {'equal' if str(n) == node else 'DIFFERENT'}")
    published = sent - sum(n for fault, n in injected.items() if fault in REFUSING)
    print(f"attitude_est published {counter.counts['/attitude_est']}, expected (sent - refused) {published}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--domain-id", default="108")
    parser.add_argument("--faults", type=float, default=0.0, help="probability of a fault per sample (the soak)")
    parser.add_argument("--seed", type=int, default=0, help="of the faults")
    args = parser.parse_args()
    shortest = 1.0 + SAMPLE_PERIOD / 60  # the growth is from the RSS after the first minute: a sample after it
    if args.minutes <= shortest:
        parser.error(f"--minutes must be more than {shortest:g} (growth from the first minute's RSS)")
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=args.domain_id)
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="node_memory_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    print("command: python " + shlex.join(sys.argv), flush=True)

    from geometry_msgs.msg import QuaternionStamped

    from uav_attitude_est.data.topics import ATTITUDE

    kf = str(Path(sys.executable).parent / "kf_estimator")
    node = Proc([kf, "--ros-args", "-p", f"mode:={args.mode}", "-p", "reliability:=reliable", "-p", "qos_depth:=50000"])
    feeder = None
    try:
        node.wait_for("filter ready")
        # attitude_est only: a reader of all four falls behind on a loaded machine, and the node's
        # publishers keep the last 10 messages (OUTPUT_QOS_DEPTH) for a reader that lags
        counter = Counter({"/" + ATTITUDE: QuaternionStamped})
        counter.wait_matched()
        count = int(args.minutes * 60 * RATE)
        feeding = ["faulty-feeder", "/imu/data_raw", str(RATE), str(count), str(args.faults), str(args.seed)]
        feeder = Proc([sys.executable, str(HERE / "node_peers.py"), *feeding])
        start = time.monotonic()
        samples: list[tuple[float, float]] = []
        while feeder.popen.poll() is None:
            counter.spin(SAMPLE_PERIOD - (time.monotonic() - start) % SAMPLE_PERIOD)
            elapsed = time.monotonic() - start
            samples.append((elapsed, rss_mb(node.popen.pid)))
            print(f"{elapsed:7.1f} s  RSS {samples[-1][1]:8.2f} MB  attitude_est {counter.counts['/attitude_est']}")
        counter.spin(3.0)  # the last messages, and a /diagnostics (1 Hz) after them
        print("\n".join(feeder.lines))
        first_minute = next(rss for t, rss in samples if t >= 60.0)
        end = samples[-1][1]
        print(f"sent {count}, received per output topic: {counter.counts}")
        print(
            f"kf_estimator ({args.mode}) RSS after the first minute {first_minute:.2f} MB, at the end "
            f"({samples[-1][0] / 60:.1f} min) {end:.2f} MB: growth {end - first_minute:+.2f} MB (target within 5 MB)"
        )
        if args.faults:
            line = next(line for line in feeder.lines if line.startswith("faults injected: "))
            soak(json.loads(line.split(": ", 1)[1]), count, counter)
    finally:
        if feeder is not None:
            feeder.stop()
        node.stop()


if __name__ == "__main__":
    main()
