"""inclinometer in process: roll/pitch and tilt from the accelerometer, FLU and FRD, bias calibration."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from ros_harness import REFERENCE_TOPIC, RELIABLE, Harness, imu_messages, write_test_bag
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion
from uav_attitude_est.data.bags import read_quaternions
from uav_attitude_est.nodes import input_watch
from uav_attitude_est.nodes.inclinometer import Inclinometer
from uav_attitude_est.nodes.ros_params import StartupError

pytestmark = pytest.mark.ros

RELIABLE_INPUT = [Parameter("reliability", value="reliable"), Parameter("qos_depth", value=10000)]


@pytest.fixture
def harness():
    h = Harness()
    h.listen("/inclinometer/roll_pitch", Vector3Stamped)
    h.listen("/inclinometer/tilt", QuaternionStamped)
    yield h
    h.close()


@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_angles_follow_the_frame(harness, tmp_path, frame):
    bag = write_test_bag(tmp_path / "bag", duration=5.0, frame=frame)
    harness.add(
        Inclinometer(
            context=harness.context, parameter_overrides=[Parameter("imu_frame", value=frame), *RELIABLE_INPUT]
        )
    )
    messages = imu_messages(bag)
    harness.publish(messages, {"/inclinometer/roll_pitch": len(messages), "/inclinometer/tilt": len(messages)})
    _, q_true = read_quaternions(bag, REFERENCE_TOPIC)
    roll_true, pitch_true = roll_pitch_from_quaternion(q_true, frame)
    rp = np.array([[m.vector.x, m.vector.y] for m in harness.received["/inclinometer/roll_pitch"]])
    np.testing.assert_allclose(rp[:, 0], roll_true, atol=1e-9)
    np.testing.assert_allclose(rp[:, 1], pitch_true, atol=1e-9)
    tilt = harness.received["/inclinometer/tilt"]
    q = np.array([[m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w] for m in tilt])
    assert np.degrees(inclination_error(q, q_true)).max() < 1e-5  # acos near 1: ~sqrt(eps) rad
    assert tilt[0].header.frame_id == "world" and tilt[0].header.stamp == messages[0].header.stamp


def test_accel_bias_is_subtracted(harness, tmp_path):
    bag = write_test_bag(tmp_path / "bag", duration=1.0)
    bias = [0.3, -0.2, 0.1]
    messages = imu_messages(bag)
    for m in messages:  # the sensor reads true + bias
        m.linear_acceleration.x += bias[0]
        m.linear_acceleration.y += bias[1]
        m.linear_acceleration.z += bias[2]
    harness.add(
        Inclinometer(
            context=harness.context, parameter_overrides=[Parameter("accel_bias", value=bias), *RELIABLE_INPUT]
        )
    )
    harness.publish(messages, {"/inclinometer/roll_pitch": len(messages)})
    _, q_true = read_quaternions(bag, REFERENCE_TOPIC)
    roll_true, _ = roll_pitch_from_quaternion(q_true, "flu")
    rp = np.array([[m.vector.x, m.vector.y] for m in harness.received["/inclinometer/roll_pitch"]])
    np.testing.assert_allclose(rp[:, 0], roll_true, atol=1e-9)


def test_bad_parameters():
    h = Harness()
    try:
        with pytest.raises(StartupError, match=r"parameter 'accel_bias' = \[0.0, 1.0\]: must be a list of 3"):
            Inclinometer(context=h.context, parameter_overrides=[Parameter("accel_bias", value=[0.0, 1.0])])
        node = Inclinometer(context=h.context)
        result = node.set_parameters([Parameter("imu_frame", value="enu")])[0]
        assert not result.successful and "'imu_frame'" in result.reason
        assert node.set_parameters([Parameter("imu_frame", value="frd")])[0].successful
        assert node.config.calibration.imu_frame == "frd"
        node.destroy_node()
    finally:
        h.close()


def test_a_silent_input_is_logged_with_why(harness, monkeypatch):
    """No sample: a warning naming the topic and what the graph shows (no publisher; publishers of another
    type; best-effort ones a reliable subscription cannot take), repeated while it lasts; the first sample
    logged. Shared by every node (runtime.InputWatch); here on the inclinometer, the quickest to start."""
    monkeypatch.setattr(input_watch, "SILENT_AFTER", 0.3)  # s: 5 in use
    monkeypatch.setattr(input_watch, "REPEAT_EVERY", 1.0)  # s: 15 in use
    topic = "/silent/imu"
    logged: list[str] = []
    harness.probe.create_subscription(Log, "/rosout", lambda m: m.name == "inclinometer" and logged.append(m.msg), 100)
    harness.add(
        Inclinometer(
            context=harness.context,
            cli_args=["--ros-args", "-r", f"imu/data_raw:={topic}"],
            parameter_overrides=RELIABLE_INPUT,
        )
    )

    def logged_line(text: str) -> bool:
        return harness.spin_until(lambda: any(text in line for line in logged), 10.0)

    assert logged_line(f"no IMU sample on {topic} yet"), logged
    assert "no publisher on it (remap the input" in logged[-1], logged
    other = Harness()  # a participant of its own: DDS takes one type per topic in a participant
    try:
        other.probe.create_publisher(String, topic, 10)
        assert logged_line("publisher(s) of std_msgs/msg/String on it, not sensor_msgs/msg/Imu"), logged
    finally:
        other.close()
    best_effort = harness.probe.create_publisher(Imu, topic, qos_profile_sensor_data)
    assert logged_line("offer best effort only and this node subscribes reliable"), logged
    best_effort.publish(Imu())  # cannot arrive
    reliable = harness.probe.create_publisher(Imu, topic, RELIABLE)
    assert harness.spin_until(lambda: reliable.get_subscription_count() >= 1, 10.0)
    reliable.publish(Imu())
    assert logged_line(f"first IMU sample on {topic}, "), logged
