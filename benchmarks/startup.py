"""Start-up of kf_estimator: when it answers graph and parameter requests, when its filter is ready.

Run by hand: `python benchmarks/startup.py [--mode batista] [--source DIR ...] [--warm-runs N]`. For
each source tree (default: this repository) it starts `python -m uav_attitude_est.nodes.kf_estimator`
from that tree: first with an empty numba cache (a fresh NUMBA_CACHE_DIR: the first start after an
install, everything compiled), then N times (default 1) with the cache that run wrote (every later
start; on this machine one start in two waits about 3 s more for DDS discovery, BENCHMARKS.md). A
probe node in this process publishes IMU samples at 200 Hz from the moment the process is
spawned and measures, from the spawn:

- created: the node logged its first line ("started", right after its parameters and subscription
  were made; a node without that line logs first when it is ready), by the stamp of that log line;
- graph: the node appears in the probe's view of the ROS graph (`ros2 node list`; DDS discovery
  adds its own delay);
- parameters: its get_parameters service has answered a request (`ros2 param get`);
- ready: it has logged "filter ready" (or, for a node without it, its "ready" line), by the log stamp;
- estimate: the first /attitude_est arrived; and how many of the samples sent after its
  subscription matched got an estimate (queued samples are processed when the filter is ready).

and, in a separate start, `cpu`: the CPU seconds (process_time: interpreter, imports, rclpy.init,
the node's construction; for a node that compiles in its constructor, the compilation too) until the
node object exists. The machine is shared: wall-clock figures stretch with its load (printed), the
CPU seconds do not.

ROS network rule: loopback only, ROS_DOMAIN_ID from the environment (default 90), logs in a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RATE = 200.0  # Hz, IMU samples sent by the probe
TIMEOUT = 120.0  # s
COLUMNS = ("cpu", "created", "graph", "parameters", "ready", "estimate")
# rclpy's console format: [INFO] [wall-clock stamp] [node]: text (the old "ready, mode ..." line included)
LOG_LINE = re.compile(r"\[INFO\] \[(?P<stamp>[\d.]+)\] \[kf_estimator\]: (?P<text>[^,:]*)")


def _environment(cache: str) -> dict[str, str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.setdefault("ROS_DOMAIN_ID", "90")
    env["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="startup_bench_log_")
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


def measure(source: Path, mode: str, cache: str) -> dict[str, float | str]:
    """One start of the node from `source`; seconds from spawn to each event."""
    import rclpy
    from geometry_msgs.msg import QuaternionStamped
    from rcl_interfaces.srv import GetParameters
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    env = _environment(cache)
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_LOG_DIR")})
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node("startup_probe", context=context)
    reliable = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
    publisher = probe.create_publisher(Imu, "/imu/data_raw", reliable)
    estimates: list[float] = []
    probe.create_subscription(
        QuaternionStamped, "/attitude_est", lambda m: estimates.append(time.perf_counter()), reliable
    )
    client = probe.create_client(GetParameters, "/kf_estimator/get_parameters")
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(probe)

    argv = [sys.executable, "-m", "uav_attitude_est.nodes.kf_estimator", "--ros-args", "-p", f"mode:={mode}"]
    argv += ["-p", "reliability:=reliable", "-p", "qos_depth:=10000"]
    start = time.perf_counter()
    start_wall = time.time()
    node = subprocess.Popen(argv, cwd=source, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[tuple[float, str]] = []
    reader = threading.Thread(target=lambda: lines.extend((time.perf_counter(), ln) for ln in node.stdout), daemon=True)
    reader.start()
    events: dict[str, float] = {}
    future = None
    sent = matched_sent = 0
    next_sample = start
    try:
        while time.perf_counter() - start < TIMEOUT:
            now = time.perf_counter()
            if "graph" not in events and "kf_estimator" in probe.get_node_names():
                events["graph"] = now - start
            if future is None and client.service_is_ready():
                future = client.call_async(GetParameters.Request(names=["mode"]))
            if future is not None and "parameters" not in events and future.done():
                events["parameters"] = now - start
            for _, line in list(lines):
                logged = LOG_LINE.match(line)
                if logged and "created" not in events:
                    events["created"] = float(logged["stamp"]) - start_wall
                if logged and "ready" not in events and ("filter ready" in logged["text"] or logged["text"] == "ready"):
                    events["ready"] = float(logged["stamp"]) - start_wall
            if estimates and "estimate" not in events:
                events["estimate"] = estimates[0] - start
            if now >= next_sample:
                msg = Imu()
                t = 1000.0 + sent / RATE
                msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1.0) * 1e9)
                msg.linear_acceleration.z = 9.80665
                counted = publisher.get_subscription_count() > 0
                publisher.publish(msg)
                sent += 1
                matched_sent += counted
                next_sample += 1.0 / RATE
            if len(events) == 5 and len(estimates) >= matched_sent:
                break
            if node.poll() is not None:
                raise RuntimeError("kf_estimator exited:\n" + "".join(ln for _, ln in lines))
            executor.spin_once(timeout_sec=0.002)
    finally:
        node.terminate()
        node.wait(20)
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
    result: dict[str, float | str] = {k: events.get(k, float("nan")) for k in COLUMNS}
    result["estimates"] = f"{len(estimates)}/{matched_sent}"
    return result


CPU_TO_NODE = """
import time, rclpy
from uav_attitude_est.nodes.kf_estimator import KfEstimator
rclpy.init()
node = KfEstimator()
print(time.process_time())
node.destroy_node()
rclpy.shutdown()
"""


def cpu_to_node(source: Path, cache: str) -> float:
    """CPU seconds from the process start to a constructed kf_estimator."""
    argv = [sys.executable, "-c", CPU_TO_NODE]
    out = subprocess.run(argv, cwd=source, env=_environment(cache), capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--source", type=Path, action="append", help="source tree(s) to start the node from")
    parser.add_argument("--warm-runs", type=int, default=1, help="warm starts per source (default 1)")
    args = parser.parse_args()
    sources = args.source or [ROOT]
    print(f"kf_estimator mode {args.mode}, IMU at {RATE:g} Hz from the spawn; seconds from the spawn")
    print(f"{'source':28s}{'numba cache':>13s}" + "".join(f"{c:>11s}" for c in COLUMNS) + f"{'estimates':>12s}")
    for source in sources:
        with tempfile.TemporaryDirectory(prefix="numba_cache_") as cache:
            for label in ("empty", *["warm"] * args.warm_runs):
                if label == "empty":
                    with tempfile.TemporaryDirectory(prefix="numba_cache_") as empty:
                        cpu = cpu_to_node(source.resolve(), empty)
                else:
                    cpu = cpu_to_node(source.resolve(), cache)
                r = measure(source.resolve(), args.mode, cache)
                r["cpu"] = cpu
                figures = "".join(f"{r[c]:11.2f}" for c in COLUMNS)
                print(f"{str(source)[-28:]:28s}{label:>13s}{figures}{r['estimates']:>12s}", flush=True)


if __name__ == "__main__":
    main()
