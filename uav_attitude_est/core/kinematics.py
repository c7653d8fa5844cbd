"""Compiled building blocks shared by the filters: inputs, rotations, outputs.

Every function here is compiled with numba (`njit`, jit.py) and works in place on a mode's
records, allocating nothing: its `state` (the estimate, its covariance and the last sample), its
`scratch` (what one step computes and throws away) and its packed parameters (`p`, converted to the
filter's axes once). Each mode module repeats the same short `run_batch` and `read_record` wrappers
over its own `step` and `read`: numba does not cache a compiled loop that takes the step function as an
argument, and recompiling it in every process would cost seconds.

Discretization, common to all filters (see each filter for its covariance):
- Sample k carries the stamp t_k, the gyro rate w_k and the specific force a_k measured at t_k.
- Which interval a gyro sample covers (`gyro_interval`): 'ending' (the default) takes w_k as the
  mean rate over (t_{k-1}, t_k], what MEMS IMUs output (the rate averaged by their decimation
  filter up to the sample's stamp; VQF integrates the same way); 'trapezoid' (the seed's filters
  before issue 8) takes `(w_{k-1} + w_k) / 2`, exact for a rate sampled at the stamps. Either way
  the rate is held constant over the interval, so the rotation over it is exact, and each is rate
  independent for the sensor it assumes. Measured on the real recordings (BENCHMARKS.md), 'ending'
  is the better description of their IMUs: 'trapezoid' puts every sample half an interval late.
- The accelerometer measurement a_k corrects the state at t_k: as it is, or low-passed in an
  inertial frame (`accel_lowpass_time`, `accel_lowpass.lowpass_accel`).
"""

from __future__ import annotations

import math

import numpy as np

from uav_attitude_est.core.frames import FLU_FROM_FRD_MATRIX
from uav_attitude_est.core.jit import inline, njit, record
from uav_attitude_est.core.status import SampleStatus

# Below this fraction of `gravity` an accelerometer reading is not a gravity direction (an all-zero
# dropout, free fall): its correction is skipped (status.py).
ACCEL_MIN_G = 0.1

# Below this rotation angle (rad) over one step, series replace the closed forms: no 0/0, and no
# sin/cos calls at the usual rates (0.1 rad is 20 rad/s at 200 Hz). The series stop at the 8th
# power: the first term left out is below 1e-17 of the result under 0.1 rad (0.1^10 / 10!).
_SMALL_ANGLE = 0.1
_SMALL_ANGLE_SQUARED = _SMALL_ANGLE * _SMALL_ANGLE


# Taylor coefficients in a^2 (k = 0..4) of sin(a)/a, (1 - cos(a))/a^2 and (a - sin(a))/a^3:
# (-1)^k / (2k + 1)!, (-1)^k / (2k + 2)!, (-1)^k / (2k + 3)!. Multiplied, not divided by, in the
# series: a division by a constant is not turned into a multiplication by the compiler (it rounds
# differently), and four nested divisions cost more than the rest of a rotation.
_SINC_COEFFICIENTS = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(5))
_COSC_COEFFICIENTS = tuple((-1.0) ** k / math.factorial(2 * k + 2) for k in range(5))
_SINC3_COEFFICIENTS = tuple((-1.0) ** k / math.factorial(2 * k + 3) for k in range(5))


@njit
def _series_in_a2(c, a2):
    """c[0] + c[1] a2 + ... + c[4] a2^4 (Horner form)."""
    return c[0] + a2 * (c[1] + a2 * (c[2] + a2 * (c[3] + a2 * c[4])))


@njit
def _sinc_series(a2):
    """sin(a)/a for a small, from a2 = a^2 (Taylor to a^8)."""
    return _series_in_a2(_SINC_COEFFICIENTS, a2)


@njit
def _cosc_series(a2):
    """(1 - cos(a))/a^2 for a small, from a2 = a^2 (Taylor to a^8)."""
    return _series_in_a2(_COSC_COEFFICIENTS, a2)


@njit
def _sinc3_series(a2):
    """(a - sin(a))/a^3 for a small, from a2 = a^2 (Taylor to a^8)."""
    return _series_in_a2(_SINC3_COEFFICIENTS, a2)


@inline
def _rodrigues_coefficients(rate, dt):
    """u = -rate dt and Rodrigues' sin|u|/|u|, (1 - cos|u|)/|u|^2 (series below _SMALL_ANGLE): exp(S(u))
    = I + s S(u) + c S(u)^2. The series take |u|^2: no square root unless the angle is large."""
    ux, uy, uz = -rate[0] * dt, -rate[1] * dt, -rate[2] * dt
    a2 = ux * ux + uy * uy + uz * uz
    if a2 < _SMALL_ANGLE_SQUARED:
        return ux, uy, uz, _sinc_series(a2), _cosc_series(a2)
    angle = math.sqrt(a2)
    return ux, uy, uz, math.sin(angle) / angle, (1.0 - math.cos(angle)) / a2


@njit
def rotate_gravity(rate, dt, v, out):
    """A world-fixed vector in body axes after turning at constant `rate` (rad/s) for `dt` s.

    Solves dv/dt = -S(rate) v (seed eq. 26, first block) exactly: v(dt) = exp(-S(rate) dt) v,
    by Rodrigues' formula. `out` may be `v`. Returns the turn (u = -rate dt and Rodrigues'
    coefficients), for `turn_vector` to turn other vectors by it without computing it again.
    """
    turn = _rodrigues_coefficients(rate, dt)
    turn_vector(turn, v, out)
    return turn


@njit
def turn_of(rate, dt):
    """The turn over dt at constant `rate` (rad/s) as `rotate_gravity` returns it, for `turn_vector`."""
    return _rodrigues_coefficients(rate, dt)


@njit
def turn_vector(turn, v, out):
    """out = (I + s S(u) + c S(u)^2) v, `turn` = (u, s, c) as `rotate_gravity` returns it; `out` may be `v`."""
    rodrigues_turn(turn, v, out)


@inline
def rodrigues_turn(turn, v, out):
    """`turn_vector`, inline (a separate njit function and an inlined copy may fuse multiply-adds apart)."""
    ux, uy, uz, s, c = turn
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
        t2 = theta * theta
        r1, r2 = dt * _sinc_series(t2), dt * dt * _cosc_series(t2)
        i1, i2 = r2, dt * dt * dt * _sinc3_series(t2)
    else:
        r1, r2 = math.sin(theta) / norm, (1.0 - math.cos(theta)) / (norm * norm)
        i1, i2 = (1.0 - math.cos(theta)) / (norm * norm), (theta - math.sin(theta)) / norm**3
    # K = S(u) (K[i, j] = -e_ijk u_k) and K^2 = u u^T - |u|^2 I, entry by entry
    xx, yy, zz = ux * ux, uy * uy, uz * uz
    squared_norm = xx + yy + zz
    k = ((0.0, -uz, uy), (uz, 0.0, -ux), (-uy, ux, 0.0))
    k2 = (
        (xx - squared_norm, ux * uy, ux * uz),
        (ux * uy, yy - squared_norm, uy * uz),
        (ux * uz, uy * uz, zz - squared_norm),
    )
    for i in range(3):
        for j in range(3):
            eye = 1.0 if i == j else 0.0
            rotation[i, j] = eye + r1 * k[i][j] + r2 * k2[i][j]
            integral[i, j] = dt * eye + i1 * k[i][j] + i2 * k2[i][j]


@njit
def flu_roll_pitch(v):
    """Roll and pitch (FLU, rad) of the body-axes 'up' direction v (any length), eq. (2) with atan2."""
    return math.atan2(v[1], v[2]), math.atan2(-v[0], math.sqrt(v[1] * v[1] + v[2] * v[2]))


# Below this tangent of the angle between two directions, `atan2_near` and `angle_between` take the
# angle by its series instead of atan2 (the usual case: one sample's turn, a filter's innovation; 0.05
# is 10 rad/s at 200 Hz). The series stop at the 13th power: the first term left out is below 1e-17 of
# the result (0.05^14 / 15 = 4e-20).
_SMALL_TANGENT = 0.05
# (-1)^k / (2k + 1), k = 1..6: the coefficients of atan's Taylor series after the first
_ATAN_COEFFICIENTS = tuple((-1.0) ** k / (2 * k + 1) for k in range(1, 7))


@njit
def _atan_series(z):
    """atan(z) for |z| <= _SMALL_TANGENT (Taylor to z^13, Horner form)."""
    z2 = z * z
    c = _ATAN_COEFFICIENTS
    tail = c[3] + z2 * (c[4] + z2 * c[5])
    return z + z * z2 * (c[0] + z2 * (c[1] + z2 * (c[2] + z2 * tail)))


@njit
def atan2_near(y, x, angle0, y0, x0):
    """atan2(y, x), knowing `angle0` = atan2(y0, x0) (+ 2 pi k) of a nearby direction (y0, x0): angle0
    plus the angle between the two directions, by its series when that is small (a libm atan2 call
    saved), else atan2(y, x) itself. The same angle either way, up to rounding; not wrapped."""
    cross, dot = x0 * y - y0 * x, x0 * x + y0 * y
    if abs(cross) < _SMALL_TANGENT * dot:
        return angle0 + _atan_series(cross / dot)
    return math.atan2(y, x)


@njit
def angle_between(y, x, angle0, y0, x0):
    """wrap_angle(atan2(y, x) - angle0), knowing `angle0` = atan2(y0, x0) (+ 2 pi k): by the series of
    the angle between the directions (y0, x0) and (y, x) when it is small, else with atan2(y, x)."""
    cross, dot = x0 * y - y0 * x, x0 * x + y0 * y
    if abs(cross) < _SMALL_TANGENT * dot:
        return _atan_series(cross / dot)
    return wrap_angle(math.atan2(y, x) - angle0)


@inline
def flu_roll_pitch_near(v, roll_pitch, trig):
    """`flu_roll_pitch(v)` (roll wrapped, pitch in [-pi/2, pi/2]), knowing the angles `roll_pitch` of
    a nearby direction and `trig` = (sin, cos) of its roll, then of its pitch, or any multiples of
    them (`atan2_near`: batista passes its last x1's (y, z) and (-x, |(y, z)|)). Scalar, augmented and
    batista take their predicted or kept angles by it."""
    sin_roll, cos_roll, sin_pitch, cos_pitch = trig
    roll = atan2_near(v[1], v[2], roll_pitch[0], sin_roll, cos_roll)
    pitch = atan2_near(-v[0], math.sqrt(v[1] * v[1] + v[2] * v[2]), roll_pitch[1], sin_pitch, cos_pitch)
    return wrap_angle(roll), min(max(pitch, -0.5 * math.pi), 0.5 * math.pi)


@inline
def flu_innovations(measured, predicted_up, predicted):
    """wrap_angle(flu_roll_pitch(measured) - predicted) per axis: the inclinometer's angles (eq. 2)
    minus the predicted ones, `predicted` being the angles of the direction `predicted_up`
    (`angle_between`: no atan2 call when they are close)."""
    m, v = measured, predicted_up
    roll = angle_between(m[1], m[2], predicted[0], v[1], v[2])
    m_h, v_h = math.sqrt(m[1] * m[1] + m[2] * m[2]), math.sqrt(v[1] * v[1] + v[2] * v[2])
    pitch = angle_between(-m[0], m_h, predicted[1], -v[0], v_h)
    return roll, pitch


@njit
def flu_up_direction(roll, pitch, out):
    """Unit 'up' direction in FLU body axes for the given roll and pitch (eq. 1, FLU signs)."""
    cp = math.cos(pitch)
    out[0] = -math.sin(pitch)
    out[1] = cp * math.sin(roll)
    out[2] = cp * math.cos(roll)


# A mode whose estimate is roll and pitch keeps the sines and cosines of their halves beside them
# (state fields, `ANGLE_HALVES_FIELDS`): kept for each corrected estimate, they give the next
# prediction's 'up' direction and the output quaternion, which would otherwise take two trig calls each.
ANGLE_HALVES_FIELDS = [
    ("halves", np.float64, 4),  # sin(roll/2), cos(roll/2), sin(pitch/2), cos(pitch/2) of `halves_of`
    ("halves_of", np.float64, 2),  # rad, the roll and pitch they belong to
    ("halves_turns", np.int64),  # how many times in a row `keep_angle_halves` turned them
]
# `keep_angle_halves` turns the kept halves at most this many times in a row, then takes sin and cos
# again: each turn rounds by an ulp or two, which so adds up to a few 1e-14 at most, not over a recording.
_HALVES_TURNS = 1000


@inline
def _halves_trig(roll, pitch):
    """sin(roll/2), cos(roll/2), sin(pitch/2), cos(pitch/2), by trig calls."""
    half_roll, half_pitch = 0.5 * roll, 0.5 * pitch
    return math.sin(half_roll), math.cos(half_roll), math.sin(half_pitch), math.cos(half_pitch)


@inline
def _turn_halves(halves, i, change):
    """(sin, cos) of an angle in halves[i], halves[i + 1] -> those of the angle + `change` (angle
    addition; sin and cos of the small change by their series)."""
    c2 = change * change
    sine, cosine = change * _sinc_series(c2), 1.0 - c2 * _cosc_series(c2)
    s, c = halves[i], halves[i + 1]
    halves[i], halves[i + 1] = s * cosine + c * sine, c * cosine - s * sine


@inline
def keep_angle_halves(state):
    """Keep the halves' sines and cosines of `state.roll_pitch` (`ANGLE_HALVES_FIELDS`): the kept ones
    turned by half of each angle's change when both are below 0.2 rad (the usual sample: no trig
    call); else, and after `_HALVES_TURNS` turns in a row, sin and cos of the halves."""
    roll_pitch, halves, kept = state.roll_pitch, state.halves, state.halves_of
    half_change_roll, half_change_pitch = 0.5 * (roll_pitch[0] - kept[0]), 0.5 * (roll_pitch[1] - kept[1])
    small = abs(half_change_roll) < _SMALL_ANGLE and abs(half_change_pitch) < _SMALL_ANGLE
    if small and halves[1] > 0.0 and state.halves_turns < _HALVES_TURNS:  # (a zeroed record keeps none)
        _turn_halves(halves, 0, half_change_roll)
        _turn_halves(halves, 2, half_change_pitch)
        state.halves_turns += 1
    else:
        halves[0], halves[1], halves[2], halves[3] = _halves_trig(roll_pitch[0], roll_pitch[1])
        state.halves_turns = 0
    kept[0], kept[1] = roll_pitch[0], roll_pitch[1]


@njit
def angle_halves(state):
    """sin(roll/2), cos(roll/2), sin(pitch/2), cos(pitch/2) of `state.roll_pitch`: those kept if they
    belong to it, else computed (whatever wrote the angles: a start, `set_state`, the smoother). A
    zeroed record keeps none: cos(roll/2) > 0 for every roll in [-pi, pi)."""
    roll_pitch, kept, halves = state.roll_pitch, state.halves_of, state.halves
    if roll_pitch[0] == kept[0] and roll_pitch[1] == kept[1] and halves[1] > 0.0:
        return halves[0], halves[1], halves[2], halves[3]
    return _halves_trig(roll_pitch[0], roll_pitch[1])


@njit
def flu_up_from_halves(halves, out):
    """`flu_up_direction` from the sines and cosines of roll/2 and pitch/2 (double-angle formulas);
    returns sin and cos of roll, then of pitch."""
    sr, cr, sp, cp = halves
    sin_roll, cos_roll = 2.0 * sr * cr, (cr - sr) * (cr + sr)
    sin_pitch, cos_pitch = 2.0 * sp * cp, (cp - sp) * (cp + sp)
    out[0], out[1], out[2] = -sin_pitch, cos_pitch * sin_roll, cos_pitch * cos_roll
    return sin_roll, cos_roll, sin_pitch, cos_pitch


@njit
def wrap_angle(angle):
    """Angle in [-pi, pi): a compare in the usual case (|angle| < 3 pi), a modulo otherwise."""
    if -math.pi <= angle < math.pi:
        return angle
    if -3.0 * math.pi <= angle < 3.0 * math.pi:
        return angle - 2.0 * math.pi if angle >= math.pi else angle + 2.0 * math.pi
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit
def half_angle(cosine, sine):
    """(sin(x/2), cos(x/2)) of an angle x in [-pi, pi] from its cosine and sine, without trig calls:
    each half-angle formula where it does not cancel (cos(x/2) >= 0, sin(x/2) has the sign of sin x)."""
    if cosine >= 0.0:
        c = math.sqrt(0.5 * (1.0 + cosine))
        return sine / (2.0 * c), c
    s = math.copysign(math.sqrt(0.5 * (1.0 - cosine)), sine)
    return s, sine / (2.0 * s)


@inline
def write_outputs(roll, pitch, bias_flu, cov_flu, frd, out_roll_pitch, out_quaternion, out_bias, out_cov):
    """Outputs in the IMU's own convention from the FLU-internal estimate (`write_outputs_halves`)."""
    halves = _halves_trig(roll, pitch)
    write_outputs_halves(roll, pitch, halves, bias_flu, cov_flu, frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@inline
def write_outputs_halves(
    roll, pitch, halves, bias_flu, cov_flu, frd, out_roll_pitch, out_quaternion, out_bias, out_cov
):
    """Outputs in the IMU's own convention from the FLU-internal estimate; `halves` = sin and cos of
    roll/2, then of pitch/2.

    Quaternion: IMU-to-world (z up), zero yaw (ZYX), scalar-last; for FRD, the FLU tilt times the
    180 deg turn about x. Roll/pitch: FRD pitch is the negated FLU pitch (nose up positive).
    """
    sr, cr, sp, cp = halves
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


# What every mode's state record holds besides its own estimate: the last sample, calibrated (FLU).
INPUT_STATE_FIELDS = [
    ("initialized", np.bool_),  # False: the next sample starts the filter
    ("t_prev", np.float64),  # s, stamp of the last sample taken
    ("w_prev", np.float64, 3),  # rad/s, its gyro rate (FLU)
    ("a_prev", np.float64, 3),  # m/s^2, its calibrated accelerometer reading (FLU)
    ("a_lowpass", np.float64, 3),  # m/s^2, accelerometer low-passed in an inertial frame, body axes (FLU)
    ("a_lowpass_rate", np.float64, 3),  # m/s^3, a second-order low-pass's derivative (inertial frame), body axes (FLU)
    ("lowpass_elapsed", np.float64),  # s since the first sample, for the low-pass's start (mean)
    ("disturbance", np.float64),  # m^2/s^4: mean square of the accel innovation (accel_lowpass.disturbance_factor)
    # (dt, T, 1 - exp(-dt / T)) of the last interval, for `first_order_weight`: the accelerometer
    # low-pass's (T = accel_lowpass_time) and the disturbance average's (T = accel_disturbance_time)
    ("lowpass_weight", np.float64, 3),
    ("disturbance_weight", np.float64, 3),
]
# What every mode's scratch record holds: this step's inputs (recomputed from the state each step).
INPUT_SCRATCH_FIELDS = [
    ("a_now", np.float64, 3),  # m/s^2, calibrated accelerometer reading at t (FLU)
    ("w_mean", np.float64, 3),  # rad/s, mean gyro rate over the interval (FLU)
    ("a_mean", np.float64, 3),  # m/s^2, mean accelerometer reading over the interval (FLU)
    ("a_measured", np.float64, 3),  # m/s^2, what the correction uses: a_now or its low-pass (FLU)
    ("accel_plausible", np.bool_),  # False: a_now is the last plausible reading, not this sample's
]
# The head of every mode's packed parameters: the common parameters, in the filter's axes.
COMMON_PARAMS_FIELDS = [
    ("frd", np.bool_),  # imu_frame == 'frd'
    ("imu_sign", np.float64, 3),  # IMU axes to FLU: (1, -1, -1) for FRD, ones for FLU
    ("accel_bias", np.float64, 3),  # m/s^2, IMU axes (subtracted before the turn to FLU)
    ("gyro_bias", np.float64, 3),  # rad/s, FLU axes (turned once here, not in every step)
    ("gyro_ending", np.bool_),  # gyro_interval == 'ending'
    ("accel_lowpass_time", np.float64),  # s, 0: the accelerometer as it is
    ("accel_lowpass_order", np.int64),  # 1: first order; 2: second-order Butterworth (accel_lowpass.lowpass_accel)
    ("accel_min_sq", np.float64),  # (m/s^2)^2: |a|^2 below it is implausible (ACCEL_MIN_G * gravity)^2
    ("accel_max_sq", np.float64),  # (m/s^2)^2: |a|^2 above it is implausible (accel_max_g * gravity)^2
    ("gyro_range", np.float64),  # rad/s: |w| at or above it on an axis is saturated
    ("max_gap", np.float64),  # s: a longer interval re-initialises the attitude
    ("gravity", np.float64),  # m/s^2
]


def record_dtype(common: list, own: list) -> np.dtype:
    """A record type: the common fields, then a mode's own (numba reads records' fields by name)."""
    return np.dtype(common + own, align=True)


def pack_common(params, packed: np.ndarray) -> None:
    """Fill the common head of a packed parameter record from a `CommonParams` record."""
    frd = params.imu_frame == "frd"
    sign = np.diag(FLU_FROM_FRD_MATRIX) if frd else np.ones(3)
    packed["frd"] = frd
    packed["imu_sign"] = sign
    packed["accel_bias"] = params.accel_bias
    packed["gyro_bias"] = sign * np.asarray(params.gyro_bias, dtype=float)
    packed["gyro_ending"] = params.gyro_interval == "ending"
    packed["accel_lowpass_time"] = params.accel_lowpass_time
    packed["accel_lowpass_order"] = params.accel_lowpass_order
    packed["accel_min_sq"] = (ACCEL_MIN_G * params.gravity) ** 2
    packed["accel_max_sq"] = (params.accel_max_g * params.gravity) ** 2
    packed["gyro_range"] = params.gyro_range
    packed["max_gap"] = params.max_gap
    packed["gravity"] = params.gravity


def pack(params, dtype: np.dtype) -> np.ndarray:
    """A one-element array of the packed parameter record `dtype`: the common head (`pack_common`),
    then every other field of `dtype` copied from the parameter of the same name."""
    packed = record(dtype)
    pack_common(params, packed)
    for name in dtype.names[len(COMMON_PARAMS_FIELDS) :]:
        packed[name] = getattr(params, name)
    return packed


# SampleStatus codes (status.py) as plain ints: compile-time constants in the compiled steps.
UPDATED, STARTED, REINITIALISED = int(SampleStatus.UPDATED), int(SampleStatus.STARTED), int(SampleStatus.REINITIALISED)
GYRO_SATURATED, ACCEL_IMPLAUSIBLE = int(SampleStatus.GYRO_SATURATED), int(SampleStatus.ACCEL_IMPLAUSIBLE)
NOT_FINITE, TIME_NOT_INCREASING = int(SampleStatus.NOT_FINITE), int(SampleStatus.TIME_NOT_INCREASING)
NO_START = int(SampleStatus.NO_START)


@inline
def prepare_inputs(state, scratch, p, t, gyro, accel, accel_mean=True):
    """Check a sample, turn it into calibrated FLU inputs, and return (status, dt): a SampleStatus
    code (status.py, where each is defined) and the interval since the last sample (0 on a start).

    Writes into `scratch` the calibrated FLU accelerometer reading at t (also as `a_measured`) and,
    on an update, the interval's mean gyro rate (`gyro_interval`, see the module docstring) and, if
    `accel_mean` (a constant of the caller: a mode that never reads it passes False), the mean
    accelerometer reading (trapezoidal); then remembers the sample in `state`. A start
    (STARTED, REINITIALISED) also starts the accelerometer low-pass. A saturated gyro reading is
    clipped to +-gyro_range; an implausible accelerometer reading is replaced by the last plausible
    one (`accel_plausible` False), so nothing from it reaches the model; a saturated sample restarts
    the low-pass (it was turned with the clipped rate): from its reading, or from the next plausible
    one (`accel_lowpass.lowpass_accel`). A refused sample (negative status) changes nothing.
    """
    # the seven values in one test: x * 0 is 0 when x is finite, NaN when it is infinite or NaN (one
    # compare and branch instead of seven)
    zero = t * 0.0
    for i in range(3):
        zero += gyro[i] * 0.0 + accel[i] * 0.0
    if not zero == 0.0:
        return NOT_FINITE, 0.0
    dt = t - state.t_prev
    back_over_gap = -dt > p.max_gap  # a recording looped, or the sample after a corrupt future stamp
    if state.initialized and not dt > 0.0 and not back_over_gap:
        return TIME_NOT_INCREASING, 0.0
    sign, bias = p.imu_sign, p.accel_bias
    a_now, w_prev, a_prev = scratch.a_now, state.w_prev, state.a_prev
    a_squared = 0.0
    for i in range(3):
        a_now[i] = sign[i] * (accel[i] - bias[i])
        a_squared += a_now[i] * a_now[i]
    plausible = p.accel_min_sq <= a_squared <= p.accel_max_sq
    start = not state.initialized or dt > p.max_gap or back_over_gap
    if start and not plausible:
        return NO_START, 0.0
    status = UPDATED if plausible else ACCEL_IMPLAUSIBLE
    if start:
        status = STARTED if not state.initialized else REINITIALISED
        dt = 0.0
    scratch.accel_plausible = plausible
    w_mean, a_mean, gyro_range = scratch.w_mean, scratch.a_mean, p.gyro_range
    for i in range(3):
        if not plausible:
            a_now[i] = a_prev[i]
        w_now = sign[i] * gyro[i]
        if not -gyro_range < w_now < gyro_range:
            w_now = gyro_range if w_now > 0.0 else -gyro_range
            if not start:
                status = GYRO_SATURATED
                # the low-pass was turned by the clipped rate too: it restarts from this reading
                state.lowpass_elapsed = 0.0
        scratch.a_measured[i] = a_now[i]
        if start:
            state.a_lowpass[i] = a_now[i]
            state.a_lowpass_rate[i] = 0.0
        else:
            w_mean[i] = w_now if p.gyro_ending else 0.5 * (w_prev[i] + w_now)
            if accel_mean:
                a_mean[i] = 0.5 * (a_prev[i] + a_now[i])
        w_prev[i] = w_now
        a_prev[i] = a_now[i]
    if start:
        state.lowpass_elapsed = 0.0
    state.t_prev = t
    state.initialized = True
    return status, dt


# Below this dt / T, `first_order_weight` takes 1 - exp(-dt / T) by its Taylor series instead of a
# libm exp call (the usual sample: dt / T is 0.01 at 200 Hz for T = 0.5 s). The series stops at the
# 9th power: the first term left out is below 1e-18 of the result under 0.05 (0.05^9 / 10!).
_SMALL_DECAY = 0.05
# (-1)^k / (k + 1)!, k = 0..8: 1 - exp(-x) = x (1 - x/2 + x^2/6 - ...)
_DECAY_COEFFICIENTS = tuple((-1.0) ** k / math.factorial(k + 1) for k in range(9))


@njit
def _decay_complement_series(x):
    """1 - exp(-x) for 0 <= x < _SMALL_DECAY (Taylor to x^9, Horner form)."""
    c = _DECAY_COEFFICIENTS
    tail = c[4] + x * (c[5] + x * (c[6] + x * (c[7] + x * c[8])))
    return x * (c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * tail))))


@inline
def first_order_weight(kept, dt, time_constant):
    """1 - exp(-dt / time_constant): the weight of a new sample in a first-order low-pass over an
    interval dt (its exact discretization, rate independent). `kept` = (dt, time_constant, weight) of
    the last call (a state field): a run of equal intervals (an IMU's fixed rate) computes it once, and
    the weight is the same number either way. Below _SMALL_DECAY by its series: an IMU whose stamps
    jitter changes dt at every sample, and three libm exp calls a sample (the accelerometer's
    low-pass, the disturbance's and the rest detector's) cost more than the rest of a scalar step's
    correction (issue 9)."""
    if kept[0] != dt or kept[1] != time_constant:
        x = dt / time_constant
        weight = _decay_complement_series(x) if x < _SMALL_DECAY else -math.expm1(-x)
        kept[0], kept[1], kept[2] = dt, time_constant, weight
    return kept[2]


@njit
def saturation_variance(p, dt):
    """Variance (rad^2) added to each tilt angle for a saturated gyro sample (status.py): the body
    turned at least gyro_range for dt, by how much more is unknown; one more range's worth of turn
    (gyro_range dt) is taken as its standard deviation, so the next corrections trust the
    accelerometer again rather than the integrated gyro."""
    return (p.gyro_range * dt) ** 2
