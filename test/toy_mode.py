"""A toy filter mode, all in this one file: the inclinometer's roll and pitch through a first-order
low-pass, `angle += (1 - exp(-dt / smoothing_time)) (measured - angle)`. Registered by
test_modes.py with one line, `modes.register(toy_mode.SPEC)`, to show what adding a mode takes.

Compiled without numba's disk cache: it calls the core's kinematics, and a cache here would not
see edits there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from uav_attitude_est.core import kinematics as km
from uav_attitude_est.core.modes.contract import ModeSpec, NoiseStatistics
from uav_attitude_est.core.params import CommonParams, positive

njit = numba.njit(nogil=True)


@dataclass(frozen=True)
class ToyParams(CommonParams):
    """Low-passed inclinometer."""

    smoothing_time: float = positive("s", "time constant of the low-pass on the inclinometer angles", 0.5)


STATE = km.record_dtype(km.INPUT_STATE_FIELDS, [("roll_pitch", np.float64, 2), ("cov", np.float64, (2, 2))])
SCRATCH = km.record_dtype(km.INPUT_SCRATCH_FIELDS, [])
PARAMS = km.record_dtype(km.COMMON_PARAMS_FIELDS, [("smoothing_time", np.float64)])


def set_state(state, roll, pitch, gyro_bias, accel_norm):
    state["roll_pitch"] = roll, pitch


@njit
def step(state, scratch, p, t, gyro, accel):
    status, dt = km.prepare_inputs(state, scratch, p, t, gyro, accel)
    measured = km.flu_roll_pitch(scratch.a_now)
    if status == km.STARTED or status == km.REINITIALISED:
        state.roll_pitch[0], state.roll_pitch[1] = measured
    elif status == km.UPDATED:
        gain = 1.0 - math.exp(-dt / p.smoothing_time)
        for axis in range(2):
            state.roll_pitch[axis] += gain * (measured[axis] - state.roll_pitch[axis])
    return status


@njit
def read(state, p, out_roll_pitch, out_quaternion, out_bias, out_cov):
    s, q = state[0], p[0]
    rp = s.roll_pitch
    km.write_outputs(rp[0], rp[1], q.gyro_bias, s.cov, q.frd, out_roll_pitch, out_quaternion, out_bias, out_cov)


@njit
def update(state, scratch, p, t, gyro, accel):
    return step(state[0], scratch[0], p[0], t, gyro, accel)


@njit
def run_batch(state, scratch, p, t, gyro, accel, out_roll_pitch, out_quaternion, out_bias, out_cov, out_status):
    for k in range(t.shape[0]):
        out_status[k] = update(state, scratch, p, t[k], gyro[k], accel[k])
        if state[0].initialized:
            read(state, p, out_roll_pitch[k], out_quaternion[k], out_bias[k], out_cov[k])


def noise_parameters(stats: NoiseStatistics) -> dict[str, object]:
    return {"smoothing_time": 100.0 * stats.period}  # a hundred samples


SPEC = ModeSpec(
    name="toy",
    params=ToyParams,
    state_dtype=STATE,
    scratch_dtype=SCRATCH,
    params_dtype=PARAMS,
    pack=lambda params: km.pack(params, PARAMS),
    set_state=set_state,
    read=read,
    run_batch=run_batch,
    noise_parameters=noise_parameters,
    gyro_bias_variance=lambda state: np.full(3, np.nan),
    bias_axes="",
    colour="tab:purple",
)
