"""Filter parameters: the common record, and the one rule and check every parameter goes through.

Each mode declares its own record (a subclass of `CommonParams`, in its module under
`uav_attitude_est.core.modes`); these records are the single source of truth for defaults, units,
ranges and descriptions: the batch API (`estimate(**params)`), the ROS node (which declares one ROS
parameter per field) and the README tables all read them. `Rule.check` is the one check, with one
wording ("parameter 'NAME' = VALUE: must be ..."); the nodes add only ROS type strictness.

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

GYRO_INTERVALS = ("ending", "trapezoid")
STANDARD_GRAVITY = 9.80665  # m/s^2


def _shown(value: Any) -> str:
    """A value as a user wrote it: plain numbers and lists, not numpy reprs."""
    if isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
        value = value.tolist() if hasattr(value, "tolist") else list(value)
        if isinstance(value, list):
            return "[" + ", ".join(_shown(v) for v in value) + "]"
    if isinstance(value, float) or type(value).__name__.startswith("float"):
        return repr(float(value))
    return repr(value)


class ParameterError(ValueError):
    """A refused parameter value: `parameter` names it, `value` is what was given, `requirement`
    what is allowed. The message reads "parameter 'NAME' = VALUE: REQUIREMENT"."""

    def __init__(self, parameter: str, value: Any, requirement: str) -> None:
        super().__init__(f"parameter '{parameter}' = {_shown(value)}: {requirement}")
        self.parameter, self.value, self.requirement = parameter, value, requirement

    def renamed(self, parameter: str) -> ParameterError:
        """The same refusal under another name (e.g. the ROS name `batista.accel_noise`)."""
        return ParameterError(parameter, self.value, self.requirement)


@dataclass(frozen=True)
class Rule:
    """What values a parameter may take: a unit, a range, choices or a fixed length (numbers)."""

    unit: str = ""
    minimum: float | None = None
    exclusive_minimum: bool = False
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None
    finite: bool = True  # refuse +-inf (a node's time window may be open: .inf)

    def allowed(self) -> str:
        """The constraint in words, e.g. "> 0", "one of 'a', 'b'", "a list of 3 floating-point numbers"."""
        parts = []
        if self.choices is not None:
            parts.append("one of " + ", ".join(map(repr, self.choices)))
        if self.length is not None:
            parts.append(f"a list of {self.length} floating-point numbers")
        if self.minimum is not None:
            parts.append(f"{'>' if self.exclusive_minimum else '>='} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"<= {self.maximum:g}")
        return ", ".join(parts)

    def check(self, name: str, value: Any) -> Any:
        """`value` if allowed (lists become tuples of floats); ParameterError naming `name` otherwise."""
        allowed = self.allowed() or ("a finite number" if self.finite else "a number")
        requirement = "must be " + allowed + (f" [{self.unit}]" if self.unit else "")
        if self.choices is not None:
            if value not in self.choices:
                raise ParameterError(name, value, requirement)
            return value
        if self.length is not None:
            if isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
                value = tuple(value.tolist() if hasattr(value, "tolist") else value)
            if not isinstance(value, tuple) or len(value) != self.length:
                raise ParameterError(name, value, requirement)
            values = value
        else:
            values = (value,)
        for v in values:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
                raise ParameterError(name, value, requirement)
            low, high = self.minimum, self.maximum
            if low is not None and (v <= low if self.exclusive_minimum else v < low):
                raise ParameterError(name, value, requirement)
            if high is not None and v > high:
                raise ParameterError(name, value, requirement)
            if self.finite and not math.isfinite(v):
                raise ParameterError(name, value, "must be finite" + (f" [{self.unit}]" if self.unit else ""))
        return tuple(float(v) for v in values) if self.length is not None else value


def spec(default: Any, unit: str, description: str, **rule: Any) -> Any:
    """A parameter field: its default, unit and description, and its `Rule` (keywords of Rule)."""
    return field(default=default, metadata={"description": description, "rule": Rule(unit=unit, **rule)})


def positive(unit: str, description: str, default: Any, length: int | None = None) -> Any:
    """A parameter field that must be > 0 (every element, for a list)."""
    return spec(default, unit, description, minimum=0.0, exclusive_minimum=True, length=length)


def accel_disturbance_scale(default: float = 5.0) -> Any:
    """The adaptive accelerometer noise's scale s (m/s^2), a field of every mode's record
    (`accel_lowpass.disturbance_factor`); `default` the mode's."""
    return spec(
        default,
        "m/s^2",
        "adaptive accelerometer noise: the mode's accelerometer (inclinometer) noise times 1 + D / this^2, "
        "D the mean square of the accelerometer's innovation (the reading minus the predicted gravity: "
        "linear acceleration, noise and tilt error) over accel_disturbance_time; the linear-acceleration "
        "level at which the accelerometer counts half. 0: fixed noise (the seed's filters)",
        minimum=0.0,
    )


def accel_disturbance_time() -> Any:
    """The time constant (s) of the adaptive accelerometer noise's mean square."""
    return positive("s", "time constant of the mean square D of accel_disturbance_scale (first-order low-pass)", 0.5)


def levelling_time(default: float) -> Any:
    """How long (s) a mode levels after a start (`accel_lowpass.levelling`); `default` the mode's."""
    return spec(
        default,
        "s",
        "levelling after a start (a re-initialisation, a saturated gyro): for this long, at most "
        "accel_lowpass_time (while the accelerometer's low-pass is the running mean of its readings so far), "
        "the attitude is corrected towards that mean without the adaptive accelerometer noise, and a gyro-bias "
        "state (augmented, batista) is not corrected by it (coarse alignment). 0: off (the seed's filters; "
        "also with accel_lowpass_time 0)",
        minimum=0.0,
    )


def rest_bias_noise() -> Any:
    """The rest detector's switch and the gyro's noise as a bias measurement (`rest_detection.rest_detected`)."""
    return spec(
        1e-3,
        "rad^2/s",
        "at rest (still for rest_time) the gyro reading measures its bias: the intensity of its noise "
        "as that measurement (the zero angular rate update). 0: no rest detection (the seed's filters)",
        minimum=0.0,
    )


def rest_gyro_threshold() -> Any:
    """The rest detector's gyro threshold (rad/s), on the deviation and on the low-pass itself."""
    return positive(
        "rad/s",
        "rest: the gyro within this of its 0.5 s low-pass, and that low-pass within this on every axis "
        "(a larger gyro bias is learnt in motion only). Default 2 deg/s (VQF's)",
        math.radians(2.0),
    )


def rest_accel_threshold() -> Any:
    """The rest detector's accelerometer threshold (m/s^2), on the deviation from its low-pass."""
    return positive("m/s^2", "rest: the accelerometer within this of its 0.5 s low-pass (VQF's 0.5)", 0.5)


def rest_time(default: float = 1.5) -> Any:
    """How long (s) the rest detector's thresholds must hold before the gyro measures its bias; `default`
    the mode's."""
    return positive(
        "s", "rest: the thresholds held for this long before the gyro measures its bias (VQF's 1.5)", default
    )


def rule_of(f: dataclasses.Field) -> Rule:
    return f.metadata["rule"]


@dataclass(frozen=True)
class CommonParams:
    """Parameters every mode shares."""

    imu_frame: str = spec(
        "flu",
        "",
        "axes of the IMU: 'flu' (REP-103/REP-145, accel z about +9.81 when level at rest) or "
        "'frd' (the seed's drone, accel z about -9.81 when level). Roll and pitch follow the "
        "frame: in 'frd' pitch is positive nose up.",
        choices=IMU_FRAMES,
    )
    gravity: float = positive("m/s^2", "magnitude of gravity; sets the inclinometer calibration", STANDARD_GRAVITY)
    accel_bias: tuple[float, float, float] = spec(
        (0.0, 0.0, 0.0),
        "m/s^2",
        "accelerometer bias (IMU axes) subtracted from every sample; from the characterizer's "
        "calibration window (seed section 1.4)",
        length=3,
    )
    gyro_bias: tuple[float, float, float] = spec(
        (0.0, 0.0, 0.0),
        "rad/s",
        "gyro bias (IMU axes): the initial bias estimate; on the axes only rest detection measures (all in "
        "'scalar', z in 'augmented') subtracted as it is until a rest, and always with rest_bias_noise 0",
        length=3,
    )

    gyro_interval: str = spec(
        "ending",
        "",
        "which interval a gyro sample covers: 'ending', the mean rate over (t_{k-1}, t_k] (what MEMS "
        "IMUs output; best on the real recordings), or 'trapezoid', (w_{k-1} + w_k) / 2 over it (a "
        "rate sampled at the stamps; the seed's filters before issue 8)",
        choices=GYRO_INTERVALS,
    )
    accel_lowpass_time: float = spec(
        1.0,
        "s",
        "mean delay of the accelerometer's low-pass in an inertial frame (linear accelerations average "
        "out there, gravity does not; the time constant at accel_lowpass_order 1); the correction uses "
        "the filtered reading, and its first seconds are the mean of the samples so far. 0: the raw "
        "reading (the seed's filters)",
        minimum=0.0,
    )
    accel_lowpass_order: int = spec(
        1,
        "",
        "order of the accelerometer's low-pass: 1, first order; 2, second-order Butterworth (as VQF's), "
        "falling off twice as fast above its cut-off (slow translations). accel_lowpass_time is its mean "
        "delay either way",
        choices=(1, 2),
    )

    accel_max_g: float = spec(
        8.0,
        "g",
        "an accelerometer reading above this many `gravity` (or below 0.1 g: an all-zero dropout, free "
        "fall) is not a gravity direction: the correction is skipped, the reading is not low-passed. "
        "inf: no upper check",
        minimum=1.0,
        exclusive_minimum=True,
        finite=False,
    )
    gyro_range: float = spec(
        math.radians(2000.0),
        "rad/s",
        "gyro measuring range: a reading at or beyond it on any axis is saturated; it is clipped to "
        "the range and the accelerometer correction is skipped. Default 2000 deg/s, the widest usual "
        "MEMS range; inf: no check",
        minimum=0.0,
        exclusive_minimum=True,
        finite=False,
    )
    max_gap: float = spec(
        1.0,
        "s",
        "an interval between two samples longer than this, forward or back (a gap, a recording "
        "looped), is not integrated: the attitude and its covariance restart from the accelerometer, "
        "the gyro bias estimate is kept; smaller steps back are refused. inf: never",
        minimum=0.0,
        exclusive_minimum=True,
        finite=False,
    )

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            # lists are accepted and stored as tuples (immutable, hashable)
            object.__setattr__(self, f.name, rule_of(f).check(f.name, getattr(self, f.name)))


COMMON_FIELDS = tuple(f.name for f in dataclasses.fields(CommonParams))
# The common parameters' values that switch issue 8's choices off (the seed's filters as they were);
# each mode adds its former defaults (`ModeSpec.seed_filter`, `modes.seed_filter_params`).
# The range checks of issue 10 are off there too.
SEED_FILTER_COMMON = {
    "gyro_interval": "trapezoid",
    "accel_lowpass_time": 0.0,
    "accel_max_g": math.inf,
    "gyro_range": math.inf,
    "max_gap": math.inf,
}


def ros_parameter_name(mode: str, field_name: str) -> str:
    """ROS parameter name of a field: common fields top-level, the others `<mode>.<field>`."""
    return field_name if field_name in COMMON_FIELDS else f"{mode}.{field_name}"
