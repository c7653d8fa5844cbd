"""The real `ros2` command line in tests: where it is, a colcon build of the package, its environment.

`ros2` and `launch` are not on PyPI: these tests run where both can be found (a ROS 2 Jazzy install,
or the virtual environment of the ROS 2 command line built from its sources) and are skipped,
saying so, everywhere else (CI).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "uav_attitude_est"
ROS2 = shutil.which("ros2")

needs_ros2 = pytest.mark.skipif(
    ROS2 is None or importlib.util.find_spec("launch_ros") is None,
    reason="needs the ros2 command line and launch_ros (a ROS 2 install; not on PyPI, so not in CI)",
)


def colcon_install(base: Path) -> Path:
    """`colcon build` of this repository into `base`; the install space."""
    colcon = Path(sys.executable).parent / "colcon"
    argv = [str(colcon) if colcon.exists() else "colcon", "--log-base", str(base / "log"), "build"]
    argv += ["--paths", str(ROOT), "--build-base", str(base / "build"), "--install-base", str(base / "install")]
    result = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=base)
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"Finished <<< {PACKAGE}" in result.stdout
    return base / "install"


def install_env(install: Path) -> dict[str, str]:
    """The environment `source install/setup.sh` gives, as colcon wrote it."""
    script = f". {install / 'setup.sh'} && env -0"
    out = subprocess.run(["sh", "-c", script], capture_output=True, check=True, env=dict(os.environ)).stdout
    return dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)


def ros2(env: dict[str, str], *args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """One `ros2 ...` command to its end; the completed process (output as text)."""
    return subprocess.run([ROS2, *args], capture_output=True, text=True, env=env, timeout=timeout)
