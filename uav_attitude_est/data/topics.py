"""Topic names and frame ids: the one place the nodes, the bag tools, the importers and the simulator
take them from. Plain strings, no ROS import (the nodes import this module; test/test_layers.py).

Node topics are relative (the node's namespace; remap them with `--ros-args -r imu/data_raw:=/my/imu`);
in a bag, and for a node in the root namespace, they are the absolute names (`absolute`).
"""

from __future__ import annotations

# kf_estimator, inclinometer, imu_characterizer: input
IMU_INPUT = "imu/data_raw"  # sensor_msgs/Imu, raw gyro and accelerometer
# kf_estimator: outputs
ATTITUDE = "attitude_est"  # geometry_msgs/QuaternionStamped
GYRO_BIAS = "gyro_bias"  # geometry_msgs/Vector3Stamped
IMU_OUTPUT = "imu/data"  # sensor_msgs/Imu with orientation
ROLL_PITCH = "roll_pitch"  # geometry_msgs/Vector3Stamped
# inclinometer: outputs, private (`/inclinometer/roll_pitch`, `/inclinometer/tilt`)
INCLINOMETER_ROLL_PITCH = "~/roll_pitch"
INCLINOMETER_TILT = "~/tilt"


def absolute(name: str) -> str:
    """Absolute topic name of a node topic, for a node in the root namespace."""
    return "/" + name


# in bags: the IMU (as a node in the root namespace reads it) and the ground truth of simulations and imports
IMU_TOPIC = absolute(IMU_INPUT)
REFERENCE_TOPIC = "/ground_truth/orientation"  # geometry_msgs/QuaternionStamped, IMU to z-up world
GYRO_BIAS_TOPIC = "/ground_truth/gyro_bias"  # geometry_msgs/Vector3Stamped, rad/s, IMU axes

# header frame ids
IMU_FRAME_ID = "imu_link"  # of the IMU samples the package writes (simulations, imports)
WORLD_FRAME_ID = "world"  # the gravity-aligned, z-up frame orientations rotate into
# in bags imported from PX4 logs: PX4's own estimate (a reference, not truth) and the IMU's clipping flags
PX4_ATTITUDE_TOPIC = "/px4/vehicle_attitude"  # geometry_msgs/QuaternionStamped, IMU (FLU) to ENU
CLIPPING_TOPICS = {"accel": "/imu/clipping/accel", "gyro": "/imu/clipping/gyro"}  # Vector3Stamped, 1 per axis
