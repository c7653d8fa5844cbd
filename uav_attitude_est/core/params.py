"""Filter parameters: one typed, validated record per mode, with units and descriptions.

These records are the single source of truth for defaults, units, ranges and descriptions: the
batch API (`estimate(**params)`), the ROS node (which declares one ROS parameter per field) and
the README tables all read them.

Noise parameters are continuous-time intensities (power spectral densities), as in the seed's
continuous-time design (eqs. 4-5, 29-30). The sampled filters convert them per sample:
process noise `Q dt`, measurement noise `R / dt`. A white sequence of variance `s2` sampled every
`dt` seconds has intensity `s2 * dt`: that is how measured variances become these parameters
(`uav_attitude_est.core.stats.noise_parameters`). Only ratios set the steady-state gains (for the
scalar filter `L = sqrt(Q / R)`), so the seed's values can be used as they are.

ROS parameter names: fields of `CommonParams` are top-level (`imu_frame`, `accel_bias`, ...);
mode-specific fields are prefixed by the mode (`batista.accel_noise`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from uav_attitude_est.core.frames import IMU_FRAMES

MODES = ("scalar", "augmented", "batista")
STANDARD_GRAVITY = 9.80665  # m/s^2


def _spec(
    default: Any,
    unit: str,
    description: str,
    *,
    minimum: float | None = None,
    exclusive_minimum: bool = False,
    choices: tuple[str, ...] | None = None,
    length: int | None = None,
) -> Any:
    return field(
        default=default,
        metadata={
            "unit": unit,
            "description": description,
            "minimum": minimum,
            "exclusive_minimum": exclusive_minimum,
            "choices": choices,
            "length": length,
        },
    )


def _positive(unit: str, description: str, default: Any, length: int | None = None) -> Any:
    return _spec(default, unit, description, minimum=0.0, exclusive_minimum=True, length=length)


@dataclass(frozen=True)
class CommonParams:
    """Parameters every mode shares."""

    imu_frame: str = _spec(
        "flu",
        "",
        "axes of the IMU: 'flu' (REP-103/REP-145, accel z about +9.81 when level at rest) or "
        "'frd' (the seed's drone, accel z about -9.81 when level). Roll and pitch follow the "
        "frame: in 'frd' pitch is positive nose up.",
        choices=IMU_FRAMES,
    )
    gravity: float = _positive("m/s^2", "magnitude of gravity; sets the inclinometer calibration", STANDARD_GRAVITY)
    accel_bias: tuple[float, float, float] = _spec(
        (0.0, 0.0, 0.0),
        "m/s^2",
        "accelerometer bias (IMU axes) subtracted from every sample; from the characterizer's "
        "calibration window (seed section 1.4)",
        length=3,
    )
    gyro_bias: tuple[float, float, float] = _spec(
        (0.0, 0.0, 0.0),
        "rad/s",
        "gyro bias (IMU axes): subtracted as it is in 'scalar' mode; the initial bias estimate "
        "in 'augmented' and 'batista'",
        length=3,
    )

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, list):  # accept lists, store tuples (immutable, hashable)
                value = tuple(float(v) for v in value)
                object.__setattr__(self, f.name, value)
            _check(f, value)


class ParameterError(ValueError):
    """A refused parameter value: `parameter` names it, `value` is what was given, `requirement`
    what is allowed. The message reads "parameter 'NAME' = VALUE: REQUIREMENT"."""

    def __init__(self, parameter: str, value: Any, requirement: str) -> None:
        super().__init__(f"parameter '{parameter}' = {value!r}: {requirement}")
        self.parameter, self.value, self.requirement = parameter, value, requirement

    def renamed(self, parameter: str) -> ParameterError:
        """The same refusal under another name (e.g. the ROS name `batista.accel_noise`)."""
        return ParameterError(parameter, self.value, self.requirement)


def _check(f: dataclasses.Field, value: Any) -> None:
    meta = f.metadata
    if meta["choices"] is not None:
        if value not in meta["choices"]:
            raise ParameterError(f.name, value, f"must be one of {', '.join(map(repr, meta['choices']))}")
        return
    values = value if meta["length"] is not None else (value,)
    if meta["length"] is not None and (not isinstance(value, tuple) or len(value) != meta["length"]):
        raise ParameterError(f.name, value, f"must be a list of {meta['length']} numbers [{meta['unit']}]")
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ParameterError(f.name, value, f"must be finite numbers [{meta['unit']}]")
        low = meta["minimum"]
        if low is not None and (v <= low if meta["exclusive_minimum"] else v < low):
            relation = ">" if meta["exclusive_minimum"] else ">="
            raise ParameterError(f.name, value, f"must be {relation} {low:g} [{meta['unit']}]")


# Default tuning. scalar/augmented: a gyro-to-inclinometer crossover of sqrt(Q/R) = 0.32 rad/s
# (time constant about 3 s, as VQF's default accelerometer time constant). batista: crossover
# sqrt(Sigma_g/Theta) = 0.1 rad/s, the best of a coarse grid (factors of 10) on the six BROAD
# trials (benchmarks/broad_accuracy.py, BENCHMARKS.md): moving vehicles need the gyro to carry
# the attitude through seconds of linear acceleration. The large P(0) still converges in seconds.


@dataclass(frozen=True)
class ScalarParams(CommonParams):
    """Per-axis Kalman filter, seed eqs. (6)-(10): state = angle, input = gyro rate."""

    angle_process_noise: tuple[float, float] = _positive(
        "rad^2/s",
        "Q (Q[0,0] in augmented): intensity of the gyro angle random walk, [roll, pitch]",
        (1e-4, 1e-4),
        length=2,
    )
    measurement_noise: tuple[float, float] = _positive(
        "rad^2*s", "R: intensity of the inclinometer angle noise, [roll, pitch]", (1e-3, 1e-3), length=2
    )
    initial_angle_variance: float = _positive("rad^2", "P(0)[0,0]: variance of the first inclinometer angle", 0.1)


@dataclass(frozen=True)
class AugmentedParams(ScalarParams):
    """Angle and gyro bias per axis, seed eqs. (11)-(13), (23)-(25): the scalar filter's
    parameters and those of the bias state."""

    bias_process_noise: tuple[float, float] = _positive(
        "rad^2/s^3", "Q[1,1]: intensity of the gyro bias random walk, [roll (x), pitch (y)]", (1e-8, 1e-8), length=2
    )
    initial_bias_variance: float = _positive("rad^2/s^2", "P(0)[1,1]: variance of the initial gyro bias", 1e-4)


@dataclass(frozen=True)
class BatistaParams(CommonParams):
    """Batista et al. 2011, seed eqs. (26)-(30): state = [gravity in body axes, gyro bias]."""

    gravity_process_noise: float = _positive(
        "m^2/s^5", "Sigma[0:3,0:3] = this * I3: intensity of the model noise on the body-axes gravity vector", 1e-2
    )
    bias_process_noise: float = _positive(
        "rad^2/s^3", "Sigma[3:6,3:6] = this * I3: intensity of the gyro bias random walk", 1e-8
    )
    accel_noise: float = _positive(
        "m^2/s^3", "Theta = this * I3: intensity of the accelerometer noise, linear accelerations included", 1.0
    )
    initial_gravity_variance: float = _positive(
        "m^2/s^4", "P(0)[0:3,0:3]: variance of the first accelerometer sample", 1.0
    )
    initial_bias_variance: float = _positive("rad^2/s^2", "P(0)[3:6,3:6]: variance of the initial gyro bias", 1e-4)


PARAMS_BY_MODE: dict[str, type[CommonParams]] = {
    "scalar": ScalarParams,
    "augmented": AugmentedParams,
    "batista": BatistaParams,
}

COMMON_FIELDS = tuple(f.name for f in dataclasses.fields(CommonParams))


def params_class(mode: str) -> type[CommonParams]:
    """The parameter record of a mode; ValueError naming the allowed modes otherwise."""
    try:
        return PARAMS_BY_MODE[mode]
    except KeyError:
        raise ParameterError("mode", mode, f"must be one of {', '.join(map(repr, MODES))}") from None


def make_params(mode: str, **values: Any) -> CommonParams:
    """Validated parameters of `mode`; unknown names are refused with the list of known ones."""
    cls = params_class(mode)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for mode {mode!r}; known: {sorted(known)}")
    return cls(**values)


def ros_parameter_name(mode: str, field_name: str) -> str:
    """ROS parameter name of a field: common fields top-level, the others `<mode>.<field>`."""
    return field_name if field_name in COMMON_FIELDS else f"{mode}.{field_name}"
