"""What a filter mode must provide: the `ModeSpec` record each mode module exports as `SPEC`.

A mode is one module of this package (scalar.py, augmented.py, batista.py) and one line in the
registry (`__init__.py`). Everything that lists modes (the batch API, the node's parameters and
`mode` choices, the params files, the characterizer's statistics, the report) reads the registry.

The compiled functions work on three records (numpy structured scalars, numba reads their fields by
name), built with `kinematics.record_dtype`:
- state: `kinematics.INPUT_STATE_FIELDS` (the last sample) then the mode's estimate and its `cov`;
- scratch: `kinematics.INPUT_SCRATCH_FIELDS` (this step's inputs) then the mode's scratch;
- packed parameters: `kinematics.COMMON_PARAMS_FIELDS` then the mode's, in the filter's axes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uav_attitude_est.core.params import CommonParams


@dataclass(frozen=True)
class NoiseStatistics:
    """Sensor statistics of a window at rest or in steady hover (core/stats.py), for `ModeSpec.noise_parameters`."""

    period: float  # s, mean sampling period
    gyro_variance: NDArray[np.float64]  # (3,) rad^2/s^2, per axis
    accel_variance: NDArray[np.float64]  # (3,) m^2/s^4, per axis
    inclinometer_variance: NDArray[np.float64]  # (2,) rad^2, roll and pitch of the accelerometer
    gravity: float  # m/s^2


@dataclass(frozen=True)
class Sweep:
    """A family of parameter variants the report draws beside each other (seed section 2.1.6)."""

    what: str  # e.g. "R/Q ratios"
    seed_figures: str  # e.g. "15-17, 22-23"
    variants: Callable[[Any], list[tuple[str, dict[str, Any]]]]  # params -> [(label, changed fields)]


@dataclass(frozen=True)
class ComplementaryPair:
    """The mode's stationary filter as a complementary pair, for the report's Bode figure."""

    equation: str  # e.g. "(15)"
    seed_figure: str  # e.g. "13"
    # (params, axis 0 roll / 1 pitch) -> (gain label, {"low_pass": tf, "high_pass": tf})
    transfer_functions: Callable[[Any, int], tuple[str, dict[str, Any]]]


@dataclass(frozen=True)
class ModeSpec:
    """Everything about one filter mode.

    Compiled functions (numba), records as in the module docstring:
    - `read(state, p, roll_pitch, quaternion, gyro_bias, tilt_covariance)`: outputs in the IMU's
      convention into the given (2,), (4,), (3,), (2, 2) arrays; `gyro_bias` is the bias the step
      subtracts: the estimate on `bias_axes`, the `gyro_bias` parameter on the others (never NaN);
    - `run_batch(state, scratch, p, t, gyro, accel, roll_pitch, quaternion, gyro_bias, tilt_covariance,
      status)`: the step per sample on the records of one-element arrays, its `SampleStatus` code
      (core/status.py; negative: refused, state unchanged; as `kinematics.prepare_inputs` gives it,
      the mode decides per code what to do) into `status` (N,) int8, then `read` into the (N, ...)
      arrays once the filter has started (rows before are left as they are). Also the per-sample
      path (`AttitudeFilter.update`, one row): both run the same machine code.
    Python functions:
    - `pack(params) -> packed`: a one-element array of `params_dtype` (common head: `kinematics.pack_common`);
    - `set_state(state, roll, pitch, gyro_bias, accel_norm)`: overwrite the estimate of a state
      record with a FLU attitude (rad), a FLU gyro bias (3,) and the last |a| (m/s^2);
    - `noise_parameters(stats) -> {field: value}`: the mode's noise parameters from sensor statistics;
    - `gyro_bias_variance(state) -> (3,)`: rad^2/s^2 per gyro axis (IMU or FLU: the flip keeps
      variances), NaN where the mode does not estimate it.
    """

    name: str
    params: type[CommonParams]
    state_dtype: np.dtype
    scratch_dtype: np.dtype
    params_dtype: np.dtype
    pack: Callable[[CommonParams], np.ndarray]
    set_state: Callable[..., None]
    read: Callable[..., None]
    run_batch: Callable[..., None]
    noise_parameters: Callable[[NoiseStatistics], dict[str, Any]]
    gyro_bias_variance: Callable[[Any], NDArray[np.float64]]
    bias_axes: str  # gyro bias axes it estimates ("" none, "xy", "xyz"); the others' output: the parameter
    colour: str  # matplotlib colour of its lines in the report
    complementary_pair: ComplementaryPair | None = None
    sweep: Sweep | None = None
    # (field, value) pairs that, with `params.SEED_FILTER_COMMON`, give the seed's filter as it was
    # before issue 8 (its former defaults where issue 8 changed them)
    seed_filter: tuple[tuple[str, Any], ...] = ()

    @property
    def covariance_shape(self) -> tuple[int, ...]:
        """Shape of the state's `cov` field."""
        return self.state_dtype["cov"].shape
