"""Bad IMU samples through KfHandler (the node's and replay's hot path): counted per cause, warned
about per cause (throttled), never a non-finite estimate published, the estimate back once the input
is sane (issue 10).

The stream is exact physics (sim.rotating_body at 100 Hz: accel = R^T g, no linear acceleration),
so after a fault the accelerometer alone gives the attitude again: the settled error is the
filter's usual (< 0.5 deg on this motion), not a tolerance of the fault.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est import MODES
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.core.stamps import seconds_to_stamp
from uav_attitude_est.nodes.kf_handler import ESTIMATE_NOT_FINITE, OUTPUT_TOPICS, WARNING_PERIOD, KfHandler, kf_config
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.ros  # rclpy's messages and serialization

RATE = 100.0
NOT_FINITE = "a value is not finite"


def _message(t: float, gyro, accel) -> bytes:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = seconds_to_stamp(t)
    msg.header.frame_id = "imu_link"
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = (float(v) for v in gyro)
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (float(v) for v in accel)
    return serialize_message(msg)


def _faults(k: int, gyro, accel) -> tuple[str | None, tuple, tuple]:
    """The fault injected at sample k of the burst (cycling through the kinds), and its values."""
    kind = k % 5
    if kind == 0:
        return NOT_FINITE, (math.nan, gyro[1], gyro[2]), accel
    if kind == 1:
        return NOT_FINITE, gyro, (accel[0], math.inf, accel[2])
    if kind == 2:
        return NOT_FINITE, (-math.inf, math.nan, 0.0), (math.nan,) * 3
    if kind == 3:
        return None, (1e300, gyro[1], gyro[2]), accel  # finite, absurd: overflows the state
    return None, gyro, (1e200, -1e200, accel[2])


def _run(mode: str, burst: slice) -> tuple[KfHandler, dict, np.ndarray, list, np.ndarray]:
    """Feed 30 s of rotating_body with every sample in `burst` replaced by a fault."""
    rec = rotating_body(RATE, 30.0)
    t = 1000.0 + rec.t
    handler = KfHandler(kf_config({"mode": mode}))
    expected_not_finite = 0
    published = []  # (index, outputs) of samples that gave outputs
    for k in range(len(t)):
        gyro, accel = rec.gyro[k], rec.accel[k]
        if burst.start <= k < burst.stop:
            cause, gyro, accel = _faults(k - burst.start, gyro, accel)
            expected_not_finite += cause == NOT_FINITE
        outputs = handler.handle_cdr(_message(t[k], gyro, accel))
        if outputs is not None:
            published.append((k, outputs))
    counts = {"fed": len(t), "published": len(published), "not_finite": expected_not_finite}
    index = np.array([k for k, _ in published])
    messages = [
        [deserialize_message(d, msg_type) for d, msg_type in zip(out, OUTPUT_TOPICS.values(), strict=True)]
        for _, out in published
    ]
    return handler, counts, index, messages, rec.reference


def _values(outputs) -> list[float]:
    attitude, bias, imu, roll_pitch = outputs
    q = attitude.quaternion
    values = [q.x, q.y, q.z, q.w, roll_pitch.vector.x, roll_pitch.vector.y, roll_pitch.vector.z]
    values += list(imu.orientation_covariance) + [imu.orientation.x, imu.orientation.w]
    return values + [bias.vector.x, bias.vector.y, bias.vector.z]


@pytest.mark.parametrize("mode", MODES)
def test_a_burst_of_garbage_is_counted_never_published_and_the_estimate_recovers(mode):
    burst = slice(1000, 1100)  # 1 s of faults of every kind, 10 s in
    handler, counts, index, messages, reference = _run(mode, burst)
    # every sample is published or counted as refused, by cause
    assert counts["published"] + handler.refused == counts["fed"]
    assert handler.refused_by_cause[NOT_FINITE] == counts["not_finite"] == 60
    assert handler.refused_by_cause[ESTIMATE_NOT_FINITE] >= 1  # the absurd finite values overflowed it
    assert set(handler.refused_by_cause) == {NOT_FINITE, ESTIMATE_NOT_FINITE}
    # nothing non-finite published (a mode that does not estimate the gyro bias publishes NaN there:
    # documented as "not estimated", the same on every sample)
    bias_estimated = {"scalar": 0, "augmented": 2, "batista": 3}.get(mode, 3)
    for outputs in messages:
        values = _values(outputs)
        assert all(math.isfinite(v) for v in values[: len(values) - 3 + bias_estimated]), values
    # below 1 deg again within 5 s of the burst's end: what is left then is the filter forgetting
    # the accelerometer of 1e200 m/s^2 that scalar and augmented took as a measurement (finite; an
    # |a| range check in the core refuses it); batista is back at once
    q = np.array([[m[0].quaternion.x, m[0].quaternion.y, m[0].quaternion.z, m[0].quaternion.w] for m in messages])
    error = np.degrees(inclination_error(q, reference[index]))
    after = index >= burst.stop + 5 * RATE
    assert error[after].mean() < 0.5 and error[after].max() < 1.0, (error[after].mean(), error[after].max())


def test_warnings_per_cause_throttled():
    handler = KfHandler(kf_config({}))
    rec = rotating_body(RATE, 1.0)
    for k in range(10):
        handler.handle_cdr(_message(1000.0 + rec.t[k], rec.gyro[k], rec.accel[k]))
    stamp = 1000.0 + rec.t[9]
    handler.handle_cdr(_message(stamp + 0.01, (math.nan, 0.0, 0.0), rec.accel[10]))
    handler.handle_cdr(_message(stamp - 0.5, rec.gyro[10], rec.accel[10]))  # a stamp back: the other cause
    first = handler.warnings(now=100.0)
    assert len(first) == 2 and any(NOT_FINITE in w for w in first) and any("stamp" in w for w in first)
    handler.handle_cdr(_message(stamp + 0.02, (math.nan, 0.0, 0.0), rec.accel[10]))
    assert handler.warnings(now=100.0 + WARNING_PERIOD / 2) == []  # throttled
    later = handler.warnings(now=100.0 + WARNING_PERIOD)
    assert later == [f"2 IMU sample(s) refused so far: {NOT_FINITE}; last: {handler.last_error}"]
    assert handler.warnings(now=200.0) == []  # nothing new since
