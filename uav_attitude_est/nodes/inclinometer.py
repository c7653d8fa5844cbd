"""inclinometer: roll and pitch from the accelerometer alone (seed eqs. 1-2), after bias calibration.

Subscribes `imu/data_raw` (sensor_msgs/Imu); publishes `~/roll_pitch` (Vector3Stamped: x = roll,
y = pitch, z = 0, rad; the input's frame_id) and `~/tilt` (QuaternionStamped, IMU to z-up world,
zero yaw; header frame_id the `frame_id` parameter), both with the input's stamp. Parameters:
`imu_frame`, `accel_bias` (the characterizer's file gives both), `frame_id`, input QoS. Angles
come from atan2 of the calibrated accelerometer, which does not depend on the gravity magnitude,
so `gravity` is not a parameter here.
Its status (input rate, jitter, refused samples) goes to /diagnostics once a second.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from geometry_msgs.msg import Quaternion, QuaternionStamped, Vector3, Vector3Stamped
from rclpy.node import Node
from sensor_msgs.msg import Imu

from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.params import CommonParams
from uav_attitude_est.core.rotations import tilt_quaternion
from uav_attitude_est.core.stamps import stamp_to_seconds
from uav_attitude_est.data.topics import IMU_INPUT, INCLINOMETER_ROLL_PITCH, INCLINOMETER_TILT
from uav_attitude_est.nodes.diagnostics import InputMonitor, Status, inclinometer_status
from uav_attitude_est.nodes.ros_params import configure
from uav_attitude_est.nodes.runtime import DiagnosticsPublisher, InputWatch, input_qos, run_node
from uav_attitude_est.nodes.specs import check_all, common_params, filter_specs, frame_id_spec, reliability_specs

NAME = "inclinometer"
SPECS = [*filter_specs(("imu_frame", "accel_bias")), frame_id_spec("~/tilt"), *reliability_specs()]


@dataclass(frozen=True)
class InclinometerConfig:
    """Calibration (imu_frame, accel_bias) and the tilt topic's frame_id, checked."""

    calibration: CommonParams
    frame_id: str


def inclinometer_config(values: dict[str, Any]) -> InclinometerConfig:
    """The checked configuration from parameter values; ValueError naming the parameter otherwise."""
    checked = check_all(SPECS, values)
    return InclinometerConfig(common_params({k: checked[k] for k in ("imu_frame", "accel_bias")}), checked["frame_id"])


class Inclinometer(Node):
    """Publishes the accelerometer's roll, pitch and tilt quaternion for every Imu message."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        self.config, values = configure(self, SPECS, inclinometer_config, self._set_config)
        self.roll_pitch_publisher = self.create_publisher(Vector3Stamped, INCLINOMETER_ROLL_PITCH, 10)
        self.tilt_publisher = self.create_publisher(QuaternionStamped, INCLINOMETER_TILT, 10)
        qos = input_qos(values["reliability"], values["qos_depth"])
        self.input = InputMonitor(time.monotonic())
        self.refused = 0  # samples with a non-finite acceleration
        self._reported_refused = 0
        self._hardware_id = ""
        self._subscription = self.create_subscription(Imu, IMU_INPUT, self._on_imu, qos)
        DiagnosticsPublisher(self, self._diagnostics)
        InputWatch(self, self._subscription, self.input, values["reliability"] == "reliable")
        c = self.config.calibration
        self.get_logger().info(f"ready: imu_frame {c.imu_frame!r}, accel_bias {c.accel_bias} m/s^2")

    def _set_config(self, config: InclinometerConfig) -> None:
        self.config = config
        c = config.calibration
        self.get_logger().info(f"now imu_frame {c.imu_frame!r}, accel_bias {c.accel_bias} m/s^2")

    def _diagnostics(self, now: float) -> Status:
        topic = self._subscription.topic_name
        figures = self.input.take(now)
        status = inclinometer_status(
            self.get_name(), topic, self._hardware_id, figures, self._reported_refused, self.refused
        )
        self._reported_refused = self.refused
        return status

    def _on_imu(self, msg: Imu) -> None:
        stamp = msg.header.stamp
        self.input.add(time.monotonic(), stamp_to_seconds(stamp.sec, stamp.nanosec))
        self._hardware_id = msg.header.frame_id
        a = msg.linear_acceleration
        calibration = self.config.calibration
        accel = np.array([a.x, a.y, a.z]) - np.asarray(calibration.accel_bias)
        if not np.all(np.isfinite(accel)):
            self.refused += 1
            self.get_logger().warning("IMU sample with a non-finite acceleration ignored", throttle_duration_sec=5.0)
            return
        frame = calibration.imu_frame
        roll, pitch = roll_pitch_from_accel(accel, frame)
        q = tilt_quaternion(roll, pitch, frame)
        self.roll_pitch_publisher.publish(
            Vector3Stamped(header=msg.header, vector=Vector3(x=float(roll), y=float(pitch), z=0.0))
        )
        quaternion = Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))
        tilt = QuaternionStamped(quaternion=quaternion)
        tilt.header.stamp, tilt.header.frame_id = msg.header.stamp, self.config.frame_id
        self.tilt_publisher.publish(tilt)


def main(args: list[str] | None = None) -> int:
    """`ros2 run uav_attitude_est inclinometer [--ros-args ...]`."""
    return run_node(Inclinometer, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
