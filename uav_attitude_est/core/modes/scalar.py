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
The gyro bias is not in the Kalman state: the `gyro_bias` parameter (a calibration) is subtracted
until rest detection (`rest_detection.rest_detected`, batista's detector) measures it: at rest the gyro
reading is the bias, w = b + noise of variance `rest_bias_noise` / dt, a scalar Kalman filter per
axis (`rest_detection.bias_at_rest`, a constant bias of prior variance `initial_rest_bias_variance`);
the bias subtracted is the `gyro_bias` output.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from uav_attitude_est.core import accel_lowpass, rest_detection
from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.jit import inline, njit
from uav_attitude_est.core.modes.contract import ComplementaryPair, ModeSpec, NoiseStatistics, Sweep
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

# Default tuning (issue 8). The inclinometer angles of the accelerometer low-passed in an inertial
# frame (accel_lowpass_time, 1 s), with a gyro-to-inclinometer crossover of sqrt(Q/R) = 1 rad/s
# (before: R = 1e-3 on the raw reading, crossover 0.32 rad/s); Q grows with the rate by
# scale_factor_noise 3e-5 s (batista's 0.008 m^2/s^3 is g^2 times 8e-5 s). Re-chosen with the rest
# detection in session 6 by batista's rule (one setting for every real recording, the lowest worst
# ratio to VQF over the datasets, among the settings no worse than these in a hover with gyro biases
# of up to 5 deg/s: benchmarks/modes_grid.py, BENCHMARKS.md "Session 6"): only rest_time moves, 1.5 ->
# 0.5 s (dfjimu has short rests only). The settings better on BROAD (a larger R, a smaller adaptive
# noise scale: 0.555 deg with R 3e-4 and 1 m/s^2, below VQF's 0.557) follow an unlearnt gyro bias
# (57 deg in that hover, against 14.7): this model has no state for it.
MEASUREMENT_NOISE = 1e-4
SCALE_FACTOR_NOISE = 3e-5
ACCEL_DISTURBANCE_SCALE = 5.0
REST_TIME = 0.5


def scale_factor_noise(default: float) -> Any:
    """The field `scale_factor_noise` (s) of scalar's and augmented's records; `default` the mode's."""
    return spec(
        default,
        "s",
        "Q grows by this times |w|^2 (w the bias-corrected rate, rad/s): the gyro's scale-factor and "
        "misalignment errors, proportional to the rate, as white noise (the relative rate error's "
        "variance times its correlation time). 0: a fixed Q (the seed's filter)",
        minimum=0.0,
    )


@dataclass(frozen=True)
class ScalarParams(CommonParams):
    """Per-axis Kalman filter, seed eqs. (6)-(10): state = angle, input = gyro rate."""

    angle_process_noise: tuple[float, float] = positive(
        "rad^2/s",
        "Q (Q[0,0] in augmented): intensity of the gyro angle random walk, [roll, pitch]",
        (1e-4, 1e-4),
        length=2,
    )
    measurement_noise: tuple[float, float] = positive(
        "rad^2*s", "R: intensity of the inclinometer angle noise, [roll, pitch]", (MEASUREMENT_NOISE,) * 2, length=2
    )
    initial_angle_variance: float = positive("rad^2", "P(0)[0,0]: variance of the first inclinometer angle", 0.1)
    accel_disturbance_scale: float = accel_disturbance_scale(ACCEL_DISTURBANCE_SCALE)
    accel_disturbance_time: float = accel_disturbance_time()
    scale_factor_noise: float = scale_factor_noise(SCALE_FACTOR_NOISE)
    # Levelling 0.5 s (session 9, modes_grid.py --grid levelling_time=0,0.25,0.5,1.0 --proxies cut: the rule
    # over the recordings as recorded and started a third in): started in motion, BROAD 1.207 -> 1.177 x VQF;
    # as recorded unchanged (they start at rest; scalar's adaptive scale, 5 m/s^2, hardly distrusts a start).
    levelling_time: float = levelling_time(0.5)

    # Rest detection (issue 8, session 5): at rest the gyro measures its bias, which this model has no
    # state for (BROAD's trials start at rest, biases up to 0.5 deg/s: scalar's mean error there 0.806
    # -> 0.675 deg; px4 0.219 -> 0.147; dfjimu and justa unchanged, README's ablation).
    initial_rest_bias_variance: float = positive(
        "rad^2/s^2",
        "variance of the initial gyro bias (the gyro_bias parameter) on the axes only rest detection "
        "measures (scalar: all three, augmented: z): large, so that the first rest sets it",
        0.1,
    )
    rest_bias_noise: float = rest_bias_noise()
    rest_gyro_threshold: float = rest_gyro_threshold()
    rest_accel_threshold: float = rest_accel_threshold()
    rest_time: float = rest_time(REST_TIME)


STATE = km.record_dtype(
    km.INPUT_STATE_FIELDS + rest_detection.REST_STATE_FIELDS,
    [
        ("roll_pitch", np.float64, 2),  # rad, FLU
        ("cov", np.float64, (2, 2)),  # rad^2, diagonal: the two axes are independent filters
        ("bias", np.float64, 3),  # rad/s, gyro bias (FLU): the parameter until rest measures it
        ("bias_variance", np.float64, 3),  # rad^2/s^2
    ]
    + km.ANGLE_HALVES_FIELDS,
)
SCRATCH = km.record_dtype(
    km.INPUT_SCRATCH_FIELDS,
    [
        ("rate", np.float64, 3),  # rad/s, bias-corrected mean rate (FLU)
        ("up", np.float64, 3),  # predicted body-axes 'up' direction
    ],
)
PARAMS = km.record_dtype(
    km.COMMON_PARAMS_FIELDS,
    [
        ("angle_process_noise", np.float64, 2),
        ("measurement_noise", np.float64, 2),
        ("initial_angle_variance", np.float64),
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


def pack(params: ScalarParams) -> np.ndarray:
    return km.pack(params, PARAMS)


def set_state(state, roll: float, pitch: float, gyro_bias: np.ndarray, accel_norm: float) -> None:
    """Overwrite the estimate with a given FLU attitude and gyro bias."""
    state["roll_pitch"] = roll, pitch
    state["bias"] = gyro_bias


@inline
def _start(state, p, measured):
    """The first sample: the inclinometer's angles, variance P(0)."""
    state.roll_pitch[0], state.roll_pitch[1] = measured
    state.cov[:, :] = 0.0
    state.cov[0, 0] = state.cov[1, 1] = p.initial_angle_variance


@inline
def _predict(state, scratch, p, dt):
    """Turn the 'up' direction by the bias-corrected mean rate; P += (Q + scale_factor_noise |w|^2) dt.
    Returns the predicted angles and the turn (`kinematics.rotate_gravity`)."""
    rate, up = scratch.rate, scratch.up
    for i in range(3):
        rate[i] = scratch.w_mean[i] - state.bias[i]
    trig = km.flu_up_from_halves(km.angle_halves(state), up)
    turn = km.rotate_gravity(rate, dt, up, up)  # the low-pass turns by it too (lowpass_accel)
    # the gyro's rate-proportional errors (scale_factor_noise): Q + scale_factor_noise |w|^2
    extra = p.scale_factor_noise * (rate[0] * rate[0] + rate[1] * rate[1] + rate[2] * rate[2])
    for axis in range(2):
        state.cov[axis, axis] = state.cov[axis, axis] + (p.angle_process_noise[axis] + extra) * dt
    return km.flu_roll_pitch_near(up, state.roll_pitch, trig), turn


@inline
def _correct(state, scratch, p, dt, predicted, innovation):
    """K = P / (P + R' / dt); angle = predicted + K (measured - predicted), `innovation` the wrapped
    measured - predicted (`kinematics.flu_innovations`). R' = R (1 + D / s^2), adapted to linear
    accelerations (`accel_lowpass.disturbance_factor`), R itself while levelling (`accel_lowpass.levelling`)."""
    factor = accel_lowpass.disturbance_factor(state, p, dt, scratch.a_now, scratch.up, p.gravity)
    if accel_lowpass.levelling(state, p):
        factor = 1.0
    for axis in range(2):
        variance = state.cov[axis, axis]
        gain = variance * dt / (variance * dt + factor * p.measurement_noise[axis])  # one division, not two
        state.roll_pitch[axis] = predicted[axis] + gain * innovation[axis]
        state.cov[axis, axis] = (1.0 - gain) * variance
    state.roll_pitch[0] = km.wrap_angle(state.roll_pitch[0])
    km.keep_angle_halves(state)


@inline
def step(state, scratch, p, t, gyro, accel):
    """One sample; returns its SampleStatus code (core/status.py; negative: refused, state unchanged).
    A re-initialisation after a gap is a start that keeps the bias (and its variance)."""
    status, dt = km.prepare_inputs(state, scratch, p, t, gyro, accel, accel_mean=False)  # (batista's input)
    if status == km.STARTED or status == km.REINITIALISED:
        rest_detection.start_rest_detection(state, scratch)
        if status == km.STARTED:  # a re-initialisation keeps the bias
            for i in range(3):
                state.bias[i], state.bias_variance[i] = p.gyro_bias[i], p.initial_rest_bias_variance
        _start(state, p, km.flu_roll_pitch(scratch.a_now))
    elif status >= 0:
        predicted, turn = _predict(state, scratch, p, dt)
        accel_lowpass.lowpass_accel(state, scratch, p, turn, dt)
        if status == km.UPDATED:
            _correct(state, scratch, p, dt, predicted, km.flu_innovations(scratch.a_measured, scratch.up, predicted))
        else:  # correction skipped (status.py): the prediction is the estimate
            state.roll_pitch[0], state.roll_pitch[1] = predicted
            if status == km.GYRO_SATURATED:
                for axis in range(2):
                    state.cov[axis, axis] += km.saturation_variance(p, dt)
        if rest_detection.rest_detected(state, scratch, p, status, dt):
            for i in range(3):
                state.bias[i], state.bias_variance[i] = rest_detection.bias_at_rest(
                    state.bias[i], state.bias_variance[i], scratch.w_mean[i], p.rest_bias_noise / dt
                )
    return status


@inline
def read(state, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    roll_pitch = state.roll_pitch
    km.write_outputs_halves(
        roll_pitch[0],
        roll_pitch[1],
        km.angle_halves(state),
        state.bias,  # the bias it subtracts (FLU; write_outputs_halves turns it back)
        state.cov,
        p.frd,
        out_roll_pitch,
        out_quaternion,
        out_bias,
        out_cov,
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
    """Roll turns about x, pitch about y (FLU and FRD alike): the gyro axes that drive them."""
    return {
        "angle_process_noise": [
            float(stats.gyro_variance[0] * stats.period),
            float(stats.gyro_variance[1] * stats.period),
        ],
        "measurement_noise": [
            float(stats.inclinometer_variance[0] * stats.period),
            float(stats.inclinometer_variance[1] * stats.period),
        ],
    }


def _complementary_pair(params: ScalarParams, axis: int) -> tuple[str, dict]:
    from uav_attitude_est.core import design  # scipy: for the report only, not at a node's start-up

    gain = design.scalar_gain(params.angle_process_noise[axis], params.measurement_noise[axis])
    return f"L = {gain:.3g}", design.scalar_transfer_functions(gain)


RATIOS = (0.1, 1.0, 10.0, 100.0, 1000.0)  # R/Q, s^2 (the seed's "R/Q" ratios)


def _ratio_variants(params: ScalarParams) -> list[tuple[str, dict]]:
    q = params.angle_process_noise
    return [
        (f"R/Q = {ratio:g} s$^2$ (L = {1 / np.sqrt(ratio):.3g})", {"measurement_noise": [q[0] * ratio, q[1] * ratio]})
        for ratio in RATIOS
    ]


SPEC = ModeSpec(
    name="scalar",
    params=ScalarParams,
    state_dtype=STATE,
    scratch_dtype=SCRATCH,
    params_dtype=PARAMS,
    pack=pack,
    set_state=set_state,
    read=read_record,
    run_batch=run_batch,
    noise_parameters=noise_parameters,
    gyro_bias_variance=lambda state: state["bias_variance"].copy(),
    bias_axes="xyz",
    colour="tab:blue",
    complementary_pair=ComplementaryPair("(15)", "13", _complementary_pair),
    sweep=Sweep("R/Q ratios", "15-17, 22-23", _ratio_variants),
    seed_filter=(
        ("measurement_noise", (1e-3, 1e-3)),
        ("accel_disturbance_scale", 0.0),
        ("scale_factor_noise", 0.0),
        ("rest_bias_noise", 0.0),
        ("levelling_time", 0.0),
    ),
)
