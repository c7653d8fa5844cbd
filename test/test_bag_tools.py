"""Bag tools: replay (offline kf_estimator), play (recorded timing, /clock), record (clean stops)."""

from __future__ import annotations

import signal
import subprocess
import time

import numpy as np
import pytest
import rclpy
from processes import Process, cli
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from ros_harness import IMU_TOPIC, REFERENCE_TOPIC, write_test_bag
from sensor_msgs.msg import Imu

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.stamps import nanoseconds_to_seconds
from uav_attitude_est.data.bags import iter_messages, iter_raw, read_imu, read_quaternions, read_vectors, topic_types

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return write_test_bag(tmp_path_factory.mktemp("tools") / "input", rate=100.0, duration=5.0)


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(cli(*args), capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("mode", MODES)
def test_replay_writes_the_node_outputs_and_the_inputs(bag, tmp_path, mode):
    out = tmp_path / "out"
    result = _run("replay", str(bag), str(out), "--mode", mode)
    assert result.returncode == 0, result.stderr
    assert f"mode '{mode}', 501 estimates" in result.stdout
    types = topic_types(out)
    assert types == {
        IMU_TOPIC: "sensor_msgs/msg/Imu",
        REFERENCE_TOPIC: "geometry_msgs/msg/QuaternionStamped",
        "/attitude_est": "geometry_msgs/msg/QuaternionStamped",
        "/gyro_bias": "geometry_msgs/msg/Vector3Stamped",
        "/imu/data": "sensor_msgs/msg/Imu",
        "/roll_pitch": "geometry_msgs/msg/Vector3Stamped",
    }
    imu = read_imu(bag)
    batch = estimate(imu.t, imu.gyro, imu.accel, mode=mode)
    t, q = read_quaternions(out, "/attitude_est")
    np.testing.assert_array_equal(t, imu.t)
    np.testing.assert_array_equal(q, batch.quaternion)
    inputs = [m.data for m in iter_raw(bag, [IMU_TOPIC])]
    assert [m.data for m in iter_raw(out, [IMU_TOPIC])] == inputs  # copied byte for byte
    np.testing.assert_array_equal(read_imu(out, "/imu/data").gyro, imu.gyro)


def test_replay_smooth_writes_the_smoothed_estimates(bag, tmp_path):
    out = tmp_path / "out"
    result = _run("replay", str(bag), str(out), "--mode", "augmented", "--smooth")
    assert result.returncode == 0, result.stderr
    assert "mode 'augmented', 501 smoothed estimates" in result.stdout
    imu = read_imu(bag)
    smoothed = estimate(imu.t, imu.gyro, imu.accel, mode="augmented", smooth=True)
    t, q = read_quaternions(out, "/attitude_est")
    np.testing.assert_array_equal(t, imu.t)
    np.testing.assert_array_equal(q, smoothed.quaternion)
    assert not np.array_equal(q, estimate(imu.t, imu.gyro, imu.accel, mode="augmented").quaternion)
    _, rp = read_vectors(out, "/roll_pitch")
    np.testing.assert_array_equal(rp[:, :2], np.stack([smoothed.roll, smoothed.pitch], axis=-1))
    _, bias = read_vectors(out, "/gyro_bias")
    np.testing.assert_array_equal(bias, smoothed.gyro_bias)
    orientation_cov = np.array([m.orientation_covariance for _, m in iter_messages(out, "/imu/data")]).reshape(-1, 3, 3)
    np.testing.assert_array_equal(orientation_cov[:, :2, :2], smoothed.tilt_covariance)


@pytest.mark.slow
def test_replay_params_file(bag, tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text(
        "/**:\n  ros__parameters:\n    mode: scalar\n    scalar:\n      measurement_noise: [0.01, 0.02]\n"
    )
    result = _run("replay", str(bag), str(tmp_path / "out"), "--params-file", str(params))
    assert result.returncode == 0, result.stderr
    imu = read_imu(bag)
    batch = estimate(imu.t, imu.gyro, imu.accel, mode="scalar", measurement_noise=(0.01, 0.02))
    _, rp = read_vectors(tmp_path / "out", "/roll_pitch")
    np.testing.assert_array_equal(rp[:, 0], batch.roll)
    bad = tmp_path / "bad.yaml"
    bad.write_text("kf_estimator:\n  ros__parameters:\n    batista:\n      accel_noise: -2.0\n")
    result = _run("replay", str(bag), str(tmp_path / "out2"), "--params-file", str(bad))
    assert result.returncode == 2
    assert "parameter 'batista.accel_noise' = -2.0: must be > 0" in result.stderr
    integer = tmp_path / "int.yaml"
    integer.write_text("kf_estimator:\n  ros__parameters:\n    gravity: 9\n")  # the node refuses it too
    assert "write 1.0, not 1" in _run("replay", str(bag), str(tmp_path / "out3"), "--params-file", str(integer)).stderr


def test_replay_errors_name_file_and_topic(bag, tmp_path):
    result = _run("replay", str(bag), str(tmp_path / "out"), "--imu-topic", "/imu")
    assert result.returncode == 2
    assert "no topic '/imu'" in result.stderr and IMU_TOPIC in result.stderr
    result = _run("replay", str(tmp_path / "missing"), str(tmp_path / "out"))
    assert result.returncode == 2 and "no such file" in result.stderr
    result = _run("replay", str(bag), str(bag))
    assert result.returncode == 2 and "is (or holds, or is inside) the input" in result.stderr


def test_play_exits_when_done_and_refuses_unknown_topics(bag):
    start = time.monotonic()
    result = _run("play", str(bag), "--rate", "10", "--topics", IMU_TOPIC)
    assert result.returncode == 0, result.stderr
    assert "play: 501 messages on 1 topic(s)" in result.stdout
    assert 0.4 < time.monotonic() - start < 30  # 5 s of data at 10x, plus start-up
    result = _run("play", str(bag), "--topics", "/nothing")
    assert result.returncode == 2 and "no topic(s) ['/nothing']" in result.stderr


@pytest.mark.slow
def test_record_stops_on_sigterm_keeping_everything(bag, tmp_path):
    out = tmp_path / "rec"
    recorder = Process(cli("record", str(out), IMU_TOPIC, REFERENCE_TOPIC))
    time.sleep(0.5)  # the recorder subscribes when play's publishers appear; play waits for it
    play = _run("play", str(bag), "--rate", "10", "--wait-for", IMU_TOPIC, "--wait-for", REFERENCE_TOPIC)
    assert play.returncode == 0, play.stderr
    assert recorder.stop(signal.SIGTERM) == 0, recorder.output
    assert f"{IMU_TOPIC}: 501" in recorder.output and f"{REFERENCE_TOPIC}: 501" in recorder.output
    assert [m.data for m in iter_raw(out, [IMU_TOPIC])] == [m.data for m in iter_raw(bag, [IMU_TOPIC])]


@pytest.mark.slow
def test_record_duration_and_sim_time_from_play_clock(bag, tmp_path):
    out = tmp_path / "rec"
    recorder = Process(cli("record", str(out), IMU_TOPIC, "--use-sim-time", "--duration", "60"))
    time.sleep(0.5)
    play = _run("play", str(bag), "--rate", "10", "--clock", "--wait-for", IMU_TOPIC)
    assert play.returncode == 0, play.stderr
    assert recorder.stop(signal.SIGINT) == 0
    stamps = nanoseconds_to_seconds(np.array([m.timestamp for m in iter_raw(out, [IMU_TOPIC])]))
    assert len(stamps) == 501
    assert np.all((stamps >= 999.0) & (stamps <= 1006.0)), stamps[[0, -1]]  # bag time (from 1000 s), not wall time
    short = Process(cli("record", str(tmp_path / "short"), "/nothing", "--duration", "1"))
    assert short.popen.wait(30) == 0  # stops by itself
    short.stop()
    assert "never appeared: /nothing" in short.output


def test_record_matches_a_best_effort_publisher(tmp_path):
    """auto reliability: a sensor-data (best effort) publisher is recorded (a reliable reader would not match it)."""
    context = Context()
    rclpy.init(context=context)
    try:
        node = Node("best_effort_driver", context=context)
        publisher = node.create_publisher(Imu, "/driver/imu", qos_profile_sensor_data)
        recorder = Process(cli("record", str(tmp_path / "rec"), "/driver/imu"))
        deadline = time.monotonic() + 30
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert publisher.get_subscription_count() == 1, recorder.output
        for i in range(50):
            msg = Imu()
            msg.header.stamp.sec = i
            publisher.publish(msg)
            time.sleep(0.01)
        time.sleep(0.5)
        assert recorder.stop() == 0
        assert "recording /driver/imu (sensor_msgs/msg/Imu, best_effort)" in recorder.output
        assert len(list(iter_raw(tmp_path / "rec", ["/driver/imu"]))) >= 45  # best effort on loopback
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
