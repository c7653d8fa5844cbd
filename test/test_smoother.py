"""The offline smoother (`estimate(..., smooth=True)`, core/smoother.py): more accurate than the causal
filter on simulated flights, uses the future, reverses time exactly, same outputs as estimate()."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_accuracy import GRAVITY, RATE, _rms_deg, hover_with_bursts

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core import smoother
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.core.smoother import reversed_stream

pytestmark = pytest.mark.core


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("bias_deg", [(0.0, 0.0, 0.0), (2.0, -3.0, 1.0)])
def test_smoothed_error_is_below_the_causal_one(mode, bias_deg):
    # Two estimates from disjoint data (the past, the future) with independent errors of equal size
    # average to 1/sqrt(2) = 0.71 of either; the fusion by covariances should do at least that well
    # less a 5 % margin (0.75). Measured over the whole minute (seeds 0-2): without bias 0.48-0.54
    # (scalar), 0.60-0.66 (augmented), 0.62-0.63 (batista); with the seed's [2, -3, 1] deg/s bias
    # 0.31 (scalar: its fixed-bias lag runs one way forward and the other way backward, and cancels),
    # 0.35-0.38 (augmented), 0.51-0.54 (batista: the bias is known from the start, from the future).
    for seed in (0, 1):
        t, gyro, accel, truth = hover_with_bursts(np.radians(bias_deg), seed)
        everywhere = np.ones(len(t), bool)
        causal = _rms_deg(inclination_error(estimate(t, gyro, accel, mode=mode).quaternion, truth), everywhere)
        smoothed = _rms_deg(
            inclination_error(estimate(t, gyro, accel, mode=mode, smooth=True).quaternion, truth), everywhere
        )
        assert smoothed < 0.75 * causal, (seed, smoothed, causal)


def _tumbling(gyro_interval: str, duration: float = 4.0):
    """Noise-free tumbling without linear acceleration: the gyro is the exact mean rate of the interval
    the convention says a sample covers (rad/s), the accelerometer gravity in body axes."""
    t = np.arange(int(duration * RATE)) / RATE
    angles = np.stack([2.0 * t, 0.6 * np.sin(2.0 * t), 0.5 * np.sin(3.0 * t)], axis=-1)  # yaw, pitch, roll
    attitude = Rotation.from_euler("ZYX", angles)
    mean_rate = (attitude[:-1].inv() * attitude[1:]).as_rotvec() * RATE  # over (t_k, t_{k+1}]
    if gyro_interval == "ending":
        gyro = np.vstack([mean_rate[:1], mean_rate])  # sample k: the interval ending at t_k
    else:  # trapezoid, (w_{k-1} + w_k) / 2, is exact for a constant body rate
        rate = np.array([1.5, -1.0, 2.0])
        attitude = attitude[0] * Rotation.from_rotvec(np.outer(t, rate))
        gyro = np.tile(rate, (len(t), 1))
    accel = attitude.inv().apply([0.0, 0.0, GRAVITY])
    return t, gyro, accel, attitude.as_quat()


@pytest.mark.parametrize("gyro_interval", ["ending", "trapezoid"])
def test_the_backward_filter_on_the_reversed_stream_follows_the_motion_exactly(gyro_interval):
    # Without noise the filters' kinematics are exact (the rate is held over each interval as the data
    # were made), so the backward filter on the reversed stream must track the reversed truth to
    # rounding; the ending convention's interval, not shifted, would be a step (2.3 rad/s x 10 ms) off.
    t, gyro, accel, truth = _tumbling(gyro_interval)
    for mode in MODES:
        params = {"gyro_interval": gyro_interval}
        backward = estimate(*reversed_stream(t, gyro, accel, gyro_interval), mode=mode, **params)
        error = inclination_error(backward.quaternion[::-1], truth)
        assert error.max() < 1e-6, (mode, error.max())
        smoothed = estimate(t, gyro, accel, mode=mode, smooth=True, **params)
        assert inclination_error(smoothed.quaternion, truth).max() < 1e-6, mode
    if gyro_interval == "ending":  # the shift matters
        unshifted = reversed_stream(t, gyro, accel, "trapezoid")
        wrong = estimate(*unshifted, mode="batista", gyro_interval="ending")
        assert np.degrees(inclination_error(wrong.quaternion[::-1], truth).max()) > 0.3


@pytest.mark.parametrize("mode", MODES)
def test_the_smoother_uses_the_future_the_causal_filter_does_not(mode):
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=4, duration=20.0)
    cut = len(t) - int(2.0 * RATE)  # the last 2 s changed
    other_accel = accel.copy()
    other_accel[cut:] += [3.0, -2.0, 0.0]
    for smooth in (False, True):
        original = estimate(t, gyro, accel, mode=mode, smooth=smooth)
        changed = estimate(t, gyro, other_accel, mode=mode, smooth=smooth)
        moved = np.abs(original.roll[:cut] - changed.roll[:cut]) > 1e-9
        if smooth:  # the seconds before the change see it, through the backward filter
            assert moved[cut - int(RATE) :].all()
        else:
            assert not moved.any()


@pytest.mark.parametrize("mode", MODES)
def test_smoothed_outputs_have_the_shapes_and_conventions_of_estimate(mode):
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=3, duration=10.0)
    causal = estimate(t, gyro, accel, mode=mode)
    smoothed = estimate(t, gyro, accel, mode=mode, smooth=True)
    for name in ("t", "quaternion", "roll", "pitch", "gyro_bias", "tilt_covariance"):
        assert getattr(smoothed, name).shape == getattr(causal, name).shape, name
    assert smoothed.mode == mode and smoothed.params == causal.params
    np.testing.assert_array_equal(np.isnan(smoothed.gyro_bias), np.isnan(causal.gyro_bias))
    # the fusion can only shrink the variance of the causal estimate
    assert np.all(
        np.trace(smoothed.tilt_covariance, axis1=1, axis2=2)
        <= np.trace(causal.tilt_covariance, axis1=1, axis2=2) + 1e-15
    )
    # an FRD IMU (y and z axes flipped) gives the same roll and the negated pitch
    flip = np.array([1.0, -1.0, -1.0])
    frd = estimate(t, gyro * flip, accel * flip, mode=mode, smooth=True, imu_frame="frd")
    np.testing.assert_allclose(frd.roll, smoothed.roll, atol=1e-9)
    np.testing.assert_allclose(frd.pitch, -smoothed.pitch, atol=1e-9)


def test_a_refused_sample_repeats_the_last_smoothed_estimate():
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=3, duration=10.0)
    broken = accel.copy()
    broken[500] = np.nan
    clean = np.delete(np.arange(len(t)), 500)
    with_gap = estimate(t, gyro, broken, smooth=True)
    without = estimate(t[clean], gyro[clean], accel[clean], smooth=True)
    np.testing.assert_array_equal(with_gap.quaternion[clean], without.quaternion)
    np.testing.assert_array_equal(with_gap.quaternion[500], with_gap.quaternion[499])


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("gyro_interval", ["ending", "trapezoid"])
def test_the_backward_filter_by_chunks_gives_the_bits_of_one_pass(mode, gyro_interval, monkeypatch):
    # core/smoother.py runs the backward filter and the fusion by chunks of CHUNK reversed samples
    # ('ending': each chunk's last reversed sample takes the gyro of the chunk before's first): chunks of
    # 7 and 1 samples, with refused samples (a NaN, a repeated stamp) on and across their boundaries,
    # must give exactly what one pass over the whole recording gives
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=3, duration=4.0)
    t, gyro = t.copy(), gyro.copy()
    gyro[[20, 21, 300]] = np.nan
    t[41] = t[40]
    whole = estimate(t, gyro, accel, mode=mode, smooth=True, gyro_interval=gyro_interval)
    for chunk in (7, 1):
        monkeypatch.setattr(smoother, "CHUNK", chunk)
        chunked = estimate(t, gyro, accel, mode=mode, smooth=True, gyro_interval=gyro_interval)
        for name in ("quaternion", "roll", "pitch", "gyro_bias", "tilt_covariance", "status"):
            np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name), err_msg=f"{name}, {chunk}")


def test_where_the_backward_filter_cannot_start_the_forward_estimate_stands():
    # the recording's last sample has an all-zero accelerometer: the backward filter, starting there,
    # refuses it (NO_START, core/status.py); that row is the forward filter's, not a fusion with nothing
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=3, duration=10.0)
    accel = accel.copy()
    accel[-1] = 0.0
    smoothed = estimate(t, gyro, accel, smooth=True)
    causal = estimate(t, gyro, accel)
    np.testing.assert_array_equal(smoothed.quaternion[-1], causal.quaternion[-1])
    assert np.degrees(np.abs(smoothed.roll[-2:] - causal.roll[-2:])).max() < 1.0


@pytest.mark.parametrize("mode", ["scalar", "augmented"])
def test_a_bias_only_rest_measures_is_the_parameter_in_the_smoothed_rows_of_a_recording_without_rest(mode):
    # scalar's gyro biases and augmented's z only rest measures (no rest here: the body yaws): that
    # output is the `gyro_bias` parameter, as in the causal rows, although the backward filter runs
    # with the parameter negated
    t, gyro, accel, _ = hover_with_bursts(np.radians([2.0, -3.0, 1.0]), seed=3, duration=5.0)
    bias = (0.01, -0.02, 0.03)
    smoothed = estimate(t, gyro, accel, mode=mode, smooth=True, gyro_bias=bias).gyro_bias
    causal = estimate(t, gyro, accel, mode=mode, gyro_bias=bias).gyro_bias
    axes = slice(0, 3) if mode == "scalar" else slice(2, 3)
    np.testing.assert_array_equal(smoothed[:, axes], causal[:, axes])
    np.testing.assert_array_equal(smoothed[:, axes], np.broadcast_to(bias, (len(t), 3))[:, axes])


def test_an_initial_state_is_refused_with_the_parameter_to_use_instead():
    # `initial` starts the causal filter; the smoother's first estimates come from the backward filter,
    # and the message names the parameter that starts both filters' bias estimates
    bias = np.radians([2.0, -3.0, 1.0])
    t, gyro, accel, _ = hover_with_bursts(bias, seed=3, duration=2.0)
    with pytest.raises(ValueError, match="gyro_bias parameter"):
        estimate(t, gyro, accel, smooth=True, initial={"roll": 0.0, "pitch": 0.0})
    # which does what it says: over 2 s batista learns only part of a 3 deg/s bias from zero (measured
    # 0.91 deg/s off at worst; seeds 3-5: 0.87-0.91), and keeps the known one closer (0.53 deg/s off at
    # worst, 0.53-0.63; its P(0) is still 18 deg/s wide and the bias random walk 3e-6, so it moves too)
    unknown = estimate(t, gyro, accel, smooth=True).gyro_bias
    known = estimate(t, gyro, accel, smooth=True, gyro_bias=tuple(bias)).gyro_bias
    assert np.degrees(np.abs(known - bias)).max() < 0.75 < np.degrees(np.abs(unknown - bias)).max()
