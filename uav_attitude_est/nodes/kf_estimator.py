"""kf_estimator: roll/pitch Kalman filter node (scalar, augmented or Batista), a thin adapter of KfHandler.

Subscribes `imu/data_raw` (sensor_msgs/Imu); publishes `attitude_est`, `gyro_bias`, `imu/data`
and `roll_pitch` (kf_handler.OUTPUT_TOPICS). Parameters: kf_handler.SPECS. Noise parameters and
the mode change at run time (a mode change starts a new filter); QoS parameters are read once.

    ros2 run uav_attitude_est kf_estimator --ros-args -p mode:=batista
"""

from __future__ import annotations

import sys
from typing import Any

from rclpy.node import Node
from sensor_msgs.msg import Imu

from uav_attitude_est.core.api import warm_up
from uav_attitude_est.nodes.kf_handler import INPUT_TOPIC, OUTPUT_TOPICS, SPECS, KfConfig, KfHandler, kf_config
from uav_attitude_est.nodes.ros_params import configure
from uav_attitude_est.nodes.runtime import input_qos, run_node

NAME = "kf_estimator"
OUTPUT_QOS_DEPTH = 10


class KfEstimator(Node):
    """Feeds every Imu message to KfHandler and publishes what it returns."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        config, _ = configure(self, SPECS, kf_config, self._reconfigure)
        warm_up(config.mode)
        self.handler = KfHandler(config)
        self._outputs = {
            topic: self.create_publisher(msg_type, topic, OUTPUT_QOS_DEPTH) for topic, msg_type in OUTPUT_TOPICS.items()
        }
        self.create_subscription(Imu, INPUT_TOPIC, self._on_imu, input_qos(config.reliability, config.qos_depth))
        self.get_logger().info(f"ready, mode {config.mode!r}: {config.params[config.mode]}")

    def _reconfigure(self, config: KfConfig) -> None:
        if self.handler.reconfigure(config):
            self.get_logger().info(f"mode changed to {config.mode!r}: new filter, {config.params[config.mode]}")
        else:
            self.get_logger().info(f"parameters of {config.mode!r} now {config.params[config.mode]}")

    def _on_imu(self, msg: Imu) -> None:
        refused, restarts = self.handler.refused, self.handler.restarts
        outputs = self.handler.handle(msg)
        if self.handler.restarts != restarts:
            self.get_logger().warning(self.handler.last_restart)
        if self.handler.refused != refused:
            self.get_logger().warning(
                f"{self.handler.refused} IMU sample(s) refused so far; last: {self.handler.last_error}",
                throttle_duration_sec=5.0,
            )
        if outputs is None:
            return
        for topic, message in outputs.by_topic().items():
            self._outputs[topic].publish(message)


def main(args: list[str] | None = None) -> int:
    """`ros2 run uav_attitude_est kf_estimator [--ros-args ...]`."""
    return run_node(KfEstimator, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
