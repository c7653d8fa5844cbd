"""`import` keeps every sample, stamp and reference value of BROAD, dfjimu and justa files (round trip).

The source files here are small .mat files written in each dataset's layout (the real ones are not part of
the repository); the bundled real bags are checked against their own descriptions.
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from uav_attitude_est.core.rotations import tilt_quaternion
from uav_attitude_est.data.bags import read_imu, read_quaternions, topic_types
from uav_attitude_est.data.groundtruth import intervals_to_mask, read_description
from uav_attitude_est.data.topics import REFERENCE_TOPIC
from uav_attitude_est.tools.cli import main

pytestmark = pytest.mark.core

BAGS = Path(__file__).resolve().parent.parent / "bags"


def _motion(n, seed):
    rng = np.random.default_rng(seed)
    roll = np.cumsum(rng.normal(0, 0.01, n))
    pitch = np.cumsum(rng.normal(0, 0.01, n))
    q_xyzw = tilt_quaternion(roll, pitch)
    q_wxyz = q_xyzw[:, [3, 0, 1, 2]]
    accel = 9.81 * np.stack([-np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)], -1)
    gyro = rng.normal(0, 0.1, (n, 3))
    return q_xyzw, q_wxyz, accel + rng.normal(0, 0.05, (n, 3)), gyro


def _import(tmp_path, mat, *extra):
    out = tmp_path / "bags"
    assert main(["import", str(mat), "--out", str(out), "--name", "b", *extra]) == 0
    return out / "b"


def test_broad_round_trip(tmp_path):
    n, rate = 700, 285.714
    q_xyzw, q_wxyz, accel, gyro = _motion(n, 1)
    q_wxyz[[5, 6, 300]] = np.nan  # tracking lost
    movement = np.zeros((n, 1), dtype=np.uint8)
    movement[100:600] = 1
    src = tmp_path / "src"
    src.mkdir()
    (src / "LICENSE").write_text("CC BY 4.0 test text\n")
    mat = src / "01_trial.mat"
    scipy.io.savemat(
        mat,
        {
            "imu_acc": accel,
            "imu_gyr": gyro,
            "opt_quat": q_wxyz,
            "movement": movement,
            "sampling_rate": np.array([[rate]]),
            "imu_mag": np.zeros((n, 3)),
        },
    )
    bag = _import(tmp_path, mat)
    imu = read_imu(bag)
    np.testing.assert_array_equal(imu.accel, accel)
    np.testing.assert_array_equal(imu.gyro, gyro)
    np.testing.assert_allclose(imu.t, np.arange(n) / rate, atol=1e-9)  # stamps are whole nanoseconds
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    keep = np.ones(n, dtype=bool)
    keep[[5, 6, 300]] = False
    assert len(t_ref) == n - 3
    np.testing.assert_array_equal(t_ref, imu.t[keep])
    np.testing.assert_array_equal(q_ref, q_xyzw[keep])
    info = read_description(bag)
    assert info["reference_missing"] == 3 and info["licence"] == "CC-BY-4.0"
    np.testing.assert_array_equal(intervals_to_mask(imu.t, info["movement_intervals"]), movement.ravel() == 1)
    assert (bag / "LICENSE").read_text() == "CC BY 4.0 test text\n"
    assert "Laidig" in (bag / "ATTRIBUTION.md").read_text()
    # the reference agrees with the accelerometer: the frame check found no disagreement
    assert info["frame_check"]["up_angle_at_rest_deg"] < 1.0


def test_broad_shift_delays_the_reference(tmp_path):
    n = 50
    q_xyzw, q_wxyz, accel, gyro = _motion(n, 2)
    mat = tmp_path / "t.mat"
    scipy.io.savemat(
        mat,
        {
            "imu_acc": accel,
            "imu_gyr": gyro,
            "opt_quat": q_wxyz,
            "movement": np.ones((n, 1), np.uint8),
            "sampling_rate": np.array([[100.0]]),
        },
    )
    bag = _import(tmp_path, mat, "--shift-reference", "2")
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    imu = read_imu(bag)
    np.testing.assert_array_equal(t_ref, imu.t[2:])
    np.testing.assert_array_equal(q_ref, q_xyzw[:-2])


@pytest.mark.parametrize("sensor", [1, 2])
def test_dfjimu_round_trip(tmp_path, sensor):
    n = 300
    q1, w1, a1, g1 = _motion(n, 3)
    q2, w2, a2, g2 = _motion(n, 4)
    ref = np.concatenate([w1, w2, np.zeros((n, 9))], axis=1)
    mat = tmp_path / "data_1D_01.mat"
    scipy.io.savemat(
        mat,
        {
            "data": {
                "rate": 50,
                "sensorData": np.concatenate([a1, g1, a2, g2], axis=1),
                "ref": ref,
                "r_12": np.zeros(3),
                "r_21": np.zeros(3),
                "obsMeas": np.zeros(n),
            }
        },
    )
    bag = _import(tmp_path, mat, "--sensor", str(sensor))
    imu = read_imu(bag)
    accel, gyro, q = (a1, g1, q1) if sensor == 1 else (a2, g2, q2)
    np.testing.assert_array_equal(imu.accel, accel)
    np.testing.assert_array_equal(imu.gyro, gyro)
    np.testing.assert_allclose(imu.t, np.arange(n) / 50.0, atol=1e-9)
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    np.testing.assert_array_equal(t_ref, imu.t)
    np.testing.assert_array_equal(q_ref, q)


def test_justa_round_trip_keeps_irregular_stamps_and_converts_g(tmp_path):
    n = 400
    q_xyzw, q_wxyz, accel, gyro = _motion(n, 5)
    rng = np.random.default_rng(6)
    time = np.concatenate([[0.0], np.cumsum(rng.uniform(0.0078, 0.107, n - 1))])
    mat = tmp_path / "Justa_dataset.mat"
    scipy.io.savemat(
        mat,
        {
            "Accelerometer": accel / 9.80665,
            "Gyroscope": gyro,
            "qViconReference": q_wxyz,
            "Magnetometer": np.zeros((n, 3)),
            "time": time,
        },
    )
    bag = _import(tmp_path, mat)
    imu = read_imu(bag)
    np.testing.assert_allclose(imu.t, time, atol=1e-9)
    np.testing.assert_allclose(imu.accel, accel, rtol=1e-15)
    np.testing.assert_array_equal(imu.gyro, gyro)
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    np.testing.assert_array_equal(q_ref, q_xyzw)
    assert read_description(bag)["licence"] == "MIT"


def test_unknown_file_is_refused(tmp_path, capsys):
    mat = tmp_path / "x.mat"
    scipy.io.savemat(mat, {"something": np.zeros(3)})
    assert main(["import", str(mat), "--out", str(tmp_path)]) == 1
    assert "not a recording of a known format (BROAD trial, dfjimu trial, justa" in capsys.readouterr().err


@pytest.mark.parametrize(
    "name", ["broad_01_undisturbed_slow_rotation_A", "dfjimu_data_2D_01_imu1", "justa_Justa_dataset"]
)
def test_bundled_real_bags_match_their_descriptions(name):
    bag = BAGS / name
    info = read_description(bag)
    assert set(topic_types(bag)) == {"/imu/data_raw", REFERENCE_TOPIC}
    t_ref, q_ref = read_quaternions(bag, REFERENCE_TOPIC)
    assert len(t_ref) == info["reference_samples"]
    assert np.all(np.isfinite(q_ref))
    assert (bag / "LICENSE").stat().st_size > 500 and (bag / "ATTRIBUTION.md").exists()
    assert info["frame_check"]["up_angle_at_rest_deg"] < 2.0
