"""Write a simulated run as a bag: IMU, ground-truth orientation and gyro bias, and its description."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from uav_attitude_est.data.bags import write_bag
from uav_attitude_est.data.compact import compress_bag
from uav_attitude_est.data.groundtruth import write_description
from uav_attitude_est.data.topics import GYRO_BIAS_TOPIC, IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.sim.simulate import Simulation, description


def write_simulation(run: Simulation, path: str | Path, compress: bool = True) -> Path:
    """A rosbag2 directory at `path` with `/imu/data_raw` (sensor_msgs/Imu), `/ground_truth/orientation`
    (QuaternionStamped, IMU-to-world) and `/ground_truth/gyro_bias` (Vector3Stamped) at every IMU stamp,
    and its `ground_truth.yaml`; mcap, zstd-compressed unless `compress` is False."""
    t = run.imu.t
    bias = np.broadcast_to(run.gyro_bias, (len(t), 3))
    info = description(run)
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "bag" if compress else Path(path)
        write_bag(
            target,
            imu={IMU_TOPIC: run.imu},
            quaternions={REFERENCE_TOPIC: (t, run.imu.reference)},
            vectors={GYRO_BIAS_TOPIC: (t, bias)},
        )
        write_description(target, info)
        if compress:
            compress_bag(target, path, {"source": info["source"], "licence": info["licence"]})
    return Path(path)
