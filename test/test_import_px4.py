"""`import` of PX4 ULog: a log with a known attitude and motion (written with pyulog from a 2 s template cut
from PX4's own test log, every value overwritten) comes out in FLU / IMU-to-ENU, with its stamps, its clipping
flags, its IMU instances; `evaluate` scores against the ground truth, or against PX4's estimate, labelled.

The conversion is checked against physics, not against the importer's own formula: at rest the FLU
accelerometer must read +g along the converted reference's "up", and the body's forward axis must point where
the NED attitude says, with ENU = (north -> y, east -> x, down -> -z).
"""

import json
from pathlib import Path

import numpy as np
import pytest
from pyulog import ULog
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.rotations import rotate_to_imu
from uav_attitude_est.data.bags import read_imu, read_quaternions, read_vectors, topic_types
from uav_attitude_est.data.groundtruth import read_description
from uav_attitude_est.data.topics import CLIPPING_TOPICS, PX4_ATTITUDE_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.tools.cli import main

pytestmark = pytest.mark.core

TEMPLATE = Path(__file__).resolve().parent / "data" / "px4_template.ulg"
G = 9.80665
RATE_FRD = np.array([0.01, -0.02, 0.03])  # rad/s: what the gyro reads (a test value; below the rest threshold)


def _attitude(n: int, offset: float = 0.0) -> Rotation:
    """Body FRD to NED: heading 30 -> 40 deg, pitch 5 deg, roll 10 -> -10 deg (ZYX, PX4's Euler order)."""
    s = np.linspace(0.0, 1.0, n) + offset
    return Rotation.from_euler("ZYX", np.stack([30 + 10 * s, np.full(n, 5.0), 10 - 20 * s], -1), degrees=True)


def _set_q(data: dict, rot: Rotation) -> None:
    q = rot.as_quat()  # x, y, z, w
    for i, k in enumerate((3, 0, 1, 2)):  # PX4's q[0..3] = w, x, y, z
        data[f"q[{i}]"] = q[:, k].astype(data[f"q[{i}]"].dtype)


def _write_log(path: Path, with_truth: bool = True) -> dict:
    ulog = ULog(str(TEMPLATE))
    sc = ulog.get_dataset("sensor_combined").data
    n = len(sc["timestamp"])
    us = 5_000_000 + 4000 * np.arange(n, dtype=np.uint64)
    body = _attitude(n)
    accel_frd = body.inv().apply([0.0, 0.0, -G])  # specific force: -g along NED down, in body axes
    sc["timestamp"] = us
    for i in range(3):
        sc[f"gyro_rad[{i}]"] = np.full(n, RATE_FRD[i], dtype=np.float32)
        sc[f"accelerometer_m_s2[{i}]"] = accel_frd[:, i].astype(np.float32)
    sc["gyro_integral_dt"] = np.full(n, 4000, dtype=sc["gyro_integral_dt"].dtype)
    sc["accelerometer_timestamp_relative"] = np.zeros(n, dtype=sc["accelerometer_timestamp_relative"].dtype)
    clip = np.zeros(n, dtype=np.uint8)
    clip[10] = 0b101  # x and z clipped at sample 10
    sc["accelerometer_clipping"] = clip
    att = ulog.get_dataset("vehicle_attitude").data
    m = len(att["timestamp"])
    att["timestamp_sample"] = us[:m]
    att["timestamp"] = us[:m] + 500
    _set_q(att, _attitude(n)[:m])
    truth = None
    gt_data = next(d for d in ulog.data_list if d.name == "vehicle_attitude_groundtruth")
    if with_truth:
        gt = gt_data.data
        k = len(gt["timestamp"])
        t_gt = 5_002_000 + 7000 * np.arange(k, dtype=np.uint64)  # its own stamps, 2 ms after an IMU stamp
        gt["timestamp"], gt["timestamp_sample"] = t_gt, np.zeros(k, dtype=np.uint64)  # PX4 SITL leaves it 0
        s = (t_gt.astype(float) - 5_000_000) / (4000 * (n - 1))
        truth = Rotation.from_euler("ZYX", np.stack([30 + 10 * s, np.full(k, 5.0), 10 - 20 * s], -1), degrees=True)
        _set_q(gt, truth)
    else:
        ulog.data_list.remove(gt_data)
    imu1 = next(d for d in ulog.data_list if d.name == "vehicle_imu" and d.multi_id == 1).data
    j = len(imu1["timestamp"])
    imu1["timestamp_sample"] = us[:j]
    imu1["delta_angle_dt"] = np.full(j, 4000, dtype=imu1["delta_angle_dt"].dtype)
    imu1["delta_velocity_dt"] = np.full(j, 5000, dtype=imu1["delta_velocity_dt"].dtype)
    for i in range(3):
        imu1[f"delta_angle[{i}]"] = np.full(j, RATE_FRD[i] * 0.004, dtype=np.float32)
        imu1[f"delta_velocity[{i}]"] = (accel_frd[:j, i] * 0.005).astype(np.float32)
    ulog.write_ulog(str(path))
    return {"us": us, "body": body, "accel_frd": accel_frd, "truth": truth}


def _import(tmp_path, log, *extra):
    out = tmp_path / "bags"
    assert main(["import", str(log), "--out", str(out), "--name", "b", *extra]) == 0
    return out / "b"


def _enu(v_ned: np.ndarray) -> np.ndarray:
    return np.stack([v_ned[..., 1], v_ned[..., 0], -v_ned[..., 2]], -1)


def test_sensor_combined_and_attitudes_in_flu_and_enu(tmp_path):
    log = tmp_path / "flight.ulg"
    known = _write_log(log)
    bag = _import(tmp_path, log)
    imu = read_imu(bag)
    np.testing.assert_array_equal(np.round(imu.t * 1e6), known["us"])  # the microsecond stamps, as seconds
    flu = np.array([1.0, -1.0, -1.0])
    np.testing.assert_allclose(imu.accel, known["accel_frd"] * flu, atol=1e-5)  # float32 in the log
    np.testing.assert_allclose(imu.gyro, np.tile(RATE_FRD * flu, (len(imu.t), 1)), atol=1e-7)
    for topic, rotation in ((PX4_ATTITUDE_TOPIC, known["body"]), (REFERENCE_TOPIC, known["truth"])):
        t, q = read_quaternions(bag, topic)
        # physics: "up" of the converted attitude, in FLU axes, is where the FLU accelerometer points
        if topic == PX4_ATTITUDE_TOPIC:
            np.testing.assert_array_equal(np.round(t * 1e6), known["us"][: len(t)])  # timestamp_sample, not timestamp
            np.testing.assert_allclose(rotate_to_imu(q, [0, 0, G]), imu.accel[: len(t)], atol=1e-4)
        # and the forward axis points where the NED attitude says, expressed in ENU
        forward = Rotation.from_quat(q).apply([1.0, 0.0, 0.0])
        np.testing.assert_allclose(forward, _enu(rotation[: len(q)].apply([1.0, 0.0, 0.0])), atol=1e-6)
    t_gt, _ = read_quaternions(bag, REFERENCE_TOPIC)
    np.testing.assert_allclose(t_gt, 5.002 + 0.007 * np.arange(len(t_gt)), atol=1e-9)  # its own stamps
    t_clip, clipped = read_vectors(bag, CLIPPING_TOPICS["accel"])
    np.testing.assert_array_equal(t_clip, [imu.t[10]])
    np.testing.assert_array_equal(clipped, [[1.0, 0.0, 1.0]])
    info = read_description(bag)
    assert info["imu_frame"] == "flu" and info["reference_stamps"] == "own"
    assert info["clipping"] == {
        "accel": {"topic": CLIPPING_TOPICS["accel"], "clipped_samples": 1},
        "gyro": "not in this log",
    }
    assert info["gyro_sample"].startswith("mean rate over the interval ending at the stamp (median 4.000 ms)")
    assert info["frame_check"]["up_angle_at_rest_deg"] < 0.01
    assert CLIPPING_TOPICS["gyro"] not in topic_types(bag)


def test_instance_reads_vehicle_imu(tmp_path, capsys):
    log = tmp_path / "flight.ulg"
    known = _write_log(log)
    imu = read_imu(_import(tmp_path, log, "--instance", "1"))
    assert len(imu.t) == 4  # this log has vehicle_imu at a low rate
    np.testing.assert_array_equal(np.round(imu.t * 1e6), known["us"][:4])
    np.testing.assert_allclose(imu.gyro, np.tile(RATE_FRD * [1, -1, -1], (4, 1)), atol=1e-6)  # delta / dt
    np.testing.assert_allclose(imu.accel, known["accel_frd"][:4] * [1, -1, -1], atol=1e-4)
    assert main(["import", str(log), "--out", str(tmp_path / "o"), "--instance", "5"]) == 1
    assert "no vehicle_imu instance 5 in the log (instances logged: [0, 1, 2])" in capsys.readouterr().err


@pytest.mark.parametrize("with_truth", [True, False])
def test_evaluate_against_truth_or_labelled_autopilot(tmp_path, capsys, with_truth):
    log = tmp_path / "flight.ulg"
    _write_log(log, with_truth)
    bag = _import(tmp_path, log)
    capsys.readouterr()
    assert main(["evaluate", str(bag), "--run", "augmented", "inclinometer", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    rows = {r["topic"]: r for r in result["results"]}
    if with_truth:
        assert result["reference_topic"] == REFERENCE_TOPIC and result["pairing"] == "interpolate"
        assert result["reference"].startswith("ground truth")
        # PX4's estimate is the truth here (same attitude): slerped at the truth's stamps, no error
        assert rows[f"PX4 estimate ({PX4_ATTITUDE_TOPIC})"]["inclination_max"] < 1e-3
    else:
        assert result["reference_topic"] == PX4_ATTITUDE_TOPIC and result["pairing"] == "nearest"
        assert "a reference, not truth" in result["reference"]
        assert set(rows) == {"run:augmented", "run:inclinometer"}
    # the accelerometer alone is exact here (a still body at each attitude)
    assert rows["run:inclinometer"]["inclination_max"] < 1e-3


def test_report_draws_against_the_autopilot_without_truth(tmp_path, capsys):
    log = tmp_path / "flight.ulg"
    _write_log(log, with_truth=False)
    bag = _import(tmp_path, log)
    assert main(["report", str(bag), "--out", str(tmp_path / "report")]) == 0
    assert f"reference {PX4_ATTITUDE_TOPIC}: PX4's estimate (a reference, not truth)" in capsys.readouterr().out
    assert (tmp_path / "report" / "inclination_error.png").exists()  # drawn only when there is a reference
