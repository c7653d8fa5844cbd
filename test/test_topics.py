"""Topic names have one home (`data.topics`); the launch files, which cannot all import it (XML), are checked
against it: they remap the nodes' input and default it to the bag topic."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from uav_attitude_est.data.topics import IMU_INPUT, IMU_TOPIC, absolute

pytestmark = pytest.mark.core

LAUNCH = Path(__file__).resolve().parents[1] / "launch"


def test_absolute_names_are_those_of_a_node_in_the_root_namespace():
    assert IMU_TOPIC == absolute(IMU_INPUT) == "/imu/data_raw"


@pytest.mark.parametrize("name", sorted(p.name for p in LAUNCH.glob("*.launch.*")))
def test_launch_files_remap_the_input_the_nodes_subscribe(name):
    text = (LAUNCH / name).read_text()
    remapped = set(re.findall(r'remap from="([^"]+)"', text)) | set(
        re.findall(r'\("([^"]+)",\s*(?:imu_topic|LaunchConfiguration\("imu_topic"\))\)', text)
    )
    assert remapped == {IMU_INPUT}, f"{name} remaps {sorted(remapped)}"
    defaults = set(re.findall(r'"imu_topic", default_value="([^"]+)"', text)) | set(
        re.findall(r'<arg name="imu_topic" default="([^"]+)"', text)
    )
    assert defaults == {IMU_TOPIC}, f"{name}: imu_topic defaults to {sorted(defaults)}"
