"""Rest detection and the zero angular rate update's building blocks, shared by every mode (compiled;
see kinematics.py for the records these work on). Still, the gyro reads its bias: VQF's detector
(Laidig & Seel 2023, sec. 3.4) decides when; each mode measures its biases with it (Groves 2013,
sec. 15.3.3): batista and augmented in their Kalman state, the others by `bias_at_rest`.
"""

from __future__ import annotations

import numpy as np

from uav_attitude_est.core.jit import inline
from uav_attitude_est.core.kinematics import UPDATED, first_order_weight

# Rest detection, for the modes that estimate the gyro bias (their state records add these fields;
# their parameter records the `params.rest_*` fields).
REST_STATE_FIELDS = [
    ("rest_gyro", np.float64, 3),  # rad/s, gyro low-passed in body axes (FLU)
    ("rest_accel", np.float64, 3),  # m/s^2, accelerometer low-passed in body axes (FLU)
    ("rest_elapsed", np.float64),  # s the body has been still (0: moving)
    ("rest_weight", np.float64, 3),  # (dt, time constant, weight) of the low-passes (first_order_weight)
]
# Time constant (s) of the rest detector's low-passes: VQF's `restFilterTau` (Laidig & Seel 2023, sec. 3.4).
_REST_FILTER_TIME = 0.5


@inline
def start_rest_detection(state, scratch):
    """The rest detector's low-passes start from this sample; the body is not yet known to be still."""
    for i in range(3):
        state.rest_gyro[i], state.rest_accel[i] = state.w_prev[i], scratch.a_now[i]
    state.rest_elapsed = 0.0


@inline
def rest_detected(state, scratch, p, status, dt):
    """Whether the body has been still for at least `rest_time`: the gyro's bias is then what it reads.

    As VQF's rest detection (Laidig & Seel 2023, sec. 3.4): the gyro and accelerometer readings
    are low-passed in body axes (first order, 0.5 s); the body is still while each reading stays
    within `rest_gyro_threshold` / `rest_accel_threshold` of its low-pass (no vibration, no
    manoeuvre) and the gyro's low-pass within `rest_gyro_threshold` on every axis (a steady turn is
    not rest; so a gyro bias above the threshold is never taken for rest: it is learnt in motion).
    A saturated or implausible sample is not rest. `rest_bias_noise` 0: never (no detection run).
    """
    if p.rest_bias_noise <= 0.0:
        return False
    weight = first_order_weight(state.rest_weight, dt, _REST_FILTER_TIME)
    gyro_deviation = accel_deviation = 0.0
    steady = True
    for i in range(3):
        w, a = state.w_prev[i], scratch.a_now[i]
        state.rest_gyro[i] += weight * (w - state.rest_gyro[i])
        state.rest_accel[i] += weight * (a - state.rest_accel[i])
        gyro_deviation += (w - state.rest_gyro[i]) ** 2
        accel_deviation += (a - state.rest_accel[i]) ** 2
        steady = steady and abs(state.rest_gyro[i]) < p.rest_gyro_threshold
    still = (
        status == UPDATED
        and steady
        and gyro_deviation < p.rest_gyro_threshold**2
        and accel_deviation < p.rest_accel_threshold**2
    )
    state.rest_elapsed = state.rest_elapsed + dt if still else 0.0
    return state.rest_elapsed >= p.rest_time


@inline
def bias_at_rest(bias, variance, reading, noise_variance):
    """One axis's gyro bias measured at rest (`rest_detected`), for the modes that keep it outside their
    Kalman state (scalar's three, augmented's z): the scalar Kalman update by y = w = b + noise of
    variance `noise_variance` (rest_bias_noise / dt), returns the new (bias, variance)."""
    gain = variance / (variance + noise_variance)
    return bias + gain * (reading - bias), variance - gain * variance
