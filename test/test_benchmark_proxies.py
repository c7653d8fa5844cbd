"""benchmarks/proxies.py: the development recordings turned into recordings they are not (held-out proxies)."""

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.rotations import inclination_error, rotate_to_imu, tilt_quaternion
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers import Recording

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from proxies import MOUNTS, PROXIES, cut, mounted, reversed_in_time  # noqa: E402

pytestmark = pytest.mark.core

G = 9.80665


def _turning(seconds=6.0, rate=200.0, seed=0):
    """A body turning on a smooth random path, with a jittered clock (as justa's), a lost reference
    sample and a movement mask; each gyro sample the constant rate that takes the reference from the
    previous stamp to its own (the convention: sample k covers (t_{k-1}, t_k]), the accelerometer the
    gravity reading at its stamp plus noise."""
    rng = np.random.default_rng(seed)
    n = int(seconds * rate)
    t = np.cumsum(rng.uniform(0.7, 1.3, n)) / rate
    path = np.stack([np.sin(1.3 * t), 0.7 * np.sin(0.9 * t + 1.0), 2.0 * np.sin(0.4 * t)], axis=1)
    q = Rotation.from_rotvec(path)
    gyro = np.zeros((n, 3))
    gyro[1:] = (q[:-1].inv() * q[1:]).as_rotvec() / np.diff(t)[:, None]
    gyro[0] = gyro[1]
    accel = rotate_to_imu(q.as_quat(), [0.0, 0.0, G]) + rng.normal(0.0, 0.05, (n, 3))
    reference = q.as_quat()
    reference[n // 2] = np.nan
    movement = np.ones(n, bool)
    movement[: n // 10] = False
    imu = ImuSeries(t, gyro, accel, frame_id="imu", reference=reference)
    return Recording("r", "test", imu, "", "", None, movement=movement)


def _integrated(rec):
    """The attitude from the first reference sample, each gyro sample held over the interval ending at its stamp."""
    q = [Rotation.from_quat(rec.imu.reference[0])]
    for k in range(1, len(rec.imu.t)):
        q.append(q[-1] * Rotation.from_rotvec(rec.imu.gyro[k] * (rec.imu.t[k] - rec.imu.t[k - 1])))
    return Rotation.concatenate(q).as_quat()


def test_reversing_twice_gives_the_recording_back():
    rec = _turning()
    twice = reversed_in_time(reversed_in_time(rec))
    np.testing.assert_allclose(twice.imu.t, rec.imu.t, rtol=0, atol=1e-12)  # two float subtractions
    np.testing.assert_array_equal(twice.imu.gyro, rec.imu.gyro)
    np.testing.assert_array_equal(twice.imu.accel, rec.imu.accel)
    np.testing.assert_array_equal(twice.imu.reference, rec.imu.reference)
    np.testing.assert_array_equal(twice.movement, rec.movement)


def test_the_reversed_gyro_integrates_to_the_reversed_reference():
    # the gyro of the original takes the reference exactly from stamp to stamp; reversed, integrated
    # from the last attitude, it must retrace the path backwards: float rounding over 1200 steps (1e-9
    # rad; the rotation angle from its rotation vector, not inclination_error's arccos, good to 1e-7 only)
    rec = _turning()
    back = reversed_in_time(rec)
    assert np.all(np.diff(back.imu.t) > 0)
    np.testing.assert_allclose(back.imu.t[-1] - back.imu.t[0], rec.imu.t[-1] - rec.imu.t[0], atol=1e-12)
    known = np.all(np.isfinite(back.imu.reference), axis=1)
    assert not known.all()  # the lost sample moved with the others
    rotation = Rotation.from_quat(_integrated(back)[known]).inv() * Rotation.from_quat(back.imu.reference[known])
    assert np.max(rotation.magnitude()) < 1e-9
    # the accelerometer is gravity in the reversed reference frame (plus the same noise)
    residual = back.imu.accel[known] - rotate_to_imu(back.imu.reference[known], [0.0, 0.0, G])
    assert np.max(np.abs(residual)) < 0.05 * 6  # six sigma of the added noise
    np.testing.assert_array_equal(back.movement, rec.movement[::-1])


@pytest.mark.parametrize("angles", list(MOUNTS.values()))
def test_a_mount_turns_the_samples_and_the_reference_together(angles):
    # the mounted gyro integrates to the mounted reference, and the mounted accelerometer is gravity in it
    rec = _turning()
    turned = mounted(rec, Rotation.from_euler("ZYX", angles, degrees=True))
    known = np.all(np.isfinite(turned.imu.reference), axis=1)
    rotation = Rotation.from_quat(_integrated(turned)[known]).inv() * Rotation.from_quat(turned.imu.reference[known])
    assert np.max(rotation.magnitude()) < 1e-9
    residual = turned.imu.accel[known] - rotate_to_imu(turned.imu.reference[known], [0.0, 0.0, G])
    assert np.max(np.abs(residual)) < 0.05 * 6


@pytest.mark.parametrize("angles", list(MOUNTS.values()))
def test_the_inclinometers_error_is_unchanged_by_a_mount(angles):
    # The inclinometer (tilt from the accelerometer alone) knows nothing of the mount: its attitude is
    # the mounted IMU's up to a rotation about the vertical, which BROAD's inclination error removes.
    # So its error is the same on the mounted recording, sample by sample (float rounding: 1e-9 rad).
    rec = _turning()
    turned = mounted(rec, Rotation.from_euler("ZYX", angles, degrees=True))
    known = np.all(np.isfinite(rec.imu.reference), axis=1)

    def inclinometer_error(r):
        return inclination_error(tilt_quaternion(*roll_pitch_from_accel(r.imu.accel))[known], r.imu.reference[known])

    before, after = inclinometer_error(rec), inclinometer_error(turned)
    assert np.degrees(before.max()) > 0.1  # the noise gives it an error to keep
    np.testing.assert_allclose(after, before, atol=1e-9)


def test_the_mounts_are_realistic_tilts():
    # 15-30 deg tilts and a 90 deg yaw, no tilt of 90 deg: the mounted z axis stays within 40 deg of the old
    for angles in MOUNTS.values():
        z = Rotation.from_euler("ZYX", angles, degrees=True).apply([0.0, 0.0, 1.0])
        assert np.degrees(np.arccos(z[2])) < 40.0


def test_the_cut_starts_at_a_third_with_the_original_samples():
    rec = _turning()
    start = (rec.imu.t[-1] - rec.imu.t[0]) / 3.0
    late = cut(rec)
    first = int(np.searchsorted(rec.imu.t - rec.imu.t[0], start))
    np.testing.assert_array_equal(late.imu.t, rec.imu.t[first:])
    np.testing.assert_array_equal(late.imu.gyro, rec.imu.gyro[first:])
    np.testing.assert_array_equal(late.imu.reference, rec.imu.reference[first:])
    np.testing.assert_array_equal(late.movement, rec.movement[first:])


def test_an_own_stamped_reference_is_moved_with_the_samples():
    # a reference at its own stamps (PX4's simulator truth) is taken at the IMU stamps first
    rec = _turning()
    own = (rec.imu.t[::3].copy(), Rotation.from_quat(np.nan_to_num(rec.imu.reference[::3], nan=0.5)).as_quat())
    stamped = Recording("r", "test", ImuSeries(rec.imu.t, rec.imu.gyro, rec.imu.accel), "", "", None, own_reference=own)
    for proxy in PROXIES.values():
        out = proxy(stamped)
        reference = out.reference_at_imu()
        assert reference is not None and reference.shape == (len(out.imu.t), 4)
    back = reversed_in_time(stamped)
    np.testing.assert_array_equal(back.imu.reference, stamped.reference_at_imu()[::-1])
