"""Roll and pitch from the accelerometer, seed eqs. (1)-(2), and its bias calibration (section 1.4).

At rest or in steady hover the accelerometer measures the reaction to gravity (specific force).
In the seed's FRD axes, eq. (1): `a = -g [-sin(pitch), cos(pitch) sin(roll), cos(pitch) cos(roll)]`.
Eq. (2) writes `pitch = arcsin(a_x / |a|)` and `roll = arctan(a_y / a_z)`; here the same angles are
taken with atan2, which is defined over the full circle and never divides by zero (a zero
vector gives zero angles).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_attitude_est.core.frames import check_imu_frame
from uav_attitude_est.core.params import STANDARD_GRAVITY


def roll_pitch_from_accel(accel: ArrayLike, imu_frame: str = "flu") -> tuple[NDArray, NDArray]:
    """Roll and pitch (rad) of accelerometer samples (..., 3), m/s^2.

    FLU (REP-103): `roll = atan2(a_y, a_z)`, `pitch = atan2(-a_x, sqrt(a_y^2 + a_z^2))`.
    FRD (seed eq. 2): the same after turning the axes into FLU, with pitch positive nose up.
    """
    a = np.asarray(accel, dtype=float)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    if check_imu_frame(imu_frame) == "frd":  # FLU_FROM_FRD_MATRIX, as signs
        ay, az = -ay, -az
    roll = np.arctan2(ay, az)
    pitch = np.arctan2(-ax, np.hypot(ay, az))
    return roll, (-pitch if imu_frame == "frd" else pitch)


def level_gravity_reading(imu_frame: str = "flu", gravity: float = STANDARD_GRAVITY) -> NDArray[np.float64]:
    """What an ideal accelerometer reads when level at rest: +g on z (FLU) or -g on z (FRD)."""
    return np.array([0.0, 0.0, gravity if check_imu_frame(imu_frame) == "flu" else -gravity])


def accel_bias_from_window(
    mean_accel: ArrayLike, imu_frame: str = "flu", gravity: float = STANDARD_GRAVITY
) -> NDArray[np.float64]:
    """Accelerometer bias from its mean over a window level at rest or in hover (section 1.4).

    The seed subtracts Experiment C's mean and adds back the expected gravity on z, so that the
    calibrated mean reads exactly `level_gravity_reading`: the mean error is removed while the
    gravity magnitude is kept. Subtract the result from every sample.
    """
    return np.asarray(mean_accel, dtype=float) - level_gravity_reading(imu_frame, gravity)
