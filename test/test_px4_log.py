"""A real autopilot's recording (bags/px4_sample: PX4 on an AUAV-X2.1, 69 s, imported from its ULog) played
through the installed kf_estimator; its estimate scored against PX4's own estimator.

PX4's estimate is a reference, not truth: the bound says the node agrees with a working autopilot much better
than the accelerometer alone does, not that either is right.
"""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from processes import Process, cli, executable

from uav_attitude_est.analysis.evaluation import attitude_errors, pair_by_stamp
from uav_attitude_est.analysis.runs import run_mode
from uav_attitude_est.data.bags import read_imu, read_quaternions
from uav_attitude_est.data.groundtruth import read_description
from uav_attitude_est.data.topics import IMU_TOPIC
from uav_attitude_est.data.topics import PX4_ATTITUDE_TOPIC as ESTIMATE_TOPIC

BAG = Path(__file__).resolve().parents[1] / "bags" / "px4_sample"
WARMUP = 5.0  # s: the filters start from the first accelerometer sample; PX4's estimator ran before the log


@pytest.mark.core
def test_the_bundled_log_is_described_and_in_flu_enu():
    info = read_description(BAG)
    assert info["imu_frame"] == "flu" and info["autopilot_topic"] == ESTIMATE_TOPIC
    assert info["licence"] == "BSD-3-Clause" and "PX4 Pro Drone Autopilot" in (BAG / "LICENSE").read_text()
    imu = read_imu(BAG)
    assert len(imu.t) == info["samples"] == 17070
    # FLU: the accelerometer reads about +g on z, the vehicle nearly level most of the time
    assert 9.0 < np.median(imu.accel[:, 2]) < 10.5
    # PX4's estimate, converted to IMU-FLU-to-ENU, puts "up" where the accelerometer finds it at rest
    assert info["frame_check"]["up_angle_at_rest_deg"] < 0.2 and info["frame_check"]["rate_correlation"] > 0.99


@pytest.mark.ros
@pytest.mark.slow
def test_live_node_on_a_real_autopilot_recording(tmp_path):
    out = tmp_path / "recorded"
    node = Process(
        [executable("kf_estimator"), "--ros-args", "-p", "mode:=augmented"]
        + ["-p", "reliability:=reliable", "-p", "qos_depth:=20000"]
    )
    recorder = None
    try:
        node.wait_for_line("ready, mode 'augmented'")
        recorder = Process(cli("record", str(out), "/attitude_est", "--depth", "20000"))
        recorder.wait_for_line("recording /attitude_est")
        play = subprocess.run(
            cli("play", str(BAG), "--rate", "4", "--depth", "20000", "--topics", IMU_TOPIC, "--wait-for", IMU_TOPIC),
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert play.returncode == 0, play.stderr
        time.sleep(3.0)  # the node's last estimates are still on their way
        assert recorder.stop(signal.SIGINT) == 0, recorder.output
    finally:
        if recorder is not None and recorder.popen.poll() is None:
            recorder.stop()
        assert node.stop(signal.SIGTERM) == 0, node.output
    t_est, q_est = read_quaternions(out, "/attitude_est")
    t_px4, q_px4 = read_quaternions(BAG, ESTIMATE_TOPIC)
    live = attitude_errors("live", pair_by_stamp(t_est, q_est, t_px4, q_px4), warmup=WARMUP, t_start=t_est[0])
    imu = read_imu(BAG)
    alone = run_mode(imu, "inclinometer")
    accel_only = attitude_errors("accel", pair_by_stamp(alone.t, alone.quaternion, t_px4, q_px4), warmup=WARMUP)
    print(
        f"live kf_estimator (augmented) vs PX4's estimate: inclination RMS {live.inclination_rmse:.3f} deg, max "
        f"{live.inclination_max:.3f} deg over {live.samples} samples; accelerometer alone "
        f"{accel_only.inclination_rmse:.3f}"
    )
    np.testing.assert_array_equal(t_est, imu.t)  # reliable QoS: every sample estimated, at its own stamp
    assert live.samples > 5000
    # measured 0.09 deg offline (evaluate --run augmented --warmup 5); the accelerometer alone is off by 0.31:
    # a gyro-aided filter that works must be within half of that
    assert live.inclination_rmse < 0.5 * accel_only.inclination_rmse
    assert live.inclination_max < 2.0  # the accelerometer alone reaches 7.2 deg in the turns
