"""Where a node's time goes at 1 kHz, from inside: its callbacks clocked while a feeder feeds it (issue 9, goal 2).

    python benchmarks/node_callbacks.py [--repeats 3] [--seconds 10] [--mode batista] [--domain-id 106]

Each trial is a process of its own (this script with `--node NODE --executor EXECUTOR`), and the
trials alternate (kf_estimator and the raw relay, each with both executors, `--repeats` times), so
the machine's load falls on all alike. In a trial the node under test (kf_estimator as
node_throughput.py starts it, or `node_peers.py`'s raw relay) is built and spun in the trial's
process with its callbacks wrapped by a clock; `node_peers.py sink` takes its attitude_est and a
feeder (`node_peers.py feeder-on-request`) publishes sensor_msgs/Imu at 1 kHz (reliable, deep queue)
stamped at sending. Per trial (p50 / p99 / max):
- `wake`: the messages handled per call of the Imu callback (kf_estimator takes those queued behind
  the first in the same call, `MAX_TAKEN_PER_WAIT`; the relay one per call), mean and max;
- `callback us/msg`: the time in the Imu callback per message (kf_estimator: reading, the filter,
  writing and publishing the four outputs; the relay: splicing the stamp and publishing four);
- `handle us`: of that, kf_estimator's `KfHandler.handle_cdr` (no publishing);
- `diagnostics us`: kf_estimator's /diagnostics timer callback (once a second);
- `delay ms`: from a message's stamp (its send time) to its handling in the node: transport and the
  wait for the executor, the node's share of a latency tail.
Executors: `single`, the SingleThreadedExecutor of `runtime.run_node` (what the nodes run), and
`events`, rclpy's `experimental.EventsExecutor` (its wait and dispatch in C++). This rclpy's
EventsExecutor refuses guard conditions, and kf_estimator's start-up wakes the executor with one
(the compile thread): for `events` the node is spun by a SingleThreadedExecutor until the filter is
ready, then that guard condition (used once) is destroyed and the node moved to the EventsExecutor.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RATE = 1000.0
NODES = ("kf_estimator", "raw-relay")
EXECUTORS = ("single", "events")


class Clocked:
    """Wraps a function: (start, end) perf-counter ns of each call, and the count of messages taken
    during it (`count` before and after)."""

    def __init__(self, function, count=lambda: 0) -> None:
        self.function, self.count = function, count
        self.calls: list[tuple[int, int, int]] = []

    def __call__(self, *args):
        before, start = self.count(), time.perf_counter_ns()
        result = self.function(*args)
        self.calls.append((start, time.perf_counter_ns(), self.count() - before))
        return result

    def durations(self) -> np.ndarray:
        calls = np.array(self.calls, dtype=np.int64).reshape(-1, 3)
        return calls[:, 1] - calls[:, 0]


class Probe:
    """The node under test, its callbacks clocked (class attributes replaced before it is built)."""

    def __init__(self, kind: str, mode: str) -> None:
        self.stamps: list[int] = []  # send time (ns, wall clock) of every message taken, in order
        self.taken_at: list[int] = []  # when the node took it (ns, perf counter)
        self.handle = self.diagnostics = None
        if kind == "kf_estimator":
            from rclpy.parameter import Parameter

            from uav_attitude_est.nodes import kf_estimator, kf_handler, runtime

            kf = kf_estimator.KfEstimator
            kf._take = self._noting(kf._take)
            self.imu = kf._on_imu = self._method(Clocked(kf._on_imu, lambda: len(self.stamps)))
            self.handle = kf_handler.KfHandler.handle_cdr = self._method(Clocked(kf_handler.KfHandler.handle_cdr))
            publisher = runtime.DiagnosticsPublisher
            self.diagnostics = publisher._publish = self._method(Clocked(publisher._publish))
            overrides = {"mode": mode, "reliability": "reliable", "qos_depth": 50000}  # as node_throughput.py
            self.node = kf(parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
        else:
            sys.path.insert(0, str(HERE))
            import node_peers

            relay = node_peers.RawRelay
            self.imu = relay._on_imu = self._method(Clocked(self._noting(relay._on_imu), lambda: len(self.stamps)))
            self.node = relay()

    @staticmethod
    def _method(clocked: Clocked):
        """`clocked` as a method (a plain function, bound to the instance); the clock as `.clock`."""

        def method(*args):
            return clocked(*args)

        method.clock = clocked
        return method

    def _noting(self, take):
        def noted(node, data: bytes) -> None:
            self.taken_at.append(time.perf_counter_ns())
            sec, nanosec = int.from_bytes(data[4:8], "little", signed=True), int.from_bytes(data[8:12], "little")
            self.stamps.append(sec * 1_000_000_000 + nanosec)
            take(node, data)

        return noted

    def forget(self) -> None:
        for clocked in (self.imu, self.handle, self.diagnostics):
            if clocked is not None:
                clocked.clock.calls.clear()
        self.stamps.clear()
        self.taken_at.clear()


def quantiles(values: np.ndarray, unit: float) -> list[float]:
    """p50, p99, max of ns values times `unit` (1e-3: us, 1e-6: ms); NaN for none."""
    if len(values) == 0:
        return [float("nan")] * 3
    return [float(v) for v in np.percentile(np.asarray(values) * unit, [50, 99, 100])]


def trial(kind: str, executor_kind: str, mode: str, seconds: float) -> dict:
    """One node fed `seconds` of 1 kHz in this process: the figures of the module docstring."""
    import rclpy
    from node_throughput import Proc
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor

    from uav_attitude_est.data.topics import ATTITUDE

    rclpy.init()
    probe = Probe(kind, mode)
    node = probe.node
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 60
    while kind == "kf_estimator" and node.handler is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    if executor_kind == "events":
        executor.remove_node(node)
        if kind == "kf_estimator":
            node.destroy_guard_condition(node._compiled)  # used once, at start-up (module docstring)
        executor = EventsExecutor()
        executor.add_node(node)
    peers = [sys.executable, str(HERE / "node_peers.py")]
    sink, feeder = Proc([*peers, "sink"]), Proc([*peers, "feeder-on-request", "/imu/data_raw"])
    count = int(RATE * seconds)
    try:
        while not any("feeder ready" in line for line in feeder.lines) or node.count_subscribers(ATTITUDE) < 1:
            executor.spin_once(timeout_sec=0.1)
        probe.forget()
        wall_to_perf = time.perf_counter_ns() - time.time_ns()
        feeder.write(f"{RATE} {count}")
        deadline = time.monotonic() + seconds + 30
        while len(probe.stamps) < count and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
    finally:
        feeder.stop()
        sink.stop()
        node.destroy_node()
        rclpy.try_shutdown()
    calls = np.array(probe.imu.clock.calls, dtype=np.int64).reshape(-1, 3)
    per_message = (calls[:, 1] - calls[:, 0]) / np.maximum(calls[:, 2], 1)
    delay = np.array(probe.taken_at) - (np.array(probe.stamps) + wall_to_perf)
    return {
        "node": kind,
        "executor": executor_kind,
        "taken": f"{len(probe.stamps)}/{count}",
        "wake": [float(calls[:, 2].mean()), float(calls[:, 2].max())],
        "callback us/msg": quantiles(per_message, 1e-3),
        "handle us": quantiles(probe.handle.clock.durations(), 1e-3) if probe.handle else None,
        "diagnostics us": quantiles(probe.diagnostics.clock.durations(), 1e-3) if probe.diagnostics else None,
        "delay ms": quantiles(delay, 1e-6),
    }


def row(r: dict) -> str:
    def three(key: str) -> str:
        return "-" if r[key] is None else "/".join(f"{v:.1f}" for v in r[key])

    wake = f"{r['wake'][0]:.2f}/{r['wake'][1]:.0f}"
    return (
        f"{r['node']:13s}{r['executor']:8s}{r['taken']:>12s}{wake:>9s}{three('callback us/msg'):>22s}"
        f"{three('handle us'):>20s}{three('diagnostics us'):>20s}{three('delay ms'):>20s}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=10.0, help="of 1 kHz input per trial")
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--domain-id", default="106")
    parser.add_argument("--node", choices=NODES, help="one trial, in this process (as the run starts them)")
    parser.add_argument("--executor", choices=EXECUTORS, default="single")
    args = parser.parse_args()
    os.environ.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=args.domain_id)
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    if args.node:
        sys.path.insert(0, str(HERE))
        os.environ["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="node_callbacks_ros_log_")
        print("RESULT " + json.dumps(trial(args.node, args.executor, args.mode, args.seconds)), flush=True)
        return
    print("command: python " + shlex.join(sys.argv), flush=True)
    print(
        f"{'node':13s}{'executor':8s}{'taken':>12s}{'wake':>9s}{'callback us/msg':>22s}{'handle us':>20s}"
        f"{'diagnostics us':>20s}{'delay ms':>20s}   (p50/p99/max; wake: messages per callback mean/max)"
    )
    for _, kind, executor in itertools.product(range(args.repeats), NODES, EXECUTORS):
        argv = [sys.executable, __file__, "--node", kind, "--executor", executor, "--mode", args.mode]
        argv += ["--seconds", str(args.seconds), "--domain-id", args.domain_id]
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
        results = [line[len("RESULT ") :] for line in done.stdout.splitlines() if line.startswith("RESULT ")]
        failed = f"{kind} {executor}: no result\n{done.stdout}{done.stderr[-2000:]}"
        print(row(json.loads(results[0])) if results else failed, flush=True)


if __name__ == "__main__":
    main()
