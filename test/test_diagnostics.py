"""/diagnostics: the statuses from the figures (no ROS), then the nodes publishing them.

Rates and jitters fed here are known, so the figures are checked against them; an input that
stops must turn the status to ERROR within a period after INPUT_TIMEOUT.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from uav_attitude_est.core.status import SampleStatus
from uav_attitude_est.nodes.diagnostics import (
    ERROR,
    INPUT_TIMEOUT,
    OK,
    WARN,
    FilterFigures,
    InputMonitor,
    KfEstimatorDiagnostics,
    WindowFigures,
    characterizer_status,
    inclinometer_status,
)
from uav_attitude_est.nodes.input_watch import REPEAT_EVERY, SILENT_AFTER, Publisher, SilenceLog, why_silent


def _feed(monitor: InputMonitor, arrivals, stamps) -> None:
    for arrival, stamp in zip(arrivals, stamps, strict=True):
        monitor.add(arrival, stamp)


def _running_filter(refused=None, restarts=0, trace=0.02, flagged=None, bias_axes="xyz") -> FilterFigures:
    return FilterFigures(
        mode="batista",
        ready=True,
        queued=0,
        dropped_at_start=0,
        refused=refused or {},
        flagged=flagged or {},
        restarts=restarts,
        gyro_bias=(0.01, -0.02, 0.005),
        gyro_bias_std=(0.001, 0.001, 0.002),
        bias_axes=bias_axes,
        covariance_trace=trace,
    )


@pytest.mark.core
def test_rate_period_and_jitter_of_what_was_fed():
    # 200 Hz stamps with a gaussian period jitter of 0.5 ms, arriving at 200 Hz over one second
    rng = np.random.default_rng(1)
    steps = 0.005 + rng.normal(0.0, 0.0005, 200)
    stamps = 1000.0 + np.cumsum(steps)
    monitor = InputMonitor(now=10.0)
    _feed(monitor, 10.0 + np.arange(200) * 0.005, stamps)
    figures = monitor.take(now=11.0)
    assert figures.received == 200 and figures.rate == pytest.approx(200.0)
    assert figures.stamp_period == pytest.approx(np.mean(steps[1:]), rel=1e-9)
    # the same std as numpy's (population) of the 199 steps; and near the 0.5 ms fed (sampling error ~5 %)
    assert figures.stamp_jitter == pytest.approx(np.std(steps[1:]), rel=1e-6)
    assert figures.stamp_jitter == pytest.approx(0.0005, rel=0.15)
    assert figures.since_last == pytest.approx(11.0 - (10.0 + 199 * 0.005))
    # the next period starts empty
    again = monitor.take(now=12.0)
    assert again.received == 200 and again.rate == 0.0 and math.isnan(again.stamp_period)


@pytest.mark.core
def test_kf_estimator_ok_then_error_when_the_input_stops():
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    monitor = InputMonitor(now=0.0)
    _feed(monitor, np.arange(100) * 0.01, 1000.0 + np.arange(100) * 0.01)
    status = diagnostics.status("imu_link", monitor.take(now=1.0), _running_filter())
    assert (status.level, status.message) == (OK, "running, 100 Hz")
    assert status.name == "kf_estimator: attitude filter" and status.hardware_id == "imu_link"
    assert status.values["input rate (Hz)"] == "100.0" and status.values["stamp period (ms)"] == "10.000"
    assert status.values["gyro bias (deg/s)"] == "[0.573, -1.15, 0.286]"
    assert status.values["gyro bias std (deg/s)"] == "[0.0573, 0.0573, 0.115]"
    # nothing for 0.5 s: still fine; for more than INPUT_TIMEOUT: ERROR, saying how long
    assert diagnostics.status("imu_link", monitor.take(now=1.49), _running_filter()).level == OK
    stopped = diagnostics.status("imu_link", monitor.take(now=0.99 + INPUT_TIMEOUT + 0.5), _running_filter())
    assert stopped.level == ERROR and stopped.message == "no input for 1.5 s"
    assert stopped.values["time since last input (s)"] == "1.50" and stopped.values["input rate (Hz)"] == "0.0"


@pytest.mark.core
def test_kf_estimator_warns_of_new_refusals_and_restarts_only_in_their_period():
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    monitor = InputMonitor(now=0.0)
    t = 0.0
    statuses = []
    for refused, restarts in [({}, 0), ({"a value is not finite": 3}, 1), ({"a value is not finite": 3}, 1)]:
        _feed(monitor, t + np.arange(100) * 0.01, 1000.0 + t + np.arange(100) * 0.01)
        t += 1.0
        statuses.append(diagnostics.status("imu_link", monitor.take(now=t), _running_filter(refused, restarts)))
    assert [s.level for s in statuses] == [OK, WARN, OK]
    assert statuses[1].message == (
        "3 samples refused in the last period (3 a value is not finite); filter restarted 1 time(s) (stamps went back)"
    )
    assert statuses[2].values["samples refused: a value is not finite"] == "3"
    assert statuses[2].values["filter restarts"] == "1"


@pytest.mark.core
def test_kf_estimator_warns_of_samples_published_with_the_correction_skipped():
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    monitor = InputMonitor(now=0.0)
    saturated = SampleStatus.GYRO_SATURATED.cause
    statuses = []
    for t, flagged in [(1.0, {}), (2.0, {saturated: 4}), (3.0, {saturated: 4})]:
        _feed(monitor, t - 1.0 + np.arange(100) * 0.01, 1000.0 + t + np.arange(100) * 0.01)
        statuses.append(diagnostics.status("imu_link", monitor.take(now=t), _running_filter(flagged=flagged)))
    assert [s.level for s in statuses] == [OK, WARN, OK]
    assert statuses[1].message == f"4 samples flagged in the last period (4 {saturated})"
    assert statuses[2].values[f"samples flagged: {saturated}"] == "4" and statuses[2].values["samples refused"] == "0"


@pytest.mark.core
def test_kf_estimator_before_input_while_compiling_and_a_broken_covariance():
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    compiling = FilterFigures("batista", False, 40, 0, {}, {}, 0, None, None, "", None)
    monitor = InputMonitor(now=0.0)
    first = diagnostics.status("", monitor.take(now=1.0), compiling)
    assert first.level == WARN
    assert first.message == "no input yet on /imu/data_raw; filter compiling (40 samples queued)"
    assert first.values["gyro bias (deg/s)"] == first.values["gyro bias std (deg/s)"] == "-"  # no sample taken yet
    assert first.values["covariance trace"] == "-"
    _feed(monitor, 1.0 + np.arange(100) * 0.01, 1000.0 + np.arange(100) * 0.01)
    broken = diagnostics.status("imu_link", monitor.take(now=2.0), _running_filter(trace=math.nan))
    assert broken.level == ERROR and broken.message == "filter covariance is not finite"


@pytest.mark.core
def test_kf_estimator_input_refused_before_a_start_is_a_warning_not_a_broken_filter():
    # ready, receiving, but every sample refused (e.g. accelerometer all zero: no start): the filter has
    # no covariance yet, which is not a broken one
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    monitor = InputMonitor(now=0.0)
    _feed(monitor, np.arange(100) * 0.01, 1000.0 + np.arange(100) * 0.01)
    no_start = dataclasses.replace(
        _running_filter({SampleStatus.NO_START.cause: 100}), gyro_bias=None, gyro_bias_std=None, covariance_trace=None
    )
    status = diagnostics.status("imu_link", monitor.take(now=1.0), no_start)
    assert status.level == WARN
    assert status.message == f"100 samples refused in the last period (100 {SampleStatus.NO_START.cause})"
    assert status.values["covariance trace"] == "-"


@pytest.mark.core
def test_jittery_stamps_warn_with_the_figures():
    monitor = InputMonitor(now=0.0)
    steps = np.tile([0.002, 0.008], 50)  # 100 steps, mean 5 ms, std 3 ms: 60 % of the period
    _feed(monitor, np.arange(101) * 0.005, 1000.0 + np.concatenate([[0.0], np.cumsum(steps)]))
    status = inclinometer_status("inclinometer", "/imu/data_raw", "imu_link", monitor.take(now=0.5), 0, 0)
    assert status.level == WARN
    assert status.message == "stamp period jitter 3.00 ms is 60% of the period 5.00 ms"


@pytest.mark.core
def test_inclinometer_refusals():
    monitor = InputMonitor(now=0.0)
    _feed(monitor, np.arange(50) * 0.02, 1000.0 + np.arange(50) * 0.02)
    status = inclinometer_status("inclinometer", "/imu/data_raw", "imu_link", monitor.take(now=1.0), 2, 5)
    assert status.level == WARN and status.message == "3 samples refused in the last period (not finite)"
    assert status.name == "inclinometer: inclinometer" and status.values["samples refused: not finite"] == "5"


@pytest.mark.core
def test_characterizer_window_progress():
    monitor = InputMonitor(now=0.0)
    status = characterizer_status(
        "imu_characterizer", "/imu", "", monitor.take(now=1.0), WindowFigures(None, None, 0, None)
    )
    assert status.level == WARN and status.message == "no input yet on /imu"
    # window 1010 .. 1020 s; stamps 1000 .. 1015 s: half of the window, 501 samples in it
    stamps = 1000.0 + np.arange(1501) * 0.01
    _feed(monitor, 1.0 + np.arange(1501) * 0.01, stamps)
    window = WindowFigures(1010.0, 1020.0, 501, monitor.last_stamp)
    status = characterizer_status("imu_characterizer", "/imu", "imu_link", monitor.take(now=16.01), window)
    assert (status.level, status.message) == (OK, "50% of the window: 501 samples")
    assert status.values["window progress"] == "50%" and status.values["samples in window"] == "501"
    # the input stops before the window's end: ERROR; after it: complete, nothing missing
    stopped = characterizer_status("imu_characterizer", "/imu", "imu_link", monitor.take(now=20.0), window)
    assert stopped.level == ERROR and stopped.message.startswith("no input for 4.0 s")
    done = WindowFigures(1010.0, 1020.0, 1001, 1020.5)
    complete = characterizer_status("imu_characterizer", "/imu", "imu_link", monitor.take(now=30.0), done)
    assert (complete.level, complete.message) == (OK, "window complete: 1001 samples")


# --- the nodes publish them -------------------------------------------------------------------


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    from ros_harness import write_test_bag

    return write_test_bag(tmp_path_factory.mktemp("diag") / "bag", rate=100.0, duration=3.0)


def _node(name: str, context, tmp_path):
    from rclpy.parameter import Parameter

    reliable = [Parameter("reliability", value="reliable"), Parameter("qos_depth", value=1000)]
    if name == "kf_estimator":
        from uav_attitude_est.nodes.kf_estimator import KfEstimator

        return KfEstimator(context=context, parameter_overrides=reliable)
    if name == "inclinometer":
        from uav_attitude_est.nodes.inclinometer import Inclinometer

        return Inclinometer(context=context, parameter_overrides=reliable)
    from uav_attitude_est.nodes.imu_characterizer import ImuCharacterizer

    out = Parameter("output_file", value=str(tmp_path / "imu.yaml"))
    return ImuCharacterizer(context=context, parameter_overrides=[*reliable, out])


@pytest.mark.parametrize(
    ("name", "status_name"),
    [
        ("kf_estimator", "kf_estimator: attitude filter"),
        ("inclinometer", "inclinometer: inclinometer"),
        ("imu_characterizer", "imu_characterizer: window statistics"),
    ],
)
@pytest.mark.ros
@pytest.mark.slow
def test_node_publishes_its_status_at_1_hz_and_an_error_when_the_input_stops(bag, tmp_path, name, status_name):
    import time

    from diagnostic_msgs.msg import DiagnosticArray
    from ros_harness import Harness, imu_messages

    h = Harness()
    try:
        h.listen("/diagnostics", DiagnosticArray)
        node = h.add(_node(name, h.context, tmp_path))
        if name == "kf_estimator":
            assert h.spin_until(lambda: node.handler is not None, 60.0)
        assert h.spin_until(lambda: h.imu_publisher.get_subscription_count() >= 1, 10.0)
        start = time.monotonic()
        for k, msg in enumerate(imu_messages(bag)[:250]):  # 2.5 s at 100 Hz, paced
            h.imu_publisher.publish(msg)
            h.spin_until(lambda k=k: time.monotonic() >= start + (k + 1) * 0.01, 1.0)
        fed = len(h.received["/diagnostics"])

        def statuses():
            return [s for m in h.received["/diagnostics"] for s in m.status if s.name == status_name]

        assert h.spin_until(lambda: any(s.level == b"\x02" for s in statuses()), INPUT_TIMEOUT + 4.0), [
            (s.level, s.message) for s in statuses()
        ]
        while_fed = [{v.key: v.value for v in s.values} for s in statuses()[:fed]]
        running = [v for v in while_fed if v["samples received"] != "0"]
        assert running and statuses()[fed - 1].hardware_id == "imu_link", [s.message for s in statuses()]
        assert running[-1]["stamp period (ms)"] == "10.000"
        # 2.5 s of feeding hold at least one whole 1 s period; the arrivals are paced by this test at
        # 100 Hz on a shared machine, so that period may catch a few samples more or fewer
        assert 70.0 <= max(float(v["input rate (Hz)"]) for v in running) <= 130.0
        stopped = next(s for s in statuses() if s.level == b"\x02")
        assert stopped.message.startswith("no input for ")
        assert {v.key: v.value for v in stopped.values}["samples received"] == "250"
    finally:
        h.close()


@pytest.mark.core
@pytest.mark.parametrize(
    ("mode", "bias_axes", "shown"),
    [
        # modes that estimate no bias, and x and y only (scalar and augmented did, before rest detection
        # measured the others: a mode of one's own may, test/toy_mode.py)
        ("scalar", "", "[fixed (parameter), fixed (parameter), fixed (parameter)]"),
        ("augmented", "xy", "[0.0573, 0.0573, fixed (parameter)]"),
    ],
)
def test_the_gyro_bias_std_of_an_axis_not_estimated_says_it_is_the_parameter(mode, bias_axes, shown):
    # what kf_estimator passes: the filter's variance, NaN on the axes the mode does not estimate
    figures = dataclasses.replace(
        _running_filter(bias_axes=bias_axes), mode=mode, gyro_bias_std=(0.001, 0.001, math.nan)
    )
    monitor = InputMonitor(now=0.0)
    _feed(monitor, np.arange(100) * 0.01, 1000.0 + np.arange(100) * 0.01)
    values = (
        KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw").status("imu", monitor.take(now=1.0), figures).values
    )
    assert values["gyro bias std (deg/s)"] == shown


@pytest.mark.core
def test_kf_estimator_publishing_its_start_up_backlog_warns_until_it_is_done():
    diagnostics = KfEstimatorDiagnostics("kf_estimator", "/imu/data_raw")
    monitor = InputMonitor(now=0.0)
    _feed(monitor, np.arange(100) * 0.01, 1000.0 + np.arange(100) * 0.01)
    draining = dataclasses.replace(_running_filter(), queued=400, backlog=1500, backlog_rate=200.0)
    status = diagnostics.status("imu_link", monitor.take(now=1.0), draining)
    assert status.level == WARN and status.message == "publishing the start-up backlog (400 samples left, 200 Hz)"
    assert (
        status.values["start-up backlog (samples)"] == "1500" and status.values["samples queued at start-up"] == "400"
    )
    _feed(monitor, 1.0 + np.arange(100) * 0.01, 1001.0 + np.arange(100) * 0.01)
    done = dataclasses.replace(draining, queued=0, backlog_rate=0.0)
    assert diagnostics.status("imu_link", monitor.take(now=2.0), done).level == OK


@pytest.mark.core
def test_a_silent_input_is_logged_after_silent_after_then_every_repeat_and_when_samples_come():
    log = SilenceLog(start=100.0)
    t = 100.0 + SILENT_AFTER
    assert log.check(t - 0.01, None) is None
    assert log.check(t, None) == ("waiting", SILENT_AFTER)
    assert log.check(t + REPEAT_EVERY - 0.01, None) is None
    assert log.check(t + REPEAT_EVERY, None) == ("waiting", SILENT_AFTER + REPEAT_EVERY)
    assert log.check(t + REPEAT_EVERY + 0.5, 130.0) == ("first", 30.0)  # the silence it ended
    assert log.check(131.0, 130.9) is None
    assert log.check(130.9 + SILENT_AFTER, 130.9) == ("stopped", SILENT_AFTER)
    assert log.check(130.9 + 2 * SILENT_AFTER, 130.9) is None  # once
    assert log.check(150.0, 149.9) == ("resumed", pytest.approx(19.0))
    quiet = SilenceLog(start=0.0)  # samples within SILENT_AFTER: nothing to say
    assert quiet.check(1.0, 0.5) is None and quiet.check(SILENT_AFTER + 0.1, SILENT_AFTER) is None


@pytest.mark.core
def test_why_an_input_is_silent_from_its_publishers():
    imu, reliable = "sensor_msgs/msg/Imu", True
    assert "no publisher on it (remap the input" in why_silent([], subscribed_reliable=False)
    assert why_silent([], False, had_samples=True) == "no publisher on it any more"
    px4 = [Publisher("px4_msgs/msg/SensorCombined", False)]
    assert why_silent(px4, False) == f"publisher(s) of px4_msgs/msg/SensorCombined on it, not {imu}"
    best_effort = [Publisher(imu, not reliable)]
    assert "offer best effort only and this node subscribes reliable" in why_silent(best_effort, True)
    assert why_silent(best_effort, False) == f"1 publisher(s) of {imu} on it, nothing received from them"
    assert why_silent([*best_effort, Publisher(imu, reliable)], True).startswith("2 publisher(s) of")
