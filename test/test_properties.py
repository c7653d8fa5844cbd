"""Property-based tests of the core (issue 10), with hypothesis: whatever the stream (NaN, Inf,
absurd values, zero or negative dt, rates from 0.1 Hz to 100 kHz, gaps), `estimate()` returns a
finite, unit-quaternion estimate with a symmetric positive semi-definite tilt covariance on every
row from the first sample taken; and after a burst of garbage in a simulated stream the
inclination error is back below 1 deg within a bounded time.

Deterministic (`derandomize=True`: the examples are a function of the test alone, the same in CI
every run). Each example draws a few numbers (length, rate, garbage probability, seed) and builds
its stream from them with numpy, so one example is hundreds of samples and stays fast.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uav_attitude_est import MODES, SampleStatus, estimate, make_filter
from uav_attitude_est.core.params import STANDARD_GRAVITY as G
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.core

PROPERTIES = settings(derandomize=True, max_examples=40, deadline=None, database=None)
GARBAGE = (math.nan, math.inf, -math.inf, 0.0, 1e300, -1e300, 1e-300)


def _stream(n: int, log_rate: float, garbage: float, seed: int):
    """n samples at about 10**log_rate Hz (dt jittered, sometimes 0, negative or a long gap), gyro up
    to 100 rad/s, accelerometer of any size and direction; a fraction `garbage` of the values replaced
    by one of GARBAGE."""
    rng = np.random.default_rng(seed)
    dt = 10.0**-log_rate * rng.uniform(0.2, 2.0, n)
    odd = rng.random(n)
    dt[odd < 0.05] = 0.0
    dt[(odd >= 0.05) & (odd < 0.08)] *= -3.0
    dt[odd > 0.97] = rng.uniform(1.0, 100.0, np.count_nonzero(odd > 0.97))
    t = 1000.0 + np.cumsum(dt)
    gyro = rng.normal(0.0, 1.0, (n, 3)) * 10.0 ** rng.uniform(-3.0, 2.0, (n, 1))
    accel = rng.normal(0.0, 1.0, (n, 3)) + np.array([0.0, 0.0, G]) * rng.uniform(-2.0, 3.0, (n, 1))
    values = np.concatenate([t[:, None], gyro, accel], axis=1)
    bad = rng.random(values.shape) < garbage
    values[bad] = rng.choice(GARBAGE, np.count_nonzero(bad))
    return values[:, 0].copy(), values[:, 1:4].copy(), values[:, 4:7].copy()


# The streams of `_stream`: 2-300 samples at 0.1 Hz to 100 kHz, a share of their values from GARBAGE
ANY_STREAM = given(
    n=st.integers(2, 300),
    log_rate=st.floats(-1.0, 5.0),
    garbage=st.sampled_from([0.0, 0.01, 0.1, 0.5]),
    seed=st.integers(0, 2**32 - 1),
)


@pytest.mark.parametrize("mode", MODES)
@PROPERTIES
@ANY_STREAM
def test_any_stream_gives_finite_unit_estimates_with_a_psd_covariance(mode, n, log_rate, garbage, seed):
    t, gyro, accel = _stream(n, log_rate, garbage, seed)
    e = estimate(t, gyro, accel, mode=mode)
    assert e.status.shape == (n,) and set(e.status.tolist()) <= {int(s) for s in SampleStatus}
    taken = e.status >= 0
    if not taken.any():
        assert np.isnan(e.quaternion).all()
        return
    first = int(np.argmax(taken))
    assert e.status[first] == SampleStatus.STARTED and np.isnan(e.quaternion[:first]).all()
    q, cov = e.quaternion[first:], e.tilt_covariance[first:]
    assert np.isfinite(q).all() and np.isfinite(cov).all()
    assert np.isfinite(e.roll[first:]).all() and np.isfinite(e.pitch[first:]).all()
    assert np.isfinite(e.gyro_bias[first:]).all()  # the parameter on the axes not estimated
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    np.testing.assert_array_equal(cov, np.swapaxes(cov, 1, 2))
    eigenvalues = np.linalg.eigvalsh(cov)
    assert (eigenvalues >= -1e-12 * np.abs(eigenvalues).max(axis=1, keepdims=True)).all()
    # a refused sample's row is the previous row
    refused = np.flatnonzero(~taken[first:]) + first
    np.testing.assert_array_equal(e.quaternion[refused], e.quaternion[refused - 1])


# Recovery bound. After the burst the filter is in one of three situations: the burst refused
# samples for longer than max_gap (1 s), or a stamp jumped forward or back by more, and the first
# sane one re-initialises the attitude from the accelerometer (exact here: no linear acceleration);
# the gyro was saturated, the tilt variance was raised by (range dt)^2 per sample and the first
# correction takes the accelerometer; or neither,
# and the error left is the gyro integrated with held or clipped rates over less than max_gap (on
# this motion, rates below 0.6 rad/s: at most ~20 deg), corrected at the filter's own rate. Its
# slowest mode (batista, sqrt(Sigma_g / Theta) = 0.32 rad/s, time constant 3.2 s; the accelerometer
# low-pass adds 1 s) takes ln(20 deg / 1 deg) * 3.2 s + 1 s ~ 10.6 s in the worst case: RECOVERY.
RECOVERY = 10.0  # s after the burst's last sample


@pytest.mark.parametrize("mode", MODES)
@settings(derandomize=True, max_examples=15, deadline=None, database=None)
@given(
    rate=st.sampled_from([50.0, 200.0, 1000.0]),
    start=st.floats(5.0, 10.0),
    length=st.floats(0.05, 3.0),
    kinds=st.sets(st.sampled_from(range(8)), min_size=1),
    seed=st.integers(0, 2**32 - 1),
)
def test_after_a_burst_of_garbage_the_error_returns_below_1_deg(mode, rate, start, length, kinds, seed):
    rec = rotating_body(rate, start + length + RECOVERY + 1.0)
    t, gyro, accel = 1000.0 + rec.t, rec.gyro.copy(), rec.accel.copy()
    rng = np.random.default_rng(seed)
    burst = np.flatnonzero((rec.t >= start) & (rec.t < start + length))
    for k, kind in zip(burst, rng.choice(sorted(kinds), len(burst)), strict=True):
        if kind == 0:
            gyro[k, rng.integers(3)] = rng.choice([math.nan, math.inf, -math.inf])
        elif kind == 1:
            accel[k, rng.integers(3)] = rng.choice([math.nan, math.inf, -math.inf])
        elif kind == 2:
            gyro[k] = rng.choice([1e300, -1e300, 1e3]) * rng.normal(size=3)  # beyond any range
        elif kind == 3:
            accel[k] = rng.choice([0.0, 1e200, 200.0]) * rng.normal(size=3)  # zero, absurd, 20 g
        elif kind == 4:
            t[k] = t[k - 1]  # repeated stamp
        elif kind == 5:
            t[k] = t[k] - rng.uniform(0.0, 0.5)  # stamp back
        elif kind == 6:
            t[k] = math.nan
        else:
            t[k] = t[k] + rng.choice([5.0, 2.0**31])  # a corrupt stamp in the future
    e = estimate(t, gyro, accel, mode=mode)
    error = np.degrees(inclination_error(e.quaternion, rec.reference))
    after = rec.t >= start + length + RECOVERY
    assert np.isfinite(error[burst[0] :]).all()
    assert error[after].max() < 1.0, (error[after].max(), e.count(SampleStatus.REINITIALISED))


# batista's covariance update is P- - K C P- (batista._update), not the Joseph form: positive
# definite only as long as rounding (about 1e-16 of P) stays below P's smallest eigenvalue. Checked
# at every sample on the garbage streams above and on streams that rest (the zero angular rate
# update), turn and accelerate (the bias hold, gain factor below 1): the smallest eigenvalue > 0.


def _rest_turn_burst_stream(n: int, rate: float, seed: int):
    """n samples at `rate` Hz, in segments: at rest for 3-8 s (gyro its bias plus 1 mrad/s of noise,
    accelerometer gravity plus 0.02 m/s^2: batista's rest detection fires after its 1.5 s), turning at
    up to 3 rad/s or level with a linear acceleration of up to 5 m/s^2 (the bias hold's factor falls
    far below 1) for 0.5-3 s."""
    rng = np.random.default_rng(seed)
    bias = rng.normal(0.0, 0.005, 3)
    gyro, accel = np.empty((n, 3)), np.empty((n, 3))
    k = 0
    while k < n:
        kind = rng.integers(3)
        m = min(n - k, int(rate * (rng.uniform(3.0, 8.0) if kind == 0 else rng.uniform(0.5, 3.0))))
        up = rng.normal(0.0, 0.1, 3) + [0.0, 0.0, 1.0]
        up /= np.linalg.norm(up)
        gyro[k : k + m] = bias + rng.normal(0.0, 1e-3, (m, 3))
        accel[k : k + m] = G * up + rng.normal(0.0, 0.02, (m, 3))
        if kind == 1:
            gyro[k : k + m] += rng.uniform(-3.0, 3.0, 3)  # the accelerometer does not follow: a test of P only
        elif kind == 2:
            accel[k : k + m] += rng.uniform(-5.0, 5.0, 3)
        k += m
    return np.arange(n) / rate, gyro, accel


def _assert_covariance_positive_definite_at_every_sample(t, gyro, accel) -> int:
    """Runs batista sample by sample; asserts its P exactly symmetric with a positive smallest
    eigenvalue after every sample from the start on; returns how many samples were checked."""
    f = make_filter("batista")
    covariances = []
    for k in range(len(t)):
        f.update(t[k], gyro[k], accel[k])
        if f.initialized:
            covariances.append(f.state["cov"])
    if not covariances:
        return 0
    cov = np.array(covariances)
    np.testing.assert_array_equal(cov, np.swapaxes(cov, 1, 2))
    smallest = np.linalg.eigvalsh(cov)[:, 0]
    assert smallest.min() > 0.0, (int(np.argmin(smallest)), smallest.min())
    return len(cov)


@PROPERTIES
@ANY_STREAM
def test_batista_covariance_stays_positive_definite_on_any_stream(n, log_rate, garbage, seed):
    _assert_covariance_positive_definite_at_every_sample(*_stream(n, log_rate, garbage, seed))


@settings(derandomize=True, max_examples=6, deadline=None, database=None)
@given(rate=st.sampled_from([50.0, 200.0, 1000.0]), seed=st.integers(0, 2**32 - 1))
def test_batista_covariance_stays_positive_definite_at_rest_turning_and_accelerating(rate, seed):
    t, gyro, accel = _rest_turn_burst_stream(int(20 * rate), rate, seed)
    assert _assert_covariance_positive_definite_at_every_sample(t, gyro, accel) == len(t)


@pytest.mark.slow
def test_batista_covariance_stays_positive_definite_over_long_runs():
    """The bundled real recordings and ten minutes of simulated hover with 5 deg/s gyro biases and
    translational bursts (the bias hold at work), at every sample (measured over an hour's hover: the
    smallest eigenvalue stays above 1e-5, 3e-5 of the largest, docs/estimation.md; ten minutes here
    keep the suite short)."""
    from pathlib import Path

    from uav_attitude_est.data.bags import read_imu
    from uav_attitude_est.sim.hover import hover_with_bursts

    bags = Path(__file__).resolve().parents[1] / "bags"
    for name in ("broad_01_undisturbed_slow_rotation_A", "dfjimu_data_2D_01_imu1", "justa_Justa_dataset", "px4_sample"):
        imu = read_imu(bags / name)
        assert _assert_covariance_positive_definite_at_every_sample(imu.t, imu.gyro, imu.accel) == len(imu.t)
    t, gyro, accel, _ = hover_with_bursts(np.radians([5.0, -5.0, 5.0]), seed=0, duration=600.0)
    assert _assert_covariance_positive_definite_at_every_sample(t, gyro, accel) == len(t)
