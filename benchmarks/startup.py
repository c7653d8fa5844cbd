"""Start-up of kf_estimator: when it answers graph and parameter requests, when its filter is ready.

Run by hand: `python benchmarks/startup.py [--mode batista] [--source DIR ...] [--warm-runs N] [--breakdown]
[--probe-announce S] [--no-pyc]`. For
each source tree (default: this repository) it starts `python -m uav_attitude_est.nodes.kf_estimator`
from that tree: first with an empty numba cache (a fresh NUMBA_CACHE_DIR: the first start after an
install, everything compiled), then N times (default 1) with the cache that run wrote (every later
start; on this machine some starts wait about 3 s more for DDS discovery, BENCHMARKS.md). A
probe node in this process publishes IMU samples at 200 Hz from the moment the process is
spawned and measures, from the spawn:

- created: the node logged its first line ("started", right after its parameters and subscription
  were made; a node without that line logs first when it is ready), by the stamp of that log line;
- graph: the node appears in the probe's view of the ROS graph (`ros2 node list`; DDS discovery
  adds its own delay);
- matched: the probe's IMU publisher has matched the node's subscription (DDS endpoint discovery):
  the node can get no sample before, so an `estimate` later than both `ready` and `matched` by more
  than the queue's processing is the benchmark's discovery, not the node;
- parameters: its get_parameters service has answered a request (`ros2 param get`);
- ready: it has logged "filter ready" (or, for a node without it, its "ready" line), by the log stamp;
  `ready cpu`: the node's main thread's CPU seconds when this process read that line (/proc; the
  node's own process, unlike `cpu`: a node's process runs its imports without the garbage collector,
  nodes/__init__.py);
- estimate: the first /attitude_est arrived; and how many of the samples sent after its
  subscription matched got an estimate (queued samples are processed when the filter is ready);
- RSS MB: the node process's resident memory then (a child process that compiled for it, on the
  first start, has exited by then: `api.warm_up_in_child`).

and, in a separate start, `cpu`: the CPU seconds (process_time: interpreter, imports, rclpy.init,
the node's construction; for a node that compiles in its constructor, the compilation too) until the
node object exists. The machine is shared: wall-clock figures stretch with its load (printed), the
CPU seconds do not.

`--breakdown` (a tree whose node has `_compile` and `_on_compiled`, i.e. this one): the node is
started through TRACED_NODE, which imports in the node's order and subclasses KfEstimator only to
print a stamp at each stage (the node's code runs unchanged): interpreter (the first line run),
numpy, rclpy, numba, package (each imported), rclpy.init, node (constructed: parameters, publishers,
subscription, compile thread started), compiled (the thread's `api.warm_up` returned), woken (the
executor runs `_on_compiled`), published (the first estimate handed to rclpy). For every start a line
of wall seconds from the spawn at each stage and one of the node process's CPU seconds there (both
threads), then the separate `cpu` start's CPU per stage, one after the other in one thread, with
numba's typing and target contexts (built at its first call of a compiled function, even one loaded
from its cache; a tree with `jit.load_cached` skips them on a cache hit) apart from the cache load
itself. The probe's DDS discovery is in `estimate` but not
in the node's stages: `published` cannot come before `matched` (the node has no sample before), so a
start with `matched` after `compiled` is discovery-bound, and its node figure is `woken`.

`--floor N` (a tree with `jit.load_cached`, i.e. this one): instead of the starts above, N separate
one-thread starts per tree, each doing the pieces of a warm start's CPU one after the other in the
order the node meets them, and the medians of their main thread's CPU (FLOOR_STAGES): the imports
of numpy, rclpy, scipy and importlib.metadata (both imported by numba at its import, the first
for a version check, the second for the entry points it reads when it first compiles), numba's
other modules, the package; rclpy.init; the type support of the node's messages (its first
publisher of each type loads it), the module scan of rclpy's first log line (`inspect` maps the
file of every loaded module to find the caller), the rest of the node's construction; numba's
runtime (NRT, compiled by LLVM at each start), numpy.ma (numba's typeof of a structured array at
the step's first call), the implementation modules the cached step's environments name
(numba.np.arrayobj, numba.cpython.unicode), the rest of the cache load. A piece done ahead of its
stage is not done again there: the stages add up to the one-thread start's total.

DDS discovery: in most starts here the node learns of the probe only at the probe's next periodic
announcement, about 3.5 s after the spawn (`graph`, `matched`): the probe answers the node's first
announcement at once, but Fast DDS 2.14 makes a new participant send that announcement before it
listens, and the answer is lost; the probe, knowing the node, does not answer its later ones
(benchmarks/discovery.py; BENCHMARKS.md "Session 9: warm start"). Any subscriber that runs before
the node does the same. `--probe-announce S` gives the probe's process (not the node's) a Fast DDS
profile with which it announces itself every S s, so that the node finds it within S s.

The node runs without PYTHONDONTWRITEBYTECODE (unless `--no-pyc`): an installed package has its
bytecode (`pip install` and colcon write it; a first run of an editable install writes it), and
without it every start compiles the package's sources again (about 0.05 s of CPU).

ROS network rule: loopback only, ROS_DOMAIN_ID from the environment (default 90), logs in a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from node_memory import rss_mb

ROOT = Path(__file__).resolve().parents[1]
RATE = 200.0  # Hz, IMU samples sent by the probe
TIMEOUT = 120.0  # s
COLUMNS = ("cpu", "created", "graph", "matched", "parameters", "ready", "ready cpu", "estimate")
# rclpy's console format: [INFO] [wall-clock stamp] [node]: text (the old "ready, mode ..." line included)
LOG_LINE = re.compile(r"\[INFO\] \[(?P<stamp>[\d.]+)\] \[kf_estimator\]: (?P<text>[^,:]*)")


WRITE_PYC = True  # main(): False with --no-pyc
PROBE_PROFILE = ""  # main(): the probe's Fast DDS profile with --probe-announce


def _environment(cache: str) -> dict[str, str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.setdefault("ROS_DOMAIN_ID", "90")
    env["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="startup_bench_log_")
    env.pop("ROS_LOCALHOST_ONLY", None)
    if WRITE_PYC:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    if PROBE_PROFILE:  # the probe's alone
        env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    return env


# Fast DDS announces a participant every 3 s after its first burst; a new participant that lost the
# probe's answer to its first announcement (most starts here, module docstring) finds the probe at the
# probe's next one. This profile, for the probe's process alone, makes the probe announce itself more often.
ANNOUNCE_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="startup_probe" is_default_profile="true">
      <rtps><builtin><discovery_config>
        <leaseAnnouncement><sec>0</sec><nanosec>{nanosec}</nanosec></leaseAnnouncement>
      </discovery_config></builtin></rtps>
    </participant>
  </profiles>
</dds>
"""


# numba imported as the tree's core/jit.py imports it (the stage scripts import it on its own, to
# time it): with `coverage` hidden where that tree hides it
NUMBA_IMPORT = """
hidden = "_COVERAGE_HIDDEN" in open("uav_attitude_est/core/jit.py").read() and "coverage" not in sys.modules
if hidden:
    sys.modules["coverage"] = None
import numba
if hidden:
    del sys.modules["coverage"]
"""

# The imports of a node's start, in the order the node's module makes them (numpy, rclpy.node, then the
# package, which imports numba: here apart, NUMBA_IMPORT), each followed by the script's stamp
IMPORT_STAGES = (
    """
stage("interpreter")
import numpy
stage("numpy")
import rclpy, rclpy.node, sensor_msgs.msg
stage("rclpy")
NUMBA_IMPORT
stage("numba")
from uav_attitude_est.nodes import kf_estimator
stage("package")
"""
).replace("NUMBA_IMPORT", NUMBA_IMPORT)

# The node's main() with a stamp (wall clock, process CPU) printed at each stage of its start. The
# imports come in the order the node's module makes them (numpy, rclpy.node, then the package, which
# imports numba); the subclass only adds the stamps.
TRACED_NODE = """
import sys, time
def stage(name):  # one write: the compile thread's stamp must not split another line
    sys.stdout.write(f"startup-stage {name} {time.time():.6f} {time.process_time():.6f}\\n")
    sys.stdout.flush()
IMPORT_STAGES

class Traced(kf_estimator.KfEstimator):
    def __init__(self):
        stage("rclpy.init")
        super().__init__()
        stage("node")
        publisher = self._outputs[0]
        def first_publish(message, publish=publisher.publish):
            stage("published")
            publisher.publish = publish
            publish(message)
        publisher.publish = first_publish
    def _compile(self, mode):
        super()._compile(mode)
        stage("compiled")
    def _on_compiled(self):
        stage("woken")
        super()._on_compiled()

sys.exit(kf_estimator.run_node(Traced, kf_estimator.NAME, sys.argv))
""".replace("IMPORT_STAGES", IMPORT_STAGES)
TRACED = ("interpreter", "numpy", "rclpy", "numba", "package", "rclpy.init", "node", "compiled", "woken", "published")
STAGE_LINE = re.compile(r"startup-stage (?P<name>\S+) (?P<wall>[\d.]+) (?P<cpu>[\d.]+)")


def main_thread_cpu(pid: int) -> float:
    """CPU seconds (user and system) of process `pid`'s main thread so far (Linux /proc)."""
    fields = Path(f"/proc/{pid}/task/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(source: Path, mode: str, cache: str, traced: bool = False) -> dict[str, Any]:
    """One start of the node from `source`; seconds from spawn to each event (and, `traced`, to
    each stage of TRACED_NODE: `stages` {name: (wall s from the spawn, process CPU s)})."""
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

    program = ["-c", TRACED_NODE] if traced else ["-m", "uav_attitude_est.nodes.kf_estimator"]
    argv = [sys.executable, *program, "--ros-args", "-p", f"mode:={mode}"]
    argv += ["-p", "reliability:=reliable", "-p", "qos_depth:=10000"]
    start = time.perf_counter()
    start_wall = time.time()
    node = subprocess.Popen(argv, cwd=source, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[tuple[float, str]] = []
    ready_cpu: list[float] = []

    def read() -> None:
        for line in node.stdout:
            lines.append((time.perf_counter(), line))
            if not ready_cpu and "filter ready" in line:
                ready_cpu.append(main_thread_cpu(node.pid))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    events: dict[str, float] = {}
    future = None
    sent = matched_sent = read = 0
    next_sample = start
    try:
        # the probe shares the machine's two cores with the node: it waits in the executor until the
        # next sample is due (or a message arrives), reads each log line once and asks the graph
        # only until it saw the node (0.1 s of CPU per second of a start, against 0.15-0.2 before)
        while time.perf_counter() - start < TIMEOUT:
            now = time.perf_counter()
            if "graph" not in events and "kf_estimator" in probe.get_node_names():
                events["graph"] = now - start
            if future is None and client.service_is_ready():
                future = client.call_async(GetParameters.Request(names=["mode"]))
            if future is not None and "parameters" not in events and future.done():
                events["parameters"] = now - start
            new_lines = lines[read:]
            read += len(new_lines)
            for _, line in new_lines:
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
                if counted and "matched" not in events:
                    events["matched"] = time.perf_counter() - start
                publisher.publish(msg)
                sent += 1
                matched_sent += counted
                next_sample += 1.0 / RATE
            if len(events) == 6 and len(estimates) >= matched_sent:
                break
            if node.poll() is not None:
                raise RuntimeError("kf_estimator exited:\n" + "".join(ln for _, ln in lines))
            executor.spin_once(timeout_sec=min(0.005, max(0.0, next_sample - time.perf_counter())))
        rss = rss_mb(node.pid)
    finally:
        node.terminate()
        node.wait(20)
        executor.shutdown()
        probe.destroy_node()
        rclpy.shutdown(context=context)
    events["ready cpu"] = ready_cpu[0] if ready_cpu else float("nan")
    result: dict[str, Any] = {k: events.get(k, float("nan")) for k in COLUMNS}
    result["estimates"] = f"{len(estimates)}/{matched_sent}"
    result["rss"] = rss
    stages = (STAGE_LINE.match(line) for _, line in lines)
    result["stages"] = {m["name"]: (float(m["wall"]) - start_wall, float(m["cpu"])) for m in stages if m}
    return result


# CPU seconds at each stage of a start (the process's, and its main thread's: beside it run DDS's
# threads and OpenBLAS's, whose workers spin a while after their library loads), one thread: the
# imports in the node's order, rclpy.init, the node's construction; then (a node that has `_compile`)
# its compile thread's work run here, which numba spends building its typing and target contexts (at
# the first call of any compiled function; `refresh`) and then loading or compiling the step, apart
# here: numba's refresh is idempotent, the step's own call makes it again at no cost. A tree with
# `jit.load_cached` loads a cached step without the contexts: its "numba contexts" stage is empty.
CPU_TO_NODE = """
import sys, time
def stage(name):
    print(name, time.process_time(), time.thread_time())
IMPORT_STAGES
rclpy.init()
stage("rclpy.init")
compile_thread = kf_estimator.KfEstimator._compile
kf_estimator.KfEstimator._compile = lambda self, mode: None
node = kf_estimator.KfEstimator()
stage("node")
from uav_attitude_est.core import jit
if not hasattr(jit, "load_cached"):  # a tree before it: the step's first call builds numba's contexts
    from numba.core.registry import cpu_target
    cpu_target.target_context.refresh()
stage("numba contexts")
compile_thread(node, node.config.mode)
stage("cache load")
node.destroy_node()
rclpy.shutdown()
""".replace("IMPORT_STAGES", IMPORT_STAGES)
CPU_STAGES = ("interpreter", "numpy", "rclpy", "numba", "package", "rclpy.init", "node", "numba contexts", "cache load")


def cpu_stages(source: Path, cache: str, breakdown: bool) -> dict[str, tuple[float, float]]:
    """(process, main thread) CPU seconds from the process start to each stage of CPU_TO_NODE
    (without `breakdown`: to a constructed kf_estimator, whatever its tree: the old one compiled in
    its constructor)."""
    program = CPU_TO_NODE if breakdown else CPU_TO_NODE.split("compile_thread =")[0] + OLD_NODE
    argv = [sys.executable, "-c", program]
    out = subprocess.run(argv, cwd=source, env=_environment(cache), capture_output=True, text=True, check=True)
    stages = (line.rsplit(" ", 2) for line in out.stdout.splitlines())
    return {name: (float(process), float(thread)) for name, process, thread in stages}


OLD_NODE = """
node = kf_estimator.KfEstimator()
stage("node")
"""

# --floor: a warm start's pieces one after the other in one thread (module docstring), each a stage
FLOOR = """
import sys, time
def stage(name):
    print(name, time.thread_time())
stage("interpreter")
import numpy
stage("numpy")
import rclpy, rclpy.node, sensor_msgs.msg
stage("rclpy")
import scipy
stage("scipy")
import importlib.metadata
stage("importlib.metadata")
NUMBA_IMPORT
stage("numba")
from uav_attitude_est.nodes import kf_estimator
stage("package")
rclpy.init()
stage("rclpy.init")
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterEvent
from type_description_interfaces.srv import GetTypeDescription
types = (ParameterEvent, GetTypeDescription, sensor_msgs.msg.Imu, QuaternionStamped, Vector3Stamped, DiagnosticArray)
for message in types:
    message.__class__.__import_type_support__()
stage("type support")
import inspect
inspect.getmodule(sys._getframe())  # maps every module loaded so far, as rclpy's first log line does
stage("module scan")
compile_thread = kf_estimator.KfEstimator._compile
kf_estimator.KfEstimator._compile = lambda self, mode: None
node = kf_estimator.KfEstimator()
stage("node")
from numba.core.registry import cpu_target
from numba.core.runtime import rtsys
rtsys.initialize(cpu_target.target_context)
stage("NRT")
import numpy.ma
stage("numpy.ma")
import numba.np.arrayobj, numba.cpython.unicode
stage("environments")
compile_thread(node, node.config.mode)
stage("cache load")
node.destroy_node()
rclpy.shutdown()
""".replace("NUMBA_IMPORT", NUMBA_IMPORT)
FLOOR_STAGES = (
    "interpreter", "numpy", "rclpy", "scipy", "importlib.metadata", "numba", "package", "rclpy.init",
    "type support", "module scan", "node", "NRT", "numpy.ma", "environments", "cache load",
)  # fmt: skip


def floor(sources: list[Path], runs: int) -> None:
    """`--floor`: the medians over `runs` separate starts of each FLOOR stage's main thread CPU, per tree."""
    print(f"CPU s of a warm start's pieces, one after the other in one thread (FLOOR); median of {runs} starts")
    print(f"{'source':28s}" + "".join(f"{c[:11]:>12s}" for c in FLOOR_STAGES) + f"{'total':>12s}")
    for source in sources:
        with tempfile.TemporaryDirectory(prefix="numba_cache_") as cache:
            warm = [sys.executable, "-c", "from uav_attitude_est.core import api; api.warm_up_in_child('batista')"]
            subprocess.run(warm, cwd=source.resolve(), env=_environment(cache), check=True)
            starts = []
            for _ in range(runs):
                argv = [sys.executable, "-c", FLOOR]
                out = subprocess.run(
                    argv, cwd=source.resolve(), env=_environment(cache), capture_output=True, text=True
                )
                if out.returncode:
                    raise RuntimeError(out.stderr)
                stamps = dict(line.rsplit(" ", 1) for line in out.stdout.splitlines())
                times = [float(stamps[c]) for c in FLOOR_STAGES]
                starts.append([b - a for a, b in zip([0.0, *times], times, strict=False)] + [times[-1]])
            medians = [statistics.median(column) for column in zip(*starts, strict=True)]
            print(f"{str(source)[-28:]:28s}" + "".join(f"{x:12.3f}" for x in medians), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--source", type=Path, action="append", help="source tree(s) to start the node from")
    parser.add_argument("--warm-runs", type=int, default=1, help="warm starts per source (default 1)")
    parser.add_argument("--breakdown", action="store_true", help="each start's stages (module docstring)")
    parser.add_argument("--no-pyc", action="store_true", help="keep PYTHONDONTWRITEBYTECODE for the node")
    parser.add_argument("--floor", type=int, metavar="N", help="N one-thread starts of a warm start's pieces (FLOOR)")
    parser.add_argument(
        "--probe-announce", type=float, metavar="S", help="the probe announces itself every S s (< 1; ANNOUNCE_PROFILE)"
    )
    args = parser.parse_args()
    global WRITE_PYC, PROBE_PROFILE
    WRITE_PYC = not args.no_pyc
    if args.probe_announce:
        profile = Path(tempfile.mkdtemp(prefix="startup_probe_")) / "probe_profile.xml"
        profile.write_text(ANNOUNCE_PROFILE.format(nanosec=round(args.probe_announce * 1e9)))
        PROBE_PROFILE = os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(profile)
        print(f"the probe announces itself every {args.probe_announce:g} s (Fast DDS profile {profile})")
    sources = args.source or [ROOT]
    if args.floor:
        floor(sources, args.floor)
        return
    pyc = "written and used" if WRITE_PYC or not os.environ.get("PYTHONDONTWRITEBYTECODE") else "not written"
    print(f"kf_estimator mode {args.mode}, IMU at {RATE:g} Hz from the spawn; seconds from the spawn; bytecode {pyc}")
    header = f"{'source':28s}{'numba cache':>13s}" + "".join(f"{c:>11s}" for c in COLUMNS)
    header += f"{'estimates':>12s}{'RSS MB':>9s}"
    print(header)
    breakdowns = []
    for source in sources:
        with tempfile.TemporaryDirectory(prefix="numba_cache_") as cache:
            for label in ("empty", *["warm"] * args.warm_runs):
                if label == "empty":
                    with tempfile.TemporaryDirectory(prefix="numba_cache_") as empty:
                        cpu = cpu_stages(source.resolve(), empty, args.breakdown)
                else:
                    cpu = cpu_stages(source.resolve(), cache, args.breakdown)
                r = measure(source.resolve(), args.mode, cache, traced=args.breakdown)
                r["cpu"] = cpu["node"][0]
                figures = "".join(f"{r[c]:11.2f}" for c in COLUMNS)
                print(f"{str(source)[-28:]:28s}{label:>13s}{figures}{r['estimates']:>12s}{r['rss']:9.1f}", flush=True)
                breakdowns.append((str(source)[-28:], label, r, cpu))
    if args.breakdown:
        print_breakdown(breakdowns)


def print_breakdown(breakdowns: list[tuple[str, str, dict[str, Any], dict[str, float]]]) -> None:
    """Per start: wall seconds from the spawn at each stage of the traced node and the probe's events,
    the node's CPU seconds at its stages; then the one-thread start's CPU per stage (differences)."""
    probe = ("graph", "matched", "estimate")
    print("\nstages of each start: wall s from the spawn (probe's events in the last three); node's CPU s")
    print(f"{'source':28s}{'numba cache':>13s}{'':>6s}" + "".join(f"{c[:11]:>12s}" for c in TRACED + probe))
    for source, label, r, _ in breakdowns:
        wall = "".join(f"{r['stages'].get(c, (float('nan'),))[0]:12.2f}" for c in TRACED)
        wall += "".join(f"{r[c]:12.2f}" for c in probe)
        cpu = "".join(f"{r['stages'].get(c, (0, float('nan')))[1]:12.2f}" for c in TRACED)
        print(f"{source:28s}{label:>13s}{'wall':>6s}{wall}")
        print(f"{'':41s}{'cpu':>6s}{cpu}")
    print("\nCPU s of each stage of a separate start, one after the other in its main thread: that")
    print("thread's CPU (contexts: numba's, built at its first call), then the whole process's at the end")
    print(
        f"{'source':28s}{'numba cache':>13s}"
        + "".join(f"{c[:11]:>12s}" for c in CPU_STAGES)
        + f"{'total':>12s}{'process':>12s}"
    )
    for source, label, _, cpu in breakdowns:
        thread = {c: cpu[c][1] for c in CPU_STAGES}
        steps = [thread[c] - thread.get(p, 0.0) for p, c in zip(("",) + CPU_STAGES, CPU_STAGES, strict=False)]
        totals = f"{thread['cache load']:12.3f}{cpu['cache load'][0]:12.3f}"
        print(f"{source:28s}{label:>13s}" + "".join(f"{x:12.3f}" for x in steps) + totals)


if __name__ == "__main__":
    main()
