"""uav_attitude_est: roll, pitch and gyro bias of a UAV from its IMU (ROS 2 Jazzy package).

The batch API: `estimate(t, gyro, accel, mode='batista', **params)`; per sample:
`make_filter(mode, **params).update(t, gyro, accel)`. Each sample gets a `SampleStatus` (taken,
correction skipped and why, re-initialised, refused and why): `Estimate.status`. See the README.

The names are imported at their first use (PEP 562), not with the package: a node's executable
imports `uav_attitude_est.nodes` before numpy and numba are loaded (nodes/__init__.py).
"""

import importlib
from typing import Any

_WHERE = {
    "MODES": "uav_attitude_est.core.modes",  # its BUILT_IN_MODES
    "AttitudeFilter": "uav_attitude_est.core.api",
    "Estimate": "uav_attitude_est.core.api",
    "estimate": "uav_attitude_est.core.api",
    "make_filter": "uav_attitude_est.core.api",
    "make_params": "uav_attitude_est.core.modes",
    "SampleStatus": "uav_attitude_est.core.status",
}

__all__ = ["MODES", "AttitudeFilter", "Estimate", "estimate", "make_filter", "make_params", "SampleStatus"]


def __getattr__(name: str) -> Any:
    """The package's API, imported on first use. MODES: the built-in modes
    (`uav_attitude_est.core.modes.names()` also lists registered ones)."""
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_WHERE[name]), "BUILT_IN_MODES" if name == "MODES" else name)
    globals()[name] = value
    return value
