"""Accuracy of the default filters (issue 8): a large gyro bias learnt in hover with translational
bursts, and causality (an estimate never depends on later samples)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.rotations import inclination_error, tilt_quaternion
from uav_attitude_est.sim.hover import GRAVITY, RATE, hover_with_bursts
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.core


def _rms_deg(error, where):
    return float(np.degrees(np.sqrt(np.mean(error[where] ** 2))))


@pytest.mark.parametrize("bias_deg", [(5.0, -5.0, 2.0), (5.0, 5.0, 5.0), (-5.0, 5.0, -5.0), (2.0, -3.0, 1.0)])
def test_batista_learns_a_5_deg_s_gyro_bias_in_hover_with_bursts_within_15_s(bias_deg):
    # Issue 8: below 1 deg inclination RMSE from 15 s on, after a gyro bias of up to 5 deg/s per axis.
    # Measured (seeds 0-2): 0.63-0.87 deg with the defaults (0.64-0.86 without the bias hold, session 5's;
    # 0.66-0.89 with session 4's, 0.70-0.81
    # before the rate-scaled Sigma_g and the larger P(0) of the bias; the defaults were chosen among the
    # settings 15 % inside the goal on seeds 0 and 1, batista.py); the seed's filter (issue 8's choices
    # off) 4.7-6.0 deg at 5 deg/s, 2.7-2.9 at [2, -3, 1] deg/s (0.27-0.33 of it); the accelerometer
    # alone 3.4 deg (0.19-0.26 of it).
    bias = np.radians(bias_deg)
    for seed in (0, 1):
        t, gyro, accel, truth = hover_with_bursts(bias, seed)
        after_15_s = t >= 15.0
        est = estimate(t, gyro, accel, mode="batista")
        error = _rms_deg(inclination_error(est.quaternion, truth), after_15_s)
        assert error < 1.0, (seed, error)
        before = estimate(t, gyro, accel, mode="batista", **seed_filter_params("batista"))
        accel_alone = tilt_quaternion(*roll_pitch_from_accel(accel))
        assert error < 0.4 * _rms_deg(inclination_error(before.quaternion, truth), after_15_s)
        assert error < 0.5 * _rms_deg(inclination_error(accel_alone, truth), after_15_s)
        # the x and y biases are observable in hover (z only through the small tilts)
        np.testing.assert_allclose(np.degrees(est.gyro_bias[after_15_s, :2].mean(axis=0)), bias_deg[:2], atol=0.5)


@pytest.mark.parametrize("bias_deg", [(2.0, -3.0, 1.0), (5.0, -5.0, 2.0)])
def test_batista_does_not_learn_a_sustained_linear_acceleration_as_gyro_bias(bias_deg):
    # bias_disturbance_scale (the bias hold, batista._bias_hold): hover with a gyro bias and sustained
    # translations, 5 s at 1 m/s^2 then 5 s back every 20 s (the accelerometer's low-pass of 1 s keeps
    # most of it: a tilt of the measured gravity of up to 6 deg for seconds, which the full gain partly
    # turns into an x/y bias). From 30 s on (the bias learnt), seeds 0-3 at both biases: the x/y bias
    # error's RMS 0.22-0.24 deg/s with the hold against 0.31-0.33 without (0.71-0.73 of it), its
    # largest 0.47-0.56 against 0.61-0.69; the inclination RMS 0.91-0.93 of the filter's without it.
    # Bounds: 0.8 and 0.96 of the unheld filter's (above every measured ratio, below 1: no hold gives
    # 1), and 0.3 deg/s (the x/y bias is learnt: the hold must not stop learning altogether).
    bias = np.radians(bias_deg)
    for seed in (0, 1):
        t, gyro, accel, truth = hover_with_bursts(bias, seed, duration=90.0, burst=1.0, burst_time=5.0, period=20.0)
        learnt = t >= 30.0
        held, unheld = (estimate(t, gyro, accel, mode="batista", bias_disturbance_scale=s) for s in (2.0, 0.0))
        bias_rms, inclination_rms = [], []
        for est in (held, unheld):
            bias_rms.append(float(np.degrees(np.sqrt(np.mean((est.gyro_bias[learnt, :2] - bias[:2]) ** 2)))))
            inclination_rms.append(_rms_deg(inclination_error(est.quaternion, truth), learnt))
        assert bias_rms[0] < 0.3 and bias_rms[0] < 0.8 * bias_rms[1], (seed, bias_rms)
        assert inclination_rms[0] < 0.96 * inclination_rms[1], (seed, inclination_rms)


def yawing_tilted_body_translating(rate: float, frequency: float = 1.0, amplitude: float = 1.0, duration: float = 30.0):
    """Noise-free IMU (FLU) tilted by a fixed roll 0.15 and pitch 0.1 rad, yawing at 1 rad/s, pushed
    along the world's x axis by `amplitude` sin(2 pi `frequency` t) m/s^2. Returns t, gyro (the mean
    rate over the interval ending at each stamp), accel, true IMU-to-world quaternions."""
    t = np.arange(int(duration * rate)) / rate
    attitude = Rotation.from_euler("ZYX", np.stack([t, np.full_like(t, 0.1), np.full_like(t, 0.15)], axis=-1))
    mean_rate = (attitude[:-1].inv() * attitude[1:]).as_rotvec() * rate
    push = amplitude * np.sin(2 * np.pi * frequency * t)
    accel = attitude.inv().apply(np.stack([push, np.zeros_like(t), np.full_like(t, GRAVITY)], axis=-1))
    return t, np.vstack([mean_rate[:1], mean_rate]), accel, attitude.as_quat()


def _bundled_broad_trial():
    from pathlib import Path

    from uav_attitude_est.data.bags import read_imu

    return read_imu(Path(__file__).resolve().parents[1] / "bags" / "broad_01_undisturbed_slow_rotation_A")


def test_batista_started_in_motion_holds_its_bias_until_the_first_rest():
    # bias_rate_hold (batista._bias_hold): until the first rest the bias is learnt at 1 / (1 + |w|^2 /
    # w_h^2) of its rate. The bundled BROAD trial (slow rotation, 100-120 deg/s) cut at a third starts
    # in motion; the trial's bias is what the whole recording's filter ends with, at rest. Over the
    # first 60 s the bias error was at most 7.35 deg/s without the hold (mean 1.26) and 1.08 with it
    # (mean 0.62, 0.49 of the unheld): asserted with margin, below 2 deg/s and 0.6 of the unheld mean. This is
    # the hold alone (levelling_time 0); with the default levelling (0.5 s, which keeps the start's running
    # mean from being learnt as a bias) the unheld error is at most 2.31 deg/s, the defaults' 0.55 (mean
    # 0.45): asserted below 1 deg/s.
    imu = _bundled_broad_trial()
    t, gyro, accel = imu.t, imu.gyro, imu.accel
    truth = estimate(t, gyro, accel, mode="batista").gyro_bias[-1]
    start = int(np.searchsorted(t - t[0], (t[-1] - t[0]) / 3.0))
    first_minute = t[start:] - t[start] < 60.0

    def bias_error(**params):
        bias = estimate(t[start:], gyro[start:], accel[start:], mode="batista", **params).gyro_bias
        return np.degrees(np.linalg.norm(bias - truth, axis=1))[first_minute]

    errors = {hold: bias_error(bias_rate_hold=hold, levelling_time=0.0) for hold in (0.5, 0.0)}
    assert errors[0.0].max() > 5.0  # the case: without the hold the bias goes wrong
    assert errors[0.5].max() < 2.0
    assert errors[0.5].mean() < 0.6 * errors[0.0].mean()
    assert bias_error().max() < 1.0


def test_batista_bias_rate_hold_leaves_a_start_at_rest_as_it_was():
    # The same trial as recorded starts with a rest: the hold acts only until that rest is detected
    # (0.5 s), while |w| is the bias, 0.008 rad/s (a factor 1 - 3e-4): measured 3.6e-8 apart at most
    # in the quaternion, asserted below 1e-6; the trial's own error is the one in BENCHMARKS.md.
    imu = _bundled_broad_trial()
    held = estimate(imu.t, imu.gyro, imu.accel, mode="batista").quaternion
    unheld = estimate(imu.t, imu.gyro, imu.accel, mode="batista", bias_rate_hold=0.0).quaternion
    assert np.abs(held - unheld).max() < 1e-6


@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_levelling_takes_a_start_inside_a_translation_to_the_running_mean(rate):
    # levelling_time (accel_lowpass.levelling): a filter started at the peak of a 0.5 Hz, 3 m/s^2 push
    # (its first reading 17 deg from gravity) on the tilted, yawing body. Without levelling augmented's
    # adaptive noise keeps that start (its innovation is the start's own error) and its bias learns the
    # running mean's shrinking error. RMS inclination error from 5 s on, levelling 1 s against none,
    # measured at 100, 200 and 1000 Hz: augmented 0.62-0.63 against 1.99-2.00 deg (0.313-0.315 of it),
    # batista 1.515-1.516 against 2.466-2.469 (0.614-0.615), scalar the same to 1e-6 (its adaptive
    # scale, 5 m/s^2, hardly distrusts a start). Bounds: 0.4 and 0.7 of the filter without levelling.
    t, gyro, accel, truth = yawing_tilted_body_translating(rate, frequency=0.5, amplitude=3.0, duration=30.0)
    start = int(round(0.5 * rate))  # sin(2 pi 0.5 t) at its peak
    t, gyro, accel, truth = t[start:], gyro[start:], accel[start:], truth[start:]
    later = t - t[0] >= 5.0
    for mode, bound in (("augmented", 0.4), ("batista", 0.7)):
        levelled, unlevelled = (
            _rms_deg(inclination_error(estimate(t, gyro, accel, mode=mode, levelling_time=s).quaternion, truth), later)
            for s in (1.0, 0.0)
        )
        assert levelled < bound * unlevelled, (mode, levelled, unlevelled)


def test_levelling_leaves_a_start_at_rest_almost_as_it_was():
    # The bundled BROAD trial starts at rest: levelling there is on still readings. Measured, levelling
    # 1 s against none: at most 0.053 deg apart (augmented, whose x/y bias it learns 1 s later), batista
    # 0.014, scalar 6e-6; asserted below 0.1 deg.
    imu = _bundled_broad_trial()
    for mode in MODES:
        levelled, unlevelled = (
            estimate(imu.t, imu.gyro, imu.accel, mode=mode, levelling_time=lev).quaternion for lev in (1.0, 0.0)
        )
        assert np.degrees(inclination_error(levelled, unlevelled)).max() < 0.1, mode


@pytest.mark.parametrize("rate", [100.0, 1000.0])
@pytest.mark.parametrize("order", [1, 2])
def test_the_accelerometer_lowpass_attenuates_a_translation_as_its_transfer_function_while_turning(order, rate):
    # The low-pass runs in an inertial frame (accel_lowpass.lowpass_accel): on a body yawing at 1 rad/s
    # the world-fixed 1 Hz push is attenuated by |H(i w)| of the continuous filter, whatever the
    # rate: first order 1/|1 + i w T|, second-order Butterworth 1/sqrt(1 + (w / w_c)^4) with
    # w_c = sqrt(2) / T (mean delay T): 0.157 and 0.050 at T = 1 s. The estimate is read through the
    # scalar filter trusting its inclinometer (R tiny, Q large), so its inclination error is the
    # low-pass's: amplitude |H| A / g, RMS that / sqrt(2). Measured: within 0.02 % of the prediction
    # at both rates (the small-angle tilt and the held reading cost about 1e-4); 1 % allowed.
    t, gyro, accel, truth = yawing_tilted_body_translating(rate)
    values = {"accel_lowpass_order": order, "accel_lowpass_time": 1.0, "accel_disturbance_scale": 0.0}
    trusting = {"angle_process_noise": (1e2, 1e2), "measurement_noise": (1e-12, 1e-12)}
    est = estimate(t, gyro, accel, mode="scalar", **values, **trusting)
    w = 2 * np.pi * 1.0
    gain = 1.0 / math.hypot(1.0, w) if order == 1 else 1.0 / math.sqrt(1.0 + (w / math.sqrt(2.0)) ** 4)
    predicted = np.degrees(gain * 1.0 / GRAVITY / math.sqrt(2.0))
    assert _rms_deg(inclination_error(est.quaternion, truth), t >= 10.0) == pytest.approx(predicted, rel=0.01)


def _mean_rates(rec):
    """The mean rate over the interval ending at each stamp (what MEMS gyros output); sample 0 as sampled."""
    q = Rotation.from_quat(rec.reference)
    return np.vstack([rec.gyro[:1], (q[:-1].inv() * q[1:]).as_rotvec() / np.diff(rec.t)[:, None]])


def still_then_turning(gyro_bias_deg, seed: int, still: float = 20.0, turning: float = 40.0):
    """An IMU still for `still` s (tilted, at rotating_body's first attitude), then turning about all
    axes (rotating_body); a constant gyro bias, white noise of a quiet MEMS IMU at rest (gyro 0.2
    deg/s, accelerometer 0.03 m/s^2 per sample). Returns t, gyro, accel, true quaternions."""
    rng = np.random.default_rng(seed)
    n = int(still * RATE)
    rec = rotating_body(RATE, turning)
    t = np.concatenate([np.arange(n) / RATE, still + rec.t])
    gyro = np.vstack([np.zeros((n, 3)), _mean_rates(rec)]) + np.radians(gyro_bias_deg)
    accel = np.vstack([np.tile(rec.accel[0], (n, 1)), rec.accel])
    gyro += rng.normal(0.0, math.radians(0.2), gyro.shape)
    accel += rng.normal(0.0, 0.03, accel.shape)
    return t, gyro, accel, np.vstack([np.tile(rec.reference[0], (n, 1)), rec.reference])


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("bias_deg", [(1.0, -1.5, 1.8), (-1.8, 1.0, -1.5)])
def test_the_gyro_bias_is_measured_at_rest_on_every_axis(mode, bias_deg):
    # rest detection (rest_detection.rest_detected) and the zero angular rate update: still, the gyro reads
    # its bias, on the axis about gravity too, which the accelerometer cannot show (scalar: every
    # bias, which its model has no state for; augmented: z). Measured (seeds 0, 1) after the 20 s rest,
    # and the error of the 40 s of turning after it: batista every axis within 0.02 deg/s (without it
    # z 0.6-1.2 deg/s off), 0.07-0.09 deg against 0.14-0.17 without; augmented within 0.04 deg/s (x,
    # y learnt from the accelerometer too; without it z is the parameter, 0: 1.5-1.8 deg/s off),
    # 0.07-0.13 deg against 1.34-1.58; scalar within 0.01 deg/s (without: the parameter, 0), 0.05 deg
    # against 3.5-4.0. Bounds: 0.1 deg/s (2.4 to 10 times the measured), 0.75 of the error.
    for seed in (0, 1):
        t, gyro, accel, truth = still_then_turning(bias_deg, seed)
        end_of_rest, turning = np.searchsorted(t, 20.0) - 1, t >= 20.0
        with_rest = estimate(t, gyro, accel, mode=mode)
        without = estimate(t, gyro, accel, mode=mode, rest_bias_noise=0.0)
        np.testing.assert_allclose(np.degrees(with_rest.gyro_bias[end_of_rest]), bias_deg, atol=0.1)
        assert abs(np.degrees(without.gyro_bias[end_of_rest, 2]) - bias_deg[2]) > 0.5
        errors = [_rms_deg(inclination_error(e.quaternion, truth), turning) for e in (with_rest, without)]
        assert errors[0] < 0.75 * errors[1], errors


# measured (seeds 0, 1) error with the default / with scale_factor_noise 0, and the bound on their ratio
SCALE_FACTOR_BOUNDS = {"scalar": 0.99, "augmented": 0.95, "batista": 0.9}


@pytest.mark.parametrize("mode", MODES)
def test_the_filters_trust_the_gyro_less_in_fast_turns_with_a_scale_factor_error(mode):
    # scale_factor_noise: the angles' (gravity's) process noise grows with |w|^2. A gyro with 1.5-2 %
    # scale-factor and 0.3-0.6 % misalignment errors, turning at up to 84 deg/s (rotating_body speed 3)
    # with quiet sensors; error from 10 s on, seeds 0 and 1, against the same filter with it off:
    # batista 0.75-0.76 deg against 0.875-0.90 (it never rests here, so bias_rate_hold keeps the rate
    # errors out of its bias as well; with that off 0.82-0.84 against 1.32-1.36: its fixed Sigma_g is
    # small, 1e-4, the rate term does the work); augmented 0.83-0.85 against 0.92-0.94; scalar 0.75-0.76
    # against 0.77-0.78 (ratios 0.85, 0.62 without the hold, 0.90, 0.98). Bounds: SCALE_FACTOR_BOUNDS and
    # 0.75 for batista without the hold, each above its measured ratios and below 1.
    error_matrix = np.array([[0.02, 0.005, -0.004], [-0.003, -0.015, 0.006], [0.004, -0.005, 0.01]])
    for seed in (0, 1):
        rng = np.random.default_rng(seed)
        rec = rotating_body(RATE, 60.0, speed=3.0)
        gyro = _mean_rates(rec) @ (np.eye(3) + error_matrix).T + rng.normal(0.0, math.radians(0.2), rec.gyro.shape)
        accel = rec.accel + rng.normal(0.0, 0.03, rec.accel.shape)
        errors = [
            _rms_deg(
                inclination_error(estimate(rec.t, gyro, accel, mode=mode, **v).quaternion, rec.reference), rec.t >= 10.0
            )
            for v in ({}, {"scale_factor_noise": 0.0})
            + (
                ({"bias_rate_hold": 0.0}, {"bias_rate_hold": 0.0, "scale_factor_noise": 0.0})
                if mode == "batista"
                else ()
            )
        ]
        assert errors[0] < SCALE_FACTOR_BOUNDS[mode] * errors[1], errors
        if mode == "batista":
            assert errors[2] < 0.75 * errors[3], errors


@pytest.mark.parametrize("mode", MODES)
def test_estimates_are_causal_changing_the_future_leaves_the_past_unchanged(mode):
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=4, duration=20.0)
    cut = len(t) // 2
    rng = np.random.default_rng(5)
    other_gyro, other_accel = gyro.copy(), accel.copy()
    other_gyro[cut:] += rng.normal(0.0, 0.5, other_gyro[cut:].shape)
    other_accel[cut:] = rng.normal(0.0, 5.0, other_accel[cut:].shape) + [0.0, 0.0, GRAVITY]
    other_t = t.copy()
    other_t[cut:] += 0.003 * np.arange(len(t) - cut)  # different later stamps too
    original = estimate(t, gyro, accel, mode=mode)
    changed = estimate(other_t, other_gyro, other_accel, mode=mode)
    for name in ("quaternion", "roll", "pitch", "gyro_bias", "tilt_covariance"):
        a, b = getattr(original, name), getattr(changed, name)
        np.testing.assert_array_equal(a[:cut], b[:cut], err_msg=name)  # bit for bit up to the change
        assert not np.array_equal(a[cut:], b[cut:], equal_nan=True) or name == "gyro_bias" and mode == "scalar"


@pytest.mark.parametrize("mode", MODES)
def test_the_accelerometer_is_trusted_less_during_strong_linear_accelerations(mode):
    # accel_disturbance_scale (the accelerometer's noise adapted to its innovation's mean square): in
    # hover with bursts of 4 m/s^2 (a 24 deg error of the accelerometer's angle), no gyro bias, the
    # error from 15 s on is 0.87-0.96 of the fixed-noise filter's for every mode (seeds 0-2; scalar
    # 0.88-0.89; batista 0.71-0.79 (its s is 2 m/s^2, and its bias hold stays on): 1.07-1.18 deg against
    # 1.41-1.58 (0.82-0.83 without the hold, session 5); augmented 0.20-0.22 since session 6: 1.01-1.12
    # deg against 4.92-4.96, its small R (3e-6) is only right with the noise adapted, s 0.125 m/s^2;
    # 0.93-0.96 with session 5's R 3e-4 and s 5). The bound: 0.97. At the 1 m/s^2 of the bias
    # test above, D stays far below s^2 and the errors move by less than 0.05 deg.
    for seed in (0, 1):
        t, gyro, accel, truth = hover_with_bursts(np.zeros(3), seed, burst=4.0)
        after_15_s = t >= 15.0
        errors = [
            _rms_deg(inclination_error(estimate(t, gyro, accel, mode=mode, **values).quaternion, truth), after_15_s)
            for values in ({}, {"accel_disturbance_scale": 0.0})
        ]
        assert errors[0] < 0.97 * errors[1], (seed, errors)


# session 5's defaults of what modes_grid.py searched (README: how the defaults were chosen)
SESSION_5 = {
    "scalar": {"measurement_noise": (1e-4, 1e-4), "scale_factor_noise": 3e-5, "accel_disturbance_scale": 5.0},
    "augmented": {
        "measurement_noise": (3e-4, 3e-4),
        "scale_factor_noise": 3e-5,
        "accel_disturbance_scale": 5.0,
        "bias_process_noise": (1e-8, 1e-8),
    },
}


@pytest.mark.parametrize("mode", ["scalar", "augmented"])
@pytest.mark.parametrize("bias_deg", [(5.0, -5.0, 2.0), (5.0, 5.0, 5.0), (-5.0, 5.0, -5.0), (2.0, -3.0, 1.0)])
def test_scalar_and_augmented_follow_an_unlearnt_gyro_bias_no_more_than_before(mode, bias_deg):
    # Their defaults were re-chosen (session 6) only among the settings no worse than the former ones
    # in this hover: neither model learns every bias in motion (scalar none, augmented not z), and a
    # smaller adaptive noise scale lets a tilt error from the bias raise the accelerometer's
    # innovation, which lowers its weight, which lets the error grow (scalar 57 deg with R 3e-4 and
    # s 1 m/s^2, its best settings on BROAD). Measured from 15 s on (seeds 0-2): scalar the same as
    # before to the bit (7.1-14.8 deg: only rest_time moved, and this hover never rests), augmented
    # 0.51-0.85 of before (0.88-3.67 deg against 1.14-4.22). Bound: not above before.
    former = {**SESSION_5[mode], "rest_time": 1.5}
    for seed in (0, 1):
        t, gyro, accel, truth = hover_with_bursts(np.radians(bias_deg), seed)
        after_15_s = t >= 15.0
        errors = [
            _rms_deg(inclination_error(estimate(t, gyro, accel, mode=mode, **values).quaternion, truth), after_15_s)
            for values in ({}, former)
        ]
        assert errors[0] <= errors[1], (seed, errors)
