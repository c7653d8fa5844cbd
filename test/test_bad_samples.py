"""Bad IMU samples through KfHandler (the node's and replay's hot path): counted per cause, warned
about per cause (throttled), never a non-finite estimate published, the estimate back once the input
is sane; `replay` reports them on one line (issue 10).

The stream is exact physics (sim.rotating_body at 100 Hz: accel = R^T g, no linear acceleration),
so after a fault the accelerometer alone gives the attitude again: the settled error is the
filter's usual (< 0.5 deg on this motion), not a tolerance of the fault.
"""

from __future__ import annotations

import math
import subprocess
from collections import Counter

import numpy as np
import pytest
from processes import cli
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.core.stamps import seconds_to_stamp
from uav_attitude_est.core.status import SampleStatus
from uav_attitude_est.data.bags import read_quaternions, write_bag
from uav_attitude_est.data.topics import IMU_TOPIC
from uav_attitude_est.nodes.kf_handler import ESTIMATE_NOT_FINITE, OUTPUT_TOPICS, WARNING_PERIOD, KfHandler, kf_config
from uav_attitude_est.sim.rotating_body import rotating_body

pytestmark = pytest.mark.ros  # rclpy's messages and serialization

RATE = 100.0
NOT_FINITE = SampleStatus.NOT_FINITE.cause
SATURATED, IMPLAUSIBLE = SampleStatus.GYRO_SATURATED.cause, SampleStatus.ACCEL_IMPLAUSIBLE.cause
G = 9.80665


def _message(t: float, gyro, accel, frame_id: str = "imu_link") -> bytes:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = seconds_to_stamp(t)
    msg.header.frame_id = frame_id
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = (float(v) for v in gyro)
    msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = (float(v) for v in accel)
    return serialize_message(msg)


KINDS = 8


def _faults(k: int, gyro, accel) -> tuple[str, tuple, tuple]:
    """The fault injected at sample k of the burst (cycling through the kinds), its cause, its values."""
    kind = k % KINDS
    if kind == 0:
        return NOT_FINITE, (math.nan, gyro[1], gyro[2]), accel
    if kind == 1:
        return NOT_FINITE, gyro, (accel[0], math.inf, accel[2])
    if kind == 2:
        return NOT_FINITE, (-math.inf, math.nan, 0.0), (math.nan,) * 3
    if kind == 3:
        return SATURATED, (1e300, gyro[1], gyro[2]), accel  # finite, absurd: clipped to the range
    if kind == 4:
        return SATURATED, (gyro[0], -math.radians(2000.0), gyro[2]), accel  # at the default range
    if kind == 5:
        return IMPLAUSIBLE, gyro, (1e200, -1e200, accel[2])
    if kind == 6:
        return IMPLAUSIBLE, gyro, (0.0, 0.0, 0.0)  # an all-zero dropout
    return IMPLAUSIBLE, gyro, (0.0, 9.0 * G, 0.0)  # above accel_max_g (8 g)


def _run(mode: str, burst: slice, **params) -> tuple[KfHandler, Counter, np.ndarray, list, np.ndarray]:
    """Feed 30 s of rotating_body with every sample in `burst` replaced by a fault."""
    rec = rotating_body(RATE, 30.0)
    t = 1000.0 + rec.t
    handler = KfHandler(kf_config({"mode": mode, **params}))
    injected: Counter[str] = Counter()
    published = []  # (index, outputs) of samples that gave outputs
    for k in range(len(t)):
        gyro, accel = rec.gyro[k], rec.accel[k]
        if burst.start <= k < burst.stop:
            cause, gyro, accel = _faults(k - burst.start, gyro, accel)
            injected[cause] += 1
        outputs = handler.handle_cdr(_message(t[k], gyro, accel))
        if outputs is not None:
            published.append((k, outputs))
    injected["fed"], injected["published"] = len(t), len(published)
    index = np.array([k for k, _ in published])
    messages = [
        [deserialize_message(d, msg_type) for d, msg_type in zip(out, OUTPUT_TOPICS.values(), strict=True)]
        for _, out in published
    ]
    return handler, injected, index, messages, rec.reference


def _values(outputs) -> list[float]:
    attitude, bias, imu, roll_pitch = outputs
    q = attitude.quaternion
    values = [q.x, q.y, q.z, q.w, roll_pitch.vector.x, roll_pitch.vector.y, roll_pitch.vector.z]
    values += list(imu.orientation_covariance) + [imu.orientation.x, imu.orientation.w]
    return values + [bias.vector.x, bias.vector.y, bias.vector.z]


@pytest.mark.parametrize("mode", MODES)
def test_a_burst_of_garbage_is_counted_never_published_and_the_estimate_recovers(mode):
    burst = slice(1000, 1000 + 13 * KINDS)  # 1 s of faults of every kind, 10 s in
    handler, injected, index, messages, reference = _run(mode, burst)
    # non-finite samples are refused, the others published with the correction skipped: each counted
    # by its cause, equal to what was injected
    assert injected["published"] + handler.refused == injected["fed"]
    assert injected[NOT_FINITE] == 39 and dict(handler.refused_by_cause) == {NOT_FINITE: 39}
    assert dict(handler.flagged_by_cause) == {SATURATED: injected[SATURATED], IMPLAUSIBLE: injected[IMPLAUSIBLE]}
    assert handler.restarts == 0
    # nothing non-finite published (a mode that does not estimate the gyro bias publishes NaN there:
    # documented as "not estimated", the same on every sample)
    bias_estimated = {"scalar": 0, "augmented": 2, "batista": 3}.get(mode, 3)
    for outputs in messages:
        values = _values(outputs)
        assert all(math.isfinite(v) for v in values[: len(values) - 3 + bias_estimated]), values
    # below 1 deg again within 5 s of the burst's end: the error left then is the gyro having
    # been integrated clipped at its range during the burst, and corrected away at the filter's rate
    q = np.array([[m[0].quaternion.x, m[0].quaternion.y, m[0].quaternion.z, m[0].quaternion.w] for m in messages])
    error = np.degrees(inclination_error(q, reference[index]))
    after = index >= burst.stop + 5 * RATE
    assert error[after].mean() < 0.5 and error[after].max() < 1.0, (error[after].mean(), error[after].max())


@pytest.mark.parametrize("mode", MODES)
def test_with_the_range_checks_off_an_absurd_gyro_restarts_the_filter_unpublished(mode):
    # gyro_range inf (a user's choice): a gyro of 1e300 rad/s overflows the state; never published,
    # the filter starts again from the next sample
    burst = slice(1000, 1001)
    rec = rotating_body(RATE, 12.0)
    handler = KfHandler(kf_config({"mode": mode, "gyro_range": math.inf}))
    published = 0
    for k in range(len(rec.t)):
        gyro = (1e300, 0.0, 0.0) if burst.start <= k < burst.stop else rec.gyro[k]
        outputs = handler.handle_cdr(_message(1000.0 + rec.t[k], gyro, rec.accel[k]))
        if outputs is not None:
            published += 1
            attitude = deserialize_message(outputs[0], OUTPUT_TOPICS["attitude_est"])
            assert math.isfinite(attitude.quaternion.w)
    assert dict(handler.refused_by_cause) == {ESTIMATE_NOT_FINITE: 1} and published == len(rec.t) - 1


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
    # a published sample with the correction skipped is warned about by its own cause
    handler.handle_cdr(_message(stamp + 0.03, rec.gyro[10], (0.0, 0.0, 0.0)))
    assert handler.warnings(now=300.0) == [
        f"1 IMU sample(s) published so far with: {IMPLAUSIBLE}; last: IMU sample at t = {float(stamp + 0.03)!r} s"
    ]


def test_replay_reports_bad_samples_per_cause_on_one_line_and_writes_the_rest(tmp_path):
    rec = rotating_body(RATE, 5.0)
    t, gyro, accel = 1000.0 + rec.t, rec.gyro.copy(), rec.accel.copy()
    gyro[100, 0] = math.nan
    accel[200] = 0.0  # an all-zero dropout: published, correction skipped
    t[300] = t[299]  # a repeated stamp
    bag = write_bag(tmp_path / "in", imu={IMU_TOPIC: ImuSeries(t, gyro, accel, "imu_link")})
    result = subprocess.run(cli("replay", str(bag), str(tmp_path / "out")), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    report = [line for line in result.stderr.splitlines() if line.startswith("replay: IMU samples")]
    assert report == [
        "replay: IMU samples refused 2 (1 a value is not finite; 1 its stamp is not after the previous sample's), "
        f"flagged 1 (1 {IMPLAUSIBLE})"
    ]
    # what was published is estimate()'s rows of the samples taken, bit for bit
    batch = estimate(t, gyro, accel)
    taken = batch.status >= 0
    assert batch.count(SampleStatus.ACCEL_IMPLAUSIBLE) == 1 and np.count_nonzero(~taken) == 2
    _, q = read_quaternions(tmp_path / "out", "/attitude_est")
    np.testing.assert_array_equal(q, batch.quaternion[taken])


def test_a_zero_stamp_mid_stream_restarts_the_node_and_the_next_real_stamp_reinitialises():
    # estimate() refuses a stamp back (test_time.py); the handler restarts on one over time_jump_reset,
    # so a lone zero stamp (a driver glitch) is published from a fresh start, and the next real stamp,
    # 1000 s after it, re-initialises the attitude (a gap over max_gap) keeping the bias estimate
    rec = rotating_body(RATE, 12.0)
    handler = KfHandler(kf_config({}))
    published = []
    for k in range(len(rec.t)):
        stamp = 0.0 if k == 500 else 1000.0 + rec.t[k]
        outputs = handler.handle_cdr(_message(stamp, rec.gyro[k], rec.accel[k]))
        published.append(deserialize_message(outputs[0], OUTPUT_TOPICS["attitude_est"]).quaternion)
    assert handler.restarts == 1 and handler.refused == 0
    assert dict(handler.flagged_by_cause) == {SampleStatus.REINITIALISED.cause: 1}
    q = np.array([[m.x, m.y, m.z, m.w] for m in published])
    error = np.degrees(inclination_error(q, rec.reference))
    assert error[501:].max() < 0.5  # from the accelerometer at once, exact on this motion
    assert any("re-initialised" in w for w in handler.warnings(now=0.0))


def test_unset_stamps_are_refused_saying_the_stamp_is_zero():
    # a publisher that leaves header.stamp at 0 (`ros2 topic pub` without `stamp: now`): the first
    # sample starts the filter, every later one is refused, and the warning says why
    handler = KfHandler(kf_config({}))
    for _ in range(3):
        handler.handle_cdr(_message(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81)))
    assert handler.refused == 2 and handler.last_error.endswith("(header.stamp is 0: does the publisher fill it in?)")
    assert handler.warnings(now=0.0) == [
        f"2 IMU sample(s) refused so far: {SampleStatus.TIME_NOT_INCREASING.cause}; last: {handler.last_error}"
    ]


# what KfHandler keeps of the samples it refused, flagged and restarted on (/diagnostics, warnings, replay's report)
RECORDS = ("refused", "refused_by_cause", "flagged_by_cause", "last_error", "noted", "_last_by_cause", "restarts")


@pytest.mark.parametrize("mode", MODES)
def test_replay_batch_gives_what_handle_cdr_gives_message_by_message(mode):
    # `replay` runs handle_cdr_many (the filter in batch): on a stream with every event handle_cdr
    # decides per sample (faults of every kind, stamps back by more than time_jump_reset, a zero stamp,
    # a run of absurd gyros that each overflow the state) its outputs are the same bytes, its records
    # the same, in blocks of any size (one block holds many restarts, more than RERUN_WINDOW apart or not),
    # whether the block's messages share a layout (laid out as arrays) or not (a frame_id of another length)
    rng = np.random.default_rng(9)
    rec = rotating_body(RATE, 40.0)
    n = len(rec.t)
    t, gyro, accel = 1000.0 + rec.t, rec.gyro.copy(), rec.accel.copy()
    for k in rng.choice(np.arange(1, n), 80, replace=False):
        event = k % (KINDS + 4)
        if event < KINDS:
            _, gyro[k], accel[k] = _faults(event, gyro[k], accel[k])
        elif event == KINDS:
            t[k:] -= 3.0  # the recording jumps back: a restart
        elif event == KINDS + 1:
            t[k] = 0.0  # a driver's zero stamp: a restart, then a gap
        elif event == KINDS + 2:
            t[k] = t[k - 1]  # a repeated stamp: refused
        else:
            gyro[k] = (1e300, 0.0, 0.0)  # the state overflows: refused, the filter restarted
    gyro[2000:2100] = (1e300, 0.0, 0.0)  # 50 restarts in a row (each absurd sample after one starts the filter)
    frame_ids = ["imu_link"] * n
    frame_ids[3000], frame_ids[3500] = "imu", "a_longer_imu_frame"  # their blocks are laid out one by one
    messages = [_message(t[k], gyro[k], accel[k], frame_ids[k]) for k in range(n)]
    values = {"mode": mode, "gyro_range": math.inf}  # absurd gyros overflow the state instead of saturating
    one = KfHandler(kf_config(values))
    expected = [one.handle_cdr(m) for m in messages]
    assert one.restarts > 5 and one.refused_by_cause[ESTIMATE_NOT_FINITE] > 50  # the stream has the events
    for block in (n, 777, 50):
        many = KfHandler(kf_config(values))
        outputs = [out for start in range(0, n, block) for out in many.handle_cdr_many(messages[start : start + block])]
        assert outputs == expected, block
        assert [getattr(many, name) for name in RECORDS] == [getattr(one, name) for name in RECORDS], block
