"""kf_estimator in process: every mode, its outputs, parameter checks, run-time changes, bad samples."""

from __future__ import annotations

import math
import re
import threading
import time

import numpy as np
import pytest
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from ros_harness import REFERENCE_TOPIC, Harness, imu_messages, write_test_bag
from sensor_msgs.msg import Imu

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core import modes
from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion
from uav_attitude_est.data.bags import read_imu, read_quaternions
from uav_attitude_est.nodes.kf_estimator import KfEstimator
from uav_attitude_est.nodes.kf_handler import DEFAULT_YAW_VARIANCE, SPECS
from uav_attitude_est.nodes.ros_params import StartupError

pytestmark = pytest.mark.ros

RELIABLE_INPUT = [Parameter("reliability", value="reliable"), Parameter("qos_depth", value=10000)]


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return write_test_bag(tmp_path_factory.mktemp("kf") / "bag", rate=100.0, duration=20.0)


@pytest.fixture
def harness():
    h = Harness()
    for topic, msg_type in [
        ("/attitude_est", QuaternionStamped),
        ("/gyro_bias", Vector3Stamped),
        ("/imu/data", Imu),
        ("/roll_pitch", Vector3Stamped),
    ]:
        h.listen(topic, msg_type)
    yield h
    h.close()


def _quaternions(msgs):
    return np.array([[m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w] for m in msgs])


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
def test_each_mode_publishes_the_core_estimates(harness, bag, mode):
    node = harness.add(
        KfEstimator(context=harness.context, parameter_overrides=[Parameter("mode", value=mode), *RELIABLE_INPUT])
    )
    messages = imu_messages(bag)
    # 120 s: run alone with an empty numba cache, the node compiles its step first (35-50 s on this
    # project's loaded 2-core machines, BENCHMARKS.md "Session 7: warm start"), then publishes the queue
    expect = {t: len(messages) for t in ("/attitude_est", "/roll_pitch", "/gyro_bias")}
    harness.publish(messages, expect, timeout=120.0)
    assert node.handler.refused == 0
    # The node's numbers are the batch API's, to the last bit (same core step, same stamps).
    imu = read_imu(bag)
    batch = estimate(imu.t, imu.gyro, imu.accel, mode=mode)
    np.testing.assert_array_equal(_quaternions(harness.received["/attitude_est"]), batch.quaternion)
    roll_pitch = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in harness.received["/roll_pitch"]])
    np.testing.assert_array_equal(roll_pitch[:, 0], batch.roll)
    np.testing.assert_array_equal(roll_pitch[:, 1], batch.pitch)
    assert not roll_pitch[:, 2].any()
    # gyro_bias finite on every axis: the parameter (0) on the axes the mode does not estimate; its
    # /diagnostics std says which those are
    bias = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in harness.received["/gyro_bias"]])
    np.testing.assert_array_equal(bias, batch.gyro_bias)
    assert np.isfinite(bias).all()
    values = node._diagnostics_status(time.monotonic()).values
    assert values["gyro bias std (deg/s)"].count("fixed (parameter)") == 3 - len(modes.get(mode).bias_axes)
    assert "nan" not in values["gyro bias (deg/s)"] + values["gyro bias std (deg/s)"]
    # And the estimate is good: noiseless physics, after the first seconds.
    _, q_true = read_quaternions(bag, REFERENCE_TOPIC)
    error = np.degrees(inclination_error(batch.quaternion, q_true))[len(q_true) // 4 :]
    assert error.mean() < 1.0, f"{mode}: mean inclination error {error.mean():.3f} deg"


def test_output_messages(harness, bag):
    harness.add(
        KfEstimator(context=harness.context, parameter_overrides=[Parameter("frame_id", value="odom"), *RELIABLE_INPUT])
    )
    messages = imu_messages(bag)[:50]
    harness.publish(messages, {t: 50 for t in ["/attitude_est", "/gyro_bias", "/imu/data", "/roll_pitch"]})
    attitude, bias = harness.received["/attitude_est"][-1], harness.received["/gyro_bias"][-1]
    imu_out, roll_pitch = harness.received["/imu/data"][-1], harness.received["/roll_pitch"][-1]
    source = messages[-1]
    for msg in (attitude, bias, imu_out, roll_pitch):
        assert msg.header.stamp == source.header.stamp
    assert attitude.header.frame_id == "odom"
    assert imu_out.header.frame_id == bias.header.frame_id == roll_pitch.header.frame_id == "imu_link"
    # imu/data is the input with orientation filled
    assert imu_out.angular_velocity == source.angular_velocity
    assert imu_out.linear_acceleration == source.linear_acceleration
    assert imu_out.orientation == attitude.quaternion
    cov = np.array(imu_out.orientation_covariance).reshape(3, 3)
    assert cov[2, 2] == DEFAULT_YAW_VARIANCE
    assert cov[0, 0] > 0 and cov[1, 1] > 0 and cov[0, 2] == cov[1, 2] == 0.0
    assert np.all(np.isfinite([bias.vector.x, bias.vector.y, bias.vector.z]))  # batista estimates the bias


def test_refused_samples_are_counted_not_fatal(harness, bag):
    node = harness.add(KfEstimator(context=harness.context, parameter_overrides=RELIABLE_INPUT))
    messages = imu_messages(bag)[:20]
    bad = imu_messages(bag)[10]
    bad.angular_velocity.x = math.nan
    old = imu_messages(bag)[5]  # a stamp before the last one
    harness.publish([*messages[:10], bad, old, *messages[10:]], {"/attitude_est": 20})
    assert node.handler.refused == 2
    assert "not finite" in node.handler.last_error or "stamp" in node.handler.last_error


def test_run_time_parameters(harness, bag):
    node = harness.add(KfEstimator(context=harness.context, parameter_overrides=RELIABLE_INPUT))
    assert harness.spin_until(lambda: node.handler is not None)
    before = node.get_parameter("batista.accel_noise").value
    result = node.set_parameters([Parameter("batista.accel_noise", value=-1.0)])[0]
    assert not result.successful and "batista.accel_noise" in result.reason
    assert node.get_parameter("batista.accel_noise").value == before
    assert node.handler.filter.params.accel_noise == before
    result = node.set_parameters([Parameter("mode", value="foo")])[0]
    assert not result.successful and "'mode'" in result.reason and "batista" in result.reason
    assert node.handler.config.mode == "batista"
    # a valid noise change reaches the running filter, its state kept
    harness.publish(imu_messages(bag)[:10], {"/attitude_est": 10})
    filter_before = node.handler.filter
    assert node.set_parameters([Parameter("batista.accel_noise", value=0.5)])[0].successful
    assert node.handler.filter is filter_before and node.handler.filter.params.accel_noise == 0.5
    # a mode change makes a new filter
    assert node.set_parameters([Parameter("mode", value="scalar")])[0].successful
    assert node.handler.filter.mode == "scalar" and not node.handler.filter.initialized
    # QoS is read once
    assert not node.set_parameters([Parameter("reliability", value="best_effort")])[0].successful
    # arrays are reported as the list that was set (rclpy hands them over as array('d', ...))
    result = node.set_parameters([Parameter("scalar.measurement_noise", value=[0.1, 0.0])])[0]
    assert not result.successful
    must = "must be a list of 2 floating-point numbers, > 0 [rad^2*s]"
    assert result.reason == f"parameter 'scalar.measurement_noise' = [0.1, 0.0]: {must}"


def test_start_up_answers_at_once_and_queues_samples_until_the_filter_is_ready(harness, bag, monkeypatch):
    """The compiled step is made in a background thread (seconds on a first start): held here until released."""
    import uav_attitude_est.core.api as api
    import uav_attitude_est.nodes.kf_estimator as kf_estimator

    release = threading.Event()
    real_warm_up = api.warm_up
    monkeypatch.setattr(api, "warm_up", lambda mode: (release.wait(30.0), real_warm_up(mode)))
    monkeypatch.setattr(kf_estimator, "STARTUP_QUEUE", 150)
    node = harness.add(KfEstimator(context=harness.context, parameter_overrides=RELIABLE_INPUT))
    assert node.get_parameter("mode").value == "batista" and node.describe_parameter("mode").description
    assert node.set_parameters([Parameter("batista.accel_noise", value=0.5)])[0].successful
    messages = imu_messages(bag)[:200]
    harness.publish(messages, {})
    assert harness.spin_until(lambda: node.dropped_at_start == 50)
    assert node.handler is None and len(node.queued) == 150 and not harness.received["/attitude_est"]
    release.set()
    assert harness.spin_until(lambda: len(harness.received["/attitude_est"]) == 150)
    # the newest 150 samples, in order, through the filter with the parameter set meanwhile
    imu = read_imu(bag)
    batch = estimate(imu.t[50:200], imu.gyro[50:200], imu.accel[50:200], mode="batista", accel_noise=0.5)
    np.testing.assert_array_equal(_quaternions(harness.received["/attitude_est"]), batch.quaternion)


def test_a_reader_that_keeps_up_gets_every_estimate_of_the_start_up_backlog(bag, monkeypatch, request):
    """Input at 100 Hz, 3 s of it queued while the warm-up is held, then the rest live: a reliable
    reader with a keep-last history of 50 (0.5 s of input) that takes each message as it comes (raw,
    in the node's executor) gets the estimate of every sample, in order. Published at once, the
    queued estimates overran its history (the node drained its queue in one callback): only the
    last 50 of the backlog arrived. 100 Hz: this executor takes about 500 messages/s on a loaded
    2-core machine (measured), above the backlog's pace (backlog_speedup 1.5 x 100 Hz here, the
    parameter's default 2; at 3, under a load average of 6.6, this reader got 568 and 586 of 600)."""
    import uav_attitude_est.core.api as api

    release = threading.Event()
    real_warm_up = api.warm_up
    monkeypatch.setattr(api, "warm_up", lambda mode: (release.wait(30.0), real_warm_up(mode)))
    harness = Harness()  # no listeners of message objects: only this reader
    request.addfinalizer(harness.close)
    speedup = Parameter("backlog_speedup", value=1.5)
    node = harness.add(KfEstimator(context=harness.context, parameter_overrides=[*RELIABLE_INPUT, speedup]))
    stamps = []  # the serialized stamp (sec, nanosec) of each estimate received
    shallow = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50, reliability=ReliabilityPolicy.RELIABLE)
    harness.probe.create_subscription(
        QuaternionStamped, "/attitude_est", lambda d: stamps.append(d[4:12]), shallow, raw=True
    )
    assert harness.spin_until(lambda: harness.imu_publisher.get_subscription_count() >= 1, 10.0)
    assert harness.spin_until(lambda: node._outputs[0].get_subscription_count() >= 1, 10.0)
    messages = imu_messages(bag)[:600]
    rate, held = 100.0, 300
    start = time.perf_counter()
    for k, msg in enumerate(messages):
        if k == held:
            release.set()
        while time.perf_counter() < start + k / rate:
            harness.executor.spin_once(timeout_sec=0.0)
        harness.imu_publisher.publish(msg)
    harness.spin_until(lambda: len(stamps) >= len(messages) and not node._queueing, 20.0)
    assert node.backlog >= held and node.dropped_at_start == 0
    # the pace: 1.5 x the arrival rate, measured by the node over the held samples (paced at 100 Hz in
    # this thread; a late spin on a loaded machine stretches one step, not the 3 s span, by more than 10 %)
    assert 0.9 * 1.5 * rate < node.backlog_rate < 1.1 * 1.5 * rate, node.backlog_rate
    assert len(stamps) == len(messages), f"{len(stamps)} of {len(messages)} estimates; backlog {node.backlog}"
    # every one, in order (CDR of a stamp: 4 bytes of encapsulation, then sec and nanosec)
    assert stamps == [serialize_message(m.header.stamp)[4:12] for m in messages]


def test_a_node_destroyed_while_compiling_stops_cleanly(harness, monkeypatch):
    """The compile thread finishing after destroy_node must not touch the destroyed node."""
    import uav_attitude_est.core.api as api

    release = threading.Event()
    real_warm_up = api.warm_up
    monkeypatch.setattr(api, "warm_up", lambda mode: (release.wait(30.0), real_warm_up(mode)))
    failures = []
    monkeypatch.setattr(threading, "excepthook", failures.append)
    node = KfEstimator(context=harness.context)
    node.destroy_node()
    release.set()
    node._compile_thread.join(30.0)
    assert not node._compile_thread.is_alive() and failures == []


@pytest.mark.parametrize(
    ("override", "message"),
    [
        (Parameter("mode", value="foo"), "parameter 'mode' = 'foo': must be one of 'scalar', 'augmented', 'batista'"),
        (Parameter("scalar.measurement_noise", value=[1e-3, -1.0]), "parameter 'scalar.measurement_noise'"),
        (Parameter("batista.accel_noise", value=0.0), "parameter 'batista.accel_noise' = 0.0: must be > 0"),
        (Parameter("batista.accel_noise", value=-1.0), "parameter 'batista.accel_noise' = -1.0: must be > 0 [m^2/s^3]"),
        (Parameter("gravity", value=9), "parameter 'gravity' = 9: must be a floating-point number (write 1.0, not 1)"),
        (Parameter("qos_depth", value=0), "parameter 'qos_depth' = 0: must be >= 1"),
        (Parameter("imu_frame", value="ned"), "parameter 'imu_frame' = 'ned': must be one of 'flu', 'frd'"),
    ],
)
def test_invalid_start_up_parameters_are_refused(override, message):
    h = Harness()
    try:
        with pytest.raises(StartupError, match=re.escape(message)):
            KfEstimator(context=h.context, parameter_overrides=[override])
    finally:
        h.close()


def test_default_sensor_data_qos_receives_from_reliable_publisher(harness, bag):
    harness.add(KfEstimator(context=harness.context))  # best effort, depth 5: may drop under load, not here
    harness.publish(imu_messages(bag)[:3], {"/attitude_est": 3})


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
def test_frd_imu(harness, tmp_path, mode):
    """The seed's drone axes (accel z about -9.81 when level): imu_frame frd, angles in its convention."""
    bag = write_test_bag(tmp_path / "frd", duration=20.0, frame="frd")
    overrides = [Parameter("mode", value=mode), Parameter("imu_frame", value="frd"), *RELIABLE_INPUT]
    harness.add(KfEstimator(context=harness.context, parameter_overrides=overrides))
    messages = imu_messages(bag)
    harness.publish(messages, {"/attitude_est": len(messages), "/roll_pitch": len(messages)})
    _, q_true = read_quaternions(bag, REFERENCE_TOPIC)
    settled = slice(len(q_true) // 4, None)
    error = np.degrees(inclination_error(_quaternions(harness.received["/attitude_est"]), q_true))[settled]
    assert error.mean() < 1.0, f"{mode} frd: mean inclination error {error.mean():.3f} deg"
    roll_true, pitch_true = roll_pitch_from_quaternion(q_true, "frd")
    rp = np.array([[m.vector.x, m.vector.y] for m in harness.received["/roll_pitch"]])
    assert np.degrees(np.abs(rp[settled, 0] - roll_true[settled])).mean() < 1.0
    assert np.degrees(np.abs(rp[settled, 1] - pitch_true[settled])).mean() < 1.0


def test_every_parameter_is_described():
    h = Harness()
    try:
        node = KfEstimator(context=h.context)
        names = [s.name for s in SPECS]
        for name, d in zip(names, node.describe_parameters(names), strict=True):
            assert d.description and d.name == name
        d = node.describe_parameter("batista.accel_noise")
        assert "[m^2/s^3]" in d.description and "> 0" in d.additional_constraints
        assert d.floating_point_range[0].from_value == 0.0 and d.floating_point_range[0].to_value == math.inf
        assert "one of 'scalar', 'augmented', 'batista'" in node.describe_parameter("mode").additional_constraints
        assert node.describe_parameter("reliability").read_only
        node.destroy_node()
    finally:
        h.close()


def test_a_bag_played_again_restarts_the_filter(bag):
    # `play` twice into a running node (or a simulation restarted): the stamps jump back by the whole
    # bag. Without a restart every sample of the second pass would be refused; with it, the second
    # pass gives exactly the first pass's estimates. A small step back is still refused.
    from uav_attitude_est.nodes.kf_handler import KfHandler, kf_config

    handler = KfHandler(kf_config({}))
    messages = imu_messages(bag)
    first = [handler.handle(m).attitude_est.quaternion for m in messages]
    assert handler.handle(messages[-50]) is None and handler.refused == 1  # 0.5 s back: refused
    second = [handler.handle(m).attitude_est.quaternion for m in messages]
    assert handler.restarts == 1 and "filter restarted" in handler.last_restart
    assert second == first
