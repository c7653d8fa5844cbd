"""Speed of the filters, batch and per sample, beside VQF's compiled batch update, in one run.

Run by hand: `python benchmarks/speed.py [--samples N] [--repeats R] [--batch-only]`. Synthetic 200 Hz IMU data
(random rates and accelerometer noise); R repeats after a warm-up (numba compiles, or loads its
cache, on the first call), timed as this process's CPU time (`time.process_time`: on a machine
shared with other jobs, wall time counts their turns too). In each repeat every path is timed right
after VQF's `updateBatch`, back to back, and its ratio to VQF (time / VQF's time: below 1 is faster
than VQF) taken from that pair; the median and range over the repeats are printed, with the speed-up
over VQF (1 / median). This machine's speed changes from one minute to the next (VQF 0.49-0.86 us a
sample within minutes): a path's best time over the run and VQF's best, taken in different minutes,
do not make a ratio. Prints the best microseconds per sample too; then the offline smoother
(`estimate(..., smooth=True)`) against VQF's offline (forward-backward) `offlineVQF`, each smoother
timed right after `offlineVQF` as well.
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


def repeat_times(
    runs: dict[str, Callable[[], object]], references: dict[str, list[str]], repeats: int
) -> tuple[dict[str, list[float]], dict[tuple[str, str], np.ndarray]]:
    """After a warm-up (numba compiles, or loads its cache, on the first call), `repeats` repeats of:
    each run that has references (`references[name]`: names of runs) timed right after each of them;
    a run without references alone. Returns every CPU time of each run (s), and the ratio of each
    (run, reference) pair per repeat: {(name, reference): (repeats,)}."""
    for run in runs.values():
        run()
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    ratios = {(name, ref): np.empty(repeats) for name, refs in references.items() for ref in refs}

    def timed(name: str) -> float:
        start = time.process_time()
        runs[name]()
        seconds[name].append(time.process_time() - start)
        return seconds[name][-1]

    for r in range(repeats):
        for name, refs in references.items():
            for ref in refs:
                reference = timed(ref)
                ratios[(name, ref)][r] = timed(name) / reference
            if not refs:
                timed(name)
    return seconds, ratios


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
    vqf = "VQF updateBatch (C++)" if "VQF updateBatch (C++)" in runs else None
    references = {name: [vqf] if vqf else [] for name in runs if name != vqf}
    for mode in MODES if OFFLINE_VQF in runs else ():
        references[f"{mode} smooth=True"].append(OFFLINE_VQF)
    seconds, ratios = repeat_times(runs, references, args.repeats)
    ratios = {(name, ref): r * counts[ref] / counts[name] for (name, ref), r in ratios.items()}  # per sample
    print(f"{'path':36s}{'us/sample':>10s}{'x VQF batch [range]':>22s}{'speed-up':>10s}")
    for name, times in seconds.items():
        ratio = ""
        if (name, vqf) in ratios:
            ratio = f"{ratio_text(ratios[name, vqf]):>22s}{1 / np.median(ratios[name, vqf]):10.2f}"
        print(f"{name:36s}{1e6 * min(times) / counts[name]:10.3f}{ratio}")
    if OFFLINE_VQF in runs:
        smooth = ", ".join(f"{m} {ratio_text(ratios[f'{m} smooth=True', OFFLINE_VQF])}" for m in MODES)
        print(f"smooth=True / offline VQF's time, each right after it: {smooth}")
    if vqf:
        print(f"x VQF: median [range] over {args.repeats} repeats of each path's time / VQF's timed right before it")
    print("us/sample: the best time")
    only = " --batch-only" if args.batch_only else ""
    print(f"command: python benchmarks/speed.py --samples {n} --repeats {args.repeats}{only}")


if __name__ == "__main__":
    main()
