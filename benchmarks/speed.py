"""Speed of the filters, batch and per sample, beside VQF's compiled batch update, in one run.

Run by hand: `python benchmarks/speed.py [--samples N] [--repeats R]`. Synthetic 200 Hz IMU data
(random rates and accelerometer noise); best of R runs after a warm-up (numba compiles, or loads
its cache, on the first call). Prints microseconds per sample and the ratio to VQF's
`updateBatch` measured in the same run: the machines are shared and noisy, ratios hold better.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from uav_attitude_est import MODES, estimate, make_filter


def best_time(run, repeats: int) -> float:
    run()  # warm-up: compilation or cache load
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    n = args.samples
    rng = np.random.default_rng(0)
    t = np.arange(n) / 200.0
    gyro = rng.normal(0.0, 0.5, (n, 3))
    accel = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.5, (n, 3))
    per_sample_n = min(n, 20_000)

    timings: dict[str, float] = {}
    try:
        from vqf import VQF

        timings["VQF updateBatch (C++)"] = best_time(lambda: VQF(1 / 200.0).updateBatch(gyro, accel), args.repeats) / n
    except ImportError:
        print("(vqf not installed: no reference ratio)")
    for mode in MODES:
        batch_seconds = best_time(lambda m=mode: estimate(t, gyro, accel, mode=m), args.repeats)
        timings[f"{mode} estimate() batch"] = batch_seconds / n

        def per_sample(m=mode):
            f = make_filter(m)
            for k in range(per_sample_n):
                f.update(t[k], gyro[k], accel[k])

        timings[f"{mode} update() per sample"] = best_time(per_sample, args.repeats) / per_sample_n
    reference = timings.get("VQF updateBatch (C++)")
    print(f"{'path':36s}{'us/sample':>12s}{'x VQF batch':>14s}")
    for name, seconds in timings.items():
        ratio = f"{seconds / reference:14.2f}" if reference else ""
        print(f"{name:36s}{1e6 * seconds:12.3f}{ratio}")


if __name__ == "__main__":
    main()
