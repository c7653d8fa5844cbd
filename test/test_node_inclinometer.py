"""inclinometer in process: roll/pitch and tilt from the accelerometer, FLU and FRD, bias calibration."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rclpy.parameter import Parameter
from ros_harness import REFERENCE_TOPIC, Harness, imu_messages, write_test_bag

from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion
from uav_attitude_est.data.bags import read_quaternions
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
