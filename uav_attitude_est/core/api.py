"""One interface to every filter mode: per sample (`AttitudeFilter.update`), in batch
(`AttitudeFilter.update_batch`), and the whole-recording wrapper `estimate`.

Both paths run the same compiled batch loop of the mode (`ModeSpec.run_batch`; per sample on one
row), the same machine code, so they give the same numbers to the last bit: a step compiled
separately for the per-sample path could fuse multiply-adds differently (core/jit.py). The filter's
records (state, scratch, packed parameters; modes/contract.py) are preallocated: a step creates no
Python objects.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uav_attitude_est.core import jit, modes
from uav_attitude_est.core.frames import vectors_in_frame
from uav_attitude_est.core.params import STANDARD_GRAVITY, CommonParams
from uav_attitude_est.core.status import BY_CODE, SampleStatus


@dataclass(frozen=True)
class Estimate:
    """Batch estimates, one row per input sample, and what the filter did with each (`status`).

    A refused sample's row (status < 0) repeats the previous estimate. Rows before the first sample
    taken (leading refused samples: non-finite, or an implausible accelerometer to start from) have
    no estimate: NaN, their status says why. From the first sample taken on every row is finite.
    `gyro_bias` is the bias the filter subtracts from the gyro: its estimate on the axes the mode
    estimates (`ModeSpec.bias_axes`), the `gyro_bias` parameter on the others (a mode of one's own
    may estimate none); scalar's biases and augmented's z are the parameter until rest detection
    measures them."""

    t: NDArray[np.float64]  # (N,) s
    quaternion: NDArray[np.float64]  # (N, 4) x, y, z, w: IMU to z-up world, zero yaw
    roll: NDArray[np.float64]  # (N,) rad
    pitch: NDArray[np.float64]  # (N,) rad
    gyro_bias: NDArray[np.float64]  # (N, 3) rad/s, IMU axes; the parameter where not estimated
    tilt_covariance: NDArray[np.float64]  # (N, 2, 2) rad^2, of roll and pitch
    status: NDArray[np.int8]  # (N,) SampleStatus codes (core/status.py)
    mode: str
    params: CommonParams

    def count(self, status: SampleStatus) -> int:
        """How many samples got `status`."""
        return int(np.count_nonzero(self.status == status))


def _inputs(t: ArrayLike, gyro: ArrayLike, accel: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.ascontiguousarray(t, dtype=float)
    gyro = np.ascontiguousarray(gyro, dtype=float)
    accel = np.ascontiguousarray(accel, dtype=float)
    n = len(t)
    if t.ndim != 1 or gyro.shape != (n, 3) or accel.shape != (n, 3):
        raise ValueError(f"need t (N,), gyro (N, 3), accel (N, 3); got {t.shape}, {gyro.shape}, {accel.shape}")
    return t, gyro, accel


class AttitudeFilter:
    """A filter fed one IMU sample at a time (`update`) or many (`update_batch`).

    `update(t, gyro, accel)`: t in s (header stamp), gyro (3,) rad/s, accel (3,) m/s^2, in the
    IMU's axes (`params.imu_frame`); returns the sample's `SampleStatus` (core/status.py), never
    raises on data. The first sample taken initializes the state from the accelerometer (the
    inclinometer, eqs. 1-2) and the `gyro_bias` parameter. A refused sample (negative status: a
    non-finite value, a stamp not after the previous one, no plausible accelerometer to start
    from) leaves the state and the outputs unchanged. After an update: `roll`, `pitch` (rad),
    `quaternion` (x, y, z, w; IMU to z-up world, zero yaw), `gyro_bias` (rad/s, the bias
    subtracted: the estimate, or the `gyro_bias` parameter on axes the mode does not estimate),
    `tilt_covariance` (2x2, rad^2, of roll and pitch); `state` is the mode's state record.
    """

    def __init__(self, mode: str, params: CommonParams | None = None) -> None:
        self.spec = modes.get(mode)  # refuses an unknown mode with the list of modes
        self.mode = mode
        self.params = params if params is not None else self.spec.params()
        self._packed = self._pack(self.params)
        self._state = jit.record(self.spec.state_dtype)
        self._scratch = jit.record(self.spec.scratch_dtype)
        # one sample's inputs and outputs as rows of run_batch's arrays (the module docstring)
        self._sample = (np.zeros(1), np.zeros((1, 3)), np.zeros((1, 3)))
        self._rows = (np.full((1, 2), np.nan), np.full((1, 4), np.nan), np.full((1, 3), np.nan))
        self._rows += (np.full((1, 2, 2), np.nan), np.zeros(1, np.int8))
        self._roll_pitch, self._quaternion, self._gyro_bias, self._tilt_covariance = (row[0] for row in self._rows[:4])

    def _pack(self, params: CommonParams) -> np.ndarray:
        if type(params) is not self.spec.params:
            raise TypeError(f"params for mode {self.mode!r} must be {self.spec.params.__name__}")
        return self.spec.pack(params)

    def update(self, t: float, gyro: ArrayLike, accel: ArrayLike) -> SampleStatus:
        try:
            sizes = len(gyro), len(accel)  # type: ignore[arg-type]
        except TypeError:
            sizes = None
        if sizes != (3, 3):  # a number would be broadcast to all three axes below, silently
            raise ValueError(f"need gyro (3,) and accel (3,); got {np.shape(gyro)}, {np.shape(accel)}")
        sample_t, sample_gyro, sample_accel = self._sample
        sample_t[0], sample_gyro[0], sample_accel[0] = t, gyro, accel
        # run_batch rewrites the outputs from the state after a refused sample too: the same values
        self.spec.run_batch(self._state, self._scratch, self._packed, *self._sample, *self._rows)
        return BY_CODE[int(self._rows[4][0])]

    def update_batch(self, t: ArrayLike, gyro: ArrayLike, accel: ArrayLike) -> Estimate:
        """`update` for every sample (t (N,) s, gyro and accel (N, 3)), compiled: the estimates and
        the status per sample (`Estimate`). Raises only on wrong shapes, never on data."""
        t, gyro, accel = _inputs(t, gyro, accel)
        n = len(t)
        started_before = self.initialized
        # run_batch writes every row from the filter's start on; only the rows before it are NaN'd
        # after (filling every row with NaN first cost 25-35 ns a sample, a tenth of batista's step)
        roll_pitch, quaternion = np.empty((n, 2)), np.empty((n, 4))
        gyro_bias, tilt_covariance = np.empty((n, 3)), np.empty((n, 2, 2))
        status = np.empty(n, np.int8)
        self.spec.run_batch(
            self._state,
            self._scratch,
            self._packed,
            t,
            gyro,
            accel,
            roll_pitch,
            quaternion,
            gyro_bias,
            tilt_covariance,
            status,
        )
        if not started_before:  # the rows before the first sample taken (all, if none was) have no estimate
            taken = status >= 0
            first = int(np.argmax(taken)) if taken.any() else n
            for out in (roll_pitch, quaternion, gyro_bias, tilt_covariance):
                out[:first] = np.nan
        if n > 0 and self.initialized:
            self._read()
        return Estimate(
            t=t,
            quaternion=quaternion,
            roll=roll_pitch[:, 0],
            pitch=roll_pitch[:, 1],
            gyro_bias=gyro_bias,
            tilt_covariance=tilt_covariance,
            status=status,
            mode=self.mode,
            params=self.params,
        )

    def initialize(
        self,
        t: float,
        gyro: ArrayLike,
        accel: ArrayLike,
        roll: float | None = None,
        pitch: float | None = None,
        gyro_bias: ArrayLike | None = None,
    ) -> SampleStatus:
        """Start (or restart) from this sample with a given initial state instead of the defaults.

        Roll and pitch (rad, in the IMU's convention) replace the first inclinometer angles, and
        gyro_bias (rad/s, IMU axes) the `gyro_bias` parameter as the initial bias estimate; what
        is None keeps its default. The initial covariance is the parameters' P(0). Returns the
        sample's status: if it is refused (negative), the filter is left unstarted.
        """
        self.reset()
        status = self.update(t, gyro, accel)
        if status.refused:
            return status
        frame = self.params.imu_frame
        roll = self.roll if roll is None else float(roll)
        pitch = self.pitch if pitch is None else float(pitch)
        bias = vectors_in_frame(self.params.gyro_bias if gyro_bias is None else gyro_bias, "flu", from_frame=frame)
        flu_pitch = -pitch if frame == "frd" else pitch
        norm = float(np.linalg.norm(self._state[0]["a_prev"]))
        self.spec.set_state(self._state[0], roll, flu_pitch, bias, norm)
        self._read()
        return status

    def _read(self) -> None:
        self.spec.read(
            self._state, self._packed, self._roll_pitch, self._quaternion, self._gyro_bias, self._tilt_covariance
        )

    def set_params(self, params: CommonParams) -> None:
        """New parameters from the next sample on; the state is kept."""
        self._packed = self._pack(params)
        self.params = params

    def reset(self) -> None:
        """Forget the state: the next sample initializes the filter again."""
        self._state[0] = np.zeros((), self.spec.state_dtype)

    @property
    def state(self) -> np.void:
        """The mode's state record (read-only view; fields in `spec.state_dtype`, FLU axes)."""
        view = self._state.view()
        view.flags.writeable = False
        return view[0]

    @property
    def initialized(self) -> bool:
        return bool(self._state[0]["initialized"])

    @property
    def last_stamp(self) -> float | None:
        """Stamp (s) of the last sample taken, None before the first."""
        return float(self._state[0]["t_prev"]) if self.initialized else None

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
        """Variance (rad^2/s^2) of each gyro bias estimate, IMU axes; NaN on the axes the mode does not
        estimate (`spec.bias_axes`). There the filter subtracts the `gyro_bias` parameter as exact: it
        has no variance of it to give, and a 0 would read as a perfectly known bias, which a
        calibration is not. (A diagnostic of the filter, not one of its estimates: /diagnostics shows
        those axes as 'fixed (parameter)'.)"""
        return self.spec.gyro_bias_variance(self._state[0]) if self.initialized else np.full(3, np.nan)

    @property
    def covariance_trace(self) -> float:
        """Trace of the state covariance P (mixed units: a health figure, finite while the filter is sane)."""
        cov = self._state[0]["cov"]
        return float(np.trace(cov, axis1=-2, axis2=-1).sum()) if self.initialized else float("nan")


def _load_cached_step(f: AttitudeFilter) -> bool:
    """Load `f`'s step from numba's cache without numba's compiler contexts (jit.load_cached): True if
    the cache held it for this source tree (numba's entries are per path of the source files)."""
    return jit.load_cached(f.spec.run_batch, f._state, f._scratch, f._packed, *f._sample, *f._rows)


def warm_up(mode: str) -> None:
    """Compile the mode's per-sample step now (or load it from numba's cache), not on the first
    real sample: a node calls this before it subscribes. Seconds the first time on a machine."""
    f = AttitudeFilter(mode)
    # from the cache without numba's compiler contexts where it is there; else the first update
    # compiles (or loads) as every first call does
    _load_cached_step(f)
    f.update(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, STANDARD_GRAVITY))
    f.update(0.01, (0.0, 0.0, 0.0), (0.0, 0.0, STANDARD_GRAVITY))


# the child of warm_up_in_child: compiles the mode's step (numba writes its cache). On
# Linux it ends with its parent (PR_SET_PDEATHSIG): a node stopped while compiling leaves no compiler.
_COMPILE_CHILD = """
import ctypes, os, signal, sys
try:
    ctypes.CDLL(None).prctl(1, signal.SIGTERM)
except (AttributeError, OSError):
    pass
if os.getppid() != int(sys.argv[2]):
    sys.exit("the node that started this compile has exited")
from uav_attitude_est.core import api
api.warm_up(sys.argv[1])  # the compiling child of api.warm_up_in_child
"""


def warm_up_in_child(mode: str) -> str:
    """`warm_up(mode)`, its compilation (when numba's cache does not hold the step yet) done by a
    child process, so that this one only loads the cache. Says which happened.

    numba's LLVM keeps the memory it compiled with: a node that compiled its step at its first
    start after an install kept about 380 MB resident, against about 170 MB after a start that
    loaded the cache (BENCHMARKS.md, "Node start-up"). The child compiles and writes the cache,
    then exits; this process loads it as every later start does, the same machine code (core/jit.py).
    If the child fails (a cache folder it cannot write, say), this process compiles, as before.

    Whether the cache holds the step is asked of numba's cache itself (its index for this source
    tree), not of a marker per cache folder: numba keeps its entries per path of the source files,
    so a second tree of the same core (a colcon install space beside its source checkout, another
    workspace) shares the cache folder but not the entries, and must compile too."""
    compiled = getattr(modes.get(mode).run_batch, "signatures", None)  # None: NUMBA_DISABLE_JIT
    if compiled is None:
        how = "not compiled: NUMBA_DISABLE_JIT is set"
    elif compiled:
        how = "already in this process"
    elif _load_cached_step(AttitudeFilter(mode)):
        how = "loaded from numba's cache"
    else:
        argv = [sys.executable, "-c", _COMPILE_CHILD, mode, str(os.getpid())]
        child = subprocess.run(argv, capture_output=True, text=True)
        if child.returncode == 0:
            how = "compiled in a child process, loaded from numba's cache"
        else:
            last = (child.stderr.strip().splitlines() or ["no output"])[-1]
            how = f"compiled here: the compiling child process failed ({last})"
    warm_up(mode)
    return how


def make_filter(mode: str = "batista", params: CommonParams | None = None, **values: Any) -> AttitudeFilter:
    """A per-sample filter of `mode`, with `params` or with parameters given by name."""
    if params is not None and values:
        raise TypeError("give either params or parameter values, not both")
    return AttitudeFilter(mode, params if params is not None else modes.make_params(mode, **values))


def estimate(
    t: ArrayLike,
    gyro: ArrayLike,
    accel: ArrayLike,
    mode: str = "batista",
    initial: dict[str, Any] | None = None,
    smooth: bool = False,
    **params: Any,
) -> Estimate:
    """Roll, pitch, tilt quaternion and gyro bias of a whole recording, and each sample's status.

    t (N,) s, gyro (N, 3) rad/s, accel (N, 3) m/s^2 in the IMU's axes (`imu_frame`, FLU by
    default). `params` are the mode's parameters by name (the mode's record,
    `uav_attitude_est.core.modes`); the defaults are the package's (the ROS node's). Gives the same
    numbers as feeding the samples one by one to `make_filter(mode, **params).update`. `initial`:
    keyword arguments of `AttitudeFilter.initialize` (`roll`, `pitch`, `gyro_bias`) for the first
    sample taken; by default the state starts from its accelerometer. Returns a row for every
    sample (`Estimate`: refused samples repeat the previous estimate, `status` says what was done
    with each); raises only on wrong shapes or parameters, never on the data.
    `smooth=True`: offline, every estimate from the whole recording (the past and the future), the
    two-filter smoother of `core/smoother.py`; refused samples are then skipped, their rows repeat the
    last accepted sample's estimate (NaN before the first); `initial` is refused (ValueError): a known
    gyro bias is the `gyro_bias` parameter then, which starts both filters' bias estimates.
    """
    t, gyro, accel = _inputs(t, gyro, accel)
    f = make_filter(mode, **params)
    if smooth:
        if initial is not None:
            # one filter's start would not be the smoother's: the backward filter gives the first
            # samples' attitude from the data after them, and a known bias is a parameter of both
            raise ValueError(
                "initial= is for the causal filter, not with smooth=True: the smoother's first estimates come "
                "from the samples after them (the backward filter); give a known gyro bias as the gyro_bias "
                "parameter, which starts the bias estimate of both of its filters"
            )
        from uav_attitude_est.core import smoother  # offline only: its 16 compiled functions are not the node's

        status, out = smoother.smooth(t, gyro, accel, mode, f.params)
        roll_pitch = out["roll_pitch"]
        return Estimate(
            t=t,
            quaternion=out["quaternion"],
            roll=roll_pitch[:, 0],
            pitch=roll_pitch[:, 1],
            gyro_bias=out["gyro_bias"],
            tilt_covariance=out["tilt_covariance"],
            status=status.astype(np.int8),
            mode=mode,
            params=f.params,
        )
    if initial is None:
        return f.update_batch(t, gyro, accel)
    # the first sample taken starts from `initial`; the refused ones before it have no estimate (NaN)
    n = len(t)
    status = np.empty(n, np.int8)
    start = 0
    while start < n:
        status[start] = f.initialize(t[start], gyro[start], accel[start], **initial)
        if status[start] >= 0:
            break
        start += 1
    first = (f.quaternion, f.roll, f.pitch, f.gyro_bias, f.tilt_covariance)
    rest = f.update_batch(t[start + 1 :], gyro[start + 1 :], accel[start + 1 :])
    status[start + 1 :] = rest.status

    def rows(first_row: Any, later: np.ndarray) -> np.ndarray:
        out = np.full((n, *later.shape[1:]), np.nan)
        out[start : start + 1] = first_row  # nothing if no sample was taken
        out[start + 1 :] = later
        return out

    return Estimate(
        t=t,
        quaternion=rows(first[0], rest.quaternion),
        roll=rows(first[1], rest.roll),
        pitch=rows(first[2], rest.pitch),
        gyro_bias=rows(first[3], rest.gyro_bias),
        tilt_covariance=rows(first[4], rest.tilt_covariance),
        status=status,
        mode=mode,
        params=f.params,
    )
