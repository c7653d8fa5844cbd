"""Write a simulated run as a bag: IMU, ground-truth orientation and gyro bias, and its description."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from uav_attitude_est.data.bags import ImuSeries, write_bag
from uav_attitude_est.data.compact import compress_bag
from uav_attitude_est.data.groundtruth import (
    GYRO_BIAS_TOPIC,
    IMU_FRAME_ID,
    IMU_TOPIC,
    REFERENCE_TOPIC,
    write_description,
)
from uav_attitude_est.sim.simulate import SimulatedImu, description


def write_simulation(run: SimulatedImu, path: str | Path, compress: bool = True) -> Path:
    """A rosbag2 directory at `path` with `/imu/data_raw` (sensor_msgs/Imu), `/ground_truth/orientation`
    (QuaternionStamped, IMU-to-world) and `/ground_truth/gyro_bias` (Vector3Stamped) at every IMU stamp,
    and its `ground_truth.yaml`; mcap, zstd-compressed unless `compress` is False."""
    imu = ImuSeries(run.t, run.gyro, run.accel, IMU_FRAME_ID)
    bias = np.broadcast_to(run.gyro_bias, (len(run.t), 3))
    info = description(run)
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "bag" if compress else Path(path)
        write_bag(
            target,
            imu={IMU_TOPIC: imu},
            quaternions={REFERENCE_TOPIC: (run.t, run.q_true)},
            vectors={GYRO_BIAS_TOPIC: (run.t, bias)},
        )
        write_description(target, info)
        if compress:
            compress_bag(target, path, {"source": info["source"], "licence": info["licence"]})
    return Path(path)
