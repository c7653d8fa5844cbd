"""The README's native path, with the real `ros2` command line: build, run, inspect, compare with replay.

Where `ros2` and launch_ros can be found (a ROS 2 Jazzy install, or the virtual environment of the
ROS 2 command line built from its sources; skipped elsewhere, CI included), this does what the
README says: `colcon build`, `ros2 run uav_attitude_est kf_estimator --ros-args -p mode:=batista`,
`ros2 param describe` and `ros2 param set`, `ros2 topic hz`, `ros2 service call /imu_characterizer/save`,
and compares a `ros2 topic echo --once /attitude_est` with `python -m uav_attitude_est replay` of the same
input, bit for bit. The input is played by `python -m uav_attitude_est play` (reliable), so the node
takes it reliable too (`-p reliability:=reliable`): every sample reaches it, as every one reaches replay.
"""

from __future__ import annotations

import re
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from processes import Process, cli
from ros2_cli import PACKAGE, ROS2, colcon_install, install_env, needs_ros2, ros2

pytestmark = [needs_ros2, pytest.mark.ros, pytest.mark.slow]

LOSSLESS = ["-p", "reliability:=reliable", "-p", "qos_depth:=1000"]


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    if ROS2 is None:
        pytest.skip("no ros2 command line")
    environment = install_env(colcon_install(tmp_path_factory.mktemp("colcon")))
    yield environment
    ros2(environment, "daemon", "stop")  # `ros2 param` and `ros2 topic` start one


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    from ros_harness import write_test_bag

    return write_test_bag(tmp_path_factory.mktemp("native") / "bag", rate=100.0, duration=5.0)


def _run(env, executable: str, *args: str) -> Process:
    return Process([ROS2, "run", PACKAGE, executable, "--ros-args", *args], env=env, new_session=True)


def _stop(process: Process) -> None:
    code = process.interrupt_group()
    assert code == 0 and "Traceback" not in process.output, process.output


def _play(env, bag: Path) -> None:
    result = subprocess.run(
        cli("play", str(bag), "--wait-for", "/imu/data_raw"), env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.fixture
def kf_estimator(env):
    """Per test: a kf_estimator left running would also subscribe the bag's topic, and `play --wait-for`
    could start on its subscription instead of the next test's node."""
    node = _run(env, "kf_estimator", "-p", "mode:=batista", *LOSSLESS)
    node.wait_for_line("filter ready, mode 'batista'", 120.0)
    yield node
    _stop(node)


def test_ros2_knows_the_package_and_its_executables(env):
    result = ros2(env, "pkg", "executables", PACKAGE)
    assert result.returncode == 0, result.stderr
    assert set(result.stdout.split()) >= {PACKAGE, "kf_estimator", "inclinometer", "imu_characterizer"}


def test_param_describe_and_a_refused_set(env, kf_estimator):
    # --timeout: the verbs wait 1 s by default for the node to be discovered; a command line whose
    # daemon has just been started (the first ros2 call in a fresh environment) can take longer
    wait = ("--timeout", "10")
    result = ros2(env, "param", "describe", "/kf_estimator", "batista.accel_noise", "mode", *wait)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "Parameter name: batista.accel_noise" in out and "Type: double" in out
    assert "[m^2/s^3]" in out and "Min value: 0.0" in out
    assert "Parameter name: mode" in out and "one of 'scalar', 'augmented', 'batista'" in out
    result = ros2(env, "param", "get", "/kf_estimator", "mode", *wait)
    assert result.stdout.strip() == "String value is: batista"
    result = ros2(env, "param", "set", "/kf_estimator", "scalar.measurement_noise", "[0.1, 0.0]", *wait)
    assert (result.stdout + result.stderr).strip() == (
        "Setting parameter failed: parameter 'scalar.measurement_noise' = [0.1, 0.0]: "
        "must be a list of 2 floating-point numbers, > 0 [rad^2*s]"
    )


def test_topic_hz_and_echo_once_equal_the_replay_of_the_same_input(env, kf_estimator, bag, tmp_path):
    hz = Process([ROS2, "topic", "hz", "/attitude_est"], env=env, new_session=True)
    # the type given: without it, echo looks the topic up in the graph once, without waiting, and exits
    # with "Could not determine the type for the passed topic" when its own discovery (no ros2 daemon
    # running, as on a fresh machine) has not seen kf_estimator yet (ros2topic/verb/echo.py, jazzy)
    echo_type = "geometry_msgs/msg/QuaternionStamped"
    echo = Process([ROS2, "topic", "echo", "--once", "/attitude_est", echo_type], env=env, new_session=True)
    try:
        time.sleep(3.0)  # the command line's own start (its subscription must exist when play starts)
        _play(env, bag)  # 5 s at 100 Hz
        time.sleep(1.0)
    finally:
        hz.stop()  # its exit code on SIGINT is its own business
        echo.stop()
    rates = [float(r) for r in re.findall(r"average rate: ([\d.]+)", hz.output)]
    assert rates, hz.output
    # play keeps the recorded 100 Hz when it can: never much faster; on a loaded shared machine it
    # stalls now and then (gaps of 1 s seen), which lowers the average (45-60 Hz seen under a load of 10)
    assert 20.0 <= rates[-1] <= 110.0, hz.output
    echoed = yaml.safe_load(echo.output.split("---")[0])
    stamp = echoed["header"]["stamp"]
    replayed = tmp_path / "replayed"
    result = subprocess.run(cli("replay", str(bag), str(replayed), "--mode", "batista"), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    from uav_attitude_est.data.bags import iter_messages

    same = [
        m
        for _, m in iter_messages(replayed, "/attitude_est")
        if (m.header.stamp.sec, m.header.stamp.nanosec) == (stamp["sec"], stamp["nanosec"])
    ]
    assert len(same) == 1, stamp
    q = same[0].quaternion
    assert echoed["header"]["frame_id"] == same[0].header.frame_id == "world"
    # ros2 topic echo prints the doubles in full (repr): the same numbers, bit for bit
    assert [echoed["quaternion"][k] for k in "xyzw"] == [q.x, q.y, q.z, q.w]


def test_characterizer_save_service(env, bag, tmp_path):
    from uav_attitude_est.data.bags import read_imu

    out = tmp_path / "imu_characterization.yaml"
    node = _run(env, "imu_characterizer", "-p", f"output_file:={out}", *LOSSLESS)
    try:
        node.wait_for_line("[imu_characterizer]: ready", 60.0)
        _play(env, bag)
        result = ros2(env, "service", "call", "/imu_characterizer/save", "std_srvs/srv/Trigger")
    finally:
        _stop(node)
    assert result.returncode == 0, result.stderr
    samples = len(read_imu(bag).t)
    assert f"success=True, message='{samples} samples; wrote {out}'" in result.stdout, result.stdout
    values = yaml.safe_load(out.read_text())["/**"]["ros__parameters"]
    assert len(values["accel_bias"]) == 3 and values["batista"]["accel_noise"] > 0
