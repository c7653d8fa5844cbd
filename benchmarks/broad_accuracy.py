"""Inclination accuracy on the BROAD trials in ../shared/datasets, ours beside VQF, Fusion and ahrs.

Run by hand (needs the shared datasets and the peers: `pip install vqf imufusion ahrs`):
    python benchmarks/broad_accuracy.py [--datasets ../shared/datasets] [--param mode.name=value ...]
Prints, per trial and on average, the RMS inclination error (deg; BROAD's definition, DESIGN.md)
over the samples in the trial's `movement` mask with a finite reference, every filter causal,
at default parameters unless given. Peers that are not installed are left out, and said so.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.data.datasets import load_broad


def _wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(q)[:, [1, 2, 3, 0]])


def peer_filters() -> dict:
    """Causal 6D (gyro + accelerometer) peers, each as f(t, gyro, accel, rate) -> xyzw quaternions."""
    peers = {}
    try:
        from vqf import VQF

        def run_vqf(t, gyro, accel, rate):
            out = VQF(1.0 / rate).updateBatch(np.ascontiguousarray(gyro), np.ascontiguousarray(accel))
            return _wxyz_to_xyzw(out["quat6D"])

        peers["VQF"] = run_vqf
    except ImportError:
        print("(vqf not installed: left out)")
    try:
        import imufusion

        def run_fusion(t, gyro, accel, rate):
            ahrs = imufusion.Ahrs()
            ahrs.set_sample_period(1.0 / rate)
            q = np.empty((len(t), 4))
            gyro_deg, accel_g = np.degrees(gyro), accel / 9.81
            for k in range(len(t)):
                ahrs.update_no_magnetometer(gyro_deg[k], accel_g[k])
                q[k] = ahrs.get_quaternion()  # w, x, y, z
            return _wxyz_to_xyzw(q)

        peers["Fusion"] = run_fusion
    except ImportError:
        print("(imufusion not installed: left out)")
    try:
        from ahrs.filters import Madgwick

        def run_madgwick(t, gyro, accel, rate):
            return _wxyz_to_xyzw(Madgwick(gyr=gyro, acc=accel, frequency=rate).Q)

        peers["ahrs Madgwick"] = run_madgwick
    except ImportError:
        print("(ahrs not installed: left out)")
    return peers


def _parse_params(items: list[str]) -> dict[str, dict[str, object]]:
    params: dict[str, dict[str, object]] = {m: {} for m in MODES}
    for item in items:
        key, value = item.split("=", 1)
        mode, name = key.split(".", 1)
        params[mode][name] = eval(value, {})  # numbers or tuples typed by the person running it
    return params


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", default=str(Path(__file__).resolve().parents[2] / "shared" / "datasets"))
    parser.add_argument("--param", action="append", default=[], help="mode.name=value, e.g. batista.accel_noise=0.1")
    parser.add_argument("--no-peers", action="store_true")
    args = parser.parse_args()
    params = _parse_params(args.param)
    trials = sorted((Path(args.datasets) / "broad" / "data_mat").glob("*.mat"))
    if not trials:
        raise SystemExit(f"no BROAD trials under {args.datasets}/broad/data_mat")
    filters = {mode: (lambda t, g, a, r, m=mode: estimate(t, g, a, mode=m, **params[m]).quaternion) for mode in MODES}
    filters.update({} if args.no_peers else peer_filters())
    errors = {name: [] for name in filters}
    seconds = {name: 0.0 for name in filters}
    samples = 0
    print(f"{'trial':40s}" + "".join(f"{name:>15s}" for name in filters))
    for path in trials:
        rec = load_broad(path)
        scored = rec.movement & np.all(np.isfinite(rec.q_ref), axis=1)
        samples += len(rec.t)
        row = f"{path.stem:40s}"
        for name, run in filters.items():
            start = time.perf_counter()
            q = run(rec.t, rec.gyro, rec.accel, rec.rate_hz)
            seconds[name] += time.perf_counter() - start
            rmse = float(np.degrees(np.sqrt(np.mean(inclination_error(q[scored], rec.q_ref[scored]) ** 2))))
            errors[name].append(rmse)
            row += f"{rmse:15.2f}"
        print(row)
    print(f"{'mean RMS inclination error (deg)':40s}" + "".join(f"{np.mean(e):15.2f}" for e in errors.values()))
    per_sample = "".join(f"{1e6 * s / samples:15.2f}" for s in seconds.values())
    print(f"{'time per sample (us, incl. 1st compile)':40s}" + per_sample)


if __name__ == "__main__":
    main()
