"""Per-axis Kalman filter for roll and pitch: seed section 2.1.1, eqs. (6)-(10).

Model per axis (roll about x, pitch about y): d(angle)/dt = w_m + w, y = angle_m + n, with
intensities Q (gyro, rad^2/s) and R (inclinometer, rad^2*s). The continuous-time Kalman filter
has the gain L = sqrt(Q / R) (eq. 4-5 with A = 0, C = 1) and is the complementary pair
(9)-(10): `L/(s + L)` on the inclinometer, `1/(s + L)` on the gyro rate.

Sampled form (per sample, dt from the stamps):
- prediction: the body-axes 'up' direction of the current roll and pitch is turned by the mean
  gyro rate over the interval (kinematics.py). Near hover this is the seed's `angle += w_m dt`;
  away from it, it is the exact roll/pitch kinematics, so large tilts and yaw rates do not leak
  into roll and pitch. Variance: `P += Q dt` (exact for A = 0).
- correction: `K = P / (P + R / dt)`, `angle += K (angle_m - angle)` with the roll innovation
  wrapped to [-pi, pi). For small `L dt`, K = 1 - exp(-L dt) + O((L dt)^3): the exact sampled
  continuous filter, whatever the rate. The steady-state gain is the CARE gain (design.py).
Gyro bias is not estimated: the `gyro_bias` parameter (a calibration) is subtracted.
"""

from __future__ import annotations

import numpy as np

from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.kinematics import njit
from uav_attitude_est.core.params import ScalarParams

# The mode's own parameters, after the common head of the parameter vector.
Q_ROLL, Q_PITCH, R_ROLL, R_PITCH, P0 = range(km.COMMON_SIZE, km.COMMON_SIZE + 5)
WORK_SHAPE = (0,)  # no scratch needed
STATE_SIZE = 2  # roll, pitch (FLU)


def pack_params(params: ScalarParams, head: np.ndarray) -> np.ndarray:
    return np.concatenate([head, params.angle_process_noise, params.measurement_noise, [params.initial_angle_variance]])


def set_state(x: np.ndarray, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the state with a given FLU attitude (the gyro bias stays the fixed parameter)."""
    x[0], x[1] = roll, pitch


@njit
def step(x, cov, memo, work, p, t, gyro, accel):
    """One sample; returns a kinematics status code (negative: refused, state unchanged)."""
    status, dt = km.prepare_inputs(memo, p, t, gyro, accel)
    a_now = memo[km.A_NOW]
    measured_roll, measured_pitch = km.flu_roll_pitch(a_now)
    if status == km.FIRST_SAMPLE:
        x[0], x[1] = measured_roll, measured_pitch
        cov[:, :] = 0.0
        cov[0, 0] = cov[1, 1] = p[P0]
    if status != km.UPDATED:
        return status
    rate = memo[km.W_MEAN]  # scratch: becomes the bias-corrected rate
    frd_sign = -1.0 if p[km.P_FRD] != 0.0 else 1.0
    gyro_bias = p[km.P_GYRO_BIAS]
    for i in range(3):
        rate[i] -= (1.0 if i == 0 else frd_sign) * gyro_bias[i]
    up = memo[km.A_MEAN]  # scratch
    km.flu_up_direction(x[0], x[1], up)
    km.rotate_gravity(rate, dt, up, up)
    predicted = km.flu_roll_pitch(up)
    measured = (measured_roll, measured_pitch)
    for axis in range(2):
        variance = cov[axis, axis] + p[Q_ROLL + axis] * dt
        gain = variance / (variance + p[R_ROLL + axis] / dt)
        x[axis] = predicted[axis] + gain * km.wrap_angle(measured[axis] - predicted[axis])
        cov[axis, axis] = (1.0 - gain) * variance
    x[0] = km.wrap_angle(x[0])
    return status


@njit
def read(x, cov, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    frd = p[km.P_FRD] != 0.0
    km.write_outputs(x[0], x[1], km.NOT_ESTIMATED, cov, frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def run_batch(x, cov, memo, work, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """`step` then `read` for every sample; returns (index, status) of the first refused one, or (-1, 0)."""
    for k in range(t.shape[0]):
        status = step(x, cov, memo, work, p, t[k], gyro[k], accel[k])
        if status < 0:
            return k, status
        read(x, cov, p, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])
    return -1, 0
