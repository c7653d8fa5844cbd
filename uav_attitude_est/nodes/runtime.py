"""What every node's `main()` shares: init, construct, spin, shutdown; and the input QoS."""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from uav_attitude_est.nodes.ros_params import StartupError


def input_qos(reliability: str, depth: int) -> QoSProfile:
    """Sensor-data QoS (keep last, volatile) with the reliability asked for."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if reliability == "best_effort" else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> int:
    """rclpy.init, build the node, spin until shutdown (Ctrl-C, SIGTERM); 1 if the node cannot start."""
    rclpy.init(args=args)
    try:
        try:
            node = make_node()
        except StartupError as exc:
            print(f"[{name}] cannot start: {exc}", file=sys.stderr, flush=True)
            return 1
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
        return 0
    finally:
        rclpy.try_shutdown()
