"""imu_characterizer: IMU statistics over a time window (seed section 1), saved as a params file.

Subscribes `imu/data_raw` (sensor_msgs/Imu) and accumulates accelerometer, gyro and inclinometer
means and covariances over `window_start <= t <= window_end` (header stamps; relative to the
first message, or absolute stamps, by `window_reference`). Services `~/reset` and `~/save`
(std_srvs/Trigger); `~/save` and shutdown write `output_file`, a params file for kf_estimator
and inclinometer (characterization.py), and log the summary.
Its status (window progress, input) goes to /diagnostics once a second.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from typing import Any

from rclpy.node import Node
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from uav_attitude_est.core.params import Rule
from uav_attitude_est.core.stamps import stamp_to_seconds
from uav_attitude_est.core.stats import ImuWindowStats
from uav_attitude_est.data.outputs import OutputError
from uav_attitude_est.data.topics import IMU_INPUT
from uav_attitude_est.nodes.characterization import summary, window_status, write_params_file
from uav_attitude_est.nodes.diagnostics import InputMonitor, Status, WindowFigures, characterizer_status
from uav_attitude_est.nodes.ros_params import configure
from uav_attitude_est.nodes.runtime import DiagnosticsPublisher, InputWatch, input_qos, run_node
from uav_attitude_est.nodes.specs import ParamSpec, check_all, filter_specs, reliability_specs

NAME = "imu_characterizer"
WINDOW_REFERENCES = ("first_message", "absolute")
SECONDS = Rule("s", finite=False)  # an open window: .inf
SPECS: list[ParamSpec] = [
    ParamSpec("window_start", 0.0, "start of the statistics window (inclusive)", SECONDS),
    ParamSpec("window_end", math.inf, "end of the statistics window (inclusive; .inf: no end)", SECONDS),
    ParamSpec(
        "window_reference",
        "first_message",
        "window times are relative to the first message's stamp, or absolute header stamps",
        Rule(choices=WINDOW_REFERENCES),
    ),
    ParamSpec("output_file", "imu_characterization.yaml", "params file written by ~/save and at shutdown"),
    *filter_specs(("imu_frame", "gravity")),
    *reliability_specs(),
]


@dataclass(frozen=True)
class CharacterizerConfig:
    """Window and output settings, checked."""

    window_start: float
    window_end: float
    window_reference: str
    output_file: str
    imu_frame: str
    gravity: float


def characterizer_config(values: dict[str, Any]) -> CharacterizerConfig:
    """The checked configuration; ValueError naming the parameter otherwise."""
    c = check_all(SPECS, values)
    if not c["window_start"] <= c["window_end"]:
        raise ValueError(
            f"parameter 'window_end' = {c['window_end']!r}: must be >= window_start ({c['window_start']!r}) [s]"
        )
    return CharacterizerConfig(*(c[f] for f in CharacterizerConfig.__dataclass_fields__))


class ImuCharacterizer(Node):
    """Accumulates window statistics of every Imu message; saves them on request and at shutdown."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        self.config, values = configure(self, SPECS, characterizer_config, self._set_config)
        self.stats: ImuWindowStats | None = None  # made at the first message (window reference)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_service(Trigger, "~/save", self._on_save)
        qos = input_qos(values["reliability"], values["qos_depth"])
        self.input = InputMonitor(time.monotonic())
        self._hardware_id = ""
        self._subscription = self.create_subscription(Imu, IMU_INPUT, self._on_imu, qos)
        DiagnosticsPublisher(self, self._diagnostics)
        InputWatch(self, self._subscription, self.input, values["reliability"] == "reliable")
        c = self.config
        self.get_logger().info(
            f"ready: window {c.window_start} .. {c.window_end} s ({c.window_reference}), output {c.output_file}"
        )

    def _set_config(self, config: CharacterizerConfig) -> None:
        window_changed = (config.window_start, config.window_end, config.window_reference) != (
            self.config.window_start,
            self.config.window_end,
            self.config.window_reference,
        )
        self.config = config
        if window_changed:
            self.stats = None
            self.get_logger().info("window changed: statistics restarted")

    def _diagnostics(self, now: float) -> Status:
        s = self.stats
        window = WindowFigures(
            start=None if s is None else s.t_start,
            end=None if s is None else s.t_end,
            count=0 if s is None else s.accel.count,
            last_stamp=self.input.last_stamp,
        )
        topic = self._subscription.topic_name
        return characterizer_status(self.get_name(), topic, self._hardware_id, self.input.take(now), window)

    def _on_imu(self, msg: Imu) -> None:
        t = stamp_to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.input.add(time.monotonic(), t)
        self._hardware_id = msg.header.frame_id
        if self.stats is None:
            c = self.config
            origin = t if c.window_reference == "first_message" else 0.0
            self.stats = ImuWindowStats(origin + c.window_start, origin + c.window_end, imu_frame=c.imu_frame)
        w, a = msg.angular_velocity, msg.linear_acceleration
        self.stats.add(t, (w.x, w.y, w.z), (a.x, a.y, a.z))

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.stats = None
        response.success, response.message = True, "statistics cleared; the window restarts at the next message"
        self.get_logger().info(response.message)
        return response

    def save(self) -> tuple[bool, str]:
        """Write the params file and log the summary; (success, message)."""
        problem = window_status(self.stats, self.input.last_stamp)
        if problem:
            return False, f"{problem}; nothing written"
        self.get_logger().info("window statistics:\n" + summary(self.stats))
        try:
            path = write_params_file(self.config.output_file, self.stats, self.config.imu_frame, self.config.gravity)
        except (OSError, ValueError, OutputError) as exc:
            return False, f"cannot write {self.config.output_file}: {exc}"
        return True, f"{self.stats.accel.count} samples; wrote {path}"

    def _on_save(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self.save()
        self.get_logger().info(response.message)
        return response

    def destroy_node(self) -> None:
        """Save what was accumulated, then destroy the node."""
        success, message = self.save()
        (self.get_logger().info if success else self.get_logger().warning)(f"at shutdown: {message}")
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """`ros2 run uav_attitude_est imu_characterizer [--ros-args ...]`."""
    return run_node(ImuCharacterizer, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
