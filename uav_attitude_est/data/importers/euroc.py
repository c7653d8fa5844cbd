"""EuRoC MAV / ASL folder format (Burri et al. 2016): a sequence folder holding `mav0/`.

- `mav0/imu0/data.csv`: `#timestamp [ns], w_RS_S_x, w_RS_S_y, w_RS_S_z [rad s^-1], a_RS_S_x, a_RS_S_y,
  a_RS_S_z [m s^-2]`: gyro and accelerometer in the IMU (sensor) frame S.
- `mav0/state_groundtruth_estimate0/data.csv`: `#timestamp [ns], p_RS_R_x, p_RS_R_y, p_RS_R_z [m],
  q_RS_w, q_RS_x, q_RS_y, q_RS_z, v_RS_R (3), b_w_RS_S (3), b_a_RS_S (3)`: the quaternion (w, x, y, z)
  rotates body vectors into the gravity-aligned, z-up world R.
- `mav0/imu0/sensor.yaml`: `T_BS` (4x4, row-major `data`), the IMU-to-body transform (identity in EuRoC).

The reference written is IMU-to-world, `q_RB * q_BS`; the IMU samples stay in the IMU's own axes (EuRoC's
x axis points up: the roll and pitch of such a frame are not a level vehicle's). Stamps: `start_stamp +
ns * 1e-9` s (as float seconds: within 0.2 us for stamps since 1970).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.rotations import quaternion_multiply
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.core.stamps import nanoseconds_to_seconds
from uav_attitude_est.data.importers.base import Recording, find_licence, xyzw

NAME = "euroc"
SUMMARY = "EuRoC/ASL sequence folder (mav0/imu0/data.csv, mav0/state_groundtruth_estimate0/data.csv)"
OPTIONS = ()
CITATION = (
    "M. Burri, J. Nikolic, P. Gohl, T. Schneider, J. Rehder, S. Omari, M. W. Achtelik, R. Siegwart. "
    "The EuRoC micro aerial vehicle datasets. International Journal of Robotics Research 35(10), 2016"
)
IMU_CSV = Path("imu0") / "data.csv"
TRUTH_CSV = Path("state_groundtruth_estimate0") / "data.csv"
IMU_YAML = Path("imu0") / "sensor.yaml"


def _mav0(path: Path) -> Path | None:
    for folder in (path / "mav0", path):
        if (folder / IMU_CSV).is_file():
            return folder
    return None


def detect(path: Path) -> bool:
    return path.is_dir() and _mav0(path) is not None


def _csv(path: Path, columns: int) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Integer nanosecond stamps (exact: they exceed float precision) and the float columns."""
    ns = np.loadtxt(path, delimiter=",", comments="#", usecols=0, dtype=np.int64, ndmin=1)
    values = np.loadtxt(path, delimiter=",", comments="#", usecols=range(1, columns), ndmin=2)
    return ns, values


def body_from_imu(sensor_yaml: Path) -> NDArray[np.float64]:
    """q_BS (xyzw) of `T_BS` in an ASL sensor.yaml (identity when the file is missing)."""
    if not sensor_yaml.is_file():
        return np.array([0.0, 0.0, 0.0, 1.0])
    # some copies start with an OpenCV "%YAML:1.0" directive, which is not YAML
    text = "\n".join(line for line in sensor_yaml.read_text().splitlines() if not line.startswith("%"))
    t_bs = yaml.safe_load(text)["T_BS"]
    matrix = np.asarray(t_bs["data"], dtype=float).reshape(int(t_bs["rows"]), int(t_bs["cols"]))
    return Rotation.from_matrix(matrix[:3, :3]).as_quat()


def load(path: Path, start_stamp: float = 0.0) -> Recording:
    mav0 = _mav0(path)
    if mav0 is None:
        raise ValueError(f"{path}: no mav0/{IMU_CSV}")
    imu_ns, imu = _csv(mav0 / IMU_CSV, 7)
    if np.any(np.diff(imu_ns) <= 0):
        raise ValueError(f"{mav0 / IMU_CSV}: timestamps not increasing")
    q_bs = body_from_imu(mav0 / IMU_YAML)
    truth_file = mav0 / TRUTH_CSV
    if truth_file.is_file():
        truth_ns, truth = _csv(truth_file, 17)
        q_rb = xyzw(truth[:, 3:7])
        q_rb /= np.linalg.norm(q_rb, axis=1, keepdims=True)
        q_ref = quaternion_multiply(q_rb, q_bs)
        ok = np.all(np.isfinite(q_ref), axis=1)
        own_reference = (start_stamp + nanoseconds_to_seconds(truth_ns[ok]), q_ref[ok])
    else:
        own_reference = None
    sequence = mav0.parent if mav0.name == "mav0" else mav0
    licence_file = find_licence(mav0 / IMU_CSV.parent, ("LICENSE", "LICENSE.txt"))  # in mav0/ or the sequence
    return Recording(
        name=sequence.name,
        source=NAME,
        imu=ImuSeries(start_stamp + nanoseconds_to_seconds(imu_ns), imu[:, 0:3].copy(), imu[:, 3:6].copy()),
        own_reference=own_reference,
        citation=CITATION,
        licence="see LICENSE" if licence_file else "not stated (see the dataset's terms)",
        licence_file=licence_file,
        imu_frame="flu",  # accelerometer +g along the axis that points up (EuRoC's x), as the filters expect
        info={
            "conventions": "accel m/s^2, gyro rad/s in the IMU's own axes; reference xyzw, IMU to the z-up world "
            "(q_RB * q_BS)",
            "body_from_imu_xyzw": [round(float(v), 9) for v in q_bs],
            "ground_truth": str(TRUTH_CSV) if truth_file.is_file() else "none in this folder",
            "stamps": "nanosecond stamps as float seconds" + (f" + {start_stamp:g} s" if start_stamp else ""),
        },
        changes=(
            "converted from the ASL CSV files to a rosbag2 (mcap) bag by `uav_attitude_est import`",
            "ground truth rotated by imu0/sensor.yaml T_BS to IMU-to-world; quaternions reordered to x, y, z, w",
        ),
    )
