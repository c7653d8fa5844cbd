"""Speed of the filters, batch and per sample, beside VQF's compiled batch update, in one run.

Run by hand: `python benchmarks/speed.py [--samples N] [--repeats R] [--batch-only]`. Synthetic 200 Hz IMU data
(random rates and accelerometer noise); R repeats after a warm-up (numba compiles, or loads its
cache, on the first call), each timing VQF's `updateBatch` and then every path back to back, as this
process's CPU time (`time.process_time`: on a machine shared with other jobs, wall time counts their
turns too). The ratio to VQF (time / VQF's time: below 1 is faster than VQF) is taken within each
repeat, and their median and range printed, with the speed-up over VQF (1 / median): this machine's
speed changes from one minute to the next (VQF 0.49-0.86 us a sample within minutes), so a path's
best time over the run and VQF's best, taken in different minutes, do not make a ratio. Prints the
best microseconds per sample too; then the offline smoother (`estimate(..., smooth=True)`) against
VQF's offline (forward-backward) `offlineVQF`, per repeat as well.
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


def repeat_times(runs: dict[str, Callable[[], object]], repeats: int) -> dict[str, np.ndarray]:
    """CPU time of each run in each of `repeats` repeats, every run in turn within a repeat (the
    ratios of one repeat are measured seconds apart), after a warm-up (numba compiles, or loads its
    cache, on the first call): {name: (repeats,) seconds}."""
    for run in runs.values():
        run()
    seconds = {name: np.empty(repeats) for name in runs}
    for r in range(repeats):
        for name, run in runs.items():
            start = time.process_time()
            run()
            seconds[name][r] = time.process_time() - start
    return seconds


def ratio_text(ratios: np.ndarray) -> str:
    """Median of per-repeat ratios and their range: '0.31 [0.29-0.33]'."""
    return f"{np.median(ratios):.2f} [{ratios.min():.2f}-{ratios.max():.2f}]"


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
    seconds = repeat_times(runs, args.repeats)
    per_sample = {name: times / counts[name] for name, times in seconds.items()}  # per repeat
    reference = per_sample.get("VQF updateBatch (C++)")
    print(f"{'path':36s}{'us/sample':>10s}{'x VQF batch [range]':>22s}{'speed-up':>10s}")
    for name, times in per_sample.items():
        ratios = times / reference if reference is not None else None
        ratio = f"{ratio_text(ratios):>22s}{1 / np.median(ratios):10.2f}" if ratios is not None else ""
        print(f"{name:36s}{1e6 * times.min():10.3f}{ratio}")
    if OFFLINE_VQF in per_sample:
        ratios = ", ".join(f"{m} {ratio_text(per_sample[f'{m} smooth=True'] / per_sample[OFFLINE_VQF])}" for m in MODES)
        print(f"smooth=True / offline VQF's time, per repeat: {ratios}")
    print(f"x VQF: median [range] of the per-repeat ratios; {args.repeats} repeats, each VQF then every path in turn")
    print("us/sample: the best repeat")
    only = " --batch-only" if args.batch_only else ""
    print(f"command: python benchmarks/speed.py --samples {n} --repeats {args.repeats}{only}")


if __name__ == "__main__":
    main()
