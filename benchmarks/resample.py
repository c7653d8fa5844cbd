"""A recording as a slower IMU would have delivered it (benchmarks/accuracy.py `--rate`).

The package takes each gyro and accelerometer sample as the mean over the interval that ends at its
stamp (docs/estimation.md, "Which gyro sample covers which interval"; MEMS IMUs average up to the
stamp in their decimation filter). A slower IMU watching the same motion outputs, at its own stamps
T_j = t_0 + j / rate, the mean over (T_{j-1}, T_j]: the integral of the original piecewise-constant
signal (sample k held over (t_{k-1}, t_k]) over that interval, divided by its length, exact for that
signal whatever the two rates. The reference is taken at the new stamps (slerp between the two
original samples around T_j, NaN if either is missing; a reference at its own stamps stays as it is,
`Recording.reference_at_imu` slerps it), and so is the movement mask (in movement if both are).

`accel="sampled"`: the accelerometer instead as the reading at the new stamp (linear between the two
original samples around it), the gyro still the interval's mean: an IMU whose accelerometer is timed at
its stamp. The development recordings' accelerometers look like that (benchmarks/rates.py
`--accel-at-stamp` and BENCHMARKS.md "Session 7: generalisation": turning each reading back by half its
interval, as an interval mean would need, is no better on BROAD at 286 Hz and worse on dfjimu at 50 Hz),
while the mean over the interval is half an interval late for a turning body (for which the filters,
taking a_k at t_k, do not correct). The two bound what a slower IMU can deliver.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers import Recording


def native_rate(rec: Recording) -> float:
    """The recording's nominal rate (Hz), else one over its median sample period."""
    return rec.rate_hz if rec.rate_hz else float(1.0 / np.median(np.diff(rec.imu.t)))


def interval_means(t: NDArray, values: NDArray, first_period: float, edges: NDArray) -> NDArray:
    """The mean over each (edges[j-1], edges[j]] of `values`, sample k held over (t_{k-1}, t_k] (the
    first over (t_0 - first_period, t_0]): differences of its integral, piecewise linear in time."""
    knots = np.concatenate([[t[0] - first_period], t])
    integral = np.vstack([np.zeros((1, values.shape[1])), np.cumsum(values * np.diff(knots)[:, None], axis=0)])
    at_edges = np.stack([np.interp(edges, knots, integral[:, axis]) for axis in range(values.shape[1])], axis=1)
    return np.diff(at_edges, axis=0) / np.diff(edges)[:, None]


def _reference_at(t: NDArray, q: NDArray, stamps: NDArray, after: NDArray) -> NDArray:
    """q (scalar-last, NaN rows missing) slerped at `stamps`, each between samples after-1 and after."""
    before = after - 1
    out = np.full((len(stamps), 4), np.nan)
    ok = np.all(np.isfinite(q[before]), axis=1) & np.all(np.isfinite(q[after]), axis=1)
    r0, r1 = Rotation.from_quat(q[before[ok]]), Rotation.from_quat(q[after[ok]])
    fraction = (stamps[ok] - t[before[ok]]) / (t[after[ok]] - t[before[ok]])
    out[ok] = (r0 * Rotation.from_rotvec(fraction[:, None] * (r0.inv() * r1).as_rotvec())).as_quat()
    return out


ACCEL_SAMPLINGS = ("mean", "sampled")


def resampled(rec: Recording, rate: float, accel: str = "mean") -> Recording:
    """`rec` as an IMU at `rate` Hz would deliver it (module docstring; `accel` one of ACCEL_SAMPLINGS);
    a recording at or below that rate is returned as it is."""
    if accel not in ACCEL_SAMPLINGS:
        raise ValueError(f"accel={accel!r}: one of {ACCEL_SAMPLINGS}")
    if native_rate(rec) <= rate:
        return rec
    t = rec.imu.t
    period = 1.0 / rate
    edges = t[0] + period * np.arange(int(np.floor((t[-1] - t[0]) / period + 1e-9)) + 1)
    stamps = edges[1:]
    first_period = 1.0 / native_rate(rec)
    gyro = interval_means(t, rec.imu.gyro, first_period, edges)
    if accel == "mean":
        accel_values = interval_means(t, rec.imu.accel, first_period, edges)
    else:
        accel_values = np.stack([np.interp(stamps, t, rec.imu.accel[:, axis]) for axis in range(3)], axis=1)
    after = np.clip(np.searchsorted(t, stamps, side="left"), 1, len(t) - 1)
    reference = None if rec.imu.reference is None else _reference_at(t, rec.imu.reference, stamps, after)
    movement = None if rec.movement is None else rec.movement[after - 1] & rec.movement[after]
    imu = ImuSeries(stamps, gyro, accel_values, frame_id=rec.imu.frame_id, reference=reference)
    return replace(rec, imu=imu, movement=movement, rate_hz=float(rate))
