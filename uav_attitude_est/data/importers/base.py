"""What every importer returns (`Recording`) and declares (`Option`), and the helpers they share.

A `Recording`: SI units, the IMU samples (`core.series.ImuSeries`), a reference orientation (scalar-last
x, y, z, w, rotating IMU vectors into a z-up world: the convention of sensor_msgs/Imu.orientation) at the
IMU stamps or at its own, further series a format carries (PX4's own estimate, clipping flags), the
source's citation and licence, and the description entries the bag's `ground_truth.yaml` gets.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation, Slerp

from uav_attitude_est.core.series import ImuSeries


@dataclass(frozen=True)
class Option:
    """An import option of one format (`tools/import_data.py` turns it into `--NAME`)."""

    name: str
    type: type
    default: Any
    help: str
    choices: tuple | None = None


@dataclass(frozen=True)
class Recording:
    """A real recording.

    `imu`: the samples (`core.series.ImuSeries`, `imu_frame` axes), with `imu.reference` the reference at the
    IMU stamps (NaN rows where missing) when the format stamps it so; a reference at its OWN stamps (a
    simulator's 125 Hz truth beside a 250 Hz IMU, EuRoC's) is `own_reference` = (t, q) instead, and
    `imu.reference` is None. `movement` (N,) bool or None (no mask); `orientations` / `vectors`: further
    topics {name: (t, values)}; `info`: entries for the bag's description.
    """

    name: str
    source: str
    imu: ImuSeries
    citation: str
    licence: str
    licence_file: Path | None
    own_reference: tuple[NDArray, NDArray] | None = None
    movement: NDArray[np.bool_] | None = None
    rate_hz: float | None = None  # nominal rate of uniformly sampled recordings
    imu_frame: str = "flu"
    orientations: dict[str, tuple[NDArray, NDArray]] = field(default_factory=dict)
    vectors: dict[str, tuple[NDArray, NDArray]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    changes: tuple[str, ...] = ()  # what the importer changed, for ATTRIBUTION.md

    def reference_samples(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(t, q) of the reference samples that exist: what the reference topic holds."""
        return self.own_reference if self.own_reference is not None else self.imu.reference_samples()

    def reference_at_imu(self) -> NDArray[np.float64] | None:
        """(N, 4) reference at the IMU stamps, NaN where missing (an own-stamped one slerped, NaN outside it)."""
        if self.own_reference is None:
            return self.imu.reference
        t_ref, q_ref = self.own_reference
        if len(t_ref) < 2:
            return None
        out = np.full((len(self.imu), 4), np.nan)
        inside = (self.imu.t >= t_ref[0]) & (self.imu.t <= t_ref[-1])
        out[inside] = Slerp(t_ref, Rotation.from_quat(q_ref))(self.imu.t[inside]).as_quat()
        return out

    def trimmed(self, start: float, stop: float) -> Recording:
        """The samples (of every series) with `start <= t - t[0] < stop` (s from the first IMU sample)."""
        t0 = self.imu.t[0]

        def cut(t: NDArray, values: NDArray) -> tuple[NDArray, NDArray]:
            keep = (t - t0 >= start) & (t - t0 < stop)
            return t[keep], values[keep]

        return replace(
            self,
            imu=self.imu.between(start, stop),
            own_reference=None if self.own_reference is None else cut(*self.own_reference),
            movement=None if self.movement is None else cut(self.imu.t, self.movement)[1],
            orientations={k: cut(*v) for k, v in self.orientations.items()},
            vectors={k: cut(*v) for k, v in self.vectors.items()},
        )

    def reference_shifted(self, samples: int) -> Recording:
        """The reference delayed by `samples` IMU samples (the reference of IMU sample k moves to k + n),
        for a reference that leads the IMU (BROAD: 1-2 samples, see `checks.frame_check`)."""
        if samples == 0:
            return self
        if self.imu.reference is None:
            raise ValueError("a reference shift in samples needs a reference at the IMU stamps")
        if samples < 0 or samples >= len(self.imu):
            raise ValueError(f"shift {samples!r}: must be 0 <= shift < {len(self.imu)} samples")
        shifted = np.full_like(self.imu.reference, np.nan)
        shifted[samples:] = self.imu.reference[:-samples]
        return replace(self, imu=replace(self.imu, reference=shifted))


MAT_CONVERTED = "converted from MATLAB to a rosbag2 (mcap) bag by `uav_attitude_est import`"


def xyzw(q_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scalar-first quaternions (as the datasets store them) reordered to scalar-last."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.ascontiguousarray(q[:, [1, 2, 3, 0]])


def find_licence(path: Path, names: tuple[str, ...]) -> Path | None:
    """The dataset's licence file beside the recording or one folder up."""
    for folder in (path.parent, path.parent.parent):
        for name in names:
            if (folder / name).is_file():
                return folder / name
    return None
