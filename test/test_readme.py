"""The README's parameter tables are the ones generated from the parameter records."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from uav_attitude_est import MODES
from uav_attitude_est.core.modes import params_class
from uav_attitude_est.core.params import ros_parameter_name, rule_of
from uav_attitude_est.tools.readme_tables import BLOCK, SPECS_BY_NODE, render

pytestmark = pytest.mark.ros

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_parameter_tables_are_current():
    text = README.read_text()
    assert render(text) == text, "regenerate: python -m uav_attitude_est.tools.readme_tables README.md"
    assert sorted(m.group(2) for m in BLOCK.finditer(text)) == sorted(SPECS_BY_NODE)


def test_every_filter_field_of_every_mode_is_in_the_kf_estimator_table():
    block = next(m.group(3) for m in BLOCK.finditer(README.read_text()) if m.group(2) == "kf_estimator")
    for mode in MODES:
        for f in dataclasses.fields(params_class(mode)):
            name = ros_parameter_name(mode, f.name)
            row = next(line for line in block.splitlines() if line.startswith(f"| `{name}` |"))
            assert f"| {rule_of(f).unit or '-'} |" in row
            assert f.metadata["description"].replace("|", "\\|") in row
