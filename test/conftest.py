"""Test session setup: every ROS process of the tests stays on loopback, in a domain of its own; every
test carries a `core` or `ros` marker.

ROS_DOMAIN_ID is chosen from the pid in 41..60 (the range of the ROS package's tests on this
machine), ROS_LOG_DIR is a temporary folder, discovery is limited to localhost. Subprocesses
(the installed nodes, play, record) inherit the same environment.
"""

from __future__ import annotations

import os
import tempfile

import pytest

LAYER_MARKERS = ("core", "ros")


def pytest_configure(config) -> None:
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(41 + os.getpid() % 20))
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="uav_attitude_est_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)


def pytest_collection_modifyitems(config, items) -> None:
    """Every test says what it needs (markers registered in setup.cfg): `core` or `ros`."""
    unmarked = sorted(
        {item.nodeid.split("::")[0] for item in items if not any(item.get_closest_marker(m) for m in LAYER_MARKERS)}
    )
    if unmarked:
        raise pytest.UsageError(
            f"tests without a `core` or `ros` marker (add `pytestmark = pytest.mark.core` or `.ros`): {unmarked}"
        )
