"""Angle and gyro-bias Kalman filter per axis: seed sections 2.1.4 and 2.2.4, eqs. (11)-(13), (23)-(25).

Model per axis, state x = [angle, b] (roll with the x-gyro bias, pitch with the y-gyro bias):
    d/dt [angle, b] = [[0, -1], [0, 0]] [angle, b] + [1, 0] w_m + noise,    y = [1, 0] x + n,
with intensities Q = diag(q_angle, q_bias) (rad^2/s, rad^2/s^3) and R (rad^2*s). Its stationary
gain is the CARE solution (design.py; [sqrt(3), -1] for Q = I, R = 1) and the complementary pair
(18). The z-gyro bias is not observable from gravity in this model: it starts as the `gyro_bias`
parameter's z and only rest measures it (below; with rest detection off it stays the parameter).

Sampled form (per sample, dt from the stamps):
- prediction: the mean gyro rate minus the bias estimate turns the body-axes 'up' direction
  (kinematics.py; the seed's `angle += (w_m - b) dt` near hover); the covariance uses the
  exact transition F = [[1, -dt], [0, 1]] and the exact process noise of the white-noise model
      Qd = [[q_angle dt + q_bias dt^3/3, -q_bias dt^2/2], [-q_bias dt^2/2, q_bias dt]],
  q_angle = angle_process_noise + scale_factor_noise |w|^2 (the gyro's rate-proportional errors,
  scalar.py).
- correction: H = [1, 0], measurement variance R / dt, roll innovation wrapped to [-pi, pi).
- at rest (`rest_detection.rest_detected`, batista's detector) the gyro reading measures every bias:
  w = b + noise, variance `rest_bias_noise` / dt (the zero angular rate update, `_rest_correct`): on
  x and y H = [0, 1] of each axis's state; z, outside the per-axis states, is a scalar Kalman filter
  of its own (a constant bias, prior variance `initial_rest_bias_variance`) that only rest updates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_attitude_est.core import accel_lowpass, rest_detection
from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.jit import inline, njit
from uav_attitude_est.core.modes import scalar
from uav_attitude_est.core.modes.contract import ComplementaryPair, ModeSpec, NoiseStatistics, Sweep
from uav_attitude_est.core.params import accel_disturbance_scale, levelling_time, positive, rest_time


@dataclass(frozen=True)
class AugmentedParams(scalar.ScalarParams):
    """Angle and gyro bias per axis, seed eqs. (11)-(13), (23)-(25): the scalar filter's
    parameters and those of the bias state."""

    # Default tuning (issue 8, session 6), re-chosen with the rest detection by batista's rule (one
    # setting for every real recording, the lowest worst ratio to VQF over the datasets, among the
    # settings no worse than the former defaults in a hover with gyro biases of up to 5 deg/s:
    # benchmarks/modes_grid.py, BENCHMARKS.md "Session 6"), Q = 3e-5 kept (only ratios set the gains):
    # R = 3e-6 (was 3e-4; 1e-3 before issue 8) with the adaptive accelerometer noise's scale 0.125 m/s^2
    # (was 5): the accelerometer trusted much more while its innovation is small, much less in linear
    # accelerations (a drone's vibration counts: the seed's Experiment C hover noise, D about 0.016
    # m^2/s^4, is s^2 and doubles R); the rate-scaled Q 1e-4 s (was 3e-5), the bias random walk 1e-9 (was 1e-8); rest
    # detected after 1.5 s as before (scalar's 0.5 s: 0.0002 deg worse on BROAD, better on dfjimu).
    # P(0)[1,1] stays 1e-4: with 1e-2 (0.03 deg better on the recordings, session 3) a restart in
    # motion takes more than 5 s to settle (test_bad_samples: 1.3 deg mean 5-20 s after it, against
    # 0.18 deg), the per-axis model mistaking the turning for bias.
    angle_process_noise: tuple[float, float] = positive(
        "rad^2/s",
        "Q (Q[0,0] in augmented): intensity of the gyro angle random walk, [roll, pitch]",
        (3e-5, 3e-5),
        length=2,
    )
    measurement_noise: tuple[float, float] = positive(
        "rad^2*s", "R: intensity of the inclinometer angle noise, [roll, pitch]", (3e-6, 3e-6), length=2
    )
    accel_disturbance_scale: float = accel_disturbance_scale(0.125)
    scale_factor_noise: float = scalar.scale_factor_noise(1e-4)
    bias_process_noise: tuple[float, float] = positive(
        "rad^2/s^3", "Q[1,1]: intensity of the gyro bias random walk, [roll (x), pitch (y)]", (1e-9, 1e-9), length=2
    )
    initial_bias_variance: float = positive("rad^2/s^2", "P(0)[1,1]: variance of the initial gyro bias", 1e-4)
    # Rest detection (scalar's fields, issue 8, session 5): what it buys is the z bias, which nothing else
    # here measures (BROAD's trials start at rest with a z bias of about 0.5 deg/s: its mean error 0.632
    # -> 0.588 deg); the x and y biases are learnt from the accelerometer at rest already (within 0.03
    # deg/s). initial_rest_bias_variance is z's prior. rest_time 0.5 s (session 8: modes_grid.py's rule
    # with its tie-break, BROAD's worst ratio 0.9986 against 1.5 s's 0.9981; dfjimu 1.8127 -> 1.7115 deg).
    rest_time: float = rest_time(0.5)
    # Levelling 0.5 s (session 9, modes_grid.py --grid levelling_time=0,0.25,0.5,1.0 --proxies cut): started a
    # third in, BROAD / dfjimu / px4 1.804 / 1.020 / 1.010 -> 1.346 / 0.984 / 0.982 x VQF (its small R and
    # adaptive scale kept the first reading's tilt, and the x/y bias learnt the running mean's error); as
    # recorded BROAD 0.5560 -> 0.5561, dfjimu 1.7115 -> 1.7164, px4 0.1400 -> 0.1405. 1 s (cut BROAD 1.236)
    # fails the hover limit (4.93 deg against 4.22: the bias is learnt later).
    levelling_time: float = levelling_time(0.5)


STATE = km.record_dtype(
    km.INPUT_STATE_FIELDS + rest_detection.REST_STATE_FIELDS,
    [
        ("roll_pitch", np.float64, 2),  # rad, FLU
        ("bias", np.float64, 2),  # rad/s, x- and y-gyro bias (FLU): roll's and pitch's
        ("cov", np.float64, (2, 2, 2)),  # cov[axis]: covariance of (angle, bias) of that axis
        ("z_bias", np.float64),  # rad/s, z-gyro bias (FLU), measured at rest only
        ("z_bias_variance", np.float64),  # rad^2/s^2
    ]
    + km.ANGLE_HALVES_FIELDS,
)
SCRATCH = scalar.SCRATCH
PARAMS = km.record_dtype(
    km.COMMON_PARAMS_FIELDS,
    [
        ("angle_process_noise", np.float64, 2),
        ("bias_process_noise", np.float64, 2),
        ("measurement_noise", np.float64, 2),
        ("initial_angle_variance", np.float64),
        ("initial_bias_variance", np.float64),
        ("accel_disturbance_scale", np.float64),
        ("accel_disturbance_time", np.float64),
        ("scale_factor_noise", np.float64),
        ("levelling_time", np.float64),
        ("initial_rest_bias_variance", np.float64),
        ("rest_bias_noise", np.float64),
        ("rest_gyro_threshold", np.float64),
        ("rest_accel_threshold", np.float64),
        ("rest_time", np.float64),
    ],
)


def pack(params: AugmentedParams) -> np.ndarray:
    return km.pack(params, PARAMS)


def set_state(state, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the estimate with a given FLU attitude and gyro bias."""
    state["roll_pitch"] = roll, pitch
    state["bias"] = gyro_bias[0], gyro_bias[1]
    state["z_bias"] = gyro_bias[2]


@inline
def _start(state, p, measured):
    """The first sample: the inclinometer's angles, the `gyro_bias` parameter, covariance P(0)."""
    state.roll_pitch[0], state.roll_pitch[1] = measured
    state.bias[0], state.bias[1] = p.gyro_bias[0], p.gyro_bias[1]
    state.z_bias, state.z_bias_variance = p.gyro_bias[2], p.initial_rest_bias_variance
    state.cov[:, :, :] = 0.0
    for axis in range(2):
        state.cov[axis, 0, 0], state.cov[axis, 1, 1] = p.initial_angle_variance, p.initial_bias_variance


@inline
def _predict(state, scratch, p, dt):
    """Turn 'up' by the mean rate minus the bias; P = F P F^T + Qd per axis. Returns the predicted
    angles and the turn (`kinematics.rotate_gravity`)."""
    rate, up = scratch.rate, scratch.up
    rate[0] = scratch.w_mean[0] - state.bias[0]
    rate[1] = scratch.w_mean[1] - state.bias[1]
    rate[2] = scratch.w_mean[2] - state.z_bias
    trig = km.flu_up_from_halves(km.angle_halves(state), up)
    turn = km.rotate_gravity(rate, dt, up, up)  # the low-pass turns by it too (lowpass_accel)
    # the gyro's rate-proportional errors (scale_factor_noise): q_angle + scale_factor_noise |w|^2
    extra = p.scale_factor_noise * (rate[0] * rate[0] + rate[1] * rate[1] + rate[2] * rate[2])
    for axis in range(2):
        c = state.cov[axis]
        q_angle, q_bias = p.angle_process_noise[axis] + extra, p.bias_process_noise[axis]
        p00 = c[0, 0] - 2.0 * dt * c[0, 1] + dt * dt * c[1, 1] + q_angle * dt + q_bias * dt**3 * (1.0 / 3.0)
        p01 = c[0, 1] - dt * c[1, 1] - q_bias * dt * dt / 2.0
        p11 = c[1, 1] + q_bias * dt
        c[0, 0], c[0, 1], c[1, 0], c[1, 1] = p00, p01, p01, p11
    return km.flu_roll_pitch_near(up, state.roll_pitch, trig), turn


@inline
def _correct(state, scratch, p, dt, predicted, innovations):
    """H = [1, 0], measurement variance R' / dt, R' = R (1 + D / s^2) adapted to linear
    accelerations (`accel_lowpass.disturbance_factor`); P = P- - K S K^T written so that it stays
    symmetric. `innovations`: the wrapped measured - predicted angles (`kinematics.flu_innovations`).
    While levelling (`accel_lowpass.levelling`) R' = R and the bias's gain is 0, K = [p00 / S, 0]: the
    covariance of that gain (the Joseph form's) is P[0,0] and P[0,1] as with the full gain, P[1,1] kept."""
    factor = accel_lowpass.disturbance_factor(state, p, dt, scratch.a_now, scratch.up, p.gravity)
    levelling = accel_lowpass.levelling(state, p)
    if levelling:
        factor = 1.0
    for axis in range(2):
        c = state.cov[axis]
        p00, p01, p11 = c[0, 0], c[0, 1], c[1, 1]
        # K = [p00, p01] / S, S = p00 + R' / dt, by one division: dt / (S dt)
        inverse = dt / (p00 * dt + factor * p.measurement_noise[axis])
        gain_angle, gain_bias = p00 * inverse, p01 * inverse
        innovation = innovations[axis]
        state.roll_pitch[axis] = predicted[axis] + gain_angle * innovation
        c[0, 0] = p00 - gain_angle * p00
        c[0, 1] = c[1, 0] = p01 - gain_angle * p01
        if not levelling:
            state.bias[axis] += gain_bias * innovation
            c[1, 1] = p11 - gain_bias * p01
    state.roll_pitch[0] = km.wrap_angle(state.roll_pitch[0])
    km.keep_angle_halves(state)


@inline
def _rest_correct(state, scratch, dt, variance):
    """At rest (`rest_detection.rest_detected`) the gyro measures its biases: y = w = b + noise, variance
    `variance` = rest_bias_noise / dt (the zero angular rate update, Groves 2013, sec. 15.3.3, as
    batista's `_rest_correct`). x, y: H = [0, 1] on each axis's (angle, bias), so the angle moves by
    its covariance with the bias; z: the scalar filter of the z bias."""
    for axis in range(2):
        c = state.cov[axis]
        p00, p01, p11 = c[0, 0], c[0, 1], c[1, 1]
        inverse = 1.0 / (p11 + variance)
        gain_angle, gain_bias = p01 * inverse, p11 * inverse
        innovation = scratch.w_mean[axis] - state.bias[axis]
        state.roll_pitch[axis] += gain_angle * innovation
        state.bias[axis] += gain_bias * innovation
        c[0, 0] = p00 - gain_angle * p01
        c[0, 1] = c[1, 0] = p01 - gain_angle * p11
        c[1, 1] = p11 - gain_bias * p11
    state.roll_pitch[0] = km.wrap_angle(state.roll_pitch[0])
    km.keep_angle_halves(state)
    state.z_bias, state.z_bias_variance = rest_detection.bias_at_rest(
        state.z_bias, state.z_bias_variance, scratch.w_mean[2], variance
    )


@inline
def _reinitialise(state, p, measured):
    """After a gap over max_gap: the angles from the inclinometer with variance P(0)[0,0], their
    cross-covariance with the bias zero; the bias estimate and its variance kept."""
    state.roll_pitch[0], state.roll_pitch[1] = measured
    for axis in range(2):
        c = state.cov[axis]
        c[0, 0], c[0, 1], c[1, 0] = p.initial_angle_variance, 0.0, 0.0


@inline
def step(state, scratch, p, t, gyro, accel):
    """One sample; returns its SampleStatus code (core/status.py; negative: refused, state unchanged)."""
    status, dt = km.prepare_inputs(state, scratch, p, t, gyro, accel, accel_mean=False)  # (batista's input)
    if status == km.STARTED or status == km.REINITIALISED:
        rest_detection.start_rest_detection(state, scratch)
    if status == km.STARTED:
        _start(state, p, km.flu_roll_pitch(scratch.a_now))
    elif status == km.REINITIALISED:
        _reinitialise(state, p, km.flu_roll_pitch(scratch.a_now))
    elif status >= 0:
        predicted, turn = _predict(state, scratch, p, dt)
        accel_lowpass.lowpass_accel(state, scratch, p, turn, dt)
        if status == km.UPDATED:
            _correct(state, scratch, p, dt, predicted, km.flu_innovations(scratch.a_measured, scratch.up, predicted))
        else:  # correction skipped (status.py): the prediction is the estimate
            state.roll_pitch[0], state.roll_pitch[1] = predicted
            if status == km.GYRO_SATURATED:
                for axis in range(2):
                    state.cov[axis, 0, 0] += km.saturation_variance(p, dt)
        if rest_detection.rest_detected(state, scratch, p, status, dt):
            _rest_correct(state, scratch, dt, p.rest_bias_noise / dt)
    return status


@inline
def read(state, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    # FLU values into the outputs first; write_outputs_halves then only applies the frame's signs in place
    out_bias[0], out_bias[1], out_bias[2] = state.bias[0], state.bias[1], state.z_bias
    out_cov[0, 0], out_cov[1, 1] = state.cov[0, 0, 0], state.cov[1, 0, 0]
    out_cov[0, 1] = out_cov[1, 0] = 0.0
    roll, pitch, halves = state.roll_pitch[0], state.roll_pitch[1], km.angle_halves(state)
    km.write_outputs_halves(
        roll, pitch, halves, out_bias, out_cov, p.frd, out_roll_pitch, out_quaternion, out_bias, out_cov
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


def _complementary_pair(params: AugmentedParams, axis: int) -> tuple[str, dict]:
    from uav_attitude_est.core import design  # scipy: for the report only, not at a node's start-up

    gain = design.augmented_gain(
        params.angle_process_noise[axis], params.bias_process_noise[axis], params.measurement_noise[axis]
    )
    return f"L = [{gain[0]:.3g}, {gain[1]:.3g}]", design.augmented_transfer_functions(gain)


R_FACTORS = (0.1, 1.0, 10.0, 100.0)  # R relative to the configured R, Q fixed (seed 2.1.6)


def _r_variants(params: AugmentedParams) -> list[tuple[str, dict]]:
    r = params.measurement_noise
    return [
        (
            f"R = {r[1] * factor:.2g}" + (" (configured)" if factor == 1.0 else ""),
            {"measurement_noise": [r[0] * factor, r[1] * factor]},
        )
        for factor in R_FACTORS
    ]


def noise_parameters(stats: NoiseStatistics) -> dict[str, object]:
    """As the scalar filter's: the bias random walk is not seen in a short window, its default stays."""
    return scalar.noise_parameters(stats)


SPEC = ModeSpec(
    name="augmented",
    params=AugmentedParams,
    state_dtype=STATE,
    scratch_dtype=SCRATCH,
    params_dtype=PARAMS,
    pack=pack,
    set_state=set_state,
    read=read_record,
    run_batch=run_batch,
    noise_parameters=noise_parameters,
    gyro_bias_variance=lambda state: np.array([state["cov"][0, 1, 1], state["cov"][1, 1, 1], state["z_bias_variance"]]),
    bias_axes="xyz",
    colour="tab:orange",
    complementary_pair=ComplementaryPair("(18)", "14", _complementary_pair),
    sweep=Sweep("R, with Q fixed", "18-19, 24-25", _r_variants),
    seed_filter=(
        ("angle_process_noise", (1e-4, 1e-4)),
        ("measurement_noise", (1e-3, 1e-3)),
        ("accel_disturbance_scale", 0.0),
        ("scale_factor_noise", 0.0),
        ("rest_bias_noise", 0.0),
        ("bias_process_noise", (1e-8, 1e-8)),
        ("levelling_time", 0.0),
    ),
)
