"""Attitude errors of estimates against a reference orientation: alignment, offsets, metrics.

- Alignment by header stamp: each estimate sample is paired with the reference sample of nearest
  stamp, kept if the stamps differ by at most `tolerance` s (default 1 ms; estimates written at the
  IMU stamps, as `replay` and the node do, match the reference stamps exactly). Reference samples that
  are missing (not finite) or outside the bag's movement intervals (BROAD's mask) are not scored.
  A reference at its own stamps (a simulator's ground truth at 125 Hz beside a 250 Hz IMU, EuRoC's) is
  paired instead with the estimate interpolated at its stamps (`pair_by_interpolation`: slerp between
  the two estimates around it, when they are at most `max_gap` s apart).
- Errors: roll and pitch differences (wrapped to +-pi) in the convention of the IMU frame, and the
  inclination error of BROAD (`core.rotations.inclination_error`), heading-free.
- Constant offset (seed section 2.1.6: the vehicle's and the inclinometer's calibrations differ by a
  constant): the constant rotation C of the IMU frame that best maps the reference "up" direction onto
  the estimated one, `u_est ~ C u_ref` with `u = R^T e_z` (least squares, Kabsch/Wahba via SVD, with a
  weak pull towards identity for rotations the data do not observe, e.g. when the vehicle stays level).
  The estimate is corrected to `q_est * C`, i.e. `u_est' = C^T u_est`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation, Slerp

from uav_attitude_est.core.frames import FLU_FROM_FRD
from uav_attitude_est.core.rotations import (
    inclination_error,
    quaternion_conjugate,
    quaternion_multiply,
    roll_pitch_from_quaternion,
    rotate_to_imu,
)

DEFAULT_TOLERANCE = 1e-3  # s
DEFAULT_MAX_GAP = 0.05  # s: the longest estimate interval slerped across


@dataclass(frozen=True)
class Pairs:
    """Estimate and reference samples paired by stamp: `t` (M,) s of the estimate, `q_est`, `q_ref` (M, 4)."""

    t: NDArray[np.float64]
    q_est: NDArray[np.float64]
    q_ref: NDArray[np.float64]


@dataclass(frozen=True)
class AttitudeErrors:
    """Error statistics of one estimate topic, in degrees."""

    topic: str
    samples: int
    roll_rmse: float
    roll_max: float
    pitch_rmse: float
    pitch_max: float
    inclination_rmse: float
    inclination_max: float
    inclination_mean: float
    offset_roll: float | None = None  # the removed constant tilt offset (roll, pitch of O), if any
    offset_pitch: float | None = None
    offset_angle: float | None = None  # its whole rotation angle

    def as_dict(self) -> dict:
        return asdict(self)


def _scored_reference(
    t_ref: NDArray[np.float64], q_ref: NDArray[np.float64], score_mask: NDArray[np.bool_] | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """The reference as float arrays and which of its samples count: finite and inside `score_mask`."""
    t_ref = np.asarray(t_ref, dtype=float)
    q_ref = np.asarray(q_ref, dtype=float)
    keep = np.all(np.isfinite(q_ref), axis=1)
    if score_mask is not None:
        keep &= np.asarray(score_mask, dtype=bool)
    return t_ref, q_ref, keep


def pair_by_stamp(
    t_est: NDArray[np.float64],
    q_est: NDArray[np.float64],
    t_ref: NDArray[np.float64],
    q_ref: NDArray[np.float64],
    tolerance: float = DEFAULT_TOLERANCE,
    score_mask: NDArray[np.bool_] | None = None,
) -> Pairs:
    """Pair each estimate with the nearest reference stamp within `tolerance`; drop non-finite references
    and references where `score_mask` (aligned with `t_ref`) is False."""
    t_ref, q_ref, keep_ref = _scored_reference(t_ref, q_ref, score_mask)
    t_ref, q_ref = t_ref[keep_ref], q_ref[keep_ref]
    t_est = np.asarray(t_est, dtype=float)
    q_est = np.asarray(q_est, dtype=float)
    if len(t_ref) == 0 or len(t_est) == 0:
        return Pairs(np.empty(0), np.empty((0, 4)), np.empty((0, 4)))
    order = np.argsort(t_ref, kind="stable")
    t_ref, q_ref = t_ref[order], q_ref[order]
    right = np.clip(np.searchsorted(t_ref, t_est), 0, len(t_ref) - 1)
    left = np.clip(right - 1, 0, len(t_ref) - 1)
    nearest = np.where(np.abs(t_ref[left] - t_est) <= np.abs(t_ref[right] - t_est), left, right)
    ok = (np.abs(t_ref[nearest] - t_est) <= tolerance) & np.all(np.isfinite(q_est), axis=1)
    return Pairs(t_est[ok], q_est[ok], q_ref[nearest[ok]])


def pair_by_interpolation(
    t_est: NDArray[np.float64],
    q_est: NDArray[np.float64],
    t_ref: NDArray[np.float64],
    q_ref: NDArray[np.float64],
    max_gap: float = DEFAULT_MAX_GAP,
    score_mask: NDArray[np.bool_] | None = None,
) -> Pairs:
    """Pair each scored reference sample with the estimate slerped at its stamp (module docstring);
    `Pairs.t` are then the reference stamps."""
    t_ref, q_ref, keep_ref = _scored_reference(t_ref, q_ref, score_mask)
    t_est = np.asarray(t_est, dtype=float)
    q_est = np.asarray(q_est, dtype=float)
    ok_est = np.all(np.isfinite(q_est), axis=1)
    t_est, q_est = t_est[ok_est], q_est[ok_est]
    if len(t_est) < 2:
        return Pairs(np.empty(0), np.empty((0, 4)), np.empty((0, 4)))
    right = np.clip(np.searchsorted(t_est, t_ref), 1, len(t_est) - 1)
    inside = (t_ref >= t_est[0]) & (t_ref <= t_est[-1]) & (t_est[right] - t_est[right - 1] <= max_gap)
    keep = keep_ref & inside
    q_at = Slerp(t_est, Rotation.from_quat(q_est))(t_ref[keep]).as_quat()
    return Pairs(t_ref[keep], q_at, q_ref[keep])


def pair_estimate(
    t_est: NDArray[np.float64],
    q_est: NDArray[np.float64],
    t_ref: NDArray[np.float64],
    q_ref: NDArray[np.float64],
    interpolate: bool,
    score_mask: NDArray[np.bool_] | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    max_gap: float = DEFAULT_MAX_GAP,
) -> Pairs:
    """`pair_by_interpolation` if `interpolate` (a reference at its own stamps), else `pair_by_stamp`."""
    if interpolate:
        return pair_by_interpolation(t_est, q_est, t_ref, q_ref, max_gap, score_mask)
    return pair_by_stamp(t_est, q_est, t_ref, q_ref, tolerance, score_mask)


def tilt_offset(q_est: NDArray[np.float64], q_ref: NDArray[np.float64], prior: float = 1e-6) -> NDArray[np.float64]:
    """The constant IMU-frame rotation O (scalar-last quaternion) with `q_est ~ q_ref * O` (module docstring)."""
    u_est = rotate_to_imu(q_est, [0.0, 0.0, 1.0])
    u_ref = rotate_to_imu(q_ref, [0.0, 0.0, 1.0])
    # Wahba: C = O^T maximises sum u_est . (C u_ref) = trace(C^T B), B = sum u_est u_ref^T
    # (+ prior * I: pairs e_i -> e_i, so that what the data leave free stays at identity)
    b = u_est.T @ u_ref + prior * len(u_est) * np.eye(3)
    u, _, vt = np.linalg.svd(b)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    return Rotation.from_matrix((u @ d @ vt).T).as_quat()


def remove_offset(q_est: NDArray[np.float64], offset: NDArray[np.float64]) -> NDArray[np.float64]:
    """The estimate with the constant tilt offset O removed: `q_est * conj(O)`."""
    return quaternion_multiply(q_est, quaternion_conjugate(offset))


def _wrap(angle: NDArray[np.float64]) -> NDArray[np.float64]:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _rms(x: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(x**2))) if len(x) else float("nan")


def _max(x: NDArray[np.float64]) -> float:
    return float(np.max(np.abs(x))) if len(x) else float("nan")


def attitude_errors(
    topic: str,
    pairs: Pairs,
    imu_frame: str = "flu",
    warmup: float = 0.0,
    offset: bool = False,
    t_start: float | None = None,
) -> AttitudeErrors:
    """Roll, pitch and inclination errors (deg) of paired samples, after `warmup` s from `t_start` (the
    first estimate of the topic; default the first paired sample), optionally after removing the constant
    tilt offset (estimated on the scored samples)."""
    if t_start is None:
        t_start = float(pairs.t[0]) if len(pairs.t) else 0.0
    keep = pairs.t >= t_start + warmup
    q_est, q_ref = pairs.q_est[keep], pairs.q_ref[keep]
    extra: dict[str, float] = {}
    if offset and len(q_est):
        o = tilt_offset(q_est, q_ref)
        q_est = remove_offset(q_est, o)
        # roll and pitch of O as an attitude of the IMU (for FRD the attitude form is q_flu_from_frd * O)
        o_attitude = quaternion_multiply(FLU_FROM_FRD, o) if imu_frame == "frd" else o
        o_roll, o_pitch = roll_pitch_from_quaternion(o_attitude, imu_frame)
        extra = {
            "offset_roll": float(np.degrees(o_roll)),
            "offset_pitch": float(np.degrees(o_pitch)),
            "offset_angle": float(np.degrees(Rotation.from_quat(o).magnitude())),
        }
    roll_e, pitch_e = roll_pitch_from_quaternion(q_est, imu_frame)
    roll_r, pitch_r = roll_pitch_from_quaternion(q_ref, imu_frame)
    d_roll = np.degrees(_wrap(roll_e - roll_r))
    d_pitch = np.degrees(_wrap(pitch_e - pitch_r))
    incl = np.degrees(inclination_error(q_est, q_ref))
    return AttitudeErrors(
        topic=topic,
        samples=int(len(q_est)),
        roll_rmse=_rms(d_roll),
        roll_max=_max(d_roll),
        pitch_rmse=_rms(d_pitch),
        pitch_max=_max(d_pitch),
        inclination_rmse=_rms(incl),
        inclination_max=_max(incl),
        inclination_mean=float(np.mean(incl)) if len(incl) else float("nan"),
        **extra,
    )


def format_table(rows: list[AttitudeErrors]) -> str:
    """One plain-text table, degrees."""
    with_offset = any(r.offset_angle is not None for r in rows)
    head = [
        "topic",
        "samples",
        "roll rmse",
        "roll max",
        "pitch rmse",
        "pitch max",
        "incl rmse",
        "incl max",
        "incl mean",
    ]
    if with_offset:
        head += ["offset roll", "offset pitch"]
    body = []
    for r in rows:
        cells = [r.topic, str(r.samples)] + [
            f"{v:.3f}"
            for v in (
                r.roll_rmse,
                r.roll_max,
                r.pitch_rmse,
                r.pitch_max,
                r.inclination_rmse,
                r.inclination_max,
                r.inclination_mean,
            )
        ]
        if with_offset:
            cells += [
                f"{r.offset_roll:.3f}" if r.offset_roll is not None else "-",
                f"{r.offset_pitch:.3f}" if r.offset_pitch is not None else "-",
            ]
        body.append(cells)
    return text_table(head, body) + "\n(errors in degrees)"


def text_table(head: list[str], rows: list[list[str]]) -> str:
    """Plain-text columns: the first left-aligned, the others right-aligned, a rule under the head."""
    widths = [max(len(row[i]) for row in [head, *rows]) for i in range(len(head))]
    lines = [
        "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths, strict=True)))
        for row in [head, *rows]
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
