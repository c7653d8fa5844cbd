"""Simulate an experiment: true motion (sim.motion), then the IMU model (sim.experiments.SensorModel).

gyro  = omega + gyro_bias + w,           w ~ N(0, gyro_cov)
accel = f     + accel_bias + n,          n ~ N(0, accel_cov)

with `f` the specific force of the motion (and, for the seed's linear-model simulations of section 2.1.1,
the direction of `f` turned by white roll/pitch noise of `angle_noise_variance`). Everything is drawn
from one `numpy.random.Generator` seeded by the caller: same seed, same bag.

Frames: the motion is computed in FLU; the FRD variant turns vectors by 180 deg about x and its
ground-truth quaternion maps FRD vectors into the z-up world (`core.frames`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.frames import attitude_in_frame, vectors_in_frame
from uav_attitude_est.core.params import STANDARD_GRAVITY
from uav_attitude_est.core.rotations import rotate_to_imu, tilt_quaternion
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.topics import IMU_FRAME_ID
from uav_attitude_est.sim.experiments import Experiment, SensorModel
from uav_attitude_est.sim.motion import Motion, TiltProfile, manoeuvre_levels, motion_from_tilt, plateaus

DEFAULT_START_STAMP = 1_700_000_000.0  # s, header stamp of the first sample (Nov 2023, the seed's semester)
MANOEUVRE_START = 5.0  # s of hover before a manoeuvre
MANOEUVRE_RAMP = 1.5  # s per change of tilt
MANOEUVRE_HOLD = 2.5  # s per held tilt


@dataclass(frozen=True)
class Simulation:
    """A simulated run in one IMU frame: the samples with their ground truth, and the record that made them.

    `imu`: the IMU series as the IMU reads it (`t` (N,) s header stamps, `gyro`, `accel` (N, 3)), its
    `reference` the true IMU-to-world orientation (N, 4) xyzw; `gyro_bias` (3,) rad/s and `accel_bias`
    (3,) m/s^2, the constant biases in the IMU frame; `motion` the true motion (FLU).
    """

    experiment: Experiment
    frame: str
    rate: float
    seed: int
    imu: ImuSeries
    gyro_bias: NDArray[np.float64]
    accel_bias: NDArray[np.float64]
    motion: Motion


def tilt_profile(exp: Experiment, t: NDArray[np.float64]) -> TiltProfile:
    """Roll and pitch (FLU) over time `t` (s from the start) for the experiment's motion."""
    zero = np.zeros_like(t)
    if exp.motion == "still":
        return TiltProfile(t, zero, zero, zero, zero)
    if exp.motion in ("pitch_manoeuvre", "roll_manoeuvre"):
        angle, rate = plateaus(t, manoeuvre_levels(exp.amplitude), MANOEUVRE_START, MANOEUVRE_RAMP, MANOEUVRE_HOLD)
        if exp.motion == "pitch_manoeuvre":
            return TiltProfile(t, zero, angle, zero, rate)
        return TiltProfile(t, angle, zero, rate, zero)
    w = 2.0 * math.pi / exp.period
    if exp.motion == "sine_rate":  # seed Figs. 9, 12: q = A cos(w t), so theta = A/w sin(w t)
        return TiltProfile(t, zero, exp.amplitude / w * np.sin(w * t), zero, exp.amplitude * np.cos(w * t))
    if exp.motion == "square_rate":  # seed Figs. 10, 11: q = A sign(cos(w t)), theta a triangle wave
        u = np.mod(t, exp.period) / exp.period
        tri = np.where(u < 0.25, u, np.where(u < 0.75, 0.5 - u, u - 1.0))
        rate = np.where((u < 0.25) | (u >= 0.75), 1.0, -1.0)
        return TiltProfile(t, zero, exp.amplitude * exp.period * tri, zero, exp.amplitude * rate)
    if exp.motion == "batista":  # roll and pitch oscillating at incommensurate frequencies
        w2, a2 = 0.77 * w, 0.6 * exp.amplitude
        return TiltProfile(
            t,
            exp.amplitude * np.sin(w * t),
            a2 * np.sin(w2 * t + 0.5),
            exp.amplitude * w * np.cos(w * t),
            a2 * w2 * np.cos(w2 * t + 0.5),
        )
    raise ValueError(f"experiment {exp.name!r}: unknown motion {exp.motion!r}")


def _gaussian(rng: np.random.Generator, cov: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """n draws of zero-mean Gaussian noise with covariance `cov` (full matrix: correlated axes)."""
    z = rng.standard_normal((n, cov.shape[0]))
    if not np.any(cov):
        return np.zeros_like(z)
    return z @ np.linalg.cholesky(cov).T


def simulate(
    exp: Experiment,
    rate: float = 100.0,
    frame: str = "flu",
    seed: int = 0,
    start_stamp: float = DEFAULT_START_STAMP,
    gravity: float = STANDARD_GRAVITY,
) -> Simulation:
    """Sample the experiment at `rate` Hz in the IMU `frame` ('flu' or 'frd'); deterministic in `seed`."""
    if rate <= 0:
        raise ValueError(f"rate {rate!r}: must be > 0 Hz")
    sensors: SensorModel = exp.sensors.in_frame(frame)
    n = int(round(exp.duration * rate))
    t_rel = np.arange(n) / rate
    profile = tilt_profile(exp, t_rel)
    motion = motion_from_tilt(profile, exp.translation, gravity)
    rng = np.random.default_rng(seed)
    gyro_noise = _gaussian(rng, np.asarray(sensors.gyro_cov), n)
    accel_noise = _gaussian(rng, np.asarray(sensors.accel_cov), n)
    angle_noise = rng.standard_normal((n, 2)) * math.sqrt(sensors.angle_noise_variance)

    specific_force = motion.specific_force
    if sensors.angle_noise_variance > 0:  # seed eq. (8): the measured angle is the true one plus noise
        noisy = tilt_quaternion(profile.roll + angle_noise[:, 0], profile.pitch + angle_noise[:, 1], "flu")
        magnitude = np.linalg.norm(specific_force, axis=1, keepdims=True)
        specific_force = rotate_to_imu(noisy, [0.0, 0.0, 1.0]) * magnitude
    omega = vectors_in_frame(motion.omega, frame)
    specific_force = vectors_in_frame(specific_force, frame)
    q_true = attitude_in_frame(motion.q_world_imu, frame)
    gyro_bias = np.asarray(sensors.gyro_bias)
    accel_bias = sensors.accel_bias(gravity)
    imu = ImuSeries(
        start_stamp + t_rel,
        omega + gyro_bias + gyro_noise,
        specific_force + accel_bias + accel_noise,
        frame_id=IMU_FRAME_ID,
        reference=q_true,
    )
    return Simulation(
        experiment=exp,
        frame=frame,
        rate=rate,
        seed=seed,
        imu=imu,
        gyro_bias=gyro_bias,
        accel_bias=accel_bias,
        motion=motion,
    )


def description(run: Simulation) -> dict:
    """The record of a simulated run as plain data, for the bag's `ground_truth.yaml`."""
    exp = run.experiment
    sensors = exp.sensors.in_frame(run.frame)
    return {
        "source": f"simulated: seed report section {exp.seed_section}, experiment {exp.name} ({exp.description})",
        "licence": "generated by uav_attitude_est simulate; no third-party data",
        "imu_frame": run.frame,
        "rate_hz": run.rate,
        "seed": run.seed,
        "start_stamp": float(run.imu.t[0]),
        "stats_window": [float(run.imu.t[0] + exp.stats_window[0]), float(run.imu.t[0] + exp.stats_window[1])],
        "experiment": {
            "name": exp.name,
            "motion": exp.motion,
            "translation": exp.translation,
            "duration_s": exp.duration,
            "amplitude": exp.amplitude,
            "period_s": exp.period,
        },
        "sensors": {
            "frame": sensors.frame,
            "accel_mean_level": list(sensors.accel_mean),
            "accel_bias": [float(v) for v in run.accel_bias],
            "accel_cov": [list(r) for r in sensors.accel_cov],
            "gyro_bias": [float(v) for v in run.gyro_bias],
            "gyro_cov": [list(r) for r in sensors.gyro_cov],
            "angle_noise_variance": sensors.angle_noise_variance,
        },
    }
