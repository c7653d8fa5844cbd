"""Do the defaults hold at other sample rates? Every mode and VQF on every dataset, at its own rate and resampled lower.

Run by hand (needs the development recordings, a folder with broad/ dfjimu/ justa/ px4/, and vqf; a minute
or two on 2 shared cores):
    python benchmarks/rates.py [--datasets DATASETS] [--rates native,100,50] [--param mode.name=value ...]
                               [--rate-accel mean|sampled] [--accel-turn 0.5,...] [--json results.json]
For each rate, every recording above it is resampled to it as a slower IMU would deliver it
(benchmarks/resample.py: each gyro and accelerometer sample the mean over the new interval ending at
its stamp, the reference at the new stamps), a dataset at or below it is left at its own rate (said
so); `native` is the recordings as they are (`--rate-accel sampled`: the accelerometer resampled as
the reading at the new stamp instead of the interval's mean, resample.py). Then every mode (package
defaults unless `--param`) and causal VQF 6D (default parameters, the new sample period) in the same
run. Prints one table: the mean
RMS inclination error (deg, as benchmarks/accuracy.py) per dataset and rate, and its ratio to VQF's
at the same rate; then the command that produced it.

`--accel-turn F[,F...]`: also every mode and VQF as "<filter> turn F", given each accelerometer reading
turned with the body over F of its interval, `a_k' = exp(-S(w_k) F dt_k) a_k` (w_k the interval's mean
rate, the gyro's convention). The filters take a_k as the specific force at t_k; a reading that is the
mean over (t_{k-1}, t_k] is, for a turning body, the vector of the interval's middle (to second order):
half an interval late (10 ms at 50 Hz; at 200 deg/s a 1 deg turn of the measured gravity), which F = 0.5
undoes. So these rows are what a filter would give if it took the accelerometer F of an interval before
its stamp (the turn done here, outside it, with the raw rate instead of a bias-corrected one: under 0.01
deg for a bias of 1 deg/s at 50 Hz); on the recordings as they are (`--rates native`) the F that fits
best says when each dataset's accelerometer samples.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np
from accuracy import (
    DEFAULT_DATASETS,
    load_datasets,
    our_filters,
    parse_params,
    peer_filters,
    print_ratio_table,
    resample_datasets,
    run_all,
)
from grid import finish
from resample import ACCEL_SAMPLINGS, native_rate
from scipy.spatial.transform import Rotation

from uav_attitude_est.data.importers import Recording


def accel_turned(rec: Recording, fraction: float) -> Recording:
    """Each accelerometer reading turned with the body over `fraction` of its interval (module docstring)."""
    dt = np.concatenate([[1.0 / native_rate(rec)], np.diff(rec.imu.t)])
    turned = Rotation.from_rotvec(-fraction * rec.imu.gyro * dt[:, None]).apply(rec.imu.accel)
    return replace(rec, imu=replace(rec.imu, accel=turned))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--rates", default="native,100,50", help="comma-separated Hz, or 'native'")
    parser.add_argument("--param", action="append", default=[], help="mode.name=value, e.g. batista.accel_noise=0.1")
    parser.add_argument("--rate-accel", choices=ACCEL_SAMPLINGS, default="mean", help="the resampled accelerometer")
    parser.add_argument(
        "--accel-turn", default="", help="comma-separated F: also every filter given a_k turned by w_k F dt"
    )
    parser.add_argument("--json", type=Path, help="write every recording's error here")
    args = parser.parse_args()
    native = load_datasets(args.datasets)
    filters = our_filters(parse_params(args.param))
    filters["VQF"] = peer_filters()["VQF"]
    for fraction in [float(f) for f in args.accel_turn.split(",") if f]:
        for name, run in [(n, r) for n, r in filters.items() if " turn " not in n]:
            filters[f"{name} turn {fraction:g}"] = lambda rec, run=run, f=fraction: run(accel_turned(rec, f))
    errors = {}
    for rate in args.rates.split(","):
        print(f"\n{rate}:")
        data = native if rate == "native" else resample_datasets(native, float(rate), args.rate_accel)
        errors[rate] = run_all(filters, data)[0]
    print_ratio_table(errors, list(native), "rate", (20, 8))
    finish({"per_recording": errors}, args.json)


if __name__ == "__main__":
    main()
