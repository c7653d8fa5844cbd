"""The three filters: the seed's simulations, rate independence, one code path, numerical health."""

import ast
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est import MODES, estimate, make_filter, make_params
from uav_attitude_est.core import design, modes
from uav_attitude_est.core.frames import vectors_in_frame
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.params import STANDARD_GRAVITY as GRAVITY
from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion, tilt_quaternion
from uav_attitude_est.core.status import SampleStatus
from uav_attitude_est.data.bags import read_imu
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.core

GYRO_BIAS = (0.02, -0.03, 0.01)  # rad/s, about 1-2 deg/s


def _rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def _interval_mean_rates(rec, gyro_bias):
    """What a MEMS IMU outputs at t_k: the mean rate over (t_{k-1}, t_k] (the constant rate that
    turns the body from its attitude at t_{k-1} to that at t_k), plus the bias; sample 0 as sampled."""
    q = Rotation.from_quat(rec.reference)
    mean = (q[:-1].inv() * q[1:]).as_rotvec() / np.diff(rec.t)[:, None]
    return np.vstack([rec.gyro[:1], mean + np.asarray(gyro_bias)])


@pytest.mark.parametrize("gyro_interval", ["ending", "trapezoid"])
@pytest.mark.parametrize("mode", MODES)
def test_same_motion_at_100_200_1000_hz_gives_the_same_estimates(mode, gyro_interval):
    # Noise-free sensors with a gyro bias, turning about all axes at up to 1.3 rad/s; compared on
    # the 100 Hz stamps; each convention with the sensor it describes: 'ending' a gyro that outputs
    # the mean rate over the interval ending at its stamp (MEMS IMUs), 'trapezoid' one sampled at
    # its stamps. Giving a filter the other sensor (the gyro half a sample late or early) shows up
    # as 0.09-0.17 deg here; the matching, exactly rotated discretization gives under 0.006 deg
    # (benchmarks/filter_figures.py).
    by_rate = {}
    for rate in (100, 200, 1000):
        rec = rotating_body(rate, 20.0, GYRO_BIAS, speed=3.0)
        gyro = _interval_mean_rates(rec, GYRO_BIAS) if gyro_interval == "ending" else rec.gyro
        est = estimate(rec.t, gyro, rec.accel, mode=mode, gyro_interval=gyro_interval)
        by_rate[rate] = est.quaternion[:: rate // 100]
    after_5_s = np.arange(len(by_rate[100])) >= 500
    for rate in (200, 1000):
        difference = inclination_error(by_rate[rate][after_5_s], by_rate[100][after_5_s])
        assert np.degrees(_rms(difference)) < 0.05, rate


def test_batista_on_the_seeds_simulation():
    # Section 3: bias [2, -3, 1] deg/s, P(0) = 10 I6, Theta = 0.01 I3, Sigma = diag(0.05 I3, 0.01 I3),
    # accelerometer noise variance 0.01 m^2/s^4, gyro noise variance 0.01 pi/180 rad^2/s^2, at 200 Hz.
    bias = np.radians([2.0, -3.0, 1.0])
    rng = np.random.default_rng(3)
    rec = rotating_body(200, 40.0, bias, amplitude=0.5)  # tilts about x and y make every bias observable
    accel = rec.accel + rng.normal(0.0, np.sqrt(0.01), rec.accel.shape)
    gyro = rec.gyro + rng.normal(0.0, np.sqrt(0.01 * np.pi / 180), rec.gyro.shape)
    seeds_values = dict(
        gravity_process_noise=0.05,
        bias_process_noise=0.01,
        accel_noise=0.01,
        initial_gravity_variance=10.0,
        initial_bias_variance=10.0,
    )
    # the seed's filter: issue 8's choices off (the simulated gyro is sampled at the stamps)
    est = estimate(rec.t, gyro, accel, mode="batista", **{**seed_filter_params("batista"), **seeds_values})
    converged = rec.t >= 5.0
    raw = tilt_quaternion(*roll_pitch_from_accel(accel))
    filter_error = _rms(inclination_error(est.quaternion[converged], rec.reference[converged]))
    inclinometer_error = _rms(inclination_error(raw[converged], rec.reference[converged]))
    assert filter_error < 0.3 * inclinometer_error  # measured: 0.11 deg against 0.82 deg
    window = (rec.t >= 20.0) & (rec.t <= 30.0)
    # The seed's bias noise is large: the estimate wanders by about 0.15 deg/s RMS; its 10 s mean
    # is within 0.07 deg/s of the truth over seeds 0-5 (measured), 0.2 deg/s is the bound.
    np.testing.assert_array_less(np.abs(np.degrees(est.gyro_bias[window].mean(axis=0) - bias)), 0.2)


@pytest.mark.parametrize("shape", ["sine", "square"])
def test_augmented_on_the_seeds_linear_simulations(shape):
    # Sections 2.1.1 and 2.1.4 (Figs. 11-12): one axis, gyro and angle noise variance 0.2, Q = I, R = 1.
    rate = 100
    t = np.arange(0.0, 40.0, 1 / rate)
    rate_input = 0.5 * np.sin(t) if shape == "sine" else 0.5 * np.sign(np.sin(2 * np.pi * t / 8))
    roll = 0.3 + np.concatenate([[0.0], np.cumsum(0.5 * (rate_input[1:] + rate_input[:-1]) / rate)])
    rng = np.random.default_rng(5)
    measured = roll + rng.normal(0.0, np.sqrt(0.2), len(t))
    accel = GRAVITY * np.stack([np.zeros_like(t), np.sin(measured), np.cos(measured)], axis=-1)  # gives `measured`
    bias = 0.3
    gyro = np.stack([rate_input + bias + rng.normal(0.0, np.sqrt(0.2), len(t)), 0 * t, 0 * t], axis=-1)
    # the seed's filter: every issue-8 choice off (the adaptive accelerometer noise too: its default
    # scale would take this accelerometer's 0.45 rad noise for linear acceleration)
    seed_filter = seed_filter_params("augmented")
    seed_filter.update(angle_process_noise=(1, 1), bias_process_noise=(1, 1), measurement_noise=(1, 1))
    est = estimate(
        t, gyro, accel, mode="augmented", initial_angle_variance=1.0, initial_bias_variance=1.0, **seed_filter
    )
    late = t >= 20.0
    angle_error = np.angle(np.exp(1j * (est.roll - roll)))
    assert _rms(angle_error[late]) < 0.25 * _rms((measured - roll)[late])  # measured: 0.055 against 0.455 rad
    assert abs(est.gyro_bias[late, 0].mean() - bias) < 0.02  # from 0.3 rad/s off; measured 0.002
    assert _rms(est.gyro_bias[late, 0] - bias) < 0.1  # measured 0.027


@pytest.mark.parametrize("mode", MODES)
def test_per_sample_and_batch_agree(mode):
    rec = rotating_body(200, 5.0, GYRO_BIAS)
    rng = np.random.default_rng(0)
    t = rec.t + rng.uniform(-1e-3, 1e-3, rec.t.shape)  # jittered stamps, per-sample dt
    gyro, accel = rec.gyro + rng.normal(0, 0.01, rec.gyro.shape), rec.accel + rng.normal(0, 0.1, rec.accel.shape)
    batch = estimate(t, gyro, accel, mode=mode)
    f = make_filter(mode)
    for k in range(len(t)):
        f.update(t[k], gyro[k], accel[k])
        assert abs(f.roll - batch.roll[k]) <= 1e-12 and abs(f.pitch - batch.pitch[k]) <= 1e-12
    np.testing.assert_allclose(f.quaternion, batch.quaternion[-1], atol=1e-12, rtol=0)
    np.testing.assert_allclose(f.tilt_covariance, batch.tilt_covariance[-1], atol=1e-12, rtol=0)
    np.testing.assert_allclose(f.gyro_bias, batch.gyro_bias[-1], atol=1e-12, rtol=0)


@pytest.mark.parametrize("mode", MODES)
def test_covariance_stays_symmetric_positive_definite_over_a_million_steps(mode):
    rng = np.random.default_rng(11)
    f = make_filter(mode)
    chunk = 100_000
    for start in range(0, 1_000_000, chunk):
        t = (start + np.arange(chunk)) * 1e-3 + rng.uniform(0, 2e-4, chunk)
        gyro = rng.normal(0, 0.5, (chunk, 3))
        accel = np.array([0.0, 0.0, GRAVITY]) + rng.normal(0, 2.0, (chunk, 3))
        tilt = f.update_batch(t, gyro, accel).tilt_covariance
        np.testing.assert_array_equal(tilt, np.swapaxes(tilt, 1, 2))
        assert np.all(np.linalg.eigvalsh(tilt) > 0)
        cov = f.state["cov"]
        full = cov if cov.ndim == 3 else cov[None]
        np.testing.assert_allclose(full, np.swapaxes(full, 1, 2), rtol=0, atol=1e-15)
        assert np.all(np.linalg.eigvalsh(full) > 0)


@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_scalar_and_augmented_settle_on_the_care_gains(rate):
    # The sampled filter with intensities Q, R has K/dt -> L of eqs. (4)-(5) as dt -> 0.
    dt = 1.0 / rate
    t = np.arange(20_000) * dt
    level = np.tile([0.0, 0.0, GRAVITY], (len(t), 1))
    still = np.zeros((len(t), 3))
    f = make_filter("scalar", angle_process_noise=(0.01, 0.1), measurement_noise=(0.1, 0.01))
    for k in range(len(t)):
        f.update(t[k], still[k], level[k])
    p_minus = f.state["cov"][0, 0] + 0.01 * dt
    gain_per_second = p_minus / (p_minus + 0.1 / dt) / dt
    assert gain_per_second == pytest.approx(design.scalar_gain(0.01, 0.1), rel=design.scalar_gain(0.01, 0.1) * dt)
    # (still data: without rest detection, whose zero angular rate update is a second measurement)
    unit = {"angle_process_noise": (1, 1), "bias_process_noise": (1, 1), "measurement_noise": (1, 1)}
    g = make_filter("augmented", rest_bias_noise=0.0, **unit)
    for k in range(len(t)):
        g.update(t[k], still[k], level[k])
    c = g.state["cov"][0]
    p00 = c[0, 0] - 2 * dt * c[0, 1] + dt * dt * c[1, 1] + dt + dt**3 / 3
    p01 = c[0, 1] - dt * c[1, 1] - dt * dt / 2
    gains = np.array([p00, p01]) / (p00 + 1.0 / dt) / dt
    np.testing.assert_allclose(gains, design.augmented_gain(1, 1, 1), rtol=3 * dt)


@pytest.mark.parametrize("mode", MODES)
def test_frd_imu_gives_the_same_attitude_in_its_own_convention(mode):
    rec = rotating_body(100, 10.0, GYRO_BIAS)
    flu = estimate(rec.t, rec.gyro, rec.accel, mode=mode)
    frd = estimate(
        rec.t, vectors_in_frame(rec.gyro, "frd"), vectors_in_frame(rec.accel, "frd"), mode=mode, imu_frame="frd"
    )
    np.testing.assert_allclose(frd.roll, flu.roll, atol=1e-12)
    np.testing.assert_allclose(frd.pitch, -flu.pitch, atol=1e-12)  # FRD pitch: nose up positive
    np.testing.assert_allclose(frd.quaternion, tilt_quaternion(flu.roll, -flu.pitch, "frd"), atol=1e-12)
    np.testing.assert_allclose(frd.gyro_bias, vectors_in_frame(flu.gyro_bias, "frd"), atol=1e-12)
    # and the FRD accelerometer, level, reads -g on z (the seed's drone) while roll/pitch are zero
    level = estimate([0.0, 0.01], np.zeros((2, 3)), [[0, 0, -GRAVITY]] * 2, mode=mode, imu_frame="frd")
    assert level.roll[-1] == pytest.approx(0, abs=1e-12) and level.pitch[-1] == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("accel", [(0.0, 0.0, 0.0), (0.0, 0.0, 1e200)])
def test_a_saturated_gyro_with_an_implausible_accelerometer_recovers_as_a_saturated_gyro_alone(mode, accel):
    # One sample with the gyro at 1e300 (clipped to 2000 deg/s: the accelerometer low-pass turned
    # 20 deg wrong over its 10 ms) and no usable accelerometer: the low-pass restarts empty, so the
    # next reading starts it whole, as after a saturated sample whose accelerometer is sane. Both
    # skip the correction; they differ only by that sample's reading (batista's model uses the last
    # plausible one instead): measured < 0.002 deg apart. Before, half the turned low-pass was left
    # in the mean: 10 deg of it after the next sample, still 0.7-0.9 deg of error 1 s later
    # (against 0.01-0.13 deg).
    rec = rotating_body(100, 20.0, GYRO_BIAS)
    gyro, k = rec.gyro.copy(), 1000
    gyro[k] = (1e300, 0.0, 0.0)
    both = rec.accel.copy()
    both[k] = accel
    alone = estimate(rec.t, gyro, rec.accel, mode=mode, gyro_bias=GYRO_BIAS)
    est = estimate(rec.t, gyro, both, mode=mode, gyro_bias=GYRO_BIAS)
    assert est.status[k] == alone.status[k] == SampleStatus.GYRO_SATURATED
    error = np.degrees(inclination_error(est.quaternion, rec.reference))
    error_alone = np.degrees(inclination_error(alone.quaternion, rec.reference))
    np.testing.assert_allclose(error[k + 1 :], error_alone[k + 1 :], atol=0.01, rtol=0)
    assert error[k + 100 :].max() < 0.5  # and back to the filter's usual error within 1 s


@pytest.mark.parametrize("mode", MODES)
def test_bad_samples_are_refused_and_change_nothing(mode):
    f = make_filter(mode)
    assert f.update(0.0, [0, 0, 0], [0, 0, GRAVITY]) == SampleStatus.STARTED
    assert f.update(0.01, [0.1, 0, 0], [0, 0.5, GRAVITY]) == SampleStatus.UPDATED
    before, outputs = f.state.tobytes(), (f.quaternion, f.tilt_covariance, f.gyro_bias)
    for t, gyro, accel, status in [
        (0.02, [np.nan, 0, 0], [0, 0, 9.8], SampleStatus.NOT_FINITE),
        (0.02, [0, 0, 0], [0, np.inf, 9.8], SampleStatus.NOT_FINITE),
        (np.nan, [0, 0, 0], [0, 0, 9.8], SampleStatus.NOT_FINITE),
        (0.01, [0, 0, 0], [0, 0, 9.8], SampleStatus.TIME_NOT_INCREASING),
        (0.005, [0, 0, 0], [0, 0, 9.8], SampleStatus.TIME_NOT_INCREASING),
    ]:
        assert f.update(t, gyro, accel) == status and status.refused
    assert f.state.tobytes() == before
    for now, then in zip((f.quaternion, f.tilt_covariance, f.gyro_bias), outputs, strict=True):
        np.testing.assert_array_equal(now, then)
    # in batch: a row for every sample, the refused one repeating the estimate before it
    e = estimate([0.0, 0.0], np.zeros((2, 3)), [[0, 0, GRAVITY]] * 2, mode=mode)
    assert e.status.tolist() == [SampleStatus.STARTED, SampleStatus.TIME_NOT_INCREASING]
    np.testing.assert_array_equal(e.quaternion[1], e.quaternion[0])


@pytest.mark.parametrize("gyro, accel", [(0.1, [0.0, 0.0, GRAVITY]), ([0.0] * 3, GRAVITY), ([0.0] * 2, [0.0] * 3)])
def test_update_refuses_a_sample_that_is_not_three_axes(gyro, accel):
    # shapes are the caller's error, not data: refused loudly, where a number would otherwise be taken
    # as the same reading on every axis
    f = make_filter("batista")
    with pytest.raises(ValueError, match=r"need gyro \(3,\) and accel \(3,\)"):
        f.update(0.0, gyro, accel)
    assert not f.initialized


def test_parameters_are_checked_with_their_names():
    with pytest.raises(ValueError, match="parameter 'mode' = 'foo'"):
        make_filter("foo")
    with pytest.raises(ValueError, match="parameter 'accel_noise' = -1.0: must be > 0"):
        make_filter("batista", accel_noise=-1.0)
    with pytest.raises(ValueError, match="parameter 'imu_frame'"):
        make_filter("scalar", imu_frame="ned")
    with pytest.raises(ValueError, match="unknown parameter"):
        make_filter("scalar", accel_noise=1.0)
    with pytest.raises(TypeError, match="must be ScalarParams"):
        make_filter("scalar", params=make_params("augmented"))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_the_gyro_bias_output_is_the_bias_subtracted_the_parameter_where_not_estimated(mode, frame):
    # issue 10: nothing non-finite is returned. On the axes a mode does not estimate (scalar: all,
    # augmented: z) the output is the `gyro_bias` parameter it subtracts, in the IMU's axes, bit for
    # bit, on every row: also across a re-initialisation (a gap over max_gap) and with a given
    # initial bias (which sets the estimated axes only)
    rec = rotating_body(100, 10.0, GYRO_BIAS)
    t = rec.t + np.where(np.arange(len(rec.t)) >= 500, 2.0, 0.0)
    gyro, accel, bias = (vectors_in_frame(v, frame) for v in (rec.gyro, rec.accel, GYRO_BIAS))
    fixed = [i for i, axis in enumerate("xyz") if axis not in modes.get(mode).bias_axes]
    estimated = [i for i in range(3) if i not in fixed]
    est = estimate(t, gyro, accel, mode=mode, imu_frame=frame, gyro_bias=tuple(bias))
    assert SampleStatus.REINITIALISED in est.status and np.isfinite(est.gyro_bias).all()
    np.testing.assert_array_equal(est.gyro_bias[:, fixed], np.broadcast_to(bias[fixed], (len(t), len(fixed))))
    f = make_filter(mode, imu_frame=frame, gyro_bias=tuple(bias))
    f.initialize(t[0], gyro[0], accel[0], gyro_bias=bias + 0.1)
    np.testing.assert_array_equal(f.gyro_bias[fixed], bias[fixed])
    np.testing.assert_allclose(f.gyro_bias[estimated], bias[estimated] + 0.1, atol=1e-15)
    # its variance: NaN exactly where the parameter stands in (no variance known of a calibration)
    variance = f.gyro_bias_variance
    assert np.isnan(variance[fixed]).all() and (variance[estimated] > 0).all()


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_a_given_initial_state_replaces_the_first_accelerometer_sample(mode, frame):
    rec = rotating_body(100, 10.0, GYRO_BIAS)
    gyro, accel = vectors_in_frame(rec.gyro, frame), vectors_in_frame(rec.accel, frame)
    bias = vectors_in_frame(GYRO_BIAS, frame)
    initial = {"roll": 0.5, "pitch": -0.2, "gyro_bias": bias}
    batch = estimate(rec.t, gyro, accel, mode=mode, initial=initial, imu_frame=frame)
    assert batch.roll[0] == pytest.approx(0.5) and batch.pitch[0] == pytest.approx(-0.2)
    estimated = [i for i, axis in enumerate("xyz") if axis in modes.get(mode).bias_axes]
    np.testing.assert_allclose(batch.gyro_bias[0][estimated], bias[estimated], atol=1e-12)
    f = make_filter(mode, imu_frame=frame)
    f.initialize(rec.t[0], gyro[0], accel[0], **initial)
    for k in range(1, len(rec.t)):
        f.update(rec.t[k], gyro[k], accel[k])
    np.testing.assert_allclose(f.quaternion, batch.quaternion[-1], atol=1e-12, rtol=0)
    # started 0.5 rad off, the filter still converges to the truth
    truth_roll, _ = roll_pitch_from_quaternion(rec.reference)  # FLU roll: the same in FRD
    assert abs(batch.roll[-1] - truth_roll[-1]) < abs(0.5 - truth_roll[0])


BROAD_01 = Path(__file__).resolve().parents[1] / "bags" / "broad_01_undisturbed_slow_rotation_A"


def _last_estimates(bag: Path, n: int = 300) -> np.ndarray:
    """Every mode's last estimates (roll, pitch, gyro bias), causal and smoothed, on the first `n`
    samples of `bag` (300: the first second of the bundled BROAD trial)."""
    imu = read_imu(bag)
    rows = []
    for mode in MODES:
        for smooth in (False, True):
            r = estimate(imu.t[:n], imu.gyro[:n], imu.accel[:n], mode=mode, smooth=smooth)
            rows.append([*r.roll[-3:], *r.pitch[-3:], *r.gyro_bias[-1]])
    return np.array(rows)


# _last_estimates in a process of its own (this module imported there), printed exactly (repr)
_RUN_ELSEWHERE = (
    "import sys; sys.path.insert(0, sys.argv[1]); import test_filters as t; "
    "print(t._last_estimates(sys.argv[2]).tolist())"
)


@pytest.mark.slow
def test_numba_disable_jit_runs_the_same_filters_as_plain_python():
    """jit.py promises NUMBA_DISABLE_JIT=1 for debugging: every mode, causal and smoothed, then runs as
    plain Python (the state records read as np.record, jit.record) and gives the compiled estimates
    to rounding. It raised AttributeError ('numpy.void' has no attribute 't_prev') before. 1e-11: the
    compiled code fuses multiply-adds (`contract`), plain Python rounds each product; over 1500 samples
    of the bundled BROAD trial they differed by 1.9e-14 at most (rad, rad/s), over these 300 less."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    argv = [sys.executable, "-c", _RUN_ELSEWHERE, str(Path(__file__).parent), str(BROAD_01)]
    run = subprocess.run(argv, capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    plain = np.array(ast.literal_eval(run.stdout.strip()))
    np.testing.assert_allclose(plain, _last_estimates(BROAD_01), rtol=0, atol=1e-11)
