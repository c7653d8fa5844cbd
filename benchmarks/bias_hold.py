"""Is batista's gyro bias learning the linear accelerations? BROAD's trials with the bias learnt, held
fixed, and held under linear acceleration (`bias_disturbance_scale`, issue 8).

Run by hand (needs ../shared/datasets, about a minute):
    python benchmarks/bias_hold.py [--datasets ../shared/datasets] [--scales 0,1,2,4]
For every BROAD trial, the RMS inclination error (deg, as benchmarks/accuracy.py) of batista at its
defaults with the bias hold at each scale s_b of `--scales` (0: off), and with the bias fixed: the
median of the smoothed estimate's bias over the trial (`estimate(..., smooth=True)`, from the past and
the future: a stand-in for the true bias, which BROAD does not give), as `gyro_bias`, with no bias
learning (initial variance and random walk 1e-12, no rest detection). Beside each causal run, the
largest deviation (deg/s, any axis) of the causal bias estimate from that stand-in while the trial
moves: what the bias learnt from the motion. If fixing the bias lowers the error, the motion is being
learnt as bias.
"""

from __future__ import annotations

import argparse
import shlex
import sys

import numpy as np
from accuracy import DEFAULT_DATASETS, inclination_rmse_deg, load_datasets

from uav_attitude_est import estimate

NO_LEARNING = {"initial_bias_variance": 1e-12, "bias_process_noise": 1e-12, "rest_bias_noise": 0.0}


def _line(label: str, row) -> str:
    pairs = zip(row[1::2], row[2::2], strict=True)
    return f"{label:36s}{row[0]:8.3f}" + "".join(f"{error:9.3f}{drift:7.3f}" for error, drift in pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=type(DEFAULT_DATASETS), default=DEFAULT_DATASETS)
    parser.add_argument("--scales", default="0,1,2,4", help="bias_disturbance_scale values, m/s^2")
    args = parser.parse_args()
    scales = [float(s) for s in args.scales.split(",")]
    print(
        f"{'BROAD trial':36s}{'fixed':>8s}"
        + "".join(f"{f's_b {s:g}':>9s}{'drift':>7s}" for s in scales)
        + "  (RMS deg; drift deg/s)"
    )
    columns = []
    for rec in load_datasets(args.datasets, only=("broad",))["broad"]:
        t, gyro, accel = rec.imu.t, rec.imu.gyro, rec.imu.accel
        moving = rec.movement if rec.movement is not None else np.ones(len(t), bool)
        stand_in = np.nanmedian(estimate(t, gyro, accel, mode="batista", smooth=True).gyro_bias, axis=0)
        fixed = estimate(t, gyro, accel, mode="batista", gyro_bias=stand_in, **NO_LEARNING)
        row = [inclination_rmse_deg(fixed.quaternion, rec)]
        for scale in scales:
            est = estimate(t, gyro, accel, mode="batista", bias_disturbance_scale=scale)
            drift = np.degrees(np.max(np.abs(est.gyro_bias[moving] - stand_in)))
            row += [inclination_rmse_deg(est.quaternion, rec), drift]
        columns.append(row)
        print(_line(rec.name, row))
    print(_line("mean", np.mean(columns, axis=0)))
    print("\ncommand: python " + " ".join(shlex.quote(a) for a in sys.argv))


if __name__ == "__main__":
    main()
