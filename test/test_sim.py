"""Simulated experiments: physics of the motion, frames, determinism, and the characterizer on the bundled bags.

The characterizer (core ImuWindowStats), fed the bundled Experiment A, B, C bags over the seed's windows,
must give back the seed's section 1 means and covariance matrices within a few standard errors:
mean sigma_i / sqrt(n), covariance entry sqrt((S_ii S_jj + S_ij^2) / n).
"""

from pathlib import Path

import numpy as np
import pytest

from uav_attitude_est.core.frames import vectors_in_frame
from uav_attitude_est.core.rotations import quaternion_conjugate, quaternion_multiply, rotate_to_imu
from uav_attitude_est.core.stats import ImuWindowStats
from uav_attitude_est.data.bags import read_imu, read_quaternions, read_vectors
from uav_attitude_est.data.groundtruth import read_description
from uav_attitude_est.data.topics import GYRO_BIAS_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.sim.experiments import EXPERIMENTS, SENSORS_A, SENSORS_B, SENSORS_C, experiment
from uav_attitude_est.sim.simulate import simulate

pytestmark = pytest.mark.core

BAGS = Path(__file__).resolve().parent.parent / "bags"
K = 4.0  # standard errors


def _tolerances(cov, n):
    d = np.diag(cov)
    return K * np.sqrt(d / n), K * np.sqrt((np.outer(d, d) + cov**2) / n)


def test_records_hold_the_seeds_numbers():
    # a few entries typed again from seed section 1, against transcription slips in the records
    assert SENSORS_A.accel_mean[2] == -9.5263 and SENSORS_B.accel_mean[2] == -9.2861
    assert SENSORS_C.accel_mean[2] == -9.6202
    assert SENSORS_B.gyro_cov[0][1] == pytest.approx(-35.6570e-4) and SENSORS_C.accel_cov[1][1] == pytest.approx(
        63.0022e-4
    )
    assert SENSORS_A.gyro_bias[2] == 6.5445e-4
    for s in (SENSORS_A, SENSORS_B, SENSORS_C):
        for m in (s.accel_cov, s.gyro_cov):
            np.testing.assert_array_equal(np.asarray(m), np.asarray(m).T)


@pytest.mark.parametrize("name", ["A", "B", "C"])
@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_characterizer_reproduces_section_1_from_the_bundled_bags(name, frame):
    bag = BAGS / f"sim_{name}_{frame}"
    info = read_description(bag)
    assert info["imu_frame"] == frame
    imu = read_imu(bag)
    window = ImuWindowStats(*info["stats_window"], imu_frame=frame)
    for k in range(len(imu.t)):
        window.add(imu.t[k], imu.gyro[k], imu.accel[k])
    start, stop = EXPERIMENTS[name].stats_window
    assert abs(window.accel.count - (stop - start) * 100) <= 1  # the seed's window, at 100 Hz
    want = EXPERIMENTS[name].sensors.in_frame(frame)
    n = window.accel.count
    for got, mean, cov in (
        (window.accel, want.accel_mean, want.accel_cov),
        (window.gyro, want.gyro_bias, want.gyro_cov),
    ):
        cov = np.asarray(cov)
        mean_tol, cov_tol = _tolerances(cov, n)
        np.testing.assert_array_less(np.abs(got.mean - np.asarray(mean)), mean_tol)
        np.testing.assert_array_less(np.abs(got.covariance - cov), cov_tol)
    if frame == "flu":  # the seed's FRD means with y and z flipped
        assert np.sign(window.accel.mean[2]) == 1.0
    else:
        assert np.sign(window.accel.mean[2]) == -1.0


def test_the_tolerance_sees_the_correlations():
    # Experiment B's gyro x-y correlation (-35.7e-4) is far outside the tolerance of a diagonal model:
    # the test above would fail if the noise were drawn axis by axis.
    imu = read_imu(BAGS / "sim_B_frd")
    window = ImuWindowStats(*read_description(BAGS / "sim_B_frd")["stats_window"], imu_frame="frd")
    for k in range(len(imu.t)):
        window.add(imu.t[k], imu.gyro[k], imu.accel[k])
    cov = np.asarray(SENSORS_B.gyro_cov)
    _, cov_tol = _tolerances(np.diag(np.diag(cov)), window.gyro.count)
    assert abs(window.gyro.covariance[0, 1]) > 3 * cov_tol[0, 1]


def test_bundled_bags_carry_ground_truth_and_bias():
    bag = BAGS / "sim_D_frd"
    imu = read_imu(bag)
    t_q, q = read_quaternions(bag, REFERENCE_TOPIC)
    t_b, b = read_vectors(bag, GYRO_BIAS_TOPIC)
    np.testing.assert_array_equal(t_q, imu.t)
    np.testing.assert_array_equal(t_b, imu.t)
    np.testing.assert_allclose(b, np.broadcast_to(SENSORS_C.gyro_bias, b.shape))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert imu.frame_id == "imu_link"


@pytest.mark.parametrize("name", ["D", "E", "batista", "square"])
def test_gyro_is_the_derivative_of_the_true_attitude(name):
    run = simulate(experiment(name), rate=200.0, frame="flu", seed=3)
    q = run.imu.reference
    d = quaternion_multiply(quaternion_conjugate(q[:-1]), q[1:])  # body-frame increment k -> k+1
    rates = 2.0 * d[:, :3] / np.diff(run.imu.t)[:, None]  # small-angle rotation vector / dt
    mid = 0.5 * (run.motion.omega[:-1] + run.motion.omega[1:])
    smooth = np.ones(len(mid), dtype=bool)
    if name == "square":  # the rate jumps: skip the intervals that straddle a jump
        smooth = np.all(np.abs(np.diff(run.motion.omega, axis=0)) < 1e-9, axis=1)
    np.testing.assert_allclose(rates[smooth], mid[smooth], atol=2e-4)


@pytest.mark.parametrize("name", ["D", "E"])
def test_manoeuvres_are_physically_consistent(name):
    run = simulate(experiment(name), rate=100.0, frame="flu", seed=0)
    m = run.motion
    # the specific force is R^T (a - g_vec)
    np.testing.assert_allclose(
        m.specific_force, rotate_to_imu(m.q_world_imu, m.acceleration - [0, 0, -9.80665]), atol=1e-12
    )
    # altitude held: vertical acceleration zero; the vehicle tilts, accelerates and comes back to rest
    assert np.all(m.acceleration[:, 2] == 0.0)
    assert np.max(np.abs(m.velocity)) > 2.0
    np.testing.assert_allclose(m.velocity[-1], 0.0, atol=1e-9)
    # the thrust is along body z: the accelerometer does not see the tilt (seed 2.2.6)
    np.testing.assert_allclose(m.specific_force[:, :2], 0.0, atol=1e-12)
    tilt = np.degrees(np.arccos(rotate_to_imu(m.q_world_imu, [0, 0, 1])[:, 2]))
    assert tilt.max() == pytest.approx(10.0, abs=1e-6)


def test_frd_is_flu_turned_about_x():
    flu = simulate(experiment("E"), frame="flu", seed=5)
    frd = simulate(experiment("E"), frame="frd", seed=5)
    d = np.diag([1.0, -1.0, -1.0])  # stated here independently of core.frames: y and z flip
    np.testing.assert_allclose(frd.motion.specific_force, flu.motion.specific_force)  # motion itself in FLU
    np.testing.assert_allclose(frd.accel_bias, d @ flu.accel_bias, atol=1e-12)
    np.testing.assert_allclose(frd.gyro_bias, d @ flu.gyro_bias, atol=1e-15)
    # both ground truths map the IMU's reading of gravity onto world up
    for run in (flu, frd):
        up = rotate_to_imu(run.imu.reference, [0, 0, 1])
        clean = run.imu.accel - run.accel_bias
        cos = np.sum(up * clean, axis=1) / np.linalg.norm(clean, axis=1)
        assert np.median(cos) > 0.999
    # FRD level: z reads about -9.8
    assert frd.imu.accel[:400, 2].mean() == pytest.approx(-9.62, abs=0.05)


def test_deterministic_by_seed():
    a = simulate(experiment("batista"), seed=11)
    b = simulate(experiment("batista"), seed=11)
    c = simulate(experiment("batista"), seed=12)
    np.testing.assert_array_equal(a.imu.gyro, b.imu.gyro)
    np.testing.assert_array_equal(a.imu.accel, b.imu.accel)
    assert not np.array_equal(a.imu.gyro, c.imu.gyro)


def test_batista_and_linear_noise_levels():
    run = simulate(experiment("batista"), rate=100.0, frame="frd", seed=1)
    np.testing.assert_allclose(run.gyro_bias, np.radians([2.0, -3.0, 1.0]))
    gyro_noise = run.imu.gyro - vectors_in_frame(run.motion.omega, "frd") - run.gyro_bias
    np.testing.assert_allclose(gyro_noise.var(axis=0), 0.01 * np.pi / 180, rtol=0.1)
    accel_noise = run.imu.accel - vectors_in_frame(run.motion.specific_force, "frd")
    np.testing.assert_allclose(accel_noise.var(axis=0), 0.01, rtol=0.1)
    lin = simulate(experiment("sine"), rate=100.0, frame="flu", seed=1)
    from uav_attitude_est.core.inclinometer import roll_pitch_from_accel

    _, pitch = roll_pitch_from_accel(lin.imu.accel, "flu")
    true_pitch = np.arcsin(-rotate_to_imu(lin.imu.reference, [0, 0, 1])[:, 0])
    assert np.var(pitch - true_pitch) == pytest.approx(0.2, rel=0.1)
    np.testing.assert_allclose((lin.imu.gyro - lin.motion.omega).var(axis=0), 0.2, rtol=0.1)


def test_inclinometer_variance_of_experiment_c_matches_section_1_4():
    # Seed 1.4: over 20-60 s of Experiment C the inclinometer (after the accelerometer bias) has variance
    # 0.4418e-4 rad^2 in pitch and 0.6555e-4 rad^2 in roll; they follow from the accelerometer covariance of 1.3.
    bag = BAGS / "sim_C_frd"
    imu = read_imu(bag)
    window = ImuWindowStats(*read_description(bag)["stats_window"], imu_frame="frd", accel_bias=SENSORS_C.accel_bias())
    for k in range(len(imu.t)):
        window.add(imu.t[k], imu.gyro[k], imu.accel[k])
    variance = np.diag(window.roll_pitch.covariance)
    standard_error = variance * np.sqrt(2.0 / window.roll_pitch.count)
    np.testing.assert_array_less(np.abs(variance - [0.6555e-4, 0.4418e-4]), K * standard_error)


@pytest.mark.slow
def test_simulate_command_regenerates_the_bundled_bags(tmp_path, capsys):
    from uav_attitude_est.tools.cli import main

    out = tmp_path / "bags"
    assert main(["simulate", "A", "E", "--out", str(out), "--frame", "both", "--rate", "100", "--seed", "0"]) == 0
    for name in ("sim_A_flu", "sim_E_frd"):
        new, bundled = read_imu(out / name), read_imu(BAGS / name)
        np.testing.assert_array_equal(new.t, bundled.t)
        np.testing.assert_array_equal(new.gyro, bundled.gyro)
        np.testing.assert_array_equal(new.accel, bundled.accel)
        np.testing.assert_array_equal(
            read_quaternions(out / name, REFERENCE_TOPIC)[1], read_quaternions(BAGS / name, REFERENCE_TOPIC)[1]
        )
    assert main(["simulate", "A", "--out", str(out)]) == 1  # exists: not overwritten without --force
    assert "--force" in capsys.readouterr().err
    assert main(["simulate", "A", "--out", str(out), "--rate", "250", "--force"]) == 0
    t = read_imu(out / "sim_A_flu").t
    np.testing.assert_allclose(np.diff(t), 1 / 250, atol=1e-6)
    assert main(["simulate", "Z", "--out", str(out)]) == 2


def test_pitch_manoeuvre_signs_in_both_conventions():
    from uav_attitude_est.core.rotations import roll_pitch_from_quaternion

    flu = simulate(experiment("D"), frame="flu", seed=0)
    frd = simulate(experiment("D"), frame="frd", seed=0)
    _, pitch_flu = roll_pitch_from_quaternion(flu.imu.reference, "flu")
    _, pitch_frd = roll_pitch_from_quaternion(frd.imu.reference, "frd")
    np.testing.assert_allclose(pitch_frd, -pitch_flu, atol=1e-12)  # FRD (seed): pitch positive nose up
    first = int(np.argmax(np.abs(pitch_flu) > np.radians(9.9)))
    assert pitch_flu[first] > 0  # REP-103: nose down first...
    later = first + 100
    assert flu.motion.velocity[later, 0] > 0  # ...so the vehicle accelerates forward
