"""kf_estimator: roll/pitch Kalman filter node (scalar, augmented or Batista), a thin adapter of KfHandler.

Subscribes `imu/data_raw` (sensor_msgs/Imu); publishes `attitude_est`, `gyro_bias`, `imu/data`
and `roll_pitch` (kf_handler.OUTPUT_TOPICS). Parameters: kf_handler.SPECS. Noise parameters and
the mode change at run time (a mode change starts a new filter); QoS parameters are read once.
Its status goes to /diagnostics once a second (nodes/diagnostics.py).

Start-up: the node, its parameters and its subscription exist at once; the core's compiled step is
loaded from numba's cache in a background thread (on the first start after an install, a child
process compiles it first, so that this process does not keep the compiler's memory:
`api.warm_up_in_child`). Samples arriving meanwhile are
queued (up to STARTUP_QUEUE, the oldest dropped and counted beyond) and processed, in order, when
the filter is ready ("filter ready" is logged): paced, at `backlog_speedup` times the rate they arrived
at, from a timer, the samples arriving meanwhile queued behind them ("start-up backlog done" is
logged when the queue is empty; /diagnostics shows the backlog and its rate). Published at once, a
backlog of seconds overran a reader's keep-last history: a Python subscriber taking about 2000
messages/s, depth 1000, received 9622 of 20962 estimates after a 20 s hold (BENCHMARKS.md,
"Session 7: the start-up backlog").

    ros2 run uav_attitude_est kf_estimator --ros-args -p mode:=batista
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections import deque
from typing import Any

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import Imu

from uav_attitude_est.core import api
from uav_attitude_est.data.topics import IMU_INPUT
from uav_attitude_est.nodes import cdr
from uav_attitude_est.nodes.diagnostics import FilterFigures, InputMonitor, KfEstimatorDiagnostics, Status
from uav_attitude_est.nodes.kf_handler import OUTPUT_TOPICS, SPECS, KfConfig, KfHandler, kf_config
from uav_attitude_est.nodes.ros_params import configure
from uav_attitude_est.nodes.runtime import DiagnosticsPublisher, InputWatch, input_qos, run_node

NAME = "kf_estimator"
# A reliable publisher overwrites samples a subscriber has not yet acknowledged beyond this depth: 1 s at
# 1 kHz, so a recorder that lags (a loaded machine) loses nothing; about 1 MB for the four topics.
OUTPUT_QOS_DEPTH = 1000
# samples kept while the filter compiles: 60 s at 1 kHz, about 21 MB of serialized Imu messages (349 bytes
# each); a first start's compile took 12 s idle, 18.8 s on a loaded 2-core machine (BENCHMARKS.md)
STARTUP_QUEUE = 60000
MAX_TAKEN_PER_WAIT = 100  # messages handled per executor wake-up beyond the first
# The start-up backlog's pace is the `backlog_speedup` parameter (2 by default): its samples are
# published at that many times the rate they arrived at (the live ones queued behind them), so a
# reader that takes that many times the input rate gets every estimate, and the backlog takes
# 1 / (backlog_speedup - 1) times as long as it gathered to clear.
DRAIN_PERIOD = 0.01  # s between two chunks of the backlog (steady clock)
DRAIN_MAX_CHUNK = 200  # samples per chunk at most (about 10 ms of the executor): input and services go on


class KfEstimator(Node):
    """Feeds every Imu message to KfHandler and publishes what it returns."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        self.config, _ = configure(self, SPECS, kf_config, self._reconfigure)
        self.handler: KfHandler | None = None  # made when the compiled step is ready
        self.queued: deque[bytes] = deque(maxlen=STARTUP_QUEUE)
        self.dropped_at_start = 0  # samples beyond STARTUP_QUEUE while compiling
        self._queueing = True  # input goes to `queued`: compiling, or the backlog not yet published
        self._first_queued_at: float | None = None  # monotonic, while compiling
        self._last_queued_at = 0.0
        self.backlog = 0  # samples queued when the filter became ready
        self.backlog_rate = 0.0  # Hz the backlog is published at (0: none)
        self._drain_timer = None
        self._drain_budget = 0.0  # samples due, not yet processed (a token bucket)
        self._drain_last = 0.0
        self._drain_start = 0.0
        self._outputs = [
            self.create_publisher(msg_type, topic, OUTPUT_QOS_DEPTH) for topic, msg_type in OUTPUT_TOPICS.items()
        ]
        # serialized in and out (KfHandler.handle_cdr): rclpy's message objects cost 10 times the filter step
        qos = input_qos(self.config.reliability, self.config.qos_depth)
        self._subscription = self.create_subscription(Imu, IMU_INPUT, self._on_imu, qos, raw=True)
        self.input = InputMonitor(time.monotonic())
        self._last_input: bytes | None = None  # serialized
        self._diagnostics = KfEstimatorDiagnostics(NAME, self._subscription.topic_name)
        DiagnosticsPublisher(self, self._diagnostics_status)
        InputWatch(self, self._subscription, self.input, self.config.reliability == "reliable")
        self._compiled = self.create_guard_condition(self._on_compiled)
        self._compile_error: BaseException | None = None
        self._compile_seconds = 0.0
        self._compiled_how = ""
        # destroy_node may come while the compile runs (a node stopped at once): the thread must not
        # then trigger the destroyed guard condition
        self._lifetime = threading.Lock()
        self._destroyed = False
        self._compile_thread = threading.Thread(target=self._compile, args=(self.config.mode,), daemon=True)
        self._compile_thread.start()
        self.get_logger().info(
            f"started, mode {self.config.mode!r}: {self.config.params[self.config.mode]}; "
            "compiling the filter (or loading it from numba's cache), input queued until it is ready"
        )

    def _compile(self, mode: str) -> None:
        """Background thread: compile the mode's step, then wake the executor (`_on_compiled`)."""
        start = time.perf_counter()
        try:
            self._compiled_how = api.warm_up_in_child(mode)
        except BaseException as exc:  # noqa: BLE001 - handed to the executor thread, raised there
            self._compile_error = exc
        self._compile_seconds = time.perf_counter() - start
        with self._lifetime:
            if not self._destroyed:
                self._compiled.trigger()

    def destroy_node(self) -> None:
        with self._lifetime:
            self._destroyed = True
        super().destroy_node()

    def _on_compiled(self) -> None:
        """In the executor: make the handler, start publishing the queued samples in order (`_drain`)."""
        if self._compile_error is not None:
            raise self._compile_error
        self.handler = KfHandler(self.config)  # a mode set meanwhile compiles at its first sample
        self.backlog = len(self.queued)
        arrived = self.backlog + self.dropped_at_start
        span = 0.0 if self._first_queued_at is None else self._last_queued_at - self._first_queued_at
        # arrivals 1 .. n-1 spread over the span; all at once (or one sample): in chunks as fast as they go
        speedup = self.config.backlog_speedup  # read at start-up
        self.backlog_rate = speedup * (arrived - 1) / span if span > 0 and math.isfinite(speedup) else math.inf
        pace = f", at {self.backlog_rate:.0f} Hz" if math.isfinite(self.backlog_rate) else ", at once"
        pace = pace if self.backlog else ""
        self.get_logger().info(
            f"filter ready, mode {self.config.mode!r} ({self._compiled_how}, {self._compile_seconds:.1f} s); "
            f"processing the {self.backlog} sample(s) queued meanwhile ({self.dropped_at_start} dropped){pace}"
        )
        if not self.queued:
            self._queueing = False
            return
        self._drain_start = self._drain_last = time.monotonic()
        self._drain_timer = self.create_timer(DRAIN_PERIOD, self._drain, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._drain()

    def _drain(self) -> None:
        """Timer: the queued samples due since the last chunk (backlog_rate), in order; once the
        queue is empty, input is processed as it comes."""
        now = time.monotonic()
        if math.isinf(self.backlog_rate):
            due = float(DRAIN_MAX_CHUNK)
        else:
            due = min(self._drain_budget + self.backlog_rate * (now - self._drain_last), DRAIN_MAX_CHUNK)
        self._drain_last = now
        n = min(int(due), len(self.queued))
        self._drain_budget = due - n
        for _ in range(n):
            self._process(self.queued.popleft())
        if self.queued:
            return
        self._queueing = False
        self.destroy_timer(self._drain_timer)
        self._drain_timer = None
        self.get_logger().info(
            f"start-up backlog done: {self.backlog} queued sample(s) and those arriving meanwhile processed in "
            f"{time.monotonic() - self._drain_start:.1f} s, now live ({self.dropped_at_start} dropped at start-up)"
        )

    def _reconfigure(self, config: KfConfig) -> None:
        self.config = config
        if self.handler is None:
            self.get_logger().info(f"mode {config.mode!r}, {config.params[config.mode]}: applied when ready")
        elif self.handler.reconfigure(config):
            self.get_logger().info(f"mode changed to {config.mode!r}: new filter, {config.params[config.mode]}")
        else:
            self.get_logger().info(f"parameters of {config.mode!r} now {config.params[config.mode]}")

    def _diagnostics_status(self, now: float) -> Status:
        h = self.handler
        started = h is not None and h.filter.initialized  # a bias and covariance to show (before: "-")
        kf = FilterFigures(
            mode=self.config.mode,
            ready=h is not None,
            queued=len(self.queued),
            dropped_at_start=self.dropped_at_start,
            backlog=self.backlog,
            backlog_rate=self.backlog_rate if self._queueing else 0.0,
            refused={} if h is None else dict(h.refused_by_cause),
            flagged={} if h is None else dict(h.flagged_by_cause),
            restarts=0 if h is None else h.restarts,
            gyro_bias=h.filter.gyro_bias.tolist() if started else None,
            gyro_bias_std=np.sqrt(h.filter.gyro_bias_variance).tolist() if started else None,
            bias_axes="" if h is None else h.filter.spec.bias_axes,
            covariance_trace=h.filter.covariance_trace if started else None,
        )
        hardware_id = "" if self._last_input is None else cdr.frame_id(self._last_input)
        return self._diagnostics.status(hardware_id, self.input.take(now), kf)

    def _on_imu(self, data: bytes) -> None:
        """One message, then those already queued behind it: a wait of the executor costs more than
        the whole handling of a message, so under load one wait serves a burst (bounded, so the
        parameter services and signals still get their turn)."""
        self._take(data)
        handle = self._subscription.handle
        with handle:  # as rclpy's executor and wait_for_message take a message
            for _ in range(MAX_TAKEN_PER_WAIT):
                taken = handle.take_message(Imu, True)
                if taken is None:
                    break
                self._take(taken[0])

    def _take(self, data: bytes) -> None:
        now = time.monotonic()
        self.input.arrived(now)
        self._last_input = data
        if self._queueing:
            self.dropped_at_start += len(self.queued) == STARTUP_QUEUE
            self.queued.append(data)
            if self.handler is None:
                self._first_queued_at = now if self._first_queued_at is None else self._first_queued_at
                self._last_queued_at = now
            return
        self._process(data)

    def _process(self, data: bytes) -> None:
        noted, restarts = self.handler.noted, self.handler.restarts
        outputs = self.handler.handle_cdr(data)
        stamp = self.handler.filter.last_stamp
        if stamp is not None:
            self.input.stamped(stamp)
        if self.handler.restarts != restarts:
            self.get_logger().warning(self.handler.last_restart)
        if self.handler.noted != noted:
            for warning in self.handler.warnings(time.monotonic()):
                self.get_logger().warning(warning)
        if outputs is None:
            return
        for publisher, message in zip(self._outputs, outputs, strict=True):
            publisher.publish(message)


def main(args: list[str] | None = None) -> int:
    """`ros2 run uav_attitude_est kf_estimator [--ros-args ...]`."""
    return run_node(KfEstimator, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
