"""benchmarks/resample.py (accuracy.py `--rate`): a recording as a slower IMU would deliver it."""

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers import Recording

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from resample import resampled  # noqa: E402

pytestmark = pytest.mark.core


def _interval_mean_of_sine(start, stop):
    """The mean of sin(t) over (start, stop]: what an IMU averaging up to its stamp outputs."""
    return (np.cos(start) - np.cos(stop)) / (stop - start)


def _recording(rate, seconds=4.0, reference=None, movement=None):
    t = np.arange(1, int(seconds * rate) + 1) / rate
    signal = _interval_mean_of_sine(t - 1.0 / rate, t)
    gyro = np.stack([signal, 2.0 * signal, -signal], axis=1)
    accel = np.stack([0 * t, 0 * t, 9.81 + signal], axis=1)
    imu = ImuSeries(t, gyro, accel, reference=None if reference is None else reference(t))
    return Recording("r", "test", imu, "", "", None, movement=movement, rate_hz=rate)


@pytest.mark.parametrize("native", [285.7142857142857, 250.0, 1000.0])
@pytest.mark.parametrize("rate", [100.0, 50.0])
def test_the_resampled_samples_are_the_interval_means_a_slower_imu_would_output(native, rate):
    # An IMU at `native` Hz outputs the mean of sin(t) over each interval ending at its stamp. Resampled
    # to `rate`, each sample should be the mean of sin(t) over the new interval. Where the new edges are
    # old ones (1000 Hz to 100 or 50) that is exact: float rounding of a cumulative sum, 1e-9. Where not
    # (BROAD's 285.7 Hz, 250 Hz to 100), the pieces of an old interval on either side of a new edge get
    # that interval's mean, which the fast samples cannot resolve: the mean of a part differs from the
    # whole's by at most max|f'| dt = dt (f = sin), and the at most two parts of a new interval of length
    # D are under 2 dt of it: |error| <= 2 dt^2 / D (0.0032 at 250 Hz to 100; measured 0.0004).
    slow = resampled(_recording(native), rate)
    stamps = slow.imu.t
    np.testing.assert_allclose(np.diff(stamps), 1.0 / rate, atol=1e-12)
    expected = _interval_mean_of_sine(stamps - 1.0 / rate, stamps)
    exact = abs(native / rate - round(native / rate)) < 1e-9
    bound = 1e-9 if exact else 2.0 * rate / native**2
    np.testing.assert_allclose(slow.imu.gyro, np.stack([expected, 2 * expected, -expected], axis=1), atol=bound)
    np.testing.assert_allclose(slow.imu.accel[:, 2], 9.81 + expected, atol=bound)
    assert slow.rate_hz == rate


def test_an_integer_ratio_gives_the_block_means_at_every_nth_stamp():
    fast = _recording(300.0)
    slow = resampled(fast, 100.0)
    # the new intervals start at the first stamp: (t_0, t_3], (t_3, t_6], ...
    np.testing.assert_allclose(slow.imu.t, fast.imu.t[3::3], atol=1e-12)
    blocks = fast.imu.gyro[1 : 1 + 3 * len(slow.imu.t)].reshape(-1, 3, 3).mean(axis=1)
    np.testing.assert_allclose(slow.imu.gyro, blocks, atol=1e-12)


def test_the_reference_and_the_movement_mask_are_taken_at_the_new_stamps():
    # the reference turns about an axis at 1 rad/s: slerp between neighbours is exact for it
    def turning(t):
        return Rotation.from_rotvec(np.outer(t, [0.6, 0.0, 0.8])).as_quat()

    native = 285.7142857142857
    n = int(4.0 * native)
    movement = np.ones(n, bool)
    movement[500:520] = False
    fast = _recording(native, reference=lambda t: turning(t), movement=movement)
    fast.imu.reference[700] = np.nan  # a lost marker
    slow = resampled(fast, 100.0)
    t = slow.imu.t
    ref = slow.reference_at_imu()
    missing = ~np.isfinite(ref).all(axis=1)
    # the new stamps in (t_699, t_701] have the lost sample as a neighbour, the others do not
    assert np.array_equal(missing, (t > fast.imu.t[699]) & (t <= fast.imu.t[701]))
    np.testing.assert_allclose(inclination_error(ref[~missing], turning(t[~missing])), 0.0, atol=1e-7)
    still = (t > fast.imu.t[499]) & (t <= fast.imu.t[520])
    assert np.array_equal(~slow.movement, still)


def test_a_recording_at_or_below_the_rate_is_left_as_it_is():
    rec = _recording(50.0)
    assert resampled(rec, 50.0) is rec
    assert resampled(rec, 100.0) is rec


def test_a_sampled_accelerometer_is_the_reading_at_the_new_stamp():
    # accel="sampled": the accelerometer linear between the two original samples around each new stamp
    # (the gyro still the interval mean); at an integer ratio the new stamps are old ones: exact there
    fast = _recording(300.0)
    slow = resampled(fast, 100.0, accel="sampled")
    np.testing.assert_allclose(slow.imu.accel, fast.imu.accel[3::3], atol=1e-12)
    np.testing.assert_allclose(slow.imu.gyro, resampled(fast, 100.0).imu.gyro, atol=0)
    with pytest.raises(ValueError, match="accel="):
        resampled(fast, 100.0, accel="instant")
