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
the angle per axis), so a bias that one direction has learnt corrects the other's tilt. The biases
only rest measures (scalar's three, augmented's z) are outside the blocks: the backward filter
starts from the forward filter's last estimate of them, and the smoothed rows give the backward's.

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

from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.frames import FLU_FROM_FRD_MATRIX
from uav_attitude_est.core.jit import inline, njit, record
from uav_attitude_est.core.modes import augmented, batista, get, scalar
from uav_attitude_est.core.params import CommonParams


# Each mode's estimate as independent blocks for the fusion: x (rows, B, n), P (rows, B, n, n)
# (scalar: roll and pitch, B = 2, n = 1; augmented: angle and bias per axis, B = 2, n = 2; batista:
# gravity and the three biases, B = 1, n = 6). `_save_*` copies a state record's blocks into row k of
# those arrays, and the biases outside them (scalar's three, augmented's z) into row k of `rest`;
# `_load_*` row k into a record's fields that `read` uses (nothing else of it).
@inline
def _save_scalar(s, x, cov, rest, k):
    x[k, 0, 0], x[k, 1, 0] = s.roll_pitch[0], s.roll_pitch[1]
    cov[k, 0, 0, 0], cov[k, 1, 0, 0] = s.cov[0, 0], s.cov[1, 1]
    rest[k, 0], rest[k, 1], rest[k, 2] = s.bias[0], s.bias[1], s.bias[2]


@inline
def _load_scalar(x, cov, k, s):
    s.roll_pitch[0], s.roll_pitch[1] = x[k, 0, 0], x[k, 1, 0]
    s.cov[0, 0], s.cov[1, 1] = cov[k, 0, 0, 0], cov[k, 1, 0, 0]


@inline
def _save_augmented(s, x, cov, rest, k):
    rest[k, 0] = s.z_bias
    for axis in range(2):
        x[k, axis, 0], x[k, axis, 1] = s.roll_pitch[axis], s.bias[axis]
        for i in range(2):
            for j in range(2):
                cov[k, axis, i, j] = s.cov[axis, i, j]


@inline
def _load_augmented(x, cov, k, s):
    for axis in range(2):
        s.roll_pitch[axis], s.bias[axis] = x[k, axis, 0], x[k, axis, 1]
        for i in range(2):
            for j in range(2):
                s.cov[axis, i, j] = cov[k, axis, i, j]


@inline
def _save_batista(s, x, cov, rest, k):  # the biases are in the block: `rest` has no columns
    for i in range(3):
        x[k, 0, i], x[k, 0, 3 + i] = s.gravity[i], s.bias[i]
    for i in range(6):
        for j in range(6):
            cov[k, 0, i, j] = s.cov[i, j]


@inline
def _load_batista(x, cov, k, s):
    for i in range(3):
        s.gravity[i], s.bias[i] = x[k, 0, i], x[k, 0, 3 + i]
        for j in range(3):  # `read` uses the gravity block only
            s.cov[i, j] = cov[k, 0, i, j]


@inline
def _fuse(x_f, p_f, k, x_b, p_b, k_b, sign, roll, n, read_cov, x, cov, factor, work, vector):
    """The two-filter fusion (the module's K, x, P) of row k of the forward blocks with row k_b of the
    backward ones (whose components are multiplied by `sign` first: time reversal) into row 0 of x, cov:

        S = P_f + P_b = L L^T (Cholesky),  x = x_f + P_f S^-1 (x_b - x_f),
        P = P_f - P_f S^-1 P_f = P_f - Y^T Y,  Y = L^-1 P_f,

    of P only the leading `read_cov` rows and columns (what the mode's `read` uses; exactly symmetric).
    The diagonal of `factor` holds 1 / L_jj: one division per row, products in the substitutions.
    `factor`, `work`: (n, n) scratch, `vector`: (n,). `n` and `read_cov` are constants in every
    caller: inlined, the compiler specialises the loops for them (on batista's 6 x 6, before it had
    `_fuse_gravity_bias`: 0.18 us a fusion, 0.5 with n read from `sign`; a scratch benchmark).
    Used for scalar's and augmented's blocks; batista's has its own, faster form."""
    for block in range(x_f.shape[1]):
        pf, pb = p_f[k, block], p_b[k_b, block]
        for j in range(n):  # Cholesky factor of S, lower triangle
            value = pf[j, j] + pb[j, j]
            for m in range(j):
                value -= factor[j, m] * factor[j, m]
            factor[j, j] = 1.0 / math.sqrt(value)
            for i in range(j + 1, n):
                value = pf[i, j] + sign[i] * sign[j] * pb[i, j]
                for m in range(j):
                    value -= factor[i, m] * factor[j, m]
                factor[i, j] = value * factor[j, j]
        for i in range(n):  # L u = x_b - x_f (the roll difference wrapped)
            value = sign[i] * x_b[k_b, block, i] - x_f[k, block, i]
            if roll and block == 0 and i == 0:
                value = km.wrap_angle(value)
            for m in range(i):
                value -= factor[i, m] * vector[m]
            vector[i] = value * factor[i, i]
        for i in range(n - 1, -1, -1):  # L^T z = u, in place: z = S^-1 (x_b - x_f)
            value = vector[i]
            for m in range(i + 1, n):
                value -= factor[m, i] * vector[m]
            vector[i] = value * factor[i, i]
        for i in range(n):
            value = x_f[k, block, i]
            for j in range(n):
                value += pf[i, j] * vector[j]
            x[0, block, i] = value
        if roll and block == 0:
            x[0, 0, 0] = km.wrap_angle(x[0, 0, 0])
        for c in range(read_cov):  # Y = L^-1 P_f, its leading columns
            for i in range(n):
                value = pf[i, c]
                for m in range(i):
                    value -= factor[i, m] * work[m, c]
                work[i, c] = value * factor[i, i]
        for i in range(read_cov):
            for j in range(i, read_cov):
                value = pf[i, j]
                for m in range(n):
                    value -= work[m, i] * work[m, j]
                cov[0, block, i, j] = value
                cov[0, block, j, i] = value


@inline
def _inverse_3x3_symmetric(m, offset, inverse):
    """inverse = the inverse of the symmetric 3 x 3 block m[offset:offset + 3, offset:offset + 3] (upper
    triangle read), by its adjugate: one division."""
    a, b, c = m[offset, offset], m[offset, offset + 1], m[offset, offset + 2]
    d, e, f = m[offset + 1, offset + 1], m[offset + 1, offset + 2], m[offset + 2, offset + 2]
    c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
    c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
    r = 1.0 / (a * c00 + b * c01 + c * c02)
    inverse[0, 0], inverse[1, 1], inverse[2, 2] = c00 * r, c11 * r, c22 * r
    inverse[0, 1] = inverse[1, 0] = c01 * r
    inverse[0, 2] = inverse[2, 0] = c02 * r
    inverse[1, 2] = inverse[2, 1] = c12 * r


@inline
def _fuse_gravity_bias(x_f, p_f, k, x_b, p_b, k_b, x, cov, total, gain, inverses):
    """`_fuse` for batista's one 6-component block, (gravity, bias), by 3 x 3 blocks: with
    S = P_f + P_b = [[A, B], [B^T, C]] (the backward bias negated: B's sign flips),
    G = A^-1 B and the Schur complement T = C - B^T G,

        S^-1 [u; v] = [A^-1 u - G z; z],  z = T^-1 (v - G^T u),

    applied to d = x_b - x_f and to P_f's gravity columns: x = x_f + P_f S^-1 d and, of P, the
    gravity block P_f,gg - P_f[:, :3]^T S^-1 P_f[:, :3] (what `read` uses). Two divisions (the
    adjugates of A and T), no square root: the products are independent, where the Cholesky
    factor's rows wait for each other (0.085 against 0.13 us a fusion in a scratch benchmark).
    Row k_b of x_b, p_b: the backward filter's block (gravity, bias) and its covariance; `total`: (6, 6),
    `gain`: (3, 3), `inverses`: (2, 3, 3) scratch; x (1, 1, 6), cov (1, 1, 6, 6)."""
    pf, pb = p_f[k, 0], p_b[k_b, 0]
    a_inverse, t_inverse = inverses[0], inverses[1]
    for i in range(6):
        for j in range(i, 6):
            total[i, j] = pf[i, j] + pb[i, j] if (i < 3) == (j < 3) else pf[i, j] - pb[i, j]
    _inverse_3x3_symmetric(total, 0, a_inverse)
    for i in range(3):  # G = A^-1 B
        for j in range(3):
            gain[i, j] = (
                a_inverse[i, 0] * total[0, 3 + j]
                + a_inverse[i, 1] * total[1, 3 + j]
                + a_inverse[i, 2] * total[2, 3 + j]
            )
    for i in range(3):  # T = C - B^T G, in place of C (upper triangle)
        for j in range(i, 3):
            total[3 + i, 3 + j] -= (
                total[0, 3 + i] * gain[0, j] + total[1, 3 + i] * gain[1, j] + total[2, 3 + i] * gain[2, j]
            )
    _inverse_3x3_symmetric(total, 3, t_inverse)
    # S^-1 of four columns, in place in total[:, 0:4] (A, B no longer needed): P_f's gravity columns, d
    for c in range(4):
        for i in range(6):
            if c < 3:
                total[i, c] = pf[i, c]
            else:
                total[i, 3] = (x_b[k_b, 0, i] if i < 3 else -x_b[k_b, 0, i]) - x_f[k, 0, i]
    for c in range(4):
        u0, u1, u2 = total[0, c], total[1, c], total[2, c]
        v0 = total[3, c] - (gain[0, 0] * u0 + gain[1, 0] * u1 + gain[2, 0] * u2)
        v1 = total[4, c] - (gain[0, 1] * u0 + gain[1, 1] * u1 + gain[2, 1] * u2)
        v2 = total[5, c] - (gain[0, 2] * u0 + gain[1, 2] * u1 + gain[2, 2] * u2)
        z0 = t_inverse[0, 0] * v0 + t_inverse[0, 1] * v1 + t_inverse[0, 2] * v2
        z1 = t_inverse[1, 0] * v0 + t_inverse[1, 1] * v1 + t_inverse[1, 2] * v2
        z2 = t_inverse[2, 0] * v0 + t_inverse[2, 1] * v1 + t_inverse[2, 2] * v2
        for i in range(3):
            total[i, c] = (
                a_inverse[i, 0] * u0
                + a_inverse[i, 1] * u1
                + a_inverse[i, 2] * u2
                - (gain[i, 0] * z0 + gain[i, 1] * z1 + gain[i, 2] * z2)
            )
        total[3, c], total[4, c], total[5, c] = z0, z1, z2
    for i in range(6):
        value = x_f[k, 0, i]
        for j in range(6):
            value += pf[i, j] * total[j, 3]
        x[0, 0, i] = value
    for i in range(3):
        for j in range(i, 3):
            value = pf[i, j]
            for m in range(6):
                value -= pf[m, i] * total[m, j]
            cov[0, 0, i, j] = value
            cov[0, 0, j, i] = value


# One filter loop per mode, run in both directions, and one fusion loop: the step is compiled once for
# the smoother, not once more inside a backward loop with the fusion (the three modes' smoothers took
# 77 s of CPU to compile that way, 38 s this way, on an empty cache; issue 9). Each calls that mode's
# compiled functions by name: numba does not cache a loop that takes the step as an argument, nor one
# made by a closure (kinematics.py says the same of run_batch), and recompiling in every process would
# cost seconds. The samples go to `step` as tuples, not row views (a view's reference count costs more
# than the step's inputs: BENCHMARKS.md, Speed).
@njit
def _filter_scalar(state, scratch, p, t, gyro, accel, x, cov, rest, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = scalar.step(
            s, w, q, t[k], (gyro[k, 0], gyro[k, 1], gyro[k, 2]), (accel[k, 0], accel[k, 1], accel[k, 2])
        )
        _save_scalar(s, x, cov, rest, k)


@njit
def _filter_augmented(state, scratch, p, t, gyro, accel, x, cov, rest, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = augmented.step(
            s, w, q, t[k], (gyro[k, 0], gyro[k, 1], gyro[k, 2]), (accel[k, 0], accel[k, 1], accel[k, 2])
        )
        _save_augmented(s, x, cov, rest, k)


@njit
def _filter_batista(state, scratch, p, t, gyro, accel, x, cov, rest, status):
    s, w, q = state[0], scratch[0], p[0]
    for k in range(t.shape[0]):
        status[k] = batista.step(
            s, w, q, t[k], (gyro[k, 0], gyro[k, 1], gyro[k, 2]), (accel[k, 0], accel[k, 1], accel[k, 2])
        )
        _save_batista(s, x, cov, rest, k)


@inline
def _combine(started, x_f, p_f, k, x_b, p_b, k_b, sign, roll, n, read_cov, x, cov, factor, work, vector):
    """Row 0 of (x, cov): the fusion (`_fuse`) of forward row k with backward row k_b, or forward row k
    if the backward filter has not `started`."""
    if started:
        _fuse(x_f, p_f, k, x_b, p_b, k_b, sign, roll, n, read_cov, x, cov, factor, work, vector)
    else:
        x[0], cov[0] = x_f[k], p_f[k]


# The fusion loops: the backward filter is `_filter_*` run over the reversed stream of the accepted
# samples (`reversed_stream`), chunk by chunk; for a chunk, `ks` are the forward rows of its reversed
# samples, x_b, p_b, rest_b, status_b the backward filter's blocks, biases and status after each of
# them. After each, the fusion of the two filters' blocks (the forward ones alone until the backward
# filter has `started`: a sample it took) goes into `fused`, a record of the mode's state that `read`
# turns into row k of the outputs. `p_read`: the forward filter's parameters, for `read` (scalar's bias
# output is the parameter's). Returns whether the backward filter has started, for the next chunk.
@njit
def _fuse_scalar(ks, x_f, p_f, x_b, p_b, rest_b, status_b, started, sign, fused, p_read, out_rp, out_q, out_b, out_cov):
    f, q_read = fused[0], p_read[0]
    x, cov = np.empty_like(x_f[:1]), np.zeros_like(p_f[:1])
    factor, work, vector = np.empty((sign.shape[0], sign.shape[0])), np.empty_like(p_f[0, 0]), np.empty(sign.shape[0])
    for j in range(ks.shape[0]):
        k = ks[j]
        started = started or status_b[j] >= 0
        _combine(started, x_f, p_f, k, x_b, p_b, j, sign, True, 1, 1, x, cov, factor, work, vector)
        _load_scalar(x, cov, 0, f)
        for i in range(3):  # the bias, outside the blocks (measured at rest only): the backward filter's
            f.bias[i] = -rest_b[j, i] if started else q_read.gyro_bias[i]
        scalar.read(f, q_read, out_rp[k], out_q[k], out_b[k], out_cov[k])
    return started


@njit
def _fuse_augmented(
    ks, x_f, p_f, x_b, p_b, rest_b, status_b, started, sign, fused, p_read, out_rp, out_q, out_b, out_cov
):
    f, q_read = fused[0], p_read[0]
    x, cov = np.empty_like(x_f[:1]), np.zeros_like(p_f[:1])
    factor, work, vector = np.empty((sign.shape[0], sign.shape[0])), np.empty_like(p_f[0, 0]), np.empty(sign.shape[0])
    for j in range(ks.shape[0]):
        k = ks[j]
        started = started or status_b[j] >= 0
        _combine(started, x_f, p_f, k, x_b, p_b, j, sign, True, 2, 1, x, cov, factor, work, vector)
        _load_augmented(x, cov, 0, f)
        # the z bias, outside the blocks (measured at rest only): the backward filter's, un-negated
        f.z_bias = -rest_b[j, 0] if started else q_read.gyro_bias[2]
        augmented.read(f, q_read, out_rp[k], out_q[k], out_b[k], out_cov[k])
    return started


@njit
def _fuse_batista(
    ks, x_f, p_f, x_b, p_b, rest_b, status_b, started, sign, fused, p_read, out_rp, out_q, out_b, out_cov
):
    f, q_read = fused[0], p_read[0]
    x, cov = np.empty_like(x_f[:1]), np.zeros_like(p_f[:1])
    total, gain, inverses = np.empty((6, 6)), np.empty((3, 3)), np.empty((2, 3, 3))
    for j in range(ks.shape[0]):
        k = ks[j]
        started = started or status_b[j] >= 0
        if started:
            _fuse_gravity_bias(x_f, p_f, k, x_b, p_b, j, x, cov, total, gain, inverses)
        else:
            x[0], cov[0] = x_f[k], p_f[k]
        _load_batista(x, cov, 0, f)
        batista.read(f, q_read, out_rp[k], out_q[k], out_b[k], out_cov[k])
    return started


@dataclass(frozen=True)
class _Mode:
    """How the smoother sees one mode's state."""

    filter: Callable[..., None]  # compiled: every sample's step, its status, blocks and rest biases
    fuse: Callable[..., bool]  # compiled: the fusion of the forward and backward blocks, the outputs
    blocks: tuple[int, int]  # B blocks of n components
    rest: int  # the biases outside the blocks (measured at rest only)
    reversed_sign: tuple[float, ...]  # each block component under time reversal (-1: a gyro bias)


_MODES = {
    "scalar": _Mode(_filter_scalar, _fuse_scalar, (2, 1), 3, (1.0,)),
    "augmented": _Mode(_filter_augmented, _fuse_augmented, (2, 2), 1, (1.0, -1.0)),
    "batista": _Mode(_filter_batista, _fuse_batista, (1, 6), 0, (1.0,) * 3 + (-1.0,) * 3),
}
SMOOTHED_MODES = tuple(_MODES)
# The backward filter runs and is fused by chunks of this many samples: its blocks need not be kept
# for the whole recording (batista's: 42 doubles a sample) for a few calls more per chunk.
CHUNK = 4096


def reversed_stream(
    t: np.ndarray, gyro: np.ndarray, accel: np.ndarray, gyro_interval: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The recording in reversed time: stamps -t, negated gyro ('ending': the next sample's), same
    accelerometer. What the backward filter runs over (`smooth` makes it chunk by chunk)."""
    gyro_reversed = -gyro[::-1]
    if gyro_interval == "ending" and len(t) > 1:
        # reversed sample j is forward sample N-1-j; it covers the forward interval ending at sample N-j
        gyro_reversed = np.concatenate([gyro_reversed[:1], gyro_reversed[:-1]])
    return (np.ascontiguousarray(-t[::-1]), np.ascontiguousarray(gyro_reversed), np.ascontiguousarray(accel[::-1]))


def _rest_biases_from_the_forward(params, backward_params, forward_state, axes):
    """The biases only rest measures (scalar's three, augmented's z) are not in the fused blocks: the
    backward filter starts from the forward filter's last estimate of them (negated, in the IMU's
    axes) and its variance, so that the rests of the whole recording reach every smoothed sample."""
    sign = np.diag(FLU_FROM_FRD_MATRIX) if params.imu_frame == "frd" else np.ones(3)  # FLU = sign * IMU
    if axes == "z":
        flu, variance = np.array([0.0, 0.0, forward_state["z_bias"]]), float(forward_state["z_bias_variance"])
    else:
        flu, variance = np.asarray(forward_state["bias"], float), float(np.max(forward_state["bias_variance"]))
    bias = list(backward_params.gyro_bias)
    for i in range(3) if axes == "xyz" else (2,):
        bias[i] = -sign[i] * float(flu[i])
    return dataclasses.replace(backward_params, gyro_bias=tuple(bias), initial_rest_bias_variance=variance)


def _backward(view, spec, backward_params, params, t, gyro, accel, accepted, x_f, p_f, outputs) -> None:
    """The backward filter over the reversed stream of the `accepted` samples and its fusion with the
    forward blocks x_f, p_f into `outputs`, by chunks of CHUNK reversed samples (the filter's state
    carries over from one to the next). Reversed sample j is accepted sample m - 1 - j; with 'ending'
    it carries the gyro of accepted sample m - j, so a chunk's stream is made from its samples and the
    one after them (forward), whose own reversed sample belongs to the chunk before."""
    state, scratch, fused = record(spec.state_dtype), record(spec.scratch_dtype), record(spec.state_dtype)
    packed, packed_read, sign = spec.pack(backward_params), spec.pack(params), np.asarray(view.reversed_sign)
    size = min(CHUNK, len(accepted))
    x_b, p_b = np.empty((size, *view.blocks)), np.empty((size, *view.blocks, view.blocks[1]))
    rest_b, status_b = np.empty((size, view.rest)), np.empty(size, np.int8)
    m, started = len(accepted), False
    for j0 in range(0, m, CHUNK):
        j1 = min(j0 + CHUNK, m)
        rows = accepted[m - j1 : min(m - j0 + 1, m)]  # forward order, the next sample's included if any
        stream = reversed_stream(t[rows], gyro[rows], accel[rows], params.gyro_interval)
        if j0 > 0:  # the next sample's own reversed sample: the chunk before's
            stream = tuple(np.ascontiguousarray(a[1:]) for a in stream)
        c = j1 - j0
        view.filter(state, scratch, packed, *stream, x_b[:c], p_b[:c], rest_b[:c], status_b[:c])
        ks = np.ascontiguousarray(accepted[m - j1 : m - j0][::-1])
        started = view.fuse(
            ks, x_f, p_f, x_b, p_b, rest_b, status_b, started, sign, fused, packed_read, *outputs.values()
        )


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
    x_f, p_f = np.empty((n, *view.blocks)), np.empty((n, *view.blocks, view.blocks[1]))  # after each sample
    status = np.empty(n, np.int8)
    state, scratch = record(spec.state_dtype), record(spec.scratch_dtype)
    view.filter(state, scratch, spec.pack(params), t, gyro, accel, x_f, p_f, np.empty((n, view.rest)), status)
    outputs = {
        "roll_pitch": np.empty((n, 2)),
        "quaternion": np.empty((n, 4)),
        "gyro_bias": np.empty((n, 3)),
        "tilt_covariance": np.empty((n, 2, 2)),
    }
    accepted = np.flatnonzero(status >= 0)
    if len(accepted):
        backward_params = dataclasses.replace(params, gyro_bias=tuple(-np.asarray(params.gyro_bias, dtype=float)))
        if mode in ("scalar", "augmented"):
            axes = "xyz" if mode == "scalar" else "z"
            backward_params = _rest_biases_from_the_forward(params, backward_params, state[0], axes)
        _backward(view, spec, backward_params, params, t, gyro, accel, accepted, x_f, p_f, outputs)
    if len(accepted) < n:
        # each refused sample's row: the last accepted sample's at or before it (NaN before the first)
        last = np.searchsorted(accepted, np.arange(n), side="right") - 1
        for value in outputs.values():
            value[last >= 0] = value[accepted[last[last >= 0]]]
            value[last < 0] = np.nan
    return status, outputs
