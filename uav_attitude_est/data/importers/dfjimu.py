"""dfjimu (Weygers & Kok 2020 data, MIT): one trial `.mat` holding two IMUs.

`data.sensorData` = acc1, gyr1, acc2, gyr2 (m/s^2, rad/s); `data.ref[:, 0:4]`, `[:, 4:8]` w,x,y,z
IMU-to-world (z up) of IMU 1 and 2; `data.rate` 50 Hz (samples stamped `start_stamp + k / rate`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers.base import MAT_CONVERTED, Option, Recording, find_licence, xyzw

NAME = "dfjimu"
SUMMARY = "dfjimu trial (.mat: data.sensorData, data.ref, data.rate), one of its two IMUs"
OPTIONS = (Option("sensor", int, 1, "dfjimu: which IMU (default 1)", choices=(1, 2)),)
CITATION = (
    "I. Weygers, M. Kok. Drift-Free Inertial Sensor-Based Joint Kinematics for Long-Term Arbitrary Movements. "
    "IEEE Sensors Journal 20(14), 2020; data as distributed with the dfjimu package (D. O. M. Weber, MIT)"
)


def detect(path: Path) -> bool:
    return path.suffix == ".mat" and "data" in {n for n, _, _ in scipy.io.whosmat(path)}


def load(path: Path, start_stamp: float = 0.0, sensor: int = 1) -> Recording:
    if sensor not in (1, 2):
        raise ValueError(f"sensor {sensor!r}: dfjimu trials have IMUs 1 and 2")
    data = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)["data"]
    rate = float(data.rate)
    sensors = np.asarray(data.sensorData, dtype=float)
    col = 6 * (sensor - 1)
    t = start_stamp + np.arange(len(sensors)) / rate
    reference = xyzw(np.asarray(data.ref, dtype=float)[:, 4 * (sensor - 1) : 4 * sensor])
    return Recording(
        name=f"{path.stem}_imu{sensor}",
        source=NAME,
        imu=ImuSeries(t, sensors[:, col + 3 : col + 6].copy(), sensors[:, col : col + 3].copy(), reference=reference),
        citation=CITATION,
        licence="MIT",
        licence_file=find_licence(path, ("LICENSE",)),
        rate_hz=rate,
        info={"conventions": "accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world", "imu": sensor},
        changes=(MAT_CONVERTED, "quaternions reordered to x, y, z, w; reference samples with NaN left out"),
    )
