"""What every importer returns (`Recording`) and declares (`Option`), and the helpers they share.

A `Recording`: SI units, IMU samples at their own stamps, a reference orientation at ITS own stamps
(scalar-last x, y, z, w, rotating IMU vectors into a z-up world: the convention of
sensor_msgs/Imu.orientation), further series a format carries (PX4's own estimate, clipping flags),
the source's citation and licence, and the description entries the bag's `ground_truth.yaml` gets.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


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

    `t` (N,) s, `gyro` (N, 3) rad/s, `accel` (N, 3) m/s^2 in `imu_frame` axes; `t_ref` (M,) s, `q_ref` (M, 4)
    xyzw IMU-to-world, finite, at their own stamps (`reference_at_imu_stamps`: each of them is one of `t`);
    `movement` (N,) bool or None (no mask); `orientations` / `vectors`: further topics {name: (t, values)};
    `info`: entries for the bag's description.
    """

    name: str
    source: str
    t: NDArray[np.float64]
    gyro: NDArray[np.float64]
    accel: NDArray[np.float64]
    t_ref: NDArray[np.float64]
    q_ref: NDArray[np.float64]
    citation: str
    licence: str
    licence_file: Path | None
    reference_at_imu_stamps: bool = True
    movement: NDArray[np.bool_] | None = None
    rate_hz: float | None = None  # nominal rate of uniformly sampled recordings
    imu_frame: str = "flu"
    orientations: dict[str, tuple[NDArray, NDArray]] = field(default_factory=dict)
    vectors: dict[str, tuple[NDArray, NDArray]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    changes: tuple[str, ...] = ()  # what the importer changed, for ATTRIBUTION.md

    def trimmed(self, start: float, stop: float) -> Recording:
        """The samples (of every series) with `start <= t - t[0] < stop` (s from the first IMU sample)."""
        t0 = self.t[0]

        def cut(t: NDArray, *values: NDArray) -> tuple:
            keep = (t - t0 >= start) & (t - t0 < stop)
            return (t[keep], *(v[keep] for v in values))

        t, gyro, accel = cut(self.t, self.gyro, self.accel)
        t_ref, q_ref = cut(self.t_ref, self.q_ref)
        movement = None if self.movement is None else cut(self.t, self.movement)[1]
        return replace(
            self,
            t=t,
            gyro=gyro,
            accel=accel,
            t_ref=t_ref,
            q_ref=q_ref,
            movement=movement,
            orientations={k: cut(*v) for k, v in self.orientations.items()},
            vectors={k: cut(*v) for k, v in self.vectors.items()},
        )

    def reference_shifted(self, samples: int) -> Recording:
        """The reference delayed by `samples` IMU samples (reference at IMU sample k gets the stamp of k + n),
        for a reference that leads the IMU (BROAD: 1-2 samples, see `checks.frame_check`)."""
        if samples == 0:
            return self
        if not self.reference_at_imu_stamps:
            raise ValueError("a reference shift in samples needs a reference at the IMU stamps")
        if samples < 0 or samples >= len(self.t):
            raise ValueError(f"shift {samples!r}: must be 0 <= shift < {len(self.t)} samples")
        index = np.searchsorted(self.t, self.t_ref) + samples
        keep = index < len(self.t)
        return replace(self, t_ref=self.t[index[keep]], q_ref=self.q_ref[keep])

    def reference_at_imu(self) -> NDArray[np.float64]:
        """(N, 4) reference at the IMU stamps: the sample at the same stamp, NaN where there is none
        (for a reference at its own stamps: slerp between its samples, NaN outside them)."""
        out = np.full((len(self.t), 4), np.nan)
        if self.reference_at_imu_stamps:
            out[np.searchsorted(self.t, self.t_ref)] = self.q_ref
            return out
        from scipy.spatial.transform import Rotation, Slerp

        inside = (self.t >= self.t_ref[0]) & (self.t <= self.t_ref[-1])
        out[inside] = Slerp(self.t_ref, Rotation.from_quat(self.q_ref))(self.t[inside]).as_quat()
        return out


MAT_CONVERTED = "converted from MATLAB to a rosbag2 (mcap) bag by `uav_attitude_est import`"


def xyzw(q_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    """Scalar-first quaternions (as the datasets store them) reordered to scalar-last."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.ascontiguousarray(q[:, [1, 2, 3, 0]])


def finite_reference(t: NDArray, q: NDArray) -> tuple[NDArray, NDArray]:
    """The reference samples that exist (tracking lost: NaN rows left out)."""
    ok = np.all(np.isfinite(q), axis=1)
    return np.asarray(t, dtype=float)[ok], np.ascontiguousarray(q[ok])


def find_licence(path: Path, names: tuple[str, ...]) -> Path | None:
    """The dataset's licence file beside the recording or one folder up."""
    for folder in (path.parent, path.parent.parent):
        for name in names:
            if (folder / name).is_file():
                return folder / name
    return None
