"""The launch files, Python and XML: their mode choices everywhere; started for real with `ros2 launch`.

The real runs need the ros2 command line and launch (ros2_cli.needs_ros2): a colcon build of the
package, `ros2 launch` of each file, IMU samples from a probe node in this process, then a Ctrl-C
as a terminal sends it (SIGINT to the whole process group: `ros2 launch` and its nodes).
"""

from __future__ import annotations

import ast
import re
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from ros2_cli import PACKAGE, ROOT, ROS2, colcon_install, install_env, needs_ros2

from uav_attitude_est.core import modes
from uav_attitude_est.core.stamps import seconds_to_stamp, stamp_to_seconds

pytestmark = pytest.mark.ros

LAUNCH = ROOT / "launch"
KINDS = ("py", "xml")
TEST_TOPIC = "/test/imu"


def _python_choices(path: Path) -> dict[str, list[str]]:
    """The `choices` of every DeclareLaunchArgument of a Python launch file, by argument name."""
    found = {}
    for call in ast.walk(ast.parse(path.read_text())):
        if isinstance(call, ast.Call) and getattr(call.func, "id", "") == "DeclareLaunchArgument":
            for keyword in call.keywords:
                if keyword.arg == "choices":
                    found[ast.literal_eval(call.args[0])] = ast.literal_eval(keyword.value)
    return found


def _xml_args(path: Path) -> dict[str, ET.Element]:
    return {arg.get("name"): arg for arg in ET.parse(path).getroot().iter("arg")}


def test_mode_choices_are_the_modes():
    expected = ["", *modes.names()]  # "": the params file's mode
    assert _python_choices(LAUNCH / "estimator.launch.py")["mode"] == expected
    assert [c.get("value") for c in _xml_args(LAUNCH / "estimator.launch.xml")["mode"]] == expected


@pytest.mark.parametrize("name", ["estimator", "characterizer"])
def test_xml_and_python_launch_files_take_the_same_arguments(name):
    python = ast.parse((LAUNCH / f"{name}.launch.py").read_text())
    declared = {
        ast.literal_eval(call.args[0])
        for call in ast.walk(python)
        if isinstance(call, ast.Call) and getattr(call.func, "id", "") == "DeclareLaunchArgument"
    }
    xml_args = _xml_args(LAUNCH / f"{name}.launch.xml")
    assert set(xml_args) == declared
    choices = _python_choices(LAUNCH / f"{name}.launch.py")
    for arg, values in choices.items():
        assert [c.get("value") for c in xml_args[arg]] == values, arg


# --- real runs ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def install(tmp_path_factory) -> Path:
    if ROS2 is None:
        pytest.skip("no ros2 command line")
    return colcon_install(tmp_path_factory.mktemp("colcon"))


@pytest.fixture(scope="module")
def env(install) -> dict[str, str]:
    return install_env(install)


@pytest.fixture
def probe():
    from ros_harness import Harness
    from sensor_msgs.msg import Imu

    h = Harness()
    h.test_publisher = h.probe.create_publisher(Imu, TEST_TOPIC, 10)
    yield h
    h.close()


def _launch(env: dict[str, str], file: str, *args: str):
    from processes import Process

    return Process([ROS2, "launch", PACKAGE, file, *args], env=env, new_session=True)


def still_imu(n: int, rate: float = 100.0, seed: int = 0):
    """A level IMU at rest from t = 1000 s: accelerometer and gyro bias with white noise (FLU)."""
    from sensor_msgs.msg import Imu

    rng = np.random.default_rng(seed)
    messages = []
    for k in range(n):
        msg = Imu()
        t = 1000.0 + k / rate
        msg.header.stamp.sec, msg.header.stamp.nanosec = seconds_to_stamp(t)
        msg.header.frame_id = "imu_link"
        w = np.array([0.01, -0.02, 0.005]) + rng.normal(0.0, 0.003, 3)
        a = np.array([0.05, -0.1, 9.80665]) + rng.normal(0.0, 0.05, 3)
        msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = map(float, w)
        msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = map(float, a)
        messages.append(msg)
    return messages


def _feed(probe, messages, period: float = 0.005, subscribers: int = 1) -> None:
    """Publish at a steady pace once the launched nodes have subscribed (they take best-effort, depth 5)."""
    subscribed = probe.spin_until(lambda: probe.test_publisher.get_subscription_count() >= subscribers, 30.0)
    assert subscribed, "the launched nodes did not subscribe"
    for msg in messages:
        probe.test_publisher.publish(msg)
        probe.executor.spin_once(timeout_sec=0.0)
        time.sleep(period)


def _stopped_cleanly(launch, nodes: list[str]) -> None:
    code = launch.interrupt_group()
    out = launch.output
    assert code == 0, out
    for node in nodes:
        assert re.search(rf"\[INFO\] \[{node}-\d+\]: process has finished cleanly", out), out
    assert "Traceback" not in out and "process has died" not in out, out


def _node_cmdline(launch, node: str) -> list[str]:
    pid = int(re.search(rf"\[{node}-\d+\]: process started with pid \[(\d+)\]", launch.output).group(1))
    return Path(f"/proc/{pid}/cmdline").read_bytes().decode().split("\0")


@needs_ros2
@pytest.mark.parametrize("kind", KINDS)
def test_characterizer_launch_window_output_file_and_ctrl_c(env, probe, tmp_path, kind):
    out = tmp_path / "characterization" / "imu.yaml"
    launch = _launch(
        env,
        f"characterizer.launch.{kind}",
        "window_start:=1001.0",
        "window_end:=1002.0",
        "window_reference:=absolute",  # stamps: the first message received may not be the first sent
        f"output_file:={out}",
        f"imu_topic:={TEST_TOPIC}",
    )
    try:
        launch.wait_for_line(f"ready: window 1001.0 .. 1002.0 s (absolute), output {out}", 60.0)
        _feed(probe, still_imu(300))  # stamps 1000 .. 1002.99 s
        time.sleep(0.5)
    finally:
        _stopped_cleanly(launch, ["imu_characterizer"])
    assert "at shutdown: " in launch.output and f"wrote {out}" in launch.output
    header = re.search(r"^# (\d+) samples, t = ([\d.]+) \.\. ([\d.]+) s", out.read_text(), re.M)
    count, first, last = int(header[1]), float(header[2]), float(header[3])
    # 101 stamps fall in the window; best-effort delivery at depth 5 may lose a few on a loaded machine
    assert 90 <= count <= 101 and 1001.0 <= first < 1001.1 and 1001.9 < last <= 1002.0
    values = yaml.safe_load(out.read_text())["/**"]["ros__parameters"]
    np.testing.assert_allclose(values["accel_bias"], [0.05, -0.1, 0.0], atol=0.03)  # 5 sigma of a 100-sample mean


@needs_ros2
@pytest.mark.parametrize("kind", KINDS)
def test_estimator_launch_mode_argument_loads_its_config(env, install, probe, kind):
    from geometry_msgs.msg import QuaternionStamped, Vector3Stamped

    probe.listen("/attitude_est", QuaternionStamped)
    probe.listen("/inclinometer/roll_pitch", Vector3Stamped)
    launch = _launch(env, f"estimator.launch.{kind}", "mode:=augmented", f"imu_topic:={TEST_TOPIC}")
    try:
        launch.wait_for_line("[inclinometer]: ready", 60.0)
        launch.wait_for_line("[kf_estimator]: filter ready, mode 'augmented'", 120.0)
        config = install / PACKAGE / "share" / PACKAGE / "config" / "kf_estimator_augmented.yaml"
        cmdline = _node_cmdline(launch, "kf_estimator")
        assert cmdline[cmdline.index("--params-file") + 1] == str(config)
        outputs = ("/attitude_est", "/inclinometer/roll_pitch")
        assert probe.spin_until(lambda: all(probe.probe.count_publishers(t) >= 1 for t in outputs), 30.0)
        _feed(probe, still_imu(200), subscribers=2)
        assert probe.spin_until(
            lambda: len(probe.received["/attitude_est"]) > 0 and len(probe.received["/inclinometer/roll_pitch"]) > 0
        ), "no estimate from the launched nodes"
    finally:
        _stopped_cleanly(launch, ["kf_estimator", "inclinometer"])


@needs_ros2
@pytest.mark.parametrize("kind", KINDS)
def test_estimator_launch_takes_a_characterizer_output_and_the_mode_argument_over_it(env, tmp_path, kind):
    """A characterizer's output configures both nodes; `mode:=` wins over a mode the file gives the node
    by name (for rclpy a file's `kf_estimator:` entry beats launch's `/**` one, whatever their order)."""
    from uav_attitude_est.core.stats import ImuWindowStats
    from uav_attitude_est.nodes.characterization import write_params_file

    stats = ImuWindowStats(1000.0, 1010.0)
    for msg in still_imu(500):
        w, a = msg.angular_velocity, msg.linear_acceleration
        stats.add(stamp_to_seconds(msg.header.stamp.sec, msg.header.stamp.nanosec), (w.x, w.y, w.z), (a.x, a.y, a.z))
    out = write_params_file(tmp_path / "imu.yaml", stats, "flu", 9.80665)
    values = yaml.safe_load(out.read_text())["/**"]["ros__parameters"]
    with out.open("a") as f:  # a mode, as `tune` writes it
        f.write("kf_estimator:\n  ros__parameters:\n    mode: scalar\n")
    launch = _launch(env, f"estimator.launch.{kind}", f"params_file:={out}", "mode:=augmented", "inclinometer:=true")
    try:
        launch.wait_for_line("[kf_estimator]: filter ready, mode 'augmented'", 120.0)
        launch.wait_for_line("[inclinometer]: ready", 60.0)
        out_text = launch.output
        bias = tuple(values["accel_bias"])
        noise = tuple(values["augmented"]["measurement_noise"])
        assert f"accel_bias={bias}" in out_text and f"measurement_noise={noise!r}" in out_text
        assert f"[inclinometer]: ready: imu_frame 'flu', accel_bias {bias} m/s^2" in out_text
    finally:
        _stopped_cleanly(launch, ["kf_estimator", "inclinometer"])


@needs_ros2
@pytest.mark.parametrize("kind", KINDS)
def test_estimator_launch_runs_the_mode_of_a_tuned_params_file(env, tmp_path, kind):
    """Without `mode:=`, the mode a `tune` output names runs, with its parameters (the launch's default
    mode once overrode it: a file tuned for scalar ran batista)."""
    from uav_attitude_est.data.params_files import params_yaml
    from uav_attitude_est.tools.tune import NODE_NAME, params_file_values

    out = tmp_path / "tuned.yaml"  # as `tune --mode scalar` writes it
    values = params_file_values("scalar", {"measurement_noise": (0.02, 0.03), "imu_frame": "flu"}, {})
    out.write_text(params_yaml(NODE_NAME, values))
    launch = _launch(env, f"estimator.launch.{kind}", f"params_file:={out}", "inclinometer:=false")
    try:
        launch.wait_for_line("[kf_estimator]: filter ready, mode 'scalar'", 120.0)
        assert "measurement_noise=(0.02, 0.03)" in launch.output
    finally:
        _stopped_cleanly(launch, ["kf_estimator"])
