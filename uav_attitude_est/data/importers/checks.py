"""Does a recording's reference rotate IMU vectors into a z-up world? (`frame_check`, run by `import`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.rotations import quaternion_conjugate, quaternion_multiply, rotate_to_imu
from uav_attitude_est.data.importers.base import Recording


@dataclass(frozen=True)
class FrameCheck:
    """Agreement of the IMU and reference frames (degrees; see `frame_check`)."""

    rest_samples: int
    up_angle_at_rest_deg: float  # median angle between accel and R_ref^T e_z at rest
    rate_lag_samples: int  # lag of the gyro against the reference's body rates (best correlation)
    rate_correlation: float  # correlation at that lag
    rate_correlation_conjugate: float  # same with the reference conjugated (wrong direction): should be worse


def frame_check(rec: Recording, rest_gyro: float = 0.05, max_lag: int = 5) -> FrameCheck:
    """Check that `q_ref` rotates IMU vectors into a z-up world.

    At rest (|gyro| < `rest_gyro` rad/s) the accelerometer reads +g along world up, expressed in IMU axes
    `R_ref^T [0, 0, 1]`. And the reference's body rates, `log(R_k^T R_k+1) / dt`, correlate with the gyro;
    the lag of the best correlation (in samples, positive when the reference leads the IMU) is returned.
    """
    q_ref = rec.reference_at_imu()
    if q_ref is None:
        raise ValueError(f"{rec.name}: no reference to check")
    ok = np.all(np.isfinite(q_ref), axis=1)
    up = rotate_to_imu(np.where(ok[:, None], q_ref, [0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, 1.0])
    direction = rec.imu.accel / np.linalg.norm(rec.imu.accel, axis=1, keepdims=True)
    rest = ok & (np.linalg.norm(rec.imu.gyro, axis=1) < rest_gyro)
    angle = np.degrees(np.arccos(np.clip(np.sum(up * direction, axis=1), -1.0, 1.0)))
    best = (0, -np.inf)
    correlations = {}
    for conjugate in (False, True):
        q = quaternion_conjugate(q_ref) if conjugate else q_ref
        rates = _body_rates(rec.imu.t, q)
        for lag in range(-max_lag, max_lag + 1):
            # reference interval k..k+1 against gyro sample k + 1 + lag: lag > 0 when the reference leads
            g = np.roll(rec.imu.gyro, -lag, axis=0)[1:]
            valid = np.all(np.isfinite(rates), axis=1)
            valid[: abs(lag) + 1] = False
            valid[len(valid) - abs(lag) - 1 :] = False
            with np.errstate(invalid="ignore", divide="ignore"):  # no rotation at all: no correlation (NaN)
                c = float(np.corrcoef(rates[valid].ravel(), g[valid].ravel())[0, 1])
            correlations[(conjugate, lag)] = c
            if not conjugate and c > best[1]:
                best = (lag, c)
    return FrameCheck(
        rest_samples=int(rest.sum()),
        up_angle_at_rest_deg=float(np.median(angle[rest])) if rest.any() else float("nan"),
        rate_lag_samples=best[0],
        rate_correlation=best[1],
        rate_correlation_conjugate=correlations[(True, best[0])],
    )


def _body_rates(t: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Body rates (rad/s) between consecutive IMU-to-world quaternions: rotation vector of q_k^-1 q_k+1 / dt."""
    d = quaternion_multiply(quaternion_conjugate(q[:-1]), q[1:])
    d = np.where(d[:, 3:] < 0, -d, d)
    vector_norm = np.linalg.norm(d[:, :3], axis=1)
    angle = 2.0 * np.arctan2(vector_norm, d[:, 3])
    scale = np.where(vector_norm > 1e-12, angle / np.maximum(vector_norm, 1e-300), 2.0)
    return d[:, :3] * scale[:, None] / np.diff(t)[:, None]
