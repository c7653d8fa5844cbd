"""What every node shares: `main()` (init, construct, spin, shutdown), the input QoS, /diagnostics, the
log lines about a silent input."""

from __future__ import annotations

import gc
import signal
import sys
import time
from collections.abc import Callable

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

from uav_attitude_est import nodes
from uav_attitude_est.nodes.diagnostics import InputMonitor, Status
from uav_attitude_est.nodes.input_watch import Publisher, SilenceLog, why_silent
from uav_attitude_est.nodes.ros_imports import defer_code_generator
from uav_attitude_est.nodes.ros_params import StartupError

defer_code_generator()  # before any node loads a message type support (nodes/ros_imports.py)


def input_qos(reliability: str, depth: int) -> QoSProfile:
    """Sensor-data QoS (keep last, volatile) with the reliability asked for."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if reliability == "best_effort" else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


SIGNAL_CHECK_PERIOD = 0.1  # s


def _interrupt(signum: int, frame: object) -> None:
    # A Ctrl-C in a terminal reaches the whole process group, and `ros2 launch` forwards one more
    # SIGINT: the signals after the first must not interrupt the shutdown (the characterizer saves).
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    raise KeyboardInterrupt


def release_collector() -> None:
    """In a node's process, once the node is built: what exists is frozen (`gc.freeze`: the imports'
    objects never scanned again) and the garbage collector, off since the imports, back on
    (nodes/__init__.py); elsewhere nothing."""
    if nodes.COLLECTOR_HELD:
        nodes.COLLECTOR_HELD = False
        gc.freeze()
        gc.enable()


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> int:
    """rclpy.init, build the node, spin until SIGINT/SIGTERM, destroy it, shutdown; 1 if it cannot start.

    The signals stop the spin (KeyboardInterrupt) while the context is still valid, so a node's
    `destroy_node` can still log and save (imu_characterizer writes its file there).
    """
    for sig in (signal.SIGINT, signal.SIGTERM):  # SIGINT too: a shell starts background jobs with it ignored
        signal.signal(sig, _interrupt)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - rcl reports bad arguments (e.g. a params file) as RCLError
        print(f"[{name}] cannot start: {exc}", file=sys.stderr, flush=True)
        return 1
    node = None
    try:
        # One try from the node's construction to the spin: a signal can land anywhere in it (the
        # inclinometer logs "ready" before the executor exists), and each place must stop cleanly.
        node = make_node()
        release_collector()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while True:  # short waits: the Python signal handlers run between them
            executor.spin_once(timeout_sec=SIGNAL_CHECK_PERIOD)
    except StartupError as exc:
        print(f"[{name}] cannot start: {exc}", file=sys.stderr, flush=True)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):  # stopped, while starting or spinning
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


DIAGNOSTICS_PERIOD = 1.0  # s, as diagnostic_updater publishes


class DiagnosticsPublisher:
    """Publishes `make_status(now)` (nodes.diagnostics.Status) on /diagnostics every DIAGNOSTICS_PERIOD.

    A DiagnosticArray with the node's one status, stamped by the node's clock; the period runs on
    the steady clock, so it goes on under use_sim_time without /clock (an input that stops is
    reported, whatever the clock).
    """

    def __init__(self, node: Node, make_status: Callable[[float], Status]) -> None:
        self._node = node
        self._make_status = make_status
        self._publisher = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        node.create_timer(DIAGNOSTICS_PERIOD, self._publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _publish(self) -> None:
        status = self._make_status(time.monotonic())
        message = DiagnosticArray(
            status=[
                DiagnosticStatus(
                    level=bytes([status.level]),
                    name=status.name,
                    message=status.message,
                    hardware_id=status.hardware_id,
                    values=[KeyValue(key=k, value=v) for k, v in status.values.items()],
                )
            ]
        )
        message.header.stamp = self._node.get_clock().now().to_msg()
        self._publisher.publish(message)


WATCH_PERIOD = 1.0  # s between two looks at the input (steady clock)


class InputWatch:
    """Logs about a silent input (nodes/input_watch.py): no sample yet, samples stopped, samples again.

    Looks once every WATCH_PERIOD at `monitor.last_arrival` (nodes.diagnostics.InputMonitor, monotonic);
    the ROS graph (the topic's publishers, their types and reliability) only when it warns.
    """

    def __init__(self, node: Node, subscription: Subscription, monitor: InputMonitor, reliable: bool) -> None:
        self._node = node
        self._topic = subscription.topic_name
        self._monitor = monitor
        self._reliable = reliable
        self._log = SilenceLog(time.monotonic())
        node.create_timer(WATCH_PERIOD, self._look, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _look(self) -> None:
        due = self._log.check(time.monotonic(), self._monitor.last_arrival)
        if due is None:
            return
        kind, seconds = due
        logger = self._node.get_logger()
        if kind == "first":
            logger.info(f"first IMU sample on {self._topic}, {seconds:.1f} s after the start")
            return
        if kind == "resumed":
            logger.info(f"IMU samples on {self._topic} again, after {seconds:.1f} s without")
            return
        publishers = [
            Publisher(info.topic_type, info.qos_profile.reliability == ReliabilityPolicy.RELIABLE)
            for info in self._node.get_publishers_info_by_topic(self._topic)
        ]
        when = f"yet, {seconds:.0f} s after the start" if kind == "waiting" else f"for {seconds:.0f} s"
        why = why_silent(publishers, self._reliable, had_samples=kind == "stopped")
        logger.warning(f"no IMU sample on {self._topic} {when}: {why}")
