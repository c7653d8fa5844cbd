"""uav_attitude_est: roll, pitch and gyro bias of a UAV from its IMU (ROS 2 Jazzy package).

The batch API: `estimate(t, gyro, accel, mode='batista', **params)`; per sample:
`make_filter(mode, **params).update(t, gyro, accel)`. Each sample gets a `SampleStatus` (taken,
correction skipped and why, re-initialised, refused and why): `Estimate.status`. See the README.
"""

from uav_attitude_est.core import modes
from uav_attitude_est.core.api import AttitudeFilter, Estimate, estimate, make_filter
from uav_attitude_est.core.modes import make_params
from uav_attitude_est.core.status import SampleStatus

MODES = modes.names()  # the built-in modes; `uav_attitude_est.core.modes.names()` also lists registered ones

__all__ = ["MODES", "AttitudeFilter", "Estimate", "estimate", "make_filter", "make_params", "SampleStatus"]
