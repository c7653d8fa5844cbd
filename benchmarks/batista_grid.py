"""How batista's defaults were chosen (issue 8), and whether the choice generalises.

Run by hand (needs ../shared/datasets and vqf, about 20 minutes on 2 shared cores):
    python benchmarks/batista_grid.py [--datasets ../shared/datasets] [--grid NAME=V1,V2 ...] [--proxies cut]
                                   [--json results.json]
For each setting of a grid over `scale_factor_noise`, `accel_noise`, `initial_bias_variance`,
`bias_process_noise`, `accel_disturbance_scale` and `bias_disturbance_scale` (the other parameters at
their defaults, so with the rest detection): the mean RMS inclination error per dataset (as benchmarks/accuracy.py), its
ratio to causal VQF's in the same run, and the worst RMS error from 15 s on in the simulated hover
with translational bursts and gyro biases of up to 5 deg/s (sim/hover.py, the cases of
test_accuracy.py, seeds 0 and 1; the goal is 1 deg). The rule: among the settings whose hover error
is below HOVER_MARGIN, the one whose worst ratio to VQF over the datasets is the lowest (the goal:
below VQF on every dataset). Then the same rule applied to three datasets, reported on the fourth
(leave one dataset out), and to BROAD without one trial (leave one trial type out). Prints the
command that produced it. `--grid NAME=V1,V2,...` (repeatable): this grid instead of GRID, the other
parameters at their defaults (e.g. one parameter that was never in GRID, against its default).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from accuracy import DEFAULT_DATASETS, load_datasets
from grid import Row, finish, parse_grid, print_choices, run_grid, vqf_errors
from proxies import proxy_names, with_proxies

from uav_attitude_est import estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.sim.hover import hover_with_bursts

# Session 6: bias_disturbance_scale (the bias hold) added, bias_process_noise widened to 1e-5 (the hold
# slows the walk in motion); scale_factor_noise 0, accel_noise 0.4 and accel_disturbance_scale 5 dropped:
# session 5's grid chose none of them, on every dataset nor with any dataset or BROAD trial left out
# (BENCHMARKS.md), and the grid's size is the run's time (288 settings).
GRID = {
    "scale_factor_noise": (0.008, 0.03),
    "accel_noise": (0.1, 0.2),
    "initial_bias_variance": (0.01, 0.1),
    "bias_process_noise": (1e-6, 3e-6, 1e-5),
    "accel_disturbance_scale": (1.0, 2.0, 3.0),
    "bias_disturbance_scale": (0.0, 1.0, 2.0, 4.0),
}
HOVER_BIASES_DEG = ((5.0, -5.0, 2.0), (5.0, 5.0, 5.0), (-5.0, 5.0, -5.0), (2.0, -3.0, 1.0))
HOVER_MARGIN = 0.85  # deg: the 1 deg goal with a 15 % margin


def hover_error(params: dict) -> float:
    """The worst RMS inclination error (deg) from 15 s on over the hover cases and seeds 0, 1."""
    worst = 0.0
    for bias in HOVER_BIASES_DEG:
        for seed in (0, 1):
            t, gyro, accel, truth = hover_with_bursts(np.radians(bias), seed)
            error = inclination_error(estimate(t, gyro, accel, mode="batista", **params).quaternion, truth)
            worst = max(worst, float(np.degrees(np.sqrt(np.mean(error[t >= 15.0] ** 2)))))
    return worst


def within_hover_goal(row: Row) -> bool:
    return row["hover"] < HOVER_MARGIN


def with_hover(row: Row) -> str:
    return f"{json.dumps(row['params'])} (hover {row['hover']:.2f} deg)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--grid", action="append", default=[], help="NAME=V1,V2,...: this grid instead of GRID")
    parser.add_argument(
        "--proxies", type=proxy_names, default=[], help="comma-separated proxies scored beside the recordings (grid.py)"
    )
    parser.add_argument("--json", type=Path, help="write every setting's errors here")
    args = parser.parse_args()
    grid = parse_grid(args.grid) or GRID
    data = with_proxies(load_datasets(args.datasets), args.proxies)
    vqf = vqf_errors(data)
    rows = run_grid("batista", grid, data, vqf, lambda params: {"hover": hover_error(params)})
    print("\nVQF: " + ", ".join(f"{d} {np.mean(list(vqf[d].values())):.4f}" for d in data))
    print(f"{sum(map(within_hover_goal, rows))} of {len(rows)} settings below {HOVER_MARGIN} deg in hover")
    print_choices(rows, vqf, within_hover_goal, with_hover)
    finish({"vqf": vqf, "rows": rows}, args.json)


if __name__ == "__main__":
    main()
