"""Test session setup: every ROS process of the tests stays on loopback, in a domain of its own; every
test carries a `core` or `ros` marker.

ROS_DOMAIN_ID is chosen from the pid in 41..60 (the range of the ROS package's tests on this
machine), ROS_LOG_DIR is a temporary folder, discovery is limited to localhost. Subprocesses
(the installed nodes, play, record) inherit the same environment.

When the tests collected include the smoother's, a process of its own compiles the three smoothers
(core/smoother.py) into numba's cache from the start of the session, at low priority, while the
first tests compile the causal filters: on an empty cache (a fresh clone) that compile, 38 s of CPU
on a loaded machine, is then done on the second core, and the tests that smooth (in this process, or
in replay's) load it from the cache, the same machine code (core/jit.py). Nothing is skipped or
changed: a test that smooths before it is done compiles as it would without it. Stopped at the end
of the session.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

import pytest

LAYER_MARKERS = ("core", "ros")
# the test files that smooth (estimate(smooth=True), replay --smooth), and the compile done for them
SMOOTHING_MODULES = {"test_smoother.py", "test_filters.py", "test_bag_tools.py"}
_COMPILE_SMOOTHERS = """
import os
os.nice(10)
import numpy as np
from uav_attitude_est.core import modes, smoother
t, gyro, accel = np.arange(50) * 0.01, np.zeros((50, 3)), np.tile((0.0, 0.0, 9.81), (50, 1))
for mode in ("augmented", "scalar", "batista"):  # the order the tests first smooth them in
    smoother.smooth(t, gyro, accel, mode, modes.get(mode).params())
"""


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


def pytest_collection_finish(session) -> None:
    if os.environ.get("NUMBA_DISABLE_JIT") or not any(item.path.name in SMOOTHING_MODULES for item in session.items):
        return
    session.config.smoother_compile = subprocess.Popen(
        [sys.executable, "-c", _COMPILE_SMOOTHERS], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )


def pytest_unconfigure(config) -> None:
    compile_process = getattr(config, "smoother_compile", None)
    if compile_process is not None and compile_process.poll() is None:
        compile_process.kill()
        compile_process.wait()
