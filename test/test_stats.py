"""Window statistics of the seed's section 1: stable, mergeable, and they recover Experiments A-C."""

import numpy as np
import pytest

from uav_attitude_est.core.stats import ImuWindowStats, RunningStats, noise_parameters

pytestmark = pytest.mark.core

# Seed section 1 (FRD axes): accelerometer and gyro means and covariance matrices.
EXPERIMENTS = {
    "A": (
        [0.0896, -0.0779, -9.5263],
        np.array([[14.2746, -2.1235, -3.0379], [-2.1235, 11.2651, 2.6336], [-3.0379, 2.6336, 13.4653]]) * 1e-4,
        [7.6486e-6, -1.1553e-4, 6.5445e-4],
        np.array([[0.6259, 0.0522, 0.0134], [0.0522, 0.5131, 0.0245], [0.0134, 0.0245, 0.5123]]) * 1e-6,
    ),
    "B": (
        [0.0725, -0.0964, -9.2861],
        np.array([[0.0463, 0.0073, -0.0139], [0.0073, 0.1054, 0.0129], [-0.0139, 0.0129, 0.0162]]),
        [-1.8742e-4, -2.8540e-4, 2.4691e-3],
        np.array([[85.5606, -35.6570, -2.0689], [-35.6570, 28.8095, 4.9887], [-2.0689, 4.9887, 10.6467]]) * 1e-4,
    ),
    "C": (
        [-0.0108, -0.1491, -9.6202],
        np.array([[42.4108, 3.6197, 0.8320], [3.6197, 63.0022, 7.4188], [0.8320, 7.4188, 54.4877]]) * 1e-4,
        [2.5232e-4, -4.0830e-4, 3.8450e-3],
        np.array([[19.9758, -0.7554, -4.0125], [-0.7554, 11.6166, -2.3283], [-4.0125, -2.3283, 25.3215]]) * 1e-4,
    ),
}


def _within_standard_errors(stats: RunningStats, mean, cov, k=4.0):
    """Mean within k standard errors sqrt(S_ii / n); covariance entries within k sqrt((S_ii S_jj + S_ij^2)/n)."""
    n = stats.count
    np.testing.assert_array_less(np.abs(stats.mean - mean), k * np.sqrt(np.diag(cov) / n))
    d = np.diag(cov)
    np.testing.assert_array_less(np.abs(stats.covariance - cov), k * np.sqrt((np.outer(d, d) + cov**2) / n))


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_characterization_recovers_the_reports_statistics(name):
    accel_mean, accel_cov, gyro_mean, gyro_cov = EXPERIMENTS[name]
    rng = np.random.default_rng(ord(name))
    rate, n = 100.0, 6000
    t = np.arange(n) / rate
    accel = rng.multivariate_normal(accel_mean, accel_cov, n)
    gyro = rng.multivariate_normal(gyro_mean, gyro_cov, n)
    window = ImuWindowStats(t_start=1.0, t_end=50.0, imu_frame="frd")
    for k in range(n):
        window.add(t[k], gyro[k], accel[k])
    assert window.accel.count == 4901  # 1.00 s ... 50.00 s inclusive
    assert window.mean_period == pytest.approx(0.01)
    _within_standard_errors(window.accel, accel_mean, accel_cov)
    _within_standard_errors(window.gyro, gyro_mean, gyro_cov)
    params = noise_parameters(window, "frd")
    np.testing.assert_allclose(window.accel.mean - params["accel_bias"], [0, 0, -9.80665], atol=1e-9)
    assert params["scalar.angle_process_noise"][0] == pytest.approx(window.gyro.covariance[0, 0] * 0.01)


def test_streaming_is_stable_with_a_large_offset():
    # One hour at 1 kHz-like magnitudes: a naive sum of squares loses the variance entirely.
    rng = np.random.default_rng(1)
    x = 1e8 + rng.normal(0.0, 1e-3, (200_000, 1))
    stats = RunningStats(1)
    for chunk in np.array_split(x, 50):
        stats.add_batch(chunk)
    assert stats.covariance[0, 0] == pytest.approx(np.var(x - 1e8, ddof=1), rel=1e-6)


def test_merge_equals_one_pass():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(1000, 3)) @ np.diag([1.0, 2.0, 3.0])
    whole, first, second = RunningStats(3), RunningStats(3), RunningStats(3)
    for v in x:
        whole.add(v)
    first.add_batch(x[:313])
    for v in x[313:]:
        second.add(v)
    first.merge(second)
    np.testing.assert_allclose(first.mean, whole.mean, rtol=1e-12)
    np.testing.assert_allclose(first.covariance, np.cov(x.T), rtol=1e-10)
    np.testing.assert_allclose(whole.covariance, np.cov(x.T), rtol=1e-10)
