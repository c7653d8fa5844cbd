"""`replay` throughput on a 1 kHz recording, rosbags I/O included, and where the time goes (issue 9, goal 5).

    python benchmarks/node_replay.py [--seconds 60] [--mode batista] [--storage mcap]

Writes a simulated 1 kHz recording (`sim.rotating_body`: a body turning about every axis, with
ground truth, as the bundled test bags) to a temporary folder, then runs `uav_attitude_est replay`
on it in this process: best of `--repeats` for the throughput, in wall time (the goal's) and in
this process's CPU time (less sensitive to the other jobs of a shared machine), with the best
run's CPU time in the garbage collector; then once more under cProfile. The profile is split into
rosbags reading, rosbags writing, the filter step, KfHandler with the message layouts, and the
rest (cProfile slows Python calls down: the shares matter, not the sums). Real time = input
messages / 1000 per second.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import pstats
import shlex
import sys
import tempfile
import time
from pathlib import Path

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.bags import write_bag
from uav_attitude_est.sim.rotating_body import rotating_body
from uav_attitude_est.tools.cli import main as cli

RATE = 1000.0

# (part, the functions (file ending, name) whose cumulative time is that part's), in call order: a
# part's time excludes the parts called inside it. The handler's and the filter's are a tree's
# either way: per message (handle_cdr, update; before session 9) or in batch (handle_cdr_many, update_batch);
# writing is rosbags' Writer.write, which BagWriter.write_raw (before) and raw_writer (since) call.
PARTS = [
    ("rosbags reading (iter_raw)", [("data/bags.py", "iter_raw")]),
    ("rosbags writing (Writer.write)", [("rosbag2/writer.py", "write")]),
    ("rosbags closing the bag (BagWriter.close)", [("data/bags.py", "close")]),
    ("KfHandler, CDR layouts", [("nodes/kf_handler.py", "handle_cdr"), ("nodes/kf_handler.py", "handle_cdr_many")]),
    ("filter (AttitudeFilter.update, update_batch)", [("core/api.py", "update"), ("core/api.py", "update_batch")]),
]
HANDLER, FILTER = PARTS[3][0], PARTS[4][0]


def recording(folder: Path, seconds: float) -> Path:
    rec = rotating_body(RATE, seconds)
    imu = ImuSeries(1000.0 + rec.t, rec.gyro, rec.accel, "imu_link")
    return write_bag(folder / "input", imu={"/imu/data_raw": imu})


class CollectorClock:
    """CPU time the garbage collector takes (`gc.callbacks`), added up in `seconds`."""

    def __init__(self) -> None:
        self.seconds, self._start = 0.0, 0.0
        gc.callbacks.append(self._callback)

    def _callback(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._start = time.process_time()
        else:
            self.seconds += time.process_time() - self._start


def cumulative(stats: pstats.Stats, functions: list[tuple[str, str]]) -> float:
    return sum(
        v[3] for (f, _, name), v in stats.stats.items() if any(f.endswith(e) and name == n for e, n in functions)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="length of the recording")
    parser.add_argument("--mode", default="batista")
    parser.add_argument("--storage", default="mcap")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print("command: python " + shlex.join(sys.argv))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        bag = recording(folder, args.seconds)
        n = int(round(args.seconds * RATE)) + 1

        def replay(k: int) -> None:
            argv = ["replay", str(bag), str(folder / f"out{k}"), "--mode", args.mode, "--storage", args.storage]
            if cli(argv) != 0:
                sys.exit("replay failed")

        best, best_cpu, collector = float("inf"), float("inf"), CollectorClock()
        for k in range(args.repeats):
            start, start_cpu, collector.seconds = time.perf_counter(), time.process_time(), 0.0
            replay(k)
            best = min(best, time.perf_counter() - start)
            if time.process_time() - start_cpu < best_cpu:
                best_cpu, in_collector = time.process_time() - start_cpu, collector.seconds
        # CPU time: this process's alone, less sensitive to the other processes on a shared machine
        print(
            f"replay {args.mode}, {n} Imu messages at {RATE:.0f} Hz ({args.storage}): best {best:.2f} s, "
            f"{n / best:.0f} msg/s, {n / RATE / best:.1f} x real time (CPU time: best {best_cpu:.2f} s, "
            f"{n / RATE / best_cpu:.1f} x; {in_collector:.2f} s of it in the garbage collector)"
        )
        profiler = cProfile.Profile()
        profiler.enable()
        replay(args.repeats)
        profiler.disable()
    stats = pstats.Stats(profiler)
    total = stats.total_tt
    seconds = {part: cumulative(stats, functions) for part, functions in PARTS}
    seconds[HANDLER] -= seconds[FILTER]
    seconds["replay loop and the rest"] = total - sum(seconds.values())
    print(f"profile (cProfile; profiled run {total:.2f} s, {1e6 * total / n:.1f} us/message):")
    for part, s in seconds.items():
        print(f"  {part:44s}{s:7.2f} s {100 * s / total:5.1f} %  {1e6 * s / n:6.1f} us/message")
    print("top functions by own time:")
    stats.sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
