"""Rigid-body motion of the simulated vehicle: attitude, body rates and specific force.

The attitude is a tilt (roll, pitch; yaw zero) of the REP-103 body frame (FLU) in a gravity-aligned
z-up world, `R = Ry(pitch) Rx(roll)` (ZYX Euler angles with zero yaw, the convention of
`core.rotations.tilt_quaternion`). With it:

- body rates (exact for ZYX angles with zero yaw): `omega = [roll', pitch' cos(roll), -pitch' sin(roll)]`;
- specific force, what an ideal accelerometer reads: `f = R^T (a - g_vec)` with `g_vec = [0, 0, -g]` and
  `a` the translational acceleration of the vehicle in the world.

Two translation models: `fixed` (a = 0: the vehicle is held, or turned on a gimbal, as in Experiments
A and B and the seed's simulations of sections 2-3) and `thrust` (a multirotor holding its altitude:
the thrust is along body z, its vertical part balances gravity, so its horizontal part accelerates the
vehicle, `a = R e3 T` with `T = g / R[2, 2]`: the pitch and roll manoeuvres of seed sections 2.1.6 and
2.2.6, where the accelerometer sees the thrust and not the tilt).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.params import STANDARD_GRAVITY
from uav_attitude_est.core.rotations import tilt_quaternion

TRANSLATIONS = ("fixed", "thrust")


@dataclass(frozen=True)
class TiltProfile:
    """Roll and pitch (rad, FLU: pitch positive nose down) and their rates (rad/s) at times `t` (s)."""

    t: NDArray[np.float64]
    roll: NDArray[np.float64]
    pitch: NDArray[np.float64]
    roll_rate: NDArray[np.float64]
    pitch_rate: NDArray[np.float64]


@dataclass(frozen=True)
class Motion:
    """True motion at the IMU sample times, body frame FLU.

    `q_world_imu` (N, 4) xyzw rotates FLU vectors into the z-up world; `omega` (N, 3) rad/s body rates;
    `specific_force` (N, 3) m/s^2 in body axes; `acceleration` and `velocity` (N, 3) in the world.
    """

    t: NDArray[np.float64]
    q_world_imu: NDArray[np.float64]
    omega: NDArray[np.float64]
    specific_force: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    velocity: NDArray[np.float64]


def _smooth_step(u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Raised-cosine step 0 -> 1 over u in [0, 1], and its derivative d/du."""
    u = np.clip(u, 0.0, 1.0)
    inside = (u > 0.0) & (u < 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * u)), np.where(inside, 0.5 * np.pi * np.sin(np.pi * u), 0.0)


def plateaus(
    t: NDArray[np.float64], levels: list[float], start: float, ramp: float, hold: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """An angle that steps through `levels` (rad), from 0: each change a raised-cosine ramp of `ramp` s,
    each level held `hold` s; the first ramp starts at `start` s. Returns (angle, rate)."""
    angle = np.zeros_like(t)
    rate = np.zeros_like(t)
    previous = 0.0
    t_ramp = start
    for level in [*levels, 0.0]:
        s, ds = _smooth_step((t - t_ramp) / ramp)
        angle += (level - previous) * s
        rate += (level - previous) * ds / ramp
        previous = level
        t_ramp += ramp + hold
    return angle, rate


def manoeuvre_levels(amplitude: float) -> list[float]:
    """Seed section 2.2.6: tilt to accelerate, opposite tilt to stop, hover, then the same back."""
    return [amplitude, -amplitude, 0.0, -amplitude, amplitude]


def motion_from_tilt(profile: TiltProfile, translation: str = "fixed", gravity: float = STANDARD_GRAVITY) -> Motion:
    """Body rates, specific force and world acceleration of a tilt profile (see the module docstring)."""
    if translation not in TRANSLATIONS:
        raise ValueError(f"translation {translation!r}: must be one of {', '.join(TRANSLATIONS)}")
    q = tilt_quaternion(profile.roll, profile.pitch, "flu")
    cr, sr = np.cos(profile.roll), np.sin(profile.roll)
    cp, sp = np.cos(profile.pitch), np.sin(profile.pitch)
    omega = np.stack([profile.roll_rate, profile.pitch_rate * cr, -profile.pitch_rate * sr], axis=-1)
    # R = Ry(pitch) Rx(roll); columns of R are the body axes in the world.
    rot = np.empty((len(profile.t), 3, 3))
    rot[:, 0] = np.stack([cp, sp * sr, sp * cr], axis=-1)
    rot[:, 1] = np.stack([np.zeros_like(cr), cr, -sr], axis=-1)
    rot[:, 2] = np.stack([-sp, cp * sr, cp * cr], axis=-1)
    g_vec = np.array([0.0, 0.0, -gravity])
    if translation == "thrust":
        thrust = gravity / rot[:, 2, 2]  # vertical thrust balances gravity: altitude held
        acceleration = rot[:, :, 2] * thrust[:, None] + g_vec
        acceleration[:, 2] = 0.0  # exactly, not to rounding
    else:
        acceleration = np.zeros((len(profile.t), 3))
    specific_force = np.einsum("nji,nj->ni", rot, acceleration - g_vec)  # R^T (a - g_vec)
    velocity = _integrate_trapezoid(profile.t, acceleration)
    return Motion(profile.t, q, omega, specific_force, acceleration, velocity)


def _integrate_trapezoid(t: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.zeros_like(y)
    if len(t) > 1:
        out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t)[:, None], axis=0)
    return out
