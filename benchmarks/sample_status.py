"""What the range checks (issue 10: `accel_max_g`, `gyro_range`, `max_gap`) do to clean real recordings.

Run by hand (reads ../shared/datasets):
    python benchmarks/sample_status.py [--datasets ../shared/datasets] [--mode batista]

Per dataset: how many samples each rule touched with the package defaults (status counts of
`estimate()`: correction skipped for an implausible accelerometer or a saturated gyro, re-initialised
after a gap, refused), the largest |a| (g), |w| (deg/s) and dt (s) seen, and the mean RMS
inclination error with the defaults beside the same filter with the checks off (inf).
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from pathlib import Path

import numpy as np
from accuracy import DATASETS, DEFAULT_DATASETS, inclination_rmse_deg, load_datasets

from uav_attitude_est import SampleStatus, estimate
from uav_attitude_est.core.params import STANDARD_GRAVITY

CHECKS_OFF = {"accel_max_g": math.inf, "gyro_range": math.inf, "max_gap": math.inf}
SHOWN = (
    SampleStatus.ACCEL_IMPLAUSIBLE,
    SampleStatus.GYRO_SATURATED,
    SampleStatus.REINITIALISED,
    SampleStatus.NOT_FINITE,
    SampleStatus.TIME_NOT_INCREASING,
    SampleStatus.NO_START,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", default=str(DEFAULT_DATASETS))
    parser.add_argument("--mode", default="batista")
    args = parser.parse_args()
    print("command: python " + shlex.join(sys.argv), flush=True)
    found = load_datasets(Path(args.datasets), DATASETS)
    header = f"{'dataset':8s}{'samples':>9s}" + "".join(f"{s.name.lower():>21s}" for s in SHOWN)
    print(header + f"{'max |a| g':>11s}{'max |w| deg/s':>15s}{'max dt s':>10s}{'rmse on':>9s}{'rmse off':>9s}")
    for name, recordings in found.items():
        counts = dict.fromkeys(SHOWN, 0)
        samples, on, off, a_max, w_max, dt_max = 0, [], [], 0.0, 0.0, 0.0
        for rec in recordings:
            imu, frame = rec.imu, rec.imu_frame
            with_checks = estimate(imu.t, imu.gyro, imu.accel, mode=args.mode, imu_frame=frame)
            without = estimate(imu.t, imu.gyro, imu.accel, mode=args.mode, imu_frame=frame, **CHECKS_OFF)
            samples += len(imu)
            for status in SHOWN:
                counts[status] += with_checks.count(status)
            on.append(inclination_rmse_deg(with_checks.quaternion, rec))
            off.append(inclination_rmse_deg(without.quaternion, rec))
            a_max = max(a_max, float(np.nanmax(np.linalg.norm(imu.accel, axis=1))) / STANDARD_GRAVITY)
            w_max = max(w_max, math.degrees(float(np.nanmax(np.abs(imu.gyro)))))
            dt_max = max(dt_max, float(np.max(np.diff(imu.t))))
        row = f"{name:8s}{samples:9d}" + "".join(f"{counts[s]:21d}" for s in SHOWN)
        print(row + f"{a_max:11.2f}{w_max:15.1f}{dt_max:10.3f}{np.mean(on):9.3f}{np.mean(off):9.3f}", flush=True)


if __name__ == "__main__":
    main()
