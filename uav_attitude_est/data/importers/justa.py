"""justa (Justa et al. 2020, MIT): the AHRS_Filter dataset `.mat`.

`time` s (non-uniform, kept, shifted by `start_stamp`), `Accelerometer` in g (converted with standard
gravity), `Gyroscope` rad/s, `qViconReference` w,x,y,z IMU-to-world (z up).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from uav_attitude_est.core.params import STANDARD_GRAVITY
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers.base import MAT_CONVERTED, Recording, find_licence, xyzw

NAME = "justa"
SUMMARY = "justa AHRS dataset (.mat: time, Accelerometer in g, Gyroscope, qViconReference)"
OPTIONS = ()
CITATION = (
    "J. Justa, V. Smidl, A. Hamacek. Fast AHRS Filter for Accelerometer, Magnetometer, and Gyroscope "
    "Combination with Separated Sensor Corrections. Sensors 20(14):3824, 2020 (AHRS_Filter dataset, MIT)"
)


def detect(path: Path) -> bool:
    names = {n for n, _, _ in scipy.io.whosmat(path)} if path.suffix == ".mat" else set()
    return {"Accelerometer", "Gyroscope", "qViconReference"} <= names


def load(path: Path, start_stamp: float = 0.0) -> Recording:
    d = scipy.io.loadmat(path, squeeze_me=True)
    t = start_stamp + np.asarray(d["time"], dtype=float)
    accel = np.asarray(d["Accelerometer"], dtype=float) * STANDARD_GRAVITY
    return Recording(
        name=path.stem,
        source=NAME,
        imu=ImuSeries(t, np.asarray(d["Gyroscope"], dtype=float), accel, reference=xyzw(d["qViconReference"])),
        citation=CITATION,
        licence="MIT",
        licence_file=find_licence(path, ("LICENSE.txt", "LICENSE")),
        info={"conventions": "accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world"},
        changes=(
            MAT_CONVERTED,
            "quaternions reordered to x, y, z, w; reference samples with NaN left out",
            f"accelerometer converted from g to m/s^2 (x {STANDARD_GRAVITY:g})",
        ),
    )
