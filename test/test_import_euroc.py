"""`import` of the EuRoC/ASL folder format. No EuRoC recording is at hand: the test writes a small sequence
folder in that exact format (ASL CSV headers, nanosecond stamps, w,x,y,z quaternions, sensor.yaml T_BS) with
a known attitude, and checks the bag against it.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.rotations import inclination_error, rotate_to_imu
from uav_attitude_est.data.bags import read_imu, read_quaternions
from uav_attitude_est.data.groundtruth import read_description
from uav_attitude_est.data.topics import REFERENCE_TOPIC
from uav_attitude_est.tools.cli import main

pytestmark = pytest.mark.core

IMU_HEADER = (
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
)
TRUTH_HEADER = (
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
    "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
    "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]"
)


def _write_sequence(root: Path, n: int = 400) -> tuple[np.ndarray, Rotation, Rotation]:
    """A body tilting slowly (roll 0 -> 20 deg, pitch 0 -> -10 deg) at 200 Hz; the IMU mounted 90 deg about y."""
    ns = 1403636579758555392 + np.arange(n, dtype=np.int64) * 5_000_000  # EuRoC-like stamps, 5 ms
    body = Rotation.from_euler("xy", np.stack([np.linspace(0, 20, n), np.linspace(0, -10, n)], -1), degrees=True)
    body_from_imu = Rotation.from_euler("y", 90, degrees=True)
    imu = body * body_from_imu  # IMU to world
    accel = imu.inv().apply([0.0, 0.0, 9.81])  # at rest: specific force +g along world up, in IMU axes
    gyro = np.zeros((n, 3))
    mav0 = root / "MH_test" / "mav0"
    (mav0 / "imu0").mkdir(parents=True)
    (mav0 / "state_groundtruth_estimate0").mkdir()
    with (mav0 / "imu0" / "data.csv").open("w") as f:
        f.write(IMU_HEADER + "\n")
        for k in range(n):
            f.write(f"{ns[k]}," + ",".join(f"{v:.17g}" for v in (*gyro[k], *accel[k])) + "\n")
    t_bs = np.eye(4)
    t_bs[:3, :3] = body_from_imu.as_matrix()
    (mav0 / "imu0" / "sensor.yaml").write_text(
        "%YAML:1.0\n# General sensor definitions.\nsensor_type: imu\ncomment: VI-Sensor IMU (ADIS16448)\n"
        "T_BS:\n  cols: 4\n  rows: 4\n  data: [" + ", ".join(f"{v:.17g}" for v in t_bs.ravel()) + "]\n"
        "rate_hz: 200\n"
    )
    q_wxyz = body.as_quat()[:, [3, 0, 1, 2]]
    with (mav0 / "state_groundtruth_estimate0" / "data.csv").open("w") as f:
        f.write(TRUTH_HEADER + "\n")
        for k in range(0, n, 2):  # the truth at every other IMU stamp
            row = (1.0, 2.0, 3.0, *q_wxyz[k], *np.zeros(9))
            f.write(f"{ns[k]}," + ",".join(f"{v:.17g}" for v in row) + "\n")
    return ns, imu, body_from_imu


def test_euroc_folder_round_trip(tmp_path):
    ns, imu_to_world, _ = _write_sequence(tmp_path)
    out = tmp_path / "bags"
    assert main(["import", str(tmp_path / "MH_test"), "--out", str(out)]) == 0
    bag = out / "euroc_MH_test"
    imu = read_imu(bag)
    assert len(imu.t) == len(ns)
    np.testing.assert_allclose(imu.t, ns * 1e-9, rtol=0, atol=1e-6)  # float seconds of 1.4e9 s: within 1 us
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    assert len(t_ref) == len(ns[::2])
    # the reference is IMU-to-world (body truth times T_BS): it puts "up" where the accelerometer finds it
    up = rotate_to_imu(q_ref, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(up * 9.81, imu.accel[::2], atol=1e-6)
    assert np.degrees(inclination_error(q_ref, imu_to_world.as_quat()[::2])).max() < 1e-6
    info = read_description(bag)
    assert info["source"] == "euroc: MH_test" and info["frame_check"]["up_angle_at_rest_deg"] < 1e-3
    assert "Burri" in info["citation"]
