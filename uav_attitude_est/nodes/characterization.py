"""imu_characterizer's output without a node: the params file and the summary of window statistics.

The file is a ROS params file (`/**:` + `ros__parameters:`) that kf_estimator and inclinometer
take as it is (`--ros-args --params-file FILE`): means become calibrations, variances noise
intensities, by the core's `noise_parameters`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uav_attitude_est.core.stats import ImuWindowStats, noise_parameters
from uav_attitude_est.data.outputs import write_text_file
from uav_attitude_est.data.params_files import params_yaml

MIN_SAMPLES = 2  # a covariance and a sampling period need two samples


def window_status(stats: ImuWindowStats | None, last_stamp: float | None) -> str | None:
    """Why the window's statistics cannot be saved yet (None: they can), in words for `~/save`."""
    if stats is None or last_stamp is None:
        return "no IMU message received since the start (or the last reset or window change)"
    count = stats.accel.count
    if count >= MIN_SAMPLES:
        if not stats.mean_period > 0.0:
            return f"the {count} samples in the window all have the stamp {stats.t_first:.6f} s: no sampling period"
        return None
    window = f"the window {stats.t_start:.3f} .. {stats.t_end:.3f} s (stamps)"
    if last_stamp < stats.t_start:
        to_go = stats.t_start - last_stamp
        return f"{window} is not reached yet: last message at {last_stamp:.3f} s, {to_go:.3f} s to go"
    if last_stamp > stats.t_end:
        return f"{window} is over with {count} sample(s) in it: need at least {MIN_SAMPLES} (reset, or widen it)"
    return f"{window} has {count} sample(s) so far: need at least {MIN_SAMPLES}"


def _matrix(m: np.ndarray, scale: float = 1.0) -> str:
    return "\n".join("    [" + "  ".join(f"{v * scale: .4e}" for v in row) + "]" for row in np.atleast_2d(m))


def summary(stats: ImuWindowStats) -> str:
    """Means and covariance matrices, as in the seed report's tables (SI units, angles also in deg)."""
    if stats.accel.count < 2:
        return f"{stats.accel.count} sample(s) in the window: no statistics yet"
    lines = [
        f"{stats.accel.count} samples, t = {stats.t_first:.3f} .. {stats.t_last:.3f} s, "
        f"mean period {stats.mean_period * 1e3:.3f} ms",
        "accelerometer mean [m/s^2]: " + np.array2string(stats.accel.mean, precision=5),
        "accelerometer covariance [m^2/s^4]:",
        _matrix(stats.accel.covariance),
        "gyro mean [rad/s]: " + np.array2string(stats.gyro.mean, precision=6),
        "gyro covariance [rad^2/s^2]:",
        _matrix(stats.gyro.covariance),
        "inclinometer roll, pitch mean [deg]: " + np.array2string(np.degrees(stats.roll_pitch.mean), precision=4),
        "inclinometer roll, pitch covariance [deg^2]:",
        _matrix(stats.roll_pitch.covariance, (180.0 / np.pi) ** 2),
    ]
    return "\n".join(lines)


def params_file_text(stats: ImuWindowStats, imu_frame: str, gravity: float) -> str:
    """The YAML params file for kf_estimator and inclinometer from the window statistics."""
    values = noise_parameters(stats, imu_frame, gravity)
    header = "".join(f"# {line}\n" for line in ["imu_characterizer: window statistics", *summary(stats).splitlines()])
    return header + params_yaml("/**", values)


def write_params_file(path: str | Path, stats: ImuWindowStats, imu_frame: str, gravity: float) -> Path:
    """Write the params file whole or not at all (data.outputs: a reader, or a node killed mid-write,
    never leaves half a file), parent folders created, the previous one replaced; ValueError if the
    window has too few samples."""
    return write_text_file(path, params_file_text(stats, imu_frame, gravity), what="params file")
