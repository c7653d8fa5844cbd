"""kf_estimator's start-up backlog: are the estimates of the samples queued while the filter loads all delivered?

    python benchmarks/startup_backlog.py [--hold 20] [--rate 1000] [--after 5] [--domain-id 122]
                                         [--reader-depth 1000] [--all-topics] [--output-depth N]
    python benchmarks/startup_backlog.py --direct 20000 [--output-depth 1000]   # the reader alone

What a bag played into a node that is still compiling meets (`ros2 bag play` right after `ros2 run`):
kf_estimator starts in its own process with its warm-up (`api.warm_up`) held `--hold` s, as a long
first-start compile would; a feeder process (`node_peers.py feeder-on-request`, reliable, deep
queue) publishes Imu at `--rate` Hz from the moment it matches, for hold + `--after` s. The samples
that arrive meanwhile are queued by the node and processed when it is ready, then the live ones.
This process is the reader: an rclpy subscription (reliable, keep last `--reader-depth`, raw bytes)
to attitude_est, or to all four output topics with `--all-topics`, as a recorder has; `--reader
plain` takes one message per `spin_once` (about 2000 messages/s alone on a loaded 2-core machine,
`--direct`), `--reader batched` every message waiting at each wake-up, as kf_estimator takes its
input. `--source DIR` runs the node from another source tree (its numba cache of its own).

Printed: samples sent; estimates received per topic; lost (sent minus received on attitude_est) and
out of order (a stamp not after the previous one); the node's own account from its log ("filter
ready ... processing the N sample(s) queued") and from its last /diagnostics status (start-up
counters and backlog); received per second after the start.

`--output-depth` sets the node's OUTPUT_QOS_DEPTH (its publishers' keep-last depth) and
`--backlog-speedup` (`--drain-factor`) its `backlog_speedup` parameter (the backlog's pace), to
study the mechanism. `--direct N` measures the reader alone: a writer process publishes N pre-serialized
QuaternionStamped on attitude_est at once with keep-last depth `--output-depth` (1000 when not
given), as the node drained its queue; the reader counts what arrives.

ROS network rule: loopback only, ROS_DOMAIN_ID `--domain-id`, logs in a temporary folder.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
TOPICS = ("/attitude_est", "/gyro_bias", "/imu/data", "/roll_pitch")
# s without a new estimate after the feeder ended: the run is over. Longer than Fast DDS's heartbeat
# period (3 s), after which a reliable writer resends what a reader reported missing.
QUIET = 5.0

# the node under test: kf_estimator with its warm-up held HOLD s (and its output depth maybe changed)
NODE = """
import sys, time
import uav_attitude_est.core.api as api
from uav_attitude_est.nodes import kf_estimator
real_warm_up = api.warm_up
api.warm_up = lambda mode: (time.sleep({hold}), real_warm_up(mode))
if {depth} > 0:
    kf_estimator.OUTPUT_QOS_DEPTH = {depth}
sys.exit(kf_estimator.main(sys.argv))
"""

# --direct: N pre-serialized QuaternionStamped published at once on attitude_est, keep last DEPTH
DIRECT_WRITER = """
import struct, sys, time
import rclpy
from geometry_msgs.msg import QuaternionStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
count, depth = int(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = rclpy.create_node("direct_writer")
publisher = node.create_publisher(
    QuaternionStamped, "/attitude_est", QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
)
while publisher.get_subscription_count() < 1:
    time.sleep(0.01)
time.sleep(0.5)
template = serialize_message(QuaternionStamped())
start = time.perf_counter()
for k in range(count):
    publisher.publish(template[:4] + struct.pack("<iI", 1000 + k // 1000, (k % 1000) * 1000000) + template[12:])
print(f"direct writer: {count} published in {time.perf_counter() - start:.3f} s", flush=True)
try:
    time.sleep(60.0)  # the writer stays while the reader takes (stopped by SIGINT)
except KeyboardInterrupt:
    pass
"""


class Proc:
    """A subprocess whose output lines are collected."""

    def __init__(
        self, argv: list[str], stdin: bool = False, env: dict[str, str] | None = None, cwd: Path | None = None
    ) -> None:
        self.popen = subprocess.Popen(
            argv,
            env=env,
            cwd=cwd,
            stdin=subprocess.PIPE if stdin else subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.append(line.rstrip())

    def has(self, text: str) -> bool:
        return any(text in line for line in self.lines)

    def stop(self) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGINT)
            try:
                self.popen.wait(10.0)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()


def reader(topics: tuple[str, ...], depth: int, batched: bool = False):
    """A node taking `topics` (raw, reliable, keep last `depth`) and /diagnostics; its records.
    `batched`: each wake-up takes every message already there (as kf_estimator takes its input),
    not one per `spin_once`."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    types = {"/attitude_est": QuaternionStamped, "/gyro_bias": Vector3Stamped, "/imu/data": Imu}
    rclpy.init()
    node = rclpy.create_node("backlog_reader")
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    stamps: dict[str, list[bytes]] = {t: [] for t in topics}
    arrivals: list[float] = []  # perf_counter of each attitude_est
    diagnostics: dict[str, str] = {}

    def on(topic: str):
        received = stamps[topic]
        if topic == "/attitude_est":
            return lambda data: (received.append(data[4:12]), arrivals.append(time.perf_counter()))
        return lambda data: received.append(data[4:12])

    subscriptions = {}
    for topic in topics:
        msg_type, callback = types.get(topic, Vector3Stamped), on(topic)
        if batched:  # the subscription is looked up when called: it exists by then
            callback = batch_taker(subscriptions, topic, msg_type, callback)
        subscriptions[topic] = node.create_subscription(msg_type, topic, callback, qos, raw=True)

    def on_diagnostics(msg) -> None:
        for status in msg.status:
            if "kf_estimator" in status.name:
                diagnostics.clear()
                diagnostics.update({kv.key: kv.value for kv in status.values})

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    return node, executor, stamps, arrivals, diagnostics


def batch_taker(subscriptions: dict, topic: str, msg_type: type, callback):
    """A raw callback that, after its message, takes those already waiting on `subscriptions[topic]`."""

    def take(data: bytes) -> None:
        callback(data)
        handle = subscriptions[topic].handle
        with handle:  # as rclpy's executor takes a message
            while (taken := handle.take_message(msg_type, True)) is not None:
                callback(taken[0])

    return take


def out_of_order(stamps: list[bytes]) -> int:
    """Stamps (sec, nanosec little-endian) not after the one before."""
    import struct

    seconds = [struct.unpack("<iI", s) for s in stamps]
    return sum(b <= a for a, b in zip(seconds, seconds[1:], strict=False))


def spin_until_quiet(executor, arrivals: list[float], done, timeout: float) -> None:
    """Spin until `done()` and then QUIET s without a new estimate (or `timeout` s in all)."""
    deadline = time.monotonic() + timeout
    last, quiet_since = len(arrivals), time.monotonic()
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if len(arrivals) != last:
            last, quiet_since = len(arrivals), time.monotonic()
        elif done() and time.monotonic() - quiet_since > QUIET:
            return


def per_second(arrivals: list[float], start: float) -> str:
    counts = Counter(int(t - start) for t in arrivals)
    return " ".join(f"{s}:{n}" for s, n in sorted(counts.items()))


def run_direct(args: argparse.Namespace) -> None:
    depth = args.output_depth or 1000
    node, executor, stamps, arrivals, _ = reader(("/attitude_est",), args.reader_depth, args.reader == "batched")
    writer = Proc([sys.executable, "-c", DIRECT_WRITER, str(args.direct), str(depth)])
    try:
        spin_until_quiet(executor, arrivals, lambda: writer.has("published"), 60.0)
    finally:
        writer.stop()
    got = stamps["/attitude_est"]
    print("\n".join(writer.lines))
    print(
        f"direct: {args.direct} published at once, writer depth {depth}, reader depth {args.reader_depth}: "
        f"received {len(got)}, lost {args.direct - len(got)}, out of order {out_of_order(got)}"
    )
    if arrivals:
        print(
            f"received in {arrivals[-1] - arrivals[0]:.3f} s ({len(got) / max(arrivals[-1] - arrivals[0], 1e-9):.0f}/s)"
        )
    node.destroy_node()


def run_node(args: argparse.Namespace) -> None:
    topics = TOPICS if args.all_topics else TOPICS[:1]
    node, executor, stamps, arrivals, diagnostics = reader(topics, args.reader_depth, args.reader == "batched")
    start = time.perf_counter()
    snippet = NODE.format(hold=args.hold, depth=args.output_depth or 0)
    argv = [sys.executable, "-c", snippet, "--ros-args", "-p", "reliability:=reliable", "-p", "qos_depth:=50000"]
    if args.drain_factor:
        argv += ["-p", f"backlog_speedup:={float(args.drain_factor)!r}"]
    # from --source: its folder first on sys.path (`python -c` puts the working folder there)
    env = dict(os.environ, RCUTILS_LOGGING_BUFFERED_STREAM="0", PYTHONUNBUFFERED="1")  # its log lines as they come
    if args.source:
        # numba's cache index records its source file's stamp: two trees sharing one cache folder
        # evict each other's entries, so the other tree gets a folder of its own, warmed first
        cache = Path(tempfile.gettempdir()) / (
            "startup_backlog_numba_" + hashlib.sha256(str(args.source.resolve()).encode()).hexdigest()[:12]
        )
        env.update(PYTHONPATH=str(args.source), NUMBA_CACHE_DIR=str(cache))
        warm = "from uav_attitude_est.core import api; api.warm_up_in_child('batista')"
        subprocess.run([sys.executable, "-c", warm], env=env, cwd=args.source, check=True)
    kf = Proc(argv, env=env, cwd=args.source)
    feeder = Proc([sys.executable, str(HERE / "node_peers.py"), "feeder-on-request", "/imu/data_raw"], stdin=True)
    try:  # the node and the feeder never outlive this process (they would publish into the next run)
        deadline = time.monotonic() + 60.0
        while not feeder.has("feeder ready"):
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() > deadline or feeder.popen.poll() is not None:
                sys.exit("the feeder did not start:\n" + "\n".join(feeder.lines + kf.lines))
        fed_at = time.perf_counter() - start
        count = round(args.rate * (args.hold + args.after))  # the hold began before: `after` s live at least
        feeder.popen.stdin.write(f"{args.rate} {count}\n")
        feeder.popen.stdin.flush()
        over = lambda: feeder.has("sent") and (kf.has("filter ready") or kf.popen.poll() is not None)  # noqa: E731
        spin_until_quiet(executor, arrivals, over, args.hold + args.after + 120.0)
        last_diagnostics = dict(diagnostics)
        feeder.popen.stdin.close()
    finally:
        feeder.stop()
        kf.stop()
    got = stamps["/attitude_est"]
    ready = [line for line in kf.lines if "filter ready" in line or "backlog" in line]
    print(
        f"held {args.hold:g} s, {args.rate:g} Hz from {fed_at:.1f} s after the node's start, "
        f"output depth {args.output_depth or 'default'}, drain factor {args.drain_factor or 'default'}, "
        f"reader {args.reader}, depth {args.reader_depth}" + (f", node from {args.source}" if args.source else "")
    )
    print(f"sent {count}; estimates received " + ", ".join(f"{t} {len(stamps[t])}" for t in topics))
    print(f"lost {count - len(got)}, out of order {out_of_order(got)}")
    print("node log: " + ("\n          ".join(ready) if ready else "(no 'filter ready' line)"))
    wanted = ("queued", "dropped", "lost", "delivered", "backlog")
    print(
        "node /diagnostics: "
        + ", ".join(f"{k} {v}" for k, v in last_diagnostics.items() if any(w in k for w in wanted))
    )
    print("attitude_est received per second from the start: " + per_second(arrivals, start))
    if count != len(got):
        print("the node's last lines:\n" + "\n".join(kf.lines[-12:]))
    node.destroy_node()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hold", type=float, default=20.0, help="s the node's warm-up is held (default 20)")
    parser.add_argument("--rate", type=float, default=1000.0, help="Imu rate, Hz (default 1000)")
    parser.add_argument("--after", type=float, default=5.0, help="s of input after the hold (default 5)")
    parser.add_argument("--domain-id", default="122")
    parser.add_argument("--reader-depth", type=int, default=1000, help="the reader's keep-last depth (default 1000)")
    parser.add_argument("--all-topics", action="store_true", help="read the four output topics, as a recorder")
    parser.add_argument("--output-depth", type=int, help="the node's OUTPUT_QOS_DEPTH (default: the node's)")
    parser.add_argument(
        "--backlog-speedup",
        "--drain-factor",
        dest="drain_factor",
        metavar="FACTOR",
        type=float,
        help="the node's backlog_speedup parameter (session 7: DRAIN_FACTOR; default: the node's)",
    )
    parser.add_argument(
        "--reader", choices=("plain", "batched"), default="plain", help="one message per spin_once, or all waiting"
    )
    parser.add_argument("--source", type=Path, help="the source tree to run the node from (default: this one)")
    parser.add_argument("--direct", type=int, metavar="N", help="the reader alone: N messages published at once")
    args = parser.parse_args()
    os.environ.update(
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        ROS_DOMAIN_ID=args.domain_id,
        ROS_LOG_DIR=tempfile.mkdtemp(prefix="startup_backlog_log_"),
    )
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    if args.direct:
        run_direct(args)
    else:
        run_node(args)


if __name__ == "__main__":
    main()
