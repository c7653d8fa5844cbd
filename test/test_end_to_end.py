"""The installed kf_estimator as users run it: a bag played into it, its outputs recorded, scored.

Also: the live node's estimates equal the offline replay's, bit for bit, on the same bag.
"""

from __future__ import annotations

import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
import rclpy
from processes import Process, cli, executable
from rclpy.serialization import deserialize_message
from ros_harness import IMU_TOPIC, REFERENCE_TOPIC, write_test_bag

from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.data.bags import iter_raw, read_quaternions, read_vectors, topic_types
from uav_attitude_est.nodes import runtime
from uav_attitude_est.tools.ros_types import message_class

pytestmark = [pytest.mark.ros, pytest.mark.slow]

OUTPUTS = ["/attitude_est", "/gyro_bias", "/imu/data", "/roll_pitch"]


BUNDLED_BAG = Path(__file__).resolve().parents[1] / "bags" / "sim_D_flu"  # seed manoeuvre D, with ground truth


def play_into_live_node(bag: Path, out: Path, rate: float) -> Path:
    """Start the installed kf_estimator, record its outputs, play the bag's IMU and reference; the recorded bag."""
    node = Process(
        [executable("kf_estimator"), "--ros-args", "-p", "mode:=batista"]
        + ["-p", "reliability:=reliable", "-p", "qos_depth:=5000"]
    )
    recorder = None
    try:
        node.wait_for_line("ready, mode 'batista'")
        recorder = Process(cli("record", str(out), *OUTPUTS, IMU_TOPIC, REFERENCE_TOPIC))
        recorder.wait_for_line("recording /attitude_est")
        play = subprocess.run(
            cli("play", str(bag), "--rate", str(rate), "--topics", IMU_TOPIC, REFERENCE_TOPIC)
            + ["--wait-for", f"{IMU_TOPIC}=2", "--wait-for", REFERENCE_TOPIC],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert play.returncode == 0, play.stderr
        n = len(read_quaternions(bag, REFERENCE_TOPIC)[0])
        assert f"play: {2 * n} messages on 2 topic(s)" in play.stdout
        node_alive_after_play = node.popen.poll() is None
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
        assert "record: wrote" in recorder.output
        assert node_alive_after_play, node.output
    finally:
        if recorder is not None and recorder.popen.poll() is None:
            recorder.stop()
        assert node.stop(signal.SIGTERM) == 0, node.output
    return out


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """Exact physics: a body turning about all axes, no sensor errors."""
    return write_test_bag(tmp_path_factory.mktemp("e2e") / "input", rate=100.0, duration=20.0)


@pytest.fixture(scope="module")
def live(bag, tmp_path_factory):
    return play_into_live_node(bag, tmp_path_factory.mktemp("e2e_live") / "recorded", rate=5.0)


@pytest.fixture(scope="module")
def live_bundled(tmp_path_factory):
    # 400 IMU samples/s: the recorder takes six topics from two publishers; 8x lost a few percent on a loaded machine
    return play_into_live_node(BUNDLED_BAG, tmp_path_factory.mktemp("e2e_bundled") / "recorded", rate=4.0)


def test_recorded_outputs_and_error_against_ground_truth(bag, live):
    types = topic_types(live)
    assert types["/attitude_est"] == "geometry_msgs/msg/QuaternionStamped"
    assert types["/imu/data"] == "sensor_msgs/msg/Imu"
    t_est, q_est = read_quaternions(live, "/attitude_est")
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    assert len(t_est) == len(t_ref) == 2001  # reliable QoS: nothing lost
    np.testing.assert_array_equal(t_est, t_ref)  # stamp = input stamp
    error = np.degrees(inclination_error(q_est, q_ref))
    settled = error[t_est >= t_est[0] + 5.0]
    print(f"live kf_estimator (batista): inclination error mean {settled.mean():.4f} deg, max {settled.max():.4f} deg")
    assert settled.mean() < 0.1 and settled.max() < 0.5  # noiseless physics
    _, bias = read_vectors(live, "/gyro_bias")
    assert len(bias) == 2001 and np.all(np.isfinite(bias))


def test_bundled_bag_error_against_ground_truth(live_bundled):
    t_est, q_est = read_quaternions(live_bundled, "/attitude_est")
    t_ref, q_ref = read_quaternions(BUNDLED_BAG, REFERENCE_TOPIC)
    np.testing.assert_array_equal(t_est, t_ref)  # every sample estimated, stamps kept
    error = np.degrees(inclination_error(q_est, q_ref))
    print(
        f"live kf_estimator (batista) on {BUNDLED_BAG.name}: inclination error mean {error.mean():.3f} deg, "
        f"rms {np.sqrt(np.mean(error**2)):.3f} deg, max {error.max():.3f} deg"
    )
    # A 10 deg manoeuvre with thrust: the specific force stays along the body z axis, so the
    # accelerometer alone is off by the whole tilt (4.3 deg on average, 11.2 at most); the filter has
    # only its gyro to carry the tilt through. Measured: 3.57 mean, 10.86 max with issue 8's defaults
    # (VQF 3.28 / 8.28; the seed's filter, trusting the accelerometer less, 2.56 / 7.38: the defaults
    # trade this manoeuvre for the real recordings, BENCHMARKS.md). Bound: better than the accelerometer.
    assert error.mean() < 4.0 and error.max() < 11.2


@pytest.mark.parametrize("which", ["physics", "bundled"])
def test_live_equals_offline_replay(which, request, tmp_path):
    bag, live = (
        (request.getfixturevalue("bag"), request.getfixturevalue("live"))
        if which == "physics"
        else (BUNDLED_BAG, request.getfixturevalue("live_bundled"))
    )
    replayed = tmp_path / "replayed"
    result = subprocess.run(cli("replay", str(bag), str(replayed), "--mode", "batista"), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    t_live, q_live = read_quaternions(live, "/attitude_est")
    t_off, q_off = read_quaternions(replayed, "/attitude_est")
    np.testing.assert_array_equal(t_live, t_off)
    np.testing.assert_array_equal(q_live, q_off)  # bit for bit
    types = topic_types(live)
    for topic in OUTPUTS:  # every field of every output message (CDR padding bytes are not initialized)
        msg_type = message_class(types[topic])
        live_msgs = [deserialize_message(m.data, msg_type) for m in iter_raw(live, [topic])]
        assert live_msgs == [deserialize_message(m.data, msg_type) for m in iter_raw(replayed, [topic])], topic
        assert len(live_msgs) == len(read_quaternions(bag, REFERENCE_TOPIC)[0])


def test_installed_executable_refuses_a_bad_mode():
    result = subprocess.run(
        [executable("kf_estimator"), "--ros-args", "-p", "mode:=foo"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode != 0
    assert "parameter 'mode' = 'foo': must be one of 'scalar', 'augmented', 'batista'" in result.stderr


def test_a_signal_between_the_node_and_its_executor_stops_cleanly(monkeypatch):
    """A signal that lands after the node is built and before it spins (the inclinometer logs "ready"
    there) stops it like one during the spin: exit 0, the node destroyed, rclpy shut down. The signal
    is stood in for by the executor's constructor raising what the handler raises."""

    class InterruptedExecutor:
        def __init__(self):
            raise KeyboardInterrupt

    class RecordingNode:
        destroyed = False

        def destroy_node(self):
            RecordingNode.destroyed = True

    monkeypatch.setattr(runtime, "SingleThreadedExecutor", InterruptedExecutor)
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        assert runtime.run_node(RecordingNode, "test_node", []) == 0
    finally:
        for sig, handler in handlers.items():  # run_node installs the nodes' handlers in this process
            signal.signal(sig, handler)
    assert RecordingNode.destroyed
    assert not rclpy.ok()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_nodes_stop_on_signals_even_when_started_with_sigint_ignored(sig):
    """A shell starts background jobs with SIGINT ignored; the nodes still stop on it (and on SIGTERM)."""
    for name in ("kf_estimator", "inclinometer", "imu_characterizer"):
        node = Process([executable(name)], ignore_sigint=True)
        node.wait_for_line("ready")
        assert node.stop(sig) == 0, node.output
