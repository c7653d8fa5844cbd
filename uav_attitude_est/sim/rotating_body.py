"""An IMU turning about all three axes at a fixed point (no translation): exact rates and specific force.

R = Rz(yaw) Ry(pitch) Rx(roll) with smooth analytic angles, so the body rates are exact:
w = [roll' - yaw' sin(pitch), pitch' cos(roll) + yaw' cos(pitch) sin(roll),
     -pitch' sin(roll) + yaw' cos(pitch) cos(roll)], and the accelerometer reads R^T [0, 0, g].
The series' reference is the true IMU-to-world orientation R (FLU axes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.params import STANDARD_GRAVITY
from uav_attitude_est.core.series import ImuSeries


def rotating_body(
    rate_hz: float,
    duration: float,
    gyro_bias: ArrayLike = (0.0, 0.0, 0.0),
    amplitude: float = 0.4,
    speed: float = 1.0,
    time_offset: float = 0.0,
) -> ImuSeries:
    """Samples at `rate_hz` for `duration` s; `speed` scales every angular frequency (and rate).
    `time_offset` (s) evaluates the motion that much later than the sample stamps `t`."""
    t = np.arange(round(duration * rate_hz) + 1) / rate_hz
    stamps = t
    t = t + time_offset
    s = speed
    roll, roll_rate = amplitude * np.sin(0.7 * s * t), amplitude * 0.7 * s * np.cos(0.7 * s * t)
    pitch = 0.75 * amplitude * np.sin(0.5 * s * t + 1.0)
    pitch_rate = 0.75 * amplitude * 0.5 * s * np.cos(0.5 * s * t + 1.0)
    yaw, yaw_rate = 0.2 * s * t + 0.3 * np.sin(0.9 * s * t), 0.2 * s + 0.27 * s * np.cos(0.9 * s * t)
    rotation = Rotation.from_euler("ZYX", np.stack([yaw, pitch, roll], axis=-1))
    omega = np.stack(
        [
            roll_rate - yaw_rate * np.sin(pitch),
            pitch_rate * np.cos(roll) + yaw_rate * np.cos(pitch) * np.sin(roll),
            -pitch_rate * np.sin(roll) + yaw_rate * np.cos(pitch) * np.cos(roll),
        ],
        axis=-1,
    )
    accel = rotation.inv().apply([0.0, 0.0, STANDARD_GRAVITY])
    return ImuSeries(stamps, omega + np.asarray(gyro_bias), accel, reference=rotation.as_quat())
