"""`tune`: fitting a mode's noise parameters to bags with a reference, and the params file it writes."""

import contextlib
import io
import json
import warnings
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from uav_attitude_est import estimate
from uav_attitude_est.analysis import tuning
from uav_attitude_est.analysis.evaluation import attitude_errors, pair_by_stamp
from uav_attitude_est.core.modes import params_class
from uav_attitude_est.data.bags import read_imu, read_quaternions
from uav_attitude_est.data.params_files import load_params_file
from uav_attitude_est.data.topics import REFERENCE_TOPIC
from uav_attitude_est.tools.cli import main

BAGS = Path(__file__).resolve().parents[1] / "bags"
# The seed's pitch manoeuvre (Experiment D, simulated with Experiment C's sensor noise): altitude held, so the
# accelerometer reads the thrust, tilted with the vehicle; a filter that trusts it follows the thrust
# direction, not gravity. The roll manoeuvre (E) is the same physics about the other axis: held out.
FIT_BAG, HOLDOUT_BAG = BAGS / "sim_D_flu", BAGS / "sim_E_flu"
BAD_START = "accel_noise=1e-4"  # 1000 times below the default: the accelerometer trusted through the manoeuvre


def tune(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["tune", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> tuple[dict, Path]:
    """One fit from the bad start (the JSON report and the params file), shared by the tests below."""
    out = tmp_path_factory.mktemp("tune") / "tuned.yaml"
    stdout = io.StringIO()  # capsys is per test: the module's one fit reads its JSON here
    with contextlib.redirect_stdout(stdout):
        code = main(
            ["tune", str(FIT_BAG), "--holdout", str(HOLDOUT_BAG), "--param", BAD_START, "--out", str(out)]
            + ["--max-evaluations", "40", "--json"]
        )
    assert code == 0
    return json.loads(stdout.getvalue()), out


@pytest.mark.core
def test_the_fit_lowers_the_error_of_a_bad_start_on_the_fitted_and_the_held_out_bag(tuned):
    report, _ = tuned
    assert report["fitted"] == ["gravity_process_noise", "bias_process_noise", "accel_noise"]
    assert report["evaluations"] <= 40
    fit_row, holdout_row = report["bags"]
    assert (fit_row["role"], holdout_row["role"]) == ("fit", "holdout")
    # measured: fitted 6.92 -> 3.93 deg, held out 6.60 -> 3.86 deg (the defaults: 4.30 and 4.24)
    assert fit_row["tuned"] < 0.8 * fit_row["start"]
    assert holdout_row["tuned"] < 0.85 * holdout_row["start"]
    # the start, 1e-4, and the fit's accel_noise moved up by decades (towards trusting the gyro;
    # measured 7.3e-3, with gravity_process_noise down from 1e-4 to 2.4e-7)
    assert report["start"]["accel_noise"] == 1e-4
    assert report["tuned"]["accel_noise"] >= 1e-3
    assert report["mean"]["fit"]["tuned"] == fit_row["tuned"]
    assert report["mean"]["holdout"]["defaults"] == holdout_row["defaults"]


@pytest.mark.core
def test_the_defaults_column_is_what_evaluate_reports(tuned, capsys):
    report, _ = tuned
    assert main(["evaluate", str(FIT_BAG), "--run", "batista", "--json"]) == 0
    evaluated = json.loads(capsys.readouterr().out)["results"][0]
    assert report["bags"][0]["defaults"] == evaluated["inclination_rmse"]
    assert report["bags"][0]["samples"] == evaluated["samples"]


@pytest.mark.ros  # the node itself, in process
def test_the_node_takes_the_params_file_and_its_values_reproduce_the_reported_error(tuned):
    from ros_harness import Harness, assert_parameters

    from uav_attitude_est.nodes.kf_estimator import KfEstimator
    from uav_attitude_est.nodes.kf_handler import SPECS

    report, out = tuned
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no parameter the node does not have
        values = load_params_file(out, "kf_estimator", [s.name for s in SPECS])
    loaded = Harness(args=["--ros-args", "--params-file", str(out)])  # as `ros2 run ... --params-file`
    try:
        node = KfEstimator(context=loaded.context)
        assert_parameters(node, values)
        assert node.config.mode == "batista"
        params = node.config.params["batista"]
        node.destroy_node()
    finally:
        loaded.close()
    for name, value in report["tuned"].items():
        assert getattr(params, name) == value
    imu = read_imu(FIT_BAG)
    t_ref, q_ref = read_quaternions(FIT_BAG, REFERENCE_TOPIC)
    est = estimate(imu.t, imu.gyro, imu.accel, mode="batista", **asdict(params))
    errors = attitude_errors("fit", pair_by_stamp(est.t, est.quaternion, t_ref, q_ref), "flu")
    assert errors.inclination_rmse == pytest.approx(report["bags"][0]["tuned"], rel=1e-12)


@pytest.mark.core
def test_the_table_names_bags_parameters_and_means(tmp_path, capsys):
    code, out, err = tune(
        capsys,
        FIT_BAG,
        "--holdout",
        HOLDOUT_BAG,
        "--params",
        "accel_noise",
        "--max-evaluations",
        "6",
        "--out",
        tmp_path / "t.yaml",
    )
    assert code == 0, err
    assert "fitting accel_noise on 1 bag(s) (1 held out)" in out
    assert "batista.accel_noise" in out
    assert "mean of the fitted bags" in out and "mean of the held-out bags" in out
    assert "6 evaluations (limit 6" in out
    assert out.rstrip().endswith(f"tune: wrote {tmp_path / 't.yaml'}")


@pytest.mark.core
def test_a_bag_without_a_reference_is_refused_in_one_line(tmp_path, capsys):
    code, out, err = tune(capsys, BAGS / "px4_sample", "--out", tmp_path / "t.yaml")
    assert code == 1 and out == ""
    assert err.count("\n") == 1
    assert "no reference orientation '/ground_truth/orientation'" in err and "autopilot's estimate" in err
    assert not (tmp_path / "t.yaml").exists()


@pytest.mark.core
def test_an_existing_output_is_refused_unless_forced(tmp_path, capsys):
    out = tmp_path / "t.yaml"
    out.write_text("mine\n")
    code, _, err = tune(capsys, FIT_BAG, "--max-evaluations", "2", "--out", out)
    assert code == 1 and "exists already (use --force" in err
    assert out.read_text() == "mine\n"
    code, _, err = tune(capsys, FIT_BAG, "--max-evaluations", "2", "--out", out, "--force")
    assert code == 0, err
    assert "ros__parameters" in out.read_text()
    assert list(tmp_path.iterdir()) == [out]  # written in place of the old one, no staging left


@pytest.mark.core
@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--params", "accel_lowpass_time"], "cannot be fitted in mode 'batista'; fittable:"),
        (["--params", "measurement_noise"], "cannot be fitted in mode 'batista'"),
        (["--holdout", str(FIT_BAG)], "both fitted and held out"),
        (["--decades", "0"], "decades = 0.0: must be > 0"),
        (["--max-evaluations", "0"], "max_evaluations = 0: must be >= 1"),
        (["--param", "accel_disturbance_scale=0", "--params", "accel_disturbance_scale"], "needs a start > 0"),
    ],
)
def test_wrong_requests_are_refused(tmp_path, capsys, args, message):
    code, _, err = tune(capsys, FIT_BAG, "--out", tmp_path / "t.yaml", *args)
    assert code == 1 and message in err


@pytest.mark.core
def test_what_is_fitted_and_where_it_may_go():
    assert tuning.default_fitted("scalar") == ("angle_process_noise", "measurement_noise")
    assert tuning.default_fitted("augmented") == ("angle_process_noise", "measurement_noise", "bias_process_noise")
    assert tuning.default_fitted("batista") == ("gravity_process_noise", "bias_process_noise", "accel_noise")
    # by --params, not by default: initial variances, and settings whose 0 means off (searched from > 0)
    assert {"initial_bias_variance", "accel_disturbance_scale"} <= set(tuning.fittable("batista"))
    assert tuning.check_fitted("batista", ["batista.accel_noise", "accel_noise"]) == ("accel_noise",)
    assert tuning.log_bounds("batista", "accel_noise", 0.1, 3.0) == (-3.0, 3.0)  # > 0 only: the decades bound


@pytest.mark.core
def test_a_list_parameter_is_scaled_as_a_whole(tmp_path, capsys):
    code, out, err = tune(
        capsys,
        FIT_BAG,
        "--mode",
        "scalar",
        "--param",
        "measurement_noise=[1e-4,4e-4]",
        "--params",
        "measurement_noise",
        "--max-evaluations",
        "8",
        "--out",
        tmp_path / "s.yaml",
        "--json",
    )
    assert code == 0, err
    tuned = json.loads(out)["tuned"]["measurement_noise"]
    assert tuned[1] / tuned[0] == pytest.approx(4.0, rel=1e-3)  # the axes' ratio kept (4 significant digits)
    assert np.isfinite(tuned).all()


@pytest.mark.core
def test_a_number_without_a_dot_is_a_number_on_the_command_line():
    from uav_attitude_est.analysis.runs import parse_param

    assert parse_param("accel_noise=1e-4") == ("accel_noise", 1e-4)  # YAML 1.1 alone reads it as a string
    assert parse_param("imu_frame=frd") == ("imu_frame", "frd")


@pytest.mark.core
def test_a_start_params_file_sets_the_start_and_its_other_values_are_kept(tmp_path, capsys):
    start = tmp_path / "start.yaml"
    start.write_text(
        "kf_estimator:\n  ros__parameters:\n    mode: batista\n    frame_id: map\n    accel_lowpass_time: 2.0\n"
        "    batista:\n      accel_noise: 0.5\n"
    )
    out = tmp_path / "t.yaml"
    code, text, err = tune(capsys, FIT_BAG, "--params-file", start, "--max-evaluations", "4", "--out", out, "--json")
    assert code == 0, err
    report = json.loads(text)
    assert report["start"]["accel_noise"] == 0.5
    assert {"defaults", "start", "tuned"} <= set(report["bags"][0])
    values = load_params_file(out, "kf_estimator")
    assert values["frame_id"] == "map" and values["accel_lowpass_time"] == 2.0  # not fitted: as the start had them
    default = params_class("batista").initial_bias_variance
    assert values["batista.initial_bias_variance"] == default  # not in the start file: the package default


@pytest.mark.core
def test_a_parameter_that_ends_at_the_edge_of_its_range_is_named(tmp_path, capsys):
    # on the manoeuvre the accelerometer misleads: the fit trusts it less and less, up to the edge
    args = ["--params", "accel_noise", "--decades", "1", "--max-evaluations", "16", "--out", tmp_path / "t.yaml"]
    code, out, err = tune(capsys, FIT_BAG, *args, "--json")
    assert code == 0, err
    report = json.loads(out)
    edge = params_class("batista")().accel_noise * 10.0  # the default times 10^1
    assert report["at_bound"] == ["accel_noise"] and report["tuned"]["accel_noise"] == pytest.approx(edge, rel=1e-12)
    code, out, err = tune(capsys, FIT_BAG, *args, "--force")
    assert "accel_noise ended at the edge of the search range (1 decades" in out
