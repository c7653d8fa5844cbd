"""imu_characterizer in process: window statistics, ~/save and ~/reset, the params file it writes."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from rclpy.parameter import Parameter
from ros_harness import Harness, assert_parameters
from sensor_msgs.msg import Imu
from std_srvs.srv import Trigger

from uav_attitude_est.core.stamps import seconds_to_stamp, stamp_to_seconds
from uav_attitude_est.core.stats import ImuWindowStats, noise_parameters
from uav_attitude_est.data.params_files import load_params_file
from uav_attitude_est.nodes.imu_characterizer import ImuCharacterizer
from uav_attitude_est.nodes.inclinometer import Inclinometer
from uav_attitude_est.nodes.kf_estimator import KfEstimator

pytestmark = pytest.mark.ros

RATE = 200.0


def still_imu(n: int = 1000, t0: float = 50.0, seed: int = 4) -> list[Imu]:
    """An IMU at rest, level (FLU), with biases and white noise."""
    rng = np.random.default_rng(seed)
    gyro = rng.normal(0.0, 0.01, (n, 3)) + [0.01, -0.02, 0.005]
    accel = rng.normal(0.0, 0.05, (n, 3)) + [0.1, -0.05, 9.9]
    messages = []
    for i in range(n):
        m = Imu()
        m.header.stamp.sec, m.header.stamp.nanosec = seconds_to_stamp(t0 + i / RATE)
        m.header.frame_id = "imu_link"
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = gyro[i]
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = accel[i]
        messages.append(m)
    return messages


def _call(harness: Harness, service: str) -> Trigger.Response:
    client = harness.probe.create_client(Trigger, service)
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(Trigger.Request())
    assert harness.spin_until(future.done, 10.0)
    return future.result()


@pytest.fixture
def harness():
    h = Harness()
    yield h
    h.close()


def _characterizer(harness, output, **params):
    overrides = [Parameter("reliability", value="reliable"), Parameter("qos_depth", value=10000)]
    overrides += [Parameter("output_file", value=str(output))] + [Parameter(k, value=v) for k, v in params.items()]
    return harness.add(ImuCharacterizer(context=harness.context, parameter_overrides=overrides))


def _expected(messages, t_start, t_end):
    stats = ImuWindowStats(t_start, t_end)
    for m in messages:
        t = stamp_to_seconds(m.header.stamp.sec, m.header.stamp.nanosec)
        w, a = m.angular_velocity, m.linear_acceleration
        stats.add(t, (w.x, w.y, w.z), (a.x, a.y, a.z))
    return noise_parameters(stats, "flu", 9.80665)


def test_save_writes_a_params_file_of_the_window(harness, tmp_path):
    out = tmp_path / "calib" / "imu.yaml"
    node = _characterizer(harness, out, window_start=0.5, window_end=3.0)
    messages = still_imu()
    harness.publish(messages, {})
    assert harness.spin_until(lambda: node.stats is not None and node.stats.t_last == 50.0 + 3.0)
    response = _call(harness, "/imu_characterizer/save")
    assert response.success, response.message
    assert "501 samples" in response.message
    text = out.read_text()
    assert text.startswith("# imu_characterizer") and "accelerometer covariance [m^2/s^4]" in text
    tree = yaml.safe_load(text)
    assert list(tree) == ["/**"] and "ros__parameters" in tree["/**"]
    values = load_params_file(out, "kf_estimator")
    expected = _expected(messages, 50.5, 53.0)
    assert values == expected
    assert np.allclose(values["accel_bias"], [0.1, -0.05, 9.9 - 9.80665], atol=0.01)


def test_reset_and_absolute_window(harness, tmp_path):
    node = _characterizer(harness, tmp_path / "a.yaml", window_reference="absolute", window_start=51.0, window_end=52.0)
    messages = still_imu()
    harness.publish(messages, {})
    assert harness.spin_until(lambda: node.stats is not None and node.stats.accel.count == 201)
    assert _call(harness, "/imu_characterizer/reset").success
    assert node.stats is None or node.stats.accel.count == 0  # later messages fall outside the window
    response = _call(harness, "/imu_characterizer/save")
    assert not response.success and "nothing written" in response.message
    assert not (tmp_path / "a.yaml").exists()


def test_shutdown_saves(tmp_path):
    h = Harness()
    out = tmp_path / "at_exit.yaml"
    node = _characterizer(h, out)
    h.publish(still_imu(100), {})
    assert h.spin_until(lambda: node.stats is not None and node.stats.accel.count == 100)
    h.close()  # destroys the node
    assert load_params_file(out, "inclinometer")["imu_frame"] == "flu"


def test_the_file_configures_kf_estimator_and_inclinometer(harness, tmp_path):
    out = tmp_path / "imu.yaml"
    node = _characterizer(harness, out)
    harness.publish(still_imu(400), {})
    assert harness.spin_until(lambda: node.stats is not None and node.stats.accel.count == 400)
    assert _call(harness, "/imu_characterizer/save").success
    values = load_params_file(out, "kf_estimator")
    loaded = Harness(args=["--ros-args", "--params-file", str(out)])  # as `ros2 run ... --params-file`
    try:
        kf = KfEstimator(context=loaded.context)
        assert_parameters(kf, values)
        assert kf.config.params["batista"].accel_noise == values["batista.accel_noise"]
        inclinometer = Inclinometer(context=loaded.context)
        assert list(inclinometer.config.calibration.accel_bias) == values["accel_bias"]
        kf.destroy_node()
        inclinometer.destroy_node()
    finally:
        loaded.close()


def test_window_end_before_start_is_refused(harness, tmp_path):
    from uav_attitude_est.nodes.ros_params import StartupError

    with pytest.raises(StartupError, match="parameter 'window_end' = 1.0: must be >= window_start"):
        _characterizer(harness, tmp_path / "x.yaml", window_start=2.0, window_end=1.0)


@pytest.mark.parametrize(
    ("window", "messages", "in_window", "status"),
    [
        ((0.0, 1.0), [], 0, "no IMU message received since the start"),
        ((100.0, 200.0), still_imu(200), 0, "is not reached yet: last message at 50.995 s, 99.005 s to go"),
        ((0.5, 0.5), still_imu(200), 1, "is over with 1 sample(s) in it: need at least 2"),
        ((0.0, 10.0), still_imu(1) * 5, 5, "the 5 samples in the window all have the stamp 50.000000 s"),
    ],
    ids=["no_message", "not_reached", "too_few", "one_stamp"],
)
def test_save_says_why_nothing_can_be_written(harness, tmp_path, window, messages, in_window, status):
    """A window never reached, too few samples, no sampling period: a clear status, no division by zero."""
    out = tmp_path / "imu.yaml"
    node = _characterizer(harness, out, window_start=window[0], window_end=window[1])
    if messages:
        harness.publish(messages, {})
        last = stamp_to_seconds(messages[-1].header.stamp.sec, messages[-1].header.stamp.nanosec)
        assert harness.spin_until(lambda: node.input.last_stamp == last and node.stats.accel.count == in_window)
        harness.spin_until(lambda: False, 0.2)  # and nothing more arrives
    response = _call(harness, "/imu_characterizer/save")
    assert not response.success
    assert status in response.message and response.message.endswith("nothing written"), response.message
    assert not out.exists() and list(tmp_path.iterdir()) == []
