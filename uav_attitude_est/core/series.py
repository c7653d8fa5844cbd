"""One IMU series: the samples every layer passes around (bags, dataset importers, simulations, analysis).

`t` (N,) s, header stamps; `gyro` (N, 3) rad/s and `accel` (N, 3) m/s^2 in the IMU's axes, as the IMU
reads them (specific force: about +9.81 on z when level at rest in FLU); optionally `reference` (N, 4),
the true or measured orientation at the same stamps: scalar-last (x, y, z, w), rotating IMU vectors into
a z-up world like `sensor_msgs/Imu.orientation`, NaN rows where it is missing (an optical tracker that
lost the markers). `frame_id` is the header frame_id of the IMU messages ("" when unknown: a writer
uses its default).

Plain numpy, no ROS: the core's batch API takes `series.t, series.gyro, series.accel` as they are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class ImuSeries:
    """IMU samples with an optional reference orientation (module docstring for units and frames)."""

    t: NDArray[np.float64]
    gyro: NDArray[np.float64]
    accel: NDArray[np.float64]
    frame_id: str = ""
    reference: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        # float arrays of matching lengths; the caller's arrays themselves when they already are (no copy)
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1:
            raise ValueError(f"ImuSeries: t must be (N,), got {t.shape}")
        object.__setattr__(self, "t", t)
        for name, width in (("gyro", 3), ("accel", 3), ("reference", 4)):
            value = getattr(self, name)
            if value is None:
                continue
            value = np.asarray(value, dtype=float)
            if value.shape != (len(t), width):
                raise ValueError(
                    f"ImuSeries: {name} must be ({len(t)}, {width}) for {len(t)} stamps, got {value.shape}"
                )
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.t)

    def select(self, index: ArrayLike | slice) -> ImuSeries:
        """The samples at `index` (a boolean mask, integer indices or a slice), reference included."""
        reference = None if self.reference is None else self.reference[index]
        return replace(self, t=self.t[index], gyro=self.gyro[index], accel=self.accel[index], reference=reference)

    def between(self, start: float, stop: float) -> ImuSeries:
        """The samples with `start <= t - t[0] < stop` (s from the first sample)."""
        rel = self.t - self.t[0]
        return self.select((rel >= start) & (rel < stop))

    def reference_samples(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(t, q) of the samples whose reference exists (finite): what a reference topic holds."""
        if self.reference is None:
            return np.empty(0), np.empty((0, 4))
        ok = np.all(np.isfinite(self.reference), axis=1)
        return self.t[ok], self.reference[ok]
