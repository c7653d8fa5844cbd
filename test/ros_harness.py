"""Helpers of the ROS tests: test bags from simple physics, and an in-process pub/sub harness.

The bags hold `/imu/data_raw` from `rotating_body` (exact rates, accel = R^T [0, 0, g]) and
`/ground_truth/orientation` (IMU to world), in FLU or FRD axes.
"""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est.core.frames import attitude_in_frame, vectors_in_frame
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.bags import iter_raw, write_bag
from uav_attitude_est.data.topics import IMU_FRAME_ID, IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.sim.rotating_body import rotating_body

RELIABLE = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)


def write_test_bag(
    path: Path, rate: float = 100.0, duration: float = 20.0, frame: str = "flu", gyro_bias=(0.0, 0.0, 0.0)
) -> Path:
    """A bag of a body turning about all axes (stamps from t = 1000 s), with its ground truth."""
    rec = rotating_body(rate, duration, gyro_bias=gyro_bias)
    t = 1000.0 + rec.t
    gyro, accel = vectors_in_frame(rec.gyro, frame), vectors_in_frame(rec.accel, frame)
    imu = ImuSeries(t, gyro, accel, IMU_FRAME_ID, reference=attitude_in_frame(rec.reference, frame))
    return write_bag(path, imu={IMU_TOPIC: imu}, quaternions={REFERENCE_TOPIC: imu.reference_samples()})


def assert_parameters(node: Node, values: dict[str, Any]) -> None:
    """The node's parameters are these values (lists compared element by element)."""
    for name, value in values.items():
        got = node.get_parameter(name).value
        assert list(got) == value if isinstance(value, list) else got == value, name


def imu_messages(bag: Path) -> list[Imu]:
    """The bag's Imu messages, deserialized by rclpy from the stored bytes."""
    return [deserialize_message(m.data, Imu) for m in iter_raw(bag, [IMU_TOPIC])]


class Harness:
    """An rclpy context with the node under test and a probe node that publishes Imu and records outputs."""

    def __init__(self, args: list[str] | None = None) -> None:
        self.context = Context()
        rclpy.init(args=args, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.probe = Node("probe", context=self.context)
        self.executor.add_node(self.probe)
        self.imu_publisher = self.probe.create_publisher(Imu, IMU_TOPIC, RELIABLE)
        self.received: dict[str, list[Any]] = defaultdict(list)
        self.nodes: list[Node] = []

    def add(self, node: Node) -> Node:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def listen(self, topic: str, msg_type: type) -> None:
        self.probe.create_subscription(msg_type, topic, self.received[topic].append, RELIABLE)

    def spin_until(self, condition, timeout: float = 20.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def publish(self, messages: list[Imu], expect: dict[str, int], timeout: float = 30.0) -> None:
        """Publish the messages (after the node under test has subscribed) and wait for the outputs."""
        assert self.spin_until(lambda: self.imu_publisher.get_subscription_count() >= 1, 10.0), "nobody subscribed"
        listened = list(self.received)
        assert self.spin_until(lambda: all(self._matched(t) for t in listened), 10.0), "outputs not matched"
        for msg in messages:
            self.imu_publisher.publish(msg)
            self.executor.spin_once(timeout_sec=0.0)
        done = self.spin_until(lambda: all(len(self.received[t]) >= n for t, n in expect.items()), timeout)
        counts = {t: len(self.received[t]) for t in expect}
        assert done, f"expected {expect}, got {counts}"

    def _matched(self, topic: str) -> bool:
        """Whether the node under test's publisher of `topic` has matched the probe's subscription."""
        return any(
            p.topic_name == topic and p.get_subscription_count() >= 1 for node in self.nodes for p in node.publishers
        )

    def close(self) -> None:
        for node in self.nodes:
            self.executor.remove_node(node)
            node.destroy_node()
        self.probe.destroy_node()
        self.executor.shutdown()
        rclpy.shutdown(context=self.context)
