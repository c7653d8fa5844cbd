"""The accelerometer as a gravity measurement: its low-pass in an inertial frame and the adaptive noise
of its linear accelerations, shared by every mode (compiled; see kinematics.py for the records and the
discretization these work on).

- `lowpass_accel`: the reading low-passed where linear accelerations average out (`accel_lowpass_time`,
  `accel_lowpass_order`), into the measurement the correction reads.
- `disturbance_factor`: the accelerometer's noise scaled by the mean square D of its innovation
  (`accel_disturbance_scale`, `accel_disturbance_time`); `measure_disturbance`: D itself (batista's
  bias hold reads it too, `bias_disturbance_scale`).
- `levelling`: whether the filter is still levelling on the low-pass's start (`levelling_time`).
"""

from __future__ import annotations

import math

from uav_attitude_est.core.jit import inline, njit
from uav_attitude_est.core.kinematics import first_order_weight, rodrigues_turn, turn_vector


@njit
def disturbance_factor(state, p, dt, accel, direction, magnitude):
    """The factor 1 + D / s^2 of the accelerometer's noise (`accel_disturbance_scale` s; 1 when
    s = 0), D updated first (`measure_disturbance`): the adaptive measurement noise of every mode
    (`p` a mode's packed record with the fields `accel_disturbance_scale` and `accel_disturbance_time`).

    Linear accelerations are not white noise of a fixed intensity: they come in bursts. Where their
    power D is large the accelerometer is trusted less: innovation-based adaptive estimation of the
    measurement noise (Mehra, IEEE Trans. Automatic Control 15(2), 1970). Near hover with a
    converged filter D is the accelerometer's noise: far below s^2 at batista's and scalar's scales
    (2 and 5 m/s^2), where nothing changes; about s^2 at augmented's 0.125 m/s^2, whose accelerometer
    noise doubles in hover (docs/estimation.md).
    """
    scale = p.accel_disturbance_scale
    if scale <= 0.0:
        return 1.0
    # times 1/s^2, not divided by s^2: the division then depends on the parameter alone, off the chain from the
    # predicted 'up' to the gain (a multiplication on it instead of a division: issue 9)
    inverse = 1.0 / (scale * scale)
    return 1.0 + measure_disturbance(state, p, dt, accel, direction, magnitude) * inverse


@inline
def measure_disturbance(state, p, dt, accel, direction, magnitude):
    """D (m^2/s^4), the power of the linear accelerations, updated by this sample and returned: the
    squared innovation of the raw reading, `accel - magnitude * direction` (the predicted gravity
    reaction in body axes: batista's x1, or g times the predicted 'up' of scalar and augmented),
    averaged by a first-order low-pass (time constant `accel_disturbance_time`)."""
    r0 = accel[0] - magnitude * direction[0]
    r1 = accel[1] - magnitude * direction[1]
    r2 = accel[2] - magnitude * direction[2]
    squared = min(r0 * r0 + r1 * r1 + r2 * r2, 1e6)  # (1000 m/s^2)^2: finite even with accel_max_g = inf
    weight = first_order_weight(state.disturbance_weight, dt, p.accel_disturbance_time)
    state.disturbance += weight * (squared - state.disturbance)
    return state.disturbance


@inline
def levelling(state, p):
    """Whether the filter is levelling (`levelling_time`): the first `levelling_time` seconds, at most
    `accel_lowpass_time`, of the low-pass's start, while it is the running mean of the readings so far
    (`lowpass_accel`; it restarts with it).

    A filter started in motion (a node started in flight) takes its first attitude from one reading,
    linear acceleration included (11 deg wrong on BROAD's fast translation started a third in). The
    running mean turned with the body is the better tilt (linear accelerations average out as the
    velocity stays bounded): inertial navigation's coarse alignment, levelling from the accelerometers'
    mean (Groves, Principles of GNSS, Inertial, and Multisensor Integrated Navigation Systems, 2nd ed.
    2013, sec. 5.6.2). Two things otherwise keep the filter from it: the adaptive noise
    (`disturbance_factor`), whose innovation holds the first reading's own tilt error, distrusts the
    accelerometer while that error is large and so keeps it (augmented, at its scale 0.125 m/s^2, stayed
    8-10 deg wrong for 3 s there; VQF 0.4 deg at 1 s); and the mean's error shrinks as its window
    grows, a trend a bias state learns as a gyro bias, which then drives the attitude wrong for a
    minute. So while levelling the noise is the fixed one and the bias is not corrected
    (BENCHMARKS.md, "Session 9: accuracy"). A filter that starts at rest levels on still readings."""
    return state.lowpass_elapsed < min(p.levelling_time, p.accel_lowpass_time)


# The second-order low-pass's damping ratio: Butterworth's (maximally flat), as VQF's (sec. 3.2 of
# Laidig & Seel 2023). Measured against a critically damped cascade of the same delay (damping 1), with
# offline VQF's bias given and the low-pass trusted fully, T = 3 s: BROAD's slow translation 0.30
# against 0.46 deg (the sharper cut-off), the other trials within 0.04.
_LOWPASS_DAMPING = 1.0 / math.sqrt(2.0)


@inline
def lowpass_accel(state, scratch, p, turn, dt):
    """Low-pass of the accelerometer in an inertial frame, into `scratch.a_measured` (body axes).

    Linear accelerations are what corrupts the accelerometer's gravity direction; in an inertial
    frame they average out (they are the derivative of a bounded velocity) while gravity stays
    fixed. So the reading is filtered there, not in body axes, where turning would smear gravity
    too: the filter's state, kept in body axes, is first turned with the body by the filter's own
    bias-corrected rate over the interval, exactly as gravity (`turn_vector`; `turn` is the interval's
    turn as the prediction's `rotate_gravity` returned it, or `turn_of(rate, dt)`), then moved by
    the reading a_k, held over the interval (the exact discretization of the continuous filter:
    rate independent). T = `accel_lowpass_time` is the low-pass's mean delay (the centroid of its
    impulse response, its group delay at 0 Hz), whatever `accel_lowpass_order`:
    - 1: first order, y' = (a - y) / T: y <- y + (1 - exp(-dt / T)) (a_k - y).
    - 2: second-order Butterworth, y'' = w^2 (a - y) - 2 zeta w y', zeta = 1/sqrt(2), w = 2 zeta / T
      (so the delay 2 zeta / w is T; VQF's `tauAcc` filter, Laidig & Seel, Information Fusion 91,
      2023, sec. 3.2). State (y, y'), both vectors of the inertial frame (both turned); with
      e = y - a_k, (e, y') <- exp(A dt) (e, y'), A = [[0, 1], [-w^2, -2 zeta w]], in closed form
      (`_butterworth_transition`). It falls off at 40 dB/decade against 20: a linear
      acceleration of a few seconds' period (a slow translation) is attenuated several times more
      for the same delay.
    For the first T seconds y is the running mean of the samples so far (y' = 0): the start is not
    the first sample's noise and linear acceleration alone (the initialisation from the first
    samples). An implausible reading (status.py) is not a measurement: y is only turned. The
    correction then reads `a_measured`; a gyro error over about T (a bias error b gives a lag of
    b T) is the price, which the bias-estimating modes remove. T = 0: a_measured is a_k.
    """
    time_constant = p.accel_lowpass_time
    if time_constant <= 0.0:
        return
    if not scratch.accel_plausible and state.lowpass_elapsed == 0.0:
        # the mean holds no reading yet (a start, or restarted by a saturated gyro, which turned the
        # low-pass by the clipped rate): it stays empty, so the next plausible reading starts it
        # whole, and a_measured stays the stand-in (the last plausible reading, prepare_inputs)
        return
    lowpass, derivative, a_now = state.a_lowpass, state.a_lowpass_rate, scratch.a_now
    second_order = p.accel_lowpass_order == 2
    if second_order:  # inline, as before: a call of the njit turn_vector here fuses multiply-adds apart (1 ulp)
        rodrigues_turn(turn, lowpass, lowpass)
        rodrigues_turn(turn, derivative, derivative)
    else:
        turn_vector(turn, lowpass, lowpass)
    state.lowpass_elapsed += dt
    if scratch.accel_plausible:
        if second_order and state.lowpass_elapsed >= time_constant:
            f00, f01, f10, f11 = _butterworth_transition(time_constant, dt)
            for i in range(3):
                error, slope = lowpass[i] - a_now[i], derivative[i]
                lowpass[i] = a_now[i] + f00 * error + f01 * slope
                derivative[i] = f10 * error + f11 * slope
        else:
            weight = dt / state.lowpass_elapsed
            if not second_order:
                weight = max(weight, first_order_weight(state.lowpass_weight, dt, time_constant))
            for i in range(3):
                lowpass[i] += weight * (a_now[i] - lowpass[i])
    for i in range(3):
        scratch.a_measured[i] = lowpass[i]


@inline
def _butterworth_transition(time_constant, dt):
    """exp(A dt) of the second-order Butterworth low-pass of mean delay `time_constant` (lowpass_accel):
    A = [[0, 1], [-w^2, -2 zeta w]] has the poles -s +- i wd, s = zeta w, wd = w sqrt(1 - zeta^2), and
    exp(A dt) = exp(-s dt) [[cos + s sin / wd, sin / wd], [-w^2 sin / wd, cos - s sin / wd]] (of wd dt)."""
    w = 2.0 * _LOWPASS_DAMPING / time_constant
    s, wd = _LOWPASS_DAMPING * w, w * math.sqrt(1.0 - _LOWPASS_DAMPING * _LOWPASS_DAMPING)
    decay, cosine, sine = math.exp(-s * dt), math.cos(wd * dt), math.sin(wd * dt) / wd
    return decay * (cosine + s * sine), decay * sine, -decay * w * w * sine, decay * (cosine - s * sine)
