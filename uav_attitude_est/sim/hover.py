"""A simulated hover with translational bursts and a gyro bias: issue 8's bias case (test_accuracy.py,
benchmarks/batista_grid.py)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.params import STANDARD_GRAVITY as GRAVITY
from uav_attitude_est.sim.experiments import SENSORS_C

RATE = 100.0  # Hz


def hover_with_bursts(
    gyro_bias: ArrayLike,
    seed: int,
    duration: float = 60.0,
    burst: float = 1.0,
    burst_time: float = 1.0,
    period: float = 6.0,
) -> tuple:
    """Hover (FLU IMU): a slow 3 deg tilt oscillation, yawing at 0.2 rad/s; every `period` s (from
    2 s into it) a horizontal translational burst (`burst_time` s at `burst` m/s^2, `burst_time` s at
    -burst, attitude unchanged: the worst case for an accelerometer, whose angle is then off by about
    6 deg at 1 m/s^2; seconds long, a sustained acceleration); the seed's Experiment C sensor noise
    (hover, section 1.3) and a constant gyro bias. The gyro outputs the mean rate over the interval
    ending at each stamp, as MEMS IMUs do. Returns t, gyro, accel, true IMU-to-world quaternions."""
    t = np.arange(int(duration * RATE)) / RATE
    roll = math.radians(3.0) * np.sin(2 * np.pi * t / 7.0)
    pitch = math.radians(3.0) * np.sin(2 * np.pi * t / 11.0 + 1.0)
    attitude = Rotation.from_euler("ZYX", np.stack([0.2 * t, pitch, roll], axis=-1))
    mean_rate = (attitude[:-1].inv() * attitude[1:]).as_rotvec() * RATE
    omega = np.vstack([mean_rate[:1], mean_rate])
    phase, burst_index = t % period, np.floor(t / period)
    direction = np.stack([np.cos(1.3 * burst_index), np.sin(1.3 * burst_index), np.zeros_like(t)], axis=-1)
    first, second = (
        (phase >= 2.0) & (phase < 2.0 + burst_time),
        (phase >= 2.0 + burst_time) & (phase < 2.0 + 2 * burst_time),
    )
    push = np.where(first, burst, np.where(second, -burst, 0.0))
    linear_acceleration = direction * push[:, None]
    sensors = SENSORS_C.in_frame("flu")
    rng = np.random.default_rng(seed)
    gyro = omega + np.asarray(gyro_bias) + rng.multivariate_normal(np.zeros(3), np.asarray(sensors.gyro_cov), len(t))
    accel = attitude.inv().apply(linear_acceleration + [0.0, 0.0, GRAVITY])
    accel += rng.multivariate_normal(np.zeros(3), np.asarray(sensors.accel_cov), len(t))
    return t, gyro, accel, attitude.as_quat()
