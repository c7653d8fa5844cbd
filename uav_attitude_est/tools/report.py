"""`report BAG --out DIR`: the seed report's figures (PNG) and one HTML page from a bag."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uav_attitude_est.analysis.runs import add_param_argument, parse_param
from uav_attitude_est.data.bags import (
    QUATERNION_STAMPED,
    VECTOR3_STAMPED,
    BagError,
    read_imu,
    read_quaternions,
    read_vectors,
    topic_types,
)
from uav_attitude_est.data.groundtruth import read_description
from uav_attitude_est.data.outputs import OutputError, StagedOutput, check_output
from uav_attitude_est.data.topics import GYRO_BIAS_TOPIC, IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.tools.progress import bar


def is_report(path: Path) -> bool:
    """A folder this command wrote (what --force may replace)."""
    return path.is_dir() and (path / "index.html").is_file()


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", type=Path, help="bag with an IMU topic (and optionally the reference)")
    parser.add_argument(
        "--out", type=Path, required=True, help="folder for the PNG files and index.html (new, unless --force)"
    )
    parser.add_argument("--force", action="store_true", help="replace the report folder if it exists")
    parser.add_argument("--imu-topic", default=IMU_TOPIC, help=f"default {IMU_TOPIC}")
    parser.add_argument(
        "--reference-topic",
        help=f"default {REFERENCE_TOPIC} (if present), else the autopilot's estimate of an imported PX4 log",
    )
    add_param_argument(parser)
    parser.add_argument(
        "--stats-window",
        type=float,
        nargs=2,
        metavar=("START", "STOP"),
        help="statistics window, s from the first sample (default: the bag's, if it has one)",
    )
    parser.add_argument(
        "--calibrate",
        action="store_true",
        help="subtract the accelerometer mean over the statistics window, less gravity (seed 1.4)",
    )


def run(args: argparse.Namespace) -> int:
    from uav_attitude_est.analysis.report import ReportInput, figure_count, make_report, window_statistics
    from uav_attitude_est.core.inclinometer import accel_bias_from_window

    try:
        check_output(args.out, args.force, [args.bag], is_report, "report folder")
        info = read_description(args.bag)
        imu = read_imu(args.bag, args.imu_topic)
        types = topic_types(args.bag)
        reference = None
        reference_topic = args.reference_topic or (
            REFERENCE_TOPIC if REFERENCE_TOPIC in types else info.get("autopilot_topic") or REFERENCE_TOPIC
        )
        if types.get(reference_topic) == QUATERNION_STAMPED:
            reference = read_quaternions(args.bag, reference_topic)
            if reference_topic == info.get("autopilot_topic"):
                print(f"report: reference {reference_topic}: PX4's estimate (a reference, not truth)")
        true_bias = read_vectors(args.bag, GYRO_BIAS_TOPIC) if types.get(GYRO_BIAS_TOPIC) == VECTOR3_STAMPED else None
        params = dict(parse_param(p) for p in args.param)
    except (BagError, OutputError, ValueError) as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 1
    frame = params.setdefault("imu_frame", info.get("imu_frame", "flu"))
    window = None
    if args.stats_window:
        window = (imu.t[0] + args.stats_window[0], imu.t[0] + args.stats_window[1])
    elif info.get("stats_window"):
        window = tuple(info["stats_window"])
    inp = ReportInput(
        name=args.bag.name,
        imu=imu,
        params=params,
        imu_frame=frame,
        reference=reference,
        true_gyro_bias=true_bias,
        stats_window=window,
        movement_intervals=info.get("movement_intervals"),
        description=info,
    )
    if args.calibrate:
        if window is None:
            print("report: --calibrate needs a statistics window (--stats-window)", file=sys.stderr)
            return 2
        stats = window_statistics(inp)
        params["accel_bias"] = [float(v) for v in accel_bias_from_window(stats.accel.mean, frame)]
    steps = figure_count(inp) + 4  # the figures, and the inclinometer and three filter runs before them
    output = StagedOutput(args.out, args.force, [args.bag], is_report, "report folder")
    with output as target, bar(steps, "report") as b:

        def progress(message: str) -> None:
            if message.startswith(("[", "estimating")):  # a step done; the sweeps' sub-steps only show
                b.update(1)
            b.set_postfix_str(message.strip(), refresh=False)

        figures = make_report(inp, target, progress)
    print(f"{args.out / 'index.html'}: {len(figures)} figures")
    return 0
