"""`import`: real recordings (BROAD, dfjimu, justa .mat files) to bags with reference orientation."""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from uav_attitude_est.data.bags import write_bag
from uav_attitude_est.data.compact import compress_bag
from uav_attitude_est.data.datasets import Recording, frame_check, load_recording, reference_samples
from uav_attitude_est.data.groundtruth import (
    IMU_FRAME_ID,
    IMU_TOPIC,
    REFERENCE_TOPIC,
    mask_to_intervals,
    write_description,
)


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE.mat", help="BROAD, dfjimu or justa .mat files")
    parser.add_argument("--out", type=Path, default=Path("bags"), help="folder for the bags (default bags/)")
    parser.add_argument("--sensor", type=int, choices=(1, 2), default=1, help="dfjimu: which IMU (default 1)")
    parser.add_argument(
        "--trim",
        type=float,
        nargs=2,
        metavar=("START", "STOP"),
        help="keep only START <= t < STOP, s from the first sample",
    )
    parser.add_argument(
        "--shift-reference",
        type=int,
        default=0,
        metavar="N",
        help="delay the reference by N samples (BROAD's leads the IMU by 1-2); default 0: as recorded",
    )
    parser.add_argument(
        "--start-stamp",
        type=float,
        default=0.0,
        help="s added to the recording's time (default 0: the file's own times)",
    )
    parser.add_argument("--name", help="bag name (one file only; default <source>_<trial>)")
    parser.add_argument("--no-compress", action="store_true", help="write plain mcap (default: zstd chunks)")


def write_recording(
    rec: Recording,
    path: Path,
    source_file: Path,
    shift: int = 0,
    compress: bool = True,
    trim: tuple[float, float] | None = None,
) -> Path:
    """The bag of a recording: `/imu/data_raw` for every sample, `/ground_truth/orientation` where the
    reference exists, its description (source, licence, conventions, frame check, movement intervals),
    LICENSE (copied from the dataset) and ATTRIBUTION.md beside the bag's files."""
    t_ref, q_ref = reference_samples(rec, shift)
    check = frame_check(rec)
    info = {
        "source": f"{rec.source}: {source_file.name}" + (f" (IMU {rec.name[-1]})" if rec.source == "dfjimu" else ""),
        "citation": rec.citation,
        "licence": rec.licence,
        "imu_frame": "flu",
        "rate_hz": rec.rate_hz,
        "samples": int(len(rec.imu.t)),
        "reference_samples": int(len(t_ref)),
        "reference_missing": int(len(rec.imu.t) - shift - len(t_ref)),
        "reference_shift_samples": shift,
        "trim_s": list(trim) if trim else None,
        "conventions": "accel m/s^2, gyro rad/s; reference xyzw, IMU to z-up world (ENU for BROAD)",
        "frame_check": {
            "rest_samples": check.rest_samples,
            "up_angle_at_rest_deg": round(check.up_angle_at_rest_deg, 3),
            "reference_lead_samples": check.rate_lag_samples,
            "rate_correlation": round(check.rate_correlation, 4),
        },
    }
    if rec.movement is not None:
        info["movement_intervals"] = mask_to_intervals(rec.imu.t, rec.movement)
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "bag" if compress else path
        write_bag(
            target,
            imu={IMU_TOPIC: replace(rec.imu, frame_id=IMU_FRAME_ID)},
            quaternions={REFERENCE_TOPIC: (t_ref, q_ref)},
        )
        write_description(target, info)
        if rec.licence_file is not None:
            shutil.copy(rec.licence_file, target / "LICENSE")
        (target / "ATTRIBUTION.md").write_text(_attribution(rec, source_file, info))
        if compress:
            compress_bag(target, path, {"source": info["source"], "licence": rec.licence, "citation": rec.citation})
    return path


def _attribution(rec: Recording, source_file: Path, info: dict) -> str:
    changes = [
        "converted from MATLAB to a rosbag2 (mcap) bag by `uav_attitude_est import`",
        "quaternions reordered to x, y, z, w; reference samples with NaN left out",
    ]
    if rec.source == "justa":
        changes.append("accelerometer converted from g to m/s^2 (x 9.80665)")
    if info["trim_s"]:
        changes.append(f"trimmed to {info['trim_s'][0]:g} s <= t < {info['trim_s'][1]:g} s from the first sample")
    if info["reference_shift_samples"]:
        changes.append(f"reference delayed by {info['reference_shift_samples']} samples")
    lines = [
        f"# {rec.name}",
        "",
        f"Source: {rec.source} dataset, file `{source_file.name}`.",
        "",
        f"Cite: {rec.citation}",
        "",
        f"Licence: {rec.licence} (text in LICENSE beside this file).",
        "",
        "Changes:",
        *[f"- {c}" for c in changes],
        "",
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.name and len(args.files) > 1:
        print("import: --name needs a single file", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for file in args.files:
        try:
            rec = load_recording(file, sensor=args.sensor, start_stamp=args.start_stamp)
        except (OSError, ValueError, KeyError) as exc:
            print(f"import: {file}: {exc}", file=sys.stderr)
            return 1
        if args.trim:
            rec = rec.trimmed(*args.trim)
        path = args.out / (args.name or f"{rec.source}_{rec.name}")
        if path.exists():
            print(f"import: {path} exists; remove it first", file=sys.stderr)
            return 1
        write_recording(
            rec, path, file, args.shift_reference, not args.no_compress, tuple(args.trim) if args.trim else None
        )
        check = frame_check(rec)
        print(
            f"{path}: {len(rec.imu.t)} IMU samples, {rec.licence}; at rest accel vs reference up: "
            f"{check.up_angle_at_rest_deg:.2f} deg (median of {check.rest_samples}); reference leads the gyro "
            f"by {check.rate_lag_samples} sample(s)"
        )
    return 0
