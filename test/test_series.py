"""The one IMU series type: shapes checked at construction, a subset keeps samples and reference aligned."""

import numpy as np
import pytest

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.core


def test_a_series_refuses_arrays_of_other_lengths():
    t = np.arange(4) * 0.01
    with pytest.raises(ValueError, match=r"gyro must be \(4, 3\)"):
        ImuSeries(t, np.zeros((3, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"reference must be \(4, 4\)"):
        ImuSeries(t, np.zeros((4, 3)), np.zeros((4, 3)), reference=np.zeros((4, 3)))


def test_between_keeps_the_reference_of_the_samples_kept():
    series = rotating_body(100, 2.0)  # 201 samples, t = k / 100
    part = series.between(0.5, 1.0)  # 0.5 <= t - t0 < 1.0: samples 50..99
    assert len(part) == 50
    np.testing.assert_array_equal(part.t, series.t[50:100])
    np.testing.assert_array_equal(part.accel, series.accel[50:100])
    np.testing.assert_array_equal(part.reference, series.reference[50:100])


def test_reference_samples_leave_out_the_missing_rows():
    series = rotating_body(100, 0.04)  # 5 samples
    reference = series.reference.copy()
    reference[[1, 3]] = np.nan  # a tracker that lost the markers twice
    t, q = ImuSeries(series.t, series.gyro, series.accel, reference=reference).reference_samples()
    np.testing.assert_array_equal(t, series.t[[0, 2, 4]])
    np.testing.assert_array_equal(q, series.reference[[0, 2, 4]])
    assert ImuSeries(series.t, series.gyro, series.accel).reference_samples()[1].shape == (0, 4)
