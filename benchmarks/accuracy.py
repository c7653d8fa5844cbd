"""Inclination accuracy on every dataset in ../shared/datasets: every mode beside VQF, Fusion and ahrs.

Run by hand (needs the shared datasets, and the peers: `pip install -r benchmarks/requirements.txt`):
    python benchmarks/accuracy.py [--datasets ../shared/datasets] [--only broad,dfjimu] [--no-peers] [--seed-filters]
                                  [--param mode.name=value ...] [--rate HZ [--rate-accel sampled]] [--peers VQF,...]
                                  [--no-smoothed] [--json results.json]
Prints one table per dataset (BROAD: 6 trials; dfjimu: 9 trials x 2 IMUs; justa: 1 trial; px4: 3
flight-controller logs, against the simulator's truth where the log has it, else PX4's own estimate,
a reference, not truth) with the mean, median and max over its recordings of the RMS inclination
error (deg; BROAD's definition, heading removed: `rotations.inclination_error`), scored where the
reference is finite and, for BROAD, inside the trial's `movement` mask; then the command that
produced it. Every filter is causal except `offline VQF` (a forward-backward reference) and the
`<mode> smoothed` rows beside it (`estimate(..., smooth=True)`: the two-filter smoother,
core/smoother.py). Defaults unless `--param` is given.
`--rate HZ`: every recording above HZ is first resampled to HZ as a slower IMU would deliver it (each
gyro and accelerometer sample the mean over the new interval ending at its stamp, the reference at the
new stamps: benchmarks/resample.py), before any filter sees it; a dataset at or below HZ is left at its
own rate, and said so. `--rate-accel sampled`: the accelerometer as the reading at the new stamp
instead. `--peers`: only these peers (comma-separated names as in the tables); `--no-smoothed`:
without the smoothed rows.
Peers that are not installed are left out, and said so. Peers need a fixed sample period: on the
non-uniform justa recording they get its mean period (Fusion and ahrs are given each sample's dt).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
from resample import ACCEL_SAMPLINGS, native_rate, resampled

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.modes import seed_filter_params
from uav_attitude_est.core.rotations import inclination_error
from uav_attitude_est.data.importers import Recording, broad, dfjimu, justa, px4

DEFAULT_DATASETS = Path(__file__).resolve().parents[2] / "shared" / "datasets"
DATASETS = ("broad", "dfjimu", "justa", "px4")
# f(recording) -> (N, 4) quaternions x, y, z, w, IMU to a z-up world
Filter = Callable[[Recording], np.ndarray]


def load_datasets(root: Path, only: tuple[str, ...] = DATASETS) -> dict[str, list[Recording]]:
    """The recordings of each dataset under `root` (dfjimu: each trial's two IMUs as two recordings)."""
    found: dict[str, list[Recording]] = {}
    if "broad" in only:
        found["broad"] = [broad.load(p) for p in sorted((root / "broad" / "data_mat").glob("*.mat"))]
    if "dfjimu" in only:
        paths = sorted((root / "dfjimu" / "data").glob("*.mat"))
        found["dfjimu"] = [dfjimu.load(p, sensor=sensor) for p in paths for sensor in (1, 2)]
    if "justa" in only:
        found["justa"] = [justa.load(p) for p in sorted((root / "justa").glob("*.mat"))]
    if "px4" in only:
        found["px4"] = [_px4_with_reference(px4.load(p)) for p in sorted((root / "px4").glob("*.ulg"))]
    empty = [name for name, recs in found.items() if not recs]
    if empty:
        raise SystemExit(f"no recordings of {empty} under {root}")
    return found


def resample_datasets(
    datasets: dict[str, list[Recording]], rate: float, accel: str = "mean"
) -> dict[str, list[Recording]]:
    """Every recording above `rate` (Hz) resampled to it (resample.py, `accel` its accelerometer
    sampling); says which datasets stay as they are."""
    for name, recs in datasets.items():
        rates = sorted({round(native_rate(rec), 1) for rec in recs})
        above = sum(native_rate(rec) > rate for rec in recs)
        state = f"resampled to {rate:g} Hz" if above == len(recs) else f"{above} of {len(recs)} resampled"
        print(f"{name}: {', '.join(f'{r:g}' for r in rates)} Hz: " + (state if above else "left at its own rate"))
    return {name: [resampled(rec, rate, accel) for rec in recs] for name, recs in datasets.items()}


def _px4_with_reference(rec: Recording) -> Recording:
    """A PX4 log with a reference at the IMU stamps: the simulator's truth, else PX4's own estimate."""
    if rec.reference_at_imu() is not None:
        return rec
    return replace(rec, own_reference=rec.orientations[px4.ESTIMATE_TOPIC])


def scored_samples(rec: Recording, reference: np.ndarray) -> np.ndarray:
    """Where the error counts: a finite reference, inside the movement mask if the dataset has one."""
    ok = np.all(np.isfinite(reference), axis=1)
    return ok if rec.movement is None else ok & rec.movement


def inclination_rmse_deg(q: np.ndarray, rec: Recording) -> float:
    reference = rec.reference_at_imu()
    scored = scored_samples(rec, reference)
    return float(np.degrees(np.sqrt(np.mean(inclination_error(q[scored], reference[scored]) ** 2))))


def _run(mode: str, values: dict[str, object], smooth: bool = False) -> Filter:
    return lambda rec: estimate(rec.imu.t, rec.imu.gyro, rec.imu.accel, mode=mode, smooth=smooth, **values).quaternion


def our_filters(params: dict[str, dict[str, object]] | None = None, seed_filter: bool = False) -> dict[str, Filter]:
    """Every mode through `estimate()`, with the package defaults unless `params[mode]` says otherwise;
    `seed_filter`: also each mode with issue 8's choices off (`modes.seed_filter_params`), as "<mode> (seed)"."""
    params = params or {}
    filters = {mode: _run(mode, params.get(mode, {})) for mode in MODES}
    if seed_filter:
        filters.update({f"{mode} (seed)": _run(mode, seed_filter_params(mode)) for mode in MODES})
    return filters


def smoothed_filters(params: dict[str, dict[str, object]] | None = None) -> dict[str, Filter]:
    """Every mode through `estimate(..., smooth=True)` (offline), as "<mode> smoothed"."""
    params = params or {}
    return {f"{mode} smoothed": _run(mode, params.get(mode, {}), smooth=True) for mode in MODES}


def _xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(q_wxyz)[:, [1, 2, 3, 0]])


def _period(rec: Recording) -> float:
    return 1.0 / rec.rate_hz if rec.rate_hz else float(np.mean(np.diff(rec.imu.t)))


def _steps(rec: Recording) -> np.ndarray:
    """dt of each sample (the first gets the mean period)."""
    return np.concatenate([[_period(rec)], np.diff(rec.imu.t)])


def peer_filters() -> dict[str, Filter]:
    """The peers at their default parameters: VQF 6D (causal and offline), Fusion, ahrs Madgwick/Mahony/EKF."""
    peers: dict[str, Filter] = {}
    try:
        from vqf import VQF, offlineVQF

        def run_vqf(rec: Recording) -> np.ndarray:
            gyro, accel = np.ascontiguousarray(rec.imu.gyro), np.ascontiguousarray(rec.imu.accel)
            return _xyzw(VQF(_period(rec)).updateBatch(gyro, accel)["quat6D"])

        def run_offline_vqf(rec: Recording) -> np.ndarray:
            gyro, accel = np.ascontiguousarray(rec.imu.gyro), np.ascontiguousarray(rec.imu.accel)
            return _xyzw(offlineVQF(gyro, accel, None, _period(rec))["quat6D"])

        peers["VQF"] = run_vqf
        peers["offline VQF"] = run_offline_vqf
    except ImportError:
        print("(vqf not installed: left out)")
    try:
        import imufusion

        def run_fusion(rec: Recording) -> np.ndarray:
            ahrs = imufusion.Ahrs()
            q = np.empty((len(rec.imu.t), 4))
            gyro_deg, accel_g = np.degrees(rec.imu.gyro), rec.imu.accel / 9.80665
            for k, dt in enumerate(_steps(rec)):
                ahrs.set_sample_period(dt)
                ahrs.update_no_magnetometer(gyro_deg[k], accel_g[k])
                q[k] = ahrs.get_quaternion()  # w, x, y, z
            return _xyzw(q)

        peers["Fusion"] = run_fusion
    except ImportError:
        print("(imufusion not installed: left out)")
    try:
        from ahrs.filters import EKF, Madgwick, Mahony

        def ahrs_runner(cls: type, **kwargs: object) -> Filter:
            def run(rec: Recording) -> np.ndarray:
                f = cls(frequency=1.0 / _period(rec), **kwargs)
                q = np.empty((len(rec.imu.t), 4))
                # ahrs's own start: the attitude of the first accelerometer sample (acc2q)
                q[0] = cls(gyr=rec.imu.gyro[:2], acc=rec.imu.accel[:2], frequency=1.0 / _period(rec), **kwargs).Q[0]
                update = f.update if cls is EKF else f.updateIMU
                for k, dt in enumerate(_steps(rec)[1:], start=1):
                    q[k] = update(q[k - 1], rec.imu.gyro[k], rec.imu.accel[k], dt=dt)
                return _xyzw(q)

            return run

        peers["ahrs Madgwick"] = ahrs_runner(Madgwick)
        peers["ahrs Mahony"] = ahrs_runner(Mahony)
        peers["ahrs EKF"] = ahrs_runner(EKF)  # its default frame (NED) is the one that fits +g up readings
    except ImportError:
        print("(ahrs not installed: left out)")
    return peers


def run_all(
    filters: dict[str, Filter], datasets: dict[str, list[Recording]]
) -> tuple[dict[str, dict[str, dict[str, float]]], dict[str, float]]:
    """RMS inclination error (deg) per dataset, filter and recording; and seconds per filter."""
    errors: dict[str, dict[str, dict[str, float]]] = {}
    seconds = dict.fromkeys(filters, 0.0)
    for dataset, recs in datasets.items():
        errors[dataset] = {name: {} for name in filters}
        for rec in recs:
            for name, run in filters.items():
                start = time.perf_counter()
                q = run(rec)
                seconds[name] += time.perf_counter() - start
                errors[dataset][name][rec.name] = inclination_rmse_deg(q, rec)
    return errors, seconds


def print_ratio_table(errors: dict[str, dict], names: list[str], variant: str, widths: tuple[int, int]) -> None:
    """One row per filter and variant (a rate, a proxy: `errors[variant]` is `run_all`'s errors on it):
    each dataset's mean RMS inclination error and its ratio to VQF's on the same variant."""
    print(f"\nmean RMS inclination error (deg) and its ratio to VQF's on the same {variant}")
    print(f"{'filter':{widths[0]}s}{variant:>{widths[1]}s}" + "".join(f"{d:>18s}" for d in names))
    filters = next(iter(errors.values()))[names[0]]
    for name in filters:
        for label, by_dataset in errors.items():
            means = {d: np.mean(list(by_dataset[d][name].values())) for d in names}
            vqf = {d: np.mean(list(by_dataset[d]["VQF"].values())) for d in names}
            cells = "".join(f"{means[d]:10.4f} ({means[d] / vqf[d]:.3f})" for d in names)
            print(f"{name:{widths[0]}s}{label:>{widths[1]}s}{cells}")


def summary(per_recording: dict[str, float]) -> dict[str, float]:
    values = np.array(list(per_recording.values()))
    return {"mean": float(values.mean()), "median": float(np.median(values)), "max": float(values.max())}


def print_tables(errors: dict[str, dict[str, dict[str, float]]], datasets: dict[str, list[Recording]]) -> None:
    for dataset, by_filter in errors.items():
        n = len(datasets[dataset])
        print(f"\n{dataset} ({n} recordings): RMS inclination error (deg)")
        print(f"{'filter':18s}{'mean':>8s}{'median':>8s}{'max':>8s}")
        for name, per_recording in by_filter.items():
            s = summary(per_recording)
            print(f"{name:18s}{s['mean']:8.2f}{s['median']:8.2f}{s['max']:8.2f}")


def parse_params(items: list[str]) -> dict[str, dict[str, object]]:
    """`mode.name=value` items (value a Python literal) into per-mode keyword arguments."""
    params: dict[str, dict[str, object]] = {m: {} for m in MODES}
    for item in items:
        key, value = item.split("=", 1)
        mode, name = key.split(".", 1)
        params[mode][name] = json.loads(value.replace("(", "[").replace(")", "]"))
    return params


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--only", default=",".join(DATASETS), help="comma-separated datasets")
    parser.add_argument("--param", action="append", default=[], help="mode.name=value, e.g. batista.accel_noise=0.1")
    parser.add_argument("--no-peers", action="store_true")
    parser.add_argument("--seed-filters", action="store_true", help="also every mode with issue 8's choices off")
    parser.add_argument("--rate", type=float, help="resample every recording above this rate (Hz) to it first")
    parser.add_argument(
        "--rate-accel", choices=ACCEL_SAMPLINGS, default="mean", help="with --rate: the accelerometer's sampling"
    )
    parser.add_argument("--peers", help="comma-separated: only these peers, e.g. 'VQF,offline VQF'")
    parser.add_argument("--no-smoothed", action="store_true", help="without the '<mode> smoothed' rows")
    parser.add_argument("--json", type=Path, help="write every recording's error here")
    args = parser.parse_args()
    datasets = load_datasets(args.datasets, tuple(args.only.split(",")))
    if args.rate:
        datasets = resample_datasets(datasets, args.rate, args.rate_accel)
    params = parse_params(args.param)
    filters = our_filters(params, seed_filter=args.seed_filters)
    peers = {} if args.no_peers else peer_filters()
    if args.peers:
        peers = {name: run for name, run in peers.items() if name in args.peers.split(",")}
    # the offline rows together: offline VQF, then the smoothed modes
    for name in list(peers):
        filters[name] = peers.pop(name)
        if name == "offline VQF":
            break
    if not args.no_smoothed:
        filters.update(smoothed_filters(params))
    filters.update(peers)
    errors, seconds = run_all(filters, datasets)
    print_tables(errors, datasets)
    samples = sum(len(rec.imu.t) for recs in datasets.values() for rec in recs)
    print(
        "\ntime per sample (us, first compile included): "
        + ", ".join(f"{name} {1e6 * s / samples:.2f}" for name, s in seconds.items())
    )
    command = "python " + " ".join(shlex.quote(a) for a in sys.argv)
    print(f"command: {command}")
    if args.json:
        summaries = {d: {f: summary(e) for f, e in by.items()} for d, by in errors.items()}
        record = {"command": command, "summary": summaries, "per_recording": errors}
        args.json.write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
