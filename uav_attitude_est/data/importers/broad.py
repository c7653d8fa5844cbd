"""BROAD (Laidig et al. 2021): one trial `.mat`.

`opt_quat` w,x,y,z IMU-to-ENU (NaN where the optical tracking was lost); `imu_acc` m/s^2, `imu_gyr` rad/s;
`movement` marks the samples that count; uniform `sampling_rate` (no time stamps in the file: samples are
stamped `start_stamp + k / sampling_rate`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers.base import MAT_CONVERTED, Recording, find_licence, xyzw

NAME = "broad"
SUMMARY = "BROAD trial (.mat: imu_acc, imu_gyr, opt_quat, movement)"
OPTIONS = ()
CITATION = (
    "D. Laidig, M. Caruso, A. Cereatti, T. Seel. BROAD - A Benchmark for Robust Inertial Orientation "
    "Estimation. Data 6(7), 2021. https://doi.org/10.3390/data6070072"
)


def detect(path: Path) -> bool:
    return path.suffix == ".mat" and {"imu_acc", "imu_gyr", "opt_quat"} <= {n for n, _, _ in scipy.io.whosmat(path)}


def load(path: Path, start_stamp: float = 0.0) -> Recording:
    d = scipy.io.loadmat(path)
    rate = float(np.asarray(d["sampling_rate"]).ravel()[0])
    t = start_stamp + np.arange(len(d["imu_acc"])) / rate
    gyro, accel = np.asarray(d["imu_gyr"], dtype=float), np.asarray(d["imu_acc"], dtype=float)
    return Recording(
        name=path.stem,
        source=NAME,
        imu=ImuSeries(t, gyro, accel, reference=xyzw(d["opt_quat"])),
        movement=np.asarray(d["movement"]).ravel().astype(bool),
        citation=CITATION,
        licence="CC-BY-4.0",
        licence_file=find_licence(path, ("LICENSE",)),
        rate_hz=rate,
        info={"conventions": "accel m/s^2, gyro rad/s; reference xyzw, IMU to ENU"},
        changes=(MAT_CONVERTED, "quaternions reordered to x, y, z, w; reference samples with NaN left out"),
    )
