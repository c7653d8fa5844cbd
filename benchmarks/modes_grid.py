"""How scalar's and augmented's defaults were chosen (issue 8), and whether the choice generalises.

Run by hand (needs ../shared/datasets and vqf, about 10 minutes on 2 shared cores):
    python benchmarks/modes_grid.py [--datasets ../shared/datasets] [--modes scalar,augmented] [--grid NAME=V1,V2 ...]
                                    [--proxies cut] [--json results.json]
For each mode, each setting of its grid (GRIDS; the other parameters at their defaults, so with the
accelerometer low-pass, the adaptive accelerometer noise and the rest detection): the mean RMS
inclination error per dataset (as benchmarks/accuracy.py) and its ratio to causal VQF's in the same
run, and the worst RMS error from 15 s on in batista's simulated hover with translational bursts and
gyro biases of up to 5 deg/s (benchmarks/batista_grid.py's cases, seeds 0 and 1). The rule is
batista's (benchmarks/grid.py): among the eligible settings, the one whose worst ratio to VQF over
the datasets is the lowest, one setting for every dataset. Eligible: a hover error no larger than
the mode's former defaults' (FORMER, session 5) in the same run. These models cannot meet batista's
1 deg goal there (scalar has no bias state, augmented none for z), but a small adaptive noise scale
makes them much worse: a tilt error from an unlearnt bias raises the accelerometer's innovation,
which makes the filter trust the accelerometer less, which lets the error grow (augmented with scale
0.25 m/s^2: 22 deg at 5 deg/s, against 3.5 with its former defaults). Then the same rule on three
datasets, reported on the fourth (leave one dataset out), and on BROAD without one trial (leave one
trial type out). Prints the command that produced it. `--grid NAME=V1,V2,...` (repeatable, with one
mode in `--modes`): this grid instead of the mode's GRIDS entry, the other parameters at their defaults.

Only ratios of the noise intensities set these filters' gains (params.py), so each mode's
`angle_process_noise` stays at its default (scalar 1e-4, augmented 3e-5) and the other intensities
(`measurement_noise`, `scale_factor_noise`, augmented's `bias_process_noise`) are searched against
it. `rest_time` is the rest detector's: the development recordings without long rests (dfjimu) have
short ones; it is not searched below the detector's own 0.5 s low-pass. `accel_lowpass_time` is not
searched: it is a common parameter (one top-level ROS parameter for every mode), batista's 1 s.
Measured by hand before: scalar with the accelerometer low-pass of order 2 was not better, nor
augmented with a bias random walk below 1e-9.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import numpy as np
from accuracy import DEFAULT_DATASETS, load_datasets
from batista_grid import HOVER_BIASES_DEG, with_hover
from grid import Row, finish, parse_grid, print_choices, run_grid, vqf_errors
from proxies import proxy_names, with_proxies

from uav_attitude_est import estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.sim.hover import hover_with_bursts

GRIDS = {
    "scalar": {
        "measurement_noise": ((3e-5, 3e-5), (1e-4, 1e-4), (3e-4, 3e-4)),
        "scale_factor_noise": (3e-5, 1e-4, 3e-4),
        "accel_disturbance_scale": (1.0, 2.0, 5.0, 10.0),
        "accel_disturbance_time": (0.5, 1.0),
        "rest_time": (0.5, 1.5),
    },
    "augmented": {
        "measurement_noise": ((3e-6, 3e-6), (1e-5, 1e-5), (3e-5, 3e-5)),
        "scale_factor_noise": (3e-5, 1e-4, 3e-4),
        "bias_process_noise": ((1e-9, 1e-9), (1e-8, 1e-8)),
        "accel_disturbance_scale": (0.125, 0.25, 0.5, 1.0),
        "accel_disturbance_time": (0.5, 1.0),
        "rest_time": (0.5, 1.5),
    },
}
# session 5's defaults of the parameters searched: the hover error these set is the limit
FORMER = {
    "scalar": {"measurement_noise": (1e-4, 1e-4), "scale_factor_noise": 3e-5, "accel_disturbance_scale": 5.0},
    "augmented": {
        "measurement_noise": (3e-4, 3e-4),
        "scale_factor_noise": 3e-5,
        "bias_process_noise": (1e-8, 1e-8),
        "accel_disturbance_scale": 5.0,
    },
}
for _mode in FORMER:
    FORMER[_mode].update(accel_disturbance_time=0.5, rest_time=1.5)


@functools.cache
def hover_cases() -> list[tuple]:
    """batista_grid.py's hover cases: (t, gyro, accel, truth) for each bias and seeds 0, 1."""
    return [hover_with_bursts(np.radians(bias), seed) for bias in HOVER_BIASES_DEG for seed in (0, 1)]


def hover_error(mode: str, params: dict) -> float:
    """The worst RMS inclination error (deg) from 15 s on over the hover cases."""
    errors = [
        inclination_error(estimate(t, gyro, accel, mode=mode, **params).quaternion, truth)[t >= 15.0]
        for t, gyro, accel, truth in hover_cases()
    ]
    return max(float(np.degrees(np.sqrt(np.mean(e**2)))) for e in errors)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--modes", default=",".join(GRIDS), help="comma-separated, of " + ", ".join(GRIDS))
    parser.add_argument(
        "--grid", action="append", default=[], help="NAME=V1,V2,...: this grid instead of GRIDS (one mode only)"
    )
    parser.add_argument(
        "--proxies", type=proxy_names, default=[], help="comma-separated proxies scored beside the recordings (grid.py)"
    )
    parser.add_argument("--json", type=Path, help="write every setting's errors here")
    args = parser.parse_args()
    if args.grid and "," in args.modes:
        parser.error("--grid is for one mode: give --modes too")
    grids = {mode: parse_grid(args.grid) or GRIDS[mode] for mode in args.modes.split(",")}
    data = with_proxies(load_datasets(args.datasets), args.proxies)
    vqf = vqf_errors(data)
    print("VQF: " + ", ".join(f"{d} {np.mean(list(vqf[d].values())):.4f}" for d in data))
    rows, limits = {}, {}
    for mode in args.modes.split(","):
        limits[mode] = hover_error(mode, FORMER[mode])
        count = np.prod([len(v) for v in grids[mode].values()])
        print(f"\n{mode}: {count} settings; hover limit (its former defaults' hover error) {limits[mode]:.2f} deg")
        rows[mode] = run_grid(
            mode, grids[mode], data, vqf, lambda params, mode=mode: {"hover": hover_error(mode, params)}
        )
    for mode, mode_rows in rows.items():

        def eligible(row: Row, mode: str = mode) -> bool:
            return row["hover"] <= limits[mode]

        print(f"\n{mode}: {sum(map(eligible, mode_rows))} of {len(mode_rows)} settings within the hover limit")
        print_choices(mode_rows, vqf, eligible, with_hover)
    finish({"vqf": vqf, "hover_limits": limits, "rows": rows}, args.json)


if __name__ == "__main__":
    main()
