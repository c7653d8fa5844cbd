"""One interface to the three filters: per sample (`AttitudeFilter.update`) and in batch (`estimate`).

Both paths run the same compiled step of the mode's module (scalar.py, augmented.py,
batista.py), so they give the same numbers. The state (`x`, `cov`, `memo`; scratch `work`) is explicit, in
preallocated arrays; a step creates no Python objects.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_attitude_est.core import augmented, batista, kinematics, scalar
from uav_attitude_est.core.params import STANDARD_GRAVITY, CommonParams, make_params, params_class

_MODULES: dict[str, ModuleType] = {"scalar": scalar, "augmented": augmented, "batista": batista}
_COV_SHAPE = {"scalar": (2, 2), "augmented": (2, 2, 2), "batista": (6, 6)}
_REFUSED = {
    kinematics.NOT_FINITE: "a value is not finite",
    kinematics.TIME_NOT_INCREASING: "its stamp is not after the previous sample's",
}


def _pack(mode: str, params: CommonParams) -> NDArray[np.float64]:
    head = np.concatenate([[1.0 if params.imu_frame == "frd" else 0.0], params.accel_bias, params.gyro_bias])
    return np.ascontiguousarray(_MODULES[mode].pack_params(params, head), dtype=float)


class AttitudeFilter:
    """A filter fed one IMU sample at a time.

    `update(t, gyro, accel)`: t in s (header stamp), gyro (3,) rad/s, accel (3,) m/s^2, in the
    IMU's axes (`params.imu_frame`). The first sample initializes the state from the
    accelerometer (the inclinometer, eqs. 1-2) and the `gyro_bias` parameter. A sample with a
    non-finite value, or a stamp not after the previous one, raises ValueError and leaves the
    state unchanged. After an update: `roll`, `pitch` (rad), `quaternion` (x, y, z, w; IMU to
    z-up world, zero yaw), `gyro_bias` (rad/s, NaN where the mode does not estimate it),
    `tilt_covariance` (2x2, rad^2, of roll and pitch).
    """

    def __init__(self, mode: str, params: CommonParams | None = None) -> None:
        params_class(mode)  # refuses an unknown mode with the list of modes
        self.mode = mode
        self._module = _MODULES[mode]
        self.params = params if params is not None else make_params(mode)
        if type(self.params) is not params_class(mode):
            raise TypeError(f"params for mode {mode!r} must be {params_class(mode).__name__}")
        self._p = _pack(mode, self.params)
        self.x = np.zeros(self._module.STATE_SIZE)
        self.cov = np.zeros(_COV_SHAPE[mode])
        self.memo = np.zeros(kinematics.MEMO_SIZE)
        self.work = np.zeros(self._module.WORK_SHAPE)  # scratch of a step
        self._roll_pitch = np.full(2, np.nan)
        self._quaternion = np.full(4, np.nan)
        self._gyro_bias = np.full(3, np.nan)
        self._tilt_covariance = np.full((2, 2), np.nan)

    def update(self, t: float, gyro: ArrayLike, accel: ArrayLike) -> None:
        gyro = np.asarray(gyro, dtype=float)
        accel = np.asarray(accel, dtype=float)
        status = self._module.step(self.x, self.cov, self.memo, self.work, self._p, float(t), gyro, accel)
        if status < 0:
            raise ValueError(f"IMU sample at t = {t!r} s refused: {_REFUSED[status]}")
        self._read()

    def initialize(
        self,
        t: float,
        gyro: ArrayLike,
        accel: ArrayLike,
        roll: float | None = None,
        pitch: float | None = None,
        gyro_bias: ArrayLike | None = None,
    ) -> None:
        """Start (or restart) from this sample with a given initial state instead of the defaults.

        Roll and pitch (rad, in the IMU's convention) replace the first inclinometer angles, and
        gyro_bias (rad/s, IMU axes) the `gyro_bias` parameter as the initial bias estimate; what
        is None keeps its default. The initial covariance is the parameters' P(0).
        """
        self.reset()
        self.update(t, gyro, accel)
        frd = self.params.imu_frame == "frd"
        sign = np.array([1.0, -1.0, -1.0]) if frd else np.ones(3)
        roll = self.roll if roll is None else float(roll)
        pitch = self.pitch if pitch is None else float(pitch)
        bias = np.asarray(self.params.gyro_bias if gyro_bias is None else gyro_bias, dtype=float)
        flu_pitch = -pitch if frd else pitch
        norm = float(np.linalg.norm(self.memo[kinematics.A_NOW]))
        self._module.set_state(self.x, roll, flu_pitch, sign * bias, norm)
        self._read()

    def _read(self) -> None:
        self._module.read(
            self.x, self.cov, self._p, self._roll_pitch, self._quaternion, self._gyro_bias, self._tilt_covariance
        )

    def set_params(self, params: CommonParams) -> None:
        """New parameters from the next sample on; the state is kept."""
        if type(params) is not params_class(self.mode):
            raise TypeError(f"params for mode {self.mode!r} must be {params_class(self.mode).__name__}")
        self.params = params
        self._p = _pack(self.mode, params)

    def reset(self) -> None:
        """Forget the state: the next sample initializes the filter again."""
        self.memo[:] = 0.0

    @property
    def initialized(self) -> bool:
        return bool(self.memo[kinematics.INITIALIZED])

    @property
    def last_stamp(self) -> float | None:
        """Stamp (s) of the last sample taken, None before the first."""
        return float(self.memo[kinematics.T_PREV]) if self.initialized else None

    @property
    def roll(self) -> float:
        return float(self._roll_pitch[0])

    @property
    def pitch(self) -> float:
        return float(self._roll_pitch[1])

    @property
    def quaternion(self) -> NDArray[np.float64]:
        return self._quaternion.copy()

    @property
    def gyro_bias(self) -> NDArray[np.float64]:
        return self._gyro_bias.copy()

    @property
    def tilt_covariance(self) -> NDArray[np.float64]:
        return self._tilt_covariance.copy()

    @property
    def gyro_bias_variance(self) -> NDArray[np.float64]:
        """Variance (rad^2/s^2) of each gyro bias estimate, IMU axes; NaN where it is not estimated."""
        variance = np.full(3, np.nan)
        if self.mode == "augmented":  # cov[axis] of (angle, bias): roll with x, pitch with y
            variance[:2] = self.cov[:, 1, 1]
        elif self.mode == "batista":  # P of (x1, bias)
            variance[:] = np.diag(self.cov)[3:]
        return variance if self.initialized else np.full(3, np.nan)

    @property
    def covariance_trace(self) -> float:
        """Trace of the state covariance P (mixed units: a health figure, finite while the filter is sane)."""
        return float(np.trace(self.cov, axis1=-2, axis2=-1).sum()) if self.initialized else float("nan")


def warm_up(mode: str) -> None:
    """Compile the mode's per-sample step now (or load it from numba's cache), not on the first
    real sample: a node calls this before it subscribes. Seconds the first time on a machine."""
    f = AttitudeFilter(mode)
    f.update(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, STANDARD_GRAVITY))
    f.update(0.01, (0.0, 0.0, 0.0), (0.0, 0.0, STANDARD_GRAVITY))


def make_filter(mode: str = "batista", params: CommonParams | None = None, **values: Any) -> AttitudeFilter:
    """A per-sample filter of `mode`, with `params` or with parameters given by name."""
    if params is not None and values:
        raise TypeError("give either params or parameter values, not both")
    return AttitudeFilter(mode, params if params is not None else make_params(mode, **values))


@dataclass(frozen=True)
class Estimate:
    """Batch estimates, one row per input sample."""

    t: NDArray[np.float64]  # (N,) s
    quaternion: NDArray[np.float64]  # (N, 4) x, y, z, w: IMU to z-up world, zero yaw
    roll: NDArray[np.float64]  # (N,) rad
    pitch: NDArray[np.float64]  # (N,) rad
    gyro_bias: NDArray[np.float64]  # (N, 3) rad/s, NaN where the mode does not estimate it
    tilt_covariance: NDArray[np.float64]  # (N, 2, 2) rad^2, of roll and pitch
    mode: str
    params: CommonParams


def estimate(
    t: ArrayLike,
    gyro: ArrayLike,
    accel: ArrayLike,
    mode: str = "batista",
    initial: dict[str, Any] | None = None,
    **params: Any,
) -> Estimate:
    """Roll, pitch, tilt quaternion and gyro bias of a whole recording.

    t (N,) s, gyro (N, 3) rad/s, accel (N, 3) m/s^2 in the IMU's axes (`imu_frame`, FLU by
    default). `params` are the mode's parameters by name (`uav_attitude_est.core.params`);
    the defaults are the package's (the ROS node's). Gives the same numbers as feeding the
    samples one by one to `make_filter(mode, **params).update`. `initial`: keyword arguments of
    `AttitudeFilter.initialize` (`roll`, `pitch`, `gyro_bias`) for the first sample; by default
    the state starts from the first accelerometer sample. Raises ValueError naming the first
    sample that a filter refuses (non-finite value, stamp not increasing).
    """
    t = np.ascontiguousarray(t, dtype=float)
    gyro = np.ascontiguousarray(gyro, dtype=float)
    accel = np.ascontiguousarray(accel, dtype=float)
    n = len(t)
    if t.ndim != 1 or gyro.shape != (n, 3) or accel.shape != (n, 3):
        raise ValueError(f"need t (N,), gyro (N, 3), accel (N, 3); got {t.shape}, {gyro.shape}, {accel.shape}")
    f = make_filter(mode, **params)
    roll_pitch, quaternion = np.empty((n, 2)), np.empty((n, 4))
    gyro_bias, tilt_covariance = np.empty((n, 3)), np.empty((n, 2, 2))
    first = 0
    if initial is not None and n > 0:
        try:
            f.initialize(t[0], gyro[0], accel[0], **initial)
        except ValueError as error:
            raise ValueError(f"sample 0: {error}") from None
        roll_pitch[0], quaternion[0], gyro_bias[0] = f._roll_pitch, f._quaternion, f._gyro_bias
        tilt_covariance[0] = f._tilt_covariance
        first = 1
    index, status = f._module.run_batch(
        f.x,
        f.cov,
        f.memo,
        f.work,
        f._p,
        t[first:],
        gyro[first:],
        accel[first:],
        roll_pitch[first:],
        quaternion[first:],
        gyro_bias[first:],
        tilt_covariance[first:],
    )
    index += first if index >= 0 else 0
    if index >= 0:
        raise ValueError(f"sample {index} (t = {t[index]!r} s) refused: {_REFUSED[status]}")
    return Estimate(
        t=t,
        quaternion=quaternion,
        roll=roll_pitch[:, 0],
        pitch=roll_pitch[:, 1],
        gyro_bias=gyro_bias,
        tilt_covariance=tilt_covariance,
        mode=mode,
        params=f.params,
    )
