"""`import`: real recordings (every format in `data.importers.IMPORTERS`) to bags with reference orientation."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from uav_attitude_est.data.bags import BagError, write_bag
from uav_attitude_est.data.groundtruth import DESCRIPTION_FILE, description_yaml, mask_to_intervals, read_description
from uav_attitude_est.data.importers import IMPORTERS, Recording, load, options
from uav_attitude_est.data.importers.checks import FrameCheck, frame_check
from uav_attitude_est.data.outputs import OutputError, check_output, is_bag
from uav_attitude_est.data.topics import IMU_FRAME_ID, IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.tools.progress import progress


def configure(parser: argparse.ArgumentParser) -> None:
    formats = "; ".join(f"{name}: {m.SUMMARY}" for name, m in IMPORTERS.items())
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE", help=f"recordings, format detected ({formats})")
    parser.add_argument("--out", type=Path, default=Path("bags"), help="folder for the bags (default bags/)")
    for option, formats_taking_it in options().values():
        parser.add_argument(
            f"--{option.name.replace('_', '-')}",
            dest=option.name,
            type=option.type,
            choices=option.choices,
            default=None,
            help=option.help + ("" if formats_taking_it[0] in option.help else f" ({', '.join(formats_taking_it)})"),
        )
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
    parser.add_argument("--licence", help="licence to record (your own log: e.g. CC-BY-4.0); default the dataset's")
    parser.add_argument("--licence-file", type=Path, help="licence text to copy into the bag (default the dataset's)")
    parser.add_argument("--no-compress", action="store_true", help="write plain mcap (default: zstd chunks)")
    parser.add_argument("--force", action="store_true", help="replace bags that exist (only bags)")


def _checked(rec: Recording) -> tuple[FrameCheck | None, str]:
    """The frame check against the reference, or (no truth: a PX4 log) against the autopilot's estimate."""
    if len(rec.reference_samples()[0]) > 1:
        return frame_check(rec), "reference"
    for topic, (t, q) in rec.orientations.items():
        if len(t) > 1:
            return frame_check(replace(rec, own_reference=(t, q))), topic
    return None, "nothing"


def description(rec: Recording, source_file: Path, shift: int, trim: tuple[float, float] | None) -> dict[str, Any]:
    """The bag's `ground_truth.yaml`: source, licence, frames, counts, the frame check, the format's own entries."""
    check, against = _checked(rec)
    t_ref, _ = rec.reference_samples()
    info: dict[str, Any] = {
        "source": f"{rec.source}: {source_file.name}",
        "citation": rec.citation,
        "licence": rec.licence,
        "imu_frame": rec.imu_frame,
        "rate_hz": rec.rate_hz,
        "samples": int(len(rec.imu)),
        "reference_samples": int(len(t_ref)),
        "reference_stamps": "imu" if rec.own_reference is None else "own",
        "reference_shift_samples": shift,
        "trim_s": list(trim) if trim else None,
    }
    if rec.own_reference is None:
        info["reference_missing"] = int(len(rec.imu) - shift - len(t_ref))
    info.update(rec.info)
    if check is not None:
        info["frame_check"] = {
            "against": against,
            "rest_samples": check.rest_samples,
            "up_angle_at_rest_deg": round(check.up_angle_at_rest_deg, 3),
            "reference_lead_samples": check.rate_lag_samples,
            "rate_correlation": round(check.rate_correlation, 4) if np.isfinite(check.rate_correlation) else None,
        }
    if rec.movement is not None:
        info["movement_intervals"] = mask_to_intervals(rec.imu.t, rec.movement)
    return info


def write_recording(
    rec: Recording,
    path: Path,
    source_file: Path,
    shift: int = 0,
    compress: bool = True,
    trim: tuple[float, float] | None = None,
    force: bool = False,
) -> Path:
    """The bag of a recording: `/imu/data_raw` for every sample, `/ground_truth/orientation` where the
    reference exists, the format's further topics, its description (`description`), LICENSE (copied from
    the dataset) and ATTRIBUTION.md beside the bag's files."""
    rec = rec.reference_shifted(shift)
    info = description(rec, source_file, shift, trim)
    t_ref, q_ref = rec.reference_samples()
    quaternions = {REFERENCE_TOPIC: (t_ref, q_ref)} if len(t_ref) else {}
    quaternions.update(rec.orientations)
    files: dict[str, str | Path] = {
        DESCRIPTION_FILE: description_yaml(info),
        "ATTRIBUTION.md": _attribution(rec, source_file, info),
    }
    if rec.licence_file is not None:
        files["LICENSE"] = Path(rec.licence_file)
    return write_bag(
        path,
        imu={IMU_TOPIC: replace(rec.imu, frame_id=IMU_FRAME_ID, reference=None)},
        quaternions=quaternions,
        vectors=rec.vectors,
        files=files,
        force=force,
        compress=compress,
        custom_data={"source": info["source"], "licence": rec.licence, "citation": rec.citation},
    )


def _attribution(rec: Recording, source_file: Path, info: dict) -> str:
    changes = list(rec.changes) or [f"converted to a rosbag2 (mcap) bag by `uav_attitude_est import` ({rec.source})"]
    if info["trim_s"]:
        changes.append(f"trimmed to {info['trim_s'][0]:g} s <= t < {info['trim_s'][1]:g} s from the first sample")
    if info["reference_shift_samples"]:
        changes.append(f"reference delayed by {info['reference_shift_samples']} samples")
    licence_text = " (text in LICENSE beside this file)" if rec.licence_file else ""
    lines = [
        f"# {rec.name}",
        "",
        f"Source: {rec.source}, `{source_file.name}`.",
        "",
        f"Cite: {rec.citation}",
        "",
        f"Licence: {rec.licence}{licence_text}.",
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
    given = {name: getattr(args, name) for name in options()}
    for file in progress(args.files, len(args.files), "import", "file"):
        try:
            rec = load(file, args.start_stamp, **given)
            if args.trim:
                rec = rec.trimmed(*args.trim)
            if args.licence:
                rec = replace(rec, licence=args.licence)
            if args.licence_file:
                rec = replace(rec, licence_file=args.licence_file)
            path = args.out / (args.name or f"{rec.source}_{rec.name}")
            check_output(path, args.force, inputs=[file], replaceable=is_bag, what="bag")
            trim = tuple(args.trim) if args.trim else None
            write_recording(rec, path, file, args.shift_reference, not args.no_compress, trim, args.force)
        except (BagError, OutputError) as exc:
            print(f"import: {exc}", file=sys.stderr)
            return 1
        except (OSError, ValueError, KeyError) as exc:
            print(f"import: {file}: {exc}", file=sys.stderr)
            return 1
        info = read_description(path)
        summary = f"{path}: {info['samples']} IMU samples, {info['reference_samples']} reference samples, "
        summary += f"licence {rec.licence}"
        check = info.get("frame_check")
        if check is not None:
            summary += (
                f"; at rest accel vs {check['against']} up: {check['up_angle_at_rest_deg']:.2f} deg (median of "
                f"{check['rest_samples']}); {check['against']} leads the gyro by {check['reference_lead_samples']} "
                "sample(s)"
            )
        print(summary)
    return 0
