"""rosbags I/O: round trips, storage formats, and error messages that name file and topic."""

from __future__ import annotations

import numpy as np
import pytest

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data import bags as io
from uav_attitude_est.data.storage import sidecar_files


def _series(n: int = 50, t0: float = 12.3) -> ImuSeries:
    rng = np.random.default_rng(1)
    t = t0 + 0.005 * np.arange(n)
    return ImuSeries(t, rng.normal(size=(n, 3)), rng.normal(size=(n, 3)) + [0, 0, 9.81], "imu_link")


@pytest.mark.core
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip(tmp_path, storage):
    s = _series()
    q = np.tile([0.0, 0.0, np.sin(0.1), np.cos(0.1)], (len(s.t), 1))
    v = np.column_stack([s.t, -s.t, np.zeros_like(s.t)])
    path = io.write_bag(
        tmp_path / "bag",
        imu={"/imu/data_raw": s},
        quaternions={"/ground_truth/orientation": (s.t, q)},
        vectors={"/roll_pitch": (s.t, v)},
        storage=storage,
    )
    back = io.read_imu(path)
    np.testing.assert_allclose(back.t, s.t, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(back.gyro, s.gyro)
    np.testing.assert_array_equal(back.accel, s.accel)
    assert back.frame_id == "imu_link"
    tq, qq = io.read_quaternions(path, "/ground_truth/orientation")
    np.testing.assert_array_equal(qq, q)
    tv, vv = io.read_vectors(path, "/roll_pitch")
    np.testing.assert_array_equal(vv, v)
    assert io.topic_types(path) == {
        "/imu/data_raw": io.IMU,
        "/ground_truth/orientation": io.QUATERNION_STAMPED,
        "/roll_pitch": io.VECTOR3_STAMPED,
    }
    stamps = [m.timestamp for m in io.iter_raw(path)]
    assert stamps == sorted(stamps) and len(stamps) == 3 * len(s.t)


@pytest.mark.ros
def test_raw_bytes_are_rclpy_cdr(tmp_path):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import Imu

    s = _series(3)
    path = io.write_bag(tmp_path / "bag", imu={"/imu/data_raw": s})
    msgs = [deserialize_message(m.data, Imu) for m in io.iter_raw(path, ["/imu/data_raw"])]
    assert [m.angular_velocity.y for m in msgs] == list(s.gyro[:, 1])
    assert msgs[0].orientation_covariance[0] == -1.0


@pytest.mark.core
def test_missing_topic_lists_the_bag_topics(tmp_path):
    path = io.write_bag(tmp_path / "bag", imu={"/imu/data_raw": _series(2)})
    with pytest.raises(io.BagError, match=r"no topic '/imu/other'; the bag has: /imu/data_raw \(sensor_msgs/msg/Imu\)"):
        io.read_imu(path, "/imu/other")
    with pytest.raises(io.BagError, match="is sensor_msgs/msg/Imu, expected geometry_msgs/msg/QuaternionStamped"):
        io.read_quaternions(path, "/imu/data_raw")


@pytest.mark.core
def test_missing_or_bad_file(tmp_path):
    with pytest.raises(io.BagError, match="no such file"):
        io.read_imu(tmp_path / "nothing")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not a bag")
    with pytest.raises(io.BagError, match="bad.mcap"):
        io.read_imu(bad)


@pytest.mark.core
def test_writer_refuses_existing_bag_and_bad_shapes(tmp_path):
    io.write_bag(tmp_path / "bag", imu={"/imu": _series(2)})
    with pytest.raises(io.BagError, match=r"exists already \(use --force to replace it\)"):
        io.BagWriter(tmp_path / "bag")
    with io.BagWriter(tmp_path / "b2") as w, pytest.raises(ValueError, match=r"gyro: expected shape \(2, 3\)"):
        w.write_imu("/imu", [0.0, 1.0], np.zeros((3, 3)), np.zeros((2, 3)))


@pytest.mark.core
def test_sidecar_files_are_what_is_not_the_bag_itself(tmp_path):
    bag = io.write_bag(tmp_path / "bag", imu={"/imu/data_raw": _series(3)}, storage="sqlite3")
    for name in ("ground_truth.yaml", "LICENSE", "bag_0.db3-wal", "old_0.mcap.zstd"):  # sqlite's WAL, a compressed file
        (bag / name).write_text("x")
    assert [p.name for p in sidecar_files(bag)] == ["LICENSE", "ground_truth.yaml"]
    assert sidecar_files(next(bag.glob("*.db3"))) == []  # a bare storage file has none
