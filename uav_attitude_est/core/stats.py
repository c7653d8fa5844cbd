"""Sensor statistics over time windows: the seed's section 1 (Experiments A, B, C).

`RunningStats` is a streaming mean and covariance (Welford's update, Chan et al.'s merge):
numerically stable over hours of 1 kHz data, since it never forms sums of squares of raw
values, and mergeable, so windows or files can be accumulated separately and combined.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_attitude_est.core import modes
from uav_attitude_est.core.inclinometer import accel_bias_from_window, roll_pitch_from_accel
from uav_attitude_est.core.modes.contract import NoiseStatistics
from uav_attitude_est.core.params import STANDARD_GRAVITY, ros_parameter_name


class RunningStats:
    """Streaming mean and (unbiased, n - 1) covariance of vectors of a fixed dimension."""

    def __init__(self, dim: int) -> None:
        self.dim = dim
        self.count = 0
        self.mean = np.zeros(dim)
        self._m2 = np.zeros((dim, dim))  # sum of outer products of deviations from the mean

    def add(self, x: ArrayLike) -> None:
        x = np.asarray(x, dtype=float)
        self.count += 1
        delta = x - self.mean
        self.mean += delta / self.count
        self._m2 += np.outer(delta, x - self.mean)

    def add_batch(self, samples: ArrayLike) -> None:
        """Add many samples (n, dim) at once: exact two-pass statistics of the batch, then a merge."""
        samples = np.asarray(samples, dtype=float).reshape(-1, self.dim)
        if len(samples) == 0:
            return
        batch = RunningStats(self.dim)
        batch.count = len(samples)
        batch.mean = samples.mean(axis=0)
        deviations = samples - batch.mean
        batch._m2 = deviations.T @ deviations
        self.merge(batch)

    def merge(self, other: RunningStats) -> None:
        """Combine with statistics of other samples (Chan, Golub and LeVeque's pairwise update)."""
        if other.count == 0:
            return
        total = self.count + other.count
        delta = other.mean - self.mean
        self._m2 += other._m2 + np.outer(delta, delta) * (self.count * other.count / total)
        self.mean = self.mean + delta * (other.count / total)
        self.count = total

    @property
    def covariance(self) -> NDArray[np.float64]:
        if self.count < 2:
            return np.full((self.dim, self.dim), np.nan)
        return self._m2 / (self.count - 1)


@dataclass
class ImuWindowStats:
    """Accelerometer, gyro and inclinometer statistics over `t_start <= t <= t_end` (s).

    The seed's windows are t = 1 s to the end (A), 16-50 s (B) and 20-60 s (C), on time from the
    start of each recording. The inclinometer's roll and pitch (section 1.4) are taken from the
    accelerometer after the calibration `accel_bias`, in the convention of `imu_frame`.
    """

    t_start: float = -np.inf
    t_end: float = np.inf
    imu_frame: str = "flu"
    accel_bias: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    accel: RunningStats = field(default_factory=lambda: RunningStats(3))
    gyro: RunningStats = field(default_factory=lambda: RunningStats(3))
    roll_pitch: RunningStats = field(default_factory=lambda: RunningStats(2))
    t_first: float | None = None
    t_last: float | None = None

    def add(self, t: float, gyro: ArrayLike, accel: ArrayLike) -> bool:
        """Add one sample; False (and nothing added) when t is outside the window."""
        if not self.t_start <= t <= self.t_end:
            return False
        accel = np.asarray(accel, dtype=float)
        self.accel.add(accel)
        self.gyro.add(gyro)
        self.roll_pitch.add(roll_pitch_from_accel(accel - self.accel_bias, self.imu_frame))
        self.t_first = t if self.t_first is None else self.t_first
        self.t_last = t
        return True

    @property
    def mean_period(self) -> float:
        """Mean sampling period (s) of the samples in the window."""
        if self.accel.count < 2:
            return float("nan")
        return (self.t_last - self.t_first) / (self.accel.count - 1)

    def reset(self) -> None:
        for stats in (self.accel, self.gyro, self.roll_pitch):
            stats.__init__(stats.dim)
        self.t_first = self.t_last = None


def noise_parameters(
    stats: ImuWindowStats, imu_frame: str = "flu", gravity: float = STANDARD_GRAVITY
) -> dict[str, object]:
    """Filter parameters from window statistics, keyed by ROS parameter name (all modes).

    Means become calibrations (accelerometer bias of section 1.4, gyro bias), variances become
    noise intensities: a white sequence of variance `s2` sampled every `dt` has intensity
    `s2 * dt` (params.py); each mode says which of its parameters they set
    (`ModeSpec.noise_parameters`). The window should be at rest or in steady hover (Experiments A or C).
    """
    dt = stats.mean_period
    if not np.isfinite(dt) or stats.accel.count < 2:
        raise ValueError("need at least two samples in the window to estimate noise parameters")
    if dt <= 0.0:  # every sample with one stamp: intensities s2 * dt would all be 0
        raise ValueError("the samples in the window share one stamp: no sampling period")
    noise = NoiseStatistics(
        period=dt,
        gyro_variance=np.diag(stats.gyro.covariance),
        accel_variance=np.diag(stats.accel.covariance),
        inclinometer_variance=np.diag(stats.roll_pitch.covariance),
        gravity=float(gravity),
    )
    values: dict[str, object] = {
        "imu_frame": imu_frame,
        "gravity": float(gravity),
        "accel_bias": [float(v) for v in accel_bias_from_window(stats.accel.mean, imu_frame, gravity)],
        "gyro_bias": [float(v) for v in stats.gyro.mean],
    }
    for mode in modes.names():
        for name, value in modes.get(mode).noise_parameters(noise).items():
            values[ros_parameter_name(mode, name)] = value
    return values
