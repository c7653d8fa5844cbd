"""What a filter did with one IMU sample: `SampleStatus`, returned by `AttitudeFilter.update` and
stored per sample in `Estimate.status` (int8).

Zero and positive: the sample was taken and there is an estimate after it. Negative: the sample was
refused, the state is unchanged (the estimate, if any, is the previous sample's). Which samples get
which code, in the order they are checked (kinematics.prepare_inputs):
- NOT_FINITE: a stamp, gyro or accelerometer value is NaN or infinite.
- TIME_NOT_INCREASING: the stamp is not after the last sample taken (repeated, or out of order),
  by at most `max_gap`.
- NO_START: the filter would (re)start from this sample (the first, or the first after a gap over
  `max_gap`) but its accelerometer is implausible (below); it waits for a plausible one.
- STARTED: the first sample taken: the attitude from its accelerometer (eqs. 1-2), the gyro bias
  estimate from the `gyro_bias` parameter, the covariance P(0).
- REINITIALISED: the interval since the last sample is longer than `max_gap`, either way: a gap, or
  a stamp that much before the last (a recording looped; the sample after a corrupt stamp far in
  the future, which itself re-initialised). Too long to integrate the gyro over, so the attitude
  (and its covariance) restarts from this accelerometer sample, while the gyro bias estimate and its
  variance are kept (a gap does not change the gyro). The node restarts the filter on a stamp back
  by more than its `time_jump_reset` before the filter sees it.
- GYRO_SATURATED: |w| >= `gyro_range` on some axis: the body turns at least that fast. The reading
  is clipped to +-gyro_range and integrated (the least the body turned), and the accelerometer
  correction is skipped: that fast, the accelerometer reads centripetal acceleration as well as
  gravity (r w^2 is 6 g at 5 cm from the axis at 2000 deg/s), and its error would go into the
  gyro bias estimate. The accelerometer low-pass, turned by the clipped rate too, restarts from
  this sample's reading (from the next plausible one if this one is implausible as well). Takes
  precedence over ACCEL_IMPLAUSIBLE when both hold.
- ACCEL_IMPLAUSIBLE: |a| below 0.1 g (an all-zero dropout, free fall) or above `accel_max_g` g:
  not a gravity direction. Predicted with the gyro, correction skipped; the reading is not taken
  into the accelerometer low-pass, and the last plausible reading stands in for it in the model.
- UPDATED: predicted with the gyro and corrected with the accelerometer.
"""

from __future__ import annotations

from enum import IntEnum


class SampleStatus(IntEnum):
    """Per-sample status code (int8 values; negative: refused, state unchanged)."""

    UPDATED = 0
    STARTED = 1
    REINITIALISED = 2
    GYRO_SATURATED = 3
    ACCEL_IMPLAUSIBLE = 4
    NOT_FINITE = -1
    TIME_NOT_INCREASING = -2
    NO_START = -3

    @property
    def refused(self) -> bool:
        """True when the sample was not taken (the state is unchanged)."""
        return self < 0

    @property
    def cause(self) -> str:
        """The status in words, for warnings and counters (the node's /diagnostics keys)."""
        return _CAUSES[self]


# Bound to the names a user sees in the node's warnings and /diagnostics: change with care.
_CAUSES = {
    SampleStatus.UPDATED: "updated",
    SampleStatus.STARTED: "filter started",
    SampleStatus.REINITIALISED: "gap over max_gap: attitude re-initialised from the accelerometer",
    SampleStatus.GYRO_SATURATED: "gyro saturated (|w| >= gyro_range): correction skipped",
    SampleStatus.ACCEL_IMPLAUSIBLE: "accelerometer implausible (|a| < 0.1 g or > accel_max_g): correction skipped",
    SampleStatus.NOT_FINITE: "a value is not finite",
    SampleStatus.TIME_NOT_INCREASING: "its stamp is not after the previous sample's",
    SampleStatus.NO_START: "accelerometer implausible, no estimate to start from",
}

# status code -> member, for the per-sample path (a dict lookup, not the enum's constructor)
BY_CODE = {int(s): s for s in SampleStatus}
