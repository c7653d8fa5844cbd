"""Params files (issue 10): unknown keys are named in a warning (with the nearest known name), wrong types
fail naming the key and the type expected; in `replay` and in the nodes alike."""

from __future__ import annotations

import subprocess

import pytest
from processes import cli
from ros_harness import Harness, write_test_bag

from uav_attitude_est.data.params_files import UnknownParameterWarning, load_params_file
from uav_attitude_est.nodes.kf_estimator import KfEstimator
from uav_attitude_est.nodes.kf_handler import SPECS

pytestmark = pytest.mark.ros


def _params(tmp_path, body: str):
    path = tmp_path / "params.yaml"
    path.write_text("kf_estimator:\n  ros__parameters:\n" + body)
    return path


def test_unknown_keys_warn_and_name_them(tmp_path):
    path = _params(tmp_path, "    mode: scalar\n    batista:\n      accel_nosie: 0.1\n    colour: red\n")
    with pytest.warns(UnknownParameterWarning) as caught:
        values = load_params_file(path, "kf_estimator", [s.name for s in SPECS])
    (message,) = [str(w.message) for w in caught]
    assert "unknown parameter(s), ignored: 'batista.accel_nosie' (did you mean 'batista.accel_noise'?)" in message
    assert "'colour'" in message and str(path) in message
    assert values["mode"] == "scalar"


@pytest.mark.parametrize(
    ("body", "error"),
    [
        ("    gravity: heavy\n", "parameter 'gravity' = 'heavy': must be a floating-point number"),
        ("    gyro_bias: 0.1\n", "parameter 'gyro_bias' = 0.1: must be a list of 3 floating-point numbers"),
        ("    mode: fast\n", "parameter 'mode' = 'fast': must be one of 'scalar', 'augmented', 'batista'"),
        ("    qos_depth: 1.5\n", "parameter 'qos_depth' = 1.5: must be an integer"),
    ],
)
def test_replay_wrong_types_name_the_key_and_the_type(tmp_path, body, error):
    bag = write_test_bag(tmp_path / "in", duration=1.0)
    result = subprocess.run(
        cli("replay", str(bag), str(tmp_path / "out"), "--params-file", str(_params(tmp_path, body))),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and error in result.stderr, result.stderr
    assert not (tmp_path / "out").exists()


def test_replay_warns_of_unknown_keys_and_runs(tmp_path):
    bag = write_test_bag(tmp_path / "in", duration=1.0)
    params = _params(tmp_path, "    scalar:\n      measurement_noise: [0.01, 0.02]\n    yaw_varience: 1.0\n")
    result = subprocess.run(
        cli("replay", str(bag), str(tmp_path / "out"), "--params-file", str(params)),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "warning: params file" in result.stderr and "'yaw_varience' (did you mean 'yaw_variance'?)" in result.stderr


def test_the_node_logs_unknown_parameters(tmp_path, capfd):
    params = _params(tmp_path, "    mode: scalar\n    yaw_varience: 1.0\n")
    harness = Harness(args=["--ros-args", "--params-file", str(params)])
    try:
        node = KfEstimator(context=harness.context)
        assert node.config.mode == "scalar"
        node.destroy_node()
    finally:
        harness.close()
    assert "'yaw_varience' (did you mean 'yaw_variance'?)" in capfd.readouterr().err
