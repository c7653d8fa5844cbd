"""kf_estimator's throughput and latency beside two trivial rclpy relays, in one run (issue 9, goal 2).

    python benchmarks/node_throughput.py [--modes scalar augmented batista] [--duration 3] [--domain-id 106]

On loopback, in a ROS domain of its own: every node under test runs in its own process and
namespace (kf_estimator in each mode, `node_peers.py object-relay`, `node_peers.py raw-relay`);
for each trial a feeder process publishes sensor_msgs/Imu (reliable, deep queue) stamped with the
time it sends them, and this process receives `attitude_est` (raw, so it stays faster than the
nodes it measures) and takes latency = time received - stamp (feeder to receiver, through the node).

- Highest rate kept up with: the rates are tried in rounds, every node at one rate before the next
  rate (the machine's load is shared alike); a node keeps up when every message arrives and the
  median latency of the messages sent in the last 0.5 s is under 20 ms (a backlog growing at a
  rate 5% too high reaches 150 ms in 3 s). A node that fails a rate twice in a row is not tried higher.
- Latency at 1 kHz: p50 and p99 over `--latency-seconds` of 1 kHz input per node, fed in rounds of
  2 s, every node in turn in each round (a moment of load on the machine falls on all alike).
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RATES = (500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 5000, 6000, 8000)
BACKLOG_LIMIT_MS = 20.0
TAIL_SECONDS = 0.5


class Proc:
    """A subprocess whose output lines are collected."""

    def __init__(self, argv: list[str]) -> None:
        self.popen = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.append(line.rstrip())

    def wait_for(self, text: str, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while not any(text in line for line in self.lines):
            if self.popen.poll() is not None or time.monotonic() > deadline:
                sys.exit("a node under test did not start:\n" + "\n".join(self.lines))
            time.sleep(0.05)

    def stop(self) -> None:
        if self.popen.poll() is None:
            self.popen.terminate()
            self.popen.wait(10)


READY = {"object_relay": "relay ready", "raw_relay": "relay ready"}  # kf_estimator: "filter ready"


def targets(modes: list[str]) -> dict[str, list[str]]:
    """Name (also its namespace) -> command of each node under test."""
    kf = [str(Path(sys.executable).parent / "kf_estimator"), "--ros-args"]
    reliable = ["-p", "reliability:=reliable", "-p", "qos_depth:=50000"]
    out = {f"kf_{m}": [*kf, "-r", f"__ns:=/kf_{m}", "-p", f"mode:={m}", *reliable] for m in modes}
    peers = [sys.executable, str(HERE / "node_peers.py")]
    out["object_relay"] = [*peers, "object-relay", "--ros-args", "-r", "__ns:=/object_relay"]
    out["raw_relay"] = [*peers, "raw-relay", "--ros-args", "-r", "__ns:=/raw_relay"]
    return out


class RawProbe:
    """A node of this process with deep, reliable, raw subscriptions, spun by hand (the measuring side)."""

    def __init__(self, node_name: str) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        rclpy.init()
        self.node = rclpy.create_node(node_name)
        self.subscriptions: dict = {}
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def subscribe(self, key: str, msg_type: type, topic: str, callback) -> None:
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50_000, reliability=ReliabilityPolicy.RELIABLE)
        self.subscriptions[key] = self.node.create_subscription(msg_type, topic, callback, qos, raw=True)

    def drain(self, key: str):
        """The messages already queued behind the one being handled (one executor wake-up for many:
        this process must stay faster than the nodes it measures)."""
        sub = self.subscriptions[key]
        with sub.handle:
            while (taken := sub.handle.take_message(sub.msg_type, True)) is not None:
                yield taken[0]

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def wait_matched(self) -> None:
        """Until every subscription has matched its publisher (none of the first messages is lost)."""
        deadline = time.monotonic() + 30.0
        while not all(s.get_publisher_count() >= 1 for s in self.subscriptions.values()):
            if time.monotonic() > deadline:
                sys.exit(f"{self.node.get_name()}: the publishers of {sorted(self.subscriptions)} were not matched")
            self.spin(0.05)


class Receiver(RawProbe):
    """Raw subscriptions to every node's attitude_est; (time received, stamp) in ns per message."""

    def __init__(self, names: list[str]) -> None:
        from geometry_msgs.msg import QuaternionStamped

        super().__init__("bench_receiver")
        self.received: dict[str, list[tuple[int, bytes]]] = {name: [] for name in names}
        for name in names:
            self.subscribe(name, QuaternionStamped, f"/{name}/attitude_est", self._sink(name))

    def _sink(self, name: str):
        out = self.received[name]

        def on_message(data: bytes) -> None:
            out.append((time.time_ns(), data[4:12]))
            out.extend((time.time_ns(), taken[4:12]) for taken in self.drain(name))

        return on_message

    def settle(self, name: str, quiet: float = 0.5, timeout: float = 30.0) -> None:
        """Spin until nothing has arrived from `name` for `quiet` s (a backlog drained), then forget it."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            n = len(self.received[name])
            self.spin(quiet)
            if len(self.received[name]) == n:
                break
        self.received[name].clear()


def latencies_ms(records: list[tuple[int, bytes]]) -> tuple[np.ndarray, np.ndarray]:
    """(send stamps in s, latency in ms) of received messages."""
    recv = np.array([r for r, _ in records], dtype=np.int64)
    sec = np.array([int.from_bytes(s[:4], "little", signed=True) for _, s in records], dtype=np.int64)
    nsec = np.array([int.from_bytes(s[4:], "little") for _, s in records], dtype=np.int64)
    sent = sec * 1_000_000_000 + nsec
    return sent * 1e-9, (recv - sent) * 1e-6


LATENCY_ROUND = 2.0  # s


def trial(receiver: Receiver, name: str, rate: float, seconds: float) -> dict:
    """Feed `name` at `rate` for `seconds`; what arrived and how late."""
    receiver.settle(name)
    count, records, feeder = feed(receiver, name, rate, seconds)
    result = {"rate": rate, "sent": count, "received": len(records), "feeder": feeder}
    if not records:
        return result | {"keeps_up": False, "tail_ms": np.inf}
    sent, latency = latencies_ms(records)
    result["tail_ms"] = float(np.median(latency[sent >= sent.max() - TAIL_SECONDS]))
    result["keeps_up"] = len(records) == count and result["tail_ms"] < BACKLOG_LIMIT_MS
    return result


def latency_rounds(receiver: Receiver, names: list[str], seconds: float) -> dict[str, dict]:
    """p50, p99 latency (ms) of each node at 1 kHz, fed in interleaved rounds of LATENCY_ROUND s."""
    latencies: dict[str, list[np.ndarray]] = {name: [] for name in names}
    counts = dict.fromkeys(names, 0)
    received = dict.fromkeys(names, 0)
    for _ in range(max(1, round(seconds / LATENCY_ROUND))):
        for name in names:
            receiver.settle(name)
            count, records, _ = feed(receiver, name, 1000.0, LATENCY_ROUND)
            counts[name] += count
            received[name] += len(records)
            if records:
                latencies[name].append(latencies_ms(records)[1])
    out = {}
    for name in names:
        pooled = np.concatenate(latencies[name]) if latencies[name] else np.array([np.nan])
        out[name] = {"sent": counts[name], "received": received[name]}
        out[name] |= {"p50": float(np.percentile(pooled, 50)), "p99": float(np.percentile(pooled, 99))}
    return out


def feed(receiver: Receiver, name: str, rate: float, seconds: float) -> tuple[int, list, str]:
    """Run a feeder into `name`; (messages sent, (received, stamp) records, the feeder's report)."""
    count = int(rate * seconds)
    feeder = Proc(
        [sys.executable, str(HERE / "node_peers.py"), "feeder", f"/{name}/imu/data_raw", str(rate), str(count)]
    )
    while feeder.popen.poll() is None:
        receiver.spin(0.05)
    deadline = time.monotonic() + 5.0
    while len(receiver.received[name]) < count and time.monotonic() < deadline:
        receiver.spin(0.05)
    return count, list(receiver.received[name]), " ".join(feeder.lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", nargs="+", default=["scalar", "augmented", "batista"])
    parser.add_argument("--duration", type=float, default=3.0, help="s of input per rate trial")
    parser.add_argument("--latency-seconds", type=float, default=10.0, help="s of 1 kHz input per node")
    parser.add_argument("--rates", type=float, nargs="+", default=RATES)
    parser.add_argument("--domain-id", default="106")
    args = parser.parse_args()
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=args.domain_id)
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="node_throughput_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    print("command: python " + shlex.join(sys.argv), flush=True)

    commands = targets(args.modes)
    procs = {name: Proc(argv) for name, argv in commands.items()}
    receiver = None
    try:
        for name, proc in procs.items():
            proc.wait_for(READY.get(name, "filter ready"))
        receiver = Receiver(list(commands))
        receiver.wait_matched()

        latency = latency_rounds(receiver, list(commands), args.latency_seconds)
        for name, r in latency.items():
            print(
                f"1 kHz {name:14s} received {r['received']}/{r['sent']}  p50 {r['p50']:.2f} ms  p99 {r['p99']:.2f} ms"
            )

        best = dict.fromkeys(commands, 0.0)
        behind: set[str] = set()
        for rate in args.rates:
            for name in commands:
                if name in behind:
                    continue
                r = trial(receiver, name, rate, args.duration)
                if not r["keeps_up"]:  # once more: a shared machine has moments of load
                    r = trial(receiver, name, rate, args.duration)
                verdict = "keeps up" if r["keeps_up"] else "FALLS BEHIND"
                print(
                    f"{rate:6.0f} Hz {name:14s} received {r['received']}/{r['sent']}  "
                    f"last {TAIL_SECONDS} s median {r['tail_ms']:8.2f} ms  {verdict}   ({r['feeder']})",
                    flush=True,
                )
                if r["keeps_up"]:
                    best[name] = max(best[name], rate)
                else:
                    behind.add(name)

        raw_best, raw = best["raw_relay"], latency["raw_relay"]
        print()
        print(f"{'node':16s}{'highest Hz':>11s}{'x raw':>7s}{'p50 ms':>9s}{'x raw':>7s}{'p99 ms':>9s}{'x raw':>7s}")
        for name in commands:
            r = latency[name]
            print(
                f"{name:16s}{best[name]:11.0f}{best[name] / raw_best:7.2f}{r['p50']:9.2f}{r['p50'] / raw['p50']:7.2f}"
                f"{r['p99']:9.2f}{r['p99'] / raw['p99']:7.2f}"
            )
    finally:
        for proc in procs.values():
            proc.stop()


if __name__ == "__main__":
    main()
