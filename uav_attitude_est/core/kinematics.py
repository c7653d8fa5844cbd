"""Compiled building blocks shared by the filters: inputs, rotations, outputs.

Every function here is compiled with numba (`njit`, cached on disk) and works on small float64
arrays in place, allocating nothing (batista's scratch matrices are preallocated with the filter,
its `work` array). Set `NUMBA_DISABLE_JIT=1` to run them as
plain Python (for debugging). Each filter module repeats the same short `run_batch` loop over
its own `step` and `read`: numba does not cache a compiled loop that takes the step function as an
argument, and recompiling it in every process would cost seconds.

Discretization, common to all filters (see each filter for its covariance):
- Sample k carries the stamp t_k, the gyro rate w_k and the specific force a_k measured at t_k.
- The interval (t_{k-1}, t_k] is propagated with the mean rate `(w_{k-1} + w_k) / 2` (the
  trapezoidal rule: second-order accurate, so rate independent; applying w_k alone to the whole
  interval lags by dt/2), held constant so the rotation over the interval is exact.
- The accelerometer measurement a_k corrects the state at t_k.
"""

from __future__ import annotations

import math

import numba
import numpy as np

njit = numba.njit(cache=True, nogil=True)

# Gyro bias output of a mode that does not estimate it (a compile-time constant for numba).
NOT_ESTIMATED = np.full(3, np.nan)

# Below this rotation angle (rad) over one step, series replace the closed forms (no 0/0).
_SMALL_ANGLE = 1e-4


@njit
def rotate_gravity(rate, dt, v, out):
    """A world-fixed vector in body axes after turning at constant `rate` (rad/s) for `dt` s.

    Solves dv/dt = -S(rate) v (seed eq. 26, first block) exactly: v(dt) = exp(-S(rate) dt) v,
    by Rodrigues' formula. `out` may be `v`.
    """
    ux, uy, uz = -rate[0] * dt, -rate[1] * dt, -rate[2] * dt
    angle = math.sqrt(ux * ux + uy * uy + uz * uz)
    if angle < _SMALL_ANGLE:
        s, c = 1.0 - angle * angle / 6.0, 0.5 - angle * angle / 24.0
    else:
        s, c = math.sin(angle) / angle, (1.0 - math.cos(angle)) / (angle * angle)
    # u x v and u x (u x v)
    cx, cy, cz = uy * v[2] - uz * v[1], uz * v[0] - ux * v[2], ux * v[1] - uy * v[0]
    ccx, ccy, ccz = uy * cz - uz * cy, uz * cx - ux * cz, ux * cy - uy * cx
    out0, out1, out2 = v[0] + s * cx + c * ccx, v[1] + s * cy + c * ccy, v[2] + s * cz + c * ccz
    out[0], out[1], out[2] = out0, out1, out2


@njit
def rotation_and_integral(rate, dt, rotation, integral):
    """`exp(-S(rate) dt)` and its integral over [0, dt], as 3x3 matrices (written in place).

    With u = -rate, theta = |u| dt and K = S(u):
      exp(K dt)            = I + sin(theta)/|u| K + (1 - cos(theta))/|u|^2 K^2
      int_0^dt exp(K s) ds = dt I + (1 - cos(theta))/|u|^2 K + (|u| dt - sin(theta))/|u|^3 K^2
    """
    ux, uy, uz = -rate[0], -rate[1], -rate[2]
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    theta = norm * dt
    if theta < _SMALL_ANGLE:
        r1, r2 = dt * (1.0 - theta * theta / 6.0), dt * dt * (0.5 - theta * theta / 24.0)
        i1, i2 = dt * dt * (0.5 - theta * theta / 24.0), dt**3 * (1.0 / 6.0 - theta * theta / 120.0)
    else:
        r1, r2 = math.sin(theta) / norm, (1.0 - math.cos(theta)) / (norm * norm)
        i1, i2 = (1.0 - math.cos(theta)) / (norm * norm), (theta - math.sin(theta)) / norm**3
    u = (ux, uy, uz)
    squared_norm = norm * norm
    for i in range(3):
        for j in range(3):
            eye = 1.0 if i == j else 0.0
            # K = S(u): K[i, j] = -e_ijk u_k;  K^2 = u u^T - |u|^2 I
            k_ij = 0.0 if i == j else (u[3 - i - j] if (j - i) % 3 == 2 else -u[3 - i - j])
            k2_ij = u[i] * u[j] - squared_norm * eye
            rotation[i, j] = eye + r1 * k_ij + r2 * k2_ij
            integral[i, j] = dt * eye + i1 * k_ij + i2 * k2_ij


@njit
def flu_roll_pitch(v):
    """Roll and pitch (FLU, rad) of the body-axes 'up' direction v (any length), eq. (2) with atan2."""
    return math.atan2(v[1], v[2]), math.atan2(-v[0], math.sqrt(v[1] * v[1] + v[2] * v[2]))


@njit
def flu_up_direction(roll, pitch, out):
    """Unit 'up' direction in FLU body axes for the given roll and pitch (eq. 1, FLU signs)."""
    cp = math.cos(pitch)
    out[0] = -math.sin(pitch)
    out[1] = cp * math.sin(roll)
    out[2] = cp * math.cos(roll)


@njit
def wrap_angle(angle):
    """Angle in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit
def write_outputs(roll, pitch, bias_flu, cov_flu, frd, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """Outputs in the IMU's own convention from the FLU-internal estimate.

    Quaternion: IMU-to-world (z up), zero yaw (ZYX), scalar-last; for FRD, the FLU tilt times the
    180 deg turn about x. Roll/pitch: FRD pitch is the negated FLU pitch (nose up positive).
    """
    cr, sr = math.cos(roll / 2.0), math.sin(roll / 2.0)
    cp, sp = math.cos(pitch / 2.0), math.sin(pitch / 2.0)
    x, y, z, w = sr * cp, cr * sp, -sr * sp, cr * cp
    if frd:
        # q * (1, 0, 0, 0): the FLU-from-FRD turn
        out_quaternion[0], out_quaternion[1], out_quaternion[2], out_quaternion[3] = w, z, -y, -x
    else:
        out_quaternion[0], out_quaternion[1], out_quaternion[2], out_quaternion[3] = x, y, z, w
    sign = -1.0 if frd else 1.0
    out_roll_pitch[0] = roll
    out_roll_pitch[1] = sign * pitch
    out_bias[0] = bias_flu[0]
    out_bias[1] = sign * bias_flu[1]
    out_bias[2] = sign * bias_flu[2]
    out_cov[0, 0] = cov_flu[0, 0]
    out_cov[1, 1] = cov_flu[1, 1]
    out_cov[0, 1] = sign * cov_flu[0, 1]
    out_cov[1, 0] = sign * cov_flu[1, 0]


# Layout of a filter's `memo` array: what a step needs from the previous sample, and scratch.
T_PREV, INITIALIZED = 0, 1
W_PREV, A_PREV, W_MEAN, A_MEAN, A_NOW = slice(2, 5), slice(5, 8), slice(8, 11), slice(11, 14), slice(14, 17)
MEMO_SIZE = 17
# Layout of the head of a filter's parameter vector (the mode's own parameters follow).
P_FRD, P_ACCEL_BIAS, P_GYRO_BIAS = 0, slice(1, 4), slice(4, 7)
COMMON_SIZE = 7
# Step status codes (negative: the sample was refused and the state is unchanged).
FIRST_SAMPLE, UPDATED, NOT_FINITE, TIME_NOT_INCREASING = 1, 0, -1, -2


@njit
def prepare_inputs(memo, p, t, gyro, accel):
    """Check a sample, turn it into calibrated FLU inputs, and return (status, dt).

    Writes into `memo` the calibrated FLU accelerometer reading at t and, from the second sample
    on, the interval's mean gyro rate and mean accelerometer reading (trapezoidal rule, see the
    module docstring); then remembers the sample. A refused sample (non-finite values, stamp not
    after the previous one) changes nothing.
    """
    if not math.isfinite(t):
        return NOT_FINITE, 0.0
    for i in range(3):
        if not (math.isfinite(gyro[i]) and math.isfinite(accel[i])):
            return NOT_FINITE, 0.0
    first = memo[INITIALIZED] == 0.0
    dt = 0.0 if first else t - memo[T_PREV]
    if not first and not dt > 0.0:
        return TIME_NOT_INCREASING, 0.0
    sign = -1.0 if p[P_FRD] != 0.0 else 1.0
    a_now, w_prev, a_prev = memo[A_NOW], memo[W_PREV], memo[A_PREV]
    w_mean, a_mean = memo[W_MEAN], memo[A_MEAN]
    bias = p[P_ACCEL_BIAS]
    for i in range(3):
        axis_sign = 1.0 if i == 0 else sign
        a_now[i] = axis_sign * (accel[i] - bias[i])
        w_now = axis_sign * gyro[i]
        if not first:
            w_mean[i] = 0.5 * (w_prev[i] + w_now)
            a_mean[i] = 0.5 * (a_prev[i] + a_now[i])
        w_prev[i] = w_now
        a_prev[i] = a_now[i]
    memo[T_PREV] = t
    memo[INITIALIZED] = 1.0
    return (FIRST_SAMPLE if first else UPDATED), dt
