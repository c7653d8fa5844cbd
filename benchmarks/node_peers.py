"""The processes around a node under test (run by node_throughput.py, node_callbacks.py, node_memory.py).

    python benchmarks/node_peers.py feeder-on-request TOPIC   # per stdin line "RATE COUNT": COUNT Imu at RATE Hz
    python benchmarks/node_peers.py faulty-feeder TOPIC RATE COUNT FAULT_PROBABILITY SEED   # once, with faults
    python benchmarks/node_peers.py object-relay [--ros-args -r __ns:=/NS]
    python benchmarks/node_peers.py raw-relay [--ros-args -r __ns:=/NS]
    python benchmarks/node_peers.py sink [--ros-args -r __ns:=/NS]   # takes attitude_est

The relays are what kf_estimator is compared with: the same subscription (reliable, deep queue)
and the same four publishers and spin loop (`runtime.run_node`), but no filter. `object-relay`
takes sensor_msgs/Imu objects and builds and publishes the four output messages per input from
message objects, as kf_estimator did before its outputs were serialized by hand; `raw-relay`
takes the serialized CDR (`raw=True`) and publishes pre-serialized bytes (the input's header
spliced into fixed messages, so the receiver sees the stamp): the ceiling of a Python node.
"""

from __future__ import annotations

import json
import math
import random
import struct
import sys
import time

import rclpy
from geometry_msgs.msg import Quaternion, QuaternionStamped, Vector3, Vector3Stamped
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est.data.topics import ATTITUDE, IMU_INPUT
from uav_attitude_est.nodes import cdr
from uav_attitude_est.nodes.kf_handler import OUTPUT_TOPICS
from uav_attitude_est.nodes.runtime import input_qos, run_node

QUEUE = 50_000  # reliable and deep enough for every message of a trial: nothing is overwritten
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QUEUE, reliability=ReliabilityPolicy.RELIABLE)


def imu_template() -> Imu:
    """An IMU at rest, level (FLU: +g on z), slightly noisy gyro."""
    msg = Imu()
    msg.header.frame_id = "imu_link"
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = 0.001, -0.002, 0.0005
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = 0.05, -0.03, 9.81
    return msg


# Faults of the soak (issue 10), each injected alone between sane samples, so what the node counts
# for it is known (core/status.py): a non-finite gyro or accelerometer (refused), the previous
# sample's stamp again or a stamp 0.5 ms before it (refused), a stamp 2 s back (the filter restarts
# from it; the next sane sample, 2 s after it, re-initialises it as after a gap), a gyro of 1e300
# rad/s (saturated: published, correction skipped), an all-zero accelerometer or one of 10 g
# (implausible: published, correction skipped), and a gap: every stamp from this one on 2 s later
# (over max_gap: re-initialised, published).
FAULTS = (
    "nan_gyro",
    "inf_accel",
    "repeated_stamp",
    "stamp_back",
    "stamp_jump_back",
    "absurd_gyro",
    "zero_accel",
    "huge_accel",
    "gap",
)
GAP_NS = 2_000_000_000


def _inject(data: bytearray, fault: str, body: int, ns: int, last_ns: int) -> int:
    """Apply `fault` to the message bytes; the stamp (ns) to send it with."""
    if fault == "nan_gyro":
        struct.pack_into("<d", data, body + cdr.IMU_ANGULAR_VELOCITY, math.nan)
    elif fault == "inf_accel":
        struct.pack_into("<d", data, body + cdr.IMU_LINEAR_ACCELERATION + 8, -math.inf)
    elif fault == "absurd_gyro":
        struct.pack_into("<d", data, body + cdr.IMU_ANGULAR_VELOCITY, 1e300)
    elif fault == "zero_accel":
        struct.pack_into("<ddd", data, body + cdr.IMU_LINEAR_ACCELERATION, 0.0, 0.0, 0.0)
    elif fault == "huge_accel":
        struct.pack_into("<d", data, body + cdr.IMU_LINEAR_ACCELERATION + 16, 98.1)
    elif fault == "repeated_stamp":
        return last_ns
    elif fault == "stamp_back":
        return last_ns - 500_000
    elif fault == "stamp_jump_back":
        return ns - 2_000_000_000
    return ns


def _matched_publisher(topic: str) -> tuple[Node, Publisher]:
    """A node and its reliable Imu publisher on `topic`, once a subscriber has matched."""
    rclpy.init()
    node = Node("bench_feeder")
    publisher = node.create_publisher(Imu, topic, RELIABLE)
    deadline = time.monotonic() + 20.0
    while publisher.get_subscription_count() < 1:
        if time.monotonic() > deadline:
            sys.exit(f"feeder: nobody subscribed to {topic}")
        time.sleep(0.01)
    time.sleep(0.3)  # discovery of the reverse direction (acknowledgements) settles
    return node, publisher


def _send(publisher: Publisher, rate: float, count: int, fault_probability: float = 0.0, seed: int = 0) -> str:
    """Publish `count` serialized Imu messages at `rate`, each stamped with the time it is sent;
    with `fault_probability`, a sample after a sane one is a fault (FAULTS, uniformly), counted.
    The report: how far behind schedule it ended, the faults injected."""
    sane = serialize_message(imu_template())
    body = cdr.body_start(cdr.read_header(sane)[2])
    rng = random.Random(seed)
    injected = dict.fromkeys(FAULTS, 0)
    period = 1.0 / rate
    start = time.perf_counter()
    last_ns, fault, offset = 0, None, 0
    for k in range(count):
        due = start + k * period
        wait = due - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
        data = bytearray(sane)
        fault = rng.choice(FAULTS) if fault is None and k > 10 and rng.random() < fault_probability else None
        offset += GAP_NS if fault == "gap" else 0
        ns = time.time_ns() + offset
        if fault is None:
            last_ns = ns
        else:
            injected[fault] += 1
            ns = _inject(data, fault, body, ns, last_ns)
        data[4:12] = struct.pack("<iI", ns // 1_000_000_000, ns % 1_000_000_000)
        publisher.publish(bytes(data))
    late = time.perf_counter() - (start + (count - 1) * period)
    report = f"feeder: {count} sent, {late * 1e3:.1f} ms behind schedule at the end"
    return report + ("\nfaults injected: " + json.dumps(injected) if fault_probability else "")


def feed(topic: str, rate: float, count: int, fault_probability: float = 0.0, seed: int = 0) -> None:
    """Once: `count` messages at `rate` (`_send`), then exit."""
    node, publisher = _matched_publisher(topic)
    print(_send(publisher, rate, count, fault_probability, seed), flush=True)
    time.sleep(1.0)  # keep the writer alive while the last messages are acknowledged
    node.destroy_node()
    rclpy.shutdown()


def feed_on_request(topic: str) -> None:
    """Stays up: for each line `RATE COUNT` on stdin, `COUNT` messages at `RATE` (`_send`), its
    report on stdout; until stdin closes. One matched publisher for many trials: no process start
    (an import of rclpy, a discovery) just before each."""
    node, publisher = _matched_publisher(topic)
    print("feeder ready", flush=True)
    for line in sys.stdin:
        rate, count = line.split()
        print(_send(publisher, float(rate), int(count)), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()  # rclpy's SIGTERM handler may have shut it down already


class ObjectRelay(Node):
    """Imu objects in; per input, the four output messages built from message objects."""

    def __init__(self) -> None:
        super().__init__("object_relay")
        self._publishers = [self.create_publisher(t, topic, 10) for topic, t in OUTPUT_TOPICS.items()]
        self.create_subscription(Imu, IMU_INPUT, self._on_imu, input_qos("reliable", QUEUE))
        self.get_logger().info("relay ready")

    def _on_imu(self, msg: Imu) -> None:
        quaternion = Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
        attitude = QuaternionStamped(quaternion=quaternion)
        attitude.header.stamp = msg.header.stamp
        attitude.header.frame_id = "attitude_est"
        bias = Vector3Stamped(header=msg.header, vector=Vector3(x=0.0, y=0.0, z=0.0))
        imu = Imu(
            header=msg.header,
            orientation=quaternion,
            orientation_covariance=[0.0] * 9,
            angular_velocity=msg.angular_velocity,
            angular_velocity_covariance=msg.angular_velocity_covariance,
            linear_acceleration=msg.linear_acceleration,
            linear_acceleration_covariance=msg.linear_acceleration_covariance,
        )
        roll_pitch = Vector3Stamped(header=msg.header, vector=Vector3(x=0.0, y=0.0, z=0.0))
        for publisher, message in zip(self._publishers, (attitude, bias, imu, roll_pitch), strict=True):
            publisher.publish(message)


class RawRelay(Node):
    """Serialized Imu in; per input, four pre-serialized messages with the input's stamp spliced in."""

    def __init__(self) -> None:
        super().__init__("raw_relay")
        self._publishers = [self.create_publisher(t, topic, 10) for topic, t in OUTPUT_TOPICS.items()]
        # header of 8 stamp bytes at offset 4, then the frame_id: splice the input's stamp there
        self._templates = [serialize_message(t()) for t in OUTPUT_TOPICS.values()]
        self.create_subscription(Imu, IMU_INPUT, self._on_imu, input_qos("reliable", QUEUE), raw=True)
        self.get_logger().info("relay ready")

    def _on_imu(self, data: bytes) -> None:
        stamp = data[4:12]
        for publisher, template in zip(self._publishers, self._templates, strict=True):
            publisher.publish(template[:4] + stamp + template[12:])


class Sink(Node):
    """Takes attitude_est (raw, reliable, deep), as node_throughput.py's receiver does: the matched
    reader a node under test publishes to when it is measured from inside (node_callbacks.py)."""

    def __init__(self) -> None:
        super().__init__("bench_sink")
        self.create_subscription(QuaternionStamped, ATTITUDE, lambda data: None, RELIABLE, raw=True)
        self.get_logger().info("sink ready")


def main() -> int:
    command, args = sys.argv[1], sys.argv[2:]
    if command == "feeder-on-request":
        feed_on_request(args[0])
        return 0
    if command == "faulty-feeder":
        feed(args[0], float(args[1]), int(args[2]), float(args[3]), int(args[4]))
        return 0
    relay = {"object-relay": ObjectRelay, "raw-relay": RawRelay, "sink": Sink}[command]
    return run_node(relay, relay.__name__, ["node_peers", *args])


if __name__ == "__main__":
    sys.exit(main())
