"""PX4 flight logs (ULog, `.ulg`), read with pyulog (PX4's own parser).

What the log holds (PX4 uORB message definitions): body axes FRD, world NED; `q[0..3]` w, x, y, z rotating
body vectors into NED; timestamps in microseconds (since boot, or since the epoch in some simulations).
- IMU: `sensor_combined` (the IMU PX4's estimator uses): `gyro_rad` is the MEAN rate over the
  `gyro_integral_dt` ending at `timestamp`, `accelerometer_m_s2` the mean specific force over
  `accelerometer_integral_dt` ending at `timestamp + accelerometer_timestamp_relative`; or, with
  `instance=N`, the integrated `vehicle_imu` instance N (`delta_angle / delta_angle_dt`,
  `delta_velocity / delta_velocity_dt`, stamped `timestamp_sample`): the same means, for a log with
  several IMUs (PX4 logs `vehicle_imu` at a low rate unless told otherwise).
- Orientation: `vehicle_attitude` (PX4's estimator: a reference, not truth) and, in simulations,
  `vehicle_attitude_groundtruth` (the simulator's truth); stamped `timestamp_sample` where the log sets it
  (the IMU sample the estimate is for), else `timestamp`; one sample per stamp (the newest).
- Clipping: `accelerometer_clipping`, `gyro_clipping` (`vehicle_imu`: `delta_velocity_clipping`,
  `delta_angle_clipping`) bit masks, bit i = axis i.

What the importer makes of it: axes converted to FLU (REP-103: x, -y, -z), orientations to IMU-FLU-to-ENU
(`q_enu_flu = q_enu_ned * q_ned_frd * q_frd_flu`), stamps `start_stamp + timestamp * 1e-6` s; the clipping
masks become 0/1 per axis (FLU axes are the FRD axes, sign flipped) at the clipped samples only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.frames import FLU_FROM_FRD, vectors_in_frame
from uav_attitude_est.core.rotations import quaternion_multiply
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers.base import Option, Recording, xyzw
from uav_attitude_est.data.topics import CLIPPING_TOPICS, REFERENCE_TOPIC
from uav_attitude_est.data.topics import PX4_ATTITUDE_TOPIC as ESTIMATE_TOPIC

NAME = "px4"
SUMMARY = "PX4 flight log (.ulg: sensor_combined or vehicle_imu, vehicle_attitude, vehicle_attitude_groundtruth)"
OPTIONS = (
    Option(
        "instance",
        int,
        None,
        "px4: read the IMU from vehicle_imu instance N (a log with several IMUs) instead of sensor_combined",
    ),
)
ULOG_MAGIC = b"ULog\x01\x12\x35"  # ULog file header (PX4 ULog format)
ENU_FROM_NED = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])  # 180 deg about (x + y) / sqrt(2); xyzw
LOGGED = ("sensor_combined", "vehicle_imu", "vehicle_attitude", "vehicle_attitude_groundtruth")


def detect(path: Path) -> bool:
    if not path.is_file():
        return False
    with path.open("rb") as f:
        return f.read(len(ULOG_MAGIC)) == ULOG_MAGIC


def _columns(data: dict[str, NDArray], name: str) -> NDArray[np.float64]:
    return np.stack([np.asarray(data[f"{name}[{i}]"], dtype=float) for i in range(3)], axis=-1)


def _dataset(ulog: Any, name: str, instance: int = 0) -> dict[str, NDArray] | None:
    for d in ulog.data_list:
        if d.name == name and d.multi_id == instance:
            return d.data
    return None


def _seconds_of_dt(dt: NDArray) -> NDArray[np.float64]:
    """Integration intervals: float seconds in old logs, integer microseconds since PX4 1.11."""
    dt = np.asarray(dt)
    return dt.astype(float) if dt.dtype.kind == "f" else dt.astype(float) * 1e-6


def _clipped(t: NDArray, mask: NDArray | None) -> tuple[NDArray, NDArray] | None:
    if mask is None:
        return None
    mask = np.asarray(mask, dtype=np.uint8)
    axes = ((mask[:, None] >> np.arange(3)) & 1).astype(float)
    hit = mask != 0
    return t[hit], axes[hit]


def _imu(ulog: Any, instance: int | None) -> dict[str, Any]:
    if instance is None:
        d = _dataset(ulog, "sensor_combined")
        if d is None:
            raise ValueError("no sensor_combined in the log (was it logged?)")
        rel = np.asarray(d.get("accelerometer_timestamp_relative", np.zeros(1)), dtype=float)
        return {
            "us": np.asarray(d["timestamp"], dtype=np.int64),
            "gyro": _columns(d, "gyro_rad"),
            "accel": _columns(d, "accelerometer_m_s2"),
            "gyro_dt": _seconds_of_dt(d["gyro_integral_dt"]),
            "accel_dt": _seconds_of_dt(d["accelerometer_integral_dt"]),
            "accel_lag_us": float(np.max(np.abs(rel))),
            "clip_accel": d.get("accelerometer_clipping"),
            "clip_gyro": d.get("gyro_clipping"),
            "topic": "sensor_combined",
        }
    d = _dataset(ulog, "vehicle_imu", instance)
    if d is None:
        have = sorted(x.multi_id for x in ulog.data_list if x.name == "vehicle_imu")
        raise ValueError(f"no vehicle_imu instance {instance} in the log (instances logged: {have or 'none'})")
    gyro_dt = _seconds_of_dt(d["delta_angle_dt"])
    accel_dt = _seconds_of_dt(d["delta_velocity_dt"])
    return {
        "us": np.asarray(d["timestamp_sample"], dtype=np.int64),
        "gyro": _columns(d, "delta_angle") / gyro_dt[:, None],
        "accel": _columns(d, "delta_velocity") / accel_dt[:, None],
        "gyro_dt": gyro_dt,
        "accel_dt": accel_dt,
        "accel_lag_us": 0.0,
        "clip_accel": d.get("delta_velocity_clipping"),
        "clip_gyro": d.get("delta_angle_clipping"),
        "topic": f"vehicle_imu instance {instance}",
    }


def _attitude(ulog: Any, name: str) -> tuple[NDArray[np.int64], NDArray[np.float64]] | None:
    """(stamps us, IMU-FLU-to-ENU xyzw) of an attitude topic, or None if the log lacks it."""
    d = _dataset(ulog, name)
    if d is None:
        return None
    us = np.asarray(d["timestamp"], dtype=np.int64)
    if "timestamp_sample" in d:  # 0 where not set (the simulator's ground truth)
        us = np.where(d["timestamp_sample"] > 0, np.asarray(d["timestamp_sample"], dtype=np.int64), us)
    q_ned_frd = xyzw(np.stack([np.asarray(d[f"q[{i}]"], dtype=float) for i in range(4)], axis=-1))
    q = quaternion_multiply(quaternion_multiply(ENU_FROM_NED, q_ned_frd), FLU_FROM_FRD)
    q /= np.linalg.norm(q, axis=1, keepdims=True)  # float32 in the log
    # one sample per stamp, in stamp order (the newest of repeated stamps)
    order = np.argsort(us, kind="stable")
    us, q = us[order], q[order]
    last = np.append(us[1:] != us[:-1], True)
    return us[last], q[last]


def _rate(us: NDArray) -> float:
    return float(1e6 / np.median(np.diff(us))) if len(us) > 1 else float("nan")


def load(path: Path, start_stamp: float = 0.0, instance: int | None = None) -> Recording:
    from pyulog import ULog  # only the PX4 importer needs it

    ulog = ULog(str(path), message_name_filter_list=list(LOGGED))
    imu = _imu(ulog, instance)
    us = imu["us"]
    order = np.argsort(us, kind="stable")  # ULog rows are in publication order; stamps must rise
    if not np.all(order == np.arange(len(us))):
        raise ValueError(f"{imu['topic']}: timestamps not increasing")

    def seconds(stamps_us: NDArray) -> NDArray[np.float64]:
        return start_stamp + stamps_us.astype(float) * 1e-6

    t = seconds(us)
    estimate = _attitude(ulog, "vehicle_attitude")
    truth = _attitude(ulog, "vehicle_attitude_groundtruth")
    orientations, topics = {}, {}
    if estimate is not None:
        orientations[ESTIMATE_TOPIC] = (seconds(estimate[0]), estimate[1])
        topics[ESTIMATE_TOPIC] = _topic_info("vehicle_attitude", estimate[0], us, "PX4's estimate: a reference")
    vectors, clipping = {}, {}
    for kind, key in (("accel", "clip_accel"), ("gyro", "clip_gyro")):
        series = _clipped(t, imu[key])
        if series is None:
            clipping[kind] = "not in this log"
            continue
        clipping[kind] = {"topic": CLIPPING_TOPICS[kind], "clipped_samples": len(series[0])}
        if len(series[0]):
            vectors[CLIPPING_TOPICS[kind]] = series
    info = {
        "conventions": "accel m/s^2, gyro rad/s, FLU axes (converted from PX4's FRD); orientations xyzw, "
        "IMU (FLU) to ENU (converted from PX4's FRD body to NED)",
        "imu_source": imu["topic"],
        "gyro_sample": f"mean rate over the interval ending at the stamp (median {np.median(imu['gyro_dt']) * 1e3:.3f}"
        " ms), as PX4 logs it",
        "accel_sample": f"mean specific force over the interval ending at the stamp (median "
        f"{np.median(imu['accel_dt']) * 1e3:.3f} ms); accelerometer stamps differ from the gyro's by up to "
        f"{imu['accel_lag_us']:.0f} us (the gyro's are used)",
        "clipping": clipping,
        "ground_truth": "vehicle_attitude_groundtruth (simulator)" if truth else "none in this log",
        "autopilot_topic": ESTIMATE_TOPIC if estimate else None,
        "orientation_topics": topics,
        "log": {k: str(ulog.msg_info_dict.get(k, "")) for k in ("sys_name", "ver_hw", "ver_sw")},
        "stamps": "microsecond log timestamps" + (f" + {start_stamp:g} s" if start_stamp else ""),
    }
    if truth is not None:
        topics[REFERENCE_TOPIC] = _topic_info("vehicle_attitude_groundtruth", truth[0], us, "truth")
    return Recording(
        name=path.stem,
        source=NAME,
        imu=ImuSeries(t, vectors_in_frame(imu["gyro"], "flu", "frd"), vectors_in_frame(imu["accel"], "flu", "frd")),
        own_reference=None if truth is None else (seconds(truth[0]), truth[1]),
        citation=f"PX4 flight log {path.name} ({info['log']['sys_name']} on {info['log']['ver_hw']})",
        licence="not stated (a flight log: give import --licence, --licence-file)",
        licence_file=None,
        rate_hz=None,
        orientations=orientations,
        vectors=vectors,
        info=info,
        changes=(
            "converted from ULog to a rosbag2 (mcap) bag by `uav_attitude_est import` (pyulog)",
            "axes FRD to FLU, orientations NED/FRD to ENU/FLU, quaternions reordered to x, y, z, w",
        ),
    )


def _topic_info(source: str, stamps_us: NDArray, imu_us: NDArray, what: str) -> dict[str, Any]:
    at_imu = np.isin(stamps_us, imu_us)
    return {
        "from": source,
        "what": what,
        "rate_hz": round(_rate(stamps_us), 3),
        "samples": int(len(stamps_us)),
        "at_imu_stamps": round(float(at_imu.mean()), 4) if len(at_imu) else 0.0,
    }
