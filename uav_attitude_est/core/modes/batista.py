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
- the gyro's errors that grow with the rate (scale factor, misalignment: a relative error of the
  rate, Groves 2013 sec. 4.4.2) turn x1 too; as white noise they add `scale_factor_noise` |w|^2
  to Sigma's gravity block (w the bias-corrected rate): the filter trusts the gyro less while the
  body turns fast and more while it is steady, so a slow translation is smoothed over more.
- correction: measurement a_k with variance Theta / dt; the covariance P = P- - K C P- (the Joseph
  form's value for the optimal gain, in a third of its products; `_update`), kept exactly symmetric;
  it stays positive definite here by a wide margin (its smallest eigenvalue above 3e-5 of its largest
  over long runs, test_properties.py). Theta is adapted to linear accelerations by default:
  Theta (1 + D / s^2), D the mean square of the innovation (`accel_lowpass.disturbance_factor`,
  `accel_disturbance_scale` s; 0 keeps Theta fixed, as in the seed). The bias rows of the gain, and
  the bias random walk, are scaled by 1 / (1 + D / s_b^2) (`bias_disturbance_scale` s_b, `_bias_hold`:
  a partial update, so that a sustained linear acceleration is not learnt as a gyro bias; 0: off).
  Until the first rest they are also scaled by 1 / (1 + |w|^2 / w_h^2) (`bias_rate_hold` w_h, w the
  bias-corrected rate; 0: off): before the gyro has measured its bias at rest it is learnt in motion
  only, where the rate-proportional errors and sustained linear accelerations look like a bias.
- at rest (`rest_detection.rest_detected`) a second measurement: the gyro reading w = x2 + noise,
  C = [0, I3], variance `rest_bias_noise` / dt (the zero angular rate update, `_rest_correct`).
All are computed by 3x3 blocks: the bias rows of F are [0, I] and C = [I, 0] or [0, I], so no product
with them is ever formed, and P is symmetric, so only its upper triangle is (`_predict`, `_update`).
Roll and pitch are those of x1 (eq. 2); their covariance is the first-order image of P[0:3, 0:3].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uav_attitude_est.core import accel_lowpass, rest_detection
from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.jit import inline, njit
from uav_attitude_est.core.modes.contract import ModeSpec, NoiseStatistics
from uav_attitude_est.core.params import (
    CommonParams,
    accel_disturbance_scale,
    accel_disturbance_time,
    levelling_time,
    positive,
    rest_accel_threshold,
    rest_bias_noise,
    rest_gyro_threshold,
    rest_time,
    spec,
)

# Default tuning (issue 8), with the accelerometer low-passed in an inertial frame for 1 s
# (accel_lowpass_time): Theta = 0.2 adapted by 1 + D / (2 m/s^2)^2 (accel_disturbance_scale 2);
# Sigma_g = 1e-4 + scale_factor_noise |w|^2 with scale_factor_noise 0.03 (g^2 times a relative rate
# error of about 1.8 % over 1 s: scale factor, misalignment and the rest of what grows with the rate),
# so the crossover sqrt(Sigma_g / Theta) is 0.02 rad/s when still and 0.39 rad/s at 1 rad/s (before a
# linear acceleration raises Theta); a bias random walk of 3e-6 rad^2/s^3; P(0) of the bias 0.1
# rad^2/s^2, an 18 deg/s standard deviation; the rest detection (rest_bias_noise 1e-3 rad^2/s); the
# bias held under linear acceleration by 1 / (1 + D / (2 m/s^2)^2) (bias_disturbance_scale 2).
# Chosen on every real recording together from a grid (benchmarks/batista_grid.py, session 6:
# scale_factor_noise 0.008 / 0.03, Theta 0.1 / 0.2, P(0) 1e-2 / 0.1, random walk 1e-6 / 3e-6 / 1e-5,
# accel_disturbance_scale 1 / 2 / 3, bias_disturbance_scale 0 / 1 / 2 / 4), the setting whose worst
# ratio to VQF's error over the datasets is the lowest among those that learn a 5 deg/s bias in hover
# with translational bursts with a 15 % margin (test_accuracy.py). With any one dataset left out the
# setting chosen is still below VQF on it (BROAD left out: 0.971 times VQF's error on BROAD, 0.976
# without the bias hold; the leave-one-dataset-out check, BENCHMARKS.md). Before
# accel_disturbance_scale was in the grid (fixed at 5), BROAD left out chose a setting 1.08 times
# VQF's error on BROAD: the rate-scaled gyro noise that justa and px4 want follows BROAD's
# translations unless the accelerometer's noise adapts at a lower acceleration.
# rest_time 0.5 s (session 7; VQF's 1.5 before, never in that grid): `batista_grid.py --grid
# rest_time=0.5,1.0,1.5` chooses 0.5 on every dataset and with each left out (dfjimu 1.6184 -> 1.5838,
# px4 0.1351 -> 0.1275 deg: their short rests measure the bias too; BROAD 0.5366 and justa 3.2900 as
# before, the hover unchanged at 0.80 deg: it never rests).
REST_TIME = 0.5
# bias_rate_hold 0.5 rad/s (session 8): a filter started in motion (a node started in flight; the
# development recordings cut at a third, benchmarks/proxies.py) learnt the bias from its 18 deg/s prior
# up to 4 deg/s wrong; until the first rest, learning it at half its rate at 0.5 rad/s takes BROAD / dfjimu
# / justa started a third in from 2.32 / 1.27 / 1.07 to 1.34 / 0.93 / 0.94 x VQF's error. The recordings
# as they are start at rest (justa does not: 4.3606 -> 4.3169 deg, the others unchanged); the hover error
# 0.80 -> 0.84 deg (yawing at 0.2 rad/s, it never rests). `batista_grid.py --grid bias_rate_hold=...`.
BIAS_RATE_HOLD = 0.5
# levelling_time 0.5 s (session 9): `batista_grid.py --grid levelling_time=0,0.25,0.5,1.0 --proxies cut` (the
# rule over the recordings as recorded and started a third in): started in motion BROAD / dfjimu / justa
# 1.343 / 0.929 / 0.935 -> 1.256 / 0.895 / 0.919 x VQF; as recorded px4 0.1275 -> 0.1294, justa 4.3169 ->
# 4.3198, BROAD and dfjimu within 0.0002 deg; hover 0.84 deg (1 s: 0.86, outside the 0.85 margin).
LEVELLING_TIME = 0.5


@dataclass(frozen=True)
class BatistaParams(CommonParams):
    """Batista et al. 2011, seed eqs. (26)-(30): state = [gravity in body axes, gyro bias]."""

    gravity_process_noise: float = positive(
        "m^2/s^5", "Sigma[0:3,0:3] = this * I3: intensity of the model noise on the body-axes gravity vector", 1e-4
    )
    bias_process_noise: float = positive(
        "rad^2/s^3", "Sigma[3:6,3:6] = this * I3: intensity of the gyro bias random walk", 3e-6
    )
    accel_noise: float = positive(
        "m^2/s^3", "Theta = this * I3: intensity of the accelerometer noise, linear accelerations included", 0.2
    )
    scale_factor_noise: float = spec(
        0.03,
        "m^2/s^3",
        "Sigma[0:3,0:3] grows by this times |w|^2 (w the bias-corrected rate, rad/s): the gyro's "
        "scale-factor and misalignment errors, proportional to the rate, as white noise (g^2 times the "
        "relative rate error's variance times its correlation time). 0: a fixed Sigma (the seed's filter)",
        minimum=0.0,
    )
    initial_gravity_variance: float = positive(
        "m^2/s^4", "P(0)[0:3,0:3]: variance of the first accelerometer sample", 1.0
    )
    initial_bias_variance: float = positive("rad^2/s^2", "P(0)[3:6,3:6]: variance of the initial gyro bias", 0.1)
    accel_disturbance_scale: float = accel_disturbance_scale(2.0)
    bias_disturbance_scale: float = spec(
        2.0,
        "m/s^2",
        "bias hold under linear acceleration: the accelerometer correction's gain on the gyro bias and the "
        "bias random walk times 1 / (1 + D / this^2), D the mean square of the accelerometer's innovation "
        "over accel_disturbance_time (as accel_disturbance_scale's): the linear-acceleration level at which "
        "the bias is learnt at half its rate, so that a sustained linear acceleration is not learnt as a "
        "gyro bias (a partial update, Brink 2017). 0: the full Kalman gain (the seed's filter)",
        minimum=0.0,
    )
    bias_rate_hold: float = spec(
        BIAS_RATE_HOLD,
        "rad/s",
        "until the first rest: the bias's share of the accelerometer correction and of its random walk also "
        "times 1 / (1 + |w|^2 / this^2), w the bias-corrected rate: the rate at which a bias not yet measured "
        "at rest is learnt in motion at half its rate (the gyro's rate-proportional errors and sustained "
        "linear accelerations look like a bias there). 0: off (the seed's filter)",
        minimum=0.0,
    )
    accel_disturbance_time: float = accel_disturbance_time()
    levelling_time: float = levelling_time(LEVELLING_TIME)
    rest_bias_noise: float = rest_bias_noise()
    rest_gyro_threshold: float = rest_gyro_threshold()
    rest_accel_threshold: float = rest_accel_threshold()
    rest_time: float = rest_time(REST_TIME)


STATE = km.record_dtype(
    km.INPUT_STATE_FIELDS + rest_detection.REST_STATE_FIELDS,
    [
        ("gravity", np.float64, 3),  # x1, m/s^2: body-axes gravity reaction (FLU)
        ("bias", np.float64, 3),  # x2, rad/s: gyro bias (FLU)
        ("cov", np.float64, (6, 6)),  # P of (x1, x2)
        # roll and pitch of x1 (eq. 2) kept beside it (`_keep_angles`): each from the last by the
        # series of the small angle between the two directions, not by two atan2 calls
        ("angles", np.float64, 2),  # rad, FLU roll and pitch of `angles_of`
        ("angles_of", np.float64, 4),  # the x1 they belong to (m/s^2) and its |(x1_y, x1_z)|
        ("rested", np.bool_),  # a rest has been detected since the start: the bias measured (bias_rate_hold)
        ("angles_turns", np.int64),  # how many times in a row they were taken from the last
    ],
)
# `_keep_angles` takes the angles from the last ones at most this many times in a row, then by atan2
# again: each step rounds by an ulp or so, which so adds up to a few 1e-15 rad at most.
_ANGLE_TURNS = 1000
# Scratch of a step: nothing is allocated per sample, no buffer holds two things. Only the blocks
# the structure needs: F = [[R, M], [0, I]] and C = [I, 0] (module docstring).
SCRATCH = km.record_dtype(
    km.INPUT_SCRATCH_FIELDS,
    [
        ("rate", np.float64, 3),  # rad/s, bias-corrected mean rate (FLU), turns the accelerometer low-pass
        ("rotation", np.float64, (3, 3)),  # R = exp(-S(w) dt)
        ("integral", np.float64, (3, 3)),  # J = int_0^dt exp(-S(w) s) ds
        ("bias_to_gravity", np.float64, (3, 3)),  # M = -J S(y), y the accelerometer (mean or low-pass)
        ("fp_gg", np.float64, (3, 3)),  # gravity rows of F P: R P_gg + M P_bg
        ("fp_gb", np.float64, (3, 3)),  #                      R P_gb + M P_bb
        ("inverse", np.float64, (3, 3)),  # (P-_gg + Theta / dt)^-1: C P- C^T is the gravity block
        ("gain", np.float64, (6, 3)),  # K = P- C^T (C P- C^T + Theta / dt)^-1
        ("gain_product", np.float64, (6, 6)),  # G = K C P-, upper triangle
    ],
)
PARAMS = km.record_dtype(
    km.COMMON_PARAMS_FIELDS,
    [
        ("gravity_process_noise", np.float64),
        ("bias_process_noise", np.float64),
        ("scale_factor_noise", np.float64),
        ("accel_noise", np.float64),
        ("initial_gravity_variance", np.float64),
        ("initial_bias_variance", np.float64),
        ("accel_disturbance_scale", np.float64),
        ("bias_disturbance_scale", np.float64),
        ("bias_rate_hold", np.float64),
        ("levelling_time", np.float64),
        ("accel_disturbance_time", np.float64),
        ("rest_bias_noise", np.float64),
        ("rest_gyro_threshold", np.float64),
        ("rest_accel_threshold", np.float64),
        ("rest_time", np.float64),
    ],
)


def pack(params: BatistaParams) -> np.ndarray:
    return km.pack(params, PARAMS)


def set_state(state, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the estimate with a given FLU attitude (x1 keeps the measured magnitude) and bias."""
    gravity = np.empty(3)
    km.flu_up_direction(roll, pitch, gravity)
    state["gravity"] = gravity * accel_norm
    state["bias"] = gyro_bias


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
    inverse_det = 1.0 / (m[0, 0] * inv[0, 0] + m[0, 1] * inv[1, 0] + m[0, 2] * inv[2, 0])
    for i in range(3):
        for j in range(3):
            inv[i, j] *= inverse_det


@njit
def _start(state, scratch, p):
    """The first sample: x1 the accelerometer reading, x2 the `gyro_bias` parameter, covariance P(0)."""
    for i in range(3):  # element by element: an array copy makes the cached step load numba's array code (issue 9)
        state.gravity[i], state.bias[i] = scratch.a_now[i], p.gyro_bias[i]
    state.rested = False
    state.cov[:, :] = 0.0
    for i in range(3):
        state.cov[i, i], state.cov[3 + i, 3 + i] = p.initial_gravity_variance, p.initial_bias_variance


@njit
def _transition(scratch, dt, y):
    """The blocks of F = exp(A dt) = [[R, M], [0, I]], M = -J S(y): eq. (26) with A held over the
    interval; y the interval's mean accelerometer reading, or its low-pass where the correction uses that."""
    integral, m = scratch.integral, scratch.bias_to_gravity
    km.rotation_and_integral(scratch.w_mean, dt, scratch.rotation, integral)
    for i in range(3):  # M = -J S(y): row i of J times the columns of S(y)
        j0, j1, j2 = integral[i, 0], integral[i, 1], integral[i, 2]
        m[i, 0] = j2 * y[1] - j1 * y[2]
        m[i, 1] = j0 * y[2] - j2 * y[0]
        m[i, 2] = j1 * y[0] - j0 * y[1]


@inline
def _bias_hold(state, scratch, p):
    """The bias's share 1 / (1 + D / s_b^2) of the accelerometer correction and of its random walk
    (`bias_disturbance_scale` s_b; 1 when s_b = 0), D the power of the linear accelerations as last
    measured (`accel_lowpass.measure_disturbance`); until the first rest also times
    1 / (1 + |w|^2 / w_h^2) (`bias_rate_hold` w_h, 0: not; w = `scratch.rate`, the bias-corrected rate).

    A sustained linear acceleration that the accelerometer's low-pass does not remove (a slow
    translation, a centripetal acceleration while turning) tilts the measured gravity for seconds;
    the full gain turns part of that tilt into a gyro bias through the cross-covariance P_gb, which
    then drives the attitude wrong once the acceleration is over. So while D is large the bias rows of
    the gain are scaled down: the partial update of a partial-update Schmidt-Kalman filter (Brink,
    J. Guidance, Control, and Dynamics 40(9), 2017; 0 would be Schmidt's consider state), the
    covariance that of the scaled gain (the Joseph form's value for it, `_update`). Its random walk is
    scaled with it:
    otherwise P_bb grows while the bias is held, and the first quiet samples then learn it at a jump
    (measured with a first version that scaled the gain alone, s_b = 1 m/s^2: BROAD's slow translation
    0.318 -> 0.347 deg; gain and walk together 0.283; BENCHMARKS.md, session 6, and
    benchmarks/bias_hold.py)."""
    hold = 1.0
    if p.bias_rate_hold > 0.0 and not state.rested:
        # Before the gyro has measured its bias at rest, the bias is learnt from the turning of the
        # measured gravity alone. While the body turns fast, the gyro's rate-proportional errors (scale
        # factor, misalignment: modelled as white noise by scale_factor_noise, but over a sustained turn
        # they are as constant as a bias) and the centripetal and sustained linear accelerations turn it
        # too, and the wide prior (initial_bias_variance) takes them for a bias in seconds. Measured on
        # the development recordings started a third in (benchmarks/proxies.py `cut`): up to 4 deg/s
        # wrong, a minute to come back (BENCHMARKS.md, "Session 8: held-out proxies").
        w = scratch.rate
        hold = 1.0 / (1.0 + (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) / (p.bias_rate_hold * p.bias_rate_hold))
    scale = p.bias_disturbance_scale
    if scale <= 0.0:
        return hold
    return hold / (1.0 + state.disturbance / (scale * scale))


@njit
def _predict(state, scratch, p, dt):
    """x <- F x and P- = F P F^T + (F Sigma F^T + Sigma) dt / 2, Sigma = diag(sigma_g I3, sigma_b I3),
    by blocks. The bias rows of F are the identity and R R^T = I, so with A = R P_gg + M P_bg and
    B = R P_gb + M P_bb (the gravity rows of F P):
        P-_gg = A R^T + B M^T + (2 sigma_g I + sigma_b M M^T) dt / 2,
        P-_gb = B + sigma_b M dt / 2,   P-_bb = P_bb + sigma_b dt I.
    """
    rotation, m = scratch.rotation, scratch.bias_to_gravity
    g, b, cov = state.gravity, state.bias, state.cov
    g0, g1, g2 = g[0], g[1], g[2]
    for i in range(3):
        g[i] = (rotation[i, 0] * g0 + rotation[i, 1] * g1 + rotation[i, 2] * g2) + (
            m[i, 0] * b[0] + m[i, 1] * b[1] + m[i, 2] * b[2]
        )
    fp_gg, fp_gb = scratch.fp_gg, scratch.fp_gb
    for i in range(3):
        for j in range(3):
            a_ij = b_ij = 0.0
            for k in range(3):
                a_ij += rotation[i, k] * cov[k, j] + m[i, k] * cov[3 + k, j]
                b_ij += rotation[i, k] * cov[k, 3 + j] + m[i, k] * cov[3 + k, 3 + j]
            fp_gg[i, j], fp_gb[i, j] = a_ij, b_ij
    rate = scratch.rate  # the gyro's rate-proportional errors: Sigma_g + scale_factor_noise |w|^2
    sigma_g = p.gravity_process_noise + p.scale_factor_noise * (rate[0] ** 2 + rate[1] ** 2 + rate[2] ** 2)
    sigma_b, half_dt = p.bias_process_noise * _bias_hold(state, scratch, p), 0.5 * dt
    for i in range(3):
        for j in range(i, 3):
            total, noise = 0.0, 2.0 * sigma_g if i == j else 0.0
            for k in range(3):
                total += fp_gg[i, k] * rotation[j, k] + fp_gb[i, k] * m[j, k]
                noise += sigma_b * m[i, k] * m[j, k]
            cov[i, j] = cov[j, i] = total + half_dt * noise
        for j in range(3):
            cov[i, 3 + j] = cov[3 + j, i] = fp_gb[i, j] + half_dt * sigma_b * m[i, j]
    for i in range(3):
        cov[3 + i, 3 + i] += dt * sigma_b


@inline
def _update(state, scratch, first, r0, r1, r2, variance, bias_gain):
    """The Kalman update by a measurement of one 3-block of the state, C = [I3, 0] (first = 0: x1) or
    [0, I3] (first = 3: x2), innovation (r0, r1, r2), variance `variance` I3: the gain
    K = P- C^T (C P- C^T + variance I)^-1 with its bias rows times h = `bias_gain` (`_bias_hold`), K' = D K,
    D = diag(I3, h I3), and the covariance of that gain,
        P = (I - K' C) P- (I - K' C)^T + variance K' K'^T = P- - D G - G D + D G D,   G = K C P-,
    since K (C P- C^T + variance I) K^T = G and G is symmetric: entry by entry P = P- - c .* G, c = 1 but
    2h - h^2 on the bias block. That is the Joseph form's value for this gain in a third of its products
    (G, 21 entries of the upper triangle, then mirrored: P is exactly symmetric), without its guarantee
    of a positive definite P whatever the rounding. Safe here: rounding moves P by about 1e-16 of its
    largest eigenvalue, and its smallest stays above 3e-5 of it at every sample of the bundled real
    recordings and of an hour-long simulated hover with bursts (test_properties.py also checks P at
    every sample of arbitrary streams); this update moves the estimates from the Joseph form's by
    1.7e-13 deg and 2.8e-14 deg/s at most there (session 7, BENCHMARKS.md)."""
    cov, gain, inverse, product = state.cov, scratch.gain, scratch.inverse, scratch.gain_product
    innovation_cov = scratch.fp_gg  # F P is no longer needed
    for i in range(3):
        for j in range(3):
            innovation_cov[i, j] = cov[first + i, first + j] + (variance if i == j else 0.0)
    _inverse_3x3_into(innovation_cov, inverse)
    for i in range(6):  # K = P- C^T S^-1, unscaled
        for j in range(3):
            gain[i, j] = (
                cov[i, first] * inverse[0, j] + cov[i, first + 1] * inverse[1, j] + cov[i, first + 2] * inverse[2, j]
            )
    gravity, bias = state.gravity, state.bias
    for i in range(3):
        gravity[i] += gain[i, 0] * r0 + gain[i, 1] * r1 + gain[i, 2] * r2
        bias[i] += bias_gain * (gain[3 + i, 0] * r0 + gain[3 + i, 1] * r1 + gain[3 + i, 2] * r2)
    held = bias_gain * (2.0 - bias_gain)  # c on the bias block: 2h - h^2
    for i in range(6):  # G = K (C P-) = K P-[first:first+3, :], upper triangle
        for j in range(i, 6):
            product[i, j] = gain[i, 0] * cov[first, j] + gain[i, 1] * cov[first + 1, j] + gain[i, 2] * cov[first + 2, j]
    for i in range(6):  # P = P- - c .* G, mirrored
        for j in range(i, 6):
            cov[i, j] = cov[j, i] = cov[i, j] - (held * product[i, j] if i >= 3 else product[i, j])


@inline
def _correct(state, scratch, p, dt):
    """y = a_k (or its low-pass, `a_measured`) = x1 + noise, C = [I3, 0], variance Theta / dt (Theta
    adapted, `accel_lowpass.disturbance_factor`), the bias's gain held under linear acceleration
    (`_bias_hold`). While levelling (`accel_lowpass.levelling`): Theta itself and the bias's gain 0."""
    if p.accel_disturbance_scale <= 0.0 and p.bias_disturbance_scale > 0.0:  # D for the bias hold alone
        accel_lowpass.measure_disturbance(state, p, dt, scratch.a_now, state.gravity, 1.0)
    factor = accel_lowpass.disturbance_factor(state, p, dt, scratch.a_now, state.gravity, 1.0)
    bias_gain = _bias_hold(state, scratch, p)
    if accel_lowpass.levelling(state, p):
        factor, bias_gain = 1.0, 0.0
    y, g = scratch.a_measured, state.gravity
    _update(state, scratch, 0, y[0] - g[0], y[1] - g[1], y[2] - g[2], p.accel_noise * factor / dt, bias_gain)


@inline
def _rest_correct(state, scratch, p, dt):
    """At rest (`rest_detection.rest_detected`) the gyro measures its bias: y = w = x2 + noise, C = [0, I3],
    variance rest_bias_noise / dt: the zero angular rate update of inertial navigation (Groves,
    Principles of GNSS, Inertial, and Multisensor Integrated Navigation Systems, 2nd ed. 2013,
    sec. 15.3.3)."""
    w, b = scratch.w_mean, state.bias
    state.rested = True
    _update(state, scratch, 3, w[0] - b[0], w[1] - b[1], w[2] - b[2], p.rest_bias_noise / dt, 1.0)


@njit
def _reinitialise(state, scratch, p):
    """After a gap over max_gap: x1 the accelerometer reading with variance P(0)[0:3,0:3], its
    cross-covariance with the bias zero; the bias estimate x2 and its covariance kept."""
    for i in range(3):  # element by element, as in _start
        state.gravity[i] = scratch.a_now[i]
    cov = state.cov
    for i in range(3):
        for j in range(6):
            cov[i, j] = cov[j, i] = 0.0
        cov[i, i] = p.initial_gravity_variance


@inline
def _keep_angles(state):
    """Roll and pitch of x1, atan2(x1_y, x1_z) and atan2(-x1_x, |(x1_y, x1_z)|) (eq. 2), kept in the
    state for `read`: from the last ones by the series of the angle between the two directions while
    it is small (`kinematics.atan2_near`: the same angles to rounding, no atan2 call), by atan2 after a
    start, a large turn or `_ANGLE_TURNS` steps in a row (a zeroed record's direction is never near).
    Measured: within 1e-14 rad of atan2's on the bundled real recordings (session 7, BENCHMARKS.md)."""
    g, kept, angles = state.gravity, state.angles_of, state.angles
    gx, gy, gz = g[0], g[1], g[2]
    h = math.sqrt(gy * gy + gz * gz)
    if state.angles_turns < _ANGLE_TURNS:  # the last x1's roll and pitch directions: (y, z), (-x, |(y, z)|)
        angles[0], angles[1] = km.flu_roll_pitch_near(g, angles, (kept[1], kept[2], -kept[0], kept[3]))
        state.angles_turns += 1
    else:
        roll, pitch = math.atan2(gy, gz), math.atan2(-gx, h)
        angles[0], angles[1] = km.wrap_angle(roll), min(max(pitch, -0.5 * math.pi), 0.5 * math.pi)
        state.angles_turns = 0
    kept[0], kept[1], kept[2], kept[3] = gx, gy, gz, h


@inline
def step(state, scratch, p, t, gyro, accel):
    """One sample; returns its SampleStatus code (core/status.py; negative: refused, state unchanged)."""
    status, dt = km.prepare_inputs(state, scratch, p, t, gyro, accel)
    if status == km.STARTED or status == km.REINITIALISED:
        rest_detection.start_rest_detection(state, scratch)
    if status == km.STARTED:
        _start(state, scratch, p)
    elif status == km.REINITIALISED:
        _reinitialise(state, scratch, p)
    elif status >= 0:
        for i in range(3):
            scratch.rate[i] = scratch.w_mean[i] - state.bias[i]
        accel_lowpass.lowpass_accel(state, scratch, p, km.turn_of(scratch.rate, dt), dt)
        _transition(scratch, dt, scratch.a_mean if p.accel_lowpass_time <= 0.0 else scratch.a_measured)
        _predict(state, scratch, p, dt)
        # otherwise the correction is skipped (status.py) and P- stays the covariance
        if status == km.UPDATED:
            _correct(state, scratch, p, dt)
        if rest_detection.rest_detected(state, scratch, p, status, dt):
            _rest_correct(state, scratch, p, dt)
        elif status == km.GYRO_SATURATED:  # x1 turned by an unknown angle more: |x1|^2 times its variance
            squared_norm = state.gravity[0] ** 2 + state.gravity[1] ** 2 + state.gravity[2] ** 2
            for i in range(3):
                state.cov[i, i] += squared_norm * km.saturation_variance(p, dt)
    if status >= 0:
        _keep_angles(state)
    return status


@inline
def read(state, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    cov, kept = state.cov, state.angles_of
    gx, gy, gz = state.gravity[0], state.gravity[1], state.gravity[2]
    # roll, pitch = atan2(gy, gz), atan2(-gx, h), h = |(gy, gz)| (eq. 2, `kinematics.flu_roll_pitch`):
    # those the step kept if they belong to this x1 (`_keep_angles`), else (a record written from
    # outside: `set_state`, the smoother's fusion) by atan2
    h2 = gy * gy + gz * gz
    if kept[0] == gx and kept[1] == gy and kept[2] == gz:
        roll, pitch, h = state.angles[0], state.angles[1], kept[3]
    else:
        h = math.sqrt(h2)
        roll, pitch = math.atan2(gy, gz), math.atan2(-gx, h)
    n2 = gx * gx + h2
    # their covariance, J P_gg J^T, J the Jacobian of (roll, pitch) with respect to x1:
    # d roll = (0, gz, -gy) / h^2, d pitch = (-h^2, gx gy, gx gz) / (h n^2), by two reciprocals
    inverse_n = 1.0 / math.sqrt(n2) if n2 > 0.0 else 0.0
    if h2 > 0.0:
        inverse_h = 1.0 / h
        inverse_h2, inverse_n2 = inverse_h * inverse_h, inverse_n * inverse_n
        r1, r2 = gz * inverse_h2, -gy * inverse_h2
        cross = gx * inverse_h * inverse_n2
        q0, q1, q2 = -h * inverse_n2, cross * gy, cross * gz
    else:  # x1 along x: roll undefined, both rows 0 (as the seed's eq. 2 at pitch +-90 deg)
        inverse_h = r1 = r2 = q0 = q1 = q2 = 0.0
    # u = P_gg J_roll^T (J_roll's first entry is 0), v = P_gg J_pitch^T
    u0, u1, u2 = cov[0, 1] * r1 + cov[0, 2] * r2, cov[1, 1] * r1 + cov[1, 2] * r2, cov[2, 1] * r1 + cov[2, 2] * r2
    v0 = cov[0, 0] * q0 + cov[0, 1] * q1 + cov[0, 2] * q2
    v1 = cov[1, 0] * q0 + cov[1, 1] * q1 + cov[1, 2] * q2
    v2 = cov[2, 0] * q0 + cov[2, 1] * q1 + cov[2, 2] * q2
    # into out_cov, exactly symmetric; write_outputs_halves then only applies the frame's signs in place
    out_cov[0, 0], out_cov[1, 1] = r1 * u1 + r2 * u2, q0 * v0 + q1 * v1 + q2 * v2
    out_cov[0, 1] = out_cov[1, 0] = 0.5 * ((q0 * u0 + q1 * u1 + q2 * u2) + (r1 * v1 + r2 * v2))
    # the quaternion's half angles from x1's direction cosines (cos roll = gz / h, cos pitch = h / n):
    # no trig call for angles just computed by atan2
    sr, cr = km.half_angle(gz * inverse_h, gy * inverse_h) if h2 > 0.0 else (0.0, 1.0)
    sp, cp = km.half_angle(h * inverse_n, -gx * inverse_n) if n2 > 0.0 else (0.0, 1.0)
    km.write_outputs_halves(
        roll, pitch, (sr, cr, sp, cp), state.bias, out_cov, p.frd, out_roll_pitch, out_quaternion, out_bias, out_cov
    )


@njit
def read_record(state, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    read(state[0], p[0], out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def run_batch(state, scratch, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov, out_status):
    """`step` for every sample, its status into `out_status` (int8), and `read` into row k once the
    filter has started (a refused sample's row is the previous estimate; rows before the start are
    left unwritten)."""
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        # the sample as tuples, not row views: a view's reference count costs more than the step's inputs
        gyro_k, accel_k = (gyro[k, 0], gyro[k, 1], gyro[k, 2]), (accel[k, 0], accel[k, 1], accel[k, 2])
        out_status[k] = step(s, w, q, t[k], gyro_k, accel_k)
        if s.initialized:
            read(s, q, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])


def noise_parameters(stats: NoiseStatistics) -> dict[str, object]:
    """The gyro's angle random walk, scaled by g^2, drives the body-axes gravity vector (eq. 26:
    d/dt x1 = -w x x1); the accelerometer's variance is Theta."""
    return {
        "gravity_process_noise": float(stats.gravity**2 * np.mean(stats.gyro_variance) * stats.period),
        "accel_noise": float(np.mean(stats.accel_variance) * stats.period),
    }


SPEC = ModeSpec(
    name="batista",
    params=BatistaParams,
    state_dtype=STATE,
    scratch_dtype=SCRATCH,
    params_dtype=PARAMS,
    pack=pack,
    set_state=set_state,
    read=read_record,
    run_batch=run_batch,
    noise_parameters=noise_parameters,
    gyro_bias_variance=lambda state: np.diag(state["cov"])[3:].copy(),
    bias_axes="xyz",
    colour="tab:green",
    seed_filter=(
        ("gravity_process_noise", 1e-2),
        ("scale_factor_noise", 0.0),
        ("rest_bias_noise", 0.0),
        ("accel_noise", 1.0),
        ("bias_process_noise", 1e-8),
        ("initial_bias_variance", 1e-4),
        ("accel_disturbance_scale", 0.0),
        ("bias_disturbance_scale", 0.0),
        ("bias_rate_hold", 0.0),
        ("levelling_time", 0.0),
    ),
)
