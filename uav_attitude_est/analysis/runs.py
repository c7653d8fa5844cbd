"""Run the core's filters (batch API) over a bag's IMU samples, for `evaluate --run` and `report`.

Besides the three modes, `inclinometer` is the accelerometer alone (seed eqs. 1-2, after the
configured accelerometer bias), as a baseline.
"""

from __future__ import annotations

import argparse
import contextlib
from typing import Any

import numpy as np
import yaml

from uav_attitude_est import estimate
from uav_attitude_est.core import modes
from uav_attitude_est.core.api import Estimate
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.params import COMMON_FIELDS, CommonParams
from uav_attitude_est.core.rotations import tilt_quaternion
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.core.status import SampleStatus

RUNNABLE = (*modes.names(), "inclinometer")  # the registered modes when this module was imported


def add_param_argument(parser: argparse.ArgumentParser) -> None:
    """The `--param NAME=VALUE` option of the commands that run the filters."""
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="filter parameter (repeatable; YAML values, e.g. accel_bias=[0.1,0,0]); imu_frame defaults to the bag's",
    )


def parse_param(text: str) -> tuple[str, Any]:
    """`name=value` with a YAML value (`accel_bias=[0.1, 0, 0]`, `measurement_noise=[1e-3,1e-3]`,
    `accel_noise=1e-4`)."""
    if "=" not in text:
        raise ValueError(f"parameter {text!r}: expected name=value")
    name, value = text.split("=", 1)
    parsed = yaml.safe_load(value)
    if isinstance(parsed, list):
        return name.strip(), [float(v) for v in parsed]
    if isinstance(parsed, str):  # YAML 1.1 reads `1e-4` (no dot) as a string: a number is meant
        with contextlib.suppress(ValueError):
            return name.strip(), float(parsed)
    return name.strip(), parsed


def params_for(mode: str, params: dict[str, Any]) -> dict[str, Any]:
    """The parameters that apply to `mode`: common ones, and `<mode>.<name>` or bare names it knows."""
    known = {f for f in modes.params_class(mode).__dataclass_fields__}
    out: dict[str, Any] = {}
    for key, value in params.items():
        prefix, _, name = key.rpartition(".")
        if prefix and prefix != mode:
            continue
        if (name if prefix else key) in known:
            out[name if prefix else key] = value
    return out


def run_mode(imu: ImuSeries, mode: str, params: dict[str, Any] | None = None) -> Estimate:
    """Estimates of `mode` (or the inclinometer) over the whole series: the core's `Estimate` record. The
    inclinometer's has the common parameters, and NaN for what it does not estimate (bias, covariance)."""
    params = params or {}
    if mode == "inclinometer":
        common = CommonParams(**{k: v for k, v in params.items() if k in COMMON_FIELDS})
        roll, pitch = roll_pitch_from_accel(imu.accel - np.asarray(common.accel_bias, dtype=float), common.imu_frame)
        n = len(imu.t)
        return Estimate(
            t=imu.t,
            quaternion=tilt_quaternion(roll, pitch, common.imu_frame),
            roll=roll,
            pitch=pitch,
            gyro_bias=np.full((n, 3), np.nan),
            tilt_covariance=np.full((n, 2, 2), np.nan),
            status=np.where(
                np.isfinite(roll) & np.isfinite(pitch), SampleStatus.UPDATED, SampleStatus.NOT_FINITE
            ).astype(np.int8),
            mode=mode,
            params=common,
        )
    if mode not in modes.names():
        raise ValueError(f"mode {mode!r}: must be one of {', '.join(RUNNABLE)}")
    return estimate(imu.t, imu.gyro, imu.accel, mode=mode, **params_for(mode, params))
