"""Offline smoothing of a whole recording: the two-filter smoother, for every built-in mode.

A forward filter runs over the recording exactly as `estimate()` runs it, a second filter of the same
mode and parameters runs over the time-reversed recording, and at every sample the two estimates of
the state are fused by their covariances (Fraser and Potter, "The optimum linear smoother as a
combination of two optimum linear filters", IEEE Trans. Automatic Control 14(4), 1969; Gelb,
Applied Optimal Estimation, 1974, sec. 5.2):

    K = P_f (P_f + P_b)^-1,   x = x_f + K (x_b - x_f),   P = (I - K) P_f.

x_f, P_f: the forward filter's state after sample k (samples 0..k); x_b, P_b: the backward filter's
after sample k (samples k..N-1). The fusion works on the mode's whole state (batista: body-axes
gravity and the three gyro biases, one 6x6 covariance; augmented: angle and bias per axis; scalar:
the angle per axis), so a bias that one direction has learnt corrects the other's tilt.

Time reversal. With tau = -t the kinematics dx/dt = -S(w - b) x (seed eq. 26; the angle
kinematics of scalar and augmented likewise) become dx/dtau = -S(w' - b') x with w' = -w and
b' = -b: the backward filter is fed the negated gyro, starts from the negated `gyro_bias`
parameter, and its bias estimate is negated before the fusion. Which interval a gyro sample covers
(`gyro_interval`, kinematics.py): with 'ending' sample k is the mean rate over (t_{k-1}, t_k]; in
reversed time the sample at -t_k ends the interval (-t_{k+1}, -t_k], the forward interval
(t_k, t_{k+1}], whose mean rate is sample k+1's: the reversed stream carries the next sample's gyro.
'trapezoid' averages the two ends of the interval and is its own reverse. The accelerometer is the
same in both directions (and the low-pass, `accel_lowpass_time`, runs backward in the backward filter:
together a zero-phase average of the linear accelerations).

What is approximate (all small): the measurement at sample k is in both estimates (counted twice: one
sample's weight among the hundreds each filter averages); the backward filter starts from the mode's
P(0), not from an infinite covariance; with the accelerometer low-pass the measurement noise is not
white, as in the forward filter itself.

Samples the forward filter refuses (non-finite, stamp not after the previous one) change no state;
both filters run over the accepted samples, and a refused sample's row repeats the smoothed estimate
of the last accepted one before it (NaN before the first).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.jit import njit
from uav_attitude_est.core.modes import augmented, batista, get, scalar
from uav_attitude_est.core.params import CommonParams


# One record loop and one read loop per mode, each calling that mode's compiled step / read by name:
# numba does not cache a loop that takes the step as an argument (kinematics.py says the same of
# run_batch), and recompiling it in every process would cost seconds.
@njit
def _record_scalar(state, scratch, p, t, gyro, accel, states, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = scalar.step(s, w, q, t[k], gyro[k], accel[k])
        states[k] = s


@njit
def _record_augmented(state, scratch, p, t, gyro, accel, states, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = augmented.step(s, w, q, t[k], gyro[k], accel[k])
        states[k] = s


@njit
def _record_batista(state, scratch, p, t, gyro, accel, states, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = batista.step(s, w, q, t[k], gyro[k], accel[k])
        states[k] = s


@njit
def _read_scalar(states, p, roll_pitch, quaternion, bias, cov):
    for k in range(states.shape[0]):
        scalar.read(states[k], p[0], roll_pitch[k], quaternion[k], bias[k], cov[k])


@njit
def _read_augmented(states, p, roll_pitch, quaternion, bias, cov):
    for k in range(states.shape[0]):
        augmented.read(states[k], p[0], roll_pitch[k], quaternion[k], bias[k], cov[k])


@njit
def _read_batista(states, p, roll_pitch, quaternion, bias, cov):
    for k in range(states.shape[0]):
        batista.read(states[k], p[0], roll_pitch[k], quaternion[k], bias[k], cov[k])


# A mode's state as independent blocks for the fusion: x (N, blocks, n), P (N, blocks, n, n).
Blocks = tuple[NDArray[np.float64], NDArray[np.float64]]


def _scalar_blocks(states: np.ndarray) -> Blocks:
    cov = states["cov"]
    return states["roll_pitch"][:, :, None], np.stack([cov[:, 0, 0], cov[:, 1, 1]], axis=1)[:, :, None, None]


def _scalar_store(states: np.ndarray, x: np.ndarray, cov: np.ndarray) -> None:
    states["roll_pitch"] = x[:, :, 0]
    states["cov"][:, 0, 0], states["cov"][:, 1, 1] = cov[:, 0, 0, 0], cov[:, 1, 0, 0]


def _augmented_blocks(states: np.ndarray) -> Blocks:
    return np.stack([states["roll_pitch"], states["bias"]], axis=2), states["cov"]


def _augmented_store(states: np.ndarray, x: np.ndarray, cov: np.ndarray) -> None:
    states["roll_pitch"], states["bias"], states["cov"] = x[:, :, 0], x[:, :, 1], cov


def _batista_blocks(states: np.ndarray) -> Blocks:
    return np.concatenate([states["gravity"], states["bias"]], axis=1)[:, None], states["cov"][:, None]


def _batista_store(states: np.ndarray, x: np.ndarray, cov: np.ndarray) -> None:
    states["gravity"], states["bias"], states["cov"] = x[:, 0, :3], x[:, 0, 3:], cov[:, 0]


@dataclass(frozen=True)
class _Mode:
    """How the smoother sees one mode's state."""

    record: Callable[..., None]  # compiled: every sample's step, its state record and status
    read: Callable[..., None]  # compiled: outputs of every state record
    blocks: Callable[[np.ndarray], Blocks]
    store: Callable[[np.ndarray, np.ndarray, np.ndarray], None]  # fused (x, P) into the state records
    reversed_sign: tuple[float, ...]  # each block component under time reversal (-1: a gyro bias)
    roll: bool  # component 0 of block 0 is the roll angle (wrapped to [-pi, pi))


_MODES = {
    "scalar": _Mode(_record_scalar, _read_scalar, _scalar_blocks, _scalar_store, (1.0,), True),
    "augmented": _Mode(_record_augmented, _read_augmented, _augmented_blocks, _augmented_store, (1.0, -1.0), True),
    "batista": _Mode(_record_batista, _read_batista, _batista_blocks, _batista_store, (1.0,) * 3 + (-1.0,) * 3, False),
}
SMOOTHED_MODES = tuple(_MODES)


def reversed_stream(
    t: np.ndarray, gyro: np.ndarray, accel: np.ndarray, gyro_interval: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The recording in reversed time: stamps -t, negated gyro ('ending': the next sample's), same accelerometer."""
    gyro_reversed = -gyro[::-1]
    if gyro_interval == "ending" and len(t) > 1:
        # reversed sample j is forward sample N-1-j; it covers the forward interval ending at sample N-j
        gyro_reversed = np.concatenate([gyro_reversed[:1], gyro_reversed[:-1]])
    return (np.ascontiguousarray(-t[::-1]), np.ascontiguousarray(gyro_reversed), np.ascontiguousarray(accel[::-1]))


def _run(mode: _Mode, spec, params: CommonParams, t, gyro, accel) -> tuple[np.ndarray, np.ndarray]:
    """Every sample's state record after it, and its step status."""
    state, scratch = np.zeros(1, spec.state_dtype), np.zeros(1, spec.scratch_dtype)
    states, status = np.zeros(len(t), spec.state_dtype), np.zeros(len(t), np.int64)
    mode.record(state, scratch, spec.pack(params), t, gyro, accel, states, status)
    return states, status


@njit
def _fuse_blocks(x_f, p_f, x_b, p_b, sign, roll, x, cov, total, factor):
    """The two-filter fusion of every block (x (N, B, n), P (N, B, n, n)) into x, cov; the backward
    block's components multiplied by `sign` first. Per block: S = P_f + P_b by Cholesky, S = L L^T,
    K^T = S^-1 P_f, x = x_f + K (x_b - x_f), P = P_f - K P_f, then exactly symmetric. `total`,
    `factor`: (n, n) scratch."""
    n = sign.shape[0]
    for k in range(x_f.shape[0]):
        for block in range(x_f.shape[1]):
            pf, pb = p_f[k, block], p_b[k, block]
            for i in range(n):
                for j in range(n):
                    total[i, j] = pf[i, j] + sign[i] * sign[j] * pb[i, j]
            for j in range(n):  # Cholesky factor, lower triangle
                value = total[j, j]
                for m in range(j):
                    value -= factor[j, m] * factor[j, m]
                factor[j, j] = math.sqrt(value)
                for i in range(j + 1, n):
                    value = total[i, j]
                    for m in range(j):
                        value -= factor[i, m] * factor[j, m]
                    factor[i, j] = value / factor[j, j]
            # K^T = S^-1 P_f, column by column of P_f, into `total` (no longer needed)
            for c in range(n):
                for i in range(n):  # forward substitution, L z = P_f[:, c]
                    value = pf[i, c]
                    for m in range(i):
                        value -= factor[i, m] * total[m, c]
                    total[i, c] = value / factor[i, i]
                for i in range(n - 1, -1, -1):  # back substitution, L^T K^T[:, c] = z
                    value = total[i, c]
                    for m in range(i + 1, n):
                        value -= factor[m, i] * total[m, c]
                    total[i, c] = value / factor[i, i]
            for i in range(n):  # K[i, j] = total[j, i]
                difference = sign[i] * x_b[k, block, i] - x_f[k, block, i]
                if roll and block == 0 and i == 0:
                    difference = (difference + math.pi) % (2.0 * math.pi) - math.pi
                factor[0, i] = difference
            for i in range(n):
                value = x_f[k, block, i]
                for j in range(n):
                    value += total[j, i] * factor[0, j]
                x[k, block, i] = value
            if roll and block == 0:
                x[k, 0, 0] = (x[k, 0, 0] + math.pi) % (2.0 * math.pi) - math.pi
            for i in range(n):
                for j in range(i, n):
                    value = pf[i, j]
                    for m in range(n):
                        value -= total[m, i] * pf[m, j]
                    cov[k, block, i, j] = value
            for i in range(n):
                for j in range(i):
                    cov[k, block, i, j] = cov[k, block, j, i]


def _fuse(mode: _Mode, forward: np.ndarray, backward: np.ndarray) -> np.ndarray:
    """The two-filter fusion of the forward and (time-aligned) backward state records."""
    x_f, p_f = mode.blocks(forward)
    x_b, p_b = mode.blocks(backward)
    x, cov = np.empty_like(x_f), np.empty_like(p_f)
    n = x_f.shape[-1]
    sign = np.asarray(mode.reversed_sign)
    _fuse_blocks(x_f, p_f, x_b, p_b, sign, mode.roll, x, cov, np.empty((n, n)), np.empty((n, n)))
    fused = forward.copy()
    mode.store(fused, x, cov)
    return fused


def smooth(
    t: np.ndarray, gyro: np.ndarray, accel: np.ndarray, mode: str, params: CommonParams
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Smoothed estimates of a recording (t (N,), gyro and accel (N, 3), contiguous float arrays).

    Returns the forward filter's status per sample (kinematics codes) and the outputs by name:
    `roll_pitch` (N, 2), `quaternion` (N, 4), `gyro_bias` (N, 3), `tilt_covariance` (N, 2, 2), in the
    IMU's convention as `estimate()` gives them.
    """
    spec = get(mode)
    if mode not in _MODES:
        raise ValueError(f"smoothing is available for modes {', '.join(map(repr, SMOOTHED_MODES))}, not {mode!r}")
    view = _MODES[mode]
    n = len(t)
    forward, status = _run(view, spec, params, t, gyro, accel)
    accepted = np.flatnonzero(status >= 0)
    fused = forward
    if len(accepted):
        backward_params = dataclasses.replace(params, gyro_bias=tuple(-np.asarray(params.gyro_bias, dtype=float)))
        reversed_inputs = reversed_stream(t[accepted], gyro[accepted], accel[accepted], params.gyro_interval)
        backward, _ = _run(view, spec, backward_params, *reversed_inputs)
        fused = _fuse(view, forward[accepted], backward[::-1])
        # where the backward filter has not started yet (the recording's last samples have no
        # plausible accelerometer to start from: NO_START), the forward estimate alone
        unstarted = ~backward[::-1]["initialized"]
        fused[unstarted] = forward[accepted][unstarted]
    outputs = {
        "roll_pitch": np.full((n, 2), np.nan),
        "quaternion": np.full((n, 4), np.nan),
        "gyro_bias": np.full((n, 3), np.nan),
        "tilt_covariance": np.full((n, 2, 2), np.nan),
    }
    if len(accepted):
        smoothed = {name: np.empty((len(accepted), *value.shape[1:])) for name, value in outputs.items()}
        view.read(fused, spec.pack(params), *smoothed.values())
        # each row: the last accepted sample's at or before it
        last = np.searchsorted(accepted, np.arange(n), side="right") - 1
        rows = last >= 0
        for name, value in outputs.items():
            value[rows] = smoothed[name][last[rows]]
    return status, outputs
