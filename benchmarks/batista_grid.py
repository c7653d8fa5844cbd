"""How batista's defaults were chosen (issue 8), and whether the choice generalises.

Run by hand (needs ../shared/datasets and vqf, about 10 minutes on 2 shared cores):
    python benchmarks/batista_grid.py [--datasets ../shared/datasets] [--json results.json]
For each setting of a grid over `scale_factor_noise`, `accel_noise`, `initial_bias_variance`,
`bias_process_noise` and `accel_disturbance_scale` (the other parameters at their defaults, so with
the rest detection): the mean RMS inclination error per dataset (as benchmarks/accuracy.py), its
ratio to causal VQF's in the same run, and the worst RMS error from 15 s on in the simulated hover
with translational bursts and gyro biases of up to 5 deg/s (sim/hover.py, the cases of
test_accuracy.py, seeds 0 and 1; the goal is 1 deg). The rule: among the settings whose hover error
is below HOVER_MARGIN, the one whose worst ratio to VQF over the datasets is the lowest (the goal:
below VQF on every dataset). Then the same rule applied to three datasets, reported on the fourth
(leave one dataset out), and to BROAD without one trial (leave one trial type out). Prints the
command that produced it.
"""

from __future__ import annotations

import argparse
import itertools
import json
import shlex
import sys
from pathlib import Path

import numpy as np
from accuracy import DEFAULT_DATASETS, inclination_rmse_deg, load_datasets, peer_filters

from uav_attitude_est import estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.sim.hover import hover_with_bursts

GRID = {
    "scale_factor_noise": (0.0, 0.008, 0.03),
    "accel_noise": (0.1, 0.2, 0.4),
    "initial_bias_variance": (0.01, 0.1),
    "bias_process_noise": (1e-6, 3e-6),
    "accel_disturbance_scale": (1.0, 2.0, 3.0, 5.0),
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


def choose(rows: list[dict], vqf: dict, datasets: list[str], trials: list[str] | None = None) -> dict:
    """The setting the rule picks on `datasets` (BROAD on `trials` only, if given)."""

    def worst_ratio(row: dict) -> float:
        ratios = []
        for d in datasets:
            names = trials if d == "broad" and trials is not None else list(row["errors"][d])
            ratios.append(np.mean([row["errors"][d][n] for n in names]) / np.mean([vqf[d][n] for n in names]))
        return max(ratios)

    return min((r for r in rows if r["hover"] < HOVER_MARGIN), key=worst_ratio)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--json", type=Path, help="write every setting's errors here")
    args = parser.parse_args()
    data = load_datasets(args.datasets)
    run_vqf = peer_filters()["VQF"]
    vqf = {d: {r.name: inclination_rmse_deg(run_vqf(r), r) for r in recs} for d, recs in data.items()}
    names = list(data)
    rows = []
    for values in itertools.product(*GRID.values()):
        params = dict(zip(GRID, values, strict=True))
        errors = {
            d: {
                r.name: inclination_rmse_deg(
                    estimate(r.imu.t, r.imu.gyro, r.imu.accel, mode="batista", **params).quaternion, r
                )
                for r in recs
            }
            for d, recs in data.items()
        }
        rows.append({"params": params, "errors": errors, "hover": hover_error(params)})
        means = {d: np.mean(list(e.values())) for d, e in errors.items()}
        shown = " ".join(f"{means[d]:7.4f} ({means[d] / np.mean(list(vqf[d].values())):.3f})" for d in names)
        print(f"{json.dumps(params):110s} {shown}  hover {rows[-1]['hover']:.2f}", flush=True)

    def line(label: str, row: dict) -> str:
        means = {d: np.mean(list(e.values())) for d, e in row["errors"].items()}
        shown = ", ".join(f"{d} {means[d]:.4f} ({means[d] / np.mean(list(vqf[d].values())):.3f} x VQF)" for d in names)
        return f"{label}: {json.dumps(row['params'])} (hover {row['hover']:.2f} deg): {shown}"

    print("\nVQF: " + ", ".join(f"{d} {np.mean(list(vqf[d].values())):.4f}" for d in names))
    print(f"{sum(r['hover'] < HOVER_MARGIN for r in rows)} of {len(rows)} settings below {HOVER_MARGIN} deg in hover")
    print(line("chosen on every dataset", choose(rows, vqf, names)))
    for held in names:
        print(line(f"{held} left out", choose(rows, vqf, [d for d in names if d != held])))
    trials = list(vqf["broad"])
    print("BROAD, one trial left out (chosen on the other trials and every other dataset):")
    for trial in trials:
        row = choose(rows, vqf, names, [t for t in trials if t != trial])
        print(
            f"  {trial}: {row['errors']['broad'][trial]:.3f} (VQF {vqf['broad'][trial]:.3f})",
            f"with {json.dumps(row['params'])}",
        )
    command = "python " + " ".join(shlex.quote(a) for a in sys.argv)
    print(f"command: {command}")
    if args.json:
        args.json.write_text(json.dumps({"command": command, "vqf": vqf, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
