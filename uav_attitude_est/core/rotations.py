"""Quaternions and frame conventions (REP-103 / REP-145).

Quaternions are scalar-last `(x, y, z, w)`, as in ROS messages and scipy. An attitude quaternion
rotates vectors from the IMU frame into a gravity-aligned world frame with z up, exactly like
`sensor_msgs/Imu.orientation`. Yaw is not observable from an IMU without a magnetometer: the tilt
quaternions built here have zero yaw in the ZYX (yaw-pitch-roll) sense.

IMU frames 'flu' and 'frd', and the rotation between them: `core.frames`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_attitude_est.core.frames import attitude_in_frame, check_imu_frame
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel


def quaternion_multiply(q: ArrayLike, r: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product `q * r` of scalar-last quaternions (broadcasting over leading axes)."""
    q = np.asarray(q, dtype=float)
    r = np.asarray(r, dtype=float)
    qv, qw = q[..., :3], q[..., 3:]
    rv, rw = r[..., :3], r[..., 3:]
    vector = qw * rv + rw * qv + np.cross(qv, rv)
    scalar = qw * rw - np.sum(qv * rv, axis=-1, keepdims=True)
    return np.concatenate([vector, scalar], axis=-1)


def quaternion_conjugate(q: ArrayLike) -> NDArray[np.float64]:
    q = np.array(q, dtype=float)
    q[..., :3] *= -1.0
    return q


def rotate_to_imu(q: ArrayLike, world_vector: ArrayLike) -> NDArray[np.float64]:
    """World vector expressed in IMU axes, `R(q)^T v`, for IMU-to-world quaternions q (..., 4)."""
    q = np.asarray(q, dtype=float)
    v = np.broadcast_to(np.asarray(world_vector, dtype=float), q.shape[:-1] + (3,))
    qv, qw = -q[..., :3], q[..., 3:]  # the conjugate rotates world into IMU
    t = 2.0 * np.cross(qv, v)
    return v + qw * t + np.cross(qv, t)


def tilt_quaternion(roll: ArrayLike, pitch: ArrayLike, imu_frame: str = "flu") -> NDArray[np.float64]:
    """IMU-to-world quaternion (..., 4) of the given roll and pitch (rad), yaw zero (ZYX)."""
    roll = np.asarray(roll, dtype=float)
    pitch = np.asarray(pitch, dtype=float)
    if check_imu_frame(imu_frame) == "frd":
        pitch = -pitch
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    return attitude_in_frame(np.stack([sr * cp, cr * sp, -sr * sp, cr * cp], axis=-1), imu_frame)


def roll_pitch_from_quaternion(q: ArrayLike, imu_frame: str = "flu") -> tuple[NDArray, NDArray]:
    """Roll and pitch (rad) of IMU-to-world quaternions, in the convention of `imu_frame`.

    Uses the direction of 'up' in IMU axes, which is what an accelerometer at rest measures, so
    it agrees with the inclinometer (eqs. 1-2) by construction and does not depend on yaw.
    """
    up_in_imu = rotate_to_imu(q, [0.0, 0.0, 1.0])
    return roll_pitch_from_accel(up_in_imu, imu_frame)


def inclination_error(q_est: ArrayLike, q_ref: ArrayLike) -> NDArray[np.float64]:
    """Inclination error (rad) between IMU-to-world quaternions, BROAD's definition.

    `d = q_est * conj(q_ref)` is the error rotation in the world frame; its rotation about the
    vertical (heading) is removed: `err = 2 acos(sqrt(d_w^2 + d_z^2))`, with `d` normalised first: a
    reference a little off the unit sphere (a recording's own quaternions, norm 1.0005) would otherwise
    scale `sqrt(d_w^2 + d_z^2)` and clip every error below a few degrees to zero.
    """
    d = quaternion_multiply(q_est, quaternion_conjugate(q_ref))
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    cos_half = np.sqrt(d[..., 3] ** 2 + d[..., 2] ** 2)
    return 2.0 * np.arccos(np.clip(cos_half, 0.0, 1.0))
