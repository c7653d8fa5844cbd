"""Stamps as real streams have them (issue 10): zero, repeated, going back, out of order, a corrupt
one far in the future, gaps over `max_gap`, a rate that changes mid-stream; on `estimate()` (the
handler's differences in test_bad_samples.py and test_node_kf_estimator.py).

The motion is sim.rotating_body (exact rates and specific force, no linear acceleration): the
filters' usual error on it is below 0.5 deg once settled (test_filters.py), the bound used here
wherever the timing fault should cost nothing.
"""

from __future__ import annotations

import numpy as np
import pytest

from uav_attitude_est import MODES, SampleStatus, estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.core

RATE = 100.0
SETTLED = 0.5  # deg: the filters' error on this motion once settled


def _error_deg(e, reference) -> np.ndarray:
    return np.degrees(inclination_error(e.quaternion, reference))


@pytest.mark.parametrize("mode", MODES)
def test_zero_stamps_before_the_clock_is_set_then_the_first_real_stamp_reinitialises(mode):
    # a driver stamping 0 until its clock is set: the first zero is taken, the other zeros refused,
    # the first real stamp (1000 s later: a gap) re-initialises; from there on the estimates are
    # bit for bit those of the real samples alone (nothing of the zeros is left)
    rec = rotating_body(RATE, 10.0)
    t = 1000.0 + rec.t
    t[:20] = 0.0
    e = estimate(t, rec.gyro, rec.accel, mode=mode)
    assert e.status[0] == SampleStatus.STARTED and e.status[20] == SampleStatus.REINITIALISED
    assert (e.status[1:20] == SampleStatus.TIME_NOT_INCREASING).all() and (e.status[21:] == 0).all()
    np.testing.assert_array_equal(e.quaternion[1:20], np.repeat(e.quaternion[:1], 19, axis=0))
    alone = estimate(t[20:], rec.gyro[20:], rec.accel[20:], mode=mode)
    np.testing.assert_array_equal(e.quaternion[20:], alone.quaternion)
    np.testing.assert_array_equal(e.tilt_covariance[20:], alone.tilt_covariance)


@pytest.mark.parametrize("mode", MODES)
def test_all_stamps_zero_gives_the_first_sample_on_every_row(mode):
    rec = rotating_body(RATE, 1.0)
    e = estimate(np.zeros(len(rec.t)), rec.gyro, rec.accel, mode=mode)
    assert e.status[0] == SampleStatus.STARTED and (e.status[1:] == SampleStatus.TIME_NOT_INCREASING).all()
    assert np.isfinite(e.quaternion).all() and (e.quaternion == e.quaternion[0]).all()


@pytest.mark.parametrize("mode", MODES)
def test_repeated_and_out_of_order_stamps_are_refused_and_cost_nothing(mode):
    rec = rotating_body(RATE, 20.0)
    t, gyro, accel, reference = rec.t.copy(), rec.gyro.copy(), rec.accel.copy(), rec.reference.copy()
    clean = _error_deg(estimate(t, gyro, accel, mode=mode), reference)
    repeated = np.arange(500, 1500, 50)
    t[repeated] = t[repeated - 1]  # a driver sending one sample twice (its stamp again)
    swapped = np.arange(525, 1500, 50)  # a message overtaken by the next one: taken later, refused
    order = np.arange(len(t))
    order[swapped], order[swapped + 1] = swapped + 1, swapped
    e = estimate(t[order], gyro[order], accel[order], mode=mode)
    refused = np.flatnonzero(e.status == SampleStatus.TIME_NOT_INCREASING)
    np.testing.assert_array_equal(refused, np.sort(np.concatenate([repeated, swapped + 1])))
    np.testing.assert_array_equal(e.quaternion[refused], e.quaternion[refused - 1])  # the previous estimate
    # 40 of 2000 samples lost, the others' dt bridging them: at the samples taken, no change beyond
    # 0.05 deg (a refused sample's row lags by its 10 ms, up to 0.2 deg on this motion)
    taken = e.status >= 0
    error = _error_deg(e, reference[order])
    assert error[rec.t >= 5.0].max() < SETTLED
    assert np.abs(error - clean[order])[taken].max() < 0.05


@pytest.mark.parametrize("mode", MODES)
def test_a_recording_played_twice_reinitialises_at_the_jump_back(mode):
    # the same 5 s twice in one batch (a looped bag): the jump back is over max_gap, so the second
    # pass starts again from its accelerometer (the node restarts before, on time_jump_reset), with
    # the bias estimate of the first pass; small steps back stay refused (test above)
    rec = rotating_body(RATE, 5.0)
    twice = np.concatenate([rec.t, rec.t])
    e = estimate(twice, np.vstack([rec.gyro] * 2), np.vstack([rec.accel] * 2), mode=mode)
    n = len(rec.t)
    assert e.status[n] == SampleStatus.REINITIALISED and (e.status[n + 1 :] == SampleStatus.UPDATED).all()
    error = _error_deg(e, np.vstack([rec.reference] * 2))
    assert error[n] < 0.05 and error[n:].max() < SETTLED


@pytest.mark.parametrize("mode", MODES)
def test_one_corrupt_stamp_far_in_the_future_costs_two_reinitialisations_not_the_rest(mode):
    # a stamp of 2^31 s in a recording at 1000 s: taken (a gap forward: re-initialised), then the
    # next sample is 2^31 s back: re-initialised again; without that every later sample would be
    # refused as not after the corrupt one, the rest of the recording lost
    rec = rotating_body(RATE, 20.0)
    t = 1000.0 + rec.t
    t[1000] = 2.0**31
    e = estimate(t, rec.gyro, rec.accel, mode=mode)
    assert e.status[1000] == e.status[1001] == SampleStatus.REINITIALISED
    assert np.count_nonzero(e.status[1:] != SampleStatus.UPDATED) == 2
    assert _error_deg(e, rec.reference)[1000:].max() < SETTLED


@pytest.mark.parametrize("mode", MODES)
def test_a_gap_over_max_gap_reinitialises_from_the_accelerometer_keeping_the_bias(mode):
    # 3 s of samples lost (a cable, a driver restart) while the body keeps turning; a gyro bias
    # where the mode estimates it (scalar takes the `gyro_bias` parameter as it is)
    rec = rotating_body(RATE, 30.0, gyro_bias=(0.0, 0.0, 0.0) if mode == "scalar" else (0.01, -0.02, 0.005))
    kept = (rec.t < 15.0) | (rec.t >= 18.0)
    t, gyro, accel, reference = rec.t[kept], rec.gyro[kept], rec.accel[kept], rec.reference[kept]
    gap = int(np.flatnonzero(np.diff(t) > 1.0)[0]) + 1
    e = estimate(t, gyro, accel, mode=mode)
    bridged = estimate(t, gyro, accel, mode=mode, max_gap=np.inf)  # one 3 s step with the held rate
    assert e.status[gap] == SampleStatus.REINITIALISED and np.count_nonzero(e.status) == 2  # + STARTED
    np.testing.assert_array_equal(e.gyro_bias[gap], e.gyro_bias[gap - 1])  # the bias estimate kept
    after = slice(gap, gap + int(2 * RATE))  # the 2 s after the gap
    # re-initialised: the accelerometer's attitude at once (exact here); bridged: the held rate's error
    assert _error_deg(e, reference)[gap] < 0.05
    assert _error_deg(e, reference)[after].max() < SETTLED < _error_deg(bridged, reference)[after].max()


@pytest.mark.parametrize("mode", MODES)
def test_a_rate_that_changes_mid_stream(mode):
    # 100 Hz for 10 s, then 1 kHz, then 50 Hz: the sampled filters are rate independent (dt per
    # sample), so the error stays the filter's usual across both changes
    rec = rotating_body(1000.0, 30.0)
    k = np.arange(len(rec.t))
    kept = np.where(rec.t < 10.0, k % 10 == 0, np.where(rec.t < 20.0, True, k % 20 == 0))
    t, reference = rec.t[kept], rec.reference[kept]
    e = estimate(t, rec.gyro[kept], rec.accel[kept], mode=mode)
    assert (e.status[1:] == SampleStatus.UPDATED).all()
    error = _error_deg(e, reference)
    assert error[t >= 5.0].max() < SETTLED
    # around each change, no jump: the error 0.5 s either side of it differs by little
    for change in (10.0, 20.0):
        near = (t > change - 0.5) & (t < change + 0.5)
        assert np.ptp(error[near]) < 0.2, (change, np.ptp(error[near]))
