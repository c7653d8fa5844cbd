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


# Scratch matrices of a step, preallocated by the caller (`work`): nothing is allocated per sample.
TRANSITION, PRODUCT, PREDICTED, GAIN, SMALL = range(5)
WORK_SHAPE = (5, 6, 6)


@njit
def _matmul_into(a, b, out):
    """out = a @ b for the small matrices here (loops beat a BLAS call at this size); out must not alias a, b."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            total = 0.0
            for k in range(a.shape[1]):
                total += a[i, k] * b[k, j]
            out[i, j] = total


@njit
def _matmul_transposed_into(a, b, out):
    """out = a @ b.T; out must not alias a or b."""
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            total = 0.0
            for k in range(a.shape[1]):
                total += a[i, k] * b[j, k]
            out[i, j] = total


@njit
def _inverse_3x3_into(m, inv):
    """Inverse of a 3x3 matrix by its adjugate (the innovation covariance, well conditioned)."""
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
    for i in range(3):
        for j in range(3):
            inv[i, j] /= det


@njit
def step(x, cov, memo, work, p, t, gyro, accel):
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
    transition, product, predicted, gain = work[TRANSITION], work[PRODUCT], work[PREDICTED], work[GAIN, :, 0:3]
    integral, skew_y, inverse = work[SMALL, 0:3, 0:3], work[SMALL, 3:6, 3:6], work[SMALL, 0:3, 3:6]
    # F = exp(A dt) = [[R, -J S(y)], [0, I]]: eq. (26) with A held over the interval
    transition[:, :] = 0.0
    for i in range(3, 6):
        transition[i, i] = 1.0
    km.rotation_and_integral(memo[km.W_MEAN], dt, transition[0:3, 0:3], integral)
    y = memo[km.A_MEAN]
    skew_y[0, 0], skew_y[0, 1], skew_y[0, 2] = 0.0, -y[2], y[1]
    skew_y[1, 0], skew_y[1, 1], skew_y[1, 2] = y[2], 0.0, -y[0]
    skew_y[2, 0], skew_y[2, 1], skew_y[2, 2] = -y[1], y[0], 0.0
    _matmul_into(integral, skew_y, transition[0:3, 3:6])
    for i in range(3):
        for j in range(3, 6):
            transition[i, j] = -transition[i, j]
    # x <- F x (the bias rows of F are the identity)
    x1 = work[GAIN, 0, 3:6]  # scratch, before the gain is computed
    for i in range(3):
        total = 0.0
        for j in range(6):
            total += transition[i, j] * x[j]
        x1[i] = total
    x[0:3] = x1
    # P- = F P F^T + (F Sigma F^T + Sigma) dt / 2, Sigma = diag(sigma_g I3, sigma_b I3)
    _matmul_into(transition, cov, product)
    _matmul_transposed_into(product, transition, predicted)
    sigma_g, sigma_b = p[SIGMA_GRAVITY], p[SIGMA_BIAS]
    for i in range(6):
        for j in range(6):
            total = 0.0
            for k in range(6):
                total += transition[i, k] * (sigma_g if k < 3 else sigma_b) * transition[j, k]
            if i == j:
                total += sigma_g if i < 3 else sigma_b
            predicted[i, j] += 0.5 * dt * total
    # Correction with y = a_k, C = [I3, 0], measurement variance Theta / dt
    measurement_variance = p[THETA] / dt
    innovation_cov = product[0:3, 0:3]  # scratch
    for i in range(3):
        for j in range(3):
            innovation_cov[i, j] = predicted[i, j] + (measurement_variance if i == j else 0.0)
    _inverse_3x3_into(innovation_cov, inverse)
    _matmul_into(predicted[:, 0:3], inverse, gain)
    r0, r1, r2 = a_now[0] - x[0], a_now[1] - x[1], a_now[2] - x[2]
    for i in range(6):
        x[i] += gain[i, 0] * r0 + gain[i, 1] * r1 + gain[i, 2] * r2
    # Joseph form: P = (I - K C) P- (I - K C)^T + (Theta / dt) K K^T, then exactly symmetric
    i_minus_kc = transition  # F is no longer needed
    i_minus_kc[:, :] = 0.0
    for i in range(6):
        i_minus_kc[i, i] = 1.0
        for j in range(3):
            i_minus_kc[i, j] -= gain[i, j]
    _matmul_into(i_minus_kc, predicted, product)
    _matmul_transposed_into(product, i_minus_kc, cov)
    for i in range(6):
        for j in range(i, 6):
            value = 0.5 * (cov[i, j] + cov[j, i])
            value += measurement_variance * (
                gain[i, 0] * gain[j, 0] + gain[i, 1] * gain[j, 1] + gain[i, 2] * gain[j, 2]
            )
            cov[i, j] = cov[j, i] = value
    return status


@njit
def read(x, cov, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    gx, gy, gz = x[0], x[1], x[2]
    roll, pitch = km.flu_roll_pitch(x[0:3])
    # Jacobian of (roll, pitch) = (atan2(gy, gz), atan2(-gx, h)), h = |(gy, gz)|, with respect to x1
    h2 = gy * gy + gz * gz
    h = math.sqrt(h2)
    n2 = gx * gx + h2
    if h2 > 0.0:
        j_roll = (0.0, gz / h2, -gy / h2)
        j_pitch = (-h / n2, gx * gy / (h * n2), gx * gz / (h * n2))
    else:
        j_roll = j_pitch = (0.0, 0.0, 0.0)
    t00 = t01 = t10 = t11 = 0.0
    for i in range(3):
        for k in range(3):
            c = cov[i, k]
            t00 += j_roll[i] * c * j_roll[k]
            t01 += j_roll[i] * c * j_pitch[k]
            t10 += j_pitch[i] * c * j_roll[k]
            t11 += j_pitch[i] * c * j_pitch[k]
    # into out_cov, exactly symmetric; write_outputs then only applies the frame's signs in place
    out_cov[0, 0], out_cov[1, 1] = t00, t11
    out_cov[0, 1] = out_cov[1, 0] = 0.5 * (t01 + t10)
    frd = p[km.P_FRD] != 0.0
    km.write_outputs(roll, pitch, x[3:6], out_cov, frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def run_batch(x, cov, memo, work, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """`step` then `read` for every sample; returns (index, status) of the first refused one, or (-1, 0)."""
    for k in range(t.shape[0]):
        status = step(x, cov, memo, work, p, t[k], gyro[k], accel[k])
        if status < 0:
            return k, status
        read(x, cov, p, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])
    return -1, 0
