"""The mode registry: every lister of modes reads it (the launch files' choices: test_launch.py),
every mode meets the contract, and a new mode is one new file and one registry line (a toy mode,
test/toy_mode.py, run through the batch API, the node's handler, the README tables, the
characterizer's parameters and the report's hooks)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uav_attitude_est.core import kinematics, modes

pytestmark = pytest.mark.ros  # the toy runs through the node's handler (rclpy messages)


@pytest.mark.parametrize("mode", modes.names())
def test_every_mode_declares_its_records_as_the_contract_says(mode):
    spec = modes.get(mode)
    common_state = [name for name, *_ in kinematics.INPUT_STATE_FIELDS]
    assert list(spec.state_dtype.names[: len(common_state)]) == common_state
    assert "cov" in spec.state_dtype.names
    assert spec.scratch_dtype.names[:3] == ("a_now", "w_mean", "a_mean")
    packed = spec.pack(spec.params())
    assert packed.dtype == spec.params_dtype and packed.shape == (1,)
    # every own field of the packed record is a parameter of the mode's record
    own = spec.params_dtype.names[len(kinematics.COMMON_PARAMS_FIELDS) :]
    assert set(own) <= set(spec.params.__dataclass_fields__)


def test_gyro_bias_is_packed_in_flu_axes_once():
    packed = modes.get("batista").pack(modes.make_params("batista", imu_frame="frd", gyro_bias=(0.1, 0.2, 0.3)))
    np.testing.assert_array_equal(packed["gyro_bias"][0], [0.1, -0.2, -0.3])


TOY_SCRIPT = """
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import toy_mode
from uav_attitude_est.core import modes
modes.register(toy_mode.SPEC)  # the one registry line

from geometry_msgs.msg import Vector3
from sensor_msgs.msg import Imu
from uav_attitude_est import estimate
from uav_attitude_est.core.stamps import stamp_to_seconds
from uav_attitude_est.core.stats import ImuWindowStats, noise_parameters
from uav_attitude_est.analysis.report import colour_of
from uav_attitude_est.nodes.kf_handler import KfHandler, kf_config, SPECS
from uav_attitude_est.tools.readme_tables import parameter_table

# level for 0.1 s, then a roll of 0.3 rad (accelerometer turned about x), 100 Hz; the node's stamps
stamps = [(k // 100, (k % 100) * 10_000_000) for k in range(200)]
t = np.array([stamp_to_seconds(*s) for s in stamps])
roll = np.where(t < 0.1, 0.0, 0.3)
accel = 9.81 * np.column_stack([np.zeros_like(t), np.sin(roll), np.cos(roll)])
est = estimate(t, np.zeros((200, 3)), accel, mode="toy", smoothing_time=0.5)

handler = KfHandler(kf_config({"mode": "toy", "toy.smoothing_time": 0.5}))
rolls = []
for k in range(200):
    msg = Imu(linear_acceleration=Vector3(x=0.0, y=float(accel[k, 1]), z=float(accel[k, 2])))
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamps[k]
    rolls.append(handler.handle(msg).roll_pitch.vector.x)

stats = ImuWindowStats()
for k in range(200):
    stats.add(t[k], np.zeros(3), accel[k])
print(json.dumps({
    "estimate_roll": est.roll.tolist(),
    "node_roll": rolls,
    "table": parameter_table(SPECS),
    "characterized": noise_parameters(stats)["toy.smoothing_time"],
    "colour": colour_of("toy"),
}))
"""


@pytest.fixture(scope="module")
def toy() -> dict:
    out = subprocess.run(
        [sys.executable, "-c", TOY_SCRIPT, str(Path(__file__).parent)], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.splitlines()[-1])


def test_a_registered_toy_mode_runs_through_estimate_as_its_file_says(toy):
    t = np.arange(200) * 0.01
    # first-order low-pass of a 0.3 rad step at t = 0.1 s, time constant 0.5 s: exact for a step
    expected = np.where(t < 0.1, 0.0, 0.3 * (1.0 - np.exp(-(t - 0.09) / 0.5)))
    np.testing.assert_allclose(toy["estimate_roll"], expected, atol=1e-12)


def test_a_registered_toy_mode_runs_in_the_node_handler_with_the_same_numbers(toy):
    np.testing.assert_array_equal(toy["node_roll"], toy["estimate_roll"])


def test_a_registered_toy_mode_has_its_parameters_in_the_readme_tables_and_characterizer(toy):
    assert "| `toy.smoothing_time` | double | 0.5 | s | > 0 | yes |" in toy["table"]
    assert "'toy'" in toy["table"]  # among the `mode` choices
    assert toy["characterized"] == pytest.approx(100 * 0.01)
    assert toy["colour"] == "tab:purple"
