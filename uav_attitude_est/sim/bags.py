"""Write a simulated run as a bag: IMU, ground-truth orientation and gyro bias, and its description."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uav_attitude_est.data.bags import write_bag
from uav_attitude_est.data.groundtruth import DESCRIPTION_FILE, description_yaml
from uav_attitude_est.data.topics import GYRO_BIAS_TOPIC, IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.sim.simulate import Simulation, description


def write_simulation(run: Simulation, path: str | Path, compress: bool = True, force: bool = False) -> Path:
    """A rosbag2 directory at `path` with `/imu/data_raw` (sensor_msgs/Imu), `/ground_truth/orientation`
    (QuaternionStamped, IMU-to-world) and `/ground_truth/gyro_bias` (Vector3Stamped) at every IMU stamp,
    and its `ground_truth.yaml`; mcap, zstd-compressed unless `compress` is False; an existing bag is
    replaced only with `force`."""
    t = run.imu.t
    bias = np.broadcast_to(run.gyro_bias, (len(t), 3))
    info = description(run)
    return write_bag(
        path,
        imu={IMU_TOPIC: run.imu},
        quaternions={REFERENCE_TOPIC: (t, run.imu.reference)},
        vectors={GYRO_BIAS_TOPIC: (t, bias)},
        files={DESCRIPTION_FILE: description_yaml(info)},
        force=force,
        compress=compress,
        custom_data={"source": info["source"], "licence": info["licence"]},
    )
