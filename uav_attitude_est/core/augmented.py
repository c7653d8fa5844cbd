"""Angle and gyro-bias Kalman filter per axis: seed sections 2.1.4 and 2.2.4, eqs. (11)-(13), (23)-(25).

Model per axis, state x = [angle, b] (roll with the x-gyro bias, pitch with the y-gyro bias):
    d/dt [angle, b] = [[0, -1], [0, 0]] [angle, b] + [1, 0] w_m + noise,    y = [1, 0] x + n,
with intensities Q = diag(q_angle, q_bias) (rad^2/s, rad^2/s^3) and R (rad^2*s). Its stationary
gain is the CARE solution (design.py; [sqrt(3), -1] for Q = I, R = 1) and the complementary pair
(18). The z-gyro bias is not observable from gravity: the `gyro_bias` parameter's z is used.

Sampled form (per sample, dt from the stamps):
- prediction: the mean gyro rate minus the bias estimate turns the body-axes 'up' direction
  (kinematics.py; the seed's `angle += (w_m - b) dt` near hover); the covariance uses the
  exact transition F = [[1, -dt], [0, 1]] and the exact process noise of the white-noise model
      Qd = [[q_angle dt + q_bias dt^3/3, -q_bias dt^2/2], [-q_bias dt^2/2, q_bias dt]].
- correction: H = [1, 0], measurement variance R / dt, roll innovation wrapped to [-pi, pi).
"""

from __future__ import annotations

import numpy as np

from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.kinematics import njit
from uav_attitude_est.core.params import AugmentedParams

QA_ROLL, QA_PITCH, QB_ROLL, QB_PITCH, R_ROLL, R_PITCH, P0_ANGLE, P0_BIAS = range(km.COMMON_SIZE, km.COMMON_SIZE + 8)
WORK_SHAPE = (0,)  # no scratch needed
STATE_SIZE = 4  # roll, pitch, x-gyro bias, y-gyro bias (FLU)


def pack_params(params: AugmentedParams, head: np.ndarray) -> np.ndarray:
    return np.concatenate(
        [
            head,
            params.angle_process_noise,
            params.bias_process_noise,
            params.measurement_noise,
            [params.initial_angle_variance, params.initial_bias_variance],
        ]
    )


def set_state(x: np.ndarray, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the state with a given FLU attitude and x/y gyro bias."""
    x[0], x[1], x[2], x[3] = roll, pitch, gyro_bias[0], gyro_bias[1]


@njit
def step(x, cov, memo, work, p, t, gyro, accel):
    """One sample; `cov[axis]` is the 2x2 covariance of (angle, bias) of that axis."""
    status, dt = km.prepare_inputs(memo, p, t, gyro, accel)
    a_now = memo[km.A_NOW]
    measured_roll, measured_pitch = km.flu_roll_pitch(a_now)
    frd_sign = -1.0 if p[km.P_FRD] != 0.0 else 1.0
    gyro_bias = p[km.P_GYRO_BIAS]
    if status == km.FIRST_SAMPLE:
        x[0], x[1] = measured_roll, measured_pitch
        x[2], x[3] = gyro_bias[0], frd_sign * gyro_bias[1]
        cov[:, :, :] = 0.0
        for axis in range(2):
            cov[axis, 0, 0], cov[axis, 1, 1] = p[P0_ANGLE], p[P0_BIAS]
    if status != km.UPDATED:
        return status
    rate = memo[km.W_MEAN]  # scratch: becomes the bias-corrected rate
    rate[0] -= x[2]
    rate[1] -= x[3]
    rate[2] -= frd_sign * gyro_bias[2]
    up = memo[km.A_MEAN]  # scratch
    km.flu_up_direction(x[0], x[1], up)
    km.rotate_gravity(rate, dt, up, up)
    predicted = km.flu_roll_pitch(up)
    measured = (measured_roll, measured_pitch)
    for axis in range(2):
        c = cov[axis]
        q_angle, q_bias = p[QA_ROLL + axis], p[QB_ROLL + axis]
        # P- = F P F^T + Qd
        p00 = c[0, 0] - 2.0 * dt * c[0, 1] + dt * dt * c[1, 1] + q_angle * dt + q_bias * dt**3 / 3.0
        p01 = c[0, 1] - dt * c[1, 1] - q_bias * dt * dt / 2.0
        p11 = c[1, 1] + q_bias * dt
        innovation_variance = p00 + p[R_ROLL + axis] / dt
        gain_angle, gain_bias = p00 / innovation_variance, p01 / innovation_variance
        innovation = km.wrap_angle(measured[axis] - predicted[axis])
        x[axis] = predicted[axis] + gain_angle * innovation
        x[2 + axis] += gain_bias * innovation
        # P = P- - K S K^T, written so that it stays symmetric
        c[0, 0] = p00 - gain_angle * p00
        c[0, 1] = c[1, 0] = p01 - gain_angle * p01
        c[1, 1] = p11 - gain_bias * p01
    x[0] = km.wrap_angle(x[0])
    return status


@njit
def read(x, cov, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    # FLU values into the outputs first; write_outputs then only applies the frame's signs in place
    out_bias[0], out_bias[1], out_bias[2] = x[2], x[3], np.nan
    out_cov[0, 0], out_cov[1, 1] = cov[0, 0, 0], cov[1, 0, 0]
    out_cov[0, 1] = out_cov[1, 0] = 0.0
    frd = p[km.P_FRD] != 0.0
    km.write_outputs(x[0], x[1], out_bias, out_cov, frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def run_batch(x, cov, memo, work, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """`step` then `read` for every sample; returns (index, status) of the first refused one, or (-1, 0)."""
    for k in range(t.shape[0]):
        status = step(x, cov, memo, work, p, t[k], gyro[k], accel[k])
        if status < 0:
            return k, status
        read(x, cov, p, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])
    return -1, 0
