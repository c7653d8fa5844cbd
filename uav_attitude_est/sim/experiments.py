"""The seed's experiments and simulations as explicit, typed records.

Sensor statistics are those of seed section 1 (Experiments A, B, C), stated, as in the seed, in the
axes of its drone (FRD: accelerometer z about -9.8 when level). A record's `accel_mean` is the mean the
accelerometer shows when the vehicle is level and still: the simulated accelerometer bias is that mean
less the ideal reading `[0, 0, -g]`, so a level, still vehicle reproduces the seed's mean. `gyro_mean`
is the constant gyro bias. Noise is white, Gaussian, with the full covariance matrices of section 1.

The FLU variant of a record (REP-103 axes) flips y and z: `m_flu = D m_frd`, `S_flu = D S_frd D` with
`D = core.frames.FLU_FROM_FRD_MATRIX` (`SensorModel.in_frame`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.frames import FLU_FROM_FRD_MATRIX, check_imu_frame
from uav_attitude_est.core.inclinometer import accel_bias_from_window
from uav_attitude_est.core.params import STANDARD_GRAVITY

Vector3 = tuple[float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]

MOTIONS = ("still", "pitch_manoeuvre", "roll_manoeuvre", "sine_rate", "square_rate", "batista")


@dataclass(frozen=True)
class SensorModel:
    """IMU errors in one frame ('frd' or 'flu'): biases (constant) and white-noise covariances (per sample).

    `accel_mean` (m/s^2): the mean reading when level and still (bias = accel_mean - ideal reading);
    `accel_cov` (m^2/s^4); `gyro_bias` (rad/s); `gyro_cov` (rad^2/s^2);
    `angle_noise_variance` (rad^2): white noise added to the roll and pitch the accelerometer direction
    encodes, the measurement noise `n` of the linear model of seed eqs. (7)-(8) (0 for a real IMU model).
    """

    frame: str
    accel_mean: Vector3
    accel_cov: Matrix3
    gyro_bias: Vector3
    gyro_cov: Matrix3
    angle_noise_variance: float = 0.0

    def accel_bias(self, gravity: float = STANDARD_GRAVITY) -> NDArray[np.float64]:
        """Accelerometer bias (m/s^2): mean when level and still, less the ideal reading of the frame."""
        return accel_bias_from_window(self.accel_mean, self.frame, gravity)

    def in_frame(self, frame: str) -> SensorModel:
        """The same errors expressed in the axes of `frame`."""
        if check_imu_frame(frame) == self.frame:
            return self
        d = FLU_FROM_FRD_MATRIX  # its own inverse
        return replace(
            self,
            frame=frame,
            accel_mean=_vec(d @ np.asarray(self.accel_mean)),
            accel_cov=_mat(d @ np.asarray(self.accel_cov) @ d),
            gyro_bias=_vec(d @ np.asarray(self.gyro_bias)),
            gyro_cov=_mat(d @ np.asarray(self.gyro_cov) @ d),
        )


def _vec(v: NDArray[np.float64]) -> Vector3:
    return (float(v[0]), float(v[1]), float(v[2]))


def _mat(m: NDArray[np.float64]) -> Matrix3:
    return (_vec(m[0]), _vec(m[1]), _vec(m[2]))


def _scaled(rows: Matrix3, scale: float) -> Matrix3:
    return _mat(np.asarray(rows) * scale)


@dataclass(frozen=True)
class Experiment:
    """One simulated experiment: motion, sensor errors (seed FRD axes), duration and statistics window.

    `motion`: one of MOTIONS; `amplitude` rad (tilt of a manoeuvre, or peak rate in rad/s of a
    rate input); `period` s of a periodic input; `stats_window` (t_start, t_end) s, the seed's dashed
    lines (the window its means and covariances were computed over); `translation` 'fixed' or 'thrust'.
    """

    name: str
    description: str
    motion: str
    sensors: SensorModel
    duration: float
    stats_window: tuple[float, float]
    translation: str = "fixed"
    amplitude: float = 0.0
    period: float = 0.0
    seed_section: str = ""


def _isotropic(variance: float) -> Matrix3:
    return _mat(np.eye(3) * variance)


# Seed section 1.1, Experiment A: at rest, motors off.
SENSORS_A = SensorModel(
    frame="frd",
    accel_mean=(0.0896, -0.0779, -9.5263),
    accel_cov=_scaled(((14.2746, -2.1235, -3.0379), (-2.1235, 11.2651, 2.6336), (-3.0379, 2.6336, 13.4653)), 1e-4),
    gyro_bias=(7.6486e-6, -1.1553e-4, 6.5445e-4),
    gyro_cov=_scaled(((0.6259, 0.0522, 0.0134), (0.0522, 0.5131, 0.0245), (0.0134, 0.0245, 0.5123)), 1e-6),
)
# Seed section 1.2, Experiment B: on the ground, motors spinning, held down.
SENSORS_B = SensorModel(
    frame="frd",
    accel_mean=(0.0725, -0.0964, -9.2861),
    accel_cov=((0.0463, 0.0073, -0.0139), (0.0073, 0.1054, 0.0129), (-0.0139, 0.0129, 0.0162)),
    gyro_bias=(-1.8742e-4, -2.8540e-4, 2.4691e-3),
    gyro_cov=_scaled(((85.5606, -35.6570, -2.0689), (-35.6570, 28.8095, 4.9887), (-2.0689, 4.9887, 10.6467)), 1e-4),
)
# Seed section 1.3, Experiment C: hover at 0.75 m, constant attitude.
SENSORS_C = SensorModel(
    frame="frd",
    accel_mean=(-0.0108, -0.1491, -9.6202),
    accel_cov=_scaled(((42.4108, 3.6197, 0.8320), (3.6197, 63.0022, 7.4188), (0.8320, 7.4188, 54.4877)), 1e-4),
    gyro_bias=(2.5232e-4, -4.0830e-4, 3.8450e-3),
    gyro_cov=_scaled(((19.9758, -0.7554, -4.0125), (-0.7554, 11.6166, -2.3283), (-4.0125, -2.3283, 25.3215)), 1e-4),
)
# Seed section 2.1.1 / 2.1.4: the linear model with white noise of variance 0.2 on the gyro (rad^2/s^2)
# and on the measured angle (rad^2); the accelerometer itself is exact.
LINEAR_NOISE_VARIANCE = 0.2
# A gyro bias for the biased variants (seed 2.1.4, Figs. 11-12, whose value the seed does not state).
LINEAR_GYRO_BIAS = (0.05, -0.1, 0.0)
# Seed section 3: Batista simulation.
BATISTA_GYRO_BIAS = (2.0 * math.pi / 180, -3.0 * math.pi / 180, 1.0 * math.pi / 180)
BATISTA_ACCEL_VARIANCE = 0.01  # m^2/s^4
BATISTA_GYRO_VARIANCE = 0.01 * math.pi / 180  # rad^2/s^2


def _linear_experiment(name: str, motion: str, bias: Vector3) -> Experiment:
    """Seed section 2.1.1 (no bias, Figs. 9-10) or 2.1.4 (with bias, Figs. 11-12): the linear model, pitch
    driven by a sine or square rate input, noise variance 0.2 on the gyro and on the measured angle."""
    input_name = "sine" if motion == "sine_rate" else "square"
    return Experiment(
        name,
        f"linear model, {input_name} rate input, noise variance 0.2" + (", gyro bias" if any(bias) else ""),
        motion,
        _linear_sensors(bias),
        40.0,
        (0.0, 40.0),
        amplitude=LINEAR_RATE,
        period=LINEAR_PERIOD,
        seed_section="2.1.4" if any(bias) else "2.1.1",
    )


def _linear_sensors(bias: Vector3) -> SensorModel:
    return SensorModel(
        frame="frd",
        accel_mean=(0.0, 0.0, -STANDARD_GRAVITY),
        accel_cov=_isotropic(0.0),
        gyro_bias=bias,
        gyro_cov=_isotropic(LINEAR_NOISE_VARIANCE),
        angle_noise_variance=LINEAR_NOISE_VARIANCE,
    )


MANOEUVRE_TILT = math.radians(10.0)
LINEAR_RATE = 0.1  # rad/s, peak of the sine / square rate input
LINEAR_PERIOD = 4 * math.pi  # s

EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        Experiment("A", "at rest, motors off", "still", SENSORS_A, 30.0, (1.0, 30.0), seed_section="1.1"),
        Experiment(
            "B", "on the ground, motors spinning, held down", "still", SENSORS_B, 50.0, (16.0, 50.0), seed_section="1.2"
        ),
        Experiment("C", "hover at constant attitude", "still", SENSORS_C, 60.0, (20.0, 60.0), seed_section="1.3"),
        Experiment(
            "D",
            "pitch manoeuvre: accelerate, decelerate, hover, back (hover noise of C)",
            "pitch_manoeuvre",
            SENSORS_C,
            40.0,
            (0.0, 5.0),
            "thrust",
            MANOEUVRE_TILT,
            seed_section="2.1.6",
        ),
        Experiment(
            "E",
            "roll manoeuvre: accelerate, decelerate, hover, back (hover noise of C)",
            "roll_manoeuvre",
            SENSORS_C,
            40.0,
            (0.0, 5.0),
            "thrust",
            MANOEUVRE_TILT,
            seed_section="2.2.6",
        ),
        _linear_experiment("sine", "sine_rate", (0.0, 0.0, 0.0)),
        _linear_experiment("square", "square_rate", (0.0, 0.0, 0.0)),
        _linear_experiment("sine_bias", "sine_rate", LINEAR_GYRO_BIAS),
        _linear_experiment("square_bias", "square_rate", LINEAR_GYRO_BIAS),
        Experiment(
            "batista",
            "roll and pitch oscillation, gyro bias [2, -3, 1] deg/s (Batista et al. 2011)",
            "batista",
            SensorModel(
                "frd",
                (0.0, 0.0, -STANDARD_GRAVITY),
                _isotropic(BATISTA_ACCEL_VARIANCE),
                BATISTA_GYRO_BIAS,
                _isotropic(BATISTA_GYRO_VARIANCE),
            ),
            60.0,
            (0.0, 60.0),
            amplitude=math.radians(30.0),
            period=20.0,
            seed_section="3",
        ),
    )
}


def experiment(name: str) -> Experiment:
    """The record of an experiment by name; ValueError listing the known names otherwise."""
    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise ValueError(f"experiment {name!r}: must be one of {', '.join(EXPERIMENTS)}") from None
