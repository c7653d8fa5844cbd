"""The README and docs stand alone: they point to nothing outside the repository, and the files they
name exist (a reader of the repository has no seed folder, no design notes, no shared datasets folder)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", ROOT / "bags" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
OUTSIDE = ("DESIGN.md", "seed/", "/work/", "../shared", "shared/datasets")
# a file path in backticks, from the repository root (docs/x.md) or the package (core/api.py); paths inside
# a dataset's folder (mav0/imu0/sensor.yaml) or another project's (rosdep/python.yaml) are not this repository's
TOP = "docs|bags|benchmarks|test|config|launch|scripts|uav_attitude_est|core|data|sim|analysis|nodes|tools"
PATH = re.compile(rf"`((?:{TOP})/(?:[\w.-]+/)*[\w.-]+\.(?:py|md|yaml|xml|sh|txt|toml|cfg|json))`")


def _name(doc: Path) -> str:
    return str(doc.relative_to(ROOT))


@pytest.mark.parametrize("doc", DOCS, ids=_name)
def test_a_doc_points_nowhere_outside_the_repository(doc: Path) -> None:
    text = doc.read_text()
    found = [word for word in OUTSIDE if word in text]
    assert not found, f"{_name(doc)} refers to {found}, which a reader of the repository does not have"


@pytest.mark.parametrize("doc", DOCS, ids=_name)
def test_the_files_a_doc_names_exist(doc: Path) -> None:
    text = doc.read_text()
    named = {m.group(1) for m in PATH.finditer(text)}
    named |= {link for link in re.findall(r"\]\(([^)#:]+)\)", text)}  # relative markdown links
    missing = [p for p in sorted(named) if not any((base / p).exists() for base in (ROOT, ROOT / "uav_attitude_est"))]
    assert not missing, f"{_name(doc)} names files that do not exist: {missing}"


def test_the_report_is_cited_by_its_title():
    assert "Unmanned Aerial Vehicles — Lab 2 Report" in (ROOT / "README.md").read_text()
    assert "Unmanned Aerial Vehicles — Lab 2" in (ROOT / "docs" / "seed_report.md").read_text()
