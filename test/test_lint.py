"""Lint as a test, so that `colcon test` (pytest on a ROS install) and `scripts/test.sh` both run it:
`ruff check` and `ruff format --check` over the repository, with the version requirements.txt pins
(formatting differs between ruff versions)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[1]


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True)


def test_ruff_is_the_pinned_version():
    pinned = re.search(r"^ruff==([\d.]+)", (ROOT / "requirements.txt").read_text(), re.M)
    assert pinned, "requirements.txt pins no ruff version"
    installed = _ruff("--version")
    assert installed.returncode == 0, f"ruff is not installed: pip install ruff=={pinned.group(1)}"
    assert installed.stdout.split()[-1] == pinned.group(1), f"{installed.stdout.strip()}, pinned {pinned.group(1)}"


def test_ruff_check():
    result = _ruff("check", "--no-cache", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def test_ruff_format():
    result = _ruff("format", "--check", "--no-cache", ".")
    assert result.returncode == 0, result.stdout + result.stderr
