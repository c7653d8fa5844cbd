"""imu_characterizer's output without a node: the params file and the summary of window statistics.

The file is a ROS params file (`/**:` + `ros__parameters:`) that kf_estimator and inclinometer
take as it is (`--ros-args --params-file FILE`): means become calibrations, variances noise
intensities, by the core's `noise_parameters`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uav_attitude_est.core.stats import ImuWindowStats, noise_parameters


class _ParamsDumper(yaml.SafeDumper):
    """Block mappings, inline lists, no anchors/aliases (the rcl params parser has none)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_ParamsDumper.add_representer(
    list, lambda dumper, value: dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)
)


def nested(values: dict[str, Any]) -> dict[str, Any]:
    """Dotted ROS parameter names as nested mappings (`batista.accel_noise` -> batista: {accel_noise})."""
    tree: dict[str, Any] = {}
    for name, value in values.items():
        *parents, leaf = name.split(".")
        node = tree
        for parent in parents:
            node = node.setdefault(parent, {})
        node[leaf] = value
    return tree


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
    body = yaml.dump(
        {"/**": {"ros__parameters": nested(values)}}, Dumper=_ParamsDumper, sort_keys=False, default_flow_style=False
    )
    return header + body


def write_params_file(path: str | Path, stats: ImuWindowStats, imu_frame: str, gravity: float) -> Path:
    """Write the params file (parent folders created); ValueError if the window has too few samples."""
    text = params_file_text(stats, imu_frame, gravity)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path
