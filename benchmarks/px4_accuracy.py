"""Inclination error on the PX4 logs in ../shared/datasets/px4: every mode, the accelerometer alone and VQF.

Run by hand (needs the shared datasets, and VQF: `pip install -r benchmarks/requirements.txt`):
    python benchmarks/px4_accuracy.py [--logs ../shared/datasets/px4] [--warmup 5]

Each log is read as `import` reads it (`data.importers.px4`); the reference is the simulator's ground truth
where the log has it (then PX4's own estimate is scored too), else PX4's estimate (a reference, not truth).
Scored as `evaluate` scores: the estimate slerped at the reference stamps, after `--warmup` s.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from accuracy import peer_filters  # noqa: E402  (the benchmarks' VQF runner)

from uav_attitude_est.analysis.evaluation import attitude_errors, pair_by_interpolation  # noqa: E402
from uav_attitude_est.analysis.runs import RUNNABLE, run_mode  # noqa: E402
from uav_attitude_est.data.importers import px4  # noqa: E402

DEFAULT_LOGS = Path(__file__).resolve().parents[2] / "shared" / "datasets" / "px4"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--logs", type=Path, default=DEFAULT_LOGS)
    parser.add_argument("--warmup", type=float, default=5.0)
    args = parser.parse_args()
    vqf = peer_filters().get("VQF")
    for log in sorted(args.logs.glob("*.ulg")):
        rec = px4.load(log)
        truth = rec.own_reference is not None
        t_ref, q_ref = rec.own_reference if truth else rec.orientations[px4.ESTIMATE_TOPIC]
        estimates = {mode: (rec.imu.t, run_mode(rec.imu, mode).quaternion) for mode in RUNNABLE}
        if vqf is not None:
            estimates["VQF 6D"] = (rec.imu.t, vqf(rec))
        if truth:
            estimates["PX4 estimate"] = rec.orientations[px4.ESTIMATE_TOPIC]
        against = "ground truth (simulator)" if truth else "PX4's estimate (a reference, not truth)"
        print(f"\n{log.name}: {len(rec.imu)} IMU samples, {rec.imu.t[-1] - rec.imu.t[0]:.1f} s; against {against}")
        print(f"{'filter':<14} {'samples':>7} {'incl rms':>9} {'incl max':>9}  (deg, after {args.warmup:g} s)")
        for name, (t, q) in estimates.items():
            row = attitude_errors(name, pair_by_interpolation(t, q, t_ref, q_ref), warmup=args.warmup, t_start=t[0])
            print(f"{name:<14} {row.samples:>7} {row.inclination_rmse:>9.3f} {row.inclination_max:>9.3f}")
    print(f"\ncommand: python benchmarks/px4_accuracy.py --logs {args.logs} --warmup {args.warmup:g}")
    print("VQF: " + ("6D, default parameters" if vqf else "not installed (pip install vqf)"))


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
