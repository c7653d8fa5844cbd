"""Held-out proxies: every mode and VQF on the development recordings turned into recordings they are not.

Run by hand (needs the development recordings, a folder with broad/ dfjimu/ justa/ px4/, and vqf; about
ten minutes on 2 shared cores):
    python benchmarks/proxies.py [--datasets DATASETS] [--proxies as recorded,reversed,...]
                                 [--param mode.name=value ...] [--json results.json]
The defaults were chosen on the development recordings; the recordings they are meant for (more trials,
other IMUs, other mountings) are not here. Each proxy is a recording with the same sensor and the same
kind of motion but a different sequence, orientation or start, so a default that only fits the
recordings as they are should show it:
- `reversed`: time reversed, t -> t_0 + t_end - t. A body that followed R(t) now follows R(T - t), so
  its rate in the body frame is -w; the gyro sample covering (t_{k-1}, t_k] now covers the reversed
  interval, which ends at the reversed stamp of t_{k-1}: gyro'_j = -gyro_{N-j} (the first one, whose
  interval is not in the recording, -gyro_0), accelerometer'_j = accel_{N-1-j}, reference'_j =
  reference_{N-1-j}. Reversing twice gives the recording back. A rest at the start is now at the end,
  so a filter starts mid-recording's end state, and every fast segment comes in the other order.
- `mount R`: the IMU mounted turned by R (its axes e'_i = R e_i in the old IMU frame): gyro and
  accelerometer R^T x, reference q * R (IMU' to world). The mounts below are ZYX Euler angles (yaw,
  pitch, roll, deg): tilts of 15-30 deg, as a board on a tilted arm or a gimbal, and a yaw of 90 deg
  (a board mounted sideways); no 90 deg tilt (then the IMU's z is horizontal, which no UAV flies).
  BROAD's inclination error removes the heading in the world frame, so a filter that turned with the
  mount (q' = q R) would score the same.
- `cut`: the recording from a third of its length on: the filter starts mid-motion, where it cannot
  take its first attitude from a rest.
Then every mode (package defaults unless `--param`) and causal VQF 6D (default parameters) on every
proxy in the same run. Prints one table: the mean RMS inclination error (deg, as benchmarks/accuracy.py:
BROAD inside its movement mask) per dataset and proxy, and its ratio to VQF's on the same proxy; then
the command that produced it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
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
    run_all,
)
from grid import finish
from scipy.spatial.transform import Rotation

from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.importers import Recording

# the mounts, ZYX Euler angles (yaw, pitch, roll) in deg
MOUNTS = {
    "mount roll 20 pitch 25": (0.0, 25.0, 20.0),
    "mount yaw 90": (90.0, 0.0, 0.0),
    "mount yaw 90 roll 30 pitch 15": (90.0, 15.0, 30.0),
}


def with_reference_at_imu(rec: Recording) -> Recording:
    """`rec` with its reference at the IMU stamps in `imu.reference` (an own-stamped one slerped, NaN
    outside it), so that the transforms below move it with the samples; the other topics dropped."""
    imu = replace(rec.imu, reference=rec.reference_at_imu())
    return replace(rec, imu=imu, own_reference=None, orientations={}, vectors={})


def reversed_in_time(rec: Recording) -> Recording:
    """`rec` played backwards (module docstring, `reversed`)."""
    rec = with_reference_at_imu(rec)
    t = rec.imu.t
    # gyro'_j = -gyro_{(N - j) mod N}: reversed, then the first moved to the front
    gyro = -np.roll(rec.imu.gyro[::-1], 1, axis=0)
    reference = None if rec.imu.reference is None else rec.imu.reference[::-1]
    imu = ImuSeries((t[0] + t[-1] - t)[::-1], gyro, rec.imu.accel[::-1], frame_id=rec.imu.frame_id, reference=reference)
    movement = None if rec.movement is None else rec.movement[::-1]
    return replace(rec, imu=imu, movement=movement)


def mounted(rec: Recording, mount: Rotation) -> Recording:
    """`rec` as an IMU mounted turned by `mount` would have seen it (module docstring, `mount R`)."""
    rec = with_reference_at_imu(rec)
    turn = mount.inv()
    reference = rec.imu.reference
    if reference is not None:
        known = np.all(np.isfinite(reference), axis=1)
        reference = reference.copy()
        reference[known] = (Rotation.from_quat(reference[known]) * mount).as_quat()
    imu = replace(rec.imu, gyro=turn.apply(rec.imu.gyro), accel=turn.apply(rec.imu.accel), reference=reference)
    return replace(rec, imu=imu)


def cut(rec: Recording, fraction: float = 1.0 / 3.0) -> Recording:
    """`rec` from `fraction` of its duration on (module docstring, `cut`)."""
    rec = with_reference_at_imu(rec)
    return rec.trimmed(fraction * (rec.imu.t[-1] - rec.imu.t[0]), np.inf)


def _mount(angles: tuple[float, float, float]) -> Callable[[Recording], Recording]:
    rotation = Rotation.from_euler("ZYX", angles, degrees=True)
    return lambda rec: mounted(rec, rotation)


PROXIES: dict[str, Callable[[Recording], Recording]] = {
    "as recorded": lambda rec: rec,
    "reversed": reversed_in_time,
    **{name: _mount(angles) for name, angles in MOUNTS.items()},
    "cut": cut,
}


def proxy_names(text: str) -> list[str]:
    """A `--proxies` argument, "cut" or "cut,reversed", as a list of names ("": none); argparse's `type`."""
    return [name for name in text.split(",") if name]


def with_proxies(data: dict[str, list[Recording]], proxies: list[str]) -> dict[str, list[Recording]]:
    """`data` and, for each of `proxies`, every dataset turned into it as a dataset of its own, named
    "<dataset> <proxy>" (e.g. "broad cut"): the grid tools' `--proxies` (benchmarks/grid.py)."""
    turned = {f"{d} {proxy}": [PROXIES[proxy](rec) for rec in recs] for proxy in proxies for d, recs in data.items()}
    return {**data, **turned}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--datasets", type=Path, default=DEFAULT_DATASETS)
    parser.add_argument("--proxies", default=",".join(PROXIES), help="comma-separated, of: " + ", ".join(PROXIES))
    parser.add_argument("--param", action="append", default=[], help="mode.name=value, e.g. batista.accel_noise=0.1")
    parser.add_argument("--json", type=Path, help="write every recording's error here")
    args = parser.parse_args()
    native = load_datasets(args.datasets)
    filters = our_filters(parse_params(args.param))
    filters["VQF"] = peer_filters()["VQF"]
    errors = {}
    for proxy in args.proxies.split(","):
        print(f"{proxy} ...", flush=True)
        data = {d: [PROXIES[proxy](rec) for rec in recs] for d, recs in native.items()}
        errors[proxy] = run_all(filters, data)[0]
    print_ratio_table(errors, list(native), "proxy", (12, 32))
    finish({"per_recording": errors}, args.json)


if __name__ == "__main__":
    main()
