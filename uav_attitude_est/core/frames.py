"""IMU axes: 'flu' (REP-103 body axes: x forward, y left, z up) and 'frd' (the seed's drone: x forward,
y right, z down). The one home of the rotation between them: FRD is FLU turned 180 deg about x.

As a matrix it flips y and z, `v_flu = FLU_FROM_FRD_MATRIX v_frd`, and is its own inverse (also FRD from
FLU). As a scalar-last quaternion it is `FLU_FROM_FRD`; an FRD IMU's attitude (IMU-to-world, z up) is the
FLU attitude times it, `q_frd = q_flu * FLU_FROM_FRD`. Roll and pitch follow the frame: in 'frd' they are
the aerospace angles of the seed's eq. (1), `roll_frd = roll_flu`, `pitch_frd = -pitch_flu`.

The compiled filter steps apply the same flip as signs on y and z (core/kinematics.py).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

IMU_FRAMES = ("flu", "frd")

FLU_FROM_FRD_MATRIX = np.diag([1.0, -1.0, -1.0])  # its own inverse: FRD from FLU too
FLU_FROM_FRD = np.array([1.0, 0.0, 0.0, 0.0])  # 180 deg about x, scalar-last (x, y, z, w)
_FLIP_SIGNS = np.diag(FLU_FROM_FRD_MATRIX).copy()


def check_imu_frame(imu_frame: str) -> str:
    """`imu_frame` itself if it is one of IMU_FRAMES; ValueError otherwise (one wording everywhere)."""
    if imu_frame not in IMU_FRAMES:
        raise ValueError(f"imu_frame {imu_frame!r}: must be 'flu' or 'frd'")
    return imu_frame


def vectors_in_frame(v: ArrayLike, imu_frame: str, from_frame: str = "flu") -> NDArray[np.float64]:
    """Vectors (..., 3) given in the axes of `from_frame` (FLU by default), expressed in the axes of
    `imu_frame` (rates, specific forces, biases).

    The flip as signs, not a matrix product: a NaN component (a bias not estimated) stays in its place."""
    v = np.asarray(v, dtype=float)
    return v * _FLIP_SIGNS if check_imu_frame(imu_frame) != check_imu_frame(from_frame) else v


def attitude_in_frame(q_flu: ArrayLike, imu_frame: str) -> NDArray[np.float64]:
    """IMU-to-world quaternions (..., 4) of an FLU IMU, for an IMU with the axes of `imu_frame`:
    for FRD the product `q_flu * FLU_FROM_FRD`, which for `q = (x, y, z, w)` is `(w, z, -y, -x)`."""
    q = np.asarray(q_flu, dtype=float)
    if check_imu_frame(imu_frame) == "flu":
        return q
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([w, z, -y, -x], axis=-1)
