"""`evaluate` returns an attitude error that was injected into a bag, with and without offset removal."""

import json
from pathlib import Path

import numpy as np
import pytest

from uav_attitude_est.analysis.evaluation import Pairs, attitude_errors, pair_by_stamp, tilt_offset
from uav_attitude_est.core.frames import FLU_FROM_FRD
from uav_attitude_est.core.rotations import (
    quaternion_conjugate,
    quaternion_multiply,
    roll_pitch_from_quaternion,
    tilt_quaternion,
)
from uav_attitude_est.data.bags import read_imu, read_quaternions, write_bag
from uav_attitude_est.data.groundtruth import write_description
from uav_attitude_est.data.topics import IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.tools.cli import main

pytestmark = pytest.mark.core

BAGS = Path(__file__).resolve().parent.parent / "bags"


def _bag_with_estimates(tmp_path, source, estimates, frame):
    imu = read_imu(source)
    t_ref, q_ref = read_quaternions(source, REFERENCE_TOPIC)
    path = tmp_path / "with_estimates"
    write_bag(path, imu={IMU_TOPIC: imu}, quaternions={REFERENCE_TOPIC: (t_ref, q_ref), **estimates(t_ref, q_ref)})
    write_description(path, {"imu_frame": frame})
    return path


def _evaluate(capsys, *args):
    assert main(["evaluate", *map(str, args), "--json"]) == 0
    return {r["topic"]: r for r in json.loads(capsys.readouterr().out)["results"]}


@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_a_constant_roll_error_is_returned_and_removed(tmp_path, capsys, frame):
    def estimates(t, q):
        # 2 deg more roll and 1 deg more pitch in the IMU frame (a calibration offset, seed 2.1.6)
        error = tilt_quaternion(np.radians(2.0), np.radians(1.0), frame)
        if frame == "frd":  # the rotation itself, in FRD axes (not the FRD IMU's attitude, which includes the flip)
            error = quaternion_multiply(quaternion_conjugate(FLU_FROM_FRD), error)
        return {"/est/offset": (t, quaternion_multiply(q, error)), "/est/exact": (t, q)}

    bag = _bag_with_estimates(tmp_path, BAGS / f"sim_E_{frame}", estimates, frame)
    rows = _evaluate(capsys, bag)
    assert set(rows) == {"/est/offset", "/est/exact"}
    assert rows["/est/exact"]["inclination_max"] < 1e-5
    off = rows["/est/offset"]
    # roll/pitch errors of a body-frame offset change a little with the attitude (E rolls to 10 deg)
    assert off["roll_rmse"] == pytest.approx(2.0, abs=0.05)
    assert off["pitch_rmse"] == pytest.approx(1.0, abs=0.05)
    assert off["inclination_rmse"] == pytest.approx(
        np.degrees(np.arccos(np.cos(np.radians(2)) * np.cos(np.radians(1)))), abs=0.01
    )
    assert off["samples"] == 4000
    removed = _evaluate(capsys, bag, "--remove-offset")["/est/offset"]
    assert removed["inclination_max"] < 1e-4
    assert removed["offset_roll"] == pytest.approx(2.0, abs=1e-4)
    assert removed["offset_pitch"] == pytest.approx(1.0, abs=1e-4)


def test_a_varying_error_warmup_and_stamp_tolerance(tmp_path, capsys):
    def estimates(t, q):
        rel = t - t[0]
        amplitude = np.radians(np.where(rel < 5.0, 20.0, 3.0))  # large during a 5 s "warm-up"
        error = tilt_quaternion(amplitude * np.sin(2 * np.pi * rel / 4.0), np.zeros_like(rel), "flu")
        return {
            "/est/sine": (t, quaternion_multiply(q, error)),
            "/est/late": (t + 0.0004, q),  # within the default 1 ms tolerance: paired
            "/est/far": (t + 0.004, q),  # 4 ms off at 100 Hz: no reference stamp within 1 ms
        }

    bag = _bag_with_estimates(tmp_path, BAGS / "sim_C_flu", estimates, "flu")
    rows = _evaluate(capsys, bag, "--warmup", 5.0, "--estimate-topics", "/est/sine", "/est/late")
    assert rows["/est/sine"]["roll_rmse"] == pytest.approx(3.0 / np.sqrt(2), rel=0.01)
    assert rows["/est/sine"]["roll_max"] == pytest.approx(3.0, rel=0.001)
    assert rows["/est/sine"]["pitch_max"] < 1e-6
    assert rows["/est/sine"]["samples"] == 5500
    assert rows["/est/late"]["samples"] == 5500 and rows["/est/late"]["inclination_max"] < 1e-6
    assert main(["evaluate", str(bag), "--estimate-topics", "/est/far"]) == 1
    assert "no sample within" in capsys.readouterr().err


def test_missing_reference_and_mask_are_not_scored():
    t = np.arange(10.0)
    q_ref = np.tile([0.0, 0.0, 0.0, 1.0], (10, 1))
    q_ref[3] = np.nan
    mask = np.ones(10, dtype=bool)
    mask[:2] = False
    wrong = quaternion_multiply(q_ref, tilt_quaternion(0.5, 0.0))
    pairs = pair_by_stamp(t, np.where(np.isnan(wrong), 0, wrong), t, q_ref, score_mask=mask)
    assert list(pairs.t) == [2, 4, 5, 6, 7, 8, 9]
    errors = attitude_errors("x", pairs)
    assert errors.roll_max == pytest.approx(np.degrees(0.5))


def test_offset_of_a_level_vehicle_stays_a_tilt():
    # a vehicle that never moves: the rotation about "up" is not observed; the prior keeps it at zero
    q_ref = np.tile(tilt_quaternion(0.1, -0.05), (50, 1))
    q_est = quaternion_multiply(q_ref, tilt_quaternion(0.02, 0.01))
    offset = tilt_offset(q_est, q_ref)
    roll, pitch = roll_pitch_from_quaternion(offset)
    # one direction pair leaves a family of rotations: roll and pitch of O are only near the injected ones
    assert roll == pytest.approx(0.02, abs=5e-4) and pitch == pytest.approx(0.01, abs=5e-4)
    assert 2 * np.arccos(abs(offset[3])) < 0.025  # no spurious turn about the unobserved axis
    pairs = Pairs(np.arange(50.0), q_est, q_ref)
    assert attitude_errors("x", pairs, offset=True).inclination_max < 1e-3


def test_run_modes_on_the_bundled_real_bag(capsys):
    bag = BAGS / "dfjimu_data_2D_01_imu1"
    assert main(["evaluate", str(bag), "--run", "batista", "inclinometer"]) == 0
    out = capsys.readouterr().out
    assert "run:batista" in out and "run:inclinometer" in out and "incl rmse" in out
    rows = _evaluate(capsys, bag, "--run", "batista", "inclinometer")
    # the filter beats the accelerometer alone on a moving body
    assert rows["run:batista"]["inclination_rmse"] < rows["run:inclinometer"]["inclination_rmse"]
    assert rows["run:batista"]["inclination_rmse"] < 5.0


def test_warmup_runs_from_the_first_estimate_not_the_first_scored_sample():
    t = np.arange(100.0)
    q = np.tile([0.0, 0.0, 0.0, 1.0], (100, 1))
    mask = t >= 40  # e.g. BROAD's movement phase starts late
    pairs = pair_by_stamp(t, q, t, q, score_mask=mask)
    assert attitude_errors("x", pairs, warmup=10.0, t_start=0.0).samples == 60
    assert attitude_errors("x", pairs, warmup=10.0).samples == 50  # without t_start: from the first pair
