"""Ablation of issue 8's choices: each one's effect on every dataset, for every mode.

Run by hand (needs ../shared/datasets):
    python benchmarks/ablation.py [--datasets ../shared/datasets] [--modes batista,scalar] [--proxies cut]
For each mode, the mean RMS inclination error (deg, as in benchmarks/accuracy.py) per dataset of:
the seed's filter (every choice off, `modes.seed_filter_params`), the seed's filter with one choice
on, the package defaults (every choice on), and the defaults with one choice off. The choices:
- `gyro_interval`: 'ending' (sample k covers (t_{k-1}, t_k]) against 'trapezoid';
- `accel_lowpass_time`: the accelerometer low-passed in an inertial frame for 1 s (its first second
  the mean of the samples so far: the start from the first samples) against the raw reading;
- `accel_disturbance_scale`: the accelerometer's noise adapted to the mean square of its
  innovation against a fixed noise;
- `scale_factor_noise` (batista): the gyro's rate-proportional errors as process noise against none
  (its fixed part stays the default's);
- `rest_bias_noise` (batista): rest detection and the zero angular rate update against none;
- `bias_disturbance_scale` (batista): the gyro bias held under linear acceleration against the full gain;
- `bias_rate_hold` (batista): the gyro bias held in fast turns until the first rest against the full gain;
- `levelling_time`: the low-pass's running-mean start levelled on (fixed noise, no bias correction)
  against the adaptive correction from the first sample (with the raw reading, the seed's, there is no
  running mean: alone on the seed's filter it changes nothing);
- noise defaults: the mode's new noise and initial-bias values against its former ones.
`--proxies cut`: columns for the recordings started a third of the way in as well (benchmarks/proxies.py),
where `levelling_time` acts: the recordings as they are start at rest.
"""

from __future__ import annotations

import argparse
import shlex
import sys

import numpy as np
from accuracy import DEFAULT_DATASETS, inclination_rmse_deg, load_datasets
from proxies import proxy_names, with_proxies

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.params import SEED_FILTER_COMMON

# choices that are one parameter each; "noise defaults" is the rest of a mode's seed_filter values
PARAMETER_CHOICES = (
    "gyro_interval",
    "accel_lowpass_time",
    "accel_disturbance_scale",
    "scale_factor_noise",
    "rest_bias_noise",
    "bias_disturbance_scale",
    "bias_rate_hold",
    "levelling_time",
)


def _choices(mode: str) -> list[str]:
    seed = seed_filter_params(mode)
    return [c for c in PARAMETER_CHOICES if c in seed] + ["noise defaults"]


def _off(mode: str, choice: str) -> dict[str, object]:
    """The parameter values that switch `choice` off."""
    seed = seed_filter_params(mode)
    if choice == "noise defaults":
        return {k: v for k, v in seed.items() if k not in SEED_FILTER_COMMON and k not in PARAMETER_CHOICES}
    return {choice: seed[choice]}


def variants(mode: str) -> list[tuple[str, dict[str, object]]]:
    seed = seed_filter_params(mode)
    rows = [("seed's filter (all off)", seed)]
    for choice in _choices(mode):
        on = {k: v for k, v in seed.items() if k not in _off(mode, choice)}
        rows.append((f"  only {choice} on", on))
    rows.append(("defaults (all on)", {}))
    rows += [(f"  {choice} off", _off(mode, choice)) for choice in _choices(mode)]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=type(DEFAULT_DATASETS), default=DEFAULT_DATASETS)
    parser.add_argument("--modes", default=",".join(MODES), help="comma-separated; default every mode")
    parser.add_argument(
        "--proxies", type=proxy_names, default=[], help="comma-separated proxies as columns too (proxies.py)"
    )
    args = parser.parse_args()
    datasets = with_proxies(load_datasets(args.datasets), args.proxies)
    for mode in args.modes.split(","):
        print(f"\n{mode}: mean RMS inclination error (deg)")
        print(f"{'':36s}" + "".join(f"{name:>11s}" for name in datasets))
        for label, params in variants(mode):

            def error(r, params=params, mode=mode):
                imu = r.imu
                return inclination_rmse_deg(estimate(imu.t, imu.gyro, imu.accel, mode=mode, **params).quaternion, r)

            means = [np.mean([error(r) for r in recs]) for recs in datasets.values()]
            print(f"{label:36s}" + "".join(f"{m:11.3f}" for m in means), flush=True)
    print("\ncommand: python " + " ".join(shlex.quote(a) for a in sys.argv))


if __name__ == "__main__":
    main()
