"""Loaders of real IMU recordings with optical reference orientation (BROAD, dfjimu, justa).

Each loader returns a `Recording`: SI units, scalar-last quaternions (x, y, z, w) that rotate IMU
vectors into a z-up world (the convention of sensor_msgs/Imu.orientation), NaN rows where the
reference is missing, and the source's citation and licence.

Conventions found in the files (checked with `frame_check`: at rest the accelerometer direction must
agree with "up" in IMU axes, R_ref^T [0, 0, 1]; and the body rates of the reference with the gyro):
- BROAD (Laidig et al. 2021): `opt_quat` w,x,y,z IMU-to-ENU; `imu_acc` m/s^2, `imu_gyr` rad/s;
  `movement` marks the samples that count; uniform `sampling_rate` (no time stamps in the file).
- dfjimu (Weygers & Kok 2020 data, MIT): `data.sensorData` = acc1, gyr1, acc2, gyr2 (m/s^2, rad/s);
  `data.ref[:, 0:4]`, `[:, 4:8]` w,x,y,z IMU-to-world (z up) of IMU 1 and 2; `data.rate` 50 Hz.
- justa (Justa et al. 2020, MIT): `time` s (non-uniform), `Accelerometer` in g (converted here with
  standard gravity), `Gyroscope` rad/s, `qViconReference` w,x,y,z IMU-to-world (z up).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import scipy.io
from numpy.typing import NDArray

from uav_attitude_est.core.params import STANDARD_GRAVITY
from uav_attitude_est.core.rotations import quaternion_conjugate, quaternion_multiply, rotate_to_imu
from uav_attitude_est.core.series import ImuSeries

SOURCES = ("broad", "dfjimu", "justa")


@dataclass(frozen=True)
class Recording:
    """A real recording: its IMU samples with the reference orientation (`imu`, a core `ImuSeries`:
    `imu.reference` (N, 4) xyzw IMU-to-world, NaN rows where missing), `movement` (N,) bool or None (no
    mask), and where it came from."""

    name: str
    source: str
    imu: ImuSeries
    movement: NDArray[np.bool_] | None
    citation: str
    licence: str
    licence_file: Path | None
    rate_hz: float | None = None  # nominal rate of uniformly sampled recordings

    def trimmed(self, start: float, stop: float) -> Recording:
        """The samples with `start <= t - t[0] < stop` (s from the first sample)."""
        rel = self.imu.t - self.imu.t[0]
        keep = (rel >= start) & (rel < stop)
        movement = None if self.movement is None else self.movement[keep]
        return replace(self, imu=self.imu.select(keep), movement=movement)


BROAD_CITATION = (
    "D. Laidig, M. Caruso, A. Cereatti, T. Seel. BROAD - A Benchmark for Robust Inertial Orientation "
    "Estimation. Data 6(7), 2021. https://doi.org/10.3390/data6070072"
)
DFJIMU_CITATION = (
    "I. Weygers, M. Kok. Drift-Free Inertial Sensor-Based Joint Kinematics for Long-Term Arbitrary Movements. "
    "IEEE Sensors Journal 20(14), 2020; data as distributed with the dfjimu package (D. O. M. Weber, MIT)"
)
JUSTA_CITATION = (
    "J. Justa, V. Smidl, A. Hamacek. Fast AHRS Filter for Accelerometer, Magnetometer, and Gyroscope "
    "Combination with Separated Sensor Corrections. Sensors 20(14):3824, 2020 (AHRS_Filter dataset, MIT)"
)


def _xyzw(q_wxyz: NDArray[np.float64]) -> NDArray[np.float64]:
    q = np.asarray(q_wxyz, dtype=float)
    return np.ascontiguousarray(q[:, [1, 2, 3, 0]])


def _find_licence(path: Path, names: tuple[str, ...]) -> Path | None:
    for folder in (path.parent, path.parent.parent):
        for name in names:
            if (folder / name).is_file():
                return folder / name
    return None


def load_broad(path: str | Path, start_stamp: float = 0.0) -> Recording:
    """A BROAD trial (.mat); stamps `start_stamp + k / sampling_rate`."""
    path = Path(path)
    d = scipy.io.loadmat(path)
    rate = float(np.asarray(d["sampling_rate"]).ravel()[0])
    n = len(d["imu_acc"])
    return Recording(
        name=path.stem,
        source="broad",
        imu=ImuSeries(
            t=start_stamp + np.arange(n) / rate,
            gyro=np.asarray(d["imu_gyr"], dtype=float),
            accel=np.asarray(d["imu_acc"], dtype=float),
            reference=_xyzw(d["opt_quat"]),
        ),
        movement=np.asarray(d["movement"]).ravel().astype(bool),
        citation=BROAD_CITATION,
        licence="CC-BY-4.0",
        licence_file=_find_licence(path, ("LICENSE",)),
        rate_hz=rate,
    )


def load_dfjimu(path: str | Path, sensor: int = 1, start_stamp: float = 0.0) -> Recording:
    """One IMU (1 or 2) of a dfjimu trial (.mat); stamps `start_stamp + k / rate`."""
    if sensor not in (1, 2):
        raise ValueError(f"sensor {sensor!r}: dfjimu trials have IMUs 1 and 2")
    path = Path(path)
    data = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)["data"]
    rate = float(data.rate)
    sensors = np.asarray(data.sensorData, dtype=float)
    col = 6 * (sensor - 1)
    n = len(sensors)
    return Recording(
        name=f"{path.stem}_imu{sensor}",
        source="dfjimu",
        imu=ImuSeries(
            t=start_stamp + np.arange(n) / rate,
            gyro=sensors[:, col + 3 : col + 6].copy(),
            accel=sensors[:, col : col + 3].copy(),
            reference=_xyzw(np.asarray(data.ref, dtype=float)[:, 4 * (sensor - 1) : 4 * sensor]),
        ),
        movement=None,
        citation=DFJIMU_CITATION,
        licence="MIT",
        licence_file=_find_licence(path, ("LICENSE",)),
        rate_hz=rate,
    )


def load_justa(path: str | Path, start_stamp: float = 0.0) -> Recording:
    """The justa recording (.mat): its own, non-uniform time stamps, shifted by `start_stamp`."""
    path = Path(path)
    d = scipy.io.loadmat(path, squeeze_me=True)
    return Recording(
        name=path.stem,
        source="justa",
        imu=ImuSeries(
            t=start_stamp + np.asarray(d["time"], dtype=float),
            gyro=np.asarray(d["Gyroscope"], dtype=float),
            accel=np.asarray(d["Accelerometer"], dtype=float) * STANDARD_GRAVITY,
            reference=_xyzw(d["qViconReference"]),
        ),
        movement=None,
        citation=JUSTA_CITATION,
        licence="MIT",
        licence_file=_find_licence(path, ("LICENSE.txt", "LICENSE")),
    )


def detect_source(path: str | Path) -> str:
    """Which of SOURCES a .mat file is, from the variables it holds."""
    names = {name for name, _, _ in scipy.io.whosmat(str(path))}
    if {"imu_acc", "imu_gyr", "opt_quat"} <= names:
        return "broad"
    if "data" in names:
        return "dfjimu"
    if {"Accelerometer", "Gyroscope", "qViconReference"} <= names:
        return "justa"
    raise ValueError(f"{path}: not a BROAD, dfjimu or justa .mat file (variables: {sorted(names)})")


def load_recording(path: str | Path, sensor: int = 1, start_stamp: float = 0.0) -> Recording:
    """Load any of the three formats, detected from the file's variables."""
    source = detect_source(path)
    if source == "broad":
        return load_broad(path, start_stamp)
    if source == "dfjimu":
        return load_dfjimu(path, sensor, start_stamp)
    return load_justa(path, start_stamp)


@dataclass(frozen=True)
class FrameCheck:
    """Agreement of the IMU and reference frames (degrees; see `frame_check`)."""

    rest_samples: int
    up_angle_at_rest_deg: float  # median angle between accel and R_ref^T e_z at rest
    rate_lag_samples: int  # lag of the gyro against the reference's body rates (best correlation)
    rate_correlation: float  # correlation at that lag
    rate_correlation_conjugate: float  # same with the reference conjugated (wrong direction): should be worse


def frame_check(rec: Recording, rest_gyro: float = 0.05, max_lag: int = 5) -> FrameCheck:
    """Check that `q_ref` rotates IMU vectors into a z-up world.

    At rest (|gyro| < `rest_gyro` rad/s) the accelerometer reads +g along world up, expressed in IMU axes
    `R_ref^T [0, 0, 1]`. And the reference's body rates, `log(R_k^T R_k+1) / dt`, correlate with the gyro;
    the lag of the best correlation (in samples, positive when the reference leads the IMU) is returned.
    """
    ok = np.all(np.isfinite(rec.imu.reference), axis=1)
    up = rotate_to_imu(np.where(ok[:, None], rec.imu.reference, [0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, 1.0])
    direction = rec.imu.accel / np.linalg.norm(rec.imu.accel, axis=1, keepdims=True)
    rest = ok & (np.linalg.norm(rec.imu.gyro, axis=1) < rest_gyro)
    angle = np.degrees(np.arccos(np.clip(np.sum(up * direction, axis=1), -1.0, 1.0)))
    best = (0, -np.inf)
    correlations = {}
    for conjugate in (False, True):
        q = quaternion_conjugate(rec.imu.reference) if conjugate else rec.imu.reference
        rates = _body_rates(rec.imu.t, q)
        for lag in range(-max_lag, max_lag + 1):
            # reference interval k..k+1 against gyro sample k + 1 + lag: lag > 0 when the reference leads
            g = np.roll(rec.imu.gyro, -lag, axis=0)[1:]
            valid = np.all(np.isfinite(rates), axis=1)
            valid[: abs(lag) + 1] = False
            valid[len(valid) - abs(lag) - 1 :] = False
            c = float(np.corrcoef(rates[valid].ravel(), g[valid].ravel())[0, 1])
            correlations[(conjugate, lag)] = c
            if not conjugate and c > best[1]:
                best = (lag, c)
    return FrameCheck(
        rest_samples=int(rest.sum()),
        up_angle_at_rest_deg=float(np.median(angle[rest])) if rest.any() else float("nan"),
        rate_lag_samples=best[0],
        rate_correlation=best[1],
        rate_correlation_conjugate=correlations[(True, best[0])],
    )


def _body_rates(t: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Body rates (rad/s) between consecutive IMU-to-world quaternions: rotation vector of q_k^-1 q_k+1 / dt."""
    d = quaternion_multiply(quaternion_conjugate(q[:-1]), q[1:])
    d = np.where(d[:, 3:] < 0, -d, d)
    vector_norm = np.linalg.norm(d[:, :3], axis=1)
    angle = 2.0 * np.arctan2(vector_norm, d[:, 3])
    scale = np.where(vector_norm > 1e-12, angle / np.maximum(vector_norm, 1e-300), 2.0)
    return d[:, :3] * scale[:, None] / np.diff(t)[:, None]


def reference_samples(rec: Recording, shift: int = 0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(t, q) of the reference samples that exist (finite), stamped with the IMU stamps.

    `shift` > 0 delays the reference by that many samples (reference sample k gets the stamp of IMU
    sample k + shift), for a reference that leads the IMU (BROAD: about 1-2 samples, see `frame_check`).
    """
    if shift < 0 or shift >= len(rec.imu.t):
        raise ValueError(f"shift {shift!r}: must be 0 <= shift < {len(rec.imu.t)} samples")
    q = rec.imu.reference[: len(rec.imu.reference) - shift] if shift else rec.imu.reference
    t = rec.imu.t[shift:]
    ok = np.all(np.isfinite(q), axis=1)
    return t[ok], q[ok]
