"""Test session setup: every ROS process of the tests stays on loopback, in a domain of its own.

ROS_DOMAIN_ID is chosen from the pid in 41..60 (the range of the ROS package's tests on this
machine), ROS_LOG_DIR is a temporary folder, discovery is limited to localhost. Subprocesses
(the installed nodes, play, record) inherit the same environment.
"""

from __future__ import annotations

import os
import tempfile


def pytest_configure(config) -> None:
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_DOMAIN_ID", str(41 + os.getpid() % 20))
    os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="uav_attitude_est_ros_log_")
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
