"""Inclinometer (eqs. 1-2), frames (REP-103 FLU, the seed's FRD) and the inclination error."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est.core import kinematics
from uav_attitude_est.core.frames import FLU_FROM_FRD, FLU_FROM_FRD_MATRIX, attitude_in_frame, vectors_in_frame
from uav_attitude_est.core.inclinometer import accel_bias_from_window, level_gravity_reading, roll_pitch_from_accel
from uav_attitude_est.core.rotations import (
    inclination_error,
    quaternion_multiply,
    roll_pitch_from_quaternion,
    rotate_to_imu,
    tilt_quaternion,
)

pytestmark = pytest.mark.core

G = 9.80665
rng = np.random.default_rng(7)
ROLL = rng.uniform(-np.pi, np.pi, 500)
PITCH = rng.uniform(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3, 500)


def test_flu_inclinometer_over_the_full_range():
    # At rest an FLU accelerometer reads R^T [0, 0, g] (REP-145: +g on z when level).
    q = Rotation.from_euler("ZYX", np.stack([rng.uniform(-3, 3, 500), PITCH, ROLL], -1))
    roll, pitch = roll_pitch_from_accel(q.inv().apply([0, 0, G]))
    np.testing.assert_allclose(roll, ROLL, atol=1e-9)
    np.testing.assert_allclose(pitch, PITCH, atol=1e-9)


def test_frd_inclinometer_is_the_seeds_eq_1():
    # Eq. (1): a = -g [-sin(pitch), cos(pitch) sin(roll), cos(pitch) cos(roll)] in FRD.
    accel = -G * np.stack([-np.sin(PITCH), np.cos(PITCH) * np.sin(ROLL), np.cos(PITCH) * np.cos(ROLL)], -1)
    roll, pitch = roll_pitch_from_accel(accel, "frd")
    np.testing.assert_allclose(roll, ROLL, atol=1e-9)
    np.testing.assert_allclose(pitch, PITCH, atol=1e-9)
    # and it agrees with eq. (2) where arctan is defined
    near_hover = np.abs(ROLL) < 1.0
    np.testing.assert_allclose(pitch[near_hover], np.arcsin(accel[near_hover, 0] / G), atol=1e-9)
    np.testing.assert_allclose(roll[near_hover], np.arctan(accel[near_hover, 1] / accel[near_hover, 2]), atol=1e-9)


def test_inclinometer_never_divides_by_zero():
    roll, pitch = roll_pitch_from_accel(np.zeros((2, 3)))
    assert np.all(roll == 0) and np.all(pitch == 0)
    _, pitch_up = roll_pitch_from_accel([-G, 0.0, 0.0])  # nose straight down in FLU: pitch +90 deg
    assert pitch_up == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_tilt_quaternion_round_trip_and_accelerometer(frame):
    q = tilt_quaternion(ROLL, PITCH, frame)
    roll, pitch = roll_pitch_from_quaternion(q, frame)
    np.testing.assert_allclose(roll, ROLL, atol=1e-9)
    np.testing.assert_allclose(pitch, PITCH, atol=1e-9)
    # what the accelerometer of that IMU reads at rest gives the same angles
    np.testing.assert_allclose(roll_pitch_from_accel(rotate_to_imu(q, [0, 0, G]), frame)[1], PITCH, atol=1e-9)


def test_frd_quaternion_is_flu_turned_about_x():
    q_flu = tilt_quaternion(ROLL, PITCH, "flu")
    q_frd = tilt_quaternion(ROLL, -PITCH, "frd")  # same body: FRD pitch is minus FLU pitch
    np.testing.assert_allclose(q_frd, quaternion_multiply(q_flu, FLU_FROM_FRD), atol=1e-12)
    level = tilt_quaternion(0.0, 0.0, "frd")
    np.testing.assert_allclose(rotate_to_imu(level, [0, 0, G]), [0, 0, -G], atol=1e-12)  # FRD reads -g on z


def test_the_frames_matrix_and_quaternion_are_one_rotation():
    # 180 deg about x: the quaternion's rotation matrix is the axis flip, and an FRD IMU on the same body
    # reads the FLU readings flipped, whatever the attitude
    np.testing.assert_allclose(Rotation.from_quat(FLU_FROM_FRD).as_matrix(), FLU_FROM_FRD_MATRIX, atol=1e-15)
    q_flu = tilt_quaternion(ROLL, PITCH, "flu")
    up_flu = rotate_to_imu(q_flu, [0, 0, G])
    np.testing.assert_allclose(
        rotate_to_imu(attitude_in_frame(q_flu, "frd"), [0, 0, G]), vectors_in_frame(up_flu, "frd"), atol=1e-12
    )
    with pytest.raises(ValueError, match="imu_frame 'ned': must be 'flu' or 'frd'"):
        vectors_in_frame(up_flu, "ned")


def test_flu_quaternion_matches_scipy_zyx():
    expected = Rotation.from_euler("ZYX", np.stack([np.zeros(500), PITCH, ROLL], -1)).as_quat()
    np.testing.assert_allclose(tilt_quaternion(ROLL, PITCH), expected, atol=1e-12)


def test_inclination_error_ignores_heading():
    tilt = Rotation.from_euler("x", 0.1)
    for heading in (0.0, 1.0, -2.5):
        q_ref = (Rotation.from_euler("z", heading) * Rotation.from_euler("y", 0.3)).as_quat()
        q_est = (Rotation.from_euler("z", heading + 0.7) * tilt * Rotation.from_euler("y", 0.3)).as_quat()
        # a pure heading difference costs nothing; the tilt error is its angle
        assert inclination_error(q_est, q_ref) == pytest.approx(0.1, abs=1e-9)
        assert inclination_error(Rotation.from_euler("z", 0.7).as_quat(), [0, 0, 0, 1]) == pytest.approx(0, abs=1e-7)


@pytest.mark.parametrize("scale", [1.0005, 0.999, 1.02])
def test_inclination_error_does_not_depend_on_the_quaternions_norm(scale):
    # A recording's reference a little off the unit sphere (justa's: norm 1.00054) must score the same
    # tilt: unnormalised, 1.0005 cos(e/2) clips to 1 below e = 3.6 deg and scored such errors as zero.
    for tilt in (0.01, 0.05, 0.3):  # rad: 0.6, 2.9 and 17 deg
        q_est = Rotation.from_euler("x", tilt).as_quat()
        q_ref = scale * (Rotation.from_euler("z", 0.4) * Rotation.identity()).as_quat()
        assert inclination_error(q_est, q_ref) == pytest.approx(tilt, abs=1e-7)  # arccos near 1: 1e-8 rad
        assert inclination_error(scale * q_est, q_ref / scale) == pytest.approx(tilt, abs=1e-7)


@pytest.mark.parametrize("frame", ["flu", "frd"])
def test_bias_calibration_keeps_gravity(frame):
    # Section 1.4 with Experiment C's mean (FRD, m/s^2), converted for FLU.
    mean_c = np.array([-0.0108, -0.1491, -9.6202]) * ([1, 1, 1] if frame == "frd" else [1, -1, -1])
    bias = accel_bias_from_window(mean_c, frame, G)
    np.testing.assert_allclose(mean_c - bias, level_gravity_reading(frame, G))
    assert np.linalg.norm(mean_c - bias) == pytest.approx(G)


def _wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def test_angles_taken_from_a_nearby_direction_are_atan2s():
    # scalar and augmented take the predicted angles, and the innovations (eq. 2's angles minus the
    # predicted ones), from the angle between two nearby directions: by its series below a tangent of
    # 0.1, else by atan2 as eq. 2. Either way atan2's angle to rounding, across the threshold and the
    # roll's wrap at +-pi, at any length of the two vectors.
    n = 4000
    angle0 = rng.uniform(-np.pi, np.pi, n)
    turn = np.concatenate([rng.uniform(-0.12, 0.12, n // 2), rng.uniform(-np.pi, np.pi, n // 2)])
    length0, length = rng.uniform(0.1, 20.0, n), rng.uniform(0.1, 20.0, n)
    y0, x0 = length0 * np.sin(angle0), length0 * np.cos(angle0)
    y, x = length * np.sin(angle0 + turn), length * np.cos(angle0 + turn)
    expected = np.arctan2(y, x)
    near = np.array([kinematics.atan2_near(*args) for args in zip(y, x, angle0, y0, x0, strict=True)])
    between = np.array([kinematics.angle_between(*args) for args in zip(y, x, angle0, y0, x0, strict=True)])
    assert np.abs(_wrap(near - expected)).max() < 2e-15
    assert np.abs(_wrap(between - (expected - angle0))).max() < 2e-15
    assert np.all((-np.pi <= between) & (between < np.pi))
    # an accelerometer along x alone: eq. 2's roll is atan2(0, 0) = 0, whatever the predicted roll
    assert kinematics.angle_between(0.0, 0.0, 0.3, np.sin(0.3), np.cos(0.3)) == pytest.approx(-0.3, abs=1e-16)
