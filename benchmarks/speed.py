"""Speed of the filters, batch and per sample, beside VQF's compiled batch update, in one run.

Run by hand: `python benchmarks/speed.py [--samples N] [--repeats R] [--batch-only]`. Synthetic 200 Hz IMU data
(random rates and accelerometer noise); best of R rounds, each running every path in turn, after
a warm-up (numba compiles, or loads its cache, on the first call), timed as this process's CPU
time (`time.process_time`: on a machine shared with other jobs, wall time counts their turns too).
Prints microseconds per sample, the ratio to VQF's `updateBatch` measured in the same run (time /
VQF's time: below 1 is faster than VQF) and its inverse, the speed-up over VQF; then the offline
smoother (`estimate(..., smooth=True)`) against VQF's offline (forward-backward) `offlineVQF`.
`--batch-only`: VQF's `updateBatch` and each mode's `estimate()` alone (issue 9's batch goal, in a
fifth of the time).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from uav_attitude_est import MODES, estimate, make_filter

OFFLINE_VQF = "offline VQF offlineVQF (C++)"


def best_times(runs: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """Best CPU time of each run over `repeats` rounds, each round running every one in turn (so a
    burst of load from other jobs slows all of them, not one), after a warm-up (numba compiles, or
    loads its cache, on the first call)."""
    for run in runs.values():
        run()
    best = dict.fromkeys(runs, np.inf)
    for _ in range(repeats):
        for name, run in runs.items():
            start = time.process_time()
            run()
            best[name] = min(best[name], time.process_time() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--batch-only", action="store_true", help="VQF updateBatch and estimate() batch only")
    args = parser.parse_args()
    n = args.samples
    rng = np.random.default_rng(0)
    t = np.arange(n) / 200.0
    gyro = rng.normal(0.0, 0.5, (n, 3))
    accel = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.5, (n, 3))
    per_sample_n = min(n, 20_000)

    runs: dict[str, Callable[[], object]] = {}
    counts: dict[str, int] = {}
    try:
        from vqf import VQF, offlineVQF

        runs["VQF updateBatch (C++)"] = lambda: VQF(1 / 200.0).updateBatch(gyro, accel)
        counts["VQF updateBatch (C++)"] = n
        if not args.batch_only:
            runs[OFFLINE_VQF] = lambda: offlineVQF(gyro, accel, None, 1 / 200.0)
            counts[OFFLINE_VQF] = n
    except ImportError:
        print("(vqf not installed: no reference ratio)")
    for mode in MODES:
        runs[f"{mode} estimate() batch"] = lambda m=mode: estimate(t, gyro, accel, mode=m)
        counts[f"{mode} estimate() batch"] = n
        if args.batch_only:
            continue

        def per_sample(m=mode):
            f = make_filter(m)
            for k in range(per_sample_n):
                f.update(t[k], gyro[k], accel[k])

        runs[f"{mode} update() per sample"] = per_sample
        counts[f"{mode} update() per sample"] = per_sample_n
        runs[f"{mode} smooth=True"] = lambda m=mode: estimate(t, gyro, accel, mode=m, smooth=True)
        counts[f"{mode} smooth=True"] = n
    timings = {name: seconds / counts[name] for name, seconds in best_times(runs, args.repeats).items()}
    reference = timings.get("VQF updateBatch (C++)")
    print(f"{'path':36s}{'us/sample':>12s}{'x VQF batch':>14s}{'speed-up':>10s}")
    for name, seconds in timings.items():
        ratio = f"{seconds / reference:14.2f}{reference / seconds:10.2f}" if reference else ""
        print(f"{name:36s}{1e6 * seconds:12.3f}{ratio}")
    if OFFLINE_VQF in timings:
        ratios = ", ".join(f"{m} {timings[f'{m} smooth=True'] / timings[OFFLINE_VQF]:.2f}" for m in MODES)
        print(f"smooth=True / offline VQF's time: {ratios}")
    only = " --batch-only" if args.batch_only else ""
    print(f"command: python benchmarks/speed.py --samples {n} --repeats {args.repeats}{only}")


if __name__ == "__main__":
    main()
