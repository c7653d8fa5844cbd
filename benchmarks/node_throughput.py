"""kf_estimator's throughput and latency beside two trivial rclpy relays, in one run (issue 9, goal 2).

    python benchmarks/node_throughput.py [--modes scalar augmented batista] [--rounds 20] [--duration 3]
                                         [--rates 500 1000 ...] [--domain-id 106] [--control]

On loopback, in a ROS domain of its own: every node under test runs in its own process and
namespace (kf_estimator in each mode, `node_peers.py object-relay`, `node_peers.py raw-relay`),
each fed by a feeder process of its own (`node_peers.py feeder-on-request`, started once, so no
process start and discovery precede a trial) publishing sensor_msgs/Imu (reliable, deep queue)
stamped with the time it sends them; this process receives `attitude_est` (raw, so it stays faster
than the nodes it measures) and takes latency = time received - stamp (feeder to receiver, through
the node).

- Latency at 1 kHz, in `--rounds` rounds: in each, every node in turn is fed 1 kHz for
  LATENCY_ROUND s, in the order of a Williams design (`round_orders`: over a cycle every node comes
  first, last and right after each other node equally often). Printed: each round's p99 per node;
  per node the median, quartiles and min-max over the rounds of its p50 and p99 divided by the raw
  relay's p50 and p99 *of the same round*; and the p50 and p99 pooled over all rounds (as before).
- Highest rate kept up with: the rates are tried in rounds, every node at one rate before the next
  rate (the machine's load is shared alike); a node keeps up when every message arrives and the
  median latency of the messages sent in the last 0.5 s is under 20 ms (a backlog growing at a
  rate 5% too high reaches 150 ms in 3 s). A node that fails a rate twice in a row is not tried higher.

The criterion for goal 2 ("goal 2" column): every message received, highest rate >= 0.9 times the
raw relay's, and the *median over rounds of the per-round ratio* to the raw relay <= 1.5 at p50 and
at p99. Why that statistic on a shared machine: a p99 of 2000 messages is set by its 20 worst, so
one moment of load elsewhere (another process's burst, a page cache flush) that catches one node's
2 s round decides that round's p99, and a pooled p99 over all rounds is decided by the few rounds so
caught, whichever node they fell on. A per-round ratio compares two nodes measured seconds apart,
and its median over rounds ignores up to half the rounds being disturbed, for either node alike;
but a tail the node itself causes (a periodic stall, a costlier drain of a backlog) is in most of
its rounds and moves the median. The quartiles and min-max say how far to trust it; the pooled
figures stay printed so nothing is hidden. `--control` adds a second raw relay, judged the same
way: identical nodes, so its ratios show what the benchmark itself cannot tell apart.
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
LATENCY_ROUND = 2.0  # s of 1 kHz input per node and round


class Proc:
    """A subprocess whose output lines are collected (and its stdin a pipe, `write`)."""

    def __init__(self, argv: list[str]) -> None:
        self.popen = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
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

    def write(self, line: str) -> None:
        self.popen.stdin.write(line + "\n")
        self.popen.stdin.flush()

    def stop(self) -> None:
        """End of input (a feeder on request returns), then SIGTERM (a node stops)."""
        self.popen.stdin.close()
        if self.popen.poll() is None:
            self.popen.terminate()
            self.popen.wait(10)


def targets(modes: list[str], control: bool = False) -> dict[str, list[str]]:
    """Name (also its namespace) -> command of each node under test; with `control`, a second raw
    relay (`raw_relay_control`): its ratios to the first are the benchmark's own noise."""
    kf = [str(Path(sys.executable).parent / "kf_estimator"), "--ros-args"]
    reliable = ["-p", "reliability:=reliable", "-p", "qos_depth:=50000"]
    out = {f"kf_{m}": [*kf, "-r", f"__ns:=/kf_{m}", "-p", f"mode:={m}", *reliable] for m in modes}
    peers = [sys.executable, str(HERE / "node_peers.py")]
    out["object_relay"] = [*peers, "object-relay", "--ros-args", "-r", "__ns:=/object_relay"]
    for name in ["raw_relay", "raw_relay_control"][: 1 + control]:
        out[name] = [*peers, "raw-relay", "--ros-args", "-r", f"__ns:=/{name}"]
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


def trial(receiver: Receiver, feeder: Proc, name: str, rate: float, seconds: float) -> dict:
    """Feed `name` at `rate` for `seconds`; what arrived and how late."""
    receiver.settle(name)
    count, records, report = feed(receiver, feeder, name, rate, seconds)
    result = {"rate": rate, "sent": count, "received": len(records), "feeder": report}
    if not records:
        return result | {"keeps_up": False, "tail_ms": np.inf}
    sent, latency = latencies_ms(records)
    result["tail_ms"] = float(np.median(latency[sent >= sent.max() - TAIL_SECONDS]))
    result["keeps_up"] = len(records) == count and result["tail_ms"] < BACKLOG_LIMIT_MS
    return result


def round_orders(names: list[str], rounds: int) -> list[list[str]]:
    """The order of the nodes in each latency round: the rows of a Williams design (a Latin square,
    doubled by its mirror for an odd count), repeated, so every node is fed first, last and right after
    every other node equally often over a full cycle: no node always follows one that leaves load behind."""
    n = len(names)
    first = [0] + [(k + 1) // 2 if k % 2 else n - k // 2 for k in range(1, n)]
    rows = [[(i + shift) % n for i in first] for shift in range(n)]
    if n % 2:
        rows += [row[::-1] for row in rows]
    return [[names[i] for i in rows[r % len(rows)]] for r in range(rounds)]


def latency_rounds(receiver: Receiver, feeders: dict[str, Proc], rounds: int) -> list[dict[str, dict]]:
    """Each node fed at 1 kHz for LATENCY_ROUND s in every round, in `round_orders`; per round and
    node: messages sent, received, and their latencies (ms)."""
    out = []
    for k, order in enumerate(round_orders(list(feeders), rounds)):
        out.append({})
        for name in order:
            receiver.settle(name)
            count, records, _ = feed(receiver, feeders[name], name, 1000.0, LATENCY_ROUND)
            latency = latencies_ms(records)[1] if records else np.array([np.nan])
            out[-1][name] = {"sent": count, "received": len(records), "latency": latency}
        line = "  ".join(f"{name} {percentile(out[-1][name], 99):.2f}" for name in order)
        print(f"1 kHz round {k + 1:2d}/{rounds} p99 ms, in the order fed: {line}", flush=True)
    return out


def percentile(fed: dict, q: float) -> float:
    """The q-th percentile (ms) of one node's latencies in one round."""
    return float(np.percentile(fed["latency"], q))


def latency_summary(rounds: list[dict[str, dict]], names: list[str], reference: str = "raw_relay") -> dict[str, dict]:
    """Per node: messages sent and received, the pooled p50 and p99 (ms) over every round, and the
    per-round ratios of its p50 and p99 to the `reference` node's in the same round."""
    out = {}
    for name in names:
        pooled = np.concatenate([r[name]["latency"] for r in rounds])
        ratios = {q: np.array([percentile(r[name], q) / percentile(r[reference], q) for r in rounds]) for q in (50, 99)}
        out[name] = {
            "sent": sum(r[name]["sent"] for r in rounds),
            "received": sum(r[name]["received"] for r in rounds),
            "p50": float(np.percentile(pooled, 50)),
            "p99": float(np.percentile(pooled, 99)),
            "p50_ratios": ratios[50],
            "p99_ratios": ratios[99],
        }
    return out


def spread(ratios: np.ndarray) -> str:
    """median [quartiles] (min-max) of per-round ratios."""
    q0, q1, q2, q3, q4 = np.percentile(ratios, [0, 25, 50, 75, 100])
    return f"{q2:5.2f} [{q1:4.2f}-{q3:4.2f}] ({q0:4.2f}-{q4:5.2f})"


def feed(receiver: Receiver, feeder: Proc, name: str, rate: float, seconds: float) -> tuple[int, list, str]:
    """`name`'s feeder (`node_peers.py feeder-on-request`) sends at `rate` for `seconds`;
    (messages sent, (received, stamp) records, the feeder's report)."""
    count = int(rate * seconds)
    reported = len(feeder.lines)
    feeder.write(f"{rate} {count}")
    while len(feeder.lines) == reported:
        if feeder.popen.poll() is not None:
            sys.exit(f"the feeder of {name} stopped:\n" + "\n".join(feeder.lines))
        receiver.spin(0.05)
    deadline = time.monotonic() + 5.0
    while len(receiver.received[name]) < count and time.monotonic() < deadline:
        receiver.spin(0.05)
    return count, list(receiver.received[name]), feeder.lines[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", nargs="+", default=["scalar", "augmented", "batista"])
    parser.add_argument("--duration", type=float, default=3.0, help="s of input per rate trial")
    parser.add_argument("--rounds", type=int, default=20, help=f"latency rounds ({LATENCY_ROUND:.0f} s per node each)")
    parser.add_argument("--rates", type=float, nargs="+", default=RATES)
    parser.add_argument("--domain-id", default="106")
    parser.add_argument("--control", action="store_true", help="a second raw relay, judged like the others")
    args = parser.parse_args()
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=args.domain_id)
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="node_throughput_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    print("command: python " + shlex.join(sys.argv), flush=True)

    commands = targets(args.modes, args.control)
    procs = {name: Proc(argv) for name, argv in commands.items()}
    receiver, feeders = None, {}
    try:
        for name, proc in procs.items():
            proc.wait_for("filter ready" if name.startswith("kf_") else "relay ready")
        receiver = Receiver(list(commands))
        receiver.wait_matched()
        peers = [sys.executable, str(HERE / "node_peers.py"), "feeder-on-request"]
        feeders = {name: Proc([*peers, f"/{name}/imu/data_raw"]) for name in commands}
        for feeder in feeders.values():
            feeder.wait_for("feeder ready")

        latency = latency_summary(latency_rounds(receiver, feeders, args.rounds), list(commands))
        print(f"\n{'1 kHz':16s}{'received':>14s}  per-round ratio to raw_relay: median [quartiles] (min-max)")
        for name, r in latency.items():
            print(
                f"{name:16s}{r['received']:7d}/{r['sent']:<6d}  "
                f"p50 {spread(r['p50_ratios'])}  p99 {spread(r['p99_ratios'])}"
            )
        print()

        best = dict.fromkeys(commands, 0.0)
        behind: set[str] = set()
        for rate in args.rates:
            for name in commands:
                if name in behind:
                    continue
                r = trial(receiver, feeders[name], name, rate, args.duration)
                if not r["keeps_up"]:  # once more: a shared machine has moments of load
                    r = trial(receiver, feeders[name], name, rate, args.duration)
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
        print("\n" + " " * 34 + "pooled over the rounds" + " " * 8 + "median of per-round ratios")
        print(
            f"{'node':16s}{'highest Hz':>11s}{'x raw':>7s}{'p50 ms':>9s}{'x raw':>7s}{'p99 ms':>9s}{'x raw':>7s}"
            f"{'p50 x raw':>11s}{'p99 x raw':>11s}  goal 2"
        )
        for name in commands:
            r = latency[name]
            speed = best[name] / raw_best if raw_best else np.nan  # the raw relay kept up with none of --rates
            p50, p99 = np.median(r["p50_ratios"]), np.median(r["p99_ratios"])
            met = speed >= 0.9 and p50 <= 1.5 and p99 <= 1.5 and r["received"] == r["sent"]
            judged = name.startswith("kf_") or name == "raw_relay_control"
            verdict = ("met" if met else "not met") if judged else ""
            print(
                f"{name:16s}{best[name]:11.0f}{speed:7.2f}{r['p50']:9.2f}{r['p50'] / raw['p50']:7.2f}"
                f"{r['p99']:9.2f}{r['p99'] / raw['p99']:7.2f}{p50:11.2f}{p99:11.2f}  {verdict}"
            )
    finally:
        for proc in [*feeders.values(), *procs.values()]:  # each in turn, even if one fails to stop
            try:
                proc.stop()
            except subprocess.TimeoutExpired:
                proc.popen.kill()


if __name__ == "__main__":
    main()
