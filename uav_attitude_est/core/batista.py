"""Partial attitude and gyro-bias filter of Batista, Silvestre and Oliveira (2011), seed section 3.

State x = [x1, x2]: x1 the gravity reaction (what the accelerometer reads at rest, m/s^2) in
body axes, x2 the gyro bias (rad/s). With y = x1 measured, the system is linear time-varying,
eqs. (26)-(27):
    dx/dt = A(y, w_m) x,  A = [[-S(w_m), -S(y)], [0, 0]],   y = C x,  C = [I3, 0],
and the filter is the Kalman-Bucy filter of eqs. (28)-(30), with the Riccati sign corrected:
    dP/dt = A P + P A^T + Sigma - P C^T Theta^-1 C P,   L = P C^T Theta^-1,
    Sigma = diag(gravity_process_noise I3, bias_process_noise I3), Theta = accel_noise I3.

Sampled form (per sample, dt from the stamps; A held at the interval's mean gyro rate and mean
accelerometer reading, kinematics.py):
- prediction: F = exp(A dt) = [[R, -J S(y)], [0, I]] with R = exp(-S(w) dt) and
  J = int_0^dt exp(-S(w) s) ds in closed form; x <- F x; P <- F P F^T + (F Sigma F^T + Sigma) dt / 2
  (the trapezoidal rule for the process noise integral).
- correction: measurement a_k with variance Theta / dt; Joseph form for the covariance, so it
  stays symmetric positive definite.
Roll and pitch are those of x1 (eq. 2); their covariance is the first-order image of P[0:3, 0:3].
"""

from __future__ import annotations

import math

import numpy as np

from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.kinematics import njit
from uav_attitude_est.core.params import BatistaParams

SIGMA_GRAVITY, SIGMA_BIAS, THETA, P0_GRAVITY, P0_BIAS = range(km.COMMON_SIZE, km.COMMON_SIZE + 5)
STATE_SIZE = 6  # x1 (body-axes gravity reaction, FLU), x2 (gyro bias, FLU)


def pack_params(params: BatistaParams, head: np.ndarray) -> np.ndarray:
    return np.concatenate(
        [
            head,
            [params.gravity_process_noise, params.bias_process_noise, params.accel_noise],
            [params.initial_gravity_variance, params.initial_bias_variance],
        ]
    )


def set_state(x: np.ndarray, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the state with a given FLU attitude (x1 keeps the measured magnitude) and bias."""
    km.flu_up_direction(roll, pitch, x[0:3])
    x[0:3] *= accel_norm
    x[3:6] = gyro_bias


@njit
def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@njit
def _matmul(a, b):
    """a @ b for the small matrices here: plain loops, which compiled beat a BLAS call at this size."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for k in range(a.shape[1]):
            a_ik = a[i, k]
            for j in range(b.shape[1]):
                out[i, j] += a_ik * b[k, j]
    return out


@njit
def _matmul_transposed(a, b):
    """a @ b.T, plain loops."""
    out = np.zeros((a.shape[0], b.shape[0]))
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            total = 0.0
            for k in range(a.shape[1]):
                total += a[i, k] * b[j, k]
            out[i, j] = total
    return out


@njit
def _inverse_3x3(m):
    """Inverse of a 3x3 matrix by its adjugate (the innovation covariance, well conditioned)."""
    inv = np.empty((3, 3))
    inv[0, 0] = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    inv[0, 1] = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
    inv[0, 2] = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
    inv[1, 0] = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    inv[1, 1] = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
    inv[1, 2] = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
    inv[2, 0] = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    inv[2, 1] = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
    inv[2, 2] = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    det = m[0, 0] * inv[0, 0] + m[0, 1] * inv[1, 0] + m[0, 2] * inv[2, 0]
    return inv / det


@njit
def step(x, cov, memo, p, t, gyro, accel):
    """One sample; returns a kinematics status code (negative: refused, state unchanged)."""
    status, dt = km.prepare_inputs(memo, p, t, gyro, accel)
    a_now = memo[km.A_NOW]
    if status == km.FIRST_SAMPLE:
        frd_sign = -1.0 if p[km.P_FRD] != 0.0 else 1.0
        gyro_bias = p[km.P_GYRO_BIAS]
        x[0:3] = a_now
        x[3], x[4], x[5] = gyro_bias[0], frd_sign * gyro_bias[1], frd_sign * gyro_bias[2]
        cov[:, :] = 0.0
        for i in range(3):
            cov[i, i], cov[3 + i, 3 + i] = p[P0_GRAVITY], p[P0_BIAS]
    if status != km.UPDATED:
        return status
    # F = exp(A dt), eq. (26) with A held over the interval
    transition = np.eye(6)
    rotation, integral = transition[0:3, 0:3], np.empty((3, 3))
    km.rotation_and_integral(memo[km.W_MEAN], dt, rotation, integral)
    transition[0:3, 3:6] = -_matmul(integral, _skew(memo[km.A_MEAN]))
    x[:] = _matmul(transition, x.reshape(6, 1)).ravel()
    sigma = np.zeros((6, 6))
    for i in range(3):
        sigma[i, i], sigma[3 + i, 3 + i] = p[SIGMA_GRAVITY], p[SIGMA_BIAS]
    propagated = _matmul_transposed(_matmul(transition, cov), transition)
    noise = _matmul_transposed(_matmul(transition, sigma), transition) + sigma
    predicted = propagated + noise * (0.5 * dt)
    # Correction with y = a_k, C = [I3, 0], measurement variance Theta / dt
    measurement_variance = p[THETA] / dt
    innovation_cov = predicted[0:3, 0:3] + measurement_variance * np.eye(3)
    gain = _matmul(predicted[:, 0:3], _inverse_3x3(innovation_cov))
    x += _matmul(gain, (a_now - x[0:3]).reshape(3, 1)).ravel()
    i_minus_kc = np.eye(6)
    i_minus_kc[:, 0:3] -= gain
    updated = _matmul_transposed(_matmul(i_minus_kc, predicted), i_minus_kc)
    updated += measurement_variance * _matmul_transposed(gain, gain)
    cov[:, :] = 0.5 * (updated + updated.T)
    return status


@njit
def read(x, cov, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    gx, gy, gz = x[0], x[1], x[2]
    roll, pitch = km.flu_roll_pitch(x[0:3])
    # Jacobian of (roll, pitch) = (atan2(gy, gz), atan2(-gx, h)), h = |(gy, gz)|, with respect to x1
    h2 = gy * gy + gz * gz
    h = math.sqrt(h2)
    n2 = gx * gx + h2
    jacobian = np.zeros((2, 3))
    if h2 > 0.0:
        jacobian[0, 1], jacobian[0, 2] = gz / h2, -gy / h2
        jacobian[1, 0], jacobian[1, 1], jacobian[1, 2] = -h / n2, gx * gy / (h * n2), gx * gz / (h * n2)
    tilt_cov = _matmul_transposed(_matmul(jacobian, cov[0:3, 0:3]), jacobian)
    tilt_cov = 0.5 * (tilt_cov + tilt_cov.T)  # exactly symmetric, as a covariance message must be
    frd = p[km.P_FRD] != 0.0
    km.write_outputs(roll, pitch, x[3:6], tilt_cov, frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def run_batch(x, cov, memo, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """`step` then `read` for every sample; returns (index, status) of the first refused one, or (-1, 0)."""
    for k in range(t.shape[0]):
        status = step(x, cov, memo, p, t[k], gyro[k], accel[k])
        if status < 0:
            return k, status
        read(x, cov, p, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])
    return -1, 0
